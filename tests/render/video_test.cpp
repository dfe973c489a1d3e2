// render: the overview video (render/video.cpp) and what it shares with the desktop view:
// label ordering for decluttering.
#include <doctest/doctest.h>

#include <string>
#include <vector>

#include "render/render_scene.h"

using namespace crowd;
using namespace crowd::render;

TEST_SUITE("render") {

TEST_CASE("texts ordered for decluttering: bubbles first, then labels nearest the target") {
    RenderScene scene;
    auto text = [](float x, float y, const char* s, bool bubble = false) {
        SceneText t;
        t.x = x, t.y = y;
        t.text = s;
        t.bubble = bubble;
        return t;
    };
    scene.texts = {text(9, 0, "far"), text(1, 0, "near"), text(5, 0, "far bubble", true), text(0, 2, "mid"),
                   text(0, 1, "near bubble", true)};
    orderTextsForDeclutter(scene, 0, 0);
    std::vector<std::string> got;
    for (const SceneText& t : scene.texts) got.push_back(t.text);
    CHECK(got == std::vector<std::string>{"near bubble", "far bubble", "near", "mid", "far"});
}

}

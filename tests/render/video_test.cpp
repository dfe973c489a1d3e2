// render: the overview video (render/video.cpp, render/hud.cpp) and what it shares with the
// desktop view: label ordering for decluttering.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "tests/shell.h"
#include "tests/support.h"
#include "render/hud.h"
#include "render/render_scene.h"
#include "render/renderer.h"
#include "render/video.h"

namespace fs = std::filesystem;
using namespace crowd;
using namespace crowd::render;

namespace {

// A 10 x 6 m room, three roles (two of them the reserved staff and visitor colours) and a
// location, the desk, that the visitor walks to.
const char* kHall = R"({
  "version": 1, "name": "video hall",
  "environment": {
    "description": "A test hall.",
    "bounds": {"min": [0, 0], "max": [10, 6]},
    "locations": [{"name": "desk", "position": [8, 3], "radius": 0.8, "description": "A desk."}]
  },
  "agents": [
    {"id": 0, "name": "A", "role": "visitor", "position": [2, 3], "goal": "desk"},
    {"id": 1, "name": "B", "role": "staff at the desk", "position": [7, 3]},
    {"id": 2, "name": "C", "role": "guide", "position": [5, 2]}
  ]
})";

fs::path outDir() {
    const fs::path d = fs::current_path() / "render-test-output";
    fs::create_directories(d);
    return d;
}

bool near(const uint8_t* p, const Color& c) {
    auto ch = [](float v) { return int(std::lround(v * 255)); };
    return std::abs(p[0] - ch(c.r)) <= 2 && std::abs(p[1] - ch(c.g)) <= 2 && std::abs(p[2] - ch(c.b)) <= 2;
}

/// Pixels of `px` (RGB) inside `r` for which `pred` holds.
template <class Pred>
int countIn(const Pixels& px, const ScreenRect& r, Pred pred) {
    int n = 0;
    for (int y = std::max(0, int(r.y0)); y < std::min(px.height, int(r.y1)); ++y)
        for (int x = std::max(0, int(r.x0)); x < std::min(px.width, int(r.x1)); ++x)
            n += pred(&px.data[(size_t(y) * px.width + x) * 3]);
    return n;
}

/// A PNG read back (readPng gives RGBA) as RGB, as frames are.
Pixels readRgb(const fs::path& path) {
    Pixels rgba, rgb;
    std::string error;
    INFO(error);
    REQUIRE(readPng(path.string(), rgba, &error));
    rgb.width = rgba.width;
    rgb.height = rgba.height;
    rgb.channels = 3;
    for (size_t k = 0; k + 3 < rgba.data.size(); k += 4) rgb.data.insert(rgb.data.end(), &rgba.data[k], &rgba.data[k + 3]);
    return rgb;
}

} // namespace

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

TEST_CASE("the video's clock reads mm:ss.s of simulated time") {
    CHECK(clockText(0) == "00:00.0");
    CHECK(clockText(61.25) == "01:01.3");
    CHECK(clockText(3599.96) == "60:00.0");
}

TEST_CASE("the colour legend names exactly the colours the scene gives") {
    auto sc = test::inlineScene(kHall);
    auto w = test::world(sc);
    SceneOptions so;
    so.goals = false;
    const std::vector<LegendEntry> roles = colorLegend(*sc, w->state(), so);
    // Each role colour an entry, then the rings: dialog groups and locations (none closed).
    REQUIRE(roles.size() == 5);
    CHECK(roles[0].label == "visitor (1)");
    CHECK(roles[1].label == "staff at the desk (1)");
    CHECK(roles[2].label == "guide (1)");
    const RenderScene scene = buildRenderScene(*sc, w->state(), so);
    for (int k = 0; k < 3; ++k) {
        CHECK(!roles[k].ring);
        CHECK(roles[k].color.r == scene.agents[k].color.r);
        CHECK(roles[k].color.b == scene.agents[k].color.b);
    }
    CHECK(roles[3].ring);
    CHECK(roles[4].label == "location");
    // The club fair's ten staff roles share the staff colour: one entry.
    auto fair = test::scene("club_fair.json");
    const sim::SimState empty;
    const std::vector<LegendEntry> fairRoles = colorLegend(*fair, empty, SceneOptions{});
    CHECK(fairRoles[0].label == "staff (10 roles, 20)");
    CHECK(fairRoles[1].label == "student visitor (30)");
    so.colorBy = ColorBy::State;
    so.dialogGroups = so.locations = false;
    CHECK(colorLegend(*sc, w->state(), so).size() == 4);
}

TEST_CASE("a video frame shows the clock and frame, and the legend holds the legend's colours") {
    auto sc = test::inlineScene(kHall);
    auto w = test::world(sc);
    for (int f = 0; f < 30; ++f) w->step();
    std::string error;
    Camera camera;
    auto frameOf = [&](bool hud, HudLayout* layout) {
        VideoOptions o;
        o.width = 640;
        o.height = 360;
        o.allowFfmpeg = false;
        o.hud = hud;
        const fs::path dir = outDir() / (hud ? "video-hud" : "video-no-hud");
        fs::remove_all(dir);
        auto rec = VideoRecorder::create(dir.string(), sc->bounds, 10, o, &error);
        INFO(error);
        REQUIRE(rec);
        REQUIRE(rec->addFrame(*sc, w->state(), &error));
        if (layout) *layout = rec->lastHud(), camera = rec->camera();
        Pixels px = rec->lastFrame();
        REQUIRE(rec->finish(&error));
        return px;
    };
    HudLayout layout;
    const Pixels with = frameOf(true, &layout), without = frameOf(false, nullptr);
    REQUIRE(with.data.size() == without.data.size());
    // The clock panel: white text over what was there.
    REQUIRE(layout.clock.x1 > layout.clock.x0 + 50);
    const Color white{1, 1, 1, 1};
    CHECK(countIn(with, layout.clock, [&](const uint8_t* p) { return near(p, white); }) > 50);
    int changed = 0;
    for (int y = int(layout.clock.y0); y < int(layout.clock.y1); ++y)
        for (int x = int(layout.clock.x0); x < int(layout.clock.x1); ++x) {
            const size_t k = (size_t(y) * with.width + x) * 3;
            changed += with.data[k] != without.data[k] || with.data[k + 1] != without.data[k + 1];
        }
    CHECK(changed > (layout.clock.x1 - layout.clock.x0) * (layout.clock.y1 - layout.clock.y0) / 2);
    // The overview leaves the overlay's bands to it: the scene's corners, on the floor and
    // 2 m up, project between the clock and the legend.
    for (float z : {0.0f, 2.0f})
        for (float x : {sc->bounds.min.x, sc->bounds.max.x})
            for (float y : {sc->bounds.min.y, sc->bounds.max.y}) {
                const float corner[3] = {x, y, z};
                float px = 0, py = 0;
                REQUIRE(projectToWindow(camera, with.width, with.height, corner, &px, &py));
                CHECK(py > layout.clock.y1);
                CHECK(py < layout.legend.y0);
            }
    // The legend: every agent colour's swatch, a 7 x 7 px square at this size.
    REQUIRE(layout.legend.y1 > layout.legend.y0);
    CHECK(layout.legend.y1 <= 360);
    VideoOptions defaults;
    for (const LegendEntry& e : colorLegend(*sc, w->state(), defaults.scene)) {
        if (e.ring) continue;
        INFO(e.label);
        const auto is = [&](const uint8_t* p) { return near(p, e.color); };
        CHECK(countIn(with, layout.legend, is) >= 40);
        CHECK(countIn(with, layout.legend, is) > countIn(without, layout.legend, is) + 30);
    }
}

TEST_CASE("a followed agent stays near the middle of the frame, the camera gliding after it") {
    auto sc = test::inlineScene(kHall);
    auto w = test::world(sc);
    VideoOptions o;
    o.width = 320;
    o.height = 180;
    o.allowFfmpeg = false;
    o.followAgent = 0;
    o.followDistance = 8;
    const fs::path dir = outDir() / "video-follow";
    fs::remove_all(dir);
    std::string error;
    auto rec = VideoRecorder::create(dir.string(), sc->bounds, 10, o, &error);
    INFO(error);
    REQUIRE(rec);
    const sim::Vec2 start = w->state().pos[0];
    float prevX = 0, prevY = 0, worstX = 0, worstY = 0, worstStep = 0;
    const int every = 5, frames = 60;
    for (int k = 0; k < frames; ++k) {
        for (int f = 0; f < every; ++f) w->step();
        REQUIRE(rec->addFrame(*sc, w->state(), &error));
        const sim::Vec2 p = w->state().pos[0];
        const float body[3] = {p.x, p.y, 1.0f};
        float px = 0, py = 0;
        REQUIRE(projectToWindow(rec->camera(), o.width, o.height, body, &px, &py));
        worstX = std::max(worstX, std::fabs(px / o.width - 0.5f));
        worstY = std::max(worstY, std::fabs(py / o.height - 0.5f));
        const float tx = rec->camera().target[0], ty = rec->camera().target[1];
        if (k > 0) worstStep = std::max(worstStep, std::hypot(tx - prevX, ty - prevY));
        prevX = tx, prevY = ty;
    }
    const sim::Vec2 end = w->state().pos[0];
    INFO("off centre by at most " << worstX << " of the width, " << worstY << " of the height");
    CHECK(std::hypot(end.x - start.x, end.y - start.y) > 3.0f); // it walked, the camera with it
    CHECK(worstX < 0.1f);
    CHECK(worstY < 0.1f);
    // No jumps: between two video frames the camera moves no further than the agent can walk.
    const float frameSeconds = float(every) / float(sc->params.fps);
    CHECK(worstStep <= 2.5f * frameSeconds);
    // The HUD names the followed agent; its label is the emphasised one.
    RenderScene scene = buildRenderScene(*sc, w->state(), [] {
        SceneOptions so;
        so.emphasisAgent = 0;
        return so;
    }());
    const auto label = std::find_if(scene.texts.begin(), scene.texts.end(), [](const SceneText& t) { return t.emphasis; });
    REQUIRE(label != scene.texts.end());
    CHECK(label->text == "0 A");
    REQUIRE(rec->finish(&error));
}

TEST_CASE("the MP4 holds every frame, upright and in its colours; PNG frames the same picture") {
    auto sc = test::inlineScene(kHall);
    auto w = test::world(sc);
    std::string error;
    // More frames than the writer queues, so the writer thread has to catch up.
    const int frames = 3 * VideoWriter::kQueued + 2;
    Pixels last;
    for (bool allowFfmpeg : {false, true}) {
        if (allowFfmpeg && findOnPath("ffmpeg").empty()) {
            MESSAGE("skipped: ffmpeg not on PATH (tools/setup.sh installs it)");
            continue;
        }
        VideoOptions o;
        o.width = 320;
        o.height = 180;
        o.allowFfmpeg = allowFfmpeg;
        o.trailLength = 1; // no trails: with the state held, every frame is the same picture
        const fs::path dir = outDir() / (allowFfmpeg ? "video-frames-mp4" : "video-frames-png");
        fs::remove_all(dir);
        auto rec = VideoRecorder::create(dir.string(), sc->bounds, 10, o, &error);
        INFO(error);
        REQUIRE(rec);
        REQUIRE(rec->writer().usingFfmpeg() == allowFfmpeg);
        for (int k = 0; k < frames; ++k) REQUIRE(rec->addFrame(*sc, w->state(), &error));
        last = rec->lastFrame();
        REQUIRE(rec->finish(&error));
        CHECK(rec->writer().frames() == frames);
        Pixels first;
        if (!allowFfmpeg) {
            first = readRgb(dir / "frames" / "frame_000000.png");
            char lastName[32];
            std::snprintf(lastName, sizeof lastName, "frame_%06d.png", frames - 1);
            CHECK(fs::exists(dir / "frames" / lastName));
            CHECK(first.data == last.data); // the PNG is exactly the rendered frame, upright
            continue;
        }
        const std::string mp4 = (dir / "video.mp4").string();
        if (!findOnPath("ffprobe").empty()) {
            const test::ShellResult probe = test::shell("ffprobe -v error -count_frames -select_streams v:0 "
                                                        "-show_entries stream=nb_read_frames -of csv=p=0 '" + mp4 + "'");
            INFO(probe.out);
            CHECK(probe.code == 0);
            CHECK(std::atoi(probe.out.c_str()) == frames);
        }
        const fs::path png = dir / "first.png";
        const test::ShellResult decode =
            test::shell("ffmpeg -v error -y -i '" + mp4 + "' -vframes 1 '" + png.string() + "'");
        INFO(decode.out);
        REQUIRE(decode.code == 0);
        first = readRgb(png);
        REQUIRE(first.width == last.width);
        REQUIRE(first.height == last.height);
        // Lossy, but the same picture: upright (the flipped one differs far more) and in
        // its colours.
        Pixels flipped = last;
        const size_t row = size_t(last.width) * 3;
        for (int y = 0; y < last.height; ++y)
            std::copy_n(&last.data[size_t(last.height - 1 - y) * row], row, &flipped.data[size_t(y) * row]);
        const double same = compareImages(first, last, 40).fractionOver;
        const double upsideDown = compareImages(first, flipped, 40).fractionOver;
        INFO("pixels off by more than 40: " << same << " against the frame, " << upsideDown << " against it flipped");
        CHECK(same < 0.05);
        CHECK(upsideDown > 4 * same);
    }
}

TEST_CASE("the video writer's thread writes every frame in order, its buffers recycled") {
    const fs::path dir = outDir() / "video-writer-order";
    fs::remove_all(dir);
    std::string error;
    auto v = VideoWriter::open(dir.string(), 16, 8, 10, false, &error);
    INFO(error);
    REQUIRE(v);
    const int frames = 20;
    for (int k = 0; k < frames; ++k) {
        std::vector<uint8_t> b = v->buffer(); // waits while 3 are queued
        REQUIRE(b.size() == size_t(16 * 8 * 4));
        // Frame k: red k * 10 in the top row (the last, rows from the bottom), else black.
        std::fill(b.begin(), b.end(), uint8_t(0));
        for (int x = 0; x < 16; ++x) b[(7 * 16 + x) * 4] = uint8_t(k * 10);
        REQUIRE(v->write(std::move(b), &error));
    }
    REQUIRE(v->close(&error));
    CHECK(v->frames() == frames);
    for (int k = 0; k < frames; ++k) {
        char name[32];
        std::snprintf(name, sizeof name, "frame_%06d.png", k);
        const Pixels px = readRgb(dir / "frames" / name);
        INFO(name);
        CHECK(int(px.data[0]) == k * 10);               // top left: this frame's red
        CHECK(int(px.data[(7 * 16) * 3]) == 0);          // bottom row black
    }
    std::vector<uint8_t> wrong(10);
    CHECK(!v->write(std::move(wrong), &error)); // closed
}

}

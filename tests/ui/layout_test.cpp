// ui/layout: the bars' rectangles, the stacking of panels in a bar, and the layout's file.
#include <doctest/doctest.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <unistd.h>

#include "ui/layout.h"

using crowd::ui::Arrangement;
using crowd::ui::Layout;

TEST_SUITE("layout") {

TEST_CASE("the bars take their sizes around the view; unused or collapsed ones take none") {
    const Layout l;
    const Arrangement a = crowd::ui::arrange(l, 1600, 900, 20, 28, true, true, true);
    CHECK(a.left.x == 0);
    CHECK(a.left.w == 430);
    CHECK(a.right.x == 1600 - 440);
    CHECK(a.bottom.h == 290);
    CHECK(a.bottom.y == 900 - 28 - 290);
    CHECK(a.bottom.w == 1600);
    CHECK(a.left.y == 20);
    CHECK(a.left.h == 900 - 28 - 290 - 20);
    CHECK(a.view.x == 430);
    CHECK(a.view.y == 20);
    CHECK(a.view.w == 1600 - 430 - 440);
    CHECK(a.view.h == 900 - 28 - 290 - 20);
    // No agent selected, nothing else on the right: the view takes the room.
    const Arrangement b = crowd::ui::arrange(l, 1600, 900, 20, 28, true, false, true);
    CHECK(b.right.w == 0);
    CHECK(b.view.w == 1600 - 430);
    Layout c = l;
    c.left.collapsed = c.bottom.collapsed = true;
    const Arrangement d = crowd::ui::arrange(c, 1600, 900, 20, 28, true, true, true);
    CHECK(d.left.w == 0);
    CHECK(d.bottom.h == 0);
    CHECK(d.view.x == 0);
    CHECK(d.view.h == 900 - 28 - 20);
}

TEST_CASE("in a small window the bars shrink so the view keeps a third of it") {
    Layout l;
    l.left.size = l.right.size = 900;
    const Arrangement a = crowd::ui::arrange(l, 800, 600, 20, 28, true, true, true);
    CHECK(a.left.w == doctest::Approx(800.0f / 3));
    CHECK(a.right.w == doctest::Approx(800.0f / 3));
    CHECK(a.view.w >= 800.0f / 3 - 1);
    CHECK(a.bottom.h <= (600 - 28 - 20) * 2.0f / 3 + 0.01f);
}

TEST_CASE("stacked panels share the bar; collapsed ones keep their title bar") {
    const auto s = crowd::ui::stack(600, {false, true, false}, 24);
    REQUIRE(s.size() == 3);
    CHECK(s[1] == 24);
    CHECK(s[0] == doctest::Approx((600 - 24) / 2.0f));
    CHECK(s[0] + s[1] + s[2] == doctest::Approx(600));
    const auto all = crowd::ui::stack(600, {true, true}, 24);
    CHECK(all[0] == 24);
    CHECK(all[1] == 24);
    CHECK(crowd::ui::stack(600, {}, 24).empty());
}

TEST_CASE("the layout's text reads back as written; bad lines are skipped, sizes clamped") {
    Layout l;
    l.left = {512, true};
    l.bottom.size = 333;
    l.metrics = false;
    l.events = true;
    l.windowWidth = 1280, l.windowHeight = 720;
    const Layout back = crowd::ui::parseLayout(crowd::ui::layoutText(l));
    CHECK(back.left.size == 512);
    CHECK(back.left.collapsed);
    CHECK(back.bottom.size == 333);
    CHECK_FALSE(back.metrics);
    CHECK(back.events);
    CHECK(back.windowWidth == 1280);
    CHECK(back.windowHeight == 720);
    const Layout odd = crowd::ui::parseLayout("window 5 99999\nbar.right 3 0\nbar.left x\nnonsense 1\npanel.llm 1\n");
    CHECK(odd.windowWidth == 320);
    CHECK(odd.windowHeight == 8192);
    CHECK(odd.right.size == crowd::ui::kMinBar);
    CHECK(odd.left.size == Layout{}.left.size);
    CHECK(odd.llm);
}

TEST_CASE("the layout file is kept in the user's config folder") {
    namespace fs = std::filesystem;
    const fs::path dir = fs::temp_directory_path() / ("crowdsim-layout-" + std::to_string(getpid()));
    fs::remove_all(dir);
    const char* old = std::getenv("XDG_CONFIG_HOME");
    const std::string saved = old ? old : "";
    setenv("XDG_CONFIG_HOME", dir.c_str(), 1);
    CHECK(crowd::ui::layoutFile() == (dir / "crowdsim" / "layout.txt").string());
    CHECK(crowd::ui::loadLayout().right.size == Layout{}.right.size); // none yet: the defaults
    Layout l;
    l.right = {300, true};
    REQUIRE(crowd::ui::saveLayout(l));
    const Layout back = crowd::ui::loadLayout();
    CHECK(back.right.size == 300);
    CHECK(back.right.collapsed);
    if (old) setenv("XDG_CONFIG_HOME", saved.c_str(), 1);
    else unsetenv("XDG_CONFIG_HOME");
    fs::remove_all(dir);
}

} // TEST_SUITE

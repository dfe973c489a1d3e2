// app/gui/camera_control and the editor's viewport tools under Xvfb, driven by real mouse and
// keyboard input through a UI script: what the user sees of the floor under the cursor
// before and after each gesture (the script's probes), and the scene the tools edited.
#include <doctest/doctest.h>

#include <cstdio>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "sim/scenario/scenario.h"
#include "tests/app/xvfb.h"

namespace fs = std::filesystem;
using crowd::test::ShellResult;

namespace {

// The pairs of numbers after each "PREFIX" line of the app's output, in order.
std::vector<std::pair<float, float>> pairsAfter(const std::string& out, const std::string& prefix) {
    std::vector<std::pair<float, float>> found;
    std::istringstream in(out);
    for (std::string line; std::getline(in, line);) {
        const size_t at = line.find(prefix);
        if (at == std::string::npos) continue;
        float a = 0, b = 0;
        if (std::sscanf(line.c_str() + at + prefix.size(), "%f %f", &a, &b) == 2) found.emplace_back(a, b);
    }
    return found;
}

} // namespace

TEST_SUITE("gui") {

TEST_CASE("under Xvfb: top-down is north up, the floor follows a pan, the wheel zooms to the cursor, Home frames, "
          "a double-click focuses") {
    const fs::path dir = crowd::test::guiDir("camera");
    const fs::path scene = crowd::test::copyScene(dir, "club_fair.json");
    const std::string script = std::string(crowd::test::kClearView) + R"(wait 3
key t
wait 3
probe-world 20 12
probe-world 20 17
probe-world 25 12
probe 700 400
drag 700 400 900 520
wait 2
probe 900 520
key t
wait 3
probe 760 430
drag 760 430 1000 560 shift
wait 2
probe 1000 560
probe 760 430
drag 760 430 640 360 middle
wait 2
probe 640 360
probe 850 450
wheel 850 450 4
wait 2
probe 850 450
camera
wheel 850 450 -2
wait 2
probe 850 450
key home
wait 3
camera
probe-world 0 0
probe-world 40 0
probe-world 0 24
probe-world 40 24
double-click-world 12 6
wait 3
camera
click menu/view
click view/frame
wait 3
camera
key p
wait 3
camera
quit
)";
    const ShellResult r = crowd::test::runGui(dir, scene, script, "--paused");
    INFO(r.out);
    REQUIRE(r.code == 0);
    // North up, east to the right: 5 m north is higher on the screen, 5 m east to the right.
    const auto at = pairsAfter(r.out, ": window ");
    REQUIRE(at.size() == 7);
    CHECK(at[1].first == doctest::Approx(at[0].first).epsilon(1e-3));
    CHECK(at[1].second < at[0].second - 50);
    CHECK(at[2].first > at[0].first + 50);
    CHECK(at[2].second == doctest::Approx(at[0].second).epsilon(1e-3));
    // Every pan keeps the grabbed floor point under the cursor (to 2 cm), in top-down with a
    // plain drag and in the orbit view with shift and with the middle button; the wheel keeps
    // the point under the cursor, zooming in and out.
    const auto floor = pairsAfter(r.out, ": floor ");
    REQUIRE(floor.size() == 9);
    for (auto [before, after] : {std::pair{0, 1}, {2, 3}, {4, 5}, {6, 7}, {6, 8}}) {
        CAPTURE(before);
        CHECK(std::abs(floor[after].first - floor[before].first) < 0.02f);
        CHECK(std::abs(floor[after].second - floor[before].second) < 0.02f);
    }
    // The pans moved the view: the same window point shows another floor point.
    CHECK(std::abs(floor[4].first - floor[2].first) > 1);
    // Home frames the whole 40 x 24 m hall inside the part the panels leave free.
    std::vector<crowd::test::CameraLine> cams = crowd::test::cameraLines(r.out);
    REQUIRE(cams.size() >= 6);
    // Four notches: 0.9^4 of the distance the scene was framed at.
    CHECK(cams[0].distance == doctest::Approx(cams[1].distance * 0.6561f).epsilon(0.01));
    cams.erase(cams.begin());
    const crowd::test::CameraLine& home = cams[0];
    CHECK(home.mode == "orbit");
    CHECK(home.tx == doctest::Approx(20));
    CHECK(home.ty == doctest::Approx(12));
    for (size_t k = 3; k < 7; ++k) {
        CAPTURE(k);
        CHECK(at[k].first >= home.fx);
        CHECK(at[k].first <= home.fx + home.fw);
        CHECK(at[k].second >= home.fy);
        CHECK(at[k].second <= home.fy + home.fh);
    }
    // A double-click looks at the clicked point; View > frame the whole scene goes back.
    CHECK(std::abs(cams[1].tx - 12) < 0.1f); // a pixel at that distance
    CHECK(std::abs(cams[1].ty - 6) < 0.1f);
    CHECK(cams[1].distance <= 15.01f);
    CHECK(cams[2].tx == doctest::Approx(20));
    CHECK(cams[2].ty == doctest::Approx(12));
    CHECK(cams[3].mode == "plan");
    fs::remove_all(dir);
}

TEST_CASE("under Xvfb: in the plan view a wall point past the bounds is clamped, a repeated one refused with one "
          "message, points snap, and the measure tool gives the distance") {
    const fs::path dir = crowd::test::guiDir("wall");
    const fs::path scene = crowd::test::copyScene(dir, "club_fair.json");
    const std::string script = std::string(crowd::test::kClearView) + R"(wait 3
click menu/editor
click editor/environment
key p
wait 3
click snap/0.5
click tool/wall
click-world 40.15 9.1
wait 2
click-world 40.1 9.2
wait 2
move-world 30.2 13.9
wait 2
screenshot )" + (dir / "draft.png").string() + R"(
click-world 30.2 13.9
wait 2
key enter
wait 3
click snap/0.1
click tool/measure
click-world 22.02 6.01
wait 2
click-world 25 10
wait 3
key ctrl+s
wait 3
quit
)";
    const ShellResult r = crowd::test::runGui(dir, scene, script, "--paused");
    INFO(r.out);
    REQUIRE(r.code == 0);
    // One message for the refused point, naming it once, rounded as shown.
    size_t refusals = 0;
    for (size_t at = r.out.find("wall point not added"); at != std::string::npos; at = r.out.find("wall point not added", at + 1))
        ++refusals;
    CHECK(refusals == 1);
    CHECK(r.out.find("message: wall point not added: (40.00, 9.00) is where the previous point is") != std::string::npos);
    CHECK(r.out.find("message: measured 5.00 m from (22.00, 6.00) to (25.00, 10.00): dx 3.00 m, dy 4.00 m") !=
          std::string::npos);
    // The scene stayed valid, the run got the wall, and the saved file has it: clamped to
    // x = 40 m and snapped to the half metre.
    CHECK(r.out.find(": 50 agents, saved") != std::string::npos);
    CHECK(r.out.find("0 edits applied") == std::string::npos);
    crowd::sim::ScenarioLoad load = crowd::sim::loadScenarioFile(scene.string());
    REQUIRE(load.ok);
    REQUIRE(!load.scenario.walls.empty());
    const crowd::sim::Wall& w = load.scenario.walls.back();
    REQUIRE(w.points.size() == 2);
    CHECK(w.points[0].x == 40.0f);
    CHECK(w.points[0].y == 9.0f);
    CHECK(w.points[1].x == 30.0f);
    CHECK(w.points[1].y == 14.0f);
    CHECK(fs::exists(dir / "draft.png"));
    fs::remove_all(dir);
}

} // TEST_SUITE

// app/gui/panels_host's bars under Xvfb: the panels stand in bars around the 3D view, the
// Agent panel comes with a selection, a bar folds with its arrow, View > reset layout brings
// the defaults back, and the window's size and layout come back at the next start. What the
// view gets is read from the camera line the app prints (its free part of the window).
#include <doctest/doctest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "tests/app/xvfb.h"

namespace fs = std::filesystem;
using crowd::test::ShellResult;


TEST_SUITE("gui") {

TEST_CASE("under Xvfb: panels stand in bars beside the view, the Agent panel comes with a selection, bars fold, "
          "the layout resets") {
    const fs::path dir = crowd::test::guiDir("bars");
    const fs::path scene = crowd::test::copyScene(dir, "club_fair.json");
    const std::string script = R"(wait 10
camera
click-world 1.2 7.5
wait 5
camera
screenshot )" + (dir / "bars.png").string() + R"(
click bar/left
wait 3
camera
click bar/bottom
wait 3
camera
click menu/view
click view/reset-layout
wait 3
camera
quit
)";
    const ShellResult r = crowd::test::runGui(dir, scene, script, "--paused");
    INFO(r.out);
    REQUIRE(r.code == 0);
    CHECK(r.out.find("selected #21 Aiden") != std::string::npos);
    const std::vector<crowd::test::CameraLine> f = crowd::test::cameraLines(r.out);
    REQUIRE(f.size() >= 5);
    // Nothing selected: Run on the left (430), Conversations and Metrics below (290), no
    // right bar; the view has the rest.
    CHECK(f[0].fx == 430);
    CHECK(f[0].fw == 1600 - 430);
    CHECK(f[0].fy + f[0].fh == doctest::Approx(900 - 28 - 290));
    // The selection brings the Agent panel in a 440-wide right bar.
    CHECK(f[1].fx == 430);
    CHECK(f[1].fw == 1600 - 430 - 440);
    // Until the user moves the camera, the scene stays framed in what the bars leave: farther
    // in the narrower part, nearer when a bar folds.
    CHECK(f[1].distance > f[0].distance * 1.1f);
    // Folded: the left bar, then the bottom one, give their room to the view.
    CHECK(f[2].fx == 0);
    CHECK(f[2].fw == 1600 - 440);
    CHECK(f[3].fy + f[3].fh == doctest::Approx(900 - 28));
    CHECK(f[2].distance < f[1].distance);
    // Reset: the defaults again.
    CHECK(f[4].fx == f[1].fx);
    CHECK(f[4].fw == f[1].fw);
    CHECK(f[4].fh == f[1].fh);
    CHECK(fs::exists(dir / "bars.png"));
    // A scripted session leaves the user's layout alone.
    CHECK_FALSE(fs::exists(dir / ".config" / "crowdsim" / "layout.txt"));
    fs::remove_all(dir);
}

TEST_CASE("under Xvfb: the window's size and layout of the last exit come back at the next start") {
    const fs::path dir = crowd::test::guiDir("layout");
    const fs::path scene = crowd::test::copyScene(dir, "club_fair.json");
    const fs::path file = dir / ".config" / "crowdsim" / "layout.txt";
    fs::create_directories(file.parent_path());
    std::ofstream(file) << "window 1280 720\nbar.left 300 1\nbar.bottom 200 0\npanel.metrics 0\n";
    const std::string d = dir.string();
    // A session without --size or a script, as a user starts it; it ends after a second.
    const ShellResult r = crowd::test::shell(
        "cd " + d + " && HOME=" + d + " XDG_CONFIG_HOME= XDG_STATE_HOME= ASAN_OPTIONS=\"${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0\" "
        "xvfb-run -a -s '-screen 0 1600x900x24' " + std::string(CROWDSIM_EXE) + " gui " + scene.string() +
        " --quit-after 1 --paused --out " + d + "/run");
    INFO(r.out);
    REQUIRE(r.code == 0);
    const std::vector<crowd::test::CameraLine> f = crowd::test::cameraLines(r.out);
    REQUIRE(f.size() == 1);
    CHECK(f[0].width == 1280);
    CHECK(f[0].height == 720);
    CHECK(f[0].fx == 0);                                         // the left bar is folded
    CHECK(f[0].fw == 1280);                                      // nothing on the right
    CHECK(f[0].fy + f[0].fh == doctest::Approx(720 - 28 - 200)); // a 200-high bottom bar
    // Written back at exit, with what was read.
    const std::string saved = crowd::test::readAll(file);
    CHECK(saved.find("window 1280 720") != std::string::npos);
    CHECK(saved.find("bar.left 300 1") != std::string::npos);
    CHECK(saved.find("bar.bottom 200 0") != std::string::npos);
    CHECK(saved.find("panel.metrics 0") != std::string::npos);
    CHECK(saved.find("panel.conversations 1") != std::string::npos);
    fs::remove_all(dir);
}

} // TEST_SUITE

// app: the desktop app as a user starts it. Under Xvfb (a real X server and a GLX context on
// Mesa's software renderer): open the club fair, run frames, select an agent, show the
// inspector, save the window, exit cleanly; then check that the picture holds the scene and
// the panel. Without a display: the app says so and runs the scene headless.
#include <doctest/doctest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <set>
#include <string>

#include <sys/wait.h>
#include <unistd.h>

#include "render/image.h"

#include "../shell.h"
namespace fs = std::filesystem;

namespace {

struct Run {
    int code;
    std::string out;
};

Run shell(const std::string& cmd) {
    crowd::test::ShellResult r = crowd::test::shell(cmd);
    return {r.code, std::move(r.out)};
}

fs::path tempDir(const std::string& name) {
    fs::path d = fs::temp_directory_path() / ("crowdsim-gui-" + name + "-" + std::to_string(getpid()));
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

// Share of pixels in the rectangle whose colour satisfies `pred`.
template <class P>
double share(const crowd::render::Pixels& img, int x0, int y0, int x1, int y1, P pred) {
    long hit = 0, all = 0;
    for (int y = y0; y < y1; ++y)
        for (int x = x0; x < x1; ++x, ++all) {
            const uint8_t* p = &img.data[(size_t(y) * img.width + x) * img.channels];
            hit += pred(p[0], p[1], p[2]);
        }
    return all ? double(hit) / double(all) : 0;
}

} // namespace

TEST_SUITE("gui") {

TEST_CASE("under Xvfb: club fair, select an agent, inspector, screenshot, clean exit") {
    REQUIRE_MESSAGE(shell("command -v xvfb-run").code == 0, "xvfb-run is missing: install xvfb (tools/setup.sh does)");
    const fs::path dir = tempDir("smoke");
    const fs::path png = dir / "shot.png";
    // Leak checking is off for this one process (ASan's other checks stay on): Mesa's GL
    // driver, loaded by GLX and unloaded at exit, leaves allocations whose frames
    // LeakSanitizer can only show as an unknown module, so they cannot be suppressed by name.
    const std::string cmd = "ASAN_OPTIONS=\"${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0\" "
                            "xvfb-run -a -s '-screen 0 1280x720x24' " + std::string(CROWDSIM_EXE) + " gui " +
                            std::string(CROWD_SOURCE_DIR) + "/scenarios/club_fair.json --size 1280x720 --smoke " +
                            png.string() + " --frames 300 --select 25";
    const Run r = shell(cmd);
    INFO(r.out);
    REQUIRE(r.code == 0);
    CHECK(r.out.find("agent #25") != std::string::npos);
    crowd::render::Pixels img;
    std::string error;
    REQUIRE_MESSAGE(crowd::render::readPng(png.string(), img, &error), error);
    REQUIRE(img.width == 1280);
    REQUIRE(img.height == 720);
    // The inspector stands at the right (its default place): ImGui's dark window body.
    const double panel = share(img, 1280 - 430, 60, 1280 - 20, 400, [](int r, int g, int b) {
        return r < 60 && g < 60 && b < 70 && std::abs(r - g) < 12;
    });
    // The scene fills the middle: the hall floor, agents and labels, many colours.
    const double floor = share(img, 420, 200, 800, 560, [](int r, int g, int b) {
        return r > 120 && g > 110 && r < 235 && r > b + 8; // beige, not the bluish sky
    });
    std::set<int> colours;
    for (int y = 200; y < 560; y += 3)
        for (int x = 420; x < 800; x += 3) {
            const uint8_t* p = &img.data[(size_t(y) * img.width + x) * img.channels];
            colours.insert((p[0] >> 3) << 10 | (p[1] >> 3) << 5 | (p[2] >> 3));
        }
    MESSAGE("panel share " << panel << ", floor share " << floor << ", " << colours.size() << " colours in the scene");
    CHECK(panel > 0.4);
    CHECK(floor > 0.3);
    CHECK(colours.size() > 40);
    fs::remove_all(dir);
}

TEST_CASE("without a display the app says so and runs the scene headless") {
    const fs::path dir = tempDir("headless");
    const Run r = shell("cd " + dir.string() + " && env -u DISPLAY -u WAYLAND_DISPLAY " + std::string(CROWDSIM_EXE));
    INFO(r.out);
    CHECK(r.code == 0);
    CHECK(r.out.find("no display") != std::string::npos);
    CHECK(r.out.find("headless") != std::string::npos);
    CHECK(fs::exists(dir / "out" / "club_fair" / "summary.json"));
    fs::remove_all(dir);
}

} // TEST_SUITE

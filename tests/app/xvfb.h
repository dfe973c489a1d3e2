// The desktop app under Xvfb, as the GUI tests start it: in its own folder (HOME, the working
// folder and every XDG folder there, so recent files, autosaves and proposed file names never
// touch the user's or the repository's), on a copy of a shipped scene, with a UI script.
#pragma once

#include <doctest/doctest.h>

#include <cstdio>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "tests/shell.h"

namespace crowd::test {

/// A UI script's first lines: the watching panels that stand over the hall at start are
/// closed, so floor clicks and gestures reach the viewport.
inline constexpr const char* kClearView = R"(wait 10
click menu/windows
click windows/conversations
click menu/windows
click windows/metrics
click menu/windows
click windows/agent
)";

/// A fresh folder for one test.
inline std::filesystem::path guiDir(const std::string& name) {
    namespace fs = std::filesystem;
    fs::path d = fs::temp_directory_path() / ("crowdsim-gui-" + name + "-" + std::to_string(getpid()));
    fs::remove_all(d);
    fs::create_directories(d / "scenarios");
    // The scenes name their glTF as ../assets/...: the copies find it through this link.
    fs::create_directory_symlink(fs::path(CROWD_SOURCE_DIR) / "assets", d / "assets");
    return d;
}

/// Copies scenarios/`relative` into `dir`/scenarios/ (flattened); returns the copy's path.
inline std::filesystem::path copyScene(const std::filesystem::path& dir, const std::string& relative) {
    namespace fs = std::filesystem;
    const fs::path to = dir / "scenarios" / fs::path(relative).filename();
    fs::copy_file(fs::path(CROWD_SOURCE_DIR) / "scenarios" / relative, to, fs::copy_options::overwrite_existing);
    return to;
}

/// A "camera:" line of the app's output (CameraControl::describe), as numbers.
struct CameraLine {
    std::string mode;
    float tx = 0, ty = 0, distance = 0;   ///< Target and distance [m].
    float fx = 0, fy = 0, fw = 0, fh = 0; ///< The free part of the window [window units].
    float width = 0, height = 0;          ///< The window [window units].
};

/// Every camera line of `out`, in order.
inline std::vector<CameraLine> cameraLines(const std::string& out) {
    std::vector<CameraLine> found;
    std::istringstream in(out);
    for (std::string line; std::getline(in, line);) {
        const size_t at = line.find("camera: ");
        if (at == std::string::npos) continue;
        CameraLine c;
        char mode[16] = {};
        float yaw = 0, pitch = 0;
        if (std::sscanf(line.c_str() + at,
                        "camera: %15s view, target %f %f m, distance %f m, yaw %f, pitch %f; free part %f %f %f %f of %f x %f",
                        mode, &c.tx, &c.ty, &c.distance, &yaw, &pitch, &c.fx, &c.fy, &c.fw, &c.fh, &c.width, &c.height) == 12) {
            c.mode = mode;
            found.push_back(c);
        }
    }
    return found;
}

/// Runs `crowdsim gui SCENE --script` (the script's text) in `dir` under Xvfb at 1600x900.
inline ShellResult runGui(const std::filesystem::path& dir, const std::filesystem::path& scene, const std::string& script,
                          const std::string& flags = "") {
    const std::filesystem::path file = dir / "script.txt";
    FILE* f = std::fopen(file.string().c_str(), "w");
    REQUIRE(f);
    std::fputs(script.c_str(), f);
    std::fclose(f);
    const std::string d = dir.string();
    return shell("cd " + d + " && HOME=" + d + " XDG_CONFIG_HOME= XDG_STATE_HOME= XDG_DOCUMENTS_DIR= "
                 "ASAN_OPTIONS=\"${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0\" "
                 "xvfb-run -a -s '-screen 0 1600x900x24' " + std::string(CROWDSIM_EXE) + " gui " + scene.string() +
                 " --size 1600x900 --script " + file.string() + " --out " + d + "/run " + flags);
}

} // namespace crowd::test

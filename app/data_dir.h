// Where crowdsim finds the files it ships with (prompts/, scenarios/, assets/) at run time:
// beside the executable when installed, else in the source tree it was built from, so a
// build-tree binary keeps reading the files being edited.
#pragma once

#include <filesystem>
#include <string>
#include <system_error>

#ifndef CROWD_SOURCE_DIR
#error "CROWD_SOURCE_DIR (the source tree, set by app/CMakeLists.txt) must be defined"
#endif

namespace crowd::app {

/// `relative` (e.g. "prompts", "scenarios/club_fair.json") under
/// `<folder of the executable>/../share/crowdsim` (the layout `cmake --install` makes) when
/// that exists, else under the source tree.
inline std::string dataPath(const std::string& relative) {
    namespace fs = std::filesystem;
    std::error_code ec;
    // /proc/self/exe names the binary itself, whatever the working folder or a symlink to it.
    const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    if (!ec) {
        const fs::path installed = exe.parent_path().parent_path() / "share" / "crowdsim" / relative;
        if (fs::exists(installed, ec)) return installed.string();
    }
    return (fs::path(CROWD_SOURCE_DIR) / relative).string();
}

} // namespace crowd::app

// assetgen: writes the glTF environments of the paper scenes into assets/.
//   assetgen [SCENARIO_DIR [OUT_DIR]]     (defaults: scenarios, assets)
// Run it from the project's root after changing scenarios/club_fair.json or museum.json;
// the assets test checks that the committed files are what it writes.
#include <cstdio>
#include <string>

#include "tools/assetgen/scenes.h"

int main(int argc, char** argv) {
    if (argc > 3 || (argc > 1 && (std::string(argv[1]) == "-h" || std::string(argv[1]) == "--help"))) {
        std::fprintf(stderr, "usage: assetgen [SCENARIO_DIR [OUT_DIR]]  (defaults: scenarios assets)\n");
        return 2;
    }
    const std::string scenarios = argc > 1 ? argv[1] : "scenarios";
    const std::string out = argc > 2 ? argv[2] : "assets";
    std::string error;
    if (!crowd::assetgen::writeAll(scenarios, out, &error)) {
        std::fprintf(stderr, "assetgen: %s\n", error.c_str());
        return 1;
    }
    std::printf("assetgen: wrote club_fair and museum into %s\n", out.c_str());
    return 0;
}

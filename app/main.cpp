// crowdsim: command-line entry point. The subcommands live in run.cpp, replay.cpp, export.cpp,
// report.cpp and bench*.cpp.
#include <cstdio>
#include <cstring>
#include <string>

#include "app/commands.h"

namespace {

void usage(FILE* out) {
    std::fprintf(out,
                 "usage:\n"
                 "  crowdsim [gui] [SCENARIO] [--size WxH] [--paused]   the desktop app (default scene:\n"
                 "                        scenarios/club_fair.json; without a display it runs headless)\n"
                 "  crowdsim run SCENARIO [--frames N] [--seed S] [--out DIR] [--threads T]\n"
                 "                        [--every N] [--brain rule|none|llm|replay:RUN_DIR]\n"
                 "                        [--schedule lockstep|realtime] [--quiet]\n"
                 "                        [--video] [--video-every N] [--video-size WxH]\n"
                 "                        [--vision] [--save-views] [--view-size WxH] [--view-fov DEG]\n"
                 "  crowdsim replay RUN_DIR [--out DIR]   simulate a recorded run (run or app) again and\n"
                 "                        compare its trajectories: exit 0 identical, 1 different\n"
                 "  crowdsim sweep SCENARIO --seeds 1-20 [--set KEY=V1,V2]... [--ablate dialogs] [--frames N]\n"
                 "                        [--jobs J] --out DIR [--emit slurm|parallel]   every combination as a run\n"
                 "  crowdsim sweep --aggregate DIR   the sweep's tables from finished run folders\n"
                 "  crowdsim validate SCENARIO\n"
                 "  crowdsim export RUN_DIR --format pedpy [--out DIR]   a run's trajectories and\n"
                 "                        walkable area for PedPy (default DIR: RUN_DIR)\n"
                 "  crowdsim report RUN_DIR [--out FILE.html]   one self-contained HTML page about a run\n"
                 "  crowdsim bench steering [--agents N] [--frames F] [--seed S] [--threads T] [--json] [--no-baseline]\n"
                 "  crowdsim bench minds [--agents N] [--ticks T] [--seed S] [--json]\n"
                 "  crowdsim bench vision [--agents N] [--ticks ROUNDS] [--seed S] [--json]\n"
                 "  crowdsim bench record [--frames F] [--rounds R] [--json]\n"
                 "  crowdsim bench llm [--agents N] [--concurrency C] [--latency-ms L] [--ticks T] [--frames F] [--json]\n"
                 "  crowdsim --help\n"
                 "\n"
                 "run writes scenario.json, trajectories.csv, metrics.csv, events.jsonl and\n"
                 "summary.json"
                 " into DIR (default: out/<scenario file name>); report reads that folder and\n"
                 "writes RUN_DIR/report.html unless --out says otherwise.\n");
}

} // namespace

int main(int argc, char** argv) {
    if (argc < 2) return crowd::app::guiCommand(0, argv + 1);
    const std::string cmd = argv[1];
    if (cmd == "gui") return crowd::app::guiCommand(argc - 2, argv + 2);
    // A scenario file (or a gui option) as the first argument opens the app on it.
    if (cmd.size() > 5 && cmd.compare(cmd.size() - 5, 5, ".json") == 0) return crowd::app::guiCommand(argc - 1, argv + 1);
    if (cmd == "run") return crowd::app::runCommand(argc - 2, argv + 2);
    if (cmd == "replay") return crowd::app::replayCommand(argc - 2, argv + 2);
    if (cmd == "sweep") return crowd::app::sweepCommand(argc - 2, argv + 2);
    if (cmd == "validate") return crowd::app::validateCommand(argc - 2, argv + 2);
    if (cmd == "export") return crowd::app::exportCommand(argc - 2, argv + 2);
    if (cmd == "bench") return crowd::app::benchCommand(argc - 2, argv + 2);
    if (cmd == "report") return crowd::app::reportCommand(argc - 2, argv + 2);
    if (cmd == "--help" || cmd == "-h" || cmd == "help") {
        usage(stdout);
        return 0;
    }
    std::fprintf(stderr, "crowdsim: unknown command '%s'\n\n", cmd.c_str());
    usage(stderr);
    return 2;
}

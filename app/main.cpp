// crowdsim: command-line entry point. The subcommands live in run.cpp, replay.cpp, export.cpp,
// report.cpp and bench*.cpp; each has its own --help (app/cli_help.h).
#include <csignal>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "app/cli_help.h"
#include "app/commands.h"

namespace {

struct Command {
    const char* name;
    int (*run)(int, char**);
    const char* what;
};

const Command kCommands[] = {
    {"gui", crowd::app::guiCommand, "the desktop app on a scene (the default command)"},
    {"run", crowd::app::runCommand, "run a scenario headless into a run folder"},
    {"replay", crowd::app::replayCommand, "simulate a recorded run again and compare it with the record"},
    {"sweep", crowd::app::sweepCommand, "every combination of seeds and settings, as run folders, with tables"},
    {"validate", crowd::app::validateCommand, "check a scenario file, every error with its JSON pointer"},
    {"export", crowd::app::exportCommand, "a run's trajectories and walkable area for PedPy"},
    {"report", crowd::app::reportCommand, "one self-contained HTML page about a run or a sweep"},
    {"bench", crowd::app::benchCommand, "steering, minds, vision, recording and LLM benchmarks"},
};

void usage(FILE* out) {
    std::fprintf(out,
                 "usage: crowdsim [COMMAND] [ARGS...]\n"
                 "       crowdsim SCENARIO.json     the desktop app on that scene\n"
                 "       crowdsim --help | --version\n\ncommands:\n");
    for (const Command& c : kCommands) std::fprintf(out, "  %-9s %s\n", c.name, c.what);
    std::fprintf(out, "\ncrowdsim COMMAND --help lists a command's options.\n");
}

} // namespace

int main(int argc, char** argv) {
    // A file grown past `ulimit -f` then fails its write with EFBIG, which the writers
    // report by file name; by default SIGXFSZ would kill the process without a word.
    std::signal(SIGXFSZ, SIG_IGN);
    if (argc < 2) return crowd::app::guiCommand(0, argv + 1);
    const std::string cmd = argv[1];
    // A scenario file (or a gui option) as the first argument opens the app on it.
    if (cmd.size() > 5 && cmd.compare(cmd.size() - 5, 5, ".json") == 0) return crowd::app::guiCommand(argc - 1, argv + 1);
    for (const Command& c : kCommands)
        if (cmd == c.name) return c.run(argc - 2, argv + 2);
    if (cmd == "--help" || cmd == "-h" || cmd == "help") {
        usage(stdout);
        return 0;
    }
    if (cmd == "--version" || cmd == "-V") {
        std::printf("%s\n", crowd::app::versionText().c_str());
        return 0;
    }
    if (cmd.rfind("--", 0) == 0) return crowd::app::guiCommand(argc - 1, argv + 1); // gui options
    std::vector<std::string> names;
    for (const Command& c : kCommands) names.emplace_back(c.name);
    const std::string near = crowd::app::closest(cmd, names);
    std::fprintf(stderr, "crowdsim: unknown command '%s'%s%s%s\nsee crowdsim --help\n", cmd.c_str(),
                 near.empty() ? "" : " (did you mean ", near.c_str(), near.empty() ? "" : "?)");
    return 2;
}

// Subcommands of the crowdsim executable (DESIGN §13). Each returns the process exit code.
#pragma once

#include <cstdint>

namespace crowd::app {

int runCommand(int argc, char** argv);      ///< crowdsim run SCENARIO [...]
int replayCommand(int argc, char** argv);   ///< crowdsim replay RUN_DIR [...] (replay.cpp)
int sweepCommand(int argc, char** argv);    ///< crowdsim sweep SCENARIO --seeds ... (sweep.cpp)
int validateCommand(int argc, char** argv); ///< crowdsim validate SCENARIO
int exportCommand(int argc, char** argv);   ///< crowdsim export RUN_DIR --format pedpy [--out DIR] (export.cpp)
int benchCommand(int argc, char** argv);    ///< crowdsim bench steering [...]
int guiCommand(int argc, char** argv);      ///< crowdsim [gui] [SCENARIO] [...]: the desktop app
/// crowdsim bench vision: first-person views/s and overview frames/s (app/bench_vision.cpp).
int benchVision(int agents, int rounds, uint64_t seed, bool json);
int benchLlmCommand(int argc, char** argv); ///< crowdsim bench llm [...] (bench_llm.cpp)
int benchRecord(int argc, char** argv);     ///< crowdsim bench record [...] (bench_record.cpp)
/// crowdsim report RUN_DIR [--out FILE.html]: the run's HTML report (report.cpp).
int reportCommand(int argc, char** argv);

} // namespace crowd::app

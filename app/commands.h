// Subcommands of the crowdsim executable (DESIGN §13). Each returns the process exit code.
#pragma once

namespace crowd::app {

int runCommand(int argc, char** argv);      ///< crowdsim run SCENARIO [...]
int validateCommand(int argc, char** argv); ///< crowdsim validate SCENARIO
int benchCommand(int argc, char** argv);    ///< crowdsim bench steering [...]
int benchLlmCommand(int argc, char** argv); ///< crowdsim bench llm [...] (bench_llm.cpp)

} // namespace crowd::app

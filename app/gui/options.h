// The desktop app's command line (`crowdsim [gui] [SCENARIO] [...]`): what a session starts
// with. The LLM flags are those of `crowdsim run` (app/llm_cli.h).
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "sim/minds/rule_phrases.h"

#include "app/llm_cli.h"

namespace crowd::app {

struct GuiOptions {
    std::string scenario;
    std::string smokePng;      ///< Scripted run: screenshot path.
    int64_t smokeFrames = 200; ///< Scripted run: frames before the screenshot.
    int smokeAgent = -1;       ///< Agent id to select at start (smoke run: -1 selects the first mobile one).
    double quitAfter = 0;      ///< Scripted run: seconds of UI after which to quit (0: never).
    int width = 1600, height = 900;  ///< The window [window units].
    bool sizeGiven = false;          ///< --size was given; else the window opens at its size of the last exit.
    double speed = 1.0;
    bool paused = false;
    std::string script;         ///< UI script to play (GUI tests).
    std::string brain = "rule"; ///< The mind at start: rule, none, llm or replay:RUN_DIR.
    /// --rule-phrases: the rule brain's phrase table (null: the built-in one).
    std::shared_ptr<const sim::RulePhrases> rulePhrases;
    std::string show;           ///< The overlays shown at start, comma-separated ("none"; empty: the defaults).
    int renderScale = 0;        ///< 3D view resolution [% of the window, 25..100]; 0: adapts to keep 30 FPS.
    bool realtime = false;      ///< --schedule realtime: decisions land when they arrive, the run never waits.
    LlmOptions llm;             ///< The LLM flags, as crowdsim run takes them (on top of the environment).
    /// --out: the session's run folder (default out/gui-<scene>-<date-time>); it holds the
    /// run's files, its interventions and the minds' records (mind-N/).
    std::string out;
    /// --play RUN_DIR: open this recorded run for playback at start (File > Open run...).
    std::string play;
};

/// out/gui-<scene file name>-<YYYYmmdd-HHMMSS>: a new folder per session.
std::string defaultRunFolder(const std::string& scenarioPath);

/// Reads the app's flags into `out` (the scenario defaults to the club fair); on a bad flag
/// prints it with the usage and returns false (the exit status is then 2).
bool parseGuiOptions(int argc, char** argv, GuiOptions* out);
/// crowdsim gui --help.
const CommandHelp& guiHelp();

} // namespace crowd::app

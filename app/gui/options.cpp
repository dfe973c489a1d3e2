#include "app/gui/options.h"

#include <ctime>
#include <filesystem>

#include <cstdio>
#include <filesystem>

#include "app/args.h"
#include "app/cli_help.h"
#include "app/llm_cli.h"
#include "app/data_dir.h"

namespace crowd::app {

namespace {

std::string defaultScenario() {
    const std::filesystem::path here = "scenarios/club_fair.json";
    if (std::filesystem::exists(here)) return here.string();
    return dataPath("scenarios/club_fair.json"); // installed beside the binary, else the source tree
}

} // namespace

const CommandHelp& guiHelp() {
    static const CommandHelp help{
        "gui",
        {"[gui] [SCENARIO] [options]"},
        "Opens the desktop app on a scene (default scenarios/club_fair.json) with its simulation running;\n"
        "without a display it runs the scene headless, like crowdsim run SCENARIO --frames 6000.",
        {{nullptr,
          {{"--size WxH", "window size (320x240 .. 8192x8192; default: its size when the app last closed, else 1600x900)"},
           {"--paused", "start paused"},
           {"--brain rule|none|llm|replay:RUN_DIR", "the agents' minds (default rule)"},
           {"--schedule lockstep|realtime", "wait for every answer at its tick, or walk on while requests are in flight"},
           {"--select ID", "select agent ID at start"},
           {"--show OVERLAYS", "the overlays shown at start, comma-separated, or none"},
           {"--render-scale PERCENT", "fix the 3D view's resolution (25..100) instead of adapting it"},
           {"--rule-phrases FILE", "the rule brain's words (default prompts/rule_phrases.json)"},
           {"--out RUN_DIR", "the live run's folder (default out/gui-<scene>-<date>-<time>, new at each start)"},
           {"--play RUN_DIR", "play back a finished run folder"},
           {"--quit-after SECONDS", "end the session after this long and print its frame times"},
           {"--smoke PNG", "run to --frames N as fast as possible, save the window as PNG and exit"},
           {"--frames N", "the frame --smoke runs to"},
           {"--script FILE", "play user actions through the UI (see app/ui_script.h)"}}},
         {"LLM brain (--brain llm; $OPENAI_BASE_URL, $OPENAI_API_KEY, $CROWD_LLM_MODEL)", llmHelp()}},
        nullptr};
    return help;
}

bool parseGuiOptions(int argc, char** argv, GuiOptions* out) {
    Args args(argc, argv);
    GuiOptions& o = *out;
    while (args.ok() && !args.done()) {
        if (args.flag("--smoke")) o.smokePng = args.value("--smoke");
        else if (args.flag("--frames")) o.smokeFrames = args.integer("--frames", 1, 100000000);
        else if (args.flag("--select")) o.smokeAgent = int(args.integer("--select", 0, 1 << 30));
        else if (args.flag("--quit-after")) o.quitAfter = double(args.integer("--quit-after", 1, 86400));
        else if (args.flag("--size")) {
            const std::string v = args.value("--size");
            o.sizeGiven = true;
            if (std::sscanf(v.c_str(), "%dx%d", &o.width, &o.height) != 2 || o.width < 320 || o.height < 240 ||
                o.width > 8192 || o.height > 8192)
                args.fail("--size expects WxH (320x240 .. 8192x8192), got '" + v + "'");
        } else if (args.flag("--paused")) o.paused = true;
        else if (args.flag("--show")) o.show = args.value("--show");
        else if (args.flag("--script")) o.script = args.value("--script");
        else if (args.flag("--render-scale")) o.renderScale = int(args.integer("--render-scale", 25, 100));
        else if (args.flag("--schedule")) o.realtime = args.choice("--schedule", {"lockstep", "realtime"}) == "realtime";
        else if (args.flag("--brain")) {
            o.brain = args.value("--brain");
            if (o.brain != "rule" && o.brain != "none" && o.brain != "llm" && o.brain.rfind("replay:", 0) != 0)
                args.fail("--brain expects rule, none, llm or replay:RUN_DIR, got '" + o.brain + "'");
        }
        else if (args.flag("--play")) o.play = args.value("--play");
        else if (args.flag("--out")) {
            o.out = args.value("--out");
            if (args.ok() && o.out.empty()) args.fail("--out needs a folder name");
        }
        else if (args.flag("--rule-phrases")) {
            sim::RulePhrasesLoad words = sim::loadRulePhrases(args.value("--rule-phrases"));
            if (!words.phrases) args.fail("--rule-phrases: " + words.error);
            o.rulePhrases = std::move(words.phrases);
        }
        else if (o.llm.parse(args)) {}
        else if (args.peek().rfind("--", 0) == 0) args.fail("unknown option " + args.peek());
        else if (o.scenario.empty()) o.scenario = args.next();
        else args.fail("unexpected argument " + args.peek());
    }
    if (!args.ok()) {
        usageError(guiHelp(), args.error());
        return false;
    }
    // A run opened for playback brings its scene: the live run behind it is on the same one.
    if (o.scenario.empty() && !o.play.empty()) o.scenario = (std::filesystem::path(o.play) / "scenario.json").string();
    if (o.scenario.empty()) o.scenario = defaultScenario();
    if (o.out.empty()) o.out = defaultRunFolder(o.scenario);
    return true;
}

std::string defaultRunFolder(const std::string& scenarioPath) {
    char stamp[32];
    const std::time_t now = std::time(nullptr);
    std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", std::localtime(&now));
    const std::string base =
        (std::filesystem::path("out") / ("gui-" + std::filesystem::path(scenarioPath).stem().string() + "-" + stamp)).string();
    // New each time, also for two starts within a second: a run folder is never reused.
    std::string folder = base;
    std::error_code ec;
    for (int k = 2; std::filesystem::exists(folder, ec); ++k) folder = base + "-" + std::to_string(k);
    return folder;
}

} // namespace crowd::app

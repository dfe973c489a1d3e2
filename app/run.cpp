// crowdsim run / validate: headless runs that write the output files of DESIGN §13.
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <thread>
#include <vector>
#include <string>
#include <algorithm>

#include <unistd.h>

#include <nlohmann/json.hpp>

#include "app/args.h"
#include "app/cli_help.h"
#include "app/commands.h"
#include "app/run_files.h"
#include "app/run_summary.h"
#include "app/scenario_set.h"
#include "app/run_render.h"
#include "app/llm_cli.h"
#include "llm/llm_brain.h"
#include "llm/probe.h"
#include "sim/minds/rule_brain.h"
#include "sim/world/world.h"

namespace crowd::app {

namespace fs = std::filesystem;
using namespace crowd::sim;

namespace {

std::atomic<bool> gInterrupted{false};
std::atomic<int> gSignal{0};
// SIGINT, SIGTERM and SIGHUP all end the run the same way: the frame in progress is not
// written, the files are closed and summary.json says interrupted.
extern "C" void onSignal(int sig) {
    gSignal.store(sig);
    gInterrupted.store(true);
}

int printLoadErrors(const ScenarioLoad& load) {
    for (const ScenarioError& e : load.errors) std::fprintf(stderr, "%s\n", e.text().c_str());
    std::fprintf(stderr, "%zu error%s\n", load.errors.size(), load.errors.size() == 1 ? "" : "s");
    return 1;
}

/// Terminal progress bar on stderr, redrawn at most 10 times a second.
class Progress {
public:
    explicit Progress(bool enabled) : mEnabled(enabled && isatty(STDERR_FILENO)) {}
    void update(int64_t frame, int64_t total) {
        if (!mEnabled) return;
        const auto now = std::chrono::steady_clock::now();
        if (frame != total && now - mLast < std::chrono::milliseconds(100)) return;
        mLast = now;
        const int width = 40;
        const int filled = total > 0 ? int(width * frame / total) : width;
        std::fprintf(stderr, "\r[%.*s%*s] %3d%% frame %lld/%lld", filled,
                     "########################################", width - filled, "",
                     total > 0 ? int(100 * frame / total) : 100, (long long)frame,
                     (long long)total);
        std::fflush(stderr);
    }
    void finish() {
        if (mEnabled) std::fprintf(stderr, "\n");
    }

private:
    bool mEnabled;
    std::chrono::steady_clock::time_point mLast{};
};

// The JSON pointer of what a start issue is about, in the scenario file `doc`: an agent's
// entry in "agents", else the spawn group or source it was expanded from (the one with the
// largest first_id at or below its id); a goal's entry in "environment/locations".
std::string issuePointer(const nlohmann::json& doc, const Scenario& sc, const World::StartIssue& issue) {
    if (!doc.is_object()) return "";
    if (issue.location >= 0 && size_t(issue.location) < sc.locations.size()) {
        const auto env = doc.find("environment");
        if (env != doc.end() && env->is_object() && env->contains("locations") && (*env)["locations"].is_array()) {
            const auto& locs = (*env)["locations"];
            for (size_t k = 0; k < locs.size(); ++k)
                if (locs[k].is_object() && locs[k].value("name", "") == sc.locations[size_t(issue.location)].name)
                    return "/environment/locations/" + std::to_string(k);
        }
    }
    if (issue.agent < 0 || size_t(issue.agent) >= sc.agents.size()) return "";
    const int id = sc.agents[size_t(issue.agent)].id;
    if (doc.contains("agents") && doc["agents"].is_array())
        for (size_t k = 0; k < doc["agents"].size(); ++k)
            if (doc["agents"][k].is_object() && doc["agents"][k].value("id", -1) == id) return "/agents/" + std::to_string(k);
    std::string best;
    long long bestFirst = -1;
    for (const char* key : {"spawn_groups", "sources"}) {
        if (!doc.contains(key) || !doc[key].is_array()) continue;
        for (size_t k = 0; k < doc[key].size(); ++k) {
            const auto& g = doc[key][k];
            const long long first = g.is_object() ? g.value("first_id", -1LL) : -1;
            if (first >= 0 && first <= id && first > bestFirst) bestFirst = first, best = std::string("/") + key + "/" + std::to_string(k);
        }
    }
    return best;
}

// The scenario file as JSON, for issuePointer (null when it cannot be read).
nlohmann::json readScenarioJson(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return nlohmann::json::parse(in, nullptr, false);
}

// Prints the world's start issues as "FILE: POINTER: warning: TEXT" (prefixed by `who`).
void printStartIssues(const char* who, const std::string& path, const World& world) {
    if (world.startIssues().empty()) return;
    const nlohmann::json doc = readScenarioJson(path);
    for (const World::StartIssue& i : world.startIssues()) {
        const std::string pointer = issuePointer(doc, world.scenario(), i);
        std::fprintf(stderr, "%s%s: %s%swarning: %s\n", who, path.c_str(), pointer.c_str(), pointer.empty() ? "" : ": ",
                     i.text.c_str());
    }
}

const CommandHelp& runHelp() {
    static const CommandHelp help{
        "run",
        {"run SCENARIO [options]"},
        "Runs a scenario headless and writes scenario.json, trajectories.csv, metrics.csv, events.jsonl\n"
        "and summary.json into a run folder.",
        {{nullptr,
          {{"--frames N", "simulate N frames (default 3000)"},
           {"--seed S", "the scenario's seed instead of its parameters.seed"},
           {"--out DIR", "the run folder (default out/<scenario file name>); a new or empty one"},
           {"--force", "replace the previous run in the --out folder"},
           {"--threads T", "steering threads (1..64, default: all cores; results do not depend on it)"},
           {"--every N", "a trajectory row every N frames"},
           {"--brain rule|none|llm|replay:RUN_DIR", "the agents' minds (default rule: the embedded rule brain)"},
           {"--schedule lockstep|realtime", "wait for every answer at its tick, or go on and apply answers late"},
           {"--speed X|max", "realtime: pace at X times the scene's fps, or as fast as possible"},
           {"--drain SECONDS", "realtime: how long to wait for answers still in flight at the end (default 10)"},
           {"--rule-phrases FILE", "the rule brain's words (default prompts/rule_phrases.json)"},
           {"--set KEY=VALUE", "set a scenario field by JSON pointer or dotted path, e.g. parameters.seed=4"},
           {"--ablate dialogs", "no dialog groups form: the minds decide alone"},
           {"--quiet", "no progress bar"}}},
         {"rendering", RenderFlags::help()},
         {"LLM brain (--brain llm; $OPENAI_BASE_URL, $OPENAI_API_KEY, $CROWD_LLM_MODEL)", llmHelp()}},
        "Exit status: 0 done, 1 a bad scenario or a failure while running (named), 2 a bad command line or\n"
        "output folder, 128+N ended by signal N (SIGINT, SIGTERM, SIGHUP: with a summary marked interrupted)."};
    return help;
}

const CommandHelp& validateHelp() {
    static const CommandHelp help{
        "validate",
        {"validate SCENARIO"},
        "Loads a scenario and starts its world exactly as run does (the navmesh, reachability): prints every\n"
        "error and warning with its JSON pointer; exit 0 when run would start it, 1 when not.",
        {},
        nullptr};
    return help;
}

} // namespace

int validateCommand(int argc, char** argv) {
    if (helpAsked(argc, argv)) return printHelp(validateHelp());
    if (argc != 1) return usageError(validateHelp(), argc == 0 ? "missing SCENARIO" : "expects one SCENARIO");
    ScenarioLoad load = loadScenarioFile(argv[0]);
    if (!load.ok) return printLoadErrors(load);
    // The start run makes (World::create: the navmesh and the start issues), so validate says
    // yes exactly when run starts.
    auto sc = std::make_shared<const Scenario>(std::move(load.scenario));
    std::string error;
    const auto world = World::create(sc, &error, {});
    if (!world) {
        // World::create names the file already ("FILE: navmesh: ...").
        const std::string prefix = std::string(argv[0]) + ": ";
        if (error.rfind(prefix, 0) == 0) error.erase(0, prefix.size());
        std::fprintf(stderr, "%s: /environment: %s\n1 error\n", argv[0], error.c_str());
        return 1;
    }
    printStartIssues("", argv[0], *world);
    const size_t warnings = world->startIssues().size();
    std::string tail;
    if (warnings) tail.append(", ").append(std::to_string(warnings)).append(warnings == 1 ? " warning" : " warnings");
    std::printf("%s: ok (%zu agents, %zu locations, %zu walls, %zu obstacles; navmesh %d polygons)%s\n", argv[0],
                sc->agents.size(), sc->locations.size(), sc->walls.size(), sc->obstacles.size(),
                world->navMesh().info().polygons, tail.c_str());
    return 0;
}

int runCommand(int argc, char** argv) {
    if (helpAsked(argc, argv)) return printHelp(runHelp());
    Args args(argc, argv);
    std::string scenarioPath, outDir;
    int64_t frames = 3000, seed = -1, every = 1;
    // All cores by default: a run's results are the same at any thread count (tested).
    int threads = int(std::clamp<long>(sysconf(_SC_NPROCESSORS_ONLN), 1, 64));
    bool quiet = false, force = false, outGiven = false;
    std::string brainName = "rule", scheduleName = "lockstep";
    double speed = 1;       // realtime: simulated seconds per wall second; 0: as fast as possible
    double drainSeconds = 10;
    RenderFlags renderFlags;
    LlmOptions llmOptions;
    std::shared_ptr<const RulePhrases> ruleWords; // --rule-phrases; null: built in
    std::vector<std::string> sets; // --set KEY=VALUE, in order
    std::string ablate;            // --ablate dialogs: no dialog groups form (minds decide alone)
    while (args.ok() && !args.done()) {
        if (renderFlags.parse(args)) continue;
        if (args.flag("--frames")) frames = args.integer("--frames", 1, 100000000);
        else if (args.flag("--seed")) seed = args.integer("--seed", 0, INT64_MAX);
        else if (args.flag("--out")) {
            outDir = args.value("--out"), outGiven = true;
            if (args.ok() && outDir.empty()) args.fail("--out needs a folder name");
        } else if (args.flag("--force")) force = true;
        else if (args.flag("--threads")) threads = int(args.integer("--threads", 1, 64));
        else if (args.flag("--every")) every = args.integer("--every", 1, 1000000);
        else if (args.flag("--quiet")) quiet = true;
        else if (args.flag("--brain")) brainName = args.value("--brain");
        else if (args.flag("--schedule")) scheduleName = args.choice("--schedule", {"lockstep", "realtime"});
        else if (args.flag("--speed")) {
            const std::string v = args.value("--speed");
            char* end = nullptr;
            speed = v == "max" ? 0 : std::strtod(v.c_str(), &end);
            if (v != "max" && (end == v.c_str() || *end || !(speed >= 0.01 && speed <= 1000)))
                args.fail("--speed expects a factor in 0.01..1000 or max, got '" + v + "'");
        } else if (args.flag("--drain")) drainSeconds = double(args.integer("--drain", 0, 3600));
        else if (args.flag("--set")) sets.push_back(args.value("--set"));
        else if (args.flag("--ablate")) ablate = args.choice("--ablate", {"dialogs"});
        else if (args.flag("--rule-phrases")) {
            RulePhrasesLoad load = loadRulePhrases(args.value("--rule-phrases"));
            if (!load.phrases) args.fail("--rule-phrases: " + load.error);
            ruleWords = std::move(load.phrases);
        }
        else if (llmOptions.parse(args)) {}
        else if (args.peek().rfind("--", 0) == 0) args.fail("unknown option " + args.peek());
        else if (scenarioPath.empty()) scenarioPath = args.next();
        else args.fail("unexpected argument " + args.peek());
    }
    if (args.ok() && scenarioPath.empty()) args.fail("missing SCENARIO");
    const bool replay = brainName.rfind("replay:", 0) == 0 && brainName.size() > 7;
    if (args.ok() && brainName != "rule" && brainName != "none" && brainName != "llm" && !replay)
        args.fail("--brain expects rule, none, llm or replay:RUN_DIR, got '" + brainName + "'");
    if (!args.ok()) return usageError(runHelp(), args.error());

    ScenarioLoad load;
    if (sets.empty()) {
        load = loadScenarioFile(scenarioPath, seed);
    } else {
        // The overrides go into the file's JSON; the result is validated as the file would be.
        std::ifstream in(scenarioPath, std::ios::binary);
        nlohmann::ordered_json doc = in ? nlohmann::ordered_json::parse(in, nullptr, false) : nlohmann::ordered_json();
        if (!in || doc.is_discarded()) {
            std::fprintf(stderr, "crowdsim run: %s: %s\n", scenarioPath.c_str(), in ? "not valid JSON" : "cannot open");
            return 1;
        }
        std::string error;
        if (!applySets(doc, sets, &error)) {
            std::fprintf(stderr, "crowdsim run: %s\n", error.c_str());
            return 2;
        }
        load = loadScenarioText(doc.dump(), scenarioPath, seed);
    }
    if (!load.ok) return printLoadErrors(load);
    auto scenario = std::make_shared<const Scenario>(std::move(load.scenario));
    const Scenario& sc = *scenario;

    std::string error;
    // Before the run folder is made: a refused flag leaves no files behind.
    if (!renderFlags.check(sc, &error)) {
        std::fprintf(stderr, "crowdsim run: %s\n", error.c_str());
        return 2;
    }
    if (!outGiven) outDir = (fs::path("out") / fs::path(scenarioPath).stem()).string();
    // Every setting is checked before the run folder is touched: a run that cannot start
    // leaves the previous run in it as it was.
    if (!checkOutputFolder(outDir, force, &error)) {
        std::fprintf(stderr, "crowdsim run: %s\n", error.c_str());
        return 2;
    }
    std::error_code ec;
    if (replay && fs::exists(outDir, ec) &&
        fs::weakly_canonical(brainName.substr(7), ec) == fs::weakly_canonical(outDir, ec)) {
        std::fprintf(stderr, "crowdsim run: --out must not be the folder replayed (%s)\n", outDir.c_str());
        return 2;
    }
    const fs::path dir(outDir);

    const auto wallStart = std::chrono::steady_clock::now();
    WorldOptions options;
    options.threads = threads;
    options.schedule = scheduleName == "realtime" ? Schedule::Realtime : Schedule::Lockstep;
    options.dialogs = ablate != "dialogs";
    auto world = World::create(scenario, &error, options);
    if (!world) {
        std::fprintf(stderr, "crowdsim run: %s\n", error.c_str());
        return 1;
    }
    printStartIssues("crowdsim run: ", scenarioPath, *world);
    if (brainName == "rule") world->setBrain(std::make_unique<RuleBrain>(sc.params.seed, ruleWords));
    llm::LlmBrain* llmBrain = nullptr;
    llm::ReplayBrain* replayBrain = nullptr;
    if (brainName == "llm" || replay) {
        // The scene may name its model; the command line and the environment come first.
        llm::LlmConfig& c = llmOptions.config;
        if (c.dialogModel.empty()) c.dialogModel = sc.params.llmModel;
        if (c.movementModel.empty()) c.movementModel = sc.params.llmModel;
        if (!llmOptions.finish(&error)) {
            std::fprintf(stderr, "crowdsim run: %s\n", error.c_str());
            return 2;
        }
    }
    if (brainName == "llm") {
        // Its record starts once the run folder is made, after every check.
        auto b = llm::LlmBrain::create(llmOptions.config, "", &error, scheduleName);
        if (!b) {
            std::fprintf(stderr, "crowdsim run: the LLM brain cannot start:\n%s\n", error.c_str());
            return 2;
        }
        if (llmOptions.probe) {
            const llm::ProbeReport rep = llm::probeServers(llmOptions.config);
            for (const std::string& w : rep.warnings) std::fprintf(stderr, "crowdsim run: warning: %s\n", w.c_str());
            if (!rep.ok) {
                std::fprintf(stderr, "crowdsim run: %s\n(--no-probe skips this check)\n", rep.error.c_str());
                return 2;
            }
        }
        llmBrain = b.get();
        world->setBrain(std::move(b));
    } else if (replay) {
        auto b = llm::ReplayBrain::create(brainName.substr(7), llmOptions.config.promptDir, &error);
        if (!b) {
            std::fprintf(stderr, "crowdsim run: cannot replay: %s\n", error.c_str());
            return 2;
        }
        // A realtime record holds answers back to the frames they landed at; in lockstep the
        // first tick would wait for them forever (and the other way round nothing matches).
        if (!b->recordedSchedule().empty() && b->recordedSchedule() != scheduleName) {
            std::fprintf(stderr, "crowdsim run: cannot replay: %s was recorded with --schedule %s; replay it with --schedule %s\n",
                         brainName.substr(7).c_str(), b->recordedSchedule().c_str(), b->recordedSchedule().c_str());
            return 2;
        }
        replayBrain = b.get();
        world->setBrain(std::move(b));
    }
    if (!prepareOutputFolder(outDir, force, &error) || (llmBrain && !llmBrain->startRecord(outDir, scheduleName, &error))) {
        std::fprintf(stderr, "crowdsim run: %s\n", error.c_str());
        return 1;
    }
    RunFiles::Options fileOptions;
    fileOptions.every = every;
    std::unique_ptr<RunFiles> files = RunFiles::open(outDir, sc, fileOptions, &error);
    if (!files) {
        std::fprintf(stderr, "crowdsim run: %s\n", error.c_str());
        return 1;
    }
    std::unique_ptr<RunRendering> rendering;
    // A vision-capable model (--llm-vision on) gets each deciding agent's rendered view, so
    // it turns the rendered perception (--vision) on.
    if (brainName == "llm" && llmOptions.config.vision) {
        renderFlags.vision = renderFlags.images = true;
        // The views a model gets are the model's size (--llm-image-size, default 512x384),
        // unless --view-size asked for another.
        if (!renderFlags.viewSizeSet)
            renderFlags.viewWidth = llmOptions.config.imageWidth, renderFlags.viewHeight = llmOptions.config.imageHeight;
    }
    if (renderFlags.any() && !(rendering = RunRendering::create(renderFlags, sc, *world, outDir, &error))) {
        std::fprintf(stderr, "crowdsim run: %s\n", error.c_str());
        return 1;
    }
    const double dt = 1.0 / sc.params.fps;
    std::vector<sim::WorldEvent> logLines;
    auto writeFrame = [&] {
        const bool rows = files->writeFrame(*world);
        logLines.clear();
        world->drainLog(logLines);
        return files->writeEvents(logLines) && rows;
    };

    gInterrupted = false;
    gSignal = 0;
    auto previousInt = std::signal(SIGINT, onSignal);
    auto previousTerm = std::signal(SIGTERM, onSignal);
    auto previousHup = std::signal(SIGHUP, onSignal);
    // Ctrl-C ends a lockstep wait for answers at once; the half-done frame is not written.
    world->setAbortFlag(&gInterrupted);
    const bool realtime = options.schedule == Schedule::Realtime;
    const bool paced = realtime && speed > 0;
    if (realtime && !paced && brainName == "llm")
        std::fprintf(stderr, "crowdsim run: warning: --speed max runs frames as fast as possible: answers arrive "
                             "many frames after they were asked for, or never (cancelled at the end)\n");
    Progress progress(!quiet);
    bool filesOk = writeFrame();
    bool renderOk = !rendering || rendering->afterFrame(sc, world->state(), &error);
    int64_t done = 0;
    using Clock = std::chrono::steady_clock;
    const Clock::time_point paceStart = Clock::now();
    const double frameWall = paced ? dt / speed : 0;
    std::vector<double> frameMs; // compute time of each frame: step, outputs, rendering
    frameMs.reserve(size_t(std::min<int64_t>(frames, 1000000)));
    for (; done < frames && !gInterrupted.load() && renderOk && filesOk; ++done) {
        if (paced) {
            // Frame n starts at n x dt / speed of wall time; a late frame starts at once
            // (the sim falls behind rather than skipping).
            const auto due = paceStart + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(double(done) * frameWall));
            while (!gInterrupted.load() && Clock::now() < due)
                std::this_thread::sleep_for(std::min<Clock::duration>(due - Clock::now(), std::chrono::milliseconds(50)));
            if (gInterrupted.load()) break;
        }
        const Clock::time_point t0 = Clock::now();
        world->step();
        if (world->awaitingAnswers()) break; // interrupted inside a lockstep wait
        filesOk = writeFrame();
        renderOk = !rendering || rendering->afterFrame(sc, world->state(), &error);
        frameMs.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
        progress.update(done + 1, frames);
    }
    progress.finish();
    // Requests in flight at the end: wait for their replies so the record holds them.
    if (realtime && llmBrain && !gInterrupted.load()) llmBrain->drain(drainSeconds, &gInterrupted);
    std::signal(SIGINT, previousInt);
    std::signal(SIGTERM, previousTerm);
    std::signal(SIGHUP, previousHup);
    const double wallSeconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wallStart).count();

    const SimState& s = world->state();
    int arrived = 0;
    for (size_t i = 0; i < s.size(); ++i) arrived += s.active[i] && s.arrived[i];
    nlohmann::ordered_json summary;
    summary["scenario"] = sc.name;
    summary["scenario_file"] = scenarioPath;
    if (!sets.empty()) summary["set"] = sets;
    if (!ablate.empty()) summary["ablate"] = ablate;
    summary["seed"] = sc.params.seed;
    summary["agents"] = sc.agents.size();
    summary["frames"] = s.frame;
    summary["frames_requested"] = frames;
    summary["interrupted"] = gInterrupted.load();
    summary["simulated_seconds"] = double(s.frame) * dt;
    summary["wall_seconds"] = wallSeconds;
    summary["threads"] = threads;
    summary["mean_speed_mps"] = files->meanSpeed();
    summary["brain"] = brainName;
    summary["schedule"] = scheduleName;
    {
        std::vector<double> sorted = frameMs;
        std::sort(sorted.begin(), sorted.end());
        auto pct = [&](double q) { return sorted.empty() ? 0.0 : sorted[std::min(sorted.size() - 1, size_t(q * double(sorted.size())))]; };
        summary["speed"] = realtime ? (paced ? nlohmann::ordered_json(speed) : nlohmann::ordered_json("max")) : nlohmann::ordered_json(nullptr);
        summary["frame_ms"] = {{"p50", pct(0.5)}, {"p99", pct(0.99)}, {"max", sorted.empty() ? 0.0 : sorted.back()}};
    }
    if (llmBrain || replayBrain) {
        summary["llm"] = llmBrain ? llmBrain->stats().toJson() : replayBrain->stats().toJson();
        if (llmBrain) summary["llm"]["cancelled_at_end"] = llmBrain->inFlight();
        if (replayBrain && !replayBrain->firstMismatch().empty())
            std::fprintf(stderr, "crowdsim run: warning: replayed requests differ from the record (prompts or scenario "
                                 "changed?); first: %s\n", replayBrain->firstMismatch().c_str());
        // The brain goes first: it writes the exchanges still in flight to llm.jsonl.
        world->setBrain(nullptr);
    }
    addWorldFigures(summary, *world);
    if (rendering && !rendering->finish(summary, &error)) renderOk = false;
    // summary.json last and atomically, only when every file was written and closed: its
    // presence means the other files are complete, so a run whose files or video failed (a
    // full disk) has none, and says which file and why.
    const bool closed = files->close();
    if (!closed) std::fprintf(stderr, "crowdsim run: %s\n", files->error().c_str());
    if (!renderOk) std::fprintf(stderr, "crowdsim run: %s\n", error.c_str());
    if (!closed || !renderOk) {
        // Empty files (a stream the full disk never let a byte into) go: what stays is what
        // was written, with no summary.json to claim it complete.
        for (const auto& e : fs::directory_iterator(dir, ec))
            if (e.is_regular_file(ec) && e.file_size(ec) == 0) fs::remove(e.path(), ec);
        std::fprintf(stderr, "crowdsim run: no summary.json: %s is incomplete\n", outDir.c_str());
        return 1;
    }
    if (!writeSummary(outDir, summary, &error)) {
        std::fprintf(stderr, "crowdsim run: %s\n", error.c_str());
        return 1;
    }
    std::printf("%s: %lld frames (%.1f s simulated) in %.2f s%s; %zu agents, %d arrived, "
                "%lld exited, %d stuck, %lld overlaps > 5 cm\n",
                sc.name.c_str(), (long long)s.frame, double(s.frame) * dt, wallSeconds,
                gInterrupted.load() ? " (interrupted)" : "", sc.agents.size(), arrived,
                (long long)s.counters.exited, world->stuckNow(),
                (long long)s.counters.overlapEvents);
    std::printf("output: %s/ (scenario.json, trajectories.csv, metrics.csv, events.jsonl, summary.json%s)\n",
                fs::absolute(dir).lexically_normal().string().c_str(),
                rendering ? rendering->outputs().c_str() : "");
    // Interrupted: the shell's convention, 128 + the signal (130 Ctrl-C, 143 SIGTERM, 129 SIGHUP).
    return gInterrupted.load() ? 128 + (gSignal.load() ? gSignal.load() : SIGINT) : 0;
}

} // namespace crowd::app

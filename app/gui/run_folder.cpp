#include "app/gui/run_folder.h"

#include <ctime>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "app/run_files.h"
#include "app/run_summary.h"

namespace crowd::app {

namespace fs = std::filesystem;
using namespace crowd::sim;

RunFolder::RunFolder(std::string folder, std::string scenarioFile, std::string brain, Schedule schedule, int threads)
    : mFolder(std::move(folder)), mScenarioFile(std::move(scenarioFile)), mBrain(std::move(brain)), mSchedule(schedule),
      mThreads(threads) {}

RunFolder::~RunFolder() = default;

void RunFolder::fail(const std::string& what) {
    if (mError.empty()) mError = what;
}

void RunFolder::worldBuilt(const World& world) {
    ++mWorlds;
    if (mFiles) { // a reset, load or schedule switch: the new world's frames follow, from 0
        if (!mFiles->writeFrame(world)) fail(mFiles->error());
        return;
    }
    std::string error;
    mFiles = RunFiles::open(mFolder, world.scenario(), RunFiles::Options{}, &error);
    if (!mFiles) return fail(error);
    // How the run started: what replay needs besides the scenario and the interventions.
    nlohmann::ordered_json start;
    start["scenario_file"] = mScenarioFile;
    start["seed"] = world.scenario().params.seed;
    start["brain"] = mBrain;
    start["schedule"] = mSchedule == Schedule::Realtime ? "realtime" : "lockstep";
    start["threads"] = mThreads;
    if (!mContinuedFrom.empty()) start["continued_from"] = {{"folder", mContinuedFrom}, {"frame", mContinuedAt}};
    char stamp[32];
    const std::time_t now = std::time(nullptr);
    std::strftime(stamp, sizeof stamp, "%Y-%m-%dT%H:%M:%S", std::localtime(&now));
    start["started"] = stamp;
    {
        std::ofstream out(fs::path(mFolder) / "run.json");
        out << start.dump(2) << "\n";
        if (!out) fail("failed writing " + (fs::path(mFolder) / "run.json").string());
    }
    mInterventions.open(fs::path(mFolder) / "interventions.jsonl");
    if (!mInterventions) fail("cannot write " + (fs::path(mFolder) / "interventions.jsonl").string());
    if (!mFiles->writeFrame(world)) fail(mFiles->error());
}

std::string RunFolder::writeScenarioVersion(const Scenario& sc) {
    const std::string name = "scenario-" + std::to_string(++mVersions) + ".json";
    std::string error;
    if (!writeScenarioCopy(sc, (fs::path(mFolder) / name).string(), &error)) fail(error);
    return name;
}

void RunFolder::intervened(int64_t frame, const Intervention& i, const Scenario& current) {
    if (!mFiles) return;
    const std::string file = i.scenario ? writeScenarioVersion(*i.scenario) : std::string();
    mInterventions << interventionJsonLine(frame, i, current, file) << '\n';
    mInterventions.flush(); // a crash loses no intervention that took effect
    if (!mInterventions) fail("failed writing " + (fs::path(mFolder) / "interventions.jsonl").string());
    ++mCount;
    if (i.kind == Intervention::Kind::Brain) mBrain = i.text;
    if (i.kind == Intervention::Kind::Schedule) mSchedule = i.schedule;
}

void RunFolder::frameDone(const World& world) {
    if (mFiles && !mFiles->writeFrame(world)) fail(mFiles->error());
}

void RunFolder::logged(const std::vector<WorldEvent>& events) {
    if (mFiles && !events.empty() && !mFiles->writeEvents(events)) fail(mFiles->error());
}

void RunFolder::runEnded(const World& world) {
    if (!mFiles) return;
    mInterventions.close();
    if (!mFiles->close()) fail(mFiles->error());
    const Scenario& sc = world.scenario();
    nlohmann::ordered_json summary;
    summary["scenario"] = sc.name;
    summary["scenario_file"] = mScenarioFile;
    summary["seed"] = sc.params.seed;
    summary["agents"] = sc.agents.size();
    summary["frames"] = world.state().frame;
    summary["simulated_seconds"] = double(world.state().frame) / sc.params.fps;
    summary["worlds"] = mWorlds;
    summary["interventions"] = mCount;
    summary["brain"] = mBrain;
    summary["schedule"] = mSchedule == Schedule::Realtime ? "realtime" : "lockstep";
    summary["threads"] = mThreads;
    summary["mean_speed_mps"] = mFiles->meanSpeed();
    summary["ended"] = "the app closed at frame " + std::to_string(world.state().frame) +
                       (mWorlds > 1 ? " of world " + std::to_string(mWorlds) : std::string());
    summary["interrupted"] = false;
    addWorldFigures(summary, world);
    // Written last, and only when every other file is whole: its presence says so.
    if (!mError.empty()) return;
    std::string error;
    if (!writeSummary(mFolder, summary, &error)) fail(error);
}

} // namespace crowd::app

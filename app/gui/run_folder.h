// The desktop app's run folder (DESIGN §13): everything a run in the app did, in the files
// `crowdsim run` writes (scenario.json, trajectories.csv, metrics.csv, events.jsonl,
// summary.json; the minds' records in mind-N/), plus run.json (how it started) and
// interventions.jsonl (every command that changed it, with its frame, and each edited
// scenario version as scenario-N.json), so `crowdsim replay` can simulate it again.
// It is the runner's recorder: every call but the constructor comes from the sim thread,
// then runEnded from the thread that destroys the runner.
#pragma once

#include <cstdint>
#include <fstream>
#include <memory>
#include <string>

#include "sim/world/runner.h"

namespace crowd::app {

class RunFiles;

class RunFolder final : public sim::RunRecorder {
public:
    /// `folder` is created on the first world; `brain` and `schedule` are the run's at start.
    RunFolder(std::string folder, std::string scenarioFile, std::string brain, sim::Schedule schedule, int threads);
    ~RunFolder() override;

    void worldBuilt(const sim::World& world) override;
    void intervened(int64_t frame, const sim::Intervention& i, const sim::Scenario& current) override;
    void frameDone(const sim::World& world) override;
    void logged(const std::vector<sim::WorldEvent>& events) override;
    void runEnded(const sim::World& world) override;

    /// This run continues the run in `folder` from its `frame` (the app's "Continue from
    /// here"): run.json says so, and replay simulates that run to that frame first. Call
    /// before the runner starts.
    void continuesFrom(std::string folder, int64_t frame) { mContinuedFrom = std::move(folder), mContinuedAt = frame; }
    const std::string& folder() const { return mFolder; }
    /// The first write error, naming the file; empty while all is well (any thread may ask
    /// after the run ended; during the run, only the sim thread).
    const std::string& error() const { return mError; }

private:
    void fail(const std::string& what);
    std::string writeScenarioVersion(const sim::Scenario& sc);

    std::string mFolder, mScenarioFile, mBrain, mError, mContinuedFrom;
    int64_t mContinuedAt = 0;
    sim::Schedule mSchedule;
    int mThreads;
    std::unique_ptr<RunFiles> mFiles;
    std::ofstream mInterventions;
    int mVersions = 0;      ///< scenario-N.json files written.
    int mWorlds = 0;        ///< Worlds built (1 + resets, loads, schedule switches).
    int64_t mCount = 0;     ///< Interventions recorded.
};

} // namespace crowd::app

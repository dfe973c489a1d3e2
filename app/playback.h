// Playback of a recorded run (issue: runs as data): a run folder — from `crowdsim run` or
// from the app — read back into the snapshots the app's panels and viewport show, for any
// frame, without simulating. What a snapshot holds comes from the files:
//  - positions, velocities and goals from trajectories.csv (frames without rows — `run
//    --every N` — show the latest recorded frame before them);
//  - steering weights, cohesion neighbours, state, summary, vision and reasoning from the
//    decisions in events.jsonl, knowledge from the scenario's knowers and the facts told in
//    dialogs, object poses and states, environment text and open locations from the fired
//    scenario events, each agent's latest dialog and a history rebuilt from the events it
//    took part in (dialogs, announcements it heard, object changes it noticed, its own
//    decisions);
//  - the metrics series from metrics.csv (the decision-tick rows, as the live run samples).
// Not recorded, so not shown: planned paths, arrival and stuck flags, position entries of
// the history. A folder whose run was reset holds several worlds, each starting at frame
// 0: playback shows the last one. Agents added by a mid-run edit are not in scenario.json
// and are left out.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "sim/world/snapshot.h"

namespace crowd::app {

class Playback {
public:
    /// Reads the folder (scenario.json, trajectories.csv; events.jsonl, metrics.csv, run.json
    /// or summary.json when present). Null with `error` naming the file, line and field.
    static std::unique_ptr<Playback> open(const std::string& folder, std::string* error);
    ~Playback();

    const std::string& folder() const { return mFolder; }
    /// The first and last recorded frames (the last world's, see above).
    int64_t firstFrame() const;
    int64_t lastFrame() const;
    int fps() const;
    /// What the run folder says of the mind and schedule ("rule", "lockstep"...).
    const std::string& brain() const { return mBrain; }
    /// The frame as the run showed it; `frame` is clamped to the recorded range. The same
    /// frame twice gives the same snapshot object.
    std::shared_ptr<const sim::Snapshot> at(int64_t frame);
    /// Frames of the recorded scenario events (markers on the timeline).
    const std::vector<int64_t>& eventFrames() const { return mEventFrames; }

private:
    Playback() = default;
    struct Row {
        int agent;    ///< Scenario agent index.
        int goal;     ///< Location index, -1 none.
        sim::Vec2 pos, vel;
    };
    struct Frame {
        int64_t frame;
        size_t begin, end; ///< Its rows in mRows.
    };
    bool readTrajectories(std::string* error);
    bool readEvents(std::string* error);
    bool readMetrics(std::string* error);

    std::string mFolder, mBrain = "rule";
    sim::Schedule mSchedule = sim::Schedule::Lockstep;
    std::shared_ptr<const sim::Scenario> mScenario;
    std::shared_ptr<const sim::Snapshot> mTemplate; ///< Frame 0 of a world built (not run) from the scenario.
    std::vector<Row> mRows;
    std::vector<Frame> mFrames;       ///< Ascending.
    std::vector<sim::WorldEvent> mEvents; ///< In logged order (frames ascending).
    std::vector<std::shared_ptr<const std::vector<sim::WorldEvent>>> mChunks; ///< mEvents in LogBook chunks.
    std::vector<int64_t> mEventFrames;
    std::vector<sim::MetricSample> mMetrics; ///< Decision-tick rows, ascending.
    std::shared_ptr<const sim::Snapshot> mLast; ///< The latest at() result.
};

} // namespace crowd::app

// Re-simulating a recorded run (DESIGN §13, `crowdsim replay`): its first scenario, seed,
// schedule and mind, and its interventions applied again at the frames they took effect,
// exactly as the runner applied them (world interventions at frame start; a reset, load or
// schedule switch builds a new world whose frames start at 0). In lockstep the result is
// the recorded run, bit for bit.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "sim/world/intervention.h"
#include "sim/world/world.h"

namespace crowd::sim {

struct RecordedRun {
    std::shared_ptr<const Scenario> scenario; ///< As the run started (its seed included).
    WorldOptions options;                     ///< Schedule and threads at the start.
    std::string brain = "rule";               ///< The mind at the start.
    std::string brainRecord;                  ///< Its record folder (LLM replay), or empty.
    /// In the order they were applied, each with the frame it took effect at.
    std::vector<std::pair<int64_t, Intervention>> interventions;
    int64_t endFrame = 0;                     ///< The frame the last world reached.
    /// A run continued from another's frame ("Continue from here" in the app): that run's
    /// folder and frame; its first world is that run's world at that frame. Empty: none.
    std::string continuedFrom;
    int64_t continuedAt = 0;
};

/// The record up to `frame` of its last world: every intervention up to and including the
/// last rebuild (reset, load, schedule switch), then those at or before `frame`, which
/// becomes its end.
RecordedRun truncatedRun(const RecordedRun& run, int64_t frame);

/// Makes a mind by name ("rule", "none", "llm", "replay"), with its record folder; null: none.
using BrainMaker = std::function<std::unique_ptr<Brain>(const std::string& name, const std::string& record,
                                                        const Scenario& sc, uint64_t seed)>;

struct RerunSink {
    std::function<void(const World&)> worldBuilt;  ///< At the start (a continued world too) and after every rebuild.
    std::function<void(int64_t, const Intervention&, const Scenario&)> intervened; ///< As the runner's recorder.
    std::function<void(World&)> frameDone;         ///< After every simulated frame (it may drain the log).
};

/// Runs `run` to its end; false with `error` when a world cannot be built or an
/// intervention cannot be applied (the frame is in the message). `world` (optional): when
/// it holds a world on entry, the run continues that world, with its mind, instead of
/// building its first (RecordedRun::continuedFrom); on success it holds the last world.
bool rerun(const RecordedRun& run, const BrainMaker& makeBrain, const RerunSink& sink, std::string* error,
           std::unique_ptr<World>* world = nullptr);

} // namespace crowd::sim

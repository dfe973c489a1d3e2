// Reading a run folder's record and simulating it again (crowdsim replay, and the app's
// "Continue from here"): its scenario, seed, schedule, minds (the rule brain from its seed,
// a language model from its recorded exchanges) and interventions.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <string>

#include "sim/world/rerun.h"

namespace crowd::app {

/// The scenario versions an app run's interventions name, by file (scenario-N.json).
using ScenarioVersions = std::map<std::string, std::shared_ptr<const sim::Scenario>>;

/// Reads the record of the run folder `dir` (run.json or summary.json, scenario.json,
/// interventions.jsonl and the versions it names); false with `error` naming the file.
bool readRecordedRun(const std::filesystem::path& dir, sim::RecordedRun* run, ScenarioVersions* versions,
                     std::string* error);

/// Simulates the record in `dir` again, to its end or, with `stopAt` >= 0, to that frame of
/// its last world (sim::truncatedRun). A run continued from another first simulates that
/// one to the frame it continued from. `world` (optional) receives the last world, its
/// mind in it; `run` and `versions` (optional) what was read. False with `error`.
bool rerunRecord(const std::filesystem::path& dir, const std::string& promptDir, int64_t stopAt,
                 const sim::RerunSink& sink, std::unique_ptr<sim::World>* world, sim::RecordedRun* run,
                 ScenarioVersions* versions, std::string* error, int depth = 0);

} // namespace crowd::app

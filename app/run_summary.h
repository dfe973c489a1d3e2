// summary.json (DESIGN §13): the figures of a finished world, shared by `crowdsim run`, the
// desktop app's run folders and `crowdsim replay`, and the rule that it is written last.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

namespace crowd::sim {
class World;
struct Scenario;
} // namespace crowd::sim

namespace crowd::app {

/// The world's own figures: counters (overlaps, stuck, arrivals, exits, replans, dialogs,
/// decisions, failures), how many know each fact and each fact's provenance tree, the
/// navmesh, the final state hash and the time per system.
void addWorldFigures(nlohmann::ordered_json& summary, const sim::World& world);
/// Writes `summary` as FOLDER/summary.json through a temporary file and a rename, so a
/// reader never sees half of one; false with `error` naming the file.
bool writeSummary(const std::string& folder, const nlohmann::ordered_json& summary, std::string* error);
/// Writes `sc` as a scenario file at `path`, its glTF path made relative to that file's
/// folder so the copy loads again; false with `error` naming the file.
bool writeScenarioCopy(const sim::Scenario& sc, const std::string& path, std::string* error);

} // namespace crowd::app

// The environments of the two paper scenes, built from their scenario files so the glTF
// geometry matches the scenario's walls, obstacles and objects exactly.
#pragma once

#include <string>

#include "sim/scenario/scenario.h"

namespace crowd::assetgen {

/// Loads a scenario to build its environment from. Its own environment.gltf is ignored:
/// that file is what the generator writes.
sim::ScenarioLoad loadForAssets(const std::string& path);

/// Writes <outDir>/club_fair.{gltf,bin} and its sign textures: hall floor and walls with the
/// entrance left open, booth tables, a sign with each club's name above each booth.
bool writeClubFair(const sim::Scenario& sc, const std::string& outDir, std::string* error);

/// Writes <outDir>/museum.{gltf,bin} and its textures: floors, the scenario's walls (the
/// navmesh's footprint: each segment extended by half its thickness), outer walls centred
/// on the bounds, desk and benches, and each painting as a node named like its scene object
/// (origin at the object's centre, local +x its face normal).
bool writeMuseum(const sim::Scenario& sc, const std::string& outDir, std::string* error);

/// Both, from `scenarioDir`/club_fair.json and museum.json into `outDir`.
bool writeAll(const std::string& scenarioDir, const std::string& outDir, std::string* error);

} // namespace crowd::assetgen

// Shared helpers of the test suites.
#pragma once

#include <doctest/doctest.h>

#include <memory>
#include <string>

#include "sim/world/world.h"

namespace crowd::test {

/// Loads scenarios/<relative> from the source tree; fails the test with every error.
inline std::shared_ptr<const sim::Scenario> scene(const std::string& relative) {
    const std::string path = std::string(CROWD_SOURCE_DIR) + "/scenarios/" + relative;
    sim::ScenarioLoad load = sim::loadScenarioFile(path);
    std::string all;
    for (const auto& e : load.errors) all += e.text() + "\n";
    INFO(all);
    REQUIRE(load.ok);
    return std::make_shared<const sim::Scenario>(std::move(load.scenario));
}

/// Loads an inline scenario; fails the test with every error.
inline std::shared_ptr<const sim::Scenario> inlineScene(const std::string& json) {
    sim::ScenarioLoad load = sim::loadScenarioText(json, "inline.json");
    std::string all;
    for (const auto& e : load.errors) all += e.text() + "\n";
    INFO(all);
    REQUIRE(load.ok);
    return std::make_shared<const sim::Scenario>(std::move(load.scenario));
}

/// A world for the scene with these options; fails the test when the navmesh does not build.
inline std::unique_ptr<sim::World> world(std::shared_ptr<const sim::Scenario> sc, const sim::WorldOptions& options) {
    std::string error;
    auto w = sim::World::create(std::move(sc), &error, options);
    INFO(error);
    REQUIRE(w);
    return w;
}

/// A world for the scene; fails the test when the navmesh does not build.
inline std::unique_ptr<sim::World> world(std::shared_ptr<const sim::Scenario> sc, int threads = 1) {
    sim::WorldOptions options;
    options.threads = threads;
    return world(std::move(sc), options);
}

/// Fails on warnings a healthy run never produces (DESIGN §14).
inline void checkNoWarnings(const sim::World& w) {
    CHECK(w.state().counters.numericResets == 0);
    CHECK(w.state().counters.pathFailures == 0);
}

} // namespace crowd::test

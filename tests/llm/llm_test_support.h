// Shared pieces of the LLM suites: a small scene, a config pointing at a test server, and
// running a world to a frame.
#pragma once

#include <memory>
#include <string>

#include "llm/config.h"
#include "sim/world/world.h"
#include "tests/llm/fake_server.h"
#include "tests/support.h"

namespace crowd::test {

/// Three agents: Ann (1) and Ben (2) stand close enough to talk, Cat (3) is alone.
inline const char* kLlmRoom = R"({
  "version": 1, "name": "room",
  "environment": {
    "description": "A small gallery.",
    "bounds": {"min": [0, 0], "max": [20, 10]},
    "locations": [{"name": "desk", "position": [2, 5]}, {"name": "window", "position": [18, 5]}]
  },
  "parameters": {"decision_interval": 10},
  "facts": [{"id": "secret", "text": "The window is the best view.", "location": "window", "known_by": [1]}],
  "agents": [
    {"id": 1, "name": "Ann", "position": [5, 5], "friends": [2]},
    {"id": 2, "name": "Ben", "position": [6, 5]},
    {"id": 3, "name": "Cat", "position": [15, 2]}
  ]
})";

/// A config for `server`: short timeouts and backoff so fault tests stay quick.
inline llm::LlmConfig testConfig(const FakeLlmServer& server, int concurrency = 8) {
    llm::LlmConfig c;
    c.endpoints.push_back({server.baseUrl(), concurrency});
    c.dialogModel = c.movementModel = "fake-model";
    c.promptDir = std::string(CROWD_SOURCE_DIR) + "/prompts";
    c.totalTimeout = 0.5;
    c.connectTimeout = 0.5;
    c.backoffBase = 0.01;
    c.backoffMax = 0.05;
    c.maxRetries = 3;
    return c;
}

inline std::unique_ptr<sim::World> llmWorld(std::shared_ptr<const sim::Scenario> sc, sim::Schedule schedule) {
    std::string error;
    sim::WorldOptions o;
    o.schedule = schedule;
    auto w = sim::World::create(std::move(sc), &error, o);
    INFO(error);
    REQUIRE(w);
    return w;
}

} // namespace crowd::test

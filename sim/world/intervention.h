// Interventions (DESIGN §8, §13): every command that changes a run — an edited scenario
// version, an injected event, an agent's state, steering, cohesion or goal set by hand, a
// brain or schedule switch, a reset, a new scenario — as typed data. The runner applies them
// at frame start and hands each, with its frame, to the run's recorder; interventions.jsonl
// holds one per line, so `crowdsim replay` can apply them again at the same frames.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "sim/steering/params.h"
#include "sim/scenario/scenario.h"
#include "sim/world/world.h"

namespace crowd::sim {

struct Intervention {
    enum class Kind : uint8_t {
        Edit,      ///< Continue on an edited scenario version (World::setScenario).
        Load,      ///< Start over on another scenario.
        Inject,    ///< Fire an event now (World::inject).
        MindState, ///< An agent's free-text state.
        Steering,  ///< An agent's steering parameters d.
        Cohesion,  ///< An agent's cohesion neighbours κⁿ.
        Goal,      ///< An agent's goal.
        Brain,     ///< Another mind from now on.
        Schedule,  ///< Lockstep or realtime (rebuilds the world).
        Reset,     ///< Start over, with `seed` (0: the current one).
    };
    Kind kind = Kind::Edit;
    std::string what;            ///< For the log and the status line.
    int agent = -1;              ///< MindState, Steering, Cohesion, Goal: agent index.
    std::string text;            ///< MindState: the state. Brain: its name (rule, none, llm, replay).
    SteeringParams steering;     ///< Steering (clamped to kSteeringLimits when applied).
    std::vector<int> cohesion;   ///< Cohesion: agent indices.
    int goal = -1;               ///< Goal: location index, -1 none.
    ScheduledEvent event;        ///< Inject (its frame is ignored).
    std::shared_ptr<const Scenario> scenario; ///< Edit, Load.
    uint64_t seed = 0;           ///< Reset: the new seed; 0 keeps the current one.
    sim::Schedule schedule = sim::Schedule::Lockstep; ///< Schedule.
    std::string record;          ///< Brain: the folder of its record, relative to the run folder, if any.
};

const char* interventionKindName(Intervention::Kind kind);

/// True for the kinds World applies itself (Edit, Inject, MindState, Steering, Cohesion,
/// Goal); the rest are the runner's (they make another world or another mind).
bool isWorldIntervention(Intervention::Kind kind);
/// Applies a world intervention; false with `error` set (the world unchanged) when it
/// cannot be applied (an edit whose geometry gives no navmesh, an event naming nothing).
bool applyIntervention(World& world, const Intervention& i, std::string* error, EditReport* report = nullptr);

/// One line of interventions.jsonl (no newline). Agents are named by id, locations by name,
/// against `current` (the scenario in force when it was applied); the scenario of an Edit or
/// Load by the file name `scenarioFile` (written beside it by the recorder).
std::string interventionJsonLine(int64_t frame, const Intervention& i, const Scenario& current,
                                 const std::string& scenarioFile = {});

/// Reads a scenario file a line refers to (relative to the run folder); null with `error`.
using ScenarioFileReader = std::function<std::shared_ptr<const Scenario>(const std::string& file, std::string* error)>;
/// Parses one line against `current`; false with `error` naming the field.
bool parseInterventionLine(const std::string& line, const Scenario& current, const ScenarioFileReader& read,
                           int64_t* frame, Intervention* out, std::string* error);

} // namespace crowd::sim

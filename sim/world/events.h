// What happened in a run, as one typed event stream: the world emits these, the run writer
// turns them into events.jsonl lines (the only place they become JSON), snapshots carry them
// to the UI, and tests read their fields. Each event names agents by scenario id and places
// and objects by name, as they were when it happened, so it stays true across later edits
// that renumber the scenario.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "sim/core/geometry.h"
#include "sim/steering/params.h"

namespace crowd::sim {

/// A fact passed on in a dialog: who told whom (agent ids).
struct FactTold {
    std::string fact; ///< Fact key.
    int from = 0, to = 0;
};

/// A dialog group's answer, applied: the lines spoken (or silence) and the facts told.
struct DialogEvent {
    int64_t frame = 0;
    std::vector<int> agents;                       ///< Member ids, ascending index.
    bool talk = false;                             ///< False: the group stayed silent.
    std::vector<std::pair<int, std::string>> lines; ///< (speaker id, text), in speaking order.
    std::vector<FactTold> factsTold;
    std::string reasoning;
};

/// A movement decision, applied.
struct DecisionEvent {
    int64_t frame = 0;        ///< Applied at (= appliedFrame).
    int64_t issuedFrame = 0;  ///< Asked for at.
    int agent = 0;            ///< Agent id.
    std::optional<std::string> goalBefore, goalAfter; ///< Location names; none: no goal.
    SteeringParams steeringBefore, steeringAfter;
    std::vector<int> cohesion; ///< Cohesion neighbour ids after.
    std::string state, summary, vision, reasoning;
};

/// A scheduled or injected scenario event, fired.
struct ScenarioEventFired {
    enum Kind : uint8_t { Environment, ObjectState, Announcement, Location };
    int64_t frame = 0;
    Kind kind = Environment;
    bool injected = false;      ///< Injected by a user mid-run, not scheduled.
    std::string text;           ///< Environment, Announcement: the words.
    std::string object, state;  ///< ObjectState: the object's name and new state.
    Vec2 position;              ///< ObjectState: its pose after the change [m] ...
    float elevation = 0, tilt = 0; ///< ... [m], [degrees].
    std::vector<int> witnesses; ///< ObjectState: ids who saw it; Announcement: ids who heard it.
    std::string location;       ///< Location: its name ...
    bool open = true;           ///< ... and whether it is open now.
};

/// A mind's answer that failed; the agents keep their parameters.
struct MindFailure {
    int64_t frame = 0;
    uint64_t request = 0;
    bool dialog = false; ///< A dialog request, else a movement request.
    std::string error;
};

/// Requests dropped because the mind was replaced before it answered.
struct MindCancelled {
    int64_t frame = 0;
    uint64_t request = 0;
    bool dialog = false;
};

/// The view source failed to render the deciding agents' views (geometric perception used).
struct ViewFailure {
    int64_t frame = 0;
    std::string error;
};

/// A running world continued on an edited scenario.
struct ScenarioEdited {
    int64_t frame = 0;
    int agentsAdded = 0, agentsRemoved = 0;
    bool rebaked = false;
    double rebakeMs = 0; ///< [ms]
    int replans = 0, droppedRequests = 0;
};

/// A user's command applied to the running world (an intervention: an edit, an injected
/// event, a steering or state change, a brain switch).
struct CommandApplied {
    int64_t frame = 0;
    std::string what; ///< The command's description, e.g. "steering of #3 Ana".
};

using WorldEvent = std::variant<DialogEvent, DecisionEvent, ScenarioEventFired, MindFailure, MindCancelled,
                                ViewFailure, ScenarioEdited, CommandApplied>;

/// The event as one line of events.jsonl (no newline); the format is stable (DESIGN §13).
std::string eventJsonLine(const WorldEvent& e);

/// The event an events.jsonl line holds, the inverse of eventJsonLine (eventJsonLine of the
/// result gives the line back); nullopt with `error` naming the field when it is not one.
/// Lines come from files: anything may be in them.
std::optional<WorldEvent> parseEventJsonLine(const std::string& line, std::string* error);

} // namespace crowd::sim

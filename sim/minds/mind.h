// Minds: the agent model of the paper (§Agent) and the Brain interface that the rule
// brain, the LLM brain and replay implement (DESIGN §6). No GL, no network here.
//
// A decision tick (every k frames) runs: perception → dialog grouping → one dialog request
// per group → one movement request per agent (after its group's dialog, if any). Requests
// are self-contained copies of what the mind may know, so a brain can answer them on
// another thread (the LLM brain) or at once (the rule brain).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "sim/minds/memory.h"
#include "sim/minds/mind_status.h"
#include "sim/perception/perception.h"
#include "sim/scenario/scenario.h"

namespace crowd::sim {
struct Image;
}

namespace crowd::sim {

/// What one agent of a dialog group is, as its mind sees it.
struct MindProfile {
    int agent = -1;            ///< Agent index.
    int id = 0;                ///< Scenario id (what prompts and logs show).
    std::string name, role;
    int mbti = 0;              ///< Index into kMbtiTypes.
    bool mobile = true;
    bool staff = false;        ///< Works here (AgentDef::staff).
    std::string state;         ///< Free-text emotional/physical state.
    int goal = -1;             ///< Current goal location, -1 none.
    bool arrived = false;      ///< Standing at its goal.
    std::vector<int> friends;  ///< Directed friendships, agent indices.
    std::string preferences;   ///< Free text (e.g. art taste).
    std::vector<int> knownFacts; ///< Indices into Scenario::facts.
    std::vector<HistoryEvent> history; ///< Oldest first.
};

/// A dialog request: the group and everything the dialog system is told.
struct DialogRequest {
    int64_t frame = 0;
    std::string environment;          ///< Current environment description (events change it).
    std::vector<MindProfile> members; ///< Ascending agent index.
};

/// A dialog answer.
struct DialogResult {
    bool talk = false;               ///< False: the group stays silent this tick.
    std::vector<DialogLine> lines;   ///< In speaking order; speakers are members.
    std::vector<int> factsShared;    ///< Fact indices told; listeners learn them.
    std::string reasoning;           ///< Why (shown in the inspector, logged).
};

/// A movement request: one agent, after its dialog (if any).
struct MovementRequest {
    int64_t frame = 0;
    std::string environment;         ///< Current environment description (scenario text, as events set it).
    std::vector<int> closed;         ///< Locations closed now, ascending.
    MindProfile self;
    Perception seen;                 ///< What it sees (geometric or rendered).
    std::vector<std::string> activities;   ///< Per seen.agents: "walking", "standing" or "talking".
    std::vector<std::string> objectStates; ///< Per seen.objects: the object's state now.
    std::string perception;          ///< What it sees, as text (rendered from `seen` for prompts).
    std::vector<int> visibleAgents;  ///< Agent indices it sees, nearest first.
    std::shared_ptr<const Image> image; ///< Its first-person view (sim/perception/view_source.h), or null.
    std::vector<DialogLine> dialog;  ///< The dialog it just took part in, may be empty.
    SteeringParams steering;         ///< Current d.
    std::vector<int> cohesion;       ///< Current κⁿ.
};

/// A movement answer. goal = kKeepGoal keeps the current goal.
struct MovementResult {
    static constexpr int kKeepGoal = -2;
    int goal = kKeepGoal;            ///< Location index, -1 none, or kKeepGoal.
    SteeringParams steering;         ///< New d (clamped to limits when applied).
    std::vector<int> cohesion;       ///< New κⁿ, agent indices.
    std::string state;               ///< New free-text state.
    std::string summary;             ///< What it decided, for its history.
    std::string vision;              ///< Description of what it sees, for its history.
    std::string reasoning;
    /// The mind's own tags for this decision, kept with its Sight and Decision history
    /// entries (the rule brain: the events it reacted to). Never shown, never parsed.
    std::vector<std::string> topics;
};

/// A mind. All calls come from the sim thread. The rule brain answers inside submit*();
/// an asynchronous brain answers later through poll(). Every submitted request is
/// answered exactly once (a failure is an answer with ok = false).
class Brain {
public:
    virtual ~Brain() = default;
    virtual const char* name() const = 0;

    struct Answer {
        uint64_t request = 0;  ///< The id passed to submit*.
        bool ok = false;       ///< False: failed; the sim keeps the previous parameters.
        std::string error;     ///< Why it failed (counted by kind, logged).
        DialogResult dialog;   ///< Valid for dialog requests.
        MovementResult movement; ///< Valid for movement requests.
    };

    virtual void submitDialog(uint64_t request, const Scenario& sc, const DialogRequest& r) = 0;
    virtual void submitMovement(uint64_t request, const Scenario& sc, const MovementRequest& r) = 0;
    /// Moves every answer that is ready into `out` (appending).
    virtual void poll(std::vector<Answer>& out) = 0;
    /// The frame the World is at; called before every poll(). A replaying brain holds an
    /// answer back until the frame it was applied at in the recorded run.
    virtual void setFrame(int64_t frame) { (void)frame; }
    /// The answer to `request` (ok or failed) took effect at `frame`; called once per
    /// request, in request order within a frame. A recording brain notes it for replay.
    virtual void applied(uint64_t request, int64_t frame) { (void)request, (void)frame; }
    /// The mind's live status for the UI's panels (null: nothing to show). The LLM brain
    /// gives its models, endpoints, whether a key is set (never the key), requests in flight,
    /// latencies, tokens, cost, failures by kind and its latest exchanges.
    virtual std::shared_ptr<const MindStatus> status() const { return nullptr; }
};

} // namespace crowd::sim

// World: one scenario, one state, its navmesh and the frame pipeline of DESIGN §3.
// Thread rule: a World is used by one thread at a time (the sim thread); step() may use
// worker threads internally, whose number never changes the result.
#pragma once

#include <atomic>
#include <map>
#include <memory>
#include <string>

#include "sim/minds/mind.h"
#include "sim/nav/navmesh.h"
#include "sim/perception/perception.h"
#include "sim/world/events.h"
#include "sim/world/state.h"
#include "sim/steering/steering.h"
#include "sim/perception/view_source.h"

namespace crowd::sim {

class WorkerPool;

/// Options of a world that do not change what it computes.
/// When decisions apply (DESIGN §6).
enum class Schedule : uint8_t {
    Lockstep, ///< A tick's frame waits until all of its decisions are in (bit-reproducible).
    Realtime, ///< Frames keep stepping; a decision applies at the first frame after it arrives.
};

struct WorldOptions {
    int threads = 1; ///< Threads for the steering and integration systems. [Limit: 1..64]
    Schedule schedule = Schedule::Lockstep;
    PerceptionParams perception; ///< What agents see at decision ticks.
    bool dialogs = true; ///< False: no dialog groups form (an ablation: minds decide alone).
    MemoryPhrases phrases; ///< Wording of the history entries the world writes.
};

/// What continuing a run on an edited scenario did (World::setScenario).
struct EditReport {
    bool rebaked = false;     ///< The geometry changed and the navmesh was rebuilt.
    double rebakeMs = 0;      ///< That build's wall-clock time [ms].
    int polygons = 0;         ///< Polygons of the rebuilt navmesh.
    int replans = 0;          ///< Agents queued for a new path.
    int added = 0;            ///< Agents new in the edit.
    int removed = 0;          ///< Agents the edit removed.
    int droppedRequests = 0;  ///< Pending decisions dropped because agent or location indices moved.
};

/// Wall-clock time of each system [ms]: of the last frame and summed over all frames.
struct SystemTimes {
    /// Operational covers steering forces and integration (run block by block together).
    enum System { Commands, Events, Decisions, Tactical, Operational, Metrics, Count };
    static const char* name(int system);
    double last[Count] = {};
    double total[Count] = {};
};

class World {
public:
    /// Builds the navmesh and the initial state; returns null with `error` set on failure.
    static std::unique_ptr<World> create(std::shared_ptr<const Scenario> scenario,
                                         std::string* error, WorldOptions options = {});
    ~World();

    /// Advances one frame (dt = 1/fps) through every system in order. In lockstep it waits
    /// for a decision tick's answers (see tryStep); the abort flag ends that wait.
    void step();
    /// What tryStep did.
    enum class StepResult { Done, Waiting };
    /// Advances one frame without ever blocking: in lockstep, a frame with a decision tick
    /// returns Waiting until all of the tick's answers are in; call again (later) to resume
    /// it where it stopped. The result is identical to step()'s. While waiting, setBrain()
    /// and destruction are allowed; edits (setScenario, inject, set*) must wait until Done.
    StepResult tryStep();
    /// True between a tryStep() that returned Waiting and the one that completes the frame.
    bool awaitingAnswers() const { return mAwaiting; }

    /// Sets an agent's goal (location index or -1); the path is replanned.
    void setGoal(int agent, int location);
    /// Moves an agent (editor drag, a shove); its velocity is kept, its path is checked
    /// against the new position next frame.
    void setPosition(int agent, Vec2 position);
    /// Sets the mind that answers dialog and movement requests (null: no decisions).
    void setBrain(std::unique_ptr<Brain> brain);
    Brain* brain() const { return mBrain.get(); }
    /// Sets where first-person views come from (null: geometric perception only). With a
    /// view source, the agents deciding at a tick perceive through it; `images`: their
    /// movement requests also carry the rendered image (for vision-capable minds).
    void setViewSource(std::shared_ptr<ViewSource> views, bool images);
    /// The frame offset of an agent's decision ticks: it decides at frames f > 0 with
    /// (f - phase) % k == 0. 0 for everyone unless Parameters::decisionStagger. [0..k-1]
    int decisionPhase(int agent) const;
    /// Moves the events logged since the last call (dialogs with the facts told, decisions,
    /// scenario events, failures, edits) into `out`; eventJsonLine gives events.jsonl's lines.
    void drainLog(std::vector<WorldEvent>& out);
    /// A flag another thread may raise to end a lockstep wait for decisions at once; the
    /// world must then be discarded (its tick is half applied). Null: wait.
    void setAbortFlag(const std::atomic<bool>* flag) { mAbort = flag; }
    /// Requests sent to the brain and not yet applied.
    int pendingDecisions() const { return int(mPending.size()); }

    /// Continues the run on an edited version of its scenario (DESIGN §10, edits while
    /// running). Agents are matched by id, locations and objects by name, facts by key. What
    /// the edit changed in a definition overrides the running value (a moved agent jumps, a
    /// new goal or a moved location replans, a changed object takes its new state, a new
    /// knower learns the fact); what it left alone keeps running. Geometry edits (bounds,
    /// floor, walls, obstacles, glTF, body radii) rebuild the navmesh and every walking
    /// agent replans. Scheduled events later than the current frame fire as the new list
    /// says. False with `error` set, and the world unchanged, when the new geometry gives
    /// no navmesh.
    bool setScenario(std::shared_ptr<const Scenario> next, std::string* error, EditReport* report = nullptr);
    /// Fires `event` now (its frame is ignored), exactly as a scheduled event fires: the
    /// agents who see (object state) or hear (announcement) it get it in their history and
    /// perception at once. False with `error` set when it refers to no object, location or
    /// agent of the scenario.
    bool inject(const ScheduledEvent& event, std::string* error);
    /// An agent's latest perception: of its latest decision tick, or refreshed when it
    /// noticed an event since. Empty (agent -1) before its first.
    const Perception& perception(int agent) const;

    /// Replaces an agent's steering parameters d (values are clamped to their limits).
    void setSteering(int agent, const SteeringParams& params);
    /// Replaces an agent's cohesion neighbours κⁿ (agent indices; itself, duplicates and
    /// out-of-range indices are dropped).
    void setCohesion(int agent, const std::vector<int>& neighbours);
    /// Replaces an agent's free-text state.
    void setMindState(int agent, std::string state);

    const Scenario& scenario() const { return *mScenario; }
    const std::shared_ptr<const Scenario>& scenarioPtr() const { return mScenario; }
    const WorldOptions& options() const { return mOptions; }
    const SimState& state() const { return mState; }
    const NavMesh& navMesh() const { return *mNav; }
    const SystemTimes& times() const { return mTimes; }
    uint64_t hash() const { return stateHash(mState); }

    /// Agents currently counted as stuck.
    int stuckNow() const;
    /// Agents currently counted as waiting: no progress because bodies ahead hold them.
    int waitingNow() const;
    /// What the world found wrong with the scenario when it was created, one sentence each
    /// (empty for a sound scene): goals no path reaches, and mobile agents that start off
    /// the walkable area. `crowdsim validate` and `run` both report these, with the JSON
    /// pointer of `agent` (an agent index) or `location` (a location index), -1 for none.
    struct StartIssue {
        int agent = -1;
        int location = -1;
        std::string text;
    };
    const std::vector<StartIssue>& startIssues() const { return mStartIssues; }
    /// Exit choice (world/exit_choice.cpp): the open exit with the shortest navmesh path
    /// from `from` (ties: the lower index); straight-line distance when no exit can be
    /// reached; -1 when the scene has no exit.
    int nearestExit(Vec2 from) const;

private:
    World() = default;
    void tactical();
    void metrics();
    void fireEvents();
    void fireEvent(const ScheduledEvent& e, bool injected);
    void noteChange(const ScheduledEvent& e); ///< An object-state event of this frame.
    void initAgent(size_t i);
    /// Sources (world/entry.cpp): agents whose enter frame has come enter at their spot when
    /// no active body covers it, else they try again next frame (counted).
    void enterAgents();
    /// Premovement (world/premovement.cpp): agents before their start frame stand by
    /// choice, so their progress is not measured (they are never counted as stuck).
    void holdPremovement();
    // Measurement lines and areas (world/measure.cpp).
    void measureBefore(); ///< Keeps the positions before integration, for line crossings.
    void measure();       ///< This frame's crossings, densities and speeds.
    void decisionTick();
    bool applyAnswers(bool lockstep);
    void applyDialog(const std::vector<int>& members, const DialogResult& r);
    void applyMovement(int agent, const MovementResult& r, int64_t issued);
    void submitMovement(int agent);
    MindProfile profile(int agent) const;
    void remember(int agent, HistoryEvent e);
    /// "Name (agent id)" as MemoryPhrases::agent words it.
    std::string agentPhrase(int agent) const;
    void log(WorldEvent e);
    /// f(b, e) over the agents [0, n) in blocks, on the pool's threads (see WorkerPool).
    template <class F> void parallelFor(F&& f);
    std::unique_ptr<WorkerPool> mPool; ///< Started at the first parallel frame with threads > 1.
    WorkerPool& pool();                ///< mPool, started on first use.
    std::vector<int> mPlanAgents;      ///< tactical(): the agents planned this frame, in queue order.
    std::vector<uint8_t> mPlanFound;   ///< tactical(): whether each of their plans found a path.

    std::shared_ptr<const Scenario> mScenario;
    std::unique_ptr<NavMesh> mNav;
    std::vector<StartIssue> mStartIssues;
    WallSet mWalls;
    AgentGrid mGrid;
    SimState mState;
    SystemTimes mTimes;
    WorldOptions mOptions;

    // Minds.
    std::unique_ptr<Brain> mBrain;
    SightGeometry mSight;
    struct Pending {
        enum Kind : uint8_t { Dialog, Movement } kind;
        int target;          ///< Group index (dialog) or agent index (movement).
        int64_t issued;      ///< Frame the request was made.
        std::vector<int> members; ///< Dialog: the group's agent indices, ascending.
    };
    std::vector<std::pair<uint64_t, Pending>> mPending; ///< In request order.
    uint64_t mNextRequest = 1;
    std::vector<Perception> mPerceptions;       ///< Each agent's at its latest tick, by agent index.
    /// The object the latest object-state event changed, and its frame: an environment text or
    /// an announcement of the same frame is about that change (DESIGN §6, events).
    int64_t mChangeFrame = -1;
    int mChangedObject = -1;
    std::string mChangedState;
    std::vector<std::shared_ptr<const Image>> mImages; ///< Each agent's latest view, or null.
    std::shared_ptr<ViewSource> mViews;
    bool mViewImages = false;
    const std::atomic<bool>* mAbort = nullptr;
    std::vector<Brain::Answer> mAnswers;        ///< Scratch for poll().
    std::map<uint64_t, Brain::Answer> mReady;   ///< Answers polled and not yet applied, by request.
    bool mAwaiting = false;                     ///< Lockstep: this frame's tick waits for answers.
    std::vector<WorldEvent> mLog;
    std::vector<Vec2> mMeasureFrom;       ///< Positions before this frame's integration.
    std::vector<uint8_t> mMeasureActive;  ///< Who was active then.
};


} // namespace crowd::sim

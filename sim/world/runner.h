// The sim thread (DESIGN §8): owns a World, applies commands at frame start, steps at a
// chosen speed, and publishes an immutable Snapshot after every frame. Any thread may post
// commands and read the latest snapshot; only the sim thread touches the World.
//
// Wall-clock pacing lives here, never in the World: the speed decides when frames run, not
// what they compute, so a lockstep run gives the same states at any speed.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "sim/world/intervention.h"
#include "sim/world/snapshot.h"
#include "sim/world/world.h"

namespace crowd::sim {

/// A change to the running world, applied on the sim thread before the next frame.
struct Command {
    std::string what;                          ///< For the log and the status line.
    std::function<void(World&)> apply;         ///< Runs on the sim thread.
    /// A control (play, pause, speed, reset, brain, schedule) runs at once, even while a
    /// lockstep tick waits for its answers; anything else (edits, injected events, steering
    /// or state changes) waits until the tick is applied, so no answer lands on a world that
    /// changed under its request.
    bool control = false;
};

/// Where a run is recorded (the app's run folder): called on the sim thread, in order, and
/// must not throw (a recorder that cannot write says so in its own files and status).
class RunRecorder {
public:
    virtual ~RunRecorder() = default;
    /// A world was built: at start, and after each reset, load or schedule switch (its
    /// frames start again at 0).
    virtual void worldBuilt(const World& world) = 0;
    /// `i` took effect at `frame`, before that frame was simulated; `current` is the
    /// scenario in force when it was applied (agents and places are named against it).
    virtual void intervened(int64_t frame, const Intervention& i, const Scenario& current) = 0;
    /// A frame was simulated (the world is at its end).
    virtual void frameDone(const World& world) = 0;
    /// The world's log since the previous call (dialogs, decisions, events, commands).
    virtual void logged(const std::vector<WorldEvent>& events) = 0;
    /// The runner is being destroyed; its sim thread has stopped, `world` is the last one.
    /// Called on the destroying thread.
    virtual void runEnded(const World& world) { (void)world; }
};

/// Makes the mind of a (re)created world; null result: no decisions.
using BrainFactory = std::function<std::unique_ptr<Brain>(const Scenario&, uint64_t seed)>;

struct RunnerOptions {
    WorldOptions world;
    BrainFactory brain;            ///< Null: no decisions.
    std::string brainName = "none";
    bool playing = false;          ///< Start playing at once.
    double speed = 1.0;            ///< Simulated seconds per wall second; 0 = as fast as possible. [Limit: 0, 0.1..10]
    int64_t stopAtFrame = -1;      ///< Pause on reaching this frame (-1: never).
    std::shared_ptr<ViewSource> views; ///< First-person views for the minds (World::setViewSource); null: geometric.
    bool viewImages = false;       ///< The movement requests also carry the rendered image.
    std::shared_ptr<RunRecorder> recorder; ///< Null: the run is not recorded.
};

class SimRunner {
public:
    /// Builds the world (on the calling thread) and starts the sim thread; null with `error`
    /// set when the world cannot be built.
    static std::unique_ptr<SimRunner> start(std::shared_ptr<const Scenario> scenario,
                                            RunnerOptions options, std::string* error);
    /// Starts the sim thread on a world built elsewhere, as it stands (its frame, mind and
    /// state: a run continued from a recorded one's frame). Its scenario is the one a reset
    /// restarts from; options.brain makes the mind of rebuilt worlds only. Null with `error`
    /// when `world` is null.
    static std::unique_ptr<SimRunner> adopt(std::unique_ptr<World> world, RunnerOptions options, std::string* error);
    /// Stops the sim thread and joins it.
    ~SimRunner();
    SimRunner(const SimRunner&) = delete;
    SimRunner& operator=(const SimRunner&) = delete;

    /// Queues a command (thread-safe, never blocks on the simulation).
    void post(Command command);

    // Run controls; each is a command (thread-safe).
    void play();
    void pause();
    void stepFrames(int frames);       ///< Pauses, then runs exactly this many frames.
    void stepToNextTick();             ///< Pauses, then runs to the next decision tick's frame.
    void setSpeed(double speed);       ///< Clamped to 0.1..10; 0 = as fast as possible.
    /// Rebuilds the world from the scenario with `seed` (or the current seed).
    void reset(std::optional<uint64_t> seed = std::nullopt);
    /// Replaces the scenario (editor, file open) and rebuilds the world.
    void load(std::shared_ptr<const Scenario> scenario);
    /// Continues the run on an edited scenario (World::setScenario): no restart; a later
    /// reset starts from it. On failure the world runs on and lastError says why. An edit
    /// still queued when a newer one is posted is skipped (the newer holds all its changes).
    void edit(std::shared_ptr<const Scenario> scenario, std::string what);
    /// Fires an event now (World::inject); it is also logged as injected.
    void inject(ScheduledEvent event);
    /// An agent's state, steering, cohesion or goal set by hand (a world intervention:
    /// Intervention::Kind::MindState, Steering, Cohesion or Goal).
    void intervene(Intervention i);
    /// Takes effect at once (pending requests are dropped). `record`: the folder where the
    /// new mind records its exchanges, relative to the run folder (for the recorder).
    void setBrain(std::string name, BrainFactory factory, std::string record = {});
    void setSchedule(Schedule schedule);                  ///< Rebuilds the world (a schedule is a property of a run).
    /// Where the minds' first-person views come from, from the next tick on, for this world
    /// and every rebuilt one (null: the geometric perception). See World::setViewSource.
    void setViewSource(std::shared_ptr<ViewSource> views, bool images);

    /// The latest snapshot (thread-safe; never null after start()).
    std::shared_ptr<const Snapshot> snapshot() const;
    /// Waits until a snapshot satisfies `pred` or `timeoutSeconds` pass; returns the last
    /// snapshot seen (for tests and scripted runs).
    std::shared_ptr<const Snapshot> waitFor(const std::function<bool(const Snapshot&)>& pred,
                                            double timeoutSeconds) const;

private:
    SimRunner() = default;
    void loop();
    /// Builds a new world; `recordIt` (if any) runs once it is built, before it replaces the old.
    bool rebuild(std::shared_ptr<const Scenario> scenario, uint64_t seed, std::string* error,
                 const std::function<void()>& recordIt = {});
    void publish(std::vector<WorldEvent>&& lines);
    /// Hands an applied intervention to the recorder.
    void record(int64_t frame, const Intervention& i, const Scenario& current);

    // Sim-thread state.
    std::unique_ptr<World> mWorld;
    std::shared_ptr<const Scenario> mScenario;
    RunnerOptions mOptions;
    RunStatus mStatus;
    SnapshotBuilder mBuilder;
    int64_t mStepsLeft = 0;
    int64_t mRunToFrame = -1;
    std::chrono::steady_clock::time_point mWaitStart, mLastWaitPublish; ///< Of the current lockstep wait.

    // Shared.
    mutable std::mutex mMutex;
    mutable std::condition_variable mWake;      ///< Commands arrived or stop.
    mutable std::condition_variable mPublished; ///< A snapshot was published.
    std::deque<Command> mCommands;
    std::deque<Command> mHeld; ///< Sim thread: edits that arrived while a lockstep tick waits.
    std::shared_ptr<const Snapshot> mSnapshot;
    bool mStop = false;
    std::atomic<bool> mAbort{false}; ///< Raised on destruction: ends a lockstep wait.
    std::atomic<uint64_t> mLatestEdit{0}; ///< Sequence number of the newest posted edit.
    std::thread mThread;
};

} // namespace crowd::sim

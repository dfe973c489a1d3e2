// World: one scenario, one state, its navmesh and the frame pipeline of DESIGN §3.
// Thread rule: a World is used by one thread at a time (the sim thread); step() may use
// worker threads internally, whose number never changes the result.
#pragma once

#include <memory>
#include <string>

#include "sim/navmesh.h"
#include "sim/state.h"
#include "sim/steering.h"

namespace crowd::sim {

/// Options of a world that do not change what it computes.
struct WorldOptions {
    int threads = 1; ///< Threads for the steering and integration systems. [Limit: 1..64]
};

/// Wall-clock time of each system [ms]: of the last frame and summed over all frames.
struct SystemTimes {
    enum System { Commands, Events, Decisions, Tactical, Operational, Integrate, Metrics, Count };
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

    /// Advances one frame (dt = 1/fps) through every system in order.
    void step();

    /// Sets an agent's goal (location index or -1); the path is replanned.
    void setGoal(int agent, int location);
    /// Moves an agent (editor drag, a shove); its velocity is kept, its path is checked
    /// against the new position next frame.
    void setPosition(int agent, Vec2 position);
    /// Replaces an agent's steering parameters d (values are clamped to their limits).
    void setSteering(int agent, const SteeringParams& params);

    const Scenario& scenario() const { return *mScenario; }
    const SimState& state() const { return mState; }
    const NavMesh& navMesh() const { return *mNav; }
    const SystemTimes& times() const { return mTimes; }
    uint64_t hash() const { return stateHash(mState); }

    /// Agents currently counted as stuck.
    int stuckNow() const;

private:
    World() = default;
    void tactical();
    void metrics();
    template <class F> void parallelFor(F&& f);

    std::shared_ptr<const Scenario> mScenario;
    std::unique_ptr<NavMesh> mNav;
    WallSet mWalls;
    AgentGrid mGrid;
    SimState mState;
    SystemTimes mTimes;
    WorldOptions mOptions;
};

/// Clamps every steering parameter to its documented limits.
SteeringParams clampSteering(const SteeringParams& p);

} // namespace crowd::sim

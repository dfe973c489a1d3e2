#include "sim/world/world.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <thread>
#include <vector>

#include "sim/world/worker_pool.h"

namespace crowd::sim {

namespace {

constexpr float kStuckSeconds = 5.0f;   // no progress for this long counts as stuck [s]
constexpr float kStuckDistance = 0.3f;  // progress smaller than this is none [m]

struct ScopedTimer {
    SystemTimes& t;
    int system;
    std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
    ~ScopedTimer() {
        const double ms = std::chrono::duration<double, std::milli>(
                              std::chrono::steady_clock::now() - start)
                              .count();
        t.last[system] = ms;
        t.total[system] += ms;
    }
};

// A plan reaches its goal when it ends where a walker arrives (arrivalRadius): a goal whose
// centre is under an obstacle, its nearest walkable point beyond half its radius, is never
// reached, and is counted as unreachable.
bool reaches(Vec2 end, const Location& goal) {
    return length(end - goal.position) < arrivalRadius(goal);
}

} // namespace

const char* SystemTimes::name(int system) {
    static const char* names[Count] = {"commands", "events", "decisions", "tactical", "operational", "metrics"};
    return system >= 0 && system < Count ? names[system] : "?";
}

uint64_t stateHash(const SimState& s) {
    uint64_t h = 1469598103934665603ull;
    auto mix = [&h](const void* data, size_t n) {
        const auto* b = static_cast<const unsigned char*>(data);
        for (size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 1099511628211ull;
    };
    mix(&s.frame, sizeof s.frame);
    mix(&s.rng.s, sizeof s.rng.s);
    const size_t n = s.size();
    for (size_t i = 0; i < n; ++i) {
        mix(&s.pos[i], sizeof(Vec2));
        mix(&s.vel[i], sizeof(Vec2));
        mix(&s.goal[i], sizeof(int));
        mix(&s.path[i].next, sizeof(int));
        const uint8_t flags[3] = {s.active[i], s.arrived[i], s.stuck[i]};
        mix(flags, sizeof flags);
        // Only agents waiting to enter add a byte, so hashes of scenes without them stay.
        if (i < s.waitingEntry.size() && s.waitingEntry[i]) mix(&s.waitingEntry[i], 1);
        mix(&s.steer[i], sizeof(SteeringParams));
        // What minds decided: knowledge, state text, cohesion neighbours, memory size.
        if (i < s.knows.size()) {
            mix(s.knows[i].data(), s.knows[i].size() * sizeof(int));
            mix(s.mindState[i].data(), s.mindState[i].size());
            mix(s.cohesion[i].data(), s.cohesion[i].size() * sizeof(int));
            const int hs = s.history[i].size();
            mix(&hs, sizeof hs);
        }
    }
    return h;
}

std::unique_ptr<World> World::create(std::shared_ptr<const Scenario> scenario, std::string* error,
                                     WorldOptions options) {
    std::unique_ptr<World> w(new World());
    w->mScenario = std::move(scenario);
    w->mOptions = options;
    w->mOptions.threads = std::clamp(options.threads, 1, 64);
    const Scenario& sc = *w->mScenario;

    float radius = sc.bodyDefaults.radius;
    for (const AgentDef& a : sc.agents) radius = std::max(radius, a.body.radius);
    w->mNav = NavMesh::build(sc, radius, error);
    if (!w->mNav) return nullptr;
    w->mWalls.build(sc);

    SimState& s = w->mState;
    s.rng.s = sc.params.seed * 0x2545F4914F6CDD1Dull + 0x1234567ull;
    s.environmentText = sc.environmentText;
    s.objects = sc.objects;
    s.locationOpen.assign(sc.locations.size(), 1);
    w->mSight.build(sc);
    permuteAgents(s, std::vector<int>(sc.agents.size(), -1));
    for (size_t i = 0; i < sc.agents.size(); ++i) w->initAgent(i);
    // Goals no path reaches (inside an obstacle, enclosed), said at the start: one line per
    // location, naming the first agent that wants it.
    {
        std::vector<uint8_t> checked(sc.locations.size(), 0);
        std::vector<Vec2> path;
        for (const AgentDef& a : sc.agents) {
            if (!a.mobile || a.goal < 0 || checked[size_t(a.goal)]) continue;
            checked[size_t(a.goal)] = 1;
            const Location& L = sc.locations[size_t(a.goal)];
            if (w->mNav->findPath(a.position, L.position, path) && reaches(path.back(), L)) continue;
            char line[160];
            const float off = path.empty() ? -1.0f : length(path.back() - L.position);
            if (off < 0)
                std::snprintf(line, sizeof line, "no path from agent %d's position", a.id);
            else
                std::snprintf(line, sizeof line, "its nearest reachable point is %.1f m away (agent %d)",
                              double(off), a.id);
            const int agent = int(&a - sc.agents.data());
            w->mStartIssues.push_back({agent, a.goal, "goal \"" + L.name + "\" cannot be reached: " + line});
        }
        // Mobile agents whose spot is off the walkable area (inside an obstacle or a wall,
        // outside the floor): more than the clearance the mesh leaves beyond its edge away.
        const float slack = w->mNav->info().clearanceSlack() + 0.05f;
        for (size_t i = 0; i < sc.agents.size(); ++i) {
            const AgentDef& a = sc.agents[i];
            if (!a.mobile) continue;
            Vec2 q;
            const bool near = w->mNav->nearestPoint(a.position, &q);
            const float off = near ? length(q - a.position) : -1.0f;
            if (near && off <= slack) continue;
            char line[160];
            if (near)
                std::snprintf(line, sizeof line, "agent %d starts %.2f m off the walkable area (inside a wall or "
                              "obstacle, or beyond the floor)", a.id, double(off));
            else
                std::snprintf(line, sizeof line, "agent %d starts more than 2 m from any walkable area", a.id);
            w->mStartIssues.push_back({int(i), -1, line});
        }
    }
    // Minds: facts as the scenario says.
    for (size_t f = 0; f < sc.facts.size(); ++f)
        for (int a : sc.facts[f].knowers) s.knows[a].push_back(int(f));
    w->enterAgents(); // those whose enter frame is 0
    w->measure(); // frame 0's densities (no crossings yet)
    return w;
}

void World::initAgent(size_t i) {
    // Agent i's state before it has moved; the one place that says so (create, and agents
    // an edit adds). The per-agent arrays already have its slot.
    const Scenario& sc = *mScenario;
    SimState& s = mState;
    const AgentDef& a = sc.agents[i];
    s.pos[i] = a.position;
    s.vel[i] = {0, 0};
    s.force[i] = {0, 0};
    s.push[i] = {0, 0};
    s.steer[i] = clampSteering(a.steering);
    s.cohesion[i] = a.cohesionNeighbours;
    s.goal[i] = a.nearestExit ? nearestExit(a.position) : a.goal;
    s.active[i] = 1;
    s.waitingEntry[i] = 0;
    s.arrived[i] = 0;
    s.arrivedFrame[i] = -1;
    s.needPath[i] = 0;
    s.strayed[i] = 0;
    s.waiting[i] = 0;
    s.path[i] = AgentPath{};
    s.stuckAnchor[i] = a.position;
    s.stuckSince[i] = s.frame;
    s.stuck[i] = 0;
    s.queued[i] = 0;
    s.heldFrames[i] = 0;
    s.overlap[i] = 0;
    s.overlapPairs[i] = 0;
    s.numericFault[i] = 0;
    s.mindState[i].clear();
    s.history[i] = History(sc.params.historyLength);
    s.knows[i].clear();
    s.lastDialog[i].clear();
    s.lastDialogFrame[i] = -1;
    s.lastGroupFrame[i] = -1;
    ++s.mindRevision[i];
    s.lastSummary[i].clear();
    s.lastVision[i].clear();
    s.lastReasoning[i].clear();
    if (a.enterFrame >= 0) { // not in the world until it enters (world/entry.cpp)
        s.active[i] = 0;
        s.waitingEntry[i] = 1;
        return;
    }
    if (a.mobile && s.goal[i] >= 0) {
        s.needPath[i] = 1;
        s.pathQueue.push_back(int(i));
    }
}

void permuteAgents(SimState& s, const std::vector<int>& src) {
    permuteSlots(s.pos, src);
    permuteSlots(s.vel, src);
    permuteSlots(s.force, src);
    permuteSlots(s.push, src);
    permuteSlots(s.steer, src);
    permuteSlots(s.cohesion, src);
    permuteSlots(s.goal, src);
    permuteSlots(s.active, src);
    permuteSlots(s.waitingEntry, src);
    permuteSlots(s.arrived, src);
    permuteSlots(s.arrivedFrame, src);
    permuteSlots(s.needPath, src);
    permuteSlots(s.strayed, src);
    permuteSlots(s.waiting, src);
    permuteSlots(s.path, src);
    permuteSlots(s.stuckAnchor, src);
    permuteSlots(s.stuckSince, src);
    permuteSlots(s.stuck, src);
    permuteSlots(s.queued, src);
    permuteSlots(s.heldFrames, src);
    permuteSlots(s.overlap, src);
    permuteSlots(s.overlapPairs, src);
    permuteSlots(s.numericFault, src);
    permuteSlots(s.mindState, src);
    permuteSlots(s.history, src);
    permuteSlots(s.knows, src);
    permuteSlots(s.lastDialog, src);
    permuteSlots(s.lastDialogFrame, src);
    permuteSlots(s.lastGroupFrame, src);
    permuteSlots(s.mindRevision, src);
    permuteSlots(s.lastSummary, src);
    permuteSlots(s.lastVision, src);
    permuteSlots(s.lastReasoning, src);
}

World::~World() = default;

WorkerPool& World::pool() {
    if (!mPool) mPool = std::make_unique<WorkerPool>(mOptions.threads);
    return *mPool;
}

template <class F> void World::parallelFor(F&& f) {
    const int n = int(mState.size());
    // Below 512 agents a frame's share of work is shorter than waking a thread.
    if (mOptions.threads <= 1 || n < 512) {
        f(0, n);
        return;
    }
    // Blocks of 128 agents: a few dozen per thread at 10,000 agents, so the threads finish
    // together, at one atomic increment per block.
    pool().run(n, 128, f);
}

void World::setGoal(int agent, int location) {
    SimState& s = mState;
    if (agent < 0 || agent >= int(s.size())) return;
    s.goal[agent] = location;
    s.arrived[agent] = 0;
    s.stuck[agent] = 0;
    s.queued[agent] = 0;
    s.heldFrames[agent] = 0;
    s.stuckAnchor[agent] = s.pos[agent];
    s.stuckSince[agent] = s.frame;
    s.path[agent] = AgentPath{};
    if (location >= 0 && mScenario->agents[agent].mobile && !s.needPath[agent]) {
        s.needPath[agent] = 1;
        s.pathQueue.push_back(agent);
    }
}

void World::setPosition(int agent, Vec2 position) {
    if (agent < 0 || agent >= int(mState.size())) return;
    mState.pos[agent] = position;
    mState.stuckAnchor[agent] = position;
    mState.stuckSince[agent] = mState.frame;
}

void World::setSteering(int agent, const SteeringParams& params) {
    if (agent >= 0 && agent < int(mState.size())) mState.steer[agent] = clampSteering(params);
}

void World::setCohesion(int agent, const std::vector<int>& neighbours) {
    SimState& s = mState;
    if (agent < 0 || agent >= int(s.size())) return;
    std::vector<int> c;
    for (int j : neighbours)
        if (j >= 0 && j < int(s.size()) && j != agent && std::find(c.begin(), c.end(), j) == c.end())
            c.push_back(j);
    s.cohesion[agent] = std::move(c);
    ++s.mindRevision[agent];
}

void World::setMindState(int agent, std::string state) {
    if (agent < 0 || agent >= int(mState.size())) return;
    mState.mindState[agent] = std::move(state);
    ++mState.mindRevision[agent];
}

void World::tactical() {
    SimState& s = mState;
    const Scenario& sc = *mScenario;
    updateArrivals(sc, s);
    // Agents that left their corridor queue for a new plan.
    for (size_t i = 0; i < s.size(); ++i) {
        if (s.strayed[i] && !s.needPath[i]) {
            s.needPath[i] = 1;
            s.pathQueue.push_back(int(i));
            ++s.counters.strayReplans;
        }
    }
    // The mesh keeps centres only its erosion off walls: corners make up the rest.
    const PathQuery pathQuery{PathQuery{}.cornerMargin + mNav->info().clearanceSlack()};
    int budget = sc.params.pathBudget;
    size_t head = 0;
    mPlanAgents.clear();
    for (; head < s.pathQueue.size() && budget > 0; ++head) {
        const int i = s.pathQueue[head];
        s.needPath[i] = 0;
        const int g = s.goal[i];
        if (g < 0 || !s.active[i]) continue;
        --budget;
        AgentPath& p = s.path[i];
        p.from = s.pos[i];
        p.next = 0;
        p.goal = g;
        ++s.counters.replans;
        mPlanAgents.push_back(i);
    }
    s.pathQueue.erase(s.pathQueue.begin(), s.pathQueue.begin() + long(head));
    // The plans themselves (A* and string pulling, most of this system's time in a big
    // crowd) each write only their agent's path, so they are spread over the threads, each
    // with its own Detour query; which thread plans a path does not change it.
    const int plans = int(mPlanAgents.size());
    mPlanFound.assign(size_t(plans), 0);
    auto plan = [&](int b, int e, int lane) {
        for (int k = b; k < e; ++k) {
            const int i = mPlanAgents[size_t(k)];
            mPlanFound[size_t(k)] = mNav->findPath(s.pos[i], sc.locations[s.goal[i]].position, s.path[i].points, pathQuery, lane);
        }
    };
    // A few plans are shorter than waking a thread.
    if (mOptions.threads > 1 && plans >= 16 && mNav->reserveLanes(mOptions.threads)) {
        pool().runIndexed(plans, 4, plan);
    } else {
        plan(0, plans, 0);
    }
    for (int k = 0; k < plans; ++k) {
        const int i = mPlanAgents[size_t(k)];
        const Location& L = sc.locations[size_t(s.goal[i])];
        if (!mPlanFound[size_t(k)]) {
            // No path: walk straight at the goal; the wall constraint keeps bodies out
            // of walls, and the stuck detector will report it.
            ++s.counters.pathFailures;
            s.path[i].points.assign(1, L.position);
        } else if (!reaches(s.path[i].points.back(), L)) {
            ++s.counters.unreachableGoals;
        }
    }
}

void World::metrics() {
    SimState& s = mState;
    const Scenario& sc = *mScenario;
    const int64_t stuckFrames = int64_t(kStuckSeconds * float(sc.params.fps));
    for (size_t i = 0; i < s.size(); ++i) {
        s.counters.overlapEvents += s.overlapPairs[i];
        s.counters.maxOverlap = std::max(s.counters.maxOverlap, s.overlap[i]);
        s.counters.numericResets += s.numericFault[i];
        if (!s.active[i]) continue;
        const int g = s.goal[i];
        if (s.arrived[i] && g >= 0 && sc.locations[g].exit) {
            s.active[i] = 0;
            s.vel[i] = {0, 0};
            ++s.counters.exited;
            continue;
        }
        // Stuck: wants to move (mobile, has a goal, not there) but has not made
        // kStuckDistance of progress for kStuckSeconds.
        // No progress while bodies ahead held it most of the time is waiting in a queue, not
        // being stuck: told apart so a deadlock shows as stuck and a queue does not.
        const bool wantsToMove = sc.agents[i].mobile && g >= 0 && !s.arrived[i];
        const float dx = s.pos[i].x - s.stuckAnchor[i].x, dy = s.pos[i].y - s.stuckAnchor[i].y;
        if (!wantsToMove || dx * dx + dy * dy > kStuckDistance * kStuckDistance) {
            s.stuckAnchor[i] = s.pos[i];
            s.stuckSince[i] = s.frame;
            s.stuck[i] = 0;
            s.queued[i] = 0;
            s.heldFrames[i] = 0;
            continue;
        }
        s.heldFrames[i] += s.waiting[i];
        const int64_t since = s.frame - s.stuckSince[i];
        if (since < stuckFrames) continue;
        const bool held = 2 * s.heldFrames[i] >= since;
        if (held && !s.queued[i]) {
            s.queued[i] = 1;
            s.stuck[i] = 0;
            ++s.counters.waitingEpisodes;
        } else if (!held && !s.stuck[i]) {
            s.stuck[i] = 1;
            s.queued[i] = 0;
            ++s.counters.stuckEpisodes;
            if (!s.needPath[i]) { // a fresh plan may find a way around
                s.needPath[i] = 1;
                s.pathQueue.push_back(int(i));
            }
        }
    }
}

int World::stuckNow() const {
    int c = 0;
    for (uint8_t f : mState.stuck) c += f;
    return c;
}

int World::waitingNow() const {
    int c = 0;
    for (uint8_t f : mState.queued) c += f;
    return c;
}

void World::step() {
    while (tryStep() == StepResult::Waiting) {
        // Abandoning the wait leaves the frame half done: only for a world that is about to
        // be thrown away (quit, reset).
        if (mAbort && mAbort->load(std::memory_order_relaxed)) return;
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
}

World::StepResult World::tryStep() {
    const Scenario& sc = *mScenario;
    if (!mAwaiting) {
        {
            ScopedTimer t{mTimes, SystemTimes::Commands};
            if (mOptions.schedule == Schedule::Realtime) applyAnswers(false);
        }
        {
            ScopedTimer t{mTimes, SystemTimes::Events};
            fireEvents();
        }
        {
            ScopedTimer t{mTimes, SystemTimes::Decisions};
            decisionTick();
        }
    }
    if (mAwaiting) {
        ScopedTimer t{mTimes, SystemTimes::Decisions};
        if (!applyAnswers(true)) return StepResult::Waiting;
        mAwaiting = false;
    }
    {
        ScopedTimer t{mTimes, SystemTimes::Tactical};
        tactical();
    }
    {
        ScopedTimer t{mTimes, SystemTimes::Operational};
        measureBefore();
        mGrid.build(sc, mState);
        // In agent order: computing neighbours one after another (the grid's slot order) was
        // measured 13% slower at 100,000 agents, as each agent's own state is then read at
        // random, and no faster at 10,000.
        // Each block is integrated right after its forces, while its agents' state is in
        // this core's cache: forces read other agents only from the grid's copy of the
        // frame's start, so an agent moved already changes nothing (compute-then-commit
        // holds). A second pass over all agents cost 0.34 ms of 5 at 10,000 agents and
        // barely split over two threads.
        parallelFor([&](int b, int e) {
            computeForces(sc, mWalls, mGrid, mState, b, e);
            integrate(sc, mWalls, mState, b, e);
        });
    }
    {
        ScopedTimer t{mTimes, SystemTimes::Metrics};
        ++mState.frame;
        enterAgents();
        holdPremovement();
        metrics();
        measure();
    }
    return StepResult::Done;
}

} // namespace crowd::sim

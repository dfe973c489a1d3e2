// Edits of a running world (DESIGN §10): continuing on an edited scenario, and events
// injected now. World members, kept apart from the frame's systems.
#include <algorithm>
#include <cmath>
#include <cstring>


#include "sim/world/world.h"

namespace crowd::sim {

namespace {

bool same(Vec2 a, Vec2 b) { return a.x == b.x && a.y == b.y; }
bool same(const Rect& a, const Rect& b) { return same(a.min, b.min) && same(a.max, b.max); }

template <class T, class F> bool sameList(const std::vector<T>& a, const std::vector<T>& b, F eq) {
    if (a.size() != b.size()) return false;
    for (size_t i = 0; i < a.size(); ++i)
        if (!eq(a[i], b[i])) return false;
    return true;
}

float maxRadius(const Scenario& sc) {
    float r = sc.bodyDefaults.radius;
    for (const AgentDef& a : sc.agents) r = std::max(r, a.body.radius);
    return r;
}

// Whatever the navmesh is built from.
bool sameGeometry(const Scenario& a, const Scenario& b) {
    auto rect = [](const Rect& x, const Rect& y) { return same(x, y); };
    auto wall = [](const Wall& x, const Wall& y) {
        return x.thickness == y.thickness && x.height == y.height &&
               sameList(x.points, y.points, [](Vec2 p, Vec2 q) { return same(p, q); });
    };
    auto obstacle = [](const Obstacle& x, const Obstacle& y) {
        return same(x.center, y.center) && same(x.size, y.size) && x.rotation == y.rotation &&
               x.height == y.height;
    };
    return same(a.bounds, b.bounds) && sameList(a.floor, b.floor, rect) && sameList(a.walls, b.walls, wall) &&
           sameList(a.obstacles, b.obstacles, obstacle) && a.envMesh == b.envMesh &&
           a.environmentGltf == b.environmentGltf && maxRadius(a) == maxRadius(b);
}

bool sameObject(const SceneObject& x, const SceneObject& y) {
    return x.name == y.name && x.kind == y.kind && x.state == y.state && x.description == y.description &&
           same(x.position, y.position) && same(x.size, y.size) && x.elevation == y.elevation &&
           x.facing == y.facing && x.tilt == y.tilt;
}

bool sameSteering(const SteeringParams& a, const SteeringParams& b) {
    return std::memcmp(&a, &b, sizeof a) == 0;
}

// Index i through an old -> new map (-1: gone, or not an index of the map).
int through(const std::vector<int>& to, int i) { return i >= 0 && i < int(to.size()) ? to[size_t(i)] : -1; }

} // namespace

const Perception& World::perception(int agent) const {
    static const Perception none;
    return agent >= 0 && agent < int(mPerceptions.size()) ? mPerceptions[agent] : none;
}

bool World::setScenario(std::shared_ptr<const Scenario> nextPtr, std::string* error, EditReport* report) {
    EditReport rep;
    const Scenario& old = *mScenario;
    const Scenario& next = *nextPtr;
    SimState& s = mState;

    // Geometry first: it is the only part that can fail, and a failure changes nothing.
    std::unique_ptr<NavMesh> nav;
    if (!sameGeometry(old, next)) {
        nav = NavMesh::build(next, maxRadius(next), error);
        if (!nav) return false;
        rep.rebaked = true;
        rep.rebakeMs = nav->info().buildMs;
        rep.polygons = nav->info().polygons;
    }

    // Index maps old → new: agents by id, locations and objects by name, facts by key.
    const size_t n = next.agents.size();
    std::vector<int> agentSrc(n, -1), agentTo(old.agents.size(), -1);
    for (size_t j = 0; j < n; ++j) {
        const int i = old.findAgent(next.agents[j].id);
        agentSrc[j] = i;
        if (i >= 0) agentTo[i] = int(j);
    }
    std::vector<int> locationTo(old.locations.size(), -1);
    for (size_t l = 0; l < old.locations.size(); ++l) locationTo[l] = next.findLocation(old.locations[l].name);
    std::vector<int> factTo(old.facts.size(), -1);
    for (size_t f = 0; f < old.facts.size(); ++f) factTo[f] = next.findFact(old.facts[f].key);
    auto identity = [](const std::vector<int>& to) {
        for (size_t i = 0; i < to.size(); ++i)
            if (to[i] != int(i)) return false;
        return true;
    };
    const bool indicesKept = identity(agentTo) && identity(locationTo) && identity(factTo);
    // A list of indices through a map, dropping the gone ones.
    auto mapList = [](std::vector<int>& list, const std::vector<int>& to) {
        std::vector<int> out;
        for (int a : list)
            if (const int b = through(to, a); b >= 0) out.push_back(b);
        list = std::move(out);
    };
    auto mapAgents = [&](std::vector<int>& list) { mapList(list, agentTo); };

    // Pending decisions carry agent and location indices (in requests already sent); when
    // those move, their answers would land on the wrong agents: drop them (logged).
    if (!indicesKept && !mPending.empty()) {
        rep.droppedRequests = int(mPending.size());
        mPending.clear();
    }

    // Per-agent state, carried over by id; agents new in the edit start as create() starts them.
    for (int i = 0; i < int(old.agents.size()); ++i) rep.removed += agentTo[i] < 0;
    permuteAgents(s, agentSrc);
    permuteSlots(mImages, agentSrc);
    // Perceptions hold agent indices of the old numbering; each agent looks again at its next tick.
    mPerceptions.assign(n, Perception{});
    mapAgents(s.pathQueue);
    for (auto& c : s.cohesion) mapAgents(c);
    for (auto& lines : s.lastDialog) {
        std::vector<DialogLine> kept;
        for (DialogLine& l : lines)
            if (const int b = through(agentTo, l.speaker); b >= 0) kept.push_back({b, std::move(l.text)});
        lines = std::move(kept);
    }
    std::vector<SimState::FactTold> told;
    for (const SimState::FactTold& t : s.factLog) {
        const int f = through(factTo, t.fact), to = through(agentTo, t.to);
        if (f >= 0 && to >= 0) told.push_back({f, through(agentTo, t.from), to, t.frame});
    }
    s.factLog = std::move(told);

    mScenario = nextPtr;
    if (nav) {
        mNav = std::move(nav);
        mWalls.build(next);
    }
    mSight.build(next);

    auto replan = [&](int j) {
        if (!next.agents[j].mobile || s.goal[j] < 0 || !s.active[j]) return;
        s.path[j] = AgentPath{};
        s.arrived[j] = 0;
        if (!s.needPath[j]) {
            s.needPath[j] = 1;
            s.pathQueue.push_back(j);
        }
        ++rep.replans;
    };
    std::vector<uint8_t> movedLocation(next.locations.size(), 0);
    for (size_t l = 0; l < old.locations.size(); ++l)
        if (locationTo[l] >= 0 && !same(old.locations[l].position, next.locations[locationTo[l]].position))
            movedLocation[locationTo[l]] = 1;

    for (size_t j = 0; j < n; ++j) {
        const AgentDef& d = next.agents[j];
        const int i = agentSrc[j];
        if (i < 0) {
            initAgent(j);
            ++rep.added;
            if (s.needPath[j]) ++rep.replans;
            continue;
        }
        const AgentDef& was = old.agents[i];
        // Goals refer to locations by index: follow the name.
        int& g = s.goal[j];
        g = through(locationTo, g);
        if (g < 0) s.path[j] = AgentPath{};
        if (s.path[j].goal >= 0) s.path[j].goal = g;
        // What the edit changed in the definition overrides the running value.
        const int wasGoal = through(locationTo, was.goal);
        if (!same(was.position, d.position)) {
            s.pos[j] = d.position;
            s.stuckAnchor[j] = d.position;
            s.stuckSince[j] = s.frame;
            s.vel[j] = {0, 0};
        }
        if (wasGoal != d.goal) {
            g = d.goal;
            s.stuck[j] = 0;
            s.queued[j] = 0;
            s.heldFrames[j] = 0;
            s.stuckAnchor[j] = s.pos[j];
            s.stuckSince[j] = s.frame;
        }
        // "nearest exit" switched on or off: choose now from where it stands, or take the goal.
        const bool exitChoice = was.nearestExit != d.nearestExit;
        if (exitChoice) {
            g = d.nearestExit ? nearestExit(s.pos[j]) : d.goal;
            s.stuck[j] = 0;
            s.stuckAnchor[j] = s.pos[j];
            s.stuckSince[j] = s.frame;
        }
        if (!sameSteering(was.steering, d.steering)) s.steer[j] = clampSteering(d.steering);
        std::vector<int> wasCohesion = was.cohesionNeighbours;
        mapAgents(wasCohesion);
        if (wasCohesion != d.cohesionNeighbours) s.cohesion[j] = d.cohesionNeighbours, ++s.mindRevision[j];
        if (!d.mobile) s.vel[j] = {0, 0};
        if (s.history[j].capacity() != next.params.historyLength) {
            History h(next.params.historyLength);
            for (const HistoryEvent& e : s.history[j].ordered()) h.push(e);
            s.history[j] = std::move(h);
        }
        if (rep.rebaked || !same(was.position, d.position) || wasGoal != d.goal || exitChoice || was.mobile != d.mobile ||
            (g >= 0 && movedLocation[g]))
            replan(int(j));
        // Knowledge: fact indices follow the keys.
        mapList(s.knows[j], factTo);
    }
    // Who knows a fact at the start: new knowers learn it now, removed ones forget it.
    for (size_t f = 0; f < next.facts.size(); ++f) {
        const int of = old.findFact(next.facts[f].key);
        std::vector<int> before;
        if (of >= 0) {
            before = old.facts[of].knowers;
            mapAgents(before);
            std::sort(before.begin(), before.end());
        }
        const std::vector<int>& after = next.facts[f].knowers;
        for (int a : after)
            if (!std::binary_search(before.begin(), before.end(), a))
                s.knows[a].push_back(int(f)), ++s.mindRevision[a];
        for (int a : before)
            if (!std::binary_search(after.begin(), after.end(), a)) {
                auto& kn = s.knows[a];
                kn.erase(std::remove(kn.begin(), kn.end(), int(f)), kn.end());
                ++s.mindRevision[a];
            }
    }
    for (size_t j = 0; j < n; ++j) {
        std::sort(s.knows[j].begin(), s.knows[j].end());
        s.knows[j].erase(std::unique(s.knows[j].begin(), s.knows[j].end()), s.knows[j].end());
    }

    // Scene-wide state: objects and locations by name; what the edit changed is taken.
    if (old.environmentText != next.environmentText) s.environmentText = next.environmentText;
    std::vector<SceneObject> objects = next.objects;
    for (size_t o = 0; o < next.objects.size(); ++o) {
        const int was = old.findObject(next.objects[o].name);
        if (was >= 0 && was < int(s.objects.size()) && sameObject(old.objects[was], next.objects[o]))
            objects[o] = s.objects[was]; // untouched by the edit: keep what events made of it
    }
    s.objects = std::move(objects);
    std::vector<uint8_t> open(next.locations.size(), 1);
    for (size_t l = 0; l < old.locations.size(); ++l)
        if (locationTo[l] >= 0 && l < s.locationOpen.size()) open[locationTo[l]] = s.locationOpen[l];
    s.locationOpen = std::move(open);
    // Events later than now fire from the new list; earlier ones count as past.
    s.nextEvent = size_t(std::lower_bound(next.events.begin(), next.events.end(), s.frame,
                                          [](const ScheduledEvent& e, int64_t f) { return e.frame < f; }) -
                         next.events.begin());

    log(ScenarioEdited{s.frame, rep.added, rep.removed, rep.rebaked, rep.rebakeMs, rep.replans, rep.droppedRequests});
    if (report) *report = rep;
    return true;
}

bool World::inject(const ScheduledEvent& e, std::string* error) {
    const Scenario& sc = *mScenario;
    auto fail = [&](std::string m) {
        if (error) *error = std::move(m);
        return false;
    };
    switch (e.type) {
    case EventType::ObjectState:
        if (e.object < 0 || e.object >= int(sc.objects.size()))
            return fail("the event names no object of the scene (object " + std::to_string(e.object) + ")");
        break;
    case EventType::Announcement:
        if (!(e.radius > 0)) return fail("an announcement needs a radius > 0 m");
        if (e.speaker >= int(sc.agents.size())) return fail("the announcement's speaker is not an agent of the scene");
        break;
    case EventType::LocationState:
        if (e.location < 0 || e.location >= int(sc.locations.size()))
            return fail("the event names no location of the scene");
        break;
    case EventType::Environment:
        break;
    }
    fireEvent(e, true);
    return true;
}

} // namespace crowd::sim

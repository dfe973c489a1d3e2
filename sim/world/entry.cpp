// Agents entering over time (AgentDef::enterFrame, from the scenario's sources). Before its
// frame an agent is inactive and waiting; at the end of each frame (after integration, before
// the metrics) those due enter, in index order, each at its drawn spot if no active body
// overlaps it there, otherwise at a later frame, deterministically.
#include "sim/world/world.h"

namespace crowd::sim {

void World::enterAgents() {
    const Scenario& sc = *mScenario;
    SimState& s = mState;
    for (size_t i = 0; i < s.size(); ++i) {
        if (!s.waitingEntry[i] || sc.agents[i].enterFrame > s.frame) continue;
        const Vec2 p = s.pos[i];
        const float ri = sc.agents[i].body.radius;
        bool covered = false;
        for (size_t j = 0; j < s.size() && !covered; ++j) {
            if (!s.active[j]) continue;
            const float r = ri + sc.agents[j].body.radius;
            const float dx = s.pos[j].x - p.x, dy = s.pos[j].y - p.y;
            covered = dx * dx + dy * dy < r * r;
        }
        if (covered) {
            ++s.counters.entryDelays;
            continue;
        }
        const AgentDef& a = sc.agents[i];
        s.waitingEntry[i] = 0;
        s.active[i] = 1;
        s.vel[i] = {0, 0};
        s.stuckAnchor[i] = p;
        s.stuckSince[i] = s.frame;
        if (a.nearestExit) s.goal[i] = nearestExit(p);
        s.path[i] = AgentPath{};
        if (a.mobile && s.goal[i] >= 0 && !s.needPath[i]) {
            s.needPath[i] = 1;
            s.pathQueue.push_back(int(i));
        }
        ++s.counters.entered;
    }
}

} // namespace crowd::sim

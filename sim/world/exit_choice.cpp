// Exit choice ("goal": "nearest exit", AgentDef::nearestExit): the exit with the shortest
// path on the navmesh, for evacuation scenes.
#include <cmath>
#include <limits>

#include "sim/world/world.h"

namespace crowd::sim {

int World::nearestExit(Vec2 from) const {
    const Scenario& sc = *mScenario;
    const SimState& s = mState;
    auto open = [&](size_t l) { return l >= s.locationOpen.size() || s.locationOpen[l]; };
    int best = -1, nearest = -1;
    double bestLength = std::numeric_limits<double>::infinity(), nearestDistance = bestLength;
    std::vector<Vec2> points;
    for (int pass = 0; pass < 2 && best < 0 && nearest < 0; ++pass) {
        // Open exits first; when every exit is closed, the closed ones.
        for (size_t l = 0; l < sc.locations.size(); ++l) {
            const Location& L = sc.locations[l];
            if (!L.exit || open(l) == (pass == 1)) continue;
            const double straight = std::hypot(double(L.position.x) - from.x, double(L.position.y) - from.y);
            if (straight < nearestDistance) nearestDistance = straight, nearest = int(l);
            // A path that stops short of the exit (the nearest reachable point) does not count.
            if (!mNav->findPath(from, L.position, points) || points.empty() ||
                std::hypot(double(points.back().x) - L.position.x, double(points.back().y) - L.position.y) > L.radius)
                continue;
            double length = 0;
            Vec2 at = from;
            for (Vec2 p : points) {
                length += std::hypot(double(p.x) - at.x, double(p.y) - at.y);
                at = p;
            }
            if (length < bestLength) bestLength = length, best = int(l); // strict: ties keep the lower index
        }
    }
    return best >= 0 ? best : nearest;
}

} // namespace crowd::sim

// Measurement lines and areas of pedestrian studies (Scenario::measurementLines,
// measurementAreas): crossings per frame and direction, density and mean speed per frame.
// World members run in the Operational and Metrics systems; a scene without any costs nothing.
#include <algorithm>
#include <cmath>

#include "sim/world/world.h"

namespace crowd::sim {

namespace {

/// +1 when the move p0 → p1 crosses segment a → b from its left to its right, -1 for the
/// other way, 0 when it does not cross. A point on the line counts as right of it, so a
/// centre that stops on the line and walks on is counted once.
int crossing(Vec2 a, Vec2 b, Vec2 p0, Vec2 p1) {
    const double dx = double(b.x) - a.x, dy = double(b.y) - a.y;
    const double s0 = dx * (double(p0.y) - a.y) - dy * (double(p0.x) - a.x);
    const double s1 = dx * (double(p1.y) - a.y) - dy * (double(p1.x) - a.x);
    const bool left0 = s0 > 0, left1 = s1 > 0;
    if (left0 == left1) return 0;
    // Where the move meets the line, and whether that lies between a and b.
    const double t = s0 / (s0 - s1);
    const double qx = double(p0.x) + t * (double(p1.x) - p0.x), qy = double(p0.y) + t * (double(p1.y) - p0.y);
    const double u = (qx - a.x) * dx + (qy - a.y) * dy;
    if (u < 0 || u > dx * dx + dy * dy) return 0;
    return left0 ? 1 : -1;
}

} // namespace

void World::measureBefore() {
    if (mScenario->measurementLines.empty()) return;
    mMeasureFrom = mState.pos;
    mMeasureActive = mState.active;
}

void World::measure() {
    const Scenario& sc = *mScenario;
    SimState& s = mState;
    Measurements& m = s.measurements;
    const size_t lines = sc.measurementLines.size(), areas = sc.measurementAreas.size();
    if (lines == 0 && areas == 0 && m.forward.empty() && m.inside.empty()) return;
    // An edit may have changed the lists: totals restart when the number of lines does.
    if (m.forward.size() != lines) {
        m.forwardTotal.assign(lines, 0);
        m.backwardTotal.assign(lines, 0);
    }
    m.forward.assign(lines, 0);
    m.backward.assign(lines, 0);
    if (lines > 0 && mMeasureFrom.size() == s.size()) {
        for (size_t i = 0; i < s.size(); ++i) {
            // Agents that were walking this frame, those that left through an exit included.
            if (!mMeasureActive[i]) continue;
            const Vec2 p0 = mMeasureFrom[i], p1 = s.pos[i];
            if (p0.x == p1.x && p0.y == p1.y) continue;
            for (size_t l = 0; l < lines; ++l) {
                const MeasurementLine& ml = sc.measurementLines[l];
                const int c = crossing(ml.from, ml.to, p0, p1);
                m.forward[l] += c > 0;
                m.backward[l] += c < 0;
            }
        }
    }
    for (size_t l = 0; l < lines; ++l) {
        m.forwardTotal[l] += m.forward[l];
        m.backwardTotal[l] += m.backward[l];
    }
    if (m.densitySum.size() != areas) {
        m.frames = 0;
        m.densitySum.assign(areas, 0.0);
        m.densityMax.assign(areas, 0.0f);
        m.speedSum.assign(areas, 0.0);
        m.agentFrames.assign(areas, 0);
    }
    ++m.frames;
    m.inside.assign(areas, 0);
    m.density.assign(areas, 0.0f);
    m.speed.assign(areas, 0.0f);
    for (size_t k = 0; k < areas; ++k) {
        const Rect& r = sc.measurementAreas[k].rect;
        double speed = 0;
        int n = 0;
        for (size_t i = 0; i < s.size(); ++i) {
            if (!s.active[i]) continue;
            const Vec2 p = s.pos[i];
            if (p.x < r.min.x || p.x > r.max.x || p.y < r.min.y || p.y > r.max.y) continue;
            ++n;
            speed += std::sqrt(double(s.vel[i].x) * s.vel[i].x + double(s.vel[i].y) * s.vel[i].y);
        }
        const double area = (double(r.max.x) - r.min.x) * (double(r.max.y) - r.min.y);
        m.inside[k] = n;
        m.density[k] = area > 0 ? float(n / area) : 0.0f;
        m.speed[k] = n ? float(speed / n) : 0.0f;
        m.densitySum[k] += m.density[k];
        m.densityMax[k] = std::max(m.densityMax[k], m.density[k]);
        m.speedSum[k] += speed;
        m.agentFrames[k] += n;
    }
}

} // namespace crowd::sim

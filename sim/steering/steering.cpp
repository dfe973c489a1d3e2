#include "sim/steering/steering.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace crowd::sim {

namespace {

// Bit k set where slot k is a threat (t[k] != 0) or nearer than √near2 (d2[k] < near2), for
// k < m ≤ 64. The sparse pass walks the set bits: a test and branch per slot cost as much
// as the dense pass that fills t and d2.
uint64_t keptBits(const float* t, const float* d2, float near2, int m) {
    uint64_t bits = 0;
    int k = 0;
#if defined(__SSE2__)
    const __m128 zero = _mm_setzero_ps(), n2 = _mm_set1_ps(near2);
    for (; k + 4 <= m; k += 4) {
        const __m128 kept = _mm_or_ps(_mm_cmpneq_ps(_mm_loadu_ps(t + k), zero),
                                      _mm_cmplt_ps(_mm_loadu_ps(d2 + k), n2));
        bits |= uint64_t(_mm_movemask_ps(kept)) << k;
    }
#endif
    for (; k < m; ++k) bits |= uint64_t(t[k] != 0.0f || d2[k] < near2) << k;
    return bits;
}

struct Threat {
    float t;      // time to collision [s]
    Vec2 xj, vj;  // the neighbour's position and velocity
    float rj;
    bool overlapping;
};

// j is one of i's cohesion neighbours or i one of j's (the lists are short; minds change
// them only between frames, so reading another agent's list here is safe). jGrouped: j's
// list is not empty (from the grid), so an empty one is not fetched from memory.
bool partners(const SimState& s, int i, int j, bool jGrouped) {
    for (int k : s.cohesion[size_t(i)])
        if (k == j) return true;
    if (!jGrouped) return false;
    for (int k : s.cohesion[size_t(j)])
        if (k == i) return true;
    return false;
}

// f without its component against the unit direction `dir` (what avoidance forces keep for
// a walking agent: they steer it, the headway rule brakes it).
Vec2 withoutBackward(Vec2 f, Vec2 dir) {
    const float against = dot(f, dir);
    return against < 0 ? f - dir * against : f;
}

} // namespace

// ---------------------------------------------------------------- AgentGrid

int AgentGrid::cellX(float x) const {
    return std::clamp(int((x - mOrigin.x) * mInvCell), 0, mNx - 1);
}
int AgentGrid::cellY(float y) const {
    return std::clamp(int((y - mOrigin.y) * mInvCell), 0, mNy - 1);
}

void AgentGrid::layout(const Scenario& sc, float cell) {
    mInvCell = 1.0f / cell;
    mOrigin = sc.bounds.min;
    mNx = std::max(1, int(std::ceil((sc.bounds.max.x - sc.bounds.min.x) * mInvCell)));
    mNy = std::max(1, int(std::ceil((sc.bounds.max.y - sc.bounds.min.y) * mInvCell)));
}

int AgentGrid::countCells(const SimState& s) {
    const int cells = mNx * mNy;
    const int n = int(s.size());
    mStart.assign(cells + 1, 0);
    mCellOf.resize(n);
    int fullest = 0;
    for (int i = 0; i < n; ++i) {
        if (!s.active[i]) {
            mCellOf[i] = -1;
            continue;
        }
        const int c = cellY(s.pos[i].y) * mNx + cellX(s.pos[i].x);
        mCellOf[i] = c;
        fullest = std::max(fullest, ++mStart[c + 1]);
    }
    return fullest;
}

float AgentGrid::scanRange(Vec2 p, float range) const {
    // Shrink the disc by the square root of how many times too many slots it meets (the
    // count scales with its area), a few times: about the kScanCap nearest remain.
    for (int pass = 0; pass < 6; ++pass) {
        int count = 0;
        forEachRun(p, range, [&](int b, int e) { count += e - b; });
        if (count <= steer::kScanCap) break;
        range *= 0.95f * std::sqrt(float(steer::kScanCap) / float(count));
    }
    return range;
}

void AgentGrid::prefetch(Vec2 p, float range) const {
    const int y0 = cellY(p.y - range), y1 = cellY(p.y + range);
    const int x0 = cellX(p.x - range), x1 = cellX(p.x + range);
    for (int cy = y0; cy <= y1; ++cy) {
        const int row = cy * mNx;
        const int b = mStart[row + x0], e = mStart[row + x1 + 1];
        if (b >= e) continue;
        for (const float* a : {mX.data(), mY.data(), mVx.data(), mVy.data(), mRadius.data()}) {
            __builtin_prefetch(a + b);
            __builtin_prefetch(a + e - 1);
        }
        __builtin_prefetch(mAgent.data() + b);
        __builtin_prefetch(mAgent.data() + e - 1);
    }
}

void AgentGrid::build(const Scenario& sc, const SimState& s) {
    using namespace steer;
    layout(sc, kGridCell);
    int fullest = countCells(s);
    // A crowd denser than any real one (agents spawned on top of each other, a room filled
    // beyond its capacity): refine the cells until the fullest holds about kDenseTarget,
    // within kMinGridCell and kMaxGridCells. Real crowds (at most about 8 P/m², 200 in a
    // cell) never get here, so their scans, and results, are those of the 5 m grid.
    mDense = fullest > kDenseCell;
    if (mDense) {
        const float area = (sc.bounds.max.x - sc.bounds.min.x) * (sc.bounds.max.y - sc.bounds.min.y);
        const float coarsest = std::sqrt(std::max(area, 0.0f) / float(kMaxGridCells));
        float cell = kGridCell;
        for (int pass = 0; pass < 4 && fullest > 4 * kDenseTarget; ++pass) {
            const float next = std::max({cell * std::sqrt(float(kDenseTarget) / float(fullest)), kMinGridCell, coarsest});
            if (next >= cell) break;
            cell = next;
            layout(sc, cell);
            fullest = countCells(s);
        }
    }
    const int cells = mNx * mNy;
    const int n = int(s.size());
    for (int c = 0; c < cells; ++c) mStart[c + 1] += mStart[c];
    const int m = mStart[cells];
    mAgent.resize(m);
    for (auto* v : {&mX, &mY, &mVx, &mVy, &mRadius, &mFree}) v->resize(m);
    mMobile.resize(m);
    mGrouped.resize(m);
    // Stable fill (ascending agent index within a cell) keeps scans in a fixed order.
    mFill.assign(mStart.begin(), mStart.end() - 1);
    mSlotOf.resize(size_t(n));
    for (int i = 0; i < n; ++i) {
        const int c = mCellOf[i];
        mSlotOf[size_t(i)] = -1;
        if (c < 0) continue;
        const int k = mFill[c]++;
        mSlotOf[size_t(i)] = k;
        mAgent[k] = i;
        mX[k] = s.pos[i].x;
        mY[k] = s.pos[i].y;
        mVx[k] = s.vel[i].x;
        mVy[k] = s.vel[i].y;
        mRadius[k] = sc.agents[i].body.radius;
        mFree[k] = std::min(sc.agents[i].body.preferredSpeed, s.steer[i].maxSpeed);
        mMobile[k] = sc.agents[i].mobile ? 1 : 0;
        mGrouped[k] = s.cohesion[size_t(i)].empty() ? 0 : 1;
    }
}

// ---------------------------------------------------------------- WallSet

void WallSet::build(const Scenario& sc) {
    mSegments.clear();
    for (const Wall& w : sc.walls)
        for (size_t i = 0; i + 1 < w.points.size(); ++i)
            mSegments.push_back({w.points[i], w.points[i + 1], w.thickness * 0.5f});
    for (const Obstacle& o : sc.obstacles) {
        const auto c = obstacleCorners(o);
        for (int k = 0; k < 4; ++k) mSegments.push_back({c[k], c[(k + 1) % 4], 0.0f});
    }
    // Outer boundary: the bounds, or the outline of the union of floor rectangles.
    std::vector<Rect> floors = sc.floor;
    if (floors.empty()) floors.push_back(sc.bounds);
    auto inside = [&](Vec2 p) {
        for (const Rect& r : floors)
            if (p.x > r.min.x && p.x < r.max.x && p.y > r.min.y && p.y < r.max.y) return true;
        return false;
    };
    for (const Rect& r : floors) {
        const Vec2 c[4] = {r.min, {r.max.x, r.min.y}, r.max, {r.min.x, r.max.y}};
        const Vec2 outward[4] = {{0, -1}, {1, 0}, {0, 1}, {-1, 0}};
        for (int k = 0; k < 4; ++k) {
            const Vec2 a = c[k], b = c[(k + 1) % 4];
            const bool horizontal = (k % 2) == 0;
            // Split the edge where other rectangles' edges cross it; keep the pieces whose
            // outer side is not floor.
            std::vector<float> cuts = {0.0f, 1.0f};
            const float lo = horizontal ? std::min(a.x, b.x) : std::min(a.y, b.y);
            const float hi = horizontal ? std::max(a.x, b.x) : std::max(a.y, b.y);
            for (const Rect& o : floors) {
                for (float v : horizontal ? std::array<float, 2>{o.min.x, o.max.x}
                                          : std::array<float, 2>{o.min.y, o.max.y}) {
                    if (v > lo && v < hi) {
                        const float av = horizontal ? a.x : a.y, bv = horizontal ? b.x : b.y;
                        cuts.push_back((v - av) / (bv - av));
                    }
                }
            }
            std::sort(cuts.begin(), cuts.end());
            for (size_t q = 0; q + 1 < cuts.size(); ++q) {
                if (cuts[q + 1] - cuts[q] < 1e-6f) continue;
                const Vec2 p0 = a + (b - a) * cuts[q], p1 = a + (b - a) * cuts[q + 1];
                const Vec2 mid = (p0 + p1) * 0.5f + outward[k] * 1e-3f;
                if (!inside(mid)) mSegments.push_back({p0, p1, 0.0f});
            }
        }
    }

    mOrigin = {sc.bounds.min.x - 1.0f, sc.bounds.min.y - 1.0f};
    mNx = std::max(1, int(std::ceil((sc.bounds.max.x - sc.bounds.min.x + 2.0f) / mCell)));
    mNy = std::max(1, int(std::ceil((sc.bounds.max.y - sc.bounds.min.y + 2.0f) / mCell)));
    std::vector<std::vector<int>> cells(size_t(mNx) * mNy);
    constexpr float kMargin = 1.0f; // covers body radius + force range with room to spare
    for (int i = 0; i < int(mSegments.size()); ++i) {
        const Segment& sg = mSegments[i];
        const float m = kMargin + sg.halfThickness;
        const int x0 = std::clamp(int((std::min(sg.a.x, sg.b.x) - m - mOrigin.x) / mCell), 0, mNx - 1);
        const int x1 = std::clamp(int((std::max(sg.a.x, sg.b.x) + m - mOrigin.x) / mCell), 0, mNx - 1);
        const int y0 = std::clamp(int((std::min(sg.a.y, sg.b.y) - m - mOrigin.y) / mCell), 0, mNy - 1);
        const int y1 = std::clamp(int((std::max(sg.a.y, sg.b.y) + m - mOrigin.y) / mCell), 0, mNy - 1);
        for (int y = y0; y <= y1; ++y)
            for (int x = x0; x <= x1; ++x) {
                // Only cells the thickened segment really comes near (long diagonal walls).
                const Vec2 cc = {mOrigin.x + (x + 0.5f) * mCell, mOrigin.y + (y + 0.5f) * mCell};
                const float reach = m + mCell * 0.70711f;
                const Vec2 q = closestPointOnSegment(cc, sg.a, sg.b);
                if (dot(cc - q, cc - q) <= reach * reach) cells[size_t(y) * mNx + x].push_back(i);
            }
    }
    mStart.assign(cells.size() + 1, 0);
    mItems.clear();
    for (size_t c = 0; c < cells.size(); ++c) {
        mStart[c] = int(mItems.size());
        mItems.insert(mItems.end(), cells[c].begin(), cells[c].end());
    }
    mStart[cells.size()] = int(mItems.size());
}

bool WallSet::blocks(Vec2 a, Vec2 b) const {
    int n = 0;
    const int* items = near(a, &n);
    for (int k = 0; k < n; ++k) {
        const Segment& sg = mSegments[size_t(items[k])];
        const float h = std::max(sg.halfThickness, 1e-3f); // obstacle edges: a line
        if (segmentSegmentDist2(a, b, sg.a, sg.b) < h * h) return true;
    }
    return false;
}

const int* WallSet::near(Vec2 p, int* count) const {
    const int x = std::clamp(int((p.x - mOrigin.x) / mCell), 0, mNx - 1);
    const int y = std::clamp(int((p.y - mOrigin.y) / mCell), 0, mNy - 1);
    const int c = y * mNx + x;
    *count = mStart[c + 1] - mStart[c];
    return mItems.data() + mStart[c];
}

// ---------------------------------------------------------------- forces

void computeForces(const Scenario& sc, const WallSet& walls, const AgentGrid& grid, SimState& s,
                   int begin, int end) {
    using namespace steer;
    const float dt = 1.0f / float(sc.params.fps);
    for (int i = begin; i < end; ++i) {
        if (i + 2 < end) {
            // What the agent after next reads at random: its neighbours' slots and its next
            // waypoint (one agent's work is shorter than a trip to memory). At 100,000
            // agents these misses were a quarter of the time; at 10,000 they cost nothing.
            const int n = i + 2;
            if (s.active[n] && !grid.dense()) grid.prefetch(s.pos[n], kPamRange); // dense: cells of 0.1 m
            const AgentPath& pn = s.path[size_t(n)];
            if (size_t(pn.next) < pn.points.size()) __builtin_prefetch(pn.points.data() + pn.next);
        }
        s.force[i] = {0, 0};
        s.overlap[i] = 0;
        s.overlapPairs[i] = 0;
        s.push[i] = {0, 0};
        s.strayed[i] = 0;
        s.waiting[i] = 0;
        if (!s.active[i]) continue;
        const AgentDef& def = sc.agents[i];
        const SteeringParams& d = s.steer[i];
        const Vec2 x = s.pos[i], v = s.vel[i];
        const float ri = def.body.radius;

        // Path following with arrival (DESIGN §4: ê = (w − ℓ)/‖w − ℓ‖, relaxation form).
        Vec2 vPref = {0, 0};
        Vec2 goalDir = {0, 0}; // unit direction to the current waypoint, if any
        bool hasGoalDir = false;
        float wantSpeed = 0;   // desired speed before the headway rule [m/s]
        Vec2 aim = x, planFrom = x; // the waypoint walked at; where its plan began
        const int g = s.goal[i];
        if (def.mobile && g >= 0 && s.frame >= def.startFrame) { // premovement: stands until then
            const Location& L = sc.locations[g];
            // Arrival itself is decided by updateArrivals() before this system runs.
            if (!s.arrived[i]) {
                AgentPath& p = s.path[i];
                Vec2 target = L.position;
                bool final = true;
                if (p.goal == g && !p.points.empty()) {
                    const int last = int(p.points.size()) - 1;
                    while (p.next < last) {
                        const Vec2 w = p.points[p.next];
                        const float dw = length(w - x);
                        const bool passed = dw < 1.5f && dot(x - w, p.points[p.next + 1] - w) > 0;
                        if (dw < kWaypointReach || passed) ++p.next;
                        else break;
                    }
                    target = p.points[p.next];
                    final = p.next == last;
                    const Vec2 prev = p.next == 0 ? p.from : p.points[p.next - 1];
                    const Vec2 q = closestPointOnSegment(x, prev, target);
                    if (length(x - q) > kStrayDistance) s.strayed[i] = 1;
                }
                const Vec2 e = target - x;
                const float dist = length(e);
                if (dist > 1e-4f) {
                    goalDir = e * (1.0f / dist);
                    hasGoalDir = true;
                }
                aim = target;
                planFrom = p.goal == g ? p.from : Vec2{1e9f, 1e9f}; // no plan: far from any
                float speed = std::min(def.body.preferredSpeed, d.maxSpeed);
                if (final && !L.exit) speed *= std::min(1.0f, dist / std::max(1.0f, L.radius));
                if (dist > 1e-4f) vPref = e * (speed / dist);
                wantSpeed = speed;
            }
        }
        // PAM predicts with the unconstrained desired velocity; the headway rule below then
        // caps the speed path following aims at.
        const Vec2 fGoal0 = def.mobile ? (vPref - v) * (d.pathFollowing / kRelaxation) : Vec2{0, 0};

        // Neighbours: separation and overlap measurement at short range, PAM threats
        // up to kPamRange. PAM predicts with the desired velocity v + Δt f^γ (Karamouzas).
        const Vec2 vDes = v + fGoal0 * dt;
        const float sDes = length(vDes);
        const bool hasHeading = sDes > 1e-3f;
        const Vec2 heading = hasHeading ? vDes * (1.0f / sDes) : Vec2{0, 0};
        Threat threats[kPamMaxThreats];
        int nThreats = 0;
        Vec2 fSep = {0, 0};
        Vec2 push = {0, 0}; // position correction out of overlapping bodies [m]
        int pushes = 0;
        float maxOverlap = 0;
        int overlapPairs = 0;
        const float sepReach = ri + 0.5f + kSeparationRange; // 0.5: largest body radius
        const bool headway = hasGoalDir && wantSpeed > 0;
        // Walls and obstacles: push away from the nearest point of each segment near us.
        // The same pass finds the nearest wall point on each side of the way (not behind
        // the agent): their distance is the width of the opening it walks through.
        Vec2 fWall = {0, 0};
        Vec2 sideQ[2] = {{0, 0}, {0, 0}}; // nearest wall point left, right of the way
        float sideGap[2] = {kNarrowReach, kNarrowReach}, sideHalf[2] = {0, 0};
        float wallGap = kWallRange; // to the nearest wall, up to kWallRange [m]
        walls.forEachNear(x, [&](const WallSet::Segment& sg, Vec2 q, Vec2 dv, float dl) {
            if (dl < 1e-6f) return;
            const float gap = dl - sg.halfThickness - ri;
            wallGap = std::min(wallGap, gap);
            if (gap < kWallRange) fWall += dv * (kWallForce * (1.0f - gap / kWallRange) / dl);
            const float centreGap = dl - sg.halfThickness;
            if (headway && centreGap < kNarrowReach && dot(dv, goalDir) < 0.2f * dl) {
                const int side = cross(goalDir, dv) > 0 ? 1 : 0; // wall on our right: 1
                if (centreGap < sideGap[side]) sideGap[side] = centreGap, sideQ[side] = q, sideHalf[side] = sg.halfThickness;
            }
        });
        // Walls steer, they do not brake: the part of their push against the way the agent
        // wants to go is dropped. Otherwise a door jamb's push (up to W_o) beats the drive
        // (about 2.7 m/s²) and an agent stops in front of an opening it fits through; the
        // hard wall constraint in integrate() keeps bodies out of walls on its own.
        if (hasGoalDir) {
            fWall = withoutBackward(fWall, goalDir);
            // Pressed against a wall that stands between it and its waypoint (a crowd pushed
            // it back past the corner it had rounded, or beside a door on a straight plan):
            // plan again from here, around the wall. Only once it is kReplanMove from where
            // its plan began: a plan that cannot do better is not made every frame, and the
            // bodies pressed beside a door do not all replan into it at once (at a 0.5 m
            // door, replanning each half second cut the flow by a third).
            if (wallGap < kWallTouch && dist2(x, planFrom) > kReplanMove * kReplanMove && walls.blocks(x, aim))
                s.strayed[i] = 1;
        }
        // In a narrow passage people close up: the time gap they accept shrinks (and the
        // door's flow exceeds what the open corridor's fundamental diagram would give, as
        // bottleneck experiments measure). Elsewhere T fits Weidmann's diagram.
        const bool narrow = sideGap[0] < kNarrowReach && sideGap[1] < kNarrowReach &&
                            length(sideQ[0] - sideQ[1]) - sideHalf[0] - sideHalf[1] < kNarrowWidth;
        const float headT = narrow ? kNarrowHeadwayTime : kHeadwayTime;
        // Headway (time-gap rule): the free distance ahead sets the speed, so only bodies
        // within reach of a gap of g0 + v T matter.
        const float headReach = ri + 0.5f + kHeadwayGap + wantSpeed * kHeadwayTime;
        const float headReach2 = headReach * headReach;
        Vec2 vTarget = vPref; // desired velocity after the headway rule [m/s]
        bool pressed = false; // a body in front is (nearly) touching
        // Overtaking: the body ahead that caps the speed most (its slot, its cap) and whether
        // a body walks beside the way on the left (0) or the right (1), where one would pass.
        int leader = -1;
        float leaderCap = 0;
        bool sideBusy[2] = {false, false};
        // On a refined grid (a crowd packed beyond any real density) everything shrinks to
        // about the kScanCap nearest slots: there the nearest bodies are all that matter,
        // as with RVO2's and ORCA's K nearest neighbours.
        const float range = grid.dense() ? grid.scanRange(x, kPamRange) : kPamRange;
        const float scanReach = std::min(range, std::max(sepReach, headway ? headReach : 0.0f));
        const float scanReach2 = scanReach * scanReach;
        const float sepReach2 = sepReach * sepReach;
        const float fovCos2 = hasHeading ? kPamFovCos * kPamFovCos : 0.0f;
        // Static agents never evade, nor do agents in their premovement time (they stand:
        // see below); those walking by do the avoiding.
        const float horizon = def.mobile && s.frame >= def.startFrame ? kPamHorizon : -1.0f;
        const int* ag = grid.agent();
        const float *gx = grid.x(), *gy = grid.y(), *gvx = grid.vx(), *gvy = grid.vy(),
                    *gr = grid.radius();
        const uint8_t* gm = grid.mobile();
        const uint8_t* gg = grid.grouped();
        float tc[64], d2s[64]; // per slot: 1 if a threat; squared distance
        // A walker's threats lie inside its field of view, and all it separates from or
        // follows within scanReach, so the cells wholly behind both are not visited (the
        // same slots are kept, in the same order). Those who do not evade need only scanReach.
        const float behindCut = std::max(scanReach, -kPamFovCos * range) + 0.05f; // 5 cm for rounding
        const bool clipBehind = hasHeading && horizon > 0.0f;
        const float scanned = horizon > 0.0f ? range : scanReach;
        grid.forEachRunAhead(x, scanned, clipBehind ? heading : Vec2{0, 0}, behindCut, [&](int b0, int e0) {
            for (int b = b0; b < e0; b += 64) {
                const int m = std::min(64, e0 - b);
                // Dense pass, branch-free (chained float selects, which GCC if-converts) so it
                // vectorises: is each slot a PAM threat? A ray–disc test of the desired
                // velocity against the slot's velocity, disc radius r_i + r_j + personal
                // space. It collides before the horizon H iff it is inside the disc already
                // (c ≤ 0), or it approaches (b < 0) with a real root t = (−b − √disc)/2a < H,
                // i.e. √disc > −b − 2aH: no square root or division needed here; the sparse
                // pass computes t for the few threats.
                for (int k = 0; k < m; ++k) {
                    const float px = x.x - gx[b + k], py = x.y - gy[b + k];
                    const float d2 = px * px + py * py;
                    const float ahead = -(px * heading.x + py * heading.y);
                    const float behind = ahead * ahead - fovCos2 * d2; // > 0: outside 200°
                    const float R = ri + gr[b + k] + kPamPersonalSpace;
                    const float wx = vDes.x - gvx[b + k], wy = vDes.y - gvy[b + k];
                    const float a = wx * wx + wy * wy;
                    const float bq = 2.0f * (px * wx + py * wy);
                    const float c = d2 - R * R;
                    const float disc = bq * bq - 4.0f * a * c;
                    const float rhs = -bq - 2.0f * a * horizon;
                    float hit = rhs < 0.0f ? 1.0f : (disc > rhs * rhs ? 1.0f : 0.0f);
                    hit = bq < 0.0f ? hit : 0.0f;
                    hit = a > 1e-8f ? hit : 0.0f;
                    hit = disc > 0.0f ? hit : 0.0f;
                    hit = c <= 0.0f ? 1.0f : hit;
                    hit = horizon > 0.0f ? hit : 0.0f;
                    hit = d2 <= range * range ? hit : 0.0f;
                    hit = ahead < 0.0f ? (behind > 0.0f ? 0.0f : hit) : hit;
                    tc[k] = hit;
                    d2s[k] = d2;
                }
                // Sparse pass: the few slots that are threats or close enough to separate
                // (about 3 of the 80 scanned in the bench's crowd), in ascending order.
                for (uint64_t bits = keptBits(tc, d2s, scanReach2, m); bits; bits &= bits - 1) {
                    const int k = std::countr_zero(bits);
                    const int j = ag[b + k];
                    if (j == i) continue;
                    const Vec2 xj = {gx[b + k], gy[b + k]};
                    const float rj = gr[b + k], rr = ri + rj;
                    const float d2 = d2s[k];
                    if (headway && d2 < headReach2 && d2 > 1e-12f) {
                        // A body ahead caps the speed toward it at (gap − g0)/T: the target
                        // velocity is projected onto that half-plane, so it slows behind
                        // someone it follows and slides past someone to the side of its way.
                        const float dist = std::sqrt(d2);
                        const Vec2 u = (xj - x) * (1.0f / dist);
                        const float toward = dot(vTarget, u);
                        const float allowed = std::max(0.0f, (dist - rr - kHeadwayGap) / headT);
                        // Cohesion partners (either way) walk as one group: one pulled in
                        // front of the other must not stop it.
                        const float ahead = dot(u, goalDir);
                        if (ahead > kHeadwayCone && toward > allowed && !partners(s, i, j, gg[b + k] != 0)) {
                            vTarget = vTarget - u * (toward - allowed);
                            if (leader < 0 || allowed < leaderCap) leader = b + k, leaderCap = allowed;
                        }
                        const Vec2 dj = xj - x;
                        const float lon = dot(dj, goalDir), lat = cross(goalDir, dj);
                        if (lon > -kPassBehind && std::fabs(lat) > kPassClear && std::fabs(lat) < kPassWidth)
                            sideBusy[lat > 0 ? 0 : 1] = true;
                        // Pressed against a body in front or beside (up to about 105° off the
                        // way): the way is occupied.
                        if (ahead > -0.25f && dist - rr < kWaitingContact) pressed = true;
                    }
                    if (d2 < sepReach2) {
                        const float dist = std::sqrt(d2);
                        const float gap = dist - rr;
                        if (j > i && gap < 0) {
                            maxOverlap = std::max(maxOverlap, -gap);
                            if (-gap > kOverlapReport) ++overlapPairs;
                        }
                        // Coincident centres: split by index so the pair separates
                        // deterministically.
                        const Vec2 n = dist > 1e-6f ? (x - xj) * (1.0f / dist)
                                                    : Vec2{i < j ? 1.0f : -1.0f, 0};
                        // A walking agent keeps its distance from bodies ahead; the ones
                        // behind keep theirs (separation from them would push it forward).
                        if (gap < kSeparationRange && !(headway && dot(n, goalDir) > 0))
                            fSep += n * (std::exp((kSeparationRange - gap) / kSeparationScale) - 1.0f);
                        // Overlap is resolved by position (half each; all of it against a
                        // body that does not move), applied in integrate(). It is measured
                        // where both bodies will be after this frame's step at their present
                        // velocities, so the step does not open a new overlap.
                        const Vec2 ahead = (x - xj) + (v - Vec2{gvx[b + k], gvy[b + k]}) * dt;
                        const float da = length(ahead);
                        if (da < rr + kPushSkin) {
                            const Vec2 na = da > 1e-6f ? ahead * (1.0f / da) : n;
                            push += na * ((rr + kPushSkin - da) * (gm[b + k] ? kPushShare : 1.0f));
                            ++pushes;
                        }
                    }
                    if (tc[k] == 0.0f) continue;
                    Threat th{0.0f, xj, {gvx[b + k], gvy[b + k]}, rj, d2 < rr * rr};
                    {
                        const float px = x.x - xj.x, py = x.y - xj.y;
                        const float R = rr + kPamPersonalSpace;
                        const float wx = vDes.x - th.vj.x, wy = vDes.y - th.vj.y;
                        const float a = wx * wx + wy * wy, bq = 2.0f * (px * wx + py * wy);
                        const float c = d2 - R * R;
                        if (c > 0) th.t = (-bq - std::sqrt(bq * bq - 4.0f * a * c)) / (2.0f * a);
                    }
                    // Keep the kPamMaxThreats most imminent (insertion into a sorted array;
                    // ties keep scan order, which the grid fixes).
                    int q = nThreats < kPamMaxThreats ? nThreats++ : kPamMaxThreats;
                    if (q == kPamMaxThreats) {
                        if (th.t >= threats[kPamMaxThreats - 1].t) continue;
                        q = kPamMaxThreats - 1;
                    }
                    while (q > 0 && threats[q - 1].t > th.t) {
                        threats[q] = threats[q - 1];
                        --q;
                    }
                    threats[q] = th;
                }
            }
        });
        // Density-aware speed (after Tordeux et al. 2016's collision-free speed model): the
        // approach to each body ahead is capped at (s − g0)/T, s the gap between surfaces.
        Vec2 fGoal = fGoal0;
        // Held behind someone who walks slower by nature (its free speed lower than this
        // agent's by kOvertakeMargin, the same way), with room beside it: step out and pass,
        // on the left if both sides are free (the mirror of keeping right), on the side away
        // from it if it walks off the line. Not in a narrow passage, not beside a wall, not
        // behind someone as fast (a queue), where passing gains nothing.
        if (headway && leader >= 0 && !narrow) {
            const Vec2 vj = {gvx[leader], gvy[leader]};
            if (grid.freeSpeed()[leader] + kOvertakeMargin < wantSpeed && dot(vj, goalDir) > 0) {
                const Vec2 dj = Vec2{gx[leader], gy[leader]} - x;
                const float lat = cross(goalDir, dj); // > 0: it is left of the way
                int side = lat > kPassClear ? 1 : 0;                   // 0 left, 1 right
                auto open = [&](int sd) { return !sideBusy[sd] && sideGap[sd] > kPassWall; };
                if (!open(side)) side = 1 - side;
                if (open(side)) {
                    const Vec2 left = {-goalDir.y, goalDir.x};
                    vTarget += left * (side == 0 ? kOvertakeSpeed : -kOvertakeSpeed);
                }
            }
        }
        if (headway) {
            fGoal = (vTarget - v) * (d.pathFollowing / kRelaxation);
            if (pressed || dot(vTarget, goalDir) < kWaitingShare * wantSpeed) s.waiting[i] = 1;
        }
        if (headway) { // separation steers a walking agent, it does not brake it
            fSep = withoutBackward(fSep, goalDir);
        }
        // Several overlaps at once are averaged (Jacobi with constraint averaging): summed,
        // pushes from opposite sides overshoot and a squeezed body oscillates.
        s.push[i] = def.mobile && pushes ? push * (1.0f / float(pushes)) : Vec2{0, 0};
        s.overlap[i] = maxOverlap;
        s.overlapPairs[i] = uint8_t(std::min(overlapPairs, 255));

        // PAM evasive forces (Karamouzas et al. 2009), summed over the threats.
        Vec2 fPam = {0, 0};
        const float dMin = ri + kPamPersonalSpace;
        const float dMax = std::max(kPamDMid + 0.1f, kPamHorizon * d.maxSpeed);
        float weight = 1.0f;
        for (int k = 0; k < nThreats; ++k, weight *= kPamFalloff) {
            const Threat& th = threats[k];
            const Vec2 ci = x + vDes * th.t, cj = th.xj + th.vj * th.t;
            Vec2 n = ci - cj;
            const float nl = length(n);
            if (nl > 1e-6f) n = n * (1.0f / nl);
            else { // head-on at the predicted instant: dodge to the right of the heading
                n = hasHeading ? Vec2{heading.y, -heading.x} : Vec2{1, 0};
            }
            // Oncoming threats: a keep-right bias turns symmetric head-on encounters into
            // sidesteps instead of mutual braking; it is what lets counter-flows form lanes.
            if (hasHeading && dot(th.vj, heading) < 0) {
                n += Vec2{heading.y, -heading.x} * kPamKeepRight;
                const float l = length(n);
                if (l > 1e-6f) n = n * (1.0f / l);
            }
            // Crossing threats: give way to the one coming from the right (it is the
            // chirality that breaks a mirror-symmetric encounter, which would otherwise
            // creep face to face as both dodge alike).
            else if (hasHeading) {
                const Vec2 dj = th.xj - x;
                if (dj.x * heading.y - dj.y * heading.x > 0) { // j on our right
                    n = n - heading * kPamYield;
                    const float l = length(n);
                    if (l > 1e-6f) n = n * (1.0f / l);
                }
            }
            const float D = sDes * th.t + std::max(nl - ri - th.rj, 0.0f);
            float mag = 0;
            if (D < dMin) mag = kPamForce * dMin / std::max(D, 0.01f);
            else if (D < kPamDMid) mag = kPamForce;
            else if (D < dMax) mag = kPamForce * (dMax - D) / (dMax - kPamDMid);
            fPam += n * (mag * (th.overlapping ? 1.0f : weight));
        }

        // Cohesion and alignment over the listed neighbours κⁿ.
        Vec2 fCoh = {0, 0}, meanVel = {0, 0};
        int nCoh = 0;
        for (int j : s.cohesion[i]) {
            // From the grid's copy: j may be integrated already this frame.
            const int k = s.active[j] ? grid.slotOf(j) : -1;
            if (k < 0) continue;
            fCoh += clampLength(Vec2{gx[k], gy[k]} - x, kCohesionReach);
            meanVel += Vec2{gvx[k], gvy[k]};
            ++nCoh;
        }
        const Vec2 fAlign = nCoh ? (meanVel * (1.0f / float(nCoh)) - v) * (1.0f / kRelaxation) : Vec2{0, 0};

        // Before its start an agent stands where it is (RiMEA 5): no force at all, only the
        // overlap push in integrate() moves it out of a body that walks into it.
        if (!def.mobile || s.frame < def.startFrame) continue;
        // Avoidance steers a walking agent, it does not brake it: the headway rule already
        // slowed it for every body ahead, and PAM's push back from bodies inside its
        // personal space would otherwise stop a dense crowd and drive it backwards.
        if (headway) {
            fPam = withoutBackward(fPam, goalDir);
        }
        const Vec2 F = fGoal + fPam * d.avoidance + fCoh * d.cohesion + fAlign * d.alignment +
                       fSep * d.separation + fWall;
        s.force[i] = clampLength(F, d.maxForce);
    }
}

void updateArrivals(const Scenario& sc, SimState& s) {
    using namespace steer;
    // Agents already standing at each goal, so a newcomer can join the crowd around it.
    std::vector<std::vector<int>> standing(sc.locations.size());
    // Static agents (staff) stand at their goal by definition.
    for (size_t i = 0; i < s.size(); ++i)
        if (s.active[i] && s.goal[i] >= 0 && (s.arrived[i] || !sc.agents[i].mobile))
            standing[s.goal[i]].push_back(int(i));
    for (size_t i = 0; i < s.size(); ++i) {
        const int g = s.goal[i];
        if (!s.active[i] || !sc.agents[i].mobile || g < 0) continue;
        const Location& L = sc.locations[g];
        const float toGoal = length(L.position - s.pos[i]);
        if (s.arrived[i]) {
            // Hysteresis: pushed a little way out, an arrived agent stays put.
            if (toGoal > L.radius + (L.exit ? 0.0f : kCrowdReach)) s.arrived[i] = 0;
            continue;
        }
        // Exits are walked through (arrive anywhere inside); other goals are stood at, so
        // arrival is deeper inside (the approach slows down), or at the edge of the crowd
        // already standing there: touching one of them within kCrowdReach of the radius.
        bool arrive = toGoal < arrivalRadius(L);
        if (!arrive && !L.exit && toGoal < L.radius + kCrowdReach) {
            const float ri = sc.agents[i].body.radius;
            for (int j : standing[g]) {
                const float reach = ri + sc.agents[j].body.radius + kCrowdTouch;
                const Vec2 d = s.pos[j] - s.pos[i];
                if (dot(d, d) < reach * reach) {
                    arrive = true;
                    break;
                }
            }
        }
        if (arrive) {
            s.arrived[i] = 1;
            s.arrivedFrame[i] = s.frame;
            standing[g].push_back(int(i));
        }
    }
}

void integrate(const Scenario& sc, const WallSet& walls, SimState& s, int begin, int end) {
    const float dt = 1.0f / float(sc.params.fps);
    for (int i = begin; i < end; ++i) {
        s.numericFault[i] = 0;
        if (!s.active[i]) continue;
        const AgentDef& def = sc.agents[i];
        if (!def.mobile) {
            s.vel[i] = {0, 0};
            continue;
        }
        const Vec2 x0 = s.pos[i];
        // Nobody walks faster than they want to: v_max and the preferred speed both cap it.
        const float cap = std::min(s.steer[i].maxSpeed, def.body.preferredSpeed);
        const Vec2 vOld = s.vel[i];
        Vec2 v = clampLength(vOld + s.force[i] * dt, cap);
        // Bodies turn at most kMaxTurnRate; a sharper turn is made by slowing down first
        // (cos of the excess angle), so a reversal stops and then starts the other way.
        const float sOld = length(vOld), sNew = length(v);
        if (sOld > steer::kTurnSpeed && sNew > steer::kTurnSpeed) {
            const float maxTurn = steer::kMaxTurnRate * dt;
            const float c = std::clamp(dot(vOld, v) / (sOld * sNew), -1.0f, 1.0f);
            const float turn = std::acos(c);
            if (turn > maxTurn) {
                const float side = vOld.x * v.y - vOld.y * v.x >= 0 ? 1.0f : -1.0f;
                const float cs = std::cos(maxTurn), sn = std::sin(maxTurn) * side;
                const Vec2 dir = {(vOld.x * cs - vOld.y * sn) / sOld, (vOld.x * sn + vOld.y * cs) / sOld};
                v = dir * (sNew * std::max(0.0f, std::cos(turn - maxTurn)));
            }
        }
        // Out of overlapping bodies (computeForces measured it), without speed into them.
        const Vec2 push = s.push[i];
        const float pl = length(push);
        if (pl > 1e-7f) {
            const Vec2 n = push * (1.0f / pl);
            const float vn = dot(v, n);
            if (vn < 0) v = v - n * vn;
        }
        Vec2 x = x0 + push + v * dt;
        // Hard constraint: a body never enters a wall or obstacle. Two passes settle corners.
        const float ri = def.body.radius;
        for (int pass = 0; pass < 2; ++pass) {
            int nSeg = 0;
            const int* segs = walls.near(x, &nSeg);
            for (int k = 0; k < nSeg; ++k) {
                const WallSet::Segment& sg = walls.segments()[segs[k]];
                const Vec2 q = closestPointOnSegment(x, sg.a, sg.b);
                const Vec2 dv = x - q;
                const float dl = length(dv);
                const float minD = sg.halfThickness + ri;
                if (dl >= minD) continue;
                Vec2 n;
                if (dl > 1e-6f) n = dv * (1.0f / dl);
                else { // exactly on the centre line: leave on the side we came from
                    const Vec2 ab = sg.b - sg.a;
                    n = Vec2{-ab.y, ab.x} * (1.0f / std::max(length(ab), 1e-6f));
                    if (dot(x0 - sg.a, n) < 0) n = n * -1.0f;
                }
                x = q + n * minD;
                const float vn = dot(v, n);
                if (vn < 0) v = v - n * vn;
            }
        }
        x.x = std::clamp(x.x, sc.bounds.min.x, sc.bounds.max.x);
        x.y = std::clamp(x.y, sc.bounds.min.y, sc.bounds.max.y);
        if (!std::isfinite(x.x) || !std::isfinite(x.y) || !std::isfinite(v.x) || !std::isfinite(v.y)) {
            x = std::isfinite(x0.x) && std::isfinite(x0.y) ? x0 : def.position;
            v = {0, 0};
            s.numericFault[i] = 1;
        }
        s.pos[i] = x;
        s.vel[i] = v;
    }
}

} // namespace crowd::sim

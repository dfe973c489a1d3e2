// Operational level: the paper's steering (boids + PAM) with its slips mended (DESIGN §4).
// Compute-then-commit: computeForces reads positions and velocities only and writes each
// agent's own force slot; integrate reads forces and writes each agent's own slots. Both can
// run over disjoint agent ranges on several threads without changing the result.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "sim/world/state.h"

namespace crowd::sim {

/// Fixed constants of the steering model. See docs/steering.md for the
/// derivation and the ranges of the per-agent parameters.
namespace steer {
inline constexpr float kRelaxation = 0.5f;      ///< ξ, path-following relaxation time [s].
inline constexpr float kPamRange = 10.0f;       ///< PAM sensing radius [m].
inline constexpr float kPamFovCos = -0.17364818f; ///< cos(100°): a 200° field of view.
inline constexpr float kPamHorizon = 4.0f;      ///< t_α: collisions later than this are ignored [s].
inline constexpr int kPamMaxThreats = 3;        ///< Most imminent neighbours that push.
inline constexpr float kPamPersonalSpace = 0.1f; ///< Added to the body radius in the TTC test [m].
inline constexpr float kPamForce = 1.0f;        ///< F_a [m/s²].
inline constexpr float kPamDMid = 4.0f;         ///< d_mid [m].
inline constexpr float kPamFalloff = 0.8f;      ///< k-th threat weighted by 0.8^k.
inline constexpr float kPamKeepRight = 1.0f;    ///< Rightward bias of evasion from oncoming threats.
inline constexpr float kSeparationRange = 0.4f; ///< ρ_r, measured between body surfaces [m].
inline constexpr float kSeparationScale = 0.15f; ///< Length over which separation grows e-fold [m].
inline constexpr float kWallForce = 10.0f;      ///< W_o [m/s²].
inline constexpr float kWallRange = 0.3f;       ///< Gap to a wall at which its force starts [m].
inline constexpr float kCohesionReach = 3.0f;   ///< Each neighbour's pull saturates beyond this [m].
inline constexpr float kWaypointReach = 0.4f;   ///< A waypoint this close counts as reached [m].
inline constexpr float kStrayDistance = 1.5f;   ///< Farther than this from the path: replan [m].
inline constexpr float kWallTouch = 0.02f;      ///< A body this close to a wall touches it [m].
inline constexpr float kReplanMove = 0.3f;      ///< A way blocked by a wall replans once the body is this far from where its plan began [m].
inline constexpr float kOverlapReport = 0.05f;  ///< Overlaps deeper than this are counted [m].
inline constexpr float kGridCell = 5.0f;        ///< Neighbour grid cell size [m].
inline constexpr int kDenseCell = 256;          ///< More agents than this in one kGridCell cell (> 10 P/m²): the grid refines.
inline constexpr int kDenseTarget = 16;         ///< A refined grid aims at this many agents in its fullest cell.
inline constexpr float kMinGridCell = 0.1f;     ///< Finest refined cell [m].
inline constexpr int kMaxGridCells = 1 << 22;   ///< A refined grid has at most this many cells.
inline constexpr int kScanCap = 96;             ///< On a refined grid an agent scans about this many slots (its nearest).
inline constexpr float kCrowdReach = 1.5f;      ///< Joining a crowd at a goal counts as arrival this far beyond its radius [m].
inline constexpr float kHeadwayTime = 0.55f;   ///< T, time gap kept to the body ahead [s].
inline constexpr float kHeadwayGap = 0.03f;    ///< g0, gap left when standing behind someone [m].
inline constexpr float kHeadwayCone = 0.5f;    ///< Bodies within acos(this) of the walking direction count as ahead (60°).
inline constexpr float kNarrowHeadwayTime = 0.25f; ///< T in a narrow passage (a door, a gap between obstacles) [s].
inline constexpr float kNarrowWidth = 3.0f;    ///< An opening narrower than this between walls on both sides is a narrow passage [m].
inline constexpr float kNarrowReach = 1.0f;    ///< Walls on both sides within this gap of the agent's centre, not behind it, frame the opening [m].
inline constexpr float kOvertakeMargin = 0.1f;  ///< Pass one whose free speed is at least this much below one's own [m/s].
inline constexpr float kOvertakeSpeed = 0.4f;   ///< Sideways speed of stepping out to pass [m/s].
inline constexpr float kPassWidth = 1.0f;       ///< Bodies up to this far beside the way occupy the lane one would pass in [m].
inline constexpr float kPassClear = 0.25f;      ///< Nearer the line than this, a body is in the way, not beside it [m].
inline constexpr float kPassBehind = 0.5f;      ///< Bodies beside and up to this far behind count too [m].
inline constexpr float kPassWall = 0.8f;        ///< A wall nearer the centre than this on a side leaves no room to pass there [m].
inline constexpr float kPushShare = 0.5f;      ///< Share of an overlap with a mobile body each resolves per frame.
inline constexpr float kPushSkin = 0.02f;      ///< Bodies are pushed apart to this gap, a margin for squeezes from several sides [m].
inline constexpr float kWaitingShare = 0.5f;   ///< Held below this share of the desired speed by the body ahead: waiting.
inline constexpr float kPamYield = 1.0f;       ///< Braking bias against a crossing threat coming from the right.
inline constexpr float kMaxTurnRate = 7.8539816f; ///< Fastest turn of the walking direction, 450° [rad/s].
inline constexpr float kTurnSpeed = 0.05f;     ///< Below this speed [m/s] a body may face any way.
inline constexpr float kWaitingContact = 0.1f;  ///< A body in front closer than this gap [m] also counts as the way being occupied.
inline constexpr float kCrowdTouch = 0.3f;      ///< "Touching" one who stands there: surface gap below this [m].
} // namespace steer

/// Uniform grid of agents, rebuilt every frame by counting sort (O(n), no allocation once
/// warm). Positions, velocities and radii are copied in cell order into separate arrays
/// (structure of arrays) so neighbour scans are linear and vectorise.
class AgentGrid {
public:
    void build(const Scenario& sc, const SimState& s);

    /// Calls f(b, e) for each run [b, e) of slots in the cells that overlap the disc of
    /// radius `range` around p (the caller filters by exact distance). Rows are clipped to
    /// the disc, so a scan touches about the disc's area, not its bounding square.
    template <class F> void forEachRun(Vec2 p, float range, F&& f) const {
        forEachRunAhead(p, range, Vec2{0, 0}, 0.0f, f);
    }
    /// As forEachRun, without the cells that lie wholly more than `back` [m] behind p along
    /// the unit direction `dir` (every point q of them has (q − p)·dir < −back): what a
    /// scan for bodies in front of a walker, or near it, need not visit. dir = 0: the disc.
    template <class F> void forEachRunAhead(Vec2 p, float range, Vec2 dir, float back, F&& f) const {
        const int y0 = cellY(p.y - range), y1 = cellY(p.y + range);
        const float cell = 1.0f / mInvCell;
        const bool clip = dir.x != 0.0f || dir.y != 0.0f;
        for (int cy = y0; cy <= y1; ++cy) {
            // Distance from p to the nearest edge of this row of cells.
            const float rowLo = mOrigin.y + float(cy) * cell, rowHi = rowLo + cell;
            const float dy = p.y < rowLo ? rowLo - p.y : (p.y > rowHi ? p.y - rowHi : 0.0f);
            const float half = std::sqrt(std::max(range * range - dy * dy, 0.0f));
            float lo = p.x - half, hi = p.x + half;
            if (clip) {
                // The row's points reach dir.x (qx − px) + the most dir.y (qy − py) gets in
                // the row; that must be at least −back.
                const float most = dir.y * ((dir.y > 0 ? rowHi : rowLo) - p.y);
                const float need = -back - most; // dir.x (qx − px) ≥ need
                if (dir.x > 0) lo = std::max(lo, p.x + need / dir.x);
                else if (dir.x < 0) hi = std::min(hi, p.x + need / dir.x);
                else if (need > 0) continue;
                if (lo > hi) continue;
            }
            const int x0 = cellX(lo), x1 = cellX(hi);
            const int row = cy * mNx;
            const int b = mStart[row + x0], e = mStart[row + x1 + 1];
            if (b < e) f(b, e);
        }
    }
    /// Slot arrays, valid until the next build. Slot k holds agent agent[k].
    const int* agent() const { return mAgent.data(); }
    const float* x() const { return mX.data(); }
    const float* y() const { return mY.data(); }
    const float* vx() const { return mVx.data(); }
    const float* vy() const { return mVy.data(); }
    const float* radius() const { return mRadius.data(); }
    const uint8_t* mobile() const { return mMobile.data(); }
    /// The slot's free walking speed, min(preferred speed, v_max) [m/s] (whom to overtake).
    const float* freeSpeed() const { return mFree.data(); }
    /// 1 when the slot's agent lists cohesion neighbours (so a scan reads a neighbour's list
    /// only when there is one: the lists lie at random in memory).
    const uint8_t* grouped() const { return mGrouped.data(); }
    /// Agent i's slot, -1 when it is not in the grid (inactive). The slots hold the state
    /// of the frame's start, so forces read others from them while agents already
    /// integrated move on (computeForces and integrate run block by block, fused).
    int slotOf(int i) const { return mSlotOf[size_t(i)]; }
    /// True when the last build refined the grid (a crowd denser than any real one: more than
    /// kDenseCell agents in one kGridCell cell). Scans then shrink to about the kScanCap
    /// nearest slots (scanRange), so a packed room costs O(n), not O(n²).
    bool dense() const { return mDense; }
    /// The range [m] up to `range` whose disc around p meets about kScanCap slots at most.
    float scanRange(Vec2 p, float range) const;
    /// Asks the cache for the slots a scan of the disc around p reads (each run's first
    /// and last cache line of positions, velocities, radii and agents). Changes no result:
    /// when the slot arrays outgrow a core's cache (100,000 agents: 2.5 MB), a scan issued
    /// for the agent after next no longer waits on memory.
    void prefetch(Vec2 p, float range) const;

private:
    int cellX(float x) const;
    int cellY(float y) const;
    Vec2 mOrigin;
    float mInvCell = 1.0f / steer::kGridCell;
    int mNx = 1, mNy = 1;
    bool mDense = false;
    void layout(const Scenario& sc, float cell);
    int countCells(const SimState& s); ///< Fills mStart and mCellOf; returns the fullest cell's count.
    std::vector<int> mStart, mCellOf, mAgent, mFill, mSlotOf;
    std::vector<float> mX, mY, mVx, mVy, mRadius, mFree;
    std::vector<uint8_t> mMobile, mGrouped;
};

/// Static collision geometry: wall centre lines (with half thickness), obstacle and bounds
/// edges, in a uniform grid so each agent tests only the segments near it.
class WallSet {
public:
    struct Segment {
        Vec2 a, b;
        float halfThickness; ///< [m]
    };
    void build(const Scenario& sc);
    /// Segments that may lie within 1 m of a point in p's cell.
    const int* near(Vec2 p, int* count) const;
    /// Calls f(segment, q, d, |d|) for each segment near p (as near()), q its point nearest
    /// to p and d = p − q.
    template <class F> void forEachNear(Vec2 p, F&& f) const {
        int n = 0;
        const int* items = near(p, &n);
        for (int k = 0; k < n; ++k) {
            const Segment& sg = mSegments[size_t(items[k])];
            const Vec2 q = closestPointOnSegment(p, sg.a, sg.b);
            const Vec2 d = p - q;
            f(sg, q, d, length(d));
        }
    }
    const std::vector<Segment>& segments() const { return mSegments; }
    /// True when the straight way from a to b runs through the body of a wall or obstacle
    /// near a (as near(a): within about 1 m of a's cell): its centre line comes closer to
    /// the way than its half thickness. What a body pressed against a wall asks before it
    /// walks at a point beyond it.
    bool blocks(Vec2 a, Vec2 b) const;

private:
    std::vector<Segment> mSegments;
    Vec2 mOrigin;
    float mCell = 2.0f;
    int mNx = 1, mNy = 1;
    std::vector<int> mStart, mItems;
};

/// How near its centre a walker arrives at `L` [m]: anywhere inside an exit (it walks
/// through), within half the radius (at least 0.1 m) of a place to stand. Joining those
/// already standing there also counts (updateArrivals), but someone has to arrive first.
inline float arrivalRadius(const Location& L) { return L.exit ? L.radius : std::max(0.1f, 0.5f * L.radius); }

/// Sets or clears each mobile agent's arrival flag (sequential: it reads other agents'
/// flags). Arrival: inside half the goal's radius (all of it for exits), or within
/// kCrowdReach beyond the radius touching an agent who already stands at the same goal
/// (arrived there, or static with it as goal, like staff at their booth).
void updateArrivals(const Scenario& sc, SimState& s);

/// Total steering force of agents [begin, end) into s.force; also advances waypoints and
/// stray flags of those agents, and measures overlaps.
void computeForces(const Scenario& sc, const WallSet& walls, const AgentGrid& grid, SimState& s,
                   int begin, int end);

/// Explicit integration at dt = 1/fps with force and speed clamps, then the hard wall
/// constraint (bodies never enter walls or obstacles) and the numeric-fault guard.
void integrate(const Scenario& sc, const WallSet& walls, SimState& s, int begin, int end);

} // namespace crowd::sim

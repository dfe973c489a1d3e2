// Building a scenario's agent list: spawn groups expanded into agents placed by rejection
// sampling clear of each other, walls and obstacles, and the MBTI, goal and preference draws,
// each from its own stream of the scenario's seed so that a run is the same everywhere.
#include "sim/core/hash.h"
#include "sim/scenario/scenario_internal.h"

#include <cmath>
#include <unordered_map>

namespace crowd::sim::detail {

namespace {

// ---------------------------------------------------------------------------------------
// Deterministic random numbers (identical on every platform and standard library).

// Stream tags keep the draws of different purposes independent.
constexpr uint64_t kStreamSpawnGroup = 0x53504157'4e475250ull; // "SPAWNGRP"
constexpr uint64_t kStreamAgentMbti = 0x4147454e'544d4254ull;  // "AGENTMBT"
constexpr uint64_t kStreamSpeed = 0x53504545'44445354ull;      // "SPEEDDST"
constexpr uint64_t kStreamPremovement = 0x5052454d'4f564520ull; // "PREMOVE "
constexpr uint64_t kStreamSource = 0x534f5552'43455320ull;      // "SOURCES "

uint64_t streamSeed(uint64_t seed, uint64_t stream, uint64_t index) {
    return mix64(mix64(seed ^ stream) + index);
}

int drawMbti(SplitMix64& rng, const std::array<double, 16>& weights) {
    double total = 0.0;
    for (double w : weights)
        total += w;
    const double target = rng.unit() * total;
    double sum = 0.0;
    int last = 0;
    for (size_t i = 0; i < weights.size(); ++i) {
        if (weights[i] <= 0.0)
            continue;
        sum += weights[i];
        last = static_cast<int>(i);
        if (target < sum)
            return last;
    }
    return last; // only reached through rounding at the very top
}

// ---------------------------------------------------------------------------------------
// Spawn placement: rejection sampling against placed agents, walls and obstacles.

/// Fewest metres between the bodies of a spawned agent and any agent placed before it.
constexpr double kSpawnGap = 0.05;
/// Positions drawn per spawned agent before it is placed where the last one fell.
constexpr int kSpawnAttempts = 50;

/// Agents placed so far, in a uniform hash grid whose cells are as wide as the largest
/// clearance, so a test looks at 3 x 3 cells whatever the crowd's size.
class PlacedAgents {
  public:
    explicit PlacedAgents(double maxRadius) : mCell(2.0 * maxRadius + kSpawnGap) {}

    void add(Vec2 p, float radius) {
        mCells[key(cellOf(p.x), cellOf(p.y))].push_back(static_cast<uint32_t>(mPosition.size()));
        mPosition.push_back(p);
        mRadius.push_back(radius);
    }

    /// True when a body of `radius` at p keeps kSpawnGap from every placed body. The own
    /// cell goes first: in an overfull area it holds a conflict almost at once.
    bool clear(Vec2 p, float radius) const {
        static constexpr int kOrder[9][2] = {{0, 0}, {-1, -1}, {0, -1}, {1, -1}, {-1, 0},
                                             {1, 0}, {-1, 1},  {0, 1},  {1, 1}};
        const int64_t cx = cellOf(p.x), cy = cellOf(p.y);
        for (const auto& [ox, oy] : kOrder) {
            auto it = mCells.find(key(cx + ox, cy + oy));
            if (it == mCells.end())
                continue;
            for (uint32_t i : it->second) {
                const double dx = double(p.x) - mPosition[i].x;
                const double dy = double(p.y) - mPosition[i].y;
                const double d = double(radius) + mRadius[i] + kSpawnGap;
                if (dx * dx + dy * dy < d * d)
                    return false;
            }
        }
        return true;
    }

  private:
    int64_t cellOf(float v) const { return static_cast<int64_t>(std::floor(double(v) / mCell)); }
    static uint64_t key(int64_t x, int64_t y) {
        return (static_cast<uint64_t>(static_cast<uint32_t>(x)) << 32) | static_cast<uint32_t>(y);
    }

    double mCell;
    std::unordered_map<uint64_t, std::vector<uint32_t>> mCells;
    std::vector<Vec2> mPosition;
    std::vector<float> mRadius;
};

/// The walls and obstacles a body of `radius` inside `area` could touch, bucketed in a
/// coarse grid over the area.
class Blockers {
  public:
    Blockers(const Scenario& s, const Rect& area, double radius) : mArea(area), mRadius(radius) {
        const double w = double(area.max.x) - area.min.x, h = double(area.max.y) - area.min.y;
        mNx = static_cast<int>(std::clamp(std::ceil(w / kCellTarget), 1.0, double(kMaxCells)));
        mNy = static_cast<int>(std::clamp(std::ceil(h / kCellTarget), 1.0, double(kMaxCells)));
        mCellW = w / mNx;
        mCellH = h / mNy;
        for (const Obstacle& o : s.obstacles) {
            const double a = double(o.rotation) * (3.14159265358979323846 / 180.0);
            Box b{o.center.x, o.center.y, 0.5 * o.size.x, 0.5 * o.size.y, std::cos(a), std::sin(a)};
            const double ex = std::fabs(b.c) * b.hx + std::fabs(b.s) * b.hy;
            const double ey = std::fabs(b.s) * b.hx + std::fabs(b.c) * b.hy;
            insert(b.cx - ex, b.cy - ey, b.cx + ex, b.cy + ey, mBoxes.size());
            mBoxes.push_back(b);
        }
        for (const Wall& wall : s.walls) {
            for (size_t k = 1; k < wall.points.size(); ++k) {
                const Vec2 a = wall.points[k - 1], b = wall.points[k];
                const double t = 0.5 * wall.thickness;
                insert(std::min(a.x, b.x) - t, std::min(a.y, b.y) - t, std::max(a.x, b.x) + t,
                       std::max(a.y, b.y) + t, kSegmentBit | mSegments.size());
                mSegments.push_back({a.x, a.y, b.x, b.y, t});
            }
        }
    }

    /// True when a body at p (inside the area) touches no wall and overlaps no obstacle.
    bool clear(Vec2 p) const {
        if (mCells.empty())
            return true;
        const int ix =
            std::clamp(static_cast<int>((double(p.x) - mArea.min.x) / mCellW), 0, mNx - 1);
        const int iy =
            std::clamp(static_cast<int>((double(p.y) - mArea.min.y) / mCellH), 0, mNy - 1);
        const std::vector<size_t>& cell = mCells[static_cast<size_t>(iy * mNx + ix)];
        const double r = mRadius;
        for (size_t index : cell) {
            if (index & kSegmentBit) {
                const Segment& g = mSegments[index & ~kSegmentBit];
                const double ux = g.bx - g.ax, uy = g.by - g.ay;
                const double len2 = ux * ux + uy * uy;
                double t = len2 > 0 ? ((p.x - g.ax) * ux + (p.y - g.ay) * uy) / len2 : 0.0;
                t = std::clamp(t, 0.0, 1.0);
                const double dx = p.x - (g.ax + t * ux), dy = p.y - (g.ay + t * uy);
                const double d = g.halfThickness + r;
                if (dx * dx + dy * dy < d * d)
                    return false;
            } else {
                const Box& b = mBoxes[index];
                const double dx = p.x - b.cx, dy = p.y - b.cy;
                const double qx = std::fabs(dx * b.c + dy * b.s) - b.hx;
                const double qy = std::fabs(-dx * b.s + dy * b.c) - b.hy;
                const double ox = std::max(qx, 0.0), oy = std::max(qy, 0.0);
                if ((qx <= 0 && qy <= 0) || ox * ox + oy * oy < r * r)
                    return false;
            }
        }
        return true;
    }

  private:
    struct Box {
        double cx, cy, hx, hy, c, s;
    };
    struct Segment {
        double ax, ay, bx, by, halfThickness;
    };
    static constexpr double kCellTarget = 2.0; ///< Preferred cell side [m].
    static constexpr int kMaxCells = 64;       ///< Per axis.
    static constexpr size_t kSegmentBit = size_t(1) << (sizeof(size_t) * 8 - 1);

    /// Adds a shape to the cells its bounding box (grown by the radius) covers.
    void insert(double x0, double y0, double x1, double y1, size_t index) {
        x0 -= mRadius;
        y0 -= mRadius;
        x1 += mRadius;
        y1 += mRadius;
        if (x1 < mArea.min.x || y1 < mArea.min.y || x0 > mArea.max.x || y0 > mArea.max.y)
            return;
        if (mCells.empty())
            mCells.resize(static_cast<size_t>(mNx) * static_cast<size_t>(mNy));
        auto cellRange = [](double lo, double hi, double origin, double size, int n) {
            const int a =
                static_cast<int>(std::clamp(std::floor((lo - origin) / size), 0.0, n - 1.0));
            const int b =
                static_cast<int>(std::clamp(std::floor((hi - origin) / size), 0.0, n - 1.0));
            return std::pair{a, b};
        };
        const auto [ix0, ix1] = cellRange(x0, x1, mArea.min.x, mCellW, mNx);
        const auto [iy0, iy1] = cellRange(y0, y1, mArea.min.y, mCellH, mNy);
        for (int y = iy0; y <= iy1; ++y)
            for (int x = ix0; x <= ix1; ++x)
                mCells[static_cast<size_t>(y * mNx + x)].push_back(index);
    }

    Rect mArea;
    double mRadius;
    int mNx = 1, mNy = 1;
    double mCellW = 1, mCellH = 1;
    std::vector<Box> mBoxes;
    std::vector<Segment> mSegments;
    std::vector<std::vector<size_t>> mCells; ///< Row-major; empty when nothing is near.
};

/// The frame an agent with premovement `pm` starts walking; its own stream (from its id).
int64_t startFrame(const Scenario& s, const Premovement& pm, int id) {
    if (!pm.given)
        return 0;
    double seconds = pm.seconds;
    if (pm.drawn) {
        SplitMix64 rng(streamSeed(s.params.seed, kStreamPremovement, static_cast<uint64_t>(id)));
        seconds = drawClipped(rng, pm.dist);
    }
    return std::llround(seconds * double(s.params.fps));
}

} // namespace

double drawClipped(SplitMix64& rng, const Distribution& d) {
    if (!(d.sd > 0))
        return std::clamp(d.mean, d.min, d.max);
    double x = d.mean;
    for (int attempt = 0; attempt < 100; ++attempt) {
        const double u1 = 1.0 - rng.unit(), u2 = rng.unit(); // u1 in (0, 1]
        x = d.mean + d.sd * std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
        if (x >= d.min && x <= d.max)
            return x;
    }
    return std::clamp(x, d.min, d.max);
}

void buildAgents(Scenario& s, int64_t total, const std::vector<PendingFact>& facts,
                 const std::vector<PendingAgent>& agents, const std::vector<int>& goals,
                 const std::vector<std::vector<int>>& agentKnows,
                 const std::vector<PendingGroup>& groups,
                 const std::vector<std::vector<int>>& groupGoals,
                 const std::vector<std::vector<int>>& groupKnows) {
    // Everything is valid: build the agent list. Friends hold ids until the final order is known.
    struct Built {
        AgentDef def;
        std::vector<int> friendIds, cohesionIds;
    };
    std::vector<Built> built;
    built.reserve(static_cast<size_t>(total));
    std::vector<std::vector<int>> knowerIds(s.facts.size()); // ids until the order is known
    for (size_t f = 0; f < facts.size(); ++f)
        for (const Ref<int>& r : facts[f].knownBy)
            knowerIds[f].push_back(r.value);
    for (size_t i = 0; i < agents.size(); ++i) {
        Built b{agents[i].def, {}, {}};
        if (!agents[i].mbtiGiven) {
            SplitMix64 rng(
                streamSeed(s.params.seed, kStreamAgentMbti, static_cast<uint64_t>(b.def.id)));
            b.def.mbti = static_cast<int>(rng.below(16));
        }
        b.def.goal = goals[i];
        if (b.def.goal == kNearestExitGoal)
            b.def.goal = -1, b.def.nearestExit = true;
        // Premovement counts from the agent's entry (frame 0 for those there from the start).
        b.def.startFrame = std::max<int64_t>(b.def.enterFrame, 0) + startFrame(s, agents[i].premovement, b.def.id);
        for (int f : agentKnows[i])
            knowerIds[static_cast<size_t>(f)].push_back(b.def.id);
        for (const Ref<int>& r : agents[i].friends)
            b.friendIds.push_back(r.value);
        for (const Ref<int>& r : agents[i].cohesion)
            b.cohesionIds.push_back(r.value);
        built.push_back(std::move(b));
    }
    // Spawned agents keep clear of every agent placed before them (explicit ones first).
    double maxRadius = 0.0;
    for (const Built& b : built)
        maxRadius = std::max(maxRadius, double(b.def.body.radius));
    for (const PendingGroup& grp : groups)
        maxRadius = std::max(maxRadius, double(grp.body.radius));
    std::optional<PlacedAgents> placed;
    if (!groups.empty()) {
        placed.emplace(maxRadius);
        for (const Built& b : built)
            placed->add(b.def.position, b.def.body.radius);
    }
    uint64_t sourceIndex = 0;
    for (size_t g = 0; g < groups.size(); ++g) {
        const PendingGroup& grp = groups[g];
        // A source's agents enter later, each where it was drawn once that spot is free
        // (the world checks): they keep off walls and obstacles only, from a stream of their own.
        SplitMix64 rng(grp.source ? streamSeed(s.params.seed, kStreamSource, sourceIndex++)
                                  : streamSeed(s.params.seed, kStreamSpawnGroup, g));
        const Rect& r = grp.area;
        const float radius = grp.body.radius;
        const Blockers blockers(s, r, radius);
        for (int k = 0; k < grp.count; ++k) {
            Built b;
            b.def.id = grp.firstId + k;
            b.def.name = grp.namePrefix + " " + std::to_string(b.def.id);
            b.def.role = grp.role;
            b.def.mobile = grp.mobile;
            b.def.staff = grp.staff;
            // Fixed draw order per agent: (x, y) until clear or kSpawnAttempts, mbti, goal,
            // preference. Clamp: float rounding may reach past max.
            for (int attempt = 0; attempt < kSpawnAttempts; ++attempt) {
                const double ux = rng.unit(), uy = rng.unit();
                b.def.position.x =
                    std::clamp(static_cast<float>(r.min.x + ux * (double(r.max.x) - r.min.x)),
                               r.min.x, r.max.x);
                b.def.position.y =
                    std::clamp(static_cast<float>(r.min.y + uy * (double(r.max.y) - r.min.y)),
                               r.min.y, r.max.y);
                if ((grp.source || placed->clear(b.def.position, radius)) && blockers.clear(b.def.position))
                    break; // else the last draw stands: the area is too full
            }
            if (grp.source)
                b.def.enterFrame = grp.sourceStart + std::llround(double(k) * grp.sourceInterval);
            else
                placed->add(b.def.position, radius);
            b.def.mbti = drawMbti(rng, grp.mbtiWeights);
            if (!groupGoals[g].empty())
                b.def.goal = groupGoals[g][rng.below(static_cast<uint32_t>(groupGoals[g].size()))];
            if (b.def.goal == kNearestExitGoal)
                b.def.goal = -1, b.def.nearestExit = true;
            if (!grp.preferences.empty())
                b.def.preferences =
                    grp.preferences[rng.below(static_cast<uint32_t>(grp.preferences.size()))];
            b.def.steering = grp.steering;
            b.def.body = grp.body;
            // Speed and premovement from streams of their own, by id: the draws above stay
            // as they were without them.
            if (grp.speed) {
                SplitMix64 speedRng(streamSeed(s.params.seed, kStreamSpeed, static_cast<uint64_t>(b.def.id)));
                b.def.body.preferredSpeed = static_cast<float>(drawClipped(speedRng, *grp.speed));
            }
            b.def.startFrame = std::max<int64_t>(b.def.enterFrame, 0) + startFrame(s, grp.premovement, b.def.id);
            built.push_back(std::move(b));
        }
        for (int f : groupKnows[g])
            for (int k = 0; k < grp.count; ++k)
                knowerIds[static_cast<size_t>(f)].push_back(grp.firstId + k);
    }
    std::sort(built.begin(), built.end(),
              [](const Built& a, const Built& b) { return a.def.id < b.def.id; });
    s.agents.reserve(built.size());
    for (Built& b : built)
        s.agents.push_back(std::move(b.def));
    for (size_t i = 0; i < built.size(); ++i) {
        for (int id : built[i].friendIds)
            s.agents[i].friends.push_back(s.findAgent(id));
        for (int id : built[i].cohesionIds)
            s.agents[i].cohesionNeighbours.push_back(s.findAgent(id));
    }
    for (size_t f = 0; f < s.facts.size(); ++f) {
        std::vector<int>& knowers = s.facts[f].knowers;
        for (int id : knowerIds[f])
            knowers.push_back(s.findAgent(id));
        std::sort(knowers.begin(), knowers.end());
        knowers.erase(std::unique(knowers.begin(), knowers.end()), knowers.end());
    }
}

} // namespace crowd::sim::detail

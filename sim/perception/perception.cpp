#include "sim/perception/perception.h"

#include <algorithm>
#include <cassert>
#include <charconv>
#include <cmath>
#include <cstdint>

#include "sim/world/state.h"

namespace crowd::sim {

namespace {

constexpr float kPi = 3.14159265358979f;
// Grid cells are widened by this so a blocker at a cell corner is found from either side.
constexpr float kInsertMargin = 0.01f;
// A point this close to an obstacle's box counts as on it [m].
constexpr float kOnBox = 1e-3f;
constexpr int kMaxSightCells = 512; // per axis

// Squared distance between segments ab and cd; 0 when they cross.
float segmentDist2(Vec2 a, Vec2 b, Vec2 c, Vec2 d) {
    const float o1 = cross(b - a, c - a), o2 = cross(b - a, d - a);
    const float o3 = cross(d - c, a - c), o4 = cross(d - c, b - c);
    if (((o1 < 0 && o2 > 0) || (o1 > 0 && o2 < 0)) && ((o3 < 0 && o4 > 0) || (o3 > 0 && o4 < 0)))
        return 0.0f;
    // Touching and collinear overlaps give 0 here through an endpoint.
    return std::min(std::min(pointSegmentDist2(a, c, d), pointSegmentDist2(b, c, d)),
                    std::min(pointSegmentDist2(c, a, b), pointSegmentDist2(d, a, b)));
}

// Bearing of direction d relative to unit heading h [degrees], CCW positive, in (-180, 180].
float bearingDeg(Vec2 h, Vec2 d) {
    float deg = std::atan2(cross(h, d), dot(h, d)) * (180.0f / kPi);
    if (deg <= -180.0f) deg = 180.0f;
    return deg;
}

struct Limits {
    float halfFov, range, range2, cosHalf;
    int maxAgents;
};

Limits clampParams(const PerceptionParams& p) {
    Limits l;
    l.halfFov = std::clamp(p.fovDeg, 1.0f, 360.0f) * 0.5f;
    l.range = std::clamp(p.range, 0.5f, 200.0f);
    l.range2 = l.range * l.range;
    l.cosHalf = std::cos(l.halfFov * kPi / 180.0f);
    l.maxAgents = std::clamp(p.maxAgents, 0, 1000);
    return l;
}

// Is offset d (squared length d2) within the field of view around unit heading h? Uses no
// trigonometry: |angle| <= half  <=>  dot >= |d| cos(half), compared squared.
bool inFov(Vec2 h, Vec2 d, float d2, const Limits& lim) {
    if (lim.halfFov >= 180.0f || d2 <= 0) return true;
    const float dp = dot(h, d), c2d2 = lim.cosHalf * lim.cosHalf * d2;
    if (lim.cosHalf >= 0) return dp >= 0 && dp * dp >= c2d2;
    return dp >= 0 || dp * dp <= c2d2;
}

// Per-thread scratch of SightGeometry::visible: segment stamps (test each once per query)
// and floor intervals.
struct SightScratch {
    std::vector<uint32_t> stamp;
    uint32_t current = 0;
    std::vector<std::pair<float, float>> intervals;
};
thread_local SightScratch tSight;

// Candidate agent before the line-of-sight test, ordered by squared distance then index.
struct Candidate {
    float d2;
    int agent;
};
inline bool nearer(const Candidate& a, const Candidate& b) {
    return a.d2 < b.d2 || (a.d2 == b.d2 && a.agent < b.agent);
}

// Uniform grid of active agents (counting sort, stable by index) for perceiveAll.
struct PointGrid {
    Vec2 origin;
    float invCell = 1;
    int nx = 0, ny = 0;
    std::vector<int> start, items, cellOf;

    int cx(float x) const {
        return std::clamp(int(std::floor((x - origin.x) * invCell)), 0, nx - 1);
    }
    int cy(float y) const {
        return std::clamp(int(std::floor((y - origin.y) * invCell)), 0, ny - 1);
    }

    void build(const SimState& s, float maxCell) {
        const int n = int(s.size());
        float x0 = INFINITY, y0 = INFINITY, x1 = -INFINITY, y1 = -INFINITY;
        int m = 0;
        for (int i = 0; i < n; ++i) {
            if (!s.active[i] || !finite(s.pos[i])) continue;
            x0 = std::min(x0, s.pos[i].x), x1 = std::max(x1, s.pos[i].x);
            y0 = std::min(y0, s.pos[i].y), y1 = std::max(y1, s.pos[i].y);
            ++m;
        }
        nx = ny = 0;
        items.clear();
        if (m == 0) return;
        const float w = x1 - x0, h = y1 - y0;
        // About three agents per cell on average (small cells for the ring scan), no smaller
        // than 0.5 m, no larger than the range; never many more cells than agents.
        const float cell =
            std::max({std::min(std::max(std::sqrt(3.0f * w * h / float(m)), 0.5f), maxCell),
                      std::max(w, h) / float(m), 1e-3f});
        origin = {x0, y0};
        invCell = 1.0f / cell;
        nx = int(w * invCell) + 1;
        ny = int(h * invCell) + 1;
        start.assign(size_t(nx) * ny + 1, 0);
        cellOf.assign(n, -1);
        for (int i = 0; i < n; ++i) {
            if (!s.active[i] || !finite(s.pos[i])) continue;
            cellOf[i] = cy(s.pos[i].y) * nx + cx(s.pos[i].x);
            ++start[cellOf[i] + 1];
        }
        for (size_t c = 0; c + 1 < start.size(); ++c) start[c + 1] += start[c];
        items.resize(m);
        std::vector<int> fill(start.begin(), start.end() - 1);
        for (int i = 0; i < n; ++i)
            if (cellOf[i] >= 0) items[fill[cellOf[i]]++] = i;
    }
};

// Candidate j seen from i (eye p, heading h), or false when out of range or view. The
// same predicate serves both the brute-force and the grid path, so their results agree.
bool consider(const SimState& s, int i, int j, Vec2 p, Vec2 h, const Limits& lim, Candidate& c) {
    if (j == i || !s.active[j]) return false;
    const Vec2 d = s.pos[j] - p;
    const float d2 = dot(d, d);
    if (!(d2 <= lim.range2) || !inFov(h, d, d2, lim)) return false;
    c = {d2, j};
    return true;
}

// Lists candidate c (already known to be in sight) as seen by agent i.
void accept(const Scenario& sc, const SimState& s, int i, Vec2 p, Vec2 h, const Candidate& c,
            Perception& out) {
    const Vec2 d = s.pos[c.agent] - p;
    const std::vector<int>& friends = sc.agents[i].friends;
    const bool isFriend = std::find(friends.begin(), friends.end(), c.agent) != friends.end();
    out.agents.push_back({c.agent, isFriend, std::sqrt(c.d2), c.d2 > 0 ? bearingDeg(h, d) : 0.0f});
}

bool pointInView(const SightGeometry& geo, const Limits& lim, Vec2 p, Vec2 h, Vec2 q) {
    const Vec2 d = q - p;
    const float d2 = dot(d, d);
    return d2 <= lim.range2 && inFov(h, d, d2, lim) && geo.visible(p, q);
}

// Adds the visible obstacles, locations and scene objects.
void seeObjects(const Scenario& sc, const SimState& s, const SightGeometry& geo, const Limits& lim,
                Vec2 p, Vec2 h, Perception& out) {
    auto inView = [&](Vec2 q) { return pointInView(geo, lim, p, h, q); };

    for (int k = 0; k < int(sc.obstacles.size()); ++k) {
        const Obstacle& o = sc.obstacles[k];
        const float hx = o.size.x * 0.5f, hy = o.size.y * 0.5f;
        if (length(o.center - p) - std::sqrt(hx * hx + hy * hy) > lim.range) continue;
        const float a = o.rotation * kPi / 180.0f;
        const Vec2 ax = {std::cos(a), std::sin(a)}, ay = {-ax.y, ax.x};
        const Vec2 rel = p - o.center;
        const float lx = std::clamp(dot(rel, ax), -hx, hx), ly = std::clamp(dot(rel, ay), -hy, hy);
        const Vec2 nearest = o.center + ax * lx + ay * ly;
        const float dist = length(nearest - p);
        if (!(dist * dist <= lim.range2)) continue;
        const Vec2 samples[6] = {nearest,
                                 o.center,
                                 o.center + ax * hx + ay * hy,
                                 o.center - ax * hx + ay * hy,
                                 o.center - ax * hx - ay * hy,
                                 o.center + ax * hx - ay * hy};
        bool seen = false;
        for (const Vec2& q : samples)
            if ((seen = inView(q))) break;
        if (!seen) continue;
        const Vec2 toward = dist > 0 ? nearest - p : o.center - p;
        const float b = (toward.x != 0 || toward.y != 0) ? bearingDeg(h, toward) : 0.0f;
        out.obstacles.push_back({k, dist, b});
    }

    for (int k = 0; k < int(sc.locations.size()); ++k) {
        const Vec2 q = sc.locations[k].position;
        if (!inView(q)) continue;
        const float dist = length(q - p);
        out.locations.push_back({k, dist, dist > 0 ? bearingDeg(h, q - p) : 0.0f});
    }
    for (int k = 0; k < int(s.objects.size()); ++k) {
        const Vec2 q = s.objects[k].position;
        if (!inView(q)) continue;
        const float dist = length(q - p);
        out.objects.push_back({k, dist, dist > 0 ? bearingDeg(h, q - p) : 0.0f});
    }
    auto byDistance = [](const auto& a, const auto& b) { return a.distance < b.distance; };
    // Indices ascend already, so a stable sort breaks distance ties by index.
    std::stable_sort(out.obstacles.begin(), out.obstacles.end(), byDistance);
    std::stable_sort(out.locations.begin(), out.locations.end(), byDistance);
    std::stable_sort(out.objects.begin(), out.objects.end(), byDistance);
}

void reset(Perception& out, int agent) {
    out.agent = agent;
    out.agents.clear();
    out.obstacles.clear();
    out.locations.clear();
    out.objects.clear();
}

} // namespace

const char* bearingWords(float b) {
    const float a = std::fabs(b);
    const bool left = b > 0;
    if (a <= 22.5f) return "ahead";
    if (a <= 67.5f) return left ? "ahead-left" : "ahead-right";
    if (a <= 112.5f) return left ? "to my left" : "to my right";
    if (a <= 157.5f) return left ? "behind-left" : "behind-right";
    return "behind";
}

void appendMetres(std::string& out, float m) {
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof buf, m, std::chars_format::fixed, 1);
    out.append(buf, r.ptr);
    out += " m ";
}

// ---------------------------------------------------------------- SightGeometry

void SightGeometry::build(const Scenario& sc) {
    mSegments.clear();
    mBoxes.clear();
    mFloor = sc.floor;
    for (const Wall& w : sc.walls) {
        if (w.height < sight::kBlockHeight) continue;
        for (size_t i = 0; i + 1 < w.points.size(); ++i)
            mSegments.push_back({w.points[i], w.points[i + 1], w.thickness * 0.5f, -1});
    }
    for (const Obstacle& o : sc.obstacles) {
        if (o.height < sight::kBlockHeight) continue;
        const float a = o.rotation * kPi / 180.0f;
        const Vec2 ax = {std::cos(a), std::sin(a)}, ay = {-ax.y, ax.x};
        const Vec2 half = {o.size.x * 0.5f, o.size.y * 0.5f};
        const Vec2 c[4] = {
            o.center + ax * half.x + ay * half.y, o.center - ax * half.x + ay * half.y,
            o.center - ax * half.x - ay * half.y, o.center + ax * half.x - ay * half.y};
        const int box = int(mBoxes.size());
        mBoxes.push_back({o.center, ax, half});
        for (int k = 0; k < 4; ++k) mSegments.push_back({c[k], c[(k + 1) % 4], 0.0f, box});
    }

    mNx = mNy = 0;
    mStart.clear();
    mItems.clear();
    if (mSegments.empty()) return;
    float x0 = INFINITY, y0 = INFINITY, x1 = -INFINITY, y1 = -INFINITY;
    for (const Segment& g : mSegments) {
        const float e = g.halfThickness + kInsertMargin;
        x0 = std::min({x0, g.a.x - e, g.b.x - e}), x1 = std::max({x1, g.a.x + e, g.b.x + e});
        y0 = std::min({y0, g.a.y - e, g.b.y - e}), y1 = std::max({y1, g.a.y + e, g.b.y + e});
    }
    mOrigin = {x0, y0};
    mCell = std::max({2.0f, (x1 - x0) / kMaxSightCells, (y1 - y0) / kMaxSightCells});
    mInvCell = 1.0f / mCell;
    mNx = std::max(1, int(std::ceil((x1 - x0) * mInvCell)));
    mNy = std::max(1, int(std::ceil((y1 - y0) * mInvCell)));
    auto clampX = [&](float x) {
        return std::clamp(int(std::floor((x - mOrigin.x) * mInvCell)), 0, mNx - 1);
    };
    auto clampY = [&](float y) {
        return std::clamp(int(std::floor((y - mOrigin.y) * mInvCell)), 0, mNy - 1);
    };

    // Each segment goes into every cell its thick shape (plus the margin) may touch: row by
    // row, the x range of the part of the segment within reach of that row.
    std::vector<std::pair<int, int>> entries; // (cell, segment)
    for (int id = 0; id < int(mSegments.size()); ++id) {
        const Segment& g = mSegments[id];
        const float e = g.halfThickness + kInsertMargin;
        const Vec2 d = g.b - g.a;
        const int r0 = clampY(std::min(g.a.y, g.b.y) - e), r1 = clampY(std::max(g.a.y, g.b.y) + e);
        for (int r = r0; r <= r1; ++r) {
            const float lo = mOrigin.y + float(r) * mCell - e, hi = lo + mCell + 2 * e;
            float t0 = 0, t1 = 1;
            if (std::fabs(d.y) > 1e-12f) {
                float ta = (lo - g.a.y) / d.y, tb = (hi - g.a.y) / d.y;
                if (ta > tb) std::swap(ta, tb);
                t0 = std::max(t0, ta), t1 = std::min(t1, tb);
                if (t0 > t1) continue;
            } else if (g.a.y < lo || g.a.y > hi) {
                continue;
            }
            const float xa = g.a.x + d.x * t0, xb = g.a.x + d.x * t1;
            const int c0 = clampX(std::min(xa, xb) - e), c1 = clampX(std::max(xa, xb) + e);
            for (int c = c0; c <= c1; ++c) entries.push_back({r * mNx + c, id});
        }
    }
    mStart.assign(size_t(mNx) * mNy + 1, 0);
    for (const auto& en : entries) ++mStart[en.first + 1];
    for (size_t c = 0; c + 1 < mStart.size(); ++c) mStart[c + 1] += mStart[c];
    mItems.resize(entries.size());
    std::vector<int> fill(mStart.begin(), mStart.end() - 1);
    for (const auto& en : entries) mItems[fill[en.first]++] = en.second;
}

bool SightGeometry::blocks(const Segment& g, Vec2 a, Vec2 b) const {
    if (segmentDist2(a, b, g.a, g.b) > g.halfThickness * g.halfThickness) return false;
    if (g.obstacle < 0) return true;
    // An obstacle does not hide points on itself (its own face, a location placed on it).
    const Box& box = mBoxes[g.obstacle];
    auto on = [&](Vec2 q) {
        const Vec2 r = q - box.center;
        const Vec2 ay = {-box.axisX.y, box.axisX.x};
        return std::fabs(dot(r, box.axisX)) <= box.half.x + kOnBox &&
               std::fabs(dot(r, ay)) <= box.half.y + kOnBox;
    };
    return !on(a) && !on(b);
}

bool SightGeometry::onFloor(Vec2 a, Vec2 b) const {
    if (mFloor.empty()) return true;
    auto in = [](const Rect& r, Vec2 q) {
        return q.x >= r.min.x && q.x <= r.max.x && q.y >= r.min.y && q.y <= r.max.y;
    };
    // Rectangles are convex: both ends in one of them is the common case.
    for (const Rect& r : mFloor)
        if (in(r, a) && in(r, b)) return true;
    // Otherwise the union of the parameter intervals inside each rectangle must cover [0, 1].
    auto& iv = tSight.intervals;
    iv.clear();
    const Vec2 d = b - a;
    for (const Rect& r : mFloor) {
        float t0 = 0, t1 = 1;
        const float lo[2] = {r.min.x, r.min.y}, hi[2] = {r.max.x, r.max.y};
        const float p[2] = {a.x, a.y}, v[2] = {d.x, d.y};
        bool empty = false;
        for (int k = 0; k < 2 && !empty; ++k) {
            if (std::fabs(v[k]) < 1e-12f) {
                empty = p[k] < lo[k] || p[k] > hi[k];
                continue;
            }
            float ta = (lo[k] - p[k]) / v[k], tb = (hi[k] - p[k]) / v[k];
            if (ta > tb) std::swap(ta, tb);
            t0 = std::max(t0, ta), t1 = std::min(t1, tb);
            empty = t0 > t1;
        }
        if (!empty) iv.push_back({t0, t1});
    }
    std::sort(iv.begin(), iv.end());
    float covered = 0;
    for (const auto& [t0, t1] : iv) {
        if (t0 > covered + 1e-6f) return false;
        covered = std::max(covered, t1);
        if (covered >= 1 - 1e-6f) return true;
    }
    return false;
}

bool SightGeometry::visible(Vec2 a, Vec2 b) const {
    if (!onFloor(a, b)) return false;
    if (mSegments.empty()) return true;

    // Clip the sight line to the grid box; no blocker lies outside it.
    const Vec2 d = b - a;
    float t0 = 0, t1 = 1;
    {
        const float lo[2] = {mOrigin.x, mOrigin.y};
        const float hi[2] = {mOrigin.x + float(mNx) * mCell, mOrigin.y + float(mNy) * mCell};
        const float p[2] = {a.x, a.y}, v[2] = {d.x, d.y};
        for (int k = 0; k < 2; ++k) {
            if (std::fabs(v[k]) < 1e-12f) {
                if (p[k] < lo[k] || p[k] > hi[k]) return true;
                continue;
            }
            float ta = (lo[k] - p[k]) / v[k], tb = (hi[k] - p[k]) / v[k];
            if (ta > tb) std::swap(ta, tb);
            t0 = std::max(t0, ta), t1 = std::min(t1, tb);
            if (t0 > t1) return true;
        }
    }

    SightScratch& scratch = tSight;
    if (scratch.stamp.size() < mSegments.size()) scratch.stamp.resize(mSegments.size(), 0);
    if (++scratch.current == 0) { // wrapped: forget every old stamp
        std::fill(scratch.stamp.begin(), scratch.stamp.end(), 0u);
        scratch.current = 1;
    }
    const uint32_t mark = scratch.current;

    const Vec2 p0 = a + d * t0, p1 = a + d * t1;
    auto cellX = [&](float x) {
        return std::clamp(int(std::floor((x - mOrigin.x) * mInvCell)), 0, mNx - 1);
    };
    auto cellY = [&](float y) {
        return std::clamp(int(std::floor((y - mOrigin.y) * mInvCell)), 0, mNy - 1);
    };
    int cx = cellX(p0.x), cy = cellY(p0.y);
    const int ex = cellX(p1.x), ey = cellY(p1.y);
    const int stepX = d.x > 0 ? 1 : (d.x < 0 ? -1 : 0);
    const int stepY = d.y > 0 ? 1 : (d.y < 0 ? -1 : 0);
    // Parameter t (along a→b) of the next vertical / horizontal cell boundary, and the step.
    auto firstBoundary = [&](int c, int step, float origin, float p, float v) {
        if (step == 0) return INFINITY;
        const float edge = origin + float(c + (step > 0 ? 1 : 0)) * mCell;
        return (edge - p) / v;
    };
    float tMaxX = firstBoundary(cx, stepX, mOrigin.x, a.x, d.x);
    float tMaxY = firstBoundary(cy, stepY, mOrigin.y, a.y, d.y);
    const float tDeltaX = stepX ? mCell / std::fabs(d.x) : INFINITY;
    const float tDeltaY = stepY ? mCell / std::fabs(d.y) : INFINITY;

    for (int guard = mNx + mNy + 2; guard > 0; --guard) {
        const int c = cy * mNx + cx;
        for (int k = mStart[c]; k < mStart[c + 1]; ++k) {
            const int id = mItems[k];
            if (scratch.stamp[id] == mark) continue;
            scratch.stamp[id] = mark;
            if (blocks(mSegments[id], a, b)) return false;
        }
        if (cx == ex && cy == ey) break;
        if (tMaxX < tMaxY) {
            cx += stepX;
            tMaxX += tDeltaX;
        } else {
            cy += stepY;
            tMaxY += tDeltaY;
        }
        if (cx < 0 || cx >= mNx || cy < 0 || cy >= mNy) break;
    }
    return true;
}

// ---------------------------------------------------------------- perception

Vec2 heading(const Scenario& sc, const SimState& s, int agent) {
    const Vec2 v = s.vel[agent];
    const float speed = length(v);
    if (speed > sight::kMovingSpeed) return v * (1.0f / speed);
    const int g = s.goal[agent];
    if (g >= 0 && g < int(sc.locations.size())) {
        const Vec2 d = sc.locations[g].position - s.pos[agent];
        const float l = length(d);
        if (l > 1e-4f) return d * (1.0f / l);
    }
    return {1.0f, 0.0f};
}

bool sees(const Scenario& sc, const SightGeometry& geometry, const SimState& s,
          const PerceptionParams& params, int agent, Vec2 point) {
    assert(agent >= 0 && agent < int(s.size()));
    if (!s.active[agent] || !finite(s.pos[agent])) return false;
    return pointInView(geometry, clampParams(params), s.pos[agent], heading(sc, s, agent), point);
}

Perception perceive(const Scenario& sc, const SightGeometry& geometry, const SimState& s,
                    const PerceptionParams& params, int agent) {
    assert(agent >= 0 && agent < int(s.size()));
    Perception out;
    reset(out, agent);
    if (!s.active[agent] || !finite(s.pos[agent])) return out;
    const Limits lim = clampParams(params);
    const Vec2 p = s.pos[agent], h = heading(sc, s, agent);
    std::vector<Candidate> cand;
    Candidate c;
    for (int j = 0; j < int(s.size()); ++j)
        if (consider(s, agent, j, p, h, lim, c)) cand.push_back(c);
    std::sort(cand.begin(), cand.end(), nearer);
    for (const Candidate& k : cand) {
        if (int(out.agents.size()) >= lim.maxAgents) break;
        if (geometry.visible(p, s.pos[k.agent])) accept(sc, s, agent, p, h, k, out);
    }
    seeObjects(sc, s, geometry, lim, p, h, out);
    return out;
}

void perceiveAll(const Scenario& sc, const SightGeometry& geometry, const SimState& s,
                 const PerceptionParams& params, const std::vector<int>& agents,
                 std::vector<Perception>& out) {
    out.resize(agents.size());
    const Limits lim = clampParams(params);
    PointGrid grid;
    grid.build(s, lim.range);
    const float cell = 1.0f / grid.invCell;
    std::vector<Candidate> heap; // min-heap by nearer()
    auto later = [](const Candidate& a, const Candidate& b) { return nearer(b, a); };
    for (size_t k = 0; k < agents.size(); ++k) {
        const int i = agents[k];
        assert(i >= 0 && i < int(s.size()));
        reset(out[k], i);
        if (!s.active[i] || !finite(s.pos[i])) continue;
        const Vec2 p = s.pos[i], h = heading(sc, s, i);
        if (grid.nx > 0 && lim.maxAgents > 0) {
            // Scan square rings of cells outward from the eye's cell. After ring r, every
            // agent not yet scanned is at least r cells away, so candidates nearer than that
            // are final and can be tested in order; stop once maxAgents are in sight.
            heap.clear();
            const int sx = grid.cx(p.x), sy = grid.cy(p.y);
            const int lastRing = std::max({sx, grid.nx - 1 - sx, sy, grid.ny - 1 - sy});
            auto scan = [&](int cx, int cy) {
                Candidate c;
                const int cl = cy * grid.nx + cx;
                for (int q = grid.start[cl]; q < grid.start[cl + 1]; ++q)
                    if (consider(s, i, grid.items[q], p, h, lim, c)) {
                        heap.push_back(c);
                        std::push_heap(heap.begin(), heap.end(), later);
                    }
            };
            for (int r = 0;; ++r) {
                const int y0 = std::max(sy - r, 0), y1 = std::min(sy + r, grid.ny - 1);
                for (int cy = y0; cy <= y1; ++cy) {
                    if (cy == sy - r || cy == sy + r) {
                        for (int cx = std::max(sx - r, 0); cx <= std::min(sx + r, grid.nx - 1);
                             ++cx)
                            scan(cx, cy);
                    } else {
                        if (sx - r >= 0) scan(sx - r, cy);
                        if (sx + r < grid.nx) scan(sx + r, cy);
                    }
                }
                // 1 cm of slack covers rounding in the cell assignment.
                const float reach = float(r) * cell - 0.01f;
                const bool last = r >= lastRing || reach > lim.range;
                const float bound2 = last ? INFINITY : (reach > 0 ? reach * reach : 0.0f);
                while (!heap.empty() && heap.front().d2 < bound2 &&
                       int(out[k].agents.size()) < lim.maxAgents) {
                    std::pop_heap(heap.begin(), heap.end(), later);
                    const Candidate c = heap.back();
                    heap.pop_back();
                    if (geometry.visible(p, s.pos[c.agent])) accept(sc, s, i, p, h, c, out[k]);
                }
                if (last || int(out[k].agents.size()) >= lim.maxAgents) break;
            }
        }
        seeObjects(sc, s, geometry, lim, p, h, out[k]);
    }
}

const char* activityOf(const Scenario& sc, const SimState& s, int agent) {
    const int k = sc.params.decisionInterval;
    if (agent < int(s.lastDialogFrame.size()) && s.lastDialogFrame[agent] >= 0 &&
        s.frame - s.lastDialogFrame[agent] < k)
        return "talking";
    const Vec2 v = s.vel[agent];
    return v.x * v.x + v.y * v.y > sight::kWalkingSpeed * sight::kWalkingSpeed ? "walking" : "standing";
}

std::string describe(const Scenario& sc, const SimState& s, const Perception& p) {
    if (p.agents.empty() && p.obstacles.empty() && p.locations.empty()) return "I see nothing.";
    std::string out = "I see: ";
    bool first = true;
    auto item = [&](const std::string& what, float distance, float bearing) {
        if (!first) out += "; ";
        first = false;
        out += what;
        out += ' ';
        appendMetres(out, distance);
        out += bearingWords(bearing);
    };
    for (const SeenAgent& a : p.agents) {
        item("agent " + std::to_string(sc.agents[a.agent].id) + (a.isFriend ? " (friend)" : ""),
             a.distance, a.bearing);
        out += ", ";
        out += activityOf(sc, s, a.agent);
    }
    for (const SeenObstacle& o : p.obstacles)
        item("the " + sc.obstacles[o.obstacle].name, o.distance, o.bearing);
    for (const SeenLocation& l : p.locations)
        item("the " + sc.locations[l.location].name, l.distance, l.bearing);
    out += '.';
    return out;
}

} // namespace crowd::sim

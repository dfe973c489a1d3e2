#include "app/walkable_area.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <map>
#include <numbers>
#include <set>
#include <utility>

#include "sim/scenario/scenario.h"

// How it is computed: every edge of the input rectangles (bounds, floor rectangles, wall
// segments, obstacles) is split where any other edge meets it; each piece is kept as a
// boundary edge when the walkable area lies on exactly one side of it (probed just beside
// its midpoint), directed with the area on its left. The pieces are then joined into rings,
// at a vertex always taking the next edge clockwise from where the ring came from, so that
// rings touching at a point stay separate rings; counter-clockwise rings are outer rings,
// clockwise ones holes. No buffer, no rasterisation: the rings lie on the input edges.

namespace crowd::app {

namespace {

using P = PlanePoint;

constexpr double kSnap = 1e-7;  ///< Points closer than this are one point [m].
constexpr double kProbe = 1e-6; ///< How far beside an edge its two sides are probed [m].

P operator-(P a, P b) { return {a.x - b.x, a.y - b.y}; }
P operator+(P a, P b) { return {a.x + b.x, a.y + b.y}; }
P operator*(P a, double k) { return {a.x * k, a.y * k}; }
double cross(P a, P b) { return a.x * b.y - a.y * b.x; }
double dot(P a, P b) { return a.x * b.x + a.y * b.y; }

/// The double nearest to a float's shortest decimal: 7.85f becomes 7.85, not
/// 7.849999904632568, so the corners of the file's rectangles print as written.
double decimal(float v) {
    char text[32];
    const auto end = std::to_chars(text, text + sizeof text, v).ptr;
    double d = 0;
    std::from_chars(text, end, d);
    return d + 0.0; // no -0
}
P decimal(sim::Vec2 v) { return {decimal(v.x), decimal(v.y)}; }

double signedArea(const std::vector<P>& ring) {
    double a = 0;
    for (size_t i = 0, n = ring.size(); i < n; ++i) a += cross(ring[i], ring[(i + 1) % n]);
    return a / 2;
}

/// A convex polygon, counter-clockwise, with its bounding box.
struct Convex {
    std::vector<P> pts;
    P lo, hi;
    explicit Convex(std::vector<P> p) : pts(std::move(p)) {
        if (signedArea(pts) < 0) std::reverse(pts.begin(), pts.end());
        lo = hi = pts[0];
        for (P q : pts) {
            lo = {std::min(lo.x, q.x), std::min(lo.y, q.y)};
            hi = {std::max(hi.x, q.x), std::max(hi.y, q.y)};
        }
    }
    /// Strictly inside (the probes are never on an edge).
    bool contains(P p) const {
        if (p.x <= lo.x || p.x >= hi.x || p.y <= lo.y || p.y >= hi.y) return false;
        for (size_t i = 0, n = pts.size(); i < n; ++i)
            if (cross(pts[(i + 1) % n] - pts[i], p - pts[i]) <= 0) return false;
        return true;
    }
};

Convex rect(const sim::Rect& r) {
    const P a = decimal(r.min), b = decimal(r.max);
    return Convex({a, {b.x, a.y}, b, {a.x, b.y}});
}

/// Points of the plane, those within kSnap of each other merged.
class Points {
public:
    int add(P p) {
        const int64_t cx = cell(p.x), cy = cell(p.y);
        for (int64_t x = cx - 1; x <= cx + 1; ++x)
            for (int64_t y = cy - 1; y <= cy + 1; ++y) {
                const auto it = mGrid.find({x, y});
                if (it == mGrid.end()) continue;
                for (int i : it->second)
                    if (std::hypot(pts[size_t(i)].x - p.x, pts[size_t(i)].y - p.y) <= kSnap) return i;
            }
        pts.push_back(p);
        mGrid[{cx, cy}].push_back(int(pts.size() - 1));
        return int(pts.size() - 1);
    }
    std::vector<P> pts;

private:
    static int64_t cell(double v) { return int64_t(std::floor(v / kSnap)); }
    std::map<std::pair<int64_t, int64_t>, std::vector<int>> mGrid;
};

struct Segment {
    int a, b; ///< Point indices.
};

/// Point-in-polygon by ray crossing (the point is never on the ring).
bool ringContains(const std::vector<P>& ring, P p) {
    bool in = false;
    for (size_t i = 0, n = ring.size(), j = n - 1; i < n; j = i++)
        if ((ring[i].y > p.y) != (ring[j].y > p.y) &&
            p.x < ring[j].x + (ring[i].x - ring[j].x) * (p.y - ring[j].y) / (ring[i].y - ring[j].y))
            in = !in;
    return in;
}

/// Splits a closed walk of point indices where it passes a point twice, into simple loops.
std::vector<std::vector<int>> simpleLoops(const std::vector<int>& walk) {
    std::vector<std::vector<int>> loops;
    std::vector<int> stack;
    std::map<int, size_t> at;
    for (int v : walk) {
        const auto it = at.find(v);
        if (it == at.end()) {
            at[v] = stack.size();
            stack.push_back(v);
            continue;
        }
        const size_t i = it->second;
        loops.emplace_back(stack.begin() + std::ptrdiff_t(i), stack.end());
        for (size_t j = i + 1; j < stack.size(); ++j) at.erase(stack[j]);
        stack.resize(i + 1);
    }
    loops.push_back(std::move(stack));
    return loops;
}

/// Drops the points where a ring goes straight on (an edge split where another met it).
void dropStraightPoints(std::vector<P>& ring) {
    for (bool changed = true; changed && ring.size() >= 3;) {
        changed = false;
        for (size_t i = 0; i < ring.size() && ring.size() >= 3; ++i) {
            const P prev = ring[(i + ring.size() - 1) % ring.size()], next = ring[(i + 1) % ring.size()];
            const P u = ring[i] - prev, v = next - ring[i];
            if (std::abs(cross(u, v)) <= 1e-12 * std::hypot(u.x, u.y) * std::hypot(v.x, v.y) && dot(u, v) > 0) {
                ring.erase(ring.begin() + std::ptrdiff_t(i));
                changed = true;
            }
        }
    }
}

} // namespace

WalkableArea walkableArea(const sim::Scenario& sc) {
    const Convex bounds = rect(sc.bounds);
    std::vector<Convex> floors, blockers;
    for (const sim::Rect& r : sc.floor) floors.push_back(rect(r));
    for (const sim::Wall& w : sc.walls)
        for (size_t i = 0; i + 1 < w.points.size(); ++i) {
            std::array<sim::Vec2, 4> q;
            if (!sim::wallSegmentCorners(w, i, q)) continue;
            blockers.push_back(Convex({decimal(q[0]), decimal(q[1]), decimal(q[2]), decimal(q[3])}));
        }
    for (const sim::Obstacle& o : sc.obstacles) {
        const auto q = sim::obstacleCorners(o);
        blockers.push_back(Convex({decimal(q[0]), decimal(q[1]), decimal(q[2]), decimal(q[3])}));
    }
    auto walkable = [&](P p) {
        if (!bounds.contains(p)) return false;
        if (!floors.empty() && std::none_of(floors.begin(), floors.end(), [&](const Convex& c) { return c.contains(p); }))
            return false;
        return std::none_of(blockers.begin(), blockers.end(), [&](const Convex& c) { return c.contains(p); });
    };

    // Every input edge, and every point where two of them meet.
    Points points;
    std::vector<Segment> edges;
    auto addEdges = [&](const Convex& c) {
        if (std::abs(signedArea(c.pts)) <= kSnap * kSnap) return; // a box of no size cuts nothing
        for (size_t i = 0, n = c.pts.size(); i < n; ++i) {
            const int a = points.add(c.pts[i]), b = points.add(c.pts[(i + 1) % n]);
            if (a != b) edges.push_back({a, b});
        }
    };
    addEdges(bounds);
    for (const Convex& c : floors) addEdges(c);
    for (const Convex& c : blockers) addEdges(c);
    for (size_t i = 0; i < edges.size(); ++i)
        for (size_t j = i + 1; j < edges.size(); ++j) {
            const P a = points.pts[size_t(edges[i].a)], b = points.pts[size_t(edges[i].b)];
            const P c = points.pts[size_t(edges[j].a)], d = points.pts[size_t(edges[j].b)];
            if (std::max(a.x, b.x) < std::min(c.x, d.x) - kSnap || std::max(c.x, d.x) < std::min(a.x, b.x) - kSnap ||
                std::max(a.y, b.y) < std::min(c.y, d.y) - kSnap || std::max(c.y, d.y) < std::min(a.y, b.y) - kSnap)
                continue;
            const P r = b - a, s = d - c;
            const double den = cross(r, s);
            // Parallel edges meet only where one's end lies on the other: found below.
            if (std::abs(den) <= 1e-12 * std::hypot(r.x, r.y) * std::hypot(s.x, s.y)) continue;
            const double t = cross(c - a, s) / den, u = cross(c - a, r) / den;
            if (t < 0 || t > 1 || u < 0 || u > 1) continue;
            P x = a + r * t;
            // An axis-parallel edge gives its coordinate exactly (13.15, not 13.149999999999999).
            if (r.x == 0) x.x = a.x;
            else if (s.x == 0) x.x = c.x;
            if (r.y == 0) x.y = a.y;
            else if (s.y == 0) x.y = c.y;
            points.add(x);
        }

    // Split each edge at the points on it; keep the pieces with walkable floor on one side.
    std::vector<int> byX(points.pts.size());
    for (size_t i = 0; i < byX.size(); ++i) byX[i] = int(i);
    std::sort(byX.begin(), byX.end(), [&](int p, int q) { return points.pts[size_t(p)].x < points.pts[size_t(q)].x; });
    std::set<std::pair<int, int>> pieces; // undirected, (lower index, higher index)
    std::vector<std::pair<double, int>> on;
    for (const Segment& e : edges) {
        const P a = points.pts[size_t(e.a)], b = points.pts[size_t(e.b)], r = b - a;
        const double len2 = dot(r, r);
        on.clear();
        const double x0 = std::min(a.x, b.x) - kSnap, x1 = std::max(a.x, b.x) + kSnap;
        auto it = std::lower_bound(byX.begin(), byX.end(), x0, [&](int p, double x) { return points.pts[size_t(p)].x < x; });
        for (; it != byX.end() && points.pts[size_t(*it)].x <= x1; ++it) {
            const P p = points.pts[size_t(*it)];
            const double t = std::clamp(dot(p - a, r) / len2, 0.0, 1.0);
            const P foot = a + r * t;
            if (std::hypot(p.x - foot.x, p.y - foot.y) <= kSnap) on.push_back({t, *it});
        }
        std::sort(on.begin(), on.end());
        for (size_t k = 0; k + 1 < on.size(); ++k)
            if (on[k].second != on[k + 1].second)
                pieces.insert(std::minmax(on[k].second, on[k + 1].second));
    }
    std::vector<Segment> boundary; // directed: walkable floor on the left
    for (const auto& [pa, pb] : pieces) {
        const P a = points.pts[size_t(pa)], b = points.pts[size_t(pb)], r = b - a;
        const double len = std::hypot(r.x, r.y);
        const double probe = std::min(kProbe, len / 4);
        const P mid = (a + b) * 0.5, left = {-r.y / len * probe, r.x / len * probe};
        const bool l = walkable(mid + left), rt = walkable(mid - left);
        if (l && !rt) boundary.push_back({pa, pb});
        else if (rt && !l) boundary.push_back({pb, pa});
    }

    // Join the edges into rings.
    std::vector<std::vector<int>> out(points.pts.size());
    for (size_t i = 0; i < boundary.size(); ++i) out[size_t(boundary[i].a)].push_back(int(i));
    std::vector<bool> used(boundary.size(), false);
    auto direction = [&](const Segment& s) { return points.pts[size_t(s.b)] - points.pts[size_t(s.a)]; };
    std::vector<std::vector<P>> rings;
    for (size_t start = 0; start < boundary.size(); ++start) {
        if (used[start]) continue;
        std::vector<int> walk;
        size_t cur = start;
        bool closed = false;
        while (!used[cur]) {
            used[cur] = true;
            walk.push_back(boundary[cur].a);
            const P back = direction(boundary[cur]) * -1.0;
            const double backAngle = std::atan2(back.y, back.x);
            // The next edge clockwise from the way back: the one bounding the same piece of floor.
            size_t best = SIZE_MAX;
            double bestTurn = 0;
            for (int k : out[size_t(boundary[cur].b)]) {
                const P d = direction(boundary[size_t(k)]);
                double turn = backAngle - std::atan2(d.y, d.x);
                while (turn <= 0) turn += 2 * std::numbers::pi;
                while (turn > 2 * std::numbers::pi) turn -= 2 * std::numbers::pi;
                if (best == SIZE_MAX || turn < bestTurn) best = size_t(k), bestTurn = turn;
            }
            if (best == SIZE_MAX) break;
            if (best == start) {
                closed = true;
                break;
            }
            cur = best;
        }
        if (!closed) continue; // an open chain is no boundary (cannot happen with consistent sides)
        for (const std::vector<int>& loop : simpleLoops(walk)) {
            std::vector<P> ring;
            for (int v : loop) ring.push_back(points.pts[size_t(v)]);
            dropStraightPoints(ring);
            if (ring.size() >= 3 && std::abs(signedArea(ring)) > kSnap * kSnap) rings.push_back(std::move(ring));
        }
    }

    // Outer rings and holes; each hole goes to the smallest outer ring around it.
    std::vector<size_t> shells, holes;
    for (size_t i = 0; i < rings.size(); ++i) (signedArea(rings[i]) > 0 ? shells : holes).push_back(i);
    WalkableArea result;
    result.parts = int(shells.size());
    if (shells.empty()) return result;
    std::vector<std::vector<size_t>> holesOf(shells.size());
    for (size_t h : holes) {
        const std::vector<P>& ring = rings[h];
        const P a = ring[0], b = ring[1], r = b - a;
        const double len = std::hypot(r.x, r.y), probe = std::min(kProbe, len / 4);
        const P outside = (a + b) * 0.5 + P{-r.y / len * probe, r.x / len * probe}; // the floor's side
        size_t owner = SIZE_MAX;
        for (size_t s = 0; s < shells.size(); ++s)
            if (ringContains(rings[shells[s]], outside) &&
                (owner == SIZE_MAX || signedArea(rings[shells[s]]) < signedArea(rings[shells[owner]])))
                owner = s;
        if (owner != SIZE_MAX) holesOf[owner].push_back(h);
    }
    std::vector<double> partArea(shells.size());
    for (size_t s = 0; s < shells.size(); ++s) {
        partArea[s] = signedArea(rings[shells[s]]);
        for (size_t h : holesOf[s]) partArea[s] += signedArea(rings[h]);
    }
    const size_t keep = size_t(std::max_element(partArea.begin(), partArea.end()) - partArea.begin());
    result.rings.push_back(rings[shells[keep]]);
    for (size_t h : holesOf[keep]) result.rings.push_back(rings[h]);
    for (size_t s = 0; s < shells.size(); ++s) (s == keep ? result.area : result.droppedArea) += partArea[s];
    return result;
}

std::string toWkt(const WalkableArea& area) {
    if (area.rings.empty()) return "POLYGON EMPTY";
    std::string wkt = "POLYGON (";
    auto number = [&](double v) {
        char text[32];
        wkt.append(text, std::to_chars(text, text + sizeof text, v + 0.0).ptr);
    };
    for (size_t r = 0; r < area.rings.size(); ++r) {
        wkt += r ? ", (" : "(";
        const std::vector<P>& ring = area.rings[r];
        for (size_t i = 0; i <= ring.size(); ++i) {
            const P p = ring[i % ring.size()];
            if (i) wkt += ", ";
            number(p.x);
            wkt += ' ';
            number(p.y);
        }
        wkt += ')';
    }
    wkt += ')';
    return wkt;
}

} // namespace crowd::app

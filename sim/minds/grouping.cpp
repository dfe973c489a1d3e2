#include "sim/minds/grouping.h"

#include <algorithm>
#include <cmath>

#include "sim/world/state.h"

namespace crowd::sim {

namespace {

// Uniform grid over a set of points (counting sort, stable in input order). Cells are at
// least `wantCell` wide and widened so there are never many more cells than points.
struct PointGrid {
    Vec2 origin;
    float cell = 1, invCell = 1;
    int nx = 0, ny = 0;
    std::vector<int> start; // cell c holds items[start[c] .. start[c+1])
    std::vector<int> items; // indices into the point list given to build
    std::vector<int> cellOf;

    int cx(float x) const { return std::clamp(int((x - origin.x) * invCell), 0, nx - 1); }
    int cy(float y) const { return std::clamp(int((y - origin.y) * invCell), 0, ny - 1); }

    void build(const std::vector<Vec2>& p, float wantCell) {
        const int m = int(p.size());
        nx = ny = 0;
        items.clear();
        if (m == 0) return;
        float x0 = p[0].x, y0 = p[0].y, x1 = x0, y1 = y0;
        for (const Vec2& q : p) {
            x0 = std::min(x0, q.x), x1 = std::max(x1, q.x);
            y0 = std::min(y0, q.y), y1 = std::max(y1, q.y);
        }
        const float w = x1 - x0, h = y1 - y0;
        // nx, ny <= m + 1 and nx * ny <= about 3 m, however the points are spread.
        cell = std::max({wantCell, std::sqrt(w * h / float(m)), std::max(w, h) / float(m)});
        invCell = 1.0f / cell;
        origin = {x0, y0};
        nx = std::min(int(w * invCell), m) + 1;
        ny = std::min(int(h * invCell), m) + 1;
        start.assign(size_t(nx) * ny + 1, 0);
        cellOf.resize(m);
        for (int k = 0; k < m; ++k) {
            cellOf[k] = cy(p[k].y) * nx + cx(p[k].x);
            ++start[cellOf[k] + 1];
        }
        for (size_t c = 0; c + 1 < start.size(); ++c) start[c + 1] += start[c];
        items.resize(m);
        std::vector<int> fill(start.begin(), start.end() - 1);
        for (int k = 0; k < m; ++k) items[fill[cellOf[k]]++] = k;
    }
};


int findRoot(std::vector<int>& parent, int i) {
    while (parent[i] != i) {
        parent[i] = parent[parent[i]]; // path halving
        i = parent[i];
    }
    return i;
}

// Splits one component (agent indices ascending, their positions) by the rule in the header.
void splitComponent(const std::vector<int>& members, const std::vector<Vec2>& pos, int gmax,
                    float radius, std::vector<DialogGroup>& out) {
    const int s = int(members.size());
    const int m = (s + gmax - 1) / gmax, base = s / m, extra = s % m;

    PointGrid grid;
    grid.build(pos, radius);
    // Live (unassigned) items of cell c are items[start[c] .. liveEnd[c]); removal swaps an
    // item behind that end, so assigned members are never scanned again.
    std::vector<int> liveEnd(grid.start.begin() + 1, grid.start.end());
    std::vector<int> slotOf(s);
    for (int q = 0; q < s; ++q) slotOf[grid.items[q]] = q;
    std::vector<char> assigned(s, 0);
    auto remove = [&](int k) {
        const int c = grid.cellOf[k];
        const int last = --liveEnd[c], q = slotOf[k];
        const int other = grid.items[last];
        std::swap(grid.items[q], grid.items[last]);
        slotOf[other] = q;
        slotOf[k] = last;
        assigned[k] = 1;
    };

    std::vector<int> order(s);
    for (int k = 0; k < s; ++k) order[k] = k;
    std::sort(order.begin(), order.end(), [&](int a, int b) {
        if (pos[a].x != pos[b].x) return pos[a].x < pos[b].x;
        if (pos[a].y != pos[b].y) return pos[a].y < pos[b].y;
        return a < b; // local order is ascending agent index
    });

    struct Near {
        float d2;
        int k;
    };
    auto better = [](const Near& a, const Near& b) {
        return a.d2 < b.d2 || (a.d2 == b.d2 && a.k < b.k);
    };
    std::vector<Near> best;
    const int maxRing = std::max(grid.nx, grid.ny);
    size_t next = 0;
    for (int t = 0; t < m; ++t) {
        const int want = base + (t < extra ? 1 : 0);
        while (assigned[order[next]]) ++next;
        const int seed = order[next];
        remove(seed);
        const Vec2 p = pos[seed];
        const int need = want - 1;
        best.clear();
        const int sx = grid.cx(p.x), sy = grid.cy(p.y);
        auto scanCell = [&](int cx, int cy) {
            const int c = cy * grid.nx + cx;
            for (int q = grid.start[c]; q < liveEnd[c]; ++q) {
                const Near n = {dist2(p, pos[grid.items[q]]), grid.items[q]};
                if (int(best.size()) < need) {
                    best.push_back(n);
                } else if (better(n, best.back())) {
                    best.back() = n;
                } else {
                    continue;
                }
                for (size_t i = best.size() - 1; i > 0 && better(best[i], best[i - 1]); --i)
                    std::swap(best[i], best[i - 1]);
            }
        };
        // Grow square rings of cells around the seed until nothing outside can be nearer.
        for (int r = 0; need > 0 && r <= maxRing; ++r) {
            const int y0 = std::max(sy - r, 0), y1 = std::min(sy + r, grid.ny - 1);
            for (int cy = y0; cy <= y1; ++cy) {
                if (cy == sy - r || cy == sy + r) {
                    for (int cx = std::max(sx - r, 0); cx <= std::min(sx + r, grid.nx - 1); ++cx)
                        scanCell(cx, cy);
                } else {
                    if (sx - r >= 0) scanCell(sx - r, cy);
                    if (sx + r < grid.nx) scanCell(sx + r, cy);
                }
            }
            // Points in ring r+1 or beyond are at least r cells away; a small margin keeps
            // float rounding from cutting off an exact tie.
            const float reach = float(r) * grid.cell;
            if (int(best.size()) == need && best.back().d2 < reach * reach * (1.0f - 1e-5f)) break;
        }
        DialogGroup g;
        g.members.reserve(want);
        g.members.push_back(members[seed]);
        for (const Near& n : best) {
            remove(n.k);
            g.members.push_back(members[n.k]);
        }
        std::sort(g.members.begin(), g.members.end());
        if (g.members.size() >= 2) out.push_back(std::move(g));
    }
}

} // namespace

void findDialogGroups(const Scenario& sc, const SimState& s, std::vector<DialogGroup>& out) {
    out.clear();
    const float radius = sc.params.dialogRadius;
    if (!(radius > 0)) return;
    const float r2 = radius * radius;
    const int gmax = std::max(2, sc.params.groupMax);
    const int n = int(s.size());

    std::vector<int> who; // grid point k is agent who[k], ascending
    std::vector<Vec2> pts;
    who.reserve(n);
    pts.reserve(n);
    for (int i = 0; i < n; ++i)
        if (s.active[i] && std::isfinite(s.pos[i].x) && std::isfinite(s.pos[i].y)) {
            who.push_back(i);
            pts.push_back(s.pos[i]);
        }
    if (who.size() < 2) return;
    PointGrid grid;
    grid.build(pts, radius);

    // Union-find over grid points; the root of a component is its lowest point (and so its
    // lowest agent index).
    const int m = int(who.size());
    std::vector<int> parent(m);
    for (int k = 0; k < m; ++k) parent[k] = k;
    auto link = [&](int a, int b) {
        if (dist2(pts[a], pts[b]) > r2) return;
        const int ra = findRoot(parent, a), rb = findRoot(parent, b);
        if (ra < rb) parent[rb] = ra;
        else if (rb < ra) parent[ra] = rb;
    };
    // Each pair once: the rest of the own cell, the east cell, and the three cells of the row
    // above (cells are at least the radius wide, so no other cell can hold a partner).
    for (int cy = 0; cy < grid.ny; ++cy)
        for (int cx = 0; cx < grid.nx; ++cx) {
            const int c = cy * grid.nx + cx;
            for (int q = grid.start[c]; q < grid.start[c + 1]; ++q) {
                const int a = grid.items[q];
                for (int u = q + 1; u < grid.start[c + 1]; ++u) link(a, grid.items[u]);
                if (cx + 1 < grid.nx)
                    for (int u = grid.start[c + 1]; u < grid.start[c + 2]; ++u)
                        link(a, grid.items[u]);
                if (cy + 1 < grid.ny) {
                    const int row = (cy + 1) * grid.nx;
                    const int b = grid.start[row + std::max(cx - 1, 0)];
                    const int e = grid.start[row + std::min(cx + 1, grid.nx - 1) + 1];
                    for (int u = b; u < e; ++u) link(a, grid.items[u]);
                }
            }
        }

    // Components as CSR lists by root, members ascending.
    std::vector<int> count(m + 1, 0), root(m);
    for (int k = 0; k < m; ++k) ++count[(root[k] = findRoot(parent, k)) + 1];
    for (int k = 0; k < m; ++k) count[k + 1] += count[k];
    std::vector<int> list(m), fill(count.begin(), count.end() - 1);
    for (int k = 0; k < m; ++k) list[fill[root[k]]++] = k;

    std::vector<int> members;
    std::vector<Vec2> mpos;
    bool split = false;
    for (int r = 0; r < m; ++r) {
        const int size = count[r + 1] - count[r];
        if (size < 2) continue;
        members.clear();
        for (int q = count[r]; q < count[r + 1]; ++q) members.push_back(who[list[q]]);
        if (size <= gmax) {
            out.push_back({members});
            continue;
        }
        mpos.clear();
        for (int q = count[r]; q < count[r + 1]; ++q) mpos.push_back(pts[list[q]]);
        splitComponent(members, mpos, gmax, radius, out);
        split = true;
    }
    // Unsplit components arrive in order of their lowest member; split ones interleave.
    if (split)
        std::sort(out.begin(), out.end(), [](const DialogGroup& a, const DialogGroup& b) {
            return a.members[0] < b.members[0];
        });
}

} // namespace crowd::sim

#include "render/overlay_lines.h"

#include <cmath>

#include <glm/glm.hpp>

namespace crowd::render {

namespace {

/// Ribbon triangles of the polyline `points` (n of them) of `l`, flat on the plane l.z.
void ribbon(const LineRef& l, const sim::Vec2* points, size_t n, std::vector<FlatVertex>& out) {
    if (n < 2) return;
    const size_t segs = l.closed ? n : n - 1;
    const float h = l.width * 0.5f;
    for (size_t k = 0; k < segs; ++k) {
        const sim::Vec2 a = points[k], b = points[(k + 1) % n];
        float dx = b.x - a.x, dy = b.y - a.y;
        const float len = std::sqrt(dx * dx + dy * dy);
        if (len <= 1e-6f) continue;
        dx /= len;
        dy /= len;
        // Extended by half the width at both ends, so consecutive segments overlap at joints.
        const float ax = a.x - dx * h, ay = a.y - dy * h, bx = b.x + dx * h, by = b.y + dy * h;
        const float nx = -dy * h, ny = dx * h;
        const FlatVertex q[4] = {{{ax + nx, ay + ny, l.z}, {l.color.r, l.color.g, l.color.b, l.color.a}},
                                 {{ax - nx, ay - ny, l.z}, {l.color.r, l.color.g, l.color.b, l.color.a}},
                                 {{bx - nx, by - ny, l.z}, {l.color.r, l.color.g, l.color.b, l.color.a}},
                                 {{bx + nx, by + ny, l.z}, {l.color.r, l.color.g, l.color.b, l.color.a}}};
        for (int i : {0, 1, 2, 0, 2, 3}) out.push_back(q[i]);
    }
}

} // namespace

void OverlayLines::upload(const std::vector<SceneLine>& sceneLines) {
    linePoints.clear();
    lines.clear();
    for (const SceneLine& l : sceneLines) {
        if (l.points.size() < 2) continue;
        lines.push_back({uint32_t(linePoints.size()), uint32_t(l.points.size()), l.width, l.z, l.closed, l.color});
        linePoints.insert(linePoints.end(), l.points.begin(), l.points.end());
    }
}

void OverlayLines::buildRibbons(const glm::mat4& vp, int w, int h) {
    constexpr float kMinPx = 3; // shortest segment kept [px]
    lineVerts.clear();
    for (const LineRef& l : lines) {
        const sim::Vec2* p = linePoints.data() + l.first;
        const size_t n = l.count;
        keptPoints.clear();
        glm::vec2 last(0);
        bool lastOnScreen = false;
        for (size_t k = 0; k < n; ++k) {
            const glm::vec4 c = vp * glm::vec4(p[k].x, p[k].y, l.z, 1);
            const bool onScreen = c.w > 1e-4f; // in front of the eye: measurable
            const glm::vec2 q = onScreen ? glm::vec2(c.x / c.w * 0.5f * float(w), c.y / c.w * 0.5f * float(h))
                                         : glm::vec2(0);
            const bool end = !l.closed && k + 1 == n;
            if (k == 0 || end || !onScreen || !lastOnScreen || glm::dot(q - last, q - last) >= kMinPx * kMinPx) {
                keptPoints.push_back(p[k]);
                last = q;
                lastOnScreen = onScreen;
            }
        }
        // A ring only pixels across keeps a hexagon's corners.
        if (l.closed && keptPoints.size() < 6 && n > 6) {
            keptPoints.clear();
            for (size_t k = 0; k < 6; ++k) keptPoints.push_back(p[k * n / 6]);
        }
        ribbon(l, keptPoints.data(), keptPoints.size(), lineVerts);
    }
}

} // namespace crowd::render

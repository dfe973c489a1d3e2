// The geometry of a scenario's shapes that the navmesh cut, collisions and the editor's
// picking share, so that they agree to the last bit.
#include "sim/scenario/scenario.h"

#include <algorithm>
#include <cmath>

namespace crowd::sim {

std::array<Vec2, 4> obstacleCorners(const Obstacle& o) {
    const float a = o.rotation * 3.14159265358979f / 180.0f;
    const float cs = std::cos(a), sn = std::sin(a);
    const float hx = o.size.x * 0.5f, hy = o.size.y * 0.5f;
    const float lx[4] = {-hx, hx, hx, -hx}, ly[4] = {-hy, -hy, hy, hy};
    std::array<Vec2, 4> c;
    for (int k = 0; k < 4; ++k)
        c[k] = {o.center.x + lx[k] * cs - ly[k] * sn, o.center.y + lx[k] * sn + ly[k] * cs};
    return c;
}

bool wallSegmentCorners(const Wall& wall, size_t i, std::array<Vec2, 4>& corners) {
    const float h = wall.thickness * 0.5f;
    const Vec2 a = wall.points[i], b = wall.points[i + 1];
    const float dx = b.x - a.x, dy = b.y - a.y;
    const float len = std::sqrt(dx * dx + dy * dy);
    if (len < 1e-6f) return false;
    const float ux = dx / len * h, uy = dy / len * h; // along, half thickness
    // Extend both ends by half the thickness so joints between segments close.
    corners = {Vec2{a.x - ux + uy, a.y - uy - ux}, Vec2{b.x + ux + uy, b.y + uy - ux},
               Vec2{b.x + ux - uy, b.y + uy + ux}, Vec2{a.x - ux - uy, a.y - uy + ux}};
    return true;
}

} // namespace crowd::sim

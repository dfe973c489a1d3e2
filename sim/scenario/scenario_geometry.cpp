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

} // namespace crowd::sim

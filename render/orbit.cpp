#include "render/orbit.h"

#include <algorithm>
#include <cmath>

#include "render/projection.h"

namespace crowd::render {

namespace {

// Straight-down views stand this far above the target at least, so that walls and agents
// are never behind the eye of an orthographic camera however near it zooms [m].
constexpr float kPlanEyeHeight = 100;

bool floorAt(const Camera& c, const ViewArea& a, float x, float y, sim::Vec2* out) {
    return floorUnderPixel(c, int(std::lround(a.width)), int(std::lround(a.height)), x, y, out);
}

} // namespace

WindowRect freeRect(const ViewArea& a) {
    if (a.free.w > 1 && a.free.h > 1) return a.free;
    return {0, 0, a.width, a.height};
}

Camera orbitCamera(const Orbit& o, const ViewArea& area) {
    Camera c;
    c.fovYDeg = o.fovYDeg;
    c.target[0] = o.target.x, c.target[1] = o.target.y, c.target[2] = 0;
    const float d = std::clamp(o.distance, kMinDistance, kMaxDistance);
    if (o.mode == ViewMode::Orbit) {
        const float p = std::clamp(o.pitchDeg, 5.0f, 89.0f) * kPi / 180, y = o.yawDeg * kPi / 180;
        c.eye[0] = o.target.x + d * std::cos(p) * std::cos(y);
        c.eye[1] = o.target.y + d * std::cos(p) * std::sin(y);
        c.eye[2] = d * std::sin(p);
        c.nearZ = std::max(0.05f, d * 0.01f);
        c.farZ = std::max(500.0f, d * 4);
    } else {
        // Straight down, north (+y) up.
        const float h = o.mode == ViewMode::Plan ? std::max(d, kPlanEyeHeight) : d;
        c.eye[0] = o.target.x, c.eye[1] = o.target.y, c.eye[2] = h;
        c.up[0] = 0, c.up[1] = 1, c.up[2] = 0;
        c.nearZ = o.mode == ViewMode::Plan ? 1.0f : std::max(0.05f, d * 0.01f);
        c.farZ = h + 50;
        // The same floor scale at the target as the perspective view from `d`.
        if (o.mode == ViewMode::Plan) c.orthoHeight = 2 * d * std::tan(o.fovYDeg * 0.5f * kPi / 180);
    }
    const WindowRect f = freeRect(area);
    c.shift[0] = (f.x + f.w * 0.5f) / area.width * 2 - 1;
    c.shift[1] = 1 - (f.y + f.h * 0.5f) / area.height * 2;
    return c;
}

void panUnderCursor(Orbit& o, const ViewArea& area, float fromX, float fromY, float toX, float toY) {
    const Camera c = orbitCamera(o, area);
    sim::Vec2 a, b;
    if (!floorAt(c, area, fromX, fromY, &a) || !floorAt(c, area, toX, toY, &b)) return;
    // Near the horizon a pixel spans kilometres: such a grab would throw the scene away.
    const float reach = 20 * std::max(o.distance, 10.0f);
    if (sim::length(a - o.target) > reach || sim::length(b - o.target) > reach) return;
    // Moving the camera by (a - b) moves what is under every pixel by the same.
    o.target += a - b;
}

void zoomAt(Orbit& o, const ViewArea& area, float x, float y, float factor) {
    const float d = std::clamp(o.distance * factor, kMinDistance, kMaxDistance);
    const float k = d / std::max(o.distance, 1e-6f);
    sim::Vec2 g = o.target;
    const Camera c = orbitCamera(o, area);
    if (!floorAt(c, area, x, y, &g) || sim::length(g - o.target) > 20 * std::max(o.distance, 10.0f)) g = o.target;
    // Scaling the whole camera about g (eye and target toward it, the orthographic height
    // with the distance) leaves g where it was in the picture.
    o.target = g + (o.target - g) * k;
    o.distance = d;
}

void frameBounds(Orbit& o, const ViewArea& area, const sim::Rect& b) {
    o.target = {(b.min.x + b.max.x) * 0.5f, (b.min.y + b.max.y) * 0.5f};
    const WindowRect f = freeRect(area);
    constexpr float kMargin = 0.04f;
    const float x0 = f.x + f.w * kMargin, x1 = f.x + f.w * (1 - kMargin);
    const float y0 = f.y + f.h * kMargin, y1 = f.y + f.h * (1 - kMargin);
    auto fits = [&](float d) {
        o.distance = d;
        const Camera c = orbitCamera(o, area);
        for (float z : {0.0f, 2.0f})
            for (float x : {b.min.x, b.max.x})
                for (float y : {b.min.y, b.max.y}) {
                    const float p[3] = {x, y, z};
                    float px = 0, py = 0;
                    if (!projectToWindow(c, int(std::lround(area.width)), int(std::lround(area.height)), p, &px, &py))
                        return false;
                    if (px < x0 || px > x1 || py < y0 || py > y1) return false;
                }
        return true;
    };
    // Bisection: the nearest distance that fits (nearer never fits once one does not).
    float lo = kMinDistance, hi = 2 * kMinDistance;
    while (!fits(hi) && hi < kMaxDistance) hi = std::min(hi * 2, kMaxDistance);
    for (int k = 0; k < 30; ++k) {
        const float mid = 0.5f * (lo + hi);
        (fits(mid) ? hi : lo) = mid;
    }
    o.distance = hi;
}

float metresPerUnit(const Orbit& o, const ViewArea& area) {
    const Camera c = orbitCamera(o, area);
    const float height = c.orthoHeight > 0 ? c.orthoHeight
                                           : 2 * std::clamp(o.distance, kMinDistance, kMaxDistance) *
                                                 std::tan(o.fovYDeg * 0.5f * kPi / 180);
    return height / std::max(area.height, 1.0f);
}

float gridStep(float metresPerUnit, float minUnits) {
    for (float s : {0.1f, 0.5f, 1.0f, 5.0f, 10.0f, 50.0f, 100.0f})
        if (s / std::max(metresPerUnit, 1e-9f) >= minUnits) return s;
    return 100.0f;
}

} // namespace crowd::render

// Cameras: the overview and first-person ones, and the projection between window pixels and
// the world (renderer.h).
#include "render/renderer.h"

#include <algorithm>
#include <cmath>

#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include "render/projection.h"

namespace crowd::render {

glm::mat4 viewProj(const Camera& c, float aspect) {
    const glm::mat4 view = glm::lookAt(glm::vec3(c.eye[0], c.eye[1], c.eye[2]),
                                       glm::vec3(c.target[0], c.target[1], c.target[2]),
                                       glm::vec3(c.up[0], c.up[1], c.up[2]));
    glm::mat4 proj;
    if (c.orthoHeight > 0) {
        const float hh = c.orthoHeight * 0.5f, hw = hh * aspect;
        proj = glm::ortho(-hw, hw, -hh, hh, c.nearZ, c.farZ);
    } else {
        const float fov = std::clamp(c.fovYDeg, 1.0f, 170.0f) * kPi / 180.0f;
        proj = glm::perspective(fov, aspect, c.nearZ, c.farZ);
    }
    // A translation of clip space by shift * w: the picture moves by `shift` in NDC.
    if (c.shift[0] != 0 || c.shift[1] != 0) proj = glm::translate(glm::mat4(1), glm::vec3(c.shift[0], c.shift[1], 0)) * proj;
    return proj * view;
}

Camera overviewCamera(const sim::Rect& b, float aspect, float elevationDeg, float fillHeight) {
    const float fillY = std::clamp(fillHeight, 0.1f, 0.97f);
    Camera c;
    const float cx = (b.min.x + b.max.x) * 0.5f, cy = (b.min.y + b.max.y) * 0.5f;
    c.fovYDeg = 40;
    const float elevation = std::clamp(elevationDeg, 10.0f, 89.0f) * kPi / 180.0f;
    c.target[0] = cx;
    c.target[1] = cy;
    c.target[2] = 0;
    // The nearest distance at which every corner of the bounds (on the floor and 2 m up)
    // projects inside the frame, found by bisection.
    auto place = [&](float d) {
        c.eye[0] = cx;
        c.eye[1] = cy - d * std::cos(elevation);
        c.eye[2] = d * std::sin(elevation);
        c.nearZ = std::max(0.05f, d * 0.02f);
        c.farZ = d * 4 + 10;
    };
    auto fits = [&](float d) {
        place(d);
        const glm::mat4 vp = viewProj(c, aspect);
        for (float z : {0.0f, 2.0f})
            for (float x : {b.min.x, b.max.x})
                for (float y : {b.min.y, b.max.y}) {
                    const glm::vec4 q = vp * glm::vec4(x, y, z, 1);
                    if (q.w <= 0 || std::fabs(q.x / q.w) > 0.97f || std::fabs(q.y / q.w) > fillY) return false;
                }
        return true;
    };
    float lo = 0.5f, hi = 1.0f;
    while (!fits(hi) && hi < 1e6f) hi *= 2;
    for (int k = 0; k < 40; ++k) {
        const float mid = 0.5f * (lo + hi);
        (fits(mid) ? hi : lo) = mid;
    }
    place(hi);
    return c;
}

Camera followCamera(sim::Vec2 t, float distance, float elevationDeg) {
    Camera c;
    c.fovYDeg = 40;
    const float e = std::clamp(elevationDeg, 10.0f, 89.0f) * kPi / 180.0f, d = std::max(distance, 1.0f);
    // Aimed at the middle of a standing body, so the agent, not its feet, is centred.
    constexpr float kBodyMiddle = 0.9f;
    c.target[0] = t.x;
    c.target[1] = t.y;
    c.target[2] = kBodyMiddle;
    c.eye[0] = t.x;
    c.eye[1] = t.y - d * std::cos(e);
    c.eye[2] = kBodyMiddle + d * std::sin(e);
    c.nearZ = std::max(0.05f, d * 0.02f);
    c.farZ = d * 4 + 50;
    return c;
}

Camera eyeCamera(sim::Vec2 p, sim::Vec2 h, float eyeHeight, float hfovDeg, float aspect, float range) {
    Camera c;
    const float len = std::sqrt(h.x * h.x + h.y * h.y);
    if (len > 0) h = {h.x / len, h.y / len};
    else h = {1, 0};
    c.eye[0] = p.x;
    c.eye[1] = p.y;
    c.eye[2] = eyeHeight;
    c.target[0] = p.x + h.x;
    c.target[1] = p.y + h.y;
    c.target[2] = eyeHeight;
    const float hf = std::clamp(hfovDeg, 1.0f, 160.0f) * kPi / 180.0f;
    c.fovYDeg = 2 * std::atan(std::tan(hf * 0.5f) / std::max(aspect, 0.01f)) * 180.0f / kPi;
    c.nearZ = 0.05f;
    c.farZ = std::max(range, 1.0f);
    return c;
}

bool projectToWindow(const Camera& c, int w, int h, const float point[3], float* px, float* py) {
    const glm::vec4 q = viewProj(c, float(w) / float(std::max(h, 1))) * glm::vec4(point[0], point[1], point[2], 1);
    if (q.w <= 1e-6f) return false;
    *px = (q.x / q.w * 0.5f + 0.5f) * float(w);
    *py = (1.0f - (q.y / q.w * 0.5f + 0.5f)) * float(h);
    return true;
}

bool floorUnderPixel(const Camera& c, int w, int h, float px, float py, sim::Vec2* out) {
    const glm::mat4 inv = glm::inverse(viewProj(c, float(w) / float(std::max(h, 1))));
    const float nx = px / float(std::max(w, 1)) * 2 - 1, ny = 1 - py / float(std::max(h, 1)) * 2;
    glm::vec4 a = inv * glm::vec4(nx, ny, -1, 1), b = inv * glm::vec4(nx, ny, 1, 1);
    a /= a.w, b /= b.w;
    const float dz = b.z - a.z;
    if (std::abs(dz) < 1e-9f) return false;
    const float t = -a.z / dz;
    if (t < 0) return false;
    *out = {a.x + t * (b.x - a.x), a.y + t * (b.y - a.y)};
    return true;
}

} // namespace crowd::render

// Pi and a camera's view-projection matrix. Internal to crowd_render (camera.cpp,
// meshes.cpp, renderer.cpp); nothing outside render/ includes this.
#pragma once

#include <glm/fwd.hpp>

namespace crowd::render {

struct Camera;

inline constexpr float kPi = 3.14159265358979f;

/// Projection times view of `c`, its field of view clamped to 1..170 degrees; `aspect`:
/// width / height of the viewport.
glm::mat4 viewProj(const Camera& c, float aspect);

} // namespace crowd::render

// The desktop viewport's camera as numbers: an orbit around a floor point, its picture
// centred on the part of the window that panels leave free, and what the mouse does to it
// (pan under the cursor, zoom toward it, frame the scene). Pure functions: no GL, no
// window; the app's CameraControl holds an Orbit and feeds these its mouse.
#pragma once

#include "render/renderer.h"
#include "sim/core/geometry.h"

namespace crowd::render {

/// A rectangle of the window [window units, from the top-left].
struct WindowRect {
    float x = 0, y = 0, w = 0, h = 0;
};

/// The window and its free part (where the scene shows), in window units.
struct ViewArea {
    float width = 1, height = 1; ///< The whole window (the picture covers it).
    WindowRect free;             ///< The part panels leave free; empty: the whole window.
};

/// How the viewport looks at the scene.
enum class ViewMode { Orbit, TopDown, Plan };

struct Orbit {
    sim::Vec2 target{0, 0}; ///< The floor point looked at [m].
    float yawDeg = -90;     ///< Direction from the target to the eye, CCW from +x [degrees]; -90: from the south.
    float pitchDeg = 55;    ///< Above the horizon in the Orbit mode [degrees]. [Limit: 5..89]
    float distance = 40;    ///< Eye to target [m]; in the Plan mode it sets the scale (as the same perspective would).
    ViewMode mode = ViewMode::Orbit;
    float fovYDeg = 45;     ///< [degrees]
};

inline constexpr float kMinDistance = 1.0f, kMaxDistance = 2000.0f; ///< [m]

/// The camera of `o` on `area`: the target at the centre of the free part; north up in the
/// TopDown (perspective, straight down) and Plan (orthographic, straight down) modes.
Camera orbitCamera(const Orbit& o, const ViewArea& area);

/// The free part of `area` (the whole window when it is empty).
WindowRect freeRect(const ViewArea& area);

/// Pans `o` so that the floor point under window point (fromX, fromY) comes under (toX, toY)
/// [window units]: the floor follows the mouse. Unchanged when either misses the floor.
void panUnderCursor(Orbit& o, const ViewArea& area, float fromX, float fromY, float toX, float toY);

/// Zooms by `factor` (< 1 nearer) toward the floor point under window point (x, y), which
/// stays under it; the distance is kept within kMinDistance..kMaxDistance. About the target
/// when (x, y) misses the floor.
void zoomAt(Orbit& o, const ViewArea& area, float x, float y, float factor);

/// Looks at the middle of `bounds` from the nearest distance at which they fit in the free
/// part of `area` (2 m high, with a 4% margin), keeping the mode, yaw and pitch.
void frameBounds(Orbit& o, const ViewArea& area, const sim::Rect& bounds);

/// The floor length one window unit covers at the target [m].
float metresPerUnit(const Orbit& o, const ViewArea& area);

/// The metric grid's spacing [m] for a view of `metresPerUnit`: the finest of 0.1, 0.5, 1,
/// 5, 10, 50 and 100 m whose lines stand at least `minUnits` window units apart.
float gridStep(float metresPerUnit, float minUnits = 10);

} // namespace crowd::render

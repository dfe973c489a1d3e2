// The viewport's camera: an orbit around a point on the floor (render/orbit.h), its picture
// centred on the part of the window the panels leave free, framed on the scene's bounds,
// turned top-down or into the 2D plan view, made to follow the selected agent, and moved
// with the mouse: drag orbits (pans in the straight-down views), shift-, middle- or
// right-drag pans with the floor under the cursor, the wheel zooms toward the cursor, a
// double-click looks at the floor point clicked. Thread rule: main thread only.
#pragma once

#include <string>

#include "render/orbit.h"

namespace crowd::sim {
struct Snapshot;
} // namespace crowd::sim
namespace crowd::ui {
struct UiState;
}

namespace crowd::app {

class CameraControl {
public:
    /// This UI frame's window and its free part; first in the frame (a pending framing is
    /// done here, once the free part is known; a framing the user has not moved from since
    /// follows a free part that changed).
    void setView(const render::ViewArea& area);
    const render::ViewArea& area() const { return mArea; }
    const render::Orbit& orbit() const { return mOrbit; }
    /// The camera of the view, on the whole window.
    render::Camera camera() const { return render::orbitCamera(mOrbit, mArea); }
    /// The mode, target and distance, and the free part of the window, on one line (the
    /// exit report and UI scripts print it).
    std::string describe() const;
    /// Looks at the whole of `bounds` in the free part (at the next setView, if none came yet).
    void frame(const sim::Rect& bounds);
    /// frame() when `bounds` are not the ones last framed (another or a resized scene).
    void keepFramed(const sim::Rect& bounds);
    /// This UI frame's mouse at (x, y) [window units] on the viewport, after the editor's
    /// tools had it first (`editorUsed`: they took it, and a drag of the camera ends).
    /// True on a click: the left button pressed and let go without a drag.
    bool mouse(double x, double y, bool editorUsed, ui::UiState& ui);
    /// The view mode, following the selected agent, framing the agent that Conversations
    /// asked to focus, and the whole scene when asked (Home).
    void track(const sim::Snapshot& snap, ui::UiState& ui);

private:
    render::Orbit mOrbit;
    render::ViewArea mArea;
    sim::Rect mFramed{{0, 0}, {0, 0}}; // bounds last framed [m]
    bool mFramePending = false;
    // The free part the scene was last framed in, and whether the user has moved the camera
    // since: until then the framing follows the free part as bars open, close and fold.
    render::WindowRect mFramedIn;
    bool mMoved = false;
    bool mDragging = false, mDragMoved = false, mPanning = false;
    int mButton = 0;                 // the button that started the drag (ImGuiMouseButton)
    double mDragX = 0, mDragY = 0;   // where the drag was last seen [window units]
    double mPressX = 0, mPressY = 0; // where it started [window units]
};

} // namespace crowd::app

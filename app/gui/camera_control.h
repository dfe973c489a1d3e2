// The viewport's camera: an orbit around a point on the floor, framed on the scene's bounds,
// turned top-down or made to follow the selected agent, and moved with the mouse (drag
// orbits, shift- or middle-drag pans, the wheel zooms). Thread rule: main thread only.
#pragma once

namespace crowd::render {
struct Camera;
}
namespace crowd::sim {
struct Rect;
struct Snapshot;
} // namespace crowd::sim
namespace crowd::ui {
struct UiState;
}

namespace crowd::app {

class CameraControl {
public:
    /// The camera of the view; `aspect` is its width / height.
    render::Camera camera(float aspect) const;
    /// Looks at the middle of `bounds` from far enough to see them whole.
    void frame(const sim::Rect& bounds);
    /// frame() when `bounds` are not the ones last framed (another or a resized scene).
    void keepFramed(const sim::Rect& bounds);
    /// This UI frame's mouse at (x, y) [window units] on the viewport, after the editor's
    /// tools had it first (`editorUsed`: they took it, and a drag of the camera ends).
    /// True on a click: the left button pressed and let go without a drag.
    bool mouse(double x, double y, bool editorUsed, ui::UiState& ui);
    /// Top-down or not, following the selected agent, framing the agent that Conversations
    /// asked to focus.
    void track(const sim::Snapshot& snap, ui::UiState& ui);

private:
    float mTx = 0, mTy = 0;  // target [m]
    float mYaw = -90;        // direction from target to eye, CCW from +x [degrees]
    float mPitch = 55;       // above the horizon [degrees]
    float mDistance = 40;    // [m]
    float mFramed[4] = {0, 0, 0, 0}; // bounds last framed: min x, min y, max x, max y [m]
    bool mDragging = false, mDragMoved = false;
    double mDragX = 0, mDragY = 0;   // where the drag was last seen [window units]
};

} // namespace crowd::app

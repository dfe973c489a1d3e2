// What the user's mouse and keys do outside the panels: on the viewport the editor's tools
// have the mouse first, then the camera; a click picks the agent under the mouse from the
// 3D view's ID attachment, and hovering shows it; Space, T (top-down), P (plan view), F
// (follow), Home (frame the scene) and "." are the run's and the camera's shortcuts.
// ImGui's input, not GLFW's: a UI script drives both the panels and the viewport. Thread
// rule: main thread only.
#pragma once

#include "app/gui/window_size.h"

namespace crowd::sim {
class SimRunner;
struct Snapshot;
} // namespace crowd::sim
namespace crowd::ui {
struct EditorState;
struct UiState;
} // namespace crowd::ui

namespace crowd::app {

class CameraControl;
class Viewport;

/// The mouse over the viewport in one UI frame.
/// Whether the mouse belongs to the panels this frame: over one of their windows, or
/// working one of their widgets (a slider dragged over the view). Unlike
/// io.WantCaptureMouse it is false for a click on the 3D view that closes an open popup
/// (a combo, a menu), so that click also does what it does in the view.
bool uiHasMouse();

struct Pointer {
    double x = -1, y = -1;   ///< [window units]; -1 when ImGui does not know where it is.
    int px = 0, py = 0;      ///< Its framebuffer pixel, y up.
    bool click = false;      ///< Pressed and let go without a drag, on the viewport.
    bool editorUsed = false; ///< An editor tool took it (it selects nothing).
};

class ViewportInput {
public:
    /// This frame's mouse: the editor's viewport tools, then the camera (after ImGui::NewFrame).
    Pointer mouse(const WindowSize& size, CameraControl& camera, ui::EditorState& ed, ui::UiState& ui);
    /// The shortcuts, unless a widget has the keyboard.
    static void shortcuts(const sim::Snapshot& snap, sim::SimRunner& runner, ui::UiState& ui);
    /// Hover and click: the agent under the mouse in the view drawn this frame, read when
    /// the mouse moved, on a click, or every few frames (agents walk under a still mouse).
    /// `scale`: the view's share of the window; `uiFrame`: frames shown so far.
    void pick(const Pointer& p, const Viewport& view, float scale, int uiFrame, const sim::Snapshot& snap,
              const ui::EditorState& ed, ui::UiState& ui);

private:
    double mLastX = -1, mLastY = -1; // the mouse when last read [window units]
};

} // namespace crowd::app

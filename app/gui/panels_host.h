// Which panels the app draws each UI frame, and where they first stand: the main menu bar
// (the editor's File and Edit menus, Editor, Windows, View), the watching windows (Run,
// Agent, Conversations, Metrics, LLM), the editor's windows, the status line and the
// viewport's hover tooltip. The panels read the snapshot and talk to the run only through
// the runner's commands (ui/panels.h). Thread rule: main thread only (ImGui calls).
#pragma once

#include "render/orbit.h"

namespace crowd::sim {
class SimRunner;
struct Scenario;
struct Snapshot;
} // namespace crowd::sim
namespace crowd::ui {
struct EditorState;
struct ItemRects;
struct UiState;
} // namespace crowd::ui

namespace crowd::app {

class ViewScale;

class PanelsHost {
public:
    /// `showLlm`: the LLM window opens at start; `smoke`: a smoke run, whose screenshot
    /// shows the inspector of the agent it selects.
    PanelsHost(bool showLlm, bool smoke) : mShowLlm(showLlm), mSmoke(smoke) {}

    /// What the mouse is over in the viewport (not over a panel).
    void tooltip(const sim::Snapshot& snap, const ui::UiState& ui) const;
    void menuBar(const sim::Scenario& sc, ui::EditorState& ed, ui::UiState& ui, ViewScale& scale);
    /// A window of `width` x `height` [window units] and the part of it the menu bar, the
    /// status line and the panels leave to the 3D view, as of the last frame drawn.
    render::ViewArea viewArea(float width, float height) const;
    /// Over the 3D view, at the bottom-right of its free part `free`: the floor point under
    /// the mouse as the editor's tools take it, the snapping, and the measured distance
    /// (in the plan view, or while a tool other than View is on).
    static void viewReadout(const ui::EditorState& ed, const ui::UiState& ui, const render::WindowRect& free);
    /// The open windows, then the editor's dialogs and its edits sent to the run, then
    /// the status line. `width`, `height`: the window's size [window units].
    void windows(const sim::Snapshot& snap, sim::SimRunner& runner, ui::UiState& ui, ui::EditorState& ed, float width,
                 float height);

private:
    void editorMenu(ui::EditorState& ed);
    void windowsMenu(ui::EditorState& ed);
    static void viewMenu(ui::UiState& ui, ViewScale& scale, ui::ItemRects& items);
    void watchWindows(const sim::Snapshot& snap, sim::SimRunner& runner, ui::UiState& ui, ui::EditorState& ed,
                      float width, float height);
    static void editorWindows(const sim::Snapshot& snap, sim::SimRunner& runner, ui::UiState& ui, ui::EditorState& ed,
                              float width, float height);
    static void statusLine(const sim::Snapshot& snap, ui::UiState& ui, float width, float height);

    bool mShowRun = true, mShowAgent = true, mShowConversations = true, mShowMetrics = true, mShowLlm;
    bool mSmoke;
    float mMenuHeight = 19; ///< The main menu bar's, when last drawn [window units].
};

} // namespace crowd::app

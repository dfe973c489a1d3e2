// Which panels the app draws each UI frame, and where: the main menu bar (the editor's File
// and Edit menus, Editor, Windows, View, Help), the panels in a left, a right and a bottom bar
// around the 3D view (ui/layout.h: each bar collapses to its edge with its arrow and is
// dragged wider by its edge strip; the layout is kept from one start to the next), the
// editor's dialogs, the status line and the viewport's hover tooltip. Left: Run (or
// Playback), Environment, Facts; right: Agent (while an agent is selected), People, LLM;
// bottom: Conversations, Metrics, Events, Friendships. The panels read the snapshot and talk
// to the run only through the runner's commands (ui/panels.h). Thread rule: main thread only
// (ImGui calls).
#pragma once

#include <functional>
#include <vector>

#include "render/orbit.h"
#include "ui/layout.h"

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
    /// shows the inspector of the agent it selects; `fixedLayout`: the session starts on the
    /// default layout and leaves the saved one alone (smoke runs and UI scripts, which must
    /// find the same panels on every machine and every run).
    PanelsHost(bool showLlm, bool smoke, bool fixedLayout);
    /// Writes the layout with the window's size [window units] (at a clean exit).
    void saveLayout(int width, int height, const ui::EditorState& ed);

    /// What the mouse is over in the viewport (not over a panel).
    void tooltip(const sim::Snapshot& snap, const ui::UiState& ui) const;
    void menuBar(const sim::Scenario& sc, ui::EditorState& ed, ui::UiState& ui, ViewScale& scale);
    /// A window of `width` x `height` [window units] and the part of it the menu bar, the
    /// status line and the panels leave to the 3D view, as of the last frame drawn.
    render::ViewArea viewArea(float width, float height, const ui::UiState& ui, const ui::EditorState& ed) const;
    /// Over the 3D view, at the bottom-right of its free part `free`: the floor point under
    /// the mouse as the editor's tools take it, the snapping, and the measured distance
    /// (in the plan view, or while a tool other than View is on).
    static void viewReadout(const ui::EditorState& ed, const ui::UiState& ui, const render::WindowRect& free);
    /// Over the 3D view, at the bottom-left of `free`: what the agents' colours and the
    /// rings mean (View > legend).
    static void viewLegend(const sim::Snapshot& snap, const ui::UiState& ui, const render::WindowRect& free);
    /// The open windows, then the editor's dialogs and its edits sent to the run, then
    /// the status line. `width`, `height`: the window's size [window units].
    void windows(const sim::Snapshot& snap, sim::SimRunner& runner, ui::UiState& ui, ui::EditorState& ed, float width,
                 float height);

private:
    /// A panel in a bar: its window's name and what draws it.
    struct Slot {
        const char* window;
        std::function<void()> draw;
    };
    enum class Side { Left, Right, Bottom };
    void editorMenu(ui::EditorState& ed);
    void windowsMenu(ui::EditorState& ed);
    void helpMenu(ui::ItemRects& items);
    /// The Help menu's windows, when open, in the middle of the window (W x H).
    void helpWindows(float W, float H);
    void viewMenu(const sim::Scenario& sc, ui::UiState& ui, ui::EditorState& ed, ViewScale& scale, ui::ItemRects& items);
    ui::Arrangement arrangement(float width, float height, const ui::UiState& ui, const ui::EditorState& ed) const;
    /// The bar's panels in `box` (none when it is collapsed) and its handle: an arrow that
    /// folds and unfolds it, and a strip along its inner edge that drags its size.
    void bar(Side side, const ui::Box& box, const std::vector<Slot>& slots, float width, float height, ui::UiState& ui,
             ui::ItemRects& items);
    static void statusLine(const sim::Snapshot& snap, ui::UiState& ui, float width, float height);

    ui::Layout mLayout;
    bool mSmoke, mFixedLayout;
    bool mEditorShown = false; ///< The layout's editor panels were handed to the editor.
    bool mShowStart = false, mShowKeys = false; ///< Help > getting started, keyboard and mouse.
    float mMenuHeight = 19; ///< The main menu bar's, when last drawn [window units].
};

} // namespace crowd::app

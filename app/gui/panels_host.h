// Which panels the app draws each UI frame, and where they first stand: the main menu bar
// (the editor's File and Edit menus, Editor, Windows, View), the watching windows (Run,
// Agent, Conversations, Metrics, LLM), the editor's windows, the status line and the
// viewport's hover tooltip. The panels read the snapshot and talk to the run only through
// the runner's commands (ui/panels.h). Thread rule: main thread only (ImGui calls).
#pragma once

namespace crowd::sim {
class SimRunner;
struct Scenario;
struct Snapshot;
} // namespace crowd::sim
namespace crowd::ui {
struct EditorState;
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
    /// The open windows, then the editor's dialogs and its edits sent to the run, then
    /// the status line. `width`, `height`: the window's size [window units].
    void windows(const sim::Snapshot& snap, sim::SimRunner& runner, ui::UiState& ui, ui::EditorState& ed, float width,
                 float height);

private:
    void editorMenu(ui::EditorState& ed);
    void windowsMenu(ui::EditorState& ed);
    static void viewMenu(ui::UiState& ui, ViewScale& scale);
    void watchWindows(const sim::Snapshot& snap, sim::SimRunner& runner, ui::UiState& ui, ui::EditorState& ed,
                      float width, float height);
    static void editorWindows(const sim::Snapshot& snap, sim::SimRunner& runner, ui::UiState& ui, ui::EditorState& ed,
                              float width, float height);
    static void statusLine(const sim::Snapshot& snap, ui::UiState& ui, float width, float height);

    bool mShowRun = true, mShowAgent = true, mShowConversations = true, mShowMetrics = true, mShowLlm;
    bool mSmoke;
};

} // namespace crowd::app

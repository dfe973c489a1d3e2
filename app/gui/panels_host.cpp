#include "app/gui/panels_host.h"

#include <imgui.h>

#include <algorithm>

#include "app/gui/timing.h"
#include "sim/world/runner.h"
#include "ui/editor.h"
#include "ui/panels.h"

namespace crowd::app {

using namespace crowd::sim;

namespace {
constexpr float kStatusHeight = 28; // the status line's [window units]
}

void PanelsHost::tooltip(const Snapshot& snap, const ui::UiState& ui) const {
    if (ImGui::GetIO().WantCaptureMouse || ui.hovered < 0 || ui.hovered >= int(snap.agentCount())) return;
    // What the mouse was over in the last picked frame.
    const Scenario& sc = *snap.scenario;
    const int h = ui.hovered;
    ImGui::SetTooltip("%s (%s)\nstate: %s\ngoal: %s", ui::agentLabel(sc, h).c_str(), sc.agents[h].role.c_str(),
                      snap.minds[h]->state.empty() ? "-" : snap.minds[h]->state.c_str(),
                      snap.goal[h] >= 0 ? sc.locations[snap.goal[h]].name.c_str() : "-");
}

void PanelsHost::menuBar(const Scenario& sc, ui::EditorState& ed, ui::UiState& ui, ViewScale& scale) {
    if (!ImGui::BeginMainMenuBar()) return;
    mMenuHeight = ImGui::GetWindowSize().y;
    ui::editorMenus(ed, ui);
    editorMenu(ed);
    windowsMenu(ed);
    viewMenu(ui, scale, ed.items);
    ImGui::TextDisabled("   %s: %s", sc.name.c_str(), sc.description.c_str());
    ImGui::EndMainMenuBar();
}

// Each item is noted under its name, where a UI script finds it.
void PanelsHost::editorMenu(ui::EditorState& ed) {
    const bool open = ImGui::BeginMenu("Editor");
    ed.items.note("menu/editor");
    if (!open) return;
    ImGui::MenuItem("Environment", nullptr, &ed.showEnvironment);
    ed.items.note("editor/environment");
    ImGui::MenuItem("People", nullptr, &ed.showPeople);
    ed.items.note("editor/people");
    ImGui::MenuItem("Relations", nullptr, &ed.showRelations);
    ed.items.note("editor/relations");
    ImGui::MenuItem("Facts", nullptr, &ed.showFacts);
    ed.items.note("editor/facts");
    ImGui::MenuItem("Events", nullptr, &ed.showEvents);
    ed.items.note("editor/events");
    ImGui::EndMenu();
}

void PanelsHost::windowsMenu(ui::EditorState& ed) {
    const bool open = ImGui::BeginMenu("Windows");
    ed.items.note("menu/windows");
    if (!open) return;
    ImGui::MenuItem("Run", nullptr, &mShowRun);
    ed.items.note("windows/run");
    ImGui::MenuItem("Agent", nullptr, &mShowAgent);
    ed.items.note("windows/agent");
    ImGui::MenuItem("Conversations", nullptr, &mShowConversations);
    ed.items.note("windows/conversations");
    ImGui::MenuItem("Metrics", nullptr, &mShowMetrics);
    ed.items.note("windows/metrics");
    ImGui::MenuItem("LLM", nullptr, &mShowLlm);
    ed.items.note("windows/llm");
    ImGui::EndMenu();
}

render::ViewArea PanelsHost::viewArea(float W, float H) const {
    render::ViewArea a;
    a.width = W, a.height = H;
    a.free = {0, mMenuHeight, W, std::max(1.0f, H - mMenuHeight - kStatusHeight)};
    return a;
}

void PanelsHost::viewMenu(ui::UiState& ui, ViewScale& scale, ui::ItemRects& items) {
    const bool open = ImGui::BeginMenu("View");
    items.note("menu/view");
    if (!open) return;
    if (ImGui::MenuItem("frame the whole scene", "Home")) ui.frameRequested = true;
    items.note("view/frame");
    if (ImGui::MenuItem("top-down", "T", &ui.topDown)) ui.planView = false;
    items.note("view/top-down");
    if (ImGui::MenuItem("plan view (2D, metric grid)", "P", &ui.planView)) ui.topDown = false;
    items.note("view/plan");
    ImGui::MenuItem("follow selected agent", "F", &ui.follow);
    ImGui::Separator();
    ImGui::MenuItem("paths", nullptr, &ui.overlays.paths);
    ImGui::MenuItem("goals", nullptr, &ui.overlays.goals);
    ImGui::MenuItem("cohesion links", nullptr, &ui.overlays.cohesionLinks);
    ImGui::MenuItem("dialog groups", nullptr, &ui.overlays.dialogGroups);
    ImGui::MenuItem("trails", nullptr, &ui.overlays.trails);
    ImGui::MenuItem("id labels", nullptr, &ui.overlays.idLabels);
    ImGui::MenuItem("speech bubbles", nullptr, &ui.overlays.speechBubbles);
    ImGui::MenuItem("locations", nullptr, &ui.overlays.locations);
    ImGui::MenuItem("navmesh", nullptr, &ui.overlays.navmesh);
    ImGui::Separator();
    ImGui::MenuItem("adapt 3D resolution to keep 30 FPS", nullptr, &scale.adapting());
    ImGui::TextDisabled("3D view at %.0f%% of the window", scale.scale() * 100);
    ImGui::Separator();
    const char* colours[] = {"colour by role", "colour by state", "colour by group"};
    for (int c = 0; c < 3; ++c)
        if (ImGui::MenuItem(colours[c], nullptr, ui.colorBy == c)) ui.colorBy = c;
    ImGui::EndMenu();
}

void PanelsHost::windows(const Snapshot& snap, SimRunner& runner, ui::UiState& ui, ui::EditorState& ed, float W,
                         float H) {
    watchWindows(snap, runner, ui, ed, W, H);
    editorWindows(snap, runner, ui, ed, W, H);
    ui::editorDialogs(ed, ui);
    ui::editorSync(ed, runner);
    statusLine(snap, ui, W, H);
}

void PanelsHost::watchWindows(const Snapshot& snap, SimRunner& runner, ui::UiState& ui, ui::EditorState& ed, float W,
                              float H) {
    ImGui::SetNextWindowPos(ImVec2(8, 30), ImGuiCond_FirstUseEver);
    ImGui::SetNextWindowSize(ImVec2(430, 250), ImGuiCond_FirstUseEver);
    // A played-back run has the playback timeline where the live run has its controls.
    if (ui.playback.active) {
        bool open = true;
        ui::playbackControls(snap, ui, ed.items, &open);
        if (!open) ui.playback.closeRequested = true;
    } else {
        ui::playbackControls(snap, ui, ed.items, nullptr); // the Open run dialog only
        if (mShowRun) ui::runControls(snap, runner, ui, ed.items, &mShowRun);
    }
    ImGui::SetNextWindowPos(ImVec2(W - 448, 30), ImGuiCond_FirstUseEver);
    ImGui::SetNextWindowSize(ImVec2(440, H - 70), ImGuiCond_FirstUseEver);
    if (mSmoke && ui.selected >= 0) mShowAgent = true;
    if (mShowAgent) ui::agentInspector(snap, runner, ui, ed.items, &mShowAgent);
    ImGui::SetNextWindowPos(ImVec2(8, H - 330), ImGuiCond_FirstUseEver);
    ImGui::SetNextWindowSize(ImVec2(430, 290), ImGuiCond_FirstUseEver);
    if (mShowConversations) ui::conversations(snap, ui, &mShowConversations);
    ImGui::SetNextWindowPos(ImVec2(W - 800, H - 330), ImGuiCond_FirstUseEver);
    ImGui::SetNextWindowSize(ImVec2(340, 290), ImGuiCond_FirstUseEver);
    if (mShowMetrics) ui::metricsPanel(snap, ui, &mShowMetrics);
    ImGui::SetNextWindowPos(ImVec2(440, 30), ImGuiCond_FirstUseEver);
    ImGui::SetNextWindowSize(ImVec2(520, 260), ImGuiCond_FirstUseEver);
    if (mShowLlm) ui::llmPanel(snap, ui, ed.items, &mShowLlm);
}

// Opened from the Editor menu. Their default places keep the middle of the hall free for
// the viewport tools: the environment under Run on the left, people over the inspector's
// place on the right.
void PanelsHost::editorWindows(const Snapshot& snap, SimRunner& runner, ui::UiState& ui, ui::EditorState& ed, float W,
                               float H) {
    ImGui::SetNextWindowPos(ImVec2(8, 290), ImGuiCond_FirstUseEver);
    ImGui::SetNextWindowSize(ImVec2(430, std::max(240.0f, H - 330)), ImGuiCond_FirstUseEver);
    if (ed.showEnvironment) ui::environmentPanel(ed, snap, ui, &ed.showEnvironment);
    ImGui::SetNextWindowPos(ImVec2(W - 448, 30), ImGuiCond_FirstUseEver);
    ImGui::SetNextWindowSize(ImVec2(440, std::min(700.0f, H - 70)), ImGuiCond_FirstUseEver);
    if (ed.showPeople) ui::peoplePanel(ed, snap, ui, &ed.showPeople);
    ImGui::SetNextWindowPos(ImVec2(W / 2 - 330, 60), ImGuiCond_FirstUseEver);
    ImGui::SetNextWindowSize(ImVec2(660, std::min(600.0f, H - 120)), ImGuiCond_FirstUseEver);
    if (ed.showRelations) ui::relationsPanel(ed, ui, &ed.showRelations);
    ImGui::SetNextWindowPos(ImVec2(W - 900, 30), ImGuiCond_FirstUseEver);
    ImGui::SetNextWindowSize(ImVec2(440, 420), ImGuiCond_FirstUseEver);
    if (ed.showFacts) ui::factsPanel(ed, ui, &ed.showFacts);
    ImGui::SetNextWindowPos(ImVec2(W / 2 - 380, H - 360), ImGuiCond_FirstUseEver);
    ImGui::SetNextWindowSize(ImVec2(760, 320), ImGuiCond_FirstUseEver);
    if (ed.showEvents) ui::eventsPanel(ed, snap, runner, ui, &ed.showEvents);
}

void PanelsHost::viewReadout(const ui::EditorState& ed, const ui::UiState& ui, const render::WindowRect& free) {
    if (!ui.planView && ed.tool == ui::Tool::Select) return;
    ImGui::SetNextWindowPos(ImVec2(free.x + free.w - 8, free.y + free.h - 8), ImGuiCond_Always, ImVec2(1, 1));
    ImGui::SetNextWindowBgAlpha(0.85f);
    ImGui::Begin("##readout", nullptr,
                 ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoInputs | ImGuiWindowFlags_AlwaysAutoResize |
                     ImGuiWindowFlags_NoSavedSettings | ImGuiWindowFlags_NoFocusOnAppearing | ImGuiWindowFlags_NoNav);
    if (ed.cursorOnFloor) ImGui::Text("x %7.2f m   y %7.2f m", ed.cursor.x, ed.cursor.y);
    else ImGui::TextDisabled("x -   y -");
    ImGui::SameLine();
    if (ed.snap > 0) ImGui::TextDisabled("   snap %.1f m", ed.snap);
    else ImGui::TextDisabled("   no snap");
    if (ed.tool == ui::Tool::Measure && !ed.measure.empty()) {
        const sim::Vec2 b = ed.measure.size() > 1 ? ed.measure[1] : ed.cursorOnFloor ? ed.cursor : ed.measure[0];
        const sim::Vec2 d = b - ed.measure[0];
        ImGui::Text("measure %.2f m  (dx %.2f, dy %.2f)", sim::length(d), d.x, d.y);
    }
    ImGui::End();
}

void PanelsHost::statusLine(const Snapshot& snap, ui::UiState& ui, float W, float H) {
    ImGui::SetNextWindowPos(ImVec2(0, H - kStatusHeight));
    ImGui::SetNextWindowSize(ImVec2(W, kStatusHeight));
    ImGui::Begin("##status", nullptr,
                 ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoSavedSettings |
                     ImGuiWindowFlags_NoFocusOnAppearing | ImGuiWindowFlags_NoBringToFrontOnFocus);
    ui::statusLine(snap, ui);
    ImGui::End();
}

} // namespace crowd::app

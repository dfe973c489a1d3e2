#include "app/gui/panels_host.h"

#include <imgui.h>

#include <imgui_internal.h> // a panel's window by name: whether the user folded it

#include <algorithm>
#include <cstdio>

#include "app/gui/timing.h"
#include "app/gui/viewport_scene.h"
#include "render/render_scene.h"
#include "sim/world/runner.h"
#include "ui/editor.h"
#include "ui/panels.h"

namespace crowd::app {

using namespace crowd::sim;

namespace {
constexpr float kStatusHeight = 28; // the status line's [window units]
constexpr float kHandle = 14;       // a bar's handle strip [window units]
// A panel in a bar stays where the bar puts it.
constexpr int kBarPanel = ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize;
constexpr int kHandleWindow = ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoSavedSettings |
                              ImGuiWindowFlags_NoFocusOnAppearing | ImGuiWindowFlags_NoNav;
} // namespace

PanelsHost::PanelsHost(bool showLlm, bool smoke, bool fixedLayout)
    : mLayout(fixedLayout ? ui::Layout{} : ui::loadLayout()), mSmoke(smoke), mFixedLayout(fixedLayout) {
    mLayout.llm = mLayout.llm || showLlm;
}

void PanelsHost::saveLayout(int width, int height, const ui::EditorState& ed) {
    if (mFixedLayout) return;
    mLayout.windowWidth = std::clamp(width, 320, 8192), mLayout.windowHeight = std::clamp(height, 240, 8192);
    mLayout.environment = ed.showEnvironment, mLayout.people = ed.showPeople, mLayout.relations = ed.showRelations;
    mLayout.facts = ed.showFacts, mLayout.events = ed.showEvents;
    if (!ui::saveLayout(mLayout)) std::fprintf(stderr, "crowdsim gui: cannot write the window layout to %s\n", ui::layoutFile().c_str());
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
    viewMenu(sc, ui, ed, scale, ed.items);
    helpMenu(ed.items);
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

void PanelsHost::helpMenu(ui::ItemRects& items) {
    const bool open = ImGui::BeginMenu("Help");
    items.note("menu/help");
    if (!open) return;
    ImGui::MenuItem("getting started", nullptr, &mShowStart);
    items.note("help/getting started");
    ImGui::MenuItem("keyboard and mouse", nullptr, &mShowKeys);
    items.note("help/keyboard and mouse");
    ImGui::EndMenu();
}

void PanelsHost::helpWindows(float W, float H) {
    // Floating over the view in its middle: read, then closed.
    // A fixed first size: wrapped text in an auto-sized window grows it without end.
    auto begin = [&](const char* title, bool* open, float x, float w, float h) {
        ImGui::SetNextWindowPos(ImVec2(W * x, H * 0.45f), ImGuiCond_Appearing, ImVec2(0.5f, 0.5f));
        ImGui::SetNextWindowSize(ImVec2(std::min(W - 40, w), std::min(H - 80, h)), ImGuiCond_Appearing);
        return ImGui::Begin(title, open, ImGuiWindowFlags_NoSavedSettings | ImGuiWindowFlags_NoCollapse);
    };
    if (mShowStart) {
        if (begin("Getting started", &mShowStart, 0.32f, 600, 470)) {
            const char* steps[] = {
                "Open a scene: File > Open (scenarios/club_fair.json and museum.json are the paper's two), or "
                "start crowdsim SCENARIO.json. The Run panel (left) plays, pauses, steps a frame or to the next "
                "decision tick, and sets the speed, the seed and the brain.",
                "Play: space, or Play in the Run panel. At each decision tick (every k frames, the Run panel "
                "shows the next) the agents standing together talk (Conversations, bottom) and each decides its "
                "goal and steering weights.",
                "Select an agent: click it in the view, or pick it in the Agent panel (right). It shows its "
                "profile, what it knows, its state, its live steering weights, its first-person view, its "
                "latest dialog and reasoning, and its 50-event memory.",
                "Inject an event: Editor > Events, pick the event (the museum's falling painting), Inject now. "
                "It fires at the next frame, is recorded with the run, and replays.",
                "Edit: Editor > People, Environment, Facts, Friendships. Tools (left) place agents, draw walls "
                "and obstacles, snap to a grid and measure; every edit is one undo step (Ctrl+Z) and reaches "
                "the running world at the next frame. File > Save writes the scene.",
                "Watch the crowd: View > colour by MBTI type, by who knows a fact, by state or by walking "
                "group, with the legend at the view's bottom-left; View > paths, goals, trails."};
            for (size_t k = 0; k < std::size(steps); ++k) {
                ImGui::Text("%zu.", k + 1);
                ImGui::SameLine();
                ImGui::TextWrapped("%s", steps[k]);
            }
        }
        ImGui::End();
    }
    if (mShowKeys) {
        if (begin("Keyboard and mouse", &mShowKeys, 0.70f, 560, 400)) {
            const char* rows[][2] = {
                {"drag", "orbit (pan in the straight-down views)"},
                {"shift-, middle- or right-drag", "pan: the floor point under the cursor stays under it"},
                {"wheel", "zoom toward the cursor"},
                {"double-click", "look at the floor point clicked"},
                {"click an agent", "select it (hover: its tooltip)"},
                {"Home", "frame the whole scene in the part the panels leave"},
                {"T", "top-down view, north up"},
                {"P", "plan view: orthographic, north up, metric grid"},
                {"F", "follow the selected agent"},
                {"space", "play / pause"},
                {".", "one frame"},
                {"Ctrl+Z, Ctrl+Y (Ctrl+Shift+Z)", "undo, redo an edit"},
                {"Ctrl+S, Ctrl+O, Ctrl+N", "save, open, new scene"},
                {"Enter or right-click", "finish the wall being drawn"},
                {"Escape", "drop the wall being drawn; close a dialog"}};
            if (ImGui::BeginTable("keys", 2, ImGuiTableFlags_RowBg | ImGuiTableFlags_SizingStretchProp)) {
                for (const auto& r : rows) {
                    ImGui::TableNextRow();
                    ImGui::TableNextColumn();
                    ImGui::TextUnformatted(r[0]);
                    ImGui::TableNextColumn();
                    ImGui::TextWrapped("%s", r[1]);
                }
                ImGui::EndTable();
            }
            ImGui::TextDisabled("The editor's tools say what they do when hovered.");
        }
        ImGui::End();
    }
}

void PanelsHost::windowsMenu(ui::EditorState& ed) {
    const bool open = ImGui::BeginMenu("Windows");
    ed.items.note("menu/windows");
    if (!open) return;
    ImGui::MenuItem("Run", nullptr, &mLayout.run);
    ed.items.note("windows/run");
    ImGui::MenuItem("Agent (while one is selected)", nullptr, &mLayout.agent);
    ed.items.note("windows/agent");
    ImGui::MenuItem("Conversations", nullptr, &mLayout.conversations);
    ed.items.note("windows/conversations");
    ImGui::MenuItem("Metrics", nullptr, &mLayout.metrics);
    ed.items.note("windows/metrics");
    ImGui::MenuItem("LLM", nullptr, &mLayout.llm);
    ed.items.note("windows/llm");
    ImGui::EndMenu();
}

ui::Arrangement PanelsHost::arrangement(float W, float H, const ui::UiState& ui, const ui::EditorState& ed) const {
    const bool left = ui.playback.active || mLayout.run || ed.showEnvironment || ed.showFacts;
    const bool right = (mLayout.agent && ui.selected >= 0) || ed.showPeople || mLayout.llm;
    const bool bottom = mLayout.conversations || mLayout.metrics || ed.showEvents || ed.showRelations;
    return ui::arrange(mLayout, W, H, mMenuHeight, kStatusHeight, left, right, bottom);
}

render::ViewArea PanelsHost::viewArea(float W, float H, const ui::UiState& ui, const ui::EditorState& ed) const {
    const ui::Box v = arrangement(W, H, ui, ed).view;
    render::ViewArea a;
    a.width = W, a.height = H;
    a.free = {v.x, v.y, v.w, v.h};
    return a;
}

void PanelsHost::viewMenu(const Scenario& sc, ui::UiState& ui, ui::EditorState& ed, ViewScale& scale, ui::ItemRects& items) {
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
    // The bars fold from here too (and with the arrows at their edges).
    bool shown[3] = {!mLayout.left.collapsed, !mLayout.right.collapsed, !mLayout.bottom.collapsed};
    if (ImGui::MenuItem("left bar", nullptr, &shown[0])) mLayout.left.collapsed = !shown[0];
    if (ImGui::MenuItem("right bar", nullptr, &shown[1])) mLayout.right.collapsed = !shown[1];
    if (ImGui::MenuItem("bottom bar", nullptr, &shown[2])) mLayout.bottom.collapsed = !shown[2];
    if (ImGui::MenuItem("reset layout")) {
        mLayout = ui::Layout{};
        ed.showEnvironment = ed.showPeople = ed.showRelations = ed.showFacts = ed.showEvents = false;
        ui.frameRequested = true; // the free part changed: show the scene in it
    }
    items.note("view/reset-layout");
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
    const char* colours[] = {"colour by role", "colour by state", "colour by group", "colour by MBTI type"};
    for (int c = 0; c < 4; ++c) {
        if (ImGui::MenuItem(colours[c], nullptr, ui.colorBy == c)) ui.colorBy = c;
        items.note(std::string("view/") + colours[c]);
    }
    // Who knows a fact: one item per fact of the scene.
    const bool knowsOpen = ImGui::BeginMenu("colour by who knows", !sc.facts.empty());
    items.note("view/colour by who knows");
    if (knowsOpen) {
        for (size_t f = 0; f < sc.facts.size(); ++f) {
            if (ImGui::MenuItem(sc.facts[f].key.c_str(), nullptr, ui.colorBy == 4 && ui.knowsFact == int(f)))
                ui.colorBy = 4, ui.knowsFact = int(f);
            items.note("view/knows " + sc.facts[f].key);
        }
        ImGui::EndMenu();
    }
    ImGui::MenuItem("legend", nullptr, &ui.overlays.legend);
    ImGui::EndMenu();
}

void PanelsHost::windows(const Snapshot& snap, SimRunner& runner, ui::UiState& ui, ui::EditorState& ed, float W,
                         float H) {
    if (!mEditorShown) { // the editor panels open at the last exit open again
        ed.showEnvironment = mLayout.environment, ed.showPeople = mLayout.people, ed.showRelations = mLayout.relations;
        ed.showFacts = mLayout.facts, ed.showEvents = mLayout.events;
        mEditorShown = true;
    }
    if (mSmoke && ui.selected >= 0) mLayout.agent = true;
    ui::ItemRects& items = ed.items;
    std::vector<Slot> left, right, bottom;
    // A played-back run has the playback timeline where the live run has its controls.
    if (ui.playback.active) {
        left.push_back({"Playback", [&] {
                            bool open = true;
                            ui::playbackControls(snap, ui, items, &open);
                            if (!open) ui.playback.closeRequested = true;
                        }});
    } else if (mLayout.run) {
        left.push_back({"Run", [&] { ui::runControls(snap, runner, ui, items, &mLayout.run); }});
    }
    if (ed.showEnvironment) left.push_back({"Environment", [&] { ui::environmentPanel(ed, snap, ui, &ed.showEnvironment); }});
    if (ed.showFacts) left.push_back({"Facts", [&] { ui::factsPanel(ed, ui, &ed.showFacts); }});
    if (mLayout.agent && ui.selected >= 0)
        right.push_back({"Agent", [&] { ui::agentInspector(snap, runner, ui, items, &mLayout.agent); }});
    if (ed.showPeople) right.push_back({"People", [&] { ui::peoplePanel(ed, snap, ui, &ed.showPeople); }});
    if (mLayout.llm) right.push_back({"LLM", [&] { ui::llmPanel(snap, ui, items, &mLayout.llm); }});
    if (mLayout.conversations) bottom.push_back({"Conversations", [&] { ui::conversations(snap, ui, items, &mLayout.conversations); }});
    if (mLayout.metrics) bottom.push_back({"Metrics", [&] { ui::metricsPanel(snap, ui, &mLayout.metrics); }});
    if (ed.showEvents) bottom.push_back({"Events", [&] { ui::eventsPanel(ed, snap, runner, ui, &ed.showEvents); }});
    if (ed.showRelations) bottom.push_back({"Friendships", [&] { ui::relationsPanel(ed, ui, &ed.showRelations); }});
    const ui::Arrangement a = arrangement(W, H, ui, ed);
    bar(Side::Left, a.left, left, W, H, ui, items);
    bar(Side::Right, a.right, right, W, H, ui, items);
    bar(Side::Bottom, a.bottom, bottom, W, H, ui, items);
    if (!ui.playback.active) ui::playbackControls(snap, ui, items, nullptr); // the Open run dialog only
    ui::editorDialogs(ed, ui);
    ui::editorSync(ed, runner);
    helpWindows(W, H);
    statusLine(snap, ui, W, H);
}

void PanelsHost::bar(Side side, const ui::Box& box, const std::vector<Slot>& slots, float W, float H, ui::UiState& ui,
                     ui::ItemRects& items) {
    if (slots.empty()) return;
    ui::Bar& b = side == Side::Left ? mLayout.left : side == Side::Right ? mLayout.right : mLayout.bottom;
    const bool open = box.w > 0 && box.h > 0;
    // The handle: inside the bar along its inner edge, or at the window's edge when folded.
    ui::Box handle;
    const float top = mMenuHeight, below = H - kStatusHeight;
    if (side == Side::Left) handle = open ? ui::Box{box.x + box.w - kHandle, box.y, kHandle, box.h} : ui::Box{0, top, kHandle, 40};
    else if (side == Side::Right) handle = open ? ui::Box{box.x, box.y, kHandle, box.h} : ui::Box{W - kHandle, top, kHandle, 40};
    else handle = open ? ui::Box{box.x, box.y, box.w, kHandle} : ui::Box{W / 2 - 20, below - kHandle, 40, kHandle};
    // The panels in what is left of the bar.
    if (open) {
        ui::Box p = box;
        if (side == Side::Left) p.w -= kHandle;
        else if (side == Side::Right) p.x += kHandle, p.w -= kHandle;
        else p.y += kHandle, p.h -= kHandle;
        std::vector<bool> folded;
        for (const Slot& s : slots) {
            const ImGuiWindow* w = ImGui::FindWindowByName(s.window);
            folded.push_back(side != Side::Bottom && w && w->Collapsed);
        }
        const std::vector<float> sizes = ui::stack(side == Side::Bottom ? p.w : p.h, folded, ImGui::GetFrameHeight());
        float at = side == Side::Bottom ? p.x : p.y;
        for (size_t k = 0; k < slots.size(); ++k) {
            if (side == Side::Bottom) ImGui::SetNextWindowPos(ImVec2(at, p.y)), ImGui::SetNextWindowSize(ImVec2(sizes[k], p.h));
            else ImGui::SetNextWindowPos(ImVec2(p.x, at)), ImGui::SetNextWindowSize(ImVec2(p.w, sizes[k]));
            at += sizes[k];
            ui.panelWindowFlags = kBarPanel;
            slots[k].draw();
            ui.panelWindowFlags = 0;
        }
    }
    const char* names[] = {"bar/left", "bar/right", "bar/bottom"};
    const int which = int(side);
    ImGui::SetNextWindowPos(ImVec2(handle.x, handle.y));
    ImGui::SetNextWindowSize(ImVec2(handle.w, handle.h));
    ImGui::PushStyleVar(ImGuiStyleVar_WindowPadding, ImVec2(0, 0));
    ImGui::PushStyleVar(ImGuiStyleVar_WindowMinSize, ImVec2(1, 1));
    ImGui::PushStyleVar(ImGuiStyleVar_FramePadding, ImVec2(0, 0));
    const char* windows[] = {"##left bar", "##right bar", "##bottom bar"};
    ImGui::Begin(windows[which], nullptr, kHandleWindow);
    // The arrow points where the bar goes when it is clicked.
    const ImGuiDir dir = side == Side::Left ? (open ? ImGuiDir_Left : ImGuiDir_Right)
                       : side == Side::Right ? (open ? ImGuiDir_Right : ImGuiDir_Left)
                                             : (open ? ImGuiDir_Down : ImGuiDir_Up);
    if (ImGui::ArrowButton("fold", dir)) b.collapsed = !b.collapsed;
    items.note(names[which]);
    if (ImGui::IsItemHovered()) ImGui::SetTooltip(open ? "fold this bar away" : "show this bar");
    if (open) {
        // The rest of the strip drags the bar's size.
        if (side == Side::Bottom) ImGui::SameLine();
        const ImVec2 room = ImGui::GetContentRegionAvail();
        ImGui::InvisibleButton("size", ImVec2(std::max(room.x, 1.0f), std::max(room.y, 1.0f)));
        if (ImGui::IsItemHovered() || ImGui::IsItemActive())
            ImGui::SetMouseCursor(side == Side::Bottom ? ImGuiMouseCursor_ResizeNS : ImGuiMouseCursor_ResizeEW);
        if (ImGui::IsItemActive()) {
            const ImVec2 d = ImGui::GetIO().MouseDelta;
            b.size = std::clamp(b.size + (side == Side::Left ? d.x : side == Side::Right ? -d.x : -d.y), ui::kMinBar,
                                side == Side::Bottom ? H : W);
        }
    }
    ImGui::End();
    ImGui::PopStyleVar(3);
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

void PanelsHost::viewLegend(const Snapshot& snap, const ui::UiState& ui, const render::WindowRect& free) {
    if (!ui.overlays.legend || !snap.scenario) return;
    // From the same options the view draws with (render::colorLegend is written beside the
    // colouring).
    const std::vector<render::LegendEntry> entries = viewLegendEntries(snap, ui);
    if (entries.empty()) return;
    ImGui::SetNextWindowPos(ImVec2(free.x + 8, free.y + free.h - 8), ImGuiCond_Always, ImVec2(0, 1));
    ImGui::SetNextWindowBgAlpha(0.75f);
    ImGui::Begin("##legend", nullptr,
                 ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoInputs | ImGuiWindowFlags_AlwaysAutoResize |
                     ImGuiWindowFlags_NoSavedSettings | ImGuiWindowFlags_NoFocusOnAppearing | ImGuiWindowFlags_NoNav);
    ImDrawList* dl = ImGui::GetWindowDrawList();
    const float h = ImGui::GetTextLineHeight();
    for (const render::LegendEntry& e : entries) {
        const ImVec2 p = ImGui::GetCursorScreenPos();
        const ImU32 col = ImGui::ColorConvertFloat4ToU32(ImVec4(e.color.r, e.color.g, e.color.b, e.ring ? std::max(e.color.a, 0.6f) : 1.0f));
        if (e.color.a > 0) {
            if (e.ring) dl->AddCircle(ImVec2(p.x + h * 0.5f, p.y + h * 0.5f), h * 0.4f, col, 0, 2.0f);
            else dl->AddRectFilled(ImVec2(p.x + 1, p.y + 1), ImVec2(p.x + h - 1, p.y + h - 1), col);
        }
        ImGui::Dummy(ImVec2(h, h));
        ImGui::SameLine();
        ImGui::TextUnformatted(e.label.c_str());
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

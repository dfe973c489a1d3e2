// The editor's environment and people panels, its viewport tools and the hand-over of
// edited scenarios to the run (ui/editor.h); its files are in editor_files.cpp.
#include "ui/editor.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <iterator>

#include <imgui.h>
#include <imgui_stdlib.h>

#include "sim/world/runner.h"
#include "ui/panels.h"

namespace crowd::ui {

namespace fs = std::filesystem;
using sim::Scenario;
using sim::Vec2;

void ItemRects::note(const std::string& name) {
    if (!recording) return;
    const ImVec2 a = ImGui::GetItemRectMin(), b = ImGui::GetItemRectMax();
    centre[name] = {(a.x + b.x) / 2, (a.y + b.y) / 2};
}

void fieldErrors(const EditorState& ed, const std::string& pointer) {
    for (const sim::ScenarioError* e : ed.doc.errorsAt(pointer))
        ImGui::TextColored(ImVec4(1.0f, 0.35f, 0.3f, 1), "%s", e->message.c_str());
}

namespace {

// One undo step per gesture: typing in a field or dragging a slider merges under a key
// made from the field's pointer; letting go of the widget closes the step.
uint64_t keyOf(const std::string& pointer) { return std::hash<std::string>{}(pointer) | 1; }

void closeGesture(EditorState& ed) {
    if (ImGui::IsItemDeactivated()) ed.doc.endMerge();
}

using Change = std::function<void(Scenario&)>;

void apply(EditorState& ed, const std::string& what, const Change& change, uint64_t merge = 0) {
    ed.doc.apply(what, change, merge);
}

bool textField(EditorState& ed, const char* label, const std::string& pointer, std::string value,
               const std::function<void(Scenario&, const std::string&)>& set, bool multiline = false) {
    const bool changed = multiline ? ImGui::InputTextMultiline(label, &value, ImVec2(-1, ImGui::GetTextLineHeight() * 4))
                                   : ImGui::InputText(label, &value);
    ed.items.note(pointer);
    if (changed) apply(ed, std::string("edit ") + label, [&](Scenario& s) { set(s, value); }, keyOf(pointer));
    closeGesture(ed);
    fieldErrors(ed, pointer);
    return changed;
}

bool floatField(EditorState& ed, const char* label, const std::string& pointer, float value, float speed, float lo,
                float hi, const std::function<void(Scenario&, float)>& set, const char* format = "%.2f") {
    const bool changed = ImGui::DragFloat(label, &value, speed, lo, hi, format);
    ed.items.note(pointer);
    if (changed) apply(ed, std::string("edit ") + label, [&](Scenario& s) { set(s, value); }, keyOf(pointer));
    closeGesture(ed);
    fieldErrors(ed, pointer);
    return changed;
}

bool vec2Field(EditorState& ed, const char* label, const std::string& pointer, Vec2 value,
               const std::function<void(Scenario&, Vec2)>& set) {
    float v[2] = {value.x, value.y};
    const bool changed = ImGui::DragFloat2(label, v, 0.05f, float(-sim::kCoordinateLimit), float(sim::kCoordinateLimit), "%.2f m");
    ed.items.note(pointer);
    if (changed) apply(ed, std::string("edit ") + label, [&](Scenario& s) { set(s, {v[0], v[1]}); }, keyOf(pointer));
    closeGesture(ed);
    fieldErrors(ed, pointer);
    return changed;
}

bool boolField(EditorState& ed, const char* label, const std::string& pointer, bool value,
               const std::function<void(Scenario&, bool)>& set) {
    const bool changed = ImGui::Checkbox(label, &value);
    ed.items.note(pointer);
    if (changed) apply(ed, std::string("edit ") + label, [&](Scenario& s) { set(s, value); });
    fieldErrors(ed, pointer);
    return changed;
}

// A location picker; -1 is "(none)".
bool locationCombo(EditorState& ed, const char* label, const std::string& pointer, int value,
                   const std::function<void(Scenario&, int)>& set) {
    const std::shared_ptr<const Scenario> held = ed.doc.currentShared(); // an edit below may replace it
    const Scenario& sc = *held;
    const char* shown = value >= 0 && value < int(sc.locations.size()) ? sc.locations[value].name.c_str() : "(none)";
    bool changed = false;
    if (ImGui::BeginCombo(label, shown)) {
        for (int l = -1; l < int(sc.locations.size()); ++l)
            if (ImGui::Selectable(l < 0 ? "(none)" : sc.locations[l].name.c_str(), l == value)) {
                apply(ed, std::string("edit ") + label, [&](Scenario& s) { set(s, l); });
                changed = true;
            }
        ImGui::EndCombo();
    }
    ed.items.note(pointer);
    fieldErrors(ed, pointer);
    return changed;
}

float pickRadius(const Scenario& sc) {
    return std::max(0.4f, 0.01f * std::max(sc.bounds.max.x - sc.bounds.min.x, sc.bounds.max.y - sc.bounds.min.y));
}

float dist(Vec2 a, Vec2 b) { return std::hypot(a.x - b.x, a.y - b.y); }

// The nearest point on a wall polyline, for hanging objects on walls.
bool nearestWallPoint(const Scenario& sc, Vec2 p, float within, Vec2* at, float* facingDeg) {
    float best = within;
    bool found = false;
    for (const sim::Wall& w : sc.walls)
        for (size_t k = 0; k + 1 < w.points.size(); ++k) {
            const Vec2 a = w.points[k], b = w.points[k + 1];
            const float ex = b.x - a.x, ey = b.y - a.y, len2 = ex * ex + ey * ey;
            if (len2 <= 0) continue;
            const Vec2 q = sim::closestPointOnSegment(p, a, b);
            const float d = dist(p, q);
            if (d >= best) continue;
            best = d;
            found = true;
            // The face toward the click, a hand's breadth off the wall surface.
            float nx = -ey, ny = ex;
            const float nl = std::sqrt(len2);
            nx /= nl, ny /= nl;
            if (nx * (p.x - q.x) + ny * (p.y - q.y) < 0) nx = -nx, ny = -ny;
            const float off = w.thickness / 2 + 0.03f;
            *at = {q.x + nx * off, q.y + ny * off};
            *facingDeg = std::atan2(ny, nx) * 180.0f / 3.14159265358979f;
        }
    return found;
}

} // namespace

namespace {

void toolButtons(EditorState& ed) {
    struct T {
        Tool tool;
        const char* label;
        const char* name;
        const char* help;
    };
    static const T tools[] = {
        {Tool::Select, "View", "tool/view", "orbit the camera, click an agent to inspect it"},
        {Tool::Move, "Move", "tool/move", "drag agents, locations, obstacles, objects and wall points"},
        {Tool::AddAgent, "+Agent", "tool/agent", "click the floor to place an agent"},
        {Tool::AddLocation, "+Location", "tool/location", "click to add a named location"},
        {Tool::AddObstacle, "+Obstacle", "tool/obstacle", "click to place a 1 m box"},
        {Tool::AddObject, "+Object", "tool/object", "click near a wall to hang an object on it"},
        {Tool::DrawWall, "Wall", "tool/wall", "click points; Enter or right-click ends, Esc cancels"},
        {Tool::Measure, "Measure", "tool/measure", "click two floor points: their distance, in the status line"},
    };
    const float right = ImGui::GetWindowPos().x + ImGui::GetWindowContentRegionMax().x;
    const ImGuiStyle& style = ImGui::GetStyle();
    for (size_t k = 0; k < std::size(tools); ++k) {
        const T& t = tools[k];
        const bool on = ed.tool == t.tool;
        if (on) ImGui::PushStyleColor(ImGuiCol_Button, ImVec4(0.2f, 0.5f, 0.8f, 1));
        if (ImGui::SmallButton(t.label)) ed.tool = t.tool, ed.wallDraft.clear(), ed.measure.clear();
        ed.items.note(t.name);
        if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s", t.help);
        if (on) ImGui::PopStyleColor();
        // Wrap rather than clip when the window is narrow.
        if (k + 1 < std::size(tools)) {
            const float next = ImGui::CalcTextSize(tools[k + 1].label).x + style.FramePadding.x * 2;
            if (ImGui::GetItemRectMax().x + style.ItemSpacing.x + next < right) ImGui::SameLine();
        }
    }
    // Snapping of the tools' points.
    struct S {
        float step;
        const char* label;
        const char* name;
    };
    static const S snaps[] = {{0, "off", "snap/off"}, {0.1f, "0.1", "snap/0.1"}, {0.5f, "0.5", "snap/0.5"}, {1, "1 m", "snap/1"}};
    ImGui::TextUnformatted("snap:");
    for (const S& sn : snaps) {
        ImGui::SameLine();
        const bool on = ed.snap == sn.step;
        if (on) ImGui::PushStyleColor(ImGuiCol_Button, ImVec4(0.2f, 0.5f, 0.8f, 1));
        if (ImGui::SmallButton(sn.label)) ed.snap = sn.step;
        ed.items.note(sn.name);
        if (ImGui::IsItemHovered()) ImGui::SetTooltip("the tools' points snap to a %s grid", sn.step > 0 ? sn.label : "no");
        if (on) ImGui::PopStyleColor();
    }
}

std::string at(const char* base, int i, const char* field = nullptr) {
    std::string p = std::string(base) + "/" + std::to_string(i);
    if (field) p += std::string("/") + field;
    return p;
}

} // namespace

void environmentPanel(EditorState& ed, const sim::Snapshot& snap, UiState& ui, bool* open) {
    if (!ImGui::Begin("Environment", open, ui.panelWindowFlags)) {
        ImGui::End();
        return;
    }
    const std::shared_ptr<const Scenario> held = ed.doc.currentShared(); // an edit below may replace it
    const Scenario& sc = *held;
    toolButtons(ed);
    // The rebake of the latest geometry edit, measured by the sim thread.
    if (!snap.status.lastEdit.empty()) ImGui::TextDisabled("last edit: %s", snap.status.lastEdit.c_str());
    if (!ed.doc.errors().empty())
        ImGui::TextColored(ImVec4(1, 0.4f, 0.3f, 1), "%zu validation error(s): the run keeps the last valid version",
                           ed.doc.errors().size());

    if (ImGui::CollapsingHeader("Scene", ImGuiTreeNodeFlags_DefaultOpen)) {
        textField(ed, "name", "/name", sc.name, [](Scenario& s, const std::string& v) { s.name = v; });
        textField(ed, "about", "/description", sc.description, [](Scenario& s, const std::string& v) { s.description = v; });
        ImGui::TextUnformatted("description for the minds");
        textField(ed, "##envtext", "/environment/description", sc.environmentText,
                  [](Scenario& s, const std::string& v) { s.environmentText = v; }, true);
        vec2Field(ed, "bounds min", "/environment/bounds/min", sc.bounds.min, [](Scenario& s, Vec2 v) { s.bounds.min = v; });
        vec2Field(ed, "bounds max", "/environment/bounds/max", sc.bounds.max, [](Scenario& s, Vec2 v) { s.bounds.max = v; });
        fieldErrors(ed, "/environment/bounds");
        // The glTF environment: a file beside the scene, or none.
        const fs::path folder = fs::path(ed.doc.path().empty() ? "untitled.json" : ed.doc.path()).parent_path();
        std::vector<std::string> files{""};
        std::error_code ec;
        for (const fs::path& dir : {folder, folder / ".." / "assets"})
            for (const auto& e : fs::directory_iterator(dir.empty() ? fs::path(".") : dir, ec))
                if (e.path().extension() == ".gltf" || e.path().extension() == ".glb")
                    files.push_back(e.path().lexically_relative(folder.empty() ? fs::path(".") : folder).generic_string());
        if (ImGui::BeginCombo("glTF", sc.environmentGltf.empty() ? "(none: primitives only)" : sc.environmentGltf.c_str())) {
            for (const std::string& f : files)
                if (ImGui::Selectable(f.empty() ? "(none: primitives only)" : f.c_str(), f == sc.environmentGltf))
                    apply(ed, "glTF environment", [&](Scenario& s) {
                        s.environmentGltf = f;
                        if (f.empty()) s.envMesh.reset();
                    });
            ImGui::EndCombo();
        }
        fieldErrors(ed, "/environment/gltf");
    }

    if (ImGui::CollapsingHeader("Locations", ImGuiTreeNodeFlags_DefaultOpen)) {
        if (ImGui::SmallButton("add location")) {
            const Vec2 c{(sc.bounds.min.x + sc.bounds.max.x) / 2, (sc.bounds.min.y + sc.bounds.max.y) / 2};
            apply(ed, "add location", [&](Scenario& s) { ed.pickIndex = sim::edit::addLocation(s, c); });
            ed.pick = Pick::Location;
        }
        ImGui::BeginChild("locations", ImVec2(0, 110), true);
        for (int l = 0; l < int(sc.locations.size()); ++l) {
            const bool sel = ed.pick == Pick::Location && ed.pickIndex == l;
            if (ImGui::Selectable((sc.locations[l].name + "##loc" + std::to_string(l)).c_str(), sel))
                ed.pick = Pick::Location, ed.pickIndex = l;
            if (!ed.doc.errorsAt(at("/environment/locations", l)).empty()) ImGui::SameLine(), ImGui::TextColored(ImVec4(1, 0.4f, 0.3f, 1), "!");
        }
        ImGui::EndChild();
        const int l = ed.pickIndex;
        if (ed.pick == Pick::Location && l >= 0 && l < int(sc.locations.size())) {
            const sim::Location& loc = sc.locations[l];
            const std::string p = at("/environment/locations", l);
            ImGui::PushID(p.c_str());
            textField(ed, "name", p + "/name", loc.name, [l](Scenario& s, const std::string& v) { s.locations[l].name = v; });
            vec2Field(ed, "position", p + "/position", loc.position, [l](Scenario& s, Vec2 v) { s.locations[l].position = v; });
            floatField(ed, "radius [m]", p + "/radius", loc.radius, 0.02f, 0.1f, 50, [l](Scenario& s, float v) { s.locations[l].radius = v; });
            textField(ed, "description", p + "/description", loc.description,
                      [l](Scenario& s, const std::string& v) { s.locations[l].description = v; });
            boolField(ed, "exit (agents leave here)", p + "/exit", loc.exit, [l](Scenario& s, bool v) { s.locations[l].exit = v; });
            if (ImGui::SmallButton("remove location")) {
                int removed = 0;
                apply(ed, "remove location " + loc.name, [&](Scenario& s) { sim::edit::removeLocation(s, l, &removed); });
                ed.pick = Pick::None;
                if (removed) ui.message(1, std::to_string(removed) + " event(s) that opened or closed it went with it");
            }
            ImGui::PopID();
        }
    }

    if (ImGui::CollapsingHeader("Walls")) {
        for (int w = 0; w < int(sc.walls.size()); ++w) {
            const std::string label = (sc.walls[w].name.empty() ? "wall " + std::to_string(w + 1) : sc.walls[w].name) +
                                      " (" + std::to_string(sc.walls[w].points.size()) + " points)##wall" + std::to_string(w);
            if (ImGui::Selectable(label.c_str(), ed.pick == Pick::Wall && ed.pickIndex == w)) ed.pick = Pick::Wall, ed.pickIndex = w;
        }
        const int w = ed.pickIndex;
        if (ed.pick == Pick::Wall && w >= 0 && w < int(sc.walls.size())) {
            const sim::Wall& wall = sc.walls[w];
            const std::string p = at("/environment/walls", w);
            ImGui::PushID(p.c_str());
            textField(ed, "name", p + "/name", wall.name, [w](Scenario& s, const std::string& v) { s.walls[w].name = v; });
            for (int k = 0; k < int(wall.points.size()); ++k) {
                ImGui::PushID(k);
                vec2Field(ed, ("point " + std::to_string(k + 1)).c_str(), p + "/points/" + std::to_string(k), wall.points[k],
                          [w, k](Scenario& s, Vec2 v) { s.walls[w].points[k] = v; });
                ImGui::PopID();
            }
            fieldErrors(ed, p + "/points");
            floatField(ed, "thickness [m]", p + "/thickness", wall.thickness, 0.01f, 0.01f, 5, [w](Scenario& s, float v) { s.walls[w].thickness = v; });
            floatField(ed, "height [m]", p + "/height", wall.height, 0.05f, 0.1f, 20, [w](Scenario& s, float v) { s.walls[w].height = v; });
            if (ImGui::SmallButton("remove wall")) {
                apply(ed, "remove wall", [w](Scenario& s) { s.walls.erase(s.walls.begin() + w); });
                ed.pick = Pick::None;
            }
            ImGui::PopID();
        }
        ImGui::TextDisabled("draw walls with the Wall tool in the viewport");
    }

    if (ImGui::CollapsingHeader("Obstacles")) {
        for (int o = 0; o < int(sc.obstacles.size()); ++o)
            if (ImGui::Selectable((sc.obstacles[o].name + "##obs" + std::to_string(o)).c_str(), ed.pick == Pick::Obstacle && ed.pickIndex == o))
                ed.pick = Pick::Obstacle, ed.pickIndex = o;
        const int o = ed.pickIndex;
        if (ed.pick == Pick::Obstacle && o >= 0 && o < int(sc.obstacles.size())) {
            const sim::Obstacle& ob = sc.obstacles[o];
            const std::string p = at("/environment/obstacles", o);
            ImGui::PushID(p.c_str());
            textField(ed, "name", p + "/name", ob.name, [o](Scenario& s, const std::string& v) { s.obstacles[o].name = v; });
            vec2Field(ed, "centre", p + "/center", ob.center, [o](Scenario& s, Vec2 v) { s.obstacles[o].center = v; });
            vec2Field(ed, "size", p + "/size", ob.size, [o](Scenario& s, Vec2 v) { s.obstacles[o].size = v; });
            floatField(ed, "rotation [deg]", p + "/rotation", ob.rotation, 1, -360, 360, [o](Scenario& s, float v) { s.obstacles[o].rotation = v; }, "%.0f");
            floatField(ed, "height [m]", p + "/height", ob.height, 0.05f, 0.05f, 20, [o](Scenario& s, float v) { s.obstacles[o].height = v; });
            if (ImGui::SmallButton("remove obstacle")) {
                apply(ed, "remove obstacle " + ob.name, [o](Scenario& s) { s.obstacles.erase(s.obstacles.begin() + o); });
                ed.pick = Pick::None;
            }
            ImGui::PopID();
        }
    }

    if (ImGui::CollapsingHeader("Objects")) {
        for (int o = 0; o < int(sc.objects.size()); ++o)
            if (ImGui::Selectable((sc.objects[o].name + "##obj" + std::to_string(o)).c_str(), ed.pick == Pick::Object && ed.pickIndex == o))
                ed.pick = Pick::Object, ed.pickIndex = o;
        const int o = ed.pickIndex;
        if (ed.pick == Pick::Object && o >= 0 && o < int(sc.objects.size())) {
            const sim::SceneObject& ob = sc.objects[o];
            const std::string p = at("/environment/objects", o);
            ImGui::PushID(p.c_str());
            textField(ed, "name", p + "/name", ob.name, [o](Scenario& s, const std::string& v) { s.objects[o].name = v; });
            textField(ed, "kind", p + "/kind", ob.kind, [o](Scenario& s, const std::string& v) { s.objects[o].kind = v; });
            textField(ed, "state", p + "/state", ob.state, [o](Scenario& s, const std::string& v) { s.objects[o].state = v; });
            textField(ed, "description", p + "/description", ob.description, [o](Scenario& s, const std::string& v) { s.objects[o].description = v; });
            vec2Field(ed, "position", p + "/position", ob.position, [o](Scenario& s, Vec2 v) { s.objects[o].position = v; });
            vec2Field(ed, "width, height", p + "/size", ob.size, [o](Scenario& s, Vec2 v) { s.objects[o].size = v; });
            floatField(ed, "elevation [m]", p + "/elevation", ob.elevation, 0.02f, 0, 20, [o](Scenario& s, float v) { s.objects[o].elevation = v; });
            floatField(ed, "facing [deg]", p + "/facing", ob.facing, 1, -360, 360, [o](Scenario& s, float v) { s.objects[o].facing = v; }, "%.0f");
            floatField(ed, "tilt [deg]", p + "/tilt", ob.tilt, 1, 0, 180, [o](Scenario& s, float v) { s.objects[o].tilt = v; }, "%.0f");
            if (ImGui::SmallButton("remove object")) {
                int removed = 0;
                apply(ed, "remove object " + ob.name, [&](Scenario& s) { sim::edit::removeObject(s, o, &removed); });
                ed.pick = Pick::None;
                if (removed) ui.message(1, std::to_string(removed) + " event(s) that changed it went with it");
            }
            ImGui::PopID();
        }
    }

    // What a pedestrian study measures: counting lines and density/speed areas.
    const Vec2 middle{(sc.bounds.min.x + sc.bounds.max.x) / 2, (sc.bounds.min.y + sc.bounds.max.y) / 2};
    const bool linesOpen = ImGui::CollapsingHeader("Measurement lines");
    ed.items.note("environment/measurement lines");
    if (linesOpen) {
        ImGui::TextDisabled("crossings per frame: + from the left of from->to to its right, - back");
        if (ImGui::SmallButton("add line"))
            apply(ed, "add measurement line", [middle](Scenario& s) { sim::edit::addMeasurementLine(s, middle); });
        ed.items.note("environment/add line");
        for (int l = 0; l < int(sc.measurementLines.size()); ++l) {
            const sim::MeasurementLine& ml = sc.measurementLines[l];
            const std::string p = at("/measurement_lines", l);
            ImGui::PushID(p.c_str());
            textField(ed, "name", p + "/name", ml.name, [l](Scenario& s, const std::string& v) { s.measurementLines[l].name = v; });
            vec2Field(ed, "from", p + "/from", ml.from, [l](Scenario& s, Vec2 v) { s.measurementLines[l].from = v; });
            vec2Field(ed, "to", p + "/to", ml.to, [l](Scenario& s, Vec2 v) { s.measurementLines[l].to = v; });
            const bool remove = ImGui::SmallButton("remove line");
            ImGui::Separator();
            ImGui::PopID();
            if (remove) {
                apply(ed, "remove measurement line " + ml.name, [l](Scenario& s) { s.measurementLines.erase(s.measurementLines.begin() + l); });
                break;
            }
        }
    }
    const bool areasOpen = ImGui::CollapsingHeader("Measurement areas");
    ed.items.note("environment/measurement areas");
    if (areasOpen) {
        ImGui::TextDisabled("density [1/m2] and mean speed [m/s] of the agents inside, per frame");
        if (ImGui::SmallButton("add area"))
            apply(ed, "add measurement area", [middle](Scenario& s) { sim::edit::addMeasurementArea(s, middle); });
        ed.items.note("environment/add area");
        for (int k = 0; k < int(sc.measurementAreas.size()); ++k) {
            const sim::MeasurementArea& ma = sc.measurementAreas[k];
            const std::string p = at("/measurement_areas", k);
            ImGui::PushID(p.c_str());
            textField(ed, "name", p + "/name", ma.name, [k](Scenario& s, const std::string& v) { s.measurementAreas[k].name = v; });
            vec2Field(ed, "min", p + "/rect/min", ma.rect.min, [k](Scenario& s, Vec2 v) { s.measurementAreas[k].rect.min = v; });
            vec2Field(ed, "max", p + "/rect/max", ma.rect.max, [k](Scenario& s, Vec2 v) { s.measurementAreas[k].rect.max = v; });
            fieldErrors(ed, p + "/rect");
            const bool remove = ImGui::SmallButton("remove area");
            ImGui::Separator();
            ImGui::PopID();
            if (remove) {
                apply(ed, "remove measurement area " + ma.name, [k](Scenario& s) { s.measurementAreas.erase(s.measurementAreas.begin() + k); });
                break;
            }
        }
    }
    ImGui::End();
}

void peoplePanel(EditorState& ed, const sim::Snapshot& snap, UiState& ui, bool* open) {
    if (!ImGui::Begin("People", open, ui.panelWindowFlags)) {
        ImGui::End();
        return;
    }
    const std::shared_ptr<const Scenario> held = ed.doc.currentShared(); // an edit below may replace it
    const Scenario& sc = *held;
    const int n = int(sc.agents.size());
    const int sel = ui.selected >= 0 && ui.selected < n ? ui.selected : -1;
    toolButtons(ed);
    const Vec2 centre{(sc.bounds.min.x + sc.bounds.max.x) / 2, (sc.bounds.min.y + sc.bounds.max.y) / 2};
    if (ImGui::SmallButton("add")) {
        apply(ed, "add agent", [&](Scenario& s) {
            const Vec2 near = sel >= 0 ? s.agents[sel].position : centre;
            ui.selected = sim::edit::addAgent(s, sim::edit::nearestFreeSpot(s, near, s.bodyDefaults.radius));
        });
    }
    ed.items.note("people/add");
    ImGui::SameLine();
    if (ImGui::SmallButton("duplicate") && sel >= 0)
        apply(ed, "duplicate " + agentLabel(sc, sel), [&](Scenario& s) {
            ui.selected = sim::edit::duplicateAgent(
                s, sel, sim::edit::nearestFreeSpot(s, s.agents[sel].position, s.agents[sel].body.radius));
        });
    ImGui::SameLine();
    if (ImGui::SmallButton("remove") && sel >= 0) {
        apply(ed, "remove " + agentLabel(sc, sel), [&](Scenario& s) { sim::edit::removeAgents(s, {sel}); });
        ui.selected = -1;
    }
    ed.items.note("people/remove");
    ImGui::SameLine();
    if (ImGui::SmallButton("generate...")) ImGui::OpenPopup("generate");
    ImGui::SameLine();
    ImGui::TextDisabled("%d agents", n);
    if (ImGui::BeginPopup("generate")) {
        sim::edit::GenerateSpec& g = ed.generate;
        ImGui::InputInt("count", &g.count);
        g.count = std::clamp(g.count, 1, 100000);
        ImGui::DragFloat2("area min [m]", &g.area.min.x, 0.1f);
        ImGui::DragFloat2("area max [m]", &g.area.max.x, 0.1f);
        if (ImGui::SmallButton("whole scene")) g.area = sc.bounds;
        ImGui::InputText("role", &g.role);
        ImGui::Checkbox("mobile", &g.mobile);
        const char* goal = g.goal >= 0 && g.goal < int(sc.locations.size()) ? sc.locations[g.goal].name.c_str() : "(none)";
        if (ImGui::BeginCombo("goal", goal)) {
            for (int l = -1; l < int(sc.locations.size()); ++l)
                if (ImGui::Selectable(l < 0 ? "(none)" : sc.locations[l].name.c_str(), l == g.goal)) g.goal = l;
            ImGui::EndCombo();
        }
        ImGui::TextUnformatted("MBTI weights (all 0: uniform)");
        for (int t = 0; t < 16; ++t) {
            ImGui::SetNextItemWidth(60);
            ImGui::DragFloat(sim::kMbtiTypes[t], &g.mbtiWeights[t], 0.05f, 0, 10, "%.1f");
            if (t % 4 != 3) ImGui::SameLine();
        }
        ImGui::Checkbox("goal: nearest exit", &g.nearestExit);
        ImGui::Checkbox("speeds from a distribution", &g.drawSpeed);
        if (g.drawSpeed) {
            ImGui::DragFloat("speed mean [m/s]", &g.speedMean, 0.01f, 0, 3, "%.2f");
            ImGui::DragFloat("speed sd [m/s]", &g.speedSd, 0.01f, 0, 3, "%.2f");
            ImGui::DragFloat("speed min [m/s]", &g.speedMin, 0.01f, 0, 3, "%.2f");
            ImGui::DragFloat("speed max [m/s]", &g.speedMax, 0.01f, 0, 3, "%.2f");
        }
        ImGui::DragFloat("premovement mean [s]", &g.premovementMean, 0.1f, 0, 3600, "%.1f");
        ImGui::DragFloat("premovement sd [s]", &g.premovementSd, 0.1f, 0, 3600, "%.1f");
        ImGui::Checkbox("enter over time (a source)", &g.source);
        if (g.source) {
            ImGui::DragFloat("rate [agents/s]", &g.rate, 0.05f, 0.01f, 1000, "%.2f");
            ImGui::InputScalar("first enters at frame", ImGuiDataType_S64, &g.startFrame);
            g.startFrame = std::max<int64_t>(g.startFrame, 0);
        }
        int seed = int(g.seed);
        if (ImGui::InputInt("seed", &seed)) g.seed = uint64_t(std::max(seed, 0));
        if (ImGui::Button("Generate")) {
            std::string message;
            apply(ed, "generate " + std::to_string(g.count) + " agents",
                  [&](Scenario& s) { sim::edit::generateAgents(s, g, &message); });
            ed.generateMessage = message;
            ui.message(0, message);
            ++g.seed; // the next batch differs
        }
        if (!ed.generateMessage.empty()) ImGui::TextDisabled("%s", ed.generateMessage.c_str());
        ImGui::EndPopup();
    }
    ImGui::InputTextWithHint("##filter", "filter by name, role, id or MBTI", ed.peopleFilter, sizeof ed.peopleFilter);
    ImGui::BeginChild("agents", ImVec2(0, 150), true);
    const std::string filter = ed.peopleFilter;
    std::vector<int> shown;
    for (int i = 0; i < n; ++i) {
        const sim::AgentDef& a = sc.agents[i];
        std::string line = "#";
        line.append(std::to_string(a.id)).append(" ").append(a.name).append(" ").append(a.role).append(" ").append(sim::kMbtiTypes[a.mbti]);
        if (filter.empty() || line.find(filter) != std::string::npos) shown.push_back(i);
    }
    ImGuiListClipper clip;
    clip.Begin(int(shown.size()));
    while (clip.Step())
        for (int r = clip.DisplayStart; r < clip.DisplayEnd; ++r) {
            const int i = shown[r];
            const sim::AgentDef& a = sc.agents[i];
            char label[160];
            std::snprintf(label, sizeof label, "#%d %s (%s, %s)%s##a%d", a.id, a.name.c_str(), a.role.c_str(),
                          sim::kMbtiTypes[a.mbti], ed.doc.errorsAt(at("/agents", i)).empty() ? "" : " !", i);
            if (ImGui::Selectable(label, i == sel)) ui.selected = i, ui.selectedGeneration = snap.status.generation;
        }
    ImGui::EndChild();

    if (sel >= 0) {
        const sim::AgentDef& a = sc.agents[sel];
        const std::string p = at("/agents", sel);
        const int i = sel;
        ImGui::PushID(p.c_str());
        ImGui::Text("Agent #%d", a.id);
        textField(ed, "name", p + "/name", a.name, [i](Scenario& s, const std::string& v) { s.agents[i].name = v; });
        textField(ed, "role", p + "/role", a.role, [i](Scenario& s, const std::string& v) { s.agents[i].role = v; });
        boolField(ed, "mobile (static agents never move)", p + "/mobile", a.mobile, [i](Scenario& s, bool v) { s.agents[i].mobile = v; });
        if (ImGui::BeginCombo("MBTI", sim::kMbtiTypes[a.mbti])) {
            for (int t = 0; t < 16; ++t)
                if (ImGui::Selectable(sim::kMbtiTypes[t], t == a.mbti))
                    apply(ed, "MBTI of " + agentLabel(sc, i), [i, t](Scenario& s) { s.agents[i].mbti = t; });
            ImGui::EndCombo();
        }
        ed.items.note("people/mbti");
        textField(ed, "preferences", p + "/preferences", a.preferences,
                  [i](Scenario& s, const std::string& v) { s.agents[i].preferences = v; });
        bool nearest = a.nearestExit;
        if (ImGui::Checkbox("goal: nearest exit (by path, chosen when it starts)", &nearest))
            apply(ed, "goal of " + agentLabel(sc, i), [i, nearest](Scenario& s) {
                s.agents[i].nearestExit = nearest;
                s.agents[i].goal = -1;
            });
        ed.items.note(p + "/goal/nearest exit");
        if (a.nearestExit) fieldErrors(ed, p + "/goal");
        if (!a.nearestExit)
            locationCombo(ed, "initial goal", p + "/goal", a.goal, [i](Scenario& s, int l) { s.agents[i].goal = l; });
        // Premovement counts from its entry; both are frames in the scenario, seconds here.
        const double fps = double(sc.params.fps);
        const int64_t entry = std::max<int64_t>(a.enterFrame, 0);
        floatField(ed, "premovement [s]", p + "/premovement", float(double(a.startFrame - entry) / fps), 0.1f, 0, 86400,
                   [i, fps](Scenario& s, float v) {
                       s.agents[i].startFrame = std::max<int64_t>(s.agents[i].enterFrame, 0) + std::llround(double(std::max(v, 0.0f)) * fps);
                   }, "%.2f");
        bool later = a.enterFrame >= 0;
        if (ImGui::Checkbox("enters later (as from a source)", &later))
            apply(ed, "entry of " + agentLabel(sc, i), [i, later](Scenario& s) {
                sim::AgentDef& d = s.agents[i];
                const int64_t wait = d.startFrame - std::max<int64_t>(d.enterFrame, 0);
                d.enterFrame = later ? 0 : -1;
                d.startFrame = std::max<int64_t>(d.enterFrame, 0) + wait;
            });
        ed.items.note(p + "/enter_frame");
        if (later) {
            int64_t frame = a.enterFrame;
            if (ImGui::InputScalar("enters at frame", ImGuiDataType_S64, &frame) && frame >= 0)
                apply(ed, "entry of " + agentLabel(sc, i), [i, frame](Scenario& s) {
                    sim::AgentDef& d = s.agents[i];
                    const int64_t wait = d.startFrame - std::max<int64_t>(d.enterFrame, 0);
                    d.enterFrame = frame;
                    d.startFrame = frame + wait;
                }, keyOf(p + "/enter_frame"));
            closeGesture(ed);
            fieldErrors(ed, p + "/enter_frame");
        }
        vec2Field(ed, "spawn position", p + "/position", a.position, [i](Scenario& s, Vec2 v) { s.agents[i].position = v; });
        if (!sc.facts.empty()) {
            ImGui::TextUnformatted("knows at the start:");
            for (int f = 0; f < int(sc.facts.size()); ++f) {
                bool knows = std::binary_search(sc.facts[f].knowers.begin(), sc.facts[f].knowers.end(), i);
                if (ImGui::Checkbox(sc.facts[f].key.c_str(), &knows))
                    apply(ed, (knows ? "tell " : "untell ") + sc.facts[f].key,
                          [f, i, knows](Scenario& s) { sim::edit::setKnower(s, f, i, knows); });
            }
        }
        ImGui::Text("friends: %zu (edit them in Relations)", a.friends.size());
        if (ImGui::TreeNode("steering defaults")) {
            for (const sim::SteeringLimit& f : sim::kSteeringLimits) {
                auto member = f.field;
                floatField(ed, f.label, p + "/steering/" + f.key, a.steering.*member, 0.01f, float(f.lo), float(f.hi),
                           [i, member](Scenario& s, float v) { s.agents[i].steering.*member = v; });
            }
            floatField(ed, "body radius [m]", p + "/body/radius", a.body.radius, 0.005f, 0.1f, 0.5f,
                       [i](Scenario& s, float v) { s.agents[i].body.radius = v; });
            floatField(ed, "preferred speed [m/s]", p + "/body/preferred_speed", a.body.preferredSpeed, 0.01f, 0, 3,
                       [i](Scenario& s, float v) { s.agents[i].body.preferredSpeed = v; });
            ImGui::TreePop();
        }
        fieldErrors(ed, p);
        ImGui::PopID();
    }
    ImGui::End();
}

bool editorViewport(EditorState& ed, UiState& ui, Vec2 g, int hoveredAgent, bool pressed, bool down, bool released) {
    const std::shared_ptr<const Scenario> held = ed.doc.currentShared(); // an edit below may replace it
    const Scenario& sc = *held;
    g = sim::edit::snapToGrid(g, ed.snap);
    // What the tools place stays inside the bounds: a point just past the edge would make the
    // whole scene invalid (the run would then get no edit at all until it is fixed).
    if (ed.tool != Tool::Select && ed.tool != Tool::Measure) g = sim::edit::clampToRect(g, sc.bounds);
    ed.cursor = g, ed.cursorOnFloor = true;
    switch (ed.tool) {
    case Tool::Select:
        return false;
    case Tool::Move: {
        if (pressed) {
            // The nearest thing under the mouse: an agent first, then handles.
            const float r = pickRadius(sc);
            ed.pick = Pick::None;
            ed.dragging = false;
            float best = r;
            auto consider = [&](Pick kind, int index, Vec2 p) {
                if (dist(p, g) < best) best = dist(p, g), ed.pick = kind, ed.pickIndex = index;
            };
            for (int l = 0; l < int(sc.locations.size()); ++l) consider(Pick::Location, l, sc.locations[l].position);
            for (int o = 0; o < int(sc.obstacles.size()); ++o) consider(Pick::Obstacle, o, sc.obstacles[o].center);
            for (int o = 0; o < int(sc.objects.size()); ++o) consider(Pick::Object, o, sc.objects[o].position);
            if (hoveredAgent >= 0 && hoveredAgent < int(sc.agents.size())) ed.pick = Pick::None, ui.selected = hoveredAgent;
            ed.dragging = ed.pick != Pick::None || (hoveredAgent >= 0 && hoveredAgent < int(sc.agents.size()));
            if (!ed.dragging) ui.selected = -1;
            ed.dragKey += 2; // odd and new for every drag: one undo step each
            ed.dragKey |= 1;
            return ed.dragging;
        }
        if (ed.dragging && down) {
            const int k = ed.pickIndex;
            switch (ed.pick) {
            case Pick::Location:
                apply(ed, "move location", [&](Scenario& s) { if (k < int(s.locations.size())) s.locations[k].position = g; }, ed.dragKey);
                break;
            case Pick::Obstacle:
                apply(ed, "move obstacle", [&](Scenario& s) { if (k < int(s.obstacles.size())) s.obstacles[k].center = g; }, ed.dragKey);
                break;
            case Pick::Object:
                apply(ed, "move object", [&](Scenario& s) { if (k < int(s.objects.size())) s.objects[k].position = g; }, ed.dragKey);
                break;
            default:
                if (ui.selected >= 0 && ui.selected < int(sc.agents.size()))
                    apply(ed, "move " + agentLabel(sc, ui.selected),
                          [&](Scenario& s) { s.agents[ui.selected].position = g; }, ed.dragKey);
            }
            return true;
        }
        if (ed.dragging && released) {
            ed.dragging = false;
            ed.doc.endMerge();
            return true;
        }
        return ed.dragging;
    }
    case Tool::AddAgent:
        if (!pressed) return false;
        if (!sim::edit::freeSpot(sc, g, sc.bodyDefaults.radius)) {
            ui.message(1, "no agent placed: that spot is not free floor (inside the bounds, clear of walls and obstacles)");
            return true;
        }
        apply(ed, "add agent", [&](Scenario& s) {
            const sim::AgentDef* like = ui.selected >= 0 && ui.selected < int(s.agents.size()) ? &s.agents[ui.selected] : nullptr;
            const sim::AgentDef copy = like ? *like : sim::AgentDef{};
            ui.selected = sim::edit::addAgent(s, g, like ? &copy : nullptr);
        });
        return true;
    case Tool::AddLocation:
        if (!pressed) return false;
        apply(ed, "add location", [&](Scenario& s) { ed.pickIndex = sim::edit::addLocation(s, g); });
        ed.pick = Pick::Location;
        return true;
    case Tool::AddObstacle:
        if (!pressed) return false;
        apply(ed, "add obstacle", [&](Scenario& s) { ed.pickIndex = sim::edit::addObstacle(s, g); });
        ed.pick = Pick::Obstacle;
        return true;
    case Tool::AddObject: {
        if (!pressed) return false;
        Vec2 p = g;
        float facing = 0;
        const bool onWall = nearestWallPoint(sc, g, 1.0f, &p, &facing);
        apply(ed, onWall ? "hang object on wall" : "add object", [&](Scenario& s) {
            ed.pickIndex = sim::edit::addObject(s, p);
            s.objects[ed.pickIndex].facing = facing;
            if (!onWall) s.objects[ed.pickIndex].elevation = 0.5f;
        });
        ed.pick = Pick::Object;
        return true;
    }
    case Tool::DrawWall: {
        // ImGui's named keys: the platform backend maps them to its key codes (io.KeyMap in 1.86).
        const int enter = ImGui::GetKeyIndex(ImGuiKey_Enter), escape = ImGui::GetKeyIndex(ImGuiKey_Escape);
        const bool finish = (ImGui::IsMouseClicked(ImGuiMouseButton_Right) || ImGui::IsKeyPressed(enter)) &&
                            ed.wallDraft.size() >= 2;
        if (ImGui::IsKeyPressed(escape)) ed.wallDraft.clear();
        if (finish) {
            const std::vector<Vec2> points = ed.wallDraft;
            apply(ed, "draw wall", [&](Scenario& s) {
                sim::Wall w;
                w.points = points;
                s.walls.push_back(std::move(w));
                ed.pickIndex = int(s.walls.size()) - 1;
            });
            ed.pick = Pick::Wall;
            ed.wallDraft.clear();
            return true;
        }
        if (pressed) {
            // Refused at the click, with one message, rather than stored and flagged later.
            if (const std::string why = sim::edit::wallPointProblem(sc, ed.wallDraft, g); !why.empty())
                ui.message(1, "wall point not added: " + why);
            else
                ed.wallDraft.push_back(g);
        }
        return pressed || !ed.wallDraft.empty();
    }
    case Tool::Measure: {
        if (!pressed) return false;
        if (ed.measure.size() != 1) {
            ed.measure.assign(1, g);
            return true;
        }
        ed.measure.push_back(g);
        const Vec2 d = ed.measure[1] - ed.measure[0];
        char text[160];
        std::snprintf(text, sizeof text, "measured %.2f m from (%.2f, %.2f) to (%.2f, %.2f): dx %.2f m, dy %.2f m",
                      sim::length(d), ed.measure[0].x, ed.measure[0].y, ed.measure[1].x, ed.measure[1].y, d.x, d.y);
        ui.message(0, text);
        return true;
    }
    }
    return false;
}

void editorSync(EditorState& ed, sim::SimRunner& runner) {
    if (ed.reloadRun) {
        // A new or opened file: the run starts over on it (an opened file is valid, or it
        // would not have opened; a new scene is).
        if (auto valid = ed.doc.valid()) runner.load(valid);
        ed.reloadRun = false;
        ed.sentRevision = ed.doc.revision();
        return;
    }
    if (ed.doc.revision() == ed.sentRevision) return;
    auto valid = ed.doc.valid();
    if (!valid || !ed.live) return; // invalid: the run keeps the last valid version
    runner.edit(valid, ed.doc.canUndo() ? ed.doc.undoName() : std::string("edit"));
    ed.sentRevision = ed.doc.revision();
}

} // namespace crowd::ui

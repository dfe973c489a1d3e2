// The editor's Events window (DESIGN §10): the schedule of the document on a timeline and in a
// list, the selected event's fields, and "inject now", which fires an event into the running
// world as a command (SimRunner::inject); nothing here writes simulation data.
#include <algorithm>
#include <cinttypes>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include <imgui.h>
#include <imgui_stdlib.h>

#include "sim/world/runner.h"
#include "ui/editor.h"
#include "ui/editor_widgets.h"
#include "ui/panels.h"

namespace crowd::ui {

namespace {

using sim::EventType;
using sim::ScheduledEvent;
using widgets::mergeKey;
using widgets::PendingEdit;

// In EventType order, as the file names them.
constexpr const char* kKinds[] = {"environment", "object_state", "announcement", "location"};
constexpr ImU32 kKindColour[] = {IM_COL32(110, 160, 255, 255), IM_COL32(255, 170, 40, 255),
                                 IM_COL32(120, 220, 120, 255), IM_COL32(200, 130, 255, 255)};
const ImVec4 kWarn(1, 0.8f, 0.3f, 1);

int kindOf(const ScheduledEvent& e) { return int(e.type); }

std::string objectName(const sim::Scenario& sc, int o) {
    return o >= 0 && o < int(sc.objects.size()) ? sc.objects[size_t(o)].name : "(no object)";
}
std::string locationName(const sim::Scenario& sc, int l) {
    return l >= 0 && l < int(sc.locations.size()) ? sc.locations[size_t(l)].name : "(no location)";
}

std::string describe(const sim::Scenario& sc, const ScheduledEvent& e) {
    switch (e.type) {
    case EventType::Environment: return "environment: " + e.text;
    case EventType::ObjectState: return objectName(sc, e.object) + " -> " + e.text;
    case EventType::Announcement: {
        char r[32];
        std::snprintf(r, sizeof r, " (%.1f m)", double(e.radius));
        return "\"" + e.text + "\"" + r + (e.speaker >= 0 ? " by " + agentLabel(sc, e.speaker) : "");
    }
    case EventType::LocationState: return locationName(sc, e.location) + (e.open ? " opens" : " closes");
    }
    return {};
}

sim::Vec2 centre(const sim::Rect& r) { return {(r.min.x + r.max.x) / 2, (r.min.y + r.max.y) / 2}; }

// An event of kind `type` at `frame`, carrying `text` over, with what that kind needs to be
// valid in `sc` (an object or location to refer to, a position in bounds, a radius). None when
// the scene has nothing such an event could refer to; `why` then says so.
std::optional<ScheduledEvent> eventOfKind(const sim::Scenario& sc, EventType type, int64_t frame, std::string text,
                                          std::string* why) {
    ScheduledEvent e;
    e.frame = frame;
    e.type = type;
    e.text = std::move(text);
    switch (type) {
    case EventType::Environment:
        if (e.text.empty()) e.text = sc.environmentText;
        break;
    case EventType::ObjectState:
        if (sc.objects.empty()) {
            *why = "the scene has no objects (add one in Environment)";
            return std::nullopt;
        }
        e.object = 0;
        if (e.text.empty()) e.text = sc.objects[0].state;
        break;
    case EventType::Announcement:
        e.hasPosition = true;
        e.position = centre(sc.bounds);
        e.radius = 10;
        if (e.text.empty()) e.text = "Attention, please.";
        break;
    case EventType::LocationState:
        if (sc.locations.empty()) {
            *why = "the scene has no locations (add one in Environment)";
            return std::nullopt;
        }
        e.location = 0;
        e.open = false;
        break;
    }
    return e;
}

// Where `e` sits in `sc.events` after the document re-sorted them by frame: the one with the
// same frame, kind, text and references (floats may round on the way through the file form),
// the nearest to `hint` when several match.
int findEvent(const sim::Scenario& sc, const ScheduledEvent& e, int hint) {
    int best = -1;
    for (int i = 0; i < int(sc.events.size()); ++i) {
        const ScheduledEvent& x = sc.events[size_t(i)];
        if (x.frame == e.frame && x.type == e.type && x.text == e.text && x.object == e.object &&
            x.location == e.location && x.speaker == e.speaker && (best < 0 || std::abs(i - hint) < std::abs(best - hint)))
            best = i;
    }
    return best >= 0 ? best : std::min(hint, int(sc.events.size()) - 1);
}

// The edit the panel asks for this frame, and the event to keep selected after it.
struct EventEdit {
    PendingEdit pe;
    std::optional<ScheduledEvent> follow;

    // Event `index` becomes `next`; typing or dragging in one `field` is one undo step.
    void replace(int index, const ScheduledEvent& next, const std::string& what, std::string_view field) {
        pe.set(what, [index, next](sim::Scenario& s) {
            if (index >= 0 && index < int(s.events.size())) s.events[size_t(index)] = next;
        }, field.empty() ? 0 : mergeKey(field));
        follow = next;
    }
};

// `e` as the running world knows it: object, location and speaker re-resolved by name and id
// in the run's scenario (it differs from the document when live editing is off or the edit
// was refused). None, with `why` set, when the run has no such thing.
std::optional<ScheduledEvent> forRun(const sim::Scenario& doc, const sim::Scenario& run, ScheduledEvent e,
                                     std::string* why) {
    // A reference by name: the document's index becomes the run's index of the same name.
    auto byName = [&](int& index, int docCount, const std::string& name, int inRun, const char* what) {
        index = index >= 0 && index < docCount ? inRun : -1;
        if (index < 0) *why = std::string(what) + " \"" + name + "\" is not in the running scene";
        return index >= 0;
    };
    switch (e.type) {
    case EventType::Environment: break;
    case EventType::ObjectState: {
        const std::string name = objectName(doc, e.object);
        if (!byName(e.object, int(doc.objects.size()), name, run.findObject(name), "object")) return std::nullopt;
        break;
    }
    case EventType::Announcement:
        if (e.speaker >= 0) { // by id: names of agents need not be unique
            const int id = e.speaker < int(doc.agents.size()) ? doc.agents[size_t(e.speaker)].id : -1;
            e.speaker = id >= 0 ? run.findAgent(id) : -1;
            if (e.speaker < 0) {
                *why = "speaker #" + std::to_string(id) + " is not in the running scene";
                return std::nullopt;
            }
        }
        if (!(e.radius > 0)) {
            *why = "an announcement needs a radius > 0 m";
            return std::nullopt;
        }
        break;
    case EventType::LocationState: {
        const std::string name = locationName(doc, e.location);
        if (!byName(e.location, int(doc.locations.size()), name, run.findLocation(name), "location")) return std::nullopt;
        break;
    }
    }
    return e;
}

void inject(const ScheduledEvent& e, const sim::Scenario& doc, const sim::Snapshot& snap, sim::SimRunner& runner,
            UiState& ui) {
    std::string why;
    if (!snap.scenario) return;
    if (auto run = forRun(doc, *snap.scenario, e, &why)) {
        runner.inject(*run);
        ui.message(0, "injected at frame " + std::to_string(snap.frame) + ": " + std::string(kKinds[kindOf(e)]) + " " +
                          describe(*snap.scenario, *run));
    } else {
        ui.message(2, "not injected: " + why);
    }
}

// ---------------------------------------------------------------------------------------
// Timeline

// A marker drag in progress (main thread only). The strip's scale is frozen while it lasts:
// moving the last event would otherwise stretch the strip under the mouse.
struct MarkerDrag {
    bool active = false;
    int64_t frame0 = 0;  ///< The event's frame when the drag began.
    int64_t horizon = 0; ///< The strip's end frame when the drag began.
};
MarkerDrag gDrag;

// A tick step of 1, 2 or 5 x 10^k frames giving labels about `px` pixels apart.
int64_t tickStep(int64_t horizon, float width, float px) {
    const double raw = double(horizon) * px / std::max(width, 1.0f);
    double step = 1;
    while (step * 10 <= raw) step *= 10;
    for (double m : {1.0, 2.0, 5.0, 10.0})
        if (step * m >= raw) return int64_t(step * m);
    return int64_t(step * 10);
}

void timeline(EditorState& ed, const sim::Scenario& sc, const sim::Snapshot& snap, EventEdit& edit) {
    int64_t last = snap.frame;
    for (const ScheduledEvent& e : sc.events) last = std::max(last, e.frame);
    const int64_t horizon = gDrag.active ? gDrag.horizon : last + std::max<int64_t>(200, last / 10);
    const float fs = ImGui::GetFontSize();
    const float w = std::max(ImGui::GetContentRegionAvail().x, 100.0f), h = fs * 3;
    const ImVec2 p0 = ImGui::GetCursorScreenPos(), p1(p0.x + w, p0.y + h);
    auto xOf = [&](int64_t f) { return p0.x + w * float(double(f) / double(horizon)); };
    const float markerY = p0.y + fs * 1.4f, half = fs * 0.45f;

    ImGui::InvisibleButton("timeline", ImVec2(w, h));
    const bool hovered = ImGui::IsItemHovered();
    const ImVec2 mouse = ImGui::GetMousePos();
    // The marker under the mouse: the selected one first (it is drawn on top), else the nearest.
    auto markerAt = [&](float x) {
        int best = -1;
        float bestD = half + 2;
        for (int i = 0; i < int(sc.events.size()); ++i) {
            const float d = std::abs(xOf(sc.events[size_t(i)].frame) - x) - (i == ed.eventIndex ? 2.0f : 0.0f);
            if (d < bestD) bestD = d, best = i;
        }
        return best;
    };
    const int hover = hovered ? markerAt(mouse.x) : -1;
    if (ImGui::IsItemActivated()) {
        const int hit = markerAt(mouse.x);
        gDrag.active = hit >= 0;
        if (hit >= 0) {
            ed.eventIndex = hit;
            gDrag.frame0 = sc.events[size_t(hit)].frame;
            gDrag.horizon = horizon;
        }
    }
    if (gDrag.active && ImGui::IsItemActive() && ed.eventIndex >= 0 && ed.eventIndex < int(sc.events.size())) {
        const float dx = ImGui::GetMouseDragDelta(0).x;
        const int64_t f = std::max<int64_t>(0, gDrag.frame0 + std::llround(double(dx) * double(horizon) / double(w)));
        ScheduledEvent next = sc.events[size_t(ed.eventIndex)];
        if (next.frame != f) {
            next.frame = f;
            edit.replace(ed.eventIndex, next, "move event to frame " + std::to_string(f), "timeline drag");
        }
    }
    if (ImGui::IsItemDeactivated() && gDrag.active) {
        gDrag.active = false;
        edit.pe.endMerge = true; // the drag was one step
    }

    ImDrawList* dl = ImGui::GetWindowDrawList();
    dl->AddRectFilled(p0, p1, IM_COL32(36, 36, 44, 255));
    const int64_t step = tickStep(horizon, w, fs * 6);
    const float fps = float(std::max(sc.params.fps, 1));
    for (int64_t f = 0; f <= horizon; f += step) {
        dl->AddLine(ImVec2(xOf(f), p1.y - fs * 0.5f), ImVec2(xOf(f), p1.y), IM_COL32(120, 120, 140, 255));
        char label[48];
        std::snprintf(label, sizeof label, "%" PRId64 " (%.0f s)", f, double(f) / double(fps));
        dl->AddText(ImVec2(xOf(f) + 2, p1.y - fs * 1.1f), IM_COL32(140, 140, 155, 255), label);
    }
    const float now = xOf(snap.frame);
    dl->AddLine(ImVec2(now, p0.y), ImVec2(now, p1.y), IM_COL32(255, 80, 80, 255), 2);
    auto marker = [&](int i) {
        const ScheduledEvent& e = sc.events[size_t(i)];
        const float x = xOf(e.frame);
        ImU32 col = kKindColour[kindOf(e)];
        if (e.frame < snap.frame) col = (col & 0x00FFFFFF) | 0x80000000u; // past: half transparent
        const float s = i == ed.eventIndex ? half * 1.4f : half;
        dl->AddLine(ImVec2(x, p0.y + 2), ImVec2(x, markerY + s), col);
        dl->AddQuadFilled(ImVec2(x, markerY - s), ImVec2(x + s, markerY), ImVec2(x, markerY + s), ImVec2(x - s, markerY), col);
        if (i == ed.eventIndex || i == hover)
            dl->AddQuad(ImVec2(x, markerY - s), ImVec2(x + s, markerY), ImVec2(x, markerY + s), ImVec2(x - s, markerY),
                        IM_COL32(255, 255, 255, 255), 1.5f);
    };
    for (int i = 0; i < int(sc.events.size()); ++i)
        if (i != ed.eventIndex) marker(i);
    if (ed.eventIndex >= 0 && ed.eventIndex < int(sc.events.size())) marker(ed.eventIndex);

    // Markers are drawn, not widgets; a UI script finds them by these rectangles and clicks the
    // strip there.
    if (ed.items.recording) {
        for (int i = 0; i < int(sc.events.size()); ++i) {
            ImGui::SetCursorScreenPos(ImVec2(xOf(sc.events[size_t(i)].frame) - half, markerY - half));
            ImGui::Dummy(ImVec2(2 * half, 2 * half));
            ed.items.note("events/marker " + std::to_string(i));
        }
        ImGui::SetCursorScreenPos(ImVec2(p0.x, p1.y + ImGui::GetStyle().ItemSpacing.y));
    }
    if (hover >= 0 && !gDrag.active) {
        const ScheduledEvent& e = sc.events[size_t(hover)];
        ImGui::SetTooltip("frame %" PRId64 " (%.1f s): %s\n%s%s", e.frame, double(e.frame) / double(fps), kKinds[kindOf(e)],
                          describe(sc, e).c_str(), e.frame < snap.frame ? "\nalready past in this run" : "");
    } else if (gDrag.active && ed.eventIndex >= 0) {
        ImGui::SetTooltip("frame %" PRId64, edit.follow ? edit.follow->frame : sc.events[size_t(ed.eventIndex)].frame);
    }
}

// ---------------------------------------------------------------------------------------
// Fields

bool vec2Field(const char* label, sim::Vec2* v, const sim::Rect& bounds) {
    float xy[2] = {v->x, v->y};
    const bool changed = ImGui::DragFloat2(label, xy, 0.05f, std::min(bounds.min.x, bounds.min.y),
                                           std::max(bounds.max.x, bounds.max.y), "%.2f");
    v->x = std::clamp(xy[0], bounds.min.x, bounds.max.x);
    v->y = std::clamp(xy[1], bounds.min.y, bounds.max.y);
    return changed;
}

// The fields of event `e`'s kind. Each change goes through `set`, which decides where it lands
// (the document, or the draft); `at` is the event's JSON pointer for its validation errors
// ("/draft" for the draft, under which the document has none).
void kindFields(const EditorState& ed, const sim::Scenario& sc, const ScheduledEvent& e, const std::string& at,
                PendingEdit& pe, const std::function<void(const ScheduledEvent&, const char* what)>& set) {
    ScheduledEvent n = e;
    auto text = [&](const char* label, const char* field) {
        widgets::textField(ed, pe, label, e.text, at + "/" + field, [&](const std::string& v) {
            ScheduledEvent x = e;
            x.text = v;
            set(x, label);
        });
    };
    auto held = [&](bool changed, const char* what, const char* field) {
        if (changed) set(n, what);
        if (ImGui::IsItemDeactivated()) pe.endMerge = true;
        fieldErrors(ed, at + "/" + field);
    };
    switch (e.type) {
    case EventType::Environment: text("text", "text"); break;
    case EventType::ObjectState: {
        held(widgets::indexCombo("object", &n.object, int(sc.objects.size()),
                                 [&](int o) { return sc.objects[size_t(o)].name; }),
             "object", "object");
        text("new state", "state");
        const sim::SceneObject* obj = e.object >= 0 && e.object < int(sc.objects.size()) ? &sc.objects[size_t(e.object)] : nullptr;
        // Switching an optional field on starts it from the object's current value.
        if (ImGui::Checkbox("moves it", &n.hasPosition) && obj && n.hasPosition) n.position = obj->position;
        held(ImGui::IsItemEdited(), "moves", "position");
        if (n.hasPosition) held(vec2Field("new position [m]", &n.position, sc.bounds), "position", "position");
        if (ImGui::Checkbox("changes elevation", &n.hasElevation) && obj && n.hasElevation) n.elevation = obj->elevation;
        held(ImGui::IsItemEdited(), "elevation", "elevation");
        if (n.hasElevation)
            held(ImGui::DragFloat("new elevation [m]", &n.elevation, 0.02f, 0, 20, "%.2f"), "elevation", "elevation");
        if (ImGui::Checkbox("changes tilt", &n.hasTilt) && obj && n.hasTilt) n.tilt = obj->tilt;
        held(ImGui::IsItemEdited(), "tilt", "tilt");
        if (n.hasTilt)
            held(ImGui::SliderFloat("new tilt [degrees]", &n.tilt, 0, 180, "%.0f"), "tilt", "tilt");
        if (ImGui::IsItemHovered()) ImGui::SetTooltip("0 upright, 90 face up on the floor, 180 face down");
        widgets::textField(ed, pe, "new description", e.description, at + "/description", [&](const std::string& v) {
            ScheduledEvent x = e;
            x.description = v;
            set(x, "description");
        });
        if (ImGui::IsItemHovered()) ImGui::SetTooltip("empty keeps the object's description");
        break;
    }
    case EventType::Announcement:
        text("text", "text");
        held(vec2Field("heard from [m]", &n.position, sc.bounds), "position", "position");
        held(ImGui::DragFloat("radius [m]", &n.radius, 0.1f, 0.1f, 1000, "%.1f", ImGuiSliderFlags_AlwaysClamp), "radius",
             "radius");
        held(widgets::indexCombo("speaker", &n.speaker, int(sc.agents.size()), [&](int a) { return agentLabel(sc, a); },
                                 "(nobody)"),
             "speaker", "speaker");
        break;
    case EventType::LocationState:
        held(widgets::indexCombo("location", &n.location, int(sc.locations.size()),
                                 [&](int l) { return sc.locations[size_t(l)].name; }),
             "location", "location");
        {
            int o = n.open ? 1 : 0;
            bool changed = ImGui::RadioButton("opens", &o, 1);
            ImGui::SameLine();
            changed |= ImGui::RadioButton("closes", &o, 0);
            n.open = o == 1;
            held(changed, "open", "open");
        }
        break;
    }
}

// The draft refers to the document by index; an edit may have removed what it named.
void keepDraftValid(EditorState& ed, const sim::Scenario& sc) {
    ScheduledEvent& d = ed.draft;
    if (d.speaker >= int(sc.agents.size())) d.speaker = -1;
    const bool dangling = (d.type == EventType::ObjectState && (d.object < 0 || d.object >= int(sc.objects.size()))) ||
                          (d.type == EventType::LocationState && (d.location < 0 || d.location >= int(sc.locations.size()))) ||
                          (d.type == EventType::Announcement && !(d.radius > 0));
    if (!dangling) return;
    std::string why;
    std::optional<ScheduledEvent> n = eventOfKind(sc, d.type, d.frame, d.text, &why);
    d = n ? *n : *eventOfKind(sc, EventType::Environment, d.frame, d.text, &why);
}

// The scheduled events in frame order (the document keeps them so once valid; while it is
// invalid an edited frame may be out of order).
std::vector<int> byFrame(const sim::Scenario& sc) {
    std::vector<int> order(sc.events.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = int(i);
    std::stable_sort(order.begin(), order.end(),
                     [&](int a, int b) { return sc.events[size_t(a)].frame < sc.events[size_t(b)].frame; });
    return order;
}

void eventList(EditorState& ed, const sim::Scenario& sc, const sim::Snapshot& snap) {
    const float fs = ImGui::GetFontSize();
    const ImGuiTableFlags flags = ImGuiTableFlags_RowBg | ImGuiTableFlags_BordersInnerV | ImGuiTableFlags_ScrollY |
                                  ImGuiTableFlags_Resizable;
    if (!ImGui::BeginTable("event list", 4, flags, ImVec2(0, fs * 9))) return;
    ImGui::TableSetupScrollFreeze(0, 1);
    ImGui::TableSetupColumn("frame", ImGuiTableColumnFlags_WidthFixed, fs * 5);
    ImGui::TableSetupColumn("t [s]", ImGuiTableColumnFlags_WidthFixed, fs * 4);
    ImGui::TableSetupColumn("kind", ImGuiTableColumnFlags_WidthFixed, fs * 7);
    ImGui::TableSetupColumn("what");
    ImGui::TableHeadersRow();
    const std::vector<int> order = byFrame(sc);
    const double fps = double(std::max(sc.params.fps, 1));
    ImGuiListClipper clipper;
    clipper.Begin(int(order.size()));
    while (clipper.Step())
        for (int k = clipper.DisplayStart; k < clipper.DisplayEnd; ++k) {
            const int i = order[size_t(k)];
            const ScheduledEvent& e = sc.events[size_t(i)];
            const bool past = e.frame < snap.frame;
            ImGui::TableNextRow();
            ImGui::TableNextColumn();
            if (past) ImGui::PushStyleColor(ImGuiCol_Text, ImGui::GetStyleColorVec4(ImGuiCol_TextDisabled));
            ImGui::PushID(i);
            if (ImGui::Selectable(std::to_string(e.frame).c_str(), i == ed.eventIndex, ImGuiSelectableFlags_SpanAllColumns))
                ed.eventIndex = i;
            ImGui::PopID();
            ImGui::TableNextColumn();
            ImGui::Text("%.1f", double(e.frame) / fps);
            ImGui::TableNextColumn();
            ImGui::TextColored(ImGui::ColorConvertU32ToFloat4(kKindColour[kindOf(e)]), "%s", kKinds[kindOf(e)]);
            ImGui::TableNextColumn();
            ImGui::Text("%s%s", describe(sc, e).c_str(), past ? "   (past: will not fire in this run)" : "");
            if (past) ImGui::PopStyleColor();
        }
    if (order.empty()) {
        ImGui::TableNextRow();
        ImGui::TableNextColumn();
        ImGui::TextDisabled("none yet");
    }
    ImGui::EndTable();
}

} // namespace

void eventsPanel(EditorState& ed, const sim::Snapshot& snap, sim::SimRunner& runner, UiState& ui, bool* open) {
    if (!ImGui::Begin("Events", open, ui.panelWindowFlags)) {
        ImGui::End();
        return;
    }
    const sim::Scenario& sc = ed.doc.current();
    const int ne = int(sc.events.size());
    if (ed.eventIndex >= ne) ed.eventIndex = ne - 1; // an undo may have taken it away
    keepDraftValid(ed, sc);
    const float fs = ImGui::GetFontSize();
    const double fps = double(std::max(sc.params.fps, 1));
    EventEdit edit;
    bool deleted = false;

    ImGui::Text("run at frame %" PRId64 " (%.1f s)   %d scheduled events", snap.frame, snap.time, ne);
    if (snap.scenario && snap.scenario != ed.doc.valid()) {
        ImGui::SameLine();
        ImGui::TextColored(kWarn, "(the run has another version of the scene: inject looks names up in the run's)");
    }
    timeline(ed, sc, snap, edit);

    const bool haveSel = ed.eventIndex >= 0 && ed.eventIndex < ne;
    if (ImGui::Button(haveSel ? "Inject now: the selected event" : "Inject now: the draft"))
        inject(haveSel ? sc.events[size_t(ed.eventIndex)] : ed.draft, sc, snap, runner, ui);
    ed.items.note("events/inject");
    if (ImGui::IsItemHovered())
        ImGui::SetTooltip("fires it in the running simulation at once, whatever its frame;\nthe schedule is not changed");

    eventList(ed, sc, snap);

    if (haveSel) {
        const int idx = ed.eventIndex;
        const ScheduledEvent& e = sc.events[size_t(idx)];
        const std::string at = "/events/" + std::to_string(idx);
        ImGui::Separator();
        ImGui::Text("event %d", idx);
        ImGui::SameLine();
        if (ImGui::SmallButton("delete")) {
            edit.pe.set("delete event at frame " + std::to_string(e.frame),
                        [idx](sim::Scenario& s) { s.events.erase(s.events.begin() + idx); });
            deleted = true;
        }
        ed.items.note("events/delete");
        ImGui::SameLine();
        if (ImGui::SmallButton("deselect")) ed.eventIndex = -1;
        if (e.frame < snap.frame)
            ImGui::TextColored(kWarn, "Frame %" PRId64 " is already past (the run is at %" PRId64
                                      "): it will not fire in this run. Use Inject now.",
                               e.frame, snap.frame);
        int64_t frame = e.frame;
        const int64_t small = 1, big = int64_t(fps);
        ImGui::SetNextItemWidth(fs * 10);
        if (ImGui::InputScalar("frame", ImGuiDataType_S64, &frame, &small, &big)) {
            ScheduledEvent n = e;
            n.frame = frame;
            edit.replace(idx, n, "event frame", "event frame");
        }
        if (ImGui::IsItemDeactivated()) edit.pe.endMerge = true;
        ImGui::SameLine();
        ImGui::TextDisabled("= %.2f s", double(frame) / fps);
        fieldErrors(ed, at + "/frame");
        int kind = kindOf(e);
        ImGui::SetNextItemWidth(fs * 10);
        if (ImGui::Combo("kind", &kind, kKinds, 4) && kind != kindOf(e)) {
            std::string why;
            if (auto n = eventOfKind(sc, EventType(kind), e.frame, e.text, &why))
                edit.replace(idx, *n, std::string("event kind ") + kKinds[kind], "");
            else
                ui.message(2, std::string("cannot make it ") + kKinds[kind] + ": " + why);
        }
        fieldErrors(ed, at + "/kind");
        kindFields(ed, sc, e, at, edit.pe, [&](const ScheduledEvent& n, const char* what) {
            edit.replace(idx, n, std::string("event ") + what, std::string("event ") + what);
        });
    }

    // Compose: a one-off event for Inject now (with nothing selected), or for the schedule.
    ImGui::Separator();
    ImGui::TextDisabled("Compose: a one-off event to inject (deselect to inject it), or to add to the schedule");
    int kind = kindOf(ed.draft);
    ImGui::SetNextItemWidth(fs * 10);
    if (ImGui::Combo("draft kind", &kind, kKinds, 4) && kind != kindOf(ed.draft)) {
        std::string why;
        if (auto n = eventOfKind(sc, EventType(kind), ed.draft.frame, ed.draft.text, &why)) ed.draft = *n;
        else ui.message(2, std::string("cannot compose ") + kKinds[kind] + ": " + why);
    }
    ImGui::PushID("draft");
    kindFields(ed, sc, ed.draft, "/draft", edit.pe, [&](const ScheduledEvent& n, const char*) { ed.draft = n; });
    ImGui::PopID();
    const int64_t addAt = snap.frame + 100;
    if (ImGui::Button(("Add to schedule at frame " + std::to_string(addAt)).c_str())) {
        ScheduledEvent n = ed.draft;
        n.frame = addAt;
        edit.pe.set(std::string("add ") + kKinds[kindOf(n)] + " event", [n](sim::Scenario& s) { s.events.push_back(n); });
        edit.follow = n;
    }
    ed.items.note("events/add");
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("100 frames after the run's current frame (%.1f s)", 100 / fps);

    const int before = ed.eventIndex;
    if (edit.pe.commit(ed.doc)) {
        if (deleted) ed.eventIndex = std::min(before, int(ed.doc.current().events.size()) - 1);
        else if (edit.follow) ed.eventIndex = findEvent(ed.doc.current(), *edit.follow, before < 0 ? 0 : before);
    }
    ImGui::End();
}

} // namespace crowd::ui

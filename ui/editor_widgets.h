// Small widgets the scenario-editor panels share (friendships, facts, events): a combo over
// indices, the agent filter, merge keys for one-step edits. Main thread only (ImGui calls).
#pragma once

#include <cctype>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>

#include <imgui.h>
#include <imgui_stdlib.h>

#include "sim/scenario/scenario.h"
#include "ui/editor.h"

namespace crowd::ui::widgets {

/// A merge key for ScenarioDocument::apply naming one field, so that a slider drag or a run
/// of keystrokes in it is one undo step. Keyed by field, not by index: an event that moves in
/// the frame-sorted list while it is edited keeps one step. Never 0 (0 means "no merge").
inline uint64_t mergeKey(std::string_view field) {
    uint64_t h = 1469598103934665603ull; // FNV-1a
    for (char c : field) h = (h ^ uint8_t(c)) * 1099511628211ull;
    return h | 1;
}

/// Whether agent `a` matches the filter text: a case-insensitive part of its name or role, or
/// of its id (with or without a leading '#'). An empty filter matches everyone.
inline bool agentMatches(const sim::AgentDef& a, const char* filter) {
    std::string_view f(filter);
    while (!f.empty() && f.front() == ' ') f.remove_prefix(1);
    while (!f.empty() && f.back() == ' ') f.remove_suffix(1);
    if (f.empty()) return true;
    auto contains = [](std::string_view hay, std::string_view needle) {
        for (size_t i = 0; i + needle.size() <= hay.size(); ++i) {
            size_t k = 0;
            while (k < needle.size() && std::tolower(uint8_t(hay[i + k])) == std::tolower(uint8_t(needle[k]))) ++k;
            if (k == needle.size()) return true;
        }
        return false;
    };
    const std::string id = std::to_string(a.id);
    std::string_view idNeedle = f;
    if (idNeedle.front() == '#') idNeedle.remove_prefix(1);
    return contains(a.name, f) || contains(a.role, f) || (!idNeedle.empty() && contains(id, idNeedle));
}

/// A combo choosing an index in 0..count-1 (or -1 when `none` names that choice). Returns true
/// when the user picked another one.
inline bool indexCombo(const char* label, int* index, int count, const std::function<std::string(int)>& name,
                       const char* none = nullptr) {
    const bool valid = *index >= 0 && *index < count;
    const std::string shown = valid ? name(*index) : std::string(none ? none : "(pick one)");
    bool changed = false;
    if (ImGui::BeginCombo(label, shown.c_str())) {
        if (none && ImGui::Selectable(none, !valid)) {
            changed = *index != -1;
            *index = -1;
        }
        ImGuiListClipper clipper; // scenes may have hundreds of agents
        clipper.Begin(count);
        while (clipper.Step())
            for (int i = clipper.DisplayStart; i < clipper.DisplayEnd; ++i) {
                ImGui::PushID(i);
                if (ImGui::Selectable(name(i).c_str(), i == *index)) {
                    changed = i != *index;
                    *index = i;
                }
                ImGui::PopID();
            }
        ImGui::EndCombo();
    }
    return changed;
}

/// One edit a panel asks for while it draws, applied after it drew: the scenario it draws from
/// is a reference into the document's history, which an apply may free (a merged step replaces
/// the version it started from).
struct PendingEdit {
    std::string what;
    std::function<void(sim::Scenario&)> change;
    uint64_t merge = 0;
    bool endMerge = false; ///< A held field was let go: the next edit starts a new undo step.

    void set(std::string name, std::function<void(sim::Scenario&)> edit, uint64_t key = 0) {
        what = std::move(name);
        change = std::move(edit);
        merge = key;
    }
    /// Applies the edit (if any); true when it changed the document.
    bool commit(sim::ScenarioDocument& doc) {
        const bool changed = change && doc.apply(what, change, merge);
        change = nullptr;
        // After the apply: the keystroke that ends a field still belongs to its step.
        if (endMerge) doc.endMerge();
        endMerge = false;
        return changed;
    }
};

/// An InputText over `value` that hands every keystroke to `changed` (callers merge them by
/// field, so typing is one undo step); leaving the field ends the step. The validation errors
/// at `pointer` follow it.
inline void textField(const EditorState& ed, PendingEdit& pe, const char* label, const std::string& value,
                      const std::string& pointer, const std::function<void(const std::string&)>& changed) {
    std::string v = value;
    if (ImGui::InputText(label, &v)) changed(v);
    if (ImGui::IsItemDeactivated()) pe.endMerge = true;
    fieldErrors(ed, pointer);
}

} // namespace crowd::ui::widgets

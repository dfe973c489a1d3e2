#include "ui/panels.h"
#include "ui/editor.h"

#include <algorithm>
#include <cinttypes>
#include <functional>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <unordered_map>

#include <imgui.h>
#include <imgui_internal.h> // the window list, for opaqueWindowRects
#include <imgui_stdlib.h>

#include "sim/world/runner.h"

namespace crowd::ui {

std::string steeringTooltip(const sim::SteeringLimit& l) {
    std::string t = std::string(l.symbol) + ": " + l.meaning;
    if (*l.unit) t += std::string(" [") + l.unit + "]";
    char range[64];
    std::snprintf(range, sizeof range, ", %g..%g", l.lo, l.hi);
    return t + range;
}

namespace {

int indexOfId(const sim::Scenario& sc, int id) {
    for (size_t i = 0; i < sc.agents.size(); ++i)
        if (sc.agents[i].id == id) return int(i);
    return -1;
}

const char* locationName(const sim::Scenario& sc, int l) {
    return l >= 0 && l < int(sc.locations.size()) ? sc.locations[l].name.c_str() : "(none)";
}

} // namespace

std::string agentLabel(const sim::Scenario& sc, int agent) {
    if (agent < 0 || agent >= int(sc.agents.size())) return "(none)";
    const sim::AgentDef& a = sc.agents[agent];
    // append() rather than a chain of operator+: GCC 12 warns falsely (-Wrestrict) on the latter.
    std::string label = "#";
    label.append(std::to_string(a.id));
    if (!a.name.empty()) label.append(" ").append(a.name);
    return label;
}

namespace {

std::string lower(std::string t) {
    for (char& c : t) c = char(std::tolower(static_cast<unsigned char>(c)));
    return t;
}

/// The query's words, lower-cased.
std::vector<std::string> words(const std::string& query) {
    std::vector<std::string> out;
    std::string w;
    for (char c : lower(query) + " ") {
        if (std::isspace(static_cast<unsigned char>(c))) {
            if (!w.empty()) out.push_back(w), w.clear();
        } else {
            w += c;
        }
    }
    return out;
}

bool allIn(const std::vector<std::string>& ws, const std::string& haystack) {
    for (const std::string& w : ws)
        if (haystack.find(w) == std::string::npos) return false;
    return true;
}

} // namespace

bool agentMatches(const sim::Scenario& sc, int agent, const std::string& query) {
    if (agent < 0 || agent >= int(sc.agents.size())) return false;
    const sim::AgentDef& a = sc.agents[size_t(agent)];
    std::string hay = agentLabel(sc, agent);
    hay.append(" ").append(a.role).append(" ").append(sim::kMbtiTypes[size_t(a.mbti) % 16]);
    return allIn(words(query), lower(hay));
}

bool dialogMatches(const sim::Scenario& sc, const DialogEntry& d, const std::string& query) {
    const std::vector<std::string> ws = words(query);
    if (ws.empty()) return true;
    std::string hay;
    for (int a : d.agents) hay.append(agentLabel(sc, a)).append("\n");
    for (const auto& [speaker, text] : d.lines) hay.append(text).append("\n");
    for (const std::string& f : d.factsTold) hay.append(f).append("\n");
    return allIn(ws, lower(hay));
}

namespace {

/// A combo of agents with a search field at its top (focused when it opens): typing
/// narrows the list (agentMatches). `everyone`: a first entry meaning all. Returns the
/// agent picked, -1 for "everyone", -2 when nothing was picked this frame. `allowed`
/// leaves agents out (null: none).
int agentCombo(const char* label, const std::string& preview, const sim::Scenario& sc, int current, bool everyone,
               const std::function<bool(int)>& allowed = nullptr) {
    static std::unordered_map<ImGuiID, std::string> queries; // each picker's search text
    int picked = -2;
    if (ImGui::BeginCombo(label, preview.c_str(), ImGuiComboFlags_HeightLarge)) {
        std::string& q = queries[ImGui::GetID(label)];
        if (ImGui::IsWindowAppearing()) q.clear(), ImGui::SetKeyboardFocusHere();
        ImGui::SetNextItemWidth(-1);
        ImGui::InputTextWithHint("##search", "search: name, id, role or MBTI", &q);
        if (everyone && q.empty() && ImGui::Selectable("everyone", current < 0)) picked = -1;
        int shown = 0;
        for (int i = 0; i < int(sc.agents.size()); ++i) {
            if ((allowed && !allowed(i)) || !agentMatches(sc, i, q)) continue;
            ++shown;
            if (ImGui::Selectable(agentLabel(sc, i).c_str(), i == current)) picked = i;
        }
        if (!shown) ImGui::TextDisabled("no agent matches");
        ImGui::EndCombo();
    }
    return picked;
}

/// An agent's parameter set by hand, as the intervention the run records.
sim::Intervention byHand(sim::Intervention::Kind kind, const char* what, const sim::Scenario& sc, int agent) {
    sim::Intervention set;
    set.kind = kind;
    set.what = what + agentLabel(sc, agent);
    set.agent = agent;
    return set;
}

} // namespace

void UiState::message(int level, std::string text) {
    messages.emplace_back(level, std::move(text));
    while (messages.size() > 200) messages.pop_front();
}

namespace {

// Old agent index -> new one (-1: gone), through the agents' ids.
std::vector<int> agentsThrough(const sim::Scenario& old, const sim::Scenario& now) {
    std::unordered_map<int, int> index;
    for (size_t i = 0; i < now.agents.size(); ++i) index.emplace(now.agents[i].id, int(i));
    std::vector<int> to(old.agents.size(), -1);
    for (size_t i = 0; i < old.agents.size(); ++i)
        if (auto it = index.find(old.agents[i].id); it != index.end()) to[i] = it->second;
    return to;
}

int through(const std::vector<int>& to, int i) { return i >= 0 && i < int(to.size()) ? to[size_t(i)] : -1; }

} // namespace

void followEdits(const sim::Snapshot& snap, UiState& ui) {
    const std::shared_ptr<const sim::Scenario> old = std::move(ui.seenScenario);
    const bool sameRun = ui.seenGeneration == snap.status.generation;
    ui.seenScenario = snap.scenario;
    ui.seenGeneration = snap.status.generation;
    if (!old || old == snap.scenario || !sameRun) return; // another world: selections check its generation
    const std::vector<int> to = agentsThrough(*old, *snap.scenario);
    const int n = int(snap.scenario->agents.size());
    auto follow = [&](int& i) {
        // An index past the old list's end was made against the editor's newer document (an
        // agent it just added): it stays if the run has it now.
        if (i >= int(to.size())) i = i < n ? i : -1;
        else if (i >= 0) i = to[size_t(i)];
    };
    follow(ui.selected);
    follow(ui.hovered);
    follow(ui.focusGroupAgent);
    follow(ui.conversationFilter);
}

void LogIndex::update(const sim::Snapshot& snap) {
    if (generation != snap.status.generation) {
        *this = LogIndex{};
        generation = snap.status.generation;
    }
    if (scenario && scenario != snap.scenario) {
        // An edit renumbered the agents: the entries read so far follow them by id.
        const std::vector<int> to = agentsThrough(*scenario, *snap.scenario);
        for (DialogEntry& d : dialogs) {
            for (int& a : d.agents) a = through(to, a);
            for (auto& line : d.lines) line.first = through(to, line.first);
        }
        for (DecisionEntry& d : decisions) d.agent = through(to, d.agent);
    }
    scenario = snap.scenario;
    const sim::Scenario& sc = *snap.scenario;
    const sim::LogBook& book = *snap.log;
    for (; parsed < book.size(); ++parsed) {
        const sim::WorldEvent& e = book.at(parsed);
        if (const auto* t = std::get_if<sim::DialogEvent>(&e); t && t->talk) {
            DialogEntry d;
            d.frame = t->frame;
            for (int id : t->agents) d.agents.push_back(indexOfId(sc, id));
            for (const auto& [speaker, text] : t->lines) d.lines.emplace_back(indexOfId(sc, speaker), text);
            for (const sim::FactTold& f : t->factsTold)
                d.factsTold.push_back(f.fact + ": #" + std::to_string(f.from) + " -> #" + std::to_string(f.to));
            d.reasoning = t->reasoning;
            dialogs.push_back(std::move(d));
        } else if (const auto* m = std::get_if<sim::DecisionEvent>(&e)) {
            decisions.push_back({indexOfId(sc, m->agent), *m});
        } else if (const auto* f = std::get_if<sim::ScenarioEventFired>(&e)) {
            std::string text;
            switch (f->kind) {
            case sim::ScenarioEventFired::Environment: text = "environment " + f->text; break;
            case sim::ScenarioEventFired::ObjectState: text = "object_state " + f->object + " " + f->state; break;
            case sim::ScenarioEventFired::Announcement: text = "announcement " + f->text; break;
            case sim::ScenarioEventFired::Location: text = "location " + f->location; break;
            }
            events.emplace_back(f->frame, text);
        } else if (const auto* mf = std::get_if<sim::MindFailure>(&e)) {
            failures.emplace_back(mf->frame, "mind_failure: " + mf->error);
        } else if (const auto* vf = std::get_if<sim::ViewFailure>(&e)) {
            failures.emplace_back(vf->frame, "view_failure: " + vf->error);
        }
    }
}

void runControls(const sim::Snapshot& snap, sim::SimRunner& runner, UiState& ui, ItemRects& items, bool* open) {
    if (!ImGui::Begin("Run", open, ui.panelWindowFlags)) {
        ImGui::End();
        return;
    }
    const sim::RunStatus& st = snap.status;
    if (st.playing) {
        if (ImGui::Button("Pause")) runner.pause();
    } else if (ImGui::Button("Play")) {
        runner.play();
    }
    items.note("run/play");
    ImGui::SameLine();
    if (ImGui::Button("Step")) runner.stepFrames(1);
    ImGui::SameLine();
    if (ImGui::Button("To next tick")) runner.stepToNextTick();
    ImGui::SameLine();
    if (ImGui::Button("Reset")) runner.reset();

    // Speed: 0.1x .. 10x on a log scale, or as fast as possible.
    bool fastest = st.speed == 0;
    if (ImGui::Checkbox("as fast as possible", &fastest)) runner.setSpeed(fastest ? 0 : 1);
    if (!fastest) {
        float speed = float(st.speed);
        if (ImGui::SliderFloat("speed", &speed, 0.1f, 10.0f, "%.1fx", ImGuiSliderFlags_Logarithmic))
            runner.setSpeed(speed);
    }
    static int64_t seedEdit = -1;
    if (seedEdit < 0) seedEdit = int64_t(st.seed);
    ImGui::SetNextItemWidth(120);
    ImGui::InputScalar("seed", ImGuiDataType_S64, &seedEdit);
    ImGui::SameLine();
    if (ImGui::Button("Reset with seed") && seedEdit > 0) runner.reset(uint64_t(seedEdit));

    const char* brains[] = {"rule", "none", "llm", "replay"};
    int brain = 1;
    for (int i = 0; i < 4; ++i)
        if (st.brain.rfind(brains[i], 0) == 0) brain = i;
    ImGui::SetNextItemWidth(120);
    if (ImGui::Combo("brain", &brain, brains, 4)) {
        ui.replayPicking = brain == 3;
        if (brain != 3) ui.brainRequest = brains[brain];
    }
    if (ui.replayPicking) {
        ImGui::SetNextItemWidth(260);
        ImGui::InputTextWithHint("##replaydir", "run folder with llm.jsonl", &ui.replayDir);
        ImGui::SameLine();
        if (ImGui::Button("Replay")) ui.brainRequest = "replay", ui.replayPicking = false;
    }
    ImGui::SameLine();
    int schedule = st.schedule == sim::Schedule::Realtime ? 1 : 0;
    const char* schedules[] = {"lockstep", "realtime"};
    ImGui::SetNextItemWidth(120);
    if (ImGui::Combo("schedule", &schedule, schedules, 2))
        runner.setSchedule(schedule ? sim::Schedule::Realtime : sim::Schedule::Lockstep);

    // Timeline: frame, time, next decision tick, scheduled events.
    const sim::Scenario& sc = *snap.scenario;
    ImGui::Separator();
    ImGui::Text("frame %" PRId64 "   t = %.2f s   next decision tick: frame %" PRId64 "   pending decisions: %d",
                snap.frame, snap.time, snap.nextDecisionFrame, snap.pendingDecisions);
    ImGui::Text("%.0f frames/s achieved (%.1fx real time)", st.achievedFps, st.achievedFps / sc.params.fps);
    int64_t horizon = std::max<int64_t>(snap.frame + 1, 3000);
    for (const sim::ScheduledEvent& e : sc.events) horizon = std::max<int64_t>(horizon, e.frame + 100);
    const ImVec2 p0 = ImGui::GetCursorScreenPos();
    const float w = std::max(ImGui::GetContentRegionAvail().x, 50.0f), h = 22;
    ImDrawList* dl = ImGui::GetWindowDrawList();
    dl->AddRectFilled(p0, ImVec2(p0.x + w, p0.y + h), IM_COL32(40, 40, 48, 255));
    auto xOf = [&](int64_t f) { return p0.x + w * float(double(f) / double(horizon)); };
    const int k = sc.params.decisionInterval;
    if (!sc.params.decisionStagger && horizon / k < 400)
        for (int64_t f = k; f < horizon; f += k) dl->AddLine(ImVec2(xOf(f), p0.y + h - 6), ImVec2(xOf(f), p0.y + h), IM_COL32(120, 120, 140, 255));
    for (const sim::ScheduledEvent& e : sc.events)
        dl->AddTriangleFilled(ImVec2(xOf(e.frame) - 5, p0.y), ImVec2(xOf(e.frame) + 5, p0.y), ImVec2(xOf(e.frame), p0.y + 9),
                              IM_COL32(255, 170, 40, 255));
    dl->AddRectFilled(ImVec2(xOf(snap.frame) - 1, p0.y), ImVec2(xOf(snap.frame) + 1, p0.y + h), IM_COL32(90, 200, 255, 255));
    ImGui::InvisibleButton("timeline", ImVec2(w, h));
    if (ImGui::IsItemHovered()) {
        const int64_t f = int64_t(double(ImGui::GetIO().MousePos.x - p0.x) / w * double(horizon));
        std::string tip = "frame " + std::to_string(f);
        for (const sim::ScheduledEvent& e : sc.events)
            if (std::llabs(e.frame - f) < horizon / 100 + 1) tip += "\nevent at " + std::to_string(e.frame);
        ImGui::SetTooltip("%s", tip.c_str());
    }
    ImGui::End();
}

void playbackControls(const sim::Snapshot& snap, UiState& ui, ItemRects& items, bool* open) {
    PlaybackUi& pb = ui.playback;
    if (pb.openDialog) {
        ImGui::OpenPopup("Open run");
        pb.openDialog = false;
    }
    if (ImGui::BeginPopupModal("Open run", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) {
        ImGui::TextUnformatted("A run folder (from crowdsim run, the app, replay or sweep):");
        ImGui::SetNextItemWidth(420);
        const bool enter = ImGui::InputText("##runfolder", &pb.openPath, ImGuiInputTextFlags_EnterReturnsTrue);
        if ((ImGui::Button("Open") || enter) && !pb.openPath.empty()) {
            pb.openRequest = pb.openPath;
            ImGui::CloseCurrentPopup();
        }
        ImGui::SameLine();
        if (ImGui::Button("Cancel")) ImGui::CloseCurrentPopup();
        ImGui::EndPopup();
    }
    if (!pb.active) return;
    if (!ImGui::Begin("Playback", open, ui.panelWindowFlags)) {
        ImGui::End();
        return;
    }
    ImGui::TextWrapped("%s", pb.folder.c_str());
    if (ImGui::Button(pb.playing ? "Pause" : "Play")) {
        if (!pb.playing && int64_t(pb.frame) >= pb.last) pb.frame = double(pb.first); // from the start again
        pb.playing = !pb.playing;
    }
    items.note("playback/play");
    ImGui::SameLine();
    if (ImGui::Button("<")) pb.playing = false, pb.frame = std::max(double(pb.first), std::floor(pb.frame) - 1);
    items.note("playback/back");
    ImGui::SameLine();
    if (ImGui::Button(">")) pb.playing = false, pb.frame = std::min(double(pb.last), std::floor(pb.frame) + 1);
    items.note("playback/next");
    ImGui::SameLine();
    ImGui::SetNextItemWidth(140);
    ImGui::SliderFloat("speed", &pb.speed, 0.1f, 20.0f, "x%.1f", ImGuiSliderFlags_Logarithmic);
    int frame = int(pb.frame);
    ImGui::SetNextItemWidth(-1);
    if (ImGui::SliderInt("##frame", &frame, int(pb.first), int(pb.last), "frame %d")) pb.frame = frame, pb.playing = false;
    // The scenario events under the slider, as ticks a click jumps to.
    const ImVec2 at = ImGui::GetCursorScreenPos();
    const float width = ImGui::GetContentRegionAvail().x;
    ImDrawList* draw = ImGui::GetWindowDrawList();
    const double span = std::max<double>(1, double(pb.last - pb.first));
    for (int64_t m : pb.markers) {
        const float x = at.x + float(double(m - pb.first) / span) * width;
        draw->AddLine(ImVec2(x, at.y), ImVec2(x, at.y + 8), IM_COL32(255, 170, 40, 255), 2);
    }
    ImGui::InvisibleButton("##markers", ImVec2(std::max(1.0f, width), 10));
    items.note("playback/markers");
    if (ImGui::IsItemClicked() && !pb.markers.empty()) {
        const double clicked = double(pb.first) + double(ImGui::GetIO().MousePos.x - at.x) / width * span;
        int64_t best = pb.markers.front();
        for (int64_t m : pb.markers)
            if (std::abs(double(m) - clicked) < std::abs(double(best) - clicked)) best = m;
        pb.frame = double(best + 1), pb.playing = false; // the first frame that shows it
    }
    ImGui::Text("%.1f s of %.1f s   %zu scenario events   %zu logged events", snap.time,
                double(pb.last) / std::max(1, pb.fps), pb.markers.size(), snap.log ? snap.log->size() : size_t(0));
    if (ImGui::Button("Continue from here")) pb.continueRequested = true;
    items.note("playback/continue");
    if (ImGui::IsItemHovered())
        ImGui::SetTooltip("a live run from this frame: the record simulated again up to it (exact in lockstep)");
    ImGui::SameLine();
    if (ImGui::Button("Back to live run")) pb.closeRequested = true;
    if (!pb.note.empty()) ImGui::TextWrapped("%s", pb.note.c_str());
    ImGui::End();
}

void agentInspector(const sim::Snapshot& snap, sim::SimRunner& runner, UiState& ui, ItemRects& items, bool* open) {
    if (!ImGui::Begin("Agent", open, ui.panelWindowFlags)) {
        ImGui::End();
        return;
    }
    const sim::Scenario& sc = *snap.scenario;
    if (ui.selected >= 0 && ui.selectedGeneration != snap.status.generation) ui.selected = -1;
    // Picker, so an agent can be chosen without the viewport.
    if (const int picked = agentCombo("agent", agentLabel(sc, ui.selected), sc, ui.selected, false); picked >= 0) {
        ui.selected = picked;
        ui.selectedGeneration = snap.status.generation;
    }
    const int i = ui.selected;
    if (i < 0 || i >= int(snap.agentCount())) {
        ImGui::TextDisabled("Click an agent in the view, or pick one above.");
        ImGui::End();
        return;
    }
    const sim::AgentDef& a = sc.agents[i];
    const sim::MindSnapshot& m = *snap.minds[i];
    ImGui::Checkbox("follow with the camera", &ui.follow);
    if (ImGui::CollapsingHeader("Profile", ImGuiTreeNodeFlags_DefaultOpen)) {
        ImGui::Text("%s   role: %s   %s   MBTI %s", agentLabel(sc, i).c_str(), a.role.c_str(),
                    a.mobile ? "mobile" : "static", sim::kMbtiTypes[size_t(a.mbti) % 16]);
        std::string friends;
        for (int f : a.friends) friends += (friends.empty() ? "" : ", ") + agentLabel(sc, f);
        ImGui::TextWrapped("friends: %s", friends.empty() ? "(none)" : friends.c_str());
        if (!a.preferences.empty()) ImGui::TextWrapped("preferences: %s", a.preferences.c_str());
        std::string facts;
        for (int f : m.knows) facts += (facts.empty() ? "" : ", ") + sc.facts[f].key;
        ImGui::TextWrapped("knows: %s", facts.empty() ? "(nothing)" : facts.c_str());
        ImGui::Text("position (%.2f, %.2f) m   speed %.2f m/s   %s%s", snap.pos[i].x, snap.pos[i].y,
                    std::hypot(snap.vel[i].x, snap.vel[i].y), snap.active[i] ? "" : "exited ",
                    snap.stuck[i] ? "STUCK" : "");
        ImGui::Text("goal: %s%s   path: %zu waypoints left", locationName(sc, snap.goal[i]),
                    snap.arrived[i] ? " (arrived)" : "", snap.path[i].size());
    }
    if (ImGui::CollapsingHeader("State", ImGuiTreeNodeFlags_DefaultOpen)) {
        // The box shows the mind's state; while the user types in it, it keeps what they
        // type, and once they leave it, a state the mind wrote since replaces the draft
        // (it kept stale typed text before, as if that were the state).
        static std::string edit, seeded;
        static int editing = -1;
        static bool typing = false;
        if (editing != i || (m.state != seeded && !typing)) edit = seeded = m.state, editing = i;
        // A played-back run is a record: nothing in it can be changed.
        ImGui::BeginDisabled(ui.playback.active);
        ImGui::InputTextMultiline("##state", &edit, ImVec2(-1, 40));
        typing = ImGui::IsItemActive();
        items.note("agent/state");
        // Say what the text does: the rule brain writes it but decides from typed data only.
        if (snap.status.brain == "rule")
            ImGui::TextDisabled("the rule brain keeps this text but does not read it; language-model minds do");
        if (ImGui::Button("Set state")) {
            sim::Intervention set = byHand(sim::Intervention::Kind::MindState, "state of ", sc, i);
            set.text = edit;
            runner.intervene(std::move(set));
        }
        ImGui::EndDisabled();
        ImGui::SameLine();
        ImGui::TextDisabled("now: %s", m.state.empty() ? "(empty)" : m.state.c_str());
    }
    if (ImGui::CollapsingHeader(ui.playback.active ? "Steering (recorded)" : "Steering (live)", ImGuiTreeNodeFlags_DefaultOpen)) {
        ImGui::BeginDisabled(ui.playback.active);
        sim::SteeringParams p = snap.steer[i];
        bool changed = false;
        for (const sim::SteeringLimit& f : sim::kSteeringLimits) {
            changed |= ImGui::SliderFloat(f.label, &(p.*f.field), float(f.lo), float(f.hi), "%.2f");
            if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s", steeringTooltip(f).c_str());
        }
        if (changed) {
            sim::Intervention set = byHand(sim::Intervention::Kind::Steering, "steering of ", sc, i);
            set.steering = p;
            runner.intervene(std::move(set));
        }
        // Cohesion neighbours: the current list with removal, and a picker to add.
        std::vector<int> coh = snap.cohesion[i];
        ImGui::Text("cohesion neighbours:");
        int remove = -1;
        for (size_t k = 0; k < coh.size(); ++k) {
            ImGui::SameLine();
            if (ImGui::SmallButton((agentLabel(sc, coh[k]) + " x##coh" + std::to_string(k)).c_str())) remove = int(k);
        }
        if (coh.empty()) ImGui::SameLine(), ImGui::TextDisabled("(none)");
        ImGui::SetNextItemWidth(200);
        const int add = std::max(-1, agentCombo("add neighbour", "pick", sc, -1, false, [&](int j) {
            return j != i && std::find(coh.begin(), coh.end(), j) == coh.end();
        }));
        if (remove >= 0 || add >= 0) {
            if (remove >= 0) coh.erase(coh.begin() + remove);
            if (add >= 0) coh.push_back(add);
            sim::Intervention set = byHand(sim::Intervention::Kind::Cohesion, "cohesion of ", sc, i);
            set.cohesion = coh;
            runner.intervene(std::move(set));
        }
        ImGui::EndDisabled();
    }
    if (ImGui::CollapsingHeader("First-person view", ImGuiTreeNodeFlags_DefaultOpen)) {
        if (ui.viewTexture && ui.viewWidth > 0) {
            const float wAvail = std::min(ImGui::GetContentRegionAvail().x, 480.0f);
            // The texture's rows run from the bottom (GL order): v flipped.
            ImGui::Image((ImTextureID)(intptr_t)ui.viewTexture,
                         ImVec2(wAvail, wAvail * float(ui.viewHeight) / float(ui.viewWidth)), ImVec2(0, 1), ImVec2(1, 0));
            ImGui::TextDisabled("rendered at frame %" PRId64, ui.viewFrame);
        } else {
            ImGui::TextDisabled("(no view rendered yet)");
        }
    }
    if (ImGui::CollapsingHeader("Latest dialog and decision", ImGuiTreeNodeFlags_DefaultOpen)) {
        if (m.lastDialog.empty()) ImGui::TextDisabled("no dialog yet");
        else ImGui::TextDisabled("dialog at frame %" PRId64 ":", m.lastDialogFrame);
        for (const sim::DialogLine& l : m.lastDialog)
            ImGui::TextWrapped("%s: %s", agentLabel(sc, l.speaker).c_str(), l.text.c_str());
        ImGui::Separator();
        ImGui::TextWrapped("summary: %s", m.summary.c_str());
        ImGui::TextWrapped("sees: %s", m.vision.c_str());
        ImGui::TextWrapped("reasoning: %s", m.reasoning.c_str());
    }
    if (ImGui::CollapsingHeader("Decisions")) {
        ui.log.update(snap);
        int shown = 0;
        for (auto it = ui.log.decisions.rbegin(); it != ui.log.decisions.rend() && shown < 30; ++it) {
            if (it->agent != i) continue;
            const sim::DecisionEvent& d = it->event;
            ++shown;
            ImGui::PushID(shown);
            if (ImGui::TreeNode("d", "frame %" PRId64 " (asked %" PRId64 "): %s -> %s", d.frame, d.issuedFrame,
                                d.goalBefore.value_or("(none)").c_str(), d.goalAfter.value_or("(none)").c_str())) {
                for (const sim::SteeringLimit& f : sim::kSteeringLimits) {
                    const float b = d.steeringBefore.*f.field, x = d.steeringAfter.*f.field;
                    if (b != x) ImGui::TextColored(ImVec4(1, 0.8f, 0.3f, 1), "%s: %.2f -> %.2f", f.label, b, x);
                    else ImGui::TextDisabled("%s: %.2f", f.label, b);
                }
                ImGui::TextWrapped("state: %s", d.state.c_str());
                ImGui::TextWrapped("summary: %s", d.summary.c_str());
                ImGui::TextWrapped("reasoning: %s", d.reasoning.c_str());
                ImGui::TreePop();
            }
            ImGui::PopID();
        }
        if (!shown) ImGui::TextDisabled("no decisions yet");
    }
    const sim::MindStatus* st = snap.brainStatus.get();
    const bool live = st && !st->replay;
    const bool exchanges = live && ImGui::CollapsingHeader("LLM exchanges");
    if (live) items.note("agent/llm-exchanges");
    if (exchanges) {
        int shown = 0;
        for (auto it = st->recent.rbegin(); it != st->recent.rend(); ++it) {
            const sim::MindExchange& x = **it;
            if (std::find(x.agents.begin(), x.agents.end(), a.id) == x.agents.end()) continue;
            ++shown;
            ImGui::PushID(shown);
            const bool expanded = ImGui::TreeNode("x", "%s asked at frame %lld, %s, %d ms, %lld+%lld tokens",
                                                  x.dialog ? "dialog" : "movement", (long long)x.issuedFrame, x.status.c_str(),
                                                  int(std::max(0.0, x.latencyMs)), (long long)x.promptTokens,
                                                  (long long)x.completionTokens);
            if (shown == 1) items.note("agent/exchange");
            if (expanded) {
                if (!x.error.empty()) ImGui::TextColored(ImVec4(1, 0.5f, 0.4f, 1), "%s", x.error.c_str());
                if (ImGui::TreeNode("prompt")) {
                    ImGui::TextWrapped("%s", x.prompt.c_str());
                    ImGui::TreePop();
                }
                const bool image = !x.imageFile.empty() && ImGui::TreeNode("image sent");
                if (!x.imageFile.empty() && shown == 1) items.note("agent/image-sent");
                if (image) {
                    // The PNG exactly as it went to the model, read back from the run folder.
                    ui.sentImageWanted = x.imageFile;
                    if (ui.sentImageLoaded == ui.sentImageWanted && ui.sentImageTexture) {
                        const float w = std::min(ImGui::GetContentRegionAvail().x, float(ui.sentImageWidth));
                        ImGui::Image(ImTextureID(intptr_t(ui.sentImageTexture)),
                                     ImVec2(w, w * float(ui.sentImageHeight) / float(std::max(1, ui.sentImageWidth))));
                        ImGui::TextDisabled("%d x %d px, %s", ui.sentImageWidth, ui.sentImageHeight, ui.sentImageLoaded.c_str());
                    } else {
                        ImGui::TextDisabled("loading %s", ui.sentImageWanted.c_str());
                    }
                    ImGui::TreePop();
                }
                if (ImGui::TreeNode("raw reply")) {
                    ImGui::TextWrapped("%s", x.reply.c_str());
                    ImGui::TreePop();
                }
                if (!x.parsed.empty() && ImGui::TreeNode("parsed result")) {
                    ImGui::TextWrapped("%s", x.parsed.c_str());
                    ImGui::TreePop();
                }
                ImGui::TreePop();
            }
            ImGui::PopID();
        }
        if (!shown) ImGui::TextDisabled("no exchanges of this agent among the latest");
    }
    if (ImGui::CollapsingHeader("History (50 events)")) {
        if (ImGui::BeginTable("history", 3, ImGuiTableFlags_RowBg | ImGuiTableFlags_Borders | ImGuiTableFlags_ScrollY |
                                                ImGuiTableFlags_Resizable,
                              ImVec2(0, 260))) {
            ImGui::TableSetupColumn("frame", ImGuiTableColumnFlags_WidthFixed, 60);
            ImGui::TableSetupColumn("kind", ImGuiTableColumnFlags_WidthFixed, 70);
            ImGui::TableSetupColumn("event");
            ImGui::TableHeadersRow();
            for (auto it = m.history.rbegin(); it != m.history.rend(); ++it) {
                ImGui::TableNextRow();
                ImGui::TableNextColumn();
                ImGui::Text("%" PRId64, it->frame);
                ImGui::TableNextColumn();
                ImGui::TextUnformatted(sim::eventKindName(it->kind));
                ImGui::TableNextColumn();
                ImGui::TextWrapped("%s", it->text.c_str());
            }
            ImGui::EndTable();
        }
    }
    ImGui::End();
}

void conversations(const sim::Snapshot& snap, UiState& ui, ItemRects& items, bool* open) {
    if (!ImGui::Begin("Conversations", open, ui.panelWindowFlags)) {
        ImGui::End();
        return;
    }
    const sim::Scenario& sc = *snap.scenario;
    ui.log.update(snap);
    ImGui::SetNextItemWidth(std::min(260.0f, ImGui::GetContentRegionAvail().x * 0.4f));
    const int who = agentCombo("filter", ui.conversationFilter < 0 ? "everyone" : agentLabel(sc, ui.conversationFilter),
                               sc, ui.conversationFilter, true);
    if (who >= -1) ui.conversationFilter = who;
    ImGui::SameLine();
    ImGui::SetNextItemWidth(std::min(260.0f, ImGui::GetContentRegionAvail().x * 0.6f));
    ImGui::InputTextWithHint("##dialog search", "search the dialogs", &ui.conversationSearch);
    items.note("conversations/search");
    ImGui::SameLine();
    ImGui::TextDisabled("%zu dialogs", ui.log.dialogs.size());
    ImGui::BeginChild("dialogs");
    int shown = 0;
    const float width = ImGui::GetContentRegionAvail().x;
    for (auto it = ui.log.dialogs.rbegin(); it != ui.log.dialogs.rend() && shown < 300; ++it) {
        DialogEntry& d = *it;
        if (ui.conversationFilter >= 0 &&
            std::find(d.agents.begin(), d.agents.end(), ui.conversationFilter) == d.agents.end())
            continue;
        if (!dialogMatches(sc, d, ui.conversationSearch)) continue;
        ++shown;
        // Scrolled out of view: keep its place with its last measured height instead of
        // wrapping all its lines again (hundreds of dialogs cost milliseconds a frame).
        const ImVec2 at = ImGui::GetCursorScreenPos();
        if (d.height > 0 && !ImGui::IsRectVisible(at, ImVec2(at.x + width, at.y + d.height))) {
            ImGui::Dummy(ImVec2(width, d.height - ImGui::GetStyle().ItemSpacing.y));
            continue;
        }
        const float top = ImGui::GetCursorPosY();
        std::string who;
        for (int a : d.agents) who += (who.empty() ? "" : ", ") + agentLabel(sc, a);
        ImGui::PushID(shown);
        if (ImGui::Selectable(("frame " + std::to_string(d.frame) + ": " + who).c_str(), false) && !d.agents.empty()) {
            ui.focusGroupAgent = d.agents.front();
            ui.selected = d.agents.front();
            ui.selectedGeneration = snap.status.generation;
        }
        ImGui::Indent();
        for (const auto& [speaker, text] : d.lines) ImGui::TextWrapped("%s: %s", agentLabel(sc, speaker).c_str(), text.c_str());
        for (const std::string& f : d.factsTold) ImGui::TextColored(ImVec4(0.5f, 1, 0.6f, 1), "told %s", f.c_str());
        ImGui::Unindent();
        ImGui::PopID();
        d.height = ImGui::GetCursorPosY() - top;
    }
    ImGui::EndChild();
    ImGui::End();
}

void metricsPanel(const sim::Snapshot& snap, UiState& ui, bool* open) {
    if (!ImGui::Begin("Metrics", open, ui.panelWindowFlags)) {
        ImGui::End();
        return;
    }
    const sim::Scenario& sc = *snap.scenario;
    const std::vector<sim::MetricSample>& ms = *snap.metrics;
    if (ms.empty()) {
        ImGui::TextDisabled("no samples yet");
        ImGui::End();
        return;
    }
    std::vector<float> v(ms.size());
    auto plot = [&](const std::string& label, auto get, float lo, float hi) {
        for (size_t k = 0; k < ms.size(); ++k) v[k] = float(get(ms[k]));
        const std::string overlay = label + ": " + std::to_string(int(std::lround(v.back())));
        ImGui::PlotLines(("##" + label).c_str(), v.data(), int(v.size()), 0, overlay.c_str(), lo, hi, ImVec2(0, 60));
    };
    const float n = float(snap.agentCount());
    // A sample without the entry (a record whose columns differ from its scenario) reads 0;
    // the runner re-indexes live samples on every edit (sim/world/snapshot.h).
    auto at = [](const auto& list, size_t k) { return k < list.size() ? double(list[k]) : 0.0; };
    ImGui::TextDisabled("one sample per decision tick; %zu samples up to frame %" PRId64, ms.size(), ms.back().frame);
    for (size_t f = 0; f < sc.facts.size(); ++f)
        plot("know " + sc.facts[f].key, [&](const sim::MetricSample& m) { return at(m.factKnowers, f); }, 0, n);
    plot("walking groups", [](const sim::MetricSample& m) { return m.walkingGroups; }, 0, n / 2);
    plot("largest walking group", [](const sim::MetricSample& m) { return m.largestGroup; }, 0, n / 2);
    plot("dialog groups", [](const sim::MetricSample& m) { return m.dialogGroups; }, 0, n / 2);
    for (size_t k = 0; k < ms.size(); ++k) v[k] = ms[k].meanSpeed;
    char speed[64];
    std::snprintf(speed, sizeof speed, "mean speed: %.2f m/s", v.back());
    ImGui::PlotLines("##speed", v.data(), int(v.size()), 0, speed, 0, 2, ImVec2(0, 60));
    if (ImGui::CollapsingHeader("occupancy of locations", ImGuiTreeNodeFlags_DefaultOpen))
        for (size_t l = 0; l < sc.locations.size(); ++l)
            plot("at " + sc.locations[l].name, [&](const sim::MetricSample& m) { return at(m.atLocation, l); }, 0, n / 2);
    // Measurement lines (crossings so far) and areas (density and speed at each sample).
    if ((!sc.measurementLines.empty() || !sc.measurementAreas.empty()) &&
        ImGui::CollapsingHeader("measurement lines and areas", ImGuiTreeNodeFlags_DefaultOpen)) {
        auto plotValue = [&](const std::string& label, auto get, float hi, const char* format) {
            float top = hi;
            for (size_t k = 0; k < ms.size(); ++k) top = std::max(top, v[k] = float(get(ms[k])));
            char overlay[160];
            std::snprintf(overlay, sizeof overlay, format, label.c_str(), double(v.back()));
            ImGui::PlotLines(("##" + label).c_str(), v.data(), int(v.size()), 0, overlay, 0, top, ImVec2(0, 60));
        };
        for (size_t l = 0; l < sc.measurementLines.size(); ++l) {
            const std::string& name = sc.measurementLines[l].name;
            plotValue("line " + name + " +", [&](const sim::MetricSample& m) { return at(m.lineForward, l); }, 1, "%s: %.0f");
            plotValue("line " + name + " -", [&](const sim::MetricSample& m) { return at(m.lineBackward, l); }, 1, "%s: %.0f");
        }
        for (size_t a = 0; a < sc.measurementAreas.size(); ++a) {
            const std::string& name = sc.measurementAreas[a].name;
            plotValue("area " + name + " density", [&](const sim::MetricSample& m) { return at(m.areaDensity, a); }, 1,
                      "%s: %.2f /m2");
            plotValue("area " + name + " speed", [&](const sim::MetricSample& m) { return at(m.areaSpeed, a); }, 2,
                      "%s: %.2f m/s");
        }
    }
    ImGui::End();
}

void llmPanel(const sim::Snapshot& snap, UiState& ui, ItemRects& items, bool* open) {
    if (!ImGui::Begin("LLM", open, ui.panelWindowFlags)) {
        ImGui::End();
        return;
    }
    const sim::MindStatus* st = snap.brainStatus.get();
    ImGui::Text("brain: %s", snap.status.brain.c_str());
    if (snap.status.lastError.find("mind failed to start") != std::string::npos)
        ImGui::TextColored(ImVec4(1, 0.4f, 0.4f, 1), "%s", snap.status.lastError.c_str());
    if (!st) {
        ImGui::TextWrapped("The current mind is not a language model. Fill in the settings below and Apply, or pick "
                           "\"llm\" in the Run panel (the settings start from the command line and OPENAI_BASE_URL, "
                           "OPENAI_API_KEY, CROWD_LLM_MODEL), or \"replay\" with a run folder.");
    } else {
        if (st->replay) {
            ImGui::Text("replaying a record: %lld mismatches", (long long)st->replayMismatches);
            if (!st->firstMismatch.empty()) ImGui::TextWrapped("first mismatch: %s", st->firstMismatch.c_str());
        } else {
            ImGui::Text("dialog model: %s   movement model: %s", st->dialogModel.c_str(), st->movementModel.c_str());
            ImGui::Text("API key: %s", st->keySet ? "set (not shown)" : "not set");
            for (const sim::MindStatus::Endpoint& e : st->endpoints)
                ImGui::BulletText("%s  (%d in flight, limit %d)", e.url.c_str(), e.inFlight, e.limit);
            ImGui::Text("in flight: %d   latency p50 %.0f ms, p95 %.0f ms (%zu samples)", st->inFlight, st->latencyP50Ms,
                        st->latencyP95Ms, st->latencySamples);
        }
        ImGui::Text("requests %lld   answered %lld   failed %lld   retries %lld   repairs %lld   cache hits %lld",
                    (long long)st->requests, (long long)st->answered, (long long)st->failed, (long long)st->retries,
                    (long long)st->repairs, (long long)st->cacheHits);
        ImGui::Text("tokens: %lld prompt + %lld completion   cost estimate $%.4f%s", (long long)st->promptTokens,
                    (long long)st->completionTokens, st->costUsd,
                    st->budgetStopped ? "   BUDGET REACHED: no new requests" : "");
        if (st->failures.empty()) ImGui::TextDisabled("no failures");
        for (const auto& [kind, n] : st->failures)
            ImGui::TextColored(ImVec4(1, 0.7f, 0.4f, 1), "failures %s: %lld", kind.c_str(), (long long)n);
    }
    ImGui::Separator();
    const bool settings = ImGui::CollapsingHeader("Settings");
    items.note("llm/settings");
    if (settings && !ui.llmForm.shown && !(ui.panelWindowFlags & ImGuiWindowFlags_NoResize)) {
        // Just opened: make room for the whole form, once (the user may shrink it again; in a
        // bar the bar sets its size).
        const ImVec2 size = ImGui::GetWindowSize();
        ImGui::SetWindowSize(ImVec2(std::max(size.x, 520.0f), std::max(size.y, 620.0f)));
    }
    ui.llmForm.shown = settings;
    if (settings) {
        LlmForm& f = ui.llmForm;
        ImGui::TextDisabled("endpoints: one base URL per line, optionally ,LIMIT");
        ImGui::InputTextMultiline("##endpoints", &f.endpoints, ImVec2(-1, ImGui::GetTextLineHeight() * 3));
        items.note("llm/endpoints");
        ImGui::InputText("dialog model", &f.dialogModel);
        items.note("llm/dialog-model");
        ImGui::InputText("movement model", &f.movementModel);
        items.note("llm/movement-model");
        ImGui::InputText("API key", &f.key, ImGuiInputTextFlags_Password);
        items.note("llm/key");
        ImGui::SameLine();
        ImGui::TextDisabled(!f.key.empty() ? "(typed; kept in memory only)" : f.keyFromEnvironment ? "(empty: OPENAI_API_KEY)" : "(none)");
        ImGui::InputInt("concurrency", &f.concurrency);
        f.concurrency = std::clamp(f.concurrency, 1, 1024);
        ImGui::Checkbox("json_schema (off: json_object)", &f.jsonSchema);
        ImGui::SameLine();
        ImGui::Checkbox("vision", &f.vision);
        items.note("llm/vision");
        ImGui::InputInt2("image size [px]", &f.imageWidth);
        ImGui::InputInt("max tokens (0: per prompt)", &f.maxTokens);
        ImGui::InputInt("context [tokens] (0: unknown)", &f.context);
        ImGui::SliderFloat("temperature", &f.temperature, 0.0f, 2.0f, "%.2f");
        if (ImGui::Button("Apply: restart the mind")) f.applyRequested = true;
        items.note("llm/apply");
        ImGui::SameLine();
        ImGui::TextDisabled("(the run goes on; requests in flight are cancelled)");
    }
    ImGui::BeginDisabled(ui.llmProbing);
    if (ImGui::Button(ui.llmProbing ? "testing..." : "Test connection")) ui.llmProbeRequested = true;
    items.note("llm/test");
    ImGui::EndDisabled();
    ImGui::SameLine();
    ImGui::TextWrapped("%s", ui.llmProbe.c_str());
    ImGui::End();
}

void statusLine(const sim::Snapshot& snap, UiState& ui) {
    const sim::Counters& c = snap.counters;
    ImGui::Text("frame %" PRId64 "  %.1f s  |  UI %.0f FPS  |  dialogs %" PRId64 "  decisions %" PRId64
                "  mind failures %" PRId64 "  view failures %" PRId64 "  stuck episodes %" PRId64 "  numeric resets %" PRId64,
                snap.frame, snap.time, ui.fps, c.dialogs, c.decisions, c.mindFailures, c.viewFailures,
                c.stuckEpisodes, c.numericResets);
    if (!snap.status.lastError.empty()) {
        ImGui::SameLine();
        ImGui::TextColored(ImVec4(1, 0.4f, 0.4f, 1), "  error: %s", snap.status.lastError.c_str());
    } else if (!ui.messages.empty()) {
        const auto& [level, text] = ui.messages.back();
        ImGui::SameLine();
        ImGui::TextColored(level >= 2 ? ImVec4(1, 0.4f, 0.4f, 1) : level == 1 ? ImVec4(1, 0.8f, 0.3f, 1) : ImVec4(0.7f, 0.7f, 0.7f, 1),
                           "  %s", text.c_str());
    }
}

std::vector<render::PixelRect> opaqueWindowRects(float scaleX, float scaleY, int framebufferHeight) {
    std::vector<render::PixelRect> out;
    const ImGuiContext* g = ImGui::GetCurrentContext();
    if (!g || ImGui::GetStyle().Colors[ImGuiCol_WindowBg].w < 1.0f) return out;
    constexpr ImGuiWindowFlags kNotFull = ImGuiWindowFlags_ChildWindow | ImGuiWindowFlags_Tooltip | ImGuiWindowFlags_Popup |
                                          ImGuiWindowFlags_NoBackground;
    for (const ImGuiWindow* w : g->Windows) {
        // Active: submitted this frame and not collapsed (a collapsed one paints its title only).
        if (!w->Active || w->Hidden || w->Collapsed || (w->Flags & kNotFull) || w->Size.x <= 0 || w->Size.y <= 0) continue;
        // Inward to whole pixels: a partly painted pixel must still get the 3D view.
        const int x0 = int(std::ceil(w->Pos.x * scaleX)), x1 = int(std::floor((w->Pos.x + w->Size.x) * scaleX));
        const int top = int(std::ceil(w->Pos.y * scaleY)), bottom = int(std::floor((w->Pos.y + w->Size.y) * scaleY));
        const render::PixelRect r{x0, framebufferHeight - bottom, x1, framebufferHeight - top};
        if (!r.empty()) out.push_back(r);
    }
    return out;
}

void setOpaqueWindows() {
    ImGui::GetStyle().Colors[ImGuiCol_WindowBg].w = 1.0f;
}

} // namespace crowd::ui

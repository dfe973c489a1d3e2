// The editor's Friendships and Facts windows (DESIGN §10). Both edit the document only (one
// ScenarioDocument::apply per user action); the app hands valid versions to the run.
#include <algorithm>
#include <cstdio>
#include <cmath>
#include <string>
#include <vector>

#include <imgui.h>
#include <imgui_stdlib.h>

#include "render/render_scene.h"
#include "ui/editor.h"
#include "ui/editor_widgets.h"
#include "ui/panels.h"

namespace crowd::ui {

namespace {

using widgets::PendingEdit;

constexpr ImU32 kMutual = IM_COL32(90, 200, 110, 255);  // both count each other as friends
constexpr ImU32 kOneWay = IM_COL32(240, 170, 50, 255);  // from -> to only

std::vector<int> filteredAgents(const sim::Scenario& sc, const char* filter) {
    std::vector<int> out;
    for (int i = 0; i < int(sc.agents.size()); ++i)
        if (widgets::agentMatches(sc.agents[size_t(i)], filter)) out.push_back(i);
    return out;
}

// The viewport's role colours, so that a dot here reads as the same person there.
ImU32 roleColour(const std::string& role) {
    const render::Color c = render::roleColor(role);
    return ImGui::ColorConvertFloat4ToU32(ImVec4(c.r, c.g, c.b, 1));
}

int selectedAgent(const sim::Scenario& sc, const UiState& ui) {
    return ui.selected >= 0 && ui.selected < int(sc.agents.size()) ? ui.selected : -1;
}

// ---------------------------------------------------------------------------------------
// Matrix

// Rows are "from", columns "to"; headers stay in place while the cells scroll. Only the
// visible cells are drawn and get a button, so a 50 x 50 (or 500 x 500) grid stays cheap.
void matrixView(EditorState& ed, UiState& ui, const sim::Scenario& sc, const std::vector<int>& vis,
                PendingEdit& pe) {
    const int n = int(vis.size());
    const float fs = ImGui::GetFontSize();
    int widestId = 0;
    float labelW = fs * 4;
    for (int i : vis) {
        widestId = std::max(widestId, sc.agents[size_t(i)].id);
        labelW = std::max(labelW, ImGui::CalcTextSize(agentLabel(sc, i).c_str()).x + 8);
    }
    labelW = std::min(labelW, fs * 12);
    const float cell = std::max(fs * 1.25f, ImGui::CalcTextSize(std::to_string(widestId).c_str()).x + 6);
    const float headH = fs + 6;

    ImGui::PushStyleVar(ImGuiStyleVar_WindowPadding, ImVec2(0, 0));
    ImGui::BeginChild("matrix", ImVec2(0, 0), true, ImGuiWindowFlags_HorizontalScrollbar);
    ImGui::PopStyleVar();
    ImGui::Dummy(ImVec2(labelW + float(n) * cell, headH + float(n) * cell)); // the scrolled extent
    const ImVec2 origin = ImGui::GetItemRectMin();                          // moves with the scroll
    const ImVec2 win = ImGui::GetWindowPos();
    const ImVec2 viewMin(win.x + ImGui::GetWindowContentRegionMin().x, win.y + ImGui::GetWindowContentRegionMin().y);
    const ImVec2 viewMax(win.x + ImGui::GetWindowContentRegionMax().x, win.y + ImGui::GetWindowContentRegionMax().y);
    const ImVec2 cellsMin(viewMin.x + labelW, viewMin.y + headH);
    const float x0 = origin.x + labelW, y0 = origin.y + headH; // screen position of cell (0, 0)
    const int c0 = std::clamp(int(std::floor((cellsMin.x - x0) / cell)), 0, n);
    const int c1 = std::clamp(int(std::ceil((viewMax.x - x0) / cell)), 0, n);
    const int r0 = std::clamp(int(std::floor((cellsMin.y - y0) / cell)), 0, n);
    const int r1 = std::clamp(int(std::ceil((viewMax.y - y0) / cell)), 0, n);
    const int sel = selectedAgent(sc, ui);
    ImDrawList* dl = ImGui::GetWindowDrawList();

    int hoverRow = -1, hoverCol = -1;
    // Cells: the clip rect keeps their buttons from catching clicks meant for the headers.
    ImGui::PushClipRect(cellsMin, viewMax, true);
    for (int r = r0; r < r1; ++r) {
        const int from = vis[size_t(r)];
        for (int c = c0; c < c1; ++c) {
            const int to = vis[size_t(c)];
            const ImVec2 a(x0 + float(c) * cell, y0 + float(r) * cell), b(a.x + cell, a.y + cell);
            ImU32 bg = ((r + c) & 1) ? IM_COL32(48, 48, 56, 255) : IM_COL32(40, 40, 46, 255);
            if (from == sel || to == sel) bg = IM_COL32(58, 62, 82, 255);
            dl->AddRectFilled(a, b, bg);
            if (from == to) { // nobody befriends themself
                dl->AddLine(a, b, IM_COL32(90, 90, 100, 255));
                continue;
            }
            ImGui::SetCursorScreenPos(a);
            ImGui::PushID(from);
            ImGui::PushID(to);
            const bool clicked = ImGui::InvisibleButton("cell", ImVec2(cell, cell));
            ImGui::PopID();
            ImGui::PopID();
            if (ed.items.recording)
                ed.items.note("relations/cell " + std::to_string(sc.agents[size_t(from)].id) + " " +
                              std::to_string(sc.agents[size_t(to)].id));
            const bool fwd = sim::edit::isFriend(sc, from, to), back = sim::edit::isFriend(sc, to, from);
            const float inset = cell * 0.18f;
            const ImVec2 ia(a.x + inset, a.y + inset), ib(b.x - inset, b.y - inset);
            if (fwd) dl->AddRectFilled(ia, ib, back ? kMutual : kOneWay, 2);
            else if (back) dl->AddRect(ia, ib, kOneWay, 2); // only the other way: "to" counts "from"
            if (ImGui::IsItemHovered()) {
                hoverRow = r, hoverCol = c;
                dl->AddRect(a, b, IM_COL32(255, 255, 255, 200));
                ImGui::SetTooltip("%s -> %s\n%s", agentLabel(sc, from).c_str(), agentLabel(sc, to).c_str(),
                                  fwd && back ? "mutual friends"
                                  : fwd       ? "one-way friendship"
                                  : back      ? "no friendship this way (the other way only)"
                                              : "no friendship; click to add");
            }
            if (clicked)
                pe.set("friendship " + agentLabel(sc, from) + " -> " + agentLabel(sc, to),
                       [from, to, on = !fwd](sim::Scenario& s) { sim::edit::setFriend(s, from, to, on); });
        }
    }
    ImGui::PopClipRect();

    // Column headers (ids of "to") over the cells, row headers ("from") left of them.
    const ImU32 headBg = IM_COL32(30, 30, 36, 255), headText = IM_COL32(220, 220, 225, 255),
                headHot = IM_COL32(255, 230, 120, 255);
    ImGui::PushClipRect(ImVec2(cellsMin.x, viewMin.y), ImVec2(viewMax.x, cellsMin.y), true);
    dl->AddRectFilled(ImVec2(cellsMin.x, viewMin.y), ImVec2(viewMax.x, cellsMin.y), headBg);
    for (int c = c0; c < c1; ++c) {
        const std::string id = std::to_string(sc.agents[size_t(vis[size_t(c)])].id);
        const float tw = ImGui::CalcTextSize(id.c_str()).x;
        dl->AddText(ImVec2(x0 + float(c) * cell + (cell - tw) / 2, viewMin.y + 3),
                    c == hoverCol || vis[size_t(c)] == sel ? headHot : headText, id.c_str());
    }
    ImGui::PopClipRect();
    ImGui::PushClipRect(ImVec2(viewMin.x, cellsMin.y), ImVec2(cellsMin.x, viewMax.y), true);
    dl->AddRectFilled(ImVec2(viewMin.x, cellsMin.y), ImVec2(cellsMin.x, viewMax.y), headBg);
    for (int r = r0; r < r1; ++r) {
        const int from = vis[size_t(r)];
        const ImVec2 a(viewMin.x, y0 + float(r) * cell);
        ImGui::SetCursorScreenPos(a);
        ImGui::PushID(from);
        if (ImGui::InvisibleButton("row", ImVec2(labelW, cell))) ui.selected = from; // a row header selects
        ImGui::PopID();
        dl->AddText(ImVec2(a.x + 4, a.y + (cell - fs) / 2), r == hoverRow || from == sel ? headHot : headText,
                    agentLabel(sc, from).c_str());
    }
    ImGui::PopClipRect();
    dl->AddRectFilled(viewMin, cellsMin, headBg);
    dl->AddText(ImVec2(viewMin.x + 4, viewMin.y + 3), IM_COL32(150, 150, 160, 255), "from \\ to");
    ImGui::EndChild();
}

// ---------------------------------------------------------------------------------------
// Graph

constexpr int kLayoutSteps = 300;      // cooling schedule length of one layout
constexpr int kMaxLayoutAgents = 1500; // beyond this the O(n^2) repulsion is too slow per frame

// Fruchterman-Reingold in the unit square, a few steps per frame until it has cooled. No
// random numbers: a new crowd starts on a circle in index order, and an edit continues from
// the current picture (so toggling one friendship does not reshuffle everyone).
void layoutGraph(EditorState& ed, const sim::Scenario& sc) {
    static int steps = 0; // steps done for ed.graphRevision (main thread only)
    const size_t n = sc.agents.size();
    if (ed.graphPos.size() != n) {
        ed.graphPos.resize(n);
        for (size_t i = 0; i < n; ++i) {
            const float t = 6.2831853f * float(i) / float(std::max<size_t>(n, 1));
            ed.graphPos[i] = {0.5f + 0.4f * std::cos(t), 0.5f + 0.4f * std::sin(t)};
        }
        ed.graphRevision = 0;
    }
    if (ed.graphRevision != ed.doc.revision()) {
        ed.graphRevision = ed.doc.revision();
        steps = 0;
    }
    if (n < 2 || int(n) > kMaxLayoutAgents || steps >= kLayoutSteps) return;
    const float k = 0.7f * std::sqrt(1.0f / float(n)); // ideal edge length
    const int perFrame = std::clamp(int(300000 / (n * n)), 1, 20);
    std::vector<std::pair<float, float>> disp(n);
    for (int it = 0; it < perFrame && steps < kLayoutSteps; ++it, ++steps) {
        std::fill(disp.begin(), disp.end(), std::pair<float, float>{0, 0});
        auto push = [&](size_t i, size_t j, float f) { // along i - j, f > 0 apart
            float dx = ed.graphPos[i].first - ed.graphPos[j].first, dy = ed.graphPos[i].second - ed.graphPos[j].second;
            float d = std::sqrt(dx * dx + dy * dy);
            if (d < 1e-5f) { // coincident: part them along a direction fixed by their indices
                dx = std::cos(float(i * 7 + j)), dy = std::sin(float(i * 7 + j)), d = 1;
            }
            const float s = f / d;
            disp[i].first += dx * s, disp[i].second += dy * s;
            disp[j].first -= dx * s, disp[j].second -= dy * s;
        };
        auto dist = [&](size_t i, size_t j) {
            const float dx = ed.graphPos[i].first - ed.graphPos[j].first, dy = ed.graphPos[i].second - ed.graphPos[j].second;
            return std::max(std::sqrt(dx * dx + dy * dy), 1e-4f);
        };
        for (size_t i = 0; i < n; ++i)
            for (size_t j = i + 1; j < n; ++j) push(i, j, k * k / dist(i, j));
        for (size_t i = 0; i < n; ++i)
            for (int f : sc.agents[i].friends) {
                const size_t j = size_t(f);
                if (j >= n || (j < i && sim::edit::isFriend(sc, f, int(i)))) continue; // a mutual pair pulls once
                const float d = dist(i, j);
                push(i, j, -d * d / k);
            }
        const float temp = 0.08f * (1.0f - float(steps) / float(kLayoutSteps)) + 0.002f;
        for (size_t i = 0; i < n; ++i) {
            auto& [x, y] = ed.graphPos[i];
            // A weak pull to the centre keeps loners from pinning themselves to the border.
            float dx = disp[i].first + (0.5f - x) * k * 2, dy = disp[i].second + (0.5f - y) * k * 2;
            const float d = std::sqrt(dx * dx + dy * dy);
            if (d > temp) dx *= temp / d, dy *= temp / d;
            x = std::clamp(x + dx, 0.02f, 0.98f);
            y = std::clamp(y + dy, 0.02f, 0.98f);
        }
    }
}

// A line from node a to node b ending at their rims, with a head at b (and at a when mutual).
void arrow(ImDrawList* dl, ImVec2 a, ImVec2 b, float rim, ImU32 col, float thick, bool both) {
    const float dx = b.x - a.x, dy = b.y - a.y, len = std::sqrt(dx * dx + dy * dy);
    if (len < 2 * rim + 1) return;
    const float ux = dx / len, uy = dy / len, h = 4 + 2 * thick;
    const ImVec2 s(a.x + ux * rim, a.y + uy * rim), e(b.x - ux * rim, b.y - uy * rim);
    dl->AddLine(s, e, col, thick);
    auto head = [&](ImVec2 tip, float sx, float sy) {
        dl->AddTriangleFilled(tip, ImVec2(tip.x - sx * h - sy * h * 0.5f, tip.y - sy * h + sx * h * 0.5f),
                              ImVec2(tip.x - sx * h + sy * h * 0.5f, tip.y - sy * h - sx * h * 0.5f), col);
    };
    head(e, ux, uy);
    if (both) head(s, -ux, -uy);
}

void graphView(EditorState& ed, UiState& ui, const sim::Scenario& sc, const std::vector<int>& vis) {
    layoutGraph(ed, sc);
    const int n = int(sc.agents.size());
    if (n > kMaxLayoutAgents) ImGui::TextDisabled("%d agents: too many to lay out; shown on a circle", n);
    std::vector<uint8_t> shown(size_t(n), 0);
    for (int i : vis) shown[size_t(i)] = 1;
    ImGui::TextDisabled("dot colour: role   amber arrow: one-way   green, two heads: mutual   faint: not the selected agent's   click a dot: select");
    const ImVec2 avail = ImGui::GetContentRegionAvail();
    const ImVec2 size(std::max(avail.x, 200.0f), std::max(avail.y, 200.0f));
    const ImVec2 p0 = ImGui::GetCursorScreenPos(), p1(p0.x + size.x, p0.y + size.y);
    ImGui::InvisibleButton("graph", size);
    const bool hovered = ImGui::IsItemHovered(), clicked = ImGui::IsItemClicked();
    ImDrawList* dl = ImGui::GetWindowDrawList();
    dl->PushClipRect(p0, p1, true);
    dl->AddRectFilled(p0, p1, IM_COL32(28, 28, 34, 255));
    const float margin = 16;
    auto at = [&](int i) {
        const auto& [x, y] = ed.graphPos[size_t(i)];
        return ImVec2(p0.x + margin + x * (size.x - 2 * margin), p0.y + margin + y * (size.y - 2 * margin));
    };
    const float r = std::clamp(std::min(size.x, size.y) / std::sqrt(float(std::max(n, 1))) * 0.12f, 3.0f, 8.0f);
    const int sel = selectedAgent(sc, ui);

    int hover = -1;
    if (hovered) {
        const ImVec2 m = ImGui::GetMousePos();
        float best = (r + 4) * (r + 4);
        for (int i : vis) {
            const ImVec2 p = at(i);
            const float d = (p.x - m.x) * (p.x - m.x) + (p.y - m.y) * (p.y - m.y);
            if (d < best) best = d, hover = i;
        }
    }
    if (clicked && hover >= 0) ui.selected = hover;

    // Edges: the selected agent's on top and bright, the rest dimmed while someone is selected.
    for (int pass = 0; pass < 2; ++pass)
        for (int i : vis)
            for (int f : sc.agents[size_t(i)].friends) {
                if (f < 0 || f >= n || !shown[size_t(f)]) continue;
                const bool mutual = sim::edit::isFriend(sc, f, i);
                if (mutual && f < i) continue; // drawn once, from the lower index
                const bool mine = sel >= 0 && (i == sel || f == sel);
                if (mine != (pass == 1)) continue;
                // Edges away from the selected agent keep their colour, faint, so the legend
                // holds for every edge (they were grey, and the one-way ones no longer amber).
                const ImU32 full = mutual ? kMutual : kOneWay;
                const ImU32 col = sel >= 0 && !mine ? (full & ~IM_COL32_A_MASK) | IM_COL32(0, 0, 0, 70) : full;
                arrow(dl, at(i), at(f), r + 1, col, mine ? 2.5f : 1.2f, mutual);
            }
    const bool labels = vis.size() <= 60;
    for (int i : vis) {
        const ImVec2 p = at(i);
        dl->AddCircleFilled(p, r, roleColour(sc.agents[size_t(i)].role));
        if (i == sel) dl->AddCircle(p, r + 3, IM_COL32(255, 255, 255, 255), 0, 2);
        else if (i == hover) dl->AddCircle(p, r + 2, IM_COL32(255, 255, 255, 160));
        if (labels || i == sel || i == hover)
            dl->AddText(ImVec2(p.x + r + 2, p.y - r - 2), IM_COL32(210, 210, 215, 255),
                        std::to_string(sc.agents[size_t(i)].id).c_str());
    }
    dl->PopClipRect();
    if (hover >= 0) {
        const sim::AgentDef& a = sc.agents[size_t(hover)];
        int incoming = 0;
        for (const sim::AgentDef& o : sc.agents) incoming += std::count(o.friends.begin(), o.friends.end(), hover) > 0;
        ImGui::SetTooltip("%s\nrole: %s\nfriends: %zu, befriended by %d", agentLabel(sc, hover).c_str(), a.role.c_str(),
                          a.friends.size(), incoming);
    }
}

} // namespace

void relationsPanel(EditorState& ed, UiState& ui, bool* open) {
    if (!ImGui::Begin("Friendships", open, ui.panelWindowFlags)) {
        ImGui::End();
        return;
    }
    const sim::Scenario& sc = ed.doc.current();
    PendingEdit pe;
    if (ImGui::RadioButton("matrix", ed.relationView == 0)) ed.relationView = 0;
    ed.items.note("relations/matrix");
    ImGui::SameLine();
    if (ImGui::RadioButton("graph", ed.relationView == 1)) ed.relationView = 1;
    ed.items.note("relations/graph");
    ImGui::SameLine();
    ImGui::SetNextItemWidth(ImGui::GetFontSize() * 14);
    ImGui::InputTextWithHint("##filter", "filter: name, role or id", ed.relationFilter, sizeof ed.relationFilter);
    ed.items.note("relations/filter");
    const std::vector<int> vis = filteredAgents(sc, ed.relationFilter);
    int links = 0, mutualPairs = 0;
    for (int i = 0; i < int(sc.agents.size()); ++i)
        for (int f : sc.agents[size_t(i)].friends) links += 1, mutualPairs += f > i && sim::edit::isFriend(sc, f, i);
    ImGui::SameLine();
    ImGui::TextDisabled("%zu of %zu agents   %d friendships, %d mutual pairs", vis.size(), sc.agents.size(), links,
                        mutualPairs);

    const int sel = selectedAgent(sc, ui);
    ImGui::BeginDisabled(sel < 0);
    if (ImGui::Button("make mutual"))
        pe.set("make friendships of " + agentLabel(sc, sel) + " mutual", [sel](sim::Scenario& s) {
            for (int j = 0; j < int(s.agents.size()); ++j)
                if (sim::edit::isFriend(s, sel, j) || sim::edit::isFriend(s, j, sel)) {
                    sim::edit::setFriend(s, sel, j, true);
                    sim::edit::setFriend(s, j, sel, true);
                }
        });
    ed.items.note("relations/make mutual");
    if (ImGui::IsItemHovered(ImGuiHoveredFlags_AllowWhenDisabled))
        ImGui::SetTooltip("every one-way friendship to or from the selected agent becomes mutual");
    ImGui::SameLine();
    if (ImGui::Button("clear row"))
        pe.set("clear friendships of " + agentLabel(sc, sel), [sel](sim::Scenario& s) {
            for (int j = 0; j < int(s.agents.size()); ++j) sim::edit::setFriend(s, sel, j, false);
        });
    ed.items.note("relations/clear row");
    if (ImGui::IsItemHovered(ImGuiHoveredFlags_AllowWhenDisabled))
        ImGui::SetTooltip("the selected agent counts nobody as a friend (others may still count it)");
    ImGui::EndDisabled();
    ImGui::SameLine();
    if (sel >= 0) {
        ImGui::Text("selected: %s", agentLabel(sc, sel).c_str());
        fieldErrors(ed, "/agents/" + std::to_string(sel) + "/friends");
    } else {
        ImGui::TextDisabled("select an agent (viewport, People, or a row header here)");
    }

    if (vis.empty()) ImGui::TextDisabled(sc.agents.empty() ? "no agents yet" : "no agent matches the filter");
    else if (ed.relationView == 1) graphView(ed, ui, sc, vis);
    else matrixView(ed, ui, sc, vis, pe);
    pe.commit(ed.doc);
    ImGui::End();
}

// ---------------------------------------------------------------------------------------
// Facts

void factsPanel(EditorState& ed, UiState& ui, bool* open) {
    if (!ImGui::Begin("Facts", open, ui.panelWindowFlags)) {
        ImGui::End();
        return;
    }
    const sim::Scenario& sc = ed.doc.current();
    const int nf = int(sc.facts.size());
    PendingEdit pe;
    // The selected fact lives in the window's ImGui storage: it is view state, not the scene's.
    ImGuiStorage* store = ImGui::GetStateStorage();
    const ImGuiID selKey = ImGui::GetID("selected fact");
    int fi = std::clamp(store->GetInt(selKey, 0), nf ? 0 : -1, nf - 1);

    if (ImGui::Button("add")) {
        pe.set("add fact", [](sim::Scenario& s) { sim::edit::addFact(s); });
        fi = nf; // the new one is appended
    }
    ed.items.note("facts/add");
    ImGui::SameLine();
    ImGui::BeginDisabled(fi < 0);
    if (ImGui::Button("remove") && fi >= 0)
        pe.set("remove fact " + sc.facts[size_t(fi)].key, [fi](sim::Scenario& s) { sim::edit::removeFact(s, fi); });
    ed.items.note("facts/remove");
    ImGui::EndDisabled();
    ImGui::SameLine();
    ImGui::TextDisabled("%d facts: what agents know at the start and may pass on in dialog", nf);

    ImGui::BeginChild("fact list", ImVec2(0, ImGui::GetFontSize() * 7), true);
    for (int f = 0; f < nf; ++f) {
        const sim::Fact& fact = sc.facts[size_t(f)];
        const bool bad = !ed.doc.errorsAt("/facts/" + std::to_string(f)).empty();
        if (bad) ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(1, 0.45f, 0.4f, 1));
        ImGui::PushID(f);
        // The text is clipped short of the count beside it (a long fact ran under it).
        char count[32];
        std::snprintf(count, sizeof count, "%zu know it", fact.knowers.size());
        const float countWidth = ImGui::CalcTextSize(count).x + ImGui::GetStyle().ItemSpacing.x * 2;
        const float textWidth = std::max(40.0f, ImGui::GetContentRegionAvail().x - countWidth);
        if (ImGui::Selectable((fact.key + ": " + fact.text).c_str(), f == fi, 0, ImVec2(textWidth, 0))) fi = f;
        if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s: %s", fact.key.c_str(), fact.text.c_str());
        ImGui::PopID();
        if (bad) ImGui::PopStyleColor();
        ImGui::SameLine();
        ImGui::TextDisabled("%s", count);
    }
    if (!nf) ImGui::TextDisabled("no facts yet");
    ImGui::EndChild();

    if (fi >= 0 && fi < nf) {
        const sim::Fact& fact = sc.facts[size_t(fi)];
        const std::string at = "/facts/" + std::to_string(fi);
        widgets::textField(ed, pe, "key", fact.key, at + "/id", [&](const std::string& v) {
            pe.set("fact key", [fi, v](sim::Scenario& s) { s.facts[size_t(fi)].key = v; }, widgets::mergeKey("fact key"));
        });
        if (ImGui::IsItemHovered()) ImGui::SetTooltip("unique id: lowercase letters, digits and _");
        widgets::textField(ed, pe, "text", fact.text, at + "/text", [&](const std::string& v) {
            pe.set("fact text", [fi, v](sim::Scenario& s) { s.facts[size_t(fi)].text = v; }, widgets::mergeKey("fact text"));
        });
        int loc = fact.location;
        if (widgets::indexCombo("refers to", &loc, int(sc.locations.size()),
                                [&](int l) { return sc.locations[size_t(l)].name; }, "(no location)"))
            pe.set("fact location", [fi, loc](sim::Scenario& s) { s.facts[size_t(fi)].location = loc; });
        fieldErrors(ed, at + "/location");

        // Who knows it: a filtered, clipped checkbox list; "all"/"none" act on what the filter shows.
        static char filter[64] = {}; // main thread only; view state like the selection
        ImGui::Text("known at the start by %zu of %zu agents", fact.knowers.size(), sc.agents.size());
        ImGui::SetNextItemWidth(ImGui::GetFontSize() * 12);
        ImGui::InputTextWithHint("##knowfilter", "filter: name, role or id", filter, sizeof filter);
        const std::vector<int> vis = filteredAgents(sc, filter);
        auto setAll = [&](bool knows) {
            pe.set(std::string(knows ? "everyone shown knows " : "nobody shown knows ") + fact.key,
                   [fi, vis, knows](sim::Scenario& s) {
                       for (int a : vis) sim::edit::setKnower(s, fi, a, knows);
                   });
        };
        ImGui::SameLine();
        if (ImGui::Button("all")) setAll(true);
        ed.items.note("facts/all");
        ImGui::SameLine();
        if (ImGui::Button("none")) setAll(false);
        ed.items.note("facts/none");
        fieldErrors(ed, at + "/known_by");
        ImGui::BeginChild("knowers", ImVec2(0, 0), true);
        ImGuiListClipper clipper;
        clipper.Begin(int(vis.size()));
        while (clipper.Step())
            for (int k = clipper.DisplayStart; k < clipper.DisplayEnd; ++k) {
                const int a = vis[size_t(k)];
                bool knows = std::binary_search(fact.knowers.begin(), fact.knowers.end(), a);
                ImGui::PushID(a);
                const std::string label = agentLabel(sc, a) + (sc.agents[size_t(a)].role.empty() ? "" : "  (" + sc.agents[size_t(a)].role + ")");
                if (ImGui::Checkbox(label.c_str(), &knows))
                    pe.set(agentLabel(sc, a) + (knows ? " knows " : " does not know ") + fact.key,
                           [fi, a, knows](sim::Scenario& s) { sim::edit::setKnower(s, fi, a, knows); });
                ImGui::PopID();
                if (ed.items.recording) ed.items.note("facts/knows " + std::to_string(sc.agents[size_t(a)].id));
            }
        if (vis.empty()) ImGui::TextDisabled(sc.agents.empty() ? "no agents yet" : "no agent matches the filter");
        ImGui::EndChild();
    }
    store->SetInt(selKey, fi);
    pe.commit(ed.doc);
    ImGui::End();
}

} // namespace crowd::ui

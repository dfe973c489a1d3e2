#include "app/gui/viewport_scene.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "app/gui/camera_control.h"
#include "render/snapshot_scene.h"
#include "sim/edit/edit.h"
#include "ui/editor.h"
#include "ui/panels.h"

namespace crowd::app {

using namespace crowd::sim;

namespace {

constexpr float kPi = 3.14159265358979f;
constexpr render::Color kEditorMark{1.0f, 0.85f, 0.2f, 0.9f};

void addNavmesh(const Snapshot& snap, render::RenderScene& scene) {
    for (const std::vector<Vec2>& poly : *snap.navPolygons) {
        render::SceneLine l;
        l.points = poly;
        l.closed = true;
        l.width = 0.04f;
        l.z = 0.03f;
        l.color = {0.1f, 0.75f, 0.3f, 0.8f};
        scene.lines.push_back(std::move(l));
    }
}

void addRing(Vec2 c, float r, render::RenderScene& scene) {
    render::SceneLine l;
    for (int s = 0; s < 40; ++s) l.points.push_back({c.x + r * std::cos(s * 2 * kPi / 40), c.y + r * std::sin(s * 2 * kPi / 40)});
    l.closed = true;
    l.width = 0.08f;
    l.z = 0.06f;
    l.color = kEditorMark;
    scene.lines.push_back(std::move(l));
}

// The plan view's metric grid over the part of the floor in view: fine lines every
// render::gridStep, bold ones at the next coarser step, each a constant width on screen.
void addGrid(const CameraControl& camera, const Scenario& sc, render::RenderScene& scene) {
    const render::ViewArea& area = camera.area();
    const render::WindowRect f = render::freeRect(area);
    const render::Camera cam = camera.camera();
    Rect seen{{1e30f, 1e30f}, {-1e30f, -1e30f}};
    for (float x : {f.x, f.x + f.w})
        for (float y : {f.y, f.y + f.h}) {
            Vec2 g;
            if (!render::floorUnderPixel(cam, int(std::lround(area.width)), int(std::lround(area.height)), x, y, &g)) return;
            seen.min.x = std::min(seen.min.x, g.x), seen.min.y = std::min(seen.min.y, g.y);
            seen.max.x = std::max(seen.max.x, g.x), seen.max.y = std::max(seen.max.y, g.y);
        }
    // The grid covers the scene's bounds and a margin of 5 m around them, where in view.
    const Rect& b = sc.bounds;
    const Rect r{{std::max(seen.min.x, b.min.x - 5), std::max(seen.min.y, b.min.y - 5)},
                 {std::min(seen.max.x, b.max.x + 5), std::min(seen.max.y, b.max.y + 5)}};
    if (r.min.x >= r.max.x || r.min.y >= r.max.y) return;
    const float unit = render::metresPerUnit(camera.orbit(), area);
    const float step = render::gridStep(unit), major = render::gridStep(unit, step / unit * 1.01f); // the next coarser step
    auto line = [&](Vec2 a, Vec2 c, bool bold) {
        render::SceneLine l;
        l.points = {a, c};
        l.width = unit * (bold ? 2.0f : 1.0f);
        l.z = 0.01f;
        l.color = bold ? render::Color{0.15f, 0.2f, 0.3f, 0.55f} : render::Color{0.2f, 0.25f, 0.35f, 0.3f};
        scene.lines.push_back(std::move(l));
    };
    auto isMajor = [&](float v) { return std::abs(v / major - std::round(v / major)) < 1e-3f; };
    for (float x = std::ceil(r.min.x / step) * step; x <= r.max.x; x += step) line({x, r.min.y}, {x, r.max.y}, isMajor(x));
    for (float y = std::ceil(r.min.y / step) * step; y <= r.max.y; y += step) line({r.min.x, y}, {r.max.x, y}, isMajor(y));
}

// The editor's marks: the wall being drawn with its segment to the cursor, where the
// placing tools would put a point, the measure tool's line, and the picked thing.
void addEditorMarks(const ui::EditorState& ed, render::RenderScene& scene) {
    if (!ed.wallDraft.empty()) {
        render::SceneLine l;
        l.points = ed.wallDraft;
        l.width = 0.12f;
        l.z = 0.05f;
        l.color = kEditorMark;
        scene.lines.push_back(std::move(l));
        if (ed.cursorOnFloor && ed.tool == ui::Tool::DrawWall) {
            render::SceneLine next;
            next.points = {ed.wallDraft.back(), ed.cursor};
            next.width = 0.06f;
            next.z = 0.05f;
            next.color = {1.0f, 0.95f, 0.6f, 0.8f};
            scene.lines.push_back(std::move(next));
        }
    }
    const bool placing = ed.tool != ui::Tool::Select && ed.tool != ui::Tool::Move;
    if (placing && ed.cursorOnFloor) addRing(ed.cursor, 0.15f, scene);
    if (!ed.measure.empty() && ed.tool == ui::Tool::Measure) {
        const Vec2 a = ed.measure[0];
        const Vec2 b = ed.measure.size() > 1 ? ed.measure[1] : ed.cursorOnFloor ? ed.cursor : a;
        render::SceneLine l;
        l.points = {a, b};
        l.width = 0.05f;
        l.z = 0.07f;
        l.color = {0.2f, 0.9f, 1.0f, 0.95f};
        scene.lines.push_back(std::move(l));
        render::SceneText t;
        t.x = (a.x + b.x) / 2, t.y = (a.y + b.y) / 2, t.z = 0.1f;
        char text[32];
        std::snprintf(text, sizeof text, "%.2f m", sim::length(b - a));
        t.text = text;
        t.emphasis = true;
        scene.texts.push_back(std::move(t));
    }
    if (ed.pick == ui::Pick::None) return;
    const Scenario& doc = ed.doc.current();
    const int k = ed.pickIndex;
    if (k < 0) return;
    if (ed.pick == ui::Pick::Location && k < int(doc.locations.size())) {
        addRing(doc.locations[k].position, doc.locations[k].radius + 0.2f, scene);
    } else if (ed.pick == ui::Pick::Obstacle && k < int(doc.obstacles.size())) {
        addRing(doc.obstacles[k].center, 0.5f * std::hypot(doc.obstacles[k].size.x, doc.obstacles[k].size.y) + 0.2f, scene);
    } else if (ed.pick == ui::Pick::Object && k < int(doc.objects.size())) {
        addRing(doc.objects[k].position, 0.5f, scene);
    } else if (ed.pick == ui::Pick::Wall && k < int(doc.walls.size())) {
        render::SceneLine l;
        l.points = doc.walls[k].points;
        l.width = doc.walls[k].thickness + 0.15f;
        l.z = 0.06f;
        l.color = {1.0f, 0.85f, 0.2f, 0.7f};
        scene.lines.push_back(std::move(l));
    }
}

} // namespace

std::vector<render::LegendEntry> viewLegendEntries(const Snapshot& snap, const ui::UiState& ui) {
    // Only what colorLegend counts is copied from the snapshot (not a whole drawable state).
    // It runs every UI frame: what each agent knows only when the colours show it.
    const render::SceneOptions so = viewSceneOptions(ui);
    SimState s;
    s.active = snap.active;
    s.locationOpen = snap.locationOpen;
    if (so.colorBy == render::ColorBy::Knows) {
        s.knows.resize(snap.agentCount());
        for (size_t i = 0; i < snap.agentCount(); ++i)
            if (snap.minds[i]) s.knows[i] = snap.minds[i]->knows;
    }
    return render::colorLegend(*snap.scenario, s, so);
}

render::SceneOptions viewSceneOptions(const ui::UiState& ui) {
    render::SceneOptions so;
    so.colorBy = render::ColorBy(std::clamp(ui.colorBy, 0, 4));
    so.knowsFact = ui.knowsFact;
    so.selectedAgent = ui.selected;
    so.paths = ui.overlays.paths;
    so.goals = ui.overlays.goals;
    so.locations = ui.overlays.locations;
    so.cohesionLinks = ui.overlays.cohesionLinks;
    so.dialogGroups = ui.overlays.dialogGroups;
    so.speechBubbles = ui.overlays.speechBubbles;
    so.idLabels = ui.overlays.idLabels;
    return so;
}

void showOverlays(const std::string& show, ui::UiState& ui) {
    if (!show.empty()) ui.overlays = ui::Overlays{false, false, false, false, false, false, false, false, false};
    for (size_t at = 0; at < show.size() && show != "none";) {
        const size_t end = std::min(show.find(',', at), show.size());
        const std::string what = show.substr(at, end - at);
        at = end + 1;
        bool* flag = what == "paths" ? &ui.overlays.paths : what == "goals" ? &ui.overlays.goals
                   : what == "links" ? &ui.overlays.cohesionLinks : what == "groups" ? &ui.overlays.dialogGroups
                   : what == "trails" ? &ui.overlays.trails : what == "labels" ? &ui.overlays.idLabels
                   : what == "bubbles" ? &ui.overlays.speechBubbles : what == "navmesh" ? &ui.overlays.navmesh
                   : what == "locations" ? &ui.overlays.locations : nullptr;
        if (flag) *flag = true;
        else ui.message(1, "--show: no overlay '" + what + "' (paths, goals, links, groups, trails, labels, bubbles, navmesh, locations)");
    }
}

ViewportScene::ViewportScene() : mTrails(std::make_unique<render::Trails>(150)) {}

ViewportScene::~ViewportScene() = default;

render::RenderScene ViewportScene::build(const Snapshot& snap, const ui::UiState& ui, const ui::EditorState& ed,
                                         const CameraControl& camera) {
    const Scenario& sc = *snap.scenario;
    // A rebuilt run (reset, new scene) starts its trails afresh; a point every 10 frames.
    // An edit that renumbers agents: their trails would be drawn behind others.
    std::vector<int> ids(sc.agents.size());
    for (size_t i = 0; i < ids.size(); ++i) ids[i] = sc.agents[i].id;
    if (mTrailGeneration != snap.status.generation || ids != mTrailIds) {
        *mTrails = render::Trails(150);
        mTrailGeneration = snap.status.generation;
        mTrailIds = std::move(ids);
    }
    render::SceneOptions so = viewSceneOptions(ui);
    const SimState drawable = render::drawableState(snap, so.colorBy == render::ColorBy::Knows);
    if (snap.frame / 10 != mTrailFrame) mTrails->record(drawable), mTrailFrame = snap.frame / 10;
    so.trails = ui.overlays.trails ? mTrails.get() : nullptr;
    so.env = sc.envMesh;
    render::RenderScene scene = render::buildRenderScene(sc, drawable, so);
    if (ui.overlays.navmesh && snap.navPolygons) addNavmesh(snap, scene);
    if (ui.planView) addGrid(camera, sc, scene);
    addEditorMarks(ed, scene);
    render::orderTextsForDeclutter(scene, camera.orbit().target.x, camera.orbit().target.y);
    return scene;
}

} // namespace crowd::app

#include "render/snapshot_scene.h"

namespace crowd::render {

sim::SimState drawableState(const sim::Snapshot& snap, bool knows) {
    sim::SimState s;
    const size_t n = snap.agentCount();
    s.frame = snap.frame;
    s.pos = snap.pos;
    s.vel = snap.vel;
    s.goal = snap.goal;
    s.active = snap.active;
    s.arrived = snap.arrived;
    s.stuck = snap.stuck;
    s.steer = snap.steer;
    s.cohesion = snap.cohesion;
    s.path.resize(n);
    s.lastDialog.resize(n);
    s.lastDialogFrame.assign(n, -1);
    s.knows.resize(n);
    for (size_t i = 0; i < n; ++i) {
        s.path[i].points = snap.path[i]; // the remaining waypoints: walking to the first
        if (const auto& m = snap.minds[i]) {
            s.lastDialog[i] = m->lastDialog;
            s.lastDialogFrame[i] = m->lastDialogFrame;
            if (knows) s.knows[i] = m->knows;
        }
    }
    s.environmentText = snap.environmentText;
    s.objects = snap.objects;
    s.locationOpen = snap.locationOpen;
    s.counters = snap.counters;
    return s;
}

RenderScene buildRenderScene(const sim::Snapshot& snap, const SceneOptions& options) {
    return buildRenderScene(*snap.scenario, drawableState(snap, options.colorBy == ColorBy::Knows), options);
}

} // namespace crowd::render

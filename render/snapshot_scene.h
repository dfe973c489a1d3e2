// Render scenes from immutable snapshots (the desktop app's view of a running world).
#pragma once

#include "render/render_scene.h"
#include "sim/world/snapshot.h"

namespace crowd::render {

/// The parts of a SimState the render-scene builder and Trails read, filled from a
/// snapshot (positions, velocities, goals, flags, remaining paths, cohesion, latest
/// dialogs, objects, open locations; what each agent knows only with `knows`, for
/// ColorBy::Knows: copying every agent's facts each frame is waste otherwise). Not a state
/// to step.
sim::SimState drawableState(const sim::Snapshot& snap, bool knows = false);

/// buildRenderScene() of a snapshot.
RenderScene buildRenderScene(const sim::Snapshot& snap, const SceneOptions& options = {});

} // namespace crowd::render

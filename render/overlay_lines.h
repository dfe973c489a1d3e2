// The overlay lines (RenderScene::lines: paths, goals, cohesion links, dialog rings, trails)
// as flat ribbons on their planes, rebuilt per draw with their points thinned out by screen
// size. Internal to crowd_render (renderer.cpp); nothing outside render/ includes this. No GL
// calls: the renderer draws `lineVerts` with the flat program.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/fwd.hpp>

#include "render/meshes.h"
#include "render/render_scene.h"

namespace crowd::render {

/// An uploaded SceneLine: its points are [first, first + count) of one shared array.
struct LineRef {
    uint32_t first = 0, count = 0;
    float width = 0.05f, z = 0.02f; ///< [m]
    bool closed = false;
    Color color;
};

/// The uploaded lines and the ribbons of the last draw.
struct OverlayLines {
    std::vector<sim::Vec2> linePoints; // of every uploaded line, back to back
    std::vector<LineRef> lines;
    std::vector<sim::Vec2> keptPoints; // per line and draw: the points far enough apart
    std::vector<FlatVertex> lineVerts; // per draw

    /// Keeps the lines of two points or more.
    void upload(const std::vector<SceneLine>& sceneLines);
    /// lineVerts for the uploaded lines seen through `vp` in a w x h viewport [px]. Points
    /// closer on screen than a few pixels to the previous one kept are dropped: a dialog
    /// ring around each of a thousand agents seen from afar is a few pixels across, and
    /// 18 segments there cost vertex work but draw the same octagon as 8.
    void buildRibbons(const glm::mat4& vp, int w, int h);
};

} // namespace crowd::render

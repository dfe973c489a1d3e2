// The video's heads-up overlay (`crowdsim run --video`): the simulated time, the frame and
// the scene's name in the top-left corner, a legend of what the colours mean along the
// bottom, as screen panels of a RenderScene. Plain data, no GL: built and tested anywhere.
#pragma once

#include <string>

#include "render/render_scene.h"

namespace crowd::render {

/// What the overlay shows and how big.
struct HudOptions {
    int width = 1280, height = 720; ///< The frame [px].
    float scale = 2;                ///< Glyph scale (multiples of the 6x7 px glyph). [Limit: >= 1]
    bool legend = true;             ///< The colour legend (colorLegend()).
    int followId = -1;              ///< Scenario id of the agent the camera follows; -1: none.
};

/// Where the overlay's panels are [px, y down]; empty (all 0) when not drawn.
struct HudLayout {
    ScreenRect clock;  ///< Time, frame, scene name (and the followed agent).
    ScreenRect legend; ///< Colour legend.
};

/// Adds the clock panel and the legend of `options` (the options `scene` was built with) to
/// `scene`'s screen rectangles and texts.
HudLayout addVideoHud(RenderScene& scene, const sim::Scenario& sc, const sim::SimState& s,
                      const SceneOptions& options, const HudOptions& hud);

/// `seconds` as minutes, seconds and tenths, "mm:ss.s" (rounded to the tenth; minutes go on
/// past 99).
std::string clockText(double seconds);

} // namespace crowd::render

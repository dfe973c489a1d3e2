// The render scene (DESIGN §9): plain data the renderer draws, built from a scenario and a
// state (later from an immutable snapshot). Nothing here refers to GL, so scenes can be
// built, compared and tested without a context, on any thread.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "sim/scenario/env_mesh.h"
#include "sim/scenario/scenario.h"

namespace crowd::sim {
struct SimState;
}

namespace crowd::render {

/// Linear RGBA colour, each channel 0..1.
struct Color {
    float r = 1, g = 1, b = 1, a = 1;
};

/// What a pixel of the ID attachment holds: kind in the top 4 bits, index in the rest.
/// 0 is "nothing" (sky, floor).
namespace pick {
inline constexpr uint32_t kNone = 0;
inline constexpr uint32_t kAgent = 1u << 28;    ///< + agent index
inline constexpr uint32_t kObject = 2u << 28;   ///< + index into SimState::objects
inline constexpr uint32_t kObstacle = 3u << 28; ///< + index into Scenario::obstacles
inline constexpr uint32_t kWall = 4u << 28;     ///< + index into Scenario::walls
inline constexpr uint32_t kEnv = 5u << 28;      ///< + environment primitive index
inline constexpr uint32_t kIndexMask = (1u << 28) - 1;
inline constexpr uint32_t kKindMask = ~kIndexMask;
} // namespace pick

/// A box standing on (or lifted above) the floor: floors, wall segments, obstacles, frames.
struct SceneBox {
    sim::Vec2 center;     ///< Footprint centre [m].
    sim::Vec2 size;       ///< Full extent along its local x and y [m].
    float rotation = 0;   ///< Counter-clockwise about the vertical axis [radians].
    float bottom = 0;     ///< Height of its underside [m].
    float height = 1;     ///< [m]
    Color color;
    uint32_t id = pick::kNone;
};

/// A scene object drawn as a framed picture (paintings) at its elevation and facing.
struct ScenePicture {
    sim::Vec2 position;    ///< Centre on the floor plan [m].
    float elevation = 1.5; ///< Height of its centre [m].
    float facing = 0;      ///< Direction its front faces, CCW from +x [radians].
    float width = 1, height = 1; ///< [m]
    float tilt = 0;        ///< Backwards lean about its bottom edge [radians]; pi/2 lies flat
                           ///< face up (a fallen painting).
    Color canvas;          ///< Dominant colour of its procedural canvas.
    Color accent;          ///< Second colour of the canvas pattern.
    uint32_t id = pick::kNone;
};

/// One agent.
struct SceneAgent {
    sim::Vec2 position;  ///< [m]
    sim::Vec2 heading{1, 0}; ///< Unit direction it faces.
    float radius = 0.25f; ///< Body radius [m].
    Color color;
    int index = -1;      ///< Agent index (ID attachment: pick::kAgent + index).
    int id = 0;          ///< Scenario id (labels).
};

/// A coloured line on (or just above) the floor, drawn as a flat ribbon.
struct SceneLine {
    std::vector<sim::Vec2> points; ///< Polyline [m].
    float width = 0.05f;          ///< Ribbon width [m].
    float z = 0.02f;              ///< Height above the floor [m].
    bool closed = false;          ///< Joins the last point to the first.
    Color color;
};

/// Text anchored at a world point, drawn in screen space above it.
struct SceneText {
    float x = 0, y = 0, z = 2.0f; ///< Anchor [m].
    std::string text;
    Color color{1, 1, 1, 1};
    bool bubble = false; ///< A speech bubble: a light box behind dark text, with a tail.
    /// Drawn larger, dark on a bright box, and first when decluttered (the followed agent).
    bool emphasis = false;
};

/// A filled rectangle in screen space over the picture: the panels behind the video's clock
/// and legend, the legend's swatches.
struct ScreenRect {
    float x0 = 0, y0 = 0, x1 = 0, y1 = 0; ///< Corners [px from the frame's top-left, y down].
    Color color;
};

/// One line of text in screen space over the picture, drawn after the screen rectangles and
/// never decluttered: world texts that would overlap a screen rectangle are left out instead
/// (DrawOptions::declutterText).
struct ScreenText {
    float x = 0, y = 0; ///< Top-left corner of the text [px from the frame's top-left, y down].
    std::string text;   ///< Printable ASCII; anything else is drawn as '?'.
    Color color{1, 1, 1, 1};
    float scale = 2;    ///< Multiples of the 6x7 px stb_easy_font glyph. [Limit: >= 0.5]
};

/// Width [px] the renderer gives one line of `text` at glyph scale `scale` (the same
/// characters and advances as SceneText and ScreenText), for laying out screen panels.
float textWidth(const std::string& text, float scale);

/// Where one environment-mesh primitive is drawn and what its pixels are in the ID
/// attachment. Primitives of a node named like a scene object follow that object's state.
struct EnvPlacement {
    float model[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}; ///< Column-major.
    uint32_t id = pick::kNone; ///< pick::kObject + object, else pick::kEnv + primitive.
};

/// Everything the renderer draws, in world coordinates (x east, y north, z up, metres).
struct RenderScene {
    sim::Rect bounds;                    ///< World extent [m] (overview cameras frame it).
    std::vector<SceneBox> boxes;         ///< Floors, walls, obstacles.
    std::vector<ScenePicture> pictures;  ///< Paintings and other scene objects.
    std::shared_ptr<const sim::EnvMesh> env; ///< Optional glTF environment; when set, it
                                             ///< replaces the floor, wall and obstacle boxes.
    std::vector<EnvPlacement> envPlacements; ///< One per env primitive.
    std::vector<SceneAgent> agents;
    std::vector<SceneLine> lines;        ///< Overlays: paths, goals, links, groups, trails.
    std::vector<SceneText> texts;        ///< Overlays: id labels, speech bubbles, names.
    std::vector<ScreenRect> screenRects; ///< Heads-up panels (the video's clock and legend).
    std::vector<ScreenText> screenTexts; ///< Their texts, drawn over everything.
};

/// What agents are coloured by.
enum class ColorBy : uint8_t {
    Role,  ///< Staff, visitors and other roles each their own colour.
    State, ///< Walking, standing, arrived at the goal, talking.
    Group, ///< Walking groups (cohesion links both ways) share a colour; loners grey.
    Mbti,  ///< Personality: a hue per temperament (NT, NF, SJ, SP), a shade per type.
    Knows, ///< Who knows fact SceneOptions::knowsFact (green) and who does not (grey).
};

/// Past positions of every agent for trail overlays: the caller records a state every few
/// frames; the builder reads it. Bounded ring per agent.
class Trails {
public:
    /// `capacity`: points kept per agent [Limit: 2..10000].
    explicit Trails(int capacity = 100) : mCapacity(capacity < 2 ? 2 : capacity) {}
    /// Appends the position of every active agent.
    void record(const sim::SimState& s);
    /// Agent i's points, oldest first.
    std::vector<sim::Vec2> points(int agent) const;
    int agents() const { return int(mRings.size()); }

private:
    int mCapacity;
    std::vector<std::vector<sim::Vec2>> mRings;
    std::vector<int> mHeads;
};

/// Which overlays the builder adds.
struct SceneOptions {
    ColorBy colorBy = ColorBy::Role;
    bool paths = false;          ///< Each agent's remaining path corridor.
    bool goals = false;          ///< A ring at each walking agent's goal location.
    bool locations = true;       ///< A faint ring and the name of every location.
    bool cohesionLinks = false;  ///< Lines to each agent's cohesion neighbours.
    bool dialogGroups = true;    ///< A ring of the dialog radius around each dialog group.
    bool speechBubbles = true;   ///< Each agent's latest line while its dialog is recent.
    bool idLabels = true;        ///< Each agent's scenario id above its head.
    bool objectLabels = false;   ///< Each scene object's name.
    /// Agent index whose id label is emphasised (SceneText::emphasis) and names it as well;
    /// -1: none.
    int emphasisAgent = -1;
    /// Agent index drawn highlighted: a white ring on a dark one at its feet and its body
    /// lightened, so it stands out in a crowd of its colour; -1: none.
    int selectedAgent = -1;
    /// Fact index ColorBy::Knows shows (-1 or out of range: nobody knows it).
    int knowsFact = -1;
    /// Bubbles show for this many frames after the dialog; <= 0 means the scenario's
    /// decision interval (until the next tick).
    int bubbleFrames = 0;
    const Trails* trails = nullptr; ///< Draws trails when set.
    std::shared_ptr<const sim::EnvMesh> env; ///< Environment mesh to draw, or null.
    /// Longest speech-bubble text [characters]; longer lines are cut with "...".
    int bubbleChars = 60;
    /// Height of the outer walls drawn along Scenario::bounds [m]; <= 0: the tallest
    /// scenario wall (at least 2.5 m). Overviews use low ones so they hide less.
    float outerWallHeight = 0;
};

/// Builds the render scene of a scenario in a state. Pure function of its arguments.
RenderScene buildRenderScene(const sim::Scenario& sc, const sim::SimState& s,
                             const SceneOptions& options = {});

/// Orders `scene.texts` for DrawOptions::declutterText, which draws texts in their order and
/// leaves out any that would overlap one drawn already: the emphasised text, then speech
/// bubbles, then labels,
/// each nearest the point (x, y) [m] first (the camera's target), so what the viewer looks
/// at keeps its texts and a big crowd's texts cost what the screen holds. The desktop
/// viewport and the video both use it.
void orderTextsForDeclutter(RenderScene& scene, float x, float y);

/// One entry of a colour legend: a swatch of `color` (a filled square for agent colours; a
/// ring, with the alpha it is drawn with on the floor, for overlays drawn as rings) and
/// what it means. Alpha 0: no swatch (a count of entries left out).
struct LegendEntry {
    Color color;
    std::string label;
    bool ring = false;
};

/// What the colours of buildRenderScene(sc, s, options) mean: an entry per agent colour of
/// options.colorBy (per role colour: roles sharing one, as staff and visitor roles do, are
/// one entry; at most 8, the rest counted), then the overlays it draws as coloured
/// rings (dialog groups, goals, locations; closed locations while one is closed in `s`).
/// Written beside the colouring so the two cannot disagree.
std::vector<LegendEntry> colorLegend(const sim::Scenario& sc, const sim::SimState& s,
                                     const SceneOptions& options);

/// The colour of role `role`: orange for roles naming "staff", blue for "visitor", else a
/// stable colour from the name's hash.
Color roleColor(const std::string& role);

} // namespace crowd::render

// First-person views (DESIGN §6, §9): each deciding agent's view from its eye, rendered in
// batches into one large offscreen framebuffer (one viewport per view), with a colour and
// an ID attachment. The ID attachment gives the visible set with true occlusion, in the
// geometric perception's type; the colour goes to vision-capable minds as PNG.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "render/image.h"
#include "render/render_scene.h"
#include "sim/perception/perception.h"
#include "sim/perception/view_source.h"

namespace crowd::render {

/// How first-person views are made.
struct VisionOptions {
    int width = 160, height = 120; ///< One view [px]. [Limit: 16..2048 each]
    /// Horizontal field of view [degrees]; 0 takes PerceptionParams::fovDeg. A perspective
    /// view cannot be wider than 160, so wider fields are narrowed to 160. [Limit: 0..160]
    float fovDeg = 0;
    float eyeHeight = 1.6f; ///< Above the floor [m]. [Limit: 0.2..5]
    int minPixels = 1;      ///< Pixels of the ID attachment that make a thing seen. [Limit: >= 1]
    int pngLevel = 1;       ///< zlib level of the PNGs (1 fast .. 9 small).
    int atlasSize = 2048;   ///< Side of the batch framebuffer [px]; views per batch =
                            ///< (atlasSize / width) * (atlasSize / height). [Limit: 64..8192]
    bool encodeThread = true; ///< Encode PNGs on a second thread while the next batch renders.
    /// When set, every rendered view is also written as DIR/f<frame>_a<agent id>.png.
    std::string saveDir;
    SceneOptions scene;     ///< What is drawn (agents coloured by role; no overlays).
    /// Render in the GL context current on the calling thread (the desktop app's vision
    /// thread, in a hidden window's context) instead of an OSMesa context of its own. Then
    /// create(), render*() and the destructor must all run with that context current.
    bool currentContext = false;
};

/// One view's raw output, for tests and benchmarks.
struct ViewPixels {
    int agent = -1;
    Pixels color;                 ///< RGB, rows from the top.
    std::vector<uint32_t> ids;    ///< pick:: IDs, rows from the top.
};

/// Renders first-person views through its own OSMesa context (made current on the calling
/// thread inside each call), or the caller's (VisionOptions::currentContext). Implements
/// sim::ViewSource.
///
/// What the ID attachment yields, per view: agents and scene objects with at least
/// minPixels pixels, and obstacles likewise (true occlusion, agents occlude too);
/// distances and bearings are then computed from the state exactly as the geometric
/// perception does (centre to centre; nearest point of an obstacle). The far plane and a
/// centre distance check both apply PerceptionParams::range. Locations are not drawn, so
/// they come from the geometric line-of-sight test (sim::sees). Lists are sorted and capped
/// as sim/perception/perception.h documents.
class VisionRenderer : public sim::ViewSource {
public:
    /// Null with `error` set when no GL context can be made.
    static std::unique_ptr<VisionRenderer> create(const VisionOptions& options, std::string* error);
    ~VisionRenderer() override;

    bool render(const sim::Scenario& sc, const sim::SimState& s, const sim::PerceptionParams& params,
                const std::vector<int>& agents, bool images, std::vector<sim::RenderedView>& out,
                std::string* error) override;

    /// As render(), and also returns each view's colour and IDs (tests, the agreement
    /// report, the benchmark).
    bool renderDetailed(const sim::Scenario& sc, const sim::SimState& s,
                        const sim::PerceptionParams& params, const std::vector<int>& agents,
                        bool images, std::vector<sim::RenderedView>& out,
                        std::vector<ViewPixels>* pixels, std::string* error);

    /// Sets the environment mesh drawn instead of the scenario's primitives (null: none).
    void setEnvironment(std::shared_ptr<const sim::EnvMesh> env);
    const VisionOptions& options() const { return mOptions; }
    /// Views rendered so far.
    long long viewsRendered() const { return mViews; }

private:
    VisionRenderer() = default;
    struct Impl;
    std::unique_ptr<Impl> mImpl;
    VisionOptions mOptions;
    long long mViews = 0;
};

/// Fills `out` (for `agent`) from the IDs of its view, as VisionRenderer does.
/// `geometry` serves the locations (not drawn).
void perceptionFromIds(const sim::Scenario& sc, const sim::SightGeometry& geometry,
                       const sim::SimState& s, const sim::PerceptionParams& params, int agent,
                       const std::vector<uint32_t>& ids, int minPixels, sim::Perception& out);

} // namespace crowd::render

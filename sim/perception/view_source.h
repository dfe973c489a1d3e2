// The seam between the simulation and a renderer of first-person views (DESIGN §6, §9).
// sim/ only declares it; render/ implements it with an offscreen framebuffer and an ID
// attachment. When a World has a view source, the agents deciding at a tick perceive
// through it (true occlusion) and their movement requests carry the image for
// vision-capable minds; without one, the geometric perception of sim/perception/perception.h is used.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "sim/perception/perception.h"

namespace crowd::sim {

/// A PNG-encoded image, shared between a request, its record and the run folder.
struct Image {
    int width = 0, height = 0; ///< [px]
    std::vector<uint8_t> png;  ///< The PNG file's bytes.
};

/// One agent's rendered first-person view.
struct RenderedView {
    int agent = -1;                     ///< Agent index.
    Perception perception;              ///< The visible set read from the ID attachment.
    std::shared_ptr<const Image> image; ///< Null when images were not asked for.
};

/// Renders first-person views. Thread rule: called only from the sim thread, at decision
/// ticks; an implementation that renders elsewhere (its own GL context on another thread)
/// must still return the finished views before render() returns, so results never depend
/// on timing.
class ViewSource {
public:
    virtual ~ViewSource() = default;
    /// Renders the views of `agents` (indices, ascending) from state `s` into out[k] for
    /// agents[k]; `params` gives range, field of view and the most agents listed, as for the
    /// geometric perception. `images`: also encode the colour image. Returns false with
    /// `error` set when it cannot render; the world then falls back to the geometric
    /// perception for this tick and counts the failure (Counters::viewFailures).
    virtual bool render(const Scenario& sc, const SimState& s, const PerceptionParams& params,
                        const std::vector<int>& agents, bool images, std::vector<RenderedView>& out,
                        std::string* error) = 0;
};

} // namespace crowd::sim

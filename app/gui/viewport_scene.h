// What the 3D view shows each UI frame: the snapshot's crowd with the overlays the View
// menu (or --show) turns on, the navmesh, the plan view's metric grid, the editor's wall
// being drawn (with its segment to the cursor), the measure tool's line and the thing it
// picked, and the texts in the order the renderer's decluttering keeps them. Thread rule:
// main thread only.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>
#include <string>

namespace crowd::render {
struct RenderScene;
struct SceneOptions;
struct LegendEntry;
class Trails;
} // namespace crowd::render
namespace crowd::sim {
struct Snapshot;
}
namespace crowd::ui {
struct EditorState;
struct UiState;
} // namespace crowd::ui

namespace crowd::app {

class CameraControl;

/// Turns on the overlays `show` names (--show: comma-separated, "none": none; empty: the
/// defaults stay); an unknown name is a warning in the status line.
void showOverlays(const std::string& show, ui::UiState& ui);
/// The render options the View menu sets (colouring, the selected agent, overlays), for
/// the view and its legend alike; trails and the environment are the caller's.
render::SceneOptions viewSceneOptions(const ui::UiState& ui);
/// The legend of what the view draws for `snap` with the View menu's options.
std::vector<render::LegendEntry> viewLegendEntries(const sim::Snapshot& snap, const ui::UiState& ui);

class ViewportScene {
public:
    ViewportScene();
    ~ViewportScene();
    /// The render scene of `snap` seen by `camera`; texts nearest its target come first.
    render::RenderScene build(const sim::Snapshot& snap, const ui::UiState& ui, const ui::EditorState& ed,
                              const CameraControl& camera);

private:
    std::unique_ptr<render::Trails> mTrails;
    int64_t mTrailFrame = -1;
    uint64_t mTrailGeneration = ~0ull;
    std::vector<int> mTrailIds; ///< Agent ids the trails are indexed by (an edit may renumber them).
};

} // namespace crowd::app

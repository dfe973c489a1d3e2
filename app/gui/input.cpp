#include "app/gui/input.h"

#include <imgui.h>

#include "app/gui/camera_control.h"
#include "app/gui/keys.h"
#include "app/gui/viewport.h"
#include "render/renderer.h"
#include "sim/world/runner.h"
#include "ui/editor.h"
#include "ui/panels.h"

namespace crowd::app {

bool uiHasMouse() {
    const ImGuiIO& io = ImGui::GetIO();
    if (!io.WantCaptureMouse) return false;
    // Dear ImGui claims every click while a popup is open, also the one on the empty view
    // that closes it; that click was swallowed.
    return ImGui::IsWindowHovered(ImGuiHoveredFlags_AnyWindow | ImGuiHoveredFlags_AllowWhenBlockedByPopup) ||
           ImGui::IsAnyItemActive();
}

Pointer ViewportInput::mouse(const WindowSize& size, CameraControl& camera, ui::EditorState& ed, ui::UiState& ui) {
    const ImGuiIO& io = ImGui::GetIO();
    const bool known = io.MousePos.x > -1e30f && io.MousePos.y > -1e30f;
    Pointer p;
    p.x = known ? double(io.MousePos.x) : -1, p.y = known ? double(io.MousePos.y) : -1;
    p.px = int(p.x * size.scaleX()), p.py = size.fbHeight - 1 - int(p.y * size.scaleY());
    // The editor's viewport tools come first; what they use, the camera ignores.
    ed.cursorOnFloor = false; // until the editor's tools see the floor under the mouse
    if (!uiHasMouse() || ed.dragging) {
        sim::Vec2 ground;
        const render::Camera cam = camera.camera();
        if (known && render::floorUnderPixel(cam, size.width, size.height, float(p.x), float(p.y), &ground))
            p.editorUsed = ui::editorViewport(ed, ui, ground, ui.hovered, ImGui::IsMouseClicked(ImGuiMouseButton_Left),
                                              ImGui::IsMouseDown(ImGuiMouseButton_Left),
                                              ImGui::IsMouseReleased(ImGuiMouseButton_Left));
    }
    p.click = camera.mouse(p.x, p.y, p.editorUsed, ui);
    return p;
}

void ViewportInput::shortcuts(const sim::Snapshot& snap, sim::SimRunner& runner, ui::UiState& ui) {
    if (ImGui::GetIO().WantCaptureKeyboard) return;
    if (ImGui::IsKeyPressed(key::kSpace)) snap.status.playing ? runner.pause() : runner.play();
    if (ImGui::IsKeyPressed(key::kT)) ui.topDown = !ui.topDown, ui.planView = false;
    if (ImGui::IsKeyPressed(key::kP)) ui.planView = !ui.planView, ui.topDown = false;
    if (ImGui::IsKeyPressed(key::kHome)) ui.frameRequested = true;
    if (ImGui::IsKeyPressed(key::kF)) ui.follow = !ui.follow;
    if (ImGui::IsKeyPressed(key::kPeriod)) runner.stepFrames(1);
}

void ViewportInput::pick(const Pointer& p, const Viewport& view, float scale, int uiFrame, const sim::Snapshot& snap,
                         const ui::EditorState& ed, ui::UiState& ui) {
    const int qx = int(float(p.px) * scale), qy = int(float(p.py) * scale);
    const bool look = p.click || p.x != mLastX || p.y != mLastY || uiFrame % 6 == 0;
    mLastX = p.x, mLastY = p.y;
    if (uiHasMouse()) {
        ui.hovered = -1;
    } else if (look && qx >= 0 && qy >= 0 && qx < view.width() && qy < view.height()) {
        const uint32_t id = view.idAt(qx, qy);
        ui.hovered = (id & render::pick::kKindMask) == render::pick::kAgent ? int(id & render::pick::kIndexMask) : -1;
        if (p.click && !p.editorUsed && ed.tool == ui::Tool::Select) {
            ui.selected = ui.hovered;
            ui.selectedGeneration = snap.status.generation;
        }
    }
}

} // namespace crowd::app

#include "app/gui/camera_control.h"

#include <imgui.h>

#include <algorithm>
#include <cmath>

#include "render/renderer.h"
#include "sim/world/snapshot.h"
#include "ui/panels.h"

namespace crowd::app {

namespace {
constexpr float kPi = 3.14159265358979f;
}

render::Camera CameraControl::camera(float aspect) const {
    render::Camera c;
    const float p = mPitch * kPi / 180, y = mYaw * kPi / 180;
    c.target[0] = mTx, c.target[1] = mTy, c.target[2] = 0;
    c.eye[0] = mTx + mDistance * std::cos(p) * std::cos(y);
    c.eye[1] = mTy + mDistance * std::cos(p) * std::sin(y);
    c.eye[2] = mDistance * std::sin(p);
    if (mPitch > 89.0f) c.up[0] = -std::sin(y), c.up[1] = std::cos(y), c.up[2] = 0; // top-down: north up
    (void)aspect;
    c.fovYDeg = 45;
    c.farZ = std::max(500.0f, mDistance * 4);
    return c;
}

void CameraControl::frame(const sim::Rect& b) {
    mTx = (b.min.x + b.max.x) / 2, mTy = (b.min.y + b.max.y) / 2;
    mDistance = std::max(b.max.x - b.min.x, b.max.y - b.min.y) * 1.25f;
    mFramed[0] = b.min.x, mFramed[1] = b.min.y, mFramed[2] = b.max.x, mFramed[3] = b.max.y;
}

void CameraControl::keepFramed(const sim::Rect& b) {
    if (b.min.x != mFramed[0] || b.min.y != mFramed[1] || b.max.x != mFramed[2] || b.max.y != mFramed[3]) frame(b);
}

bool CameraControl::mouse(double mx, double my, bool editorUsed, ui::UiState& ui) {
    const ImGuiIO& io = ImGui::GetIO();
    if (editorUsed) mDragging = false;
    if (!io.WantCaptureMouse && !editorUsed) {
        if (ImGui::IsMouseClicked(ImGuiMouseButton_Left)) mDragging = true, mDragMoved = false, mDragX = mx, mDragY = my;
        if (io.MouseWheel != 0) mDistance = std::clamp(mDistance * std::pow(0.9f, io.MouseWheel), 2.0f, 800.0f);
    }
    if (!mDragging) return false;
    const float dx = float(mx - mDragX), dy = float(my - mDragY);
    if (std::abs(dx) + std::abs(dy) > 3) mDragMoved = true;
    if (mDragMoved) {
        if (io.KeyShift || ImGui::IsMouseDown(ImGuiMouseButton_Middle)) { // pan
            const float k = mDistance * 0.0015f, y = mYaw * kPi / 180;
            mTx += k * (dx * std::sin(y) + dy * std::cos(y));
            mTy += k * (-dx * std::cos(y) + dy * std::sin(y));
            ui.follow = false;
        } else if (!ui.topDown) { // orbit
            mYaw -= dx * 0.3f;
            mPitch = std::clamp(mPitch + dy * 0.3f, 5.0f, 89.0f);
        }
        mDragX = mx, mDragY = my;
    }
    if (ImGui::IsMouseDown(ImGuiMouseButton_Left)) return false;
    mDragging = false;
    return !mDragMoved;
}

void CameraControl::track(const sim::Snapshot& snap, ui::UiState& ui) {
    if (ui.topDown) mPitch = 89.9f;
    else if (mPitch > 89.0f) mPitch = 60;
    if (ui.follow && ui.selected >= 0 && ui.selected < int(snap.agentCount()))
        mTx = snap.pos[ui.selected].x, mTy = snap.pos[ui.selected].y;
    if (ui.focusGroupAgent >= 0 && ui.focusGroupAgent < int(snap.agentCount())) {
        mTx = snap.pos[ui.focusGroupAgent].x, mTy = snap.pos[ui.focusGroupAgent].y;
        mDistance = std::min(mDistance, 15.0f);
        ui.focusGroupAgent = -1;
    }
}

} // namespace crowd::app

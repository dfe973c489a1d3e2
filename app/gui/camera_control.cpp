#include "app/gui/camera_control.h"
#include "app/gui/input.h"

#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "render/renderer.h"
#include "sim/world/snapshot.h"
#include "ui/panels.h"

namespace crowd::app {

namespace {
// A press that moves less than this is a click, not a drag [window units].
constexpr double kClickSlop = 3;
// Zoom per wheel notch (10% nearer).
constexpr float kWheelStep = 0.9f;
// How near a double-click or a focused group brings the camera at most [m].
constexpr float kFocusDistance = 15;
} // namespace

std::string CameraControl::describe() const {
    const render::WindowRect f = render::freeRect(mArea);
    const char* mode = mOrbit.mode == render::ViewMode::Plan ? "plan" : mOrbit.mode == render::ViewMode::TopDown ? "top-down" : "orbit";
    char text[256];
    std::snprintf(text, sizeof text, "%s view, target %.2f %.2f m, distance %.2f m, yaw %.1f, pitch %.1f; free part %.0f %.0f %.0f %.0f of %.0f x %.0f",
                  mode, mOrbit.target.x, mOrbit.target.y, mOrbit.distance, mOrbit.yawDeg, mOrbit.pitchDeg, f.x, f.y, f.w, f.h,
                  mArea.width, mArea.height);
    return text;
}

void CameraControl::setView(const render::ViewArea& area) {
    mArea = area;
    const render::WindowRect f = render::freeRect(area);
    const bool changed = f.x != mFramedIn.x || f.y != mFramedIn.y || f.w != mFramedIn.w || f.h != mFramedIn.h;
    if (mFramePending || (!mMoved && changed)) {
        render::frameBounds(mOrbit, mArea, mFramed);
        mFramePending = false, mFramedIn = f;
    }
}

void CameraControl::frame(const sim::Rect& b) {
    mFramed = b;
    mFramePending = true, mMoved = false;
    if (mArea.width > 1 && mArea.height > 1) setView(mArea);
}

void CameraControl::keepFramed(const sim::Rect& b) {
    if (b.min.x != mFramed.min.x || b.min.y != mFramed.min.y || b.max.x != mFramed.max.x || b.max.y != mFramed.max.y)
        frame(b);
}

bool CameraControl::mouse(double mx, double my, bool editorUsed, ui::UiState& ui) {
    const ImGuiIO& io = ImGui::GetIO();
    if (editorUsed) mDragging = false;
    const float x = float(mx), y = float(my);
    if (!uiHasMouse() && !editorUsed) {
        for (int b : {ImGuiMouseButton_Left, ImGuiMouseButton_Middle, ImGuiMouseButton_Right})
            if (!mDragging && ImGui::IsMouseClicked(b)) {
                mDragging = true, mDragMoved = false, mButton = b;
                mDragX = mPressX = mx, mDragY = mPressY = my;
                // Pans: shift, the middle or right button, or any drag in a straight-down view
                // (which has no orbit).
                mPanning = io.KeyShift || b != ImGuiMouseButton_Left || ui.topDown || ui.planView;
            }
        if (io.MouseWheel != 0) render::zoomAt(mOrbit, mArea, x, y, std::pow(kWheelStep, io.MouseWheel)), mMoved = true;
        if (ImGui::IsMouseDoubleClicked(ImGuiMouseButton_Left)) {
            sim::Vec2 g;
            if (render::floorUnderPixel(camera(), int(std::lround(mArea.width)), int(std::lround(mArea.height)), x, y, &g)) {
                mOrbit.target = g;
                mOrbit.distance = std::min(mOrbit.distance, kFocusDistance);
                ui.follow = false, mMoved = true;
            }
        }
    }
    if (!mDragging) return false;
    if (std::abs(mx - mPressX) + std::abs(my - mPressY) > kClickSlop) mDragMoved = true;
    if (mDragMoved && (mx != mDragX || my != mDragY)) {
        if (mPanning) {
            render::panUnderCursor(mOrbit, mArea, float(mDragX), float(mDragY), x, y);
            ui.follow = false;
        } else {
            mOrbit.yawDeg -= float(mx - mDragX) * 0.3f;
            mOrbit.pitchDeg = std::clamp(mOrbit.pitchDeg + float(my - mDragY) * 0.3f, 5.0f, 89.0f);
        }
        mDragX = mx, mDragY = my;
        mMoved = true;
    }
    if (ImGui::IsMouseDown(mButton)) return false;
    mDragging = false;
    return !mDragMoved && mButton == ImGuiMouseButton_Left;
}

void CameraControl::track(const sim::Snapshot& snap, ui::UiState& ui) {
    mOrbit.mode = ui.planView ? render::ViewMode::Plan : ui.topDown ? render::ViewMode::TopDown : render::ViewMode::Orbit;
    if (ui.frameRequested) {
        mFramed = snap.scenario->bounds;
        render::frameBounds(mOrbit, mArea, mFramed);
        mFramedIn = render::freeRect(mArea), mMoved = false;
        ui.frameRequested = false;
        ui.follow = false;
    }
    if (ui.follow && ui.selected >= 0 && ui.selected < int(snap.agentCount()))
        mOrbit.target = {snap.pos[ui.selected].x, snap.pos[ui.selected].y}, mMoved = true;
    if (ui.focusGroupAgent >= 0 && ui.focusGroupAgent < int(snap.agentCount())) {
        mMoved = true;
        mOrbit.target = {snap.pos[ui.focusGroupAgent].x, snap.pos[ui.focusGroupAgent].y};
        mOrbit.distance = std::min(mOrbit.distance, kFocusDistance);
        ui.focusGroupAgent = -1;
    }
}

} // namespace crowd::app

#include "app/gui/automation.h"

#include <glad/gl.h>

#include <imgui.h>

#include <algorithm>
#include <cstdio>
#include <vector>

#include "app/gui/camera_control.h"
#include "app/gui/options.h"
#include "render/image.h"
#include "render/renderer.h"
#include "ui/editor.h"
#include "ui/panels.h"

namespace crowd::app {

namespace {

// Reads the window's back buffer (RGB, rows from the top).
render::Pixels readWindow(int w, int h) {
    render::Pixels p;
    p.width = w, p.height = h, p.channels = 3;
    p.data.resize(size_t(w) * h * 3);
    std::vector<uint8_t> rows(p.data.size());
    glBindFramebuffer(GL_READ_FRAMEBUFFER, 0);
    glReadBuffer(GL_BACK);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, w, h, GL_RGB, GL_UNSIGNED_BYTE, rows.data());
    for (int y = 0; y < h; ++y)
        std::copy_n(rows.data() + size_t(h - 1 - y) * w * 3, size_t(w) * 3, p.data.data() + size_t(y) * w * 3);
    return p;
}

} // namespace

Automation::Automation(const GuiOptions& o)
    : mSmokePng(o.smokePng), mScriptPath(o.script), mSmokeFrames(o.smokeFrames), mAgent(o.smokeAgent) {}

bool Automation::load(std::string* error) { return mScriptPath.empty() || mScript.load(mScriptPath, error); }

void Automation::select(const sim::Snapshot& snap, int uiFrame, ui::UiState& ui) const {
    const bool now = mSmokePng.empty() ? mAgent >= 0 && uiFrame < 60 : snap.frame >= mSmokeFrames;
    if (!now || ui.selected >= 0) return;
    const sim::Scenario& sc = *snap.scenario;
    for (int i = 0; i < int(sc.agents.size()); ++i)
        if (mAgent >= 0 ? sc.agents[i].id == mAgent : sc.agents[i].mobile) {
            ui.selected = i;
            break;
        }
    ui.selectedGeneration = snap.status.generation;
}

void Automation::feed(const CameraControl& camera, const WindowSize& size, long long simFrame, long long runAgents,
                      ui::ItemRects& items) {
    if (!mScript.active()) return;
    const render::Camera cam = camera.camera();
    ScriptView view;
    view.project = [&](float x, float y, float* wx, float* wy) {
        const float p[3] = {x, y, 0};
        return render::projectToWindow(cam, size.width, size.height, p, wx, wy);
    };
    view.unproject = [&](float x, float y, float* wx, float* wy) {
        sim::Vec2 g;
        if (!render::floorUnderPixel(cam, size.width, size.height, x, y, &g)) return false;
        *wx = g.x, *wy = g.y;
        return true;
    };
    view.describe = [&] { return camera.describe(); };
    mScript.feed(ImGui::GetIO(), items, view, simFrame, runAgents);
    items.centre.clear(); // recorded afresh by this frame's widgets
}

bool Automation::afterFrame(const sim::Snapshot& snap, const ui::UiState& ui, const WindowSize& size, int* status) {
    std::string error;
    // A smoke run: once the frame is reached and the inspector has shown the agent (and its
    // view) for a few UI frames, save the window and quit.
    if (!mSmokePng.empty() && snap.frame >= mSmokeFrames && ui.selected >= 0 && ui.viewFrame >= 0 &&
        ++mSmokeReadyFrames > 3) {
        const render::Pixels shot = readWindow(size.fbWidth, size.fbHeight);
        if (!render::writePng(mSmokePng, shot, &error)) {
            std::fprintf(stderr, "crowdsim gui: %s\n", error.c_str());
            *status = 1;
        }
        std::printf("crowdsim gui: frame %lld, agent %s selected; screenshot %s (%dx%d)\n", (long long)snap.frame,
                    ui::agentLabel(*snap.scenario, ui.selected).c_str(), mSmokePng.c_str(), size.fbWidth, size.fbHeight);
        return false;
    }
    if (const std::string shot = mScript.takeScreenshot(); !shot.empty()) {
        if (!render::writePng(shot, readWindow(size.fbWidth, size.fbHeight), &error)) {
            std::fprintf(stderr, "crowdsim gui: %s\n", error.c_str());
            *status = 1;
        } else {
            std::printf("crowdsim gui: screenshot %s (%dx%d)\n", shot.c_str(), size.fbWidth, size.fbHeight);
        }
    }
    if (!mScript.quit()) return true;
    if (!mScript.error().empty()) {
        std::fprintf(stderr, "crowdsim gui: script: %s\n", mScript.error().c_str());
        *status = 3;
    }
    return false;
}

} // namespace crowd::app

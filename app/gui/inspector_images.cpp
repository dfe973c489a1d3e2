#include "app/gui/inspector_images.h"

#include <glad/gl.h>

#include <GLFW/glfw3.h>

#include <string>

#include "render/view_worker.h"
#include "render/image.h"
#include "sim/world/snapshot.h"
#include "ui/panels.h"

namespace crowd::app {

InspectorImages::InspectorImages(GLFWwindow* window, std::mutex& glLock, ui::UiState& ui) {
    glfwWindowHint(GLFW_VISIBLE, GLFW_FALSE);
    mContext = glfwCreateWindow(16, 16, "crowdsim views", nullptr, nullptr);
    glfwMakeContextCurrent(window);
    if (mContext) {
        GLFWwindow* context = mContext;
        mViews = std::make_unique<render::ViewWorker>(
            [context](bool bind) {
                glfwMakeContextCurrent(bind ? context : nullptr);
                return glfwGetCurrentContext() == (bind ? context : nullptr);
            },
            render::ViewSize{320, 240}, glLock);
    }
    else ui.message(1, "no second GL context: first-person views are off");
}

InspectorImages::~InspectorImages() {
    mViews.reset();
    if (mContext) glfwDestroyWindow(mContext);
    if (mViewTex) glDeleteTextures(1, &mViewTex);
    if (mSentTex) glDeleteTextures(1, &mSentTex);
}

void InspectorImages::update(const std::shared_ptr<const sim::Snapshot>& snap,
                             std::chrono::steady_clock::time_point now, ui::UiState& ui) {
    if (mViews) updateView(snap, now, ui);
    if (!ui.sentImageWanted.empty() && ui.sentImageWanted != ui.sentImageLoaded) loadSentImage(ui);
}

void InspectorImages::updateView(const std::shared_ptr<const sim::Snapshot>& snap,
                                 std::chrono::steady_clock::time_point now, ui::UiState& ui) {
    // Asked of the view thread 8 times a second, shown when it is done. On llvmpipe every
    // context's drawing goes through the same rasterizer threads, so each view delays the
    // main view a little; 8 Hz keeps the picture current. Uploaded before this frame's 3D
    // view is queued: llvmpipe makes a texture upload wait for the rendering queued before it.
    if (ui.selected >= 0 && ui.selected < int(snap->agentCount()) &&
        std::chrono::duration<double>(now - mLastRequest).count() >= 0.125) {
        mViews->request(snap, ui.selected);
        mLastRequest = now;
    }
    render::Pixels px;
    int64_t viewFrame = -1;
    int viewAgent = -1;
    if (mViews->take(px, &viewFrame, &viewAgent) && viewAgent == ui.selected && px.channels == 4) {
        // RGBA rows from the bottom into an RGBA texture of the same size: a copy (the
        // inspector shows it with v flipped).
        if (!mViewTex) glGenTextures(1, &mViewTex);
        glBindTexture(GL_TEXTURE_2D, mViewTex);
        glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
        if (mViewTexW != px.width || mViewTexH != px.height) {
            mViewTexW = px.width, mViewTexH = px.height;
            glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
            glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
            glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, px.width, px.height, 0, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
        }
        glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, px.width, px.height, GL_RGBA, GL_UNSIGNED_BYTE, px.data.data());
        ui.viewTexture = mViewTex, ui.viewWidth = px.width, ui.viewHeight = px.height, ui.viewFrame = viewFrame;
    }
    if (ui.selected < 0) ui.viewFrame = -1, ui.viewTexture = 0;
    if (const std::string e = mViews->error(); !e.empty() && (ui.messages.empty() || ui.messages.back().second != e))
        ui.message(2, e);
}

void InspectorImages::loadSentImage(ui::UiState& ui) {
    render::Pixels png;
    std::string e;
    ui.sentImageLoaded = ui.sentImageWanted;
    if (render::readPng(ui.sentImageWanted, png, &e) && (png.channels == 3 || png.channels == 4)) {
        if (!mSentTex) glGenTextures(1, &mSentTex);
        glBindTexture(GL_TEXTURE_2D, mSentTex);
        glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
        const GLenum fmt = png.channels == 4 ? GL_RGBA : GL_RGB;
        glTexImage2D(GL_TEXTURE_2D, 0, GLint(fmt), png.width, png.height, 0, fmt, GL_UNSIGNED_BYTE, png.data.data());
        ui.sentImageTexture = mSentTex, ui.sentImageWidth = png.width, ui.sentImageHeight = png.height;
    } else {
        ui.sentImageTexture = 0;
        ui.message(1, "inspector: cannot read " + ui.sentImageWanted + ": " + e);
    }
}

} // namespace crowd::app

#include "app/view_worker.h"

#include <glad/gl.h>

#include <GLFW/glfw3.h>

#include "render/renderer.h"
#include "render/snapshot_scene.h"
#include "sim/perception/perception.h"

namespace crowd::app {

ViewWorker::ViewWorker(GLFWwindow* context, int width, int height, std::mutex& glLock)
    : mContext(context), mGlLock(glLock), mWidth(width), mHeight(height), mThread([this] { loop(); }) {}

ViewWorker::~ViewWorker() {
    {
        std::lock_guard<std::mutex> lock(mMutex);
        mStop = true;
    }
    mWake.notify_all();
    mThread.join();
}

void ViewWorker::request(std::shared_ptr<const sim::Snapshot> snap, int agent) {
    {
        std::lock_guard<std::mutex> lock(mMutex);
        mSnap = std::move(snap);
        mAgent = agent;
    }
    mWake.notify_all();
}

bool ViewWorker::take(render::Pixels& out, int64_t* frame, int* agent) {
    std::lock_guard<std::mutex> lock(mMutex);
    if (!mFresh) return false;
    out = std::move(mDone);
    *frame = mDoneFrame;
    *agent = mDoneAgent;
    mFresh = false;
    return true;
}

std::string ViewWorker::error() const {
    std::lock_guard<std::mutex> lock(mMutex);
    return mError;
}

void ViewWorker::loop() {
    // The GL function pointers were loaded with the window's context; both contexts come
    // from the same driver, so they serve this one too.
    std::unique_lock<std::mutex> gl(mGlLock);
    glfwMakeContextCurrent(mContext);
    {
        render::Renderer renderer;
        render::Framebuffer fb;
        std::string error;
        const bool ready = renderer.init(&error) && fb.create(mWidth, mHeight, &error);
        gl.unlock();
        if (!ready) {
            std::lock_guard<std::mutex> lock(mMutex);
            mError = "first-person views: " + error;
        } else {
            for (;;) {
                std::shared_ptr<const sim::Snapshot> snap;
                int agent;
                {
                    std::unique_lock<std::mutex> lock(mMutex);
                    mWake.wait(lock, [&] { return mStop || mSnap; });
                    if (mStop) break;
                    snap = std::move(mSnap);
                    mSnap.reset();
                    agent = mAgent;
                }
                if (agent < 0 || agent >= int(snap->agentCount())) continue;
                const sim::Scenario& sc = *snap->scenario;
                const sim::SimState s = render::drawableState(*snap);
                render::SceneOptions so;
                so.env = sc.envMesh;
                so.dialogGroups = so.speechBubbles = so.idLabels = so.locations = false;
                const render::RenderScene scene = render::buildRenderScene(sc, s, so);
                const render::Camera eye = render::eyeCamera(snap->pos[agent], sim::heading(sc, s, agent), 1.6f, 90.0f,
                                                             float(mWidth) / float(mHeight), 60.0f);
                render::DrawOptions o;
                o.overlays = false, o.text = false, o.skipAgent = agent;
                // In a big crowd, the main view's detail levels: this thread shares the
                // machine with the main view's rasterizer.
                o.lowDetail = snap->agentCount() > 300;
                if (o.lowDetail) o.farLodPixels = 24;
                gl.lock();
                fb.bind();
                renderer.draw(scene, eye, 0, 0, mWidth, mHeight, o);
                render::Pixels px;
                fb.readColorRaw(px.data);
                gl.unlock();
                px.width = mWidth, px.height = mHeight, px.channels = 4;
                std::lock_guard<std::mutex> lock(mMutex);
                mDone = std::move(px);
                mDoneFrame = snap->frame;
                mDoneAgent = agent;
                mFresh = true;
            }
        }
        gl.lock(); // for the destructors' GL calls
    } // GL objects freed with the context current
    glfwMakeContextCurrent(nullptr);
}

} // namespace crowd::app

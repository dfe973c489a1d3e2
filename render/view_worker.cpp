#include "render/view_worker.h"

#include <glad/gl.h>

#include "render/snapshot_scene.h"
#include "sim/perception/perception.h"

namespace crowd::render {

bool prepareAgentView(const sim::Snapshot& snap, int agent, ViewSize size, AgentView* out) {
    if (agent < 0 || agent >= int(snap.agentCount())) return false;
    const sim::Scenario& sc = *snap.scenario;
    const sim::SimState s = drawableState(snap);
    SceneOptions so;
    so.env = sc.envMesh;
    so.dialogGroups = so.speechBubbles = so.idLabels = so.locations = false;
    out->scene = buildRenderScene(sc, s, so);
    out->eye = eyeCamera(snap.pos[size_t(agent)], sim::heading(sc, s, agent), 1.6f, 90.0f,
                         float(size.width) / float(size.height), 60.0f);
    DrawOptions& o = out->options;
    o = DrawOptions{};
    o.overlays = false, o.text = false, o.skipAgent = agent;
    // In a big crowd, the main view's detail levels: this thread shares the machine with
    // the main view's rasterizer.
    o.lowDetail = snap.agentCount() > 300;
    if (o.lowDetail) o.farLodPixels = 24;
    return true;
}

void drawAgentView(const AgentView& view, Renderer& renderer, Framebuffer& fb, ViewSize size, Pixels& out) {
    fb.bind();
    renderer.draw(view.scene, view.eye, 0, 0, size.width, size.height, view.options);
    fb.readColorRaw(out.data);
    out.width = size.width, out.height = size.height, out.channels = 4;
}

ViewWorker::ViewWorker(ContextBinder binder, ViewSize size, std::mutex& glLock)
    : mBinder(std::move(binder)), mGlLock(glLock), mSize(size), mThread([this] { loop(); }) {}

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

bool ViewWorker::take(Pixels& out, int64_t* frame, int* agent) {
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

long long ViewWorker::rendered() const {
    std::lock_guard<std::mutex> lock(mMutex);
    return mRendered;
}

void ViewWorker::loop() {
    // The GL function pointers were loaded with the other context; both contexts come
    // from the same driver, so they serve this one too.
    std::unique_lock<std::mutex> gl(mGlLock);
    if (!mBinder(true)) {
        gl.unlock();
        std::lock_guard<std::mutex> lock(mMutex);
        mError = "first-person views: the view context cannot be made current";
        return;
    }
    {
        Renderer renderer;
        Framebuffer fb;
        std::string error;
        const bool ready = renderer.init(&error) && fb.create(mSize.width, mSize.height, &error);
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
                AgentView view;
                if (!prepareAgentView(*snap, agent, mSize, &view)) continue;
                Pixels px;
                gl.lock();
                drawAgentView(view, renderer, fb, mSize, px);
                gl.unlock();
                std::lock_guard<std::mutex> lock(mMutex);
                mDone = std::move(px);
                mDoneFrame = snap->frame;
                mDoneAgent = agent;
                mFresh = true;
                ++mRendered;
            }
        }
        gl.lock(); // for the destructors' GL calls
    } // GL objects freed with the context current
    mBinder(false);
}

} // namespace crowd::render

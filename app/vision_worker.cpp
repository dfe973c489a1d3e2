#include "app/vision_worker.h"

#include <glad/gl.h>

#include <GLFW/glfw3.h>

namespace crowd::app {

VisionWorker::VisionWorker(GLFWwindow* context, const render::VisionOptions& options, std::mutex& glLock)
    : mContext(context), mOptions(options), mGlLock(glLock) {
    mOptions.currentContext = true;
    mThread = std::thread([this] { loop(); });
}

VisionWorker::~VisionWorker() {
    {
        std::lock_guard<std::mutex> lock(mMutex);
        mStop = true;
    }
    mWake.notify_all();
    mThread.join();
}

long long VisionWorker::viewsRendered() const {
    std::lock_guard<std::mutex> lock(mMutex);
    return mViews;
}

bool VisionWorker::render(const sim::Scenario& sc, const sim::SimState& s, const sim::PerceptionParams& params,
                          const std::vector<int>& agents, bool images, std::vector<sim::RenderedView>& out,
                          std::string* error) {
    std::unique_lock<std::mutex> lock(mMutex);
    if (mBroken || mStop) {
        if (error) *error = mBroken ? mError : "the vision thread has stopped";
        return false;
    }
    mSc = &sc, mState = &s, mParams = &params, mAgents = &agents, mOut = &out, mImages = images;
    mPending = true, mFinished = false;
    mWake.notify_all();
    mDone.wait(lock, [&] { return mFinished; });
    if (!mOk && error) *error = mError;
    return mOk;
}

void VisionWorker::loop() {
    std::unique_lock<std::mutex> gl(mGlLock);
    glfwMakeContextCurrent(mContext);
    std::string error;
    // The GL function pointers were loaded with the main window's context; both contexts
    // come from the same driver, so they serve this one too (as for ViewWorker).
    std::unique_ptr<render::VisionRenderer> renderer = render::VisionRenderer::create(mOptions, &error);
    gl.unlock();
    std::shared_ptr<const sim::EnvMesh> env;
    {
        std::unique_lock<std::mutex> lock(mMutex);
        if (!renderer) mBroken = true, mError = "vision thread: " + error;
        for (;;) {
            mWake.wait(lock, [&] { return mStop || mPending; });
            if (mPending && (mStop || mBroken)) {
                // A tick waiting while the app quits, or with no renderer: fail it, never hang it.
                mOk = false;
                if (!mBroken) mError = "the vision thread has stopped";
            } else if (mPending) {
                lock.unlock();
                gl.lock();
                std::string e;
                // The glTF environment of the scene being run (an edit may change it).
                if (mSc->envMesh != env) renderer->setEnvironment(env = mSc->envMesh);
                const bool ok = renderer->render(*mSc, *mState, *mParams, *mAgents, mImages, *mOut, &e);
                gl.unlock();
                lock.lock();
                mOk = ok;
                mError = e;
                if (ok) mViews += (long long)mAgents->size();
            }
            if (mPending) {
                mPending = false;
                mFinished = true;
                mDone.notify_all();
            }
            if (mStop) break;
        }
    }
    gl.lock(); // the renderer's GL objects go with the context current
    renderer.reset();
    glfwMakeContextCurrent(nullptr);
}

} // namespace crowd::app

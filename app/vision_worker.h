// The desktop app's source of first-person views for the minds (DESIGN §6, §8): the agents
// deciding at a tick perceive through rendered views (true occlusion), and a vision model
// gets the image. A ViewSource is called on the sim thread, which has no GL context; this
// one hands each tick's batch to a thread of its own that holds a hidden window's context
// and renders it with render::VisionRenderer, while the sim thread waits (the ViewSource
// contract: views are finished when render() returns, so results never depend on timing).
//
// The GL rule of render/view_worker.h holds: the thread takes the shared GL lock around its
// GL calls, so it never draws while the UI thread does. No deadlock: the UI thread never
// waits for the sim thread.
#pragma once

#include <condition_variable>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "render/vision.h"
#include "sim/perception/view_source.h"

struct GLFWwindow;

namespace crowd::app {

class VisionWorker final : public sim::ViewSource {
public:
    /// `context`: a hidden window made on the main thread, whose context this worker makes
    /// current on its thread; `glLock`: the GL lock shared with the UI thread. Destroy the
    /// worker on the main thread, after every World that uses it (the runner) is gone.
    VisionWorker(GLFWwindow* context, const render::VisionOptions& options, std::mutex& glLock);
    ~VisionWorker() override;
    VisionWorker(const VisionWorker&) = delete;
    VisionWorker& operator=(const VisionWorker&) = delete;

    bool render(const sim::Scenario& sc, const sim::SimState& s, const sim::PerceptionParams& params,
                const std::vector<int>& agents, bool images, std::vector<sim::RenderedView>& out,
                std::string* error) override;
    /// Views rendered so far (any thread).
    long long viewsRendered() const;

private:
    void loop();

    GLFWwindow* mContext;
    render::VisionOptions mOptions;
    std::mutex& mGlLock;
    mutable std::mutex mMutex;
    std::condition_variable mWake, mDone;
    // The job: the sim thread's arguments, valid while it waits in render().
    const sim::Scenario* mSc = nullptr;
    const sim::SimState* mState = nullptr;
    const sim::PerceptionParams* mParams = nullptr;
    const std::vector<int>* mAgents = nullptr;
    std::vector<sim::RenderedView>* mOut = nullptr;
    bool mImages = false, mPending = false, mFinished = false, mOk = false, mStop = false;
    std::string mError;      ///< Of the last job, or why the worker cannot render at all.
    bool mBroken = false;    ///< No renderer: every job fails at once.
    long long mViews = 0;
    std::thread mThread;
};

} // namespace crowd::app

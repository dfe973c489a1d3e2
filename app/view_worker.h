// The desktop app's first-person views (DESIGN §8): rendered on a thread of their own, in a
// GL context of their own (a hidden GLFW window's), so the UI never waits for them. The UI
// asks for a view of an agent in a snapshot; it picks the latest finished one up later.
//
// The two contexts never make GL calls at the same time: each thread holds a shared GL lock
// while it does. Mesa 22.3's llvmpipe is not safe with two contexts drawing at once on two
// threads (a core dump showed the worker's first texture upload crash inside the driver
// while the main thread drew, about once in a hundred runs).
#pragma once

#include <condition_variable>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "render/image.h"
#include "sim/world/snapshot.h"

struct GLFWwindow;

namespace crowd::app {

class ViewWorker {
public:
    /// `context`: a hidden window whose context this worker makes current on its thread (the
    /// window itself must be created on the main thread, as GLFW requires).
    /// `glLock`: held by this worker around all its GL calls; the owner of the other
    /// context holds it around its own.
    ViewWorker(GLFWwindow* context, int width, int height, std::mutex& glLock);
    /// Stops and joins the thread; the caller then destroys the hidden window.
    ~ViewWorker();
    ViewWorker(const ViewWorker&) = delete;
    ViewWorker& operator=(const ViewWorker&) = delete;

    /// Asks for agent `agent`'s view in `snap` (replacing a request not yet started).
    void request(std::shared_ptr<const sim::Snapshot> snap, int agent);
    /// Moves the newest finished view into `out` (RGBA, rows from the bottom as GL stores
    /// them: it uploads as a plain copy); false when none is new since the last call.
    /// `frame` and `agent` tell what it shows.
    bool take(render::Pixels& out, int64_t* frame, int* agent);
    /// An error the worker met (no GL context, shader failure); empty when fine.
    std::string error() const;

private:
    void loop();
    GLFWwindow* mContext;
    std::mutex& mGlLock;
    int mWidth, mHeight;
    mutable std::mutex mMutex;
    std::condition_variable mWake;
    std::shared_ptr<const sim::Snapshot> mSnap;
    int mAgent = -1;
    bool mStop = false, mFresh = false;
    render::Pixels mDone;
    int64_t mDoneFrame = -1;
    int mDoneAgent = -1;
    std::string mError;
    std::thread mThread;
};

} // namespace crowd::app

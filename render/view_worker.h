// The desktop app's first-person views (DESIGN §8): rendered on a thread of their own, in a
// GL context of their own, so the UI never waits for them. The UI asks for a view of an
// agent in a snapshot; it picks the latest finished one up later.
//
// The two contexts never make GL calls at the same time: each thread holds a shared GL lock
// while it does. Mesa 22.3's llvmpipe is not safe with two contexts drawing at once on two
// threads (a core dump showed the worker's first texture upload crash inside the driver
// while the main thread drew, about once in a hundred runs).
//
// It lives in render/ rather than in the app so that it does not know which window system
// made its context: the app binds a hidden GLFW window's, the ThreadSanitizer test an
// OSMesa context's.
#pragma once

#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "render/image.h"
#include "render/render_scene.h"
#include "render/renderer.h"
#include "sim/world/snapshot.h"

namespace crowd::render {

/// Side of the views the worker renders [px]. [Limit: 16..2048 each]
struct ViewSize {
    int width = 320, height = 240;
};

/// What one first-person view draws: built without GL, so the worker builds it before it
/// takes the GL lock and the UI thread is held only while the view is drawn.
struct AgentView {
    RenderScene scene;
    Camera eye;
    DrawOptions options;
};

/// Agent `agent`'s first-person view of `snap`, eye 1.6 m up, 90° wide, seeing 60 m;
/// false when `agent` is not in `snap`.
bool prepareAgentView(const sim::Snapshot& snap, int agent, ViewSize size, AgentView* out);
/// Draws `view` into `fb` (created at `size`) with the context current, `renderer`
/// initialised in it, and reads it back into `out` (RGBA, rows from the bottom as GL
/// stores them).
void drawAgentView(const AgentView& view, Renderer& renderer, Framebuffer& fb, ViewSize size, Pixels& out);

class ViewWorker {
public:
    /// Makes the worker's context current on the calling thread (`bind` true: called on
    /// the worker thread before its first GL call) or releases it (false: after its last).
    /// Returns false when that fails.
    using ContextBinder = std::function<bool(bool bind)>;

    /// `glLock`: held by this worker around all its GL calls; the owner of the other
    /// context holds it around its own.
    ViewWorker(ContextBinder binder, ViewSize size, std::mutex& glLock);
    /// Stops and joins the thread; the caller then destroys the context.
    ~ViewWorker();
    ViewWorker(const ViewWorker&) = delete;
    ViewWorker& operator=(const ViewWorker&) = delete;

    /// Asks for agent `agent`'s view in `snap` (replacing a request not yet started).
    void request(std::shared_ptr<const sim::Snapshot> snap, int agent);
    /// Moves the newest finished view into `out` (RGBA, rows from the bottom as GL stores
    /// them: it uploads as a plain copy); false when none is new since the last call.
    /// `frame` and `agent` tell what it shows.
    bool take(Pixels& out, int64_t* frame, int* agent);
    /// An error the worker met (no GL context, shader failure); empty when fine.
    std::string error() const;
    /// Views rendered so far.
    long long rendered() const;

private:
    void loop();
    ContextBinder mBinder;
    std::mutex& mGlLock;
    ViewSize mSize;
    mutable std::mutex mMutex;
    std::condition_variable mWake;
    std::shared_ptr<const sim::Snapshot> mSnap;
    int mAgent = -1;
    bool mStop = false, mFresh = false;
    Pixels mDone;
    int64_t mDoneFrame = -1;
    int mDoneAgent = -1;
    long long mRendered = 0;
    std::string mError;
    std::thread mThread;
};

} // namespace crowd::render

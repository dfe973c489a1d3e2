#include "render/video.h"

#include <glad/gl.h>

#include <algorithm>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <thread>
#include <csignal>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <sstream>

#include <fcntl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "render/osmesa_context.h"
#include "render/renderer.h"
#include "sim/world/state.h"

namespace crowd::render {

namespace fs = std::filesystem;

std::string findOnPath(const std::string& program) {
    const char* path = std::getenv("PATH");
    if (!path) return {};
    std::stringstream ss(path);
    std::string dir;
    while (std::getline(ss, dir, ':')) {
        if (dir.empty()) continue;
        const std::string full = dir + "/" + program;
        struct stat st;
        if (::stat(full.c_str(), &st) == 0 && S_ISREG(st.st_mode) && ::access(full.c_str(), X_OK) == 0) return full;
    }
    return {};
}

/// The frames between the caller and the writer thread.
struct VideoWriter::Queue {
    std::mutex mutex;
    std::condition_variable changed;
    std::deque<std::vector<uint8_t>> waiting; // submitted, oldest first
    std::vector<std::vector<uint8_t>> spare;  // written, to be reused
    int inFlight = 0;                         // waiting + the one being written
    long long submitted = 0, written = 0;
    bool closing = false, failed = false;
    std::string error;                        // the first write's failure
    std::thread thread;
};

std::unique_ptr<VideoWriter> VideoWriter::open(const std::string& dir, int w, int h, int fps, bool allowFfmpeg,
                                               std::string* error, const std::string& preset) {
    std::unique_ptr<VideoWriter> v(new VideoWriter);
    v->mWidth = w;
    v->mHeight = h;
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec) {
        if (error) *error = "cannot create '" + dir + "': " + ec.message();
        return nullptr;
    }
    const std::string ffmpeg = allowFfmpeg ? findOnPath("ffmpeg") : std::string();
    if (!ffmpeg.empty()) {
        v->mOutput = (fs::path(dir) / "video.mp4").string();
        int fds[2];
        if (::pipe(fds) != 0) {
            if (error) *error = std::string("cannot create a pipe to ffmpeg: ") + std::strerror(errno);
            return nullptr;
        }
        // A bigger pipe than the 64 KiB default: fewer wake-ups per 3.7 MB frame (best
        // effort; the system's limit may refuse it).
        ::fcntl(fds[1], F_SETPIPE_SZ, 1 << 20);
        const std::string size = std::to_string(w) + "x" + std::to_string(h);
        const std::string rate = std::to_string(fps < 1 ? 1 : fps > 240 ? 240 : fps);
        const pid_t pid = ::fork();
        if (pid < 0) {
            if (error) *error = std::string("cannot start ffmpeg: ") + std::strerror(errno);
            ::close(fds[0]);
            ::close(fds[1]);
            return nullptr;
        }
        if (pid == 0) {
            // Its own process group: Ctrl-C stops the run, which then closes the pipe so
            // ffmpeg finishes a playable file, instead of killing ffmpeg mid-file.
            ::setpgid(0, 0);
            ::dup2(fds[0], 0);
            ::close(fds[0]);
            ::close(fds[1]);
            // RGBA as GL reads it back, rows from the bottom: ffmpeg's vflip turns the
            // picture (by reading the rows backwards, no copy), so the renderer copies
            // nothing to turn it.
            const char* argv[] = {ffmpeg.c_str(), "-y", "-loglevel", "error", "-f", "rawvideo", "-pix_fmt",
                                  "rgba", "-s", size.c_str(), "-r", rate.c_str(), "-i", "-", "-vf", "vflip",
                                  "-c:v", "libx264", "-preset", preset.c_str(), "-crf", "23", "-pix_fmt",
                                  "yuv420p", "-movflags", "+faststart", v->mOutput.c_str(), nullptr};
            ::execv(ffmpeg.c_str(), const_cast<char* const*>(argv));
            ::_exit(127);
        }
        ::close(fds[0]);
        // A dying ffmpeg must give a write error, not kill the run.
        std::signal(SIGPIPE, SIG_IGN);
        v->mPid = pid;
        v->mFfmpeg = true;
        v->mPipe = fds[1];
    } else {
        v->mOutput = (fs::path(dir) / "frames").string();
        fs::create_directories(v->mOutput, ec);
        if (ec) {
            if (error) *error = "cannot create '" + v->mOutput + "': " + ec.message();
            return nullptr;
        }
    }
    v->mQueue = std::make_unique<Queue>();
    v->mQueue->thread = std::thread([p = v.get()] { p->run(); });
    return v;
}

VideoWriter::~VideoWriter() {
    std::string ignored;
    if (!mClosed) close(&ignored);
}

long long VideoWriter::frames() const {
    if (!mQueue) return 0;
    std::lock_guard<std::mutex> lock(mQueue->mutex);
    return mQueue->written;
}

std::vector<uint8_t> VideoWriter::buffer() {
    Queue& q = *mQueue;
    std::unique_lock<std::mutex> lock(q.mutex);
    q.changed.wait(lock, [&] { return q.inFlight < kQueued || q.failed; });
    std::vector<uint8_t> b;
    if (!q.spare.empty()) {
        b = std::move(q.spare.back());
        q.spare.pop_back();
    }
    b.resize(size_t(mWidth) * size_t(mHeight) * 4);
    return b;
}

bool VideoWriter::write(std::vector<uint8_t>&& rgba, std::string* error) {
    if (mClosed || rgba.size() != size_t(mWidth) * size_t(mHeight) * 4) {
        if (error) *error = "video frame has the wrong size or the video is closed";
        return false;
    }
    Queue& q = *mQueue;
    std::unique_lock<std::mutex> lock(q.mutex);
    if (q.failed) {
        if (error) *error = q.error;
        return false;
    }
    // buffer() waited for room; a caller that filled its own vector waits here.
    q.changed.wait(lock, [&] { return q.inFlight < kQueued || q.failed; });
    q.waiting.push_back(std::move(rgba));
    ++q.inFlight;
    ++q.submitted;
    q.changed.notify_all();
    return true;
}

void VideoWriter::run() {
    Queue& q = *mQueue;
    for (;;) {
        std::vector<uint8_t> frame;
        long long index = 0;
        {
            std::unique_lock<std::mutex> lock(q.mutex);
            q.changed.wait(lock, [&] { return !q.waiting.empty() || q.closing; });
            if (q.waiting.empty()) return;
            frame = std::move(q.waiting.front());
            q.waiting.pop_front();
            index = q.written;
        }
        std::string error;
        const bool ok = writeOne(frame, index, &error);
        std::lock_guard<std::mutex> lock(q.mutex);
        --q.inFlight;
        if (ok) ++q.written;
        else if (!q.failed) q.failed = true, q.error = error;
        if (q.failed) q.waiting.clear(), q.inFlight = 0; // nothing more goes out
        q.spare.push_back(std::move(frame));
        q.changed.notify_all();
    }
}

bool VideoWriter::writeOne(const std::vector<uint8_t>& rgba, long long index, std::string* error) {
    if (mPid > 0) {
        size_t done = 0;
        while (done < rgba.size()) {
            const ssize_t n = ::write(mPipe, rgba.data() + done, rgba.size() - done);
            if (n < 0 && errno == EINTR) continue;
            if (n <= 0) {
                if (error) *error = "ffmpeg stopped taking frames (see its message above)";
                return false;
            }
            done += size_t(n);
        }
        return true;
    }
    // A PNG is RGB with rows from the top.
    Pixels rgb;
    rgb.width = mWidth;
    rgb.height = mHeight;
    rgb.channels = 3;
    rgb.data.resize(size_t(mWidth) * size_t(mHeight) * 3);
    for (int y = 0; y < mHeight; ++y) {
        const uint8_t* from = &rgba[size_t(mHeight - 1 - y) * size_t(mWidth) * 4];
        uint8_t* to = &rgb.data[size_t(y) * size_t(mWidth) * 3];
        for (int x = 0; x < mWidth; ++x) to[3 * x] = from[4 * x], to[3 * x + 1] = from[4 * x + 1], to[3 * x + 2] = from[4 * x + 2];
    }
    char name[64];
    std::snprintf(name, sizeof name, "frame_%06lld.png", index);
    return writePng((fs::path(mOutput) / name).string(), rgb, error, 1);
}

bool VideoWriter::close(std::string* error) {
    if (mClosed) return true;
    mClosed = true;
    bool ok = true;
    if (mQueue) {
        {
            std::lock_guard<std::mutex> lock(mQueue->mutex);
            mQueue->closing = true;
            mQueue->changed.notify_all();
        }
        mQueue->thread.join();
        if (mQueue->failed) {
            if (error) *error = mQueue->error;
            ok = false;
        }
    }
    if (mPid <= 0) return ok;
    ::close(mPipe);
    int status = 0;
    while (::waitpid(mPid, &status, 0) < 0 && errno == EINTR) {
    }
    mPid = -1;
    if (ok && (!WIFEXITED(status) || WEXITSTATUS(status) != 0)) {
        if (error) *error = "ffmpeg failed writing " + mOutput + " (exit status " +
                            std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) + ")";
        return false;
    }
    return ok;
}

struct VideoRecorder::Impl {
    std::unique_ptr<OsMesaContext> context;
    Renderer renderer;
    Framebuffer fb;
    std::unique_ptr<VideoWriter> writer;
    Trails trails;
    Camera camera;
    VideoOptions options;
    HudLayout hud;
    sim::Rect bounds;          // the scene's, framed by the overview
    bool framed = false;       // the overview fitted between the overlay's bands
    sim::Vec2 follow;          // where the following camera looks [m], smoothed
    int64_t followFrame = -1;  // the sim frame it was last moved at; -1: not yet placed
    bool ffmpeg = false;
    Impl() : trails(50) {}
};

VideoRecorder::~VideoRecorder() {
    if (mImpl && mImpl->context) mImpl->context->makeCurrent();
}

std::unique_ptr<VideoRecorder> VideoRecorder::create(const std::string& dir, const sim::Rect& bounds, int fps,
                                                     const VideoOptions& options, std::string* error) {
    std::unique_ptr<VideoRecorder> r(new VideoRecorder);
    r->mImpl = std::make_unique<Impl>();
    Impl& m = *r->mImpl;
    m.options = options;
    m.options.width = std::clamp(options.width / 2 * 2, 16, 4096);
    m.options.height = std::clamp(options.height / 2 * 2, 16, 4096);
    m.trails = Trails(options.trailLength);
    m.context = OsMesaContext::create(error);
    if (!m.context || !m.renderer.init(error) || !m.fb.create(m.options.width, m.options.height, error)) return nullptr;
    m.bounds = bounds;
    m.camera = overviewCamera(bounds, float(m.options.width) / float(m.options.height));
    m.options.followDistance = std::clamp(options.followDistance, 2.0f, 200.0f);
    m.options.followSmoothing = std::clamp(options.followSmoothing, 0.0f, 10.0f);
    m.writer = VideoWriter::open(dir, m.options.width, m.options.height, fps, options.allowFfmpeg, error, options.preset);
    if (!m.writer) return nullptr;
    return r;
}

bool VideoRecorder::addFrame(const sim::Scenario& sc, const sim::SimState& s, std::string* error) {
    Impl& m = *mImpl;
    if (!m.context->makeCurrent()) {
        if (error) *error = "cannot make the video GL context current";
        return false;
    }
    m.trails.record(s);
    SceneOptions so = m.options.scene;
    so.trails = m.options.trailLength > 1 ? &m.trails : nullptr;
    const int follow = m.options.followAgent;
    if (follow >= 0 && follow < int(s.size()) && follow < int(sc.agents.size())) {
        // The camera glides after the agent: each frame it closes the fraction of the gap
        // that an exponential approach with the smoothing time constant closes in the
        // frames since the last one. Placed on it at once at the start; held where it was
        // while the agent is not in the world.
        const sim::Vec2 at = s.active[follow] ? s.pos[follow] : m.followFrame < 0 ? sc.agents[follow].position : m.follow;
        if (m.followFrame < 0 || m.options.followSmoothing <= 0) {
            m.follow = at;
        } else {
            const double dt = double(s.frame - m.followFrame) / std::max(1, sc.params.fps);
            const float k = float(1 - std::exp(-std::max(0.0, dt) / m.options.followSmoothing));
            m.follow = {m.follow.x + (at.x - m.follow.x) * k, m.follow.y + (at.y - m.follow.y) * k};
        }
        m.followFrame = s.frame;
        m.camera = followCamera(m.follow, m.options.followDistance);
        so.emphasisAgent = follow;
    }
    DrawOptions d;
    d.textScale = m.options.textScale;
    // Labels as the desktop view shows them: none drawn over another, those nearest what
    // the camera looks at kept first.
    d.declutterText = true;
    RenderScene scene = buildRenderScene(sc, s, so);
    orderTextsForDeclutter(scene, m.camera.target[0], m.camera.target[1]);
    if (m.options.hud) {
        HudOptions h;
        h.width = m.options.width;
        h.height = m.options.height;
        // The overlay keeps its size on the picture: scale 2 at 720 rows, whole glyph
        // multiples so the pixel font stays crisp.
        h.scale = std::max(1.0f, std::round(m.options.textScale * float(m.options.height) / 720.0f));
        h.legend = m.options.legend;
        if (so.emphasisAgent >= 0) h.followId = sc.agents[so.emphasisAgent].id;
        m.hud = addVideoHud(scene, sc, s, so, h);
        if (!m.framed && follow < 0) {
            // Once, at the first frame: the overview shrinks to leave the bands of the
            // clock and the legend to them, so these hide none of the scene (the museum's
            // entrance staff stood under the legend). A legend that grows later (a location
            // closing) may overlap the scene's edge a little; the picture does not jump.
            const float H = float(m.options.height);
            const float band = std::max(m.hud.clock.y1, m.hud.legend.y1 > 0 ? H - m.hud.legend.y0 : 0.0f);
            m.camera = overviewCamera(m.bounds, float(m.options.width) / H, 60, 0.97f - 2 * band / H);
        }
        m.framed = true;
    }
    m.fb.bind();
    m.renderer.draw(scene, m.camera, 0, 0, m.options.width, m.options.height, d);
    // Read back as the writer takes it (RGBA, rows from the bottom: no conversion, no
    // flip) into a buffer it recycles; it writes the frame while the next one renders.
    std::vector<uint8_t> frame = m.writer->buffer();
    m.fb.readColorRaw(frame);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    return m.writer->write(std::move(frame), error);
}

Pixels VideoRecorder::lastFrame() const {
    Pixels px;
    if (!mImpl->context->makeCurrent()) return px;
    mImpl->fb.readColor(0, 0, mImpl->options.width, mImpl->options.height, px);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    return px;
}
const HudLayout& VideoRecorder::lastHud() const { return mImpl->hud; }
const Camera& VideoRecorder::camera() const { return mImpl->camera; }
const VideoWriter& VideoRecorder::writer() const { return *mImpl->writer; }
bool VideoRecorder::finish(std::string* error) { return mImpl->writer->close(error); }

} // namespace crowd::render

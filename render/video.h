// Headless video (DESIGN §13, `crowdsim run --video`): an overview camera rendered through
// OSMesa, piped to ffmpeg as MP4 when ffmpeg is on PATH, else written as numbered PNGs.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "render/hud.h"
#include "render/image.h"
#include "render/render_scene.h"
#include "render/renderer.h"

namespace crowd::sim {
struct SimState;
}

namespace crowd::render {

/// Where frames go: an ffmpeg process encoding H.264 MP4, or a folder of PNGs. The frames
/// are written by a thread of its own (to ffmpeg's pipe, or PNG-encoded), so the caller
/// renders the next frame meanwhile; at most kQueued frames wait, then buffer() waits for
/// the writer: none is dropped. Thread rule: one caller thread.
class VideoWriter {
public:
    /// Frames submitted and not yet written, at most; each is w x h x 4 bytes.
    static constexpr int kQueued = 3;
    /// Opens `dir`/video.mp4 through ffmpeg (found on PATH; `allowFfmpeg` false forces PNGs),
    /// else `dir`/frames/frame_000000.png, .... `fps` [Limit: 1..240]; w, h even.
    /// `preset`: libx264's speed preset (ultrafast .. veryslow). Null with `error` set when
    /// neither can be opened.
    static std::unique_ptr<VideoWriter> open(const std::string& dir, int w, int h, int fps,
                                             bool allowFfmpeg, std::string* error,
                                             const std::string& preset = "veryfast");
    ~VideoWriter();
    VideoWriter(const VideoWriter&) = delete;
    VideoWriter& operator=(const VideoWriter&) = delete;
    /// A buffer for the next frame, w x h x 4 bytes, recycled from frames written: fill it
    /// with RGBA rows from the bottom, as glReadPixels gives them, and pass it to write().
    /// Waits while kQueued frames wait to be written.
    std::vector<uint8_t> buffer();
    /// Queues a frame filled as buffer() says; false with `error` when an earlier frame
    /// could not be written (ffmpeg died, disk full).
    bool write(std::vector<uint8_t>&& rgbaBottomUp, std::string* error);
    /// Writes what is queued and ends the video (waits for ffmpeg); false with `error` if a
    /// frame could not be written or ffmpeg failed.
    bool close(std::string* error);
    bool usingFfmpeg() const { return mFfmpeg; }
    /// The MP4 file or the PNG folder.
    const std::string& output() const { return mOutput; }
    /// Frames written so far (all submitted ones once close() returned true).
    long long frames() const;

private:
    VideoWriter() = default;
    void run(); // the writer thread
    bool writeOne(const std::vector<uint8_t>& frame, long long index, std::string* error);
    int mPid = -1, mPipe = -1;
    int mWidth = 0, mHeight = 0;
    std::string mOutput;
    bool mClosed = false;
    bool mFfmpeg = false;
    struct Queue;
    std::unique_ptr<Queue> mQueue;
};

/// Full path of `program` found on PATH, or empty.
std::string findOnPath(const std::string& program);

/// Options of the overview video.
struct VideoOptions {
    int width = 1280, height = 720; ///< [px], even. [Limit: 16..4096]
    bool allowFfmpeg = true;
    std::string preset = "veryfast"; ///< libx264's speed preset (VideoWriter::open).
    float textScale = 2.0f;
    SceneOptions scene;             ///< Overlays drawn (bubbles, labels, dialog groups, ...).
    int trailLength = 50;           ///< Trail points per agent (one per recorded frame).
    /// The heads-up overlay (render/hud.h): time, frame and scene name, and the colour
    /// legend of `scene`'s colouring and rings.
    bool hud = true;
    bool legend = true;             ///< The legend part of it.
    /// Agent index the camera follows (a closer view centred on it, its label emphasised);
    /// -1: the overview of the whole scene.
    int followAgent = -1;
    float followDistance = 14;      ///< From the camera to the followed agent [m]. [Limit: 2..200]
    /// Time constant of the camera's glide after the followed agent [s of simulated time],
    /// so steering's small swerves do not shake the picture; 0: locked on. [Limit: 0..10]
    float followSmoothing = 0.4f;
};

/// Renders overview frames of a run into a VideoWriter through its own OSMesa context
/// (made current on the calling thread in each call).
class VideoRecorder {
public:
    /// `fps`: frames per second of the video (the run's fps / frames between video frames).
    static std::unique_ptr<VideoRecorder> create(const std::string& dir, const sim::Rect& bounds,
                                                 int fps, const VideoOptions& options,
                                                 std::string* error);
    ~VideoRecorder();
    /// Renders the state as the next video frame.
    bool addFrame(const sim::Scenario& sc, const sim::SimState& s, std::string* error);
    /// The last frame rendered (RGB, rows from the top), read back again.
    Pixels lastFrame() const;
    /// The camera of the last frame (the overview, or the one following the agent).
    const Camera& camera() const;
    /// Where the last frame's overlay panels are (all 0 without VideoOptions::hud).
    const HudLayout& lastHud() const;
    bool finish(std::string* error);
    const VideoWriter& writer() const;

private:
    VideoRecorder() = default;
    struct Impl;
    std::unique_ptr<Impl> mImpl;
};

} // namespace crowd::render

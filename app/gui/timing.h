// The app's frame timing and pacing: each UI frame's time and where it goes (named
// stages), the frames per second the status line shows, the 3D view's resolution that
// follows the frame time to keep 30 frames per second on a software renderer, and the
// exit report of --quit-after runs. Thread rule: main thread only.
#pragma once

#include <array>
#include <chrono>
#include <deque>
#include <ctime>
#include <cstddef>
#include <vector>

namespace crowd::app {

/// Frames per second over the last `window` seconds [Limit: > 0]: `recent` holds the frame
/// starts seen so far and is trimmed here; `now` is this frame's start. 0 until two frames
/// were seen. (A smoothed 1/frame time started from the first frame's, a fraction of a
/// millisecond, showed "2936 FPS" and took seconds to forget it.)
inline double recentFps(std::deque<std::chrono::steady_clock::time_point>& recent,
                        std::chrono::steady_clock::time_point now, double window = 1.0) {
    recent.push_back(now);
    const auto span = std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(window));
    while (recent.size() > 2 && now - recent[1] >= span) recent.pop_front();
    if (recent.size() < 2) return 0.0;
    const double seconds = std::chrono::duration<double>(recent.back() - recent.front()).count();
    return seconds > 0 ? double(recent.size() - 1) / seconds : 0.0;
}

class FrameClock {
public:
    using Clock = std::chrono::steady_clock;
    /// Where a UI frame's time goes [ms, summed]: scene build, 3D draw + pick + blit,
    /// first-person view, panels, ImGui draw, swap.
    enum Stage { kBuild, kDraw, kView, kPanels, kImgui, kSwap, kStages };

    /// The session's clocks start (wall and CPU).
    void start();
    /// A UI frame begins; updates `fps`, the frames of the last second (recentFps).
    void beginFrame(double& fps);
    Clock::time_point frameStart() const { return mLast; }
    /// Wall seconds from start() to this frame's beginning.
    double secondsRunning() const;
    /// The stages of this frame are timed from now.
    void startStages() { mTick = Clock::now(); }
    /// The time since the last lap (or startStages()) goes to `stage`.
    void lap(Stage stage);
    void countTriangles(long long triangles) { mImguiTriangles += triangles; }
    /// The frame was shown (a frame left early is not counted).
    void endFrame();
    /// UI frames shown so far.
    int frames() const { return mUiFrame; }
    /// Each frame's time [ms], from the second frame on.
    const std::vector<double>& frameMs() const { return mFrameMs; }
    /// Prints frame times, FPS per whole second, CPU per frame and the stages, also of the
    /// slowest tenth (nothing when no frame was timed). `viewScale`: the 3D view's at the end.
    void report(size_t agents, long long simFrame, float viewScale) const;

private:
    Clock::time_point mStart, mLast, mTick;
    std::deque<Clock::time_point> mRecent; // frame starts of the last second (recentFps)
    int mUiFrame = 0;
    std::vector<double> mFrameMs;
    double mStageMs[kStages] = {};
    std::vector<std::array<double, kStages>> mFrameStages; // per frame, to explain the slow ones
    std::array<double, kStages> mThisFrame{};
    std::clock_t mCpuStart = 0;
    double mUiCpuStart = 0;
    long long mImguiTriangles = 0; // summed over UI frames: the panels' cost is per triangle
};

/// The 3D view's resolution as a share of the window's: fixed (--render-scale), or adapted
/// to the frame times (View -> "adapt 3D resolution").
class ViewScale {
public:
    /// `percent`: --render-scale [25..100]; 0 adapts.
    explicit ViewScale(int percent);
    float scale() const { return mAdapting ? mAdaptive : mFixed; }
    /// Whether it adapts (the View menu's switch).
    bool& adapting() { return mAdapting; }
    /// Steps the adaptive scale after the recent frame times (every 30 UI frames).
    void adapt(const std::vector<double>& frameMs, int uiFrame);

private:
    bool mAdapting;
    float mAdaptive = 1.0f; // 3D view resolution / window resolution while adapting [0.5..1]
    float mFixed;           // when not adapting
};

} // namespace crowd::app

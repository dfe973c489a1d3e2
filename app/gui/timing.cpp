#include "app/gui/timing.h"

#include <algorithm>
#include <cstdio>

#include <time.h>

namespace crowd::app {

namespace {

// CPU time of this thread [s]; std::clock() gives the process's (every thread: UI,
// simulation, the rasterizer's). For the exit report: on a software renderer it says what a
// frame costs when the wall clock is shared with other work.
double threadCpu() {
    timespec t{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return double(t.tv_sec) + double(t.tv_nsec) * 1e-9;
}

} // namespace

void FrameClock::start() {
    mTick = Clock::now();
    mStart = mLast = Clock::now();
    mCpuStart = std::clock();
    mUiCpuStart = threadCpu();
}

void FrameClock::beginFrame(double& fps) {
    const Clock::time_point now = Clock::now();
    const double ms = std::chrono::duration<double, std::milli>(now - mLast).count();
    mLast = now;
    if (mUiFrame > 0) mFrameMs.push_back(ms);
    fps = recentFps(mRecent, now);
}

double FrameClock::secondsRunning() const { return std::chrono::duration<double>(mLast - mStart).count(); }

void FrameClock::lap(Stage stage) {
    const Clock::time_point t = Clock::now();
    const double d = std::chrono::duration<double, std::milli>(t - mTick).count();
    mStageMs[stage] += d;
    mThisFrame[stage] += d;
    mTick = t;
}

void FrameClock::endFrame() {
    mFrameStages.push_back(mThisFrame);
    mThisFrame = {};
    ++mUiFrame;
}

void FrameClock::report(size_t agents, long long simFrame, float viewScale) const {
    if (mFrameMs.empty()) return;
    std::vector<double> s = mFrameMs;
    std::sort(s.begin(), s.end());
    const double median = s[s.size() / 2], p95 = s[std::min(s.size() - 1, s.size() * 95 / 100)];
    std::printf("crowdsim gui: %zu UI frames, median %.1f ms (%.0f FPS), p95 %.1f ms (%.0f FPS); %zu agents, sim frame %lld\n",
                s.size(), median, 1000.0 / median, p95, 1000.0 / p95, agents, simFrame);
    // Frames per second as a frame counter shows it: frames in each whole second of the
    // run after the first (start-up) one; the lowest and the median of those seconds.
    std::vector<int> perSecond;
    double clock = 0;
    int inSecond = 0;
    for (double f : mFrameMs) {
        clock += f;
        ++inSecond;
        if (clock >= 1000.0) {
            perSecond.push_back(inSecond);
            clock -= 1000.0, inSecond = 0;
        }
    }
    if (perSecond.size() > 2) {
        std::vector<int> seconds(perSecond.begin() + 1, perSecond.end());
        std::sort(seconds.begin(), seconds.end());
        std::printf("crowdsim gui: FPS per whole second over %zu s: lowest %d, median %d\n", seconds.size(),
                    seconds.front(), seconds[seconds.size() / 2]);
    }
    const double n = double(mUiFrame > 0 ? mUiFrame : 1);
    std::printf("crowdsim gui: CPU per UI frame: %.1f ms in all threads, %.1f ms in the UI thread; panels: %.0f triangles\n",
                double(std::clock() - mCpuStart) * 1000.0 / CLOCKS_PER_SEC / n, (threadCpu() - mUiCpuStart) * 1000.0 / n,
                double(mImguiTriangles) / n);
    std::printf("crowdsim gui: 3D view at %.0f%% of the window at the end\n", viewScale * 100);
    std::printf("crowdsim gui: per UI frame: scene build %.1f ms, 3D draw %.1f ms, first-person view %.1f ms, "
                "panels %.1f ms, ImGui draw %.1f ms, swap %.1f ms\n",
                mStageMs[kBuild] / n, mStageMs[kDraw] / n, mStageMs[kView] / n, mStageMs[kPanels] / n,
                mStageMs[kImgui] / n, mStageMs[kSwap] / n);
    // The slowest tenth of the frames, stage by stage: what a p95 is made of.
    const double p90 = s[std::min(s.size() - 1, s.size() * 90 / 100)];
    std::array<double, kStages> slow{};
    int slowCount = 0;
    for (size_t k = 0; k < mFrameMs.size() && k < mFrameStages.size(); ++k)
        if (mFrameMs[k] >= p90) {
            for (int st = 0; st < kStages; ++st) slow[st] += mFrameStages[k][st];
            ++slowCount;
        }
    if (slowCount > 0)
        std::printf("crowdsim gui: slowest tenth (>= %.1f ms): scene build %.1f ms, 3D draw %.1f ms, first-person "
                    "view %.1f ms, panels %.1f ms, ImGui draw %.1f ms, swap %.1f ms\n",
                    p90, slow[kBuild] / slowCount, slow[kDraw] / slowCount, slow[kView] / slowCount,
                    slow[kPanels] / slowCount, slow[kImgui] / slowCount, slow[kSwap] / slowCount);
}

ViewScale::ViewScale(int percent)
    : mAdapting(percent == 0), mFixed(percent > 0 ? float(percent) / 100.0f : 1.0f) {}

void ViewScale::adapt(const std::vector<double>& frameMs, int uiFrame) {
    // On a software renderer the 3D view's fill rate decides the frame rate, so its
    // resolution follows the measured UI frame time (the panels stay sharp; they are drawn at
    // full size). It steers by the slow frames (the 27th of the last 30, about the 90th
    // percentile), not the typical one: the aim is to stay at 30 FPS, not to average it. It
    // steps down at 30 ms, leaving the slowest twentieth room below 33 ms, and up below
    // 22 ms (one step up adds about a third of the 3D view's pixels).
    if (!mAdapting || frameMs.size() < 30 || uiFrame % 30 != 0) return;
    std::vector<double> recent(frameMs.end() - 30, frameMs.end());
    std::nth_element(recent.begin(), recent.begin() + 26, recent.end());
    if (recent[26] > 30.0 && mAdaptive > 0.5f) mAdaptive -= 0.125f;
    else if (recent[26] < 22.0 && mAdaptive < 1.0f) mAdaptive += 0.125f;
}

} // namespace crowd::app

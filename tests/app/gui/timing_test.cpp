// app/gui/timing: the status line's frames per second.
#include <doctest/doctest.h>

#include "app/gui/timing.h"

using Clock = std::chrono::steady_clock;

TEST_SUITE("gui") {

TEST_CASE("the FPS figure counts the frames of the last second, from the second frame on") {
    std::deque<Clock::time_point> recent;
    const Clock::time_point t0 = Clock::now();
    auto at = [&](double s) { return t0 + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s)); };
    // The first frame alone says nothing, however short the time before it.
    CHECK(crowd::app::recentFps(recent, at(0.0003)) == 0.0);
    // 30 frames a second from then on: 30 at once, not a figure decaying from thousands.
    double fps = 0;
    for (int k = 1; k <= 10; ++k) fps = crowd::app::recentFps(recent, at(0.0003 + k / 30.0));
    CHECK(fps == doctest::Approx(30.0));
    // It follows a slowdown within a second: now 10 frames a second.
    for (int k = 1; k <= 12; ++k) fps = crowd::app::recentFps(recent, at(0.0003 + 10 / 30.0 + k / 10.0));
    CHECK(fps == doctest::Approx(10.0));
    // Only about a second of frames is kept.
    CHECK(recent.size() <= 12);
    // A stall longer than the window: the rate over the last two frames.
    fps = crowd::app::recentFps(recent, at(10.0));
    CHECK(fps > 0.1);
    CHECK(fps < 1.0);
}

} // TEST_SUITE

// render/orbit: the viewport camera's arithmetic, without a window. Each mouse gesture is
// checked against what the user sees: the floor point under the cursor before and after.
#include <doctest/doctest.h>

#include <cmath>

#include "render/orbit.h"

using namespace crowd;
using render::Orbit;
using render::ViewArea;
using render::ViewMode;

namespace {

// A 1600 x 900 window with a 320-unit bar on the right and 280 at the bottom.
ViewArea barred() {
    ViewArea a;
    a.width = 1600, a.height = 900;
    a.free = {0, 20, 1280, 600};
    return a;
}

sim::Vec2 under(const Orbit& o, const ViewArea& a, float x, float y) {
    sim::Vec2 g{1e9f, 1e9f};
    REQUIRE(render::floorUnderPixel(render::orbitCamera(o, a), int(a.width), int(a.height), x, y, &g));
    return g;
}

void windowAt(const Orbit& o, const ViewArea& a, float wx, float wy, float* x, float* y) {
    const float p[3] = {wx, wy, 0};
    REQUIRE(render::projectToWindow(render::orbitCamera(o, a), int(a.width), int(a.height), p, x, y));
}

} // namespace

TEST_SUITE("camera") {

TEST_CASE("top-down and plan views have north up and east to the right, whatever the yaw") {
    for (ViewMode mode : {ViewMode::TopDown, ViewMode::Plan})
        for (float yaw : {-90.0f, 0.0f, 37.0f}) {
            Orbit o;
            o.mode = mode, o.yawDeg = yaw, o.target = {10, 5}, o.distance = 30;
            const ViewArea a = barred();
            float x0, y0, xn, yn, xe, ye;
            windowAt(o, a, 10, 5, &x0, &y0);
            windowAt(o, a, 10, 8, &xn, &yn);  // 3 m north
            windowAt(o, a, 13, 5, &xe, &ye);  // 3 m east
            CHECK(std::abs(xn - x0) < 0.01f);
            CHECK(yn < y0 - 10);               // up on the screen
            CHECK(xe > x0 + 10);               // to the right
            CHECK(std::abs(ye - y0) < 0.01f);
            // The target shows at the middle of the free part, not of the window.
            CHECK(x0 == doctest::Approx(640).epsilon(1e-3));
            CHECK(y0 == doctest::Approx(320).epsilon(1e-3));
        }
}

TEST_CASE("the plan view is orthographic: a metre is as many units everywhere") {
    Orbit o;
    o.mode = ViewMode::Plan, o.target = {0, 0}, o.distance = 20;
    const ViewArea a = barred();
    float xa, ya, xb, yb, xc, yc, xd, yd;
    windowAt(o, a, -8, -3, &xa, &ya);
    windowAt(o, a, -7, -3, &xb, &yb);
    windowAt(o, a, 6, 4, &xc, &yc);
    windowAt(o, a, 7, 4, &xd, &yd);
    CHECK(xb - xa == doctest::Approx(xd - xc).epsilon(1e-4));
    CHECK(xb - xa == doctest::Approx(1 / render::metresPerUnit(o, a)).epsilon(1e-3));
    // Switching from top-down to plan keeps the scale at the target.
    Orbit t = o;
    t.mode = ViewMode::TopDown;
    CHECK(render::metresPerUnit(t, a) == doctest::Approx(render::metresPerUnit(o, a)).epsilon(1e-4));
}

TEST_CASE("a pan keeps the grabbed floor point under the cursor in every mode") {
    for (ViewMode mode : {ViewMode::Orbit, ViewMode::TopDown, ViewMode::Plan})
        for (float yaw : {-90.0f, 20.0f, 160.0f}) {
            CAPTURE(int(mode));
            CAPTURE(yaw);
            Orbit o;
            o.mode = mode, o.yawDeg = yaw, o.pitchDeg = 50, o.target = {10, 9}, o.distance = 35;
            const ViewArea a = barred();
            const sim::Vec2 grabbed = under(o, a, 500, 300);
            // A drag in steps, as mouse events come.
            float x = 500, y = 300;
            for (int k = 0; k < 10; ++k) {
                render::panUnderCursor(o, a, x, y, x + 25, y + 12);
                x += 25, y += 12;
            }
            const sim::Vec2 now = under(o, a, x, y);
            CHECK(now.x == doctest::Approx(grabbed.x).epsilon(1e-3));
            CHECK(now.y == doctest::Approx(grabbed.y).epsilon(1e-3));
        }
}

TEST_CASE("a pan that grabs the sky or the horizon does nothing") {
    Orbit o;
    o.pitchDeg = 10, o.target = {0, 0}, o.distance = 40;
    const ViewArea a = barred();
    render::panUnderCursor(o, a, 640, 25, 700, 200); // above the horizon at 10 degrees
    CHECK(o.target.x == 0);
    CHECK(o.target.y == 0);
}

TEST_CASE("the wheel zooms toward the cursor: the floor point under it stays") {
    for (ViewMode mode : {ViewMode::Orbit, ViewMode::TopDown, ViewMode::Plan}) {
        CAPTURE(int(mode));
        Orbit o;
        o.mode = mode, o.target = {10, 9}, o.distance = 35;
        const ViewArea a = barred();
        const sim::Vec2 before = under(o, a, 300, 500);
        render::zoomAt(o, a, 300, 500, 0.9f * 0.9f * 0.9f);
        CHECK(o.distance == doctest::Approx(35 * 0.729f));
        const sim::Vec2 after = under(o, a, 300, 500);
        CHECK(after.x == doctest::Approx(before.x).epsilon(1e-3));
        CHECK(after.y == doctest::Approx(before.y).epsilon(1e-3));
        render::zoomAt(o, a, 300, 500, 1 / 0.729f);
        CHECK(o.distance == doctest::Approx(35));
        CHECK(under(o, a, 300, 500).x == doctest::Approx(before.x).epsilon(1e-3));
    }
}

TEST_CASE("zoom stops at its limits, and still keeps the point under the cursor") {
    Orbit o;
    o.mode = ViewMode::Plan, o.target = {0, 0}, o.distance = 2;
    const ViewArea a = barred();
    const sim::Vec2 before = under(o, a, 200, 200);
    render::zoomAt(o, a, 200, 200, 0.01f);
    CHECK(o.distance == render::kMinDistance);
    CHECK(under(o, a, 200, 200).x == doctest::Approx(before.x).epsilon(1e-3));
    render::zoomAt(o, a, 200, 200, 1e6f);
    CHECK(o.distance == render::kMaxDistance);
}

TEST_CASE("framing puts the whole scene inside the free part, and fills it") {
    const sim::Rect bounds{{0, 0}, {40, 18}};
    for (ViewMode mode : {ViewMode::Orbit, ViewMode::TopDown, ViewMode::Plan})
        for (float yaw : {-90.0f, -45.0f}) {
            CAPTURE(int(mode));
            Orbit o;
            o.mode = mode, o.yawDeg = yaw, o.target = {300, -50}, o.distance = 3;
            const ViewArea a = barred();
            render::frameBounds(o, a, bounds);
            const render::WindowRect f = a.free;
            float minX = 1e9f, maxX = -1e9f, minY = 1e9f, maxY = -1e9f;
            for (float x : {bounds.min.x, bounds.max.x})
                for (float y : {bounds.min.y, bounds.max.y}) {
                    float px, py;
                    windowAt(o, a, x, y, &px, &py);
                    minX = std::min(minX, px), maxX = std::max(maxX, px);
                    minY = std::min(minY, py), maxY = std::max(maxY, py);
                }
            CHECK(minX >= f.x);
            CHECK(maxX <= f.x + f.w);
            CHECK(minY >= f.y);
            CHECK(maxY <= f.y + f.h);
            // Snug: the scene spans most of the free part one way or the other.
            CHECK(std::max((maxX - minX) / f.w, (maxY - minY) / f.h) > 0.75f);
            CHECK(o.target.x == 20);
            CHECK(o.target.y == 9);
        }
}

TEST_CASE("an empty free part means the whole window") {
    ViewArea a;
    a.width = 800, a.height = 600;
    const render::WindowRect f = render::freeRect(a);
    CHECK(f.w == 800);
    CHECK(f.h == 600);
    Orbit o;
    const render::Camera c = render::orbitCamera(o, a);
    CHECK(c.shift[0] == doctest::Approx(0));
    CHECK(c.shift[1] == doctest::Approx(0));
}

TEST_CASE("the grid's spacing keeps its lines apart") {
    CHECK(render::gridStep(0.005f) == doctest::Approx(0.1f)); // 20 units per 0.1 m
    CHECK(render::gridStep(0.02f) == doctest::Approx(0.5f));  // 0.1 m would be 5 units
    CHECK(render::gridStep(0.08f) == doctest::Approx(1.0f));
    CHECK(render::gridStep(0.3f) == doctest::Approx(5.0f));
    CHECK(render::gridStep(1e3f) == doctest::Approx(100.0f));
}

} // TEST_SUITE

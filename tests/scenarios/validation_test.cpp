// The validation scenes of scenarios/tests/: RiMEA tests 1 and 6, the antipodal circle,
// the bidirectional corridor and arrival. Each checks the pass criterion it is known by.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "tests/scenarios/measure.h"
#include "tests/support.h"

using namespace crowd;
using sim::Vec2;

TEST_SUITE("validation") {

TEST_CASE("RiMEA 1: 40 m of corridor at 1.33 m/s take 26-34 s") {
    auto w = test::world(test::scene("tests/rimea_01_corridor.json"));
    const double dt = 1.0 / w->scenario().params.fps;
    double tStart = -1, tEnd = -1;
    for (int f = 0; f < 60 * 50 && w->state().active[0]; ++f) {
        const float before = w->state().pos[0].x;
        w->step();
        const float after = w->state().pos[0].x;
        const double t = double(w->state().frame) * dt;
        if (tStart < 0 && before < 1.0f && after >= 1.0f) tStart = t;
        if (tEnd < 0 && before < 41.0f && after >= 41.0f) tEnd = t;
        const Vec2 p = w->state().pos[0];
        REQUIRE(p.y >= 0.25f - 1e-4f); // body inside the corridor walls
        REQUIRE(p.y <= 1.75f + 1e-4f);
    }
    REQUIRE(tStart >= 0);
    REQUIRE(tEnd >= 0);
    const double travel = tEnd - tStart;
    MESSAGE("RiMEA 1 travel time over 40 m: " << travel << " s");
    CHECK(travel >= 26.0);
    CHECK(travel <= 34.0);
    CHECK(w->state().counters.exited == 1);
    test::checkNoWarnings(*w);
}

TEST_CASE("RiMEA 6: 20 agents round the corner, none through the inner block") {
    auto w = test::world(test::scene("tests/rimea_06_corner.json"));
    const int n = int(w->scenario().agents.size());
    REQUIRE(n == 20);
    for (const auto& a : w->scenario().agents) REQUIRE(a.position.x <= 6.0f);
    int violations = 0;
    int f = 0;
    for (; f < 120 * 50 && w->state().counters.exited < n; ++f) {
        w->step();
        for (int i = 0; i < n; ++i) {
            if (!w->state().active[i]) continue;
            const Vec2 p = w->state().pos[i];
            if (p.x < 10.0f && p.y > 2.0f) ++violations;
        }
    }
    MESSAGE("RiMEA 6: all out after " << f / 50.0 << " s");
    CHECK(w->state().counters.exited == n);
    CHECK(violations == 0);
    test::checkNoWarnings(*w);
}

TEST_CASE("Antipodal circle: all arrive, no deep overlap, none slower than 2x straight line") {
    auto w = test::world(test::scene("tests/antipodal_circle.json"));
    const auto& sc = w->scenario();
    const int n = int(sc.agents.size());
    std::vector<double> arrivedAt(n, -1);
    const double dt = 1.0 / sc.params.fps;
    for (int f = 0; f < 40 * 50; ++f) {
        w->step();
        for (int i = 0; i < n; ++i)
            if (arrivedAt[i] < 0 && w->state().arrived[i]) arrivedAt[i] = double(w->state().frame) * dt;
    }
    double worst = 0;
    for (int i = 0; i < n; ++i) {
        const auto& a = sc.agents[i];
        const Vec2 g = sc.locations[a.goal].position;
        const double straight = std::hypot(g.x - a.position.x, g.y - a.position.y) /
                                std::min(a.body.preferredSpeed, a.steering.maxSpeed);
        INFO("agent " << a.id);
        REQUIRE(arrivedAt[i] > 0);
        worst = std::max(worst, arrivedAt[i] / straight);
    }
    MESSAGE("antipodal circle: slowest agent took " << worst << "x the straight-line time, "
            "deepest overlap " << w->state().counters.maxOverlap * 100 << " cm");
    CHECK(worst <= 2.0);
    CHECK(w->state().counters.overlapEvents == 0);
    CHECK(w->state().counters.maxOverlap <= 0.05f);
    test::checkNoWarnings(*w);
}

TEST_CASE("Bidirectional corridor: everyone through, lanes form, no deep overlap") {
    auto w = test::world(test::scene("tests/bidirectional_corridor.json"));
    const int n = int(w->scenario().agents.size());
    REQUIRE(n == 100);
    double orderSum = 0, chanceSum = 0;
    int orderFrames = 0, f = 0;
    for (; f < 200 * 50 && w->state().counters.exited < n; ++f) {
        w->step();
        int counted = 0;
        double chance = 0;
        const double phi = test::laneOrder(*w, 15, 35, &counted, &chance);
        if (counted >= 30) {
            orderSum += phi;
            chanceSum += chance;
            ++orderFrames;
        }
    }
    REQUIRE(orderFrames > 0);
    const double order = orderSum / orderFrames, chance = chanceSum / orderFrames;
    MESSAGE("bidirectional corridor: all through after " << f / 50.0 << " s; lane order parameter "
            << order << " (shuffled directions: " << chance << ") over " << orderFrames
            << " frames; deepest overlap " << w->state().counters.maxOverlap * 100 << " cm");
    CHECK(w->state().counters.exited == n);
    CHECK(order >= chance + 0.25);
    CHECK(w->state().counters.overlapEvents == 0);
    test::checkNoWarnings(*w);
}

TEST_CASE("Arrival: stops inside the radius and stays") {
    auto w = test::world(test::scene("tests/arrival.json"));
    const auto& L = w->scenario().locations[0];
    int arrivedFrame = -1;
    float worst = 0;
    for (int f = 0; f < 40 * 50; ++f) {
        w->step();
        if (arrivedFrame < 0 && w->state().arrived[0]) arrivedFrame = f;
        if (arrivedFrame >= 0) {
            const Vec2 p = w->state().pos[0];
            worst = std::max(worst, std::hypot(p.x - L.position.x, p.y - L.position.y));
        }
    }
    REQUIRE(arrivedFrame >= 0);
    const Vec2 v = w->state().vel[0];
    MESSAGE("arrival after " << arrivedFrame / 50.0 << " s; farthest from centre afterwards "
            << worst << " m; final speed " << std::hypot(v.x, v.y) << " m/s");
    CHECK(worst <= L.radius);
    CHECK(std::hypot(v.x, v.y) < 0.01);
    CHECK(w->state().arrived[0]);
    CHECK(w->stuckNow() == 0);
    test::checkNoWarnings(*w);
}

} // TEST_SUITE

// sim/world/measure.cpp: measurement lines count crossings per frame and direction exactly,
// areas give density and mean speed, the same for any thread count.
#include <doctest/doctest.h>

#include <cmath>

#include "sim/world/snapshot.h"
#include "tests/support.h"

using namespace crowd;

namespace {

// Two walkers going east, 6 m apart, and one going west between them, each to its own exit.
// Lines: "door" across the whole room at x = 10 (south to north: east is its right), "back"
// the same line the other way round, "north" only its northern part (the walker at y = 8).
const char* kCrossings = R"({
  "version": 1, "name": "crossings",
  "environment": {
    "bounds": {"min": [0, 0], "max": [20, 10]},
    "locations": [{"name": "east south", "position": [19, 2], "exit": true},
                  {"name": "east north", "position": [19, 8], "exit": true},
                  {"name": "west", "position": [1, 5], "exit": true}]
  },
  "agents": [{"id": 1, "position": [2, 2], "goal": "east south"},
             {"id": 2, "position": [2, 8], "goal": "east north"},
             {"id": 3, "position": [12, 5], "goal": "west"}],
  "measurement_lines": [{"name": "door", "from": [10, 0], "to": [10, 10]},
                        {"name": "back", "from": [10, 10], "to": [10, 0]},
                        {"name": "north", "from": [10, 6.5], "to": [10, 10]},
                        {"name": "elsewhere", "from": [15, 4], "to": [15, 6]}]
})";

} // namespace

TEST_SUITE("world") {

TEST_CASE("measurement lines count each crossing once, per direction, in the frame it happens") {
    auto w = test::world(test::inlineScene(kCrossings));
    const sim::Measurements& m = w->state().measurements;
    REQUIRE(m.forward.size() == 4);
    int64_t perFrame[4][2] = {};
    int64_t crossedAt[3] = {-1, -1, -1}; // the frame "door" saw each agent cross
    for (int f = 0; f < 1000; ++f) {
        const float before[3] = {w->state().pos[0].x, w->state().pos[1].x, w->state().pos[2].x};
        w->step();
        for (int l = 0; l < 4; ++l) perFrame[l][0] += m.forward[size_t(l)], perFrame[l][1] += m.backward[size_t(l)];
        for (int i = 0; i < 3; ++i) {
            const float after = w->state().pos[size_t(i)].x;
            if ((before[i] < 10) != (after < 10)) {
                CHECK(crossedAt[i] == -1); // once
                crossedAt[i] = w->state().frame;
                CHECK((i < 2 ? m.forward[0] : m.backward[0]) >= 1);
            }
        }
    }
    CHECK(w->state().counters.exited == 3);
    for (int i = 0; i < 3; ++i) CHECK(crossedAt[i] > 0);
    // door: the two east walkers from its left to its right, the west walker back.
    CHECK(m.forwardTotal[0] == 2);
    CHECK(m.backwardTotal[0] == 1);
    // The same line drawn the other way round swaps the directions.
    CHECK(m.forwardTotal[1] == 1);
    CHECK(m.backwardTotal[1] == 2);
    // Only the northern walker crosses the northern part; nobody the line at x = 15, y 4..6.
    CHECK(m.forwardTotal[2] == 1);
    CHECK(m.backwardTotal[2] == 0);
    CHECK(m.forwardTotal[3] == 0);
    CHECK(m.backwardTotal[3] == 0);
    // The UI's metric samples carry the totals.
    const sim::MetricSample sample = sim::sampleMetrics(*w);
    CHECK(sample.lineForward == m.forwardTotal);
    CHECK(sample.lineBackward == m.backwardTotal);
    // The totals are the sums of the per-frame figures.
    for (int l = 0; l < 4; ++l) {
        CHECK(perFrame[l][0] == m.forwardTotal[size_t(l)]);
        CHECK(perFrame[l][1] == m.backwardTotal[size_t(l)]);
    }
}

TEST_CASE("measurement areas: density and mean speed of the agents inside, edges included") {
    // Five standing agents; the area 2 m x 2 m holds four of them (two on its edges).
    auto w = test::world(test::inlineScene(R"({
      "version": 1, "name": "static",
      "environment": {"bounds": {"min": [0, 0], "max": [10, 10]},
                      "locations": [{"name": "far", "position": [9, 9]}]},
      "agents": [{"id": 1, "position": [1, 1], "mobile": false}, {"id": 2, "position": [2, 2], "mobile": false},
                 {"id": 3, "position": [3, 3], "mobile": false}, {"id": 4, "position": [5, 5], "mobile": false},
                 {"id": 5, "position": [2, 1], "mobile": false}],
      "measurement_areas": [{"name": "m", "rect": {"min": [1, 1], "max": [3, 3]}},
                            {"name": "empty", "rect": {"min": [6, 6], "max": [8, 7]}}]
    })"));
    const sim::Measurements& m = w->state().measurements;
    for (int f = 0; f <= 10; ++f) {
        REQUIRE(m.density.size() == 2);
        CHECK(m.inside[0] == 4);
        CHECK(m.density[0] == 1.0f);
        CHECK(m.speed[0] == 0.0f);
        CHECK(m.inside[1] == 0);
        CHECK(m.density[1] == 0.0f);
        CHECK(m.speed[1] == 0.0f);
        w->step();
    }
    CHECK(m.frames == 12); // frame 0 and 11 steps' frames
    CHECK(sim::sampleMetrics(*w).areaDensity == m.density);
    CHECK(m.densityMax[0] == 1.0f);
}

TEST_CASE("a measurement area's speed is the speed of the walker inside it") {
    auto w = test::world(test::inlineScene(R"({
      "version": 1, "name": "walker",
      "environment": {"bounds": {"min": [0, 0], "max": [20, 4]},
                      "locations": [{"name": "east", "position": [19, 2]}]},
      "agents": [{"id": 1, "position": [1, 2], "goal": "east"}],
      "measurement_areas": [{"name": "m", "rect": {"min": [8, 1], "max": [12, 3]}}]
    })"));
    const sim::Measurements& m = w->state().measurements;
    int insideFrames = 0;
    for (int f = 0; f < 800; ++f) {
        w->step();
        const sim::Vec2 p = w->state().pos[0], v = w->state().vel[0];
        const bool in = p.x >= 8 && p.x <= 12 && p.y >= 1 && p.y <= 3;
        CHECK(m.inside[0] == (in ? 1 : 0));
        CHECK(m.density[0] == (in ? 1.0f / 8.0f : 0.0f));
        if (in) {
            ++insideFrames;
            CHECK(m.speed[0] == doctest::Approx(std::hypot(v.x, v.y)).epsilon(1e-5));
        }
    }
    CHECK(insideFrames > 100); // 4 m at about 1.3 m/s, 50 frames a second
}

TEST_CASE("measurements are the same with 1 and 2 threads") {
    const auto sc = test::inlineScene(R"({
      "version": 1, "name": "many",
      "environment": {"bounds": {"min": [0, 0], "max": [40, 40]},
                      "locations": [{"name": "a", "position": [35, 35], "radius": 3}, {"name": "b", "position": [5, 35], "radius": 3}]},
      "spawn_groups": [{"count": 600, "first_id": 1, "area": {"min": [2, 2], "max": [38, 20]}, "goals": ["a", "b"]}],
      "measurement_lines": [{"name": "mid", "from": [0, 22], "to": [40, 22]}, {"name": "x", "from": [20, 0], "to": [20, 40]}],
      "measurement_areas": [{"name": "m", "rect": {"min": [10, 10], "max": [30, 25]}}]
    })");
    auto one = test::world(sc, 1), two = test::world(sc, 2);
    int64_t crossedOne = 0, crossedTwo = 0;
    for (int f = 0; f < 600; ++f) {
        one->step();
        two->step();
        const sim::Measurements &a = one->state().measurements, &b = two->state().measurements;
        REQUIRE(a.forward == b.forward);
        REQUIRE(a.backward == b.backward);
        REQUIRE(a.inside == b.inside);
        REQUIRE(a.density == b.density);
        REQUIRE(a.speed == b.speed);
        crossedOne += a.forward[0] + a.backward[0];
        crossedTwo += b.forward[0] + b.backward[0];
    }
    CHECK(one->hash() == two->hash());
    CHECK(crossedOne == crossedTwo);
    CHECK(crossedOne > 100); // the crowd walks north across "mid"
}

} // TEST_SUITE

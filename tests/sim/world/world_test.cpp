// sim/world: the frame pipeline, replanning, stuck detection, exits, threads.
#include <doctest/doctest.h>

#include "tests/support.h"

using namespace crowd;

namespace {

const char* kBlocked = R"({
  "version": 1, "name": "blocked",
  "environment": {
    "bounds": {"min": [0, 0], "max": [20, 10]},
    "walls": [{"points": [[12, 0], [12, 10]], "thickness": 0.3}],
    "locations": [{"name": "beyond", "position": [18, 5]}, {"name": "near", "position": [4, 5]}]
  },
  "agents": [{"id": 1, "position": [2, 5], "goal": "beyond"}]
})";

} // namespace

TEST_SUITE("world") {

TEST_CASE("an agent that cannot reach its goal is detected as stuck, once per episode") {
    auto w = test::world(test::inlineScene(kBlocked));
    for (int f = 0; f < 30 * 50; ++f) w->step();
    CHECK(w->stuckNow() == 1);
    CHECK(w->state().counters.stuckEpisodes == 1);
    CHECK(w->state().pos[0].x < 12.0f - 0.15f - 0.25f + 1e-3f);
    // A reachable goal ends the episode.
    w->setGoal(0, 1);
    for (int f = 0; f < 20 * 50; ++f) w->step();
    CHECK(w->stuckNow() == 0);
    CHECK(w->state().arrived[0]);
}

TEST_CASE("a goal change replans the path") {
    auto w = test::world(test::inlineScene(kBlocked));
    w->step();
    const auto plans = w->state().counters.replans;
    CHECK(plans == 1);
    w->setGoal(0, 1);
    w->step();
    CHECK(w->state().counters.replans == plans + 1);
    CHECK(w->state().path[0].goal == 1);
}

TEST_CASE("an agent pushed off its corridor replans") {
    auto w = test::world(test::scene("tests/arrival.json"));
    for (int f = 0; f < 50; ++f) w->step();
    CHECK(w->state().counters.strayReplans == 0);
    const auto plans = w->state().counters.replans;
    w->setPosition(0, {w->state().pos[0].x, 7.0f}); // a shove 3 m sideways
    w->step();
    w->step();
    CHECK(w->state().counters.strayReplans == 1);
    CHECK(w->state().counters.replans == plans + 1);
    CHECK(w->state().path[0].from.y == doctest::Approx(7.0f).epsilon(0.02));
}

TEST_CASE("the result does not depend on the number of threads") {
    auto sc = test::scene("tests/bidirectional_corridor.json");
    auto a = test::world(sc, 1), b = test::world(sc, 2), c = test::world(sc, 4);
    for (int f = 0; f < 200; ++f) {
        a->step();
        b->step();
        c->step();
        REQUIRE(a->hash() == b->hash());
        REQUIRE(a->hash() == c->hash());
    }
}

TEST_CASE("systems are timed") {
    auto w = test::world(test::scene("tests/arrival.json"));
    for (int f = 0; f < 10; ++f) w->step();
    CHECK(w->times().total[sim::SystemTimes::Operational] > 0);
    CHECK(w->times().total[sim::SystemTimes::Tactical] > 0);
}

} // TEST_SUITE

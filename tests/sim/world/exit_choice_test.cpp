// sim/world/exit_choice.cpp: "nearest exit" picks the exit with the shortest navmesh path.
#include <doctest/doctest.h>

#include "tests/support.h"

using namespace crowd;

TEST_SUITE("world") {

TEST_CASE("nearest exit: the shortest path wins over the straight line") {
    // "behind" is 4 m away in a straight line but behind a wall (the way round is about
    // 9 m); "open" is 7 m away with nothing between.
    auto w = test::world(test::inlineScene(R"({
      "version": 1, "name": "exits",
      "environment": {"bounds": {"min": [0, 0], "max": [30, 10]},
                      "walls": [{"points": [[12, 0], [12, 8]], "thickness": 0.2}],
                      "locations": [{"name": "behind", "position": [14, 5], "exit": true},
                                    {"name": "open", "position": [3, 5], "exit": true},
                                    {"name": "stand", "position": [20, 2]}]},
      "agents": [{"id": 1, "position": [10, 5], "goal": "nearest exit"},
                 {"id": 2, "position": [16, 5], "goal": "nearest exit"}]
    })"));
    CHECK(w->state().goal[0] == 1); // open
    CHECK(w->state().goal[1] == 0); // behind: on its side of the wall
    CHECK(w->nearestExit({11.5f, 9.5f}) == 0); // at the wall's end, round it is shorter
    for (int f = 0; f < 20 * 50; ++f) w->step();
    CHECK(w->state().counters.exited == 2);
    test::checkNoWarnings(*w);
}

TEST_CASE("nearest exit: a tie goes to the exit listed first; closed exits only when all are") {
    auto w = test::world(test::inlineScene(R"({
      "version": 1, "name": "tie",
      "environment": {"bounds": {"min": [0, 0], "max": [10, 10]},
                      "locations": [{"name": "west", "position": [2, 5], "exit": true},
                                    {"name": "east", "position": [8, 5], "exit": true}]},
      "agents": [{"id": 1, "position": [5, 5], "goal": "nearest exit"}],
      "events": [{"frame": 1, "kind": "location", "location": "west", "open": false}]
    })"));
    CHECK(w->state().goal[0] == 0);
    w->step();
    w->step();
    CHECK(w->nearestExit({5, 5}) == 1); // west is closed now
    CHECK(w->nearestExit({2.5f, 5}) == 1);
}

} // TEST_SUITE

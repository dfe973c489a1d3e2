// sim/world/entry.cpp: agents of a source enter at their frames, at their spots, later when a
// spot is covered; not in the world before (no body, no rows, not counted); the study
// features together are the same with 1 and 2 threads.
#include <doctest/doctest.h>

#include <cmath>

#include "tests/support.h"

using namespace crowd;

TEST_SUITE("world") {

TEST_CASE("a source enters its agents at their frames") {
    // 2 agents a second from frame 50: agent k enters at frame 50 + 25 k, 10 of them.
    auto sc = test::inlineScene(R"({
      "version": 1, "name": "source",
      "environment": {"bounds": {"min": [0, 0], "max": [40, 10]},
                      "locations": [{"name": "exit", "position": [39, 5], "exit": true}]},
      "sources": [{"first_id": 1, "count": 10, "area": {"min": [1, 3], "max": [3, 7]}, "rate": 2,
                   "start_frame": 50, "goals": ["exit"]}]
    })");
    REQUIRE(sc->agents.size() == 10);
    for (size_t k = 0; k < 10; ++k) CHECK(sc->agents[k].enterFrame == 50 + 25 * int64_t(k));
    auto w = test::world(sc);
    const sim::SimState& s = w->state();
    std::vector<int64_t> entered(10, -1);
    for (int f = 0; f <= 600; ++f) {
        int active = 0, waitingDue = 0, due = 0;
        for (size_t k = 0; k < 10; ++k) {
            if (s.active[k] && entered[k] < 0) {
                entered[k] = s.frame;
                // At its drawn spot, standing, never before its frame.
                CHECK(s.pos[k].x == sc->agents[k].position.x);
                CHECK(s.pos[k].y == sc->agents[k].position.y);
                CHECK(s.frame >= sc->agents[k].enterFrame);
            }
            CHECK(s.waitingEntry[k] == (entered[k] < 0 ? 1 : 0));
            active += s.active[k];
            due += s.frame >= sc->agents[k].enterFrame;
            waitingDue += s.waitingEntry[k] && s.frame >= sc->agents[k].enterFrame;
        }
        // Nobody is in the world before its frame; whoever is due is in it, has left, or waits.
        CHECK(active + s.counters.exited + waitingDue == due);
        w->step();
    }
    CHECK(s.counters.entered == 10);
    // Each frame an entry waited is counted once.
    int64_t waited = 0;
    for (size_t k = 0; k < 10; ++k) waited += entered[k] - sc->agents[k].enterFrame;
    CHECK(waited == s.counters.entryDelays);
    CHECK(waited < 100); // a 2 m x 4 m area, 0.5 s apart: now and then one waits a little
    test::checkNoWarnings(*w);
}

TEST_CASE("a source's count can come from end_frame; a period instead of a rate") {
    auto sc = test::inlineScene(R"({
      "version": 1, "name": "source",
      "environment": {"bounds": {"min": [0, 0], "max": [40, 10]},
                      "locations": [{"name": "exit", "position": [39, 5], "exit": true}]},
      "sources": [{"first_id": 1, "area": {"min": [1, 3], "max": [3, 7]}, "period": 1.5,
                   "start_frame": 10, "end_frame": 310, "goals": ["exit"]}]
    })");
    // Frames 10, 85, 160, 235, 310.
    REQUIRE(sc->agents.size() == 5);
    CHECK(sc->agents[4].enterFrame == 310);
}

TEST_CASE("an entry whose spot is covered waits, frame by frame, the same way every time") {
    // A point-sized area: every agent wants the same spot; 10 a second is faster than they clear it.
    const std::string text = R"({
      "version": 1, "name": "crowded door",
      "environment": {"bounds": {"min": [0, 0], "max": [12, 10]},
                      "locations": [{"name": "exit", "position": [11, 5], "exit": true}]},
      "sources": [{"first_id": 1, "count": 20, "area": {"min": [1, 5], "max": [1.01, 5.01]}, "rate": 10,
                   "goals": ["exit"]}]
    })";
    auto run = [&](int threads) {
        auto w = test::world(test::inlineScene(text), threads);
        const sim::SimState& s = w->state();
        std::vector<int64_t> entered(20, -1);
        for (int f = 0; f < 2500; ++f) {
            for (size_t k = 0; k < 20; ++k)
                if (s.active[k] && entered[k] < 0) {
                    entered[k] = s.frame;
                    // Entering, it overlaps nobody.
                    for (size_t j = 0; j < 20; ++j)
                        if (j != k && s.active[j])
                            CHECK(std::hypot(s.pos[j].x - s.pos[k].x, s.pos[j].y - s.pos[k].y) >= 0.5f);
                }
            w->step();
        }
        CHECK(s.counters.entered == 20);
        CHECK(s.counters.exited == 20);
        CHECK(s.counters.entryDelays > 0);
        int64_t waited = 0;
        for (size_t k = 0; k < 20; ++k) {
            CHECK(entered[k] >= int64_t(5 * k)); // never before its frame
            waited += entered[k] - int64_t(5 * k);
        }
        CHECK(waited == s.counters.entryDelays);
        return std::make_pair(entered, s.counters.entryDelays);
    };
    const auto a = run(1), b = run(1), c = run(2);
    CHECK(a == b);
    CHECK(a == c);
}

TEST_CASE("pedestrian study features together are the same with 1 and 2 threads") {
    const auto sc = test::inlineScene(R"({
      "version": 1, "name": "evacuation",
      "environment": {"bounds": {"min": [0, 0], "max": [40, 40]},
                      "walls": [{"points": [[20, 0], [20, 18]]}, {"points": [[20, 22], [20, 40]]}],
                      "locations": [{"name": "west", "position": [1, 20], "radius": 1.5, "exit": true},
                                    {"name": "east", "position": [39, 20], "radius": 1.5, "exit": true}]},
      "spawn_groups": [{"count": 600, "first_id": 1, "area": {"min": [2, 2], "max": [38, 38]}, "goals": ["nearest exit"],
                        "speed": {"mean": 1.34, "sd": 0.26, "min": 0.6, "max": 1.8},
                        "premovement": {"mean": 2, "sd": 1, "min": 0, "max": 5}}],
      "sources": [{"first_id": 1000, "count": 100, "area": {"min": [5, 5], "max": [15, 35]}, "rate": 10,
                   "goals": ["nearest exit"]}],
      "measurement_lines": [{"name": "door", "from": [20, 18], "to": [20, 22]}],
      "measurement_areas": [{"name": "m", "rect": {"min": [16, 16], "max": [24, 24]}}]
    })");
    auto one = test::world(sc, 1), two = test::world(sc, 2);
    for (int f = 0; f < 500; ++f) {
        one->step();
        two->step();
        if (f % 50 == 0) REQUIRE(one->hash() == two->hash());
    }
    CHECK(one->hash() == two->hash());
    CHECK(one->state().measurements.forwardTotal == two->state().measurements.forwardTotal);
    CHECK(one->state().measurements.backwardTotal == two->state().measurements.backwardTotal);
    CHECK(one->state().counters.entered == two->state().counters.entered);
    CHECK(one->state().counters.entered > 50); // the rest wait for the crowd to clear their spots
    CHECK(one->state().counters.entryDelays == two->state().counters.entryDelays);
    CHECK(one->state().counters.exited > 0);
}

} // TEST_SUITE

// sim/world/premovement.cpp and the steering's gate: each agent stands until its premovement
// time and starts walking within 2 frames of it, never counted as stuck while it waits.
#include <doctest/doctest.h>

#include <cmath>

#include "tests/support.h"

using namespace crowd;

TEST_SUITE("world") {

TEST_CASE("premovement: each agent starts moving within 2 frames of its time") {
    // 20 agents 2 m apart in a row, walking north to a wide place; premovement drawn per
    // agent between 1 and 12 s, and one more agent with a fixed 6 s.
    std::string agents = R"({"id": 100, "position": [41, 2], "goal": "north", "premovement": 6})";
    for (int k = 0; k < 20; ++k)
        agents.append(R"(, {"id": )").append(std::to_string(k + 1)).append(R"(, "position": [)")
            .append(std::to_string(1 + 2 * k)).append(R"(, 2], "goal": "north", )")
            .append(R"("premovement": {"mean": 6, "sd": 4, "min": 1, "max": 12}})");
    auto sc = test::inlineScene(std::string(R"({
      "version": 1, "name": "premovement",
      "environment": {"bounds": {"min": [0, 0], "max": [42, 30]},
                      "locations": [{"name": "north", "position": [21, 28], "radius": 20}]},
      "agents": [)").append(agents).append("]}"));
    auto w = test::world(sc);
    const size_t n = w->state().size();
    REQUIRE(n == 21);
    CHECK(sc->agents.back().startFrame == 300);
    std::vector<int64_t> started(n, -1);
    for (int f = 0; f < 14 * 50; ++f) {
        w->step();
        for (size_t i = 0; i < n; ++i) {
            const sim::Vec2 v = w->state().vel[i];
            if (started[i] < 0 && std::hypot(v.x, v.y) > 0.01f) started[i] = w->state().frame;
        }
        CHECK(w->stuckNow() == 0);
    }
    int64_t lo = 1 << 30, hi = 0;
    for (size_t i = 0; i < n; ++i) {
        const int64_t t = sc->agents[i].startFrame;
        INFO("agent ", sc->agents[i].id, " premovement ends at frame ", t, ", moved at ", started[i]);
        CHECK(started[i] > t);       // still before it
        CHECK(started[i] <= t + 2);  // and within 2 frames of it
        lo = std::min(lo, t), hi = std::max(hi, t);
    }
    CHECK(hi - lo > 150); // the times differ
    CHECK(w->state().counters.stuckEpisodes == 0);
}

} // TEST_SUITE

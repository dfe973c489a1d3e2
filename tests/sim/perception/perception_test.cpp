// sim/perception: field of view, range, line of sight against walls and obstacles, the
// friend flag, bearings, ordering, the grid path against the brute-force one, and describe().
#include <doctest/doctest.h>

#include <cmath>
#include <string>
#include <vector>

#include "tests/support.h"
#include "sim/perception/perception.h"

using namespace crowd;
using sim::Vec2;

namespace {

// Open 40 m room. Agent 1 (index 0) counts agent 2 as a friend; nobody else has friends.
const char* kOpen = R"({
  "version": 1, "name": "open",
  "environment": {
    "bounds": {"min": [0, 0], "max": [40, 40]},
    "locations": [{"name": "north", "position": [10, 35]}]
  },
  "agents": [
    {"id": 1, "position": [10, 10], "friends": [2]},
    {"id": 2, "position": [15, 10]},
    {"id": 3, "position": [5, 10]},
    {"id": 4, "position": [30, 30]},
    {"id": 5, "position": [35, 35]},
    {"id": 6, "position": [35, 5]}
  ]
})";

// A full-height wall, a low barrier, a table, a booth, and a rotated screen.
const char* kBlockers = R"({
  "version": 1, "name": "blockers",
  "environment": {
    "bounds": {"min": [0, 0], "max": [40, 50]},
    "walls": [{"points": [[20, 5], [20, 15]], "thickness": 0.2},
              {"points": [[30, 35], [30, 45]], "thickness": 0.2, "height": 1.0}],
    "obstacles": [
      {"name": "table", "center": [20, 25], "size": [2, 1], "height": 0.8},
      {"name": "booth", "center": [20, 35], "size": [2, 2], "height": 2.0},
      {"name": "screen", "center": [10, 45], "size": [4, 0.2], "rotation": 90, "height": 2.0}
    ],
    "locations": [{"name": "booth desk", "position": [20, 35]}]
  },
  "agents": [{"id": 1, "position": [15, 10]}, {"id": 2, "position": [25, 10]}]
})";

struct Rig {
    std::shared_ptr<const sim::Scenario> sc;
    sim::SightGeometry geo;
    sim::SimState s;
    explicit Rig(const char* json) : sc(test::inlineScene(json)) {
        geo.build(*sc);
        s = test::world(sc)->state();
    }
    sim::Perception see(int agent, sim::PerceptionParams p = {}) const {
        return sim::perceive(*sc, geo, s, p, agent);
    }
    std::vector<int> seen(int agent, sim::PerceptionParams p = {}) const {
        std::vector<int> out;
        for (const auto& a : see(agent, p).agents) out.push_back(a.agent);
        return out;
    }
};

Vec2 polar(Vec2 c, float deg, float r) {
    const float a = deg * 3.14159265358979f / 180.0f;
    return {c.x + r * std::cos(a), c.y + r * std::sin(a)};
}

using Ids = std::vector<int>;

} // namespace

TEST_SUITE("perception") {

TEST_CASE("field of view: in and out, from velocity, goal or the default east heading") {
    Rig r(kOpen);
    const Vec2 eye = {10, 10};
    r.s.pos[1] = polar(eye, 0, 4);    // ahead
    r.s.pos[2] = polar(eye, 180, 3);  // behind
    r.s.pos[3] = polar(eye, 55, 5);   // inside the 60° half-angle
    r.s.pos[4] = polar(eye, 65, 5.5f); // outside it
    r.s.pos[5] = polar(eye, -59, 6);  // inside, to the right
    CHECK(r.seen(0) == Ids{1, 3, 5}); // no velocity, no goal: facing +x
    CHECK(r.seen(0, {360, 20, 12}) == Ids{2, 1, 3, 4, 5});

    r.s.vel[0] = {-1, 0}; // walking west
    CHECK(r.seen(0) == Ids{2});

    r.s.vel[0] = {0, 0.04f}; // too slow to count: the goal (north, straight up) decides
    r.s.goal[0] = 0;
    CHECK(r.seen(0) == Ids{3, 4});
    const Vec2 h = sim::heading(*r.sc, r.s, 0);
    CHECK(h.x == doctest::Approx(0.0f));
    CHECK(h.y == doctest::Approx(1.0f));
}

TEST_CASE("range is centre to centre, and exited agents neither see nor are seen") {
    Rig r(kOpen);
    r.s.pos[1] = {29.9f, 10};
    r.s.pos[2] = {30.5f, 10.5f};
    CHECK(r.seen(0) == Ids{1});
    CHECK(r.seen(0, {120, 25, 12}) == Ids{1, 2});
    CHECK(r.seen(0, {120, 1000, 12}) == Ids{1, 2, 5, 3, 4}); // clamped to 200 m: all in view
    r.s.active[1] = 0;
    CHECK(r.seen(0) == Ids{});
    r.s.active[0] = 0;
    const sim::Perception p = r.see(0, {360, 200, 12});
    CHECK(p.agent == 0);
    CHECK(p.agents.empty());
    CHECK(p.locations.empty());
}

TEST_CASE("a wall blocks sight, within its half thickness; a low barrier does not") {
    Rig r(kBlockers);
    const sim::PerceptionParams all = {360, 20, 12};
    CHECK(r.seen(0, all) == Ids{});
    CHECK_FALSE(r.geo.visible({15, 10}, {25, 10}));
    // The line to (25, 20.1) passes 0.035 m from the wall's end: inside the 0.1 m half thickness.
    r.s.pos[1] = {25, 20.1f};
    CHECK(r.seen(0, all) == Ids{});
    r.s.pos[1] = {25, 20.4f}; // 0.14 m clear of the end
    CHECK(r.seen(0, all) == Ids{1});
    // The 1 m barrier at x = 30 is below eye level.
    r.s.pos[0] = {25, 40};
    r.s.pos[1] = {35, 40};
    CHECK(r.seen(0, all) == Ids{1});
    CHECK(r.geo.segmentCount() == 1 + 4 + 4); // the tall wall, the booth, the screen
}

TEST_CASE("sight does not cross the outside of an L-shaped floor") {
    Rig r(R"({
      "version": 1, "name": "L",
      "environment": {
        "bounds": {"min": [0, 0], "max": [20, 20]},
        "floor": [{"min": [0, 0], "max": [20, 10]}, {"min": [0, 0], "max": [10, 20]}]
      },
      "agents": [{"id": 1, "position": [18, 5]}, {"id": 2, "position": [5, 18]}]
    })");
    const sim::PerceptionParams all = {360, 40, 12};
    CHECK(r.seen(0, all) == Ids{}); // the line passes (11.5, 11.5), off the floor
    r.s.pos[1] = {5, 12};           // within one arm, then the other: covered by their union
    CHECK(r.seen(0, all) == Ids{1});
    r.s.pos[1] = {5, 8};            // inside one rectangle
    CHECK(r.seen(0, all) == Ids{1});
    CHECK(r.geo.visible({5, 5}, {5, 19}));
    CHECK_FALSE(r.geo.visible({19, 9}, {9, 19}));
}

TEST_CASE("people see over a low table, not through a tall booth or a rotated screen") {
    Rig r(kBlockers);
    const sim::PerceptionParams all = {360, 20, 12};
    r.s.pos[0] = {15, 25};
    r.s.pos[1] = {25, 25};
    sim::Perception p = r.see(0, all);
    REQUIRE(p.agents.size() == 1);
    CHECK(p.agents[0].agent == 1);
    REQUIRE(p.obstacles.size() >= 1);
    CHECK(p.obstacles[0].obstacle == 0); // the table, its near face 4 m ahead
    CHECK(p.obstacles[0].distance == doctest::Approx(4.0f));
    CHECK(p.obstacles[0].bearing == doctest::Approx(0.0f));

    r.s.pos[0] = {15, 35};
    r.s.pos[1] = {25, 35};
    p = r.see(0, all);
    CHECK(p.agents.empty());
    // The booth itself is seen, and so is the location on it.
    REQUIRE(p.obstacles.size() >= 1);
    CHECK(p.obstacles[0].obstacle == 1);
    CHECK(p.obstacles[0].distance == doctest::Approx(4.0f));
    REQUIRE(p.locations.size() == 1);
    CHECK(p.locations[0].location == 0);
    CHECK(p.locations[0].distance == doctest::Approx(5.0f));

    // Rotated 90°, the 4 m screen at (10, 45) spans y 43..47 across x = 10.
    r.s.pos[0] = {5, 45};
    r.s.pos[1] = {15, 45};
    CHECK(r.seen(0, all) == Ids{});
    r.s.pos[1] = {15, 48}; // crosses x = 10 at y = 46.5, still behind the screen
    CHECK(r.seen(0, all) == Ids{});
    r.s.pos[1] = {15, 49.5f}; // crosses at y = 47.25, past its end
    CHECK(r.seen(0, all) == Ids{1});
}

TEST_CASE("an obstacle is seen when only a corner of it is in the field of view") {
    Rig r(kBlockers);
    // From (15, 27) facing east with a 60° half-angle: the booth's nearest point (19, 34) and
    // centre lie outside the view, its corner (21, 34) at 49° inside it.
    r.s.pos[0] = {15, 27};
    const sim::Perception p = r.see(0);
    bool booth = false;
    for (const auto& o : p.obstacles)
        if (o.obstacle == 1) {
            booth = true;
            CHECK(o.distance == doctest::Approx(std::hypot(4.0f, 7.0f)));
            CHECK(o.bearing > 60.0f); // the nearest point's bearing, as documented
        }
    CHECK(booth);
}

TEST_CASE("the friend flag is directed") {
    Rig r(kOpen);
    r.s.vel[1] = {-1, 0}; // agent 2 faces agent 1
    sim::Perception a = r.see(0);
    sim::Perception b = r.see(1);
    REQUIRE(!a.agents.empty());
    REQUIRE(!b.agents.empty());
    CHECK(a.agents[0].agent == 1);
    CHECK(a.agents[0].isFriend);
    CHECK(b.agents[0].agent == 0);
    CHECK_FALSE(b.agents[0].isFriend);
}

TEST_CASE("bearings: zero ahead, positive to the left, 180 straight behind") {
    Rig r(kOpen);
    r.s.pos[1] = {12, 12};
    r.s.pos[2] = {12, 8};
    r.s.pos[3] = {7, 10};
    r.s.pos[4] = {10, 11};
    r.s.pos[5] = {14, 10};
    const sim::Perception p = r.see(0, {360, 20, 12});
    REQUIRE(p.agents.size() == 5);
    auto bearingOf = [&](int agent) {
        for (const auto& a : p.agents)
            if (a.agent == agent) return a.bearing;
        return -999.0f;
    };
    CHECK(bearingOf(1) == doctest::Approx(45.0f));
    CHECK(bearingOf(2) == doctest::Approx(-45.0f));
    CHECK(bearingOf(3) == 180.0f);
    CHECK(bearingOf(4) == doctest::Approx(90.0f));
    CHECK(bearingOf(5) == 0.0f);
}

TEST_CASE("agents are sorted by distance then index and capped at the nearest maxAgents") {
    Rig r(kOpen);
    r.s.pos[1] = {13, 10}; // 3 m
    r.s.pos[2] = {10, 13}; // 3 m: tie, broken by index
    r.s.pos[3] = {8, 10};  // 2 m
    r.s.pos[4] = {15, 10}; // 5 m
    r.s.pos[5] = {10, 6};  // 4 m
    CHECK(r.seen(0, {360, 20, 12}) == Ids{3, 1, 2, 5, 4});
    CHECK(r.seen(0, {360, 20, 3}) == Ids{3, 1, 2});
    CHECK(r.seen(0, {360, 20, 0}) == Ids{});
    const sim::Perception p = r.see(0, {360, 20, 12});
    for (size_t k = 1; k < p.agents.size(); ++k)
        CHECK(p.agents[k - 1].distance <= p.agents[k].distance);
}

TEST_CASE("perceiveAll equals perceive on a 200-agent random scene with walls") {
    auto sc = test::inlineScene(R"({
      "version": 1, "name": "many",
      "environment": {
        "bounds": {"min": [0, 0], "max": [60, 60]},
        "walls": [{"points": [[10, 10], [30, 12], [31, 40]], "thickness": 0.3},
                  {"points": [[45, 5], [45, 55]], "thickness": 0.2}],
        "obstacles": [
          {"name": "kiosk", "center": [20, 45], "size": [4, 3], "rotation": 30, "height": 2.5},
          {"name": "bench", "center": [50, 30], "size": [3, 1], "height": 0.5}],
        "locations": [{"name": "a", "position": [5, 5]}, {"name": "b", "position": [55, 55]},
                      {"name": "c", "position": [38, 20]}]
      },
      "spawn_groups": [{"count": 200, "first_id": 1, "area": {"min": [1, 1], "max": [59, 59]}}]
    })");
    sim::SimState s = test::world(sc)->state();
    sim::Rng rng;
    rng.s = 12345;
    const int n = int(s.size());
    REQUIRE(n == 200);
    for (int i = 0; i < n; ++i) {
        s.pos[i] = {float(1 + 58 * rng.uniform()), float(1 + 58 * rng.uniform())};
        const bool still = rng.uniform() < 0.2;
        s.vel[i] =
            still ? Vec2{} : Vec2{float(3 * rng.uniform() - 1.5), float(3 * rng.uniform() - 1.5)};
        s.goal[i] = rng.uniform() < 0.5 ? int(rng.next() % 3) : -1;
        s.active[i] = rng.uniform() < 0.9;
    }
    sim::SightGeometry geo;
    geo.build(*sc);
    std::vector<int> everyone(n);
    for (int i = 0; i < n; ++i) everyone[i] = i;
    std::vector<sim::Perception> all;
    // Narrow and short, wide and capped hard (the ring scan stops early), uncapped.
    for (const sim::PerceptionParams params : {sim::PerceptionParams{150, 15, 12},
                                               sim::PerceptionParams{360, 40, 5},
                                               sim::PerceptionParams{90, 8, 1000}}) {
        CAPTURE(params.fovDeg);
        sim::perceiveAll(*sc, geo, s, params, everyone, all);
        REQUIRE(all.size() == size_t(n));
        for (int i = 0; i < n; ++i) {
            const sim::Perception one = sim::perceive(*sc, geo, s, params, i);
            const sim::Perception& many = all[i];
            CHECK(many.agent == i);
            REQUIRE(one.agents.size() == many.agents.size());
            for (size_t k = 0; k < one.agents.size(); ++k) {
                CHECK(one.agents[k].agent == many.agents[k].agent);
                CHECK(one.agents[k].isFriend == many.agents[k].isFriend);
                CHECK(one.agents[k].distance == many.agents[k].distance);
                CHECK(one.agents[k].bearing == many.agents[k].bearing);
                CHECK(std::fabs(many.agents[k].bearing) <= params.fovDeg * 0.5f + 1e-3f);
            }
            REQUIRE(one.obstacles.size() == many.obstacles.size());
            for (size_t k = 0; k < one.obstacles.size(); ++k)
                CHECK(one.obstacles[k].obstacle == many.obstacles[k].obstacle);
            REQUIRE(one.locations.size() == many.locations.size());
            for (size_t k = 0; k < one.locations.size(); ++k)
                CHECK(one.locations[k].location == many.locations[k].location);
            CHECK(int(many.agents.size()) <= params.maxAgents);
        }
    }

    const sim::PerceptionParams params = {150, 15, 12};
    sim::perceiveAll(*sc, geo, s, params, everyone, all);
    size_t seen = 0;
    for (const auto& p : all) seen += p.agents.size();
    // The walls matter: without them more agents are seen.
    sim::SightGeometry none;
    std::vector<sim::Perception> open;
    sim::perceiveAll(*sc, none, s, params, everyone, open);
    size_t seenOpen = 0;
    for (const auto& p : open) seenOpen += p.agents.size();
    MESSAGE("agents seen: " << seen << " with walls, " << seenOpen << " without");
    CHECK(seen > 100);
    CHECK(seenOpen > seen);

    // A partial list in another order fills out[k] for agents[k].
    const std::vector<int> some = {150, 3, 77};
    sim::perceiveAll(*sc, geo, s, params, some, all);
    REQUIRE(all.size() == 3);
    for (size_t k = 0; k < some.size(); ++k) {
        CHECK(all[k].agent == some[k]);
        CHECK(all[k].agents.size() == sim::perceive(*sc, geo, s, params, some[k]).agents.size());
    }
}

TEST_CASE("the sight grid walk agrees with testing every wall") {
    // Random thick walls in a 50 m room; sight lines between random points.
    sim::Rng rng;
    rng.s = 777;
    std::string walls;
    struct Seg {
        Vec2 a, b;
        float half;
    };
    std::vector<Seg> segs;
    for (int k = 0; k < 40; ++k) {
        const Vec2 a = {float(2 + 46 * rng.uniform()), float(2 + 46 * rng.uniform())};
        const Vec2 b = {float(std::clamp(a.x + 12 * (rng.uniform() - 0.5), 1.0, 49.0)),
                        float(std::clamp(a.y + 12 * (rng.uniform() - 0.5), 1.0, 49.0))};
        const float t = float(0.05 + 0.5 * rng.uniform());
        segs.push_back({a, b, t * 0.5f});
        if (k) walls += ",";
        walls += "{\"points\": [[" + std::to_string(a.x) + "," + std::to_string(a.y) + "],[" +
                 std::to_string(b.x) + "," + std::to_string(b.y) + "]], \"thickness\": " +
                 std::to_string(t) + "}";
    }
    auto sc = test::inlineScene(R"({"version": 1, "name": "maze", "environment": {
        "bounds": {"min": [0, 0], "max": [50, 50]}, "walls": [)" + walls + "]}}");
    // Read the walls back as loaded (the text round trip rounds them).
    segs.clear();
    for (const auto& w : sc->walls) segs.push_back({w.points[0], w.points[1], w.thickness * 0.5f});
    sim::SightGeometry geo;
    geo.build(*sc);

    auto dist2 = [](double px, double py, Vec2 a, Vec2 b) {
        const double dx = b.x - a.x, dy = b.y - a.y, l2 = dx * dx + dy * dy;
        double t = l2 > 0 ? ((px - a.x) * dx + (py - a.y) * dy) / l2 : 0;
        t = std::clamp(t, 0.0, 1.0);
        const double ex = px - (a.x + t * dx), ey = py - (a.y + t * dy);
        return ex * ex + ey * ey;
    };
    int checked = 0, blocked = 0;
    for (int q = 0; q < 3000; ++q) {
        const Vec2 a = {float(50 * rng.uniform()), float(50 * rng.uniform())};
        const Vec2 b = {float(50 * rng.uniform()), float(50 * rng.uniform())};
        // Brute force, in double precision: every wall's exact distance to the sight line
        // (0 when they cross, else the nearest endpoint-to-segment distance); near-ties skipped.
        bool hit = false, tie = false;
        for (const Seg& g : segs) {
            auto side = [](Vec2 p, Vec2 q, Vec2 r) {
                return (double(q.x) - p.x) * (double(r.y) - p.y) -
                       (double(q.y) - p.y) * (double(r.x) - p.x);
            };
            const double o1 = side(a, b, g.a), o2 = side(a, b, g.b);
            const double o3 = side(g.a, g.b, a), o4 = side(g.a, g.b, b);
            double d = 0;
            if (!(o1 * o2 < 0 && o3 * o4 < 0))
                d = std::sqrt(std::min({dist2(g.a.x, g.a.y, a, b), dist2(g.b.x, g.b.y, a, b),
                                        dist2(a.x, a.y, g.a, g.b), dist2(b.x, b.y, g.a, g.b)}));
            if (std::fabs(d - g.half) < 1e-4) tie = true;
            if (d < g.half) hit = true;
        }
        if (tie) continue;
        ++checked;
        blocked += hit;
        CHECK(geo.visible(a, b) == !hit);
    }
    MESSAGE("sight lines checked: " << checked << ", blocked: " << blocked);
    CHECK(checked > 1000);
    CHECK(blocked > 100);
}

TEST_CASE("describe: a compact English line with ids, distances and bearing words") {
    Rig r(R"({
      "version": 1, "name": "describe",
      "environment": {
        "bounds": {"min": [0, 0], "max": [30, 30]},
        "obstacles": [{"name": "kayaking club table", "center": [13.4, 6.3], "size": [2, 1]}],
        "locations": [{"name": "stage", "position": [10, 5]}]
      },
      "agents": [
        {"id": 1, "position": [10, 10], "friends": [4]},
        {"id": 4, "position": [12.1, 10]},
        {"id": 7, "position": [10, 13.5]},
        {"id": 9, "position": [6, 10]}
      ]
    })");
    // The table's nearest corner (12.4, 6.8) is 4 m away at -53°; agent 9 is behind.
    const sim::PerceptionParams wide = {200, 20, 12};
    CHECK(sim::describe(*r.sc, r.s, r.see(0, wide)) ==
          "I see: agent 4 (friend) 2.1 m ahead, standing; agent 7 3.5 m to my left, standing; the "
          "kayaking club table 4.0 m ahead-right; the stage 5.0 m to my right.");
    // What they are doing: walking above 0.3 m/s; talking after a dialog this interval.
    r.s.vel[1] = {0.5f, 0};
    r.s.lastDialogFrame[2] = r.s.frame;
    CHECK(sim::describe(*r.sc, r.s, r.see(0, wide)) ==
          "I see: agent 4 (friend) 2.1 m ahead, walking; agent 7 3.5 m to my left, talking; the "
          "kayaking club table 4.0 m ahead-right; the stage 5.0 m to my right.");
    r.s.vel[1] = {0, 0};
    // Facing south with a narrow view: the table's corner nearest to us is outside the view
    // but its centre is inside, so it is listed, at the nearest corner's bearing.
    r.s.vel[0] = {0, -1};
    CHECK(sim::describe(*r.sc, r.s, r.see(0, {60, 20, 12})) ==
          "I see: the kayaking club table 4.0 m ahead-left; the stage 5.0 m ahead.");
    r.s.active[0] = 0;
    CHECK(sim::describe(*r.sc, r.s, r.see(0, wide)) == "I see nothing.");
}

} // TEST_SUITE

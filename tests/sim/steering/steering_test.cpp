// sim/steering: each force of DESIGN §4 on small inline scenes, through computeForces and
// integrate directly.
#include <doctest/doctest.h>

#include <cmath>
#include <limits>

#include "tests/support.h"
#include "sim/steering/steering.h"

using namespace crowd;
using sim::Vec2;

namespace {

// Open 30 m room, two agents without goals; tests place them as they need.
const char* kTwo = R"({
  "version": 1, "name": "two",
  "environment": {
    "bounds": {"min": [0, 0], "max": [30, 30]},
    "walls": [{"points": [[20, 5], [20, 25]], "thickness": 0.2}],
    "locations": [{"name": "east", "position": [28, 15], "radius": 0.5}]
  },
  "agents": [
    {"id": 1, "position": [5, 15]},
    {"id": 2, "position": [10, 15]}
  ]
})";

struct Rig {
    std::shared_ptr<const sim::Scenario> sc;
    sim::WallSet walls;
    sim::AgentGrid grid;
    sim::SimState s;
    explicit Rig(const char* json) : sc(test::inlineScene(json)) {
        walls.build(*sc);
        s = test::world(sc)->state();
    }
    void forces() {
        grid.build(*sc, s);
        sim::computeForces(*sc, walls, grid, s, 0, int(s.size()));
    }
    void step() {
        sim::updateArrivals(*sc, s);
        forces();
        sim::integrate(*sc, walls, s, 0, int(s.size()));
        ++s.frame;
    }
};

float len(Vec2 v) { return std::hypot(v.x, v.y); }

} // namespace

TEST_SUITE("steering") {

TEST_CASE("path following relaxes to the preferred speed toward the waypoint") {
    Rig r(kTwo);
    r.s.goal[0] = 0;
    r.s.active[1] = 0;
    for (int f = 0; f < 150; ++f) r.step(); // 3 s = 6 relaxation times
    CHECK(r.s.vel[0].x == doctest::Approx(1.3f).epsilon(0.01));
    CHECK(std::fabs(r.s.vel[0].y) < 1e-3f);
}

TEST_CASE("force and speed are clamped to f_max and v_max") {
    Rig r(kTwo);
    r.s.goal[0] = 0;
    r.s.active[1] = 0;
    r.s.steer[0].pathFollowing = 5;
    r.s.steer[0].maxForce = 0.5f;
    r.s.steer[0].maxSpeed = 0.8f;
    r.forces();
    CHECK(len(r.s.force[0]) == doctest::Approx(0.5f));
    for (int f = 0; f < 500; ++f) r.step();
    CHECK(len(r.s.vel[0]) <= 0.8f + 1e-5f);
    CHECK(len(r.s.vel[0]) == doctest::Approx(0.8f).epsilon(0.01));
}

TEST_CASE("cohesion pulls toward the listed neighbours, alignment toward their velocity") {
    Rig r(kTwo);
    r.s.cohesion[0] = {1};
    r.s.steer[0].cohesion = 1;
    r.s.steer[0].avoidance = 0;
    r.forces();
    CHECK(r.s.force[0].x > 2.9f); // κ · min(5 m, 3 m reach)
    CHECK(std::fabs(r.s.force[0].y) < 1e-4f);

    Rig a(kTwo);
    a.s.cohesion[0] = {1};
    a.s.steer[0].alignment = 1;
    a.s.steer[0].avoidance = 0;
    a.s.vel[1] = {0, 1};
    a.forces();
    CHECK(a.s.force[0].y == doctest::Approx(2.0f)); // α (v̄ − v)/ξ
}

TEST_CASE("separation pushes bodies apart before they touch") {
    Rig r(kTwo);
    r.s.pos[1] = {5.7f, 15}; // 0.2 m gap between 0.25 m bodies
    r.s.steer[0].avoidance = 0;
    r.forces();
    CHECK(r.s.force[0].x < -1.0f);
    r.s.pos[1] = {6.0f, 15}; // 0.5 m gap: beyond ρ_r
    r.forces();
    CHECK(r.s.force[0].x == doctest::Approx(0.0f));
}

TEST_CASE("PAM: head-on agents evade sideways and never touch") {
    Rig r(R"({
      "version": 1, "name": "head on",
      "environment": {
        "bounds": {"min": [0, 0], "max": [30, 10]},
        "locations": [{"name": "w", "position": [1, 5], "radius": 0.5},
                      {"name": "e", "position": [29, 5], "radius": 0.5}]
      },
      "agents": [{"id": 1, "position": [3, 5.02], "goal": "e"}, {"id": 2, "position": [27, 4.98], "goal": "w"}]
    })");
    r.s.path[0] = {{{29, 5}}, 0, {3, 5}, 1};
    r.s.path[1] = {{{1, 5}}, 0, {27, 5}, 0};
    float closest = 1e9f, lateral = 0;
    for (int f = 0; f < 1500; ++f) {
        r.step();
        closest = std::min(closest, len({r.s.pos[0].x - r.s.pos[1].x, r.s.pos[0].y - r.s.pos[1].y}));
        lateral = std::max(lateral, std::fabs(r.s.pos[0].y - r.s.pos[1].y));
    }
    MESSAGE("head-on: closest centre distance " << closest << " m, lateral offset " << lateral << " m");
    CHECK(closest >= 0.5f);
    CHECK(lateral > 0.5f);
    CHECK(r.s.arrived[0]);
    CHECK(r.s.arrived[1]);
}

TEST_CASE("PAM ignores neighbours behind the 200 degree field of view") {
    Rig r(kTwo);
    r.s.goal[0] = 0;
    r.s.path[0] = {{{28, 15}}, 0, {5, 15}, 0};
    r.s.steer[0].separation = 0;
    r.s.pos[1] = {4.0f, 15.0f};   // right behind, walking faster at us
    r.s.vel[1] = {1.5f, 0};
    r.s.vel[0] = {1.3f, 0};
    r.forces();
    CHECK(std::fabs(r.s.force[0].y) < 1e-4f);
    r.s.pos[1] = {7.0f, 15.0f};   // ahead, coming toward us
    r.s.vel[1] = {-1.3f, 0};
    r.forces();
    // Evades sideways (keep right); avoidance never brakes a walking agent, the headway
    // rule does that for bodies within its reach, and this one is 2 m off.
    CHECK(r.s.force[0].y < -0.1f);
    CHECK(r.s.force[0].x > -1e-4f);
}

TEST_CASE("walls: the force pushes away and the hard constraint keeps bodies out") {
    Rig r(kTwo);
    r.s.active[1] = 0;
    r.s.pos[0] = {19.7f, 15}; // 0.2 m from the wall centre line: gap 0.2−0.1−0.25 < 0
    r.forces();
    CHECK(r.s.force[0].x < -4.9f);
    // Drive straight at the wall hard: the body never crosses its surface.
    r.s.pos[0] = {18, 15};
    r.s.steer[0].maxSpeed = 3;
    for (int f = 0; f < 200; ++f) {
        r.s.vel[0] = {3, 0};
        sim::integrate(*r.sc, r.walls, r.s, 0, 2);
        REQUIRE(r.s.pos[0].x <= 20 - 0.1f - 0.25f + 1e-4f);
    }
    CHECK(r.s.vel[0].x == doctest::Approx(0.0f));
}

TEST_CASE("static agents never move; non-finite states are reset and counted") {
    Rig r(R"({
      "version": 1, "name": "static",
      "environment": {"bounds": {"min": [0, 0], "max": [10, 10]}},
      "agents": [{"id": 1, "position": [5, 5], "mobile": false}, {"id": 2, "position": [5.3, 5]}]
    })");
    for (int f = 0; f < 100; ++f) r.step();
    CHECK(r.s.pos[0].x == 5.0f);
    CHECK(r.s.pos[0].y == 5.0f);
    CHECK(r.s.pos[1].x > 5.5f); // the mobile one was pushed off the static one

    r.s.vel[1] = {std::numeric_limits<float>::quiet_NaN(), 0};
    const Vec2 before = r.s.pos[1];
    sim::integrate(*r.sc, r.walls, r.s, 0, 2);
    CHECK(r.s.numericFault[1] == 1);
    CHECK(r.s.pos[1].x == before.x);
    CHECK(r.s.vel[1].x == 0.0f);
}

// 2,000 agents spawned in a 3 m x 3 m room: about 40 times more body area than floor.
const char* kPacked = R"({
  "version": 1, "name": "packed",
  "environment": {
    "bounds": {"min": [0, 0], "max": [3, 3]},
    "locations": [{"name": "corner", "position": [0.5, 0.5], "radius": 0.3}]
  },
  "spawn_groups": [{"count": 2000, "first_id": 1, "area": {"min": [0.3, 0.3], "max": [2.7, 2.7]}, "goal": "corner"}]
})";

TEST_CASE("a crowd packed beyond any real density refines the grid and scans only its nearest slots") {
    Rig r(kPacked);
    r.grid.build(*r.sc, r.s);
    REQUIRE(r.grid.dense());
    for (int i = 0; i < int(r.s.size()); i += 97) {
        const Vec2 p = r.s.pos[size_t(i)];
        const float range = r.grid.scanRange(p, sim::steer::kPamRange);
        int slots = 0, inside = 0, nearest = 0;
        float closest = std::numeric_limits<float>::max();
        r.grid.forEachRun(p, range, [&](int b, int e) {
            slots += e - b;
            for (int k = b; k < e; ++k) {
                const float d = sim::length(Vec2{r.grid.x()[k], r.grid.y()[k]} - p);
                inside += d <= range;
                if (r.grid.agent()[k] != i && d < closest) closest = d;
            }
        });
        for (size_t j = 0; j < r.s.size(); ++j)
            nearest += int(j) != i && sim::length(r.s.pos[j] - p) <= closest;
        INFO("agent " << i << ": range " << range << " m, " << slots << " slots, " << inside << " inside");
        CHECK(slots <= 3 * sim::steer::kScanCap); // bounded: not the 2,000 of one 5 m cell
        CHECK(inside >= 2);                       // itself and at least one neighbour
        CHECK(nearest == 1);                      // the nearest body overall is among them
    }
    // Real crowds keep the 5 m grid (and their results): two agents, and 4 P/m² in a corridor.
    Rig sparse(kTwo);
    sparse.grid.build(*sparse.sc, sparse.s);
    CHECK_FALSE(sparse.grid.dense());
    auto fd = test::scene("tests/rimea_04_fundamental.json");
    sim::SimState fs = test::world(fd)->state();
    sim::AgentGrid fg;
    fg.build(*fd, fs);
    CHECK_FALSE(fg.dense());
}

TEST_CASE("a packed room steps without numeric faults, inside its walls, the same at 1 and 2 threads") {
    auto sc = test::inlineScene(kPacked);
    auto one = test::world(sc, 1), two = test::world(sc, 2);
    for (int f = 0; f < 100; ++f) {
        one->step();
        two->step();
    }
    CHECK(one->hash() == two->hash());
    const auto& s = one->state();
    CHECK(s.counters.numericResets == 0);
    for (size_t i = 0; i < s.size(); ++i) {
        CHECK(s.pos[i].x >= 0.0f);
        CHECK(s.pos[i].x <= 3.0f);
        CHECK(s.pos[i].y >= 0.0f);
        CHECK(s.pos[i].y <= 3.0f);
    }
}

TEST_CASE("segmentSegmentDist2: crossing, parallel, touching and apart") {
    using sim::segmentSegmentDist2;
    CHECK(segmentSegmentDist2({0, 0}, {2, 2}, {0, 2}, {2, 0}) == 0.0f);               // an X
    CHECK(segmentSegmentDist2({0, 0}, {4, 0}, {0, 1}, {4, 1}) == doctest::Approx(1.0f)); // parallel
    CHECK(segmentSegmentDist2({0, 0}, {4, 0}, {2, 0}, {2, 3}) == 0.0f);               // a T
    CHECK(segmentSegmentDist2({0, 0}, {1, 0}, {3, -1}, {3, 1}) == doctest::Approx(4.0f)); // apart
    CHECK(segmentSegmentDist2({0, 0}, {0, 0}, {1, -1}, {1, 1}) == doctest::Approx(1.0f)); // a point
}

TEST_CASE("WallSet::blocks: a way through a wall's body, not one that passes its end") {
    Rig r(kTwo); // wall x = 20 from y 5 to 25, 0.2 m thick
    CHECK(r.walls.blocks({19.6f, 15}, {28, 15}));
    CHECK(r.walls.blocks({19.6f, 24.8f}, {21, 25.15f})); // grazes the rounded end within 0.1 m
    CHECK_FALSE(r.walls.blocks({19.6f, 24.6f}, {20.4f, 26.6f})); // passes the end 0.2 m clear
    CHECK_FALSE(r.walls.blocks({19.6f, 15}, {19.6f, 26})); // along it
    CHECK_FALSE(r.walls.blocks({5, 15}, {10, 15}));
}

TEST_CASE("a body pressed against a wall that stands between it and its waypoint plans again") {
    // Agent 1 touches the wall's west side; its plan is a straight line east through the wall,
    // the way a crowd leaves one it pushed beside a door.
    auto pressed = [](Vec2 at, Vec2 planFrom, Vec2 waypoint) {
        Rig r(kTwo);
        r.s.active[1] = 0;
        r.s.goal[0] = 0;
        r.s.pos[0] = at;
        r.s.path[0] = {{waypoint}, 0, planFrom, 0};
        r.forces();
        return r.s.strayed[0] != 0;
    };
    const float touching = 20.0f - 0.1f - 0.25f; // wall face minus the body radius
    CHECK(pressed({touching, 15}, {5, 15}, {28, 15}));
    // A plan made where it stands is not made again every frame.
    CHECK_FALSE(pressed({touching, 15}, {touching, 15.1f}, {28, 15}));
    // Not touching the wall: it walks on (the corridor check decides when it strays).
    CHECK_FALSE(pressed({touching - 0.5f, 15}, {5, 15}, {28, 15}));
    // Touching, but the waypoint is in sight along the wall.
    CHECK_FALSE(pressed({touching, 15}, {touching, 5}, {touching, 26}));
}

} // TEST_SUITE

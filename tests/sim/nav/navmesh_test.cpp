// sim/navmesh: Recast build from scenario geometry, Detour paths with shrunk corners.
#include <doctest/doctest.h>

#include <cmath>

#include "tests/support.h"
#include "sim/nav/navmesh.h"

using namespace crowd;
using sim::Vec2;

namespace {

const char* kPillarRoom = R"({
  "version": 1, "name": "pillar room",
  "environment": {
    "bounds": {"min": [0, 0], "max": [20, 10]},
    "obstacles": [{"name": "pillar", "center": [10, 5], "size": [2, 6]}],
    "locations": [{"name": "a", "position": [2, 5]}, {"name": "b", "position": [18, 5]}]
  }
})";

float distToBox(Vec2 p, Vec2 c, Vec2 half) {
    const float dx = std::max(std::fabs(p.x - c.x) - half.x, 0.0f);
    const float dy = std::max(std::fabs(p.y - c.y) - half.y, 0.0f);
    return std::hypot(dx, dy);
}

} // namespace

TEST_SUITE("navmesh") {

TEST_CASE("builds from the scenario and reports its figures") {
    auto sc = test::inlineScene(kPillarRoom);
    std::string err;
    auto nav = sim::NavMesh::build(*sc, 0.25f, &err);
    REQUIRE(nav);
    CHECK(nav->info().polygons > 0);
    CHECK(nav->info().buildMs > 0);
    CHECK(nav->info().cellSize == doctest::Approx(0.05f));
    CHECK(nav->info().erosion == doctest::Approx(0.15f));
    CHECK(nav->info().clearanceSlack() == doctest::Approx(0.1f));
}

TEST_CASE("doors two body radii wide stay on the route map") {
    // A wall across a 10 m room with one door; the door's width varies. Bodies of radius r
    // fit through a door of 2r, so it must be routable; a door narrower than the erosion
    // allows is cut off and the path ends at the wall.
    for (const float width : {0.5f, 0.6f, 0.8f, 1.0f}) {
        for (const float radius : {0.15f, 0.2f, 0.25f}) {
            if (width < 2 * radius) continue;
            // Walls are capsules (their ends reach half the thickness beyond the points), so
            // the clear width is the gap between the points less the thickness.
            const float lo = 5.0f - width / 2 - 0.1f, hi = 5.0f + width / 2 + 0.1f;
            auto sc = test::inlineScene(R"({"version": 1, "name": "door",
              "environment": {"bounds": {"min": [0, 0], "max": [10, 10]},
                "walls": [{"points": [[5, 0], [5, )" + std::to_string(lo) + R"(]], "thickness": 0.2},
                          {"points": [[5, )" + std::to_string(hi) + R"(], [5, 10]], "thickness": 0.2}]}})");
            std::string err;
            auto nav = sim::NavMesh::build(*sc, radius, &err);
            REQUIRE(nav);
            std::vector<Vec2> path;
            INFO("door " << width << " m, body radius " << radius << " m");
            REQUIRE(nav->findPath({2, 2}, {8, 8}, path));
            CHECK(path.back().x == doctest::Approx(8.0f).epsilon(0.01));
            CHECK(path.back().y == doctest::Approx(8.0f).epsilon(0.01));
        }
    }
}

TEST_CASE("paths go around obstacles, keep a body's clearance and stay off the corners") {
    auto sc = test::inlineScene(kPillarRoom);
    std::string err;
    auto nav = sim::NavMesh::build(*sc, 0.25f, &err);
    REQUIRE(nav);
    std::vector<Vec2> path;
    REQUIRE(nav->findPath({2, 5}, {18, 5}, path));
    REQUIRE(path.size() >= 3); // two corners of the pillar, then the goal
    CHECK(path.back().x == doctest::Approx(18.0f).epsilon(0.01));
    // Sample every leg: the whole polyline keeps at least the radius from the pillar.
    Vec2 prev = {2, 5};
    float closest = 1e9f;
    for (Vec2 w : path) {
        for (int k = 0; k <= 50; ++k) {
            const Vec2 p = {prev.x + (w.x - prev.x) * k / 50.0f, prev.y + (w.y - prev.y) * k / 50.0f};
            closest = std::min(closest, distToBox(p, {10, 5}, {1, 3}));
        }
        prev = w;
    }
    MESSAGE("closest approach of the path to the pillar: " << closest << " m");
    CHECK(closest >= 0.25f);

    // Without the corner margin the corners sit closer to the pillar.
    std::vector<Vec2> tight;
    REQUIRE(nav->findPath({2, 5}, {18, 5}, tight, sim::PathQuery{0.0f}));
    REQUIRE(tight.size() == path.size());
    CHECK(distToBox(path[0], {10, 5}, {1, 3}) > distToBox(tight[0], {10, 5}, {1, 3}) + 0.1f);
}

TEST_CASE("an unreachable goal gives the reachable point nearest to it") {
    auto sc = test::inlineScene(R"({
      "version": 1, "name": "closed room",
      "environment": {
        "bounds": {"min": [0, 0], "max": [20, 10]},
        "walls": [{"points": [[12, 0], [12, 10]], "thickness": 0.3}]
      }
    })");
    std::string err;
    auto nav = sim::NavMesh::build(*sc, 0.25f, &err);
    REQUIRE(nav);
    std::vector<Vec2> path;
    REQUIRE(nav->findPath({2, 5}, {18, 5}, path));
    CHECK(path.back().x < 12.0f);
    CHECK(path.back().x > 11.0f);
}

TEST_CASE("geometry that leaves no floor is a clear error") {
    auto sc = test::inlineScene(R"({
      "version": 1, "name": "filled",
      "environment": {
        "bounds": {"min": [0, 0], "max": [4, 4]},
        "obstacles": [{"name": "block", "center": [2, 2], "size": [4.2, 4.2]}]
      }
    })");
    std::string err;
    auto nav = sim::NavMesh::build(*sc, 0.25f, &err);
    CHECK_FALSE(nav);
    CHECK(err.find("no walkable area") != std::string::npos);
}

} // TEST_SUITE

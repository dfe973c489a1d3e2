// Dense-crowd validation scenes of scenarios/tests/ (issue: pedestrian dynamics that match
// measured crowds): bottleneck flow against door width, the fundamental diagram (RiMEA 4),
// counter-flow at 2 P/m², a symmetric crossing, and what a body may do (speed, turning,
// overlap). Each test fails when its figure leaves the band it is known by.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include <nlohmann/json.hpp>

#include "tests/scenarios/measure.h"
#include "tests/shell.h"
#include "tests/support.h"

using namespace crowd;
using sim::Vec2;

namespace {

// Weidmann (1993): walking speed [m/s] at density rho [P/m²].
double weidmann(double rho) { return 1.34 * (1.0 - std::exp(-1.913 * (1.0 / rho - 1.0 / 5.4))); }

// Deepest penetration of any active body into a wall, obstacle or the bounds [m]:
// the hard wall constraint must hold it at zero.
float deepestWallOverlap(const sim::World& w) {
    const auto& sc = w.scenario();
    const auto& s = w.state();
    float worst = 0;
    for (size_t i = 0; i < s.size(); ++i) {
        if (!s.active[i]) continue;
        const float r = sc.agents[i].body.radius;
        const Vec2 p = s.pos[i];
        for (const auto& wall : sc.walls)
            for (size_t k = 0; k + 1 < wall.points.size(); ++k) {
                const Vec2 q = sim::closestPointOnSegment(p, wall.points[k], wall.points[k + 1]);
                worst = std::max(worst, wall.thickness * 0.5f + r - sim::length(p - q));
            }
        worst = std::max({worst, sc.bounds.min.x + r - p.x, p.x - (sc.bounds.max.x - r),
                          sc.bounds.min.y + r - p.y, p.y - (sc.bounds.max.y - r)});
    }
    return worst;
}

struct BottleneckRun {
    double flow = 0;         // P/s between the 10th and the 50th passage
    double meanInDoor = 0;   // mean time an agent's centre spends inside the wall's thickness [s]
    double seconds = 0;      // until the room was empty [s]
    int through = 0;
    float maxOverlap = 0, wallOverlap = 0, fastest = 0, turn95 = 0;
    int64_t stuck = 0, waiting = 0; // episodes
};

// The bottleneck scene with its door `width` [m] clear (walls are capsules: their ends
// reach half the thickness beyond their points).
BottleneckRun bottleneck(float width, int threads = 1, int seed = 0) {
    std::shared_ptr<const sim::Scenario> base;
    if (seed) { // the same room, its 60 agents placed by another seed
        nlohmann::json j = nlohmann::json::parse(test::readAll(std::string(CROWD_SOURCE_DIR) + "/scenarios/tests/bottleneck.json"));
        j["parameters"]["seed"] = seed;
        base = test::inlineScene(j.dump());
    } else {
        base = test::scene("tests/bottleneck.json");
    }
    auto sc = std::make_shared<sim::Scenario>(*base);
    REQUIRE(sc->walls.size() == 2);
    const float half = sc->walls[0].thickness * 0.5f;
    sc->walls[0].points = {{10, 0}, {10, 4 - width / 2 - half}};
    sc->walls[1].points = {{10, 4 + width / 2 + half}, {10, 8}};
    auto w = test::world(sc, threads);
    const int n = int(sc->agents.size());
    const double dt = 1.0 / sc->params.fps;
    std::vector<double> passed;
    std::vector<uint8_t> crossed(n, 0);
    std::vector<int> inDoorFrames(n, 0);
    test::MotionStats motion;
    BottleneckRun r;
    int f = 0;
    for (; f < 300 * sc->params.fps && w->state().counters.exited < n; ++f) {
        w->step();
        const auto& s = w->state();
        motion.sample(s);
        for (int i = 0; i < n; ++i) {
            if (!s.active[i]) continue;
            if (!crossed[i] && s.pos[i].x > 10.0f + half) {
                crossed[i] = 1;
                passed.push_back(double(s.frame) * dt);
            }
            if (std::fabs(s.pos[i].x - 10.0f) < half) ++inDoorFrames[i];
        }
        r.wallOverlap = std::max(r.wallOverlap, deepestWallOverlap(*w));
    }
    r.seconds = f * dt;
    r.through = int(passed.size());
    if (passed.size() >= 50) r.flow = 40.0 / (passed[49] - passed[9]);
    double inDoor = 0;
    for (int k : inDoorFrames) inDoor += k * dt;
    r.meanInDoor = inDoor / n;
    r.maxOverlap = w->state().counters.maxOverlap;
    r.stuck = w->state().counters.stuckEpisodes;
    r.waiting = w->state().counters.waitingEpisodes;
    r.fastest = motion.fastest;
    r.turn95 = motion.turnQuantile(0.95);
    return r;
}

// Runs w until everyone has left (or `seconds` passed) and gives the exit each agent left
// by: its goal in the last frame it was active (-1: still in).
std::vector<int> exitsTaken(sim::World& w, int seconds) {
    const int n = int(w.scenario().agents.size());
    std::vector<int> leftBy(n, -1), lastGoal(n, -1);
    for (int f = 0; f < seconds * w.scenario().params.fps && w.state().counters.exited < n; ++f) {
        w.step();
        const auto& s = w.state();
        for (int i = 0; i < n; ++i) {
            if (s.active[i]) lastGoal[i] = s.goal[i];
            else if (leftBy[i] < 0) leftBy[i] = lastGoal[i];
        }
    }
    return leftBy;
}

} // namespace

TEST_SUITE("validation") {

TEST_CASE("Bottleneck: flow grows linearly with the door width, 1.6-2.2 P/(m s) at 0.8-1.2 m") {
    const float widths[] = {0.5f, 0.8f, 1.0f, 1.2f, 1.6f, 2.0f, 2.5f};
    // Each width with the agents placed by three seeds: one emptying of 60 people is one
    // sample of a noisy process (flows of single runs scatter by about ±10%).
    const int seeds[] = {7, 8, 9};
    std::vector<double> flows;
    for (float b : widths) {
        double flow = 0;
        for (int seed : seeds) {
            const BottleneckRun r = bottleneck(b, 1, seed);
            MESSAGE("door " << b << " m, seed " << seed << ": " << r.through << " of 60 through in " << r.seconds
                            << " s; flow " << r.flow << " P/s, specific " << r.flow / b
                            << " P/(m s); mean time in the door " << r.meanInDoor
                            << " s; deepest overlap " << r.maxOverlap * 100 << " cm, into walls "
                            << r.wallOverlap * 100 << " cm; fastest " << r.fastest
                            << " m/s; heading change p95 " << r.turn95 << " deg/frame; "
                            << r.waiting << " waiting and " << r.stuck << " stuck episodes");
            INFO("door " << b << " m, seed " << seed);
            // A queue is waiting, not being stuck. A body the crowd pressed against the wall
            // beside the door plans again around it once it has moved 0.3 m from where its
            // plan began; a few still count as stuck before that: up to 3 episodes (up to 7
            // before those replans).
            CHECK(r.stuck <= 3);
            if (b <= 0.8f) CHECK(r.waiting > 0);
            CHECK(r.through == 60);
            CHECK(r.maxOverlap <= 0.05f);
            CHECK(r.wallOverlap <= 1e-3f);
            CHECK(r.fastest <= 1.8f + 1e-4f);
            CHECK(r.turn95 <= 15.0f);
            // The jam is in front of the door: passing the wall takes well under a second.
            CHECK(r.meanInDoor < 1.0);
            flow += r.flow / std::size(seeds);
        }
        MESSAGE("door " << b << " m: mean flow " << flow << " P/s, specific " << flow / b << " P/(m s)");
        // Measurements give 1.6-2.2 P/(m s) at 0.8-1.2 m (Seyfried et al. 2009; Kretz et al. 2006).
        if (b >= 0.8f && b <= 1.2f) {
            INFO("door " << b << " m");
            CHECK(flow / b >= 1.6);
            CHECK(flow / b <= 2.2);
        }
        flows.push_back(flow);
    }
    // Linear in the width: a least-squares line through the series explains it (R² ≥ 0.95)
    // and every flow grows with the width.
    const int m = int(flows.size());
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (int k = 0; k < m; ++k) {
        sx += widths[k], sy += flows[k], sxx += widths[k] * widths[k], sxy += widths[k] * flows[k];
        if (k) CHECK(flows[k] > flows[k - 1]);
    }
    const double slope = (m * sxy - sx * sy) / (m * sxx - sx * sx), icpt = (sy - slope * sx) / m;
    double ssr = 0, sst = 0;
    for (int k = 0; k < m; ++k) {
        const double e = flows[k] - (icpt + slope * widths[k]), d = flows[k] - sy / m;
        ssr += e * e, sst += d * d;
    }
    const double r2 = 1 - ssr / sst;
    MESSAGE("bottleneck: J = " << slope << " P/(m s) x b + " << icpt << " P/s, R^2 = " << r2);
    CHECK(r2 >= 0.95);
}

TEST_CASE("A single agent walks through a 0.5 m door without stopping") {
    auto base = test::scene("tests/bottleneck.json");
    auto sc = std::make_shared<sim::Scenario>(*base);
    sc->agents.resize(1);
    sc->agents[0].position = {7, 5.5};
    sc->walls[0].points = {{10, 0}, {10, 3.65f}};
    sc->walls[1].points = {{10, 4.35f}, {10, 8}};
    auto w = test::world(sc);
    int f = 0;
    for (; f < 30 * 50 && w->state().counters.exited < 1; ++f) w->step();
    const double straight = std::hypot(13.6 - 7, 4 - 5.5) / 1.3;
    MESSAGE("0.5 m door: through after " << f / 50.0 << " s (straight line " << straight << " s)");
    CHECK(w->state().counters.exited == 1);
    CHECK(f / 50.0 < straight + 2.0);
    CHECK(w->state().counters.stuckEpisodes == 0);
}

TEST_CASE("RiMEA 4: mean speed within 20% of Weidmann at 0.5-4 P/m², specific flow peaks at 1-2.5") {
    auto base = test::scene("tests/rimea_04_fundamental.json");
    const sim::AgentDef tmpl = base->agents.at(0);
    const double densities[] = {0.5, 1, 2, 3, 4};
    double bestFlow = 0, bestRho = 0;
    for (double rho : densities) {
        auto sc = std::make_shared<sim::Scenario>(*base);
        sc->agents.clear();
        // A square lattice at the density with a small jitter (seeded), filling x 0.3..50.
        const float a = float(1.0 / std::sqrt(rho));
        const float jitter = 0.4f * std::max(0.0f, a - 2 * tmpl.body.radius - 0.02f);
        sim::Rng rng;
        rng.s = 77;
        const int cols = int((50.0f - 0.3f) / a), rows = int(5.0f / a);
        const float y0 = (5.0f - (rows - 1) * a) / 2;
        for (int c = 0; c < cols; ++c)
            for (int k = 0; k < rows; ++k) {
                sim::AgentDef d = tmpl;
                d.id = int(sc->agents.size()) + 1;
                d.position = {0.3f + a / 2 + c * a + float(rng.uniform() - 0.5) * jitter,
                              std::clamp(y0 + k * a + float(rng.uniform() - 0.5) * jitter,
                                         tmpl.body.radius + 0.01f, 5 - tmpl.body.radius - 0.01f)};
                sc->agents.push_back(d);
            }
        auto w = test::world(sc);
        // Measurement area 2 m x 2 m, 15 m in front of the block's back; from 5 s to 15 s.
        const float ax0 = 15.3f, ax1 = 17.3f, ay0 = 1.5f, ay1 = 3.5f;
        double sumRho = 0, sumSpeed = 0;
        int frames = 0, speedFrames = 0;
        for (int f = 0; f < 15 * 50; ++f) {
            w->step();
            if (f < 5 * 50) continue;
            const auto& s = w->state();
            int in = 0;
            double v = 0;
            for (size_t i = 0; i < s.size(); ++i) {
                const Vec2 p = s.pos[i];
                if (!s.active[i] || p.x < ax0 || p.x > ax1 || p.y < ay0 || p.y > ay1) continue;
                ++in;
                v += s.vel[i].x;
            }
            sumRho += in / 4.0;
            ++frames;
            if (in) {
                sumSpeed += v / in;
                ++speedFrames;
            }
        }
        const double rhoM = sumRho / frames, vM = speedFrames ? sumSpeed / speedFrames : 0;
        const double ref = weidmann(rhoM);
        MESSAGE("RiMEA 4 at " << rho << " P/m2: measured " << rhoM << " P/m2, " << vM
                              << " m/s (Weidmann " << ref << " m/s, ratio " << vM / ref
                              << "); specific flow " << rhoM * vM << " P/(m s); deepest overlap "
                              << w->state().counters.maxOverlap * 100 << " cm");
        INFO("density " << rho);
        CHECK(vM >= 0.8 * ref);
        CHECK(vM <= 1.2 * ref);
        CHECK(w->state().counters.maxOverlap <= 0.05f);
        if (rhoM * vM > bestFlow) bestFlow = rhoM * vM, bestRho = rhoM;
    }
    MESSAGE("RiMEA 4: specific flow peaks at " << bestRho << " P/m2 with " << bestFlow << " P/(m s)");
    CHECK(bestRho >= 1.0);
    CHECK(bestRho <= 2.5);
}

TEST_CASE("Counter-flow at 2 P/m²: everyone through, nobody stands 10 s, lanes, no overlap") {
    auto w = test::world(test::scene("tests/counterflow_2ppm2.json"));
    const int n = int(w->scenario().agents.size());
    REQUIRE(n == 128);
    std::vector<int> still(n, 0), longest(n, 0);
    test::MotionStats motion;
    double orderSum = 0, chanceSum = 0;
    int orderFrames = 0, f = 0;
    float wallOverlap = 0;
    for (; f < 200 * 50 && w->state().counters.exited < n; ++f) {
        w->step();
        const auto& s = w->state();
        motion.sample(s);
        for (int i = 0; i < n; ++i) {
            if (!s.active[i]) continue;
            still[i] = sim::length(s.vel[i]) < 0.05f ? still[i] + 1 : 0;
            longest[i] = std::max(longest[i], still[i]);
        }
        int counted = 0;
        double chance = 0;
        const double phi = test::laneOrder(*w, 11, 19, &counted, &chance);
        if (counted >= 20) {
            orderSum += phi;
            chanceSum += chance;
            ++orderFrames;
        }
        wallOverlap = std::max(wallOverlap, deepestWallOverlap(*w));
    }
    const int longestStill = *std::max_element(longest.begin(), longest.end());
    REQUIRE(orderFrames > 0);
    const double order = orderSum / orderFrames, chance = chanceSum / orderFrames;
    MESSAGE("counter-flow 2 P/m2: " << w->state().counters.exited << " of " << n << " through after "
            << f / 50.0 << " s; longest standstill " << longestStill / 50.0 << " s; lane order "
            << order << " (shuffled " << chance << "); deepest overlap "
            << w->state().counters.maxOverlap * 100 << " cm, into walls " << wallOverlap * 100
            << " cm; fastest " << motion.fastest << " m/s; heading change p95 "
            << motion.turnQuantile(0.95) << " deg/frame");
    CHECK(w->state().counters.exited == n);
    CHECK(longestStill <= 10 * 50);
    CHECK(order >= chance + 0.2);
    CHECK(w->state().counters.maxOverlap <= 0.05f);
    CHECK(wallOverlap <= 1e-3f);
    CHECK(motion.fastest <= 1.8f + 1e-4f);
    CHECK(motion.turnQuantile(0.95) <= 15.0f);
    test::checkNoWarnings(*w);
}

TEST_CASE("A symmetric 90-degree crossing is broken within 2 s") {
    auto sc = test::inlineScene(R"({"version": 1, "name": "crossing",
      "environment": {"bounds": {"min": [0, 0], "max": [20, 20]},
        "locations": [{"name": "east", "position": [18, 10], "radius": 0.5},
                      {"name": "north", "position": [10, 18], "radius": 0.5}]},
      "agents": [{"id": 1, "position": [2, 10], "goal": "east"},
                 {"id": 2, "position": [10, 2], "goal": "north"}]})");
    auto w = test::world(sc);
    int done[2] = {-1, -1};
    for (int f = 0; f < 40 * 50; ++f) {
        w->step();
        for (int i = 0; i < 2; ++i)
            if (done[i] < 0 && w->state().arrived[i]) done[i] = f;
    }
    REQUIRE(done[0] >= 0);
    REQUIRE(done[1] >= 0);
    // Alone, each takes its free walk; the encounter may cost at most 2 s.
    auto alone = test::inlineScene(R"({"version": 1, "name": "alone",
      "environment": {"bounds": {"min": [0, 0], "max": [20, 20]},
        "locations": [{"name": "east", "position": [18, 10], "radius": 0.5}]},
      "agents": [{"id": 1, "position": [2, 10], "goal": "east"}]})");
    auto wa = test::world(alone);
    int free = -1;
    for (int f = 0; f < 40 * 50 && free < 0; ++f) {
        wa->step();
        if (wa->state().arrived[0]) free = f;
    }
    REQUIRE(free >= 0);
    MESSAGE("crossing: arrivals after " << done[0] / 50.0 << " s and " << done[1] / 50.0
                                        << " s; alone " << free / 50.0 << " s");
    CHECK(done[0] <= free + 2 * 50);
    CHECK(done[1] <= free + 2 * 50);
    CHECK(w->state().counters.maxOverlap <= 0.05f);
}

// One walker at 0.6 m/s 4 m ahead of one at 1.5 m/s on the same line, both to the east exit;
// walls along y = 10 ± half (none when half is 0). Gives the frames each took to leave
// (-1: still in), the motion statistics and the deepest overlaps.
struct FollowRun {
    int left[2] = {-1, -1};
    float maxOverlap = 0, wallOverlap = 0, turn95 = 0;
};
FollowRun follow(float half) {
    std::string walls;
    if (half > 0) {
        const std::string lo = std::to_string(10 - half - 0.1f), hi = std::to_string(10 + half + 0.1f);
        walls = R"(, "walls": [{"points": [[0, )" + lo + R"(], [60, )" + lo + R"(]], "thickness": 0.2},
                              {"points": [[0, )" + hi + R"(], [60, )" + hi + R"(]], "thickness": 0.2}])";
    }
    auto sc = test::inlineScene(R"({"version": 1, "name": "follow",
      "environment": {"bounds": {"min": [0, 0], "max": [60, 20]})" + walls + R"(,
        "locations": [{"name": "east", "position": [58, 10], "radius": 0.5, "exit": true}]},
      "agents": [{"id": 1, "position": [6, 10], "goal": "east", "body": {"preferred_speed": 0.6}},
                 {"id": 2, "position": [2, 10], "goal": "east", "body": {"preferred_speed": 1.5}}]})");
    auto w = test::world(sc);
    test::MotionStats motion;
    FollowRun r;
    for (int f = 0; f < 120 * 50 && w->state().counters.exited < 2; ++f) {
        w->step();
        motion.sample(w->state());
        r.wallOverlap = std::max(r.wallOverlap, deepestWallOverlap(*w));
        for (int i = 0; i < 2; ++i)
            if (r.left[i] < 0 && !w->state().active[i]) r.left[i] = f;
    }
    r.maxOverlap = w->state().counters.maxOverlap;
    r.turn95 = motion.turnQuantile(0.95);
    return r;
}

TEST_CASE("A fast walker passes a slower one ahead where there is room, and follows where there is none") {
    // Open floor: it steps out to the left, passes, and loses little against its free walk
    // (55.5 m at 1.5 m/s: 37 s plus starting up).
    const FollowRun open = follow(0);
    MESSAGE("open floor: the slow walker left after " << open.left[0] / 50.0 << " s, the fast one after "
                                                      << open.left[1] / 50.0 << " s; heading change p95 "
                                                      << open.turn95 << " deg/frame");
    REQUIRE(open.left[0] >= 0);
    REQUIRE(open.left[1] >= 0);
    CHECK(open.left[1] < open.left[0]);
    CHECK(open.left[1] <= (37 + 2) * 50);
    CHECK(open.maxOverlap <= 0.05f);
    CHECK(open.turn95 <= 15.0f);
    // A 2.5 m corridor leaves room to pass; a 0.8 m one does not: there it follows, at the
    // slow walker's pace, without pressing into it or the walls.
    const FollowRun wide = follow(1.25f);
    CHECK(wide.left[1] >= 0);
    CHECK(wide.left[1] < wide.left[0]);
    CHECK(wide.wallOverlap <= 1e-3f);
    const FollowRun narrow = follow(0.4f);
    MESSAGE("0.8 m corridor: the slow walker left after " << narrow.left[0] / 50.0 << " s, the fast one after "
                                                          << narrow.left[1] / 50.0 << " s");
    REQUIRE(narrow.left[0] >= 0);
    REQUIRE(narrow.left[1] >= 0);
    CHECK(narrow.left[1] > narrow.left[0]);
    CHECK(narrow.maxOverlap <= 0.05f);
    CHECK(narrow.wallOverlap <= 1e-3f);
    CHECK(narrow.turn95 <= 15.0f);
}

TEST_CASE("A goal inside an obstacle is said at the start, counted, and its seeker is stuck, not waiting") {
    const char* scene = R"({"version": 1, "name": "walled goal",
      "environment": {"bounds": {"min": [0, 0], "max": [20, 10]},
        "obstacles": [{"name": "block", "center": [15, 5], "size": [4, 4]}],
        "locations": [{"name": "inside", "position": [15, 5], "radius": 0.5},
                      {"name": "open", "position": [5, 8], "radius": 0.5}]},
      "agents": [{"id": 1, "position": [3, 5], "goal": "inside"},
                 {"id": 2, "position": [3, 2], "goal": "open"}]})";
    auto w = test::world(test::inlineScene(scene));
    REQUIRE(w->startIssues().size() == 1);
    const std::string& line = w->startIssues()[0].text;
    MESSAGE(line);
    CHECK(line.find("goal \"inside\" cannot be reached") != std::string::npos);
    CHECK(line.find("agent 1") != std::string::npos);
    for (int f = 0; f < 30 * 50; ++f) w->step();
    const auto& c = w->state().counters;
    CHECK(c.unreachableGoals >= 1);
    CHECK(c.stuckEpisodes >= 1);
    CHECK(c.waitingEpisodes == 0);
    CHECK(w->state().arrived[1]);
    // A sound scene says nothing.
    CHECK(test::world(test::scene("tests/bottleneck.json"))->startIssues().empty());
}

TEST_CASE("RiMEA 11: each agent leaves through the exit nearest along its path") {
    auto w = test::world(test::scene("tests/rimea_11_exit_choice.json"));
    const auto& sc = w->scenario();
    const int n = int(sc.agents.size());
    REQUIRE(n == 40);
    const int west = sc.findLocation("west door"), east = sc.findLocation("east door");
    REQUIRE(west >= 0);
    REQUIRE(east >= 0);
    const std::vector<int> leftBy = exitsTaken(*w, 120);
    int westOk = 0, eastOk = 0, lineNearerEast = 0;
    for (int i = 0; i < n; ++i) {
        const auto& a = sc.agents[i];
        const bool westSide = a.position.x < 20;
        const Vec2 e = sc.locations[size_t(east)].position, wd = sc.locations[size_t(west)].position;
        lineNearerEast += westSide && sim::length(e - a.position) < sim::length(wd - a.position);
        INFO("agent " << a.id << " at " << a.position.x << ", " << a.position.y << " left by " << leftBy[i]);
        CHECK(leftBy[i] == (westSide ? west : east));
        westOk += westSide && leftBy[i] == west;
        eastOk += !westSide && leftBy[i] == east;
    }
    MESSAGE("RiMEA 11: " << westOk << " of 20 west of the partition left by the west door (" << lineNearerEast
                         << " of them nearer the east door in a straight line); " << eastOk
                         << " of 20 east of it by the east door");
    CHECK(lineNearerEast == 20); // the scene tests path length, not straight-line distance
    CHECK(w->state().counters.exited == n);
}

TEST_CASE("RiMEA 5: each agent starts walking within 2 frames of its premovement time") {
    auto w = test::world(test::scene("tests/rimea_05_premovement.json"));
    const auto& sc = w->scenario();
    const int n = int(sc.agents.size());
    REQUIRE(n == 10);
    const int fps = sc.params.fps;
    std::vector<int64_t> started(n, -1);
    std::vector<float> drift(n, 0.0f); // farthest from its spot before it started [m]
    for (int f = 0; f < 200 * fps && w->state().counters.exited < n; ++f) {
        w->step();
        const auto& s = w->state();
        for (int i = 0; i < n; ++i) {
            if (started[i] >= 0 || !s.active[i]) continue;
            if (sim::length(s.vel[i]) > 1e-3f) started[i] = s.frame;
            else drift[i] = std::max(drift[i], sim::length(s.pos[i] - sc.agents[i].position));
        }
    }
    int64_t earliest = INT64_MAX, latest = 0;
    for (int i = 0; i < n; ++i) {
        const auto& a = sc.agents[i];
        INFO("agent " << a.id << ": premovement " << double(a.startFrame) / fps << " s, started at frame "
                      << started[i] << " (its time: frame " << a.startFrame << ")");
        CHECK(a.startFrame >= 10 * fps);
        CHECK(a.startFrame <= 100 * fps);
        CHECK(started[i] >= a.startFrame);
        CHECK(started[i] <= a.startFrame + 2);
        CHECK(drift[i] < 0.01f);
        earliest = std::min(earliest, a.startFrame);
        latest = std::max(latest, a.startFrame);
    }
    MESSAGE("RiMEA 5: premovement times " << double(earliest) / fps << "-" << double(latest) / fps
                                          << " s; every agent started within 2 frames of its time");
    CHECK(latest - earliest >= 40 * fps); // spread over the range, not bunched
    CHECK(w->state().counters.exited == n);
}

TEST_CASE("RiMEA 7: every agent walks at a speed within its age group's range") {
    auto w = test::world(test::scene("tests/rimea_07_speeds.json"));
    const auto& sc = w->scenario();
    const int n = int(sc.agents.size());
    REQUIRE(n == 50);
    // RiMEA's ranges after Weidmann [m/s], by role.
    struct Range {
        const char* role;
        float lo, hi;
        int count = 0;
        double sum = 0;
    } ranges[] = {{"under 30", 0.58f, 1.61f}, {"30 to 50", 1.41f, 1.54f}, {"over 50", 0.68f, 1.41f},
                  {"limited mobility", 0.46f, 0.76f}};
    // Walking speed: 40 m between x = 5 and x = 45 over the time taken (past the start's
    // acceleration, before the exit).
    const double dt = 1.0 / sc.params.fps;
    std::vector<double> t5(n, -1), t45(n, -1);
    for (int f = 0; f < 200 * sc.params.fps && w->state().counters.exited < n; ++f) {
        w->step();
        const auto& s = w->state();
        for (int i = 0; i < n; ++i) {
            if (!s.active[i]) continue;
            if (t5[i] < 0 && s.pos[i].x >= 5) t5[i] = double(s.frame) * dt;
            if (t45[i] < 0 && s.pos[i].x >= 45) t45[i] = double(s.frame) * dt;
        }
    }
    for (int i = 0; i < n; ++i) {
        const auto& a = sc.agents[i];
        Range* r = nullptr;
        for (auto& q : ranges)
            if (a.role == q.role) r = &q;
        REQUIRE(r != nullptr);
        REQUIRE(t45[i] > t5[i]);
        REQUIRE(t5[i] >= 0);
        const double v = 40.0 / (t45[i] - t5[i]);
        INFO("agent " << a.id << " (" << a.role << "): preferred " << a.body.preferredSpeed << " m/s, walked "
                      << v << " m/s");
        CHECK(v >= r->lo);
        CHECK(v <= r->hi);
        CHECK(std::fabs(v - a.body.preferredSpeed) <= 0.02 * a.body.preferredSpeed); // as drawn
        ++r->count;
        r->sum += v;
    }
    for (const auto& r : ranges) {
        MESSAGE("RiMEA 7: " << std::string(r.role) << ": " << r.count << " agents, mean walking speed " << r.sum / r.count
                            << " m/s (range " << r.lo << "-" << r.hi << ")");
        CHECK(r.count >= 12);
    }
}

TEST_CASE("RiMEA 10: each agent leaves through the exit it is allocated to") {
    auto w = test::world(test::scene("tests/rimea_10_exit_allocation.json"));
    const auto& sc = w->scenario();
    const int n = int(sc.agents.size());
    REQUIRE(n == 48);
    const int mainExit = sc.findLocation("main exit"), secondary = sc.findLocation("secondary exit");
    REQUIRE(mainExit >= 0);
    REQUIRE(secondary >= 0);
    // Allocated: rooms 1-4 and 7-10 to the main exit, the others to the secondary one.
    const std::vector<int> leftBy = exitsTaken(*w, 180);
    int ok = 0, pastNearer = 0;
    for (int i = 0; i < n; ++i) {
        const auto& a = sc.agents[i];
        const int room = std::stoi(a.role.substr(5));
        const bool toMain = (room >= 1 && room <= 4) || (room >= 7 && room <= 10);
        const int allocated = toMain ? mainExit : secondary;
        const int other = toMain ? secondary : mainExit;
        INFO("agent " << a.id << " of " << a.role << " left by " << leftBy[i]);
        CHECK(leftBy[i] == allocated);
        ok += leftBy[i] == allocated;
        pastNearer += sim::length(sc.locations[size_t(other)].position - a.position) <
                      sim::length(sc.locations[size_t(allocated)].position - a.position);
    }
    const auto& c = w->state().counters;
    MESSAGE("RiMEA 10: " << ok << " of " << n << " left by their allocated exit (" << pastNearer
                         << " of them walked past the nearer one) in " << double(w->state().frame) / sc.params.fps
                         << " s; " << c.stuckEpisodes << " stuck episodes, deepest overlap " << c.maxOverlap << " m");
    CHECK(pastNearer >= 16); // the scene tests the allocation, not the nearest exit
    CHECK(c.exited == n);
    CHECK(c.maxOverlap <= 0.05f);
}

} // TEST_SUITE

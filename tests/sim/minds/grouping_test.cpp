// sim/grouping: dialog groups (connected within the dialog radius, split to g_max) on small
// hand-placed scenes and on random crowds checked against a brute-force reference.
#include <doctest/doctest.h>

#include <algorithm>
#include <numeric>
#include <string>
#include <vector>

#include "tests/support.h"
#include "sim/minds/grouping.h"

using namespace crowd;
using sim::Vec2;

namespace {

// n agents parked 2 m apart (too far to talk) in a 60 m room; agent index 0 is static.
// Tests move the ones they need.
std::shared_ptr<const sim::Scenario> crowdScene(int n, const std::string& parameters = "{}") {
    std::string agents;
    for (int i = 0; i < n; ++i) {
        if (i) agents += ",";
        agents += "{\"id\": " + std::to_string(i + 1) + ", \"position\": [" +
                  std::to_string(2 + (i % 29) * 2.0) + ", " + std::to_string(2 + (i / 29) * 2.0) +
                  "]" + (i == 0 ? ", \"mobile\": false" : "") + "}";
    }
    return test::inlineScene(R"({"version": 1, "name": "crowd", "parameters": )" + parameters +
                             R"(, "environment": {"bounds": {"min": [0, 0], "max": [60, 60]}},
                             "agents": [)" + agents + "]}");
}

struct Rig {
    std::shared_ptr<const sim::Scenario> sc;
    sim::SimState s;
    explicit Rig(int n, const std::string& parameters = "{}") : sc(crowdScene(n, parameters)) {
        s = test::world(sc)->state();
    }
    std::vector<std::vector<int>> groups() const {
        std::vector<sim::DialogGroup> g;
        sim::findDialogGroups(*sc, s, g);
        std::vector<std::vector<int>> out;
        for (auto& x : g) out.push_back(x.members);
        return out;
    }
};

using Groups = std::vector<std::vector<int>>;

// Brute-force connected components (size >= 2) of the active agents, members ascending.
Groups components(const sim::SimState& s, float radius) {
    const int n = int(s.size());
    std::vector<int> label(n, -1);
    Groups out;
    for (int i = 0; i < n; ++i) {
        if (!s.active[i] || label[i] >= 0) continue;
        std::vector<int> comp = {i}, stack = {i};
        label[i] = i;
        while (!stack.empty()) {
            const int a = stack.back();
            stack.pop_back();
            for (int b = 0; b < n; ++b) {
                if (!s.active[b] || label[b] >= 0) continue;
                const float dx = s.pos[a].x - s.pos[b].x, dy = s.pos[a].y - s.pos[b].y;
                if (dx * dx + dy * dy <= radius * radius) {
                    label[b] = i;
                    comp.push_back(b);
                    stack.push_back(b);
                }
            }
        }
        std::sort(comp.begin(), comp.end());
        if (comp.size() >= 2) out.push_back(comp);
    }
    return out;
}

// Every documented property of a grouping of s, against the brute-force components.
void checkAgainstComponents(const sim::Scenario& sc, const sim::SimState& s, const Groups& got) {
    const int gmax = sc.params.groupMax;
    const Groups comps = components(s, sc.params.dialogRadius);
    std::vector<int> compOf(s.size(), -1);
    for (size_t c = 0; c < comps.size(); ++c)
        for (int a : comps[c]) compOf[a] = int(c);
    std::vector<int> groupsIn(comps.size(), 0), covered(s.size(), 0);
    for (size_t g = 0; g < got.size(); ++g) {
        const auto& m = got[g];
        REQUIRE(m.size() >= 2);
        CHECK(int(m.size()) <= gmax);
        CHECK(std::is_sorted(m.begin(), m.end()));
        if (g) CHECK(got[g - 1][0] < m[0]);
        for (int a : m) {
            ++covered[a];
            CHECK(compOf[a] == compOf[m[0]]); // never across components
        }
        REQUIRE(compOf[m[0]] >= 0);
        ++groupsIn[compOf[m[0]]];
    }
    for (size_t c = 0; c < comps.size(); ++c) {
        const int size = int(comps[c].size());
        CHECK(groupsIn[c] == (size + gmax - 1) / gmax);
        for (int a : comps[c]) CHECK(covered[a] == 1);
    }
    for (size_t a = 0; a < s.size(); ++a)
        if (compOf[a] < 0) CHECK(covered[a] == 0);
}

void scatter(sim::SimState& s, uint64_t seed, float side) {
    sim::Rng rng;
    rng.s = seed;
    for (size_t i = 0; i < s.size(); ++i) {
        s.pos[i] = {float(5 + side * rng.uniform()), float(5 + side * rng.uniform())};
        s.active[i] = rng.uniform() < 0.95;
    }
}

} // namespace

TEST_SUITE("grouping") {

TEST_CASE("a chain within the radius is one group, even when its ends are far apart") {
    Rig r(6);
    r.s.pos[1] = {50, 50};
    r.s.pos[2] = {51.4f, 50};
    r.s.pos[3] = {52.8f, 50}; // 2.8 m from agent 1
    CHECK(r.groups() == Groups{{1, 2, 3}});
}

TEST_CASE("distance equal to the dialog radius joins; farther does not") {
    Rig r(4);
    r.s.pos[1] = {50, 50};
    r.s.pos[2] = {51.5f, 50}; // exactly 1.5 m
    CHECK(r.groups() == Groups{{1, 2}});
    r.s.pos[2] = {51.51f, 50};
    CHECK(r.groups() == Groups{});

    Rig wide(4, R"({"dialog_radius": 2.0})");
    wide.s.pos[1] = {50, 50};
    wide.s.pos[2] = {51.9f, 50};
    CHECK(wide.groups() == Groups{{1, 2}});
}

TEST_CASE("static agents take part; exited agents and loners do not") {
    Rig r(6);
    r.s.pos[1] = {r.s.pos[0].x + 1.0f, r.s.pos[0].y}; // beside the static agent 0
    r.s.pos[3] = {50, 50};
    r.s.pos[4] = {51, 50};
    r.s.pos[5] = {52, 50};
    CHECK(r.groups() == Groups{{0, 1}, {3, 4, 5}});
    r.s.active[4] = 0; // the middle of the chain leaves: 3 and 5 are 2 m apart
    CHECK(r.groups() == Groups{{0, 1}});
    r.s.active[1] = 0;
    CHECK(r.groups() == Groups{});
}

TEST_CASE("a 14-agent cluster splits into balanced groups of at most g_max, each compact") {
    Rig r(20);
    // Two rows of seven, 1 m apart: one connected component 6 m long.
    for (int i = 0; i < 14; ++i) r.s.pos[i + 3] = {float(40 + i % 7), float(40 + i / 7)};
    const Groups g = r.groups();
    checkAgainstComponents(*r.sc, r.s, g);
    REQUIRE(g.size() == 3);
    std::vector<size_t> sizes;
    for (const auto& m : g) {
        sizes.push_back(m.size());
        float x0 = 1e9f, x1 = -1e9f;
        for (int a : m) x0 = std::min(x0, r.s.pos[a].x), x1 = std::max(x1, r.s.pos[a].x);
        CHECK(x1 - x0 <= 3.0f); // a slice of the cluster, not scattered across it
    }
    std::sort(sizes.begin(), sizes.end());
    CHECK(sizes == std::vector<size_t>{4, 5, 5});
}

TEST_CASE("g_max is a scenario parameter") {
    Rig r(10, R"({"group_max": 3})");
    for (int i = 0; i < 7; ++i) r.s.pos[i + 1] = {float(40 + i), 40}; // a chain of 7
    const Groups g = r.groups();
    checkAgainstComponents(*r.sc, r.s, g);
    std::vector<size_t> sizes;
    for (const auto& m : g) sizes.push_back(m.size());
    std::sort(sizes.begin(), sizes.end());
    CHECK(sizes == std::vector<size_t>{2, 2, 3});
    // Peeled from the west end: the first group is the three westmost.
    CHECK(g[0] == std::vector<int>{1, 2, 3});
}

TEST_CASE("random crowds match brute-force components, and the same input gives the same groups") {
    for (const char* params :
         {"{}", R"({"group_max": 32})", R"({"group_max": 2, "dialog_radius": 0.8})"}) {
        CAPTURE(params);
        Rig r(600, params);
        for (float side : {20.0f, 35.0f, 50.0f}) { // one giant cluster, many small ones, sparse
            CAPTURE(side);
            scatter(r.s, 99 + uint64_t(side), side);
            const Groups g = r.groups();
            if (r.sc->params.groupMax >= 3) {
                checkAgainstComponents(*r.sc, r.s, g);
            } else {
                // With g_max = 2 an odd component leaves one agent out: check pairs only.
                for (const auto& m : g) CHECK(m.size() == 2);
            }
            CHECK(r.groups() == g);
            size_t grouped = 0;
            for (const auto& m : g) grouped += m.size();
            MESSAGE(std::string(params) << " side " << side << ": " << g.size() << " groups, "
                                        << grouped << " agents grouped");
        }
    }
}

} // TEST_SUITE

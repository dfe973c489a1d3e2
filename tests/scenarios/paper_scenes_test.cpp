// The two scenes of the paper with the embedded rule brain: what the paper shows must
// emerge — information passing and gathering at the club fair, grouping and soft grouping,
// diverse reactions to the fallen painting and dispersal afterwards. Nothing is scripted per
// agent; the thresholds are well inside what seeds 1..3 give, and each check is reported.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <string>

#include <nlohmann/json.hpp>

#include "tests/support.h"
#include "sim/minds/rule_brain.h"

using namespace crowd;
using namespace crowd::sim;

namespace {

std::unique_ptr<World> mindedWorld(const std::string& scene, uint64_t seed, int threads = 1) {
    auto sc = std::make_shared<Scenario>(*test::scene(scene));
    sc->params.seed = seed;
    auto w = test::world(sc, threads);
    w->setBrain(std::make_unique<RuleBrain>(seed));
    return w;
}

int knowers(const World& w, int fact) {
    int c = 0;
    for (const auto& k : w.state().knows) c += std::binary_search(k.begin(), k.end(), fact);
    return c;
}

float distTo(const World& w, int agent, Vec2 p) {
    const Vec2 x = w.state().pos[agent];
    return std::hypot(x.x - p.x, x.y - p.y);
}

} // namespace

TEST_SUITE("paper_scenes") {

// The criteria, over 3000 frames and five seeds: the secret reaches at least half
// of the 30 visitors in at least 4 seeds; in each seed at some frame 5 or more visitors are
// at the international center together, at least two pairs walk together (cohesion both
// ways, side by side, for 200+ frames) and at least one friends' proposal is declined.
TEST_CASE("club fair: word of mouth, gathering, walking together and soft grouping") {
    int seedsHalfKnow = 0;
    for (uint64_t seed : {1u, 2u, 3u, 4u, 5u}) {
        auto w = mindedWorld("club_fair.json", seed);
        const Scenario& sc = w->scenario();
        const int fact = sc.findFact("free_tshirts");
        const int center = sc.findLocation("international center");
        REQUIRE(fact >= 0);
        REQUIRE(center >= 0);
        CHECK(knowers(*w, fact) == 7);
        const int n = int(sc.agents.size());
        std::vector<int> together(size_t(n) * n, 0); // current run of frames side by side, per pair
        std::set<std::pair<int, int>> walkedTogether;
        int gathered = 0, gatheredFrame = 0, declined = 0;
        std::vector<WorldEvent> log;
        for (int f = 0; f < 3000; ++f) {
            w->step();
            const SimState& s = w->state();
            int near = 0;
            for (int i = 0; i < n; ++i)
                near += sc.agents[i].mobile && distTo(*w, i, sc.locations[center].position) < 3.0f;
            if (near > gathered) gathered = near, gatheredFrame = f;
            for (int i = 0; i < n; ++i)
                for (int j = i + 1; j < n; ++j) {
                    const bool mutual = std::find(s.cohesion[i].begin(), s.cohesion[i].end(), j) != s.cohesion[i].end() &&
                                        std::find(s.cohesion[j].begin(), s.cohesion[j].end(), i) != s.cohesion[j].end();
                    int& run = together[size_t(i) * n + j];
                    run = mutual && std::hypot(s.pos[i].x - s.pos[j].x, s.pos[i].y - s.pos[j].y) < 2.0f ? run + 1 : 0;
                    if (run >= 200) walkedTogether.insert({i, j});
                }
            w->drainLog(log);
        }
        for (const WorldEvent& e : log)
            if (const auto* d = std::get_if<DecisionEvent>(&e); d && d->summary.find("I turned down") != std::string::npos) ++declined;
        int visitorsKnowing = 0;
        for (int i = 0; i < n; ++i)
            if (sc.agents[i].mobile)
                visitorsKnowing += std::binary_search(w->state().knows[i].begin(), w->state().knows[i].end(), fact);
        seedsHalfKnow += visitorsKnowing >= 15;
        // Provenance: every knower beyond the first 7 was told by someone, at a frame.
        CHECK(int(w->state().factLog.size()) == knowers(*w, fact) - 7);
        MESSAGE("seed " << seed << ": " << visitorsKnowing << " of 30 visitors know the secret at frame 3000; up to "
                << gathered << " at the international center together (frame " << gatheredFrame << "); "
                << walkedTogether.size() << " pairs walked together 200+ frames; " << declined << " declined proposals");
        CHECK(gathered >= 5);
        CHECK(walkedTogether.size() >= 2);
        CHECK(declined >= 1);
        test::checkNoWarnings(*w);
        CHECK(w->state().counters.mindFailures == 0);
    }
    CHECK(seedsHalfKnow >= 4);
}

TEST_CASE("ablation: with dialog switched off the secret stays with the staff") {
    auto sc = std::make_shared<Scenario>(*test::scene("club_fair.json"));
    std::string error;
    WorldOptions o;
    o.dialogs = false;
    auto w = World::create(sc, &error, o);
    REQUIRE(w);
    w->setBrain(std::make_unique<RuleBrain>(sc->params.seed));
    for (int f = 0; f < 3000; ++f) w->step();
    const int fact = sc->findFact("free_tshirts");
    CHECK(knowers(*w, fact) == 7);
    CHECK(w->state().counters.dialogs == 0);
    CHECK(w->state().counters.decisions > 0);
}

TEST_CASE("staggered decision ticks spread the minds' load and the secret still spreads") {
    auto sc = std::make_shared<Scenario>(*test::scene("club_fair.json"));
    sc->params.decisionStagger = true;
    auto w = test::world(sc, 1);
    w->setBrain(std::make_unique<RuleBrain>(sc->params.seed));
    std::map<int64_t, int> perFrame; // movement decisions applied per frame
    int64_t before = 0;
    for (int f = 0; f < 3000; ++f) {
        w->step();
        const int64_t d = w->state().counters.decisions;
        if (d > before) perFrame[w->state().frame - 1] = int(d - before);
        before = d;
    }
    int peak = 0;
    for (auto& [frame, n] : perFrame) peak = std::max(peak, n);
    const int fact = sc->findFact("free_tshirts");
    MESSAGE("staggered: " << perFrame.size() << " frames with decisions, at most " << peak
                          << " in one frame; " << knowers(*w, fact) << " know the secret");
    CHECK(perFrame.size() > 500);  // unstaggered: 29 frames
    CHECK(peak < 30);              // unstaggered: all 50 agents at once
    CHECK(knowers(*w, fact) >= 22); // 7 staff + at least half of the 30 visitors
}

TEST_CASE("museum: the fallen painting draws some, others ignore it, a few report to staff; the crowd disperses") {
    for (uint64_t seed : {1u, 2u}) {
        auto w = mindedWorld("museum.json", seed);
        const Scenario& sc = w->scenario();
        const int painting = sc.findObject("The Starry Night");
        const int entrance = sc.findLocation("entrance");
        REQUIRE(painting >= 0);
        for (int f = 0; f < 799; ++f) w->step();
        std::vector<int> goalBefore = w->state().goal;
        int peak = 0, peakFrame = 0;
        std::set<int> approached, reported;
        for (int f = 799; f < 3000; ++f) {
            w->step();
            int near = 0;
            for (size_t i = 0; i < sc.agents.size(); ++i) {
                if (!sc.agents[i].mobile) continue;
                if (distTo(*w, int(i), w->state().objects[painting].position) < 4.0f) ++near;
                const int g = w->state().goal[i];
                if (g >= 0 && sc.locations[g].name == "The Starry Night" && goalBefore[i] != g) approached.insert(int(i));
                if (g == entrance && goalBefore[i] != g && f < 1500) reported.insert(int(i));
            }
            if (near > peak) peak = near, peakFrame = f;
        }
        int nearEnd = 0;
        for (size_t i = 0; i < sc.agents.size(); ++i)
            if (sc.agents[i].mobile && distTo(*w, int(i), w->state().objects[painting].position) < 4.0f) ++nearEnd;
        const int ignored = 30 - int(approached.size()) - int(reported.size());
        MESSAGE("seed " << seed << ": " << approached.size() << " turned toward the painting, " << reported.size()
                << " went to report at the entrance, " << ignored << " kept their plans; " << peak
                << " near it at the peak (frame " << peakFrame << "), " << nearEnd << " at frame 3000");
        CHECK(w->state().objects[painting].state.find("cracked") != std::string::npos);
        CHECK(approached.size() >= 5);
        CHECK(reported.size() >= 1);
        CHECK(ignored >= 3);
        CHECK(peak >= 5);
        CHECK(nearEnd < peak); // dispersal
        test::checkNoWarnings(*w);
    }
}

// Reactions of the museum's visitors to the fall, as counts of {approached, reported, kept
// their plans} within 700 frames of it, and their Shannon entropy [bits].
static double reactionEntropy(std::shared_ptr<const Scenario> sc, uint64_t seed, int counts[3]) {
    auto w = test::world(sc);
    w->setBrain(std::make_unique<RuleBrain>(seed));
    for (int f = 0; f < 799; ++f) w->step();
    const std::vector<int> before = w->state().goal;
    for (int f = 799; f < 1500; ++f) w->step();
    const int painting = sc->findLocation("The Starry Night"), entrance = sc->findLocation("entrance");
    counts[0] = counts[1] = counts[2] = 0;
    int visitors = 0;
    for (size_t i = 0; i < sc->agents.size(); ++i) {
        if (!sc->agents[i].mobile) continue;
        ++visitors;
        const int g = w->state().goal[i];
        ++counts[g == painting && before[i] != g ? 0 : (g == entrance && before[i] != g ? 1 : 2)];
    }
    double h = 0;
    for (int k = 0; k < 3; ++k)
        if (counts[k]) h -= double(counts[k]) / visitors * std::log2(double(counts[k]) / visitors);
    return h;
}

TEST_CASE("ablation: one personality for everyone makes the reactions less diverse") {
    auto mixed = test::scene("museum.json");
    auto same = std::make_shared<Scenario>(*mixed);
    for (AgentDef& a : same->agents)
        if (a.mobile) a.mbti = findMbti("ISTJ");
    double hMixed = 0, hSame = 0;
    for (uint64_t seed : {1u, 2u, 3u}) {
        int cm[3], cs[3];
        const double a = reactionEntropy(mixed, seed, cm), b = reactionEntropy(same, seed, cs);
        MESSAGE("seed " << seed << ": mixed types approach/report/keep " << cm[0] << "/" << cm[1] << "/" << cm[2]
                << " (" << a << " bits); all ISTJ " << cs[0] << "/" << cs[1] << "/" << cs[2] << " (" << b << " bits)");
        hMixed += a;
        hSame += b;
    }
    CHECK(hSame < hMixed - 0.2);
}

TEST_CASE("minds are deterministic: same seed, same run, for any thread count") {
    auto a = mindedWorld("club_fair.json", 7, 1), b = mindedWorld("club_fair.json", 7, 2);
    for (int f = 0; f < 1500; ++f) {
        a->step();
        b->step();
        REQUIRE(a->hash() == b->hash());
    }
    auto c = mindedWorld("club_fair.json", 8, 1);
    for (int f = 0; f < 1500; ++f) c->step();
    CHECK(c->hash() != a->hash());
}

} // TEST_SUITE

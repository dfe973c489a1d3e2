// The two scenes of the paper with the embedded rule brain: what the paper shows must
// emerge — information passing and gathering at the club fair, grouping and soft grouping,
// diverse reactions to the fallen painting and dispersal afterwards — and the ablations must
// move it the expected way: without dialog the fact stays with the staff and fewer gather;
// with one personality for everyone the reactions follow that type and are less diverse.
// Nothing is scripted per agent. Each outcome is measured over seeds 1..kSeeds and its
// distribution printed (the per-seed values, min, median, mean, max); each threshold is
// derived from the measured distribution, as the comment beside it states. Each scene
// variant runs once per seed and its outcomes are shared by the tests that need them.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <map>
#include <memory>
#include <numeric>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "tests/support.h"
#include "sim/minds/rule_brain.h"

using namespace crowd;
using namespace crowd::sim;

namespace {

constexpr uint64_t kSeeds = 30; // every distribution is over seeds 1..kSeeds
constexpr int kFrames = 3000;   // length of every paper-scene run
constexpr int kReactionWindow = 700; // museum: reactions counted within this many frames of the fall

std::unique_ptr<World> mindedWorld(const Scenario& base, uint64_t seed, WorldOptions options = {}) {
    auto sc = std::make_shared<Scenario>(base);
    sc->params.seed = seed;
    auto w = test::world(sc, options);
    w->setBrain(std::make_unique<RuleBrain>(seed));
    return w;
}

std::unique_ptr<World> mindedWorld(const std::string& scene, uint64_t seed, int threads = 1) {
    WorldOptions options;
    options.threads = threads;
    return mindedWorld(*test::scene(scene), seed, options);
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

/// Mobile agents (the visitors) closer than `radius` to `p`.
int visitorsNear(const World& w, Vec2 p, float radius) {
    int near = 0;
    for (size_t i = 0; i < w.scenario().agents.size(); ++i)
        near += w.scenario().agents[i].mobile && distTo(w, int(i), p) < radius;
    return near;
}

/// Runs `run(seed)` for seeds 1..kSeeds, in order.
template <class Run> auto overSeeds(Run run) {
    std::vector<decltype(run(uint64_t{1}))> out;
    for (uint64_t seed = 1; seed <= kSeeds; ++seed) out.push_back(run(seed));
    return out;
}

/// One field of each seed's outcome, in seed order.
template <class Outcome, class Field> std::vector<double> column(const std::vector<Outcome>& runs, Field Outcome::*field) {
    std::vector<double> v;
    for (const Outcome& o : runs) v.push_back(double(o.*field));
    return v;
}

struct Spread {
    double min = 0, median = 0, mean = 0, max = 0;
};

/// A count as an integer, anything else with two decimals.
std::string number(double x) {
    std::ostringstream out;
    if (x == std::round(x)) out << int64_t(x);
    else out << std::fixed << std::setprecision(2) << x;
    return out.str();
}

/// The distribution of `values` over the seeds, printed with its per-seed values.
Spread spread(const std::string& what, const std::vector<double>& values) {
    REQUIRE(!values.empty());
    std::vector<double> v = values;
    std::sort(v.begin(), v.end());
    const size_t n = v.size();
    Spread s;
    s.min = v.front();
    s.max = v.back();
    s.median = n % 2 ? v[n / 2] : (v[n / 2 - 1] + v[n / 2]) / 2;
    s.mean = std::accumulate(v.begin(), v.end(), 0.0) / double(n);
    std::ostringstream line;
    line << what << ", seeds 1.." << n << ":";
    for (double x : values) line << ' ' << number(x);
    line << "  ->  min " << number(s.min) << ", median " << number(s.median) << ", mean " << number(s.mean)
         << ", max " << number(s.max);
    MESSAGE(line.str());
    return s;
}

template <class Outcome, class Field>
Spread spread(const std::string& what, const std::vector<Outcome>& runs, Field Outcome::*field) {
    return spread(what, column(runs, field));
}

// ---------------------------------------------------------------------------------------
// Club fair.

struct FairOutcome {
    int knowers = 0;          ///< Agents who know free_tshirts at the end (staff included).
    int visitorsKnowing = 0;  ///< Of them, mobile agents (visitors).
    int told = 0;             ///< Entries of the provenance log.
    int gathered = 0;         ///< Most visitors within 3 m of the international center at once.
    int pairsTogether = 0;    ///< Pairs with mutual cohesion, < 2 m apart, for 200+ frames in a row.
    int declined = 0;         ///< Decisions that turned a friend's proposal down.
    int64_t dialogs = 0, decisions = 0;
};

FairOutcome clubFairRun(uint64_t seed, bool dialogs) {
    WorldOptions options;
    options.dialogs = dialogs;
    auto w = mindedWorld(*test::scene("club_fair.json"), seed, options);
    const Scenario& sc = w->scenario();
    const int fact = sc.findFact("free_tshirts");
    const int center = sc.findLocation("international center");
    REQUIRE(fact >= 0);
    REQUIRE(center >= 0);
    CHECK(knowers(*w, fact) == 7); // the staff who know it at the start
    const int n = int(sc.agents.size());
    auto cohesive = [&](int i, int j) {
        const std::vector<int>& k = w->state().cohesion[i];
        return std::find(k.begin(), k.end(), j) != k.end();
    };
    FairOutcome o;
    std::vector<int> together(size_t(n) * n, 0); // current run of frames side by side, per pair
    std::set<std::pair<int, int>> walkedTogether;
    std::vector<WorldEvent> log;
    for (int f = 0; f < kFrames; ++f) {
        w->step();
        const SimState& s = w->state();
        o.gathered = std::max(o.gathered, visitorsNear(*w, sc.locations[center].position, 3.0f));
        for (int i = 0; i < n; ++i)
            for (int j = i + 1; j < n; ++j) {
                int& run = together[size_t(i) * n + j];
                run = cohesive(i, j) && cohesive(j, i) && std::hypot(s.pos[i].x - s.pos[j].x, s.pos[i].y - s.pos[j].y) < 2.0f
                          ? run + 1
                          : 0;
                if (run >= 200) walkedTogether.insert({i, j});
            }
        // The rule brain's summary of a declined proposal; no typed field says it.
        w->drainLog(log);
        for (const WorldEvent& e : log)
            if (const auto* d = std::get_if<DecisionEvent>(&e); d && d->summary.find("I turned down") != std::string::npos)
                ++o.declined;
        log.clear();
    }
    const SimState& s = w->state();
    o.knowers = knowers(*w, fact);
    for (int i = 0; i < n; ++i)
        o.visitorsKnowing += sc.agents[i].mobile && std::binary_search(s.knows[i].begin(), s.knows[i].end(), fact);
    o.told = int(s.factLog.size());
    o.pairsTogether = int(walkedTogether.size());
    o.dialogs = s.counters.dialogs;
    o.decisions = s.counters.decisions;
    test::checkNoWarnings(*w);
    CHECK(s.counters.mindFailures == 0);
    return o;
}

/// The club fair over the seeds, with dialog or without; run once and shared by the tests
/// (the checks made during the runs count in the first test that asks).
const std::vector<FairOutcome>& clubFair(bool dialogs) {
    static std::map<bool, std::vector<FairOutcome>> runs;
    if (!runs.count(dialogs)) runs[dialogs] = overSeeds([&](uint64_t seed) { return clubFairRun(seed, dialogs); });
    return runs[dialogs];
}

// ---------------------------------------------------------------------------------------
// Museum.

struct MuseumOutcome {
    // Each visitor's first reaction within kReactionWindow frames of the fall: its goal
    // changed to the painting's location, or to a help point (Location::help), or neither.
    int approached = 0, reported = 0, kept = 0;
    double entropy = 0; ///< Shannon entropy of {approached, reported, kept} over the visitors [bits].
    int peak = 0;       ///< Most visitors within 4 m of the fallen painting at once, after the fall ...
    int peakFrame = 0;  ///< ... first reached at this frame.
    int nearEnd = 0;    ///< Visitors within 4 m of it at the last frame.
    int dispersed = 0;  ///< 1 when nearEnd < peak.
};

MuseumOutcome museumRun(const Scenario& base, uint64_t seed) {
    auto w = mindedWorld(base, seed);
    const Scenario& sc = w->scenario();
    const int painting = sc.findObject("The Starry Night");
    const int paintingPlace = sc.findLocation("The Starry Night");
    REQUIRE(painting >= 0);
    REQUIRE(paintingPlace >= 0);
    const auto fall = std::find_if(sc.events.begin(), sc.events.end(), [&](const ScheduledEvent& e) {
        return e.type == EventType::ObjectState && e.object == painting;
    });
    REQUIRE(fall != sc.events.end());
    const int fallFrame = int(fall->frame); // museum.json: 799
    for (int f = 0; f < fallFrame; ++f) w->step();
    enum Reaction { None, Approach, Report };
    std::vector<Reaction> reaction(sc.agents.size(), None);
    std::vector<int> goal = w->state().goal;
    MuseumOutcome o;
    for (int f = fallFrame; f < kFrames; ++f) {
        w->step();
        const SimState& s = w->state();
        for (size_t i = 0; i < sc.agents.size() && f < fallFrame + kReactionWindow; ++i) {
            const int g = s.goal[i];
            if (sc.agents[i].mobile && reaction[i] == None && g >= 0 && g != goal[i])
                reaction[i] = g == paintingPlace ? Approach : sc.locations[size_t(g)].help ? Report : None;
            goal[i] = g;
        }
        if (const int near = visitorsNear(*w, s.objects[size_t(painting)].position, 4.0f); near > o.peak)
            o.peak = near, o.peakFrame = int(s.frame);
    }
    const SimState& s = w->state();
    CHECK(s.objects[size_t(painting)].state.find("cracked") != std::string::npos);
    o.nearEnd = visitorsNear(*w, s.objects[size_t(painting)].position, 4.0f);
    o.dispersed = o.nearEnd < o.peak;
    int visitors = 0;
    for (size_t i = 0; i < sc.agents.size(); ++i)
        if (sc.agents[i].mobile) {
            ++visitors;
            o.approached += reaction[i] == Approach;
            o.reported += reaction[i] == Report;
        }
    o.kept = visitors - o.approached - o.reported;
    for (int c : {o.approached, o.reported, o.kept})
        if (c > 0) o.entropy -= double(c) / visitors * std::log2(double(c) / visitors);
    test::checkNoWarnings(*w);
    CHECK(s.counters.mindFailures == 0);
    return o;
}

/// The museum over the seeds with its mixed crowd (everyone = ""), or with every visitor of
/// one MBTI type; run once and shared by the tests (the checks made during the runs count
/// in the first test that asks).
const std::vector<MuseumOutcome>& museum(const std::string& everyone = "") {
    static std::map<std::string, std::vector<MuseumOutcome>> runs;
    if (!runs.count(everyone)) {
        Scenario sc = *test::scene("museum.json");
        if (!everyone.empty()) {
            REQUIRE(findMbti(everyone) >= 0);
            for (AgentDef& a : sc.agents)
                if (a.mobile) a.mbti = findMbti(everyone);
        }
        runs[everyone] = overSeeds([&](uint64_t seed) { return museumRun(sc, seed); });
    }
    return runs[everyone];
}

} // namespace

TEST_SUITE("paper_scenes") {

// The criteria, over 3000 frames: word of mouth reaches most visitors, visitors
// gather at the international center, friends walk together (cohesion both ways, side by
// side, for 200+ frames), and some friends' proposals are declined (soft grouping).
TEST_CASE("club fair: word of mouth, gathering, walking together and soft grouping") {
    const std::vector<FairOutcome>& runs = clubFair(true);
    for (const FairOutcome& o : runs)
        CHECK(o.told == o.knowers - 7); // provenance: every knower beyond the 7 staff was told by someone, at a frame
    const Spread knowing = spread("visitors knowing free_tshirts at frame 3000", runs, &FairOutcome::visitorsKnowing);
    const Spread gathered = spread("peak visitors within 3 m of the international center", runs, &FairOutcome::gathered);
    const Spread pairs = spread("pairs walking together 200+ frames", runs, &FairOutcome::pairsTogether);
    const Spread declined = spread("declined proposals", runs, &FairOutcome::declined);
    // Seeds 1..30: 23–30 of 30 visitors (median 28, mean 27.5); threshold 18 in every seed =
    // 5 below the minimum, margin for model changes (still well over half the visitors).
    CHECK(knowing.min >= 18);
    // Seeds 1..30: 12–26 at once (median 21, mean 20.0); threshold 8 in every seed = a third
    // below the minimum.
    CHECK(gathered.min >= 8);
    // Seeds 1..30: 7–48 pairs (median 20.5, mean 22.7); threshold 4 in every seed = about
    // half the minimum.
    CHECK(pairs.min >= 4);
    // Seeds 1..30: 2–21 declined (median 10, mean 10.1); threshold 1 in every seed = soft
    // grouping happens in every run, one below the minimum.
    CHECK(declined.min >= 1);
}

// Without dialog nobody is told anything, and the gathering the free T-shirts draw shrinks to
// those whose own plans take them to the international center.
TEST_CASE("ablation: with dialog switched off the secret stays with the staff and fewer gather") {
    const std::vector<FairOutcome>& off = clubFair(false);
    for (const FairOutcome& o : off) {
        CHECK(o.knowers == 7); // seeds 1..30: 7 in every seed, the staff; exact by construction
        CHECK(o.dialogs == 0);
        CHECK(o.decisions > 0);
    }
    spread("dialog off: visitors knowing free_tshirts at frame 3000", off, &FairOutcome::visitorsKnowing);
    const Spread without =
        spread("dialog off: peak visitors within 3 m of the international center", off, &FairOutcome::gathered);
    const Spread with =
        spread("dialog on: peak visitors within 3 m of the international center", clubFair(true), &FairOutcome::gathered);
    // Seeds 1..30: 1–6 without dialog (median 3, mean 3.07) against 12–26 with it (mean 20.0),
    // a gap of 16.9 in the means; threshold: the mean without is at least 8 lower (about half
    // the measured gap).
    CHECK(without.mean < with.mean - 8);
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

// Within 700 frames of the fall some visitors turn toward the painting, some go to a help
// point to report it and the rest keep their plans; afterwards the crowd at it disperses.
TEST_CASE("museum: the fallen painting draws some, others ignore it, a few report to staff; the crowd disperses") {
    const std::vector<MuseumOutcome>& runs = museum();
    const Spread approached = spread("mixed: approached the painting", runs, &MuseumOutcome::approached);
    const Spread reported = spread("mixed: reported at a help point", runs, &MuseumOutcome::reported);
    const Spread kept = spread("mixed: kept their plans", runs, &MuseumOutcome::kept);
    const Spread peak = spread("mixed: peak within 4 m of the painting", runs, &MuseumOutcome::peak);
    spread("mixed: frame of that peak", runs, &MuseumOutcome::peakFrame);
    const Spread end = spread("mixed: within 4 m of the painting at frame 3000", runs, &MuseumOutcome::nearEnd);
    const Spread dispersed = spread("mixed: dispersed (end < peak)", runs, &MuseumOutcome::dispersed);
    // Seeds 1..30: 6–17 of 30 approached (median 13, mean 12.7); threshold 3 in every seed =
    // half the minimum.
    CHECK(approached.min >= 3);
    // Seeds 1..30: 1–9 reported (median 4, mean 4.3); a per-seed minimum of 1 would leave no
    // margin, so the mean is checked: threshold 2.5 = 40% below the measured mean.
    CHECK(reported.mean >= 2.5);
    // Seeds 1..30: 7–20 kept their plans (median 13, mean 13.0); threshold 4 in every seed =
    // 3 below the minimum.
    CHECK(kept.min >= 4);
    // Seeds 1..30: 8–18 near it at the peak (median 13, mean 12.8), at frames 1350–2860
    // (median 1860); threshold 5 in every seed = 3 below the minimum.
    CHECK(peak.min >= 5);
    // Dispersal. Seeds 1..30: 2–12 still near it at frame 3000 (median 6, mean 5.97), fewer
    // than at the peak in 29 of 30 seeds (seed 9 peaked late, at frame 2860, and stayed at
    // 12); thresholds: fewer in at least 27 of 30 seeds (90%), and the mean at the end at
    // least 3 below the mean peak (measured gap 6.8).
    CHECK(dispersed.mean >= 0.9);
    CHECK(end.mean < peak.mean - 3);
}

// The same museum with every visitor ISTJ (sensing-judging: dutiful, reports to staff) and
// with every visitor ENFP (intuitive-feeling-perceiving: curious, goes to see). Each type's
// reaction probabilities are the rule brain's; the checks are the directions they must give.
TEST_CASE("ablation: one personality for everyone makes the reactions follow it and less diverse") {
    const std::vector<MuseumOutcome>& mixed = museum(), &istj = museum("ISTJ"), &enfp = museum("ENFP");
    const Spread mApproach = spread("mixed: approached", mixed, &MuseumOutcome::approached);
    const Spread mReport = spread("mixed: reported", mixed, &MuseumOutcome::reported);
    const Spread mEntropy = spread("mixed: reaction entropy [bits]", mixed, &MuseumOutcome::entropy);
    const Spread iApproach = spread("all ISTJ: approached", istj, &MuseumOutcome::approached);
    const Spread iReport = spread("all ISTJ: reported", istj, &MuseumOutcome::reported);
    spread("all ISTJ: kept", istj, &MuseumOutcome::kept);
    const Spread iEntropy = spread("all ISTJ: reaction entropy [bits]", istj, &MuseumOutcome::entropy);
    const Spread eApproach = spread("all ENFP: approached", enfp, &MuseumOutcome::approached);
    const Spread eReport = spread("all ENFP: reported", enfp, &MuseumOutcome::reported);
    spread("all ENFP: kept", enfp, &MuseumOutcome::kept);
    const Spread eEntropy = spread("all ENFP: reaction entropy [bits]", enfp, &MuseumOutcome::entropy);
    // Seeds 1..30, reported: all ISTJ 6–17 (mean 12.5), mixed 1–9 (mean 4.3), gap 8.2;
    // threshold: ISTJ's mean at least 4 higher (about half the gap).
    CHECK(iReport.mean > mReport.mean + 4);
    // Approached: all ISTJ 0–6 (mean 2.97), mixed 6–17 (mean 12.7), gap 9.7; threshold: ISTJ's
    // mean at least 5 lower (about half the gap).
    CHECK(iApproach.mean < mApproach.mean - 5);
    // Approached: all ENFP 17–28 (mean 22.0) against ISTJ's mean 2.97, gap 19; threshold: at
    // least 10 more (about half the gap).
    CHECK(eApproach.mean > iApproach.mean + 10);
    // Reported: all ENFP 0–3 (mean 0.93) against ISTJ's mean 12.5, gap 11.6; threshold: at
    // least 6 fewer (about half the gap).
    CHECK(eReport.mean < iReport.mean - 6);
    // Entropy of {approached, reported, kept}: mixed 1.07–1.55 bits (mean 1.39), all ISTJ
    // 0.99–1.52 (mean 1.32), all ENFP 0.42–1.26 (mean 0.92). ISTJ's own probabilities (report
    // 0.4, approach 0.09, keep 0.51) are spread, so it is nearly as diverse as the mixed crowd
    // (gap 0.07, too small to check with a margin); the one-type crowds' mean is 1.12, gap
    // 0.27; threshold: the mixed mean at least 0.13 higher (about half the gap), and at least
    // 0.25 above all-ENFP's (gap 0.47).
    CHECK(mEntropy.mean > (iEntropy.mean + eEntropy.mean) / 2 + 0.13);
    CHECK(mEntropy.mean > eEntropy.mean + 0.25);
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

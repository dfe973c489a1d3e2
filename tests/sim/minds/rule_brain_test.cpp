// sim/rule_brain: the embedded rule mind. Scenes are built in code; requests by hand.
// Behaviour is checked as rates over many seeds (the brain is random per seed but
// deterministic), never as one scripted outcome.
#include <doctest/doctest.h>

#include <algorithm>
#include <chrono>
#include <set>
#include <string>
#include <vector>

#include "sim/minds/rule_brain.h"
#include "tests/support.h"

using namespace crowd;
using sim::DialogRequest;
using sim::MindProfile;
using sim::MovementRequest;
using sim::MovementResult;
using sim::RuleBrain;

namespace {

int mbti(const char* t) { return sim::findMbti(t); }

struct Scene {
    sim::Scenario sc;
    int kayak = -1, garden = -1, music = -1, caving = -1, intl = -1, entrance = -1, chess = -1, paintingLoc = -1;

    int location(const std::string& name, sim::Vec2 p, const std::string& description) {
        sim::Location l;
        l.name = name;
        l.position = p;
        l.radius = 1.0f;
        l.description = description;
        sc.locations.push_back(l);
        return int(sc.locations.size()) - 1;
    }
    int agent(const std::string& name, const char* type, bool mobile, const std::string& role, int goal = -1) {
        sim::AgentDef a;
        a.id = int(sc.agents.size()) + 1;
        a.name = name;
        a.mbti = mbti(type);
        a.mobile = mobile;
        a.role = role;
        a.staff = !mobile; // the static agents of these scenes all work here
        a.goal = goal;
        a.position = {float(sc.agents.size()), 5.0f};
        sc.agents.push_back(a);
        return int(sc.agents.size()) - 1;
    }
    Scene() {
        sc.name = "test fair";
        sc.environmentText = "An indoor hall hosting a club fair.";
        sc.bounds = {{0, 0}, {40, 24}};
        kayak = location("kayaking club", {2, 20}, "Kayaking Club booth: weekly river trips, gear rental, beginners welcome.");
        garden = location("gardening club", {8, 20}, "Gardening Club booth: plant care tips, seedlings and a campus garden plot.");
        music = location("music club", {14, 20}, "Music Club booth: jam sessions and a guitar on display.");
        caving = location("caving club", {20, 20}, "Caving Club booth: photos of caves, helmets and headlamps, monthly trips.");
        intl = location("international center", {26, 20}, "International Center booth: exchange programs, language partners.");
        entrance = location("entrance", {0, 12}, "The hall's entrance on the west side, with an information desk and staff.");
        sc.locations[size_t(entrance)].help = true;
        chess = location("chess club", {32, 20}, "Chess Club booth: boards set up for quick games, weekly tournaments.");
        paintingLoc = location("north gallery", {20, 2}, "The north gallery wall with famous paintings.");
        sim::Fact f;
        f.key = "free_tshirts";
        f.text = "The international center is giving out free T-shirts.";
        f.location = intl;
        sc.facts.push_back(f);
        sim::SceneObject o;
        o.name = "The Starry Night";
        o.kind = "painting";
        o.state = "hanging on the north wall";
        o.position = {20, 1.5f};
        sc.objects.push_back(o);
    }
    MindProfile profile(int i, int goal, bool arrived = false) const {
        const sim::AgentDef& a = sc.agents[size_t(i)];
        MindProfile p;
        p.agent = i;
        p.id = a.id;
        p.name = a.name;
        p.role = a.role;
        p.mbti = a.mbti;
        p.mobile = a.mobile;
        p.staff = a.staff;
        p.goal = goal;
        p.arrived = arrived;
        p.friends = a.friends;
        p.preferences = a.preferences;
        return p;
    }
};

DialogRequest dialogOf(int64_t frame, std::vector<MindProfile> members) {
    DialogRequest r;
    r.frame = frame;
    r.environment = "An indoor hall hosting a club fair.";
    r.members = std::move(members);
    return r;
}

MovementRequest movementOf(int64_t frame, MindProfile self, std::vector<sim::DialogLine> dialog = {}) {
    MovementRequest r;
    r.frame = frame;
    r.environment = "An indoor hall hosting a club fair.";
    r.self = std::move(self);
    // "I see: agent 2 (friend) 1.2 m ahead; the kayaking club 3.0 m ahead-left."
    r.seen.agents = {{1, true, 1.2f, 0.0f}};
    r.activities = {"standing"};
    r.seen.locations = {{0, 3.0f, 45.0f}};
    r.visibleAgents = {1};
    r.dialog = std::move(dialog);
    return r;
}

int effectiveGoal(const MovementResult& m, int before) { return m.goal == MovementResult::kKeepGoal ? before : m.goal; }

bool hasLineWith(const sim::DialogResult& d, const std::string& s) {
    for (const auto& l : d.lines)
        if (l.text.find(s) != std::string::npos) return true;
    return false;
}

bool withinLimits(const sim::SteeringParams& s) {
    return s.pathFollowing >= 0 && s.pathFollowing <= 5 && s.avoidance >= 0 && s.avoidance <= 5 && s.cohesion >= 0 &&
           s.cohesion <= 5 && s.alignment >= 0 && s.alignment <= 5 && s.separation >= 0 && s.separation <= 5 &&
           s.maxForce >= 0.1f && s.maxForce <= 20 && s.maxSpeed >= 0 && s.maxSpeed <= 3;
}

std::vector<std::string> linesOf(const sim::DialogResult& d) {
    std::vector<std::string> out;
    for (const auto& l : d.lines) out.push_back(std::to_string(l.speaker) + ":" + l.text);
    return out;
}

} // namespace

TEST_SUITE("rule_brain") {

TEST_CASE("traits follow the MBTI letters") {
    const sim::Traits enfp = sim::traitsOf(mbti("ENFP")), istj = sim::traitsOf(mbti("ISTJ"));
    CHECK(enfp.e);
    CHECK(enfp.n);
    CHECK(enfp.f);
    CHECK_FALSE(enfp.j);
    CHECK(enfp.talk > istj.talk);
    CHECK(enfp.novelty > istj.novelty);
    CHECK(enfp.warmth > istj.warmth);
    CHECK(istj.commitment > enfp.commitment);
}

TEST_CASE("same request, same answer; another seed, another answer") {
    Scene s;
    const int maya = s.agent("Maya", "ESFJ", false, "staff at the kayaking club", s.kayak);
    const int liam = s.agent("Liam", "ENFP", true, "visitor", s.kayak);
    const int ava = s.agent("Ava", "ISTJ", true, "visitor", s.caving);
    s.sc.agents[size_t(liam)].friends = {ava};
    s.sc.facts[0].knowers = {maya};
    MindProfile pm = s.profile(maya, -1);
    pm.knownFacts = {0};
    const DialogRequest d = dialogOf(300, {pm, s.profile(liam, s.kayak, true), s.profile(ava, s.caving)});
    RuleBrain a(7), b(7);
    const sim::DialogResult da = a.dialog(s.sc, d), db = b.dialog(s.sc, d);
    CHECK(da.talk == db.talk);
    CHECK(linesOf(da) == linesOf(db));
    CHECK(da.factsShared == db.factsShared);
    CHECK(da.reasoning == db.reasoning);
    // Asking twice gives the same answer (nothing depends on call order).
    CHECK(linesOf(a.dialog(s.sc, d)) == linesOf(da));

    MovementRequest m = movementOf(300, s.profile(liam, s.kayak, true));
    m.self.knownFacts = {0};
    const MovementResult ma = a.movement(s.sc, m), mb = b.movement(s.sc, m);
    CHECK(ma.goal == mb.goal);
    CHECK(ma.cohesion == mb.cohesion);
    CHECK(ma.summary == mb.summary);
    CHECK(ma.reasoning == mb.reasoning);
    CHECK(ma.state == mb.state);
    CHECK(ma.vision == mb.vision);
    CHECK(ma.steering.maxSpeed == mb.steering.maxSpeed);

    int differ = 0;
    for (uint64_t seed = 100; seed < 120; ++seed)
        if (linesOf(RuleBrain(seed).dialog(s.sc, d)) != linesOf(da)) ++differ;
    CHECK(differ >= 10);

    // Through the Brain interface: answered at once, handed out by poll, in order.
    a.submitDialog(11, s.sc, d);
    a.submitMovement(12, s.sc, m);
    std::vector<sim::Brain::Answer> out;
    a.poll(out);
    REQUIRE(out.size() == 2);
    CHECK(out[0].request == 11);
    CHECK(out[1].request == 12);
    CHECK(out[0].ok);
    CHECK(out[1].ok);
    CHECK(linesOf(out[0].dialog) == linesOf(da));
    out.clear();
    a.poll(out);
    CHECK(out.empty());
}

TEST_CASE("staff welcome visitors, describe their club and tell the facts they know") {
    Scene s;
    const int maya = s.agent("Maya", "ESFJ", false, "staff at the kayaking club", s.kayak);
    const int liam = s.agent("Liam", "INTP", true, "visitor", s.kayak);
    int told = 0, welcomed = 0, described = 0, talks = 0;
    const int n = 200;
    for (int seed = 0; seed < n; ++seed) {
        MindProfile pm = s.profile(maya, -1);
        pm.knownFacts = {0};
        const DialogRequest d = dialogOf(100 * (seed % 7 + 1), {pm, s.profile(liam, s.kayak, true)});
        const sim::DialogResult r = RuleBrain(uint64_t(seed)).dialog(s.sc, d);
        for (const auto& l : r.lines) CHECK((l.speaker == maya || l.speaker == liam));
        if (!r.talk) {
            CHECK(r.lines.empty());
            continue;
        }
        ++talks;
        if (hasLineWith(r, "kayaking club")) ++welcomed;
        if (hasLineWith(r, "river trips")) ++described;
        const bool shared = std::find(r.factsShared.begin(), r.factsShared.end(), 0) != r.factsShared.end();
        if (shared) {
            ++told;
            CHECK(hasLineWith(r, "free T-shirts"));
            // Told by the one who knows it.
            bool byMaya = false;
            for (const auto& l : r.lines)
                if (l.text.find("free T-shirts") != std::string::npos) byMaya = l.speaker == maya;
            CHECK(byMaya);
        }
    }
    INFO("talks " << talks << " told " << told << " welcomed " << welcomed);
    CHECK(talks > n * 3 / 4);
    CHECK(told > talks * 6 / 10);
    CHECK(told < talks); // not a fixed outcome
    CHECK(welcomed > talks * 9 / 10);
    CHECK(described > talks * 9 / 10);

    // Nothing to tell when the visitor already knows it.
    MindProfile pm = s.profile(maya, -1);
    pm.knownFacts = {0};
    MindProfile pl = s.profile(liam, s.kayak, true);
    pl.knownFacts = {0};
    for (int seed = 0; seed < 50; ++seed)
        CHECK(RuleBrain(uint64_t(seed)).dialog(s.sc, dialogOf(200, {pm, pl})).factsShared.empty());
}

TEST_CASE("visitors pass facts on by word of mouth, the talkative more often") {
    Scene s;
    const int e = s.agent("Zoe", "ESFP", true, "visitor", s.music);
    const int i = s.agent("Ian", "ISTP", true, "visitor", s.music);
    const int other = s.agent("Kai", "ENTJ", true, "visitor", s.chess);
    int tellsE = 0, tellsI = 0;
    for (int seed = 0; seed < 300; ++seed) {
        MindProfile pe = s.profile(e, s.music), pi = s.profile(i, s.music), po = s.profile(other, s.chess);
        pe.knownFacts = {0};
        pi.knownFacts = {0};
        RuleBrain b{uint64_t(seed)};
        const auto de = b.dialog(s.sc, dialogOf(500, {pe, po}));
        const auto di = b.dialog(s.sc, dialogOf(500, {pi, po}));
        if (!de.factsShared.empty()) {
            ++tellsE;
            CHECK(hasLineWith(de, "T-shirts"));
        }
        if (!di.factsShared.empty()) {
            ++tellsI;
            CHECK(hasLineWith(di, "T-shirts"));
        }
    }
    INFO("extravert " << tellsE << " introvert " << tellsI);
    CHECK(tellsE > 60);
    CHECK(tellsI > 10);
    CHECK(tellsE > tellsI);
}

TEST_CASE("a known fact with a place draws visitors there, N/P more than S/J") {
    Scene s;
    auto rate = [&](const char* type, bool arrived) {
        Scene t;
        const int v = t.agent("Vic", type, true, "visitor", t.kayak);
        int moved = 0;
        const int n = 400;
        for (int seed = 0; seed < n; ++seed) {
            MovementRequest m = movementOf(100 * (seed % 5 + 1), t.profile(v, t.kayak, arrived));
            m.self.knownFacts = {0};
            m.visibleAgents.clear();
            const MovementResult r = RuleBrain(uint64_t(seed)).movement(t.sc, m);
            if (r.goal == t.intl) ++moved;
            CHECK(withinLimits(r.steering));
        }
        return double(moved) / n;
    };
    const double np = rate("ENFP", false), sj = rate("ISTJ", false);
    const double npArrived = rate("INFP", true), sjArrived = rate("ESTJ", true);
    INFO("NP " << np << " SJ " << sj << " NP arrived " << npArrived << " SJ arrived " << sjArrived);
    CHECK(np > 0.35);
    CHECK(sj > 0.05);
    CHECK(np > sj + 0.15);
    CHECK(sjArrived > sj); // already-arrived agents are more easily drawn
    CHECK(npArrived > sjArrived);

    // Without the fact nobody goes there.
    Scene u;
    const int w = u.agent("Wes", "ENFP", true, "visitor", u.kayak);
    for (int seed = 0; seed < 100; ++seed) {
        MovementRequest m = movementOf(100, u.profile(w, u.kayak, false));
        CHECK(RuleBrain(uint64_t(seed)).movement(u.sc, m).goal != u.intl);
    }
}

TEST_CASE("friends propose walking together: agree means one goal and cohesion, decline keeps goals") {
    struct Outcome {
        int proposals = 0, accepted = 0, declined = 0;
    };
    auto run = [](const char* proposerType, const char* partnerType, bool checkAll) {
        Outcome o;
        for (int seed = 0; seed < 400; ++seed) {
            Scene s;
            const int a = s.agent("Maya", proposerType, true, "visitor", s.music);
            const int b = s.agent("Noah", partnerType, true, "visitor", s.caving);
            s.sc.agents[size_t(a)].friends = {b};
            s.sc.agents[size_t(b)].friends = {a};
            const int64_t frame = 100 * (seed % 9 + 1);
            const DialogRequest d = dialogOf(frame, {s.profile(a, s.music), s.profile(b, s.caving)});
            RuleBrain brain{uint64_t(seed)};
            const sim::GroupPlan plan = sim::planGroup(uint64_t(seed), s.sc, d);
            brain.submitDialog(1, s.sc, d);
            std::vector<sim::Brain::Answer> ans;
            brain.poll(ans);
            REQUIRE(ans.size() == 1);
            const sim::DialogResult& dr = ans[0].dialog;
            CHECK(dr.talk == plan.talk);
            if (plan.proposer < 0) continue;
            ++o.proposals;
            const int partner = plan.proposer == a ? b : a;
            MovementRequest ma = movementOf(frame, s.profile(a, s.music), dr.lines);
            MovementRequest mb = movementOf(frame, s.profile(b, s.caving), dr.lines);
            ma.visibleAgents = {b};
            mb.visibleAgents = {a};
            const MovementResult ra = brain.movement(s.sc, ma), rb = brain.movement(s.sc, mb);
            const bool agreed = std::find(plan.accepted.begin(), plan.accepted.end(), partner) != plan.accepted.end();
            if (agreed) {
                ++o.accepted;
                if (checkAll) {
                    CHECK(effectiveGoal(ra, s.music) == plan.target);
                    CHECK(effectiveGoal(rb, s.caving) == plan.target);
                    CHECK(ra.cohesion == std::vector<int>{b});
                    CHECK(rb.cohesion == std::vector<int>{a});
                    CHECK(ra.steering.cohesion >= 0.8f);
                    CHECK(ra.steering.cohesion <= 1.0f);
                    CHECK(rb.steering.alignment >= 0.5f);
                    CHECK(rb.steering.alignment <= 0.8f);
                    CHECK(ra.steering.maxSpeed == rb.steering.maxSpeed); // one pace
                }
            } else {
                ++o.declined;
                if (checkAll) {
                    CHECK(std::find(plan.declined.begin(), plan.declined.end(), partner) != plan.declined.end());
                    CHECK(effectiveGoal(ra, s.music) == s.music);
                    CHECK(effectiveGoal(rb, s.caving) == s.caving);
                    CHECK(ra.cohesion.empty());
                    CHECK(rb.cohesion.empty());
                    CHECK(ra.steering.cohesion == 0.0f);
                    // The dialog says so: the partner gives a reason.
                    bool partnerSpoke = false;
                    for (const auto& l : dr.lines) partnerSpoke |= l.speaker == partner;
                    CHECK(partnerSpoke);
                }
            }
            // The same movement request gets the same answer again.
            CHECK(brain.movement(s.sc, ma).cohesion == ra.cohesion);
        }
        return o;
    };
    const Outcome warm = run("ENFJ", "ENFP", true);
    const Outcome reserved = run("ENFJ", "ISTJ", true);
    INFO("warm " << warm.proposals << "/" << warm.accepted << "/" << warm.declined << " reserved "
                 << reserved.proposals << "/" << reserved.accepted << "/" << reserved.declined);
    CHECK(warm.proposals > 100);
    CHECK(reserved.proposals > 100);
    CHECK(warm.accepted > 0);
    CHECK(warm.declined > 0);
    CHECK(reserved.accepted > 0);
    CHECK(reserved.declined > 0);
    const double declineWarm = double(warm.declined) / warm.proposals;
    const double declineReserved = double(reserved.declined) / reserved.proposals;
    CHECK(declineReserved > declineWarm + 0.2);
}

TEST_CASE("someone heading elsewhere may ask to join a group going to one place") {
    int joins = 0;
    for (int seed = 0; seed < 300; ++seed) {
        Scene s;
        const int a = s.agent("Ana", "ISFJ", true, "visitor", s.garden);
        const int b = s.agent("Ben", "ISTJ", true, "visitor", s.garden);
        const int c = s.agent("Cy", "ENFP", true, "visitor", s.music);
        const DialogRequest d = dialogOf(200, {s.profile(a, s.garden), s.profile(b, s.garden), s.profile(c, s.music)});
        const sim::GroupPlan plan = sim::planGroup(uint64_t(seed), s.sc, d);
        if (!plan.join) continue;
        ++joins;
        CHECK(plan.proposer == c);
        CHECK(plan.target == s.garden);
        RuleBrain brain{uint64_t(seed)};
        brain.submitDialog(1, s.sc, d);
        std::vector<sim::Brain::Answer> ans;
        brain.poll(ans);
        const auto& lines = ans[0].dialog.lines;
        const MovementResult rc = brain.movement(s.sc, movementOf(200, s.profile(c, s.music), lines));
        const MovementResult ra = brain.movement(s.sc, movementOf(200, s.profile(a, s.garden), lines));
        CHECK(rc.goal == s.garden);
        CHECK(std::find(rc.cohesion.begin(), rc.cohesion.end(), a) != rc.cohesion.end());
        CHECK(std::find(rc.cohesion.begin(), rc.cohesion.end(), b) != rc.cohesion.end());
        CHECK(effectiveGoal(ra, s.garden) == s.garden);
        CHECK(std::find(ra.cohesion.begin(), ra.cohesion.end(), c) != ra.cohesion.end());
    }
    CHECK(joins > 20);
    CHECK(joins < 300);
}

TEST_CASE("a movement request without its dialog's plan keeps goals and plans alone") {
    Scene s;
    const int a = s.agent("Maya", "ENFJ", true, "visitor", s.music);
    const int b = s.agent("Noah", "ENFP", true, "visitor", s.caving);
    s.sc.agents[size_t(a)].friends = {b};
    // Lines this brain never wrote: no plan is applied, no cohesion appears from nowhere.
    std::vector<sim::DialogLine> lines = {{a, "Hey Noah!"}, {b, "Hi Maya!"}};
    for (int seed = 0; seed < 50; ++seed) {
        const MovementResult r = RuleBrain(uint64_t(seed)).movement(s.sc, movementOf(100, s.profile(b, s.caving), lines));
        CHECK(r.cohesion.empty());
        CHECK(effectiveGoal(r, s.caving) == s.caving);
    }
}

TEST_CASE("dialogs are varied, speakers are members, introverted strangers may stay silent") {
    Scene s;
    const char* types[] = {"ENFP", "ISTJ", "ESFJ", "INTP", "ENTJ", "ISFP", "ESTP", "INFJ"};
    const char* names[] = {"Maya", "Liam", "Noah", "Ava", "Ethan", "Zoe", "Lucas", "Ivy"};
    const int goals[] = {s.kayak, s.garden, s.music, s.caving, s.intl, s.chess, s.kayak, s.music};
    for (int k = 0; k < 8; ++k) s.agent(names[k], types[k], true, "visitor", goals[k]);
    const int staff = s.agent("Omar", "ENFJ", false, "staff at the international center", s.intl);
    s.sc.agents[0].friends = {1, 2};
    s.sc.agents[1].friends = {0};
    s.sc.agents[3].friends = {4};
    s.sc.agents[5].friends = {6, 7};
    s.sc.agents[2].preferences = "outdoor sports and river trips";
    s.sc.agents[4].preferences = "board games and strategy";

    std::set<std::string> distinct;
    int total = 0, dialogs = 0, silent = 0, longOnes = 0;
    for (int k = 0; dialogs < 200; ++k) {
        const uint64_t h = uint64_t(k) * 2654435761u;
        const int x = int(h % 9), y = int((h / 9) % 9);
        if (x == y) continue;
        std::vector<MindProfile> members = {s.profile(std::min(x, y), goals[std::min(x, y) % 8]),
                                            s.profile(std::max(x, y), goals[std::max(x, y) % 8])};
        if (members[1].agent == staff) {
            members[1].goal = -1;
            members[1].knownFacts = {0};
        }
        const auto d = RuleBrain(uint64_t(k % 13)).dialog(s.sc, dialogOf(100 * (k + 1), members));
        ++dialogs;
        if (!d.talk) {
            ++silent;
            continue;
        }
        CHECK(!d.reasoning.empty());
        CHECK(d.lines.size() >= 2);
        CHECK(d.lines.size() <= 10);
        if (d.lines.size() >= 4) ++longOnes;
        for (const auto& l : d.lines) {
            CHECK((l.speaker == members[0].agent || l.speaker == members[1].agent));
            CHECK(!l.text.empty());
            CHECK(l.text.find('{') == std::string::npos); // every placeholder filled
            distinct.insert(l.text);
            ++total;
        }
    }
    INFO("distinct " << distinct.size() << " of " << total << ", silent " << silent << ", long " << longOnes);
    CHECK(total > 400);
    CHECK(double(distinct.size()) > 0.6 * total);
    CHECK(longOnes > (dialogs - silent) / 2);

    // Two introverted strangers: sometimes silent, sometimes not.
    Scene t;
    const int p = t.agent("Ian", "ISTJ", true, "visitor", t.chess);
    const int q = t.agent("Eve", "INTP", true, "visitor", t.caving);
    int quiet = 0;
    for (int seed = 0; seed < 100; ++seed)
        if (!RuleBrain(uint64_t(seed)).dialog(t.sc, dialogOf(100, {t.profile(p, t.chess), t.profile(q, t.caving)})).talk)
            ++quiet;
    CHECK(quiet > 50);
    CHECK(quiet < 100);
}

TEST_CASE("events: some approach, some ignore, the conscientious report to staff") {
    Scene s;
    int approachN = 0, approachS = 0, reportSJ = 0, reportOther = 0, ignore = 0, nN = 0, nS = 0, nSJ = 0, nOther = 0;
    for (int type = 0; type < 16; ++type) {
        const std::string letters = sim::kMbtiTypes[size_t(type)];
        for (int k = 0; k < 25; ++k) {
            Scene t;
            const int v = t.agent("V" + std::to_string(k), letters.c_str(), true, "visitor", t.music);
            MovementRequest m = movementOf(900, t.profile(v, t.music));
            // "I see: agent 3 2.0 m ahead. I see The Starry Night (painting, fallen on the floor and cracked) 4.0 m away."
            m.seen = {};
            m.seen.agents = {{2, false, 2.0f, 0.0f}};
            m.activities = {"standing"};
            m.seen.objects = {{0, 4.0f, 0.0f}};
            m.objectStates = {"fallen on the floor and cracked"};
            m.visibleAgents = {};
            const MovementResult r = RuleBrain(uint64_t(k)).movement(t.sc, m);
            CHECK(withinLimits(r.steering));
            CHECK(r.vision.find("The Starry Night") != std::string::npos);
            const int g = effectiveGoal(r, t.music);
            const bool n = letters[1] == 'N', sj = letters[1] == 'S' && letters[3] == 'J';
            (n ? nN : nS) += 1;
            (sj ? nSJ : nOther) += 1;
            if (g == t.paintingLoc) {
                (n ? approachN : approachS) += 1;
                CHECK(r.steering.maxSpeed > m.steering.maxSpeed); // hurrying a bit
                CHECK(r.steering.maxSpeed <= 3.0f);
            } else if (g == t.entrance) {
                (sj ? reportSJ : reportOther) += 1;
                CHECK(r.state.find("Alarmed by") != std::string::npos);
                CHECK(r.summary.find("report") != std::string::npos);
            } else {
                CHECK(g == t.music);
                ++ignore;
                CHECK(r.summary.find("it does not need me") != std::string::npos);
            }
        }
    }
    INFO("approach N " << approachN << "/" << nN << " S " << approachS << "/" << nS << "; report SJ " << reportSJ
                       << "/" << nSJ << " other " << reportOther << "/" << nOther << "; ignore " << ignore);
    CHECK(approachN > 0);
    CHECK(double(approachN) / nN > double(approachS) / nS + 0.15);
    CHECK(double(reportSJ) / nSJ > 0.2);
    CHECK(double(reportSJ) / nSJ > 2 * double(reportOther) / nOther);
    CHECK(ignore > 20);

    // An agent that already reacted (its summary names the event) does not react again.
    Scene t;
    const int v = t.agent("Ned", "ENFP", true, "visitor", t.music);
    MovementRequest m = movementOf(1000, t.profile(v, t.music));
    m.seen = {};
    m.activities = {};
    m.seen.objects = {{0, 4.0f, 0.0f}};
    m.objectStates = {"fallen on the floor and cracked"};
    {
        // Its first decision about the painting, remembered as the world remembers it.
        const MovementResult first = RuleBrain(0).movement(t.sc, m);
        sim::HistoryEvent decided = sim::textEntry(900, sim::EventKind::Movement, first.summary, sim::MemorySource::Decision);
        decided.topics = first.topics;
        m.self.history.push_back(decided);
        m.self.goal = effectiveGoal(first, t.music);
    }
    const int goalAfterFirst = m.self.goal;
    for (int seed = 0; seed < 30; ++seed) CHECK(effectiveGoal(RuleBrain(uint64_t(seed)).movement(t.sc, m), goalAfterFirst) == goalAfterFirst);

    // Hearing about it in a dialog also counts; and the teller brings it up in the next dialog.
    const int w = t.agent("Ola", "INFP", true, "visitor", t.chess);
    MindProfile heard = t.profile(w, t.chess);
    heard.history.push_back(sim::objectChangeEntry(950, 0, "fallen on the floor and cracked"));
    int mentioned = 0;
    for (int seed = 0; seed < 40; ++seed) {
        const auto d = RuleBrain(uint64_t(seed)).dialog(t.sc, dialogOf(1000, {t.profile(v, t.music), heard}));
        if (hasLineWith(d, "Starry Night")) ++mentioned;
    }
    CHECK(mentioned > 15);
}

// What the rule brain reacts to is typed: a changed object state, an announcement, changed
// surroundings, a place opening or closing. No word of any text decides it.
TEST_CASE("events by kind: any change from the scenario's state, announcements, surroundings, places opening and closing") {
    auto decide = [](const Scene& t, const MovementRequest& m, int seeds, auto&& tally) {
        for (int seed = 0; seed < seeds; ++seed) tally(RuleBrain(uint64_t(seed)).movement(t.sc, m));
    };
    // An object no longer as the scenario set it up is news, in whatever words; as it was, it is not.
    for (const char* state : {"turned to face the wall", "hanging on the north wall"}) {
        CAPTURE(state);
        int moved = 0, n = 0;
        for (int type = 0; type < 16; ++type) {
            Scene t;
            const int v = t.agent("V", sim::kMbtiTypes[size_t(type)], true, "visitor", t.music);
            MovementRequest m = movementOf(900, t.profile(v, t.music));
            m.seen = {};
            m.activities = {};
            m.visibleAgents = {};
            m.seen.objects = {{0, 4.0f, 0.0f}};
            m.objectStates = {state};
            decide(t, m, 10, [&](const MovementResult& r) {
                ++n;
                const int g = effectiveGoal(r, t.music);
                moved += g == t.paintingLoc || g == t.entrance;
            });
        }
        if (std::string(state) == "hanging on the north wall") CHECK(moved == 0);
        else CHECK(moved > n / 5);
    }
    // An announcement, words unread: placed at the location nearest to where it was made.
    {
        int toChess = 0, elsewhere = 0, n = 0;
        for (int type = 0; type < 16; ++type) {
            Scene t;
            const int v = t.agent("V", sim::kMbtiTypes[size_t(type)], true, "visitor", t.music);
            MovementRequest m = movementOf(1000, t.profile(v, t.music));
            m.self.history.push_back(sim::announcementEntry(990, -1, "Qwx vbn zzq.", {31.0f, 19.0f}));
            decide(t, m, 10, [&](const MovementResult& r) {
                ++n;
                const int g = effectiveGoal(r, t.music);
                toChess += g == t.chess;
                elsewhere += g != t.chess && g != t.music;
            });
        }
        CHECK(toChess > n / 5);
        CHECK(elsewhere == 0);
    }
    // Changed surroundings that nothing else explains: the careful leave by the nearest exit
    // (SJ types most), the rest stay alert; in a scene without an exit nobody leaves.
    for (bool withExit : {true, false}) {
        CAPTURE(withExit);
        int leaveSJ = 0, nSJ = 0, leaveNP = 0, nNP = 0, elsewhere = 0;
        for (int type = 0; type < 16; ++type) {
            const std::string letters = sim::kMbtiTypes[size_t(type)];
            Scene t;
            int exitLoc = -1;
            if (withExit) {
                exitLoc = t.location("west door", {0, 2}, "A door to the street.");
                t.sc.locations[size_t(exitLoc)].exit = true;
            }
            const int v = t.agent("V", letters.c_str(), true, "visitor", t.music);
            MovementRequest m = movementOf(1000, t.profile(v, t.music));
            m.self.history.push_back(sim::surroundingsEntry(990, "Xq zvv wqk."));
            const bool sj = letters[1] == 'S' && letters[3] == 'J', np = letters[1] == 'N' && letters[3] == 'P';
            decide(t, m, 25, [&](const MovementResult& r) {
                const int g = effectiveGoal(r, t.music);
                const bool left = withExit && g == exitLoc;
                if (sj) ++nSJ, leaveSJ += left;
                if (np) ++nNP, leaveNP += left;
                elsewhere += g != t.music && !left;
                CHECK(!r.state.empty());
            });
        }
        CHECK(elsewhere == 0);
        if (withExit) {
            CHECK(leaveSJ > nSJ / 5);
            CHECK(double(leaveSJ) / nSJ > 2 * double(leaveNP) / nNP);
        } else {
            CHECK(leaveSJ + leaveNP == 0);
        }
    }
    // The same surroundings with an object's change of the same frame are that incident's
    // setting: nobody leaves, and a linked entry is that change, heard of.
    {
        Scene t;
        const int exitLoc = t.location("west door", {0, 2}, "A door to the street.");
        t.sc.locations[size_t(exitLoc)].exit = true;
        int left = 0, toPainting = 0;
        for (int type = 0; type < 16; ++type) {
            const int v = t.agent("V" + std::to_string(type), sim::kMbtiTypes[size_t(type)], true, "visitor", t.music);
            MovementRequest m = movementOf(1000, t.profile(v, t.music));
            sim::HistoryEvent around = sim::surroundingsEntry(990, "Xq zvv wqk.");
            around.object = 0;
            around.objectState = "lying on the floor";
            m.self.history.push_back(around);
            decide(t, m, 10, [&](const MovementResult& r) {
                const int g = effectiveGoal(r, t.music);
                left += g == exitLoc;
                toPainting += g == t.paintingLoc;
            });
        }
        CHECK(left == 0);
        CHECK(toPainting > 10);
    }
    // A closed goal is given up for another open place; a place that opens draws the curious.
    {
        Scene t;
        const int v = t.agent("V", "ISTJ", true, "visitor", t.music);
        MovementRequest m = movementOf(1000, t.profile(v, t.music));
        m.self.history.push_back(sim::accessEntry(990, t.music, false));
        m.closed = {t.music};
        decide(t, m, 20, [&](const MovementResult& r) {
            CHECK(r.goal != MovementResult::kKeepGoal);
            CHECK(r.goal != t.music);
            CHECK(r.goal >= 0);
        });
        int toChess = 0, n = 0;
        for (const char* type : {"ENFP", "INFP", "ENTP", "INTP"}) {
            Scene u;
            const int w = u.agent("W", type, true, "visitor", u.music);
            MovementRequest o = movementOf(1000, u.profile(w, u.music));
            o.self.history.push_back(sim::accessEntry(990, u.chess, true));
            decide(u, o, 20, [&](const MovementResult& r) { ++n, toChess += effectiveGoal(r, u.music) == u.chess; });
        }
        CHECK(toChess > n / 4);
    }
}

TEST_CASE("a listener knows what a rule-brain line told by its tag, not by its words") {
    Scene t;
    const int teller = t.agent("Ola", "ENFP", true, "visitor", t.chess);
    const int listener = t.agent("Ned", "ISTJ", true, "visitor", t.music);
    MindProfile knows = t.profile(teller, t.chess);
    knows.history.push_back(sim::objectChangeEntry(950, 0, "turned to face the wall"));
    int told = 0, reacted = 0;
    for (int seed = 0; seed < 40; ++seed) {
        auto d = RuleBrain(uint64_t(seed)).dialog(t.sc, dialogOf(1000, {knows, t.profile(listener, t.music)}));
        bool tagged = false;
        for (sim::DialogLine& l : d.lines) {
            tagged |= !l.topic.empty();
            l.text = "~"; // the words are gone; the tag remains
        }
        if (!tagged) continue;
        ++told;
        MovementRequest m = movementOf(1000, t.profile(listener, t.music));
        m.self.history.push_back(sim::talkEntry(1000, d.lines));
        for (int s2 = 0; s2 < 5; ++s2) {
            const MovementResult r = RuleBrain(uint64_t(s2)).movement(t.sc, m);
            reacted += std::find_if(r.topics.begin(), r.topics.end(), [](const std::string& x) {
                           return x.rfind("reacted:object:", 0) == 0;
                       }) != r.topics.end();
        }
    }
    CHECK(told > 10);
    CHECK(reacted == told * 5);
}

TEST_CASE("idle agents pick a place they have not visited, preferring their taste") {
    Scene s;
    const int v = s.agent("Pia", "ENFP", true, "visitor", s.kayak);
    s.sc.agents[size_t(v)].preferences = "board games and strategy tournaments";
    int chess = 0, moved = 0, revisit = 0;
    for (int seed = 0; seed < 100; ++seed) {
        MindProfile p = s.profile(v, s.kayak, true);
        for (int k = 0; k < 8; ++k)
            p.history.push_back(sim::placeEntry(100 * k, {2, 19}, s.kayak, true, s.kayak));
        p.history.push_back(sim::placeEntry(50, {8, 19}, s.music, true, s.music));
        std::swap(p.history.front(), p.history.back()); // music club visited first
        const MovementResult r = RuleBrain(uint64_t(seed)).movement(s.sc, movementOf(900, p));
        if (r.goal == MovementResult::kKeepGoal) continue;
        ++moved;
        if (r.goal == s.chess) ++chess;
        if (r.goal == s.music || r.goal == s.kayak) ++revisit;
        CHECK(r.summary.find("arrived at the kayaking club") != std::string::npos);
    }
    CHECK(moved > 90);
    CHECK(chess > 60);
    CHECK(revisit == 0);
    // Just arrived: stays a while.
    MindProfile fresh = s.profile(v, s.kayak, true);
    fresh.history.push_back(sim::placeEntry(100, {2, 19}, s.kayak, true, s.kayak));
    for (int seed = 0; seed < 30; ++seed)
        CHECK(RuleBrain(uint64_t(seed)).movement(s.sc, movementOf(100, fresh)).goal == MovementResult::kKeepGoal);
}

TEST_CASE("cohesion to companions heading elsewhere is dropped; steering stays in its limits") {
    Scene s;
    const int a = s.agent("Maya", "ISTJ", true, "visitor", s.music);
    const int b = s.agent("Noah", "ISFJ", true, "visitor", s.caving);
    // Maya walks with Noah, but the dialog shows Noah now heads to the caving club.
    DialogRequest d = dialogOf(400, {s.profile(a, s.music), s.profile(b, s.caving)});
    int checked = 0;
    for (int seed = 0; seed < 100; ++seed) {
        RuleBrain brain{uint64_t(seed)};
        brain.submitDialog(1, s.sc, d);
        std::vector<sim::Brain::Answer> ans;
        brain.poll(ans);
        if (!ans[0].dialog.talk) continue;
        const sim::GroupPlan plan = sim::planGroup(uint64_t(seed), s.sc, d);
        if (std::find(plan.accepted.begin(), plan.accepted.end(), b) != plan.accepted.end() ||
            std::find(plan.accepted.begin(), plan.accepted.end(), a) != plan.accepted.end())
            continue;
        MovementRequest m = movementOf(400, s.profile(a, s.music), ans[0].dialog.lines);
        m.cohesion = {b};
        m.steering.cohesion = 1.0f;
        m.steering.alignment = 0.7f;
        const MovementResult r = brain.movement(s.sc, m);
        CHECK(r.cohesion.empty());
        CHECK(r.steering.cohesion == 0.0f);
        ++checked;
    }
    CHECK(checked > 5);

    // Extreme inputs come back clamped to the documented ranges.
    for (int seed = 0; seed < 50; ++seed) {
        MovementRequest m = movementOf(100 * seed, s.profile(a, seed % 3 ? s.music : -1, seed % 2));
        m.self.knownFacts = {0};
        m.steering = {9, -1, 7, 8, -3, 50, 4};
        const MovementResult r = RuleBrain(uint64_t(seed)).movement(s.sc, m);
        CHECK(withinLimits(r.steering));
        CHECK(!r.summary.empty());
        CHECK(!r.reasoning.empty());
        CHECK(!r.vision.empty());
        CHECK(!r.state.empty());
    }
}

TEST_CASE("static staff never change goal") {
    Scene s;
    const int st = s.agent("Omar", "ENFJ", false, "staff at the international center", s.intl);
    for (int seed = 0; seed < 20; ++seed) {
        MovementRequest m = movementOf(100, s.profile(st, -1));
        m.self.knownFacts = {0};
        const MovementResult r = RuleBrain(uint64_t(seed)).movement(s.sc, m);
        CHECK(r.goal == MovementResult::kKeepGoal);
        CHECK(r.summary.find("international center") != std::string::npos);
    }
}

TEST_CASE("10,000 movement requests in one tick") {
    Scene s;
    const int n = 10000;
    for (int i = 0; i < n; ++i)
        s.agent("A" + std::to_string(i), sim::kMbtiTypes[size_t(i % 16)], true, "visitor", i % 7);
    for (int i = 0; i < n; ++i) s.sc.agents[size_t(i)].friends = {(i + 1) % n};
    RuleBrain brain(3);
    std::vector<MovementRequest> requests;
    for (int i = 0; i < n; ++i) {
        MovementRequest m = movementOf(200, s.profile(i, i % 7, i % 3 == 0));
        m.seen.agents = {{(i + 1) % n, true, 1.1f, 0.0f}, {(i + 5) % n, false, 2.4f, 90.0f}};
        m.activities = {"walking", "standing"};
        m.seen.locations = {{s.kayak, 6.0f, 0.0f}};
        m.visibleAgents = {(i + 1) % n, (i + 5) % n};
        m.self.history.push_back(sim::placeEntry(100, {3, 4}, s.kayak, false, s.kayak));
        if (i % 5 == 0) m.self.knownFacts = {0};
        requests.push_back(std::move(m));
    }
    // Two ticks: the first also pays for warming up the allocator; the second is the steady state.
    std::vector<sim::Brain::Answer> out;
    for (int tick = 0; tick < 2; ++tick) {
        out.clear();
        const auto t0 = std::chrono::steady_clock::now();
        for (int i = 0; i < n; ++i) brain.submitMovement(uint64_t(i), s.sc, requests[size_t(i)]);
        brain.poll(out);
        const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
        MESSAGE("tick " << tick << ": 10000 movement answers in " << ms << " ms");
        REQUIRE(out.size() == size_t(n));
    }
    int changed = 0;
    for (int i = 0; i < n; ++i) {
        CHECK(out[size_t(i)].request == uint64_t(i));
        CHECK(out[size_t(i)].ok);
        if (out[size_t(i)].movement.goal != MovementResult::kKeepGoal) ++changed;
    }
    CHECK(changed > 0);
    CHECK(changed < n);
}

// The rule brain reads typed fields, never words: a world whose history phrases are all
// reworded, and whose requests reach the brain with every rendered text (history entries,
// perception) blotted out, decides exactly as the default one. (The LLM prompt templates are
// not even visible to the rule brain: it takes no prompt folder.)
TEST_CASE("rewording every history phrase and blotting out every rendered text changes no rule-brain decision") {
    class Blind final : public sim::Brain {
    public:
        explicit Blind(uint64_t seed) : mInner(seed) {}
        const char* name() const override { return "blind rule"; }
        void submitDialog(uint64_t id, const sim::Scenario& sc, const DialogRequest& r) override {
            DialogRequest c = r;
            c.environment = "~";
            for (MindProfile& m : c.members) blot(m);
            mInner.submitDialog(id, sc, c);
        }
        void submitMovement(uint64_t id, const sim::Scenario& sc, const MovementRequest& r) override {
            MovementRequest c = r;
            blot(c.self);
            c.perception = "~";
            c.environment = "~";
            mInner.submitMovement(id, sc, c);
        }
        void poll(std::vector<Answer>& out) override { mInner.poll(out); }

    private:
        static void blot(MindProfile& m) {
            for (sim::HistoryEvent& e : m.history) e.text = "~";
        }
        RuleBrain mInner;
    };
    sim::MemoryPhrases reworded;
    int k = 0;
    for (std::string* p : {&reworded.place, &reworded.nearLocation, &reworded.atGoal, &reworded.walkingTo,
                           &reworded.placeEnd, &reworded.agent, &reworded.someone, &reworded.announcement,
                           &reworded.line, &reworded.lineSeparator, &reworded.objectChange, &reworded.surroundings,
                           &reworded.locationOpened, &reworded.locationClosed})
        *p = "<" + std::to_string(k++) + ":{y}|{x}|{goal}|{text}>";
    for (const char* scene : {"club_fair.json", "museum.json"}) {
        CAPTURE(scene);
        const auto sc = test::scene(scene);
        std::string error;
        sim::WorldOptions plain, other;
        other.phrases = reworded;
        auto a = sim::World::create(sc, &error, plain);
        auto b = sim::World::create(sc, &error, other);
        REQUIRE(a);
        REQUIRE(b);
        a->setBrain(std::make_unique<RuleBrain>(sc->params.seed));
        b->setBrain(std::make_unique<Blind>(sc->params.seed));
        int64_t decisions = 0;
        for (int f = 1; f <= 2500; ++f) {
            a->step();
            b->step();
            if (f % 100 == 0) {
                CAPTURE(f);
                REQUIRE(a->hash() == b->hash());
            }
        }
        decisions = a->state().counters.decisions;
        CHECK(decisions == b->state().counters.decisions);
        CHECK(decisions > 500);
        // The reworded history is what b's agents remember.
        int places = 0;
        for (const sim::HistoryEvent& e : b->state().history[0].ordered())
            if (e.source == sim::MemorySource::Place) {
                CHECK(e.text.rfind("<0:", 0) == 0);
                ++places;
            }
        CHECK(places > 0);
    }
}

} // TEST_SUITE

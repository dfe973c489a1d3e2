// sim/minds_system: the decision pipeline with a scripted brain (a test double that answers
// from rules the tests state), so the pipeline is checked apart from the rule brain.
#include <doctest/doctest.h>

#include <cmath>
#include <functional>
#include <map>
#include <set>

#include "sim/minds/rule_brain.h"
#include "tests/support.h"

using namespace crowd;
using namespace crowd::sim;

namespace {

// Answers dialogs with one line per member and shares every fact the first member knows;
// movement answers come from a function the test sets. Can hold answers back (async).
class ScriptedBrain final : public Brain {
public:
    std::function<MovementResult(const MovementRequest&)> move = [](const MovementRequest& r) {
        MovementResult m;
        m.steering = r.steering;
        m.summary = "keep going";
        return m;
    };
    bool failMovement = false;
    bool holdBack = false; // answer only when release() is called
    int dialogs = 0, movements = 0;
    std::vector<MovementRequest> seen;
    std::vector<DialogRequest> seenDialogs;

    const char* name() const override { return "scripted"; }
    void submitDialog(uint64_t id, const Scenario&, const DialogRequest& r) override {
        ++dialogs;
        seenDialogs.push_back(r);
        Answer a;
        a.request = id;
        a.ok = true;
        a.dialog.talk = true;
        for (const MindProfile& m : r.members) a.dialog.lines.push_back({m.agent, "Hello from " + m.name});
        a.dialog.lines.push_back({12345, "a line from someone not in the group"});
        a.dialog.factsShared = r.members[0].knownFacts;
        queue(std::move(a));
    }
    void submitMovement(uint64_t id, const Scenario&, const MovementRequest& r) override {
        ++movements;
        seen.push_back(r);
        Answer a;
        a.request = id;
        a.ok = !failMovement;
        if (failMovement) a.error = "scripted failure";
        else a.movement = move(r);
        queue(std::move(a));
    }
    void poll(std::vector<Answer>& out) override {
        if (holdBack) return;
        for (Answer& a : mReady) out.push_back(std::move(a));
        mReady.clear();
    }
    void release() { holdBack = false; }

private:
    void queue(Answer a) { mReady.push_back(std::move(a)); }
    std::vector<Answer> mReady;
};

const char* kRoom = R"({
  "version": 1, "name": "room",
  "environment": {
    "description": "A small gallery.",
    "bounds": {"min": [0, 0], "max": [20, 10]},
    "locations": [{"name": "desk", "position": [2, 5]}, {"name": "window", "position": [18, 5]}],
    "objects": [{"name": "The Starry Night", "kind": "painting", "position": [10, 9.5], "state": "hanging on the north wall"}]
  },
  "parameters": {"decision_interval": 10},
  "facts": [{"id": "secret", "text": "The window is the best view.", "location": "window", "known_by": [1]}],
  "agents": [
    {"id": 1, "name": "Ann", "position": [5, 5], "friends": [2]},
    {"id": 2, "name": "Ben", "position": [6, 5]},
    {"id": 3, "name": "Cat", "position": [15, 2]}
  ],
  "events": [
    {"frame": 15, "kind": "environment", "text": "A small gallery; an alarm is ringing."},
    {"frame": 15, "kind": "announcement", "text": "Please stay calm.", "position": [5, 5], "radius": 3},
    {"frame": 15, "kind": "object_state", "object": "The Starry Night", "state": "fallen on the floor and cracked", "elevation": 0, "tilt": 90}
  ]
})";

struct Rig {
    std::unique_ptr<World> w;
    ScriptedBrain* brain;
    explicit Rig(Schedule schedule = Schedule::Lockstep) {
        std::string error;
        WorldOptions o;
        o.schedule = schedule;
        w = World::create(test::inlineScene(kRoom), &error, o);
        REQUIRE(w);
        auto b = std::make_unique<ScriptedBrain>();
        brain = b.get();
        w->setBrain(std::move(b));
    }
    void run(int frames) {
        for (int f = 0; f < frames; ++f) w->step();
    }
};

} // namespace

TEST_SUITE("minds_system") {

TEST_CASE("a decision tick groups near agents, records the dialog and passes facts on") {
    Rig r;
    r.run(11); // tick at frame 10
    const SimState& s = r.w->state();
    CHECK(r.brain->dialogs == 1);    // Ann and Ben are 1 m apart; Cat is alone
    CHECK(r.brain->movements == 3);  // everyone decides
    // Both members remember the dialog; the line by a non-member was dropped.
    for (int a : {0, 1}) {
        REQUIRE(s.lastDialog[a].size() == 2);
        CHECK(s.lastDialogFrame[a] == 10);
        bool sawDialog = false;
        for (const auto& e : s.history[a].ordered())
            if (e.kind == EventKind::Dialog) sawDialog = e.text.find("Hello from Ben") != std::string::npos;
        CHECK(sawDialog);
    }
    CHECK(s.lastDialog[2].empty());
    // Ben learnt the secret from Ann, with provenance; Cat did not.
    CHECK(s.knows[1] == std::vector<int>{0});
    CHECK(s.knows[2].empty());
    REQUIRE(s.factLog.size() == 1);
    CHECK(s.factLog[0].from == 0);
    CHECK(s.factLog[0].to == 1);
    CHECK(s.factLog[0].frame == 10);
    // Movement requests carried the dialog and the perception.
    for (const MovementRequest& m : r.brain->seen) {
        CHECK(m.frame == 10);
        CHECK(!m.perception.empty());
        CHECK(m.dialog.size() == (m.self.agent == 2 ? 0u : 2u));
    }
    std::vector<WorldEvent> log;
    r.w->drainLog(log);
    int dialogs = 0, decisions = 0;
    for (const WorldEvent& e : log) {
        dialogs += std::holds_alternative<DialogEvent>(e);
        decisions += std::holds_alternative<DecisionEvent>(e);
    }
    CHECK(dialogs == 1);
    CHECK(decisions == 3);
}

TEST_CASE("movement answers set goal, steering, cohesion and state; bad values are filtered") {
    Rig r;
    r.brain->move = [](const MovementRequest& q) {
        MovementResult m;
        m.goal = 1; // the window
        m.steering = q.steering;
        m.steering.cohesion = 9.0f;          // above the limit: clamped to 5
        m.cohesion = {q.self.agent, 1, 1, 77}; // self, a duplicate and a bad index dropped
        m.state = "curious";
        m.summary = "I go to the window.";
        m.vision = "A quiet gallery.";
        return m;
    };
    r.run(11);
    const SimState& s = r.w->state();
    CHECK(s.goal[0] == 1);
    CHECK(s.steer[0].cohesion == 5.0f);
    CHECK(s.cohesion[0] == std::vector<int>{1});
    CHECK(s.cohesion[1].empty());
    CHECK(s.mindState[2] == "curious");
    CHECK(s.lastSummary[2] == "I go to the window.");
    CHECK(s.counters.decisions == 3);
    r.run(800); // 13 m at 1.3 m/s
    // All three now walk to one 1 m spot with maximal cohesion toward Ben, so they end in a
    // tight knot around it rather than inside it: all of them get close.
    const SimState& e = r.w->state();
    for (int a = 0; a < 3; ++a) {
        INFO("agent " << a << " at " << e.pos[a].x << ", " << e.pos[a].y << " speed " << std::hypot(e.vel[a].x, e.vel[a].y) << " arrived " << int(e.arrived[a]) << " waiting " << int(e.waiting[a]));
        CHECK(std::hypot(e.pos[a].x - 18.0f, e.pos[a].y - 5.0f) < 2.0f);
    }
}

TEST_CASE("failed answers keep the previous parameters and are counted") {
    Rig r;
    r.brain->failMovement = true;
    const SteeringParams before = r.w->state().steer[0];
    r.run(11);
    CHECK(r.w->state().counters.mindFailures == 3);
    CHECK(r.w->state().steer[0].cohesion == before.cohesion);
    CHECK(r.w->state().goal[0] == -1);
}

TEST_CASE("scheduled events change the world and reach those who see or hear them") {
    Rig r;
    r.run(16);
    const SimState& s = r.w->state();
    CHECK(s.environmentText == "A small gallery; an alarm is ringing.");
    CHECK(s.objects[0].state == "fallen on the floor and cracked");
    CHECK(s.objects[0].elevation == 0.0f);
    CHECK(s.objects[0].tilt == 90.0f); // lying face up: a pose change, not only text
    auto heard = [&](int a, const char* what) {
        for (const auto& e : s.history[a].ordered())
            if (e.text.find(what) != std::string::npos) return true;
        return false;
    };
    CHECK(heard(0, "Please stay calm."));  // within 3 m of the announcement
    CHECK(heard(1, "Please stay calm."));
    CHECK_FALSE(heard(2, "Please stay calm."));
    // Everyone notices the changed surroundings; the environment text and the announcement
    // of the frame the painting fell are linked to its change, though the file lists them first.
    for (int a = 0; a < 3; ++a) {
        int around = 0;
        for (const auto& e : s.history[a].ordered()) {
            if (e.source == MemorySource::Surroundings) {
                ++around;
                CHECK(e.quote == "A small gallery; an alarm is ringing.");
            }
            if (e.source == MemorySource::Surroundings || e.source == MemorySource::Announcement) {
                CHECK(e.object == 0);
                CHECK(e.objectState == "fallen on the floor and cracked");
            }
        }
        CHECK(around == 1);
    }
    // The painting at (10, 9.5): whoever faces it sees it fall. Nobody moves or faces +y here,
    // so the check is on the painting's state in the next perception text instead.
    r.run(5); // tick at frame 20
    bool inPerception = false;
    for (const MovementRequest& m : r.brain->seen)
        if (m.frame == 20 && m.perception.find("fallen on the floor and cracked") != std::string::npos) inPerception = true;
    CHECK(inPerception);
}

TEST_CASE("a place that closes is known to everyone, and rule-brain agents bound for it go elsewhere") {
    const char* scene = R"({
      "version": 1, "name": "closing",
      "environment": {
        "description": "A hall.", "bounds": {"min": [0, 0], "max": [30, 10]},
        "locations": [{"name": "desk", "position": [2, 5]}, {"name": "shop", "position": [28, 5]},
                      {"name": "cafe", "position": [15, 8]}]
      },
      "parameters": {"decision_interval": 10},
      "agents": [
        {"id": 1, "name": "Ann", "position": [5, 5], "goal": "shop", "mbti": "ISTJ"},
        {"id": 2, "name": "Ben", "position": [6, 2], "goal": "shop", "mbti": "ENFP"}
      ],
      "events": [{"frame": 25, "kind": "location", "location": "shop", "open": false}]
    })";
    auto sc = test::inlineScene(scene);
    auto w = test::world(sc);
    w->setBrain(std::make_unique<RuleBrain>(1));
    for (int f = 0; f < 45; ++f) w->step();
    const SimState& s = w->state();
    const int shop = sc->findLocation("shop");
    for (int a = 0; a < 2; ++a) {
        int told = 0;
        for (const auto& e : s.history[a].ordered())
            if (e.source == MemorySource::Access) {
                ++told;
                CHECK(e.location == shop);
                CHECK_FALSE(e.open);
            }
        CHECK(told == 1);
        CHECK(s.goal[a] != shop);
        CHECK(s.goal[a] >= 0);
    }
}

TEST_CASE("realtime: decisions apply at the first frame after they arrive, lockstep at once") {
    Rig rt(Schedule::Realtime);
    rt.brain->holdBack = true;
    rt.brain->move = [](const MovementRequest& q) {
        MovementResult m;
        m.goal = 1;
        m.steering = q.steering;
        return m;
    };
    rt.run(11);
    CHECK(rt.w->pendingDecisions() > 0);
    CHECK(rt.w->state().goal[0] == -1);
    rt.brain->release();
    rt.run(1); // frame 11 applies the dialog, which asks for the members' movements
    rt.run(1); // frame 12 applies those
    CHECK(rt.w->pendingDecisions() == 0);
    CHECK(rt.w->state().goal[0] == 1);
    // The log records when each decision was asked for and when it took effect.
    std::vector<WorldEvent> log;
    rt.w->drainLog(log);
    bool late = false;
    for (const WorldEvent& e : log)
        if (const auto* d = std::get_if<DecisionEvent>(&e)) {
            late |= d->issuedFrame == 11 && d->frame == 12;
            // and events.jsonl says so
            if (d->issuedFrame == 11) {
                const std::string line = eventJsonLine(e);
                CHECK(line.find("\"issued_frame\":11") != std::string::npos);
                CHECK(line.find("\"applied_frame\":12") != std::string::npos);
            }
        }
    CHECK(late);
}

TEST_CASE("staggered ticks: each agent decides every k frames at its own phase") {
    // Twelve agents 4 m apart: no dialog groups, so every decision is an agent's own tick.
    std::string agents;
    for (int i = 0; i < 12; ++i)
        agents += std::string(i ? "," : "") + R"({"id": )" + std::to_string(i + 1) + R"(, "position": [)" +
                  std::to_string(2 + 4 * i) + ", 5]}";
    const std::string scene = R"({"version": 1, "name": "row",
      "environment": {"bounds": {"min": [0, 0], "max": [50, 10]}, "locations": [{"name": "end", "position": [48, 5]}]},
      "parameters": {"decision_interval": 10, "decision_stagger": true},
      "agents": [)" + agents + "]}";
    std::string error;
    auto w = World::create(test::inlineScene(scene), &error);
    REQUIRE(w);
    auto b = std::make_unique<ScriptedBrain>();
    ScriptedBrain* brain = b.get();
    w->setBrain(std::move(b));
    std::map<int, std::vector<int64_t>> frames; // agent -> frames it was asked at
    size_t seen = 0;
    for (int f = 0; f < 100; ++f) {
        w->step();
        for (; seen < brain->seen.size(); ++seen)
            frames[brain->seen[seen].self.agent].push_back(brain->seen[seen].frame);
    }
    std::set<int> phases;
    REQUIRE(frames.size() == 12);
    for (auto& [agent, fs] : frames) {
        const int phase = w->decisionPhase(agent);
        CHECK(phase >= 0);
        CHECK(phase < 10);
        phases.insert(phase);
        // Every tick of its phase in frames 1..99, and nothing else.
        CHECK(fs.size() == size_t(phase == 0 ? 9 : 10));
        for (size_t k = 0; k < fs.size(); ++k) {
            CHECK((fs[k] - phase) % 10 == 0);
            if (k) CHECK(fs[k] - fs[k - 1] == 10);
        }
    }
    MESSAGE("distinct phases among 12 agents: " << phases.size());
    CHECK(phases.size() >= 5); // spread, not all at once
}

TEST_CASE("staggered ticks: a group meets at most once per k frames") {
    // Four static agents in a huddle, each with its own phase.
    const std::string scene = R"({"version": 1, "name": "huddle",
      "environment": {"bounds": {"min": [0, 0], "max": [10, 10]}},
      "parameters": {"decision_interval": 10, "decision_stagger": true},
      "agents": [{"id": 1, "position": [5, 5], "mobile": false}, {"id": 2, "position": [5.8, 5], "mobile": false},
                 {"id": 3, "position": [5, 5.8], "mobile": false}, {"id": 4, "position": [5.8, 5.8], "mobile": false}]})";
    std::string error;
    auto w = World::create(test::inlineScene(scene), &error);
    REQUIRE(w);
    auto b = std::make_unique<ScriptedBrain>();
    ScriptedBrain* brain = b.get();
    w->setBrain(std::move(b));
    for (int f = 0; f < 100; ++f) w->step();
    std::set<int> phases;
    for (int i = 0; i < 4; ++i) phases.insert(w->decisionPhase(i));
    REQUIRE(phases.size() > 1); // otherwise this shows nothing
    // Meetings 10 frames apart at least; everyone in each; each agent decides after each
    // meeting and at its own ticks that fall between meetings: at most twice per k frames.
    REQUIRE(brain->seenDialogs.size() >= 8);
    for (size_t k = 1; k < brain->seenDialogs.size(); ++k)
        CHECK(brain->seenDialogs[k].frame - brain->seenDialogs[k - 1].frame >= 10);
    for (const DialogRequest& r : brain->seenDialogs) CHECK(r.members.size() == 4);
    std::map<int, int> decided;
    for (const MovementRequest& r : brain->seen) ++decided[r.self.agent];
    for (auto& [agent, n] : decided) {
        CHECK(n >= 9);
        CHECK(n <= 20);
    }
}

TEST_CASE("an agent whose decision is still pending sits the next tick out") {
    Rig rt(Schedule::Realtime);
    rt.brain->holdBack = true;
    rt.run(35); // ticks at 10, 20, 30 while nothing is answered
    // Ann and Ben talk (one dialog request), Cat decides alone: two requests, no repeats.
    CHECK(rt.brain->dialogs == 1);
    CHECK(rt.brain->movements == 1);
    CHECK(rt.w->pendingDecisions() == 2);
    rt.brain->release();
    rt.run(2);
    CHECK(rt.w->pendingDecisions() == 0);
    CHECK(rt.brain->movements == 3);
}

TEST_CASE("decisions are deterministic: same scene, same brain, same hash") {
    Rig a, b;
    for (int f = 0; f < 200; ++f) {
        a.w->step();
        b.w->step();
        REQUIRE(a.w->hash() == b.w->hash());
    }
}

} // TEST_SUITE

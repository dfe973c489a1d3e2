// sim/runner and sim/snapshot: the sim thread, commands and immutable snapshots. These tests
// also run under ThreadSanitizer (the tsan preset): simulation, command posters and snapshot
// readers at once.
#include <doctest/doctest.h>

#include <atomic>
#include <thread>

#include "tests/support.h"
#include "sim/minds/rule_brain.h"
#include "sim/world/runner.h"

using namespace crowd;
using namespace crowd::sim;

namespace {

std::unique_ptr<SimRunner> clubFair(bool playing, double speed) {
    RunnerOptions o;
    o.brain = [](const Scenario&, uint64_t seed) { return std::make_unique<RuleBrain>(seed); };
    o.brainName = "rule";
    o.playing = playing;
    o.speed = speed;
    std::string error;
    auto r = SimRunner::start(test::scene("club_fair.json"), o, &error);
    INFO(error);
    REQUIRE(r);
    return r;
}

// A mind that holds its answers until the test opens the gate (a slow language model): it
// answers like the rule brain, later.
class GatedBrain final : public Brain {
public:
    GatedBrain(uint64_t seed, std::shared_ptr<std::atomic<bool>> open) : mRule(seed), mOpen(std::move(open)) {}
    const char* name() const override { return "gated"; }
    void submitDialog(uint64_t id, const Scenario& sc, const DialogRequest& r) override { mRule.submitDialog(id, sc, r); }
    void submitMovement(uint64_t id, const Scenario& sc, const MovementRequest& r) override { mRule.submitMovement(id, sc, r); }
    void poll(std::vector<Answer>& out) override {
        if (mOpen->load()) mRule.poll(out);
    }

private:
    RuleBrain mRule;
    std::shared_ptr<std::atomic<bool>> mOpen;
};

} // namespace

TEST_SUITE("runner") {

TEST_CASE("a mind that fails to start is named, and the run keeps the one it had") {
    auto r = clubFair(false, 0);
    r->setBrain("broken", [](const Scenario&, uint64_t) -> std::unique_ptr<Brain> { return nullptr; });
    auto s = r->waitFor([](const Snapshot& x) { return !x.status.lastError.empty(); }, 30);
    CHECK(s->status.lastError.find("the broken mind failed to start; the run keeps the rule mind") != std::string::npos);
    CHECK(s->status.brain == "rule");
    r->reset();
    s = r->waitFor([&](const Snapshot& x) { return x.status.generation > s->status.generation; }, 30);
    CHECK(s->status.brain == "rule");
    CHECK(s->status.lastError.empty());
}

TEST_CASE("lockstep never freezes: while a tick waits, snapshots go on, pause acts at once, edits queue, reset cancels") {
    auto open = std::make_shared<std::atomic<bool>>(false);
    RunnerOptions o;
    o.brain = [open](const Scenario&, uint64_t seed) { return std::make_unique<GatedBrain>(seed, open); };
    o.brainName = "gated";
    o.playing = true;
    o.speed = 0;
    std::string error;
    auto r = SimRunner::start(test::scene("club_fair.json"), o, &error);
    REQUIRE(r);
    // The first tick (frame 100) waits; the runner says so in its snapshots.
    auto s = r->waitFor([](const Snapshot& s) { return s.status.waitingAnswers > 0; }, 60);
    REQUIRE(s->status.waitingAnswers > 0);
    CHECK(s->frame == 100);
    s = r->waitFor([&](const Snapshot& x) { return x.status.waitingSeconds > s->status.waitingSeconds; }, 30);
    CHECK(s->frame == 100);
    // An edit waits behind the tick; a pause does not.
    int edited = 0;
    r->post({"edit", [&edited](World&) { ++edited; }});
    r->pause();
    s = r->waitFor([](const Snapshot& x) { return !x.status.playing; }, 30);
    CHECK_FALSE(s->status.playing);
    s = r->waitFor([](const Snapshot& x) { return x.status.heldCommands == 1; }, 30);
    CHECK(s->status.heldCommands == 1);
    CHECK(edited == 0);
    // Answers in, play again: the tick completes, then the edit runs.
    open->store(true);
    r->play();
    s = r->waitFor([](const Snapshot& x) { return x.frame > 100 && x.status.heldCommands == 0; }, 60);
    CHECK(s->frame > 100);
    CHECK(s->status.waitingAnswers == 0);
    s = r->waitFor([](const Snapshot& x) { return x.status.commandsApplied >= 4; }, 30);
    CHECK(edited == 1);
    // A reset in the middle of a wait replaces the world at once.
    open->store(false);
    s = r->waitFor([](const Snapshot& x) { return x.status.waitingAnswers > 0; }, 60);
    REQUIRE(s->status.waitingAnswers > 0);
    CHECK(s->frame % 100 == 0);
    const uint64_t generation = s->status.generation;
    r->pause();
    r->reset();
    s = r->waitFor([&](const Snapshot& x) { return x.status.generation > generation; }, 30);
    CHECK(s->status.generation > generation);
    CHECK(s->frame == 0);
    CHECK(s->status.waitingAnswers == 0);
}

TEST_CASE("paused, it steps exactly as told and publishes every frame") {
    auto r = clubFair(false, 1.0);
    auto s0 = r->snapshot();
    REQUIRE(s0);
    CHECK(s0->frame == 0);
    CHECK(s0->agentCount() == 50);
    r->stepFrames(7);
    auto s = r->waitFor([](const Snapshot& s) { return s.frame == 7; }, 30);
    CHECK(s->frame == 7);
    // Nothing more happens while paused.
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    CHECK(r->snapshot()->frame == 7);
    r->stepToNextTick();
    s = r->waitFor([](const Snapshot& s) { return s.frame == 101; }, 30);
    CHECK(s->frame == 101);
    CHECK(s->counters.decisions > 0); // the tick at frame 100 ran
    CHECK(s->nextDecisionFrame == 200);
    CHECK(s->log->size() > 0);
}

TEST_CASE("the runner computes what a World stepped by hand computes") {
    auto r = clubFair(false, 0);
    r->stepFrames(300);
    auto s = r->waitFor([](const Snapshot& s) { return s.frame == 300; }, 60);
    REQUIRE(s->frame == 300);
    auto w = test::world(test::scene("club_fair.json"));
    w->setBrain(std::make_unique<RuleBrain>(w->scenario().params.seed));
    for (int f = 0; f < 300; ++f) w->step();
    CHECK(s->hash == w->hash());
    // The mind copies shown are the world's.
    for (size_t i = 0; i < s->agentCount(); ++i) {
        CHECK(s->minds[i]->state == w->state().mindState[i]);
        CHECK(int(s->minds[i]->history.size()) == w->state().history[i].size());
    }
}

TEST_CASE("commands take effect at the next frame; snapshots share unchanged minds") {
    auto r = clubFair(false, 0);
    r->stepFrames(1);
    auto a = r->waitFor([](const Snapshot& s) { return s.frame == 1; }, 30);
    const int agent = 25;
    SteeringParams p = a->steer[agent];
    p.maxSpeed = 0.5f;
    p.cohesion = 2.0f;
    r->post({"edit", [=](World& w) {
                 w.setSteering(agent, p);
                 w.setCohesion(agent, {agent + 1});
                 w.setMindState(agent, "curious");
             }});
    r->stepFrames(1);
    auto b = r->waitFor([](const Snapshot& s) { return s.frame == 2; }, 30);
    CHECK(b->steer[agent].maxSpeed == doctest::Approx(0.5f));
    CHECK(b->steer[agent].cohesion == doctest::Approx(2.0f));
    CHECK(b->cohesion[agent] == std::vector<int>{agent + 1});
    CHECK(b->minds[agent]->state == "curious");
    CHECK(b->minds[agent] != a->minds[agent]);
    CHECK(b->minds[agent + 5] == a->minds[agent + 5]); // untouched: the same copy
    // The old snapshot is immutable: it still shows the old values.
    CHECK(a->minds[agent]->state.empty());
}

TEST_CASE("reset rebuilds the world with a new seed and bumps the generation") {
    auto r = clubFair(false, 0);
    r->stepFrames(50);
    auto a = r->waitFor([](const Snapshot& s) { return s.frame == 50; }, 30);
    r->reset(99);
    auto b = r->waitFor([&](const Snapshot& s) { return s.status.generation != a->status.generation; }, 30);
    CHECK(b->frame == 0);
    CHECK(b->status.seed == 99);
    CHECK(b->status.generation == a->status.generation + 1);
}

TEST_CASE("playing, reading and posting from other threads at once") {
    auto r = clubFair(true, 0); // as fast as possible
    std::atomic<bool> done{false};
    std::atomic<int> reads{0}, bad{0};
    std::thread reader([&] {
        int64_t last = -1;
        while (!done) {
            auto s = r->snapshot();
            bad += s->frame < last;
            last = s->frame;
            bad += s->pos.size() != s->minds.size();
            for (size_t i = 0; i < s->minds.size(); ++i) bad += s->minds[i]->history.size() > 50;
            const size_t lines = s->log->size();
            if (lines) bad += eventJsonLine(s->log->at(lines - 1)).empty();
            ++reads;
        }
    });
    std::thread poster([&] {
        for (int k = 0; k < 200 && !done; ++k) {
            r->post({"nudge", [k](World& w) {
                         SteeringParams p = w.state().steer[20 + k % 30]; // visitors: indices 20..49
                         p.maxSpeed = 1.0f + 0.001f * float(k);
                         w.setSteering(20 + k % 30, p);
                     }});
            std::this_thread::sleep_for(std::chrono::milliseconds(1));
        }
    });
    auto s = r->waitFor([](const Snapshot& s) { return s.frame >= 600; }, 120);
    done = true;
    reader.join();
    poster.join();
    CHECK(s->frame >= 600);
    CHECK(reads > 0);
    CHECK(bad == 0);
    r->pause();
    r.reset(); // joins the sim thread
}

} // TEST_SUITE

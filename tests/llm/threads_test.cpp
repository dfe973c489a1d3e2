// The app's threads together (DESIGN §8): the sim thread stepping a world whose mind is the
// LLM brain (its libcurl worker talking to the local test server, 20% faulty replies), a
// reader taking snapshots (minds, log, the brain's status) and a poster sending edits, all
// at once. Also built into the ThreadSanitizer binary (the tsan preset).
#include <doctest/doctest.h>

#include <atomic>
#include <thread>

#include <nlohmann/json.hpp>

#include "llm/llm_brain.h"
#include "sim/world/runner.h"
#include "tests/llm/llm_test_support.h"

using namespace crowd;
using namespace crowd::sim;

TEST_SUITE("llm_threads") {

TEST_CASE("sim thread, LLM worker, snapshot reader and command poster at once") {
    for (Schedule schedule : {Schedule::Realtime, Schedule::Lockstep}) {
        CAPTURE(int(schedule));
        test::FakeLlmOptions fo;
        fo.latencyMs = 20;
        fo.faultRate = 0.2;
        fo.faults = {test::Fault::MalformedJson, test::Fault::WrongNames, test::Fault::ServerError, test::Fault::Drop};
        test::FakeLlmServer server(fo);
        const llm::LlmConfig cfg = test::testConfig(server);
        RunnerOptions o;
        o.world.schedule = schedule;
        o.brain = [cfg](const Scenario&, uint64_t) -> std::unique_ptr<Brain> {
            std::string error;
            auto b = llm::LlmBrain::create(cfg, "", &error);
            INFO(error);
            return b;
        };
        o.brainName = "llm";
        o.playing = true;
        o.speed = 0; // as fast as possible
        std::string error;
        auto r = SimRunner::start(test::inlineScene(test::kLlmRoom), o, &error);
        REQUIRE(r);
        std::atomic<bool> done{false};
        std::atomic<int> bad{0}, statuses{0};
        std::thread reader([&] {
            while (!done) {
                auto s = r->snapshot();
                bad += s->pos.size() != s->minds.size();
                for (const auto& m : s->minds) bad += m->history.size() > 50;
                if (s->brainStatus) {
                    // Typed and bounded; its exchanges shared, not rebuilt.
                    bad += s->brainStatus->recent.size() > sim::MindStatus::kMaxRecent;
                    bad += s->brainStatus->requests < s->brainStatus->answered;
                    for (const auto& x : s->brainStatus->recent) bad += !x || x->prompt.size() > sim::MindExchange::kMaxText;
                    ++statuses;
                }
            }
        });
        std::thread poster([&] {
            for (int k = 0; k < 100 && !done; ++k) {
                r->post({"nudge", [k](World& w) {
                             SteeringParams p = w.state().steer[k % 3];
                             p.maxSpeed = 1.0f + 0.01f * float(k % 10);
                             w.setSteering(k % 3, p);
                         }});
                std::this_thread::sleep_for(std::chrono::milliseconds(2));
            }
        });
        auto s = r->waitFor([](const Snapshot& s) { return s.frame >= 120 && s.counters.decisions >= 6; }, 60);
        done = true;
        reader.join();
        poster.join();
        CHECK(s->frame >= 120);
        CHECK(s->counters.decisions >= 6);
        CHECK(bad == 0);
        CHECK(statuses > 0);
        CHECK(server.requests() > 0);
        r.reset(); // quits with requests possibly in flight: they are cancelled, nothing hangs
    }
}

} // TEST_SUITE

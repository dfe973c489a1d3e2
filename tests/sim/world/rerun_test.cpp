// sim/world/intervention and sim/world/rerun: every command that changes a run is typed data
// with its frame; applied again at those frames, a lockstep run driven by hand (edits,
// injected events, steering, cohesion, state and goal set by hand, a brain switch, a reset)
// is simulated again bit for bit, after a round trip through interventions.jsonl's lines.
#include <doctest/doctest.h>

#include <map>
#include <mutex>

#include "sim/minds/rule_brain.h"
#include "sim/world/rerun.h"
#include "sim/world/runner.h"
#include "tests/support.h"

using namespace crowd;
using namespace crowd::sim;

namespace {

/// What a recorder sees: each world's frames as (generation, frame, hash), and the
/// interventions as interventions.jsonl lines, the scenario versions by file name.
class Capture final : public RunRecorder {
public:
    void worldBuilt(const World& w) override {
        std::lock_guard<std::mutex> lock(mMutex);
        ++mGeneration;
        frames.push_back({mGeneration, w.state().frame, w.hash()});
    }
    void intervened(int64_t frame, const Intervention& i, const Scenario& current) override {
        std::lock_guard<std::mutex> lock(mMutex);
        std::string file;
        if (i.scenario) {
            file = "scenario-" + std::to_string(scenarios.size() + 1) + ".json";
            scenarios[file] = i.scenario;
        }
        lines.push_back(interventionJsonLine(frame, i, current, file));
        kinds.push_back(i.kind);
    }
    void frameDone(const World& w) override {
        std::lock_guard<std::mutex> lock(mMutex);
        frames.push_back({mGeneration, w.state().frame, w.hash()});
    }
    void logged(const std::vector<WorldEvent>&) override {}

    struct Frame {
        int generation;
        int64_t frame;
        uint64_t hash;
        bool operator==(const Frame& o) const { return generation == o.generation && frame == o.frame && hash == o.hash; }
    };
    std::vector<Frame> frames;
    std::vector<std::string> lines;
    std::vector<Intervention::Kind> kinds;
    std::map<std::string, std::shared_ptr<const Scenario>> scenarios;

private:
    std::mutex mMutex;
    int mGeneration = 0;
};

std::unique_ptr<Brain> ruleOrNone(const std::string& name, const Scenario&, uint64_t seed) {
    if (name == "rule") return std::make_unique<RuleBrain>(seed);
    return nullptr;
}

} // namespace

TEST_SUITE("runner") {

TEST_CASE("a lockstep run driven by hand is simulated again bit for bit from its interventions") {
    auto sc = test::scene("museum.json");
    auto capture = std::make_shared<Capture>();
    RunnerOptions o;
    o.brain = [](const Scenario& s, uint64_t seed) { return ruleOrNone("rule", s, seed); };
    o.brainName = "rule";
    o.recorder = capture;
    std::string error;
    auto r = SimRunner::start(sc, o, &error);
    REQUIRE_MESSAGE(r, error);
    auto runTo = [&](int64_t frame) {
        r->stepFrames(int(frame - r->snapshot()->frame));
        auto s = r->waitFor([&](const Snapshot& x) { return x.frame == frame && x.status.heldCommands == 0; }, 120);
        REQUIRE(s->frame == frame);
    };
    auto agent = [&](int id) {
        for (size_t i = 0; i < sc->agents.size(); ++i)
            if (sc->agents[i].id == id) return int(i);
        return -1;
    };
    runTo(150);
    {
        Intervention i;
        i.kind = Intervention::Kind::Steering;
        i.agent = agent(3);
        i.steering.maxSpeed = 0.6f;
        i.steering.cohesion = 1.5f;
        r->intervene(i);
        Intervention c;
        c.kind = Intervention::Kind::Cohesion;
        c.agent = agent(3);
        c.cohesion = {agent(4), agent(5)};
        r->intervene(c);
        Intervention m;
        m.kind = Intervention::Kind::MindState;
        m.agent = agent(6);
        m.text = "Tired after a long walk";
        r->intervene(m);
        Intervention g;
        g.kind = Intervention::Kind::Goal;
        g.agent = agent(7);
        g.goal = sc->findLocation("The Night Watch");
        r->intervene(g);
    }
    runTo(320);
    {
        ScheduledEvent e;
        e.type = EventType::Announcement;
        e.text = "The east gallery closes in five minutes.";
        e.position = {30, 20};
        e.radius = 15;
        r->inject(e);
        auto edited = std::make_shared<Scenario>(*sc);
        edited->locations[size_t(sc->findLocation("Water Lilies"))].position.x -= 1.5f;
        r->edit(edited, "moved Water Lilies");
    }
    runTo(900);
    r->setBrain("none", nullptr);
    runTo(1000);
    r->setBrain("rule", o.brain);
    runTo(1100);
    r->reset(77);
    r->waitFor([&](const Snapshot& x) { return x.status.seed == 77; }, 60);
    runTo(400);
    const std::vector<Capture::Frame> recorded = capture->frames;
    const std::vector<std::string> lines = capture->lines;
    r.reset();

    // The record: the kinds above, in order, each once.
    using K = Intervention::Kind;
    CHECK(capture->kinds == std::vector<K>{K::Steering, K::Cohesion, K::MindState, K::Goal, K::Inject, K::Edit,
                                           K::Brain, K::Brain, K::Reset});
    RecordedRun run;
    run.scenario = sc;
    run.brain = "rule";
    run.endFrame = recorded.back().frame;
    std::shared_ptr<const Scenario> current = sc;
    for (const std::string& line : lines) {
        CAPTURE(line);
        int64_t frame = 0;
        Intervention i;
        std::string why;
        REQUIRE_MESSAGE(parseInterventionLine(line, *current, [&](const std::string& f, std::string*) { return capture->scenarios.at(f); },
                                              &frame, &i, &why),
                        why);
        if (i.kind == K::Edit) current = i.scenario;
        run.interventions.push_back({frame, std::move(i)});
    }
    CHECK(run.interventions[0].first == 150);
    CHECK(run.interventions[4].first == 320);
    CHECK(run.interventions[8].second.seed == 77);

    std::vector<Capture::Frame> again;
    int generation = 0;
    RerunSink sink;
    sink.worldBuilt = [&](const World& w) { again.push_back({++generation, w.state().frame, w.hash()}); };
    sink.frameDone = [&](World& w) { again.push_back({generation, w.state().frame, w.hash()}); };
    REQUIRE_MESSAGE(rerun(run, [](const std::string& n, const std::string&, const Scenario& s, uint64_t seed) { return ruleOrNone(n, s, seed); },
                          sink, &error),
                    error);
    REQUIRE(again.size() == recorded.size());
    size_t firstDiff = again.size();
    for (size_t k = 0; k < again.size() && firstDiff == again.size(); ++k)
        if (!(again[k] == recorded[k])) firstDiff = k;
    CHECK_MESSAGE(firstDiff == again.size(), "first difference at generation " << again[firstDiff].generation << " frame "
                                                                            << again[firstDiff].frame);
    CHECK(recorded.size() == 1 + 1100 + 1 + 400); // two worlds: frames 0..1100 and 0..400

    // Continued from frame 250 of its last world ("Continue from here"): the record up to
    // there gives that very world, and a runner that adopts it goes on as the record did.
    const RecordedRun upTo = truncatedRun(run, 250);
    CHECK(upTo.interventions.size() == run.interventions.size()); // all before the reset, none after
    std::unique_ptr<World> kept;
    REQUIRE_MESSAGE(rerun(upTo, [](const std::string& n, const std::string&, const Scenario& s, uint64_t seed) { return ruleOrNone(n, s, seed); },
                          RerunSink{}, &error, &kept),
                    error);
    REQUIRE(kept);
    CHECK(kept->state().frame == 250);
    CHECK(recorded[1 + 1100 + 250].frame == 250);
    CHECK(kept->hash() == recorded[1 + 1100 + 250].hash);
    RunnerOptions again2;
    again2.brainName = "rule";
    auto adopted = SimRunner::adopt(std::move(kept), again2, &error);
    REQUIRE_MESSAGE(adopted, error);
    CHECK(adopted->snapshot()->frame == 250);
    adopted->stepFrames(150);
    auto last = adopted->waitFor([](const Snapshot& x) { return x.frame == 400; }, 120);
    REQUIRE(last->frame == 400);
    CHECK(last->hash == recorded.back().hash);
}

TEST_CASE("an intervention line naming what the scenario lacks is refused with its field") {
    auto sc = test::scene("museum.json");
    auto read = [](const std::string&, std::string* why) -> std::shared_ptr<const Scenario> {
        *why = "no such file";
        return nullptr;
    };
    int64_t frame = 0;
    Intervention i;
    std::string why;
    CHECK_FALSE(parseInterventionLine(R"({"frame": 3, "kind": "state", "agent": 99999, "state": "x"})", *sc, read, &frame, &i, &why));
    CHECK(why.find("agent: no agent with id 99999") != std::string::npos);
    CHECK_FALSE(parseInterventionLine(R"({"frame": 3, "kind": "goal", "agent": 1, "goal": "Mona Lisa"})", *sc, read, &frame, &i, &why));
    CHECK(why.find("goal: no location") != std::string::npos);
    CHECK_FALSE(parseInterventionLine(R"({"frame": 3, "kind": "teleport"})", *sc, read, &frame, &i, &why));
    CHECK(why.find("kind: unknown kind 'teleport'") != std::string::npos);
    CHECK_FALSE(parseInterventionLine(R"({"frame": 3, "kind": "edit", "scenario": "scenario-1.json"})", *sc, read, &frame, &i, &why));
    CHECK(why.find("scenario: no such file") != std::string::npos);
    CHECK_FALSE(parseInterventionLine(R"({"frame": -1, "kind": "reset", "seed": 1})", *sc, read, &frame, &i, &why));
    CHECK(why.find("frame:") != std::string::npos);
    CHECK_FALSE(parseInterventionLine(R"({"frame": 3, "kind": "inject", "event": {"kind": "object_state", "object": "Nope", "state": "x"}})",
                                      *sc, read, &frame, &i, &why));
    CHECK(why.find("event:") != std::string::npos);
    CHECK(parseInterventionLine(R"({"frame": 3, "kind": "inject", "event": {"kind": "location", "location": "entrance", "open": false}})",
                                *sc, read, &frame, &i, &why));
    CHECK(i.event.type == EventType::LocationState);
    CHECK(i.event.location == sc->findLocation("entrance"));
}

} // TEST_SUITE

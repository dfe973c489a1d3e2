// Record against the test server, replay without it: the same state hash at every frame,
// in both schedules (DESIGN §12, §14 "replay").
#include <doctest/doctest.h>

#include <chrono>
#include <filesystem>
#include <thread>
#include <fstream>

#include <sys/wait.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "llm/llm_brain.h"
#include "tests/llm/llm_test_support.h"

#include "tests/shell.h"
using namespace crowd;
namespace fs = std::filesystem;

namespace {

std::vector<uint64_t> record(const std::shared_ptr<const sim::Scenario>& sc, sim::Schedule schedule, const fs::path& dir,
                             int frames, llm::LlmStats* stats) {
    test::FakeLlmOptions opt;
    opt.faultRate = 0.3;
    opt.retryAfterS = 0;
    opt.slowMs = 20;
    opt.timeoutMs = 400;
    opt.latencyMs = schedule == sim::Schedule::Realtime ? 15 : 0; // answers land frames later
    test::FakeLlmServer server(opt);
    llm::LlmConfig c = test::testConfig(server, 16);
    c.totalTimeout = 0.2;
    auto w = test::llmWorld(sc, schedule);
    std::string error;
    auto b = llm::LlmBrain::create(c, dir.string(), &error);
    INFO(error);
    REQUIRE(b);
    llm::LlmBrain* brain = b.get();
    w->setBrain(std::move(b));
    std::vector<uint64_t> hashes;
    for (int f = 0; f < frames; ++f) {
        w->step();
        hashes.push_back(w->hash());
        // Realtime: pace the frames a little, as a live run does, so answers land mid-run.
        if (schedule == sim::Schedule::Realtime) std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    *stats = brain->stats();
    return hashes; // the world and its brain go here, writing what is still in flight
}

void replayAndCompare(const std::shared_ptr<const sim::Scenario>& sc, sim::Schedule schedule, const fs::path& dir,
                      const std::vector<uint64_t>& recorded, const llm::LlmStats& live) {
    auto w = test::llmWorld(sc, schedule);
    std::string error;
    auto b = llm::ReplayBrain::create(dir.string(), std::string(CROWD_SOURCE_DIR) + "/prompts", &error);
    INFO(error);
    REQUIRE(b);
    llm::ReplayBrain* brain = b.get();
    w->setBrain(std::move(b));
    int firstDivergence = -1;
    for (size_t f = 0; f < recorded.size(); ++f) {
        w->step();
        if (w->hash() != recorded[f] && firstDivergence < 0) firstDivergence = int(f + 1);
    }
    INFO("first divergent frame: " << firstDivergence << "; " << brain->firstMismatch());
    CHECK(firstDivergence == -1);
    CHECK(brain->stats().replayMismatches == 0);
    CHECK(brain->stats().replayMissing == 0);
    CHECK(brain->stats().failed == live.failed);
    CHECK(brain->stats().answered == live.answered);
}

} // namespace

TEST_SUITE("llm_replay") {

TEST_CASE("lockstep: a recorded club fair run with faults replays bit for bit without a server") {
    auto sc = test::scene("club_fair.json");
    const fs::path dir = fs::temp_directory_path() / ("crowdsim-replay-lock-" + std::to_string(getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
    llm::LlmStats live;
    const auto hashes = record(sc, sim::Schedule::Lockstep, dir, 800, &live);
    CHECK(live.requests > 100);
    CHECK(live.failed > 0); // the faults are part of what is replayed
    replayAndCompare(sc, sim::Schedule::Lockstep, dir, hashes, live);
    fs::remove_all(dir);
}

TEST_CASE("realtime: answers apply at the recorded frames, so the replay matches at every frame") {
    auto sc = test::scene("club_fair.json");
    const fs::path dir = fs::temp_directory_path() / ("crowdsim-replay-rt-" + std::to_string(getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
    llm::LlmStats live;
    const auto hashes = record(sc, sim::Schedule::Realtime, dir, 800, &live);
    CHECK(live.answered > 0);
    // Some answers took effect frames after they were asked for: the realtime case.
    std::ifstream in(dir / "llm.jsonl");
    std::string line;
    bool late = false;
    std::getline(in, line);
    while (std::getline(in, line)) {
        const auto j = nlohmann::json::parse(line);
        if (!j["applied_frame"].is_null() && j["applied_frame"].get<int64_t>() > j["issued_frame"].get<int64_t>() + 1) late = true;
    }
    CHECK(late);
    replayAndCompare(sc, sim::Schedule::Realtime, dir, hashes, live);
    fs::remove_all(dir);
}

TEST_CASE("a replay that runs past the record answers with counted failures, not a hang") {
    auto sc = test::inlineScene(test::kLlmRoom);
    const fs::path dir = fs::temp_directory_path() / ("crowdsim-replay-short-" + std::to_string(getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
    llm::LlmStats live;
    const auto hashes = record(sc, sim::Schedule::Lockstep, dir, 15, &live);
    auto w = test::llmWorld(sc, sim::Schedule::Lockstep);
    std::string error;
    auto b = llm::ReplayBrain::create(dir.string(), std::string(CROWD_SOURCE_DIR) + "/prompts", &error);
    REQUIRE(b);
    llm::ReplayBrain* brain = b.get();
    w->setBrain(std::move(b));
    for (int f = 0; f < 40; ++f) w->step();
    CHECK(brain->stats().replayMissing > 0);
    CHECK(w->state().counters.mindFailures == brain->stats().failed);
    fs::remove_all(dir);
}

TEST_CASE("a damaged record is refused with file and line") {
    const fs::path dir = fs::temp_directory_path() / ("crowdsim-replay-bad-" + std::to_string(getpid()));
    fs::create_directories(dir);
    std::string error;
    CHECK_FALSE(llm::ReplayBrain::create(dir.string(), std::string(CROWD_SOURCE_DIR) + "/prompts", &error));
    CHECK(error.find("llm.jsonl: cannot read the LLM record") != std::string::npos);
    { std::ofstream(dir / "llm.jsonl") << "{\"format\":\"crowdsim-llm-record\",\"version\":1,\"config\":{}}\n"; }
    CHECK_FALSE(llm::ReplayBrain::create(dir.string(), std::string(CROWD_SOURCE_DIR) + "/prompts", &error));
    CHECK(error.find("llm.jsonl:1: /config") != std::string::npos);
    fs::remove_all(dir);
}

} // TEST_SUITE

namespace {

int runCrowdsim(const std::string& args, std::string& out) {
    test::ShellResult r = test::shell(std::string(CROWDSIM_EXE) + " " + args);
    out = std::move(r.out);
    return r.code;
}

std::string fileText(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

} // namespace

TEST_SUITE("llm_replay") {

TEST_CASE("crowdsim run --brain replay:RUN_DIR reproduces a recorded run's trajectories with no server") {
    for (const char* schedule : {"lockstep", "realtime"}) {
        CAPTURE(schedule);
        const fs::path rec = fs::temp_directory_path() / ("crowdsim-cli-rec-" + std::to_string(getpid()));
        const fs::path rep = fs::temp_directory_path() / ("crowdsim-cli-rep-" + std::to_string(getpid()));
        fs::remove_all(rec), fs::remove_all(rep);
        const std::string scene = std::string(CROWD_SOURCE_DIR) + "/scenarios/museum.json";
        std::string out;
        {
            test::FakeLlmOptions opt;
            opt.faultRate = 0.2;
            opt.latencyMs = 5;
            opt.retryAfterS = 0;
            opt.timeoutMs = 400;
            test::FakeLlmServer server(opt);
            setenv("OPENAI_BASE_URL", server.baseUrl().c_str(), 1);
            const int code = runCrowdsim("run " + scene + " --frames 600 --quiet --brain llm --model fake-model --timeout 0.2 "
                                         "--backoff 0.01 --schedule " + schedule + " --out " + rec.string(), out);
            unsetenv("OPENAI_BASE_URL");
            INFO(out);
            REQUIRE(code == 0);
        } // the server is gone
        const int code = runCrowdsim("run " + scene + " --frames 600 --quiet --brain replay:" + rec.string() + " --schedule " +
                                         schedule + " --out " + rep.string(), out);
        INFO(out);
        REQUIRE(code == 0);
        CHECK(fileText(rec / "trajectories.csv") == fileText(rep / "trajectories.csv"));
        CHECK(fileText(rec / "events.jsonl") == fileText(rep / "events.jsonl"));
        const auto a = nlohmann::json::parse(fileText(rec / "summary.json"));
        const auto b = nlohmann::json::parse(fileText(rep / "summary.json"));
        CHECK(a["state_hash"] == b["state_hash"]);
        CHECK(b["llm"]["replay_mismatches"] == 0);
        CHECK(a["mind_failures"] == b["mind_failures"]);
        fs::remove_all(rec), fs::remove_all(rep);
    }
}

} // TEST_SUITE

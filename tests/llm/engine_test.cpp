// The LLM brain against a real inference engine (tools/llm-engine: llama.cpp through
// node-llama-cpp, the random-weight model of tests/data/models): real tokenization, real
// grammar-constrained decoding, real finish reasons and usage, llama-server's connection
// behaviour. The answers are gibberish; what is tested is that every one is handled.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <unistd.h>

#include <nlohmann/json.hpp>

#include "tests/llm/engine_server.h"
#include "tests/llm/llm_test_support.h"

#include "tests/shell.h"

using namespace crowd;
namespace fs = std::filesystem;
using Json = nlohmann::json;

namespace {

std::string slurp(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

fs::path tempDir(const std::string& name) {
    fs::path d = fs::temp_directory_path() / ("crowdsim-engine-" + name + "-" + std::to_string(getpid()));
    fs::remove_all(d);
    return d;
}

// `crowdsim run` against the engine with `key`; returns the exit code and its output in `out`.
int runAgainst(const test::EngineServer& engine, const std::string& args, std::string& out, const std::string& key = "") {
    const std::string cmd = "env OPENAI_BASE_URL=" + engine.baseUrl() + " OPENAI_API_KEY=" + key + " " + CROWDSIM_EXE + " run " +
                            args + " --quiet --brain llm --model " + test::EngineServer::model();
    test::ShellResult r = test::shell(cmd);
    out = std::move(r.out);
    return r.code;
}

std::vector<Json> exchanges(const fs::path& dir) {
    std::ifstream in(dir / "llm.jsonl");
    std::vector<Json> lines;
    std::string line;
    std::getline(in, line); // header
    while (std::getline(in, line)) lines.push_back(Json::parse(line));
    return lines;
}

const std::string kScenes = std::string(CROWD_SOURCE_DIR) + "/scenarios/";

} // namespace

TEST_SUITE("llm_engine") {

TEST_CASE("the club fair in lockstep against the engine: every exchange recorded once, failures by kind; replay is bit-identical") {
    test::EngineServer engine;
    INFO(engine.error());
    REQUIRE(engine.ok());
    const fs::path out = tempDir("fair"), again = tempDir("fair-replay");
    std::string text;
    const int code = runAgainst(engine, kScenes + "club_fair.json --frames 300 --context 4096 --concurrency 4 --llm-seed 1 --out " +
                                            out.string(), text);
    INFO(text);
    REQUIRE(code == 0);
    const Json summary = Json::parse(slurp(out / "summary.json"));
    const Json& llm = summary["llm"];
    const std::vector<Json> rec = exchanges(out);
    CHECK(llm["requests"].get<size_t>() > 50);
    CHECK(llm["requests"].get<size_t>() == rec.size());
    std::set<int64_t> ids;
    for (const Json& x : rec) ids.insert(x["request"].get<int64_t>());
    CHECK(ids.size() == rec.size());
    CHECK(llm["answered"].get<int64_t>() + llm["failed"].get<int64_t>() == llm["requests"].get<int64_t>());
    int64_t byKind = 0;
    const std::set<std::string> kinds = {"truncated", "malformed_json", "schema", "unknown_name", "empty_content", "http_error"};
    for (auto& [k, n] : llm["failures"].items()) {
        CHECK_MESSAGE(kinds.count(k), k);
        byKind += n.get<int64_t>();
    }
    CHECK(byKind == llm["failed"].get<int64_t>());
    // Constrained decoding gives schema-valid answers; llama.cpp does not bound numbers, so a
    // random model's steering values land out of range and are clamped.
    CHECK(llm["answered"].get<int64_t>() > 0);
    CHECK(llm["clamped"].get<int64_t>() > 0);
    CHECK(llm["prompt_tokens_max"].get<int64_t>() <= 4096);
    CHECK(engine.stats().find("\"requests_after_early_error\":0") != std::string::npos);

    const std::string replay = std::string(CROWDSIM_EXE) + " run " + kScenes + "club_fair.json --frames 300 --quiet --brain replay:" +
                               out.string() + " --out " + again.string();
    const test::ShellResult r = test::shell(replay);
    INFO(r.out);
    REQUIRE(r.code == 0);
    const Json replayed = Json::parse(slurp(again / "summary.json"));
    CHECK(replayed["state_hash"] == summary["state_hash"]);
    CHECK(replayed["llm"]["replay_mismatches"] == 0);
    CHECK(slurp(again / "trajectories.csv") == slurp(out / "trajectories.csv"));
    fs::remove_all(out);
    fs::remove_all(again);
}

TEST_CASE("a token limit too small gives truncated, never malformed_json") {
    test::EngineServer engine;
    REQUIRE(engine.ok());
    const fs::path out = tempDir("trunc");
    std::string text;
    REQUIRE(runAgainst(engine, kScenes + "museum.json --frames 101 --max-tokens 64 --out " + out.string(), text) == 0);
    const Json llm = Json::parse(slurp(out / "summary.json"))["llm"];
    INFO(llm.dump());
    CHECK(llm["failures"].value("truncated", 0) > 0);
    CHECK_FALSE(llm["failures"].contains("malformed_json"));
    fs::remove_all(out);
}

TEST_CASE("a paced realtime run applies each answer within a few frames of its arrival") {
    test::EngineServer engine;
    REQUIRE(engine.ok());
    const fs::path out = tempDir("realtime");
    fs::create_directories(out);
    // Three agents deciding every 10 frames for 20 s of wall time: answers land during the
    // run even when a loaded machine makes each take seconds.
    const fs::path scene = out / "room.json";
    std::ofstream(scene) << test::kLlmRoom;
    std::string text;
    REQUIRE(runAgainst(engine, scene.string() + " --frames 1000 --schedule realtime --speed 1 --out " + (out / "run").string(),
                       text) == 0);
    const Json summary = Json::parse(slurp(out / "run" / "summary.json"));
    const double fps = 50;
    int applied = 0;
    for (const Json& x : exchanges(out / "run")) {
        if (x["applied_frame"].is_null()) continue;
        ++applied;
        const double seconds = x["exchanges"].back().value("seconds", 0.0);
        // Frames run no faster than the wall clock, so the frame an answer lands at is at most
        // its latency in frames after the request, plus the frame it waits for.
        const int64_t lag = x["applied_frame"].get<int64_t>() - x["issued_frame"].get<int64_t>();
        CHECK(lag >= 1);
        CHECK_MESSAGE(double(lag) <= std::ceil(seconds * fps) + 3, x.dump().substr(0, 300));
    }
    CHECK(applied > 0);
    CHECK(summary["speed"] == 1);
    MESSAGE("paced realtime frame time: " << summary["frame_ms"].dump());
    fs::remove_all(out);
}

TEST_CASE("vision against a text-only engine is refused at the probe; a wrong key too") {
    test::EngineServer engine({"--api-key", "sk-engine-right"});
    REQUIRE(engine.ok());
    const fs::path out = tempDir("probe");
    std::string text;
    CHECK(runAgainst(engine, kScenes + "museum.json --frames 10 --llm-vision on --out " + out.string(), text, "sk-engine-right") == 2);
    CHECK(text.find("this model does not take images: --llm-vision off") != std::string::npos);
    // llama-server's /models takes any key; the probe's completion does not.
    CHECK(runAgainst(engine, kScenes + "museum.json --frames 10 --out " + out.string(), text, "sk-engine-wrong") == 2);
    CHECK(text.find("refused the API key for a completion") != std::string::npos);
    CHECK(text.find("sk-engine-wrong") == std::string::npos);
    fs::remove_all(out);
}

TEST_CASE("started while the engine loads (early 503s on a kept-alive connection): the run waits and no request follows an error on its connection") {
    test::EngineServer engine({"--loading-seconds", "2"});
    REQUIRE(engine.ok());
    const fs::path out = tempDir("loading");
    std::string text;
    const int code = runAgainst(engine, kScenes + "museum.json --frames 101 --retries 6 --out " + out.string(), text);
    INFO(text);
    CHECK(code == 0);
    const std::string stats = engine.stats();
    INFO(stats);
    const Json st = Json::parse(stats);
    CHECK(st["early_errors"].get<int>() > 0);
    // What came after an early reply on its connection is only the unread rest of that same
    // request, which the engine parses as garbage (400, as llama-server does); no request of
    // ours ever followed on such a connection.
    CHECK(st["requests_after_early_error"] == st["bad_requests"]);
    CHECK(st["requests"] == st["completions"]); // every chat request the engine read was answered
    fs::remove_all(out);
}

} // TEST_SUITE

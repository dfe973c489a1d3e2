// app/replay: `crowdsim replay RUN_DIR` simulates a recorded run again and says whether its
// trajectories are the recorded ones (exit 0) or from which frame they differ (exit 1).
#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "tests/app/cli.h"

namespace fs = std::filesystem;
using namespace crowd;

TEST_SUITE("app") {

TEST_CASE("replay: a crowdsim run folder is simulated again identically; a changed row is found at its frame") {
    const fs::path dir = test::tempDir("replay-run");
    const fs::path run = dir / "museum";
    test::Result r = test::sh("run " + test::scenario("museum.json") + " --frames 900 --out " + run.string() + " --quiet");
    REQUIRE_MESSAGE(r.code == 0, r.out);
    r = test::sh("replay " + run.string());
    INFO(r.out);
    CHECK(r.code == 0);
    CHECK(r.out.find("replay: trajectories identical (28832 rows, 900 frames") != std::string::npos); // 901 frames x 32 agents
    CHECK(test::readAll(run / "replay" / "trajectories.csv") == test::readAll(run / "trajectories.csv"));
    CHECK(test::readAll(run / "replay" / "events.jsonl") == test::readAll(run / "events.jsonl"));

    // One position changed in the record, at frame 500: the replay finds that frame.
    std::string text = test::readAll(run / "trajectories.csv");
    const size_t at = text.find("\n500,");
    REQUIRE(at != std::string::npos);
    const size_t comma = text.find(',', text.find(',', text.find(',', at + 1) + 1) + 1); // the x column
    text[comma + 1] = text[comma + 1] == '9' ? '8' : '9';
    std::ofstream(run / "trajectories.csv", std::ios::binary) << text;
    r = test::sh("replay " + run.string() + " --out " + (dir / "again").string());
    INFO(r.out);
    CHECK(r.code == 1);
    CHECK(r.out.find("replay: trajectories differ from frame 500") != std::string::npos);

    // Not a run folder: said, with the folder's name.
    r = test::sh("replay " + dir.string());
    CHECK(r.code == 1);
    CHECK(r.out.find("neither run.json nor summary.json: not a run folder") != std::string::npos);
    r = test::sh("replay");
    CHECK(r.code == 2);
    CHECK(r.out.find("missing RUN_DIR") != std::string::npos);
    fs::remove_all(dir);
}

// bench record's figures are measured, not timed here: each is there, and the recorded run
// replayed identically (it exits 1 otherwise).
TEST_CASE("bench record: wall and sim-thread CPU time with and without the run folder, and its replay") {
    const test::Result r = test::sh("bench record --frames 150 --rounds 1 --json");
    INFO(r.out);
    REQUIRE(r.code == 0);
    const nlohmann::json j = nlohmann::json::parse(r.out.substr(r.out.find("{\n")));
    for (const char* key : {"plain_s", "recorded_s", "replay_s", "sim_thread_cpu_plain_s", "sim_thread_cpu_recorded_s"}) {
        INFO(key);
        CHECK(j.at(key).get<double>() > 0);
    }
    CHECK(j["frames"] == 150);
}

} // TEST_SUITE

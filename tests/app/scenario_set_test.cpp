// app/scenario_set: `crowdsim run --set KEY=VALUE` overrides a scenario field by JSON pointer
// or dotted path before the file is validated; the run folder's scenario.json is the result.
#include <doctest/doctest.h>

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "app/scenario_set.h"
#include "tests/app/cli.h"

namespace fs = std::filesystem;
using namespace crowd;
using Json = nlohmann::ordered_json;

TEST_SUITE("app") {

TEST_CASE("--set: JSON pointers and dotted paths, JSON values or plain text, errors that name the setting") {
    Json doc = Json::parse(R"({"parameters": {"seed": 1, "fps": 50}, "agents": [{"id": 1, "mbti": "ISTJ"}], "a/b": {"c~d": 0}})");
    std::string error;
    REQUIRE(app::applySets(doc, {"parameters.seed=7", "/parameters/fps=25", "agents.0.mbti=ENFP", "/a~1b/c~0d=[1,2]",
                                 "agents.1={\"id\": 2}", "parameters.note=just text", "parameters.flag=true"},
                           &error));
    CHECK(doc["parameters"]["seed"] == 7);
    CHECK(doc["parameters"]["fps"] == 25);
    CHECK(doc["agents"][0]["mbti"] == "ENFP");
    CHECK(doc["a/b"]["c~d"] == Json::array({1, 2}));
    CHECK(doc["agents"][1]["id"] == 2);
    CHECK(doc["parameters"]["note"] == "just text");
    CHECK(doc["parameters"]["flag"] == true);
    auto refused = [&](const std::string& set) {
        Json d = doc;
        std::string e;
        CHECK_FALSE(app::applySets(d, {set}, &e));
        return e;
    };
    CHECK(refused("parameters.seed") == "--set parameters.seed: expected KEY=VALUE");
    CHECK(refused("nothing.here=1") == "--set nothing.here=1: /nothing does not exist");
    CHECK(refused("agents.5.id=3").find("index 5 is past the end (2 elements)") != std::string::npos);
    CHECK(refused("agents.x=3").find("an array needs an index, got 'x'") != std::string::npos);
    CHECK(refused("parameters.seed.x=3").find("/parameters/seed is a value") != std::string::npos);
    CHECK(refused("/a~2b=1").find("~0 or ~1") != std::string::npos);
    CHECK(refused("parameters..seed=1").find("an empty name") != std::string::npos);
}

TEST_CASE("run --set: the override is what runs, what the folder keeps, and what the summary names") {
    const fs::path dir = test::tempDir("set");
    test::Result r = test::sh("run " + test::scenario("museum.json") + " --frames 20 --quiet --out " + (dir / "a").string() +
                              " --set parameters.seed=5 --set /parameters/decision_interval=50");
    REQUIRE_MESSAGE(r.code == 0, r.out);
    const Json sc = Json::parse(test::readAll(dir / "a" / "scenario.json"));
    CHECK(sc["parameters"]["seed"] == 5);
    CHECK(sc["parameters"]["decision_interval"] == 50);
    const Json summary = Json::parse(test::readAll(dir / "a" / "summary.json"));
    CHECK(summary["seed"] == 5);
    CHECK(summary["set"] == Json::array({"parameters.seed=5", "/parameters/decision_interval=50"}));
    // A value the format refuses is named by the loader; a malformed setting is a usage error.
    r = test::sh("run " + test::scenario("museum.json") + " --frames 20 --quiet --out " + (dir / "b").string() +
                 " --set parameters.decision_interval=-3");
    CHECK(r.code == 1);
    CHECK(r.out.find("/parameters/decision_interval") != std::string::npos);
    r = test::sh("run " + test::scenario("museum.json") + " --frames 20 --quiet --out " + (dir / "c").string() +
                 " --set parameters.nope.x=1");
    CHECK(r.code == 2);
    CHECK(r.out.find("--set parameters.nope.x=1: /parameters/nope does not exist") != std::string::npos);
    fs::remove_all(dir);
}

} // TEST_SUITE

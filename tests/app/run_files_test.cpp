// app/run_files: the run folder's files as other programs read them: write errors that name
// the file, and metrics columns kept by name when the running world's scenario is edited.
#include <doctest/doctest.h>

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "app/run_files.h"
#include "sim/world/world.h"
#include "tests/app/cli.h"
#include "tests/support.h"

namespace fs = std::filesystem;
using namespace crowd;
using test::column;
using test::parseCsv;
using test::readAll;
using test::sh;
using test::tempDir;

namespace {

/// Two walkers bound for two places, and one fact.
nlohmann::json twoPlaces() {
    return {{"version", 1},
            {"name", "two places"},
            {"environment",
             {{"bounds", {{"min", {0, 0}}, {"max", {20, 12}}}},
              {"locations",
               {{{"name", "east hall"}, {"position", {18, 3}}, {"radius", 1}},
                {{"name", "north hall"}, {"position", {18, 9}}, {"radius", 1}}}}}},
            {"facts", {{{"id", "news"}, {"text", "Something happened."}, {"known_by", {1}}}}},
            {"agents",
             {{{"id", 1}, {"position", {2, 3}}, {"goal", "east hall"}},
              {{"id", 2}, {"position", {2, 9}}, {"goal", "north hall"}}}}};
}

} // namespace

TEST_SUITE("app") {

TEST_CASE("a failed write names the file, exits 1 and leaves no summary.json") {
    REQUIRE(fs::exists("/dev/full"));
    const fs::path dir = tempDir("full");
    fs::create_directories(dir);
    // A full disk for metrics.csv only: every write to /dev/full fails with ENOSPC.
    fs::create_symlink("/dev/full", dir / "metrics.csv");
    const test::Result r = sh("run " + test::scenario("tests/arrival.json") + " --frames 400 --quiet --out " + dir.string());
    INFO(r.out);
    CHECK(r.code == 1);
    CHECK(r.out.find((dir / "metrics.csv").string()) != std::string::npos);
    CHECK(r.out.find("No space left on device") != std::string::npos);
    CHECK(!fs::exists(dir / "summary.json"));
    fs::remove_all(dir);
}

TEST_CASE("RunFiles: an edited scenario fills the columns by fact key and location name") {
    const fs::path dir = tempDir("edit-columns");
    nlohmann::json scene = twoPlaces();
    auto world = test::world(test::inlineScene(scene.dump()));
    std::string error;
    auto files = app::RunFiles::open(dir.string(), world->scenario(), {}, &error);
    INFO(error);
    REQUIRE(files);
    REQUIRE(files->writeFrame(*world));
    // The edit replaces the first location (its walker loses its goal) with another.
    scene["environment"]["locations"][0] = {{"name", "annex"}, {"position", {10, 2}}, {"radius", 1}};
    scene["agents"][0].erase("goal");
    REQUIRE(world->setScenario(test::inlineScene(scene.dump()), &error));
    world->step();
    REQUIRE(files->writeFrame(*world));
    REQUIRE(files->close());
    CHECK(files->error().empty());

    const auto metrics = parseCsv(readAll(dir / "metrics.csv"));
    REQUIRE(metrics.size() == 3);
    const auto& h = metrics[0];
    CHECK(h.back() == "at_north hall");
    CHECK(metrics[1][column(h, "at_east hall")] == "0");
    CHECK(metrics[2][column(h, "at_east hall")].empty()); // gone
    CHECK(metrics[2][column(h, "at_north hall")] == "0"); // still there
    CHECK(metrics[2][column(h, "knows_news")] == "1");
    CHECK(metrics[2].size() == h.size());
    CHECK(parseCsv(readAll(dir / "trajectories.csv")).size() == 1 + 2 * 2);
    // The copy of the scenario loads again.
    CHECK(sim::loadScenarioFile((dir / "scenario.json").string()).ok);
    fs::remove_all(dir);
}

TEST_CASE("RunFiles: a folder that cannot be made is named") {
    auto world = test::world(test::inlineScene(twoPlaces().dump()));
    std::string error;
    CHECK(!app::RunFiles::open("/proc/crowdsim-run-files", world->scenario(), {}, &error));
    CHECK(error.find("/proc/crowdsim-run-files") != std::string::npos);
}

} // TEST_SUITE

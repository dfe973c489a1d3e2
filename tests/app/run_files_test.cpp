// app/run_files: the run folder's files as other programs read them: RFC 4180 fields for
// any name, rows never cut, metrics.csv's moving and mobile counts, write errors that name
// the file, and metrics columns kept by name when the running world's scenario is edited.
#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <set>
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

/// A name with every character CSV must quote.
const std::string kAwkward = "Hall, \"North\"\nwing";
/// A name longer than any fixed line buffer, with nothing to quote.
std::string longName() {
    std::string s;
    while (s.size() < 400) s += "The gallery of long names ";
    s.resize(400);
    return s;
}

/// Two walkers bound for the two awkward places, two mobile agents with nowhere to go and
/// a static one.
nlohmann::json awkwardPlaces() {
    nlohmann::json scene = twoPlaces();
    scene["name"] = "awkward places";
    scene["environment"]["locations"][0]["name"] = kAwkward;
    scene["environment"]["locations"][1]["name"] = longName();
    scene["agents"][0]["goal"] = kAwkward;
    scene["agents"][1]["goal"] = longName();
    scene["agents"].push_back({{"id", 3}, {"position", {8, 6}}});
    scene["agents"].push_back({{"id", 4}, {"position", {12, 6}}});
    scene["agents"].push_back({{"id", 5}, {"position", {10, 11}}, {"mobile", false}});
    return scene;
}

} // namespace

TEST_SUITE("app") {

TEST_CASE("names with commas, quotes and line breaks, and long ones, round-trip through the CSV files") {
    const fs::path dir = tempDir("quoting");
    const fs::path run = test::runScene(dir, awkwardPlaces().dump(), 40);
    const auto traj = parseCsv(readAll(run / "trajectories.csv"));
    REQUIRE(traj.size() == 1 + 41 * 5);
    CHECK(traj[0] == std::vector<std::string>{"frame", "time", "agent", "x", "y", "vx", "vy", "goal"});
    std::set<std::string> goals;
    for (size_t i = 1; i < traj.size(); ++i) {
        REQUIRE(traj[i].size() == 8);
        if (traj[i][2] == "1") CHECK(traj[i][7] == kAwkward);
        if (traj[i][2] == "2") CHECK(traj[i][7] == longName());
        if (traj[i][2] == "3") CHECK(traj[i][7].empty());
        goals.insert(traj[i][7]);
    }
    CHECK(goals == std::set<std::string>{kAwkward, longName(), ""});
    // The long name is written whole, and as it is: a plain name is not quoted, so files
    // without awkward names are what they always were.
    const std::string raw = readAll(run / "trajectories.csv");
    CHECK(raw.find("," + longName() + "\n") != std::string::npos);
    CHECK(raw.find("\"Hall, \"\"North\"\"\nwing\"\n") != std::string::npos);

    const auto metrics = parseCsv(readAll(run / "metrics.csv"));
    REQUIRE(metrics.size() == 1 + 41);
    const auto& header = metrics[0];
    REQUIRE(header.size() >= 3);
    CHECK(header.back() == "at_" + longName());
    CHECK(header[header.size() - 2] == "at_" + kAwkward);
    CHECK(header[header.size() - 3] == "knows_news");
    for (const auto& row : metrics) CHECK(row.size() == header.size());
    fs::remove_all(dir);
}

TEST_CASE("metrics.csv: moving counts mobile agents faster than 0.1 m/s, mobile all mobile ones") {
    CHECK(app::kMovingSpeed == 0.1);
    const fs::path dir = tempDir("moving");
    const fs::path run = test::runScene(dir, awkwardPlaces().dump(), 100);
    const auto metrics = parseCsv(readAll(run / "metrics.csv"));
    const auto traj = parseCsv(readAll(run / "trajectories.csv"));
    REQUIRE(metrics.size() == 1 + 101);
    const auto& h = metrics[0];
    const size_t frame = column(h, "frame"), active = column(h, "active"), mobile = column(h, "mobile"),
                 moving = column(h, "moving"), meanSpeed = column(h, "mean_speed");
    CHECK(mobile + 1 == moving); // the new column stands just before the one it was split from
    // Frame 0: nobody walks yet. Frame 50 (1 s): the two with a goal walk, the two without
    // stand, and the static one never moves.
    CHECK(metrics[1][moving] == "0");
    const auto& row = metrics[1 + 50];
    CHECK(row[frame] == "50");
    CHECK(row[active] == "5");
    CHECK(row[mobile] == "4");
    CHECK(row[moving] == "2");
    // The same count from trajectories.csv, frame by frame (skipping a frame where a speed,
    // printed to 0.1 mm/s, is too close to the threshold to tell), and the mean speed over
    // the mobile agents, standing ones included.
    int compared = 0;
    for (size_t m = 1; m < metrics.size(); ++m) {
        int fast = 0, near = 0, mobiles = 0;
        double speedSum = 0;
        for (size_t t = 1; t < traj.size(); ++t) {
            if (traj[t][0] != metrics[m][frame] || traj[t][2] == "5") continue; // 5 is static
            const double v = std::hypot(std::stod(traj[t][5]), std::stod(traj[t][6]));
            fast += v > 0.1;
            near += std::abs(v - 0.1) < 1e-3;
            speedSum += v;
            ++mobiles;
        }
        CHECK(mobiles == 4);
        CHECK(std::stod(metrics[m][meanSpeed]) == doctest::Approx(speedSum / 4).epsilon(1e-3));
        if (near) continue;
        CHECK(std::stoi(metrics[m][moving]) == fast);
        ++compared;
    }
    CHECK(compared > 90);
    fs::remove_all(dir);
}

TEST_CASE("a failed write names the file, exits 1 and leaves no summary.json") {
    const fs::path dir = tempDir("full");
    // Files may grow to 8 KB (ulimit -f counts 512-byte blocks). crowdsim ignores SIGXFSZ
    // itself (by default it would die of it without a word), so a write past the limit
    // fails with EFBIG, as on a full or quota-bound disk: trajectories.csv, the file that
    // grows fastest, fails first.
    const test::ShellResult full = test::shell("ulimit -f 16; exec " + std::string(CROWDSIM_EXE) + " run " +
                                   test::scenario("tests/arrival.json") + " --frames 4000 --quiet --out " + dir.string());
    INFO(full.out);
    CHECK(full.code == 1);
    CHECK(full.out.find((dir / "trajectories.csv").string() + ": File too large") != std::string::npos);
    CHECK(full.out.find("no summary.json") != std::string::npos);
    CHECK(!fs::exists(dir / "summary.json"));
    CHECK(!fs::exists(dir / "summary.json.tmp"));
    // What stays is what was written: no empty file (events.jsonl never got a byte in).
    for (const auto& e : fs::directory_iterator(dir)) CHECK_MESSAGE(fs::file_size(e.path()) > 0, e.path().string());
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

TEST_CASE("metrics.csv: measurement lines and areas as columns named after them, totals in summary.json") {
    const fs::path dir = tempDir("measure");
    nlohmann::json scene = twoPlaces();
    scene["measurement_lines"] = {{{"name", "door, east"}, {"from", {10, 0}}, {"to", {10, 12}}}};
    scene["measurement_areas"] = {{{"name", "hall"}, {"rect", {{"min", {1, 1}}, {"max", {3, 5}}}}}};
    const fs::path run = test::runScene(dir, scene.dump(), 800);
    const auto metrics = parseCsv(readAll(run / "metrics.csv"));
    REQUIRE(metrics.size() == 1 + 801);
    const auto& h = metrics[0];
    // The last four columns, after the locations'.
    REQUIRE(h.size() >= 4);
    CHECK(h[h.size() - 5] == "at_north hall");
    CHECK(h[h.size() - 4] == "line:door, east:+");
    CHECK(h[h.size() - 3] == "line:door, east:-");
    CHECK(h[h.size() - 2] == "area:hall:density");
    CHECK(h[h.size() - 1] == "area:hall:speed");
    const size_t plus = column(h, "line:door, east:+"), minus = column(h, "line:door, east:-"),
                 density = column(h, "area:hall:density"), speed = column(h, "area:hall:speed");
    // Frame 0: the walker at [2, 3] stands in the 2 m x 4 m hall.
    CHECK(metrics[1][plus] == "0");
    CHECK(metrics[1][density] == "0.1250");
    CHECK(metrics[1][speed] == "0.0000");
    int crossings = 0;
    for (size_t r = 1; r < metrics.size(); ++r) {
        CHECK(metrics[r].size() == h.size());
        crossings += std::stoi(metrics[r][plus]);
        CHECK(metrics[r][minus] == "0");
    }
    CHECK(crossings == 2); // both walkers go east through x = 10
    const nlohmann::json summary = nlohmann::json::parse(readAll(run / "summary.json"));
    CHECK(summary["measurement_lines"]["door, east"]["+"] == 2);
    CHECK(summary["measurement_lines"]["door, east"]["-"] == 0);
    CHECK(summary["measurement_areas"]["hall"]["max_density_per_m2"].get<double>() == doctest::Approx(0.125));
    CHECK(summary["measurement_areas"]["hall"]["mean_speed_mps"].get<double>() > 0.1);
    // The copy of the scenario keeps them.
    const sim::ScenarioLoad copy = sim::loadScenarioFile((run / "scenario.json").string());
    REQUIRE(copy.ok);
    CHECK(copy.scenario.measurementLines.size() == 1);
    CHECK(copy.scenario.measurementAreas.size() == 1);
    fs::remove_all(dir);
}

TEST_CASE("a source's agents are in trajectories.csv and counted as active only from the frame they enter") {
    const fs::path dir = tempDir("source");
    const nlohmann::json scene = {
        {"version", 1},
        {"name", "arrivals"},
        {"environment", {{"bounds", {{"min", {0, 0}}, {"max", {30, 10}}}},
                         {"locations", {{{"name", "exit"}, {"position", {29, 5}}, {"exit", true}}}}}},
        {"sources", {{{"first_id", 1}, {"count", 4}, {"area", {{"min", {1, 1}}, {"max", {3, 9}}}}, {"period", 1},
                      {"start_frame", 10}, {"goals", {"exit"}}}}}};
    const fs::path run = test::runScene(dir, scene.dump(), 300);
    const auto traj = parseCsv(readAll(run / "trajectories.csv"));
    const auto metrics = parseCsv(readAll(run / "metrics.csv"));
    const size_t active = column(metrics[0], "active");
    std::map<std::string, int> firstRow;
    for (size_t r = 1; r < traj.size(); ++r)
        if (!firstRow.count(traj[r][2])) firstRow[traj[r][2]] = std::stoi(traj[r][0]);
    REQUIRE(firstRow.size() == 4);
    const nlohmann::json summary = nlohmann::json::parse(readAll(run / "summary.json"));
    CHECK(summary["entered_agents"] == 4);
    CHECK(summary["waiting_to_enter"] == 0);
    const int delays = summary["entry_delay_frames"].get<int>();
    int late = 0;
    for (int k = 0; k < 4; ++k) late += firstRow[std::to_string(k + 1)] - (10 + 50 * k);
    CHECK(late == delays); // on time, or late by the frames counted
    CHECK(firstRow["1"] >= 10);
    CHECK(metrics[1 + 0][active] == "0");
    CHECK(metrics[1 + 9][active] == "0");
    CHECK(metrics[1 + firstRow["1"]][active] == "1");
    // The copy lists them as agents with their enter frames.
    const sim::ScenarioLoad copy = sim::loadScenarioFile((run / "scenario.json").string());
    REQUIRE(copy.ok);
    CHECK(copy.scenario.agents[3].enterFrame == 160);
    fs::remove_all(dir);
}

TEST_CASE("RunFiles: a folder that cannot be made is named") {
    auto world = test::world(test::inlineScene(twoPlaces().dump()));
    std::string error;
    CHECK(!app::RunFiles::open("/proc/crowdsim-run-files", world->scenario(), {}, &error));
    CHECK(error.find("/proc/crowdsim-run-files") != std::string::npos);
}

} // TEST_SUITE

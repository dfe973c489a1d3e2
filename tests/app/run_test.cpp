// app: the crowdsim executable as users and scripts call it (DESIGN §13).
#include <doctest/doctest.h>

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <sys/wait.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "tests/app/cli.h"

namespace fs = std::filesystem;
using crowd::test::Result;
using crowd::test::readAll;
using crowd::test::scenario;
using crowd::test::sh;
using crowd::test::tempDir;

TEST_SUITE("app") {

TEST_CASE("run writes the output files with the documented columns and summary") {
    const fs::path out = tempDir("run");
    const Result r = sh("run " + scenario("tests/rimea_06_corner.json") + " --frames 120 --out " + out.string());
    INFO(r.out);
    REQUIRE(r.code == 0);
    CHECK(r.out.find("output: ") != std::string::npos);
    for (const char* f : {"scenario.json", "trajectories.csv", "metrics.csv", "summary.json"})
        CHECK(fs::exists(out / f));
    const std::string traj = readAll(out / "trajectories.csv");
    CHECK(traj.rfind("frame,time,agent,x,y,vx,vy,goal\n", 0) == 0);
    // 121 frames (0..120) × 20 agents + header.
    CHECK(std::count(traj.begin(), traj.end(), '\n') == 1 + 121 * 20);
    const auto summary = nlohmann::json::parse(readAll(out / "summary.json"));
    CHECK(summary["agents"] == 20);
    CHECK(summary["frames"] == 120);
    CHECK(summary["simulated_seconds"].get<double>() == doctest::Approx(2.4));
    for (const char* k : {"wall_seconds", "overlaps_deeper_than_5cm", "stuck_agents",
                          "mean_speed_mps", "navmesh_build_ms", "state_hash"})
        CHECK(summary.contains(k));
    CHECK(summary["mean_speed_mps"].get<double>() > 0.3);
    // The resolved scenario validates and reloads.
    const Result v = sh("validate " + (out / "scenario.json").string());
    INFO(v.out);
    CHECK(v.code == 0);
    fs::remove_all(out);
}

TEST_CASE("same seed, same trajectories; the seed flag is applied") {
    const fs::path a = tempDir("seed-a"), b = tempDir("seed-b");
    REQUIRE(sh("run " + scenario("tests/antipodal_circle.json") + " --frames 200 --seed 9 --out " + a.string()).code == 0);
    REQUIRE(sh("run " + scenario("tests/antipodal_circle.json") + " --frames 200 --seed 9 --threads 2 --out " + b.string()).code == 0);
    CHECK(readAll(a / "trajectories.csv") == readAll(b / "trajectories.csv"));
    CHECK(nlohmann::json::parse(readAll(a / "summary.json"))["seed"] == 9);
    fs::remove_all(a);
    fs::remove_all(b);
}

TEST_CASE("bad input is a clear error and a non-zero exit") {
    const Result missing = sh("run /nonexistent/scene.json --frames 10");
    CHECK(missing.code != 0);
    CHECK(missing.out.find("/nonexistent/scene.json") != std::string::npos);

    const Result unwritable = sh("run " + scenario("tests/arrival.json") + " --frames 10 --out /proc/crowdsim-out");
    CHECK(unwritable.code != 0);
    CHECK(unwritable.out.find("/proc/crowdsim-out") != std::string::npos);

    const Result flag = sh("run " + scenario("tests/arrival.json") + " --frames lots");
    CHECK(flag.code == 2);
    CHECK(flag.out.find("--frames expects an integer") != std::string::npos);

    const fs::path bad = tempDir("bad") ;
    fs::create_directories(bad);
    std::ofstream(bad / "bad.json") << R"({"version": 1, "name": "bad", "environment": {"bounds": {"min": [0,0], "max": [5,5]}, "locatons": []},
      "agents": [{"id": 1, "position": [1, 1], "friends": [57]}]})";
    const Result v = sh("validate " + (bad / "bad.json").string());
    INFO(v.out);
    CHECK(v.code == 1);
    CHECK(v.out.find("/environment/locatons") != std::string::npos);
    CHECK(v.out.find("/agents/0/friends/0") != std::string::npos);
    fs::remove_all(bad);
}

TEST_CASE("validate starts the world as run does: no walkable area, agents off it, goals out of reach") {
    const fs::path dir = tempDir("validate-start");
    fs::create_directories(dir);
    // The whole floor covered: validate refuses it, and run fails with the same words.
    std::ofstream(dir / "covered.json") << R"({"version": 1, "name": "covered",
      "environment": {"bounds": {"min": [0, 0], "max": [10, 10]},
        "obstacles": [{"name": "all", "center": [5, 5], "size": [10, 10]}]}})";
    const Result v = sh("validate " + (dir / "covered.json").string());
    INFO(v.out);
    CHECK(v.code == 1);
    // The file is named once, then the pointer.
    CHECK(v.out.find("covered.json: /environment: navmesh: ") != std::string::npos);
    CHECK(v.out.find("no walkable area") != std::string::npos);
    const Result r = sh("run " + (dir / "covered.json").string() + " --frames 5 --quiet --out " + (dir / "run1").string());
    CHECK(r.code == 1);
    CHECK(r.out.find("no walkable area") != std::string::npos);
    CHECK_FALSE(fs::exists(dir / "run1"));
    // An agent inside an obstacle, a spawn group, a goal walled in: warnings with pointers;
    // validate says ok and run runs, saying the same.
    std::ofstream(dir / "warned.json") << R"({"version": 1, "name": "warned",
      "environment": {"bounds": {"min": [0, 0], "max": [20, 10]},
        "obstacles": [{"name": "block", "center": [15, 5], "size": [4, 4]}],
        "locations": [{"name": "open", "position": [3, 8], "radius": 0.5},
                      {"name": "inside", "position": [15, 5], "radius": 0.5}]},
      "agents": [{"id": 1, "position": [3, 3], "goal": "open"},
                 {"id": 2, "position": [15, 5.5], "goal": "open"}],
      "spawn_groups": [{"count": 3, "first_id": 10, "area": {"min": [1, 1], "max": [5, 5]}, "goal": "inside"}]})";
    const Result w = sh("validate " + (dir / "warned.json").string());
    INFO(w.out);
    CHECK(w.code == 0);
    CHECK(w.out.find("warned.json: /agents/1: warning: agent 2 starts") != std::string::npos);
    CHECK(w.out.find("off the walkable area") != std::string::npos);
    CHECK(w.out.find("warned.json: /environment/locations/1: warning: goal \"inside\" cannot be reached") != std::string::npos);
    CHECK(w.out.find("/agents/0:") == std::string::npos);
    CHECK(w.out.find(": ok (") != std::string::npos);
    CHECK(w.out.find("2 warnings") != std::string::npos);
    const Result wr = sh("run " + (dir / "warned.json").string() + " --frames 5 --quiet --out " + (dir / "run2").string());
    CHECK(wr.code == 0);
    CHECK(wr.out.find("crowdsim run: " + (dir / "warned.json").string() + ": /agents/1: warning: agent 2") != std::string::npos);
    // A goal whose centre is under an obstacle: the nearest walkable point (0.95 m away)
    // is inside its radius of 1 m but not within the half radius where one arrives.
    std::ofstream(dir / "under.json") << R"({"version": 1, "name": "under",
      "environment": {"bounds": {"min": [0, 0], "max": [10, 10]},
        "obstacles": [{"name": "plinth", "center": [7, 5], "size": [1.5, 1.5]}],
        "locations": [{"name": "statue", "position": [7, 5], "radius": 1}]},
      "agents": [{"id": 1, "position": [2, 5], "goal": "statue"}]})";
    const Result u = sh("validate " + (dir / "under.json").string());
    INFO(u.out);
    CHECK(u.code == 0);
    CHECK(u.out.find("under.json: /environment/locations/0: warning: goal \"statue\" cannot be reached") != std::string::npos);
    fs::remove_all(dir);
}

TEST_CASE("bench minds runs decision ticks with the rule brain and reports them") {
    const Result r = sh("bench minds --agents 200 --ticks 2 --json");
    INFO(r.out);
    REQUIRE(r.code == 0);
    const auto j = nlohmann::json::parse(r.out);
    CHECK(j["ticks"] == 2);
    CHECK(j["decisions"] == 400); // every agent decides at every tick
    CHECK(j["tick_ms_median"].get<double>() > 0);
}

TEST_CASE("Ctrl-C, SIGTERM and SIGHUP stop cleanly with complete files") {
  for (const int sig : {SIGINT, SIGTERM, SIGHUP}) {
    INFO("signal " << sig);
    const fs::path out = tempDir("signal-" + std::to_string(sig));
    const pid_t pid = fork();
    REQUIRE(pid >= 0);
    if (pid == 0) {
        const std::string sc = scenario("tests/bidirectional_corridor.json");
        const std::string dir = out.string();
        execl(CROWDSIM_EXE, CROWDSIM_EXE, "run", sc.c_str(), "--frames", "100000000", "--out",
              dir.c_str(), "--quiet", (char*)nullptr);
        _exit(127);
    }
    // Wait until the run is under way (trajectories being written), then interrupt it.
    for (int i = 0; i < 2000; ++i) {
        std::error_code ec;
        if (fs::exists(out / "trajectories.csv") && fs::file_size(out / "trajectories.csv", ec) > 100000) break;
        usleep(10000);
    }
    kill(pid, sig);
    int status = 0;
    waitpid(pid, &status, 0);
    REQUIRE(WIFEXITED(status));
    CHECK(WEXITSTATUS(status) == 128 + sig);
    const auto summary = nlohmann::json::parse(readAll(out / "summary.json"));
    CHECK(summary["interrupted"] == true);
    const std::string traj = readAll(out / "trajectories.csv");
    REQUIRE(!traj.empty());
    CHECK(traj.back() == '\n');
    // Every line written is whole, and the last frame written is the summary's.
    std::istringstream lines(traj);
    std::string line, last;
    int bad = 0;
    while (std::getline(lines, line)) {
        bad += std::count(line.begin(), line.end(), ',') != 7;
        last = line;
    }
    CHECK(bad == 0);
    CHECK(std::stol(last.substr(0, last.find(','))) == summary["frames"].get<long>());
    fs::remove_all(out);
  }
}

TEST_CASE("a run never overwrites a previous run: --force replaces it, a failed start leaves it as it was") {
    const fs::path out = tempDir("rerun");
    const std::string scene = scenario("tests/arrival.json"), dir = out.string();
    REQUIRE(sh("run " + scene + " --frames 20 --quiet --out " + dir).code == 0);
    const std::string traj = readAll(out / "trajectories.csv"), summary = readAll(out / "summary.json");
    REQUIRE(!summary.empty());

    // Again into the same folder: refused before anything is touched.
    Result r = sh("run " + scene + " --frames 40 --quiet --out " + dir);
    INFO(r.out);
    CHECK(r.code == 2);
    CHECK(r.out.find(dir + " holds a previous run (finished); --force replaces it") != std::string::npos);
    CHECK(readAll(out / "trajectories.csv") == traj);
    CHECK(readAll(out / "summary.json") == summary);
    // A start that fails (a record that is not there) with --force: still untouched.
    r = sh("run " + scene + " --frames 40 --quiet --force --brain replay:/nonexistent/run --out " + dir);
    CHECK(r.code == 2);
    CHECK(readAll(out / "trajectories.csv") == traj);
    CHECK(readAll(out / "summary.json") == summary);
    // A scene with no walkable floor fails at start too.
    const fs::path bad = tempDir("rerun-scene");
    fs::create_directories(bad);
    std::ofstream(bad / "covered.json") << R"({"version": 1, "name": "covered",
      "environment": {"bounds": {"min": [0, 0], "max": [10, 10]},
        "obstacles": [{"name": "all", "center": [5, 5], "size": [10, 10]}]}})";
    r = sh("run " + (bad / "covered.json").string() + " --frames 40 --quiet --force --out " + dir);
    CHECK(r.code != 0);
    CHECK(readAll(out / "summary.json") == summary);
    // --force replaces it: the new run's files, nothing of the old one.
    std::ofstream(out / "report.html") << "old";
    r = sh("run " + scene + " --frames 40 --quiet --force --out " + dir);
    CHECK(r.code == 0);
    CHECK(nlohmann::json::parse(readAll(out / "summary.json"))["frames"] == 40);
    CHECK_FALSE(fs::exists(out / "report.html"));
    // An unfinished run (no summary.json) is a run too.
    fs::remove(out / "summary.json");
    r = sh("run " + scene + " --frames 20 --quiet --out " + dir);
    CHECK(r.code == 2);
    CHECK(r.out.find("holds a previous run (unfinished)") != std::string::npos);

    // A folder with other things in it is never used, not even with --force; an empty one is.
    fs::create_directories(bad / "mine");
    std::ofstream(bad / "mine" / "notes.txt") << "keep";
    r = sh("run " + scene + " --frames 20 --quiet --force --out " + (bad / "mine").string());
    CHECK(r.code == 2);
    CHECK(r.out.find("is not empty and holds no run") != std::string::npos);
    CHECK(readAll(bad / "mine" / "notes.txt") == "keep");
    fs::create_directories(bad / "empty");
    CHECK(sh("run " + scene + " --frames 20 --quiet --out " + (bad / "empty").string()).code == 0);
    // An empty --out is an error, not the default folder.
    r = sh("run " + scene + " --frames 20 --quiet --out ''");
    CHECK(r.code == 2);
    CHECK(r.out.find("--out needs a folder name") != std::string::npos);
    fs::remove_all(out);
    fs::remove_all(bad);
}

} // TEST_SUITE

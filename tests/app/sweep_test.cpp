// app/sweep: every combination of seeds, settings and ablations as its own run folder, run
// in parallel; one table of runs and one of means with 95% intervals per setting; the same
// runs as a job list for a cluster, and the tables again from finished folders; the page of
// them (sweep_report.html) or, without matplotlib, the tables alone and why the page is not
// there. The page's contents are the report suite's (tests/app/report_test.cpp).
#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "tests/app/cli.h"

namespace fs = std::filesystem;
using namespace crowd;

TEST_SUITE("app") {

TEST_CASE("sweep: 3 seeds x 2 decision intervals x (baseline, no dialogs) = 12 runs, tabulated") {
    const fs::path dir = test::tempDir("sweep");
    const std::string base = "sweep " + test::scenario("museum.json") +
                             " --seeds 1-3 --set parameters.decision_interval=50,100 --ablate dialogs --frames 300";
    test::Result r = test::sh(base + " --jobs 2 --out " + (dir / "s").string());
    INFO(r.out);
    REQUIRE(r.code == 0);
    CHECK(fs::exists(dir / "s" / "sweep_report.html"));
    const auto rows = test::parseCsv(test::readAll(dir / "s" / "sweep.csv"));
    REQUIRE(rows.size() == 13);
    const std::vector<std::string>& h = rows[0];
    auto col = [&](const std::string& name) {
        for (size_t k = 0; k < h.size(); ++k)
            if (h[k] == name) return k;
        FAIL("no column " << name);
        return size_t(0);
    };
    for (size_t i = 1; i < rows.size(); ++i) {
        CHECK(rows[i][col("status")] == "ok");
        CHECK(rows[i][col("frames")] == "300");
        CHECK(fs::exists(dir / "s" / rows[i][col("run")] / "trajectories.csv"));
        // Without dialogs nobody talks; with them, the museum's visitors do.
        if (rows[i][col("ablate")] == "dialogs") CHECK(rows[i][col("dialogs")] == "0");
    }
    CHECK(rows[1][col("seed")] == "1");
    CHECK(rows[3][col("seed")] == "3");
    CHECK(rows[1][col("parameters.decision_interval")] == "50");
    CHECK(rows[4][col("parameters.decision_interval")] == "100");
    const auto summary = test::parseCsv(test::readAll(dir / "s" / "sweep_summary.csv"));
    int settings = 0;
    for (const auto& row : summary)
        if (row[1] == "decisions") {
            ++settings;
            CHECK(row[2] == "3"); // three seeds each
            CHECK(std::stod(row[4]) <= std::stod(row[3]));
            CHECK(std::stod(row[3]) <= std::stod(row[5]));
        }
    CHECK(settings == 4);
    // The tables again, from the folders; with no Python to make the page, the tables are
    // still complete, the exit status is theirs and the message says why there is no page.
    const std::string table = test::readAll(dir / "s" / "sweep.csv");
    fs::remove(dir / "s" / "sweep.csv");
    fs::remove(dir / "s" / "sweep_report.html");
    const std::string aggregate = std::string(CROWDSIM_EXE) + " sweep --aggregate " + (dir / "s").string();
    {
        const test::ShellResult q = test::shell("CROWD_PYTHON=/nonexistent/python3 " + aggregate);
        INFO(q.out);
        CHECK(q.code == 0);
        CHECK(test::readAll(dir / "s" / "sweep.csv") == table);
        CHECK(q.out.find("cannot run /nonexistent/python3: No such file or directory") != std::string::npos);
        CHECK(q.out.find("python3-matplotlib") != std::string::npos);
        CHECK(q.out.find("report " + (dir / "s" / "sweep_report.html").string() + " skipped") != std::string::npos);
        CHECK(!fs::exists(dir / "s" / "sweep_report.html"));
    }
    {
        // A Python whose matplotlib will not import: the same, with the report tool's reason.
        fs::create_directories(dir / "nompl" / "matplotlib");
        std::ofstream(dir / "nompl" / "matplotlib" / "__init__.py") << "raise ImportError('no matplotlib here')\n";
        const test::ShellResult q = test::shell("PYTHONPATH=" + (dir / "nompl").string() + " " + aggregate);
        INFO(q.out);
        CHECK(q.code == 0);
        CHECK(q.out.find("install the package python3-matplotlib") != std::string::npos);
        CHECK(q.out.find("sweep_report.html skipped") != std::string::npos);
        CHECK(!fs::exists(dir / "s" / "sweep_report.html"));
    }
    // A folder that holds a sweep is not overwritten.
    r = test::sh(base + " --out " + (dir / "s").string());
    CHECK(r.code == 1);
    CHECK(r.out.find("already holds a sweep") != std::string::npos);
    // For a cluster: the same 12 runs as a job list and a Slurm array.
    r = test::sh(base + " --emit parallel --out " + (dir / "p").string());
    CHECK(r.code == 0);
    std::string jobs = test::readAll(dir / "p" / "jobs.txt");
    CHECK(std::count(jobs.begin(), jobs.end(), '\n') == 12);
    CHECK(jobs.find(" run ") != std::string::npos);
    r = test::sh(base + " --emit slurm --out " + (dir / "q").string());
    CHECK(r.code == 0);
    CHECK(test::readAll(dir / "q" / "sweep.slurm").find("#SBATCH --array=1-12") != std::string::npos);
    r = test::sh("sweep --aggregate " + (dir / "p").string());
    CHECK(r.code == 1); // the runs were never made
    CHECK(r.out.find("12 missing") != std::string::npos);
    // Its page lists them, and has nothing to draw.
    const std::string page = test::readAll(dir / "p" / "sweep_report.html");
    CHECK(page.find("12 runs: 0 finished, 12 missing.") != std::string::npos);
    CHECK(page.find("never run here") != std::string::npos);
    CHECK(page.find("<img") == std::string::npos);
    // A folder that is not a sweep is refused by the file it lacks.
    r = test::sh("sweep --aggregate " + (dir / "q" / "nowhere").string());
    CHECK(r.code == 1);
    CHECK(r.out.find((dir / "q" / "nowhere" / "sweep.json").string() + ": missing or not a sweep manifest") != std::string::npos);
    fs::remove_all(dir);
}

} // TEST_SUITE

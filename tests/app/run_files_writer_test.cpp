// app/run_files' writer thread: rows reach the files in order and complete however many
// batches wait, flush() shows every frame written so far, and the stepping thread and the
// writer share nothing unguarded (this file also runs under ThreadSanitizer).
#include <doctest/doctest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <unistd.h>

#include <nlohmann/json.hpp>

#include "app/csv.h"
#include "app/run_files.h"
#include "sim/world/world.h"
#include "tests/shell.h"
#include "tests/support.h"

namespace fs = std::filesystem;
using namespace crowd;

namespace {

/// Rows of a CSV file without quoted line breaks (no name here has one), header included.
size_t lines(const fs::path& p) {
    const std::string text = test::readAll(p);
    size_t n = 0;
    for (char c : text) n += c == '\n';
    return n;
}

} // namespace

TEST_SUITE("app") {

TEST_CASE("RunFiles: many batches reach the files whole and in order; flush shows every frame so far") {
    const fs::path dir = fs::temp_directory_path() / ("crowdsim-test-writer-" + std::to_string(getpid()));
    fs::remove_all(dir);
    const nlohmann::json scene = {
        {"version", 1},
        {"name", "writer"},
        {"environment",
         {{"bounds", {{"min", {0, 0}}, {"max", {30, 10}}}},
          {"locations", {{{"name", "far end"}, {"position", {28, 5}}, {"radius", 1}}}}}},
        {"agents",
         {{{"id", 1}, {"position", {2, 3}}, {"goal", "far end"}}, {{"id", 2}, {"position", {2, 7}}, {"goal", "far end"}}}}};
    auto world = test::world(test::inlineScene(scene.dump()));
    std::string error;
    app::RunFiles::Options options;
    options.every = 3;
    auto files = app::RunFiles::open(dir.string(), world->scenario(), options, &error);
    INFO(error);
    REQUIRE(files);
    // More frames than the writer may have queued, so the stepping thread waits for it.
    const int64_t frames = 3 * app::RunFiles::kBatchFrames * app::RunFiles::kQueuedBatches;
    REQUIRE(files->writeFrame(*world));
    for (int64_t f = 1; f <= frames; ++f) {
        world->step();
        REQUIRE(files->writeFrame(*world));
        if (f == frames / 2 + 1) {
            REQUIRE(files->flush());
            CHECK(lines(dir / "metrics.csv") == size_t(1 + f + 1));
            CHECK(lines(dir / "trajectories.csv") == size_t(1 + 2 * (f / 3 + 1)));
        }
    }
    REQUIRE(files->close());
    CHECK(files->error().empty());
    CHECK(lines(dir / "metrics.csv") == size_t(1 + frames + 1));
    CHECK(lines(dir / "trajectories.csv") == size_t(1 + 2 * (frames / 3 + 1)));
    // Frames in order, one metrics row each.
    const std::string metrics = test::readAll(dir / "metrics.csv");
    size_t at = metrics.find('\n') + 1;
    for (int64_t f = 0; f <= frames; ++f) {
        REQUIRE(at < metrics.size());
        CHECK(metrics.compare(at, std::to_string(f).size() + 1, std::to_string(f) + ",") == 0);
        at = metrics.find('\n', at) + 1;
    }
    CHECK(at == metrics.size());
    fs::remove_all(dir);
}

} // TEST_SUITE

TEST_SUITE("app") {

TEST_CASE("appendFixed4 and appendFixed write what printf's %.4f and %.3f write") {
    std::vector<float> values = {0.0f, -0.0f, 0.03125f, -0.03125f, 0.00005f, -0.00004f, 1.5f, 2.00005f,
                                 123.45675f, -987.65435f, 1e-9f, -1e-9f, 3.4e9f, 0.99995f, 9.99995f};
    // Ties of the exact binary value (k / 2^n with few bits) and a seeded spread of magnitudes.
    for (int k = -64; k <= 64; ++k) values.push_back(float(k) / 32.0f + float(k) / 1024.0f);
    uint64_t s = 12345;
    for (int i = 0; i < 20000; ++i) {
        s = s * 6364136223846793005ull + 1442695040888963407ull;
        const double u = double(s >> 11) / double(1ull << 53);
        values.push_back(float((u - 0.5) * std::pow(10.0, double(int(s % 9)) - 3.0)));
    }
    char want[64];
    for (float v : values) {
        std::snprintf(want, sizeof want, "%.4f", double(v));
        std::string got;
        app::appendFixed4(got, v);
        REQUIRE_MESSAGE(got == want, v);
        got.clear();
        app::appendFixed(got, double(v) / 7.0, 3);
        std::snprintf(want, sizeof want, "%.3f", double(v) / 7.0);
        REQUIRE_MESSAGE(got == want, v);
    }
}

} // TEST_SUITE

// render: `crowdsim run` with --video, --vision and --save-views, as users call it.
#include <doctest/doctest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <sys/wait.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "tests/shell.h"
#include "render/video.h"

namespace fs = std::filesystem;

namespace {

struct Result {
    int code;
    std::string out;
};

/// Runs the binary through the shell with `env` prefixed (e.g. "PATH=/nonexistent").
Result run(const std::string& env, const std::string& args) {
    crowd::test::ShellResult r = crowd::test::shell(env + " " + std::string(CROWDSIM_EXE) + " run " + args);
    return {r.code, std::move(r.out)};
}

fs::path freshDir(const std::string& name) {
    fs::path d = fs::temp_directory_path() / ("crowdsim-render-" + name + "-" + std::to_string(getpid()));
    fs::remove_all(d);
    return d;
}

int countPng(const fs::path& dir) {
    int n = 0;
    if (fs::exists(dir))
        for (const auto& e : fs::directory_iterator(dir)) n += e.path().extension() == ".png";
    return n;
}

nlohmann::json summary(const fs::path& dir) {
    std::ifstream in(dir / "summary.json");
    REQUIRE(in);
    return nlohmann::json::parse(in);
}

const std::string kMinimal = std::string(CROWD_SOURCE_DIR) + "/scenarios/tests/minimal.json";

} // namespace

TEST_SUITE("render") {

TEST_CASE("run --video without ffmpeg on PATH writes PNG frames and says so") {
    const fs::path d = freshDir("video-png");
    const Result r = run("PATH=/nonexistent", kMinimal + " --frames 120 --video --video-every 10 --video-size 320x180 "
                                              "--quiet --out " + d.string());
    INFO(r.out);
    REQUIRE(r.code == 0);
    CHECK(r.out.find("ffmpeg not found on PATH") != std::string::npos);
    CHECK(countPng(d / "frames") == 13); // frames 0, 10, ..., 120
    CHECK(!fs::exists(d / "video.mp4"));
    const auto s = summary(d);
    CHECK(s["video"]["format"] == "png frames");
    CHECK(s["video"]["frames"] == 13);
    fs::remove_all(d);
}

TEST_CASE("run --video with ffmpeg writes an MP4") {
    if (crowd::render::findOnPath("ffmpeg").empty()) {
        MESSAGE("skipped: ffmpeg not on PATH (tools/setup.sh installs it)");
        return;
    }
    const fs::path d = freshDir("video-mp4");
    const Result r = run("", kMinimal + " --frames 100 --video --video-every 5 --video-size 320x180 --quiet --out " +
                                 d.string());
    INFO(r.out);
    REQUIRE(r.code == 0);
    REQUIRE(fs::exists(d / "video.mp4"));
    CHECK(fs::file_size(d / "video.mp4") > 1000);
    CHECK(countPng(d / "frames") == 0);
    const auto s = summary(d);
    CHECK(s["video"]["format"] == "mp4");
    CHECK(s["video"]["frames"] == 21);
    fs::remove_all(d);
}

TEST_CASE("run --video stops with ffmpeg's failure when ffmpeg dies") {
    // An "ffmpeg" that takes no frame: the writer thread's failed write reaches the run.
    const fs::path bin = freshDir("dying-ffmpeg-bin");
    fs::create_directories(bin);
    {
        std::ofstream f(bin / "ffmpeg");
        f << "#!/bin/sh\nexit 3\n";
    }
    fs::permissions(bin / "ffmpeg", fs::perms::owner_all);
    const fs::path d = freshDir("dying-ffmpeg");
    const Result r = run("PATH=" + bin.string() + ":$PATH",
                         kMinimal + " --frames 300 --video --video-size 320x180 --quiet --out " + d.string());
    INFO(r.out);
    CHECK(r.code == 1);
    CHECK(r.out.find("ffmpeg") != std::string::npos);
    fs::remove_all(d);
    fs::remove_all(bin);
}

TEST_CASE("run --save-views perceives through rendered views and keeps them") {
    const fs::path d = freshDir("views");
    const Result r = run("", kMinimal + " --frames 201 --save-views --view-size 96x64 --quiet --out " + d.string());
    INFO(r.out);
    REQUIRE(r.code == 0);
    const auto s = summary(d);
    CHECK(s["view_failures"] == 0);
    CHECK(s["vision"]["views"] == 4); // two agents at ticks 100 and 200
    CHECK(countPng(d / "views") == 4);
    CHECK(fs::exists(d / "views" / "f000100_a0.png"));
    fs::remove_all(d);
}

TEST_CASE("run rejects bad renderer flags with the flag's name") {
    const Result a = run("", kMinimal + " --view-size 10x10");
    CHECK(a.code == 2);
    CHECK(a.out.find("--view-size expects WIDTHxHEIGHT") != std::string::npos);
    const Result b = run("", kMinimal + " --video-every 0");
    CHECK(b.code == 2);
    CHECK(b.out.find("--video-every") != std::string::npos);
}

TEST_CASE("run --video-follow with an unknown id is refused, naming the flag and the ids, before any file") {
    const fs::path d = freshDir("follow-unknown");
    const Result r = run("", kMinimal + " --frames 10 --video-follow 7 --quiet --out " + d.string());
    INFO(r.out);
    CHECK(r.code == 2);
    CHECK(r.out.find("--video-follow: no agent with id 7") != std::string::npos);
    CHECK(r.out.find("agent ids 0..1") != std::string::npos);
    CHECK(!fs::exists(d));
}

}

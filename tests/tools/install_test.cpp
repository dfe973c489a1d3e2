// cmake --install: the installed crowdsim runs from any working folder and finds the
// prompts, scenarios, assets and the report tool installed beside it, not the source tree's.
#include <doctest/doctest.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <fcntl.h>
#include <poll.h>
#include <sys/wait.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "tests/shell.h"

namespace fs = std::filesystem;
using crowd::test::shell;
using crowd::test::ShellResult;

namespace {

std::string readAll(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

std::string quoted(const fs::path& p) { return "'" + p.string() + "'"; }

/// The installed crowdsim-fake-llm, started in `cwd` and stopped at the end of the scope.
struct FakeLlm {
    pid_t pid = -1;
    std::string url, printed;

    FakeLlm(const fs::path& exe, const fs::path& cwd) {
        int out[2];
        REQUIRE(pipe2(out, O_CLOEXEC) == 0);
        pid = fork();
        REQUIRE(pid >= 0);
        if (pid == 0) {
            dup2(out[1], 1);
            if (chdir(cwd.c_str()) != 0) _exit(126);
            execl(exe.c_str(), exe.c_str(), (char*)nullptr);
            _exit(127);
        }
        close(out[1]);
        // Its first line is OPENAI_BASE_URL=http://127.0.0.1:PORT/v1.
        pollfd p{out[0], POLLIN, 0};
        char c;
        while (printed.find('\n') == std::string::npos && poll(&p, 1, 60000) > 0 && read(out[0], &c, 1) == 1) printed += c;
        close(out[0]);
        const std::string prefix = "OPENAI_BASE_URL=";
        if (printed.rfind(prefix, 0) == 0) url = printed.substr(prefix.size(), printed.find('\n') - prefix.size());
    }
    ~FakeLlm() {
        if (pid > 0) {
            kill(pid, SIGTERM);
            waitpid(pid, nullptr, 0);
        }
    }
};

} // namespace

TEST_SUITE("install") {

TEST_CASE("the installed crowdsim runs, validates and finds its prompts from outside the source tree") {
    const fs::path tmp = fs::temp_directory_path() / ("crowdsim-install-" + std::to_string(getpid()));
    fs::remove_all(tmp);
    const fs::path prefix = tmp / "prefix", work = tmp / "work";
    fs::create_directories(work);
    const fs::path share = prefix / "share" / "crowdsim";
    const fs::path crowdsim = prefix / "bin" / "crowdsim";
    const fs::path scene = share / "scenarios" / "club_fair.json";
    // Every command runs in `work`, outside the source and build trees, with no LLM
    // settings of the caller's environment.
    const std::string in = "cd " + quoted(work) + " && env -u OPENAI_BASE_URL -u OPENAI_API_KEY -u CROWD_LLM_MODEL ";

    const ShellResult inst = shell(std::string("'") + CROWD_CMAKE_COMMAND + "' --install '" + CROWD_BINARY_DIR + "' --prefix " + quoted(prefix));
    INFO(inst.out);
    REQUIRE(inst.code == 0);
    for (const fs::path& f : {crowdsim, prefix / "bin" / "crowdsim-fake-llm", share / "prompts" / "dialog.v2.txt",
                              share / "prompts" / "movement.v2.txt", share / "prompts" / "repair.v2.txt", scene,
                              share / "scenarios" / "schema.json", share / "assets" / "club_fair.gltf",
                              share / "tools" / "report" / "crowd_report.py", share / "tools" / "report" / "sweep_report.py"})
        CHECK_MESSAGE(fs::exists(f), f.string());

    {
        const ShellResult r = shell(in + quoted(crowdsim) + " validate " + quoted(scene));
        INFO(r.out);
        CHECK(r.code == 0);
    }
    {
        // The club fair's glTF hall is "../assets/club_fair.gltf" from the installed scenario.
        const ShellResult r = shell(in + quoted(crowdsim) + " run " + quoted(scene) + " --frames 200 --quiet --out " + quoted(work / "o"));
        INFO(r.out);
        CHECK(r.code == 0);
        CHECK(fs::exists(work / "o" / "summary.json"));
    }
    {
        const ShellResult r = shell(in + quoted(crowdsim) + " report " + quoted(work / "o"));
        INFO(r.out);
        CHECK(r.code == 0);
        CHECK(fs::exists(work / "o" / "report.html"));
    }
    {
        // The report tool run is the installed one, and its exit status is the command's:
        // spoil the installed copy and the command fails with the status it exits with.
        const fs::path tool = share / "tools" / "report" / "crowd_report.py";
        { std::ofstream(tool) << "import sys\nsys.exit(7)\n"; }
        const ShellResult r = shell(in + quoted(crowdsim) + " report " + quoted(work / "o"));
        CHECK(r.code == 7);
    }
    {
        // bench llm's default scene and prompts, with its in-process test server.
        const ShellResult r = shell(in + quoted(crowdsim) + " bench llm --agents 4 --ticks 1 --frames 20 --latency-ms 0 --json");
        INFO(r.out);
        CHECK(r.code == 0);
    }

    FakeLlm server(prefix / "bin" / "crowdsim-fake-llm", work);
    INFO(server.printed);
    REQUIRE(!server.url.empty());
    const std::string llmRun = in + "OPENAI_BASE_URL=" + server.url + " " + quoted(crowdsim) + " run " + quoted(scene) +
                               " --brain llm --model fake-model --quiet";
    {
        const ShellResult r = shell(llmRun + " --frames 200 --out " + quoted(work / "llm"));
        INFO(r.out);
        REQUIRE(r.code == 0);
        const auto summary = nlohmann::json::parse(readAll(work / "llm" / "summary.json"));
        CHECK(summary["llm"]["requests"].get<int>() > 0);
        CHECK(summary["llm"]["failed"].get<int>() == 0);
    }

    // The templates read are the installed ones: spoil one, and the run refuses it by name.
    const fs::path movement = share / "prompts" / "movement.v2.txt";
    { std::ofstream(movement, std::ios::app) << "{{not_a_placeholder}}\n"; }
    {
        const ShellResult r = shell(llmRun + " --frames 1 --no-probe --out " + quoted(work / "spoilt"));
        INFO(r.out);
        CHECK(r.code == 2);
        CHECK(r.out.find(movement.string()) != std::string::npos);
        CHECK(r.out.find("not_a_placeholder") != std::string::npos);
    }
    {
        // --prompts DIR still overrides the installed folder.
        const ShellResult r = shell(llmRun + " --frames 1 --prompts '" + CROWD_SOURCE_DIR + "/prompts' --out " + quoted(work / "override"));
        INFO(r.out);
        CHECK(r.code == 0);
    }
    fs::remove_all(tmp);
}

} // TEST_SUITE

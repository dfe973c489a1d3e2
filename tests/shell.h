// Running commands from tests: the crowdsim binary as users and scripts call it, and reading
// what it wrote.
#pragma once

#include <doctest/doctest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <sys/wait.h>

namespace crowd::test {

struct ShellResult {
    int code;        ///< Exit status; -1 when the command did not exit normally.
    std::string out; ///< stdout and stderr together.
};

/// Runs `command` through the shell, capturing stdout and stderr together.
inline ShellResult shell(const std::string& command) {
    FILE* p = popen((command + " 2>&1").c_str(), "r");
    REQUIRE(p);
    std::string out;
    char buf[4096];
    size_t n;
    while ((n = fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
    const int status = pclose(p);
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

/// The whole of a file a command wrote; empty when it cannot be read.
inline std::string readAll(const std::filesystem::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

} // namespace crowd::test

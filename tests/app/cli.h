// Helpers of the app suites: the crowdsim binary run as users and scripts run it, the
// folders it writes, and an RFC 4180 reader of its tables written here, apart from the
// app's own, so that a bug in one is not hidden by the same bug in the other.
#pragma once

#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "tests/shell.h"
#include "tests/support.h"

namespace crowd::test {

struct Result {
    int code;
    std::string out;
};

/// Runs the binary with `args` through the shell, capturing stdout and stderr together.
inline Result sh(const std::string& args) {
    ShellResult r = shell(std::string(CROWDSIM_EXE) + " " + args);
    return {r.code, std::move(r.out)};
}

/// scenarios/<rel> in the source tree.
inline std::string scenario(const std::string& rel) {
    return std::string(CROWD_SOURCE_DIR) + "/scenarios/" + rel;
}

/// A fresh (removed) folder under the temporary directory, named after the test and pid.
inline std::filesystem::path tempDir(const std::string& name) {
    std::filesystem::path d =
        std::filesystem::temp_directory_path() / ("crowdsim-test-" + name + "-" + std::to_string(getpid()));
    std::filesystem::remove_all(d);
    return d;
}

/// Writes `sceneJson` to dir/scene.json (after checking it loads) and runs it for `frames`
/// (no mind unless `flags` names one) into dir/`out`, which it returns; fails the test
/// when the run fails.
inline std::filesystem::path runScene(const std::filesystem::path& dir, const std::string& sceneJson, int frames,
                                      const std::string& flags = "", const std::string& out = "run") {
    inlineScene(sceneJson); // fails the test with every error
    std::filesystem::create_directories(dir);
    std::ofstream(dir / "scene.json") << sceneJson;
    const Result r = sh("run " + (dir / "scene.json").string() + " --frames " + std::to_string(frames) +
                        " --brain none --quiet " + flags + " --out " + (dir / out).string());
    INFO(r.out);
    REQUIRE(r.code == 0);
    return dir / out;
}

/// Every record of RFC 4180 text: fields separated by commas, records by CRLF or LF (the
/// last may end the text instead); a field in double quotes may hold commas, line breaks
/// and doubled quotes. Fails the test on anything else (a bare quote, text after a
/// closing quote, an unclosed quote).
inline std::vector<std::vector<std::string>> parseCsv(const std::string& text) {
    std::vector<std::vector<std::string>> records;
    size_t i = 0;
    const size_t n = text.size();
    while (i < n) {
        std::vector<std::string> record;
        for (bool more = true; more;) {
            std::string field;
            if (text[i] == '"') {
                for (++i;; ++i) {
                    REQUIRE_MESSAGE(i < n, "a quoted field is not closed");
                    if (text[i] == '"' && (i + 1 >= n || text[i + 1] != '"')) break;
                    if (text[i] == '"') ++i; // a doubled quote is one quote
                    field += text[i];
                }
                ++i;
            } else {
                for (; i < n && text[i] != ',' && text[i] != '\r' && text[i] != '\n'; ++i) {
                    REQUIRE_MESSAGE(text[i] != '"', "a quote inside an unquoted field");
                    field += text[i];
                }
            }
            record.push_back(std::move(field));
            more = i < n && text[i] == ',';
            if (more) ++i;
            else if (i < n) {
                if (text[i] == '\r') ++i;
                REQUIRE_MESSAGE((i < n && text[i] == '\n'), "a field does not end at a comma or a line break");
                ++i;
            }
        }
        records.push_back(std::move(record));
    }
    return records;
}

/// Index of `name` in a header record; fails the test when it is missing.
inline size_t column(const std::vector<std::string>& header, const std::string& name) {
    for (size_t i = 0; i < header.size(); ++i)
        if (header[i] == name) return i;
    FAIL("no column " << name);
    return 0;
}

} // namespace crowd::test

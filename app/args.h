// A small, strict command-line parser shared by the subcommands: every value is checked
// and a bad one names the flag and what it expects.
#pragma once

#include <cerrno>
#include <cstdlib>
#include <initializer_list>
#include <string>
#include <vector>

namespace crowd::app {

class Args {
public:
    Args(int argc, char** argv) : mArgs(argv, argv + argc) {}

    /// Next token if it is a flag of this command; sets `error` on a flag without value.
    bool flag(const std::string& name) {
        if (mPos < mArgs.size() && mArgs[mPos] == name) {
            ++mPos;
            return true;
        }
        return false;
    }
    std::string value(const std::string& name) {
        if (mPos >= mArgs.size()) {
            mError = name + " needs a value";
            return {};
        }
        return mArgs[mPos++];
    }
    long long integer(const std::string& name, long long lo, long long hi) {
        const std::string v = value(name);
        if (!mError.empty()) return lo;
        errno = 0;
        char* end = nullptr;
        const long long x = std::strtoll(v.c_str(), &end, 10);
        if (errno || end == v.c_str() || *end || x < lo || x > hi) {
            mError = name + " expects an integer in " + std::to_string(lo) + ".." +
                     std::to_string(hi) + ", got '" + v + "'";
            return lo;
        }
        return x;
    }
    bool done() const { return mPos >= mArgs.size(); }
    const std::string& peek() const { return mArgs[mPos]; }
    std::string next() { return mArgs[mPos++]; }
    bool ok() const { return mError.empty(); }
    const std::string& error() const { return mError; }
    void fail(const std::string& e) {
        if (mError.empty()) mError = e;
    }
    /// The value of `name`, which must be one of `allowed` (else an error naming them).
    std::string choice(const std::string& name, std::initializer_list<const char*> allowed) {
        const std::string v = value(name);
        if (!mError.empty()) return v;
        std::string list;
        size_t k = 0;
        for (const char* a : allowed) {
            if (v == a) return v;
            list.append(k == 0 ? "" : k + 1 == allowed.size() ? " or " : ", ").append(a);
            ++k;
        }
        fail(name + " expects " + list + ", got '" + v + "'");
        return v;
    }

private:
    std::vector<std::string> mArgs;
    size_t mPos = 0;
    std::string mError;
};

} // namespace crowd::app

// Scenario file format (version 1): JSON text -> Scenario, every error collected, and back.
// The format is documented in scenarios/README.md and described by scenarios/schema.json.
#include "sim/scenario.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cassert>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <utility>

namespace crowd::sim {

int findMbti(std::string_view type) {
    for (size_t i = 0; i < kMbtiTypes.size(); ++i)
        if (type == kMbtiTypes[i])
            return static_cast<int>(i);
    return -1;
}

int Scenario::findLocation(const std::string& locationName) const {
    for (size_t i = 0; i < locations.size(); ++i)
        if (locations[i].name == locationName)
            return static_cast<int>(i);
    return -1;
}

int Scenario::findAgent(int id) const {
    // Loaded scenarios are ordered by id: bisect. A scene built in code may not be, so a
    // miss falls back to a scan (a hand-written bisection, as std::lower_bound requires order).
    size_t lo = 0, hi = agents.size();
    while (lo < hi) {
        const size_t mid = lo + (hi - lo) / 2;
        if (agents[mid].id < id)
            lo = mid + 1;
        else
            hi = mid;
    }
    if (lo < agents.size() && agents[lo].id == id)
        return static_cast<int>(lo);
    for (size_t i = 0; i < agents.size(); ++i)
        if (agents[i].id == id)
            return static_cast<int>(i);
    return -1;
}

std::string ScenarioError::text() const {
    std::string out;
    if (!file.empty())
        out += file + ": ";
    if (!pointer.empty())
        out += pointer + ": ";
    return out + message;
}

namespace {

// Ordered so that unknown keys are reported, and files written, in a readable order.
using Json = nlohmann::ordered_json;

constexpr int64_t kIntMax = std::numeric_limits<int>::max();
constexpr double kInf = std::numeric_limits<double>::infinity();

// ---------------------------------------------------------------------------------------
// Formatting helpers.

std::string escapeToken(std::string_view token) {
    std::string out;
    for (char c : token) {
        if (c == '~')
            out += "~0";
        else if (c == '/')
            out += "~1";
        else
            out += c;
    }
    return out;
}

std::string at(const std::string& pointer, std::string_view key) {
    return pointer + "/" + escapeToken(key);
}

std::string at(const std::string& pointer, size_t index) {
    return pointer + "/" + std::to_string(index);
}

/// Shortest text that reads back as the same double; plain decimals where they are short.
std::string formatNumber(double v) {
    char buf[64];
    const double a = std::fabs(v);
    const bool fixed = v == 0.0 || (a >= 1e-6 && a < 1e16);
    auto r = fixed ? std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed)
                   : std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, r.ptr);
}

/// Same for a stored float: 0.1f prints as 0.1, not as its double expansion.
std::string formatFloat(float v) {
    char buf[64];
    const float a = std::fabs(v);
    const bool fixed = v == 0.0f || (a >= 1e-6f && a < 1e16f);
    auto r = fixed ? std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed)
                   : std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, r.ptr);
}

std::string formatVec2(Vec2 v) {
    return "[" + formatFloat(v.x) + ", " + formatFloat(v.y) + "]";
}

std::string formatRect(const Rect& r) {
    return formatVec2(r.min) + ".." + formatVec2(r.max);
}

/// JSON string literal; invalid UTF-8 (possible in names set from code) is replaced, not thrown.
std::string quote(std::string_view s) {
    return Json(std::string(s)).dump(-1, ' ', false, Json::error_handler_t::replace);
}

/// A value as it appears in the file, short enough for an error message. `markFloat` shows
/// an integral float as 1.0, for messages that expect an integer.
std::string describe(const Json& v, bool markFloat = false) {
    switch (v.type()) {
    case Json::value_t::null:
        return "null";
    case Json::value_t::boolean:
        return v.get<bool>() ? "true" : "false";
    case Json::value_t::number_integer:
    case Json::value_t::number_unsigned:
        return v.dump();
    case Json::value_t::number_float: {
        std::string text = formatNumber(v.get<double>());
        if (markFloat && text.find_first_of(".e") == std::string::npos)
            text += ".0";
        return text;
    }
    case Json::value_t::string: {
        std::string s = v.get<std::string>();
        constexpr size_t kMax = 40;
        if (s.size() <= kMax)
            return quote(s);
        size_t cut = kMax;
        while (cut > 0 && (static_cast<unsigned char>(s[cut]) & 0xC0) == 0x80)
            --cut; // whole UTF-8 chars
        return quote(s.substr(0, cut) + "...");
    }
    case Json::value_t::array:
        if (v.empty())
            return "an empty array";
        return "an array of " + std::to_string(v.size()) +
               (v.size() == 1 ? " element" : " elements");
    case Json::value_t::object:
        return "an object";
    default:
        return "an unsupported value";
    }
}

// Optimal string alignment distance (a transposition counts as one edit), case-insensitive.
size_t editDistance(std::string_view a, std::string_view b) {
    auto lower = [](char c) {
        return (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c;
    };
    const size_t n = a.size(), m = b.size();
    std::vector<std::vector<size_t>> d(n + 1, std::vector<size_t>(m + 1));
    for (size_t i = 0; i <= n; ++i)
        d[i][0] = i;
    for (size_t j = 0; j <= m; ++j)
        d[0][j] = j;
    for (size_t i = 1; i <= n; ++i) {
        for (size_t j = 1; j <= m; ++j) {
            const size_t cost = lower(a[i - 1]) == lower(b[j - 1]) ? 0 : 1;
            d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
            if (i > 1 && j > 1 && lower(a[i - 1]) == lower(b[j - 2]) &&
                lower(a[i - 2]) == lower(b[j - 1]))
                d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
        }
    }
    return d[n][m];
}

/// The candidate closest to `word`, if it is close enough to be a plausible typo.
template <class Range>
std::optional<std::string> closest(std::string_view word, const Range& candidates) {
    std::optional<std::string> best;
    size_t bestDistance = std::numeric_limits<size_t>::max();
    for (const auto& c : candidates) {
        const std::string_view cand(c);
        const size_t limit = std::max<size_t>(1, cand.size() / 3);
        if (word.size() > cand.size() + limit || cand.size() > word.size() + limit)
            continue;
        const size_t dist = editDistance(word, cand);
        if (dist <= limit && dist < bestDistance) {
            best = std::string(cand);
            bestDistance = dist;
        }
    }
    return best;
}

template <class Range> std::string quotedList(const Range& items) {
    std::string out;
    for (const auto& item : items) {
        if (!out.empty())
            out += ", ";
        out += quote(std::string_view(item));
    }
    return out;
}

/// Converts a float to the shortest decimal that reads back as the same float, so that files
/// we write show 0.1 rather than 0.10000000149011612 and still round-trip exactly.
double floatToJson(float f) {
    char buf[64];
    auto r = std::to_chars(buf, buf + sizeof buf, f);
    double d = 0.0;
    std::from_chars(buf, r.ptr, d);
    return d;
}

// ---------------------------------------------------------------------------------------
// Deterministic random numbers (identical on every platform and standard library).

uint64_t mix64(uint64_t z) {
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
}

/// splitmix64 (Steele, Lea, Flood 2014).
class SplitMix64 {
  public:
    explicit SplitMix64(uint64_t seed) : mState(seed) {}
    uint64_t next() {
        mState += 0x9e3779b97f4a7c15ull;
        return mix64(mState);
    }
    /// Uniform in [0, 1) with 53 random bits.
    double unit() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
    /// Uniform in 0..n-1 (n < 2^32), by multiply-shift.
    uint32_t below(uint32_t n) { return static_cast<uint32_t>(((next() >> 32) * n) >> 32); }

  private:
    uint64_t mState;
};

// Stream tags keep the draws of different purposes independent.
constexpr uint64_t kStreamSpawnGroup = 0x53504157'4e475250ull; // "SPAWNGRP"
constexpr uint64_t kStreamAgentMbti = 0x4147454e'544d4254ull;  // "AGENTMBT"

uint64_t streamSeed(uint64_t seed, uint64_t stream, uint64_t index) {
    return mix64(mix64(seed ^ stream) + index);
}

// ---------------------------------------------------------------------------------------
// Reading with error collection.

/// Numeric limit for messages and checks; `loOpen` makes the lower bound exclusive.
struct Limit {
    double lo = -kInf;
    double hi = kInf;
    bool loOpen = false;

    bool contains(double v) const {
        return std::isfinite(v) && (loOpen ? v > lo : v >= lo) && v <= hi;
    }
    std::string text() const {
        const bool hasLo = lo > -kInf, hasHi = hi < kInf;
        if (hasLo && hasHi && !loOpen)
            return " in " + formatNumber(lo) + ".." + formatNumber(hi);
        if (hasLo && hasHi)
            return " > " + formatNumber(lo) + " and <= " + formatNumber(hi);
        if (hasLo)
            return (loOpen ? " > " : " >= ") + formatNumber(lo);
        if (hasHi)
            return " <= " + formatNumber(hi);
        return "";
    }
};

constexpr Limit kCoordinate{-kCoordinateLimit, kCoordinateLimit};

class Reader {
  public:
    Reader(const std::string& file, std::vector<ScenarioError>& errors)
        : mFile(file), mErrors(errors) {}

    void error(std::string pointer, std::string message) {
        mErrors.push_back({mFile, std::move(pointer), std::move(message)});
    }
    size_t errorCount() const { return mErrors.size(); }

    /// Checks that `v` is an object with only `allowed` keys; false if it is not an object.
    bool object(const Json& v, const std::string& pointer,
                const std::vector<std::string_view>& allowed) {
        if (!v.is_object()) {
            error(pointer, "expected an object, got " + describe(v));
            return false;
        }
        for (auto it = v.begin(); it != v.end(); ++it) {
            const std::string& key = it.key();
            if (std::find(allowed.begin(), allowed.end(), key) != allowed.end())
                continue;
            if (auto guess = closest(key, allowed))
                error(at(pointer, key), "unknown key; did you mean " + quote(*guess) + "?");
            else
                error(at(pointer, key), "unknown key; allowed keys are " + quotedList(allowed));
        }
        return true;
    }

    /// Checks that `v` is an array; reports otherwise.
    bool array(const Json& v, const std::string& pointer, std::string_view what = "an array") {
        if (v.is_array())
            return true;
        error(pointer, "expected " + std::string(what) + ", got " + describe(v));
        return false;
    }

    static const Json* find(const Json& obj, std::string_view key) {
        auto it = obj.find(std::string(key));
        return it == obj.end() ? nullptr : &*it;
    }

    const Json* require(const Json& obj, const std::string& pointer, std::string_view key) {
        const Json* v = find(obj, key);
        if (!v)
            error(pointer, "missing required key " + quote(key));
        return v;
    }

    std::optional<int64_t> integer(const Json& v, const std::string& pointer, int64_t lo,
                                   int64_t hi, std::string_view what = "an integer") {
        const std::string expected =
            std::string(what) + " in " + std::to_string(lo) + ".." + std::to_string(hi);
        if (v.is_number_unsigned()) {
            const uint64_t u = v.get<uint64_t>();
            // hi >= 0 for every caller; an unsigned value is >= 0 >= lo when lo <= 0.
            if (u <= static_cast<uint64_t>(hi) && (lo <= 0 || u >= static_cast<uint64_t>(lo)))
                return static_cast<int64_t>(u);
        } else if (v.is_number_integer()) {
            const int64_t i = v.get<int64_t>();
            if (i >= lo && i <= hi)
                return i;
        }
        error(pointer, "expected " + expected + ", got " + describe(v, true));
        return std::nullopt;
    }

    std::optional<double> number(const Json& v, const std::string& pointer, Limit limit) {
        if (v.is_number()) {
            const double d = v.get<double>();
            if (limit.contains(d))
                return d;
        }
        error(pointer, "expected a number" + limit.text() + ", got " + describe(v));
        return std::nullopt;
    }

    std::optional<std::string> string(const Json& v, const std::string& pointer,
                                      bool nonEmpty = false) {
        if (v.is_string() && !(nonEmpty && v.get_ref<const std::string&>().empty()))
            return v.get<std::string>();
        error(pointer, std::string(nonEmpty ? "expected a non-empty string" : "expected a string") +
                           ", got " + describe(v));
        return std::nullopt;
    }

    std::optional<bool> boolean(const Json& v, const std::string& pointer) {
        if (v.is_boolean())
            return v.get<bool>();
        error(pointer, "expected true or false, got " + describe(v));
        return std::nullopt;
    }

    std::optional<Vec2> vec2(const Json& v, const std::string& pointer, Limit limit = kCoordinate) {
        if (!v.is_array() || v.size() != 2) {
            error(pointer, "expected [x, y], an array of 2 numbers, got " + describe(v));
            return std::nullopt;
        }
        auto x = number(v[0], at(pointer, 0), limit);
        auto y = number(v[1], at(pointer, 1), limit);
        if (!x || !y)
            return std::nullopt;
        return Vec2{static_cast<float>(*x), static_cast<float>(*y)};
    }

    std::optional<Rect> rect(const Json& v, const std::string& pointer) {
        if (!object(v, pointer, {"min", "max"}))
            return std::nullopt;
        const Json* jmin = require(v, pointer, "min");
        const Json* jmax = require(v, pointer, "max");
        std::optional<Vec2> lo, hi;
        if (jmin)
            lo = vec2(*jmin, at(pointer, "min"));
        if (jmax)
            hi = vec2(*jmax, at(pointer, "max"));
        if (!lo || !hi)
            return std::nullopt;
        // Compared as stored (float), so a file we write reads back the same.
        if (!(hi->x > lo->x && hi->y > lo->y)) {
            error(pointer, "expected max > min on both axes, got min " + formatVec2(*lo) +
                               ", max " + formatVec2(*hi));
            return std::nullopt;
        }
        return Rect{*lo, *hi};
    }

    // Optional fields: read when present, keep the default otherwise.
    void intField(const Json& obj, const std::string& pointer, std::string_view key, int64_t lo,
                  int64_t hi, int& out) {
        if (const Json* v = find(obj, key))
            if (auto r = integer(*v, at(pointer, key), lo, hi))
                out = static_cast<int>(*r);
    }
    void floatField(const Json& obj, const std::string& pointer, std::string_view key, Limit limit,
                    float& out) {
        if (const Json* v = find(obj, key))
            if (auto r = number(*v, at(pointer, key), limit))
                out = static_cast<float>(*r);
    }
    void boolField(const Json& obj, const std::string& pointer, std::string_view key, bool& out) {
        if (const Json* v = find(obj, key))
            if (auto r = boolean(*v, at(pointer, key)))
                out = *r;
    }
    void stringField(const Json& obj, const std::string& pointer, std::string_view key,
                     std::string& out) {
        if (const Json* v = find(obj, key))
            if (auto r = string(*v, at(pointer, key)))
                out = std::move(*r);
    }

  private:
    const std::string& mFile;
    std::vector<ScenarioError>& mErrors;
};

bool inside(const Rect& bounds, Vec2 p) {
    return p.x >= bounds.min.x && p.x <= bounds.max.x && p.y >= bounds.min.y && p.y <= bounds.max.y;
}

bool inside(const Rect& bounds, const Rect& r) {
    return inside(bounds, r.min) && inside(bounds, r.max);
}

// ---------------------------------------------------------------------------------------
// The sections of the file.

void readSteering(Reader& rd, const Json& v, const std::string& p, SteeringParams& out) {
    if (!rd.object(v, p,
                   {"path_following", "avoidance", "cohesion", "alignment", "separation",
                    "max_force", "max_speed"}))
        return;
    rd.floatField(v, p, "path_following", {0, 5}, out.pathFollowing);
    rd.floatField(v, p, "avoidance", {0, 5}, out.avoidance);
    rd.floatField(v, p, "cohesion", {0, 5}, out.cohesion);
    rd.floatField(v, p, "alignment", {0, 5}, out.alignment);
    rd.floatField(v, p, "separation", {0, 5}, out.separation);
    rd.floatField(v, p, "max_force", {0.1, 20}, out.maxForce);
    rd.floatField(v, p, "max_speed", {0, 3}, out.maxSpeed);
}

void readBody(Reader& rd, const Json& v, const std::string& p, BodyParams& out) {
    if (!rd.object(v, p, {"radius", "preferred_speed"}))
        return;
    rd.floatField(v, p, "radius", {0.1, 0.5}, out.radius);
    rd.floatField(v, p, "preferred_speed", {0, 3}, out.preferredSpeed);
}

void readParameters(Reader& rd, const Json& v, const std::string& p, Parameters& out) {
    if (!rd.object(v, p,
                   {"fps", "decision_interval", "history_length", "dialog_radius", "group_max",
                    "seed", "path_budget"}))
        return;
    rd.intField(v, p, "fps", 10, 240, out.fps);
    rd.intField(v, p, "decision_interval", 1, 100000, out.decisionInterval);
    rd.intField(v, p, "history_length", 1, 1000, out.historyLength);
    rd.floatField(v, p, "dialog_radius", {0.1, 10}, out.dialogRadius);
    rd.intField(v, p, "group_max", 2, 32, out.groupMax);
    // Seeds stop at 2^63-1: the range of --seed, and what common JSON tools read exactly.
    if (const Json* s = Reader::find(v, "seed"))
        if (auto seed = rd.integer(*s, at(p, "seed"), 0, std::numeric_limits<int64_t>::max()))
            out.seed = static_cast<uint64_t>(*seed);
    rd.intField(v, p, "path_budget", 1, 100000, out.pathBudget);
}

/// Names seen so far in one list, to report duplicates where the second one stands.
class UniqueNames {
  public:
    explicit UniqueNames(std::string what) : mWhat(std::move(what)) {}
    void add(Reader& rd, const std::string& name, const std::string& pointer) {
        auto [it, fresh] = mSeen.emplace(name, pointer);
        if (!fresh)
            rd.error(pointer, mWhat + " " + quote(name) + " is already defined at " + it->second);
    }

  private:
    std::string mWhat;
    std::map<std::string, std::string> mSeen;
};

struct EnvironmentInfo {
    bool boundsOk = false;
    std::vector<std::string> locationNames; ///< Every syntactically valid name, in file order.
};

void readEnvironment(Reader& rd, const Json& v, const std::string& p, Scenario& s,
                     EnvironmentInfo& info) {
    if (!rd.object(v, p, {"description", "bounds", "floor", "walls", "obstacles", "locations"}))
        return;
    rd.stringField(v, p, "description", s.environmentText);
    if (const Json* b = rd.require(v, p, "bounds")) {
        if (auto r = rd.rect(*b, at(p, "bounds"))) {
            s.bounds = *r;
            info.boundsOk = true;
        }
    }
    const std::string boundsText = formatRect(s.bounds);
    auto checkInside = [&](Vec2 point, const std::string& pointer, std::string_view what) {
        if (info.boundsOk && !inside(s.bounds, point))
            rd.error(pointer, std::string(what) + " " + formatVec2(point) + " is outside bounds " +
                                  boundsText);
    };

    if (const Json* floor = Reader::find(v, "floor"); floor && rd.array(*floor, at(p, "floor"))) {
        for (size_t i = 0; i < floor->size(); ++i) {
            const std::string fp = at(at(p, "floor"), i);
            if (auto r = rd.rect((*floor)[i], fp)) {
                if (info.boundsOk && !inside(s.bounds, *r))
                    rd.error(fp, "rect " + formatRect(*r) + " is not inside bounds " + boundsText);
                s.floor.push_back(*r);
            }
        }
    }

    if (const Json* walls = Reader::find(v, "walls"); walls && rd.array(*walls, at(p, "walls"))) {
        for (size_t i = 0; i < walls->size(); ++i) {
            const Json& w = (*walls)[i];
            const std::string wp = at(at(p, "walls"), i);
            if (!rd.object(w, wp, {"name", "points", "thickness", "height"}))
                continue;
            Wall wall;
            rd.stringField(w, wp, "name", wall.name);
            if (const Json* pts = rd.require(w, wp, "points")) {
                const std::string pp = at(wp, "points");
                if (!pts->is_array() || pts->size() < 2) {
                    rd.error(pp, "expected an array of at least 2 points [x, y], got " +
                                     describe(*pts));
                } else {
                    for (size_t k = 0; k < pts->size(); ++k) {
                        if (auto pt = rd.vec2((*pts)[k], at(pp, k))) {
                            checkInside(*pt, at(pp, k), "point");
                            wall.points.push_back(*pt);
                        }
                    }
                }
            }
            rd.floatField(w, wp, "thickness", {0.01, 5}, wall.thickness);
            rd.floatField(w, wp, "height", {0.1, 20}, wall.height);
            s.walls.push_back(std::move(wall));
        }
    }

    if (const Json* obs = Reader::find(v, "obstacles"); obs && rd.array(*obs, at(p, "obstacles"))) {
        UniqueNames names("obstacle");
        for (size_t i = 0; i < obs->size(); ++i) {
            const Json& o = (*obs)[i];
            const std::string op = at(at(p, "obstacles"), i);
            if (!rd.object(o, op, {"name", "center", "size", "rotation", "height"}))
                continue;
            Obstacle ob;
            if (const Json* n = rd.require(o, op, "name"))
                if (auto name = rd.string(*n, at(op, "name"), true)) {
                    names.add(rd, *name, at(op, "name"));
                    ob.name = *name;
                }
            if (const Json* c = rd.require(o, op, "center"))
                if (auto center = rd.vec2(*c, at(op, "center"))) {
                    checkInside(*center, at(op, "center"), "center");
                    ob.center = *center;
                }
            if (const Json* sz = rd.require(o, op, "size"))
                if (auto size = rd.vec2(*sz, at(op, "size"), Limit{0, kCoordinateLimit, true}))
                    ob.size = *size;
            rd.floatField(o, op, "rotation", {-360, 360}, ob.rotation);
            rd.floatField(o, op, "height", {0.05, 20}, ob.height);
            s.obstacles.push_back(std::move(ob));
        }
    }

    if (const Json* locs = Reader::find(v, "locations");
        locs && rd.array(*locs, at(p, "locations"))) {
        UniqueNames names("location");
        for (size_t i = 0; i < locs->size(); ++i) {
            const Json& l = (*locs)[i];
            const std::string lp = at(at(p, "locations"), i);
            if (!rd.object(l, lp, {"name", "position", "radius", "description", "exit"}))
                continue;
            Location loc;
            if (const Json* n = rd.require(l, lp, "name"))
                if (auto name = rd.string(*n, at(lp, "name"), true)) {
                    names.add(rd, *name, at(lp, "name"));
                    loc.name = *name;
                    info.locationNames.push_back(*name);
                }
            if (const Json* pos = rd.require(l, lp, "position"))
                if (auto position = rd.vec2(*pos, at(lp, "position"))) {
                    checkInside(*position, at(lp, "position"), "position");
                    loc.position = *position;
                }
            rd.floatField(l, lp, "radius", {0.1, 50}, loc.radius);
            rd.stringField(l, lp, "description", loc.description);
            rd.boolField(l, lp, "exit", loc.exit);
            s.locations.push_back(std::move(loc));
        }
    }
}

/// A reference to an agent id or location name, resolved once everything has been read.
template <class T> struct Ref {
    T value;
    std::string pointer;
};

struct PendingAgent {
    AgentDef def;
    std::string pointer;
    bool idOk = false;
    bool mbtiGiven = false;
    std::vector<Ref<int>> friends;
    std::vector<Ref<int>> cohesion;
    std::optional<Ref<std::string>> goal;
};

struct PendingGroup {
    std::string pointer;
    int count = 0;
    int firstId = 0;
    bool idsOk = false;
    std::string namePrefix = "Agent";
    std::string role = "visitor";
    bool mobile = true;
    Rect area;
    std::array<double, 16> mbtiWeights{};
    std::vector<Ref<std::string>> goals;
    SteeringParams steering;
    BodyParams body;
};

constexpr std::string_view kAgentIdText = "an agent id, an integer";

std::vector<Ref<int>> readIdList(Reader& rd, const Json& obj, const std::string& p,
                                 std::string_view key) {
    std::vector<Ref<int>> out;
    const Json* list = Reader::find(obj, key);
    const std::string lp = at(p, key);
    if (!list || !rd.array(*list, lp, "an array of agent ids"))
        return out;
    for (size_t i = 0; i < list->size(); ++i)
        if (auto id = rd.integer((*list)[i], at(lp, i), 0, kIntMax, kAgentIdText))
            out.push_back({static_cast<int>(*id), at(lp, i)});
    return out;
}

std::optional<int> readMbtiName(Reader& rd, const Json& v, const std::string& p) {
    if (v.is_string()) {
        const int m = findMbti(v.get_ref<const std::string&>());
        if (m >= 0)
            return m;
        if (auto guess = closest(v.get_ref<const std::string&>(), kMbtiTypes)) {
            rd.error(p, "expected one of the 16 MBTI types, got " + describe(v) +
                            "; did you mean " + quote(*guess) + "?");
            return std::nullopt;
        }
    }
    rd.error(p, "expected one of the 16 MBTI types (" + quotedList(kMbtiTypes) + "), got " +
                    describe(v));
    return std::nullopt;
}

void readAgent(Reader& rd, const Json& a, const std::string& p, const Scenario& s,
               const EnvironmentInfo& env, PendingAgent& out) {
    out.pointer = p;
    out.def.role = "visitor";
    out.def.steering = s.steeringDefaults;
    out.def.body = s.bodyDefaults;
    if (!rd.object(a, p,
                   {"id", "name", "role", "mobile", "mbti", "friends", "goal", "position",
                    "steering", "cohesion_neighbours", "body"}))
        return;
    if (const Json* id = rd.require(a, p, "id"))
        if (auto v = rd.integer(*id, at(p, "id"), 0, kIntMax)) {
            out.def.id = static_cast<int>(*v);
            out.idOk = true;
        }
    out.def.name = "Agent " + std::to_string(out.def.id);
    rd.stringField(a, p, "name", out.def.name);
    rd.stringField(a, p, "role", out.def.role);
    rd.boolField(a, p, "mobile", out.def.mobile);
    if (const Json* m = Reader::find(a, "mbti")) {
        if (auto v = readMbtiName(rd, *m, at(p, "mbti"))) {
            out.def.mbti = *v;
            out.mbtiGiven = true;
        }
    }
    out.friends = readIdList(rd, a, p, "friends");
    if (const Json* g = Reader::find(a, "goal"); g && !g->is_null()) {
        if (g->is_string())
            out.goal = Ref<std::string>{g->get<std::string>(), at(p, "goal")};
        else
            rd.error(at(p, "goal"), "expected a location name or null, got " + describe(*g));
    }
    if (const Json* pos = rd.require(a, p, "position"))
        if (auto v = rd.vec2(*pos, at(p, "position"))) {
            if (env.boundsOk && !inside(s.bounds, *v))
                rd.error(at(p, "position"), "position " + formatVec2(*v) + " is outside bounds " +
                                                formatRect(s.bounds));
            out.def.position = *v;
        }
    if (const Json* st = Reader::find(a, "steering"))
        readSteering(rd, *st, at(p, "steering"), out.def.steering);
    out.cohesion = readIdList(rd, a, p, "cohesion_neighbours");
    if (const Json* b = Reader::find(a, "body"))
        readBody(rd, *b, at(p, "body"), out.def.body);
}

void readSpawnGroup(Reader& rd, const Json& g, const std::string& p, const Scenario& s,
                    const EnvironmentInfo& env, PendingGroup& out) {
    out.pointer = p;
    out.steering = s.steeringDefaults;
    out.body = s.bodyDefaults;
    out.mbtiWeights.fill(1.0);
    if (!rd.object(g, p,
                   {"count", "first_id", "name_prefix", "role", "mobile", "area", "mbti", "goals",
                    "steering", "body"}))
        return;
    std::optional<int64_t> count, first;
    if (const Json* c = rd.require(g, p, "count"))
        count = rd.integer(*c, at(p, "count"), 1, 100000);
    if (const Json* f = rd.require(g, p, "first_id"))
        first = rd.integer(*f, at(p, "first_id"), 0, kIntMax);
    if (count && first) {
        if (*first + *count - 1 > kIntMax) {
            rd.error(at(p, "first_id"), "ids " + std::to_string(*first) + ".." +
                                            std::to_string(*first + *count - 1) +
                                            " go past the largest id " + std::to_string(kIntMax));
        } else {
            out.count = static_cast<int>(*count);
            out.firstId = static_cast<int>(*first);
            out.idsOk = true;
        }
    }
    rd.stringField(g, p, "name_prefix", out.namePrefix);
    rd.stringField(g, p, "role", out.role);
    rd.boolField(g, p, "mobile", out.mobile);
    if (const Json* a = rd.require(g, p, "area"))
        if (auto r = rd.rect(*a, at(p, "area"))) {
            if (env.boundsOk && !inside(s.bounds, *r))
                rd.error(at(p, "area"), "rect " + formatRect(*r) + " is not inside bounds " +
                                            formatRect(s.bounds));
            out.area = *r;
        }
    if (const Json* m = Reader::find(g, "mbti")) {
        const std::string mp = at(p, "mbti");
        if (m->is_object()) {
            out.mbtiWeights.fill(0.0);
            const size_t before = rd.errorCount();
            rd.object(*m, mp, std::vector<std::string_view>(kMbtiTypes.begin(), kMbtiTypes.end()));
            double total = 0.0;
            for (auto it = m->begin(); it != m->end(); ++it) {
                const int type = findMbti(it.key());
                if (type < 0)
                    continue;
                if (auto w = rd.number(it.value(), at(mp, it.key()), Limit{0, 1e9})) {
                    out.mbtiWeights[static_cast<size_t>(type)] = *w;
                    total += *w;
                }
            }
            if (rd.errorCount() == before && !(total > 0.0))
                rd.error(mp, "expected at least one MBTI weight > 0");
        } else if (!(m->is_string() && m->get_ref<const std::string&>() == "uniform")) {
            rd.error(mp,
                     "expected \"uniform\" or an object of MBTI type weights, got " + describe(*m));
        }
    }
    if (const Json* gl = Reader::find(g, "goals");
        gl && rd.array(*gl, at(p, "goals"), "an array of location names")) {
        for (size_t i = 0; i < gl->size(); ++i)
            if (auto name = rd.string((*gl)[i], at(at(p, "goals"), i)))
                out.goals.push_back({*name, at(at(p, "goals"), i)});
    }
    if (const Json* st = Reader::find(g, "steering"))
        readSteering(rd, *st, at(p, "steering"), out.steering);
    if (const Json* b = Reader::find(g, "body"))
        readBody(rd, *b, at(p, "body"), out.body);
}

// ---------------------------------------------------------------------------------------
// Cross references.

/// Where ids come from: one explicit agent or one spawn group (a range of ids).
struct IdSource {
    std::string pointer; ///< "/agents/i/id" or "/spawn_groups/g/first_id".
    std::string label;   ///< How the other side of a collision names it.
    bool group = false;
    int first = 0;
    int count = 1;
};

/// Reports id collisions; returns the sorted list of distinct ids.
std::vector<int> checkIds(Reader& rd, const std::vector<IdSource>& sources) {
    std::vector<std::pair<int, size_t>> ids; // (id, source index)
    for (size_t s = 0; s < sources.size(); ++s)
        for (int k = 0; k < sources[s].count; ++k)
            ids.emplace_back(sources[s].first + k, s);
    std::sort(ids.begin(), ids.end());
    std::set<std::pair<size_t, size_t>> reported;
    std::vector<int> distinct;
    for (size_t i = 0; i < ids.size();) {
        size_t j = i;
        const size_t owner = ids[i].second;
        while (j < ids.size() && ids[j].first == ids[i].first) {
            const size_t src = ids[j].second;
            // Earlier sources own the id; agents come before spawn groups, so group errors
            // point at the group.
            if (src != owner && reported.emplace(src, owner).second) {
                const IdSource& me = sources[src];
                const std::string id = std::to_string(ids[i].first);
                if (me.group)
                    rd.error(me.pointer, "ids " + std::to_string(me.first) + ".." +
                                             std::to_string(me.first + me.count - 1) +
                                             " include id " + id + ", already used by " +
                                             sources[owner].label);
                else
                    rd.error(me.pointer,
                             "id " + id + " is already used by " + sources[owner].label);
            }
            ++j;
        }
        distinct.push_back(ids[i].first);
        i = j;
    }
    return distinct;
}

void checkIdRefs(Reader& rd, const std::vector<Ref<int>>& refs, const std::vector<int>& ids,
                 const PendingAgent& a, std::string_view selfText) {
    std::map<int, std::string> seen;
    for (const Ref<int>& r : refs) {
        if (!std::binary_search(ids.begin(), ids.end(), r.value))
            rd.error(r.pointer, "agent " + std::to_string(r.value) + " does not exist");
        else if (a.idOk && r.value == a.def.id)
            rd.error(r.pointer, std::string(selfText));
        else if (auto [it, fresh] = seen.emplace(r.value, r.pointer); !fresh)
            rd.error(r.pointer,
                     "agent " + std::to_string(r.value) + " is already listed at " + it->second);
    }
}

/// Location index for a goal name, reporting unknown names.
int resolveLocation(Reader& rd, const Ref<std::string>& ref, const Scenario& s,
                    const EnvironmentInfo& env) {
    const int index = s.findLocation(ref.value);
    if (index >= 0)
        return index;
    // A name may be valid while its location entry had other errors; that is reported there.
    if (std::find(env.locationNames.begin(), env.locationNames.end(), ref.value) !=
        env.locationNames.end())
        return -1;
    std::string msg = "location " + quote(ref.value) + " does not exist";
    if (auto guess = closest(ref.value, env.locationNames))
        msg += "; did you mean " + quote(*guess) + "?";
    else if (env.locationNames.empty())
        msg += "; the scenario defines no locations";
    rd.error(ref.pointer, msg);
    return -1;
}

int drawMbti(SplitMix64& rng, const std::array<double, 16>& weights) {
    double total = 0.0;
    for (double w : weights)
        total += w;
    const double target = rng.unit() * total;
    double sum = 0.0;
    int last = 0;
    for (size_t i = 0; i < weights.size(); ++i) {
        if (weights[i] <= 0.0)
            continue;
        sum += weights[i];
        last = static_cast<int>(i);
        if (target < sum)
            return last;
    }
    return last; // only reached through rounding at the very top
}

// ---------------------------------------------------------------------------------------
// Parsing JSON text.

std::pair<size_t, size_t> lineColumn(const std::string& text, size_t offset) {
    offset = std::min(offset, text.size());
    size_t line = 1, column = 1;
    for (size_t i = 0; i < offset; ++i) {
        if (text[i] == '\n') {
            ++line;
            column = 1;
        } else if ((static_cast<unsigned char>(text[i]) & 0xC0) != 0x80) { // count UTF-8 characters
            ++column;
        }
    }
    return {line, column};
}

/// First pass over the text: syntax errors with line and column, and duplicate keys (which
/// the DOM parser would silently merge). SAX, because nlohmann's callback parser is slow on
/// large arrays.
class SyntaxChecker {
  public:
    SyntaxChecker(const std::string& text, Reader& rd) : mText(text), mRd(rd) {}

    bool null() { return element(); }
    bool boolean(bool) { return element(); }
    bool number_integer(Json::number_integer_t) { return element(); }
    bool number_unsigned(Json::number_unsigned_t) { return element(); }
    bool number_float(Json::number_float_t, const std::string&) { return element(); }
    bool string(std::string&) { return element(); }
    bool binary(Json::binary_t&) { return element(); }
    bool start_object(std::size_t) { return open(false); }
    bool start_array(std::size_t) { return open(true); }
    bool end_object() { return close(); }
    bool end_array() { return close(); }
    bool key(std::string& key) {
        Frame& f = mStack.back();
        f.token = escapeToken(key);
        if (!f.keys.insert(key).second)
            mRd.error(pointer(), "duplicate key; each key may appear only once in an object");
        return true;
    }
    bool parse_error(std::size_t position, const std::string&,
                     const nlohmann::detail::exception& e) {
        // what() is "[json.exception.parse_error.101] parse error at line 1, column 2: syntax error
        // while parsing value - <detail>" or "[json.exception.out_of_range.406] <detail>"; keep
        // the detail and compute the position ourselves. position counts the characters read.
        std::string detail = e.what();
        if (auto c = detail.find(" - "); c != std::string::npos)
            detail = detail.substr(c + 3);
        else if (auto d = detail.find("] "); d != std::string::npos)
            detail = detail.substr(d + 2);
        auto [line, column] = lineColumn(mText, position > 0 ? position - 1 : 0);
        mRd.error("", std::string(e.id == 406 ? "invalid number" : "syntax error") + " at line " +
                          std::to_string(line) + ", column " + std::to_string(column) + ": " +
                          detail);
        return false;
    }

  private:
    struct Frame {
        bool isArray = false;
        size_t next = 0;
        std::string token;
        std::set<std::string> keys;
    };

    bool element() {
        if (!mStack.empty() && mStack.back().isArray)
            mStack.back().token = std::to_string(mStack.back().next++);
        return true;
    }
    bool open(bool isArray) {
        element();
        mStack.push_back({isArray, 0, {}, {}});
        return true;
    }
    bool close() {
        mStack.pop_back();
        return true;
    }
    std::string pointer() const {
        std::string p;
        for (const Frame& f : mStack)
            p += "/" + f.token;
        return p;
    }

    const std::string& mText;
    Reader& mRd;
    std::vector<Frame> mStack;
};

std::optional<Json> parseJson(const std::string& text, Reader& rd) {
    SyntaxChecker checker(text, rd);
    if (!Json::sax_parse(text, &checker, Json::input_format_t::json, true, false))
        return std::nullopt;
    try {
        return Json::parse(text);
    } catch (const Json::exception& e) {
        rd.error("",
                 std::string("invalid JSON: ") + e.what()); // the SAX pass should have caught it
        return std::nullopt;
    }
}

/// Pretty printer with 2-space indent that keeps short arrays of scalars ([x, y], friend
/// lists) on one line, which nlohmann's dump cannot.
void writePretty(const Json& v, std::string& out, int indent) {
    auto scalar = [](const Json& x) {
        return x.dump(-1, ' ', false, Json::error_handler_t::replace);
    };
    const std::string pad(static_cast<size_t>(indent + 2), ' ');
    const std::string closePad(static_cast<size_t>(indent), ' ');
    if (v.is_object()) {
        if (v.empty()) {
            out += "{}";
            return;
        }
        out += "{\n";
        bool first = true;
        for (auto it = v.begin(); it != v.end(); ++it) {
            if (!first)
                out += ",\n";
            first = false;
            out += pad + quote(it.key()) + ": ";
            writePretty(it.value(), out, indent + 2);
        }
        out += "\n" + closePad + "}";
    } else if (v.is_array()) {
        const bool flat =
            std::none_of(v.begin(), v.end(), [](const Json& x) { return x.is_structured(); });
        std::string line;
        if (flat) {
            for (const Json& x : v)
                line += (line.empty() ? "" : ", ") + scalar(x);
            if (line.size() <= 72) {
                out += "[" + line + "]";
                return;
            }
        }
        out += "[\n";
        for (size_t i = 0; i < v.size(); ++i) {
            if (i > 0)
                out += ",\n";
            out += pad;
            writePretty(v[i], out, indent + 2);
        }
        out += "\n" + closePad + "]";
    } else {
        out += scalar(v);
    }
}

Json vec2Json(Vec2 v) {
    return Json::array({floatToJson(v.x), floatToJson(v.y)});
}

Json rectJson(const Rect& r) {
    return Json{{"min", vec2Json(r.min)}, {"max", vec2Json(r.max)}};
}

Json steeringJson(const SteeringParams& s) {
    return Json{{"path_following", floatToJson(s.pathFollowing)},
                {"avoidance", floatToJson(s.avoidance)},
                {"cohesion", floatToJson(s.cohesion)},
                {"alignment", floatToJson(s.alignment)},
                {"separation", floatToJson(s.separation)},
                {"max_force", floatToJson(s.maxForce)},
                {"max_speed", floatToJson(s.maxSpeed)}};
}

Json bodyJson(const BodyParams& b) {
    return Json{{"radius", floatToJson(b.radius)},
                {"preferred_speed", floatToJson(b.preferredSpeed)}};
}

} // namespace

ScenarioLoad loadScenarioText(const std::string& text, const std::string& fileName,
                              int64_t seedOverride) {
    ScenarioLoad result;
    Reader rd(fileName, result.errors);
    auto fail = [&]() {
        result.ok = false;
        result.scenario = Scenario{};
        return std::move(result);
    };

    std::optional<Json> parsed = parseJson(text, rd);
    if (!parsed)
        return fail();
    const Json& root = *parsed;
    if (!root.is_object()) {
        rd.error("", "expected a JSON object at the top level, got " + describe(root));
        return fail();
    }

    Scenario s;
    rd.object(root, "",
              {"$schema", "version", "name", "description", "environment", "parameters",
               "steering_defaults", "body_defaults", "agents", "spawn_groups"});
    if (const Json* sc = Reader::find(root, "$schema"))
        rd.string(*sc, "/$schema");
    if (const Json* v = rd.require(root, "", "version")) {
        if (!v->is_number_integer() || v->get<int64_t>() != 1)
            rd.error("/version",
                     "expected 1 (the only version this program reads), got " + describe(*v, true));
    }
    if (const Json* n = rd.require(root, "", "name"))
        if (auto name = rd.string(*n, "/name"))
            s.name = *name;
    rd.stringField(root, "", "description", s.description);

    EnvironmentInfo env;
    if (const Json* e = rd.require(root, "", "environment"))
        readEnvironment(rd, *e, "/environment", s, env);
    if (const Json* p = Reader::find(root, "parameters"))
        readParameters(rd, *p, "/parameters", s.params);
    if (seedOverride >= 0)
        s.params.seed = static_cast<uint64_t>(seedOverride);
    if (const Json* st = Reader::find(root, "steering_defaults"))
        readSteering(rd, *st, "/steering_defaults", s.steeringDefaults);
    if (const Json* b = Reader::find(root, "body_defaults"))
        readBody(rd, *b, "/body_defaults", s.bodyDefaults);

    std::vector<PendingAgent> agents;
    if (const Json* list = Reader::find(root, "agents"); list && rd.array(*list, "/agents")) {
        agents.resize(list->size());
        for (size_t i = 0; i < list->size(); ++i)
            readAgent(rd, (*list)[i], at("/agents", i), s, env, agents[i]);
    }
    std::vector<PendingGroup> groups;
    if (const Json* list = Reader::find(root, "spawn_groups");
        list && rd.array(*list, "/spawn_groups")) {
        groups.resize(list->size());
        for (size_t i = 0; i < list->size(); ++i)
            readSpawnGroup(rd, (*list)[i], at("/spawn_groups", i), s, env, groups[i]);
    }

    // Total first: checking collisions enumerates every id.
    int64_t total = static_cast<int64_t>(agents.size());
    for (const PendingGroup& g : groups)
        total += g.count;
    if (total > kMaxAgents) {
        rd.error(groups.empty() ? "/agents" : "/spawn_groups",
                 "the scenario has " + std::to_string(total) + " agents; at most " +
                     std::to_string(kMaxAgents) + " are supported");
        return fail();
    }

    std::vector<IdSource> sources;
    for (const PendingAgent& a : agents)
        if (a.idOk)
            sources.push_back({a.pointer + "/id", a.pointer, false, a.def.id, 1});
    for (const PendingGroup& g : groups)
        if (g.idsOk)
            sources.push_back({g.pointer + "/first_id",
                               "spawn group " + g.pointer + " (ids " + std::to_string(g.firstId) +
                                   ".." + std::to_string(g.firstId + g.count - 1) + ")",
                               true, g.firstId, g.count});
    const std::vector<int> ids = checkIds(rd, sources);

    std::vector<int> goals(agents.size(), -1);
    for (size_t i = 0; i < agents.size(); ++i) {
        checkIdRefs(rd, agents[i].friends, ids, agents[i], "an agent cannot be its own friend");
        checkIdRefs(rd, agents[i].cohesion, ids, agents[i],
                    "an agent cannot be its own cohesion neighbour");
        if (agents[i].goal)
            goals[i] = resolveLocation(rd, *agents[i].goal, s, env);
    }
    std::vector<std::vector<int>> groupGoals(groups.size());
    for (size_t g = 0; g < groups.size(); ++g)
        for (const Ref<std::string>& ref : groups[g].goals)
            groupGoals[g].push_back(resolveLocation(rd, ref, s, env));

    if (!result.errors.empty())
        return fail();

    // Everything is valid: build the agent list. Friends hold ids until the final order is known.
    struct Built {
        AgentDef def;
        std::vector<int> friendIds, cohesionIds;
    };
    std::vector<Built> built;
    built.reserve(static_cast<size_t>(total));
    for (size_t i = 0; i < agents.size(); ++i) {
        Built b{agents[i].def, {}, {}};
        if (!agents[i].mbtiGiven) {
            SplitMix64 rng(
                streamSeed(s.params.seed, kStreamAgentMbti, static_cast<uint64_t>(b.def.id)));
            b.def.mbti = static_cast<int>(rng.below(16));
        }
        b.def.goal = goals[i];
        for (const Ref<int>& r : agents[i].friends)
            b.friendIds.push_back(r.value);
        for (const Ref<int>& r : agents[i].cohesion)
            b.cohesionIds.push_back(r.value);
        built.push_back(std::move(b));
    }
    for (size_t g = 0; g < groups.size(); ++g) {
        const PendingGroup& grp = groups[g];
        SplitMix64 rng(streamSeed(s.params.seed, kStreamSpawnGroup, g));
        const Rect& r = grp.area;
        for (int k = 0; k < grp.count; ++k) {
            Built b;
            b.def.id = grp.firstId + k;
            b.def.name = grp.namePrefix + " " + std::to_string(b.def.id);
            b.def.role = grp.role;
            b.def.mobile = grp.mobile;
            // Fixed draw order per agent: x, y, mbti, goal. Clamp: float rounding may reach past
            // max.
            const double ux = rng.unit(), uy = rng.unit();
            b.def.position.x = std::clamp(
                static_cast<float>(r.min.x + ux * (double(r.max.x) - r.min.x)), r.min.x, r.max.x);
            b.def.position.y = std::clamp(
                static_cast<float>(r.min.y + uy * (double(r.max.y) - r.min.y)), r.min.y, r.max.y);
            b.def.mbti = drawMbti(rng, grp.mbtiWeights);
            if (!groupGoals[g].empty())
                b.def.goal = groupGoals[g][rng.below(static_cast<uint32_t>(groupGoals[g].size()))];
            b.def.steering = grp.steering;
            b.def.body = grp.body;
            built.push_back(std::move(b));
        }
    }
    std::sort(built.begin(), built.end(),
              [](const Built& a, const Built& b) { return a.def.id < b.def.id; });
    s.agents.reserve(built.size());
    for (Built& b : built)
        s.agents.push_back(std::move(b.def));
    for (size_t i = 0; i < built.size(); ++i) {
        for (int id : built[i].friendIds)
            s.agents[i].friends.push_back(s.findAgent(id));
        for (int id : built[i].cohesionIds)
            s.agents[i].cohesionNeighbours.push_back(s.findAgent(id));
    }

    result.ok = true;
    result.scenario = std::move(s);
    return result;
}

ScenarioLoad loadScenarioFile(const std::string& path, int64_t seedOverride) {
    namespace fs = std::filesystem;
    std::error_code ec;
    auto failWith = [&](std::string message) {
        ScenarioLoad r;
        r.errors.push_back({path, "", std::move(message)});
        return r;
    };
    if (!fs::exists(path, ec))
        return failWith("file not found");
    if (fs::is_directory(path, ec))
        return failWith("is a directory, not a scenario file");
    std::ifstream in(path, std::ios::binary);
    if (!in)
        return failWith("cannot open file for reading");
    std::ostringstream text;
    text << in.rdbuf();
    if (in.bad())
        return failWith("error while reading the file");
    ScenarioLoad r = loadScenarioText(text.str(), path, seedOverride);
    if (r.ok)
        r.scenario.sourcePath = path;
    return r;
}

std::string scenarioToJson(const Scenario& s) {
    Json env;
    env["description"] = s.environmentText;
    env["bounds"] = rectJson(s.bounds);
    env["floor"] = Json::array();
    for (const Rect& r : s.floor)
        env["floor"].push_back(rectJson(r));
    env["walls"] = Json::array();
    for (const Wall& w : s.walls) {
        Json pts = Json::array();
        for (Vec2 p : w.points)
            pts.push_back(vec2Json(p));
        env["walls"].push_back(Json{{"name", w.name},
                                    {"points", pts},
                                    {"thickness", floatToJson(w.thickness)},
                                    {"height", floatToJson(w.height)}});
    }
    env["obstacles"] = Json::array();
    for (const Obstacle& o : s.obstacles)
        env["obstacles"].push_back(Json{{"name", o.name},
                                        {"center", vec2Json(o.center)},
                                        {"size", vec2Json(o.size)},
                                        {"rotation", floatToJson(o.rotation)},
                                        {"height", floatToJson(o.height)}});
    env["locations"] = Json::array();
    for (const Location& l : s.locations)
        env["locations"].push_back(Json{{"name", l.name},
                                        {"position", vec2Json(l.position)},
                                        {"radius", floatToJson(l.radius)},
                                        {"description", l.description},
                                        {"exit", l.exit}});

    const Parameters& p = s.params;
    Json params{{"fps", p.fps},
                {"decision_interval", p.decisionInterval},
                {"history_length", p.historyLength},
                {"dialog_radius", floatToJson(p.dialogRadius)},
                {"group_max", p.groupMax},
                {"seed", p.seed},
                {"path_budget", p.pathBudget}};

    auto agentIds = [&](const std::vector<int>& indices) {
        Json out = Json::array();
        for (int i : indices) {
            assert(i >= 0 && static_cast<size_t>(i) < s.agents.size() &&
                   "agent index out of range; store indices, not ids");
            out.push_back(s.agents[static_cast<size_t>(i)].id);
        }
        return out;
    };
    Json agents = Json::array();
    for (const AgentDef& a : s.agents) {
        assert(a.mbti >= 0 && a.mbti < 16 && "AgentDef::mbti must index kMbtiTypes");
        assert(a.goal < static_cast<int>(s.locations.size()) &&
               "AgentDef::goal must be -1 or a location index");
        Json j;
        j["id"] = a.id;
        j["name"] = a.name;
        j["role"] = a.role;
        j["mobile"] = a.mobile;
        j["mbti"] = kMbtiTypes[static_cast<size_t>(a.mbti)];
        j["friends"] = agentIds(a.friends);
        j["goal"] =
            a.goal >= 0 ? Json(s.locations[static_cast<size_t>(a.goal)].name) : Json(nullptr);
        j["position"] = vec2Json(a.position);
        j["steering"] = steeringJson(a.steering);
        j["cohesion_neighbours"] = agentIds(a.cohesionNeighbours);
        j["body"] = bodyJson(a.body);
        agents.push_back(std::move(j));
    }

    Json root;
    root["version"] = 1;
    root["name"] = s.name;
    root["description"] = s.description;
    root["environment"] = std::move(env);
    root["parameters"] = std::move(params);
    root["steering_defaults"] = steeringJson(s.steeringDefaults);
    root["body_defaults"] = bodyJson(s.bodyDefaults);
    root["agents"] = std::move(agents);
    std::string out;
    writePretty(root, out, 0);
    return out + "\n";
}

} // namespace crowd::sim

// Scenario file format (version 1): JSON text -> Scenario, every error collected, and back.
// The format is documented in scenarios/README.md and described by scenarios/schema.json.
#include "sim/scenario.h"
#include "gltf/gltf_env.h"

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
#include <unordered_map>
#include <utility>

namespace crowd::sim {

namespace {
// Index of the first element whose key equals `key`, or -1: the one linear lookup behind
// every find-by-name of the scenario.
template <class Range, class Key, class Get> int indexOf(const Range& items, const Key& key, Get get) {
    for (size_t i = 0; i < items.size(); ++i)
        if (get(items[i]) == key) return static_cast<int>(i);
    return -1;
}
} // namespace

int findMbti(std::string_view type) {
    return indexOf(kMbtiTypes, type, [](const char* t) { return std::string_view(t); });
}

int Scenario::findLocation(const std::string& locationName) const {
    return indexOf(locations, locationName, [](const Location& l) -> const std::string& { return l.name; });
}

int Scenario::findObject(const std::string& objectName) const {
    return indexOf(objects, objectName, [](const SceneObject& o) -> const std::string& { return o.name; });
}

int Scenario::findFact(const std::string& factKey) const {
    return indexOf(facts, factKey, [](const Fact& f) -> const std::string& { return f.key; });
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
constexpr Limit kObjectSize{0.01, 20};     ///< Each side of an object [m].
constexpr Limit kElevation{0, 20};         ///< Height of an object's centre above the floor [m].
constexpr Limit kTilt{0, 180};             ///< Tilt of an object's face from upright [degrees].
constexpr Limit kHearingRadius{0.1, 1000}; ///< Announcement range [m].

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
                   {"fps", "decision_interval", "decision_stagger", "history_length",
                    "dialog_radius", "group_max", "seed", "path_budget", "llm_model"}))
        return;
    rd.intField(v, p, "fps", 10, 240, out.fps);
    rd.intField(v, p, "decision_interval", 1, 100000, out.decisionInterval);
    rd.boolField(v, p, "decision_stagger", out.decisionStagger);
    rd.intField(v, p, "history_length", 1, 1000, out.historyLength);
    rd.floatField(v, p, "dialog_radius", {0.1, 10}, out.dialogRadius);
    rd.intField(v, p, "group_max", 2, 32, out.groupMax);
    // Seeds stop at 2^63-1: the range of --seed, and what common JSON tools read exactly.
    if (const Json* s = Reader::find(v, "seed"))
        if (auto seed = rd.integer(*s, at(p, "seed"), 0, std::numeric_limits<int64_t>::max()))
            out.seed = static_cast<uint64_t>(*seed);
    rd.intField(v, p, "path_budget", 1, 100000, out.pathBudget);
    rd.stringField(v, p, "llm_model", out.llmModel);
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
    std::vector<std::string> objectNames;   ///< Same for objects.
};

void readEnvironment(Reader& rd, const Json& v, const std::string& p, Scenario& s,
                     EnvironmentInfo& info) {
    if (!rd.object(
            v, p, {"description", "bounds", "floor", "walls", "obstacles", "locations", "objects", "gltf"}))
        return;
    rd.stringField(v, p, "description", s.environmentText);
    if (const Json* g = Reader::find(v, "gltf"))
        if (auto path = rd.string(*g, at(p, "gltf"), true)) {
            const std::string& t = *path;
            if (t.front() == '/' || t.front() == '\\' || t.find(':') != std::string::npos)
                rd.error(at(p, "gltf"), "expected a path relative to the scenario file's folder "
                                        "(no absolute path, drive or URI scheme), got " + quote(t));
            else
                s.environmentGltf = t;
        }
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

    if (const Json* objs = Reader::find(v, "objects"); objs && rd.array(*objs, at(p, "objects"))) {
        UniqueNames names("object");
        for (size_t i = 0; i < objs->size(); ++i) {
            const Json& o = (*objs)[i];
            const std::string op = at(at(p, "objects"), i);
            if (!rd.object(o, op,
                           {"name", "kind", "position", "size", "elevation", "facing", "tilt",
                            "state", "description"}))
                continue;
            SceneObject obj;
            obj.kind = "object";
            if (const Json* n = rd.require(o, op, "name"))
                if (auto name = rd.string(*n, at(op, "name"), true)) {
                    names.add(rd, *name, at(op, "name"));
                    obj.name = *name;
                    info.objectNames.push_back(*name);
                }
            rd.stringField(o, op, "kind", obj.kind);
            if (const Json* pos = rd.require(o, op, "position"))
                if (auto position = rd.vec2(*pos, at(op, "position"))) {
                    checkInside(*position, at(op, "position"), "position");
                    obj.position = *position;
                }
            if (const Json* sz = Reader::find(o, "size"))
                if (auto size = rd.vec2(*sz, at(op, "size"), kObjectSize))
                    obj.size = *size;
            rd.floatField(o, op, "elevation", kElevation, obj.elevation);
            rd.floatField(o, op, "facing", {-360, 360}, obj.facing);
            rd.floatField(o, op, "tilt", kTilt, obj.tilt);
            rd.stringField(o, op, "state", obj.state);
            rd.stringField(o, op, "description", obj.description);
            s.objects.push_back(std::move(obj));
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
    std::vector<Ref<std::string>> knows; ///< Fact ids.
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
    std::vector<std::string> preferences;
    std::vector<Ref<std::string>> knows; ///< Fact ids.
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

/// An array of strings under `key` (fact ids, location names, preferences), with pointers.
std::vector<Ref<std::string>> readNameList(Reader& rd, const Json& obj, const std::string& p,
                                           std::string_view key, std::string_view what) {
    std::vector<Ref<std::string>> out;
    const Json* list = Reader::find(obj, key);
    const std::string lp = at(p, key);
    if (!list || !rd.array(*list, lp, what))
        return out;
    for (size_t i = 0; i < list->size(); ++i)
        if (auto name = rd.string((*list)[i], at(lp, i)))
            out.push_back({*name, at(lp, i)});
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
                   {"id", "name", "role", "mobile", "mbti", "preferences", "friends", "knows",
                    "goal", "position", "steering", "cohesion_neighbours", "body"}))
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
    rd.stringField(a, p, "preferences", out.def.preferences);
    out.friends = readIdList(rd, a, p, "friends");
    out.knows = readNameList(rd, a, p, "knows", "an array of fact ids");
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
                    "preferences", "knows", "steering", "body"}))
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
    out.goals = readNameList(rd, g, p, "goals", "an array of location names");
    for (Ref<std::string>& pref : readNameList(rd, g, p, "preferences", "an array of strings"))
        out.preferences.push_back(std::move(pref.value));
    out.knows = readNameList(rd, g, p, "knows", "an array of fact ids");
    if (const Json* st = Reader::find(g, "steering"))
        readSteering(rd, *st, at(p, "steering"), out.steering);
    if (const Json* b = Reader::find(g, "body"))
        readBody(rd, *b, at(p, "body"), out.body);
}

struct PendingFact {
    std::optional<Ref<std::string>> location;
    std::vector<Ref<int>> knownBy;
};

bool isFactKey(std::string_view key) {
    return !key.empty() && std::all_of(key.begin(), key.end(), [](char c) {
        return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_';
    });
}

void readFact(Reader& rd, const Json& v, const std::string& p, UniqueNames& keys,
              std::vector<std::string>& keyNames, Fact& fact, PendingFact& out) {
    if (!rd.object(v, p, {"id", "text", "location", "known_by"}))
        return;
    if (const Json* id = rd.require(v, p, "id")) {
        if (id->is_string() && isFactKey(id->get_ref<const std::string&>())) {
            fact.key = id->get<std::string>();
            keys.add(rd, fact.key, at(p, "id"));
            keyNames.push_back(fact.key);
        } else {
            rd.error(at(p, "id"), "expected a fact id of lower-case letters, digits and _ (like "
                                  "\"free_tshirts\"), got " +
                                      describe(*id));
        }
    }
    if (const Json* t = rd.require(v, p, "text"))
        if (auto text = rd.string(*t, at(p, "text"), true))
            fact.text = std::move(*text);
    if (const Json* l = Reader::find(v, "location"); l && !l->is_null()) {
        if (l->is_string())
            out.location = Ref<std::string>{l->get<std::string>(), at(p, "location")};
        else
            rd.error(at(p, "location"), "expected a location name or null, got " + describe(*l));
    }
    out.knownBy = readIdList(rd, v, p, "known_by");
}

// Event kinds as written in the file, in EventType order, with the keys each one takes.
constexpr std::array<std::string_view, 4> kEventKinds = {"environment", "object_state",
                                                         "announcement", "location"};
constexpr std::array<std::string_view, 4> kEventArticles = {"an", "an", "an", "a"};
static_assert(static_cast<size_t>(EventType::LocationState) + 1 == kEventKinds.size(),
              "kEventKinds lists one name per EventType, in order");

const std::vector<std::string_view>& eventKeys(size_t kind) {
    static const std::array<std::vector<std::string_view>, 4> keys = {{
        {"frame", "kind", "text"},
        {"frame", "kind", "object", "state", "position", "elevation", "tilt", "description"},
        {"frame", "kind", "text", "position", "radius", "speaker"},
        {"frame", "kind", "location", "open"},
    }};
    return keys[kind];
}

/// Every key of some event kind, for events whose kind is missing or wrong.
const std::vector<std::string_view>& allEventKeys() {
    static const std::vector<std::string_view> keys = [] {
        std::vector<std::string_view> all;
        for (size_t k = 0; k < kEventKinds.size(); ++k)
            for (std::string_view key : eventKeys(k))
                if (std::find(all.begin(), all.end(), key) == all.end())
                    all.push_back(key);
        return all;
    }();
    return keys;
}

struct PendingEvent {
    ScheduledEvent event;
    std::optional<Ref<std::string>> object;
    std::optional<Ref<std::string>> location;
    std::optional<Ref<int>> speaker;
};

/// Unknown keys of an event of a known kind; a key of another kind says so.
void checkEventKeys(Reader& rd, const Json& v, const std::string& p, size_t kind) {
    const std::vector<std::string_view>& keys = eventKeys(kind);
    for (auto it = v.begin(); it != v.end(); ++it) {
        const std::string& key = it.key();
        if (std::find(keys.begin(), keys.end(), key) != keys.end())
            continue;
        const std::vector<std::string_view>& all = allEventKeys();
        if (std::find(all.begin(), all.end(), key) != all.end())
            rd.error(at(p, key), "not a key of " + std::string(kEventArticles[kind]) + " " +
                                     quote(kEventKinds[kind]) + " event; its keys are " +
                                     quotedList(keys));
        else if (auto guess = closest(key, keys))
            rd.error(at(p, key), "unknown key; did you mean " + quote(*guess) + "?");
        else
            rd.error(at(p, key), "unknown key; allowed keys are " + quotedList(keys));
    }
}

void readEvent(Reader& rd, const Json& v, const std::string& p, const Scenario& s,
               const EnvironmentInfo& env, PendingEvent& out) {
    if (!v.is_object()) {
        rd.error(p, "expected an object, got " + describe(v));
        return;
    }
    // The kind decides which keys are allowed, so it is looked at first.
    const Json* kindJson = Reader::find(v, "kind");
    std::optional<size_t> kind;
    if (kindJson && kindJson->is_string())
        for (size_t k = 0; k < kEventKinds.size(); ++k)
            if (kindJson->get_ref<const std::string&>() == kEventKinds[k])
                kind = k;
    if (kind)
        checkEventKeys(rd, v, p, *kind);
    else
        rd.object(v, p, allEventKeys());

    ScheduledEvent& e = out.event;
    if (const Json* f = rd.require(v, p, "frame"))
        if (auto frame = rd.integer(*f, at(p, "frame"), 0, std::numeric_limits<int64_t>::max()))
            e.frame = *frame;
    if (rd.require(v, p, "kind") && !kind) {
        std::string msg =
            "expected an event kind (" + quotedList(kEventKinds) + "), got " + describe(*kindJson);
        if (kindJson->is_string())
            if (auto guess = closest(kindJson->get_ref<const std::string&>(), kEventKinds))
                msg += "; did you mean " + quote(*guess) + "?";
        rd.error(at(p, "kind"), msg);
    }
    if (!kind)
        return;
    e.type = static_cast<EventType>(*kind);

    auto position = [&](const Json& pos) {
        const std::string pp = at(p, "position");
        if (auto v2 = rd.vec2(pos, pp)) {
            if (env.boundsOk && !inside(s.bounds, *v2))
                rd.error(pp, "position " + formatVec2(*v2) + " is outside bounds " +
                                 formatRect(s.bounds));
            e.position = *v2;
            e.hasPosition = true;
        }
    };
    auto name = [&](std::string_view key) -> std::optional<Ref<std::string>> {
        if (const Json* n = rd.require(v, p, key))
            if (auto text = rd.string(*n, at(p, key)))
                return Ref<std::string>{*text, at(p, key)};
        return std::nullopt;
    };
    switch (e.type) {
    case EventType::Environment:
        if (const Json* t = rd.require(v, p, "text"))
            if (auto text = rd.string(*t, at(p, "text")))
                e.text = std::move(*text);
        break;
    case EventType::ObjectState:
        out.object = name("object");
        if (const Json* st = rd.require(v, p, "state"))
            if (auto text = rd.string(*st, at(p, "state")))
                e.text = std::move(*text);
        if (const Json* pos = Reader::find(v, "position"))
            position(*pos);
        if (const Json* el = Reader::find(v, "elevation"))
            if (auto elevation = rd.number(*el, at(p, "elevation"), kElevation)) {
                e.elevation = static_cast<float>(*elevation);
                e.hasElevation = true;
            }
        if (const Json* tl = Reader::find(v, "tilt"))
            if (auto tilt = rd.number(*tl, at(p, "tilt"), kTilt)) {
                e.tilt = static_cast<float>(*tilt);
                e.hasTilt = true;
            }
        rd.stringField(v, p, "description", e.description);
        break;
    case EventType::Announcement:
        if (const Json* t = rd.require(v, p, "text"))
            if (auto text = rd.string(*t, at(p, "text"), true))
                e.text = std::move(*text);
        if (const Json* pos = rd.require(v, p, "position"))
            position(*pos);
        if (const Json* r = rd.require(v, p, "radius"))
            if (auto radius = rd.number(*r, at(p, "radius"), kHearingRadius))
                e.radius = static_cast<float>(*radius);
        if (const Json* sp = Reader::find(v, "speaker"))
            if (auto id = rd.integer(*sp, at(p, "speaker"), 0, kIntMax, kAgentIdText))
                out.speaker = Ref<int>{static_cast<int>(*id), at(p, "speaker")};
        break;
    case EventType::LocationState:
        out.location = name("location");
        if (const Json* o = rd.require(v, p, "open"))
            if (auto open = rd.boolean(*o, at(p, "open")))
                e.open = *open;
        break;
    }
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

/// Checks a list of agent ids; `self` (if any) may not list itself.
void checkIdRefs(Reader& rd, const std::vector<Ref<int>>& refs, const std::vector<int>& ids,
                 const PendingAgent* self, std::string_view selfText) {
    std::map<int, std::string> seen;
    for (const Ref<int>& r : refs) {
        if (!std::binary_search(ids.begin(), ids.end(), r.value))
            rd.error(r.pointer, "agent " + std::to_string(r.value) + " does not exist");
        else if (self && self->idOk && r.value == self->def.id)
            rd.error(r.pointer, std::string(selfText));
        else if (auto [it, fresh] = seen.emplace(r.value, r.pointer); !fresh)
            rd.error(r.pointer,
                     "agent " + std::to_string(r.value) + " is already listed at " + it->second);
    }
}

/// `index` (from Scenario::find*) for a referenced name, reporting unknown names with the
/// closest of `names` (every valid name of that kind). `what` is "location", "object", "fact".
int resolveName(Reader& rd, const Ref<std::string>& ref, int index,
                const std::vector<std::string>& names, std::string_view what) {
    if (index >= 0)
        return index;
    // A name may be valid while its entry had other errors; that is reported there.
    if (std::find(names.begin(), names.end(), ref.value) != names.end())
        return -1;
    std::string msg = std::string(what) + " " + quote(ref.value) + " does not exist";
    if (auto guess = closest(ref.value, names))
        msg += "; did you mean " + quote(*guess) + "?";
    else if (names.empty())
        msg += "; the scenario defines no " + std::string(what) + "s";
    rd.error(ref.pointer, msg);
    return -1;
}

/// Location index for a goal name, reporting unknown names.
int resolveLocation(Reader& rd, const Ref<std::string>& ref, const Scenario& s,
                    const EnvironmentInfo& env) {
    return resolveName(rd, ref, s.findLocation(ref.value), env.locationNames, "location");
}

/// Fact indices for a "knows" list: each must exist and appear once.
std::vector<int> resolveFacts(Reader& rd, const std::vector<Ref<std::string>>& refs,
                              const Scenario& s, const std::vector<std::string>& factKeys) {
    std::vector<int> out;
    std::map<std::string, std::string> seen;
    for (const Ref<std::string>& r : refs) {
        const int f = resolveName(rd, r, s.findFact(r.value), factKeys, "fact");
        if (f < 0)
            continue;
        if (auto [it, fresh] = seen.emplace(r.value, r.pointer); !fresh)
            rd.error(r.pointer, "fact " + quote(r.value) + " is already listed at " + it->second);
        else
            out.push_back(f);
    }
    return out;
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
// Spawn placement: rejection sampling against placed agents, walls and obstacles.

/// Fewest metres between the bodies of a spawned agent and any agent placed before it.
constexpr double kSpawnGap = 0.05;
/// Positions drawn per spawned agent before it is placed where the last one fell.
constexpr int kSpawnAttempts = 50;

/// Agents placed so far, in a uniform hash grid whose cells are as wide as the largest
/// clearance, so a test looks at 3 x 3 cells whatever the crowd's size.
class PlacedAgents {
  public:
    explicit PlacedAgents(double maxRadius) : mCell(2.0 * maxRadius + kSpawnGap) {}

    void add(Vec2 p, float radius) {
        mCells[key(cellOf(p.x), cellOf(p.y))].push_back(static_cast<uint32_t>(mPosition.size()));
        mPosition.push_back(p);
        mRadius.push_back(radius);
    }

    /// True when a body of `radius` at p keeps kSpawnGap from every placed body. The own
    /// cell goes first: in an overfull area it holds a conflict almost at once.
    bool clear(Vec2 p, float radius) const {
        static constexpr int kOrder[9][2] = {{0, 0}, {-1, -1}, {0, -1}, {1, -1}, {-1, 0},
                                             {1, 0}, {-1, 1},  {0, 1},  {1, 1}};
        const int64_t cx = cellOf(p.x), cy = cellOf(p.y);
        for (const auto& [ox, oy] : kOrder) {
            auto it = mCells.find(key(cx + ox, cy + oy));
            if (it == mCells.end())
                continue;
            for (uint32_t i : it->second) {
                const double dx = double(p.x) - mPosition[i].x;
                const double dy = double(p.y) - mPosition[i].y;
                const double d = double(radius) + mRadius[i] + kSpawnGap;
                if (dx * dx + dy * dy < d * d)
                    return false;
            }
        }
        return true;
    }

  private:
    int64_t cellOf(float v) const { return static_cast<int64_t>(std::floor(double(v) / mCell)); }
    static uint64_t key(int64_t x, int64_t y) {
        return (static_cast<uint64_t>(static_cast<uint32_t>(x)) << 32) | static_cast<uint32_t>(y);
    }

    double mCell;
    std::unordered_map<uint64_t, std::vector<uint32_t>> mCells;
    std::vector<Vec2> mPosition;
    std::vector<float> mRadius;
};

/// The walls and obstacles a body of `radius` inside `area` could touch, bucketed in a
/// coarse grid over the area.
class Blockers {
  public:
    Blockers(const Scenario& s, const Rect& area, double radius) : mArea(area), mRadius(radius) {
        const double w = double(area.max.x) - area.min.x, h = double(area.max.y) - area.min.y;
        mNx = static_cast<int>(std::clamp(std::ceil(w / kCellTarget), 1.0, double(kMaxCells)));
        mNy = static_cast<int>(std::clamp(std::ceil(h / kCellTarget), 1.0, double(kMaxCells)));
        mCellW = w / mNx;
        mCellH = h / mNy;
        for (const Obstacle& o : s.obstacles) {
            const double a = double(o.rotation) * (3.14159265358979323846 / 180.0);
            Box b{o.center.x, o.center.y, 0.5 * o.size.x, 0.5 * o.size.y, std::cos(a), std::sin(a)};
            const double ex = std::fabs(b.c) * b.hx + std::fabs(b.s) * b.hy;
            const double ey = std::fabs(b.s) * b.hx + std::fabs(b.c) * b.hy;
            insert(b.cx - ex, b.cy - ey, b.cx + ex, b.cy + ey, mBoxes.size());
            mBoxes.push_back(b);
        }
        for (const Wall& wall : s.walls) {
            for (size_t k = 1; k < wall.points.size(); ++k) {
                const Vec2 a = wall.points[k - 1], b = wall.points[k];
                const double t = 0.5 * wall.thickness;
                insert(std::min(a.x, b.x) - t, std::min(a.y, b.y) - t, std::max(a.x, b.x) + t,
                       std::max(a.y, b.y) + t, kSegmentBit | mSegments.size());
                mSegments.push_back({a.x, a.y, b.x, b.y, t});
            }
        }
    }

    /// True when a body at p (inside the area) touches no wall and overlaps no obstacle.
    bool clear(Vec2 p) const {
        if (mCells.empty())
            return true;
        const int ix =
            std::clamp(static_cast<int>((double(p.x) - mArea.min.x) / mCellW), 0, mNx - 1);
        const int iy =
            std::clamp(static_cast<int>((double(p.y) - mArea.min.y) / mCellH), 0, mNy - 1);
        const std::vector<size_t>& cell = mCells[static_cast<size_t>(iy * mNx + ix)];
        const double r = mRadius;
        for (size_t index : cell) {
            if (index & kSegmentBit) {
                const Segment& g = mSegments[index & ~kSegmentBit];
                const double ux = g.bx - g.ax, uy = g.by - g.ay;
                const double len2 = ux * ux + uy * uy;
                double t = len2 > 0 ? ((p.x - g.ax) * ux + (p.y - g.ay) * uy) / len2 : 0.0;
                t = std::clamp(t, 0.0, 1.0);
                const double dx = p.x - (g.ax + t * ux), dy = p.y - (g.ay + t * uy);
                const double d = g.halfThickness + r;
                if (dx * dx + dy * dy < d * d)
                    return false;
            } else {
                const Box& b = mBoxes[index];
                const double dx = p.x - b.cx, dy = p.y - b.cy;
                const double qx = std::fabs(dx * b.c + dy * b.s) - b.hx;
                const double qy = std::fabs(-dx * b.s + dy * b.c) - b.hy;
                const double ox = std::max(qx, 0.0), oy = std::max(qy, 0.0);
                if ((qx <= 0 && qy <= 0) || ox * ox + oy * oy < r * r)
                    return false;
            }
        }
        return true;
    }

  private:
    struct Box {
        double cx, cy, hx, hy, c, s;
    };
    struct Segment {
        double ax, ay, bx, by, halfThickness;
    };
    static constexpr double kCellTarget = 2.0; ///< Preferred cell side [m].
    static constexpr int kMaxCells = 64;       ///< Per axis.
    static constexpr size_t kSegmentBit = size_t(1) << (sizeof(size_t) * 8 - 1);

    /// Adds a shape to the cells its bounding box (grown by the radius) covers.
    void insert(double x0, double y0, double x1, double y1, size_t index) {
        x0 -= mRadius;
        y0 -= mRadius;
        x1 += mRadius;
        y1 += mRadius;
        if (x1 < mArea.min.x || y1 < mArea.min.y || x0 > mArea.max.x || y0 > mArea.max.y)
            return;
        if (mCells.empty())
            mCells.resize(static_cast<size_t>(mNx) * static_cast<size_t>(mNy));
        auto cellRange = [](double lo, double hi, double origin, double size, int n) {
            const int a =
                static_cast<int>(std::clamp(std::floor((lo - origin) / size), 0.0, n - 1.0));
            const int b =
                static_cast<int>(std::clamp(std::floor((hi - origin) / size), 0.0, n - 1.0));
            return std::pair{a, b};
        };
        const auto [ix0, ix1] = cellRange(x0, x1, mArea.min.x, mCellW, mNx);
        const auto [iy0, iy1] = cellRange(y0, y1, mArea.min.y, mCellH, mNy);
        for (int y = iy0; y <= iy1; ++y)
            for (int x = ix0; x <= ix1; ++x)
                mCells[static_cast<size_t>(y * mNx + x)].push_back(index);
    }

    Rect mArea;
    double mRadius;
    int mNx = 1, mNy = 1;
    double mCellW = 1, mCellH = 1;
    std::vector<Box> mBoxes;
    std::vector<Segment> mSegments;
    std::vector<std::vector<size_t>> mCells; ///< Row-major; empty when nothing is near.
};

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
                              int64_t seedOverride, const Scenario* reuse) {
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
               "steering_defaults", "body_defaults", "facts", "agents", "spawn_groups", "events"});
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

    std::vector<PendingFact> facts;
    std::vector<std::string> factKeys; // every valid key, in file order
    if (const Json* list = Reader::find(root, "facts"); list && rd.array(*list, "/facts")) {
        UniqueNames keys("fact");
        facts.resize(list->size());
        s.facts.resize(list->size());
        for (size_t i = 0; i < list->size(); ++i)
            readFact(rd, (*list)[i], at("/facts", i), keys, factKeys, s.facts[i], facts[i]);
    }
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
    std::vector<PendingEvent> events;
    if (const Json* list = Reader::find(root, "events"); list && rd.array(*list, "/events")) {
        events.resize(list->size());
        for (size_t i = 0; i < list->size(); ++i)
            readEvent(rd, (*list)[i], at("/events", i), s, env, events[i]);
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
    std::vector<std::vector<int>> agentKnows(agents.size());
    for (size_t i = 0; i < agents.size(); ++i) {
        checkIdRefs(rd, agents[i].friends, ids, &agents[i], "an agent cannot be its own friend");
        checkIdRefs(rd, agents[i].cohesion, ids, &agents[i],
                    "an agent cannot be its own cohesion neighbour");
        if (agents[i].goal)
            goals[i] = resolveLocation(rd, *agents[i].goal, s, env);
        agentKnows[i] = resolveFacts(rd, agents[i].knows, s, factKeys);
    }
    std::vector<std::vector<int>> groupGoals(groups.size()), groupKnows(groups.size());
    for (size_t g = 0; g < groups.size(); ++g) {
        for (const Ref<std::string>& ref : groups[g].goals)
            groupGoals[g].push_back(resolveLocation(rd, ref, s, env));
        groupKnows[g] = resolveFacts(rd, groups[g].knows, s, factKeys);
    }
    for (size_t f = 0; f < facts.size(); ++f) {
        if (facts[f].location)
            s.facts[f].location = resolveLocation(rd, *facts[f].location, s, env);
        checkIdRefs(rd, facts[f].knownBy, ids, nullptr, "");
    }
    for (PendingEvent& pe : events) {
        if (pe.object)
            pe.event.object = resolveName(rd, *pe.object, s.findObject(pe.object->value),
                                          env.objectNames, "object");
        if (pe.location)
            pe.event.location = resolveLocation(rd, *pe.location, s, env);
        if (pe.speaker && !std::binary_search(ids.begin(), ids.end(), pe.speaker->value))
            rd.error(pe.speaker->pointer,
                     "agent " + std::to_string(pe.speaker->value) + " does not exist");
    }

    if (!result.errors.empty())
        return fail();

    // The glTF last: it is the expensive part, and only worth it for an otherwise valid file.
    if (!s.environmentGltf.empty() && reuse && reuse->envMesh &&
        reuse->environmentGltf == s.environmentGltf) {
        s.envMesh = reuse->envMesh;
    } else if (!s.environmentGltf.empty()) {
        namespace fs = std::filesystem;
        const fs::path folder = fs::path(fileName).parent_path();
        const fs::path file = (folder.empty() ? fs::path(".") : folder) / s.environmentGltf;
        gltf::GltfLoad g = gltf::loadGltfEnv(file.string(), s.environmentGltf);
        if (!g.ok)
            rd.error("/environment/gltf", "cannot load the glTF environment: " + g.error +
                                              " (the path is relative to the scenario file's folder)");
        else if (std::none_of(g.mesh.primitives.begin(), g.mesh.primitives.end(),
                              [](const EnvPrimitive& pr) { return pr.walkable; }))
            rd.error("/environment/gltf",
                     quote(s.environmentGltf) + " has no walkable triangles; name the floor's "
                                                "nodes or meshes starting with \"floor\"");
        else
            s.envMesh = std::make_shared<const EnvMesh>(std::move(g.mesh));
        if (!result.errors.empty())
            return fail();
    }

    // Everything is valid: build the agent list. Friends hold ids until the final order is known.
    struct Built {
        AgentDef def;
        std::vector<int> friendIds, cohesionIds;
    };
    std::vector<Built> built;
    built.reserve(static_cast<size_t>(total));
    std::vector<std::vector<int>> knowerIds(s.facts.size()); // ids until the order is known
    for (size_t f = 0; f < facts.size(); ++f)
        for (const Ref<int>& r : facts[f].knownBy)
            knowerIds[f].push_back(r.value);
    for (size_t i = 0; i < agents.size(); ++i) {
        Built b{agents[i].def, {}, {}};
        if (!agents[i].mbtiGiven) {
            SplitMix64 rng(
                streamSeed(s.params.seed, kStreamAgentMbti, static_cast<uint64_t>(b.def.id)));
            b.def.mbti = static_cast<int>(rng.below(16));
        }
        b.def.goal = goals[i];
        for (int f : agentKnows[i])
            knowerIds[static_cast<size_t>(f)].push_back(b.def.id);
        for (const Ref<int>& r : agents[i].friends)
            b.friendIds.push_back(r.value);
        for (const Ref<int>& r : agents[i].cohesion)
            b.cohesionIds.push_back(r.value);
        built.push_back(std::move(b));
    }
    // Spawned agents keep clear of every agent placed before them (explicit ones first).
    double maxRadius = 0.0;
    for (const Built& b : built)
        maxRadius = std::max(maxRadius, double(b.def.body.radius));
    for (const PendingGroup& grp : groups)
        maxRadius = std::max(maxRadius, double(grp.body.radius));
    std::optional<PlacedAgents> placed;
    if (!groups.empty()) {
        placed.emplace(maxRadius);
        for (const Built& b : built)
            placed->add(b.def.position, b.def.body.radius);
    }
    for (size_t g = 0; g < groups.size(); ++g) {
        const PendingGroup& grp = groups[g];
        SplitMix64 rng(streamSeed(s.params.seed, kStreamSpawnGroup, g));
        const Rect& r = grp.area;
        const float radius = grp.body.radius;
        const Blockers blockers(s, r, radius);
        for (int k = 0; k < grp.count; ++k) {
            Built b;
            b.def.id = grp.firstId + k;
            b.def.name = grp.namePrefix + " " + std::to_string(b.def.id);
            b.def.role = grp.role;
            b.def.mobile = grp.mobile;
            // Fixed draw order per agent: (x, y) until clear or kSpawnAttempts, mbti, goal,
            // preference. Clamp: float rounding may reach past max.
            for (int attempt = 0; attempt < kSpawnAttempts; ++attempt) {
                const double ux = rng.unit(), uy = rng.unit();
                b.def.position.x =
                    std::clamp(static_cast<float>(r.min.x + ux * (double(r.max.x) - r.min.x)),
                               r.min.x, r.max.x);
                b.def.position.y =
                    std::clamp(static_cast<float>(r.min.y + uy * (double(r.max.y) - r.min.y)),
                               r.min.y, r.max.y);
                if (placed->clear(b.def.position, radius) && blockers.clear(b.def.position))
                    break; // else the last draw stands: the area is too full
            }
            placed->add(b.def.position, radius);
            b.def.mbti = drawMbti(rng, grp.mbtiWeights);
            if (!groupGoals[g].empty())
                b.def.goal = groupGoals[g][rng.below(static_cast<uint32_t>(groupGoals[g].size()))];
            if (!grp.preferences.empty())
                b.def.preferences =
                    grp.preferences[rng.below(static_cast<uint32_t>(grp.preferences.size()))];
            b.def.steering = grp.steering;
            b.def.body = grp.body;
            built.push_back(std::move(b));
        }
        for (int f : groupKnows[g])
            for (int k = 0; k < grp.count; ++k)
                knowerIds[static_cast<size_t>(f)].push_back(grp.firstId + k);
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
    for (size_t f = 0; f < s.facts.size(); ++f) {
        std::vector<int>& knowers = s.facts[f].knowers;
        for (int id : knowerIds[f])
            knowers.push_back(s.findAgent(id));
        std::sort(knowers.begin(), knowers.end());
        knowers.erase(std::unique(knowers.begin(), knowers.end()), knowers.end());
    }
    s.events.reserve(events.size());
    for (PendingEvent& pe : events) {
        if (pe.speaker)
            pe.event.speaker = s.findAgent(pe.speaker->value);
        s.events.push_back(std::move(pe.event));
    }
    std::stable_sort(
        s.events.begin(), s.events.end(),
        [](const ScheduledEvent& a, const ScheduledEvent& b) { return a.frame < b.frame; });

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
    env["objects"] = Json::array();
    for (const SceneObject& o : s.objects)
        env["objects"].push_back(Json{{"name", o.name},
                                      {"kind", o.kind},
                                      {"position", vec2Json(o.position)},
                                      {"size", vec2Json(o.size)},
                                      {"elevation", floatToJson(o.elevation)},
                                      {"facing", floatToJson(o.facing)},
                                      {"tilt", floatToJson(o.tilt)},
                                      {"state", o.state},
                                      {"description", o.description}});
    if (!s.environmentGltf.empty())
        env["gltf"] = s.environmentGltf;

    const Parameters& p = s.params;
    Json params{{"fps", p.fps},
                {"decision_interval", p.decisionInterval},
                {"decision_stagger", p.decisionStagger},
                {"llm_model", p.llmModel},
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
        j["preferences"] = a.preferences;
        j["friends"] = agentIds(a.friends);
        j["goal"] =
            a.goal >= 0 ? Json(s.locations[static_cast<size_t>(a.goal)].name) : Json(nullptr);
        j["position"] = vec2Json(a.position);
        j["steering"] = steeringJson(a.steering);
        j["cohesion_neighbours"] = agentIds(a.cohesionNeighbours);
        j["body"] = bodyJson(a.body);
        agents.push_back(std::move(j));
    }

    auto locationName = [&](int index) {
        assert(index < static_cast<int>(s.locations.size()) &&
               "a location reference must be -1 or a location index");
        return index >= 0 ? Json(s.locations[static_cast<size_t>(index)].name) : Json(nullptr);
    };
    Json facts = Json::array();
    for (const Fact& f : s.facts)
        facts.push_back(Json{{"id", f.key},
                             {"text", f.text},
                             {"location", locationName(f.location)},
                             {"known_by", agentIds(f.knowers)}});

    Json events = Json::array();
    for (const ScheduledEvent& e : s.events) {
        const auto kind = static_cast<size_t>(e.type);
        assert(kind < kEventKinds.size() && "ScheduledEvent::type out of range");
        Json j{{"frame", e.frame}, {"kind", kEventKinds[kind]}};
        switch (e.type) {
        case EventType::Environment:
            j["text"] = e.text;
            break;
        case EventType::ObjectState:
            assert(e.object >= 0 && e.object < static_cast<int>(s.objects.size()) &&
                   "an object_state event needs an object index");
            j["object"] = s.objects[static_cast<size_t>(e.object)].name;
            j["state"] = e.text;
            if (e.hasPosition)
                j["position"] = vec2Json(e.position);
            if (e.hasElevation)
                j["elevation"] = floatToJson(e.elevation);
            if (e.hasTilt)
                j["tilt"] = floatToJson(e.tilt);
            if (!e.description.empty())
                j["description"] = e.description;
            break;
        case EventType::Announcement:
            j["text"] = e.text;
            j["position"] = vec2Json(e.position);
            j["radius"] = floatToJson(e.radius);
            if (e.speaker >= 0)
                j["speaker"] = agentIds({e.speaker})[0];
            break;
        case EventType::LocationState:
            assert(e.location >= 0 && "a location event needs a location index");
            j["location"] = locationName(e.location);
            j["open"] = e.open;
            break;
        }
        events.push_back(std::move(j));
    }

    Json root;
    root["version"] = 1;
    root["name"] = s.name;
    root["description"] = s.description;
    root["environment"] = std::move(env);
    root["parameters"] = std::move(params);
    root["steering_defaults"] = steeringJson(s.steeringDefaults);
    root["body_defaults"] = bodyJson(s.bodyDefaults);
    root["facts"] = std::move(facts);
    root["agents"] = std::move(agents);
    root["events"] = std::move(events);
    std::string out;
    writePretty(root, out, 0);
    return out + "\n";
}

std::array<Vec2, 4> obstacleCorners(const Obstacle& o) {
    const float a = o.rotation * 3.14159265358979f / 180.0f;
    const float cs = std::cos(a), sn = std::sin(a);
    const float hx = o.size.x * 0.5f, hy = o.size.y * 0.5f;
    const float lx[4] = {-hx, hx, hx, -hx}, ly[4] = {-hy, -hy, hy, hy};
    std::array<Vec2, 4> c;
    for (int k = 0; k < 4; ++k)
        c[k] = {o.center.x + lx[k] * cs - ly[k] * sn, o.center.y + lx[k] * sn + ly[k] * cs};
    return c;
}

Vec2 closestPointOnSegment(Vec2 p, Vec2 a, Vec2 b) {
    const float ex = b.x - a.x, ey = b.y - a.y;
    const float len2 = ex * ex + ey * ey;
    const float t = len2 > 0 ? std::clamp(((p.x - a.x) * ex + (p.y - a.y) * ey) / len2, 0.0f, 1.0f) : 0.0f;
    return {a.x + t * ex, a.y + t * ey};
}

} // namespace crowd::sim

// What the scenario files (sim/scenario*.cpp) share, and nothing else includes: the JSON
// reader that collects errors (scenario_reader.cpp), the entries read from the file before
// their cross references are resolved (scenario_read.cpp, checked in scenario.cpp) and the
// agent list built from them (scenario_spawn.cpp). Not part of the API: sim/scenario/scenario.h is.
// Only nlohmann's forward declarations here; the files that look inside a value include
// <nlohmann/json.hpp> themselves.
#pragma once

#include "sim/core/hash.h"
#include "sim/scenario/scenario.h"

#include <nlohmann/json_fwd.hpp>

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace crowd::sim::detail {

// Ordered so that unknown keys are reported, and files written, in a readable order.
using Json = nlohmann::ordered_json;

inline constexpr double kInf = std::numeric_limits<double>::infinity();

// ---------------------------------------------------------------------------------------
// Messages (scenario_reader.cpp).

/// `pointer` with one more token: an object key (escaped, RFC 6901) or an array index.
std::string at(const std::string& pointer, std::string_view key);
std::string at(const std::string& pointer, size_t index);

/// "[x, y]" and "[x, y]..[x, y]", each float in its shortest round-tripping text.
std::string formatVec2(Vec2 v);
std::string formatRect(const Rect& r);

/// JSON string literal; invalid UTF-8 (possible in names set from code) is replaced, not thrown.
std::string quote(std::string_view s);

/// A value as it appears in the file, short enough for an error message. `markFloat` shows
/// an integral float as 1.0, for messages that expect an integer.
std::string describe(const Json& v, bool markFloat = false);

/// Optimal string alignment distance (a transposition counts as one edit), case-insensitive.
size_t editDistance(std::string_view a, std::string_view b);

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

/// `items` quoted and separated by ", ".
template <class Range> std::string quotedList(const Range& items) {
    std::string out;
    for (const auto& item : items) {
        if (!out.empty())
            out += ", ";
        out += quote(std::string_view(item));
    }
    return out;
}

// ---------------------------------------------------------------------------------------
// Reading with error collection (scenario_reader.cpp).

/// Numeric limit for messages and checks; `loOpen` makes the lower bound exclusive.
struct Limit {
    double lo = -kInf;
    double hi = kInf;
    bool loOpen = false;

    bool contains(double v) const;
    std::string text() const; ///< " in lo..hi", " > lo", ...; empty when unbounded.
};

inline constexpr Limit kCoordinate{-kCoordinateLimit, kCoordinateLimit};

/// Typed reads of JSON values. A wrong value is reported with its JSON pointer and read as
/// nothing (an optional field keeps its default), so every error of a file is collected.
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
                const std::vector<std::string_view>& allowed);
    /// Checks that `v` is an array; reports otherwise.
    bool array(const Json& v, const std::string& pointer, std::string_view what = "an array");
    static const Json* find(const Json& obj, std::string_view key);
    const Json* require(const Json& obj, const std::string& pointer, std::string_view key);

    std::optional<int64_t> integer(const Json& v, const std::string& pointer, int64_t lo,
                                   int64_t hi, std::string_view what = "an integer");
    std::optional<double> number(const Json& v, const std::string& pointer, Limit limit);
    std::optional<std::string> string(const Json& v, const std::string& pointer,
                                      bool nonEmpty = false);
    std::optional<bool> boolean(const Json& v, const std::string& pointer);
    std::optional<Vec2> vec2(const Json& v, const std::string& pointer, Limit limit = kCoordinate);
    std::optional<Rect> rect(const Json& v, const std::string& pointer);

    // Optional fields: read when present, keep the default otherwise.
    void intField(const Json& obj, const std::string& pointer, std::string_view key, int64_t lo,
                  int64_t hi, int& out);
    void floatField(const Json& obj, const std::string& pointer, std::string_view key, Limit limit,
                    float& out);
    void boolField(const Json& obj, const std::string& pointer, std::string_view key, bool& out);
    void stringField(const Json& obj, const std::string& pointer, std::string_view key,
                     std::string& out);

  private:
    const std::string& mFile;
    std::vector<ScenarioError>& mErrors;
};

/// Parses `text`, reporting syntax errors with line and column, and duplicate keys (which
/// the DOM parser would silently merge); nothing when there is any.
std::optional<Json> parseJson(const std::string& text, Reader& rd);

// ---------------------------------------------------------------------------------------
// The sections of the file, read but not yet cross-referenced (scenario_read.cpp).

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

/// A reference to an agent id or location name, resolved once everything has been read.
template <class T> struct Ref {
    T value;
    std::string pointer;
};

/// A goal index meaning "the nearest exit", until buildAgents sets AgentDef::nearestExit.
inline constexpr int kNearestExitGoal = -2;

/// A normal distribution clipped to [min, max] (speed [m/s], premovement [s]); sd 0 is the
/// mean itself.
struct Distribution {
    double mean = 0, sd = 0, min = 0, max = 0;
};

/// Draws from `d`: normal by Box-Muller from the stream's uniforms, drawn again while
/// outside [min, max] (at most 100 times, then clamped). Platform-independent draws.
double drawClipped(SplitMix64& rng, const Distribution& d);

/// A premovement time: fixed, or drawn per agent.
struct Premovement {
    bool given = false;
    bool drawn = false; ///< From `dist`; else `seconds`.
    double seconds = 0;
    Distribution dist;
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
    Premovement premovement;
};

struct PendingGroup {
    std::string pointer;
    int count = 0;
    int firstId = 0;
    bool idsOk = false;
    std::string namePrefix = "Agent";
    std::string role = "visitor";
    bool mobile = true;
    bool staff = false;
    Rect area;
    std::array<double, 16> mbtiWeights{};
    std::vector<Ref<std::string>> goals;
    std::vector<std::string> preferences;
    std::vector<Ref<std::string>> knows; ///< Fact ids.
    SteeringParams steering;
    BodyParams body;
    std::optional<Distribution> speed; ///< Drawn into each agent's body.preferredSpeed.
    Premovement premovement;
    // Sources ("sources"): agents entering over time instead of at the start.
    bool source = false;
    int64_t sourceStart = 0;     ///< Frame the first one enters.
    double sourceInterval = 1;   ///< Frames between entries (fps / rate, or period * fps).
};

struct PendingFact {
    std::optional<Ref<std::string>> location;
    std::vector<Ref<int>> knownBy;
};

struct PendingEvent {
    ScheduledEvent event;
    std::optional<Ref<std::string>> object;
    std::optional<Ref<std::string>> location;
    std::optional<Ref<int>> speaker;
};

// Event kinds as written in the file, in EventType order.
inline constexpr std::array<std::string_view, 4> kEventKinds = {"environment", "object_state",
                                                                "announcement", "location"};
static_assert(static_cast<size_t>(EventType::LocationState) + 1 == kEventKinds.size(),
              "kEventKinds lists one name per EventType, in order");

// Each reads the value `v` at JSON pointer `p` into `out` (or the scenario `s`). Sections
// read after the environment check positions against its bounds (`env`).
void readSteering(Reader& rd, const Json& v, const std::string& p, SteeringParams& out);
void readBody(Reader& rd, const Json& v, const std::string& p, BodyParams& out);
void readParameters(Reader& rd, const Json& v, const std::string& p, Parameters& out);
void readEnvironment(Reader& rd, const Json& v, const std::string& p, Scenario& s,
                     EnvironmentInfo& info);
void readAgent(Reader& rd, const Json& a, const std::string& p, const Scenario& s,
               const EnvironmentInfo& env, PendingAgent& out);
/// A spawn group, or with `source` an entry of "sources" (the same keys and rate, period,
/// start_frame, end_frame).
void readSpawnGroup(Reader& rd, const Json& g, const std::string& p, const Scenario& s,
                    const EnvironmentInfo& env, PendingGroup& out, bool source = false);
/// `keys` and `keyNames` collect the fact ids, to report duplicates and resolve "knows".
void readFact(Reader& rd, const Json& v, const std::string& p, UniqueNames& keys,
              std::vector<std::string>& keyNames, Fact& fact, PendingFact& out);
void readEvent(Reader& rd, const Json& v, const std::string& p, const Scenario& s,
               const EnvironmentInfo& env, PendingEvent& out);
/// The top-level measurement_lines (`lines`) and measurement_areas (`areas`), either null,
/// into s.measurementLines and s.measurementAreas.
void readMeasurements(Reader& rd, const Json* lines, const Json* areas, Scenario& s,
                      const EnvironmentInfo& env);

// ---------------------------------------------------------------------------------------
// The agent list (scenario_spawn.cpp).

/// Builds s.agents from a valid file's explicit agents and expanded spawn groups (ordered
/// by id, references as indices) and each fact's knowers. Explicit agents without an mbti,
/// and spawn groups, draw from their own streams of s.params.seed. Per explicit agent:
/// `goals` (location index or -1), `agentKnows` (fact indices); per group: `groupGoals`,
/// `groupKnows`. `total`: the number of agents after expansion.
void buildAgents(Scenario& s, int64_t total, const std::vector<PendingFact>& facts,
                 const std::vector<PendingAgent>& agents, const std::vector<int>& goals,
                 const std::vector<std::vector<int>>& agentKnows,
                 const std::vector<PendingGroup>& groups,
                 const std::vector<std::vector<int>>& groupGoals,
                 const std::vector<std::vector<int>>& groupKnows);

} // namespace crowd::sim::detail

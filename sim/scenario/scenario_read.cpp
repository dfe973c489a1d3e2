// Reading the sections of a scenario file (environment, parameters, facts, agents, spawn
// groups, events) into the scenario and its pending entries: every value checked against
// its limits and the scene's bounds, every error collected. Names and ids are resolved
// afterwards (scenario.cpp), once everything has been read.
#include "sim/scenario/scenario_internal.h"

#include <nlohmann/json.hpp>

namespace crowd::sim::detail {

namespace {

constexpr int64_t kIntMax = std::numeric_limits<int>::max();

constexpr Limit kObjectSize{0.01, 20};     ///< Each side of an object [m].
constexpr Limit kElevation{0, 20};         ///< Height of an object's centre above the floor [m].
constexpr Limit kTilt{0, 180};             ///< Tilt of an object's face from upright [degrees].
constexpr Limit kHearingRadius{0.1, 1000}; ///< Announcement range [m].

bool inside(const Rect& bounds, Vec2 p) {
    return p.x >= bounds.min.x && p.x <= bounds.max.x && p.y >= bounds.min.y && p.y <= bounds.max.y;
}

bool inside(const Rect& bounds, const Rect& r) {
    return inside(bounds, r.min) && inside(bounds, r.max);
}

} // namespace

void readSteering(Reader& rd, const Json& v, const std::string& p, SteeringParams& out) {
    std::vector<std::string_view> keys;
    for (const SteeringLimit& l : kSteeringLimits) keys.push_back(l.key);
    if (!rd.object(v, p, keys)) return;
    for (const SteeringLimit& l : kSteeringLimits) rd.floatField(v, p, l.key, {l.lo, l.hi}, out.*l.field);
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
            if (!rd.object(l, lp, {"name", "position", "radius", "description", "exit", "help"}))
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
            rd.boolField(l, lp, "help", loc.help);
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

namespace {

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

bool isFactKey(std::string_view key) {
    return !key.empty() && std::all_of(key.begin(), key.end(), [](char c) {
        return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_';
    });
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

constexpr Limit kSpeed{0, 3};              ///< Preferred walking speed [m/s], as body.preferred_speed.
constexpr Limit kPremovementTime{0, 86400}; ///< Premovement time [s].

/// {"mean", "sd", "min", "max"} within `limit` (min and max default to its ends, sd to 0),
/// with min <= mean <= max.
std::optional<Distribution> readDistribution(Reader& rd, const Json& v, const std::string& p, Limit limit) {
    if (!rd.object(v, p, {"mean", "sd", "min", "max"}))
        return std::nullopt;
    const size_t before = rd.errorCount();
    Distribution d;
    d.min = limit.lo;
    d.max = limit.hi;
    if (const Json* m = rd.require(v, p, "mean"))
        if (auto x = rd.number(*m, at(p, "mean"), limit))
            d.mean = *x;
    if (const Json* sd = Reader::find(v, "sd"))
        if (auto x = rd.number(*sd, at(p, "sd"), Limit{0, limit.hi}))
            d.sd = *x;
    if (const Json* lo = Reader::find(v, "min"))
        if (auto x = rd.number(*lo, at(p, "min"), limit))
            d.min = *x;
    if (const Json* hi = Reader::find(v, "max"))
        if (auto x = rd.number(*hi, at(p, "max"), limit))
            d.max = *x;
    if (rd.errorCount() != before)
        return std::nullopt;
    if (!(d.min <= d.mean && d.mean <= d.max)) {
        std::string msg = "expected min <= mean <= max, got min ";
        msg.append(describe(Json(d.min))).append(", mean ").append(describe(Json(d.mean)));
        msg.append(", max ").append(describe(Json(d.max))).append("; move the mean inside the range or widen it");
        rd.error(p, std::move(msg));
        return std::nullopt;
    }
    return d;
}

/// "premovement": a time [s], or a distribution of times drawn per agent.
Premovement readPremovement(Reader& rd, const Json& obj, const std::string& p) {
    Premovement out;
    const Json* v = Reader::find(obj, "premovement");
    if (!v)
        return out;
    const std::string pp = at(p, "premovement");
    if (v->is_object()) {
        if (auto d = readDistribution(rd, *v, pp, kPremovementTime)) {
            out.given = out.drawn = true;
            out.dist = *d;
        }
    } else if (v->is_number()) {
        if (auto x = rd.number(*v, pp, kPremovementTime)) {
            out.given = true;
            out.seconds = *x;
        }
    } else {
        rd.error(pp, "expected a time in seconds (0..86400) or a distribution {\"mean\", \"sd\", "
                     "\"min\", \"max\"}, got " + describe(*v));
    }
    return out;
}

} // namespace

void readAgent(Reader& rd, const Json& a, const std::string& p, const Scenario& s,
               const EnvironmentInfo& env, PendingAgent& out) {
    out.pointer = p;
    out.def.role = "visitor";
    out.def.steering = s.steeringDefaults;
    out.def.body = s.bodyDefaults;
    if (!rd.object(a, p,
                   {"id", "name", "role", "mobile", "staff", "mbti", "preferences", "friends", "knows",
                    "goal", "position", "steering", "cohesion_neighbours", "body", "premovement",
                    "enter_frame"}))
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
    rd.boolField(a, p, "staff", out.def.staff);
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
    out.premovement = readPremovement(rd, a, p);
    if (const Json* e = Reader::find(a, "enter_frame"))
        if (auto v = rd.integer(*e, at(p, "enter_frame"), 0, std::numeric_limits<int64_t>::max() / 4))
            out.def.enterFrame = *v;
}

namespace {

/// A source's timing: start_frame, end_frame, rate or period (into `out`), and its count,
/// given or (without one) as many as enter by end_frame. Nothing when something is wrong.
std::optional<int64_t> readSourceTiming(Reader& rd, const Json& g, const std::string& p, const Scenario& s,
                                        PendingGroup& out) {
    const size_t before = rd.errorCount();
    constexpr int64_t kFrameMax = std::numeric_limits<int64_t>::max() / 4;
    if (const Json* f = Reader::find(g, "start_frame"))
        if (auto v = rd.integer(*f, at(p, "start_frame"), 0, kFrameMax))
            out.sourceStart = *v;
    std::optional<int64_t> end;
    if (const Json* f = Reader::find(g, "end_frame"))
        end = rd.integer(*f, at(p, "end_frame"), 0, kFrameMax);
    const Json* rate = Reader::find(g, "rate");
    const Json* period = Reader::find(g, "period");
    if (rate && period) {
        rd.error(at(p, "period"), "a source gives either rate (agents per second) or period (seconds "
                                  "between agents), not both; remove one");
    } else if (!rate && !period) {
        rd.error(p, "missing rate (agents per second) or period (seconds between agents); give one");
    } else if (rate) {
        if (auto v = rd.number(*rate, at(p, "rate"), Limit{0, 1000, true}))
            out.sourceInterval = double(s.params.fps) / *v;
    } else if (auto v = rd.number(*period, at(p, "period"), Limit{0, 86400, true})) {
        out.sourceInterval = *v * double(s.params.fps);
    }
    std::optional<int64_t> count;
    if (const Json* c = Reader::find(g, "count"))
        count = rd.integer(*c, at(p, "count"), 1, 100000);
    else if (!end)
        rd.error(p, "missing required key \"count\" (or give end_frame: as many agents as enter by then)");
    if (rd.errorCount() != before)
        return std::nullopt;
    if (end && *end < out.sourceStart) {
        rd.error(at(p, "end_frame"), "end_frame " + std::to_string(*end) + " is before start_frame " +
                                         std::to_string(out.sourceStart));
        return std::nullopt;
    }
    auto entryFrame = [&](int64_t k) { return out.sourceStart + std::llround(double(k) * out.sourceInterval); };
    if (count && end && entryFrame(*count - 1) > *end) {
        rd.error(at(p, "count"), std::to_string(*count) + " agents at this rate enter until frame " +
                                     std::to_string(entryFrame(*count - 1)) + ", after end_frame " +
                                     std::to_string(*end) + "; lower count, enter them faster, or leave "
                                                            "count out to enter as many as fit");
        return std::nullopt;
    }
    if (!count) {
        int64_t k = 0;
        while (k <= 100000 && entryFrame(k) <= *end)
            ++k;
        if (k > 100000) {
            rd.error(at(p, "end_frame"), "more than 100000 agents would enter by end_frame " +
                                             std::to_string(*end) + "; give a count or an earlier end_frame");
            return std::nullopt;
        }
        count = k;
    }
    return count;
}

} // namespace

void readSpawnGroup(Reader& rd, const Json& g, const std::string& p, const Scenario& s,
                    const EnvironmentInfo& env, PendingGroup& out, bool source) {
    out.pointer = p;
    out.steering = s.steeringDefaults;
    out.body = s.bodyDefaults;
    out.mbtiWeights.fill(1.0);
    out.source = source;
    std::vector<std::string_view> keys = {"count", "first_id", "name_prefix", "role", "mobile", "staff", "area",
                                          "mbti", "goal", "goals", "preferences", "knows", "steering", "body", "speed",
                                          "premovement"};
    if (source)
        keys.insert(keys.end(), {"rate", "period", "start_frame", "end_frame"});
    if (!rd.object(g, p, keys))
        return;
    std::optional<int64_t> count, first;
    if (source)
        count = readSourceTiming(rd, g, p, s, out);
    else if (const Json* c = rd.require(g, p, "count"))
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
    rd.boolField(g, p, "staff", out.staff);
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
    // "goal": one goal for every agent, the same as a one-name "goals" (e.g. "nearest exit").
    if (const Json* one = Reader::find(g, "goal")) {
        if (Reader::find(g, "goals"))
            rd.error(at(p, "goal"), "give either goal (one for all) or goals (each agent draws one), not both");
        else if (auto name = rd.string(*one, at(p, "goal")))
            out.goals.push_back({*name, at(p, "goal")});
    }
    for (Ref<std::string>& pref : readNameList(rd, g, p, "preferences", "an array of strings"))
        out.preferences.push_back(std::move(pref.value));
    out.knows = readNameList(rd, g, p, "knows", "an array of fact ids");
    if (const Json* st = Reader::find(g, "steering"))
        readSteering(rd, *st, at(p, "steering"), out.steering);
    if (const Json* b = Reader::find(g, "body"))
        readBody(rd, *b, at(p, "body"), out.body);
    if (const Json* sp = Reader::find(g, "speed")) {
        const Json* b = Reader::find(g, "body");
        if (b && b->is_object() && Reader::find(*b, "preferred_speed"))
            rd.error(at(p, "speed"), "the group gives both speed and body.preferred_speed; keep one "
                                     "(speed draws each agent's preferred speed)");
        else
            out.speed = readDistribution(rd, *sp, at(p, "speed"), kSpeed);
    }
    out.premovement = readPremovement(rd, g, p);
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

namespace {

// The article before each of kEventKinds in messages, and the keys each kind takes.
constexpr std::array<std::string_view, 4> kEventArticles = {"an", "an", "an", "a"};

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

} // namespace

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

void readMeasurements(Reader& rd, const Json* lines, const Json* areas, Scenario& s,
                      const EnvironmentInfo& env) {
    auto checkInside = [&](Vec2 point, const std::string& pointer) {
        if (env.boundsOk && !inside(s.bounds, point))
            rd.error(pointer, "point " + formatVec2(point) + " is outside bounds " + formatRect(s.bounds));
    };
    auto readName = [&](const Json& v, const std::string& p, UniqueNames& names, std::string& out) {
        if (const Json* n = rd.require(v, p, "name"))
            if (auto name = rd.string(*n, at(p, "name"), true)) {
                names.add(rd, *name, at(p, "name"));
                out = *name;
            }
    };
    if (lines && rd.array(*lines, "/measurement_lines")) {
        UniqueNames names("measurement line");
        for (size_t i = 0; i < lines->size(); ++i) {
            const Json& v = (*lines)[i];
            const std::string p = at("/measurement_lines", i);
            if (!rd.object(v, p, {"name", "from", "to"}))
                continue;
            MeasurementLine line;
            readName(v, p, names, line.name);
            std::optional<Vec2> from, to;
            if (const Json* f = rd.require(v, p, "from"))
                if ((from = rd.vec2(*f, at(p, "from"))))
                    checkInside(*from, at(p, "from"));
            if (const Json* t = rd.require(v, p, "to"))
                if ((to = rd.vec2(*t, at(p, "to"))))
                    checkInside(*to, at(p, "to"));
            if (from && to && from->x == to->x && from->y == to->y)
                rd.error(at(p, "to"), "the line's ends are the same point " + formatVec2(*to) +
                                          "; give \"to\" another point than \"from\"");
            line.from = from.value_or(Vec2{});
            line.to = to.value_or(Vec2{});
            s.measurementLines.push_back(std::move(line));
        }
    }
    if (areas && rd.array(*areas, "/measurement_areas")) {
        UniqueNames names("measurement area");
        for (size_t i = 0; i < areas->size(); ++i) {
            const Json& v = (*areas)[i];
            const std::string p = at("/measurement_areas", i);
            if (!rd.object(v, p, {"name", "rect"}))
                continue;
            MeasurementArea area;
            readName(v, p, names, area.name);
            if (const Json* r = rd.require(v, p, "rect"))
                if (auto rect = rd.rect(*r, at(p, "rect"))) {
                    if (env.boundsOk && !inside(s.bounds, *rect))
                        rd.error(at(p, "rect"), "rect " + formatRect(*rect) + " is not inside bounds " +
                                                    formatRect(s.bounds));
                    area.rect = *rect;
                }
            s.measurementAreas.push_back(std::move(area));
        }
    }
}

} // namespace crowd::sim::detail

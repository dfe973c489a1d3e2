// Scenario file format (version 1): JSON text -> Scenario, every error collected, and back.
// The format is documented in scenarios/README.md and described by scenarios/schema.json.
// Here: the scenario's lookups and the loader, which runs the passes in order: the JSON
// syntax (scenario_reader.cpp), the sections (scenario_read.cpp), the cross references
// (below), the glTF environment, the agent list (scenario_spawn.cpp). The writer is in
// scenario_write.cpp, the shapes' geometry in scenario_geometry.cpp.
#include "sim/scenario/scenario.h"
#include "sim/scenario/scenario_internal.h"
#include "gltf/gltf_env.h"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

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

// The scenario files' shared helpers (sim/scenario/scenario_internal.h).
using namespace detail;

namespace {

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

/// A goal: a location index, or kNearestExitGoal for "nearest exit" (which needs an exit).
int resolveGoal(Reader& rd, const Ref<std::string>& ref, const Scenario& s, const EnvironmentInfo& env) {
    if (ref.value != kNearestExit)
        return resolveLocation(rd, ref, s, env);
    if (std::none_of(s.locations.begin(), s.locations.end(), [](const Location& l) { return l.exit; })) {
        rd.error(ref.pointer, "\"nearest exit\" needs an exit, and no location is one; mark the exits "
                              "with \"exit\": true");
        return -1;
    }
    return kNearestExitGoal;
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
               "steering_defaults", "body_defaults", "facts", "agents", "spawn_groups", "sources", "events",
               "measurement_lines", "measurement_areas"});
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
    // Sources are groups that enter over time; after the spawn groups, so those keep their streams.
    if (const Json* list = Reader::find(root, "sources"); list && rd.array(*list, "/sources")) {
        const size_t first = groups.size();
        groups.resize(first + list->size());
        for (size_t i = 0; i < list->size(); ++i)
            readSpawnGroup(rd, (*list)[i], at("/sources", i), s, env, groups[first + i], true);
    }
    std::vector<PendingEvent> events;
    if (const Json* list = Reader::find(root, "events"); list && rd.array(*list, "/events")) {
        events.resize(list->size());
        for (size_t i = 0; i < list->size(); ++i)
            readEvent(rd, (*list)[i], at("/events", i), s, env, events[i]);
    }

    for (size_t l = 0; l < s.locations.size(); ++l)
        if (s.locations[l].name == kNearestExit)
            rd.error(at(at(at("/environment", "locations"), l), "name"),
                     "\"nearest exit\" is reserved for exit choice (\"goal\": \"nearest exit\"); "
                     "give the location another name");
    readMeasurements(rd, Reader::find(root, "measurement_lines"),
                     Reader::find(root, "measurement_areas"), s, env);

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
                               (g.source ? "source " : "spawn group ") + g.pointer + " (ids " + std::to_string(g.firstId) +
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
            goals[i] = resolveGoal(rd, *agents[i].goal, s, env);
        agentKnows[i] = resolveFacts(rd, agents[i].knows, s, factKeys);
    }
    std::vector<std::vector<int>> groupGoals(groups.size()), groupKnows(groups.size());
    for (size_t g = 0; g < groups.size(); ++g) {
        for (const Ref<std::string>& ref : groups[g].goals)
            groupGoals[g].push_back(resolveGoal(rd, ref, s, env));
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

    buildAgents(s, total, facts, agents, goals, agentKnows, groups, groupGoals, groupKnows);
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

} // namespace crowd::sim

#include "sim/world/intervention.h"

#include <nlohmann/json.hpp>

namespace crowd::sim {

using Json = nlohmann::json;
using Kind = Intervention::Kind;

namespace {

constexpr const char* kKindNames[] = {"edit", "load", "inject", "state", "steering", "cohesion",
                                      "goal", "brain", "schedule", "reset"};

int agentIndex(const Scenario& sc, long long id) {
    for (size_t i = 0; i < sc.agents.size(); ++i)
        if (sc.agents[i].id == id) return int(i);
    return -1;
}

/// An event in the scenario file's own format: written and read by the scenario module, so
/// a recorded injection is checked exactly as a scheduled one would be.
nlohmann::ordered_json eventJson(const Scenario& current, const ScheduledEvent& e) {
    Scenario one = current;
    one.events = {e};
    nlohmann::ordered_json doc = nlohmann::ordered_json::parse(scenarioToJson(one));
    nlohmann::ordered_json event = doc["events"][0];
    event.erase("frame"); // it fires at the intervention's frame, not its own
    return event;
}

bool eventOf(const Scenario& current, Json event, int64_t frame, ScheduledEvent* out, std::string* error) {
    Json doc = Json::parse(scenarioToJson(current));
    event["frame"] = frame;
    doc["events"] = Json::array({event});
    ScenarioLoad load = loadScenarioText(doc.dump(), "interventions.jsonl", -1, &current);
    if (!load.ok || load.scenario.events.size() != 1) {
        *error = "event: " + (load.errors.empty() ? std::string("not an event") : load.errors[0].message);
        return false;
    }
    *out = load.scenario.events[0];
    return true;
}

} // namespace

const char* interventionKindName(Kind kind) {
    return size_t(kind) < std::size(kKindNames) ? kKindNames[size_t(kind)] : "?";
}

bool isWorldIntervention(Kind kind) {
    switch (kind) {
    case Kind::Edit:
    case Kind::Inject:
    case Kind::MindState:
    case Kind::Steering:
    case Kind::Cohesion:
    case Kind::Goal: return true;
    default: return false;
    }
}

bool applyIntervention(World& w, const Intervention& i, std::string* error, EditReport* report) {
    const int n = int(w.state().size());
    const bool agentOk = i.agent >= 0 && i.agent < n;
    switch (i.kind) {
    case Kind::Edit:
        if (!i.scenario) return *error = "edit without a scenario", false;
        return w.setScenario(i.scenario, error, report);
    case Kind::Inject: return w.inject(i.event, error);
    case Kind::MindState:
    case Kind::Steering:
    case Kind::Cohesion:
        if (!agentOk) return *error = "no agent " + std::to_string(i.agent), false;
        if (i.kind == Kind::MindState) w.setMindState(i.agent, i.text);
        else if (i.kind == Kind::Steering) w.setSteering(i.agent, i.steering);
        else w.setCohesion(i.agent, i.cohesion);
        return true;
    case Kind::Goal:
        if (!agentOk) return *error = "no agent " + std::to_string(i.agent), false;
        if (i.goal < -1 || i.goal >= int(w.scenario().locations.size())) return *error = "no location " + std::to_string(i.goal), false;
        w.setGoal(i.agent, i.goal);
        return true;
    default: *error = std::string(interventionKindName(i.kind)) + " is applied by the runner, not the world"; return false;
    }
}

std::string interventionJsonLine(int64_t frame, const Intervention& i, const Scenario& current,
                                 const std::string& scenarioFile) {
    nlohmann::ordered_json j; // frame and kind first, for people reading the file
    using Ordered = nlohmann::ordered_json;
    j["frame"] = frame;
    j["kind"] = interventionKindName(i.kind);
    if (!i.what.empty()) j["what"] = i.what;
    const bool hasAgent = i.agent >= 0 && i.agent < int(current.agents.size());
    if (hasAgent) j["agent"] = current.agents[size_t(i.agent)].id;
    switch (i.kind) {
    case Kind::Edit:
    case Kind::Load: j["scenario"] = scenarioFile; break;
    case Kind::Inject: j["event"] = eventJson(current, i.event); break;
    case Kind::MindState: j["state"] = i.text; break;
    case Kind::Steering:
        for (const SteeringLimit& l : kSteeringLimits) j["steering"][l.key] = double(i.steering.*l.field);
        break;
    case Kind::Cohesion: {
        Ordered ids = Ordered::array();
        for (int a : i.cohesion)
            if (a >= 0 && a < int(current.agents.size())) ids.push_back(current.agents[size_t(a)].id);
        j["with"] = ids;
        break;
    }
    case Kind::Goal:
        j["goal"] = i.goal >= 0 && i.goal < int(current.locations.size()) ? Ordered(current.locations[size_t(i.goal)].name)
                                                                           : Ordered(nullptr);
        break;
    case Kind::Brain:
        j["brain"] = i.text;
        if (!i.record.empty()) j["record"] = i.record;
        break;
    case Kind::Schedule: j["schedule"] = i.schedule == Schedule::Realtime ? "realtime" : "lockstep"; break;
    case Kind::Reset: j["seed"] = i.seed; break;
    }
    return j.dump();
}

bool parseInterventionLine(const std::string& line, const Scenario& current, const ScenarioFileReader& read,
                           int64_t* frame, Intervention* out, std::string* error) {
    const Json j = Json::parse(line, nullptr, false);
    if (j.is_discarded() || !j.is_object()) return *error = "not a JSON object", false;
    auto fail = [&](const std::string& field, const std::string& why) {
        *error = field + ": " + why;
        return false;
    };
    if (!j.contains("frame") || !j["frame"].is_number_integer() || j["frame"].get<long long>() < 0)
        return fail("frame", "expected a frame number >= 0");
    *frame = j["frame"].get<int64_t>();
    if (!j.contains("kind") || !j["kind"].is_string()) return fail("kind", "expected one of edit, load, inject, ...");
    Intervention i;
    const std::string kind = j["kind"].get<std::string>();
    size_t k = 0;
    while (k < std::size(kKindNames) && kind != kKindNames[k]) ++k;
    if (k == std::size(kKindNames)) return fail("kind", "unknown kind '" + kind + "'");
    i.kind = Kind(k);
    if (j.contains("what") && j["what"].is_string()) i.what = j["what"].get<std::string>();
    if (j.contains("agent")) {
        if (!j["agent"].is_number_integer()) return fail("agent", "expected an agent id");
        i.agent = agentIndex(current, j["agent"].get<long long>());
        if (i.agent < 0) return fail("agent", "no agent with id " + j["agent"].dump() + " in the scenario in force");
    }
    auto text = [&](const char* key, std::string& to) {
        if (!j.contains(key) || !j[key].is_string()) return fail(key, "expected a string");
        to = j[key].get<std::string>();
        return true;
    };
    switch (i.kind) {
    case Kind::Edit:
    case Kind::Load: {
        std::string file;
        if (!text("scenario", file)) return false;
        std::string why;
        i.scenario = read(file, &why);
        if (!i.scenario) return fail("scenario", why);
        break;
    }
    case Kind::Inject:
        if (!j.contains("event") || !j["event"].is_object()) return fail("event", "expected an event object");
        if (!eventOf(current, j["event"], *frame, &i.event, error)) return false;
        break;
    case Kind::MindState:
        if (!text("state", i.text)) return false;
        break;
    case Kind::Steering:
        if (!j.contains("steering") || !j["steering"].is_object()) return fail("steering", "expected an object");
        for (const SteeringLimit& l : kSteeringLimits) {
            const Json& v = j["steering"].value(l.key, Json());
            if (!v.is_number()) return fail(std::string("steering.") + l.key, "expected a number");
            i.steering.*l.field = v.get<float>();
        }
        break;
    case Kind::Cohesion:
        if (!j.contains("with") || !j["with"].is_array()) return fail("with", "expected a list of agent ids");
        for (const Json& id : j["with"]) {
            const int a = id.is_number_integer() ? agentIndex(current, id.get<long long>()) : -1;
            if (a < 0) return fail("with", "no agent with id " + id.dump());
            i.cohesion.push_back(a);
        }
        break;
    case Kind::Goal:
        if (!j.contains("goal")) return fail("goal", "expected a location name or null");
        if (j["goal"].is_null()) i.goal = -1;
        else if (!j["goal"].is_string() || (i.goal = current.findLocation(j["goal"].get<std::string>())) < 0)
            return fail("goal", "no location " + j["goal"].dump() + " in the scenario in force");
        break;
    case Kind::Brain:
        if (!text("brain", i.text)) return false;
        if (j.contains("record") && j["record"].is_string()) i.record = j["record"].get<std::string>();
        break;
    case Kind::Schedule: {
        std::string s;
        if (!text("schedule", s)) return false;
        if (s != "lockstep" && s != "realtime") return fail("schedule", "expected lockstep or realtime");
        i.schedule = s == "realtime" ? Schedule::Realtime : Schedule::Lockstep;
        break;
    }
    case Kind::Reset:
        if (!j.contains("seed") || !j["seed"].is_number_unsigned()) return fail("seed", "expected a seed >= 0");
        i.seed = j["seed"].get<uint64_t>();
        break;
    }
    *out = std::move(i);
    return true;
}

} // namespace crowd::sim

// Writing a scenario in the file format: every section with its defaults spelled out,
// floats in their shortest round-tripping decimals, pretty-printed with short arrays kept on
// one line. Loading the text gives the same scenario.
#include "sim/scenario/scenario.h"
#include "sim/scenario/scenario_internal.h"

#include <nlohmann/json.hpp>

#include <cassert>
#include <charconv>

namespace crowd::sim {

namespace {

using detail::Json;
using detail::kEventKinds;
using detail::quote;

/// Converts a float to the shortest decimal that reads back as the same float, so that files
/// we write show 0.1 rather than 0.10000000149011612 and still round-trip exactly.
double floatToJson(float f) {
    char buf[64];
    auto r = std::to_chars(buf, buf + sizeof buf, f);
    double d = 0.0;
    std::from_chars(buf, r.ptr, d);
    return d;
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
    Json j = Json::object();
    for (const SteeringLimit& l : kSteeringLimits) j[l.key] = floatToJson(s.*l.field);
    return j;
}

Json bodyJson(const BodyParams& b) {
    return Json{{"radius", floatToJson(b.radius)},
                {"preferred_speed", floatToJson(b.preferredSpeed)}};
}

} // namespace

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
                                        {"exit", l.exit},
                                        {"help", l.help}});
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
        j["staff"] = a.staff;
        j["mbti"] = kMbtiTypes[static_cast<size_t>(a.mbti)];
        j["preferences"] = a.preferences;
        j["friends"] = agentIds(a.friends);
        j["goal"] = a.nearestExit ? Json(kNearestExit)
                    : a.goal >= 0 ? Json(s.locations[static_cast<size_t>(a.goal)].name)
                                  : Json(nullptr);
        j["position"] = vec2Json(a.position);
        j["steering"] = steeringJson(a.steering);
        j["cohesion_neighbours"] = agentIds(a.cohesionNeighbours);
        j["body"] = bodyJson(a.body);
        // Premovement counts from entry: seconds that round to the same frame when read.
        const int64_t entry = std::max<int64_t>(a.enterFrame, 0);
        if (a.startFrame > entry)
            j["premovement"] = double(a.startFrame - entry) / double(s.params.fps);
        if (a.enterFrame >= 0)
            j["enter_frame"] = a.enterFrame;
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
    // Measurement lines and areas only when there are any: files without keep their text.
    if (!s.measurementLines.empty()) {
        Json lines = Json::array();
        for (const MeasurementLine& l : s.measurementLines)
            lines.push_back(Json{{"name", l.name}, {"from", vec2Json(l.from)}, {"to", vec2Json(l.to)}});
        root["measurement_lines"] = std::move(lines);
    }
    if (!s.measurementAreas.empty()) {
        Json areas = Json::array();
        for (const MeasurementArea& a : s.measurementAreas)
            areas.push_back(Json{{"name", a.name}, {"rect", rectJson(a.rect)}});
        root["measurement_areas"] = std::move(areas);
    }
    std::string out;
    writePretty(root, out, 0);
    return out + "\n";
}

} // namespace crowd::sim

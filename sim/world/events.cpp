#include "sim/world/events.h"

#include <cmath>

#include <nlohmann/json.hpp>

namespace crowd::sim {

namespace {

using Json = nlohmann::ordered_json;

Json steeringJson(const SteeringParams& d) {
    Json j = Json::object();
    for (const SteeringLimit& l : kSteeringLimits) j[l.key] = d.*l.field;
    return j;
}

Json nameOrNull(const std::optional<std::string>& n) { return n ? Json(*n) : Json(nullptr); }

const char* requestKind(bool dialog) { return dialog ? "dialog" : "movement"; }

Json toJson(const DialogEvent& e) {
    Json j{{"frame", e.frame}, {"type", "dialog"}, {"agents", e.agents}, {"talk", e.talk}};
    if (e.talk) {
        Json lines = Json::array();
        for (const auto& [speaker, text] : e.lines) lines.push_back(Json{{"speaker", speaker}, {"text", text}});
        Json facts = Json::array();
        for (const FactTold& f : e.factsTold) facts.push_back(Json{{"fact", f.fact}, {"from", f.from}, {"to", f.to}});
        j["lines"] = lines;
        j["facts_told"] = facts;
    }
    j["reasoning"] = e.reasoning;
    return j;
}

Json toJson(const DecisionEvent& e) {
    return Json{{"frame", e.frame},
                {"type", "decision"},
                {"agent", e.agent},
                {"issued_frame", e.issuedFrame},
                {"applied_frame", e.frame},
                {"goal_before", nameOrNull(e.goalBefore)},
                {"goal_after", nameOrNull(e.goalAfter)},
                {"steering_before", steeringJson(e.steeringBefore)},
                {"steering_after", steeringJson(e.steeringAfter)},
                {"cohesion", e.cohesion},
                {"state", e.state},
                {"summary", e.summary},
                {"vision", e.vision},
                {"reasoning", e.reasoning}};
}

Json toJson(const ScenarioEventFired& e) {
    Json j{{"frame", e.frame}, {"type", "scenario_event"}};
    if (e.injected) j["injected"] = true;
    // A pose to the mm and the 0.001°, not the float's binary tail.
    auto tidy = [](float v) { return std::round(double(v) * 1000.0) / 1000.0; };
    switch (e.kind) {
    case ScenarioEventFired::Environment:
        j["kind"] = "environment";
        j["text"] = e.text;
        break;
    case ScenarioEventFired::ObjectState:
        j["kind"] = "object_state";
        j["object"] = e.object;
        j["state"] = e.state;
        j["position"] = Json::array({tidy(e.position.x), tidy(e.position.y)});
        j["elevation"] = tidy(e.elevation);
        j["tilt"] = tidy(e.tilt);
        j["noticed_by"] = e.witnesses;
        break;
    case ScenarioEventFired::Announcement:
        j["kind"] = "announcement";
        j["text"] = e.text;
        j["heard_by"] = e.witnesses;
        break;
    case ScenarioEventFired::Location:
        j["kind"] = "location";
        j["location"] = e.location;
        j["open"] = e.open;
        break;
    }
    return j;
}

Json toJson(const MindFailure& e) {
    return Json{{"frame", e.frame}, {"type", "mind_failure"}, {"request", e.request},
                {"kind", requestKind(e.dialog)}, {"error", e.error}};
}

Json toJson(const MindCancelled& e) {
    return Json{{"frame", e.frame}, {"type", "mind_cancelled"}, {"request", e.request}, {"kind", requestKind(e.dialog)}};
}

Json toJson(const ViewFailure& e) { return Json{{"frame", e.frame}, {"type", "view_failure"}, {"error", e.error}}; }

Json toJson(const ScenarioEdited& e) {
    return Json{{"frame", e.frame},
                {"type", "scenario_edit"},
                {"agents_added", e.agentsAdded},
                {"agents_removed", e.agentsRemoved},
                {"rebaked", e.rebaked},
                {"rebake_ms", std::round(e.rebakeMs * 100) / 100},
                {"replans", e.replans},
                {"dropped_requests", e.droppedRequests}};
}

Json toJson(const CommandApplied& e) { return Json{{"frame", e.frame}, {"type", "command"}, {"what", e.what}}; }

} // namespace

std::string eventJsonLine(const WorldEvent& e) {
    // Texts from minds and users may hold any bytes: replace invalid UTF-8 rather than throw.
    return std::visit([](const auto& x) { return toJson(x).dump(-1, ' ', false, Json::error_handler_t::replace); }, e);
}

} // namespace crowd::sim

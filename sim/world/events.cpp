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

/// Reads the fields of one events.jsonl object; the first missing or mistyped field is
/// named in `error` and every later read is a no-op.
class Reader {
public:
    Reader(const nlohmann::json& j, std::string* error) : mJ(j), mError(error) {}
    bool ok() const { return mError->empty(); }
    template <class T> T get(const char* key, T fallback = T()) {
        if (!ok()) return fallback;
        const auto it = mJ.find(key);
        if (it == mJ.end()) return fail(key, "missing"), fallback;
        try {
            return it->get<T>();
        } catch (const nlohmann::json::exception&) {
            return fail(key, "of the wrong type"), fallback;
        }
    }
    template <class T> T optional(const char* key, T fallback) { return mJ.contains(key) ? get<T>(key, fallback) : fallback; }
    std::optional<std::string> nameOrNull(const char* key) {
        if (ok() && mJ.contains(key) && mJ[key].is_null()) return std::nullopt;
        return get<std::string>(key);
    }
    SteeringParams steering(const char* key) {
        SteeringParams p;
        if (!ok()) return p;
        if (!mJ.contains(key) || !mJ[key].is_object()) return fail(key, "missing or not an object"), p;
        Reader r(mJ[key], mError);
        for (const SteeringLimit& l : kSteeringLimits) p.*l.field = r.get<float>(l.key);
        return p;
    }
    const nlohmann::json& array(const char* key) {
        static const nlohmann::json empty = nlohmann::json::array();
        if (!ok()) return empty;
        if (!mJ.contains(key) || !mJ[key].is_array()) return fail(key, "missing or not an array"), empty;
        return mJ[key];
    }
    void fail(const char* key, const char* what) {
        if (ok()) *mError = std::string(key) + ": " + what;
    }

private:
    const nlohmann::json& mJ;
    std::string* mError;
};

} // namespace

std::optional<WorldEvent> parseEventJsonLine(const std::string& line, std::string* error) {
    error->clear();
    const nlohmann::json j = nlohmann::json::parse(line, nullptr, false);
    if (j.is_discarded() || !j.is_object()) return *error = "not a JSON object", std::nullopt;
    Reader r(j, error);
    const std::string type = r.get<std::string>("type");
    const int64_t frame = r.get<int64_t>("frame");
    if (!r.ok()) return std::nullopt;
    WorldEvent out;
    if (type == "dialog") {
        DialogEvent e;
        e.frame = frame;
        e.agents = r.get<std::vector<int>>("agents");
        e.talk = r.get<bool>("talk");
        if (e.talk) {
            for (const auto& l : r.array("lines")) {
                Reader lr(l, error);
                const int speaker = lr.get<int>("speaker");
                e.lines.push_back({speaker, lr.get<std::string>("text")});
            }
            for (const auto& f : r.array("facts_told")) {
                Reader fr(f, error);
                FactTold t;
                t.fact = fr.get<std::string>("fact");
                t.from = fr.get<int>("from");
                t.to = fr.get<int>("to");
                e.factsTold.push_back(std::move(t));
            }
        }
        e.reasoning = r.get<std::string>("reasoning");
        out = std::move(e);
    } else if (type == "decision") {
        DecisionEvent e;
        e.frame = frame;
        e.agent = r.get<int>("agent");
        e.issuedFrame = r.get<int64_t>("issued_frame");
        e.goalBefore = r.nameOrNull("goal_before");
        e.goalAfter = r.nameOrNull("goal_after");
        e.steeringBefore = r.steering("steering_before");
        e.steeringAfter = r.steering("steering_after");
        e.cohesion = r.get<std::vector<int>>("cohesion");
        e.state = r.get<std::string>("state");
        e.summary = r.get<std::string>("summary");
        e.vision = r.get<std::string>("vision");
        e.reasoning = r.get<std::string>("reasoning");
        out = std::move(e);
    } else if (type == "scenario_event") {
        ScenarioEventFired e;
        e.frame = frame;
        e.injected = r.optional<bool>("injected", false);
        const std::string kind = r.get<std::string>("kind");
        if (kind == "environment" || kind == "announcement") {
            e.kind = kind == "environment" ? ScenarioEventFired::Environment : ScenarioEventFired::Announcement;
            e.text = r.get<std::string>("text");
            if (e.kind == ScenarioEventFired::Announcement) e.witnesses = r.get<std::vector<int>>("heard_by");
        } else if (kind == "object_state") {
            e.kind = ScenarioEventFired::ObjectState;
            e.object = r.get<std::string>("object");
            e.state = r.get<std::string>("state");
            const auto p = r.get<std::vector<float>>("position");
            if (r.ok() && p.size() != 2) r.fail("position", "not two numbers");
            if (r.ok()) e.position = {p[0], p[1]};
            e.elevation = r.get<float>("elevation");
            e.tilt = r.get<float>("tilt");
            e.witnesses = r.get<std::vector<int>>("noticed_by");
        } else if (kind == "location") {
            e.kind = ScenarioEventFired::Location;
            e.location = r.get<std::string>("location");
            e.open = r.get<bool>("open");
        } else if (r.ok()) {
            r.fail("kind", "unknown");
        }
        out = std::move(e);
    } else if (type == "mind_failure" || type == "mind_cancelled") {
        const uint64_t request = r.get<uint64_t>("request");
        const bool dialog = r.get<std::string>("kind") == "dialog";
        if (type == "mind_failure") out = MindFailure{frame, request, dialog, r.get<std::string>("error")};
        else out = MindCancelled{frame, request, dialog};
    } else if (type == "view_failure") {
        out = ViewFailure{frame, r.get<std::string>("error")};
    } else if (type == "scenario_edit") {
        ScenarioEdited e;
        e.frame = frame;
        e.agentsAdded = r.get<int>("agents_added");
        e.agentsRemoved = r.get<int>("agents_removed");
        e.rebaked = r.get<bool>("rebaked");
        e.rebakeMs = r.get<double>("rebake_ms");
        e.replans = r.get<int>("replans");
        e.droppedRequests = r.get<int>("dropped_requests");
        out = e;
    } else if (type == "command") {
        out = CommandApplied{frame, r.get<std::string>("what")};
    } else {
        r.fail("type", "unknown");
    }
    if (!r.ok()) return std::nullopt;
    return out;
}

std::string eventJsonLine(const WorldEvent& e) {
    // Texts from minds and users may hold any bytes: replace invalid UTF-8 rather than throw.
    return std::visit([](const auto& x) { return toJson(x).dump(-1, ' ', false, Json::error_handler_t::replace); }, e);
}

} // namespace crowd::sim

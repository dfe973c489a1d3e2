// Scenario loading of what pedestrian studies add to a scene: measurement lines and areas
// and speed distributions and premovement times: values, errors with their exact texts, and
// the load -> write -> load round trip.
#include "sim/scenario/scenario.h"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <string>

using namespace crowd::sim;

namespace {

ScenarioLoad load(const std::string& text) { return loadScenarioText(text, "x.json"); }

std::string allErrors(const ScenarioLoad& r) {
    std::string out;
    for (const ScenarioError& e : r.errors) out.append("  ").append(e.text()).append("\n");
    return out;
}

bool hasError(const ScenarioLoad& r, const std::string& text) {
    return std::any_of(r.errors.begin(), r.errors.end(), [&](const ScenarioError& e) { return e.text() == text; });
}

#define CHECK_ERROR(result, expected) CHECK_MESSAGE(hasError(result, expected), "errors were:\n" << allErrors(result))

/// A 10 m x 10 m room with an exit and one agent, plus the given top-level members.
std::string room(const std::string& extra) {
    std::string s = R"({"version": 1, "name": "t", "environment": {
        "bounds": {"min": [0, 0], "max": [10, 10]},
        "locations": [{"name": "door", "position": [1, 1], "exit": true}, {"name": "stand", "position": [8, 8]}]},
      "agents": [{"id": 1, "position": [5, 5]}])";
    if (!extra.empty()) s.append(", ").append(extra);
    return s.append("}");
}

} // namespace

TEST_SUITE("scenario") {

TEST_CASE("measurement lines and areas load in file order") {
    const ScenarioLoad r = load(room(R"("measurement_lines": [{"name": "door", "from": [5, 0], "to": [5, 10]},
                                                              {"name": "b", "from": [0, 2.5], "to": [10, 2.5]}],
                                        "measurement_areas": [{"name": "measure", "rect": {"min": [4, 4], "max": [6, 7]}}])"));
    REQUIRE_MESSAGE(r.ok, allErrors(r));
    const Scenario& s = r.scenario;
    REQUIRE(s.measurementLines.size() == 2);
    CHECK(s.measurementLines[0].name == "door");
    CHECK(s.measurementLines[0].from.x == 5.0f);
    CHECK(s.measurementLines[0].to.y == 10.0f);
    CHECK(s.measurementLines[1].name == "b");
    CHECK(s.measurementLines[1].from.y == 2.5f);
    REQUIRE(s.measurementAreas.size() == 1);
    CHECK(s.measurementAreas[0].name == "measure");
    CHECK(s.measurementAreas[0].rect.max.y == 7.0f);
    // Without them, none (and a written file has no such keys).
    const ScenarioLoad plain = load(room(""));
    REQUIRE(plain.ok);
    CHECK(plain.scenario.measurementLines.empty());
    CHECK(scenarioToJson(plain.scenario).find("measurement") == std::string::npos);
}

TEST_CASE("measurement lines and areas: errors name the field and the fix") {
    ScenarioLoad r = load(room(R"("measurement_lines": [{"name": "door", "from": [5, 0], "to": [5, 0]},
                                                        {"name": "door", "from": [1, 1], "to": [12, 1]},
                                                        {"from": [1, 1], "to": [2, 1], "colour": "red"},
                                                        {"name": "", "from": [1, 1]}],
                                  "measurement_areas": [{"name": "a", "rect": {"min": [4, 4], "max": [11, 7]}},
                                                        {"name": "a", "rect": {"min": [4, 4], "max": [4, 7]}},
                                                        {"name": "c"}, 3])"));
    CHECK_FALSE(r.ok);
    CHECK(r.scenario.measurementLines.empty());
    CHECK_ERROR(r, "x.json: /measurement_lines/0/to: the line's ends are the same point [5, 0]; give \"to\" another point than \"from\"");
    CHECK_ERROR(r, "x.json: /measurement_lines/1/name: measurement line \"door\" is already defined at /measurement_lines/0/name");
    CHECK_ERROR(r, "x.json: /measurement_lines/1/to: point [12, 1] is outside bounds [0, 0]..[10, 10]");
    CHECK_ERROR(r, "x.json: /measurement_lines/2: missing required key \"name\"");
    CHECK_ERROR(r, "x.json: /measurement_lines/2/colour: unknown key; allowed keys are \"name\", \"from\", \"to\"");
    CHECK_ERROR(r, "x.json: /measurement_lines/3: missing required key \"to\"");
    CHECK_ERROR(r, "x.json: /measurement_lines/3/name: expected a non-empty string, got \"\"");
    CHECK_ERROR(r, "x.json: /measurement_areas/0/rect: rect [4, 4]..[11, 7] is not inside bounds [0, 0]..[10, 10]");
    CHECK_ERROR(r, "x.json: /measurement_areas/1/name: measurement area \"a\" is already defined at /measurement_areas/0/name");
    CHECK_ERROR(r, "x.json: /measurement_areas/1/rect: expected max > min on both axes, got min [4, 4], max [4, 7]");
    CHECK_ERROR(r, "x.json: /measurement_areas/2: missing required key \"rect\"");
    CHECK_ERROR(r, "x.json: /measurement_areas/3: expected an object, got 3");
    r = load(room(R"("measurement_lines": {"name": "door"})"));
    CHECK_ERROR(r, "x.json: /measurement_lines: expected an array, got an object");
    r = load(room(R"("measurement_line": [])"));
    CHECK_ERROR(r, "x.json: /measurement_line: unknown key; did you mean \"measurement_lines\"?");
}

TEST_CASE("round trip keeps measurement lines and areas") {
    const ScenarioLoad a = load(room(R"("measurement_lines": [{"name": "door", "from": [5, 0.1], "to": [5, 9.9]}],
                                        "measurement_areas": [{"name": "m", "rect": {"min": [0.3, 4], "max": [6, 7.7]}}])"));
    REQUIRE_MESSAGE(a.ok, allErrors(a));
    const std::string json = scenarioToJson(a.scenario);
    const ScenarioLoad b = load(json);
    REQUIRE_MESSAGE(b.ok, allErrors(b) << json);
    REQUIRE(b.scenario.measurementLines.size() == 1);
    CHECK(b.scenario.measurementLines[0].name == "door");
    CHECK(b.scenario.measurementLines[0].from.y == 0.1f);
    CHECK(b.scenario.measurementLines[0].to.y == 9.9f);
    REQUIRE(b.scenario.measurementAreas.size() == 1);
    CHECK(b.scenario.measurementAreas[0].rect.min.x == 0.3f);
    CHECK(b.scenario.measurementAreas[0].rect.max.y == 7.7f);
    CHECK(scenarioToJson(b.scenario) == json);
}

namespace {

/// A group of `count` agents in a 100 m x 100 m hall with these extra group members.
std::string hall(int count, const std::string& groupExtra, const std::string& extra = "") {
    std::string s = R"({"version": 1, "name": "hall", "environment": {"bounds": {"min": [0, 0], "max": [100, 100]},
        "locations": [{"name": "a", "position": [5, 5]}, {"name": "b", "position": [95, 95]}]},
      "spawn_groups": [{"count": )";
    s.append(std::to_string(count)).append(R"(, "first_id": 10, "area": {"min": [1, 1], "max": [99, 99]}, "goals": ["a", "b"])");
    if (!groupExtra.empty()) s.append(", ").append(groupExtra);
    s.append("}]");
    if (!extra.empty()) s.append(", ").append(extra);
    return s.append("}");
}

} // namespace

TEST_CASE("speed distributions: drawn speeds stay within min..max with the mean near the mean") {
    const ScenarioLoad r = load(hall(2000, R"("speed": {"mean": 1.34, "sd": 0.26, "min": 0.8, "max": 1.8})"));
    REQUIRE_MESSAGE(r.ok, allErrors(r));
    double sum = 0, sq = 0;
    for (const AgentDef& a : r.scenario.agents) {
        CHECK(a.body.preferredSpeed >= 0.8f);
        CHECK(a.body.preferredSpeed <= 1.8f);
        sum += a.body.preferredSpeed;
        sq += double(a.body.preferredSpeed) * a.body.preferredSpeed;
    }
    const double n = double(r.scenario.agents.size()), mean = sum / n, sd = std::sqrt(sq / n - mean * mean);
    CHECK(mean == doctest::Approx(1.34).epsilon(0.015));
    CHECK(sd > 0.2);  // truncation at about 2 sd narrows it a little
    CHECK(sd < 0.26);
    // The same every load; the group's positions, goals and types as without a speed.
    const ScenarioLoad again = load(hall(2000, R"("speed": {"mean": 1.34, "sd": 0.26, "min": 0.8, "max": 1.8})"));
    const ScenarioLoad plain = load(hall(2000, ""));
    REQUIRE(plain.ok);
    for (size_t i = 0; i < r.scenario.agents.size(); ++i) {
        const AgentDef &a = r.scenario.agents[i], &b = again.scenario.agents[i], &c = plain.scenario.agents[i];
        CHECK(a.body.preferredSpeed == b.body.preferredSpeed);
        CHECK(a.position.x == c.position.x);
        CHECK(a.position.y == c.position.y);
        CHECK(a.goal == c.goal);
        CHECK(a.mbti == c.mbti);
        CHECK(c.body.preferredSpeed == 1.3f);
    }
    // sd 0: everyone the mean.
    const ScenarioLoad fixed = load(hall(5, R"("speed": {"mean": 0.9})"));
    REQUIRE(fixed.ok);
    for (const AgentDef& a : fixed.scenario.agents) CHECK(a.body.preferredSpeed == 0.9f);
}

TEST_CASE("premovement: a time or a distribution, rounded to frames") {
    ScenarioLoad r = load(hall(500, R"("premovement": {"mean": 10, "sd": 3, "min": 2, "max": 20})",
                               R"("agents": [{"id": 1, "position": [50, 50], "premovement": 2.56},
                                             {"id": 2, "position": [60, 50]}])"));
    REQUIRE_MESSAGE(r.ok, allErrors(r));
    const Scenario& s = r.scenario;
    CHECK(s.agents[0].startFrame == 128); // 2.56 s at 50 frames/s
    CHECK(s.agents[1].startFrame == 0);
    double sum = 0;
    int64_t lo = 1 << 30, hi = 0;
    for (size_t i = 2; i < s.agents.size(); ++i) {
        lo = std::min(lo, s.agents[i].startFrame);
        hi = std::max(hi, s.agents[i].startFrame);
        sum += double(s.agents[i].startFrame);
    }
    CHECK(lo >= 100);
    CHECK(hi <= 1000);
    CHECK(hi - lo > 300);
    CHECK(sum / 500.0 == doctest::Approx(500.0).epsilon(0.03));
    // A fixed time for the whole group; at another frame rate, other frames.
    r = load(hall(3, R"("premovement": 1.5)", R"("parameters": {"fps": 20})"));
    REQUIRE(r.ok);
    for (const AgentDef& a : r.scenario.agents) CHECK(a.startFrame == 30);
}

TEST_CASE("speed and premovement: errors name the field and the fix") {
    ScenarioLoad r = load(hall(3, R"("speed": {"mean": 1.2, "min": 1.5, "max": 2}, "premovement": "soon")",
                               R"("agents": [{"id": 1, "position": [50, 50], "premovement": -1},
                                             {"id": 2, "position": [51, 50], "premovement": {"sd": 1, "max": 90000, "mode": 2}}])"));
    CHECK_FALSE(r.ok);
    CHECK_ERROR(r, "x.json: /spawn_groups/0/speed: expected min <= mean <= max, got min 1.5, mean 1.2, max 2; move the mean inside the range or widen it");
    CHECK_ERROR(r, "x.json: /spawn_groups/0/premovement: expected a time in seconds (0..86400) or a distribution {\"mean\", \"sd\", \"min\", \"max\"}, got \"soon\"");
    CHECK_ERROR(r, "x.json: /agents/0/premovement: expected a number in 0..86400, got -1");
    CHECK_ERROR(r, "x.json: /agents/1/premovement: missing required key \"mean\"");
    CHECK_ERROR(r, "x.json: /agents/1/premovement/max: expected a number in 0..86400, got 90000");
    CHECK_ERROR(r, "x.json: /agents/1/premovement/mode: unknown key; allowed keys are \"mean\", \"sd\", \"min\", \"max\"");
    r = load(hall(3, R"("speed": {"mean": 4, "sd": -1}, "premovement": {"mean": 5, "sd": 1, "min": 6})"));
    CHECK_ERROR(r, "x.json: /spawn_groups/0/speed/mean: expected a number in 0..3, got 4");
    CHECK_ERROR(r, "x.json: /spawn_groups/0/speed/sd: expected a number in 0..3, got -1");
    CHECK_ERROR(r, "x.json: /spawn_groups/0/premovement: expected min <= mean <= max, got min 6, mean 5, max 86400; move the mean inside the range or widen it");
    r = load(hall(3, R"("speed": {"mean": 1.2}, "body": {"preferred_speed": 1.1})"));
    CHECK_ERROR(r, "x.json: /spawn_groups/0/speed: the group gives both speed and body.preferred_speed; keep one (speed draws each agent's preferred speed)");
    r = load(hall(3, R"("speed": 1.2)"));
    CHECK_ERROR(r, "x.json: /spawn_groups/0/speed: expected an object, got 1.2");
}

TEST_CASE("round trip keeps drawn speeds and premovement frames") {
    const ScenarioLoad a = load(hall(50, R"("speed": {"mean": 1.3, "sd": 0.3, "min": 0.5, "max": 2}, "premovement": {"mean": 7.77, "sd": 2.5})",
                                     R"("parameters": {"fps": 30})"));
    REQUIRE_MESSAGE(a.ok, allErrors(a));
    const std::string json = scenarioToJson(a.scenario);
    const ScenarioLoad b = load(json);
    REQUIRE_MESSAGE(b.ok, allErrors(b) << json);
    REQUIRE(b.scenario.agents.size() == a.scenario.agents.size());
    for (size_t i = 0; i < a.scenario.agents.size(); ++i) {
        CHECK(b.scenario.agents[i].startFrame == a.scenario.agents[i].startFrame);
        CHECK(b.scenario.agents[i].body.preferredSpeed == a.scenario.agents[i].body.preferredSpeed);
    }
    CHECK(scenarioToJson(b.scenario) == json);
}

TEST_CASE("nearest exit: a goal for agents and spawn groups that needs an exit") {
    ScenarioLoad r = load(room(R"("spawn_groups": [{"count": 4, "first_id": 10, "area": {"min": [2, 2], "max": [8, 8]},
                                                    "goals": ["nearest exit"]}])"));
    REQUIRE_MESSAGE(r.ok, allErrors(r));
    for (size_t i = 1; i < r.scenario.agents.size(); ++i) {
        CHECK(r.scenario.agents[i].nearestExit);
        CHECK(r.scenario.agents[i].goal == -1);
    }
    CHECK_FALSE(r.scenario.agents[0].nearestExit);
    // Round trip.
    const std::string json = scenarioToJson(r.scenario);
    CHECK(json.find(R"("goal": "nearest exit")") != std::string::npos);
    const ScenarioLoad b = load(json);
    REQUIRE(b.ok);
    CHECK(b.scenario.agents[2].nearestExit);
    CHECK(scenarioToJson(b.scenario) == json);
    // Errors: no exit; a location of that name; a typo is an unknown location.
    r = load(R"({"version": 1, "name": "t", "environment": {"bounds": {"min": [0, 0], "max": [10, 10]},
                "locations": [{"name": "nearest exit", "position": [1, 1]}]},
                "agents": [{"id": 1, "position": [5, 5], "goal": "nearest exit"}, {"id": 2, "position": [6, 5], "goal": "nearest exti"}]})");
    CHECK_ERROR(r, "x.json: /agents/0/goal: \"nearest exit\" needs an exit, and no location is one; mark the exits with \"exit\": true");
    CHECK_ERROR(r, "x.json: /environment/locations/0/name: \"nearest exit\" is reserved for exit choice (\"goal\": \"nearest exit\"); give the location another name");
    CHECK_ERROR(r, "x.json: /agents/1/goal: location \"nearest exti\" does not exist; did you mean \"nearest exit\"?");
    // A fact's location is a place, not a choice.
    r = load(room(R"("facts": [{"id": "f", "text": "x", "location": "nearest exit"}])"));
    CHECK_ERROR(r, "x.json: /facts/0/location: location \"nearest exit\" does not exist");
}

TEST_CASE("sources: entry frames from rate or period, count or end_frame; drawn spots; round trip") {
    ScenarioLoad r = load(room(R"("sources": [{"first_id": 10, "count": 4, "area": {"min": [2, 2], "max": [4, 4]}, "rate": 3,
                                               "start_frame": 7, "goals": ["stand"], "premovement": 1},
                                              {"first_id": 20, "area": {"min": [6, 6], "max": [8, 8]}, "period": 0.5,
                                               "end_frame": 100, "goals": ["nearest exit"]}])"));
    REQUIRE_MESSAGE(r.ok, allErrors(r));
    const Scenario& s = r.scenario;
    REQUIRE(s.agents.size() == 1 + 4 + 5); // 0, 25, 50, 75, 100
    CHECK(s.agents[0].enterFrame == -1);
    const int64_t first[4] = {7, 24, 40, 57}; // 7 + round(k * 50 / 3)
    for (int k = 0; k < 4; ++k) {
        const AgentDef& a = s.agents[size_t(1 + k)];
        CHECK(a.id == 10 + k);
        CHECK(a.enterFrame == first[k]);
        CHECK(a.startFrame == first[k] + 50); // premovement from entry
        CHECK(a.goal == 1);
        CHECK(a.position.x >= 2.0f);
        CHECK(a.position.x <= 4.0f);
        CHECK(a.name == "Agent " + std::to_string(a.id));
    }
    for (int k = 0; k < 5; ++k) {
        CHECK(s.agents[size_t(5 + k)].enterFrame == 25 * k);
        CHECK(s.agents[size_t(5 + k)].nearestExit);
    }
    // The same every load.
    const ScenarioLoad again = load(room(R"("sources": [{"first_id": 10, "count": 4, "area": {"min": [2, 2], "max": [4, 4]}, "rate": 3,
                                               "start_frame": 7, "goals": ["stand"], "premovement": 1},
                                              {"first_id": 20, "area": {"min": [6, 6], "max": [8, 8]}, "period": 0.5,
                                               "end_frame": 100, "goals": ["nearest exit"]}])"));
    for (size_t i = 0; i < s.agents.size(); ++i) CHECK(again.scenario.agents[i].position.x == s.agents[i].position.x);
    // Written as agents with their enter frames; read back the same.
    const std::string json = scenarioToJson(s);
    CHECK(json.find("\"enter_frame\": 57") != std::string::npos);
    const ScenarioLoad b = load(json);
    REQUIRE_MESSAGE(b.ok, allErrors(b) << json);
    for (size_t i = 0; i < s.agents.size(); ++i) {
        CHECK(b.scenario.agents[i].enterFrame == s.agents[i].enterFrame);
        CHECK(b.scenario.agents[i].startFrame == s.agents[i].startFrame);
    }
    CHECK(scenarioToJson(b.scenario) == json);
}

TEST_CASE("sources: errors name the field and the fix") {
    ScenarioLoad r = load(R"({"version": 1, "name": "t", "environment": {"bounds": {"min": [0, 0], "max": [10, 10]}},
                                "sources": [{"first_id": 10, "count": 4, "area": {"min": [2, 2], "max": [4, 4]}, "rate": 3, "period": 1},
                                              {"first_id": 20, "count": 4, "area": {"min": [2, 2], "max": [4, 4]}},
                                              {"first_id": 30, "area": {"min": [2, 2], "max": [4, 4]}, "rate": 1},
                                              {"first_id": 40, "count": 10, "area": {"min": [2, 2], "max": [4, 4]}, "rate": 1, "end_frame": 300},
                                              {"first_id": 50, "area": {"min": [2, 2], "max": [4, 4]}, "rate": 0, "start_frame": 9, "end_frame": 8},
                                              {"first_id": 1, "count": 2, "area": {"min": [2, 2], "max": [4, 4]}, "rate": 1, "colour": 1}],
                                "agents": [{"id": 1, "position": [5, 5]}, {"id": 2, "position": [6, 5], "enter_frame": -3}]})");
    CHECK_FALSE(r.ok);
    CHECK_ERROR(r, "x.json: /sources/0/period: a source gives either rate (agents per second) or period (seconds between agents), not both; remove one");
    CHECK_ERROR(r, "x.json: /sources/1: missing rate (agents per second) or period (seconds between agents); give one");
    CHECK_ERROR(r, "x.json: /sources/2: missing required key \"count\" (or give end_frame: as many agents as enter by then)");
    CHECK_ERROR(r, "x.json: /sources/3/count: 10 agents at this rate enter until frame 450, after end_frame 300; lower count, enter them faster, or leave count out to enter as many as fit");
    CHECK_ERROR(r, "x.json: /sources/4/rate: expected a number > 0 and <= 1000, got 0");
    CHECK_ERROR(r, "x.json: /sources/5/colour: unknown key; allowed keys are \"count\", \"first_id\", \"name_prefix\", \"role\", \"mobile\", \"staff\", \"area\", \"mbti\", \"goal\", \"goals\", \"preferences\", \"knows\", \"steering\", \"body\", \"speed\", \"premovement\", \"rate\", \"period\", \"start_frame\", \"end_frame\"");
    CHECK_ERROR(r, "x.json: /sources/5/first_id: ids 1..2 include id 1, already used by /agents/0");
    CHECK_ERROR(r, "x.json: /agents/1/enter_frame: expected an integer in 0..2305843009213693951, got -3");
    r = load(room(R"("sources": [{"first_id": 50, "area": {"min": [2, 2], "max": [4, 4]}, "rate": 1, "start_frame": 9, "end_frame": 8}])"));
    CHECK_ERROR(r, "x.json: /sources/0/end_frame: end_frame 8 is before start_frame 9");
    // A source's rate keys are not a spawn group's.
    r = load(room(R"("spawn_groups": [{"first_id": 50, "count": 2, "area": {"min": [2, 2], "max": [4, 4]}, "rate": 1}])"));
    CHECK_FALSE(r.ok);
    CHECK(r.errors.size() == 1);
}

TEST_CASE("a spawn group's or source's goal: one for all, not together with goals") {
    ScenarioLoad r = load(room(R"("spawn_groups": [{"count": 3, "first_id": 10, "area": {"min": [2, 2], "max": [8, 8]}, "goal": "nearest exit"}],
                                  "sources": [{"count": 2, "first_id": 20, "area": {"min": [2, 2], "max": [8, 8]}, "rate": 1, "goal": "stand"}])"));
    REQUIRE_MESSAGE(r.ok, allErrors(r));
    for (int k = 1; k <= 3; ++k) CHECK(r.scenario.agents[size_t(k)].nearestExit);
    for (int k = 4; k <= 5; ++k) CHECK(r.scenario.agents[size_t(k)].goal == 1);
    r = load(room(R"("spawn_groups": [{"count": 3, "first_id": 10, "area": {"min": [2, 2], "max": [8, 8]}, "goal": "stand", "goals": ["door"]},
                                      {"count": 3, "first_id": 20, "area": {"min": [2, 2], "max": [8, 8]}, "goal": "stnad"}])"));
    CHECK_ERROR(r, "x.json: /spawn_groups/0/goal: give either goal (one for all) or goals (each agent draws one), not both");
    CHECK_ERROR(r, "x.json: /spawn_groups/1/goal: location \"stnad\" does not exist; did you mean \"stand\"?");
}

} // TEST_SUITE

// Scenario loading of what pedestrian studies add to a scene: measurement lines and areas
// (and, below, their errors with the exact texts and the load -> write -> load round trip).
#include "sim/scenario/scenario.h"

#include <doctest/doctest.h>

#include <algorithm>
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

} // TEST_SUITE

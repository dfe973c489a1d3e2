// Scenario loading: values and defaults, every error kind with its exact text, spawn-group
// expansion determinism, and the load -> scenarioToJson -> load round trip.
#include "sim/scenario/scenario.h"

#include <doctest/doctest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <set>
#include <string>
#include <vector>

using namespace crowd::sim;

namespace {

ScenarioLoad load(const std::string& text, int64_t seedOverride = -1) {
    return loadScenarioText(text, "x.json", seedOverride);
}

std::string allErrors(const ScenarioLoad& r) {
    std::string out;
    for (const ScenarioError& e : r.errors)
        out += "  " + e.text() + "\n";
    return out;
}

/// True when one of the errors reads exactly `text`.
bool hasError(const ScenarioLoad& r, const std::string& text) {
    return std::any_of(r.errors.begin(), r.errors.end(),
                       [&](const ScenarioError& e) { return e.text() == text; });
}

#define CHECK_ERROR(result, expected)                                                              \
    CHECK_MESSAGE(hasError(result, expected), "errors were:\n" << allErrors(result))

/// Requires exactly one error, with this text; and that nothing was half-loaded.
void checkOnlyError(const ScenarioLoad& r, const std::string& expected) {
    CHECK_FALSE(r.ok);
    CHECK(r.scenario.name.empty());
    CHECK(r.scenario.agents.empty());
    REQUIRE_MESSAGE(r.errors.size() == 1, "errors were:\n" << allErrors(r));
    CHECK(r.errors[0].text() == expected);
}

// A 10 m x 10 m room with two locations, for the error tests.
const std::string kRoom = R"("environment": {
    "bounds": {"min": [0, 0], "max": [10, 10]},
    "locations": [{"name": "door", "position": [1, 1]}, {"name": "window", "position": [9, 5]}]
  })";

/// A scene in kRoom with the given agents array and extra top-level members.
std::string scene(const std::string& agents, const std::string& extra = "") {
    return R"({"version": 1, "name": "t", )" + kRoom + (extra.empty() ? "" : ", " + extra) +
           R"(, "agents": )" + agents + "}";
}

// kRoom with one object, the painting of the paper's museum scene.
const std::string kGallery = R"("environment": {
    "bounds": {"min": [0, 0], "max": [10, 10]},
    "locations": [{"name": "door", "position": [1, 1]}, {"name": "window", "position": [9, 5]}],
    "objects": [{"name": "The Starry Night", "kind": "painting", "position": [5, 9.9]}]
  })";

/// A scene in kGallery with the given top-level members (agents 1 and 2 exist).
std::string gallery(const std::string& extra) {
    return R"({"version": 1, "name": "t", )" + kGallery +
           R"(, "agents": [{"id": 1, "position": [1, 1]}, {"id": 2, "position": [2, 2]}], )" +
           extra + "}";
}

/// A scene with only bounds and the given environment members and top-level members.
std::string bare(const std::string& environment, const std::string& extra = "") {
    return R"({"version": 1, "name": "t", "environment": {"bounds": {"min": [0, 0], "max": [10, 10]})" +
           (environment.empty() ? "" : ", " + environment) + "}" +
           (extra.empty() ? "" : ", " + extra) + "}";
}

bool same(Vec2 a, Vec2 b) {
    return a.x == b.x && a.y == b.y;
}
bool same(const Rect& a, const Rect& b) {
    return same(a.min, b.min) && same(a.max, b.max);
}
bool same(const SteeringParams& a, const SteeringParams& b) {
    return a.pathFollowing == b.pathFollowing && a.avoidance == b.avoidance &&
           a.cohesion == b.cohesion && a.alignment == b.alignment && a.separation == b.separation &&
           a.maxForce == b.maxForce && a.maxSpeed == b.maxSpeed;
}
bool same(const BodyParams& a, const BodyParams& b) {
    return a.radius == b.radius && a.preferredSpeed == b.preferredSpeed;
}
bool same(const AgentDef& a, const AgentDef& b) {
    return a.id == b.id && a.name == b.name && a.role == b.role && a.mobile == b.mobile &&
           a.mbti == b.mbti && a.friends == b.friends && a.goal == b.goal &&
           same(a.position, b.position) && same(a.steering, b.steering) &&
           a.cohesionNeighbours == b.cohesionNeighbours && same(a.body, b.body) &&
           a.preferences == b.preferences && a.startFrame == b.startFrame && a.nearestExit == b.nearestExit &&
           a.enterFrame == b.enterFrame;
}
bool same(const SceneObject& a, const SceneObject& b) {
    return a.name == b.name && a.kind == b.kind && a.state == b.state &&
           a.description == b.description && same(a.position, b.position) && same(a.size, b.size) &&
           a.elevation == b.elevation && a.facing == b.facing && a.tilt == b.tilt;
}
bool same(const Fact& a, const Fact& b) {
    return a.key == b.key && a.text == b.text && a.location == b.location && a.knowers == b.knowers;
}
bool same(const ScheduledEvent& a, const ScheduledEvent& b) {
    return a.frame == b.frame && a.type == b.type && a.text == b.text && a.object == b.object &&
           a.hasPosition == b.hasPosition && same(a.position, b.position) &&
           a.hasElevation == b.hasElevation && a.elevation == b.elevation &&
           a.hasTilt == b.hasTilt && a.tilt == b.tilt &&
           a.description == b.description && a.radius == b.radius && a.speaker == b.speaker &&
           a.location == b.location && a.open == b.open;
}

/// Field-by-field equality of everything a scenario file holds (not sourcePath).
void checkSameScenario(const Scenario& a, const Scenario& b) {
    CHECK(a.version == b.version);
    CHECK(a.name == b.name);
    CHECK(a.description == b.description);
    CHECK(a.environmentText == b.environmentText);
    CHECK(a.environmentGltf == b.environmentGltf);
    CHECK(same(a.bounds, b.bounds));
    REQUIRE(a.floor.size() == b.floor.size());
    for (size_t i = 0; i < a.floor.size(); ++i)
        CHECK(same(a.floor[i], b.floor[i]));
    REQUIRE(a.walls.size() == b.walls.size());
    for (size_t i = 0; i < a.walls.size(); ++i) {
        const Wall &wa = a.walls[i], &wb = b.walls[i];
        CHECK(wa.name == wb.name);
        REQUIRE(wa.points.size() == wb.points.size());
        for (size_t k = 0; k < wa.points.size(); ++k)
            CHECK(same(wa.points[k], wb.points[k]));
        CHECK(wa.thickness == wb.thickness);
        CHECK(wa.height == wb.height);
    }
    REQUIRE(a.obstacles.size() == b.obstacles.size());
    for (size_t i = 0; i < a.obstacles.size(); ++i) {
        const Obstacle &oa = a.obstacles[i], &ob = b.obstacles[i];
        CHECK(oa.name == ob.name);
        CHECK(same(oa.center, ob.center));
        CHECK(same(oa.size, ob.size));
        CHECK(oa.rotation == ob.rotation);
        CHECK(oa.height == ob.height);
    }
    REQUIRE(a.locations.size() == b.locations.size());
    for (size_t i = 0; i < a.locations.size(); ++i) {
        const Location &la = a.locations[i], &lb = b.locations[i];
        CHECK(la.name == lb.name);
        CHECK(same(la.position, lb.position));
        CHECK(la.radius == lb.radius);
        CHECK(la.description == lb.description);
        CHECK(la.exit == lb.exit);
    }
    REQUIRE(a.objects.size() == b.objects.size());
    for (size_t i = 0; i < a.objects.size(); ++i)
        CHECK_MESSAGE(same(a.objects[i], b.objects[i]), "object " << i);
    REQUIRE(a.facts.size() == b.facts.size());
    for (size_t i = 0; i < a.facts.size(); ++i)
        CHECK_MESSAGE(same(a.facts[i], b.facts[i]), "fact " << i);
    REQUIRE(a.events.size() == b.events.size());
    for (size_t i = 0; i < a.events.size(); ++i)
        CHECK_MESSAGE(same(a.events[i], b.events[i]), "event " << i);
    CHECK(a.params.fps == b.params.fps);
    CHECK(a.params.decisionInterval == b.params.decisionInterval);
    CHECK(a.params.historyLength == b.params.historyLength);
    CHECK(a.params.dialogRadius == b.params.dialogRadius);
    CHECK(a.params.groupMax == b.params.groupMax);
    CHECK(a.params.seed == b.params.seed);
    CHECK(a.params.pathBudget == b.params.pathBudget);
    CHECK(same(a.steeringDefaults, b.steeringDefaults));
    CHECK(same(a.bodyDefaults, b.bodyDefaults));
    REQUIRE(a.agents.size() == b.agents.size());
    for (size_t i = 0; i < a.agents.size(); ++i)
        CHECK_MESSAGE(same(a.agents[i], b.agents[i]), "agent index " << i);
}

const char* kFullScene = R"({
  "version": 1,
  "name": "Club fair",
  "description": "Stands in a hall.",
  "environment": {
    "description": "A hall with stands.",
    "bounds": {"min": [-5, -2.5], "max": [20, 12.75]},
    "floor": [{"min": [-5, -2.5], "max": [10, 12.75]}, {"min": [10, 0], "max": [20, 5]}],
    "walls": [
      {"name": "north", "points": [[-5, 12.75], [20, 12.75]], "thickness": 0.3, "height": 3},
      {"points": [[0, 0], [0.1, 0.7], [0.3, 0.9]]}
    ],
    "obstacles": [
      {"name": "stand A", "center": [2, 3], "size": [2, 1], "rotation": 45.5, "height": 1.1},
      {"name": "stand B", "center": [6, 3], "size": [0.3, 0.01]}
    ],
    "locations": [
      {"name": "entrance", "position": [-4, 0], "radius": 2, "description": "Main door.", "exit": true},
      {"name": "chess club", "position": [2, 4.5]},
      {"name": "robotics", "position": [6, 4.5], "radius": 0.1},
      {"name": "international center", "position": [15, 2]}
    ],
    "objects": [
      {"name": "The Starry Night", "kind": "painting", "position": [9, 12.5], "size": [0.92, 0.74],
       "elevation": 1.6, "facing": -90, "state": "hanging on the north wall", "description": "Van Gogh, 1889."},
      {"name": "banner", "position": [0, 0]}
    ]
  },
  "facts": [
    {"id": "free_tshirts", "text": "The international center is giving out free T-shirts.",
     "location": "international center", "known_by": [36, 101]},
    {"id": "chess_2pm", "text": "The chess club plays a simultaneous game at 2 pm.", "location": null},
    {"id": "x", "text": "Nobody knows this."}
  ],
  "parameters": {"fps": 60, "decision_interval": 120, "history_length": 20, "dialog_radius": 2.25,
                 "group_max": 4, "seed": 9223372036854775807, "path_budget": 64},
  "steering_defaults": {"avoidance": 3.5, "max_speed": 1.1},
  "body_defaults": {"radius": 0.3},
  "agents": [
    {"id": 36, "name": "Alice", "role": "staff", "mobile": false, "mbti": "ENFJ", "friends": [7, 100],
     "preferences": "Likes loud music.", "knows": ["chess_2pm", "free_tshirts"],
     "goal": "chess club", "position": [2.5, 5.0], "steering": {"cohesion": 0.7, "max_force": 0.1},
     "cohesion_neighbours": [7], "body": {"preferred_speed": 0.9}},
    {"id": 7, "position": [0.3, 0.1], "goal": null, "knows": []}
  ],
  "spawn_groups": [
    {"count": 5, "first_id": 100, "name_prefix": "Student", "role": "student", "area": {"min": [10, 0], "max": [20, 5]},
     "mbti": {"INTP": 1, "ESFJ": 3}, "goals": ["chess club", "robotics"], "steering": {"separation": 2},
     "body": {"radius": 0.2}, "preferences": ["impressionism", "sculpture"], "knows": ["free_tshirts"]},
    {"count": 3, "first_id": 0, "mobile": false, "area": {"min": [0, 0], "max": [1, 1]}}
  ],
  "events": [
    {"frame": 799, "kind": "object_state", "object": "The Starry Night", "state": "fallen and cracked",
     "position": [9, 12], "elevation": 0, "description": "Shards of frame on the floor."},
    {"frame": 100, "kind": "location", "location": "robotics", "open": false},
    {"frame": 799, "kind": "environment", "text": "A painting has fallen."},
    {"frame": 0, "kind": "announcement", "text": "Welcome to the fair!", "position": [-4, 0],
     "radius": 1000, "speaker": 36},
    {"frame": 800, "kind": "object_state", "object": "banner", "state": "torn"},
    {"frame": 100, "kind": "announcement", "text": "Robotics closes.", "position": [6, 4.5], "radius": 0.1}
  ]
})";

} // namespace

TEST_SUITE("scenario") {

    TEST_CASE("a valid scene loads with the values given and the documented defaults") {
        ScenarioLoad r = load(kFullScene);
        REQUIRE_MESSAGE(r.ok, allErrors(r));
        CHECK(r.errors.empty());
        const Scenario& s = r.scenario;
        CHECK(s.version == 1);
        CHECK(s.name == "Club fair");
        CHECK(s.description == "Stands in a hall.");
        CHECK(s.sourcePath.empty());
        CHECK(s.environmentText == "A hall with stands.");
        CHECK(same(s.bounds, Rect{{-5, -2.5f}, {20, 12.75f}}));
        REQUIRE(s.floor.size() == 2);
        CHECK(same(s.floor[1], Rect{{10, 0}, {20, 5}}));

        REQUIRE(s.walls.size() == 2);
        CHECK(s.walls[0].name == "north");
        CHECK(s.walls[0].thickness == 0.3f);
        CHECK(s.walls[0].height == 3.0f);
        CHECK(s.walls[1].name.empty());
        REQUIRE(s.walls[1].points.size() == 3);
        CHECK(same(s.walls[1].points[1], Vec2{0.1f, 0.7f}));
        CHECK(s.walls[1].thickness == 0.2f); // defaults
        CHECK(s.walls[1].height == 2.5f);

        REQUIRE(s.obstacles.size() == 2);
        CHECK(s.obstacles[0].rotation == 45.5f);
        CHECK(s.obstacles[0].height == 1.1f);
        CHECK(same(s.obstacles[1].size, Vec2{0.3f, 0.01f}));
        CHECK(s.obstacles[1].rotation == 0.0f);
        CHECK(s.obstacles[1].height == 1.0f);

        REQUIRE(s.locations.size() == 4);
        CHECK(s.locations[0].exit);
        CHECK(s.locations[0].radius == 2.0f);
        CHECK(s.locations[0].description == "Main door.");
        CHECK_FALSE(s.locations[1].exit);
        CHECK(s.locations[1].radius == 1.0f);
        CHECK(s.findLocation("robotics") == 2);
        CHECK(s.findLocation("nowhere") == -1);

        CHECK(s.params.fps == 60);
        CHECK(s.params.decisionInterval == 120);
        CHECK(s.params.historyLength == 20);
        CHECK(s.params.dialogRadius == 2.25f);
        CHECK(s.params.groupMax == 4);
        CHECK(s.params.seed == 9223372036854775807ull);
        CHECK(s.params.pathBudget == 64);

        // Scenario defaults override the built-in ones field by field.
        CHECK(s.steeringDefaults.avoidance == 3.5f);
        CHECK(s.steeringDefaults.maxSpeed == 1.1f);
        CHECK(s.steeringDefaults.pathFollowing == 1.0f);
        CHECK(s.bodyDefaults.radius == 0.3f);
        CHECK(s.bodyDefaults.preferredSpeed == 1.3f);

        // 2 explicit + 5 + 3 spawned, ordered by id.
        REQUIRE(s.agents.size() == 10);
        for (size_t i = 1; i < s.agents.size(); ++i)
            CHECK(s.agents[i - 1].id < s.agents[i].id);
        const int alice = s.findAgent(36);
        const int seven = s.findAgent(7);
        REQUIRE(alice >= 0);
        REQUIRE(seven >= 0);
        CHECK(s.findAgent(99) == -1);
        const AgentDef& a = s.agents[static_cast<size_t>(alice)];
        CHECK(a.name == "Alice");
        CHECK(a.role == "staff");
        CHECK_FALSE(a.mobile);
        CHECK(a.mbti == findMbti("ENFJ"));
        CHECK(a.friends == std::vector<int>{seven, s.findAgent(100)});
        CHECK(a.cohesionNeighbours == std::vector<int>{seven});
        CHECK(a.goal == 1);
        CHECK(same(a.position, Vec2{2.5f, 5.0f}));
        CHECK(a.steering.cohesion == 0.7f);
        CHECK(a.steering.maxForce == 0.1f);
        CHECK(a.steering.avoidance == 3.5f); // from steering_defaults
        CHECK(a.body.radius == 0.3f);        // from body_defaults
        CHECK(a.body.preferredSpeed == 0.9f);

        const AgentDef& b = s.agents[static_cast<size_t>(seven)];
        CHECK(b.name == "Agent 7");
        CHECK(b.role == "visitor");
        CHECK(b.mobile);
        CHECK(b.goal == -1);
        CHECK(b.mbti >= 0);
        CHECK(b.mbti < 16);
        CHECK(b.friends.empty());
        CHECK(same(b.steering, s.steeringDefaults));
        CHECK(same(b.body, s.bodyDefaults));

        const AgentDef& st = s.agents[static_cast<size_t>(s.findAgent(102))];
        CHECK(st.name == "Student 102");
        CHECK(st.role == "student");
        CHECK(st.mobile);
        CHECK(st.steering.separation == 2.0f);
        CHECK(st.steering.avoidance == 3.5f);
        CHECK(st.body.radius == 0.2f);
        CHECK((st.goal == 1 || st.goal == 2));
        CHECK((st.mbti == findMbti("INTP") || st.mbti == findMbti("ESFJ")));

        const AgentDef& g0 = s.agents[0];
        CHECK(g0.id == 0);
        CHECK(g0.name == "Agent 0");
        CHECK_FALSE(g0.mobile);
        CHECK(g0.goal == -1);

        // Preferences: free text on agents, drawn from the list in spawn groups.
        CHECK(a.preferences == "Likes loud music.");
        CHECK(b.preferences.empty());
        CHECK(g0.preferences.empty());
        for (int id = 100; id < 105; ++id) {
            const std::string& pref = s.agents[static_cast<size_t>(s.findAgent(id))].preferences;
            CHECK((pref == "impressionism" || pref == "sculpture"));
        }

        // Objects.
        REQUIRE(s.objects.size() == 2);
        const SceneObject& sn = s.objects[0];
        CHECK(sn.name == "The Starry Night");
        CHECK(sn.kind == "painting");
        CHECK(same(sn.position, Vec2{9, 12.5f}));
        CHECK(same(sn.size, Vec2{0.92f, 0.74f}));
        CHECK(sn.elevation == 1.6f);
        CHECK(sn.facing == -90.0f);
        CHECK(sn.state == "hanging on the north wall");
        CHECK(sn.description == "Van Gogh, 1889.");
        const SceneObject& banner = s.objects[1]; // defaults
        CHECK(banner.kind == "object");
        CHECK(same(banner.size, Vec2{1, 1}));
        CHECK(banner.elevation == 1.5f);
        CHECK(banner.facing == 0.0f);
        CHECK(banner.state.empty());
        CHECK(banner.description.empty());
        CHECK(s.findObject("banner") == 1);
        CHECK(s.findObject("Banner") == -1);

        // Facts: known_by, agents' "knows" and groups' "knows" merge into ascending indices.
        REQUIRE(s.facts.size() == 3);
        CHECK(s.findFact("free_tshirts") == 0);
        CHECK(s.findFact("x") == 2);
        CHECK(s.findFact("nothing") == -1);
        const Fact& tshirts = s.facts[0];
        CHECK(tshirts.key == "free_tshirts");
        CHECK(tshirts.text == "The international center is giving out free T-shirts.");
        CHECK(tshirts.location == 3);
        std::vector<int> expected = {alice};
        for (int id = 100; id < 105; ++id)
            expected.push_back(s.findAgent(id)); // 101 listed twice: once in the list
        std::sort(expected.begin(), expected.end());
        CHECK(tshirts.knowers == expected);
        CHECK(s.facts[1].location == -1);
        CHECK(s.facts[1].knowers == std::vector<int>{alice});
        CHECK(s.facts[2].knowers.empty());

        // Events, stably sorted by frame.
        REQUIRE(s.events.size() == 6);
        const std::vector<int64_t> frames = {0, 100, 100, 799, 799, 800};
        for (size_t i = 0; i < frames.size(); ++i)
            CHECK(s.events[i].frame == frames[i]);
        const ScheduledEvent& welcome = s.events[0];
        CHECK(welcome.type == EventType::Announcement);
        CHECK(welcome.text == "Welcome to the fair!");
        CHECK(welcome.hasPosition);
        CHECK(same(welcome.position, Vec2{-4, 0}));
        CHECK(welcome.radius == 1000.0f);
        CHECK(welcome.speaker == alice);
        const ScheduledEvent& closing = s.events[1];
        CHECK(closing.type == EventType::LocationState);
        CHECK(closing.location == 2);
        CHECK_FALSE(closing.open);
        CHECK(s.events[2].type == EventType::Announcement);
        CHECK(s.events[2].speaker == -1);
        CHECK(s.events[2].radius == 0.1f);
        const ScheduledEvent& fall = s.events[3];
        CHECK(fall.type == EventType::ObjectState);
        CHECK(fall.object == 0);
        CHECK(fall.text == "fallen and cracked");
        CHECK(fall.hasPosition);
        CHECK(same(fall.position, Vec2{9, 12}));
        CHECK(fall.hasElevation);
        CHECK(fall.elevation == 0.0f);
        CHECK(fall.description == "Shards of frame on the floor.");
        CHECK(s.events[4].type == EventType::Environment);
        CHECK(s.events[4].text == "A painting has fallen.");
        const ScheduledEvent& torn = s.events[5];
        CHECK(torn.object == 1);
        CHECK(torn.text == "torn");
        CHECK_FALSE(torn.hasPosition);
        CHECK_FALSE(torn.hasElevation);
        CHECK(torn.description.empty());
    }

    TEST_CASE("built-in defaults when the scene gives none") {
        ScenarioLoad r = load(
            R"({"version": 1, "name": "empty", "environment": {"bounds": {"min": [0, 0], "max": [1, 1]}}})");
        REQUIRE_MESSAGE(r.ok, allErrors(r));
        const Scenario& s = r.scenario;
        CHECK(s.agents.empty()); // empty scenes are fine
        CHECK(s.floor.empty());
        CHECK(s.description.empty());
        const Parameters def;
        CHECK(s.params.fps == 50);
        CHECK(s.params.decisionInterval == 100);
        CHECK(s.params.historyLength == 50);
        CHECK(s.params.dialogRadius == 1.5f);
        CHECK(s.params.groupMax == 6);
        CHECK(s.params.seed == 1);
        CHECK(s.params.pathBudget == 128);
        CHECK(same(s.steeringDefaults, SteeringParams{}));
        CHECK(same(s.bodyDefaults, BodyParams{}));
    }

    TEST_CASE("a default MBTI is drawn from the seed, the same every time") {
        const std::string text =
            scene(R"([{"id": 1, "position": [1, 1]}, {"id": 2, "position": [2, 2]}])");
        ScenarioLoad a = load(text), b = load(text);
        REQUIRE(a.ok);
        REQUIRE(b.ok);
        CHECK(a.scenario.agents[0].mbti == b.scenario.agents[0].mbti);
        CHECK(a.scenario.agents[1].mbti == b.scenario.agents[1].mbti);
        // Over many seeds the draw covers the types.
        std::set<int> seen;
        for (int seed = 0; seed < 200; ++seed)
            seen.insert(load(text, seed).scenario.agents[0].mbti);
        CHECK(seen.size() == 16);
    }

    TEST_CASE("unknown keys suggest the closest allowed key or list them") {
        ScenarioLoad r = load(
            R"({"version": 1, "name": "t", "environment": {"bounds": {"min": [0, 0], "max": [10, 10]},
                              "locatons": []}, "parameters": {"FPS": 30, "velocity": 2}})");
        CHECK_FALSE(r.ok);
        CHECK(r.errors.size() == 3);
        CHECK_ERROR(r, R"(x.json: /environment/locatons: unknown key; did you mean "locations"?)");
        CHECK_ERROR(r, R"(x.json: /parameters/FPS: unknown key; did you mean "fps"?)");
        CHECK_ERROR(
            r,
            R"(x.json: /parameters/velocity: unknown key; allowed keys are "fps", "decision_interval", )"
            R"("decision_stagger", "history_length", "dialog_radius", "group_max", "seed", "path_budget", )"
            R"("llm_model")");
    }

    TEST_CASE("pointers escape ~ and / (RFC 6901)") {
        ScenarioLoad r = load(scene("[]", R"("a/b~c": 1)"));
        CHECK_ERROR(
            r,
            R"(x.json: /a~1b~0c: unknown key; allowed keys are "$schema", "version", "name", )"
            R"("description", "environment", "parameters", "steering_defaults", "body_defaults", )"
            R"("facts", "agents", "spawn_groups", "sources", "events", "measurement_lines", "measurement_areas")");
    }

    TEST_CASE("wrong types say what was expected and what was found") {
        ScenarioLoad r = load(
            R"({"version": 1, "name": 5, "environment": {"bounds": {"min": [0, 0], "max": [10, 10]},
        "walls": {}, "obstacles": [7]},
        "parameters": {"fps": "fast", "decision_interval": 2.5, "dialog_radius": true, "seed": -3},
        "agents": [{"id": "a", "position": [1, "2"], "mobile": "yes", "goal": 3, "friends": 4,
                    "cohesion_neighbours": [1.5], "mbti": 16, "steering": [], "body": null}]})");
        CHECK_FALSE(r.ok);
        CHECK_ERROR(r, "x.json: /name: expected a string, got 5");
        CHECK_ERROR(r, "x.json: /environment/walls: expected an array, got an object");
        CHECK_ERROR(r, "x.json: /environment/obstacles/0: expected an object, got 7");
        CHECK_ERROR(r, R"(x.json: /parameters/fps: expected an integer in 10..240, got "fast")");
        CHECK_ERROR(
            r, "x.json: /parameters/decision_interval: expected an integer in 1..100000, got 2.5");
        CHECK_ERROR(r, "x.json: /parameters/dialog_radius: expected a number in 0.1..10, got true");
        CHECK_ERROR(
            r, "x.json: /parameters/seed: expected an integer in 0..9223372036854775807, got -3");
        CHECK_ERROR(r, R"(x.json: /agents/0/id: expected an integer in 0..2147483647, got "a")");
        CHECK_ERROR(
            r, R"(x.json: /agents/0/position/1: expected a number in -100000..100000, got "2")");
        CHECK_ERROR(r, R"(x.json: /agents/0/mobile: expected true or false, got "yes")");
        CHECK_ERROR(r, "x.json: /agents/0/goal: expected a location name or null, got 3");
        CHECK_ERROR(r, "x.json: /agents/0/friends: expected an array of agent ids, got 4");
        CHECK_ERROR(r, "x.json: /agents/0/cohesion_neighbours/0: expected an agent id, an integer "
                       "in 0..2147483647, got 1.5");
        CHECK_ERROR(
            r,
            R"(x.json: /agents/0/mbti: expected one of the 16 MBTI types ("ISTJ", "ISFJ", "INFJ", "INTJ", )"
            R"("ISTP", "ISFP", "INFP", "INTP", "ESTP", "ESFP", "ENFP", "ENTP", "ESTJ", "ESFJ", "ENFJ", "ENTJ"), got 16)");
        CHECK_ERROR(r, "x.json: /agents/0/steering: expected an object, got an empty array");
        CHECK_ERROR(r, "x.json: /agents/0/body: expected an object, got null");
        CHECK(r.errors.size() == 16);
    }

    TEST_CASE("values out of range") {
        checkOnlyError(load(scene("[]", R"("parameters": {"fps": 500})")),
                       "x.json: /parameters/fps: expected an integer in 10..240, got 500");
        checkOnlyError(load(scene("[]", R"("body_defaults": {"radius": 0.8})")),
                       "x.json: /body_defaults/radius: expected a number in 0.1..0.5, got 0.8");
        checkOnlyError(
            load(scene("[]", R"("steering_defaults": {"max_force": 0.05})")),
            "x.json: /steering_defaults/max_force: expected a number in 0.1..20, got 0.05");
        checkOnlyError(load(scene(R"([{"id": -1, "position": [1, 1]}])")),
                       "x.json: /agents/0/id: expected an integer in 0..2147483647, got -1");
        checkOnlyError(
            load(scene(R"([{"id": 1, "position": [1, 1e6]}])")),
            "x.json: /agents/0/position/1: expected a number in -100000..100000, got 1000000");
        checkOnlyError(load(scene(R"([{"id": 1, "position": [1, 2, 3]}])")),
                       "x.json: /agents/0/position: expected [x, y], an array of 2 numbers, got an "
                       "array of 3 elements");
        checkOnlyError(
            load(scene(R"([{"id": 1, "position": [12, 3]}])")),
            "x.json: /agents/0/position: position [12, 3] is outside bounds [0, 0]..[10, 10]");
        checkOnlyError(
            load(
                R"({"version": 1, "name": "t", "environment": {"bounds": {"min": [0, 0], "max": [10, 0]}}})"),
            "x.json: /environment/bounds: expected max > min on both axes, got min [0, 0], max "
            "[10, 0]");
        checkOnlyError(
            load(
                R"({"version": 1, "name": "t", "environment": {"bounds": {"min": [0, 0], "max": [10, 10]},
                             "floor": [{"min": [5, 5], "max": [11, 6]}]}})"),
            "x.json: /environment/floor/0: rect [5, 5]..[11, 6] is not inside bounds [0, 0]..[10, "
            "10]");
        checkOnlyError(
            load(
                R"({"version": 1, "name": "t", "environment": {"bounds": {"min": [0, 0], "max": [10, 10]},
                             "obstacles": [{"name": "box", "center": [5, 5], "size": [0, 1]}]}})"),
            "x.json: /environment/obstacles/0/size/0: expected a number > 0 and <= 100000, got 0");
        checkOnlyError(
            load(
                R"({"version": 1, "name": "t", "environment": {"bounds": {"min": [0, 0], "max": [10, 10]},
                             "walls": [{"points": [[0, 0]]}]}})"),
            "x.json: /environment/walls/0/points: expected an array of at least 2 points [x, y], "
            "got an array of 1 element");
        checkOnlyError(
            load(
                R"({"version": 1, "name": "t", "environment": {"bounds": {"min": [0, 0], "max": [10, 10]},
                             "locations": [{"name": "far", "position": [5, 5], "radius": 60}]}})"),
            "x.json: /environment/locations/0/radius: expected a number in 0.1..50, got 60");
        checkOnlyError(
            load(
                R"({"version": 1.0, "name": "t", "environment": {"bounds": {"min": [0, 0], "max": [10, 10]}}})"),
            "x.json: /version: expected 1 (the only version this program reads), got 1.0");
        checkOnlyError(load(scene("[]", R"("parameters": {"fps": 3e1})")),
                       "x.json: /parameters/fps: expected an integer in 10..240, got 30.0");
        checkOnlyError(
            load(
                R"({"version": 2, "name": "t", "environment": {"bounds": {"min": [0, 0], "max": [10, 10]}}})"),
            "x.json: /version: expected 1 (the only version this program reads), got 2");
    }

    TEST_CASE("missing required keys are reported at the object that lacks them") {
        ScenarioLoad r = load(R"({"environment": {"locations": [{"position": [1, 1]}]},
                              "agents": [{"name": "nobody"}]})");
        CHECK_ERROR(r, R"(x.json: missing required key "version")");
        CHECK_ERROR(r, R"(x.json: missing required key "name")");
        CHECK_ERROR(r, R"(x.json: /environment: missing required key "bounds")");
        CHECK_ERROR(r, R"(x.json: /environment/locations/0: missing required key "name")");
        CHECK_ERROR(r, R"(x.json: /agents/0: missing required key "id")");
        CHECK_ERROR(r, R"(x.json: /agents/0: missing required key "position")");
        CHECK(r.errors.size() == 6);
    }

    TEST_CASE("friend and neighbour ids must exist, not be the agent itself, and not repeat") {
        ScenarioLoad r = load(scene(R"([{"id": 1, "position": [1, 1]},
                                   {"id": 2, "position": [2, 2], "friends": [57, 2, 1, 1], "cohesion_neighbours": [2, 9]}])"));
        CHECK_FALSE(r.ok);
        CHECK_ERROR(r, "x.json: /agents/1/friends/0: agent 57 does not exist");
        CHECK_ERROR(r, "x.json: /agents/1/friends/1: an agent cannot be its own friend");
        CHECK_ERROR(
            r, "x.json: /agents/1/friends/3: agent 1 is already listed at /agents/1/friends/2");
        CHECK_ERROR(r, "x.json: /agents/1/cohesion_neighbours/0: an agent cannot be its own "
                       "cohesion neighbour");
        CHECK_ERROR(r, "x.json: /agents/1/cohesion_neighbours/1: agent 9 does not exist");
        CHECK(r.errors.size() == 5);
    }

    TEST_CASE("duplicate ids and names") {
        checkOnlyError(
            load(scene(R"([{"id": 4, "position": [1, 1]}, {"id": 4, "position": [2, 2]}])")),
            "x.json: /agents/1/id: id 4 is already used by /agents/0");
        checkOnlyError(
            load(
                R"({"version": 1, "name": "t", "environment": {"bounds": {"min": [0, 0], "max": [10, 10]},
                             "locations": [{"name": "a", "position": [1, 1]}, {"name": "a", "position": [2, 2]}]}})"),
            R"(x.json: /environment/locations/1/name: location "a" is already defined at /environment/locations/0/name)");
        checkOnlyError(
            load(
                R"({"version": 1, "name": "t", "environment": {"bounds": {"min": [0, 0], "max": [10, 10]},
                             "obstacles": [{"name": "t", "center": [1, 1], "size": [1, 1]},
                                           {"name": "t", "center": [2, 2], "size": [1, 1]}]}})"),
            R"(x.json: /environment/obstacles/1/name: obstacle "t" is already defined at /environment/obstacles/0/name)");
        // Spawn-group collisions point at the group, whichever side came first in the file.
        checkOnlyError(
            load(scene(
                R"([{"id": 12, "position": [1, 1]}])",
                R"("spawn_groups": [{"count": 5, "first_id": 10, "area": {"min": [0, 0], "max": [1, 1]}}])")),
            "x.json: /spawn_groups/0/first_id: ids 10..14 include id 12, already used by "
            "/agents/0");
        checkOnlyError(
            load(scene(
                "[]",
                R"("spawn_groups": [{"count": 5, "first_id": 10, "area": {"min": [0, 0], "max": [1, 1]}},
                                                        {"count": 5, "first_id": 0, "area": {"min": [0, 0], "max": [1, 1]}},
                                                        {"count": 5, "first_id": 14, "area": {"min": [0, 0], "max": [1, 1]}}])")),
            "x.json: /spawn_groups/2/first_id: ids 14..18 include id 14, already used by spawn "
            "group "
            "/spawn_groups/0 (ids 10..14)");
    }

    TEST_CASE("duplicate JSON keys are errors rather than silently merged") {
        checkOnlyError(load(R"({"version": 1, "name": "a", "name": "b",
                            "environment": {"bounds": {"min": [0, 0], "max": [10, 10]}}})"),
                       "x.json: /name: duplicate key; each key may appear only once in an object");
        checkOnlyError(
            load(scene(
                R"([{"id": 1, "position": [1, 1]}, {"id": 2, "position": [1, 1], "position": [2, 2]}])")),
            "x.json: /agents/1/position: duplicate key; each key may appear only once in an "
            "object");
    }

    TEST_CASE("goals must name a location") {
        checkOnlyError(
            load(scene(R"([{"id": 1, "position": [1, 1], "goal": "windw"}])")),
            R"(x.json: /agents/0/goal: location "windw" does not exist; did you mean "window"?)");
        checkOnlyError(load(scene(R"([{"id": 1, "position": [1, 1], "goal": "kitchen"}])")),
                       R"(x.json: /agents/0/goal: location "kitchen" does not exist)");
        checkOnlyError(
            load(
                R"({"version": 1, "name": "t", "environment": {"bounds": {"min": [0, 0], "max": [10, 10]}},
                            "agents": [{"id": 1, "position": [1, 1], "goal": "door"}]})"),
            R"(x.json: /agents/0/goal: location "door" does not exist; the scenario defines no locations)");
        checkOnlyError(
            load(scene(
                "[]",
                R"("spawn_groups": [{"count": 2, "first_id": 0, "area": {"min": [0, 0], "max": [1, 1]},
                                                        "goals": ["door", "Door2"]}])")),
            R"(x.json: /spawn_groups/0/goals/1: location "Door2" does not exist; did you mean "door"?)");
    }

    TEST_CASE("MBTI types are case-sensitive four-letter codes") {
        checkOnlyError(
            load(scene(R"([{"id": 1, "position": [1, 1], "mbti": "intj"}])")),
            R"(x.json: /agents/0/mbti: expected one of the 16 MBTI types, got "intj"; did you mean "INTJ"?)");
        checkOnlyError(
            load(scene(
                "[]",
                R"("spawn_groups": [{"count": 2, "first_id": 0, "area": {"min": [0, 0], "max": [1, 1]},
                                                        "mbti": {"INTJ": 1, "ITNP": 2}}])")),
            R"(x.json: /spawn_groups/0/mbti/ITNP: unknown key; did you mean "INTP"?)");
        checkOnlyError(
            load(scene(
                "[]",
                R"("spawn_groups": [{"count": 2, "first_id": 0, "area": {"min": [0, 0], "max": [1, 1]},
                                                        "mbti": {"INTJ": 0}}])")),
            "x.json: /spawn_groups/0/mbti: expected at least one MBTI weight > 0");
        checkOnlyError(
            load(scene(
                "[]",
                R"("spawn_groups": [{"count": 2, "first_id": 0, "area": {"min": [0, 0], "max": [1, 1]},
                                                        "mbti": "random"}])")),
            R"(x.json: /spawn_groups/0/mbti: expected "uniform" or an object of MBTI type weights, got "random")");
    }

    TEST_CASE("syntax errors give line and column") {
        checkOnlyError(
            load("{\n  \"version\": 1,\n  }"),
            "x.json: syntax error at line 3, column 3: unexpected '}'; expected string literal");
        checkOnlyError(
            load("{\"version\": tru}"),
            R"(x.json: syntax error at line 1, column 16: invalid literal; last read: '"version": tru}')");
        checkOnlyError(load(""), "x.json: syntax error at line 1, column 1: unexpected end of "
                                 "input; expected '[', '{', or a literal");
        // Columns count characters, not bytes.
        checkOnlyError(
            load("{\"name\": \"é\" \"x\"}"),
            "x.json: syntax error at line 1, column 16: unexpected string literal; expected '}'");
        checkOnlyError(
            load("{\n\"version\": 1e400}"),
            "x.json: invalid number at line 2, column 16: number overflow parsing '1e400'");
        checkOnlyError(
            load("[1, 2]"),
            "x.json: expected a JSON object at the top level, got an array of 2 elements");
    }

    TEST_CASE("a missing file says so; a file loads with its path") {
        checkOnlyError(loadScenarioFile("/nonexistent/club_fair.json"),
                       "/nonexistent/club_fair.json: file not found");
        const std::string path = std::string(CROWD_SOURCE_DIR) + "/scenarios/tests/minimal.json";
        ScenarioLoad r = loadScenarioFile(path);
        REQUIRE_MESSAGE(r.ok, allErrors(r));
        CHECK(r.scenario.sourcePath == path);
    }

    TEST_CASE("every error in a file is reported, and nothing is half-loaded") {
        ScenarioLoad r = load(R"({"version": 1, "name": "club fair",
      "environment": {"bounds": {"min": [0, 0], "max": [10, 10]}, "locatons": [],
                      "locations": [{"name": "stand", "position": [5, 5], "radius": 0}]},
      "parameters": {"fps": 500},
      "agents": [{"id": 1, "position": [1, 1]},
                 {"id": 3, "position": [20, 1], "friends": [57], "goal": "stnad"},
                 {"id": 1, "position": [2, 2]}]})");
        CHECK_FALSE(r.ok);
        CHECK(r.scenario.name.empty());
        CHECK(r.scenario.agents.empty());
        CHECK(r.scenario.locations.empty());
        const std::vector<std::string> expected = {
            R"(x.json: /environment/locatons: unknown key; did you mean "locations"?)",
            "x.json: /environment/locations/0/radius: expected a number in 0.1..50, got 0",
            "x.json: /parameters/fps: expected an integer in 10..240, got 500",
            "x.json: /agents/1/position: position [20, 1] is outside bounds [0, 0]..[10, 10]",
            "x.json: /agents/2/id: id 1 is already used by /agents/0",
            "x.json: /agents/1/friends/0: agent 57 does not exist",
            R"(x.json: /agents/1/goal: location "stnad" does not exist; did you mean "stand"?)",
        };
        std::vector<std::string> got;
        for (const ScenarioError& e : r.errors)
            got.push_back(e.text());
        CHECK(got == expected);
        // Each error carries its parts separately too.
        REQUIRE(r.errors.size() >= 6);
        CHECK(r.errors[5].file == "x.json");
        CHECK(r.errors[5].pointer == "/agents/1/friends/0");
        CHECK(r.errors[5].message == "agent 57 does not exist");
    }

    TEST_CASE("ScenarioError::text leaves out an empty pointer") {
        CHECK(ScenarioError{"a.json", "/agents/3", "m"}.text() == "a.json: /agents/3: m");
        CHECK(ScenarioError{"a.json", "", "m"}.text() == "a.json: m");
    }

    TEST_CASE("spawn groups expand deterministically from the seed") {
        const std::string groups = R"("spawn_groups": [
        {"count": 50, "first_id": 1000, "area": {"min": [2, 3], "max": [4, 8]}, "goals": ["door", "window"]},
        {"count": 20, "first_id": 10, "name_prefix": "Guard", "area": {"min": [0, 0], "max": [10, 10]}}])";
        const std::string text =
            scene(R"([{"id": 500, "position": [5, 5], "friends": [1000, 10]}])",
                  R"("parameters": {"seed": 42}, )" + groups);
        ScenarioLoad a = load(text), b = load(text);
        REQUIRE_MESSAGE(a.ok, allErrors(a));
        REQUIRE(b.ok);
        checkSameScenario(a.scenario, b.scenario);

        const Scenario& s = a.scenario;
        REQUIRE(s.agents.size() == 71);
        CHECK(s.agents[0].id == 10);
        CHECK(s.agents[0].name == "Guard 10");
        CHECK(s.agents[20].id == 500);
        CHECK(s.agents[21].id == 1000);
        CHECK(s.agents[70].id == 1049);
        CHECK(s.agents[70].name == "Agent 1049");
        CHECK(s.agents[20].friends == std::vector<int>{21, 0}); // indices, in the order given
        std::set<int> goals;
        for (size_t i = 21; i < 71; ++i) {
            const AgentDef& g = s.agents[i];
            CHECK(g.position.x >= 2.0f);
            CHECK(g.position.x <= 4.0f);
            CHECK(g.position.y >= 3.0f);
            CHECK(g.position.y <= 8.0f);
            goals.insert(g.goal);
        }
        CHECK(goals == std::set<int>{0, 1});
        for (size_t i = 0; i < 20; ++i)
            CHECK(s.agents[i].goal == -1);

        // Another seed moves the crowd.
        ScenarioLoad c = load(text, 43);
        REQUIRE(c.ok);
        int moved = 0;
        for (size_t i = 0; i < s.agents.size(); ++i)
            if (!same(s.agents[i].position, c.scenario.agents[i].position))
                ++moved;
        CHECK(moved == 70); // every spawned agent; the explicit one stays
    }

    TEST_CASE("spawn-group expansion is pinned across platforms") {
        // Golden values: a change here changes every scene's crowd; do it on purpose only.
        ScenarioLoad r = load(scene("[]", R"("spawn_groups": [{"count": 3, "first_id": 0,
                                                          "area": {"min": [0, 0], "max": [10, 10]}}])"));
        REQUIRE(r.ok);
        const auto& ag = r.scenario.agents;
        REQUIRE(ag.size() == 3);
        // Exact: the generator is integer arithmetic and one double multiply-add per coordinate.
        CHECK(same(ag[0].position, Vec2{8.81529427f, 2.34529424f}));
        CHECK(same(ag[1].position, Vec2{3.26775026f, 7.29351425f}));
        CHECK(same(ag[2].position, Vec2{4.04793167f, 1.47532153f}));
        CHECK(ag[0].mbti == 15);
        CHECK(ag[1].mbti == 9);
        CHECK(ag[2].mbti == 8);
    }

    TEST_CASE("MBTI weights are respected") {
        const std::string text = scene("[]", R"("spawn_groups": [{"count": 4000, "first_id": 0,
        "area": {"min": [0, 0], "max": [10, 10]}, "mbti": {"INTJ": 1, "ESFP": 3, "ENTP": 0}}])");
        ScenarioLoad r = load(text);
        REQUIRE_MESSAGE(r.ok, allErrors(r));
        std::map<int, int> counts;
        for (const AgentDef& a : r.scenario.agents)
            ++counts[a.mbti];
        CHECK(counts.size() == 2); // zero and absent weights never drawn
        const int intj = counts[findMbti("INTJ")], esfp = counts[findMbti("ESFP")];
        CHECK(intj + esfp == 4000);
        CHECK(intj > 850); // expected 1000, sd about 27
        CHECK(intj < 1150);

        // Uniform covers all 16 types.
        ScenarioLoad u =
            load(scene("[]", R"("spawn_groups": [{"count": 800, "first_id": 0, "mbti": "uniform",
                                                          "area": {"min": [0, 0], "max": [10, 10]}}])"));
        REQUIRE(u.ok);
        std::set<int> types;
        for (const AgentDef& a : u.scenario.agents)
            types.insert(a.mbti);
        CHECK(types.size() == 16);
    }

    TEST_CASE("objects: values, defaults and errors") {
        ScenarioLoad r = load(bare(
            R"("objects": [{"name": "a", "position": [1, 1]},
                           {"name": "a", "position": [2, 2], "size": [0, 30], "elevation": 25,
                            "facing": 400, "tilt": 181, "stat": "x", "kind": 3}])"));
        CHECK_FALSE(r.ok);
        const std::vector<std::string> expected = {
            R"(x.json: /environment/objects/1/stat: unknown key; did you mean "state"?)",
            R"(x.json: /environment/objects/1/name: object "a" is already defined at /environment/objects/0/name)",
            "x.json: /environment/objects/1/kind: expected a string, got 3",
            "x.json: /environment/objects/1/size/0: expected a number in 0.01..20, got 0",
            "x.json: /environment/objects/1/size/1: expected a number in 0.01..20, got 30",
            "x.json: /environment/objects/1/elevation: expected a number in 0..20, got 25",
            "x.json: /environment/objects/1/facing: expected a number in -360..360, got 400",
            "x.json: /environment/objects/1/tilt: expected a number in 0..180, got 181",
        };
        std::vector<std::string> got;
        for (const ScenarioError& e : r.errors)
            got.push_back(e.text());
        CHECK(got == expected);

        ScenarioLoad m = load(bare(R"("objects": [{"kind": "painting"}])"));
        CHECK_ERROR(m, R"(x.json: /environment/objects/0: missing required key "name")");
        CHECK_ERROR(m, R"(x.json: /environment/objects/0: missing required key "position")");
        CHECK(m.errors.size() == 2);
        checkOnlyError(load(bare(R"("objects": [{"name": "vase", "position": [12, 3]}])")),
                       "x.json: /environment/objects/0/position: position [12, 3] is outside "
                       "bounds [0, 0]..[10, 10]");
        checkOnlyError(
            load(bare(R"("objects": [{"name": "", "position": [1, 3]}])")),
            R"(x.json: /environment/objects/0/name: expected a non-empty string, got "")");
        checkOnlyError(load(bare(R"("objects": {})")),
                       "x.json: /environment/objects: expected an array, got an object");
        checkOnlyError(
            load(bare(R"("objects": [{"name": "vase", "position": [1, 3], "size": [0.01, 20],
                                      "elevation": 0, "facing": 360, "colour": "red"}])")),
            R"(x.json: /environment/objects/0/colour: unknown key; allowed keys are "name", "kind", )"
            R"("position", "size", "elevation", "facing", "tilt", "state", "description")");
    }

    TEST_CASE("facts: ids, text, location and known_by") {
        ScenarioLoad r = load(gallery(R"("facts": [
            {"id": "Free T", "text": ""},
            {"id": 5, "text": "t", "location": 3},
            {"id": "a", "text": "t", "location": "windw", "known_by": [57, 1, 1]},
            {"id": "a", "text": "u", "knownby": [1]},
            {"id": "b"},
            {"id": "c", "text": "t", "known_by": "all"}])"));
        CHECK_FALSE(r.ok);
        const std::vector<std::string> expected = {
            R"(x.json: /facts/0/id: expected a fact id of lower-case letters, digits and _ (like "free_tshirts"), got "Free T")",
            R"(x.json: /facts/0/text: expected a non-empty string, got "")",
            R"(x.json: /facts/1/id: expected a fact id of lower-case letters, digits and _ (like "free_tshirts"), got 5)",
            "x.json: /facts/1/location: expected a location name or null, got 3",
            R"(x.json: /facts/3/knownby: unknown key; did you mean "known_by"?)",
            R"(x.json: /facts/3/id: fact "a" is already defined at /facts/2/id)",
            R"(x.json: /facts/4: missing required key "text")",
            R"(x.json: /facts/5/known_by: expected an array of agent ids, got "all")",
            R"(x.json: /facts/2/location: location "windw" does not exist; did you mean "window"?)",
            "x.json: /facts/2/known_by/0: agent 57 does not exist",
            "x.json: /facts/2/known_by/2: agent 1 is already listed at /facts/2/known_by/1",
        };
        std::vector<std::string> got;
        for (const ScenarioError& e : r.errors)
            got.push_back(e.text());
        CHECK(got == expected);
        checkOnlyError(load(gallery(R"("facts": {"id": "a"})")),
                       "x.json: /facts: expected an array, got an object");
    }

    TEST_CASE("knows: fact ids on agents and spawn groups") {
        const std::string facts =
            R"("facts": [{"id": "free_tshirts", "text": "Free T-shirts at the international center."}])";
        checkOnlyError(
            load(scene(R"([{"id": 1, "position": [1, 1], "knows": ["free_tshirt"]}])", facts)),
            R"(x.json: /agents/0/knows/0: fact "free_tshirt" does not exist; did you mean "free_tshirts"?)");
        checkOnlyError(
            load(scene(
                R"([{"id": 1, "position": [1, 1], "knows": ["free_tshirts", "free_tshirts"]}])",
                facts)),
            R"(x.json: /agents/0/knows/1: fact "free_tshirts" is already listed at /agents/0/knows/0)");
        checkOnlyError(
            load(scene(R"([{"id": 1, "position": [1, 1], "knows": ["secret"]}])")),
            R"(x.json: /agents/0/knows/0: fact "secret" does not exist; the scenario defines no facts)");
        checkOnlyError(
            load(scene(R"([{"id": 1, "position": [1, 1], "knows": "free_tshirts"}])", facts)),
            R"(x.json: /agents/0/knows: expected an array of fact ids, got "free_tshirts")");
        checkOnlyError(load(scene(R"([{"id": 1, "position": [1, 1], "knows": [7]}])", facts)),
                       "x.json: /agents/0/knows/0: expected a string, got 7");
        checkOnlyError(load(scene("[]", facts + R"(, "spawn_groups": [{"count": 2, "first_id": 0,
                 "area": {"min": [0, 0], "max": [10, 10]}, "knows": ["tshirts"]}])")),
                       R"(x.json: /spawn_groups/0/knows/0: fact "tshirts" does not exist)");

        // Every way of listing knowers merges into one ascending list without repeats.
        ScenarioLoad r =
            load(scene(R"([{"id": 50, "position": [1, 1], "knows": ["free_tshirts"]},
                                        {"id": 3, "position": [2, 2]}])",
                       R"("facts": [{"id": "free_tshirts", "text": "t", "known_by": [50, 3, 11]}],
            "spawn_groups": [{"count": 3, "first_id": 10, "area": {"min": [0, 0], "max": [10, 10]},
                              "knows": ["free_tshirts"]}])"));
        REQUIRE_MESSAGE(r.ok, allErrors(r));
        const Scenario& s = r.scenario;
        CHECK(s.facts[0].knowers == std::vector<int>{s.findAgent(3), s.findAgent(10),
                                                     s.findAgent(11), s.findAgent(12),
                                                     s.findAgent(50)});
        CHECK(s.facts[0].knowers == std::vector<int>{0, 1, 2, 3, 4});
        CHECK(s.facts[0].location == -1);
        // The writer lists knowers once, under the fact; agents carry no "knows".
        const std::string json = scenarioToJson(s);
        CHECK(json.find("\"knows\"") == std::string::npos);
        CHECK(json.find("\"known_by\": [3, 10, 11, 12, 50]") != std::string::npos);
        ScenarioLoad back = load(json);
        REQUIRE_MESSAGE(back.ok, allErrors(back));
        checkSameScenario(s, back.scenario);
    }

    TEST_CASE("preferences: free text on agents, one of a list in spawn groups") {
        checkOnlyError(load(scene(R"([{"id": 1, "position": [1, 1], "preferences": 3}])")),
                       "x.json: /agents/0/preferences: expected a string, got 3");
        checkOnlyError(
            load(scene("[]", R"("spawn_groups": [{"count": 2, "first_id": 0,
                 "area": {"min": [0, 0], "max": [10, 10]}, "preferences": "cubism"}])")),
            R"(x.json: /spawn_groups/0/preferences: expected an array of strings, got "cubism")");
        checkOnlyError(load(scene("[]", R"("spawn_groups": [{"count": 2, "first_id": 0,
                 "area": {"min": [0, 0], "max": [10, 10]}, "preferences": ["cubism", null]}])")),
                       "x.json: /spawn_groups/0/preferences/1: expected a string, got null");

        // Drawn on the group's stream after the agent's other draws: a group without
        // preferences draws exactly as before, and with them the first agent is unchanged
        // (later agents move, as the stream has advanced).
        const std::string group =
            R"({"count": 300, "first_id": 0, "area": {"min": [0, 0], "max": [10, 10]},
                                      "goals": ["door", "window"])";
        ScenarioLoad plain = load(scene("[]", R"("spawn_groups": [)" + group + "}]"));
        ScenarioLoad prefs = load(
            scene("[]", R"("spawn_groups": [)" + group +
                            R"(, "preferences": ["impressionism", "cubism", "Dutch masters"]}])"));
        REQUIRE(plain.ok);
        REQUIRE(prefs.ok);
        const AgentDef &first = plain.scenario.agents[0], &firstPref = prefs.scenario.agents[0];
        CHECK(same(first.position, firstPref.position));
        CHECK(first.mbti == firstPref.mbti);
        CHECK(first.goal == firstPref.goal);
        std::map<std::string, int> counts;
        for (size_t i = 0; i < plain.scenario.agents.size(); ++i) {
            CHECK(plain.scenario.agents[i].preferences.empty());
            ++counts[prefs.scenario.agents[i].preferences];
        }
        CHECK(counts.size() == 3);
        for (const auto& [pref, n] : counts) {
            CHECK(n > 60); // expected 100 each
            CHECK(n < 140);
        }
    }

    TEST_CASE("events: each kind loads; the list is stably sorted by frame") {
        ScenarioLoad r = load(gallery(R"("events": [
            {"frame": 10, "kind": "environment", "text": ""},
            {"frame": 5, "kind": "location", "location": "door", "open": true},
            {"frame": 10, "kind": "object_state", "object": "The Starry Night", "state": "gone"},
            {"frame": 9223372036854775807, "kind": "announcement", "text": "Closing.", "position": [0, 0],
             "radius": 0.1, "speaker": 2}])"));
        REQUIRE_MESSAGE(r.ok, allErrors(r));
        const auto& ev = r.scenario.events;
        REQUIRE(ev.size() == 4);
        CHECK(ev[0].type == EventType::LocationState);
        CHECK(ev[0].location == 0);
        CHECK(ev[0].open);
        CHECK(ev[1].type == EventType::Environment);
        CHECK(ev[1].text.empty());
        CHECK(ev[2].type == EventType::ObjectState);
        CHECK(ev[2].object == 0);
        CHECK(ev[3].frame == 9223372036854775807);
        CHECK(ev[3].speaker == 1);
        ScenarioLoad back = load(scenarioToJson(r.scenario));
        REQUIRE_MESSAGE(back.ok, allErrors(back));
        checkSameScenario(r.scenario, back.scenario);
    }

    TEST_CASE("events: keys per kind, with did-you-mean") {
        ScenarioLoad r = load(gallery(R"("events": [
            {"frame": 1, "kind": "environment", "text": "t", "radius": 3, "txt": "u", "colour": 1},
            {"frame": 1, "kind": "anouncement", "txt": "x"},
            {"frame": 1, "kind": 4},
            {},
            {"frame": -1, "kind": "location", "location": "door", "open": true, "state": "shut"},
            {"frame": 1.5, "kind": "object_state", "object": "The Starry Night", "state": "s", "text": "t"},
            5])"));
        CHECK_FALSE(r.ok);
        const std::vector<std::string> expected = {
            R"(x.json: /events/0/radius: not a key of an "environment" event; its keys are "frame", "kind", "text")",
            R"(x.json: /events/0/txt: unknown key; did you mean "text"?)",
            R"(x.json: /events/0/colour: unknown key; allowed keys are "frame", "kind", "text")",
            R"(x.json: /events/1/txt: unknown key; did you mean "text"?)",
            R"(x.json: /events/1/kind: expected an event kind ("environment", "object_state", "announcement", "location"), got "anouncement"; did you mean "announcement"?)",
            R"(x.json: /events/2/kind: expected an event kind ("environment", "object_state", "announcement", "location"), got 4)",
            R"(x.json: /events/3: missing required key "frame")",
            R"(x.json: /events/3: missing required key "kind")",
            R"(x.json: /events/4/state: not a key of a "location" event; its keys are "frame", "kind", "location", "open")",
            "x.json: /events/4/frame: expected an integer in 0..9223372036854775807, got -1",
            R"(x.json: /events/5/text: not a key of an "object_state" event; its keys are "frame", "kind", "object", "state", "position", "elevation", "tilt", "description")",
            "x.json: /events/5/frame: expected an integer in 0..9223372036854775807, got 1.5",
            "x.json: /events/6: expected an object, got 5",
        };
        std::vector<std::string> got;
        for (const ScenarioError& e : r.errors)
            got.push_back(e.text());
        CHECK(got == expected);
        checkOnlyError(load(gallery(R"("events": {})")),
                       "x.json: /events: expected an array, got an object");
    }

    TEST_CASE("events: values and references of each kind") {
        ScenarioLoad r = load(gallery(R"("events": [
            {"frame": 1, "kind": "environment"},
            {"frame": 1, "kind": "object_state", "object": "Starry Night", "position": [11, 5], "elevation": 21,
             "description": 3},
            {"frame": 1, "kind": "announcement", "text": "", "position": [1, 1], "radius": 0, "speaker": 57},
            {"frame": 1, "kind": "announcement", "speaker": "a"},
            {"frame": 1, "kind": "location", "location": "kitchen", "open": "yes"},
            {"frame": 1, "kind": "location"}])"));
        CHECK_FALSE(r.ok);
        const std::vector<std::string> expected = {
            R"(x.json: /events/0: missing required key "text")",
            R"(x.json: /events/1: missing required key "state")",
            "x.json: /events/1/position: position [11, 5] is outside bounds [0, 0]..[10, 10]",
            "x.json: /events/1/elevation: expected a number in 0..20, got 21",
            "x.json: /events/1/description: expected a string, got 3",
            R"(x.json: /events/2/text: expected a non-empty string, got "")",
            "x.json: /events/2/radius: expected a number in 0.1..1000, got 0",
            R"(x.json: /events/3: missing required key "text")",
            R"(x.json: /events/3: missing required key "position")",
            R"(x.json: /events/3: missing required key "radius")",
            R"(x.json: /events/3/speaker: expected an agent id, an integer in 0..2147483647, got "a")",
            R"(x.json: /events/4/open: expected true or false, got "yes")",
            R"(x.json: /events/5: missing required key "location")",
            R"(x.json: /events/5: missing required key "open")",
            R"(x.json: /events/1/object: object "Starry Night" does not exist; did you mean "The Starry Night"?)",
            "x.json: /events/2/speaker: agent 57 does not exist",
            R"(x.json: /events/4/location: location "kitchen" does not exist)",
        };
        std::vector<std::string> got;
        for (const ScenarioError& e : r.errors)
            got.push_back(e.text());
        CHECK(got == expected);
        checkOnlyError(
            load(bare(
                "",
                R"("events": [{"frame": 0, "kind": "object_state", "object": "vase", "state": "broken"}])")),
            R"(x.json: /events/0/object: object "vase" does not exist; the scenario defines no objects)");
    }

    TEST_CASE("spawned agents keep clear of each other, of explicit agents, walls and obstacles") {
        const std::string text = R"({"version": 1, "name": "t", "environment": {
            "bounds": {"min": [0, 0], "max": [20, 20]},
            "walls": [{"points": [[2, 2], [18, 2], [18, 10]], "thickness": 0.4}],
            "obstacles": [{"name": "stand", "center": [10, 12], "size": [6, 2], "rotation": 30},
                          {"name": "post", "center": [4, 16], "size": [0.3, 0.3]}]},
          "agents": [{"id": 0, "position": [5, 5], "body": {"radius": 0.5}}],
          "spawn_groups": [{"count": 150, "first_id": 1, "area": {"min": [0, 0], "max": [20, 20]}},
                           {"count": 50, "first_id": 200, "area": {"min": [8, 8], "max": [14, 16]},
                            "body": {"radius": 0.1}}]})";
        ScenarioLoad r = load(text);
        REQUIRE_MESSAGE(r.ok, allErrors(r));
        const Scenario& s = r.scenario;
        REQUIRE(s.agents.size() == 201);
        for (size_t i = 0; i < s.agents.size(); ++i) {
            const AgentDef& a = s.agents[i];
            for (size_t j = 0; j < i; ++j) {
                const AgentDef& b = s.agents[j];
                const double dx = double(a.position.x) - b.position.x;
                const double dy = double(a.position.y) - b.position.y;
                const double d = double(a.body.radius) + b.body.radius + 0.05;
                CHECK_MESSAGE(dx * dx + dy * dy >= d * d, "agents " << a.id << " and " << b.id);
            }
            if (a.id == 0)
                continue;
            const double r0 = a.body.radius;
            // Walls: centre-line distance >= half thickness + radius.
            const auto& pts = s.walls[0].points;
            for (size_t k = 1; k < pts.size(); ++k) {
                const double ax = pts[k - 1].x, ay = pts[k - 1].y, bx = pts[k].x, by = pts[k].y;
                const double ux = bx - ax, uy = by - ay;
                const double t = std::clamp(((a.position.x - ax) * ux + (a.position.y - ay) * uy) /
                                                (ux * ux + uy * uy),
                                            0.0, 1.0);
                const double dx = a.position.x - (ax + t * ux), dy = a.position.y - (ay + t * uy);
                CHECK_MESSAGE(std::sqrt(dx * dx + dy * dy) >= 0.2 + r0 - 1e-6, "agent " << a.id);
            }
            // Obstacles: the body does not overlap the rotated box.
            for (const Obstacle& o : s.obstacles) {
                const double ang = o.rotation * 3.14159265358979323846 / 180.0;
                const double dx = a.position.x - o.center.x, dy = a.position.y - o.center.y;
                const double lx = std::fabs(dx * std::cos(ang) + dy * std::sin(ang)) - o.size.x / 2;
                const double ly =
                    std::fabs(-dx * std::sin(ang) + dy * std::cos(ang)) - o.size.y / 2;
                const double out = std::hypot(std::max(lx, 0.0), std::max(ly, 0.0));
                CHECK_MESSAGE((lx > 0 || ly > 0), "agent " << a.id << " inside " << o.name);
                CHECK_MESSAGE(out >= r0 - 1e-6, "agent " << a.id << " touches " << o.name);
            }
        }
    }

    TEST_CASE("an area too full still spawns every agent, the same way every time") {
        const std::string text = scene("[]", R"("spawn_groups": [{"count": 100, "first_id": 0,
            "area": {"min": [4, 4], "max": [5, 5]}, "body": {"radius": 0.5}}])");
        ScenarioLoad a = load(text), b = load(text);
        REQUIRE_MESSAGE(a.ok, allErrors(a));
        REQUIRE(b.ok);
        REQUIRE(a.scenario.agents.size() == 100);
        checkSameScenario(a.scenario, b.scenario);
        for (const AgentDef& g : a.scenario.agents) {
            CHECK(g.position.x >= 4.0f);
            CHECK(g.position.x <= 5.0f);
            CHECK(g.position.y >= 4.0f);
            CHECK(g.position.y <= 5.0f);
        }
    }

    TEST_CASE("clear spawning is pinned across platforms") {
        // Golden values for a crowded area where draws are rejected (see the test above for
        // what "clear" means); a change here changes every crowded scene's start.
        ScenarioLoad r = load(scene("[]", R"("spawn_groups": [{"count": 4, "first_id": 0,
            "area": {"min": [0, 0], "max": [1.5, 1.5]}, "preferences": ["a", "b", "c"]}])"));
        REQUIRE(r.ok);
        const auto& ag = r.scenario.agents;
        REQUIRE(ag.size() == 4);
        // Agents 2 and 3 each take their third draw (the first two are too close to 0 or 1).
        CHECK(same(ag[0].position, Vec2{1.32229424f, 0.351794153f}));
        CHECK(same(ag[1].position, Vec2{1.09402716f, 0.894586384f}));
        CHECK(same(ag[2].position, Vec2{0.118391179f, 0.445518374f}));
        CHECK(same(ag[3].position, Vec2{0.375233024f, 0.94476372f}));
        CHECK(ag[0].mbti == 15);
        CHECK(ag[1].mbti == 6);
        CHECK(ag[2].mbti == 15);
        CHECK(ag[3].mbti == 1);
        CHECK(ag[0].preferences == "a");
        CHECK(ag[1].preferences == "a");
        CHECK(ag[2].preferences == "b");
        CHECK(ag[3].preferences == "c");
    }

    TEST_CASE("100000 spawned agents load quickly") {
        // The clearance test uses a hash grid; quadratic checks would take minutes here.
        const std::string text = bare(
            R"("obstacles": [{"name": "b", "center": [5, 5], "size": [1, 1]}])",
            R"("spawn_groups": [{"count": 100000, "first_id": 0, "area": {"min": [0, 0], "max": [10, 10]}}])");
        const std::string big = R"({"version": 1, "name": "t", "environment": {
            "bounds": {"min": [0, 0], "max": [1000, 1000]},
            "obstacles": [{"name": "b", "center": [500, 500], "size": [10, 10], "rotation": 45}],
            "walls": [{"points": [[0, 300], [1000, 300]]}]},
            "spawn_groups": [{"count": 100000, "first_id": 0, "area": {"min": [0, 0], "max": [1000, 1000]}}]})";
        ScenarioLoad full = load(text); // far too full: every agent takes 50 draws
        REQUIRE_MESSAGE(full.ok, allErrors(full));
        CHECK(full.scenario.agents.size() == 100000);
        ScenarioLoad spread = load(big);
        REQUIRE_MESSAGE(spread.ok, allErrors(spread));
        CHECK(spread.scenario.agents.size() == 100000);
    }

    TEST_CASE("round trip: load -> scenarioToJson -> load gives the same scenario") {
        ScenarioLoad a = load(kFullScene);
        REQUIRE_MESSAGE(a.ok, allErrors(a));
        const std::string json = scenarioToJson(a.scenario);
        ScenarioLoad b = load(json);
        REQUIRE_MESSAGE(b.ok, allErrors(b) << json);
        checkSameScenario(a.scenario, b.scenario);
        CHECK(scenarioToJson(b.scenario) == json);
        // Expanded, explicit, readable.
        CHECK(json.find("spawn_groups") == std::string::npos);
        CHECK(json.find("sourcePath") == std::string::npos);
        CHECK(json.find("\"name\": \"Student 104\"") != std::string::npos);
        CHECK(json.find("\"max_force\": 0.1,") !=
              std::string::npos); // the float's shortest decimal
        CHECK(json.find("\n  \"version\": 1,\n") != std::string::npos);
    }

    TEST_CASE("round trip keeps awkward floats and values set in code") {
        Scenario s;
        s.name = "code";
        s.bounds = {{-1.0f / 3.0f, 0.1f}, {99999.99f, 7.7777777f}};
        s.locations.push_back({"a/b ~ \"c\"", {0.3f, 0.2f}, 0.1f, "dé", false});
        s.walls.push_back({"", {{0.0f, 0.1f}, {1e-7f, 0.2f}}, 0.01f, 0.1f});
        s.obstacles.push_back({"o", {1.0f / 7.0f, 3.0f}, {1e-3f, 0.5f}, -359.9f, 0.05f});
        s.params.seed = 9223372036854775807ull;
        s.params.dialogRadius = 0.1f;
        AgentDef a;
        a.id = 2147483647;
        a.name = "";
        a.role = "";
        a.mbti = 15;
        a.goal = 0;
        a.position = {0.1f, 0.3f};
        a.steering = {0.1f, 0.2f, 0.3f, 4.9999995f, 5.0f, 19.999998f, 2.9999998f};
        a.body = {0.1f, 0.0f};
        AgentDef b;
        b.id = 0;
        b.position = {5.0f, 5.0f};
        s.agents = {b, a};
        s.agents[0].friends = {1};
        s.agents[1].friends = {0};
        s.agents[1].cohesionNeighbours = {0};
        s.agents[1].preferences = "Likes \"quotes\" and\nnewlines";
        SceneObject o;
        o.name = "The Starry Night";
        o.position = {1.0f / 3.0f, 0.7f};
        o.size = {0.01f, 19.999998f};
        o.elevation = 0.1f;
        o.facing = -359.99f;
        o.tilt = 179.99998f;
        o.state = "é";
        s.objects.push_back(o);
        s.facts.push_back({"free_tshirts", "Free T-shirts.", 0, {0, 1}});
        s.facts.push_back({"a_1", "x", -1, {}});
        ScheduledEvent env;
        env.frame = 0;
        env.text = "";
        ScheduledEvent fall;
        fall.frame = 9223372036854775807;
        fall.type = EventType::ObjectState;
        fall.object = 0;
        fall.text = "fallen";
        fall.hasPosition = true;
        fall.position = {0.1f, 0.2f};
        fall.hasElevation = true;
        fall.elevation = 0.0f;
        fall.hasTilt = true;
        fall.tilt = 90.0f;
        fall.description = "d";
        ScheduledEvent say;
        say.frame = 7;
        say.type = EventType::Announcement;
        say.text = "hi";
        say.hasPosition = true;
        say.position = {0.3f, 0.1f};
        say.radius = 0.1f;
        say.speaker = 1;
        ScheduledEvent close;
        close.frame = 7;
        close.type = EventType::LocationState;
        close.location = 0;
        close.open = false;
        s.events = {env, say, close, fall};
        ScenarioLoad r = load(scenarioToJson(s));
        REQUIRE_MESSAGE(r.ok, allErrors(r) << scenarioToJson(s));
        checkSameScenario(s, r.scenario);
    }

    TEST_CASE("seedOverride replaces the file's seed before expansion") {
        const std::string groups =
            R"("spawn_groups": [{"count": 10, "first_id": 0, "area": {"min": [0, 0], "max": [10, 10]}}])";
        ScenarioLoad withSeed9 = load(scene("[]", R"("parameters": {"seed": 9}, )" + groups));
        ScenarioLoad overridden = load(scene("[]", R"("parameters": {"seed": 3}, )" + groups), 9);
        REQUIRE(withSeed9.ok);
        REQUIRE(overridden.ok);
        CHECK(overridden.scenario.params.seed == 9);
        checkSameScenario(withSeed9.scenario, overridden.scenario);
        ScenarioLoad plain = load(scene("[]", R"("parameters": {"seed": 3}, )" + groups));
        CHECK(plain.scenario.params.seed == 3);
        CHECK_FALSE(
            same(plain.scenario.agents[0].position, overridden.scenario.agents[0].position));
    }

    TEST_CASE("findMbti") {
        CHECK(findMbti("ISTJ") == 0);
        CHECK(findMbti("ENTJ") == 15);
        CHECK(findMbti("entj") == -1);
        CHECK(findMbti("") == -1);
    }

} // TEST_SUITE

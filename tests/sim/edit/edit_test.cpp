// sim/edit: the editor's document (validation, undo/redo, files) and its structural edits;
// sim/world_edit: a running world continuing on an edited scenario, events injected now.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>

#include "tests/support.h"
#include "sim/edit/edit.h"
#include "sim/minds/rule_brain.h"
#include "sim/world/runner.h"

using namespace crowd;
using namespace crowd::sim;
namespace fs = std::filesystem;

namespace {

std::string json(const Scenario& s) { return scenarioToJson(s); }

ScenarioDocument openDoc(const std::string& relative) {
    ScenarioDocument d;
    std::vector<ScenarioError> errors;
    const bool ok = d.open(std::string(CROWD_SOURCE_DIR) + "/scenarios/" + relative, &errors);
    std::string all;
    for (const auto& e : errors) all += e.text() + "\n";
    INFO(all);
    REQUIRE(ok);
    return d;
}

fs::path tempDir(const std::string& name) {
    const fs::path p = fs::temp_directory_path() / ("crowd_edit_" + name);
    fs::remove_all(p);
    fs::create_directories(p);
    return p;
}

void requireValid(const ScenarioDocument& d) {
    std::string all;
    for (const auto& e : d.errors()) all += e.text() + "\n";
    INFO(all);
    REQUIRE(d.valid());
}

// A scene for who notices what: a vase at (15, 10), agents around it.
const char* kNotice = R"({
  "version": 1, "name": "notice",
  "environment": {
    "bounds": {"min": [0, 0], "max": [60, 20]},
    "walls": [{"points": [[22, 6], [22, 14]], "thickness": 0.3, "height": 2.5}],
    "locations": [{"name": "east", "position": [20, 10]}, {"name": "west", "position": [2, 10]},
                  {"name": "far west", "position": [2, 3]}, {"name": "north west", "position": [2, 16]}],
    "objects": [{"name": "vase", "kind": "vase", "state": "on its plinth", "position": [15, 10], "elevation": 1.0}]
  },
  "agents": [
    {"id": 1, "position": [10, 10], "goal": "east"},
    {"id": 2, "position": [19, 11], "goal": "west"},
    {"id": 3, "position": [10, 16], "goal": "north west"},
    {"id": 4, "position": [25, 10], "goal": "west"},
    {"id": 5, "position": [45, 3], "goal": "far west"}
  ]
})";

bool remembers(const World& w, int agent, const std::string& text) {
    for (const HistoryEvent& e : w.state().history[agent].ordered())
        if (e.text.find(text) != std::string::npos) return true;
    return false;
}

} // namespace

TEST_SUITE("edit") {

TEST_CASE("a new document is a valid scene; an invalid edit shows its error at the field") {
    ScenarioDocument d;
    requireValid(d);
    CHECK_FALSE(d.dirty());
    CHECK(d.path().empty());
    // Radius 0 is out of limits: the loader's message, at the field's pointer.
    CHECK(d.apply("radius", [](Scenario& s) { s.locations[0].radius = 0; }));
    CHECK_FALSE(d.valid());
    CHECK(d.dirty());
    const auto at = d.errorsAt("/environment/locations/0");
    REQUIRE(at.size() == 1);
    CHECK(at[0]->pointer == "/environment/locations/0/radius");
    CHECK(d.errorsAt("/environment/locations/0/radiusx").empty());
    CHECK(d.errorsAt("/agents").empty());
    // The same message `validate` gives for the same file.
    ScenarioLoad load = loadScenarioText(json(d.current()), "untitled.json");
    REQUIRE(load.errors.size() == 1);
    CHECK(load.errors[0].message == at[0]->message);
    std::string error;
    CHECK_FALSE(d.save(&error));
    CHECK(error.find("Save As") != std::string::npos);
    CHECK_FALSE(d.saveAs((tempDir("invalid") / "x.json").string(), &error));
    CHECK(error.find("validation error") != std::string::npos);
    CHECK(d.undo());
    requireValid(d);
    CHECK_FALSE(d.dirty());
}

TEST_CASE("load, save, load gives an identical scenario, for both paper scenes and after edits") {
    for (const char* name : {"club_fair.json", "museum.json"}) {
        CAPTURE(name);
        ScenarioDocument d = openDoc(name);
        requireValid(d);
        const fs::path dir = tempDir(std::string("roundtrip_") + name);
        const std::string out = (dir / "copy.json").string();
        std::string error;
        REQUIRE_MESSAGE(d.saveAs(out, &error), error);
        CHECK_FALSE(d.dirty());
        ScenarioDocument again;
        std::vector<ScenarioError> errors;
        REQUIRE(again.open(out, &errors));
        // The glTF path was rewritten for the new folder and still finds the same file.
        CHECK(again.current().envMesh);
        const std::string original = test::scene(name)->environmentGltf; // relative to scenarios/
        CHECK(again.current().environmentGltf != original);
        CHECK(fs::equivalent(dir / again.current().environmentGltf, fs::path(CROWD_SOURCE_DIR) / "scenarios" / original));
        Scenario a = d.current(), b = again.current();
        CHECK(json(a) == json(b));
        // Edits survive a save too.
        REQUIRE(d.apply("add agent", [](Scenario& s) { edit::addAgent(s, s.locations[0].position); }));
        REQUIRE(d.apply("friend", [](Scenario& s) { edit::setFriend(s, 0, int(s.agents.size()) - 1, true); }));
        requireValid(d);
        CHECK(d.dirty());
        REQUIRE(d.save(&error));
        CHECK_FALSE(d.dirty());
        REQUIRE(again.open(out, &errors));
        CHECK(json(again.current()) == json(d.current()));
    }
}

TEST_CASE("undo and redo round-trip every step; a drag merges into one step") {
    ScenarioDocument d = openDoc("club_fair.json");
    std::vector<std::string> versions{json(d.current())};
    auto step = [&](const char* what, const std::function<void(Scenario&)>& f) {
        REQUIRE(d.apply(what, f));
        requireValid(d);
        versions.push_back(json(d.current()));
    };
    step("mbti", [](Scenario& s) { s.agents[10].mbti = 3; });
    step("remove agent", [](Scenario& s) { edit::removeAgents(s, {4}); });
    step("add location", [](Scenario& s) { edit::addLocation(s, {15, 12}); });
    step("friendship", [](Scenario& s) { edit::setFriend(s, 0, 1, true); });
    step("fact text", [](Scenario& s) { s.facts[0].text = "Free T-shirts at the international center!"; });
    step("wall", [](Scenario& s) { s.walls.push_back(Wall{"w", {{5, 5}, {9, 5}}, 0.2f, 2.5f}); });
    // A drag: many changes under one merge key are one step.
    for (int k = 1; k <= 5; ++k)
        REQUIRE(d.apply("drag", [k](Scenario& s) { s.locations[0].position.x += 0.1f * float(k); }, 42));
    d.endMerge();
    versions.push_back(json(d.current()));
    CHECK(d.undoName() == "drag");
    // An edit that changes nothing is no step.
    CHECK_FALSE(d.apply("nothing", [](Scenario&) {}));

    for (size_t k = versions.size() - 1; k > 0; --k) {
        CHECK(json(d.current()) == versions[k]);
        REQUIRE(d.undo());
    }
    CHECK(json(d.current()) == versions[0]);
    CHECK_FALSE(d.canUndo());
    CHECK_FALSE(d.dirty());
    for (size_t k = 1; k < versions.size(); ++k) {
        REQUIRE(d.redo());
        CHECK(json(d.current()) == versions[k]);
    }
    CHECK_FALSE(d.canRedo());
    // A new change after an undo forgets the redo branch.
    REQUIRE(d.undo());
    step("other", [](Scenario& s) { s.description = "changed"; });
    CHECK_FALSE(d.canRedo());
}

TEST_CASE("removing agents keeps every reference right") {
    ScenarioDocument d = openDoc("club_fair.json");
    const Scenario before = d.current();
    // Agent index 1 (id 2) knows the secret; pick a visitor with friends too.
    int withFriends = -1;
    for (size_t i = 0; i < before.agents.size(); ++i)
        if (!before.agents[i].friends.empty()) withFriends = int(i);
    REQUIRE(withFriends >= 0);
    const int friendIndex = before.agents[withFriends].friends[0];
    const int friendId = before.agents[friendIndex].id;
    const int keptId = before.agents[withFriends].id;
    REQUIRE(d.apply("remove", [&](Scenario& s) { edit::removeAgents(s, {friendIndex, 1}); }));
    requireValid(d);
    const Scenario& after = d.current();
    CHECK(after.agents.size() == before.agents.size() - 2);
    CHECK(after.findAgent(friendId) < 0);
    CHECK(after.findAgent(before.agents[1].id) < 0);
    const AgentDef& kept = after.agents[after.findAgent(keptId)];
    // Its other friendships point at the same people as before (by id).
    std::set<int> wantIds, haveIds;
    for (int f : before.agents[withFriends].friends)
        if (f != friendIndex && f != 1) wantIds.insert(before.agents[f].id);
    for (int f : kept.friends) haveIds.insert(after.agents[f].id);
    CHECK(wantIds == haveIds);
    std::set<int> knowIds;
    for (int k : after.facts[0].knowers) knowIds.insert(after.agents[k].id);
    std::set<int> wantKnow;
    for (int k : before.facts[0].knowers)
        if (k != 1 && k != friendIndex) wantKnow.insert(before.agents[k].id);
    CHECK(knowIds == wantKnow);
}

TEST_CASE("add, duplicate and directed friendship") {
    ScenarioDocument d = openDoc("club_fair.json");
    const int n = int(d.current().agents.size());
    int maxId = 0;
    for (const AgentDef& a : d.current().agents) maxId = std::max(maxId, a.id);
    REQUIRE(d.apply("add", [](Scenario& s) { edit::addAgent(s, {12, 12}); }));
    REQUIRE(d.apply("dup", [](Scenario& s) { edit::duplicateAgent(s, 1, {13, 12}); }));
    REQUIRE(d.apply("friend", [n](Scenario& s) { edit::setFriend(s, n, 3, true); }));
    requireValid(d);
    const Scenario& s = d.current();
    REQUIRE(int(s.agents.size()) == n + 2);
    CHECK(s.agents[n].id == maxId + 1);
    CHECK(s.agents[n + 1].id == maxId + 2);
    CHECK(s.agents[n + 1].mbti == s.agents[1].mbti);
    CHECK(s.agents[n + 1].role == s.agents[1].role);
    CHECK(s.agents[n + 1].name == s.agents[1].name + " (copy)");
    // The copy knows what the original knew (agent index 1 knows the secret).
    CHECK(std::binary_search(s.facts[0].knowers.begin(), s.facts[0].knowers.end(), n + 1));
    // Directed: n counts 3 as a friend, not the other way round.
    CHECK(edit::isFriend(s, n, 3));
    CHECK_FALSE(edit::isFriend(s, 3, n));
    REQUIRE(d.apply("unfriend", [n](Scenario& x) { edit::setFriend(x, n, 3, false); }));
    CHECK_FALSE(edit::isFriend(d.current(), n, 3));
}

TEST_CASE("bulk generation places agents on free floor with the asked types") {
    ScenarioDocument d = openDoc("club_fair.json");
    const int n = int(d.current().agents.size());
    edit::GenerateSpec spec;
    spec.count = 40;
    spec.area = {{2, 2}, {28, 18}};
    spec.mbtiWeights[findMbti("INTJ")] = 3;
    spec.mbtiWeights[findMbti("ESFP")] = 1;
    spec.role = "freshman";
    spec.goal = 0;
    spec.seed = 7;
    std::string message;
    std::vector<int> added;
    REQUIRE(d.apply("generate", [&](Scenario& s) { added = edit::generateAgents(s, spec, &message); }));
    requireValid(d);
    CHECK(added.size() == 40);
    CHECK(message == "added 40 of 40 agents");
    const Scenario& s = d.current();
    int intj = 0;
    for (int i = n; i < n + 40; ++i) {
        const AgentDef& a = s.agents[i];
        CHECK(a.role == "freshman");
        CHECK((a.mbti == findMbti("INTJ") || a.mbti == findMbti("ESFP")));
        intj += a.mbti == findMbti("INTJ");
        CHECK(edit::freeSpot(s, a.position, a.body.radius));
        for (int j = 0; j < i; ++j)
            CHECK(std::hypot(s.agents[j].position.x - a.position.x, s.agents[j].position.y - a.position.y) >=
                  a.body.radius + s.agents[j].body.radius);
    }
    CHECK(intj > 20); // weight 3 of 4
    // "add" next to a busy spot lands on the nearest free one: the notice board is at (22, 12).
    const Vec2 q = edit::nearestFreeSpot(s, {22, 12}, 0.25f);
    CHECK(edit::freeSpot(s, q, 0.25f));
    CHECK(std::hypot(q.x - 22, q.y - 12) < 0.8f);
    // The world builds and every new agent is on the navmesh.
    auto w = test::world(d.valid());
    for (int f = 0; f < 100; ++f) w->step();
    test::checkNoWarnings(*w);
    // A full area: fewer placed, and said so.
    ScenarioDocument small;
    edit::GenerateSpec tight;
    tight.count = 1000;
    tight.area = {{9, 9}, {11, 11}};
    REQUIRE(small.apply("generate", [&](Scenario& x) { added = edit::generateAgents(x, tight, &message); }));
    CHECK(added.size() < 1000);
    CHECK(message.find("no free walkable spot") != std::string::npos);
    requireValid(small);
}

TEST_CASE("removing a location or an object fixes goals, facts and events") {
    ScenarioDocument d = openDoc("museum.json");
    const Scenario before = d.current();
    REQUIRE(!before.events.empty());
    const int object = before.events[0].object;
    REQUIRE(object >= 0);
    int removed = 0;
    REQUIRE(d.apply("remove object", [&](Scenario& s) { edit::removeObject(s, object, &removed); }));
    requireValid(d);
    CHECK(removed >= 1);
    CHECK(d.current().objects.size() == before.objects.size() - 1);
    for (const ScheduledEvent& e : d.current().events)
        if (e.type == EventType::ObjectState) CHECK(d.current().objects[e.object].name != before.objects[object].name);
    // Remove the location most agents walk to.
    const int goal = before.agents.back().goal;
    REQUIRE(goal >= 0);
    REQUIRE(d.apply("remove location", [&](Scenario& s) { edit::removeLocation(s, goal); }));
    requireValid(d);
    for (size_t i = 0; i < before.agents.size(); ++i) {
        const int g = d.current().agents[i].goal;
        if (before.agents[i].goal == goal) CHECK(g == -1);
        else if (before.agents[i].goal >= 0) CHECK(d.current().locations[g].name == before.locations[before.agents[i].goal].name);
    }
    // Obstacles, objects, facts: add and they validate.
    REQUIRE(d.apply("more", [](Scenario& s) {
        edit::addObstacle(s, {5, 5});
        edit::addObject(s, {6, 6});
        const int f = edit::addFact(s);
        edit::setKnower(s, f, 2, true);
        edit::setKnower(s, f, 1, true);
    }));
    requireValid(d);
    CHECK(d.current().facts.back().knowers == std::vector<int>{1, 2});
}

TEST_CASE("a running world continues on an edited scenario: state by id, edits override") {
    ScenarioDocument d = openDoc("club_fair.json");
    auto w = test::world(d.valid());
    for (int f = 0; f < 300; ++f) w->step();
    const SimState before = w->state();
    const Scenario old = d.current();
    // Remove agent index 3, add one, move agent index 20, give agent index 30 the secret.
    const int movedId = old.agents[20].id, learnerId = old.agents[30].id, goneId = old.agents[3].id;
    REQUIRE(std::find(old.facts[0].knowers.begin(), old.facts[0].knowers.end(), 30) == old.facts[0].knowers.end());
    REQUIRE(d.apply("edits", [&](Scenario& s) {
        edit::removeAgents(s, {3});
        edit::addAgent(s, {14, 14});
        s.agents[s.findAgent(movedId)].position = {16, 9};
        edit::setKnower(s, 0, s.findAgent(learnerId), true);
        s.agents[s.findAgent(learnerId)].mbti = findMbti("INFP");
    }));
    requireValid(d);
    std::string error;
    EditReport r;
    REQUIRE(w->setScenario(d.valid(), &error, &r));
    CHECK_FALSE(r.rebaked);
    CHECK(r.added == 1);
    CHECK(r.removed == 1);
    const SimState& s = w->state();
    const Scenario& now = w->scenario();
    REQUIRE(s.size() == old.agents.size());
    CHECK(s.frame == before.frame);
    for (size_t j = 0; j + 1 < now.agents.size(); ++j) {
        const int id = now.agents[j].id;
        const int i = old.findAgent(id);
        REQUIRE(i >= 0);
        if (id == movedId) {
            CHECK(s.pos[j].x == 16.0f);
            CHECK(s.pos[j].y == 9.0f);
        } else {
            CHECK(s.pos[j].x == before.pos[i].x); // carried over untouched
            CHECK(s.vel[j].y == before.vel[i].y);
            CHECK(s.history[j].size() == before.history[i].size());
        }
    }
    CHECK(now.findAgent(goneId) < 0);
    CHECK(s.pos.back().x == 14.0f);
    const int learner = now.findAgent(learnerId);
    CHECK(std::binary_search(s.knows[learner].begin(), s.knows[learner].end(), 0));
    for (int f = 0; f < 500; ++f) w->step();
    test::checkNoWarnings(*w);
}

// A mind that notes the profiles it is shown and keeps every agent as it is.
struct ProfileRecorder final : Brain {
    std::map<int, MindProfile> seen; // by agent id, the latest
    std::vector<Answer> ready;
    const char* name() const override { return "recorder"; }
    static Answer done(uint64_t request) {
        Answer a;
        a.request = request;
        a.ok = true;
        return a;
    }
    void submitDialog(uint64_t request, const Scenario&, const DialogRequest& r) override {
        for (const MindProfile& m : r.members) seen[m.id] = m;
        ready.push_back(done(request)); // silent
    }
    void submitMovement(uint64_t request, const Scenario&, const MovementRequest& r) override {
        seen[r.self.id] = r.self;
        Answer a = done(request);
        a.movement.steering = r.steering;
        a.movement.cohesion = r.cohesion;
        a.movement.state = r.self.state;
        ready.push_back(a);
    }
    void poll(std::vector<Answer>& out) override {
        for (Answer& a : ready) out.push_back(std::move(a));
        ready.clear();
    }
};

TEST_CASE("personality, friendship and preference edits reach the minds at their next tick") {
    ScenarioDocument d = openDoc("club_fair.json");
    auto w = test::world(d.valid());
    auto recorder = std::make_unique<ProfileRecorder>();
    ProfileRecorder* seen = recorder.get();
    w->setBrain(std::move(recorder));
    for (int f = 0; f < 150; ++f) w->step();
    const int i = 30, id = d.current().agents[i].id;
    REQUIRE(seen->seen.count(id));
    const int newType = (seen->seen[id].mbti + 5) % 16;
    REQUIRE(d.apply("profile", [&](Scenario& s) {
        s.agents[i].mbti = newType;
        s.agents[i].preferences = "loves board games";
        edit::setFriend(s, i, 3, true);
    }));
    std::string error;
    REQUIRE(w->setScenario(d.valid(), &error));
    for (int f = 0; f < 60; ++f) w->step(); // past the tick at frame 200
    const MindProfile& p = seen->seen[id];
    CHECK(p.mbti == newType);
    CHECK(p.preferences == "loves board games");
    CHECK(std::find(p.friends.begin(), p.friends.end(), 3) != p.friends.end());
}

TEST_CASE("a geometry edit rebakes the navmesh and walkers replan around the new obstacle") {
    auto sc = test::inlineScene(R"({
      "version": 1, "name": "corridor",
      "environment": {"bounds": {"min": [0, 0], "max": [30, 10]},
                      "locations": [{"name": "end", "position": [27, 5]}]},
      "agents": [{"id": 1, "position": [2, 5], "goal": "end"}, {"id": 2, "position": [2, 3], "goal": "end"}]
    })");
    ScenarioDocument d(*sc, "");
    auto w = test::world(d.valid());
    for (int f = 0; f < 50; ++f) w->step();
    REQUIRE(d.apply("obstacle", [](Scenario& s) {
        const int o = edit::addObstacle(s, {12, 5});
        s.obstacles[o].size = {2, 7};
    }));
    requireValid(d);
    std::string error;
    EditReport r;
    REQUIRE(w->setScenario(d.valid(), &error, &r));
    CHECK(r.rebaked);
    CHECK(r.rebakeMs > 0);
    CHECK(r.polygons > 0);
    CHECK(r.replans == 2);
    const Obstacle& o = w->scenario().obstacles[0];
    for (int f = 0; f < 50 * 30; ++f) {
        w->step();
        for (size_t i = 0; i < w->state().size(); ++i) {
            const Vec2 p = w->state().pos[i];
            CHECK_FALSE((std::abs(p.x - o.center.x) < o.size.x / 2 && std::abs(p.y - o.center.y) < o.size.y / 2));
        }
    }
    CHECK(w->state().arrived[0]);
    CHECK(w->state().arrived[1]);
    test::checkNoWarnings(*w);
    // Geometry with no floor left fails and changes nothing.
    REQUIRE(d.apply("block all", [](Scenario& s) { s.obstacles[0].size = {60, 60}; }));
    requireValid(d); // a valid file whose floor is all covered: only the navmesh build can tell
    const uint64_t h = w->hash();
    CHECK_FALSE(w->setScenario(d.valid(), &error, &r));
    CHECK_FALSE(error.empty());
    CHECK(w->hash() == h);
}

TEST_CASE("club fair: a table dropped mid-run rebakes the glTF navmesh and the walkers replan") {
    for (const char* name : {"club_fair.json", "museum.json"}) {
        CAPTURE(name);
        ScenarioDocument d = openDoc(name);
        auto w = test::world(d.valid());
        w->setBrain(std::make_unique<RuleBrain>(1));
        for (int f = 0; f < 400; ++f) w->step();
        const Vec2 c = d.current().locations[0].position;
        REQUIRE(d.apply("table", [&](Scenario& s) {
            const int o = edit::addObstacle(s, {c.x + 2.5f, c.y});
            s.obstacles[o].size = {1.2f, 0.6f};
        }));
        requireValid(d);
        std::string error;
        EditReport r;
        REQUIRE(w->setScenario(d.valid(), &error, &r));
        CHECK(r.rebaked);
        int walking = 0;
        for (size_t i = 0; i < w->state().size(); ++i)
            walking += d.current().agents[i].mobile && w->state().goal[i] >= 0 && w->state().active[i];
        CHECK(r.replans == walking);
        MESSAGE(std::string(name) << ": navmesh rebaked in " << r.rebakeMs << " ms, " << r.polygons << " polygons, " << r.replans
                     << " agents replan");
        for (int f = 0; f < 600; ++f) w->step();
        test::checkNoWarnings(*w);
    }
}

TEST_CASE("an injected event reaches the perception and history of exactly those who notice it") {
    auto w = test::world(test::inlineScene(kNotice));
    w->step();
    const Scenario& sc = w->scenario();
    ScheduledEvent fall;
    fall.type = EventType::ObjectState;
    fall.object = sc.findObject("vase");
    fall.text = "lying broken on the floor";
    fall.hasElevation = true;
    fall.elevation = 0.1f;
    fall.frame = 999999; // ignored: now
    std::string error;
    REQUIRE(w->inject(fall, &error));
    // Agent 1 faces it, agent 2 walks toward it; 3 faces away, 4 is behind the wall, 5 is too far.
    std::set<int> noticed;
    for (size_t i = 0; i < w->state().size(); ++i)
        if (remembers(*w, int(i), "vase (vase): lying broken on the floor")) noticed.insert(sc.agents[i].id);
    CHECK(noticed == std::set<int>{1, 2});
    for (int id : {1, 2}) {
        const Perception& p = w->perception(sc.findAgent(id));
        REQUIRE(p.objects.size() == 1);
        CHECK(p.objects[0].object == fall.object);
    }
    CHECK(w->state().objects[fall.object].state == "lying broken on the floor");
    std::vector<WorldEvent> log;
    w->drainLog(log);
    REQUIRE_FALSE(log.empty());
    const auto* fired = std::get_if<ScenarioEventFired>(&log.back());
    REQUIRE(fired);
    CHECK(fired->injected);
    CHECK(fired->witnesses == std::vector<int>{1, 2});
    CHECK(eventJsonLine(log.back()).find("\"injected\":true,\"kind\":\"object_state\"") != std::string::npos);
    CHECK(eventJsonLine(log.back()).find("\"noticed_by\":[1,2]") != std::string::npos);

    // An announcement is heard within its radius only.
    ScheduledEvent say;
    say.type = EventType::Announcement;
    say.text = "The vase is broken, keep away";
    say.position = {12, 10};
    say.radius = 7.5f; // agents 1, 2 and 3 are 2.0, 7.1 and 6.3 m away; 4 is 13 m
    REQUIRE(w->inject(say, &error));
    std::set<int> heard;
    for (size_t i = 0; i < w->state().size(); ++i)
        if (remembers(*w, int(i), "keep away")) heard.insert(sc.agents[i].id);
    CHECK(heard == std::set<int>{1, 2, 3});
    // An event naming nothing of the scene is refused with a reason.
    ScheduledEvent bad;
    bad.type = EventType::ObjectState;
    bad.object = 7;
    CHECK_FALSE(w->inject(bad, &error));
    CHECK(error.find("no object") != std::string::npos);
}

TEST_CASE("the runner applies edits and injections as commands while it plays") {
    ScenarioDocument d = openDoc("museum.json");
    RunnerOptions o;
    o.playing = true;
    o.speed = 10; // 500 frames/s: past frame 100 soon, far from the scheduled fall at 799
    std::string error;
    auto r = SimRunner::start(d.valid(), o, &error);
    REQUIRE(r);
    r->waitFor([](const Snapshot& s) { return s.frame >= 100; }, 30);
    REQUIRE(d.apply("add agent", [](Scenario& s) { edit::addAgent(s, s.locations[0].position); }));
    requireValid(d);
    auto edited = d.valid();
    r->edit(edited, "add agent");
    auto snap = r->waitFor([&](const Snapshot& s) { return s.scenario == edited; }, 30);
    REQUIRE(snap->scenario == edited);
    CHECK(snap->agentCount() == edited->agents.size());
    CHECK(snap->status.edits == 1);
    CHECK(snap->status.lastEdit.find("applied") == 0);
    const int64_t at = snap->frame;
    CHECK(at >= 100); // no restart
    ScheduledEvent fall = edited->events[0];
    r->inject(fall);
    snap = r->waitFor(
        [&](const Snapshot& s) {
            return s.objects[fall.object].state == fall.text;
        },
        30);
    CHECK(snap->objects[fall.object].state == fall.text);
    CHECK(snap->frame < fall.frame); // long before its scheduled frame
    bool logged = false;
    for (size_t i = 0; i < snap->log->size(); ++i)
        if (const auto* f = std::get_if<ScenarioEventFired>(&snap->log->at(i))) logged = logged || f->injected;
    CHECK(logged);

    // A drag posts a version per UI frame; queued ones are superseded by the newest.
    r->pause();
    std::shared_ptr<const Scenario> last;
    for (int k = 1; k <= 5; ++k) {
        REQUIRE(d.apply("drag", [k](Scenario& s) { s.obstacles[0].center.x += 0.01f * float(k); }, 7));
        last = d.valid();
        r->edit(last, "drag");
    }
    snap = r->waitFor([&](const Snapshot& s) { return s.scenario == last; }, 30);
    REQUIRE(snap->scenario == last);
    CHECK(snap->status.edits <= 5);
    CHECK(snap->status.lastEditReport.rebaked);
}

TEST_CASE("generation as a source: entry frames at the rate, drawn speeds and premovement; the document stays valid") {
    ScenarioDocument d = openDoc("club_fair.json");
    const int n = int(d.current().agents.size());
    edit::GenerateSpec spec;
    spec.count = 30;
    spec.area = {{2, 2}, {28, 18}};
    spec.source = true;
    spec.rate = 2; // 25 frames apart at 50 frames/s
    spec.startFrame = 100;
    spec.drawSpeed = true;
    spec.speedMean = 1.2f, spec.speedSd = 0.3f, spec.speedMin = 0.8f, spec.speedMax = 1.6f;
    spec.premovementMean = 3, spec.premovementSd = 1;
    spec.nearestExit = false;
    std::string message;
    std::vector<int> added;
    REQUIRE(d.apply("generate", [&](Scenario& s) { added = edit::generateAgents(s, spec, &message); }));
    requireValid(d);
    REQUIRE(added.size() == 30);
    const Scenario& s = d.current();
    for (int k = 0; k < 30; ++k) {
        const AgentDef& a = s.agents[n + k];
        CHECK(a.enterFrame == 100 + 25 * k);
        CHECK(a.body.preferredSpeed >= 0.8f);
        CHECK(a.body.preferredSpeed <= 1.6f);
        CHECK(a.startFrame >= a.enterFrame);
        CHECK(a.startFrame <= a.enterFrame + 6 * 50);
    }
    // Lines and areas added in the editor are valid and get fresh names.
    REQUIRE(d.apply("lines", [](Scenario& x) {
        edit::addMeasurementLine(x, {10, 10});
        edit::addMeasurementLine(x, {12, 10});
        edit::addMeasurementArea(x, {10, 10});
    }));
    requireValid(d);
    CHECK(d.current().measurementLines[1].name == "line 2");
    CHECK(d.current().measurementAreas[0].name == "area 1");
    // The world runs it; nobody of the source is there before frame 100.
    auto w = test::world(d.valid());
    for (int f = 0; f < 150; ++f) w->step();
    CHECK(w->state().counters.entered >= 1);
    CHECK(w->state().counters.entered <= 3);
}

TEST_CASE("an edit that switches an agent to the nearest exit chooses it at once") {
    auto sc = test::inlineScene(R"({
      "version": 1, "name": "exits",
      "environment": {"bounds": {"min": [0, 0], "max": [20, 10]},
                      "locations": [{"name": "stand", "position": [10, 9]}, {"name": "west", "position": [1, 5], "exit": true},
                                    {"name": "east", "position": [19, 5], "exit": true}]},
      "agents": [{"id": 1, "position": [15, 5], "goal": "stand"}]
    })");
    auto w = test::world(sc);
    for (int f = 0; f < 10; ++f) w->step();
    CHECK(w->state().goal[0] == 0);
    Scenario next = *sc;
    next.agents[0].nearestExit = true;
    next.agents[0].goal = -1;
    std::string error;
    REQUIRE(w->setScenario(std::make_shared<const Scenario>(next), &error));
    CHECK(w->state().goal[0] == 2); // east, nearer from [15, 5]
    for (int f = 0; f < 10 * 50; ++f) w->step();
    CHECK(w->state().counters.exited == 1);
}

TEST_CASE("snapping puts a point on the grid; clamping brings it into the bounds") {
    const sim::Vec2 a = sim::edit::snapToGrid({20.15f, 3.26f}, 0.5f);
    CHECK(a.x == doctest::Approx(20.0f));
    CHECK(a.y == doctest::Approx(3.5f));
    const sim::Vec2 b = sim::edit::snapToGrid({-1.04f, 7.96f}, 0.1f);
    CHECK(b.x == doctest::Approx(-1.0f));
    CHECK(b.y == doctest::Approx(8.0f));
    const sim::Vec2 c = sim::edit::snapToGrid({2.49f, -2.51f}, 1.0f);
    CHECK(c.x == doctest::Approx(2.0f));
    CHECK(c.y == doctest::Approx(-3.0f));
    const sim::Vec2 off = sim::edit::snapToGrid({1.234f, 5.678f}, 0);
    CHECK(off.x == 1.234f);
    CHECK(off.y == 5.678f);
    const sim::Rect r{{0, 0}, {20, 10}};
    const sim::Vec2 in = sim::edit::clampToRect({20.15f, 4}, r);
    CHECK(in.x == 20.0f);
    CHECK(in.y == 4.0f);
    const sim::Vec2 corner = sim::edit::clampToRect({-3, 11}, r);
    CHECK(corner.x == 0.0f);
    CHECK(corner.y == 10.0f);
    const sim::Vec2 inside = sim::edit::clampToRect({5, 5}, r);
    CHECK(inside.x == 5.0f);
    CHECK(inside.y == 5.0f);
}

TEST_CASE("a wall point is refused with one reason when it would make the scene invalid") {
    sim::Scenario sc = sim::edit::blankScenario();
    sc.bounds = {{0, 0}, {20, 10}};
    std::vector<sim::Vec2> draft;
    CHECK(sim::edit::wallPointProblem(sc, draft, {20, 4}).empty());
    // x = 20.15 on a 20 m floor: what once invalidated the whole scene.
    const std::string out = sim::edit::wallPointProblem(sc, draft, {20.15f, 4});
    CHECK(out == "(20.15, 4.00) is outside the bounds (0.00, 0.00)-(20.00, 10.00)");
    draft.push_back({20, 4});
    CHECK(sim::edit::wallPointProblem(sc, draft, {19.996f, 4}) == "(20.00, 4.00) is where the previous point is");
    CHECK(sim::edit::wallPointProblem(sc, draft, {15, 4}).empty());
    CHECK(!sim::edit::wallPointProblem(sc, draft, {std::nanf(""), 4}).empty());
    // A wall of accepted points is valid.
    draft.push_back({15, 4});
    sim::ScenarioDocument d(sc, "");
    d.apply("draw wall", [&](sim::Scenario& s) {
        sim::Wall w;
        w.points = draft;
        s.walls.push_back(w);
    });
    CHECK(d.errors().empty());
    CHECK(d.valid());
}

} // TEST_SUITE

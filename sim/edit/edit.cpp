#include "sim/edit/edit.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "sim/nav/navmesh.h"
#include "sim/world/state.h"

namespace crowd::sim {

namespace fs = std::filesystem;

// ---------------------------------------------------------------------------------------
// Document

ScenarioDocument::ScenarioDocument() { reset(edit::blankScenario(), ""); }

ScenarioDocument::ScenarioDocument(Scenario scenario, std::string path) {
    reset(std::move(scenario), std::move(path));
}

void ScenarioDocument::reset(Scenario scenario, std::string path) {
    mPath = std::move(path);
    scenario.sourcePath = mPath;
    compile(scenario, scenarioToJson(scenario));
    mSteps.clear();
    mSteps.push_back({"open", std::make_shared<const Scenario>(std::move(scenario)), 0, mNextId++});
    mCursor = 0;
    mSavedId = mSteps[0].id;
    mMergeOpen = false;
    ++mRevision;
}

bool ScenarioDocument::open(const std::string& path, std::vector<ScenarioError>* errors) {
    ScenarioLoad load = loadScenarioFile(path);
    if (!load.ok) {
        if (errors) *errors = std::move(load.errors);
        return false;
    }
    reset(std::move(load.scenario), path);
    return true;
}

void ScenarioDocument::compile(Scenario& scenario, std::string text) {
    // The file's own loader is the validator: the same checks and messages as `validate`.
    const std::string name = mPath.empty() ? std::string("untitled.json") : mPath;
    const Scenario* previous = mSteps.empty() ? nullptr : mSteps[mCursor].scenario.get();
    ScenarioLoad load = loadScenarioText(text, name, -1, previous);
    mErrors = std::move(load.errors);
    if (load.ok) {
        // The compiled form is canonical (events ordered by frame, the glTF loaded). Loading
        // a saved form gives an identical scenario, so its saved form is `text` again unless
        // the load reordered the events.
        const bool ordered = std::is_sorted(scenario.events.begin(), scenario.events.end(),
                                            [](const ScheduledEvent& a, const ScheduledEvent& b) { return a.frame < b.frame; });
        load.scenario.sourcePath = scenario.sourcePath;
        scenario = std::move(load.scenario);
        mJson = ordered ? std::move(text) : scenarioToJson(scenario);
    } else {
        mJson = std::move(text);
    }
}

std::vector<const ScenarioError*> ScenarioDocument::errorsAt(std::string_view pointer) const {
    std::vector<const ScenarioError*> out;
    for (const ScenarioError& e : mErrors) {
        const std::string_view p = e.pointer;
        if (p.substr(0, pointer.size()) == pointer && (p.size() == pointer.size() || p[pointer.size()] == '/'))
            out.push_back(&e);
    }
    return out;
}

bool ScenarioDocument::apply(const std::string& what, const std::function<void(Scenario&)>& change,
                             uint64_t merge) {
    Scenario next = current();
    change(next);
    std::string after = scenarioToJson(next);
    if (after == mJson) return false;
    compile(next, std::move(after));
    auto version = std::make_shared<const Scenario>(std::move(next));
    const bool merging = merge != 0 && mMergeOpen && mCursor > 0 && mCursor + 1 == mSteps.size() &&
                         mSteps[mCursor].merge == merge;
    if (merging) {
        mSteps[mCursor].scenario = std::move(version);
        mSteps[mCursor].id = mNextId++;
    } else {
        mSteps.resize(mCursor + 1); // a new change forgets what could be redone
        mSteps.push_back({what, std::move(version), merge, mNextId++});
        if (mSteps.size() > kMaxUndo + 1) mSteps.erase(mSteps.begin());
        mCursor = mSteps.size() - 1;
    }
    mMergeOpen = merge != 0;
    ++mRevision;
    return true;
}

bool ScenarioDocument::undo() {
    if (!canUndo()) return false;
    --mCursor;
    mMergeOpen = false;
    Scenario s = current();
    compile(s, scenarioToJson(s)); // errors of the version now current
    ++mRevision;
    return true;
}

bool ScenarioDocument::redo() {
    if (!canRedo()) return false;
    ++mCursor;
    mMergeOpen = false;
    Scenario s = current();
    compile(s, scenarioToJson(s));
    ++mRevision;
    return true;
}

const std::string& ScenarioDocument::undoName() const {
    static const std::string none;
    return canUndo() ? mSteps[mCursor].what : none;
}

const std::string& ScenarioDocument::redoName() const {
    static const std::string none;
    return canRedo() ? mSteps[mCursor + 1].what : none;
}

bool ScenarioDocument::save(std::string* error) {
    if (mPath.empty()) {
        if (error) *error = "the scene has no file yet: use Save As and give a path ending in .json";
        return false;
    }
    return saveAs(mPath, error);
}

bool ScenarioDocument::saveAs(const std::string& path, std::string* error) {
    if (!mErrors.empty()) {
        if (error)
            *error = "the scene has " + std::to_string(mErrors.size()) +
                     " validation error(s); fix them before saving (first: " + mErrors[0].text() + ")";
        return false;
    }
    Scenario s = current();
    if (!s.environmentGltf.empty()) {
        // Keep pointing at the same glTF file from the new folder.
        const fs::path oldFolder = fs::absolute(fs::path(mPath.empty() ? "untitled.json" : mPath)).parent_path();
        const fs::path newFolder = fs::absolute(fs::path(path)).parent_path();
        const fs::path file = (oldFolder / s.environmentGltf).lexically_normal();
        s.environmentGltf = file.lexically_relative(newFolder).generic_string();
    }
    const std::string tmp = path + ".saving";
    {
        std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
        if (!out) {
            if (error) *error = path + ": cannot open the file for writing (check the folder exists and is writable)";
            return false;
        }
        out << scenarioToJson(s) << "\n";
        out.close();
        if (!out) {
            if (error) *error = path + ": error while writing the file (disk full?)";
            std::error_code ec;
            fs::remove(tmp, ec);
            return false;
        }
    }
    // Written whole, then renamed over the old file: a failed save never leaves half a file.
    std::error_code ec;
    fs::rename(tmp, path, ec);
    if (ec) {
        if (error) *error = path + ": cannot replace the file: " + ec.message();
        fs::remove(tmp, ec);
        return false;
    }
    const bool moved = path != mPath;
    mPath = path;
    if (moved) {
        // The document now lives in the new folder; its glTF path is the rewritten one.
        s.sourcePath = path;
        compile(s, scenarioToJson(s));
        mSteps[mCursor].scenario = std::make_shared<const Scenario>(std::move(s));
    }
    mSavedId = mSteps[mCursor].id;
    ++mRevision;
    return true;
}

// ---------------------------------------------------------------------------------------
// Structural edits

namespace edit {

namespace {

// Maps an old agent index to its new one after removals (-1: removed).
std::vector<int> removalMap(size_t n, const std::vector<int>& removed) {
    std::vector<int> map(n, 0);
    for (int r : removed)
        if (r >= 0 && r < int(n)) map[r] = -1;
    int next = 0;
    for (size_t i = 0; i < n; ++i)
        if (map[i] == 0) map[i] = next++;
    return map;
}

void remapList(std::vector<int>& list, const std::vector<int>& map) {
    std::vector<int> out;
    for (int j : list)
        if (j >= 0 && j < int(map.size()) && map[j] >= 0) out.push_back(map[j]);
    list = std::move(out);
}

template <class T, class F> std::string freeName(const std::vector<T>& items, const char* stem, F nameOf) {
    for (int n = int(items.size()) + 1;; ++n) {
        const std::string name = std::string(stem) + " " + std::to_string(n);
        if (std::none_of(items.begin(), items.end(), [&](const T& t) { return nameOf(t) == name; })) return name;
    }
}

// Removes the events `doomed` picks; returns how many.
template <class F> int eraseEvents(Scenario& sc, F doomed) {
    const size_t before = sc.events.size();
    sc.events.erase(std::remove_if(sc.events.begin(), sc.events.end(), doomed), sc.events.end());
    return int(before - sc.events.size());
}

} // namespace

Scenario blankScenario() {
    Scenario s;
    s.name = "untitled";
    s.description = "A new scene.";
    s.environmentText = "An empty room.";
    s.bounds = {{0, 0}, {20, 20}};
    Location l;
    l.name = "centre";
    l.position = {10, 10};
    l.radius = 1.5f;
    l.description = "the middle of the room";
    s.locations.push_back(l);
    return s;
}

int addAgent(Scenario& sc, Vec2 position, const AgentDef* like) {
    int id = 0;
    for (const AgentDef& a : sc.agents) id = std::max(id, a.id + 1);
    AgentDef a;
    if (like) {
        a = *like;
        a.friends.clear();
        a.cohesionNeighbours.clear();
    } else {
        a.role = "visitor";
        a.steering = sc.steeringDefaults;
        a.body = sc.bodyDefaults;
    }
    a.id = id;
    a.name = "Agent " + std::to_string(id);
    a.position = position;
    sc.agents.push_back(std::move(a));
    return int(sc.agents.size()) - 1;
}

int duplicateAgent(Scenario& sc, int index, Vec2 position) {
    if (index < 0 || index >= int(sc.agents.size())) return -1;
    const AgentDef original = sc.agents[index];
    const int j = addAgent(sc, position, &original);
    sc.agents[j].name = original.name + " (copy)";
    sc.agents[j].friends = original.friends;
    for (Fact& f : sc.facts)
        if (std::binary_search(f.knowers.begin(), f.knowers.end(), index)) f.knowers.push_back(j);
    return j;
}

void removeAgents(Scenario& sc, std::vector<int> indices) {
    const std::vector<int> map = removalMap(sc.agents.size(), indices);
    std::vector<AgentDef> kept;
    kept.reserve(sc.agents.size());
    for (size_t i = 0; i < sc.agents.size(); ++i) {
        if (map[i] < 0) continue;
        AgentDef a = std::move(sc.agents[i]);
        remapList(a.friends, map);
        remapList(a.cohesionNeighbours, map);
        kept.push_back(std::move(a));
    }
    sc.agents = std::move(kept);
    for (Fact& f : sc.facts) remapList(f.knowers, map);
    for (ScheduledEvent& e : sc.events)
        if (e.speaker >= 0) e.speaker = e.speaker < int(map.size()) ? map[e.speaker] : -1;
}

bool isFriend(const Scenario& sc, int from, int to) {
    if (from < 0 || from >= int(sc.agents.size())) return false;
    const std::vector<int>& f = sc.agents[from].friends;
    return std::find(f.begin(), f.end(), to) != f.end();
}

void setFriend(Scenario& sc, int from, int to, bool friends) {
    const int n = int(sc.agents.size());
    if (from < 0 || from >= n || to < 0 || to >= n || from == to) return;
    std::vector<int>& f = sc.agents[from].friends;
    auto it = std::find(f.begin(), f.end(), to);
    if (friends && it == f.end()) {
        f.push_back(to);
        std::sort(f.begin(), f.end());
    } else if (!friends && it != f.end()) {
        f.erase(it);
    }
}

bool freeSpot(const Scenario& sc, Vec2 p, float radius) {
    const Rect& b = sc.bounds;
    if (p.x < b.min.x + radius || p.y < b.min.y + radius || p.x > b.max.x - radius || p.y > b.max.y - radius)
        return false;
    if (!sc.floor.empty() && std::none_of(sc.floor.begin(), sc.floor.end(), [&](const Rect& r) {
            return p.x >= r.min.x && p.y >= r.min.y && p.x <= r.max.x && p.y <= r.max.y;
        }))
        return false;
    for (const Obstacle& o : sc.obstacles) {
        // In the footprint's own axes (from its corners, like the navmesh cut): the box grown by the radius.
        const std::array<Vec2, 4> c = obstacleCorners(o);
        const float ux = c[1].x - c[0].x, uy = c[1].y - c[0].y, vx = c[3].x - c[0].x, vy = c[3].y - c[0].y;
        const float lu = std::hypot(ux, uy), lv = std::hypot(vx, vy);
        if (lu <= 0 || lv <= 0) continue;
        const float u = ((p.x - c[0].x) * ux + (p.y - c[0].y) * uy) / lu, v = ((p.x - c[0].x) * vx + (p.y - c[0].y) * vy) / lv;
        if (u > -radius && u < lu + radius && v > -radius && v < lv + radius) return false;
    }
    for (const Wall& w : sc.walls)
        for (size_t k = 0; k + 1 < w.points.size(); ++k) {
            const Vec2 q = closestPointOnSegment(p, w.points[k], w.points[k + 1]);
            if (std::hypot(p.x - q.x, p.y - q.y) < w.thickness / 2 + radius) return false;
        }
    return true;
}

Vec2 nearestFreeSpot(const Scenario& sc, Vec2 p, float radius, float within) {
    auto clear = [&](Vec2 q) {
        if (!freeSpot(sc, q, radius)) return false;
        for (const AgentDef& a : sc.agents)
            if (std::hypot(a.position.x - q.x, a.position.y - q.y) < radius + a.body.radius + 0.05f) return false;
        return true;
    };
    if (clear(p)) return p;
    for (float r = 0.25f; r <= within; r += 0.25f) {
        const int steps = std::max(8, int(2 * 3.14159265f * r / 0.25f));
        for (int k = 0; k < steps; ++k) {
            const float a = 2 * 3.14159265f * float(k) / float(steps);
            const Vec2 q{p.x + r * std::cos(a), p.y + r * std::sin(a)};
            if (clear(q)) return q;
        }
    }
    return p;
}

namespace {

/// Normal by Box-Muller, drawn again outside [lo, hi] (at most 100 times, then clamped).
double clippedNormal(Rng& rng, double mean, double sd, double lo, double hi) {
    if (!(sd > 0)) return std::clamp(mean, lo, hi);
    double x = mean;
    for (int attempt = 0; attempt < 100; ++attempt) {
        const double u1 = 1.0 - rng.uniform(), u2 = rng.uniform();
        x = mean + sd * std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
        if (x >= lo && x <= hi) return x;
    }
    return std::clamp(x, lo, hi);
}

/// The speed, premovement and entry of the n-th generated agent.
void drawStudyOptions(const Scenario& sc, const GenerateSpec& spec, Rng& rng, int n, AgentDef& a) {
    const double fps = double(sc.params.fps);
    if (spec.source) a.enterFrame = std::max<int64_t>(spec.startFrame, 0) + std::llround(double(n) * fps / std::max(spec.rate, 1e-3f));
    if (spec.drawSpeed) {
        const double lo = std::clamp(double(spec.speedMin), 0.0, 3.0), hi = std::clamp(double(spec.speedMax), lo, 3.0);
        a.body.preferredSpeed = float(clippedNormal(rng, spec.speedMean, spec.speedSd, lo, hi));
    }
    if (spec.premovementMean > 0 || spec.premovementSd > 0) {
        const double sd = std::max(double(spec.premovementSd), 0.0), mean = std::max(double(spec.premovementMean), 0.0);
        const double seconds = clippedNormal(rng, mean, sd, std::max(0.0, mean - 3 * sd), mean + 3 * sd);
        a.startFrame = std::max<int64_t>(a.enterFrame, 0) + std::llround(seconds * fps);
    }
}

} // namespace

int addMeasurementLine(Scenario& sc, Vec2 at) {
    std::string name;
    for (int k = 1;; ++k) {
        name = "line " + std::to_string(k);
        if (std::none_of(sc.measurementLines.begin(), sc.measurementLines.end(),
                         [&](const MeasurementLine& l) { return l.name == name; }))
            break;
    }
    sc.measurementLines.push_back({name, {at.x - 1, at.y}, {at.x + 1, at.y}});
    return int(sc.measurementLines.size()) - 1;
}

int addMeasurementArea(Scenario& sc, Vec2 at) {
    std::string name;
    for (int k = 1;; ++k) {
        name = "area " + std::to_string(k);
        if (std::none_of(sc.measurementAreas.begin(), sc.measurementAreas.end(),
                         [&](const MeasurementArea& a) { return a.name == name; }))
            break;
    }
    sc.measurementAreas.push_back({name, {{at.x - 1, at.y - 1}, {at.x + 1, at.y + 1}}});
    return int(sc.measurementAreas.size()) - 1;
}

std::vector<int> generateAgents(Scenario& sc, const GenerateSpec& spec, std::string* message) {
    std::vector<int> added;
    const int count = std::clamp(spec.count, 0, 100000);
    const float radius = sc.bodyDefaults.radius;
    // The navmesh (eroded by the body radius) also knows the glTF's blocking geometry.
    std::string navError;
    std::unique_ptr<NavMesh> nav = NavMesh::build(sc, radius, &navError);
    float total = 0;
    for (float w : spec.mbtiWeights) total += std::max(w, 0.0f);
    Rng rng;
    rng.s = spec.seed * 0x9E3779B97F4A7C15ull + 77;
    Rect area = spec.area;
    if (area.max.x < area.min.x) std::swap(area.max.x, area.min.x);
    if (area.max.y < area.min.y) std::swap(area.max.y, area.min.y);
    const int attemptsPer = 200;
    for (int n = 0; n < count; ++n) {
        bool placed = false;
        for (int attempt = 0; attempt < attemptsPer && !placed; ++attempt) {
            const Vec2 p{float(area.min.x + rng.uniform() * (area.max.x - area.min.x)),
                         float(area.min.y + rng.uniform() * (area.max.y - area.min.y))};
            if (!freeSpot(sc, p, radius)) continue;
            if (nav) {
                Vec2 q;
                if (!nav->nearestPoint(p, &q) || std::hypot(q.x - p.x, q.y - p.y) > 0.01f) continue;
            }
            bool clear = true;
            for (const AgentDef& a : sc.agents) {
                if (spec.source) break; // a source's agents enter later, when their spot is free
                if (std::hypot(a.position.x - p.x, a.position.y - p.y) < radius + a.body.radius + 0.05f) {
                    clear = false;
                    break;
                }
            }
            if (!clear) continue;
            const int i = addAgent(sc, p);
            AgentDef& a = sc.agents[i];
            a.role = spec.role;
            a.mobile = spec.mobile;
            a.goal = spec.goal >= 0 && spec.goal < int(sc.locations.size()) ? spec.goal : -1;
            if (total > 0) {
                double r = rng.uniform() * total;
                a.mbti = 15;
                for (int t = 0; t < 16; ++t) {
                    r -= std::max(spec.mbtiWeights[t], 0.0f);
                    if (r < 0) {
                        a.mbti = t;
                        break;
                    }
                }
            } else {
                a.mbti = int(rng.next() % 16);
            }
            if (spec.nearestExit) a.goal = -1, a.nearestExit = true;
            drawStudyOptions(sc, spec, rng, n, a);
            added.push_back(i);
            placed = true;
        }
        if (!placed) break; // the area is full
    }
    if (message) {
        *message = "added " + std::to_string(added.size()) + " of " + std::to_string(count) + " agents";
        if (int(added.size()) < count) *message += " (no free walkable spot left in the area)";
    }
    return added;
}

Vec2 snapToGrid(Vec2 p, float step) {
    if (!(step > 0)) return p;
    return {std::round(p.x / step) * step, std::round(p.y / step) * step};
}

Vec2 clampToRect(Vec2 p, const Rect& r) {
    return {std::clamp(p.x, r.min.x, r.max.x), std::clamp(p.y, r.min.y, r.max.y)};
}

std::string wallPointProblem(const Scenario& sc, const std::vector<Vec2>& draft, Vec2 p) {
    char text[160];
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) return "the point is not a number";
    const Rect& b = sc.bounds;
    if (p.x < b.min.x || p.y < b.min.y || p.x > b.max.x || p.y > b.max.y) {
        std::snprintf(text, sizeof text, "(%.2f, %.2f) is outside the bounds (%.2f, %.2f)-(%.2f, %.2f)", p.x, p.y,
                      b.min.x, b.min.y, b.max.x, b.max.y);
        return text;
    }
    // A centimetre: what the editor shows (two decimals) cannot tell nearer points apart.
    if (!draft.empty() && length(p - draft.back()) < 0.01f) {
        std::snprintf(text, sizeof text, "(%.2f, %.2f) is where the previous point is", p.x, p.y);
        return text;
    }
    return {};
}

int addLocation(Scenario& sc, Vec2 position) {
    Location l;
    l.name = freeName(sc.locations, "location", [](const Location& x) { return x.name; });
    l.position = position;
    l.radius = 1.0f;
    sc.locations.push_back(std::move(l));
    return int(sc.locations.size()) - 1;
}

void removeLocation(Scenario& sc, int index, int* removedEvents) {
    if (index < 0 || index >= int(sc.locations.size())) return;
    sc.locations.erase(sc.locations.begin() + index);
    auto fix = [index](int& l) { l = l == index ? -1 : l > index ? l - 1 : l; };
    for (AgentDef& a : sc.agents) fix(a.goal);
    for (Fact& f : sc.facts) fix(f.location);
    const int removed = eraseEvents(sc, [&](const ScheduledEvent& e) {
        return e.type == EventType::LocationState && e.location == index;
    });
    for (ScheduledEvent& e : sc.events)
        if (e.type == EventType::LocationState) fix(e.location);
    if (removedEvents) *removedEvents = removed;
}

int addObject(Scenario& sc, Vec2 position) {
    SceneObject o;
    o.name = freeName(sc.objects, "object", [](const SceneObject& x) { return x.name; });
    o.kind = "object";
    o.position = position;
    sc.objects.push_back(std::move(o));
    return int(sc.objects.size()) - 1;
}

void removeObject(Scenario& sc, int index, int* removedEvents) {
    if (index < 0 || index >= int(sc.objects.size())) return;
    sc.objects.erase(sc.objects.begin() + index);
    const int removed = eraseEvents(sc, [&](const ScheduledEvent& e) {
        return e.type == EventType::ObjectState && e.object == index;
    });
    for (ScheduledEvent& e : sc.events)
        if (e.type == EventType::ObjectState && e.object > index) --e.object;
    if (removedEvents) *removedEvents = removed;
}

int addObstacle(Scenario& sc, Vec2 center) {
    Obstacle o;
    o.name = freeName(sc.obstacles, "obstacle", [](const Obstacle& x) { return x.name; });
    o.center = center;
    o.size = {1, 1};
    sc.obstacles.push_back(std::move(o));
    return int(sc.obstacles.size()) - 1;
}

int addFact(Scenario& sc) {
    Fact f;
    for (int n = int(sc.facts.size()) + 1;; ++n) {
        f.key = "fact_" + std::to_string(n);
        if (sc.findFact(f.key) < 0) break;
    }
    f.text = "Something worth passing on.";
    sc.facts.push_back(std::move(f));
    return int(sc.facts.size()) - 1;
}

void removeFact(Scenario& sc, int index) {
    if (index >= 0 && index < int(sc.facts.size())) sc.facts.erase(sc.facts.begin() + index);
}

void setKnower(Scenario& sc, int fact, int agent, bool knows) {
    if (fact < 0 || fact >= int(sc.facts.size()) || agent < 0 || agent >= int(sc.agents.size())) return;
    std::vector<int>& k = sc.facts[fact].knowers;
    auto it = std::lower_bound(k.begin(), k.end(), agent);
    const bool has = it != k.end() && *it == agent;
    if (knows && !has) k.insert(it, agent);
    if (!knows && has) k.erase(it);
}

} // namespace edit

} // namespace crowd::sim

// Scenario: the static model of a run, compiled once from a JSON file.
// Names are resolved to indices at load time; nothing here changes while a run steps.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "sim/core/geometry.h"
#include "sim/steering/params.h"

namespace crowd::sim {

struct EnvMesh; // sim/scenario/env_mesh.h

/// Body and walking habits of one agent; not changed by the planner.
struct BodyParams {
    float radius = 0.25f;        ///< Body radius [m]. [Limit: 0.1..0.5]
    float preferredSpeed = 1.3f; ///< Comfortable walking speed [m/s]. [Limit: 0..3]
};

/// A thick polyline wall. Collision uses the exact geometry; the navmesh is cut around it.
struct Wall {
    std::string name;         ///< Optional label.
    std::vector<Vec2> points; ///< Polyline vertices [m]. [Limit: >= 2 points]
    float thickness = 0.2f;   ///< Full thickness [m]. [Limit: 0.01..5]
    float height = 2.5f;      ///< Height [m] (rendering, line of sight). [Limit: 0.1..20]
};

/// A box obstacle standing on the floor, optionally rotated about the vertical axis.
struct Obstacle {
    std::string name;     ///< Unique among obstacles.
    Vec2 center;          ///< Centre [m].
    Vec2 size;            ///< Full extent along its local x and y [m]. [Limit: > 0]
    float rotation = 0;   ///< Counter-clockwise rotation [degrees].
    float height = 1.0f;  ///< Height [m]. [Limit: 0.05..20]
};

/// The four corners of an obstacle's footprint, counter-clockwise from its local (-x, -y)
/// corner. The one formula the navmesh cut, the collision edges and everything else use, so
/// they agree to the last bit.
std::array<Vec2, 4> obstacleCorners(const Obstacle& o);

/// The footprint of segment `i` of a wall (from points[i] to points[i + 1]): a rectangle of
/// the wall's thickness whose ends reach half the thickness past the two points, so that
/// the segments of a polyline close at their joints; counter-clockwise. False (corners
/// untouched) for a segment shorter than 1 µm, which has no direction. The one formula the
/// navmesh cut and the exported walkable area use.
bool wallSegmentCorners(const Wall& wall, size_t i, std::array<Vec2, 4>& corners);

/// A named place: the paper's "locations and possible goals".
struct Location {
    std::string name;        ///< Unique; goals refer to it.
    Vec2 position;           ///< Centre [m].
    float radius = 1.0f;     ///< Arrival radius [m]. [Limit: 0.1..50]
    std::string description; ///< One line for the minds.
    bool exit = false;       ///< Agents that arrive here leave the simulation.
    bool help = false;       ///< A help point: where the people in charge can be told of an
                             ///< incident (an information desk, security, the staff's desk).
};

/// A thing with a state that agents can see and talk about, e.g. a painting on a wall.
/// It does not block walking (use an obstacle for that).
struct SceneObject {
    std::string name;        ///< Unique among objects; events refer to it.
    std::string kind;        ///< Free text, e.g. "painting". Loader default "object".
    std::string state;       ///< Free text, e.g. "hanging on the north wall".
    std::string description; ///< One line for the minds.
    Vec2 position;           ///< Centre on the floor plan [m]. [Limit: inside bounds]
    Vec2 size{1, 1};         ///< Width along its face and height [m]. [Limit: 0.01..20 each]
    float elevation = 1.5f;  ///< Height of its centre above the floor [m]. [Limit: 0..20]
    float facing = 0; ///< Direction its front faces, CCW from +x [degrees]. [Limit: -360..360]
    /// Forward tilt of its face about its horizontal width axis [degrees]: 0 upright (hanging
    /// on its wall), 90 lying face up on the floor, 180 face down. [Limit: 0..180]
    float tilt = 0;
};

/// A counting line of a pedestrian study: agents whose centre crosses the segment are counted
/// per frame and direction (metrics.csv's `line:<name>:+` and `line:<name>:-`).
struct MeasurementLine {
    std::string name; ///< Unique among lines; names its metrics columns. [Limit: non-empty]
    Vec2 from, to;    ///< Ends [m]; + counts crossings from the left of from→to to its right. [Limit: inside bounds, distinct]
};

/// A measurement area of a pedestrian study: density and mean speed of the active agents
/// inside it, per frame (metrics.csv's `area:<name>:density` and `area:<name>:speed`).
struct MeasurementArea {
    std::string name; ///< Unique among areas; names its metrics columns. [Limit: non-empty]
    Rect rect;        ///< The area, edges included [m]. [Limit: inside bounds]
};

/// A piece of information agents may know and pass on in dialog (the paper's free T-shirts).
struct Fact {
    std::string key;          ///< Unique id, [a-z0-9_]+, e.g. "free_tshirts".
    std::string text;         ///< What is known, in words. [Limit: non-empty]
    int location = -1;        ///< Location index it refers to, or -1.
    std::vector<int> knowers; ///< Agents who know it at the start, as agent indices, ascending.
};

/// What a scheduled event changes.
enum class EventType : uint8_t {
    Environment,   ///< Replaces Scenario::environmentText (text).
    ObjectState,   ///< Sets an object's state (text) and optionally position/elevation/tilt/description.
    Announcement,  ///< Text heard by every agent within radius of position.
    LocationState, ///< Opens or closes a location (open).
};

/// A change that happens at a given frame; the fields used depend on the type.
struct ScheduledEvent {
    int64_t frame = 0; ///< Frame at which it fires. [Limit: >= 0]
    EventType type = EventType::Environment;
    std::string text;         ///< Environment text, new object state, or announcement.
    int object = -1;          ///< ObjectState: object index.
    bool hasPosition = false; ///< ObjectState: whether it moves the object; Announcement: true.
    Vec2 position; ///< ObjectState: new position; Announcement: where it is heard from [m].
    bool hasElevation = false;
    float elevation = 0;     ///< ObjectState: new elevation (if hasElevation) [m]. [Limit: 0..20]
    bool hasTilt = false;
    float tilt = 0;          ///< ObjectState: new tilt (if hasTilt) [degrees]. [Limit: 0..180]
    std::string description; ///< ObjectState: new description; empty keeps the current one.
    float radius = 0;        ///< Announcement: heard within this distance [m]. [Limit: 0.1..1000]
    int speaker = -1;        ///< Announcement: agent index of the speaker, or -1.
    int location = -1;       ///< LocationState: location index.
    bool open = true;        ///< LocationState: true opens it, false closes it.
};

/// MBTI type as four letters; index 0..15 in kMbtiTypes.
inline constexpr std::array<const char*, 16> kMbtiTypes = {
    "ISTJ", "ISFJ", "INFJ", "INTJ", "ISTP", "ISFP", "INFP", "INTP",
    "ESTP", "ESFP", "ENFP", "ENTP", "ESTJ", "ESFJ", "ENFJ", "ENTJ"};

/// Index in kMbtiTypes of a four-letter type ("INTJ"; case-sensitive), or -1.
int findMbti(std::string_view type);

/// Largest |coordinate| accepted in a scenario file [m]; keeps float precision near 1 cm.
inline constexpr double kCoordinateLimit = 100000.0;
/// Most agents a scenario may hold after spawn groups are expanded.
inline constexpr int kMaxAgents = 1000000;

/// One agent's profile, after spawn groups are expanded.
struct AgentDef {
    int id = 0;                  ///< User-facing id, unique, as in the paper's a_36. [Limit: >= 0]
    std::string name;            ///< Display name.
    std::string role;            ///< Free text, e.g. "visitor", "staff".
    bool mobile = true;          ///< Static agents never move.
    bool staff = false;          ///< Works here: visitors tell staff of incidents and ask them for help.
    int mbti = 0;                ///< Index into kMbtiTypes.
    std::vector<int> friends;    ///< Directed friendships, as agent indices (not ids).
    int goal = -1;               ///< Initial goal, location index, or -1 for none.
    Vec2 position;               ///< Spawn position [m].
    SteeringParams steering;     ///< Initial steering parameters.
    std::vector<int> cohesionNeighbours; ///< Initial κⁿ, as agent indices.
    BodyParams body;
    std::string preferences;     ///< Free text, e.g. art taste.
    /// Premovement: the frame from which it walks toward its goal; before it, it stands
    /// (no goal drive). From the file's premovement time [s], rounded to a frame. [Limit: >= 0]
    int64_t startFrame = 0;
    /// "goal": "nearest exit": the world picks its goal when it starts (or enters), the open
    /// exit with the shortest path on the navmesh; `goal` is then -1.
    bool nearestExit = false;
    /// Frame it enters the scene, or -1: there from the start. Until it enters it is not in
    /// the world (inactive, in no neighbour grid, trajectory or count); then it stands at
    /// `position`, or, while another body covers that spot, enters at the first frame it is
    /// free. Sources expand into such agents. [Limit: >= -1]
    int64_t enterFrame = -1;
};

/// The goal name that asks for the nearest exit (reserved: no location may be named so).
inline constexpr std::string_view kNearestExit = "nearest exit";

/// Scenario-wide simulation parameters.
struct Parameters {
    int fps = 50;              ///< Frames per simulated second; dt = 1/fps. [Limit: 10..240]
    int decisionInterval = 100; ///< k: frames between decision ticks. [Limit: 1..100000]
    /// Staggers the ticks: each agent decides every k frames at its own fixed phase (from
    /// its id and the seed) instead of all at once, spreading the minds' load over frames.
    bool decisionStagger = false;
    int historyLength = 50;    ///< Events kept per agent. [Limit: 1..1000]
    float dialogRadius = 1.5f; ///< Agents closer than this can talk [m]. [Limit: 0.1..10]
    int groupMax = 6;          ///< g_max: most agents in one dialog group. [Limit: 2..32]
    uint64_t seed = 1;         ///< Seeds every random choice of the run.
    int pathBudget = 128;      ///< Path plans per frame. [Limit: 1..100000]
    /// Chat model the LLM brain uses for this scene unless --model or CROWD_LLM_MODEL says
    /// otherwise (empty: none named here).
    std::string llmModel;
};

/// The static model of a run.
struct Scenario {
    int version = 1;
    std::string name;
    std::string description;    ///< What the scene is about (for people).
    std::string sourcePath;     ///< File it was loaded from (empty if built in code).

    // Environment.
    std::string environmentText; ///< Free-text description given to the minds.
    Rect bounds;                 ///< Outer walls of the world [m].
    std::vector<Rect> floor;     ///< Walkable floor rectangles; empty means all of bounds.
    std::vector<Wall> walls;
    std::vector<Obstacle> obstacles;
    std::vector<Location> locations;
    std::vector<SceneObject> objects;
    /// environment.gltf as written in the file: a glTF 2.0 environment, relative to the
    /// scenario file's folder; empty when the scene is only the primitives above.
    std::string environmentGltf;
    /// Its triangles, loaded with the scenario (immutable, shared by copies); null without one.
    /// When set, the navmesh is built from its walkable triangles, and its other triangles
    /// block; walls and obstacles above still cut the navmesh and drive collisions and
    /// line of sight.
    std::shared_ptr<const EnvMesh> envMesh;

    std::vector<Fact> facts;            ///< Who knows what at the start (Fact::knowers).
    std::vector<ScheduledEvent> events; ///< In file order, stably sorted by frame.

    Parameters params;
    SteeringParams steeringDefaults;
    BodyParams bodyDefaults;
    std::vector<AgentDef> agents; ///< Spawn groups already expanded, ordered by id.
    std::vector<MeasurementLine> measurementLines; ///< In file order.
    std::vector<MeasurementArea> measurementAreas; ///< In file order.

    /// Index of the location with this name, or -1.
    int findLocation(const std::string& name) const;
    /// Index of the agent with this user id, or -1.
    int findAgent(int id) const;
    /// Index of the object with this name, or -1.
    int findObject(const std::string& name) const;
    /// Index of the fact with this key, or -1.
    int findFact(const std::string& key) const;
};

/// One problem found while loading a scenario.
struct ScenarioError {
    std::string file;    ///< File name as given.
    std::string pointer; ///< JSON pointer to the offending value, e.g. "/agents/3/friends/0".
    std::string message; ///< What was expected, and how to fix it.
    /// "file: /pointer: message"
    std::string text() const;
};

/// Result of loading: either a scenario or every error found (never a half-loaded scene).
struct ScenarioLoad {
    bool ok = false;
    Scenario scenario;
    std::vector<ScenarioError> errors;
};

/// Loads and validates a scenario file. All errors are collected, not only the first.
/// `seedOverride` >= 0 replaces parameters.seed before spawn groups are expanded.
ScenarioLoad loadScenarioFile(const std::string& path, int64_t seedOverride = -1);

/// Same, from JSON text; `fileName` is used in error messages, and its folder is where
/// environment.gltf is looked for (none: the working directory). `reuse`: a scenario from
/// the same folder whose loaded glTF environment is taken as is when the path is the same
/// (the editor recompiles on every edit; the file is not read again).
ScenarioLoad loadScenarioText(const std::string& text, const std::string& fileName,
                              int64_t seedOverride = -1, const Scenario* reuse = nullptr);

/// Serialises a scenario (spawn groups expanded) in the file format; loading the result
/// gives an identical scenario.
std::string scenarioToJson(const Scenario& scenario);

} // namespace crowd::sim

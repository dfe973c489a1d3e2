// The scenario editor's model (DESIGN §10): a document holding the scenario being authored,
// its undo history, its file and its validation errors, plus the structural edits that
// must keep cross-references right (removing an agent renumbers everyone after it).
//
// Every edit is a named change to a copy of the scenario. After each change the document
// compiles it the way a file is loaded (serialise, then load), so its errors are exactly
// `crowdsim validate`'s, with the same JSON pointers, and a valid document is exactly what
// saving and loading it gives. Only valid versions reach a running world.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "sim/scenario/scenario.h"

namespace crowd::sim {

class ScenarioDocument {
public:
    /// A new, untitled scene: a 20 m × 20 m room with one location and no agents.
    ScenarioDocument();
    /// A document of `scenario`, saved to `path` (empty: untitled).
    ScenarioDocument(Scenario scenario, std::string path);
    /// Opens a scenario file; false with `errors` set (and the document unchanged) when the
    /// file does not load. Nothing is half-loaded.
    bool open(const std::string& path, std::vector<ScenarioError>* errors);

    /// The scenario as edited (possibly invalid; see errors()).
    const Scenario& current() const { return *mSteps[mCursor].scenario; }
    /// The same, shared: a reader that applies changes while it reads holds it, since a
    /// merged change replaces the current version (which then lives on only in its holders).
    std::shared_ptr<const Scenario> currentShared() const { return mSteps[mCursor].scenario; }
    /// The current scenario when it is valid, else null. Shared: hand it to a running world.
    std::shared_ptr<const Scenario> valid() const { return mErrors.empty() ? mSteps[mCursor].scenario : nullptr; }
    /// Validation errors of the current scenario; their pointers are into the saved form
    /// (/agents/3/mbti is agent index 3).
    const std::vector<ScenarioError>& errors() const { return mErrors; }
    /// The errors whose pointer is `pointer` or lies under it ("/agents/3" matches
    /// "/agents/3/friends/0" but not "/agents/30").
    std::vector<const ScenarioError*> errorsAt(std::string_view pointer) const;

    /// Applies `change` to a copy of the current scenario as one undoable step named `what`.
    /// `merge` != 0: consecutive changes with the same merge key form one step (one slider
    /// drag, one mouse drag). Returns false when the change left the scenario as it was.
    bool apply(const std::string& what, const std::function<void(Scenario&)>& change, uint64_t merge = 0);
    /// Ends the current merge run: the next change starts a new step even with the same key.
    void endMerge() { mMergeOpen = false; }

    bool canUndo() const { return mCursor > 0; }
    bool canRedo() const { return mCursor + 1 < mSteps.size(); }
    bool undo();
    bool redo();
    /// Name of the step undo() would revert / redo() would repeat (empty: none).
    const std::string& undoName() const;
    const std::string& redoName() const;
    /// Steps kept behind the current one; older ones are forgotten. [Limit: 1..100000]
    static constexpr size_t kMaxUndo = 256;

    /// Bumped by every change, undo, redo, open and new: a cheap "did it change" check.
    uint64_t revision() const { return mRevision; }
    /// The document differs from what was last opened or saved.
    bool dirty() const { return mSteps[mCursor].id != mSavedId; }
    /// The file it was opened from or saved to (empty: untitled).
    const std::string& path() const { return mPath; }
    /// Writes the scenario to path() (false with `error` set: no path, invalid, I/O).
    bool save(std::string* error);
    /// Writes it to `path`; the glTF environment path is rewritten relative to the new
    /// folder, so the saved file still finds it. The document then belongs to `path`.
    bool saveAs(const std::string& path, std::string* error);

private:
    struct Step {
        std::string what;
        std::shared_ptr<const Scenario> scenario;
        uint64_t merge = 0;
        uint64_t id = 0; ///< Unique per distinct version, for dirty().
    };
    void reset(Scenario scenario, std::string path);
    /// Validates `scenario`, whose saved form is `text`, as a file is loaded: sets mErrors,
    /// turns a valid one into its canonical form, and keeps that form's text in mJson.
    void compile(Scenario& scenario, std::string text);

    std::vector<Step> mSteps; ///< mSteps[0] is the oldest kept version.
    size_t mCursor = 0;
    std::vector<ScenarioError> mErrors;
    std::string mJson; ///< Saved form of current(): a change that leaves it alike is no step.
    std::string mPath;
    uint64_t mRevision = 1;
    uint64_t mNextId = 1;
    uint64_t mSavedId = 0;
    bool mMergeOpen = false;
};

/// Structural edits: each keeps every index that refers to what it adds or removes right.
namespace edit {

/// The scene File > New starts from.
Scenario blankScenario();

/// Adds an agent at `position` with the next free id (largest + 1), its name "Agent <id>",
/// the scene's steering and body defaults, or copied from `like` (friends and known facts
/// not copied). Returns its index (agents stay ordered by id, so it is the last one).
int addAgent(Scenario& sc, Vec2 position, const AgentDef* like = nullptr);
/// Copies agent `index` with a new id at `position`: the same profile, outgoing friendships
/// and known facts; its name gets " (copy)". Returns the new index.
int duplicateAgent(Scenario& sc, int index, Vec2 position);
/// Removes agents (indices, any order): their friendships both ways, cohesion links, fact
/// knowledge and announcement speakers go with them; later indices shift down.
void removeAgents(Scenario& sc, std::vector<int> indices);
/// Sets or clears the directed friendship from → to (friendship need not be mutual).
void setFriend(Scenario& sc, int from, int to, bool friends);
/// Whether `from` counts `to` among its friends.
bool isFriend(const Scenario& sc, int from, int to);

/// Bulk generation of agents (People > Generate).
struct GenerateSpec {
    int count = 10;            ///< Agents to add. [Limit: 1..100000]
    Rect area;                 ///< Where they spawn [m]; clipped to walkable floor.
    std::array<float, 16> mbtiWeights{}; ///< Relative weight per kMbtiTypes index; all 0: uniform.
    std::string role = "visitor";
    bool mobile = true;
    int goal = -1;             ///< Initial goal, location index, or -1.
    uint64_t seed = 1;         ///< Positions and types are drawn from it (same seed, same crowd).
    bool nearestExit = false;  ///< Goal "nearest exit" instead of `goal`.
    // Pedestrian-study options, drawn after the above (without them the same crowd as before).
    bool drawSpeed = false;    ///< Preferred speeds from a normal distribution clipped to min..max.
    float speedMean = 1.34f, speedSd = 0.26f, speedMin = 0.5f, speedMax = 2.2f; ///< [m/s] [Limit: 0..3]
    float premovementMean = 0, premovementSd = 0; ///< Premovement [s], clipped to mean ± 3 sd, >= 0.
    /// A source: the agents enter over time, one every fps / rate frames from startFrame, each
    /// at its spot (not checked against other agents: they will have moved).
    bool source = false;
    float rate = 1.0f;         ///< Agents per second. [Limit: > 0]
    int64_t startFrame = 0;    ///< The first one enters then. [Limit: >= 0]
};
/// Adds up to spec.count agents at free walkable spots (on the floor, out of obstacles and
/// walls, not overlapping anyone, unless they are a source's); returns their indices. Fewer than asked means the area
/// is full; `message` then says how many were placed.
std::vector<int> generateAgents(Scenario& sc, const GenerateSpec& spec, std::string* message);
/// Whether a body of `radius` at `p` stands on free floor: inside the bounds and the floor,
/// clear of obstacles and walls [m].
bool freeSpot(const Scenario& sc, Vec2 p, float radius);
/// The free spot (freeSpot, and clear of every agent) nearest to `p` on rings of 0.25 m
/// steps out to `within` [m]; `p` itself when none is found.
Vec2 nearestFreeSpot(const Scenario& sc, Vec2 p, float radius, float within = 10.0f);

/// `p` on the nearest node of a square grid of `step` [m] laid from the origin (unchanged
/// when step <= 0): the editor's snapping.
Vec2 snapToGrid(Vec2 p, float step);
/// The point of `r` nearest to `p` (p itself when inside).
Vec2 clampToRect(Vec2 p, const Rect& r);
/// Why `p` cannot be the next point of a wall whose points so far are `draft`: empty when it
/// can; else one sentence (outside the bounds, not a number, or where the previous point is,
/// which would make a segment of no length).
std::string wallPointProblem(const Scenario& sc, const std::vector<Vec2>& draft, Vec2 p);

/// Adds a location at `position` named "location N" (the first free N); returns its index.
int addLocation(Scenario& sc, Vec2 position);
/// Removes a location: goals on it become none, facts stop referring to it, and the
/// events that open or close it are removed (their count in `removedEvents`).
void removeLocation(Scenario& sc, int index, int* removedEvents = nullptr);
/// Adds an object at `position` named "object N"; returns its index.
int addObject(Scenario& sc, Vec2 position);
/// Removes an object and the events that change it.
void removeObject(Scenario& sc, int index, int* removedEvents = nullptr);
/// Adds a 1 m × 1 m obstacle at `center` named "obstacle N"; returns its index.
int addObstacle(Scenario& sc, Vec2 center);
/// Adds a measurement line across `at` (1 m each way, west to east) named "line N"; returns its index.
int addMeasurementLine(Scenario& sc, Vec2 at);
/// Adds a 2 m x 2 m measurement area centred on `at` named "area N"; returns its index.
int addMeasurementArea(Scenario& sc, Vec2 at);
/// Adds a fact with a fresh key "fact_N"; returns its index.
int addFact(Scenario& sc);
/// Removes a fact (who knows it is part of it).
void removeFact(Scenario& sc, int index);
/// Sets whether agent `agent` knows fact `fact` at the start.
void setKnower(Scenario& sc, int fact, int agent, bool knows);

} // namespace edit

} // namespace crowd::sim

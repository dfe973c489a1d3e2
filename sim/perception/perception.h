// Geometric perception (DESIGN §6): what each agent sees, from the scenario geometry alone
// (field of view + line of sight against walls and obstacles), without GL and at scale.
// The rendered perception in render/ fills the same Perception type from an ID buffer, so
// nothing here refers to how the result was produced.
//
// Model and its simplifications:
// - The eye is the agent's centre; sight lines run centre to centre (or to an object point).
// - Heading: see heading().
// - Walls and obstacles lower than sight::kBlockHeight (1.2 m) do not block sight: people
//   see over tables and low barriers. Taller ones block. A wall blocks a sight line that
//   passes within its half thickness of the wall's centre line; an obstacle blocks a line
//   that crosses or touches its (rotated) box. An obstacle never hides a point inside or on
//   itself (so its own near face, and a location placed on it, are visible).
// - When Scenario::floor lists rectangles, a sight line that leaves their union is blocked
//   (the outside of an L-shaped hall is solid, as it is for collision).
// - Agents do not occlude other agents; the rendered perception gives true occlusion.
//
// Thread rule: every function here is const on its inputs and may run on several threads
// at once (SightGeometry::visible keeps its scratch per thread).
#pragma once

#include <string>
#include <vector>

#include "sim/scenario/scenario.h"

namespace crowd::sim {

struct SimState;

/// Fixed constants of the geometric perception.
namespace sight {
/// Walls and obstacles lower than this never block sight [m].
inline constexpr float kBlockHeight = 1.2f;
/// Faster than this, the heading is the velocity direction [m/s].
inline constexpr float kMovingSpeed = 0.05f;
/// Faster than this, a seen agent is "walking", else "standing" [m/s].
inline constexpr float kWalkingSpeed = 0.3f;
} // namespace sight

/// What an agent can perceive. Values outside the limits are clamped when used.
struct PerceptionParams {
    float fovDeg = 120.0f; ///< Full horizontal field of view, centred on the heading [degrees].
                           ///< [Limit: 1..360]
    float range = 20.0f;   ///< Farthest distance seen, centre to centre or to an object point [m].
                           ///< [Limit: 0.5..200]
    int maxAgents = 12;    ///< Only this many nearest visible agents are listed. [Limit: 0..1000]
};

/// One agent in view.
struct SeenAgent {
    int agent = -1;        ///< Agent index (Scenario::agents), not its user id.
    bool isFriend = false; ///< Directed: the perceiver lists this agent among its friends.
    float distance = 0;    ///< Centre to centre [m].
    float bearing = 0;     ///< Relative to the heading [degrees], 0 = straight ahead, positive =
                           ///< to the left (counter-clockwise). In (-180, 180].
};

/// One obstacle (Scenario::obstacles) in view: seen when its nearest point, its centre or a
/// corner lies in range and field of view with a clear line of sight.
struct SeenObstacle {
    int obstacle = -1;  ///< Index into Scenario::obstacles.
    float distance = 0; ///< To its nearest point; 0 when the perceiver stands on it [m].
    float bearing = 0;  ///< To its nearest point (to its centre when distance is 0) [degrees],
                        ///< as SeenAgent::bearing. May lie just outside the field of view when
                        ///< only another part of the obstacle is in view.
};

/// One location (Scenario::locations) whose centre is in view.
struct SeenLocation {
    int location = -1;  ///< Index into Scenario::locations.
    float distance = 0; ///< To its centre [m].
    float bearing = 0;  ///< To its centre [degrees], as SeenAgent::bearing.
};

/// One scene object (SimState::objects, e.g. a painting) whose position is in view.
struct SeenObject {
    int object = -1;    ///< Index into SimState::objects.
    float distance = 0; ///< To its position [m].
    float bearing = 0;  ///< To its position [degrees], as SeenAgent::bearing.
};

/// What one agent sees. Each list is sorted by distance, then by index. An inactive
/// (exited) perceiver, or one with a non-finite position, sees nothing.
struct Perception {
    int agent = -1;                      ///< The perceiver's index.
    std::vector<SeenAgent> agents; ///< The PerceptionParams::maxAgents nearest visible agents.
    std::vector<SeenObstacle> obstacles; ///< Every visible obstacle.
    std::vector<SeenLocation> locations; ///< Every location whose centre is visible.
    std::vector<SeenObject> objects;     ///< Every scene object whose position is visible.
};

/// Static line-of-sight geometry: the blocking wall and obstacle segments of a scenario in a
/// uniform grid, walked cell by cell (DDA) along each sight line. Build once per scenario.
class SightGeometry {
public:
    /// Collects the blocking geometry of `sc` (walls and obstacles at least
    /// sight::kBlockHeight tall, and the floor rectangles). Replaces any previous build.
    /// An unbuilt SightGeometry blocks nothing.
    void build(const Scenario& sc);

    /// True when nothing opaque lies on the straight segment from a to b [m]. Each segment
    /// near the line is tested once; the walk stops at the first blocker. Thread-safe.
    bool visible(Vec2 a, Vec2 b) const;

    /// Number of blocking segments (walls, tall obstacle edges).
    int segmentCount() const { return int(mSegments.size()); }

private:
    struct Segment {
        Vec2 a, b;
        float halfThickness; // [m]; 0 for obstacle edges
        int obstacle;        // owning obstacle (index into mBoxes), -1 for a wall
    };
    struct Box {
        Vec2 center, axisX, half; // axisX: unit local x axis; half extents [m]
    };
    bool blocks(const Segment& g, Vec2 a, Vec2 b) const;
    bool onFloor(Vec2 a, Vec2 b) const;

    std::vector<Segment> mSegments;
    std::vector<Box> mBoxes;
    std::vector<Rect> mFloor;
    Vec2 mOrigin;
    float mCell = 2.0f, mInvCell = 0.5f;
    int mNx = 0, mNy = 0;
    std::vector<int> mStart, mItems; // CSR: cell c holds mItems[mStart[c] .. mStart[c+1])
};

/// Unit heading of an agent: its velocity direction when faster than sight::kMovingSpeed,
/// else the direction toward its current goal location (SimState::goal) when it has one and
/// is not standing on its centre, else +x (east). Deterministic; no facing is stored.
Vec2 heading(const Scenario& sc, const SimState& s, int agent);

/// True when `agent` sees `point`: within range and field of view around its heading, with a
/// clear line of sight. The test perceive() applies to locations and objects. Thread-safe.
bool sees(const Scenario& sc, const SightGeometry& geometry, const SimState& s,
          const PerceptionParams& params, int agent, Vec2 point);

/// What one agent sees. Checks every agent (no grid): use perceiveAll for many agents.
Perception perceive(const Scenario& sc, const SightGeometry& geometry, const SimState& s,
                    const PerceptionParams& params, int agent);

/// Perception of each agent in `agents` into out[k] (out is resized; its vectors' storage is
/// reused). Results equal perceive()'s exactly. Candidates come from a uniform grid of the
/// active agents, built once per call and scanned in rings outward from each eye, which stop
/// once the maxAgents nearest visible agents are certain; so a dense crowd costs about
/// maxAgents sight tests per agent, not (agents in range). Obstacles and locations are
/// checked linearly (there are few). Single-threaded; callers may split `agents` across
/// threads, each with its own `out`.
void perceiveAll(const Scenario& sc, const SightGeometry& geometry, const SimState& s,
                 const PerceptionParams& params, const std::vector<int>& agents,
                 std::vector<Perception>& out);

/// What a seen agent is doing, as anyone watching can tell: "talking" (it took part in a
/// dialog within the last decision interval), "walking" (faster than kWalkingSpeed) or
/// "standing".
const char* activityOf(const Scenario& sc, const SimState& s, int agent);

/// The bearing in words: ahead (|b| <= 22.5°), ahead-left/-right (<= 67.5°), to my
/// left/right (<= 112.5°), behind-left/-right (<= 157.5°), behind.
const char* bearingWords(float bearingDeg);
/// Appends "2.1 m " (one decimal) to `out`.
void appendMetres(std::string& out, float metres);

/// Compact plain-English text of a perception for prompts and history, using agent ids:
/// "I see: agent 4 (friend) 2.1 m ahead, walking; agent 7 3.5 m to my left, standing; the
/// kayaking club table 4.0 m ahead-right." Agents first, then obstacles, then locations,
/// each by distance.
/// Bearing words: ahead (|b| <= 22.5°), ahead-left/-right (<= 67.5°), to my left/right
/// (<= 112.5°), behind-left/-right (<= 157.5°), behind. "I see nothing." when empty.
std::string describe(const Scenario& sc, const SimState& s, const Perception& p);

} // namespace crowd::sim

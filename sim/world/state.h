// SimState: everything that changes during a run (DESIGN §2). Owned by the sim thread.
#pragma once

#include <cstdint>
#include <vector>

#include "sim/core/hash.h"
#include "sim/minds/mind.h"
#include "sim/scenario/scenario.h"

namespace crowd::sim {

/// Small, fast, portable PRNG (splitmix64); its sequence is the same on every platform,
/// which std::*_distribution does not promise.
struct Rng {
    uint64_t s = kGoldenGamma;
    uint64_t next() { return mix64(s += kGoldenGamma); }
    /// Uniform in [0, 1).
    double uniform() { return double(next() >> 11) * (1.0 / 9007199254740992.0); }
};

/// An agent's path corridor: the string-pulled waypoints toward its goal.
struct AgentPath {
    std::vector<Vec2> points; ///< Waypoints, the last one is the goal (or nearest reachable).
    int next = 0;             ///< Index of the waypoint being walked to.
    Vec2 from;                ///< Where the path started [m].
    int goal = -1;            ///< Location the path was planned for; -1 if none.
};

/// Counters of things that went wrong or are worth watching; shown by the UI and summaries.
struct Counters {
    int64_t replans = 0;         ///< Paths planned (initial plans included).
    int64_t pathFailures = 0;    ///< Plans that found no path.
    int64_t strayReplans = 0;    ///< Replans because an agent left its corridor.
    int64_t stuckEpisodes = 0;   ///< Times an agent made no progress for kStuckSeconds with nothing in its way.
    int64_t waitingEpisodes = 0; ///< Times an agent made no progress for kStuckSeconds because bodies ahead held it (a queue).
    int64_t unreachableGoals = 0; ///< Plans whose goal no path reaches (inside an obstacle, enclosed): its nearest reachable point is used.
    int64_t numericResets = 0;   ///< Agents reset after a non-finite position or velocity.
    int64_t overlapEvents = 0;   ///< Pair-frames with bodies overlapping deeper than 5 cm.
    float maxOverlap = 0;        ///< Deepest body overlap seen [m].
    int64_t exited = 0;          ///< Agents that left through an exit location.
    int64_t dialogs = 0;         ///< Dialogs held (groups that talked).
    int64_t decisions = 0;       ///< Movement decisions applied.
    int64_t mindFailures = 0;    ///< Brain answers that failed; previous parameters kept.
    int64_t viewFailures = 0;    ///< Ticks whose rendered views failed (geometric perception used).
    int64_t entered = 0;         ///< Agents that entered after the start (AgentDef::enterFrame).
    int64_t entryDelays = 0;     ///< Agent-frames an entry waited because its spot was covered.
};

/// The measurement lines' and areas' figures (Scenario::measurementLines, measurementAreas),
/// indexed like them; computed after integration every frame (World, world/measure.cpp).
struct Measurements {
    std::vector<int> forward;  ///< Per line: agents that crossed it this frame from the left
                               ///< of its from→to direction to the right (+).
    std::vector<int> backward; ///< Per line: the same from right to left (−).
    std::vector<int64_t> forwardTotal, backwardTotal; ///< Per line: the same over the run.
    std::vector<int> inside;   ///< Per area: active agents in it this frame.
    std::vector<float> density; ///< Per area: inside / its area [1/m²].
    std::vector<float> speed;  ///< Per area: mean speed of the agents in it [m/s]; 0 when none.
    // Per area over the frames measured (frame 0 included): for the run's summary.
    int64_t frames = 0;                ///< Frames measured.
    std::vector<double> densitySum;    ///< Sum of density over them [1/m²].
    std::vector<float> densityMax;     ///< Highest density [1/m²].
    std::vector<double> speedSum;      ///< Sum of the speeds of the agents inside [m/s].
    std::vector<int64_t> agentFrames;  ///< Agent-frames inside.
};

/// Per-agent arrays (structure of arrays), indexed like Scenario::agents.
struct SimState {
    int64_t frame = 0;
    std::vector<Vec2> pos;             ///< Position [m].
    std::vector<Vec2> vel;             ///< Velocity [m/s].
    std::vector<Vec2> force;           ///< Last total steering force [m/s²].
    std::vector<Vec2> push;            ///< Position correction out of overlapping bodies, applied by integrate [m].
    std::vector<SteeringParams> steer; ///< Current steering parameters d.
    std::vector<std::vector<int>> cohesion; ///< κⁿ, agent indices.
    std::vector<int> goal;             ///< Goal location index, -1 none.
    std::vector<uint8_t> active;       ///< 0 once an agent has exited, or before it entered.
    std::vector<uint8_t> waitingEntry; ///< 1 until an agent with an enter frame has entered.
    std::vector<uint8_t> arrived;      ///< Standing at its goal.
    std::vector<int64_t> arrivedFrame; ///< Frame it arrived at the goal (dwell starts).
    std::vector<uint8_t> needPath;     ///< A (re)plan is queued or wanted.
    std::vector<uint8_t> strayed;      ///< Left its corridor this frame.
    std::vector<uint8_t> waiting;      ///< The body ahead holds it below half its desired speed this frame.
    std::vector<AgentPath> path;
    std::vector<Vec2> stuckAnchor;     ///< Position progress is measured from [m].
    std::vector<int64_t> stuckSince;   ///< Frame of the anchor.
    std::vector<uint8_t> stuck;        ///< Currently counted as stuck (no progress, nothing ahead).
    std::vector<uint8_t> queued;       ///< Currently counted as waiting (no progress, held by bodies ahead).
    std::vector<int64_t> heldFrames;   ///< Frames since the anchor in which bodies ahead held it.
    std::vector<float> overlap;        ///< Deepest overlap with a higher-index agent this frame [m].
    std::vector<uint8_t> overlapPairs; ///< Pairs (with higher index) deeper than 5 cm this frame.
    std::vector<uint8_t> numericFault; ///< Set by integrate when it had to reset the agent.
    std::vector<int> pathQueue;        ///< Agents waiting for a plan, FIFO.

    // Minds (DESIGN §6).
    std::vector<std::string> mindState;    ///< Free-text state, empty at start.
    std::vector<History> history;          ///< Last history_length events.
    std::vector<std::vector<int>> knows;   ///< Fact indices each agent knows, ascending.
    std::vector<std::vector<DialogLine>> lastDialog; ///< The latest dialog each took part in.
    std::vector<int64_t> lastDialogFrame;  ///< Frame of that dialog, -1 none.
    std::vector<int64_t> lastGroupFrame;   ///< Frame it last took part in a dialog request
                                           ///< (talked or not), -1 none.
    std::vector<std::string> lastSummary, lastVision, lastReasoning; ///< Latest decision texts.
    /// Per agent, bumped whenever its mind data above (history, state, knowledge, dialog,
    /// decision texts, cohesion) changes: snapshots copy an agent's mind only when it moved.
    std::vector<uint64_t> mindRevision;
    std::string environmentText;           ///< Current description (events change it).
    std::vector<SceneObject> objects;      ///< Objects with their current state.
    std::vector<uint8_t> locationOpen;     ///< Per location: 1 open, 0 closed.
    size_t nextEvent = 0;                  ///< First scheduled event not fired yet.
    /// Who told whom which fact, when (the provenance of word of mouth).
    struct FactTold {
        int fact, from, to;
        int64_t frame;
    };
    std::vector<FactTold> factLog;

    Rng rng;
    Counters counters;
    Measurements measurements;

    size_t size() const { return pos.size(); }
};

/// Moves v[src[j]] into slot j; src[j] < 0 or out of range leaves a default value there.
template <class T> void permuteSlots(std::vector<T>& v, const std::vector<int>& src) {
    std::vector<T> out;
    out.reserve(src.size());
    for (int i : src) out.push_back(i >= 0 && size_t(i) < v.size() ? std::move(v[size_t(i)]) : T{});
    v = std::move(out);
}

/// Rearranges every per-agent array of `s`: slot j takes the old slot src[j], or a default
/// value when src[j] < 0 (the caller initialises those). pathQueue and other lists of
/// indices are the caller's to remap.
void permuteAgents(SimState& s, const std::vector<int>& src);

/// 64-bit FNV-1a hash of the state that determines the future (positions, velocities,
/// goals, paths, flags, RNG). Equal hashes ⇒ equal runs from here on.
uint64_t stateHash(const SimState& s);

} // namespace crowd::sim

// Internals of the rule brain (sim/minds/rule_brain.h), shared by its files and nothing else:
// rule_text.cpp (hashing and text), rule_events.cpp (what an agent noticed and knows of
// its scene), rule_plan.cpp (planning a dialog group), rule_dialog.cpp (writing the lines)
// and rule_brain.cpp (the Brain and the movement decision).
#pragma once

#include <cstdint>
#include <initializer_list>
#include <string>
#include <string_view>
#include <vector>

#include "sim/core/hash.h"
#include "sim/minds/rule_brain.h"
#include "sim/minds/rule_phrases.h"

namespace crowd::sim::rules {

// ---------------------------------------------------------------------------------------
// Hashing: every random choice is a pure function of its inputs (never of call order).

inline uint64_t hashOf(std::initializer_list<uint64_t> values) {
    uint64_t h = 0x243f6a8885a308d3ull;
    for (uint64_t v : values) h = splitmix64(h ^ v);
    return h;
}

inline uint64_t strHash(std::string_view s) {
    uint64_t h = 1469598103934665603ull; // FNV-1a
    for (unsigned char c : s) h = (h ^ c) * 1099511628211ull;
    return h;
}

inline double unitOf(uint64_t h) { return double(h >> 11) * (1.0 / 9007199254740992.0); }

/// Purpose tags: the same inputs with different purposes give independent draws.
enum Tag : uint64_t {
    TTalk = 101, TInitiator, TTell, TEventTell, TPropose, TProposer, TTargetFact, TAccept,
    TReact, TFactDraw, TLinger, TNextGoal, TLine, TBudget, TKappa, TAlpha, TListener,
};

inline double roll(uint64_t seed, int64_t frame, Tag tag, uint64_t a = 0, uint64_t b = 0, uint64_t c = 0) {
    return unitOf(hashOf({seed, uint64_t(frame), uint64_t(tag), a, b, c}));
}

uint64_t groupKey(const std::vector<MindProfile>& members);
uint64_t linesHash(const std::vector<DialogLine>& lines);

// ---------------------------------------------------------------------------------------
// Text.

std::string lower(std::string_view s);
/// Concatenation with one allocation.
std::string cat(std::initializer_list<std::string_view> parts);
bool contains(const std::vector<int>& v, int x);
/// Without surrounding white space and a final full stop or exclamation mark.
std::string trimmed(std::string_view s);
std::string upperFirst(std::string s);
/// Lowercases the first letter unless the first word looks like an acronym ("NASA").
std::string lowerFirst(std::string s);
/// The part of a one-line description after a short "Name of the place:" lead, without the full stop.
std::string gist(const std::string& description);
/// A location's name with underscores as spaces; the `somewhere` phrase for -1.
std::string placeName(const RulePhrases& w, const Scenario& sc, int loc);
/// "the west hall" (the `the_place` phrase), but a proper name ("The Night Watch") as it is.
std::string theLoc(const RulePhrases& w, const Scenario& sc, int loc);
std::string nameOf(const RulePhrases& w, const MindProfile& p);
std::string agentName(const RulePhrases& w, const Scenario& sc, int index);
const char* mbtiName(int mbti);

/// Values for the {fields} of a phrase template (rule_phrases.h). {factl} is {fact} with a
/// lowercase first letter.
struct Vars {
    std::string me, a, loc, goal, desc, fact, pref, obj, state, post;
    std::string type, role, names, target, happened, who, name, id, n, things;
};
/// `t` with its fields filled; {Key} capitalises the value; an unknown field stays as written.
std::string fill(std::string_view t, const Vars& v);
/// The variant of `p` that hash `h` picks, filled.
inline std::string say(const RulePhrases& w, Phrase p, const Vars& v, uint64_t h = 0) { return fill(w.pick(p, h), v); }
/// Names joined with the list phrases: "A", "A and B", "A, B and C".
std::string joinNames(const RulePhrases& w, const std::vector<std::string>& names);

// ---------------------------------------------------------------------------------------
// What an agent noticed and knows of its scene (rule_events.cpp).

/// What kind of thing happened, from the typed scenario events.
enum class Happening : uint8_t { ObjectChanged, Announcement, Environment, LocationOpened, LocationClosed };

/// Something that happened, as an agent knows it.
struct Event {
    Happening kind = Happening::ObjectChanged;
    int object = -1;       ///< ObjectChanged: Scenario::objects index.
    int location = -1;     ///< Where it happened or what opened/closed (Scenario::locations), or -1.
    int64_t frame = 0;     ///< When the agent saw, heard or was told of it.
    bool seen = false;     ///< In the agent's current perception (not only heard of).
    std::string key;       ///< Stable identity (for the reaction draw and "reacted" tags).
    std::string what;      ///< ObjectChanged: the object's name.
    std::string state;     ///< The object's new state, the announcement's words, or the new environment.
};

/// Where a static agent works: the goal its scenario gives it, else its current goal, else
/// the location nearest to where it stands.
int postOf(const Scenario& sc, const MindProfile& p);
/// The most salient event an agent knows of: what it sees now (`now`, a movement request;
/// null for dialogs), then what it saw, heard or was told lately (newest first). With
/// `skipReacted`, events it already reacted to are passed over, so each gets its turn. Reads
/// the typed history, never its text. An object counts as changed when its state differs
/// from the one the scenario gave it; a changed environment counts only when nothing else
/// happened in the same frame (then it is that incident's setting, not a second event).
bool findEvent(const Scenario& sc, const MovementRequest* now, const std::vector<HistoryEvent>& history,
               int64_t frame, Event& out, bool skipReacted = false);
/// The tags a decision about `e` leaves in the agent's history (MovementResult::topics):
/// that it saw it (so it remembers what it saw) and that it reacted (so it does not again).
std::string sawTopic(const Event& e);
std::string reactedTopic(const Event& e);
/// The tag of a dialog line that tells `e` (DialogLine::topic); listeners remember it.
std::string toldTopic(const Event& e);
/// Where to report an event: the help point nearest to it (Location::help), else the post
/// of the staff member nearest to it (AgentDef::staff); -1 when the scene has neither.
int reportLocation(const Scenario& sc, const Event& e);
/// The exit location nearest to `from`, or -1 when the scene has none.
int nearestExit(const Scenario& sc, Vec2 from);
/// Locations the agent has stood at as its goal, from its Position history.
std::vector<char> visitedLocations(const Scenario& sc, const std::vector<HistoryEvent>& history);
/// Decision ticks the agent has already stood at its current goal (newest Position events).
int lingerTicks(const Scenario& sc, const MindProfile& self);
bool isClosed(const std::vector<int>& closed, int loc);
/// True when one of the agent's remembered decisions reacted to `e` (reactedTopic).
bool reactedLately(const std::vector<HistoryEvent>& history, const Event& e);
/// Whether `p` has talked with all of `others` in the last few decision ticks.
bool metLately(const Scenario& sc, const MindProfile& p, const std::vector<const MindProfile*>& others, int64_t frame);
bool knows(const MindProfile& p, int fact);
bool friendsWith(const MindProfile& a, const MindProfile& b);
/// Words of the preferences worth matching (4+ letters, lowercase).
std::vector<std::string> preferenceWords(const RulePhrases& w, const std::string& prefs);
int preferenceScore(const Scenario& sc, const std::vector<std::string>& words, int loc);
/// How `p` answers `e`: keyed by the event, not the frame, so it reacts one way to one event.
EventReaction reactionOf(uint64_t seed, const MindProfile& p, const Event& e);
/// A short first-person description of what the agent sees, from its typed perception.
std::string describeVision(const RulePhrases& w, const Scenario& sc, const MovementRequest& r, const Event* event);
/// How a summary names what happened (the `happened_*` phrases).
std::string happenedOf(const RulePhrases& w, const Scenario& sc, const Event& e);

// ---------------------------------------------------------------------------------------
// Writing a planned dialog out as lines (rule_dialog.cpp).

DialogResult writeDialog(uint64_t seed, const RulePhrases& w, const Scenario& sc, const DialogRequest& r,
                         const GroupPlan& plan);

} // namespace crowd::sim::rules

// An agent's memory (the paper's 50-event history), typed: every entry carries its kind,
// frame and payload (place, speakers and lines, object, announcement, the mind's own tags),
// and a text rendered from them for prompts and the inspector. Minds read the fields, never
// the text; the world renders its entries' text with MemoryPhrases, which a user can
// reword or translate without changing what any rule-brain agent decides.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "sim/core/geometry.h"

namespace crowd::sim {

/// The paper's four kinds of history events.
enum class EventKind : uint8_t { Position, Dialog, Vision, Movement };
const char* eventKindName(EventKind kind);

/// What made an entry, which says which payload fields are set.
enum class MemorySource : uint8_t {
    Place,        ///< Position: where the agent stands (position, location, goal, atGoal).
    Talk,         ///< Dialog: a conversation it took part in (lines).
    Announcement, ///< Dialog: an announcement it heard (agent, quote).
    ObjectChange, ///< Vision: it saw a scene object change (object, quote = the new state).
    Sight,        ///< Vision: its mind's description of what it sees (text, topics).
    Decision,     ///< Movement: its mind's summary of what it decided (text, topics).
    Surroundings, ///< Vision: the environment changed (quote = the new environment text).
    Access,       ///< Vision: a location opened or closed (location, open).
};

/// One spoken line of a dialog.
struct DialogLine {
    DialogLine() = default;
    DialogLine(int speaker, std::string text, std::string topic = {})
        : speaker(speaker), text(std::move(text)), topic(std::move(topic)) {}
    int speaker = -1; ///< Agent index.
    std::string text;
    /// The mind's own tag for what the line tells (the rule brain tags events it passes on,
    /// so a listener knows what it was told without reading the words); empty for most lines.
    std::string topic;
};

/// One remembered event.
struct HistoryEvent {
    int64_t frame = 0;
    EventKind kind = EventKind::Position;
    std::string text; ///< As prompts and the inspector show it.
    MemorySource source = MemorySource::Sight;
    // The payload; which fields are set depends on `source` (see MemorySource).
    Vec2 position;                   ///< Place: where it stood; Announcement: where it was made [m].
    int location = -1;               ///< Place: nearest location; Access: the location (Scenario::locations), -1 none.
    float locationDistance = 0;      ///< Place: distance to that location's centre [m].
    int goal = -1;                   ///< Place: its goal location, -1 none.
    bool atGoal = false;             ///< Place: standing at that goal.
    int agent = -1;                  ///< Announcement: who announced (agent index), -1 someone.
    int object = -1;                 ///< ObjectChange: SimState::objects index. Surroundings,
                                     ///< Announcement: the object whose change, in the same
                                     ///< frame, they are about; -1 none.
    std::string objectState;         ///< Surroundings, Announcement: that object's new state.
    bool open = true;                ///< Access: true when the location opened, false closed.
    std::string quote;               ///< Announcement: its words. ObjectChange: the new state.
                                     ///< Surroundings: the new environment text.
    std::vector<DialogLine> lines;   ///< Talk: the lines, in speaking order.
    std::vector<std::string> topics; ///< Sight, Decision: the mind's own tags (MovementResult::topics).
};

/// Entries with their kind, source and payload set; the world fills `text` from
/// MemoryPhrases (left empty here unless given), tests build histories by hand with them.
HistoryEvent textEntry(int64_t frame, EventKind kind, std::string text, MemorySource source = MemorySource::Sight);
HistoryEvent placeEntry(int64_t frame, Vec2 position, int goal, bool atGoal, int nearest = -1);
HistoryEvent talkEntry(int64_t frame, std::vector<DialogLine> lines);
HistoryEvent objectChangeEntry(int64_t frame, int object, std::string state);
HistoryEvent announcementEntry(int64_t frame, int speaker, std::string words, Vec2 where);
HistoryEvent surroundingsEntry(int64_t frame, std::string environment);
HistoryEvent accessEntry(int64_t frame, int location, bool open);

/// The last `capacity` events of an agent, oldest dropped first (a ring buffer).
class History {
public:
    explicit History(int capacity = 50) : mCapacity(capacity > 0 ? capacity : 1) {}
    void push(HistoryEvent e);
    int size() const { return int(mEvents.size()); }
    int capacity() const { return mCapacity; }
    /// i = 0 is the oldest event kept.
    const HistoryEvent& at(int i) const { return mEvents[(mHead + size_t(i)) % mEvents.size()]; }
    /// The events oldest first, as a copy.
    std::vector<HistoryEvent> ordered() const;

private:
    int mCapacity;
    size_t mHead = 0; ///< Index of the oldest event once the buffer is full.
    std::vector<HistoryEvent> mEvents;
};

/// The wording of the entries the world writes. Each is a template whose {name} fields are
/// filled from the entry's payload; an unknown field stays as written.
struct MemoryPhrases {
    std::string place = "I am at ({x}, {y})";              ///< {x} {y} [m]
    std::string nearLocation = ", {distance} m from the {location}"; ///< {distance} [m] {location}
    std::string atGoal = "; I am at my goal, the {goal}";  ///< {goal}
    std::string walkingTo = "; walking to the {goal}";     ///< {goal}
    std::string placeEnd = ".";
    std::string agent = "{name} (agent {id})";             ///< {name} {id}: speakers, announcers
    std::string someone = "Someone";                       ///< An announcement without a speaker.
    std::string announcement = "{speaker} announces: \"{text}\""; ///< {speaker} {text}
    std::string line = "{speaker}: \"{text}\"";            ///< {speaker} {text}: one dialog line
    std::string lineSeparator = " ";
    std::string objectChange = "I see {object} ({kind}): {state}."; ///< {object} {kind} {state}
    std::string surroundings = "My surroundings changed: {text}"; ///< {text}: the new environment
    std::string locationOpened = "The {location} is open now.";  ///< {location}
    std::string locationClosed = "The {location} is closed now."; ///< {location}
};

/// `tmpl` with each {key} replaced by its value; other braces stay as they are.
std::string fillPhrase(const std::string& tmpl, const std::vector<std::pair<const char*, std::string>>& values);

} // namespace crowd::sim

#include "sim/minds/memory.h"

namespace crowd::sim {

const char* eventKindName(EventKind kind) {
    switch (kind) {
    case EventKind::Position: return "position";
    case EventKind::Dialog: return "dialog";
    case EventKind::Vision: return "vision";
    case EventKind::Movement: return "movement";
    }
    return "?";
}

std::string fillPhrase(const std::string& tmpl, const std::vector<std::pair<const char*, std::string>>& values) {
    std::string out;
    out.reserve(tmpl.size() + 32);
    for (size_t i = 0; i < tmpl.size();) {
        if (tmpl[i] == '{') {
            const size_t close = tmpl.find('}', i);
            bool filled = false;
            if (close != std::string::npos)
                for (const auto& [key, value] : values)
                    if (tmpl.compare(i + 1, close - i - 1, key) == 0) {
                        out += value;
                        i = close + 1;
                        filled = true;
                        break;
                    }
            if (filled) continue;
        }
        out += tmpl[i++];
    }
    return out;
}

HistoryEvent textEntry(int64_t frame, EventKind kind, std::string text, MemorySource source) {
    HistoryEvent e;
    e.frame = frame;
    e.kind = kind;
    e.source = source;
    e.text = std::move(text);
    return e;
}

HistoryEvent placeEntry(int64_t frame, Vec2 position, int goal, bool atGoal, int nearest) {
    HistoryEvent e = textEntry(frame, EventKind::Position, {}, MemorySource::Place);
    e.position = position;
    e.goal = goal;
    e.atGoal = atGoal && goal >= 0;
    e.location = nearest;
    return e;
}

HistoryEvent talkEntry(int64_t frame, std::vector<DialogLine> lines) {
    HistoryEvent e = textEntry(frame, EventKind::Dialog, {}, MemorySource::Talk);
    e.lines = std::move(lines);
    return e;
}

HistoryEvent objectChangeEntry(int64_t frame, int object, std::string state) {
    HistoryEvent e = textEntry(frame, EventKind::Vision, {}, MemorySource::ObjectChange);
    e.object = object;
    e.quote = std::move(state);
    return e;
}

HistoryEvent announcementEntry(int64_t frame, int speaker, std::string words, Vec2 where) {
    HistoryEvent e = textEntry(frame, EventKind::Dialog, {}, MemorySource::Announcement);
    e.agent = speaker;
    e.quote = std::move(words);
    e.position = where;
    return e;
}

HistoryEvent surroundingsEntry(int64_t frame, std::string environment) {
    HistoryEvent e = textEntry(frame, EventKind::Vision, {}, MemorySource::Surroundings);
    e.quote = std::move(environment);
    return e;
}

HistoryEvent accessEntry(int64_t frame, int location, bool open) {
    HistoryEvent e = textEntry(frame, EventKind::Vision, {}, MemorySource::Access);
    e.location = location;
    e.open = open;
    return e;
}

void History::push(HistoryEvent e) {
    if (int(mEvents.size()) < mCapacity) {
        mEvents.push_back(std::move(e));
        return;
    }
    // Full: overwrite the oldest and advance the head.
    mEvents[mHead] = std::move(e);
    mHead = (mHead + 1) % mEvents.size();
}

std::vector<HistoryEvent> History::ordered() const {
    std::vector<HistoryEvent> out;
    out.reserve(mEvents.size());
    for (int i = 0; i < size(); ++i) out.push_back(at(i));
    return out;
}

} // namespace crowd::sim

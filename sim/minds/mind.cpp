#include "sim/minds/mind.h"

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

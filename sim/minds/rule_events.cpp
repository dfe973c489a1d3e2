#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <cstring>

#include "sim/minds/rule_brain_internal.h"

namespace crowd::sim::rules {

namespace {

int nearestLocation(const Scenario& sc, Vec2 p) {
    int best = -1;
    float bestD = 1e30f;
    for (size_t l = 0; l < sc.locations.size(); ++l) {
        if (sc.locations[l].exit) continue;
        const float d = dist2(sc.locations[l].position, p);
        if (d < bestD) bestD = d, best = int(l);
    }
    return best;
}

bool validObject(const Scenario& sc, int object) { return object >= 0 && object < int(sc.objects.size()); }
bool validLocation(const Scenario& sc, int loc) { return loc >= 0 && loc < int(sc.locations.size()); }

/// An object in `state`: an event when the state is not the one the scenario gave it (the
/// scene as its author set it up is the normal; any change from it is news).
bool objectEvent(const Scenario& sc, int object, const std::string& state, int64_t frame, Event& out) {
    if (!validObject(sc, object) || state == sc.objects[size_t(object)].state) return false;
    const SceneObject& o = sc.objects[size_t(object)];
    out = Event{};
    out.kind = Happening::ObjectChanged;
    out.object = object;
    for (size_t l = 0; l < sc.locations.size() && out.location < 0; ++l)
        if (sc.locations[l].name == o.name) out.location = int(l); // a place named after it
    if (out.location < 0) out.location = nearestLocation(sc, o.position);
    out.frame = frame;
    out.key = "object:" + o.name;
    out.what = o.name;
    out.state = state;
    return true;
}

/// An announcement: placed at the location nearest to where it was made.
Event announcementEvent(const Scenario& sc, const std::string& words, Vec2 where, int64_t frame) {
    Event e;
    e.kind = Happening::Announcement;
    e.location = nearestLocation(sc, where);
    e.frame = frame;
    e.key = "announcement:" + std::to_string(strHash(words));
    e.state = trimmed(words);
    return e;
}

Event surroundingsEvent(const std::string& environment, int64_t frame) {
    Event e;
    e.kind = Happening::Environment;
    e.frame = frame;
    e.key = "environment:" + std::to_string(strHash(environment));
    e.state = trimmed(environment);
    return e;
}

bool accessEvent(const Scenario& sc, int loc, bool open, int64_t frame, Event& out) {
    if (!validLocation(sc, loc)) return false;
    out = Event{};
    out.kind = open ? Happening::LocationOpened : Happening::LocationClosed;
    out.location = loc;
    out.frame = frame;
    out.key = std::string(open ? "opened:" : "closed:") + sc.locations[size_t(loc)].name;
    return true;
}

// The rule brain's own tags: an event it saw, kept with its Sight entry
// ("saw:<object>|<state>"); an event it told in a dialog line ("told:<kind>|<object or
// location>|<frame>|<state>"); an event it reacted to, kept with its Decision entry.
constexpr std::string_view kSawTag = "saw:";
constexpr std::string_view kToldTag = "told:";
constexpr std::string_view kReactedTag = "reacted:";

bool startsWith(const std::string& s, std::string_view prefix) { return s.compare(0, prefix.size(), prefix) == 0; }

bool sawEvent(const Scenario& sc, const std::vector<std::string>& topics, int64_t frame, Event& out) {
    for (const std::string& t : topics) {
        if (!startsWith(t, kSawTag)) continue;
        const size_t bar = t.find('|');
        if (bar == std::string::npos) continue;
        if (objectEvent(sc, std::atoi(t.c_str() + kSawTag.size()), t.substr(bar + 1), frame, out)) return true;
    }
    return false;
}

/// The event a dialog line's topic tag names (what a listener was told).
bool toldEvent(const Scenario& sc, const std::string& topic, Event& out) {
    if (!startsWith(topic, kToldTag)) return false;
    const char* p = topic.c_str() + kToldTag.size();
    char* end = nullptr;
    const long kind = std::strtol(p, &end, 10);
    if (*end != '|') return false;
    const long ref = std::strtol(end + 1, &end, 10);
    if (*end != '|') return false;
    const long long when = std::strtoll(end + 1, &end, 10);
    if (*end != '|') return false;
    const std::string state = end + 1;
    switch (Happening(kind)) {
    case Happening::ObjectChanged: return objectEvent(sc, int(ref), state, when, out);
    case Happening::Announcement:
        if (!validLocation(sc, int(ref))) return false;
        out = announcementEvent(sc, state, sc.locations[size_t(ref)].position, when);
        out.location = int(ref);
        return true;
    case Happening::Environment: out = surroundingsEvent(state, when); return true;
    case Happening::LocationOpened: return accessEvent(sc, int(ref), true, when, out);
    case Happening::LocationClosed: return accessEvent(sc, int(ref), false, when, out);
    }
    return false;
}

/// Whether another event of the same moment is in memory: changes that happen together are
/// one incident, and the changed surroundings are then only its setting.
bool partOfIncident(const std::vector<HistoryEvent>& history, int64_t frame) {
    for (const HistoryEvent& h : history)
        if (h.frame == frame && (h.source == MemorySource::ObjectChange || h.source == MemorySource::Announcement))
            return true;
    return false;
}

} // namespace

std::string toldTopic(const Event& e) {
    const int ref = e.kind == Happening::ObjectChanged ? e.object : e.location;
    std::string t(kToldTag);
    t += std::to_string(int(e.kind));
    t += '|';
    t += std::to_string(ref);
    t += '|';
    t += std::to_string(e.frame);
    t += '|';
    t += e.state;
    return t;
}

int postOf(const Scenario& sc, const MindProfile& p) {
    if (p.agent >= 0 && p.agent < int(sc.agents.size())) {
        const AgentDef& a = sc.agents[size_t(p.agent)];
        if (a.goal >= 0 && a.goal < int(sc.locations.size())) return a.goal;
    }
    if (p.goal >= 0 && p.goal < int(sc.locations.size())) return p.goal;
    if (p.agent < 0 || p.agent >= int(sc.agents.size())) return -1;
    return nearestLocation(sc, sc.agents[size_t(p.agent)].position);
}

bool findEvent(const Scenario& sc, const MovementRequest* now, const std::vector<HistoryEvent>& history,
               int64_t frame, Event& out, bool skipReacted) {
    auto fresh = [&](const Event& e) { return !skipReacted || !reactedLately(history, e); };
    if (now)
        for (size_t k = 0; k < now->seen.objects.size() && k < now->objectStates.size(); ++k)
            if (objectEvent(sc, now->seen.objects[k].object, now->objectStates[k], frame, out) && fresh(out)) {
                out.seen = true;
                return true;
            }
    const int64_t window = int64_t(std::max(1, sc.params.decisionInterval)) * 15;
    int looked = 0;
    Event e;
    for (auto it = history.rbegin(); it != history.rend() && looked < 12; ++it) {
        if (it->kind != EventKind::Vision && it->kind != EventKind::Dialog) continue;
        if (it->frame < frame - window) break;
        ++looked;
        bool found = false;
        switch (it->source) {
        case MemorySource::Announcement:
            // About an object's change (the world links them): that change, heard of.
            found = objectEvent(sc, it->object, it->objectState, it->frame, e);
            if (!found) e = announcementEvent(sc, it->quote, it->position, it->frame), found = true;
            break;
        case MemorySource::ObjectChange: found = objectEvent(sc, it->object, it->quote, it->frame, e); break;
        case MemorySource::Sight: found = sawEvent(sc, it->topics, it->frame, e); break;
        case MemorySource::Surroundings:
            found = objectEvent(sc, it->object, it->objectState, it->frame, e);
            if (!found && !partOfIncident(history, it->frame)) e = surroundingsEvent(it->quote, it->frame), found = true;
            break;
        case MemorySource::Access: found = accessEvent(sc, it->location, it->open, it->frame, e); break;
        case MemorySource::Talk:
            // What was said: a listener knows what a line told by its tag, whoever spoke it.
            for (const DialogLine& l : it->lines)
                if (!l.topic.empty() && toldEvent(sc, l.topic, e) && fresh(e)) {
                    found = true;
                    break;
                }
            break;
        default: break;
        }
        if (found && fresh(e)) {
            out = std::move(e);
            return true;
        }
    }
    return false;
}

std::string sawTopic(const Event& e) { return std::string(kSawTag) + std::to_string(e.object) + "|" + e.state; }
std::string reactedTopic(const Event& e) { return std::string(kReactedTag) + e.key; }

int reportLocation(const Scenario& sc, const Event& e) {
    const Vec2 at = e.object >= 0 ? sc.objects[size_t(e.object)].position
                    : e.location >= 0 ? sc.locations[size_t(e.location)].position : Vec2{};
    int best = -1;
    float bestD = 1e30f;
    for (size_t l = 0; l < sc.locations.size(); ++l)
        if (sc.locations[l].help && dist2(sc.locations[l].position, at) < bestD)
            best = int(l), bestD = dist2(sc.locations[l].position, at);
    if (best >= 0) return best;
    // No help point: the post of the staff member nearest to it.
    for (const AgentDef& a : sc.agents) {
        if (!a.staff) continue;
        const int post = a.goal >= 0 ? a.goal : nearestLocation(sc, a.position);
        if (post >= 0 && dist2(a.position, at) < bestD) bestD = dist2(a.position, at), best = post;
    }
    return best;
}

int nearestExit(const Scenario& sc, Vec2 from) {
    int best = -1;
    float bestD = 1e30f;
    for (size_t l = 0; l < sc.locations.size(); ++l)
        if (sc.locations[l].exit && dist2(sc.locations[l].position, from) < bestD)
            best = int(l), bestD = dist2(sc.locations[l].position, from);
    return best;
}

std::vector<char> visitedLocations(const Scenario& sc, const std::vector<HistoryEvent>& history) {
    std::vector<char> visited(sc.locations.size(), 0);
    for (const HistoryEvent& h : history)
        if (h.source == MemorySource::Place && h.atGoal && h.goal >= 0 && h.goal < int(visited.size()))
            visited[size_t(h.goal)] = 1;
    return visited;
}

int lingerTicks(const Scenario& sc, const MindProfile& self) {
    if (!self.arrived || self.goal < 0 || self.goal >= int(sc.locations.size())) return 0;
    int n = 0;
    for (auto it = self.history.rbegin(); it != self.history.rend(); ++it) {
        if (it->source != MemorySource::Place) continue;
        if (!it->atGoal || it->goal != self.goal) break;
        ++n;
    }
    return n;
}

bool isClosed(const std::vector<int>& closed, int loc) { return contains(closed, loc); }

bool reactedLately(const std::vector<HistoryEvent>& history, const Event& e) {
    const std::string topic = reactedTopic(e);
    for (const HistoryEvent& h : history)
        if (h.source == MemorySource::Decision && std::find(h.topics.begin(), h.topics.end(), topic) != h.topics.end())
            return true;
    return false;
}

bool metLately(const Scenario& sc, const MindProfile& p, const std::vector<const MindProfile*>& others,
               int64_t frame) {
    const int64_t window = int64_t(std::max(1, sc.params.decisionInterval)) * 3;
    for (auto it = p.history.rbegin(); it != p.history.rend(); ++it) {
        if (it->frame < frame - window) break;
        if (it->source != MemorySource::Talk) continue;
        bool all = true;
        for (const MindProfile* o : others) {
            bool spoke = false;
            for (const DialogLine& l : it->lines) spoke |= l.speaker == o->agent;
            all &= spoke;
        }
        if (all) return true;
    }
    return false;
}

bool knows(const MindProfile& p, int fact) { return contains(p.knownFacts, fact); }

bool friendsWith(const MindProfile& a, const MindProfile& b) {
    return contains(a.friends, b.agent) || contains(b.friends, a.agent);
}

std::vector<std::string> preferenceWords(const RulePhrases& w, const std::string& prefs) {
    const std::vector<std::string>& stop = w[Phrase::preference_stop_words];
    std::vector<std::string> words;
    std::string word;
    for (char c : prefs + " ") {
        if (std::isalpha(static_cast<unsigned char>(c))) {
            word += char(std::tolower(static_cast<unsigned char>(c)));
        } else {
            if (word.size() >= 4 && std::find(stop.begin(), stop.end(), word) == stop.end()) words.push_back(word);
            word.clear();
        }
    }
    return words;
}

int preferenceScore(const Scenario& sc, const std::vector<std::string>& words, int loc) {
    if (words.empty()) return 0;
    const std::string t = lower(sc.locations[loc].name + " " + sc.locations[loc].description);
    int score = 0;
    for (const std::string& w : words) {
        // Match the stem so "paintings" finds "painting" and "colours" finds "colour".
        const std::string stem = w.size() > 5 ? w.substr(0, w.size() - 1) : w;
        if (t.find(stem) != std::string::npos) ++score;
    }
    return score;
}

EventReaction reactionOf(uint64_t seed, const MindProfile& p, const Event& e) {
    const Traits t = traitsOf(p.mbti);
    // Keyed by the event, not the frame: an agent reacts one way to one event.
    const double u = unitOf(hashOf({seed, uint64_t(TReact), uint64_t(uint32_t(p.agent)), strHash(e.key)}));
    const bool sj = t.j && !t.n; // the conscientious, duty-minded types
    switch (e.kind) {
    case Happening::ObjectChanged: {
        // Something in the scene is not as it should be: the dutiful tell the people in
        // charge; the curious and the caring go to see; the rest keep their plans.
        const double report = sj ? 0.4 : t.j ? 0.12 : 0.03;
        const double approach = 0.15 + (t.n ? 0.35 : 0) + (t.f ? 0.15 : 0) + (t.j ? 0 : 0.1);
        if (u < report) return EventReaction::Report;
        if (u < report + (1 - report) * approach) return EventReaction::Approach;
        return EventReaction::Ignore;
    }
    case Happening::Announcement:
    case Happening::LocationOpened: {
        // A call from somewhere, or a place newly open: the curious and the open go.
        const double approach = 0.15 + (t.n ? 0.35 : 0) + (t.f ? 0.15 : 0) + (t.j ? 0 : 0.1);
        return u < approach ? EventReaction::Approach : EventReaction::Ignore;
    }
    case Happening::Environment: {
        // The surroundings changed and nothing else explains it. The rule brain cannot tell
        // good news from bad in words, so it answers with caution: the careful and the
        // reserved leave by the nearest exit, everyone else stays alert.
        const double leave = (sj ? 0.3 : t.j ? 0.12 : 0.06) + (t.e ? 0 : 0.08);
        return u < leave ? EventReaction::Leave : EventReaction::Ignore;
    }
    case Happening::LocationClosed: return EventReaction::Ignore; // a closed goal is replanned anyway
    }
    return EventReaction::Ignore;
}

std::string happenedOf(const RulePhrases& w, const Scenario& sc, const Event& e) {
    Vars v;
    v.obj = e.what;
    v.state = e.state;
    v.loc = e.location >= 0 ? theLoc(w, sc, e.location) : std::string();
    switch (e.kind) {
    case Happening::ObjectChanged: return say(w, Phrase::happened_object, v);
    case Happening::Announcement: return say(w, Phrase::happened_announcement, v);
    case Happening::Environment: return say(w, Phrase::happened_surroundings, v);
    case Happening::LocationOpened: return say(w, Phrase::happened_opened, v);
    case Happening::LocationClosed: return say(w, Phrase::happened_closed, v);
    }
    return {};
}

std::string describeVision(const RulePhrases& w, const Scenario& sc, const MovementRequest& r, const Event* event) {
    std::string out;
    out.reserve(160);
    if (event && event->kind == Happening::ObjectChanged && event->seen) {
        Vars v;
        v.obj = event->what;
        v.state = event->state;
        out += say(w, Phrase::vision_event, v);
    }
    const Perception& p = r.seen;
    // Where a thing is, as "3.0 m ahead-left" (the perception's own words, as prompts show them).
    auto where = [](float distance, float bearing) {
        std::string at;
        appendMetres(at, distance);
        return at + bearingWords(bearing);
    };
    int people = 0, friendCount = 0;
    std::string friends;
    for (size_t k = 0; k < p.agents.size(); ++k) {
        const SeenAgent& a = p.agents[k];
        if (a.agent < 0 || a.agent >= int(sc.agents.size())) continue;
        ++people;
        if (!a.isFriend || ++friendCount > 2) continue;
        const AgentDef& def = sc.agents[size_t(a.agent)];
        Vars v;
        v.id = std::to_string(def.id);
        v.name = def.name;
        friends += w.pick(friendCount == 1 ? Phrase::vision_friend_first : Phrase::vision_friend_next, 0);
        friends += say(w, def.name.empty() ? Phrase::agent_unnamed : Phrase::agent_named, v);
        friends += cat({" ", where(a.distance, a.bearing), k < r.activities.size() ? ", " + r.activities[k] : ""});
    }
    // The first three obstacles and places in view, as the prompt lists them; a proper name
    // ("The Night Watch") without the article.
    std::string things;
    int thingCount = 0;
    auto thing = [&](const std::string& name, float distance, float bearing) {
        if (thingCount >= 3) return;
        if (thingCount > 0) things += w.pick(Phrase::vision_thing_separator, 0);
        const bool proper = !name.empty() && std::isupper(static_cast<unsigned char>(name[0]));
        Vars v;
        v.name = name;
        things += cat({proper ? name : say(w, Phrase::the_thing, v), " ", where(distance, bearing)});
        ++thingCount;
    };
    for (const SeenObstacle& o : p.obstacles)
        if (o.obstacle >= 0 && o.obstacle < int(sc.obstacles.size())) thing(sc.obstacles[size_t(o.obstacle)].name, o.distance, o.bearing);
    for (const SeenLocation& l : p.locations)
        if (l.location >= 0 && l.location < int(sc.locations.size())) thing(sc.locations[size_t(l.location)].name, l.distance, l.bearing);
    if (!people && !thingCount) return out + w.pick(Phrase::vision_nothing, 0);
    const int strangers = people - friendCount;
    if (people) {
        Vars v;
        v.n = std::to_string(people);
        if (strangers <= 0) out += w.pick(Phrase::vision_see, 0);
        else out += say(w, people == 1 ? Phrase::vision_one : Phrase::vision_many, v);
        if (friendCount) out += cat({strangers > 0 ? w.pick(Phrase::vision_including, 0) : "", friends});
        out += w.pick(Phrase::sentence_end, 0);
    }
    if (thingCount) {
        Vars v;
        v.things = things;
        out += say(w, Phrase::vision_things, v);
    }
    while (!out.empty() && out.back() == ' ') out.pop_back();
    if (!out.empty() && out.back() != '.') out += '.';
    return out;
}

} // namespace crowd::sim::rules

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <cstring>

#include "sim/minds/rule_brain_internal.h"

namespace crowd::sim::rules {

namespace {

const char* const kAlarmWords[] = {"fallen", " fell", "crack", "broken", "break", "damage", "shatter",
                                   "accident", "fire", "smoke", "spill", "alarm", "collapse", "crash",
                                   "injur", "emergency", "stolen", "missing", "flood", "evacuat", "torn",
                                   "vandal"};

bool hasAlarm(std::string_view lowerText) {
    for (const char* w : kAlarmWords)
        if (lowerText.find(w) != std::string_view::npos) return true;
    return false;
}

size_t firstAlarm(std::string_view lowerText) {
    size_t best = std::string_view::npos;
    for (const char* w : kAlarmWords) best = std::min(best, lowerText.find(w));
    return best;
}

/// Longest location name that occurs in `lowerText`, or -1.
int locationNamedIn(const Scenario& sc, const std::string& lowerText) {
    int best = -1;
    size_t bestLen = 0;
    for (size_t l = 0; l < sc.locations.size(); ++l) {
        const std::string n = lower(sc.locations[l].name);
        if (n.size() > bestLen && lowerText.find(n) != std::string::npos) best = int(l), bestLen = n.size();
    }
    return best;
}

int nearestLocation(const Scenario& sc, Vec2 p) {
    int best = -1;
    float bestD = 1e30f;
    for (size_t l = 0; l < sc.locations.size(); ++l) {
        if (sc.locations[l].exit) continue;
        const float dx = sc.locations[l].position.x - p.x, dy = sc.locations[l].position.y - p.y;
        if (dx * dx + dy * dy < bestD) bestD = dx * dx + dy * dy, best = int(l);
    }
    return best;
}

bool isDelimiter(char c) { return std::strchr("():;.\"!?,", c) != nullptr; }

/// The phrase around the first alarm word in text[from, to).
std::string alarmPhrase(const std::string& text, const std::string& lowerText, size_t from, size_t to) {
    const size_t ap = firstAlarm(std::string_view(lowerText).substr(from, to - from));
    if (ap == std::string_view::npos) return {};
    size_t a = from + ap, b = a;
    while (a > from && !isDelimiter(text[a - 1])) --a;
    while (b < to && !isDelimiter(text[b])) ++b;
    std::string_view phrase = std::string_view(text).substr(a, b - a);
    // "' has just fallen from the wall" -> "fallen from the wall"
    for (bool again = true; again;) {
        again = false;
        while (!phrase.empty() && (phrase[0] == '\'' || phrase[0] == ' ')) phrase.remove_prefix(1), again = true;
        for (std::string_view w : {"has ", "have ", "had ", "just ", "is ", "was ", "been ", "now "})
            if (phrase.substr(0, w.size()) == w) phrase.remove_prefix(w.size()), again = true;
    }
    return trimmed(phrase);
}

/// Where a text came from: seen or told (objects need alarm words), announced by someone
/// (a named place suffices), or a new sentence of the environment (a named place needs a
/// call to action: a description of the hall naming "the entrance" is not an event).
enum class Source : uint8_t { Seen, Announced, Environment };

bool hasCall(std::string_view lt) {
    for (const char* w : {"please", "proceed", "go to", "head to", "come to", "gather", "free", "giving out",
                          "starts", "starting", "begins", "now open", "join us"})
        if (lt.find(w) != std::string_view::npos) return true;
    return false;
}

/// Looks for an event in one text.
bool eventIn(const Scenario& sc, const std::string& text, Source source, Event& out) {
    if (source == Source::Seen && sc.objects.empty()) return false; // only objects change unannounced
    const std::string lt = lower(text);
    for (size_t o = 0; o < sc.objects.size(); ++o) {
        const std::string& name = sc.objects[o].name;
        if (name.empty()) continue;
        const size_t pos = findLowered(lt, name);
        if (pos == std::string::npos) continue;
        // The words about this object: up to the end of its sentence or list item.
        const size_t end = pos + name.size();
        size_t stop = std::min({lt.size(), end + 160, lt.find(". ", end), lt.find("; ", end)});
        if (stop < end) stop = lt.size();
        if (!hasAlarm(std::string_view(lt).substr(end, stop - end))) continue;
        out.object = int(o);
        out.location = -1;
        for (size_t l = 0; l < sc.locations.size() && out.location < 0; ++l)
            if (sc.locations[l].name == name) out.location = int(l); // a place named after it
        if (out.location < 0) out.location = nearestLocation(sc, sc.objects[o].position);
        out.announcement = false;
        out.key = "object:" + name;
        out.what = name;
        out.state = alarmPhrase(text, lt, end, stop);
        if (out.state.empty()) out.state = "damaged";
        return true;
    }
    if (source == Source::Seen) return false;
    const bool alarm = hasAlarm(lt);
    if (source == Source::Environment && !alarm && !hasCall(lt)) return false;
    int loc = locationNamedIn(sc, lt);
    if (loc < 0 && alarm && (lt.find("leave") != std::string::npos || lt.find("exit") != std::string::npos ||
                             lt.find("evacuat") != std::string::npos))
        for (size_t l = 0; l < sc.locations.size() && loc < 0; ++l)
            if (sc.locations[l].exit) loc = int(l);
    if (loc < 0) return false;
    out.object = -1;
    out.location = loc;
    out.announcement = true;
    out.key = "announcement:" + std::to_string(strHash(text));
    out.what = "the announcement";
    out.state = trimmed(text);
    return true;
}

/// An object seen in a new state: an event when the state reads as alarming.
bool objectEvent(const Scenario& sc, int object, const std::string& state, Event& out) {
    if (object < 0 || object >= int(sc.objects.size())) return false;
    const std::string ls = lower(state);
    if (!hasAlarm(ls)) return false;
    const std::string& name = sc.objects[size_t(object)].name;
    out.object = object;
    out.location = -1;
    for (size_t l = 0; l < sc.locations.size() && out.location < 0; ++l)
        if (sc.locations[l].name == name) out.location = int(l); // a place named after it
    if (out.location < 0) out.location = nearestLocation(sc, sc.objects[size_t(object)].position);
    out.announcement = false;
    out.key = "object:" + name;
    out.what = name;
    out.state = alarmPhrase(state, ls, 0, ls.size());
    if (out.state.empty()) out.state = "damaged";
    return true;
}

// The rule brain's own tag for an event it saw, kept with its Sight entry: "saw:<object>|<state>".
constexpr std::string_view kSawTag = "saw:";
constexpr std::string_view kReactedTag = "reacted:";

bool sawEvent(const Scenario& sc, const std::vector<std::string>& topics, Event& out) {
    for (const std::string& t : topics) {
        if (t.compare(0, kSawTag.size(), kSawTag) != 0) continue;
        const size_t bar = t.find('|');
        if (bar == std::string::npos) continue;
        const int object = std::atoi(t.c_str() + kSawTag.size());
        if (object < 0 || object >= int(sc.objects.size())) continue;
        Event e;
        if (!objectEvent(sc, object, t.substr(bar + 1), e)) continue;
        e.state = t.substr(bar + 1);
        out = e;
        return true;
    }
    return false;
}

/// Sentences of `env` that the scenario's base environment text does not contain (an
/// Environment event).
std::vector<std::string> newSentences(const Scenario& sc, const std::string& env) {
    std::vector<std::string> out;
    if (env == sc.environmentText) return out;
    size_t b = 0;
    while (b < env.size()) {
        size_t e = env.find_first_of(".!?", b);
        e = e == std::string::npos ? env.size() : e + 1;
        const std::string s = trimmed(std::string_view(env).substr(b, e - b));
        b = e;
        if (s.size() < 4 || sc.environmentText.find(s) != std::string::npos) continue;
        out.push_back(s);
    }
    return out;
}

} // namespace

int postOf(const Scenario& sc, const MindProfile& p) {
    if (p.agent >= 0 && p.agent < int(sc.agents.size())) {
        const AgentDef& a = sc.agents[size_t(p.agent)];
        if (a.goal >= 0 && a.goal < int(sc.locations.size())) return a.goal;
    }
    if (p.goal >= 0 && p.goal < int(sc.locations.size())) return p.goal;
    if (p.agent < 0 || p.agent >= int(sc.agents.size())) return -1;
    return nearestLocation(sc, sc.agents[size_t(p.agent)].position);
}

bool findEvent(const Scenario& sc, const std::string& environment, const MovementRequest* now,
               const std::vector<HistoryEvent>& history, int64_t frame, Event& out) {
    if (now)
        for (size_t k = 0; k < now->seen.objects.size() && k < now->objectStates.size(); ++k)
            if (objectEvent(sc, now->seen.objects[k].object, now->objectStates[k], out)) {
                out.seen = true;
                return true;
            }
    const int64_t window = int64_t(std::max(1, sc.params.decisionInterval)) * 15;
    int looked = 0;
    for (auto it = history.rbegin(); it != history.rend() && looked < 10; ++it) {
        if (it->kind != EventKind::Vision && it->kind != EventKind::Dialog) continue;
        if (it->frame < frame - window) break;
        ++looked;
        switch (it->source) {
        case MemorySource::Announcement:
            if (eventIn(sc, it->quote, Source::Announced, out)) return true;
            break;
        case MemorySource::ObjectChange:
            if (objectEvent(sc, it->object, it->quote, out)) return true;
            break;
        case MemorySource::Sight:
            if (sawEvent(sc, it->topics, out)) return true;
            break;
        case MemorySource::Talk:
            // What was said: a listener understands the words, whoever wrote them.
            for (const DialogLine& l : it->lines)
                if (eventIn(sc, l.text, Source::Seen, out)) return true;
            break;
        default: break;
        }
    }
    for (const std::string& s : newSentences(sc, environment))
        if (eventIn(sc, s, Source::Environment, out)) return true;
    return false;
}

std::string sawTopic(const Event& e) { return std::string(kSawTag) + std::to_string(e.object) + "|" + e.state; }
std::string reactedTopic(const Event& e) { return std::string(kReactedTag) + e.key; }

int reportLocation(const Scenario& sc, const Event& e) {
    const Vec2 at = e.object >= 0 ? sc.objects[e.object].position
                    : e.location >= 0 ? sc.locations[e.location].position : Vec2{};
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

std::string reactedKey(const Event& e) { return e.announcement ? e.state : "what happened to " + e.what; }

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

std::vector<std::string> preferenceWords(const std::string& prefs) {
    std::vector<std::string> words;
    std::string w;
    for (char c : prefs + " ") {
        if (std::isalpha(static_cast<unsigned char>(c))) {
            w += char(std::tolower(static_cast<unsigned char>(c)));
        } else {
            if (w.size() >= 4 && w != "with" && w != "that" && w != "like" && w != "love" && w != "loves" &&
                w != "enjoy" && w != "enjoys" && w != "likes" && w != "about" && w != "from")
                words.push_back(w);
            w.clear();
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
    double report = 0;
    if (!e.announcement) report = (t.j && !t.n) ? 0.4 : t.j ? 0.12 : 0.03; // the conscientious SJ types
    const double approach = 0.15 + (t.n ? 0.35 : 0) + (t.f ? 0.15 : 0) + (t.j ? 0 : 0.1);
    if (u < report) return EventReaction::Report;
    if (u < report + (1 - report) * approach) return EventReaction::Approach;
    return EventReaction::Ignore;
}

std::string describeVision(const Scenario& sc, const MovementRequest& r, const Event* event) {
    std::string out;
    out.reserve(160);
    if (event && event->object >= 0 && event->seen)
        out += cat({"In front of me is ", event->what, ", ", event->state, ". The scene is startling. "});
    const Perception& p = r.seen;
    // Where a thing is, as "3.0 m ahead-left".
    auto where = [](float distance, float bearing) {
        std::string w;
        appendMetres(w, distance);
        return w + bearingWords(bearing);
    };
    int people = 0, friendCount = 0;
    std::string friends;
    for (size_t k = 0; k < p.agents.size(); ++k) {
        const SeenAgent& a = p.agents[k];
        if (a.agent < 0 || a.agent >= int(sc.agents.size())) continue;
        ++people;
        if (!a.isFriend || ++friendCount > 2) continue;
        const AgentDef& def = sc.agents[size_t(a.agent)];
        const std::string ids = std::to_string(def.id);
        friends += friendCount == 1 ? "my friend " : " and my friend ";
        friends += def.name.empty() ? cat({"agent ", ids}) : cat({def.name, " (agent ", ids, ")"});
        friends += cat({" ", where(a.distance, a.bearing), k < r.activities.size() ? ", " + r.activities[k] : ""});
    }
    // The first three obstacles and places in view, as the prompt lists them; a proper name
    // ("The Night Watch") without the article.
    std::string things;
    int thingCount = 0;
    auto thing = [&](const std::string& name, float distance, float bearing) {
        if (thingCount >= 3) return;
        if (thingCount > 0) things += ", ";
        const bool proper = !name.empty() && std::isupper(static_cast<unsigned char>(name[0]));
        things += cat({proper ? "" : "the ", name, " ", where(distance, bearing)});
        ++thingCount;
    };
    for (const SeenObstacle& o : p.obstacles)
        if (o.obstacle >= 0 && o.obstacle < int(sc.obstacles.size())) thing(sc.obstacles[size_t(o.obstacle)].name, o.distance, o.bearing);
    for (const SeenLocation& l : p.locations)
        if (l.location >= 0 && l.location < int(sc.locations.size())) thing(sc.locations[size_t(l.location)].name, l.distance, l.bearing);
    if (!people && !thingCount) return out + "Nothing in particular is around me.";
    const int strangers = people - friendCount;
    if (people) {
        if (strangers <= 0) out += "I see ";
        else if (people == 1) out += "One person is near me";
        else out += cat({std::to_string(people), " people are around me"});
        if (friendCount) out += cat({strangers > 0 ? ", including " : "", friends});
        out += ". ";
    }
    if (thingCount) out += cat({"I can see ", things, "."});
    while (!out.empty() && out.back() == ' ') out.pop_back();
    if (out.back() != '.') out += '.';
    return out;
}

} // namespace crowd::sim::rules

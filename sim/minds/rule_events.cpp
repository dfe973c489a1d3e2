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

/// Sentences of `env` that the scenario's base environment text does not contain (an
/// Environment event), minus the sim's "The X is closed." notes.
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
        if (s.size() > 10 && s.compare(s.size() - 10, 10, " is closed") == 0) continue;
        out.push_back(s);
    }
    return out;
}

} // namespace

int clubOf(const Scenario& sc, const std::string& role) { return locationNamedIn(sc, lower(role)); }

bool findEvent(const Scenario& sc, const std::string& environment, const std::string* perception,
               const std::vector<HistoryEvent>& history, int64_t frame, Event& out) {
    if (perception && eventIn(sc, *perception, Source::Seen, out)) {
        out.seen = true;
        return true;
    }
    const int64_t window = int64_t(std::max(1, sc.params.decisionInterval)) * 15;
    int looked = 0;
    for (auto it = history.rbegin(); it != history.rend() && looked < 10; ++it) {
        if (it->kind != EventKind::Vision && it->kind != EventKind::Dialog) continue;
        if (it->frame < frame - window) break;
        ++looked;
        const size_t ann = it->text.find("announces: \"");
        if (ann != std::string::npos) {
            const size_t b = ann + 12, e = it->text.find('"', b);
            if (eventIn(sc, it->text.substr(b, e == std::string::npos ? std::string::npos : e - b), Source::Announced, out))
                return true;
            continue;
        }
        if (eventIn(sc, it->text, Source::Seen, out)) return true;
    }
    for (const std::string& s : newSentences(sc, environment))
        if (eventIn(sc, s, Source::Environment, out)) return true;
    return false;
}

int reportLocation(const Scenario& sc, const Event& e) {
    const Vec2 at = e.object >= 0 ? sc.objects[e.object].position
                    : e.location >= 0 ? sc.locations[e.location].position : Vec2{};
    int best = -1, bestScore = 0;
    float bestD = 1e30f;
    for (size_t l = 0; l < sc.locations.size(); ++l) {
        const std::string t = lower(sc.locations[l].name + " " + sc.locations[l].description);
        int score = 0;
        for (const char* w : {"staff", "information", "info desk", "security", "reception", "help desk"})
            if (t.find(w) != std::string::npos) score = 2;
        if (!score && t.find("entrance") != std::string::npos) score = 1;
        if (!score) continue;
        const float dx = sc.locations[l].position.x - at.x, dy = sc.locations[l].position.y - at.y;
        const float d = dx * dx + dy * dy;
        if (score > bestScore || (score == bestScore && d < bestD)) best = int(l), bestScore = score, bestD = d;
    }
    if (best >= 0) return best;
    for (const AgentDef& a : sc.agents) {
        if (a.mobile) continue;
        const int club = clubOf(sc, a.role);
        if (club < 0) continue;
        const float dx = a.position.x - at.x, dy = a.position.y - at.y;
        if (dx * dx + dy * dy < bestD) bestD = dx * dx + dy * dy, best = club;
    }
    return best;
}

std::vector<char> visitedLocations(const Scenario& sc, const std::vector<HistoryEvent>& history) {
    std::vector<char> visited(sc.locations.size(), 0);
    static const std::string kAt = "at my goal, the ";
    for (const HistoryEvent& h : history) {
        if (h.kind != EventKind::Position) continue;
        const size_t p = h.text.find(kAt);
        if (p == std::string::npos) continue;
        std::string n = h.text.substr(p + kAt.size());
        if (!n.empty() && n.back() == '.') n.pop_back();
        for (size_t l = 0; l < sc.locations.size(); ++l)
            if (sc.locations[l].name == n) visited[l] = 1;
    }
    return visited;
}

int lingerTicks(const Scenario& sc, const MindProfile& self) {
    if (!self.arrived || self.goal < 0 || self.goal >= int(sc.locations.size())) return 0;
    const std::string at = "at my goal, the " + sc.locations[self.goal].name + ".";
    int n = 0;
    for (auto it = self.history.rbegin(); it != self.history.rend(); ++it) {
        if (it->kind != EventKind::Position) continue;
        if (it->text.find(at) == std::string::npos) break;
        ++n;
    }
    return n;
}

bool isClosed(const Scenario& sc, const std::string& environment, int loc) {
    return environment.find("The " + sc.locations[loc].name + " is closed.") != std::string::npos;
}

std::string reactedKey(const Event& e) { return e.announcement ? e.state : "what happened to " + e.what; }

bool mentionedLately(const std::vector<HistoryEvent>& history, const std::string& word) {
    for (const HistoryEvent& h : history)
        if (h.kind == EventKind::Movement && h.text.find(word) != std::string::npos) return true;
    return false;
}

bool metLately(const Scenario& sc, const MindProfile& p, const std::vector<const MindProfile*>& others,
               int64_t frame) {
    const int64_t window = int64_t(std::max(1, sc.params.decisionInterval)) * 3;
    for (auto it = p.history.rbegin(); it != p.history.rend(); ++it) {
        if (it->frame < frame - window) break;
        if (it->kind != EventKind::Dialog) continue;
        bool all = true;
        for (const MindProfile* o : others)
            if (it->text.find("(agent " + std::to_string(o->id) + ")") == std::string::npos &&
                (o->name.empty() || it->text.find(o->name) == std::string::npos))
                all = false;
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

std::string describeVision(const Scenario& sc, const std::string& perception, const Event* event) {
    std::string out;
    out.reserve(160);
    if (event && event->object >= 0 && event->seen)
        out += cat({"In front of me is ", event->what, ", ", event->state, ". The scene is startling. "});
    constexpr std::string_view kPrefix = "I see: ";
    const std::string_view all = perception;
    if (all.substr(0, kPrefix.size()) != kPrefix) {
        if (all.substr(0, 13) == "I see nothing") return out + "Nothing in particular is around me.";
        return out + std::string(all.substr(0, 200));
    }
    const size_t end = all.find(". I see ");
    std::string_view list = all.substr(kPrefix.size(), end == std::string_view::npos ? std::string_view::npos
                                                                                    : end - kPrefix.size());
    if (!list.empty() && list.back() == '.') list.remove_suffix(1);
    int people = 0, friendCount = 0;
    std::string friends, things;
    int thingCount = 0;
    std::string_view lastThing;
    size_t b = 0;
    while (b < list.size()) {
        size_t e = list.find("; ", b);
        if (e == std::string_view::npos) e = list.size();
        const std::string_view item = list.substr(b, e - b);
        b = e + 2;
        if (item.substr(0, 6) == "agent ") {
            ++people;
            const size_t fp = item.find(" (friend)");
            if (fp == std::string_view::npos) continue;
            if (++friendCount > 2) continue;
            const int id = std::atoi(std::string(item.substr(6, fp - 6)).c_str());
            const AgentDef* a = agentById(sc, id);
            const std::string ids = std::to_string(id);
            friends += friendCount == 1 ? "my friend " : " and my friend ";
            if (a && !a->name.empty()) friends += cat({a->name, " (agent ", ids, ")"});
            else friends += cat({"agent ", ids});
            friends += item.substr(fp + 9);
        } else if (thingCount < 3) {
            if (thingCount > 0) things += lastThing.empty() ? "" : ", ";
            // describe() writes "the The Night Watch" for proper names.
            const bool proper = item.size() > 4 && item.substr(0, 4) == "the " &&
                                std::isupper(static_cast<unsigned char>(item[4]));
            things += proper ? item.substr(4) : item;
            lastThing = item;
            ++thingCount;
        }
    }
    const int strangers = people - friendCount;
    if (people) {
        if (strangers <= 0) out += "I see ";
        else if (people == 1) out += "One person is near me";
        else out += cat({std::to_string(people), " people are around me"});
        if (friendCount) out += cat({strangers > 0 ? ", including " : "", friends});
        out += ". ";
    }
    if (thingCount) out += cat({"I can see ", things, "."});
    if (out.empty()) return "Nothing in particular is around me.";
    while (!out.empty() && out.back() == ' ') out.pop_back();
    if (out.back() != '.') out += '.';
    return out;
}

} // namespace crowd::sim::rules

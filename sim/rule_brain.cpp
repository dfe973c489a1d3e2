#include "sim/rule_brain.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <exception>
#include <initializer_list>
#include <iterator>
#include <string>
#include <string_view>
#include <unordered_map>


namespace crowd::sim {

namespace {

// ---------------------------------------------------------------------------------------
// Hashing: every random choice is a pure function of its inputs (never of call order).

constexpr uint64_t mix64(uint64_t x) {
    x += 0x9e3779b97f4a7c15ull;
    x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
    x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
    return x ^ (x >> 31);
}

uint64_t hashOf(std::initializer_list<uint64_t> values) {
    uint64_t h = 0x243f6a8885a308d3ull;
    for (uint64_t v : values) h = mix64(h ^ v);
    return h;
}

uint64_t strHash(std::string_view s) {
    uint64_t h = 1469598103934665603ull; // FNV-1a
    for (unsigned char c : s) h = (h ^ c) * 1099511628211ull;
    return h;
}

double unitOf(uint64_t h) { return double(h >> 11) * (1.0 / 9007199254740992.0); }

/// Purpose tags: the same inputs with different purposes give independent draws.
enum Tag : uint64_t {
    TTalk = 101, TInitiator, TTell, TEventTell, TPropose, TProposer, TTargetFact, TAccept,
    TReact, TFactDraw, TLinger, TNextGoal, TLine, TBudget, TKappa, TAlpha, TListener,
};

double roll(uint64_t seed, int64_t frame, Tag tag, uint64_t a = 0, uint64_t b = 0, uint64_t c = 0) {
    return unitOf(hashOf({seed, uint64_t(frame), uint64_t(tag), a, b, c}));
}

uint64_t groupKey(const std::vector<MindProfile>& members) {
    uint64_t h = 0x51ed27ull;
    for (const MindProfile& m : members) h = mix64(h ^ uint64_t(uint32_t(m.agent)));
    return h;
}

uint64_t linesHash(const std::vector<DialogLine>& lines) {
    uint64_t h = 0x11e5ull;
    for (const DialogLine& l : lines) h = mix64(h ^ uint64_t(uint32_t(l.speaker)) ^ strHash(l.text));
    return h;
}

// ---------------------------------------------------------------------------------------
// Text helpers.

std::string lower(std::string_view s) {
    std::string out(s);
    for (char& c : out)
        if (c >= 'A' && c <= 'Z') c = char(c - 'A' + 'a'); // ASCII only: no locale calls
    return out;
}

/// Position of `needle` in `lowerHay` ignoring ASCII case of the needle, without allocating.
size_t findLowered(std::string_view lowerHay, std::string_view needle) {
    auto low = [](char c) { return c >= 'A' && c <= 'Z' ? char(c - 'A' + 'a') : c; };
    auto it = std::search(lowerHay.begin(), lowerHay.end(), needle.begin(), needle.end(),
                          [&](char h, char n) { return h == low(n); });
    return it == lowerHay.end() && !needle.empty() ? std::string_view::npos : size_t(it - lowerHay.begin());
}

/// Concatenation with one allocation.
std::string cat(std::initializer_list<std::string_view> parts) {
    size_t n = 0;
    for (std::string_view p : parts) n += p.size();
    std::string out;
    out.reserve(n);
    for (std::string_view p : parts) out += p;
    return out;
}

bool contains(const std::vector<int>& v, int x) { return std::find(v.begin(), v.end(), x) != v.end(); }

std::string trimmed(std::string_view s) {
    size_t b = 0, e = s.size();
    while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
    while (e > b && (std::isspace(static_cast<unsigned char>(s[e - 1])) || s[e - 1] == '.' || s[e - 1] == '!'))
        --e;
    return std::string(s.substr(b, e - b));
}

std::string upperFirst(std::string s) {
    if (!s.empty()) s[0] = char(std::toupper(static_cast<unsigned char>(s[0])));
    return s;
}

/// Lowercases the first letter unless the first word looks like an acronym ("NASA").
std::string lowerFirst(std::string s) {
    if (s.size() >= 2 && std::isupper(static_cast<unsigned char>(s[0])) &&
        !std::isupper(static_cast<unsigned char>(s[1])))
        s[0] = char(std::tolower(static_cast<unsigned char>(s[0])));
    return s;
}

/// The part of a one-line description after "Kayaking Club booth:", without the full stop.
std::string gist(const std::string& description) {
    const size_t colon = description.find(':');
    std::string g = colon != std::string::npos && colon < 60 ? description.substr(colon + 1) : description;
    return lowerFirst(trimmed(g));
}

std::string placeName(const Scenario& sc, int loc) {
    if (loc < 0 || loc >= int(sc.locations.size())) return "somewhere";
    std::string n = sc.locations[loc].name;
    std::replace(n.begin(), n.end(), '_', ' ');
    return n;
}

/// "the kayaking club", but "The Starry Night" for proper names.
std::string theLoc(const Scenario& sc, int loc) {
    std::string n = placeName(sc, loc);
    if (!n.empty() && std::islower(static_cast<unsigned char>(n[0]))) return "the " + n;
    return n;
}

std::string nameOf(const MindProfile& p) { return p.name.empty() ? "agent " + std::to_string(p.id) : p.name; }

const AgentDef* agentById(const Scenario& sc, int id) {
    auto it = std::lower_bound(sc.agents.begin(), sc.agents.end(), id,
                               [](const AgentDef& a, int v) { return a.id < v; });
    if (it != sc.agents.end() && it->id == id) return &*it;
    for (const AgentDef& a : sc.agents) // not sorted after all (built in code)
        if (a.id == id) return &a;
    return nullptr;
}

std::string agentName(const Scenario& sc, int index) {
    if (index < 0 || index >= int(sc.agents.size())) return "someone";
    const AgentDef& a = sc.agents[index];
    return a.name.empty() ? "agent " + std::to_string(a.id) : a.name;
}

/// Values for the {placeholders} of a template.
struct Vars {
    std::string me, a, loc, goal, desc, fact, pref, obj, state, club;
};

std::string fill(std::string_view t, const Vars& v) {
    std::string out;
    out.reserve(t.size() + 48);
    for (size_t i = 0; i < t.size(); ++i) {
        if (t[i] != '{') {
            out += t[i];
            continue;
        }
        const size_t close = t.find('}', i);
        if (close == std::string_view::npos) {
            out += t.substr(i);
            break;
        }
        const std::string_view key = t.substr(i + 1, close - i - 1);
        const bool cap = !key.empty() && std::isupper(static_cast<unsigned char>(key[0]));
        std::string val;
        const std::string k = lower(key);
        if (k == "me") val = v.me;
        else if (k == "a") val = v.a;
        else if (k == "loc") val = v.loc;
        else if (k == "goal") val = v.goal;
        else if (k == "desc") val = v.desc;
        else if (k == "fact") val = v.fact;
        else if (k == "factl") val = lowerFirst(v.fact);
        else if (k == "pref") val = v.pref;
        else if (k == "obj") val = v.obj;
        else if (k == "state") val = v.state;
        else if (k == "club") val = v.club;
        out += cap ? upperFirst(val) : val;
        i = close;
    }
    return out;
}

// ---------------------------------------------------------------------------------------
// Line templates: many per intent, picked by hash. {Key} capitalises the value.

using Templates = std::initializer_list<const char*>;

const Templates kGreetFriend = {
    "Hey {a}!", "Hey {a}! Fancy running into you here.", "{A}! Good to see you.",
    "Oh hi {a}, how's it going?", "Hi {a}! I was hoping I'd bump into you.", "{A}, there you are!",
    "Hey {a}, what a nice surprise.", "Look who it is, {a}!", "{A}! I didn't know you'd be here."};
const Templates kGreetStranger = {
    "Hi there, I'm {me}.", "Hello! I'm {me}, nice to meet you.", "Hi, I'm {me}. Busy in here today, isn't it?",
    "Hello, I don't think we've met. I'm {me}.", "Hi! {me} here.", "Excuse me, hi, I'm {me}.",
    "Hey, I'm {me}. Are you enjoying it so far?"};
const Templates kReplyFriend = {
    "Hi {a}!", "Hey {a}, good to see you too.", "Oh, hello {a}!", "Hey! How are you doing, {a}?",
    "{A}! What a coincidence.", "Hi {a}, I was just thinking about you.", "Hey you! All good, {a}?"};
const Templates kReplyStranger = {
    "Hi {a}, nice to meet you. I'm {me}.", "Hello {a}! I'm {me}.", "Nice to meet you, {a}. {Me} here.",
    "Hi! I'm {me}. Yes, it's lively today.", "Hey {a}, I'm {me}.", "Oh, hi. I'm {me}."};
const Templates kGreetGroup = {
    "Hi everyone!", "Hey all, mind if I say hi?", "Hello, hello!", "Hi, I'm {me}, by the way.",
    "Hey! Nice to see a few friendly faces."};
const Templates kGoing = {
    "I'm heading to {goal}.", "I'm making for {goal} right now.", "I'm about to check out {goal}.",
    "{Goal} is next on my list.", "I wanted to see {goal}: {desc}.", "I'm off to {goal}; I heard it's {desc}.",
    "Going to {goal}. Apparently it's {desc}.", "I'm trying to find {goal}.",
    "I'm walking over to {goal} to see what it's like.", "{Goal}, that's where I'm going. {Desc}, I hear."};
const Templates kSameGoal = {
    "Me too, I'm going to {goal}!", "Same here, {goal} is where I'm going.", "Oh, I'm heading to {goal} as well.",
    "Really? {Goal} is where I'm headed as well."};
const Templates kAtGoal = {
    "I'm just looking around {goal}.", "I've been at {goal} for a bit.", "{Goal} is really something: {desc}.",
    "I'm enjoying {goal}. {Desc}.", "I've just got to {goal}."};
const Templates kNoGoal = {
    "I'm just wandering around, no plan yet.", "No idea where to go next, honestly.",
    "I'm taking it slow, just looking around.", "I haven't decided where to go yet."};
const Templates kPref = {
    "My taste? {Pref}.", "What I like: {pref}.", "You know me: {pref}.", "It's my kind of thing: {pref}.",
    "I keep looking for what I love: {pref}.", "Honestly, {pref}. That's me."};
const Templates kLook = {
    "Have you seen {loc}? {Desc}.", "There's {loc} over there: {desc}.", "I walked past {loc}: {desc}.",
    "This place is busy today.", "There's a lot going on in here.", "Someone told me {loc} is worth a look: {desc}.",
    "Did you check out {loc} yet? {Desc}.", "I might go to {loc} later: {desc}.", "Everyone seems to be heading to {loc}."};
const Templates kWelcome = {
    "Welcome to {club}! Interested in joining?", "Hi there, welcome to {club}!",
    "Hello! Come on over, this is {club}.", "Welcome! Have you heard about {club}?",
    "Hey, thanks for stopping by {club}!", "Hi! Want to hear what {club} is about?",
    "Hello {a}, welcome to {club}!", "Welcome, welcome! This is {club}."};
const Templates kAskStaff = {
    "Yes, what's available here?", "Maybe! What do you do?", "Hi! Tell me more about it.",
    "Could be. What's it like?", "I'm curious, what's on offer?", "Just looking, but go on, what's it about?",
    "Hi! What would I do if I joined?",
    "What do members usually do?", "How often do you meet?", "Is it okay for complete beginners?"};
const Templates kDescribe = {
    "What we do here: {desc}. Good company, too.", "In short: {desc}.", "We offer {desc}. Anyone can join.",
    "It's all about {desc}.", "Here's the gist: {desc}. Drop by any time.", "{Desc}. We'd love to have you.",
    "Mostly {desc}. Come along sometime!",
    "Basically {desc}. We meet every week.", "Think {desc}. Most of us started as beginners."};
const Templates kReactDescribeAsk = {
    "Sounds good. What else is on today?", "Nice. Is there anything else going on here?",
    "Cool! What else should I not miss today?", "That sounds fun. Any tips for the rest of the day?",
    "Neat! By the way, is anything special going on today?", "Good to know. Anything else worth seeing?"};
const Templates kReactDescribe = {
    "Sounds great!", "Nice, that sounds fun.", "Interesting! I'll think about it.",
    "That sounds like my kind of thing.", "Hmm, maybe. I'll keep it in mind.", "Cool, thanks for explaining.",
    "Oh, that sounds lovely.", "I might sign up, actually."};
const Templates kTellFactStaff = {
    "By the way, {factl}", "Also, {factl}", "Did you know? {fact}", "Oh, and {factl}",
    "Here's a tip: {fact}", "Heads up: {fact}", "Don't miss it: {fact}"};
const Templates kTellFact = {
    "Did you hear? {fact}", "I just heard that {factl}", "Someone told me {factl}", "Guess what: {factl}",
    "Oh, by the way, {factl}", "Apparently {factl}"};
const Templates kReactFactKeen = {
    "Good to know, I'll visit after. Thanks!", "Oh nice, I'll check out {loc}.", "Really? I'll head to {loc} then.",
    "Thanks for the tip!", "No way, I should go there.", "Ooh, {loc}? I'm going!",
    "Free stuff at {loc}? Count me in!", "Oh, I had no idea. {Loc} it is, then.", "Thanks! I'll swing by {loc} after this."};
const Templates kReactFactCool = {
    "Interesting, maybe later.", "Huh, good to know.", "Okay, thanks.", "I'll keep that in mind.",
    "Noted, thanks."};
const Templates kPropose = {
    "Hey {a}, I'm heading to {loc}. Want to join?", "Want to come to {loc} with me?",
    "How about we go to {loc} together?", "{A}, come with me to {loc}!", "Shall we walk over to {loc} together?",
    "I'm going to {loc}. Come along, {a}?", "Let's go to {loc} together, {a}."};
const Templates kProposeFact = {
    "Let's both go and look once we're done here.", "Shall we go to {loc} together?", "{A}, let's go see it at {loc}!",
    "Want to head over to {loc} with me?"};
const Templates kProposeEvent = {
    "We could go and have a look, the two of us.", "Let's go and see what happened.", "Come on {a}, let's have a look.",
    "Want to go over there with me?"};
const Templates kProposeJoin = {
    "Would you take me along? {Goal} was my plan, but yours sounds better.",
    "Can I tag along to {loc}? I was going to {goal}, but this sounds better.",
    "Hey, mind if I come with you to {loc}?", "Room for one more? {Loc} sounds good to me.",
    "Would you mind if I joined you? {Goal} can wait."};
const Templates kWelcomeJoin = {
    "Of course, happy to have company!", "Sure, come along!", "Absolutely, join us!", "Of course! Let's go together.",
    "Great, the more the better."};
const Templates kAfterJoin = {
    "Great, let's see what else they have there.", "Perfect, lead the way!", "Thanks! Let's go.",
    "Nice, I'm glad I ran into you."};
const Templates kAccept = {
    "Sure, let's go together!", "Absolutely, lead the way.", "Sounds perfect. Let's go!", "Why not? I'm in.",
    "Great idea, let's go.", "Count me in!", "Sure, {loc} it is.", "Agreed, let's go."};
const Templates kDecline = {
    "Tempting, but someone is expecting me at {goal}.", "I'd like to, but {goal} comes first for me.",
    "Maybe later, I really want to see {goal} first.", "Not right now, sorry. {Goal} first.",
    "I'll pass for now, I have plans at {goal}."};
const Templates kDeclineNoGoal = {
    "I think I'll just look around here for a while.", "Maybe later, I want to stay here a bit.",
    "Not now, thanks. I'm fine here."};
const Templates kAfterDecline = {
    "Alright, another time then. Message me!", "No worries, see you around.", "Okay, maybe next time!",
    "Fair enough, enjoy {goal}!"};
const Templates kFarewell = {
    "See you later!", "Catch you later, {a}.", "Bye for now!", "Take care, {a}!",
    "Enjoy the rest of your visit!", "Talk soon!", "Have fun at {goal}!",
    "Enjoy {goal}!", "See you around, {a}!", "Later! Say hi to everyone at {goal}.", "Nice talking to you, {a}.", "Okay, I'll let you go. Bye!"};
const Templates kFarewellDeclined = {
    "Will do. Have fun at {goal}!", "Sure thing. Enjoy {goal}!", "Deal. See you later!", "I will! Have fun at {goal}.",
    "Definitely. Say hi to everyone at {goal}!"};
const Templates kStaffFarewell = {
    "Enjoy the rest of your visit!", "Come back any time!", "Have a great day!", "Hope to see you at {club} soon!",
    "Thanks for stopping by, {a}!", "Take a flyer on your way out!", "Enjoy your visit, and come back if you have questions.", "Nice meeting you, {a}. See you around {club}!"};
const Templates kEventTell = {
    "Was that a noise? {Obj}: {state}!", "Did you see? {Obj}: {state}.",
    "Something happened to {obj}: {state}.", "Oh no, have you heard? {Obj}, {state}.",
    "You won't believe it: {obj}, {state}."};
const Templates kAnnouncementTell = {
    "Did you hear the announcement? {State}.", "Someone just announced: {state}.",
    "There was an announcement: {state}."};
const Templates kEventApproach = {
    "Yes, I did. It's concerning.", "I hope it's not as bad as it sounds.", "That's awful, I want to see what happened.",
    "Quick, let's go and look.", "Really? I have to see that."};
const Templates kEventIgnore = {
    "I heard, but I'd rather stay here for now.", "The staff will handle it, I'm sure.",
    "Hm, nothing over there needs me right now.", "Sad, but I'll carry on with my visit."};
const Templates kEventReport = {
    "Someone should tell the staff.", "I'm going to let the staff know.", "We should report this to the staff."};
const Templates kStaffChat = {
    "Quiet moment, huh?", "Busy day so far.", "Did you bring more flyers?", "I think people like our booth.",
    "Let's grab some water later.", "Good turnout today."};

const char* pickTemplate(const Templates& list, uint64_t h) {
    return list.begin()[h % list.size()];
}

// ---------------------------------------------------------------------------------------
// Scene knowledge.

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

/// The location a staff role names ("staff at the kayaking club"), or -1.
int clubOf(const Scenario& sc, const std::string& role) { return locationNamedIn(sc, lower(role)); }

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

/// Something that happened: a changed object or an announcement.
struct Event {
    int object = -1;       ///< Scenario::objects index, -1 for an announcement.
    int location = -1;     ///< Where it happened (nearest location), or -1.
    bool announcement = false;
    bool seen = false;     ///< In the agent's current perception (not only heard of).
    std::string key;       ///< Stable identity (for the reaction draw).
    std::string what;      ///< "The Starry Night".
    std::string state;     ///< "fallen on the floor and cracked", or the announcement.
};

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

/// The most salient event an agent knows of: what it sees now, then what it saw or heard
/// lately (newest first), then a changed environment.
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

/// Where to report an event to staff: a location named or described as staff, information,
/// security or reception (best), else an entrance, else the booth of the static agent
/// nearest to the event; -1 when there is none.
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

/// Locations the agent has stood at as its goal, from its Position history.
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

/// Decision ticks the agent has already stood at its current goal (newest Position events).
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

/// True when one of the agent's recent Movement summaries names `word` (it already reacted).
/// The words every reaction summary to `e` contains, so a later tick knows it reacted.
std::string reactedKey(const Event& e) { return e.announcement ? e.state : "what happened to " + e.what; }

bool mentionedLately(const std::vector<HistoryEvent>& history, const std::string& word) {
    for (const HistoryEvent& h : history)
        if (h.kind == EventKind::Movement && h.text.find(word) != std::string::npos) return true;
    return false;
}

/// Whether `p` has talked with all of `others` in the last few decision ticks.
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

/// Words of the preferences worth matching (4+ letters, lowercase).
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

SteeringParams clampSteering(SteeringParams s) {
    auto c = [](float v, float lo, float hi) { return std::isfinite(v) ? std::clamp(v, lo, hi) : lo; };
    s.pathFollowing = c(s.pathFollowing, 0, 5);
    s.avoidance = c(s.avoidance, 0, 5);
    s.cohesion = c(s.cohesion, 0, 5);
    s.alignment = c(s.alignment, 0, 5);
    s.separation = c(s.separation, 0, 5);
    s.maxForce = c(s.maxForce, 0.1f, 20);
    s.maxSpeed = c(s.maxSpeed, 0, 3);
    return s;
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

const char* mbtiName(int mbti) { return mbti >= 0 && mbti < 16 ? kMbtiTypes[size_t(mbti)] : "XXXX"; }

/// The plan a movement answer found for its agent (filled by submitDialog).
struct PlanEntry {
    int64_t frame = 0;
    uint64_t lines = 0;
    std::shared_ptr<const GroupPlan> plan;
    std::shared_ptr<const std::vector<std::pair<int, int>>> goals; ///< (member, goal) at dialog time.
};

} // namespace

Traits traitsOf(int mbti) {
    Traits t;
    if (mbti < 0 || mbti >= 16) return t;
    const char* s = kMbtiTypes[size_t(mbti)];
    t.e = s[0] == 'E';
    t.n = s[1] == 'N';
    t.f = s[2] == 'F';
    t.j = s[3] == 'J';
    t.talk = t.e ? 0.8f : 0.35f;
    t.novelty = t.n ? 0.75f : 0.35f;
    t.warmth = t.f ? 0.75f : 0.45f;
    t.commitment = t.j ? 0.8f : 0.35f;
    return t;
}

// ---------------------------------------------------------------------------------------
// Planning a dialog group.

GroupPlan planGroup(uint64_t seed, const Scenario& sc, const DialogRequest& r) {
    GroupPlan g;
    const std::vector<MindProfile>& M = r.members;
    const int n = int(M.size());
    if (n < 2) return g;
    const uint64_t gk = groupKey(M);
    const int64_t fr = r.frame;
    std::vector<Traits> T(static_cast<size_t>(n));
    std::vector<int> club(static_cast<size_t>(n), -1);
    bool anyFriends = false, anyE = false, anyVisitor = false, anyClub = false;
    for (int i = 0; i < n; ++i) {
        T[i] = traitsOf(M[i].mbti);
        if (!M[i].mobile) club[i] = clubOf(sc, M[i].role);
        anyE |= T[i].e;
        anyVisitor |= M[i].mobile;
        anyClub |= club[i] >= 0;
        for (int k = i + 1; k < n; ++k)
            if (M[i].mobile && M[k].mobile && friendsWith(M[i], M[k])) anyFriends = true;
    }
    g.acquainted = true;
    for (int i = 0; i < n && g.acquainted; ++i) {
        std::vector<const MindProfile*> others;
        for (int k = 0; k < n; ++k)
            if (k != i) others.push_back(&M[k]);
        if (!metLately(sc, M[i], others, fr)) g.acquainted = false;
    }
    // Events a member saw or heard lately (the dialog request carries no perception).
    Event ev;
    int evMember = -1;
    float evTalk = -1;
    for (int i = 0; i < n; ++i) {
        Event e;
        if (!findEvent(sc, r.environment, nullptr, M[i].history, fr, e)) continue;
        const float score = T[i].talk + float(roll(seed, fr, TEventTell, gk, uint64_t(M[i].agent))) * 0.3f;
        if (score > evTalk) evTalk = score, evMember = i, ev = e;
    }
    const bool staffWelcome = anyClub && anyVisitor;

    double pTalk;
    if (staffWelcome) pTalk = g.acquainted ? 0.3 : 0.92;
    else if (!anyVisitor) pTalk = 0.1;
    else if (anyFriends) pTalk = g.acquainted ? 0.3 : 0.9;
    else pTalk = g.acquainted ? 0.15 : (anyE ? 0.6 : 0.2);
    if (evMember >= 0) pTalk = std::max(pTalk, 0.75); // something happened: people talk
    g.talk = roll(seed, fr, TTalk, gk) < pTalk;
    if (!g.talk) return g;

    // Who starts: the staff welcoming visitors, else the most talkative (with some chance).
    float bestStart = -1;
    for (int i = 0; i < n; ++i) {
        float s = T[i].talk + float(roll(seed, fr, TInitiator, gk, uint64_t(M[i].agent))) * 0.5f;
        if (staffWelcome && !g.acquainted && club[i] >= 0) s += 10;
        if (s > bestStart) bestStart = s, g.initiator = M[i].agent;
    }

    // Facts: a member who knows one that somebody here does not may tell it.
    auto toldNow = [&](int f) {
        for (auto& t : g.tells)
            if (t.second == f) return true;
        return false;
    };
    std::vector<int> order(static_cast<size_t>(n));
    for (int i = 0; i < n; ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
        if ((club[a] >= 0) != (club[b] >= 0)) return club[a] >= 0;
        return T[a].talk > T[b].talk;
    });
    for (int i : order) {
        for (int f : M[i].knownFacts) {
            if (g.tells.size() >= 2) break;
            if (f < 0 || f >= int(sc.facts.size()) || toldNow(f)) continue;
            bool someoneLacks = false;
            for (int k = 0; k < n; ++k)
                if (k != i && M[k].mobile && !knows(M[k], f)) someoneLacks = true;
            if (!someoneLacks) continue;
            double p = !M[i].mobile ? 0.85 : 0.2 + 0.6 * T[i].talk;
            if (g.acquainted) p *= 0.7;
            if (roll(seed, fr, TTell, gk, uint64_t(M[i].agent), uint64_t(f)) < p) g.tells.push_back({M[i].agent, f});
        }
    }
    if (evMember >= 0 && roll(seed, fr, TEventTell, gk) < 0.7 + 0.25 * T[evMember].talk) { // news travels
        g.eventTeller = M[evMember].agent;
        g.eventObject = ev.object;
        g.eventLocation = ev.location;
    }

    // A proposal to go somewhere together, mostly between friends.
    auto learned = [&](int i, int f) { return knows(M[i], f) || toldNow(f); };
    int bestP = -1, bestTarget = -1;
    float bestScore = -1, bonus = 0;
    bool friendly = false;
    for (int i = 0; i < n; ++i) {
        if (!M[i].mobile) continue;
        bool hasFriend = false, hasOther = false;
        for (int k = 0; k < n; ++k) {
            if (k == i || !M[k].mobile) continue;
            (friendsWith(M[i], M[k]) ? hasFriend : hasOther) = true;
        }
        if (!hasFriend && !hasOther) continue;
        int target = -1;
        float b = 0;
        const bool knowsEvent = g.eventTeller >= 0 || i == evMember;
        if (knowsEvent && ev.location >= 0 && M[i].goal != ev.location &&
            reactionOf(seed, M[i], ev) == EventReaction::Approach) {
            target = ev.location, b = 0.25f;
        } else {
            for (size_t f = 0; f < sc.facts.size() && target < 0; ++f) {
                const int loc = sc.facts[f].location;
                if (loc < 0 || loc >= int(sc.locations.size()) || loc == M[i].goal || sc.locations[loc].exit) continue;
                if (!learned(i, int(f))) continue;
                if (roll(seed, fr, TTargetFact, gk, uint64_t(M[i].agent), f) < 0.45 + 0.45 * T[i].novelty)
                    target = loc, b = 0.2f;
            }
            if (target < 0 && M[i].goal >= 0 && M[i].goal < int(sc.locations.size()) && !M[i].arrived)
                target = M[i].goal;
        }
        if (target < 0) continue;
        const float s = (hasFriend ? 10.0f : 0.0f) + T[i].talk + 0.5f * T[i].warmth +
                        0.4f * float(roll(seed, fr, TProposer, gk, uint64_t(M[i].agent)));
        if (s > bestScore) bestScore = s, bestP = i, bestTarget = target, bonus = b, friendly = hasFriend;
    }
    if (bestP >= 0) {
        const Traits& tp = T[bestP];
        const double p = friendly ? 0.3 + 0.3 * tp.talk + 0.15 * (tp.f ? 1 : 0) + bonus
                                  : 0.05 + 0.15 * tp.talk + 0.5 * bonus;
        if (roll(seed, fr, TPropose, gk) < p) {
            g.proposer = M[bestP].agent;
            g.target = bestTarget;
            int strangers = 0;
            for (int k = 0; k < n; ++k) {
                if (k == bestP || !M[k].mobile) continue;
                const bool fr2 = friendsWith(M[bestP], M[k]);
                if (friendly && !fr2) continue;
                if (!friendly && ++strangers > 2) continue;
                const Traits& tq = T[k];
                double a = 0.45 + (tq.f ? 0.2 : 0) + (tq.j ? -0.15 : 0.15) + (tq.e ? 0.05 : -0.1);
                if (M[k].goal == bestTarget) a += 0.35;
                else if (M[k].goal < 0 || M[k].arrived) a += 0.15;
                for (size_t f = 0; f < sc.facts.size(); ++f)
                    if (sc.facts[f].location == bestTarget && learned(k, int(f))) {
                        a += 0.15;
                        break;
                    }
                a += fr2 ? (contains(M[k].friends, M[bestP].agent) ? 0.1 : 0.05) : -0.25;
                a = std::clamp(a, 0.03, 0.95);
                if (M[k].goal == bestTarget && !M[k].arrived) a = 1; // going there anyway: of course together
                if (roll(seed, fr, TAccept, gk, uint64_t(M[bestP].agent), uint64_t(M[k].agent)) < a)
                    g.accepted.push_back(M[k].agent);
                else
                    g.declined.push_back(M[k].agent);
            }
            if (g.accepted.empty() && g.declined.empty()) g.proposer = -1, g.target = -1;
        }
    }
    // Asking to join: several members head to the same place; one going elsewhere (P or E
    // more likely) asks to come along, and those going there anyway welcome it.
    if (g.proposer < 0 && n >= 3) {
        for (int i = 0; i < n && g.proposer < 0; ++i) {
            const int goal = M[i].goal;
            if (!M[i].mobile || goal < 0 || goal >= int(sc.locations.size()) || M[i].arrived) continue;
            std::vector<int> going;
            for (int k = 0; k < n; ++k)
                if (M[k].mobile && M[k].goal == goal && !M[k].arrived) going.push_back(k);
            if (going.size() < 2) continue;
            int joiner = -1;
            float best = -1;
            for (int k = 0; k < n; ++k) {
                if (!M[k].mobile || M[k].goal == goal) continue;
                const float sj = T[k].talk + (1 - T[k].commitment) +
                                 0.3f * float(roll(seed, fr, TProposer, gk, uint64_t(M[k].agent), 1));
                if (sj > best) best = sj, joiner = k;
            }
            if (joiner < 0) break;
            const double p = 0.1 + 0.35 * (1 - T[joiner].commitment) + 0.15 * T[joiner].talk;
            if (roll(seed, fr, TPropose, gk, 1) >= p) break;
            g.proposer = M[joiner].agent;
            g.target = goal;
            g.join = true;
            for (int k : going) g.accepted.push_back(M[k].agent);
        }
    }
    return g;
}

// ---------------------------------------------------------------------------------------
// Writing the dialog.

namespace {

class DialogWriter {
public:
    DialogWriter(uint64_t seed, const Scenario& sc, const DialogRequest& r, const GroupPlan& g)
        : mSeed(seed), mSc(sc), mR(r), mG(g), mKey(groupKey(r.members)) {}

    DialogResult write() {
        DialogResult out;
        out.talk = mG.talk;
        if (!mG.talk) {
            out.reasoning = silentReasoning();
            return out;
        }
        const int n = int(mR.members.size());
        float talkSum = 0;
        for (const MindProfile& m : mR.members) talkSum += traitsOf(m.mbti).talk;
        mBudget = 4 + int(4.0f * talkSum / float(n) + 0.5f) + int(hash(TBudget, 0) % 2);
        mBudget = std::min(mBudget, 8);
        int reserve = 2 * int(mG.tells.size()) + (mG.eventTeller >= 0 ? 2 : 0) + 1;
        if (mG.proposer >= 0 && mG.join) reserve += 2;
        else if (mG.proposer >= 0) reserve += 1 + int(mG.accepted.size() + mG.declined.size()) + (mG.accepted.empty() ? 1 : 0);
        mReserve = reserve;

        const MindProfile* staff = nullptr;
        int staffClub = -1;
        std::vector<const MindProfile*> visitors;
        for (const MindProfile& m : mR.members) {
            if (!m.mobile && !staff) {
                const int c = clubOf(mSc, m.role);
                if (c >= 0) staff = &m, staffClub = c;
            }
            if (m.mobile) visitors.push_back(&m);
        }
        std::vector<bool> told(mG.tells.size(), false);

        if (staff && !visitors.empty() && !mG.acquainted) {
            // Staff welcome a visitor, describe the club and tell what they know.
            const MindProfile* v0 = visitors[0];
            for (const MindProfile* v : visitors)
                if (traitsOf(v->mbti).talk > traitsOf(v0->mbti).talk) v0 = v;
            Vars w = base(*staff);
            w.a = nameOf(*v0);
            w.club = theLoc(mSc, staffClub);
            say(*staff, kWelcome, w);
            say(*v0, kAskStaff, base(*v0));
            const std::string& desc = mSc.locations[staffClub].description;
            if (!desc.empty()) {
                w.desc = gist(desc);
                say(*staff, kDescribe, w);
            }
            bool staffTells = false;
            for (const auto& t : mG.tells)
                if (t.first == staff->agent) staffTells = true;
            say(*v0, staffTells ? kReactDescribeAsk : kReactDescribe, base(*v0));
            for (size_t k = 0; k < mG.tells.size(); ++k)
                if (mG.tells[k].first == staff->agent) {
                    tellFact(*staff, mG.tells[k].second, true, v0);
                    told[k] = true;
                }
            if (optional()) preferenceLine(visitors);
        } else if (!visitors.empty() && !mG.acquainted) {
            const MindProfile& init = member(mG.initiator);
            const MindProfile* to = nullptr;
            for (const MindProfile& m : mR.members)
                if (m.agent != init.agent && contains(init.friends, m.agent)) { to = &m; break; }
            if (!to)
                for (const MindProfile& m : mR.members)
                    if (m.agent != init.agent) { to = &m; break; }
            const bool initFriend = contains(init.friends, to->agent) || contains(to->friends, init.agent);
            Vars v = base(init);
            v.a = nameOf(*to);
            say(init, initFriend ? kGreetFriend : kGreetStranger, v);
            Vars u = base(*to);
            u.a = nameOf(init);
            say(*to, initFriend ? kReplyFriend : kReplyStranger, u);
            for (const MindProfile& m : mR.members)
                if (m.agent != init.agent && m.agent != to->agent && traitsOf(m.mbti).e && optional())
                    say(m, kGreetGroup, base(m));
            if (optional()) goalLine(init, nullptr);
            if (optional()) goalLine(*to, &init);
            if (optional()) preferenceLine(visitors);
            if (optional()) lookLine(*to);
        } else if (!visitors.empty()) {
            // They talked moments ago: no greetings, a word or two.
            const MindProfile& init = member(mG.initiator);
            if (optional()) (hash(TLine, 7) % 2 ? lookLine(init) : goalLine(init, nullptr));
        } else {
            // Staff among themselves.
            const MindProfile& a = mR.members[0];
            const MindProfile& b = mR.members[1];
            say(a, kStaffChat, base(a));
            say(b, kStaffChat, base(b));
        }

        // An event someone saw or heard.
        if (mG.eventTeller >= 0) {
            const MindProfile& t = member(mG.eventTeller);
            Event e;
            findEvent(mSc, mR.environment, nullptr, t.history, mR.frame, e);
            Vars v = base(t);
            v.obj = e.what;
            v.state = e.state;
            say(t, e.announcement ? kAnnouncementTell : kEventTell, v);
            int reactions = 0;
            for (const MindProfile& m : mR.members) {
                if (m.agent == t.agent || reactions >= 2) continue;
                ++reactions;
                const EventReaction re = m.mobile ? reactionOf(mSeed, m, e) : EventReaction::Ignore;
                say(m, re == EventReaction::Approach ? kEventApproach
                       : re == EventReaction::Report ? kEventReport : kEventIgnore, base(m));
            }
        }
        // Facts told by visitors (or staff among acquaintances).
        for (size_t k = 0; k < mG.tells.size(); ++k)
            if (!told[k]) tellFact(member(mG.tells[k].first), mG.tells[k].second, !member(mG.tells[k].first).mobile, nullptr);

        // The proposal and its answers.
        if (mG.proposer >= 0) {
            const MindProfile& p = member(mG.proposer);
            const int firstPartner = !mG.accepted.empty() ? mG.accepted[0] : mG.declined[0];
            Vars v = base(p);
            v.a = nameOf(member(firstPartner));
            v.loc = theLoc(mSc, mG.target);
            bool factTarget = false;
            for (const auto& t : mG.tells)
                if (mSc.facts[size_t(t.second)].location == mG.target) factTarget = true;
            const bool eventTarget = mG.eventTeller >= 0 && mG.eventLocation == mG.target;
            if (mG.join) {
                say(p, kProposeJoin, v);
                say(member(mG.accepted[0]), kWelcomeJoin, base(member(mG.accepted[0])));
                if (optional()) say(p, kAfterJoin, base(p));
            } else {
                say(p, eventTarget ? kProposeEvent : factTarget ? kProposeFact : kPropose, v);
            }
            for (const MindProfile& m : mR.members) {
                if (mG.join) break;
                Vars a = base(m);
                a.loc = theLoc(mSc, mG.target);
                if (contains(mG.accepted, m.agent)) say(m, kAccept, a);
                else if (contains(mG.declined, m.agent)) say(m, m.goal >= 0 ? kDecline : kDeclineNoGoal, a);
            }
            if (mG.accepted.empty()) {
                const MindProfile& d = member(mG.declined[0]);
                Vars a = base(p);
                a.goal = d.goal >= 0 ? theLoc(mSc, d.goal) : "your visit";
                say(p, kAfterDecline, a);
                Vars b = base(d);
                b.a = nameOf(p);
                b.goal = theLoc(mSc, mG.target);
                say(d, kFarewellDeclined, b);
            }
        } else if (staff && !visitors.empty()) {
            Vars v = base(*staff);
            v.club = theLoc(mSc, staffClub);
            say(*staff, kStaffFarewell, v);
        } else if (mR.members.size() >= 2 && !visitors.empty()) {
            const MindProfile& last = mOut.empty() ? mR.members[1] : member(mOut.back().speaker);
            const MindProfile* other = &mR.members[0];
            for (const MindProfile& m : mR.members)
                if (m.agent != last.agent) { other = &m; break; }
            Vars v = base(*other);
            v.a = nameOf(last);
            v.goal = last.goal >= 0 ? theLoc(mSc, last.goal) : "your walk";
            say(*other, kFarewell, v);
        }

        out.lines = std::move(mOut);
        for (const auto& t : mG.tells)
            if (!contains(out.factsShared, t.second)) out.factsShared.push_back(t.second);
        out.reasoning = reasoning();
        return out;
    }

private:
    uint64_t hash(Tag tag, uint64_t x) const {
        return hashOf({mSeed, uint64_t(mR.frame), uint64_t(tag), mKey, x, uint64_t(mOut.size())});
    }
    const MindProfile& member(int agent) const {
        for (const MindProfile& m : mR.members)
            if (m.agent == agent) return m;
        return mR.members[0];
    }
    Vars base(const MindProfile& m) const {
        Vars v;
        v.me = nameOf(m);
        const bool hasGoal = m.goal >= 0 && m.goal < int(mSc.locations.size());
        v.goal = hasGoal ? theLoc(mSc, m.goal) : "nowhere in particular";
        if (hasGoal) v.desc = gist(mSc.locations[size_t(m.goal)].description);
        if (v.desc.empty()) v.desc = "worth a look";
        v.pref = lowerFirst(trimmed(m.preferences));
        return v;
    }
    /// Room for a line that is not essential (introverts' dialogs are shorter).
    bool optional() const { return int(mOut.size()) + mReserve < mBudget; }
    void say(const MindProfile& speaker, const Templates& list, const Vars& v) {
        const uint64_t h = hash(TLine, uint64_t(uint32_t(speaker.agent)) ^ (uint64_t(list.size()) << 40) ^
                                           strHash(*list.begin()));
        Vars w = v;
        if (w.a.empty()) // address whoever spoke last
            for (auto it = mOut.rbegin(); it != mOut.rend(); ++it)
                if (it->speaker != speaker.agent) {
                    w.a = nameOf(member(it->speaker));
                    break;
                }
        const char* tmpl = pickTemplate(list, h);
        std::string text = fill(tmpl, w);
        // Never repeat a line verbatim within one dialog.
        for (const DialogLine& l : mOut)
            if (l.text == text) tmpl = pickTemplate(list, h + 1), text = fill(tmpl, w);
        if (tmpl[0] != '{' && !isGreeting(list)) text = decorate(std::move(text), w, traitsOf(speaker.mbti), mix64(h));
        mOut.push_back({speaker.agent, std::move(text)});
    }
    bool isGreeting(const Templates& list) const {
        return &list == &kGreetFriend || &list == &kGreetStranger || &list == &kReplyFriend ||
               &list == &kReplyStranger || &list == &kGreetGroup || &list == &kWelcome;
    }
    /// Spoken-language variety: an opening word now and then, and the listener's name.
    static std::string decorate(std::string text, const Vars& v, const Traits& t, uint64_t h) {
        static const char* const kWarm[] = {"Oh, ", "Well, ", "So, ", "Honestly, ", "You know, ", "Ah, "};
        static const char* const kCool[] = {"Well, ", "Right, ", "Okay, ", "Hmm, ", "Actually, ", "So, "};
        static const char* const kNoOpener[] = {"Oh", "Ooh", "Hey", "Hi", "Hello", "Ha", "Hmm", "Huh", "Well", "So",
                                                "Okay", "Yes", "No", "Really", "Sure", "Absolutely", "Agreed",
                                                "Why", "Great", "Count", "Me", "Same", "Tempting", "Thanks",
                                                "Noted", "Alright", "Fair", "Bye", "See", "Talk", "Did", "Guess",
                                                "You", "Heads", "Welcome", "Wow"};
        size_t firstEnd = 0;
        while (firstEnd < text.size() && std::isalpha(static_cast<unsigned char>(text[firstEnd]))) ++firstEnd;
        const std::string first = text.substr(0, firstEnd);
        bool opener = h % 100 < (t.e ? 35u : 20u);
        for (const char* w : kNoOpener)
            if (first == w) opener = false;
        if (opener) {
            // Keep capitals of "I" and of names ("The Starry Night", "Maya").
            const bool keepCase = first == "I" ||
                                  (!v.me.empty() && text.rfind(v.me, 0) == 0) || (!v.a.empty() && text.rfind(v.a, 0) == 0) ||
                                  (!v.obj.empty() && text.rfind(v.obj, 0) == 0) ||
                                  (!v.loc.empty() && std::isupper(static_cast<unsigned char>(v.loc[0])) && text.rfind(v.loc, 0) == 0) ||
                                  (!v.goal.empty() && std::isupper(static_cast<unsigned char>(v.goal[0])) && text.rfind(v.goal, 0) == 0);
            const char* o = t.f ? kWarm[(h >> 8) % std::size(kWarm)] : kCool[(h >> 8) % std::size(kCool)];
            text = o + (keepCase ? text : lowerFirst(text));
        }
        if (!v.a.empty() && (h >> 20) % 100 < 30 && text.find(v.a) == std::string::npos && !text.empty()) {
            // "See you later!" -> "See you later, Maya!" (at the end of the first sentence).
            size_t cut = text.find_first_of(".!?");
            if (cut == std::string::npos) cut = text.size();
            text.insert(cut, ", " + v.a);
        }
        return text;
    }
    void goalLine(const MindProfile& m, const MindProfile* after) {
        if (!m.mobile) return;
        Vars v = base(m);
        if (after && after->goal == m.goal && m.goal >= 0 && !m.arrived) say(m, kSameGoal, v);
        else if (m.goal < 0) say(m, kNoGoal, v);
        else if (m.arrived) say(m, kAtGoal, v);
        else say(m, kGoing, v);
    }
    void preferenceLine(const std::vector<const MindProfile*>& visitors) {
        for (const MindProfile* m : visitors)
            if (!m->preferences.empty()) {
                say(*m, kPref, base(*m));
                return;
            }
    }
    void lookLine(const MindProfile& m) {
        if (mSc.locations.empty()) return;
        Vars v = base(m);
        int loc = int(hash(TLine, 99) % mSc.locations.size());
        for (size_t k = 0; k < mSc.locations.size(); ++k, loc = (loc + 1) % int(mSc.locations.size()))
            if (!mSc.locations[size_t(loc)].exit && lower(mSc.locations[size_t(loc)].name).find("entrance") == std::string::npos)
                break;
        v.loc = theLoc(mSc, loc);
        v.desc = gist(mSc.locations[size_t(loc)].description);
        if (v.desc.empty()) v.desc = "worth a look";
        say(m, kLook, v);
    }
    void tellFact(const MindProfile& teller, int f, bool staffVoice, const MindProfile* listener) {
        const Fact& fact = mSc.facts[size_t(f)];
        Vars v = base(teller);
        v.fact = trimmed(fact.text) + ".";
        say(teller, staffVoice ? kTellFactStaff : kTellFact, v);
        if (!listener) {
            // The most curious member who did not know it answers.
            float best = -1;
            for (const MindProfile& m : mR.members) {
                if (m.agent == teller.agent || knows(m, f)) continue;
                const float s = traitsOf(m.mbti).novelty + float(unitOf(hash(TListener, uint64_t(m.agent)))) * 0.3f;
                if (s > best) best = s, listener = &m;
            }
        }
        if (!listener) return;
        Vars a = base(*listener);
        a.loc = fact.location >= 0 ? theLoc(mSc, fact.location) : "it";
        const Traits t = traitsOf(listener->mbti);
        say(*listener, t.n || !t.j || t.e ? kReactFactKeen : kReactFactCool, a);
    }
    std::string who(int agent) const {
        const MindProfile& m = member(agent);
        return nameOf(m) + " (" + mbtiName(m.mbti) + ")";
    }
    std::string silentReasoning() const {
        std::string s = "The group stays silent: ";
        bool anyE = false;
        for (const MindProfile& m : mR.members) anyE |= traitsOf(m.mbti).e;
        s += mG.acquainted ? "they talked moments ago and have nothing new to say."
             : anyE ? "nobody feels like starting a conversation right now."
                    : "they are introverted strangers and keep to themselves.";
        return s;
    }
    std::string reasoning() const {
        std::string s;
        for (const MindProfile& m : mR.members) {
            if (!s.empty()) s += ", ";
            s += who(m.agent);
            if (!m.mobile) s += " [" + m.role + "]";
        }
        s = "Members: " + s + ". ";
        s += mG.acquainted ? "They spoke moments ago, so there are no greetings. "
                           : who(mG.initiator) + " starts the conversation. ";
        for (const auto& t : mG.tells)
            s += who(t.first) + " shares what they know: " + trimmed(mSc.facts[size_t(t.second)].text) + ". ";
        if (mG.eventTeller >= 0) s += who(mG.eventTeller) + " brings up what just happened. ";
        if (mG.proposer >= 0 && mG.join) {
            s += who(mG.proposer) + " asks to join the others heading to " + theLoc(mSc, mG.target) +
                 ", giving up its own plan; they welcome it. ";
        } else if (mG.proposer >= 0) {
            s += who(mG.proposer) + " proposes going to " + theLoc(mSc, mG.target) + " together. ";
            for (int a : mG.accepted) {
                const Traits t = traitsOf(member(a).mbti);
                s += who(a) + " agrees" + (t.f ? ", warm toward the idea" : "") + (!t.j ? " and open to a change of plan" : "") + ". ";
            }
            for (int d : mG.declined) {
                const MindProfile& m = member(d);
                const Traits t = traitsOf(m.mbti);
                const bool other = m.goal >= 0 && m.goal != mG.target;
                s += who(d) + " declines" +
                     (t.j ? ", being committed to the current plan" + (other ? " of going to " + theLoc(mSc, m.goal) : std::string())
                          : other ? ", preferring to go to " + theLoc(mSc, m.goal) : std::string(", not in the mood")) +
                     "; they will catch up later. ";
            }
        }
        return trimmed(s) + ".";
    }

    uint64_t mSeed;
    const Scenario& mSc;
    const DialogRequest& mR;
    const GroupPlan& mG;
    uint64_t mKey;
    int mBudget = 6, mReserve = 0;
    std::vector<DialogLine> mOut;
};

// ---------------------------------------------------------------------------------------
// The movement decision.

/// A short first-person description of what the agent sees, from the perception text.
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

} // namespace

struct RuleBrain::Impl {
    std::vector<Answer> ready;
    size_t lastBatch = 0; ///< Answers handed out by the last poll: reserved for the next tick.
    std::unordered_map<int, PlanEntry> plans; ///< Keyed by agent index.
};

RuleBrain::RuleBrain(uint64_t seed) : mSeed(seed), mImpl(std::make_unique<Impl>()) {}
RuleBrain::~RuleBrain() = default;

DialogResult RuleBrain::dialog(const Scenario& sc, const DialogRequest& r) const {
    const GroupPlan g = planGroup(mSeed, sc, r);
    return DialogWriter(mSeed, sc, r, g).write();
}

void RuleBrain::submitDialog(uint64_t request, const Scenario& sc, const DialogRequest& r) {
    Answer a;
    a.request = request;
    try {
        auto plan = std::make_shared<const GroupPlan>(planGroup(mSeed, sc, r));
        a.dialog = DialogWriter(mSeed, sc, r, *plan).write();
        a.ok = true;
        {
            auto goals = std::make_shared<std::vector<std::pair<int, int>>>();
            for (const MindProfile& m : r.members) goals->push_back({m.agent, m.goal});
            const uint64_t lh = linesHash(a.dialog.lines);
            for (const MindProfile& m : r.members) mImpl->plans[m.agent] = PlanEntry{r.frame, lh, plan, goals};
        }
    } catch (const std::exception& e) {
        a.ok = false;
        a.error = std::string("rule brain: ") + e.what();
    }
    mImpl->ready.push_back(std::move(a));
}

void RuleBrain::submitMovement(uint64_t request, const Scenario& sc, const MovementRequest& r) {
    if (mImpl->ready.empty() && mImpl->ready.capacity() < mImpl->lastBatch) mImpl->ready.reserve(mImpl->lastBatch);
    Answer a;
    a.request = request;
    try {
        a.movement = movement(sc, r);
        a.ok = true;
    } catch (const std::exception& e) {
        a.ok = false;
        a.error = std::string("rule brain: ") + e.what();
    }
    mImpl->ready.push_back(std::move(a));
}

void RuleBrain::poll(std::vector<Answer>& out) {
    mImpl->lastBatch = std::max(mImpl->lastBatch, mImpl->ready.size());
    if (out.empty()) {
        out.swap(mImpl->ready); // the common case: no copying at all
        mImpl->ready.clear();
        return;
    }
    out.reserve(out.size() + mImpl->ready.size());
    for (Answer& a : mImpl->ready) out.push_back(std::move(a));
    mImpl->ready.clear();
}

MovementResult RuleBrain::movement(const Scenario& sc, const MovementRequest& r) const {
    const MindProfile& self = r.self;
    const Traits t = traitsOf(self.mbti);
    const int64_t fr = r.frame;
    const uint64_t me = uint64_t(uint32_t(self.agent));
    const int nLoc = int(sc.locations.size());
    const std::string letters = mbtiName(self.mbti);
    MovementResult out;
    out.steering = r.steering;
    out.state = self.state;
    for (int j : r.cohesion)
        if (j >= 0 && j < int(sc.agents.size()) && j != self.agent && !contains(out.cohesion, j)) out.cohesion.push_back(j);

    Event ev;
    const bool hasEvent = findEvent(sc, r.environment, &r.perception, self.history, fr, ev);
    out.vision = describeVision(sc, r.perception, hasEvent ? &ev : nullptr);
    const std::string goalName = self.goal >= 0 && self.goal < nLoc ? theLoc(sc, self.goal) : "";

    if (!self.mobile) {
        const int club = clubOf(sc, self.role);
        out.summary = club >= 0 ? "I stay at my post at " + theLoc(sc, club) + " and welcome whoever comes by."
                                : "I stay where I am; my role keeps me here.";
        out.reasoning = "As " + (self.role.empty() ? std::string("a static agent") : self.role) + " (" + letters +
                        "), I do not move; I talk to visitors who come close.";
        if (hasEvent && !mentionedLately(self.history, reactedKey(ev))) {
            out.state = "Alert after noticing " + (ev.announcement ? ev.state : ev.what + ", " + ev.state);
            out.summary += ev.announcement ? " I heard the announcement (" + ev.state + ") and stay at my post."
                                           : " I noticed " + reactedKey(ev) + " (" + ev.state + ") and keep an eye on it.";
        }
        if (out.state.empty()) out.state = "Attentive, ready to help visitors";
        return out;
    }

    // The plan of this tick's dialog, when submitDialog answered it.
    const GroupPlan* plan = nullptr;
    const std::vector<std::pair<int, int>>* memberGoals = nullptr;
    {
        // Silent groups are cached too (an empty dialog): the goals they had still tell whom
        // to stop following. An entry from another tick never matches.
        auto it = mImpl->plans.find(self.agent);
        if (it != mImpl->plans.end() && it->second.lines == linesHash(r.dialog) &&
            (r.dialog.empty() ? it->second.frame == fr
                              : std::abs(it->second.frame - fr) <= int64_t(std::max(1, sc.params.decisionInterval)))) {
            plan = it->second.plan.get();
            memberGoals = it->second.goals.get();
        }
    }

    const SteeringParams& defaults = sc.steeringDefaults;
    int newGoal = MovementResult::kKeepGoal;
    std::vector<int> together; // partners this decision walks with
    std::string summary, why, state;
    bool hurry = false, groupWalk = false;
    std::vector<char> visited;
    auto visitedNow = [&]() -> const std::vector<char>& {
        if (visited.empty()) visited = visitedLocations(sc, self.history);
        return visited;
    };
    auto friendName = [&](int agent) { return agentName(sc, agent); };
    auto isFriend = [&](int agent) { return contains(self.friends, agent); };

    // 1. A proposal in this tick's dialog.
    if (plan && plan->proposer >= 0) {
        const bool proposer = plan->proposer == self.agent;
        const bool accepted = contains(plan->accepted, self.agent);
        const bool declined = contains(plan->declined, self.agent);
        if (proposer && !plan->accepted.empty()) {
            together = plan->accepted;
        } else if (accepted) {
            together.push_back(plan->proposer);
            for (int a : plan->accepted)
                if (a != self.agent) together.push_back(a);
        }
        if (!together.empty()) {
            if (plan->target != self.goal) newGoal = plan->target;
            groupWalk = true;
            std::string names;
            for (size_t k = 0; k < together.size(); ++k)
                names += (k == 0 ? "" : k + 1 == together.size() ? " and " : ", ") + friendName(together[k]);
            const std::string target = theLoc(sc, plan->target);
            summary = proposer && plan->join ? "I asked " + names + " if I could join them on their way to " + target +
                                                   "; they welcomed me, so we walk there together."
                      : proposer ? "I suggested going to " + target + " together and " + names +
                                     " agreed, so we walk there side by side."
                               : "I agreed to go to " + target + " with " + names + "; we walk there together.";
            if (plan->eventLocation == plan->target && hasEvent) summary += " We want to see " + ev.what + ".";
            state = "Happy to walk to " + target + " with " + names;
            why = "As an " + letters + ", " +
                  (proposer ? std::string(t.e ? "I like to take the lead and share plans with friends. "
                                              : "I rarely propose things, but this felt worth sharing. ")
                            : std::string(t.f ? "I am warm toward my friends' ideas" : "The suggestion made sense") +
                                  (t.j ? ", even though I usually stick to my plans. " : " and I am open to a change of plan. ")) +
                  "Walking together means keeping close (cohesion) and matching pace (alignment) with " + names + ".";
        } else if (proposer || declined) {
            const int other = proposer ? (plan->declined.empty() ? -1 : plan->declined[0]) : plan->proposer;
            for (int d : plan->declined) out.cohesion.erase(std::remove(out.cohesion.begin(), out.cohesion.end(), d), out.cohesion.end());
            out.cohesion.erase(std::remove(out.cohesion.begin(), out.cohesion.end(), plan->proposer), out.cohesion.end());
            summary = proposer ? "I asked " + friendName(other) + " to come to " + theLoc(sc, plan->target) +
                                     " with me, but they have other plans; I go on alone."
                               : "I turned down " + friendName(other) + "'s suggestion to go to " +
                                     theLoc(sc, plan->target) + "; I keep my own plan" +
                                     (goalName.empty() ? "." : " and head to " + goalName + ".");
            state = proposer ? "A little disappointed, but fine going alone" : "Glad to have seen " + friendName(other) + "; sticking to my plan";
            why = "As an " + letters + ", " +
                  std::string(t.j ? "I am committed to my current goal" : "I did not feel like changing plans right now") +
                  (t.e ? "" : " and prefer my own pace") + ". We agreed to catch up later, so we do not walk together.";
        }
    }

    // 2. An event I saw or heard and have not reacted to yet.
    if (summary.empty() && hasEvent && !mentionedLately(self.history, reactedKey(ev))) {
        const EventReaction re = reactionOf(mSeed, self, ev);
        const std::string happened = ev.announcement ? "the announcement (" + ev.state + ")"
                                                     : reactedKey(ev) + " (" + ev.state + ")";
        int friendNear = -1;
        for (int j : r.visibleAgents)
            if (isFriend(j)) {
                friendNear = j;
                break;
            }
        if (re == EventReaction::Report && reportLocation(sc, ev) >= 0) {
            const int loc = reportLocation(sc, ev);
            if (loc != self.goal) newGoal = loc;
            hurry = true;
            state = "Alarmed by " + (ev.announcement ? std::string("the announcement") : reactedKey(ev));
            summary = "I saw " + happened + "; I'm going to " + theLoc(sc, loc) + " to report it to the staff.";
            why = "As an " + letters + ", I take charge when something goes wrong. Standing here helps nobody, so I go to " +
                  theLoc(sc, loc) + " and tell the people in charge about " + ev.what + ", at a quicker pace.";
            if (friendNear >= 0) why += " I'll tell my friend " + friendName(friendNear) + " about it later.";
        } else if (re == EventReaction::Approach && ev.location >= 0 && !visitedNow()[size_t(ev.location)]) {
            if (ev.location != self.goal) newGoal = ev.location;
            hurry = !ev.announcement;
            state = ev.announcement ? "Curious about the announcement" : "Concerned and curious about " + ev.what;
            summary = ev.announcement ? "I heard " + happened + " and I'm going to " + theLoc(sc, ev.location) + "."
                                      : "I learned " + happened + "; I'm hurrying over to see it.";
            why = "As an " + letters + ", " +
                  std::string(t.n ? "I am drawn to unexpected events" : "I want to see for myself") +
                  (t.f ? " and I care about what happened" : "") + ". So I change my destination to " +
                  theLoc(sc, ev.location) + (hurry ? " and walk a bit faster." : ".");
        } else {
            state = ev.announcement ? "Unbothered, keeping to my plan"
                    : t.n || t.f    ? "A little shaken by " + reactedKey(ev) + ", but calm"
                                    : "Calm; focused on my visit";
            summary = "I know " + happened + ", but it does not need me" +
                      (goalName.empty() ? "." : "; I stay with my plan for " + goalName + ".");
            why = "As an " + letters + ", " + std::string(t.j ? "I keep my plans" : "I don't like chasing commotion") +
                  (ev.announcement ? ". It does not concern me much"
                                   : ". Nothing around me looks dangerous, and people closer to it can deal with it") +
                  (friendNear >= 0 ? ", and my friend " + friendName(friendNear) + " is nearby" : std::string()) +
                  ", so I keep my current destination.";
        }
    }

    // 3. A fact with a place draws me there (gathering by word of mouth).
    if (summary.empty()) {
        for (int f : self.knownFacts) {
            if (f < 0 || f >= int(sc.facts.size())) continue;
            const int loc = sc.facts[size_t(f)].location;
            if (loc < 0 || loc >= nLoc || loc == self.goal || sc.locations[size_t(loc)].exit || isClosed(sc, r.environment, loc))
                continue;
            if (visitedNow()[size_t(loc)]) continue;
            double p = 0.12 + 0.3 * t.novelty + 0.3 * (1 - t.commitment);
            if (self.arrived) p += 0.25;
            if (self.goal < 0) p += 0.3;
            if (!out.cohesion.empty()) p *= 0.5; // walking with friends: less eager to split off
            if (roll(mSeed, fr, TFactDraw, me, uint64_t(f)) >= p) continue;
            newGoal = loc;
            const std::string fact = trimmed(sc.facts[size_t(f)].text);
            state = "Excited about the news: " + lowerFirst(fact);
            summary = "I heard that " + lowerFirst(fact) + ", so I'm heading to " + theLoc(sc, loc) + ".";
            why = "As an " + letters + ", " +
                  std::string(t.n ? "new things catch my interest" : "I don't usually chase rumours, but this sounds worth it") +
                  (t.j ? "" : ", and I'm happy to change plans") +
                  (self.arrived ? ". I've already seen " + goalName + ", so now is a good time." : ".");
            break;
        }
    }

    // 4. Idle: arrived and lingered long enough (or no goal at all): somewhere new.
    if (summary.empty() && nLoc > 0 && (self.goal < 0 || self.arrived)) {
        const int lingered = lingerTicks(sc, self);
        const int patience = 2 + (t.j ? 2 : 0) + (t.e ? 0 : 1) + int(hashOf({mSeed, uint64_t(TLinger), me, uint64_t(self.goal + 1)}) % 3);
        if (self.goal < 0 || lingered >= patience) {
            const std::vector<std::string> words = preferenceWords(self.preferences);
            const std::vector<char>& seen = visitedNow();
            int best = -1;
            double bestScore = -1e9;
            for (int l = 0; l < nLoc; ++l) {
                if (l == self.goal || sc.locations[size_t(l)].exit || isClosed(sc, r.environment, l)) continue;
                double s = roll(mSeed, fr, TNextGoal, me, uint64_t(l)) + 1.5 * preferenceScore(sc, words, l);
                if (seen[size_t(l)]) s -= 2;
                if (s > bestScore) bestScore = s, best = l;
            }
            if (best >= 0) {
                newGoal = best;
                const int score = preferenceScore(sc, words, best);
                state = "Curious about " + theLoc(sc, best);
                summary = (self.goal >= 0 ? "I have arrived at " + goalName + " and spent some time there; next I'll visit "
                                          : "I had no destination, so I'll visit ") +
                          theLoc(sc, best) + ".";
                why = "As an " + letters + ", " +
                      std::string(t.j ? "I finish one thing before starting the next" : "I like to keep exploring") +
                      ". " + (score > 0 ? theLoc(sc, best) + " matches what I like (" + trimmed(self.preferences) + ")."
                                        : "I have not been to " + theLoc(sc, best) + " yet.");
            }
        } else if (self.arrived) {
            summary = "I have arrived at " + goalName + " and take my time here.";
            why = "As an " + letters + ", " +
                  std::string(t.j ? "I like to take things in properly before moving on." : "I'm enjoying the moment here.");
            if (state.empty() && self.state.empty()) state = "Content, taking in " + goalName;
        }
    }

    // Cohesion: keep only companions who share my goal.
    const int goalAfter = newGoal == MovementResult::kKeepGoal ? self.goal : newGoal;
    if (groupWalk) {
        out.cohesion = together;
    } else if (newGoal != MovementResult::kKeepGoal) {
        out.cohesion.clear(); // I leave on my own: the group parts
    } else {
        std::vector<int> kept;
        for (int j : out.cohesion) {
            bool keep = true;
            if (memberGoals)
                for (const auto& mg : *memberGoals)
                    if (mg.first == j && mg.second != goalAfter) keep = false;
            if (self.arrived && !contains(r.visibleAgents, j)) keep = false; // they walked on
            if (keep) kept.push_back(j);
        }
        out.cohesion = std::move(kept);
    }
    if (newGoal != MovementResult::kKeepGoal && newGoal != self.goal) out.goal = newGoal;

    // Steering.
    SteeringParams& s = out.steering;
    if (groupWalk) {
        s.cohesion = 0.8f + 0.2f * float(roll(mSeed, fr, TKappa, me));
        s.alignment = 0.5f + 0.3f * float(roll(mSeed, fr, TAlpha, me));
        s.maxSpeed = std::min(std::max(defaults.maxSpeed, 0.8f), 1.5f); // one common pace for the group
    } else if (out.cohesion.empty()) {
        s.cohesion = defaults.cohesion;
        s.alignment = defaults.alignment;
        if (!r.cohesion.empty()) s.maxSpeed = std::max(s.maxSpeed, defaults.maxSpeed); // own pace again
    }
    if (hurry) s.maxSpeed = std::min(3.0f, std::max(s.maxSpeed, defaults.maxSpeed) + 0.3f);
    else if (self.arrived && out.goal == MovementResult::kKeepGoal && s.maxSpeed > defaults.maxSpeed)
        s.maxSpeed = defaults.maxSpeed; // the hurry is over
    s = clampSteering(s);

    if (summary.empty()) {
        summary = goalName.empty() ? "I keep looking around for now."
                                   : "I keep walking to " + goalName + (out.cohesion.empty() ? "." : " with my companions.");
        why = "As an " + letters + ", " +
              std::string(t.j ? "I stick to my plan" : "nothing new calls for a change") +
              (goalName.empty() ? "." : "; " + goalName + " is still where I want to go.");
        for (int j : r.visibleAgents)
            if (isFriend(j)) {
                why += " My friend " + friendName(j) + " is nearby.";
                break;
            }
    }
    if (!self.knownFacts.empty() && why.find("heard") == std::string::npos && self.knownFacts[0] >= 0 &&
        self.knownFacts[0] < int(sc.facts.size()))
        why += " I know that " + lowerFirst(trimmed(sc.facts[size_t(self.knownFacts[0])].text)) + ".";
    out.summary = summary;
    out.reasoning = why;
    if (!state.empty()) out.state = state;
    if (out.state.empty()) out.state = t.e ? "Upbeat and sociable" : "Relaxed, taking my time";
    return out;
}

} // namespace crowd::sim

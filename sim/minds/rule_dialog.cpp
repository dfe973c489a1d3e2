#include <algorithm>
#include <cctype>

#include "sim/minds/rule_brain_internal.h"

namespace crowd::sim::rules {

namespace {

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
const Templates kSurroundingsTell = {
    "Have you noticed? Something has changed around here.", "Does it feel different in here to you?",
    "Something's going on. Look around."};
const Templates kOpenedTell = {
    "Did you see? {Loc} is open now.", "{Loc} just opened.", "Apparently {loc} is open now."};
const Templates kClosedTell = {
    "Heads up, {loc} is closed now.", "{Loc} has closed, did you know?", "Too bad, {loc} is closed."};
const Templates kEventLeave = {
    "I think I'll head out.", "I'd rather leave, to be honest.", "That's my cue to go."};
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
            if (m.staff && !staff) {
                const int c = postOf(mSc, m);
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
            findEvent(mSc, nullptr, t.history, mR.frame, e);
            Vars v = base(t);
            v.obj = e.what;
            v.state = e.state;
            v.loc = e.location >= 0 ? theLoc(mSc, e.location) : "";
            say(t, e.kind == Happening::ObjectChanged    ? kEventTell
                   : e.kind == Happening::Announcement   ? kAnnouncementTell
                   : e.kind == Happening::Environment    ? kSurroundingsTell
                   : e.kind == Happening::LocationOpened ? kOpenedTell
                                                         : kClosedTell,
                v);
            mOut.back().topic = toldTopic(e);
            int reactions = 0;
            for (const MindProfile& m : mR.members) {
                if (m.agent == t.agent || reactions >= 2) continue;
                ++reactions;
                const EventReaction re = m.mobile ? reactionOf(mSeed, m, e) : EventReaction::Ignore;
                say(m, re == EventReaction::Approach ? kEventApproach
                       : re == EventReaction::Report ? kEventReport
                       : re == EventReaction::Leave  ? kEventLeave : kEventIgnore, base(m));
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
        if (tmpl[0] != '{' && !isGreeting(list)) text = decorate(std::move(text), w, traitsOf(speaker.mbti), splitmix64(h));
        mOut.emplace_back(speaker.agent, std::move(text));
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
            if (!mSc.locations[size_t(loc)].exit && !mSc.locations[size_t(loc)].help)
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

} // namespace

DialogResult writeDialog(uint64_t seed, const Scenario& sc, const DialogRequest& r, const GroupPlan& plan) {
    return DialogWriter(seed, sc, r, plan).write();
}

} // namespace crowd::sim::rules

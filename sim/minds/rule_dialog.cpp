#include <algorithm>
#include <cctype>

#include "sim/minds/rule_brain_internal.h"

namespace crowd::sim::rules {

namespace {

class DialogWriter {
public:
    DialogWriter(uint64_t seed, const RulePhrases& words, const Scenario& sc, const DialogRequest& r, const GroupPlan& g)
        : mSeed(seed), mW(words), mSc(sc), mR(r), mG(g), mKey(groupKey(r.members)) {}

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
        int staffPost = -1;
        std::vector<const MindProfile*> visitors;
        for (const MindProfile& m : mR.members) {
            if (m.staff && !staff) {
                const int c = postOf(mSc, m);
                if (c >= 0) staff = &m, staffPost = c;
            }
            if (m.mobile) visitors.push_back(&m);
        }
        std::vector<bool> told(mG.tells.size(), false);

        if (staff && !visitors.empty() && !mG.acquainted) {
            // Staff welcome a visitor, describe their place and tell what they know.
            const MindProfile* v0 = visitors[0];
            for (const MindProfile* v : visitors)
                if (traitsOf(v->mbti).talk > traitsOf(v0->mbti).talk) v0 = v;
            Vars w = base(*staff);
            w.a = nameOf(mW, *v0);
            w.post = theLoc(mW, mSc, staffPost);
            say(*staff, Phrase::welcome, w);
            say(*v0, Phrase::ask_staff, base(*v0));
            const std::string& desc = mSc.locations[staffPost].description;
            if (!desc.empty()) {
                w.desc = gist(desc);
                say(*staff, Phrase::describe, w);
            }
            bool staffTells = false;
            for (const auto& t : mG.tells)
                if (t.first == staff->agent) staffTells = true;
            say(*v0, staffTells ? Phrase::react_describe_ask : Phrase::react_describe, base(*v0));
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
            v.a = nameOf(mW, *to);
            say(init, initFriend ? Phrase::greet_friend : Phrase::greet_stranger, v);
            Vars u = base(*to);
            u.a = nameOf(mW, init);
            say(*to, initFriend ? Phrase::reply_friend : Phrase::reply_stranger, u);
            for (const MindProfile& m : mR.members)
                if (m.agent != init.agent && m.agent != to->agent && traitsOf(m.mbti).e && optional())
                    say(m, Phrase::greet_group, base(m));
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
            say(a, Phrase::staff_chat, base(a));
            say(b, Phrase::staff_chat, base(b));
        }

        // An event someone saw or heard.
        if (mG.eventTeller >= 0) {
            const MindProfile& t = member(mG.eventTeller);
            Event e;
            findEvent(mSc, nullptr, t.history, mR.frame, e);
            Vars v = base(t);
            v.obj = e.what;
            v.state = e.state;
            v.loc = e.location >= 0 ? theLoc(mW, mSc, e.location) : std::string();
            say(t, e.kind == Happening::ObjectChanged    ? Phrase::tell_object
                   : e.kind == Happening::Announcement   ? Phrase::tell_announcement
                   : e.kind == Happening::Environment    ? Phrase::tell_surroundings
                   : e.kind == Happening::LocationOpened ? Phrase::tell_opened
                                                         : Phrase::tell_closed,
                v);
            mOut.back().topic = toldTopic(e);
            int reactions = 0;
            for (const MindProfile& m : mR.members) {
                if (m.agent == t.agent || reactions >= 2) continue;
                ++reactions;
                const EventReaction re = m.mobile ? reactionOf(mSeed, m, e) : EventReaction::Ignore;
                say(m, re == EventReaction::Approach ? Phrase::event_approach
                       : re == EventReaction::Report ? Phrase::event_report
                       : re == EventReaction::Leave  ? Phrase::event_leave : Phrase::event_ignore, base(m));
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
            v.a = nameOf(mW, member(firstPartner));
            v.loc = theLoc(mW, mSc, mG.target);
            bool factTarget = false;
            for (const auto& t : mG.tells)
                if (mSc.facts[size_t(t.second)].location == mG.target) factTarget = true;
            const bool eventTarget = mG.eventTeller >= 0 && mG.eventLocation == mG.target;
            if (mG.join) {
                say(p, Phrase::propose_join, v);
                say(member(mG.accepted[0]), Phrase::welcome_join, base(member(mG.accepted[0])));
                if (optional()) say(p, Phrase::after_join, base(p));
            } else {
                say(p, eventTarget ? Phrase::propose_event : factTarget ? Phrase::propose_fact : Phrase::propose, v);
            }
            for (const MindProfile& m : mR.members) {
                if (mG.join) break;
                Vars a = base(m);
                a.loc = theLoc(mW, mSc, mG.target);
                if (contains(mG.accepted, m.agent)) say(m, Phrase::accept, a);
                else if (contains(mG.declined, m.agent)) say(m, m.goal >= 0 ? Phrase::decline : Phrase::decline_no_goal, a);
            }
            if (mG.accepted.empty()) {
                const MindProfile& d = member(mG.declined[0]);
                Vars a = base(p);
                a.goal = d.goal >= 0 ? theLoc(mW, mSc, d.goal) : mW.pick(Phrase::their_plan_none, 0);
                say(p, Phrase::after_decline, a);
                Vars b = base(d);
                b.a = nameOf(mW, p);
                b.goal = theLoc(mW, mSc, mG.target);
                say(d, Phrase::farewell_declined, b);
            }
        } else if (staff && !visitors.empty()) {
            Vars v = base(*staff);
            v.post = theLoc(mW, mSc, staffPost);
            say(*staff, Phrase::staff_farewell, v);
        } else if (mR.members.size() >= 2 && !visitors.empty()) {
            const MindProfile& last = mOut.empty() ? mR.members[1] : member(mOut.back().speaker);
            const MindProfile* other = &mR.members[0];
            for (const MindProfile& m : mR.members)
                if (m.agent != last.agent) { other = &m; break; }
            Vars v = base(*other);
            v.a = nameOf(mW, last);
            v.goal = last.goal >= 0 ? theLoc(mW, mSc, last.goal) : mW.pick(Phrase::their_walk_none, 0);
            say(*other, Phrase::farewell, v);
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
        v.me = nameOf(mW, m);
        const bool hasGoal = m.goal >= 0 && m.goal < int(mSc.locations.size());
        v.goal = hasGoal ? theLoc(mW, mSc, m.goal) : mW.pick(Phrase::goal_none, 0);
        if (hasGoal) v.desc = gist(mSc.locations[size_t(m.goal)].description);
        if (v.desc.empty()) v.desc = mW.pick(Phrase::description_none, 0);
        v.pref = lowerFirst(trimmed(m.preferences));
        return v;
    }
    /// Room for a line that is not essential (introverts' dialogs are shorter).
    bool optional() const { return int(mOut.size()) + mReserve < mBudget; }
    void say(const MindProfile& speaker, Phrase list, const Vars& v) {
        // The variant is drawn from the moment and the phrase's key, never from its words, so
        // a reworded table picks the same variants.
        const uint64_t h = hash(TLine, uint64_t(uint32_t(speaker.agent)) ^ (uint64_t(list) << 40));
        Vars w = v;
        if (w.a.empty()) // address whoever spoke last
            for (auto it = mOut.rbegin(); it != mOut.rend(); ++it)
                if (it->speaker != speaker.agent) {
                    w.a = nameOf(mW, member(it->speaker));
                    break;
                }
        const std::string* tmpl = &mW.pick(list, h);
        std::string text = fill(*tmpl, w);
        // Never repeat a line verbatim within one dialog.
        for (const DialogLine& l : mOut)
            if (l.text == text) tmpl = &mW.pick(list, h + 1), text = fill(*tmpl, w);
        if ((tmpl->empty() || (*tmpl)[0] != '{') && !isGreeting(list))
            text = decorate(std::move(text), w, traitsOf(speaker.mbti), splitmix64(h));
        mOut.emplace_back(speaker.agent, std::move(text));
    }
    static bool isGreeting(Phrase list) {
        return list == Phrase::greet_friend || list == Phrase::greet_stranger || list == Phrase::reply_friend ||
               list == Phrase::reply_stranger || list == Phrase::greet_group || list == Phrase::welcome;
    }
    /// Spoken-language variety: an opening word now and then, and the listener's name.
    std::string decorate(std::string text, const Vars& v, const Traits& t, uint64_t h) const {
        size_t firstEnd = 0;
        while (firstEnd < text.size() && std::isalpha(static_cast<unsigned char>(text[firstEnd]))) ++firstEnd;
        const std::string first = text.substr(0, firstEnd);
        bool opener = h % 100 < (t.e ? 35u : 20u);
        for (const std::string& w : mW[Phrase::no_opener_words])
            if (first == w) opener = false;
        if (opener) {
            // Keep capitals of "I" and of names ("The Starry Night", "Maya").
            const bool keepCase = first == "I" ||
                                  (!v.me.empty() && text.rfind(v.me, 0) == 0) || (!v.a.empty() && text.rfind(v.a, 0) == 0) ||
                                  (!v.obj.empty() && text.rfind(v.obj, 0) == 0) ||
                                  (!v.loc.empty() && std::isupper(static_cast<unsigned char>(v.loc[0])) && text.rfind(v.loc, 0) == 0) ||
                                  (!v.goal.empty() && std::isupper(static_cast<unsigned char>(v.goal[0])) && text.rfind(v.goal, 0) == 0);
            const std::string& o = mW.pick(t.f ? Phrase::opener_warm : Phrase::opener_cool, h >> 8);
            text = o + (keepCase ? text : lowerFirst(text));
        }
        if (!v.a.empty() && (h >> 20) % 100 < 30 && text.find(v.a) == std::string::npos && !text.empty()) {
            // "See you later!" -> "See you later, Maya!" (at the end of the first sentence).
            size_t cut = text.find_first_of(".!?");
            if (cut == std::string::npos) cut = text.size();
            text.insert(cut, rules::say(mW, Phrase::address_suffix, v));
        }
        return text;
    }
    void goalLine(const MindProfile& m, const MindProfile* after) {
        if (!m.mobile) return;
        Vars v = base(m);
        if (after && after->goal == m.goal && m.goal >= 0 && !m.arrived) say(m, Phrase::same_goal, v);
        else if (m.goal < 0) say(m, Phrase::no_goal, v);
        else if (m.arrived) say(m, Phrase::at_goal, v);
        else say(m, Phrase::going, v);
    }
    void preferenceLine(const std::vector<const MindProfile*>& visitors) {
        for (const MindProfile* m : visitors)
            if (!m->preferences.empty()) {
                say(*m, Phrase::preference, base(*m));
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
        v.loc = theLoc(mW, mSc, loc);
        v.desc = gist(mSc.locations[size_t(loc)].description);
        if (v.desc.empty()) v.desc = mW.pick(Phrase::description_none, 0);
        say(m, Phrase::look, v);
    }
    void tellFact(const MindProfile& teller, int f, bool staffVoice, const MindProfile* listener) {
        const Fact& fact = mSc.facts[size_t(f)];
        Vars v = base(teller);
        v.fact = trimmed(fact.text) + ".";
        say(teller, staffVoice ? Phrase::tell_fact_staff : Phrase::tell_fact, v);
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
        a.loc = fact.location >= 0 ? theLoc(mW, mSc, fact.location) : mW.pick(Phrase::fact_place_none, 0);
        const Traits t = traitsOf(listener->mbti);
        say(*listener, t.n || !t.j || t.e ? Phrase::react_fact_keen : Phrase::react_fact_cool, a);
    }
    std::string who(int agent) const {
        const MindProfile& m = member(agent);
        Vars v;
        v.name = nameOf(mW, m);
        v.type = mbtiName(m.mbti);
        return rules::say(mW, Phrase::reason_member, v);
    }
    std::string silentReasoning() const {
        bool anyE = false;
        for (const MindProfile& m : mR.members) anyE |= traitsOf(m.mbti).e;
        return mW.pick(mG.acquainted ? Phrase::silent_acquainted : anyE ? Phrase::silent_no_starter : Phrase::silent_introverts, 0);
    }
    std::string reasoning() const {
        std::vector<std::string> members;
        for (const MindProfile& m : mR.members) {
            Vars v;
            v.name = nameOf(mW, m);
            v.type = mbtiName(m.mbti);
            v.role = m.role;
            members.push_back(rules::say(mW, m.mobile ? Phrase::reason_member : Phrase::reason_member_role, v));
        }
        Vars v;
        std::string all;
        for (size_t k = 0; k < members.size(); ++k) all.append(k ? mW.pick(Phrase::list_separator, 0) : "").append(members[k]);
        v.names = all;
        std::string s = rules::say(mW, Phrase::reason_members, v);
        v.who = mG.initiator >= 0 ? who(mG.initiator) : std::string();
        s += rules::say(mW, mG.acquainted ? Phrase::reason_no_greetings : Phrase::reason_starts, v);
        for (const auto& t : mG.tells) {
            v.who = who(t.first);
            v.fact = trimmed(mSc.facts[size_t(t.second)].text);
            s += rules::say(mW, Phrase::reason_shares, v);
        }
        if (mG.eventTeller >= 0) {
            v.who = who(mG.eventTeller);
            s += rules::say(mW, Phrase::reason_event, v);
        }
        if (mG.proposer >= 0) {
            v.who = who(mG.proposer);
            v.target = theLoc(mW, mSc, mG.target);
            s += rules::say(mW, mG.join ? Phrase::reason_join : Phrase::reason_proposes, v);
        }
        if (mG.proposer >= 0 && !mG.join) {
            for (int a : mG.accepted) {
                const Traits t = traitsOf(member(a).mbti);
                v.who = who(a);
                s += rules::say(mW, Phrase::reason_agrees, v);
                if (t.f) s += mW.pick(Phrase::reason_agrees_warm, 0);
                if (!t.j) s += mW.pick(Phrase::reason_agrees_open, 0);
                s += mW.pick(Phrase::sentence_end, 0);
            }
            for (int d : mG.declined) {
                const MindProfile& m = member(d);
                const Traits t = traitsOf(m.mbti);
                const bool other = m.goal >= 0 && m.goal != mG.target;
                v.who = who(d);
                v.goal = other ? theLoc(mW, mSc, m.goal) : std::string();
                s += rules::say(mW, Phrase::reason_declines, v);
                s += rules::say(mW, t.j ? (other ? Phrase::reason_declines_committed_to : Phrase::reason_declines_committed)
                                 : other ? Phrase::reason_declines_prefers : Phrase::reason_declines_mood, v);
                s += mW.pick(Phrase::reason_declines_end, 0);
            }
        }
        return trimmed(s) + mW.pick(Phrase::reason_final, 0);
    }

    uint64_t mSeed;
    const RulePhrases& mW;
    const Scenario& mSc;
    const DialogRequest& mR;
    const GroupPlan& mG;
    uint64_t mKey;
    int mBudget = 6, mReserve = 0;
    std::vector<DialogLine> mOut;
};

} // namespace

DialogResult writeDialog(uint64_t seed, const RulePhrases& words, const Scenario& sc, const DialogRequest& r,
                         const GroupPlan& plan) {
    return DialogWriter(seed, words, sc, r, plan).write();
}

} // namespace crowd::sim::rules

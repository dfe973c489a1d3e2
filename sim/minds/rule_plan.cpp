#include <algorithm>

#include "sim/minds/rule_brain_internal.h"

namespace crowd::sim {

using namespace rules;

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
    std::vector<int> post(static_cast<size_t>(n), -1);
    bool anyFriends = false, anyE = false, anyVisitor = false, anyPost = false;
    for (int i = 0; i < n; ++i) {
        T[i] = traitsOf(M[i].mbti);
        if (M[i].staff) post[i] = postOf(sc, M[i]);
        anyE |= T[i].e;
        anyVisitor |= M[i].mobile;
        anyPost |= post[i] >= 0;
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
        if (!findEvent(sc, nullptr, M[i].history, fr, e)) continue;
        const float score = T[i].talk + float(roll(seed, fr, TEventTell, gk, uint64_t(M[i].agent))) * 0.3f;
        if (score > evTalk) evTalk = score, evMember = i, ev = e;
    }
    const bool staffWelcome = anyPost && anyVisitor;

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
        if (staffWelcome && !g.acquainted && post[i] >= 0) s += 10;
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
        if ((post[a] >= 0) != (post[b] >= 0)) return post[a] >= 0;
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

} // namespace crowd::sim

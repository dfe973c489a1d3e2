#include "sim/minds/rule_brain.h"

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

#include "sim/minds/rule_brain_internal.h"


namespace crowd::sim {

using namespace rules;

namespace {

/// The plan a movement answer found for its agent (filled by submitDialog).
struct PlanEntry {
    int64_t frame = 0;
    uint64_t lines = 0;
    std::shared_ptr<const GroupPlan> plan;
    std::shared_ptr<const std::vector<std::pair<int, int>>> goals; ///< (member, goal) at dialog time.
};

/// How a summary names what happened.
std::string happenedOf(const Scenario& sc, const Event& e) {
    switch (e.kind) {
    case Happening::ObjectChanged: return "what happened to " + e.what + " (" + e.state + ")";
    case Happening::Announcement: return "the announcement (" + e.state + ")";
    case Happening::Environment: return "that my surroundings changed";
    case Happening::LocationOpened: return "that " + theLoc(sc, e.location) + " opened";
    case Happening::LocationClosed: return "that " + theLoc(sc, e.location) + " closed";
    }
    return {};
}

/// Where the agent stood at its latest Position entry, else where the scenario put it.
Vec2 whereNow(const Scenario& sc, const MindProfile& self) {
    for (auto it = self.history.rbegin(); it != self.history.rend(); ++it)
        if (it->source == MemorySource::Place) return it->position;
    return self.agent >= 0 && self.agent < int(sc.agents.size()) ? sc.agents[size_t(self.agent)].position : Vec2{};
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
    return writeDialog(mSeed, sc, r, g);
}

void RuleBrain::submitDialog(uint64_t request, const Scenario& sc, const DialogRequest& r) {
    Answer a;
    a.request = request;
    try {
        auto plan = std::make_shared<const GroupPlan>(planGroup(mSeed, sc, r));
        a.dialog = writeDialog(mSeed, sc, r, *plan);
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

    // The most salient event it has not reacted to yet, else the most salient one (what it
    // sees and talks about).
    Event ev;
    bool fresh = findEvent(sc, &r, self.history, fr, ev, true);
    const bool hasEvent = fresh || findEvent(sc, &r, self.history, fr, ev);
    out.vision = describeVision(sc, r, hasEvent ? &ev : nullptr);
    if (hasEvent && ev.seen) out.topics.push_back(sawTopic(ev));
    const std::string goalName = self.goal >= 0 && self.goal < nLoc ? theLoc(sc, self.goal) : "";

    if (!self.mobile) {
        const int club = postOf(sc, self);
        out.summary = club >= 0 ? "I stay at my post at " + theLoc(sc, club) + " and welcome whoever comes by."
                                : "I stay where I am; my role keeps me here.";
        out.reasoning = "As " + (self.role.empty() ? std::string("a static agent") : self.role) + " (" + letters +
                        "), I do not move; I talk to visitors who come close.";
        if (fresh) {
            out.topics.push_back(reactedTopic(ev));
            out.state = "Alert after noticing " + happenedOf(sc, ev);
            out.summary += " I noticed " + happenedOf(sc, ev) + " and keep an eye on things.";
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
            if (plan->eventLocation == plan->target && hasEvent) summary += " We want to see what happened.";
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
    if (summary.empty() && fresh) {
        out.topics.push_back(reactedTopic(ev));
        const EventReaction re = reactionOf(mSeed, self, ev);
        const std::string happened = happenedOf(sc, ev);
        int friendNear = -1;
        for (int j : r.visibleAgents)
            if (isFriend(j)) {
                friendNear = j;
                break;
            }
        const int report = re == EventReaction::Report ? reportLocation(sc, ev) : -1;
        const int exit = re == EventReaction::Leave ? nearestExit(sc, whereNow(sc, self)) : -1;
        if (report >= 0) {
            if (report != self.goal) newGoal = report;
            hurry = true;
            state = "Alarmed by " + happened;
            summary = "I saw " + happened + "; I'm going to " + theLoc(sc, report) + " to report it to the staff.";
            why = "As an " + letters + ", I take charge when something goes wrong. Standing here helps nobody, so I go to " +
                  theLoc(sc, report) + " and tell the people in charge, at a quicker pace.";
            if (friendNear >= 0) why += " I'll tell my friend " + friendName(friendNear) + " about it later.";
        } else if (exit >= 0) {
            if (exit != self.goal) newGoal = exit;
            state = "Uneasy since " + happened;
            summary = "I noticed " + happened + "; I'd rather leave, so I'm heading to " + theLoc(sc, exit) + ".";
            why = "As an " + letters + ", " + std::string(t.j ? "I like to know where I stand" : "I trust my unease") +
                  ", and a change I cannot explain is reason enough to go. " + theLoc(sc, exit) + " is the nearest way out.";
        } else if (re == EventReaction::Approach && ev.location >= 0 && !visitedNow()[size_t(ev.location)] &&
                   !isClosed(r.closed, ev.location)) {
            if (ev.location != self.goal) newGoal = ev.location;
            hurry = ev.kind == Happening::ObjectChanged;
            state = ev.kind == Happening::ObjectChanged ? "Concerned and curious about " + ev.what
                                                        : "Curious after " + happened;
            summary = "I learned " + happened + "; I'm " + (hurry ? "hurrying" : "going") + " to " + theLoc(sc, ev.location) + " to see.";
            why = "As an " + letters + ", " +
                  std::string(t.n ? "I am drawn to unexpected events" : "I want to see for myself") +
                  (t.f ? " and I care about what happened" : "") + ". So I change my destination to " +
                  theLoc(sc, ev.location) + (hurry ? " and walk a bit faster." : ".");
        } else {
            state = ev.kind == Happening::ObjectChanged && (t.n || t.f) ? "A little shaken by " + happened + ", but calm"
                    : ev.kind == Happening::Environment                  ? "Alert, watching what happens around me"
                                                                         : "Unbothered, keeping to my plan";
            summary = "I know " + happened + ", but it does not need me" +
                      (goalName.empty() ? "." : "; I stay with my plan for " + goalName + ".");
            why = "As an " + letters + ", " + std::string(t.j ? "I keep my plans" : "I don't like chasing commotion") +
                  ". Nothing around me looks dangerous, and it does not concern me much" +
                  (friendNear >= 0 ? ", and my friend " + friendName(friendNear) + " is nearby" : std::string()) +
                  ", so I keep my current destination.";
        }
    }

    // 3. A fact with a place draws me there (gathering by word of mouth).
    if (summary.empty()) {
        for (int f : self.knownFacts) {
            if (f < 0 || f >= int(sc.facts.size())) continue;
            const int loc = sc.facts[size_t(f)].location;
            if (loc < 0 || loc >= nLoc || loc == self.goal || sc.locations[size_t(loc)].exit || isClosed(r.closed, loc))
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

    // 4. Idle: arrived and lingered long enough (or no goal at all, or a goal that closed):
    // somewhere new.
    const bool goalClosed = self.goal >= 0 && isClosed(r.closed, self.goal);
    if (summary.empty() && nLoc > 0 && (self.goal < 0 || self.arrived || goalClosed)) {
        const int lingered = lingerTicks(sc, self);
        const int patience = 2 + (t.j ? 2 : 0) + (t.e ? 0 : 1) + int(hashOf({mSeed, uint64_t(TLinger), me, uint64_t(self.goal + 1)}) % 3);
        if (self.goal < 0 || goalClosed || lingered >= patience) {
            const std::vector<std::string> words = preferenceWords(self.preferences);
            const std::vector<char>& seen = visitedNow();
            int best = -1;
            double bestScore = -1e9;
            for (int l = 0; l < nLoc; ++l) {
                if (l == self.goal || sc.locations[size_t(l)].exit || isClosed(r.closed, l)) continue;
                double s = roll(mSeed, fr, TNextGoal, me, uint64_t(l)) + 1.5 * preferenceScore(sc, words, l);
                if (seen[size_t(l)]) s -= 2;
                if (s > bestScore) bestScore = s, best = l;
            }
            if (best >= 0) {
                newGoal = best;
                const int score = preferenceScore(sc, words, best);
                state = "Curious about " + theLoc(sc, best);
                summary = (goalClosed       ? goalName + " is closed, so I'll visit "
                           : self.goal >= 0 ? "I have arrived at " + goalName + " and spent some time there; next I'll visit "
                                            : "I had no destination, so I'll visit ") +
                          theLoc(sc, best) + ".";
                if (goalClosed) summary[0] = char(std::toupper(static_cast<unsigned char>(summary[0])));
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
    if (hurry) s.maxSpeed = std::max(s.maxSpeed, defaults.maxSpeed) + 0.3f; // clamped below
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

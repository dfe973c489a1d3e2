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

RuleBrain::RuleBrain(uint64_t seed, std::shared_ptr<const RulePhrases> words)
    : mSeed(seed), mWords(words ? std::move(words) : builtinRulePhrases()), mImpl(std::make_unique<Impl>()) {}
RuleBrain::~RuleBrain() = default;

DialogResult RuleBrain::dialog(const Scenario& sc, const DialogRequest& r) const {
    const GroupPlan g = planGroup(mSeed, sc, r);
    return writeDialog(mSeed, *mWords, sc, r, g);
}

void RuleBrain::submitDialog(uint64_t request, const Scenario& sc, const DialogRequest& r) {
    Answer a;
    a.request = request;
    try {
        auto plan = std::make_shared<const GroupPlan>(planGroup(mSeed, sc, r));
        a.dialog = writeDialog(mSeed, *mWords, sc, r, *plan);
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
    const RulePhrases& w = *mWords;
    const MindProfile& self = r.self;
    const Traits t = traitsOf(self.mbti);
    const int64_t fr = r.frame;
    const uint64_t me = uint64_t(uint32_t(self.agent));
    const int nLoc = int(sc.locations.size());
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
    out.vision = describeVision(w, sc, r, hasEvent ? &ev : nullptr);
    if (hasEvent && ev.seen) out.topics.push_back(sawTopic(ev));
    // The words of this decision: every field a phrase may name.
    Vars v;
    v.type = mbtiName(self.mbti);
    v.goal = self.goal >= 0 && self.goal < nLoc ? theLoc(w, sc, self.goal) : "";
    v.pref = trimmed(self.preferences);
    if (hasEvent) {
        v.happened = happenedOf(w, sc, ev);
        v.obj = ev.what;
    }
    const bool hasGoal = !v.goal.empty();
    auto P = [&](Phrase p) { return say(w, p, v, hashOf({mSeed, uint64_t(fr), me, uint64_t(p)})); };
    const std::string asType = P(Phrase::as_type);

    if (!self.mobile) {
        const int post = postOf(sc, self);
        v.post = post >= 0 ? theLoc(w, sc, post) : "";
        v.role = self.role.empty() ? P(Phrase::post_role_none) : self.role;
        out.summary = P(post >= 0 ? Phrase::post_summary : Phrase::post_summary_none);
        out.reasoning = P(Phrase::post_why);
        if (fresh) {
            out.topics.push_back(reactedTopic(ev));
            out.state = P(Phrase::post_alert_state);
            out.summary += P(Phrase::post_alert_summary);
        }
        if (out.state.empty()) out.state = P(Phrase::post_state);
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
        v.target = theLoc(w, sc, plan->target);
        if (!together.empty()) {
            if (plan->target != self.goal) newGoal = plan->target;
            groupWalk = true;
            std::vector<std::string> names;
            for (int a : together) names.push_back(agentName(w, sc, a));
            v.names = joinNames(w, names);
            summary = P(proposer && plan->join ? Phrase::walk_join_summary
                        : proposer             ? Phrase::walk_propose_summary
                                               : Phrase::walk_agree_summary);
            if (plan->eventLocation == plan->target && hasEvent) summary += P(Phrase::walk_event_suffix);
            state = P(Phrase::walk_state);
            why = asType +
                  (proposer ? P(t.e ? Phrase::walk_why_lead : Phrase::walk_why_lead_rarely)
                            : P(t.f ? Phrase::walk_why_warm : Phrase::walk_why_sensible) +
                                  P(t.j ? Phrase::walk_why_committed : Phrase::walk_why_open)) +
                  P(Phrase::walk_why_end);
        } else if (proposer || declined) {
            const int other = proposer ? (plan->declined.empty() ? -1 : plan->declined[0]) : plan->proposer;
            for (int d : plan->declined) out.cohesion.erase(std::remove(out.cohesion.begin(), out.cohesion.end(), d), out.cohesion.end());
            out.cohesion.erase(std::remove(out.cohesion.begin(), out.cohesion.end(), plan->proposer), out.cohesion.end());
            v.name = agentName(w, sc, other);
            summary = proposer ? P(Phrase::alone_proposer_summary)
                               : P(Phrase::alone_decliner_summary) +
                                     (hasGoal ? P(Phrase::alone_goal_suffix) : P(Phrase::reason_final));
            state = P(proposer ? Phrase::alone_proposer_state : Phrase::alone_decliner_state);
            why = asType + P(t.j ? Phrase::alone_why_committed : Phrase::alone_why_mood) +
                  (t.e ? std::string() : P(Phrase::alone_why_pace)) + P(Phrase::alone_why_end);
        }
    }

    // 2. An event I saw or heard and have not reacted to yet. A place that closed needs no
    // reaction of its own: a goal there is replanned below (rule 4), like any closed goal.
    if (summary.empty() && fresh && ev.kind == Happening::LocationClosed) out.topics.push_back(reactedTopic(ev));
    if (summary.empty() && fresh && ev.kind != Happening::LocationClosed) {
        out.topics.push_back(reactedTopic(ev));
        const EventReaction re = reactionOf(mSeed, self, ev);
        int friendNear = -1;
        for (int j : r.visibleAgents)
            if (isFriend(j)) {
                friendNear = j;
                break;
            }
        if (friendNear >= 0) v.name = agentName(w, sc, friendNear);
        const int report = re == EventReaction::Report ? reportLocation(sc, ev) : -1;
        const int exit = re == EventReaction::Leave ? nearestExit(sc, whereNow(sc, self)) : -1;
        if (report >= 0) {
            if (report != self.goal) newGoal = report;
            hurry = true;
            v.target = theLoc(w, sc, report);
            state = P(Phrase::report_state);
            summary = P(Phrase::report_summary);
            why = asType + P(Phrase::report_why);
            if (friendNear >= 0) why += P(Phrase::report_why_friend);
        } else if (exit >= 0) {
            if (exit != self.goal) newGoal = exit;
            v.target = theLoc(w, sc, exit);
            state = P(Phrase::leave_state);
            summary = P(Phrase::leave_summary);
            why = asType + P(t.j ? Phrase::leave_why_judging : Phrase::leave_why_perceiving) + P(Phrase::leave_why_end);
        } else if (re == EventReaction::Approach && ev.location >= 0 && !visitedNow()[size_t(ev.location)] &&
                   !isClosed(r.closed, ev.location)) {
            if (ev.location != self.goal) newGoal = ev.location;
            hurry = ev.kind == Happening::ObjectChanged;
            v.target = theLoc(w, sc, ev.location);
            state = P(ev.kind == Happening::ObjectChanged ? Phrase::approach_state_object : Phrase::approach_state);
            summary = P(hurry ? Phrase::approach_summary_hurry : Phrase::approach_summary);
            why = asType + P(t.n ? Phrase::approach_why_novelty : Phrase::approach_why_see) +
                  (t.f ? P(Phrase::approach_why_care) : std::string()) + P(Phrase::approach_why_end) +
                  P(hurry ? Phrase::approach_why_hurry : Phrase::reason_final);
        } else {
            state = P(ev.kind == Happening::ObjectChanged && (t.n || t.f) ? Phrase::ignore_state_shaken
                      : ev.kind == Happening::Environment                  ? Phrase::ignore_state_alert
                                                                           : Phrase::ignore_state_calm);
            summary = P(hasGoal ? Phrase::ignore_summary_goal : Phrase::ignore_summary);
            why = asType + P(t.j ? Phrase::ignore_why_plans : Phrase::ignore_why_commotion) + P(Phrase::ignore_why_safe) +
                  (friendNear >= 0 ? P(Phrase::ignore_why_friend) : std::string()) + P(Phrase::ignore_why_end);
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
            v.fact = trimmed(sc.facts[size_t(f)].text);
            v.target = theLoc(w, sc, loc);
            state = P(Phrase::fact_state);
            summary = P(Phrase::fact_summary);
            why = asType + P(t.n ? Phrase::fact_why_novelty : Phrase::fact_why_rumour) +
                  (t.j ? std::string() : P(Phrase::fact_why_open)) +
                  P(self.arrived ? Phrase::fact_why_arrived : Phrase::reason_final);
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
            const std::vector<std::string> words = preferenceWords(w, self.preferences);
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
                v.target = theLoc(w, sc, best);
                state = P(Phrase::next_state);
                summary = P(goalClosed ? Phrase::next_closed : self.goal >= 0 ? Phrase::next_arrived : Phrase::next_none);
                why = asType + P(t.j ? Phrase::next_why_finish : Phrase::next_why_explore) +
                      P(score > 0 ? Phrase::next_why_taste : Phrase::next_why_new);
            }
        } else if (self.arrived) {
            summary = P(Phrase::linger_summary);
            why = asType + P(t.j ? Phrase::linger_why_judging : Phrase::linger_why_perceiving);
            if (state.empty() && self.state.empty()) state = P(Phrase::linger_state);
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
        summary = P(!hasGoal ? Phrase::keep_summary_none : out.cohesion.empty() ? Phrase::keep_summary : Phrase::keep_summary_group);
        why = asType + P(t.j ? Phrase::keep_why_plan : Phrase::keep_why_nothing) +
              P(hasGoal ? Phrase::keep_why_goal : Phrase::reason_final);
        for (int j : r.visibleAgents)
            if (isFriend(j)) {
                v.name = agentName(w, sc, j);
                why += P(Phrase::keep_why_friend);
                break;
            }
    }
    if (!self.knownFacts.empty() && self.knownFacts[0] >= 0 && self.knownFacts[0] < int(sc.facts.size())) {
        v.fact = trimmed(sc.facts[size_t(self.knownFacts[0])].text);
        why += P(Phrase::knows_fact);
    }
    out.summary = summary;
    out.reasoning = why;
    if (!state.empty()) out.state = state;
    if (out.state.empty()) out.state = P(t.e ? Phrase::state_extravert : Phrase::state_introvert);
    return out;
}

} // namespace crowd::sim

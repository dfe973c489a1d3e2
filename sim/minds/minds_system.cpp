// The decision systems of a frame (DESIGN §3 steps 1–3, §6): applying arrived decisions,
// firing scheduled events, and the decision tick (perception → dialog grouping → dialog
// requests → movement requests). World members, kept apart from the locomotion systems.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <thread>


#include "sim/core/hash.h"
#include "sim/minds/grouping.h"
#include "sim/world/world.h"

namespace crowd::sim {

namespace {

std::string fmt1(float v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.1f", v);
    return b;
}

} // namespace

void World::setBrain(std::unique_ptr<Brain> brain) {
    // Requests the old mind still owes are dropped: their agents keep their parameters and
    // decide again at their next tick (the new mind never saw those requests).
    for (const auto& [id, p] : mPending)
        log(MindCancelled{mState.frame, id, p.kind == Pending::Dialog});
    mPending.clear();
    mReady.clear();
    mBrain = std::move(brain);
}

void World::setViewSource(std::shared_ptr<ViewSource> views, bool images) {
    mViews = std::move(views);
    mViewImages = images;
}

void World::drainLog(std::vector<WorldEvent>& out) {
    for (WorldEvent& e : mLog) out.push_back(std::move(e));
    mLog.clear();
}

void World::log(WorldEvent e) { mLog.push_back(std::move(e)); }

void World::remember(int agent, HistoryEvent e) {
    e.frame = mState.frame;
    mState.history[agent].push(std::move(e));
    ++mState.mindRevision[agent];
}

std::string World::agentPhrase(int agent) const {
    const AgentDef& a = mScenario->agents[agent];
    return fillPhrase(mOptions.phrases.agent, {{"name", a.name}, {"id", std::to_string(a.id)}});
}

MindProfile World::profile(int i) const {
    const Scenario& sc = *mScenario;
    const SimState& s = mState;
    const AgentDef& a = sc.agents[i];
    MindProfile p;
    p.agent = i;
    p.id = a.id;
    p.name = a.name;
    p.role = a.role;
    p.mbti = a.mbti;
    p.mobile = a.mobile;
    p.staff = a.staff;
    p.state = s.mindState[i];
    p.goal = s.goal[i];
    p.arrived = s.arrived[i] != 0;
    p.friends = a.friends;
    p.preferences = a.preferences;
    p.knownFacts = s.knows[i];
    p.history = s.history[i].ordered();
    return p;
}

void World::fireEvents() {
    const Scenario& sc = *mScenario;
    SimState& s = mState;
    // The first object change of this frame, whichever order the file lists its events in:
    // the frame's environment texts and announcements are about it.
    for (size_t k = s.nextEvent; k < sc.events.size() && sc.events[k].frame <= s.frame; ++k)
        if (sc.events[k].type == EventType::ObjectState) {
            noteChange(sc.events[k]);
            break;
        }
    while (s.nextEvent < sc.events.size() && sc.events[s.nextEvent].frame <= s.frame)
        fireEvent(sc.events[s.nextEvent++], false);
}

void World::noteChange(const ScheduledEvent& e) {
    if (mChangeFrame == mState.frame) return; // the frame's first change stands
    mChangeFrame = mState.frame;
    mChangedObject = e.object;
    mChangedState = e.text;
}

void World::fireEvent(const ScheduledEvent& e, bool injected) {
    const Scenario& sc = *mScenario;
    SimState& s = mState;
    if (mPerceptions.size() != s.size()) mPerceptions.resize(s.size());
    // An environment text or an announcement that comes with an object's change in the same
    // frame is about that change: the entry says so, so a mind need not read its words.
    auto linkChange = [&](HistoryEvent& h) {
        if (mChangeFrame != s.frame || mChangedObject < 0 || mChangedObject >= int(s.objects.size())) return;
        h.object = mChangedObject;
        h.objectState = mChangedState;
    };
    {
        ScenarioEventFired j;
        j.frame = s.frame;
        j.injected = injected;
        switch (e.type) {
        case EventType::Environment:
            s.environmentText = e.text;
            j.kind = ScenarioEventFired::Environment;
            j.text = e.text;
            // Everyone present notices that their surroundings changed.
            for (size_t i = 0; i < s.size(); ++i) {
                if (!s.active[i]) continue;
                HistoryEvent noticed = surroundingsEntry(s.frame, e.text);
                linkChange(noticed);
                noticed.text = fillPhrase(mOptions.phrases.surroundings, {{"text", e.text}});
                remember(int(i), std::move(noticed));
            }
            break;
        case EventType::ObjectState: {
            SceneObject& o = s.objects[e.object];
            o.state = e.text;
            if (e.hasPosition) o.position = e.position;
            if (e.hasElevation) o.elevation = e.elevation;
            if (e.hasTilt) o.tilt = e.tilt;
            if (!e.description.empty()) o.description = e.description;
            j.kind = ScenarioEventFired::ObjectState;
            j.object = o.name;
            noteChange(e);
            j.state = o.state;
            // Its pose after the change, so a viewer of the log can redraw it.
            j.position = o.position;
            j.elevation = o.elevation;
            j.tilt = o.tilt;
            // Whoever sees it happen notices at once.
            for (size_t i = 0; i < s.size(); ++i) {
                if (!s.active[i] || !sees(sc, mSight, s, mOptions.perception, int(i), o.position))
                    continue;
                HistoryEvent seen = objectChangeEntry(s.frame, int(e.object), o.state);
                seen.text = fillPhrase(mOptions.phrases.objectChange, {{"object", o.name}, {"kind", o.kind}, {"state", o.state}});
                remember(int(i), std::move(seen));
                // What it sees now includes the change (its next decision looks again anyway).
                mPerceptions[i] = perceive(sc, mSight, s, mOptions.perception, int(i));
                j.witnesses.push_back(sc.agents[i].id);
            }
            break;
        }
        case EventType::Announcement: {
            j.kind = ScenarioEventFired::Announcement;
            j.text = e.text;
            const std::string who = e.speaker >= 0 ? agentPhrase(e.speaker) : mOptions.phrases.someone;
            for (size_t i = 0; i < s.size(); ++i) {
                const float dx = s.pos[i].x - e.position.x, dy = s.pos[i].y - e.position.y;
                if (!s.active[i] || dx * dx + dy * dy > e.radius * e.radius) continue;
                HistoryEvent heardIt = announcementEntry(s.frame, e.speaker, e.text, e.position);
                linkChange(heardIt);
                heardIt.text = fillPhrase(mOptions.phrases.announcement, {{"speaker", who}, {"text", e.text}});
                remember(int(i), std::move(heardIt));
                j.witnesses.push_back(sc.agents[i].id);
            }
            break;
        }
        case EventType::LocationState:
            s.locationOpen[e.location] = e.open ? 1 : 0;
            j.kind = ScenarioEventFired::Location;
            j.location = sc.locations[e.location].name;
            j.open = e.open;
            // Everyone present learns it (signs, doors, word of mouth: the scene says no more).
            for (size_t i = 0; i < s.size(); ++i) {
                if (!s.active[i]) continue;
                HistoryEvent learned = accessEntry(s.frame, e.location, e.open);
                learned.text = fillPhrase(e.open ? mOptions.phrases.locationOpened : mOptions.phrases.locationClosed,
                                          {{"location", sc.locations[e.location].name}});
                remember(int(i), std::move(learned));
            }
            break;
        }
        log(std::move(j));
    }
}

int World::decisionPhase(int agent) const {
    const Scenario& sc = *mScenario;
    if (!sc.params.decisionStagger) return 0;
    // A fixed phase per agent id and seed, so an agent's ticks do not move when others are
    // added or removed.
    const uint64_t z = mix64(sc.params.seed ^ (uint64_t(uint32_t(sc.agents[agent].id)) * kGoldenGamma));
    return int(z % uint64_t(sc.params.decisionInterval));
}

void World::decisionTick() {
    const Scenario& sc = *mScenario;
    SimState& s = mState;
    const int k = sc.params.decisionInterval;
    if (!mBrain || s.frame == 0) return;
    if (!sc.params.decisionStagger && s.frame % k != 0) return;

    // An agent whose previous decision is still pending (realtime with a slow mind) sits
    // this tick out: one request per agent at a time.
    std::vector<uint8_t> busy(s.size(), 0);
    for (const auto& [id, p] : mPending) {
        if (p.kind == Pending::Movement) busy[p.target] = 1;
        for (int m : p.members) busy[m] = 1;
    }
    std::vector<uint8_t> due(s.size(), 0);
    bool any = false;
    for (size_t i = 0; i < s.size(); ++i)
        if (s.active[i] && !busy[i] && (s.frame - decisionPhase(int(i))) % k == 0) due[i] = 1, any = true;
    if (!any) return;

    // Dialog groups are found among everyone present. A group meets when one of its members
    // is due and none of them met in the last k frames; then all its free members take part
    // and decide after it. So an agent meets at most once per k frames and decides at most
    // twice (its own tick, and a meeting another member's tick started). Unstaggered, every
    // agent is due at once and this is the paper's tick.
    std::vector<DialogGroup> found;
    if (mOptions.dialogs) findDialogGroups(sc, s, found);
    std::vector<std::vector<int>> groups;
    std::vector<uint8_t> inGroup(s.size(), 0);
    for (DialogGroup& g : found) {
        std::vector<int> members;
        bool hasDue = false, metRecently = false;
        for (int m : g.members) {
            if (busy[m]) continue;
            members.push_back(m);
            hasDue = hasDue || due[m];
            metRecently = metRecently || (s.lastGroupFrame[m] >= 0 && s.frame - s.lastGroupFrame[m] < k);
        }
        if (!hasDue || metRecently || members.size() < 2) continue;
        for (int m : members) s.lastGroupFrame[m] = s.frame;
        for (int m : members) inGroup[m] = 1;
        groups.push_back(std::move(members));
    }
    std::vector<int> who;
    for (size_t i = 0; i < s.size(); ++i)
        if (due[i] || inGroup[i]) who.push_back(int(i));

    std::vector<Perception> seen;
    perceiveAll(sc, mSight, s, mOptions.perception, who, seen);
    if (mPerceptions.size() != s.size()) mPerceptions.resize(s.size());
    if (mImages.size() != s.size()) mImages.resize(s.size());
    for (Perception& p : seen) {
        mImages[p.agent].reset();
        mPerceptions[p.agent] = std::move(p);
    }
    if (mViews) {
        // Rendered views replace the geometric perception of the agents deciding now.
        std::vector<RenderedView> views;
        std::string error;
        if (mViews->render(sc, s, mOptions.perception, who, mViewImages, views, &error) &&
            views.size() == who.size()) {
            for (RenderedView& v : views) {
                if (v.agent < 0 || v.agent >= int(s.size())) continue;
                mPerceptions[v.agent] = std::move(v.perception);
                mPerceptions[v.agent].agent = v.agent;
                mImages[v.agent] = std::move(v.image);
            }
        } else {
            ++s.counters.viewFailures;
            log(ViewFailure{s.frame, error.empty() ? "the view source returned the wrong number of views" : error});
        }
    }

    // Position events: where each agent is, for its history.
    for (int i : who) {
        int nearest = -1;
        float best = 1e30f;
        for (size_t l = 0; l < sc.locations.size(); ++l) {
            const float dx = sc.locations[l].position.x - s.pos[i].x, dy = sc.locations[l].position.y - s.pos[i].y;
            if (dx * dx + dy * dy < best) best = dx * dx + dy * dy, nearest = int(l);
        }
        const MemoryPhrases& ph = mOptions.phrases;
        HistoryEvent at = placeEntry(s.frame, s.pos[i], s.goal[i], s.arrived[i] != 0, nearest);
        at.locationDistance = nearest >= 0 ? std::sqrt(best) : 0.0f;
        at.text = fillPhrase(ph.place, {{"x", fmt1(s.pos[i].x)}, {"y", fmt1(s.pos[i].y)}});
        if (nearest >= 0)
            at.text += fillPhrase(ph.nearLocation, {{"distance", fmt1(at.locationDistance)}, {"location", sc.locations[nearest].name}});
        if (at.goal >= 0) at.text += fillPhrase(at.atGoal ? ph.atGoal : ph.walkingTo, {{"goal", sc.locations[at.goal].name}});
        at.text += ph.placeEnd;
        remember(i, std::move(at));
    }

    for (std::vector<int>& members : groups) {
        DialogRequest r;
        r.frame = s.frame;
        r.environment = s.environmentText;
        for (int m : members) r.members.push_back(profile(m));
        const uint64_t id = mNextRequest++;
        mPending.push_back({id, Pending{Pending::Dialog, -1, s.frame, std::move(members)}});
        mBrain->submitDialog(id, sc, r);
    }
    // Agents without company decide at once; the others after their group's dialog.
    for (int i : who)
        if (!inGroup[i]) submitMovement(i);
    // Lockstep: the rest of this frame runs once every answer of the tick is in (tryStep).
    if (mOptions.schedule == Schedule::Lockstep && !mPending.empty()) mAwaiting = true;
}

void World::submitMovement(int i) {
    const Scenario& sc = *mScenario;
    SimState& s = mState;
    MovementRequest r;
    r.frame = s.frame;
    r.environment = s.environmentText;
    for (size_t l = 0; l < sc.locations.size(); ++l)
        if (!s.locationOpen[l]) r.closed.push_back(int(l));
    r.self = profile(i);
    const Perception& p = mPerceptions[i];
    r.seen = p;
    for (const SeenAgent& a : p.agents) r.activities.push_back(activityOf(sc, s, a.agent));
    for (const SeenObject& so : p.objects) r.objectStates.push_back(s.objects[so.object].state);
    r.perception = describe(sc, s, p);
    for (const SeenObject& so : p.objects) {
        const SceneObject& o = s.objects[so.object];
        r.perception += " I see " + o.name + " (" + o.kind + (o.state.empty() ? "" : ", " + o.state) +
                        ") " + fmt1(so.distance) + " m away.";
    }
    for (const SeenAgent& a : p.agents) r.visibleAgents.push_back(a.agent);
    if (s.lastDialogFrame[i] == s.frame) r.dialog = s.lastDialog[i];
    if (i < int(mImages.size())) r.image = mImages[i];
    r.steering = s.steer[i];
    r.cohesion = s.cohesion[i];
    const uint64_t id = mNextRequest++;
    mPending.push_back({id, Pending{Pending::Movement, i, s.frame, {}}});
    mBrain->submitMovement(id, sc, r);
}

bool World::applyAnswers(bool lockstep) {
    if (!mBrain) return true;
    // Answers are applied in request order, whatever order they arrive in, so a run does
    // not depend on the brain's timing (lockstep) beyond the frame they arrive at (realtime).
    for (;;) {
        mAnswers.clear();
        mBrain->setFrame(mState.frame);
        mBrain->poll(mAnswers);
        for (Brain::Answer& a : mAnswers) mReady.emplace(a.request, std::move(a));
        if (lockstep) {
            size_t have = 0;
            for (const auto& [id, p] : mPending) have += mReady.count(id);
            if (have < mPending.size()) return false;
        }
        if (mReady.empty()) return true;
        // Apply every ready answer whose request is pending; applying a dialog submits
        // its members' movement requests, which the next round picks up.
        std::vector<std::pair<uint64_t, Pending>> pending;
        pending.swap(mPending);
        for (auto& [id, p] : pending) {
            auto it = mReady.find(id);
            if (it == mReady.end()) {
                mPending.push_back({id, p});
                continue;
            }
            Brain::Answer& a = it->second;
            mBrain->applied(id, mState.frame);
            if (!a.ok) {
                ++mState.counters.mindFailures;
                log(MindFailure{mState.frame, id, p.kind == Pending::Dialog, a.error});
            }
            if (p.kind == Pending::Dialog) {
                applyDialog(p.members, a.ok ? a.dialog : DialogResult{});
            } else if (a.ok) {
                applyMovement(p.target, a.movement, p.issued);
            }
            mReady.erase(it);
        }
        // What is left answers requests no longer pending (dropped by an edit or a new mind).
        mReady.clear();
        if (mPending.empty() || !lockstep) return true;
    }
}

void World::applyDialog(const std::vector<int>& members, const DialogResult& r) {
    const Scenario& sc = *mScenario;
    SimState& s = mState;
    auto isMember = [&](int a) { return std::find(members.begin(), members.end(), a) != members.end(); };
    std::vector<DialogLine> lines;
    for (const DialogLine& l : r.lines)
        if (isMember(l.speaker) && !l.text.empty()) lines.push_back(l);
    std::vector<int> ids;
    for (int m : members) ids.push_back(sc.agents[m].id);
    if (!r.talk || lines.empty()) {
        DialogEvent silent;
        silent.frame = s.frame;
        silent.agents = ids;
        silent.reasoning = r.reasoning;
        log(std::move(silent));
        for (int m : members) submitMovement(m);
        return;
    }
    HistoryEvent talk = talkEntry(s.frame, lines);
    DialogEvent said;
    said.frame = s.frame;
    said.agents = ids;
    said.talk = true;
    said.reasoning = r.reasoning;
    for (const DialogLine& l : lines) {
        if (!talk.text.empty()) talk.text += mOptions.phrases.lineSeparator;
        talk.text += fillPhrase(mOptions.phrases.line, {{"speaker", agentPhrase(l.speaker)}, {"text", l.text}});
        said.lines.emplace_back(sc.agents[l.speaker].id, l.text);
    }
    for (int m : members) {
        remember(m, talk);
        s.lastDialog[m] = lines;
        s.lastDialogFrame[m] = s.frame;
    }
    // Facts told become known to the listeners, with who told whom.
    std::vector<int> shared = r.factsShared;
    std::sort(shared.begin(), shared.end());
    shared.erase(std::unique(shared.begin(), shared.end()), shared.end());
    auto knows = [&](int a, int f) { return std::binary_search(s.knows[a].begin(), s.knows[a].end(), f); };
    for (int f : shared) {
        if (f < 0 || f >= int(sc.facts.size())) continue;
        int teller = -1;
        for (const DialogLine& l : lines)
            if (knows(l.speaker, f)) { teller = l.speaker; break; }
        if (teller < 0) continue; // nobody here knew it: nothing was really told
        for (int m : members) {
            if (m == teller || knows(m, f)) continue;
            s.knows[m].insert(std::upper_bound(s.knows[m].begin(), s.knows[m].end(), f), f);
            s.factLog.push_back({f, teller, m, s.frame});
            said.factsTold.push_back({sc.facts[f].key, sc.agents[teller].id, sc.agents[m].id});
        }
    }
    ++s.counters.dialogs;
    log(std::move(said));
    for (int m : members) submitMovement(m);
}

void World::applyMovement(int i, const MovementResult& r, int64_t issued) {
    const Scenario& sc = *mScenario;
    SimState& s = mState;
    const int goalBefore = s.goal[i];
    const SteeringParams before = s.steer[i];
    // Goals: a valid, open location (or none) for a mobile agent; anything else keeps it.
    if (r.goal != MovementResult::kKeepGoal && sc.agents[i].mobile) {
        const bool valid = r.goal == -1 || (r.goal >= 0 && r.goal < int(sc.locations.size()) && s.locationOpen[r.goal]);
        if (valid && r.goal != goalBefore) setGoal(i, r.goal);
    }
    setSteering(i, r.steering);
    std::vector<int> coh;
    for (int j : r.cohesion)
        if (j >= 0 && j < int(s.size()) && j != i && std::find(coh.begin(), coh.end(), j) == coh.end()) coh.push_back(j);
    s.cohesion[i] = coh;
    if (!r.state.empty()) s.mindState[i] = r.state;
    // The mind's own words, with its tags.
    auto own = [&](EventKind kind, MemorySource source, const std::string& text) {
        if (text.empty()) return;
        HistoryEvent e = textEntry(s.frame, kind, text, source);
        e.topics = r.topics;
        remember(i, std::move(e));
    };
    own(EventKind::Vision, MemorySource::Sight, r.vision);
    own(EventKind::Movement, MemorySource::Decision, r.summary);
    s.lastSummary[i] = r.summary;
    s.lastVision[i] = r.vision;
    s.lastReasoning[i] = r.reasoning;
    ++s.mindRevision[i];
    ++s.counters.decisions;
    auto goalName = [&](int g) { return g >= 0 ? std::optional<std::string>(sc.locations[g].name) : std::nullopt; };
    DecisionEvent d;
    d.frame = s.frame;
    d.issuedFrame = issued;
    d.agent = sc.agents[i].id;
    d.goalBefore = goalName(goalBefore);
    d.goalAfter = goalName(s.goal[i]);
    d.steeringBefore = before;
    d.steeringAfter = s.steer[i];
    for (int j : coh) d.cohesion.push_back(sc.agents[j].id);
    d.state = s.mindState[i];
    d.summary = r.summary;
    d.vision = r.vision;
    d.reasoning = r.reasoning;
    log(std::move(d));
}

} // namespace crowd::sim

#include "app/playback.h"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <unordered_map>

#include <nlohmann/json.hpp>

#include "app/csv.h"

namespace crowd::app {

namespace fs = std::filesystem;
using namespace crowd::sim;

namespace {

bool number(const std::string& field, double* out) {
    if (field.empty()) return false;
    char* end = nullptr;
    *out = std::strtod(field.c_str(), &end);
    return *end == '\0';
}

bool integer(const std::string& field, long long* out) {
    if (field.empty()) return false;
    char* end = nullptr;
    *out = std::strtoll(field.c_str(), &end, 10);
    return *end == '\0';
}

int column(const std::vector<std::string>& header, const std::string& name) {
    const auto it = std::find(header.begin(), header.end(), name);
    return it == header.end() ? -1 : int(it - header.begin());
}

/// Snapshots of playbacks get generations no live run reaches, each open its own, so the
/// panels' indexes and selections made against a live run start over.
uint64_t nextGeneration() {
    static uint64_t next = uint64_t(1) << 62;
    return next++;
}

} // namespace

Playback::~Playback() = default;

int64_t Playback::firstFrame() const { return mFrames.front().frame; }
int64_t Playback::lastFrame() const { return mFrames.back().frame; }
int Playback::fps() const { return mScenario->params.fps; }

std::unique_ptr<Playback> Playback::open(const std::string& folder, std::string* error) {
    std::unique_ptr<Playback> p(new Playback());
    p->mFolder = folder;
    const fs::path dir(folder);
    if (!fs::is_directory(dir)) return *error = folder + ": not a folder", nullptr;
    ScenarioLoad load = loadScenarioFile((dir / "scenario.json").string());
    if (!load.ok) {
        *error = load.errors.empty() ? (dir / "scenario.json").string() + ": cannot load" : load.errors[0].text();
        if (!fs::exists(dir / "scenario.json")) *error = folder + ": no scenario.json: not a run folder";
        return nullptr;
    }
    p->mScenario = std::make_shared<const Scenario>(std::move(load.scenario));
    // How it ran: run.json (the app) or summary.json (crowdsim run); neither is required.
    for (const char* name : {"run.json", "summary.json"}) {
        std::ifstream in(dir / name);
        if (!in) continue;
        const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
        if (!j.is_object()) continue;
        if (j.contains("brain") && j["brain"].is_string()) p->mBrain = j["brain"].get<std::string>();
        if (j.contains("schedule") && j["schedule"].is_string())
            p->mSchedule = j["schedule"].get<std::string>() == "realtime" ? Schedule::Realtime : Schedule::Lockstep;
        break;
    }
    // The first frame of a world built from the scenario, not run: the navmesh outlines,
    // objects and everything else a snapshot of this scene holds before anything moved.
    {
        std::string why;
        auto world = World::create(p->mScenario, &why);
        if (!world) return *error = (dir / "scenario.json").string() + ": " + why, nullptr;
        SnapshotBuilder builder;
        p->mTemplate = builder.build(*world, RunStatus{}, {});
    }
    if (!p->readTrajectories(error) || !p->readEvents(error) || !p->readMetrics(error)) return nullptr;
    return p;
}

bool Playback::readTrajectories(std::string* error) {
    const std::string path = (fs::path(mFolder) / "trajectories.csv").string();
    std::ifstream in(path, std::ios::binary);
    if (!in) return *error = path + ": cannot open", false;
    CsvReader csv(in);
    std::vector<std::string> f;
    const std::vector<std::string> want = {"frame", "time", "agent", "x", "y", "vx", "vy", "goal"};
    if (!csv.next(f) || f != want)
        return *error = path + ": line 1: not trajectories.csv's header (frame,time,agent,x,y,vx,vy,goal)", false;
    std::unordered_map<long long, int> index;
    for (size_t i = 0; i < mScenario->agents.size(); ++i) index[mScenario->agents[i].id] = int(i);
    while (csv.next(f)) {
        long long frame = 0, id = 0;
        double v[4];
        if (f.size() != 8 || !integer(f[0], &frame) || !integer(f[2], &id) || !number(f[3], &v[0]) ||
            !number(f[4], &v[1]) || !number(f[5], &v[2]) || !number(f[6], &v[3]))
            return *error = path + ": line " + std::to_string(csv.recordLine()) +
                            ": expected frame,time,agent,x,y,vx,vy,goal with numbers",
                   false;
        if (!mFrames.empty() && frame < mFrames.back().frame) {
            // A reset or load: a new world from frame 0. Playback shows the last one.
            mRows.clear();
            mFrames.clear();
        }
        if (mFrames.empty() || mFrames.back().frame != frame) mFrames.push_back({frame, mRows.size(), mRows.size()});
        const auto it = index.find(id);
        if (it == index.end()) continue; // added by a later edit: not in scenario.json
        mRows.push_back({it->second, f[7].empty() ? -1 : mScenario->findLocation(f[7]), {float(v[0]), float(v[1])},
                         {float(v[2]), float(v[3])}});
        mFrames.back().end = mRows.size();
    }
    if (!csv.error().empty()) return *error = path + ": " + csv.error(), false;
    if (mFrames.empty()) return *error = path + ": no rows: the run recorded no frame", false;
    return true;
}

bool Playback::readEvents(std::string* error) {
    const std::string path = (fs::path(mFolder) / "events.jsonl").string();
    std::ifstream in(path, std::ios::binary);
    if (!in) return true; // a run without events (or a folder cut short): positions only
    std::string line, why;
    int64_t last = -1;
    for (int n = 1; std::getline(in, line); ++n) {
        if (line.empty()) continue;
        std::optional<WorldEvent> e = parseEventJsonLine(line, &why);
        if (!e) return *error = path + ": line " + std::to_string(n) + ": " + why, false;
        const int64_t frame = std::visit([](const auto& x) { return x.frame; }, *e);
        if (frame < last) mEvents.clear(), mEventFrames.clear(); // a new world (see readTrajectories)
        last = frame;
        if (std::holds_alternative<ScenarioEventFired>(*e)) mEventFrames.push_back(frame);
        mEvents.push_back(std::move(*e));
    }
    // Full chunks of the log are shared by every snapshot that shows them.
    for (size_t at = 0; at + LogBook::kChunk <= mEvents.size(); at += LogBook::kChunk)
        mChunks.push_back(std::make_shared<const std::vector<WorldEvent>>(mEvents.begin() + long(at),
                                                                          mEvents.begin() + long(at + LogBook::kChunk)));
    return true;
}

bool Playback::readMetrics(std::string* error) {
    const std::string path = (fs::path(mFolder) / "metrics.csv").string();
    std::ifstream in(path, std::ios::binary);
    if (!in) return true;
    CsvReader csv(in);
    std::vector<std::string> header, f;
    if (!csv.next(header) || header.empty() || header[0] != "frame")
        return *error = path + ": line 1: not metrics.csv's header", false;
    const Scenario& sc = *mScenario;
    const int speed = column(header, "mean_speed"), groups = column(header, "walking_groups"),
              largest = column(header, "largest_walking_group");
    std::vector<int> factColumn, locationColumn;
    for (const Fact& fact : sc.facts) factColumn.push_back(column(header, "knows_" + fact.key));
    for (const Location& l : sc.locations) locationColumn.push_back(column(header, "at_" + l.name));
    const int k = std::max(1, sc.params.decisionInterval);
    auto get = [&](int c) {
        long long v = 0;
        return c >= 0 && size_t(c) < f.size() && integer(f[size_t(c)], &v) ? int(v) : 0;
    };
    while (csv.next(f)) {
        long long frame = 0;
        if (!integer(f[0], &frame))
            return *error = path + ": line " + std::to_string(csv.recordLine()) + ": frame is not a number", false;
        if (!mMetrics.empty() && frame < mMetrics.back().frame) mMetrics.clear();
        if (frame != 0 && frame % k != 0) continue; // the live run samples at decision ticks
        MetricSample m;
        m.frame = frame;
        double v = 0;
        if (speed >= 0 && size_t(speed) < f.size() && number(f[size_t(speed)], &v)) m.meanSpeed = float(v);
        m.walkingGroups = get(groups);
        m.largestGroup = get(largest);
        for (int c : factColumn) m.factKnowers.push_back(get(c));
        for (int c : locationColumn) m.atLocation.push_back(get(c));
        mMetrics.push_back(std::move(m));
    }
    if (!csv.error().empty()) return *error = path + ": " + csv.error(), false;
    return true;
}

std::shared_ptr<const Snapshot> Playback::at(int64_t frame) {
    frame = std::clamp(frame, firstFrame(), lastFrame());
    if (mLast && mLast->frame == frame) return mLast;
    const Scenario& sc = *mScenario;
    const size_t n = sc.agents.size();
    auto snap = std::make_shared<Snapshot>(*mTemplate);
    snap->frame = frame;
    snap->time = double(frame) / sc.params.fps;
    const int64_t k = std::max(1, sc.params.decisionInterval);
    snap->nextDecisionFrame = (frame / k + 1) * k;
    snap->status.playing = false;
    snap->status.brain = mBrain;
    snap->status.schedule = mSchedule;
    snap->status.seed = sc.params.seed;
    snap->status.generation = mLast ? mLast->status.generation : nextGeneration();

    // Where everyone was: the latest recorded frame at or before this one.
    const auto fr = std::prev(std::upper_bound(mFrames.begin(), mFrames.end(), frame,
                                               [](int64_t f, const Frame& x) { return f < x.frame; }));
    std::fill(snap->active.begin(), snap->active.end(), 0);
    std::fill(snap->arrived.begin(), snap->arrived.end(), 0);
    std::fill(snap->stuck.begin(), snap->stuck.end(), 0);
    for (auto& p : snap->path) p.clear();
    for (size_t r = fr->begin; r < fr->end; ++r) {
        const Row& row = mRows[r];
        snap->active[size_t(row.agent)] = 1;
        snap->pos[size_t(row.agent)] = row.pos;
        snap->vel[size_t(row.agent)] = row.vel;
        snap->goal[size_t(row.agent)] = row.goal;
    }

    // What the events up to this frame made of everyone's mind and of the scene.
    std::vector<MindSnapshot> minds(n);
    std::vector<std::set<int>> knows(n);
    for (size_t f = 0; f < sc.facts.size(); ++f)
        for (int a : sc.facts[f].knowers) knows[size_t(a)].insert(int(f));
    const MemoryPhrases phrases;
    auto agentName = [&](int i) {
        return fillPhrase(phrases.agent, {{"name", sc.agents[size_t(i)].name}, {"id", std::to_string(sc.agents[size_t(i)].id)}});
    };
    auto remember = [&](int i, HistoryEvent e) {
        std::vector<HistoryEvent>& h = minds[size_t(i)].history;
        h.push_back(std::move(e));
        if (int(h.size()) > sc.params.historyLength) h.erase(h.begin());
    };
    auto indices = [&](const std::vector<int>& ids) {
        std::vector<int> out;
        for (int id : ids)
            if (const int i = sc.findAgent(id); i >= 0) out.push_back(i);
        return out;
    };
    size_t logged = 0;
    int64_t latestDialog = -1;
    std::vector<std::vector<int>> latestGroups;
    snap->counters = Counters{};
    for (const WorldEvent& event : mEvents) {
        // An event of frame F happened while the world stepped from F to F + 1: the
        // snapshot of frame F + 1 is the first to show it.
        if (std::visit([](const auto& x) { return x.frame; }, event) >= frame) break;
        ++logged;
        if (const auto* d = std::get_if<DecisionEvent>(&event)) {
            const int i = sc.findAgent(d->agent);
            if (i < 0) continue;
            snap->steer[size_t(i)] = d->steeringAfter;
            snap->cohesion[size_t(i)] = indices(d->cohesion);
            MindSnapshot& m = minds[size_t(i)];
            m.state = d->state, m.summary = d->summary, m.vision = d->vision, m.reasoning = d->reasoning;
            if (!d->summary.empty()) remember(i, textEntry(d->frame, EventKind::Movement, d->summary, MemorySource::Decision));
            ++snap->counters.decisions;
        } else if (const auto* g = std::get_if<DialogEvent>(&event)) {
            const std::vector<int> members = indices(g->agents);
            if (g->frame != latestDialog) latestDialog = g->frame, latestGroups.clear();
            latestGroups.push_back(members);
            if (!g->talk) continue;
            ++snap->counters.dialogs;
            std::vector<DialogLine> lines;
            std::string text;
            for (const auto& [speaker, words] : g->lines) {
                const int s = sc.findAgent(speaker);
                if (s < 0) continue;
                lines.emplace_back(s, words);
                if (!text.empty()) text += phrases.lineSeparator;
                text += fillPhrase(phrases.line, {{"speaker", agentName(s)}, {"text", words}});
            }
            for (int i : members) {
                minds[size_t(i)].lastDialog = lines;
                minds[size_t(i)].lastDialogFrame = g->frame;
                HistoryEvent talk = talkEntry(g->frame, lines);
                talk.text = text;
                remember(i, std::move(talk));
            }
            for (const FactTold& t : g->factsTold)
                if (const int to = sc.findAgent(t.to), fact = sc.findFact(t.fact); to >= 0 && fact >= 0)
                    knows[size_t(to)].insert(fact);
        } else if (const auto* e = std::get_if<ScenarioEventFired>(&event)) {
            switch (e->kind) {
            case ScenarioEventFired::Environment:
                snap->environmentText = e->text;
                for (size_t i = 0; i < n; ++i)
                    if (snap->active[i]) {
                        HistoryEvent h = surroundingsEntry(e->frame, e->text);
                        h.text = fillPhrase(phrases.surroundings, {{"text", e->text}});
                        remember(int(i), std::move(h));
                    }
                break;
            case ScenarioEventFired::ObjectState:
                if (const int o = sc.findObject(e->object); o >= 0 && size_t(o) < snap->objects.size()) {
                    SceneObject& obj = snap->objects[size_t(o)];
                    obj.state = e->state, obj.position = e->position, obj.elevation = e->elevation, obj.tilt = e->tilt;
                    for (int i : indices(e->witnesses)) {
                        HistoryEvent h = objectChangeEntry(e->frame, o, e->state);
                        h.text = fillPhrase(phrases.objectChange, {{"object", obj.name}, {"kind", obj.kind}, {"state", e->state}});
                        remember(i, std::move(h));
                    }
                }
                break;
            case ScenarioEventFired::Announcement:
                for (int i : indices(e->witnesses)) {
                    HistoryEvent h = announcementEntry(e->frame, -1, e->text, {});
                    h.text = fillPhrase(phrases.announcement, {{"speaker", phrases.someone}, {"text", e->text}});
                    remember(i, std::move(h));
                }
                break;
            case ScenarioEventFired::Location:
                if (const int l = sc.findLocation(e->location); l >= 0 && size_t(l) < snap->locationOpen.size())
                    snap->locationOpen[size_t(l)] = e->open;
                break;
            }
        } else if (std::holds_alternative<MindFailure>(event)) {
            ++snap->counters.mindFailures;
        } else if (std::holds_alternative<ViewFailure>(event)) {
            ++snap->counters.viewFailures;
        }
    }
    // Dialog groups: those of the latest tick, while it is the current one.
    snap->dialogGroups.clear();
    if (latestDialog >= 0 && frame - latestDialog < k) snap->dialogGroups = latestGroups;
    snap->minds.clear();
    for (size_t i = 0; i < n; ++i) {
        minds[i].knows.assign(knows[i].begin(), knows[i].end());
        minds[i].revision = uint64_t(frame) + 1;
        snap->minds.push_back(std::make_shared<const MindSnapshot>(std::move(minds[i])));
    }

    // The log: the events up to this frame, in the chunks a live snapshot has.
    auto book = std::make_shared<LogBook>();
    const size_t full = logged / LogBook::kChunk;
    book->chunks.assign(mChunks.begin(), mChunks.begin() + long(full));
    if (logged % LogBook::kChunk)
        book->chunks.push_back(std::make_shared<const std::vector<WorldEvent>>(
            mEvents.begin() + long(full * LogBook::kChunk), mEvents.begin() + long(logged)));
    snap->log = std::move(book);
    // The metrics series up to this frame.
    auto series = std::make_shared<std::vector<MetricSample>>();
    for (const MetricSample& m : mMetrics) {
        if (m.frame > frame) break;
        series->push_back(m);
    }
    snap->metrics = std::move(series);
    snap->brainStatus = nullptr;
    mLast = std::move(snap);
    return mLast;
}

} // namespace crowd::app

#include "sim/world/runner.h"

#include <algorithm>
#include <chrono>
#include <cstdio>


namespace crowd::sim {

using Clock = std::chrono::steady_clock;

std::unique_ptr<SimRunner> SimRunner::start(std::shared_ptr<const Scenario> scenario,
                                            RunnerOptions options, std::string* error) {
    std::unique_ptr<SimRunner> r(new SimRunner());
    r->mOptions = std::move(options);
    r->mStatus.playing = r->mOptions.playing;
    r->mStatus.speed = r->mOptions.speed;
    r->mStatus.brain = r->mOptions.brainName;
    r->mStatus.schedule = r->mOptions.world.schedule;
    if (!r->rebuild(std::move(scenario), 0, error)) return nullptr;
    r->mStatus.generation = 0;
    r->publish({});
    // The world was built on this thread; from here on only the sim thread touches it.
    r->mThread = std::thread([p = r.get()] { p->loop(); });
    return r;
}

std::unique_ptr<SimRunner> SimRunner::adopt(std::unique_ptr<World> world, RunnerOptions options, std::string* error) {
    if (!world) return *error = "no world to continue", nullptr;
    std::unique_ptr<SimRunner> r(new SimRunner());
    r->mOptions = std::move(options);
    r->mStatus.playing = r->mOptions.playing;
    r->mStatus.speed = r->mOptions.speed;
    r->mStatus.brain = r->mOptions.brainName;
    r->mStatus.schedule = world->options().schedule;
    r->mOptions.world.schedule = world->options().schedule;
    r->mStatus.seed = world->scenario().params.seed;
    world->setViewSource(r->mOptions.views, r->mOptions.viewImages);
    world->setAbortFlag(&r->mAbort);
    r->mScenario = world->scenarioPtr();
    r->mWorld = std::move(world);
    if (r->mOptions.recorder) r->mOptions.recorder->worldBuilt(*r->mWorld);
    r->publish({});
    r->mThread = std::thread([p = r.get()] { p->loop(); });
    return r;
}

SimRunner::~SimRunner() {
    {
        std::lock_guard<std::mutex> lock(mMutex);
        mStop = true;
    }
    mAbort = true;
    mWake.notify_all();
    if (mThread.joinable()) mThread.join();
    if (mOptions.recorder && mWorld) mOptions.recorder->runEnded(*mWorld);
}

void SimRunner::post(Command command) {
    {
        std::lock_guard<std::mutex> lock(mMutex);
        mCommands.push_back(std::move(command));
    }
    mWake.notify_all();
}

// Controls act on the runner, not the world; they travel as commands anyway so that they
// take effect in order with the edits around them.
void SimRunner::play() {
    post({"play", [this](World&) { mStatus.playing = true, mStepsLeft = 0, mRunToFrame = -1; }, true});
}
void SimRunner::pause() {
    post({"pause", [this](World&) { mStatus.playing = false, mStepsLeft = 0, mRunToFrame = -1; }, true});
}
void SimRunner::stepFrames(int frames) {
    post({"step " + std::to_string(frames), [this, frames](World&) {
              mStatus.playing = false;
              mStepsLeft = std::max(frames, 0);
          }, true});
}
void SimRunner::stepToNextTick() {
    post({"step to the next decision tick", [this](World& w) {
              mStatus.playing = false;
              const int k = w.scenario().params.decisionInterval;
              const int64_t f = w.state().frame;
              // A tick runs inside the step that starts at frame t; stop right after it.
              mRunToFrame = w.scenario().params.decisionStagger ? f + 1 : (f / k + 1) * k + 1;
          }, true});
}
void SimRunner::setSpeed(double speed) {
    post({"speed", [this, speed](World&) { mStatus.speed = speed <= 0 ? 0.0 : std::clamp(speed, 0.1, 10.0); }, true});
}
void SimRunner::reset(std::optional<uint64_t> seed) {
    post({"reset", [this, seed](World& w) {
              std::string error;
              Intervention i;
              i.kind = Intervention::Kind::Reset;
              i.seed = seed.value_or(mStatus.seed);
              const int64_t frame = w.state().frame;
              const std::shared_ptr<const Scenario> before = mScenario;
              if (!rebuild(mScenario, i.seed, &error, [&] { record(frame, i, *before); })) mStatus.lastError = error;
          }, true});
}
void SimRunner::load(std::shared_ptr<const Scenario> scenario) {
    post({"load scenario", [this, scenario](World& w) {
              std::string error;
              Intervention i;
              i.kind = Intervention::Kind::Load;
              i.scenario = scenario;
              const int64_t frame = w.state().frame;
              const std::shared_ptr<const Scenario> before = mScenario;
              if (!rebuild(scenario, scenario->params.seed, &error, [&] { record(frame, i, *before); }))
                  mStatus.lastError = error;
          }, true});
}
void SimRunner::edit(std::shared_ptr<const Scenario> scenario, std::string what) {
    const uint64_t seq = ++mLatestEdit;
    post({"edit: " + what, [this, scenario, seq, what](World& w) {
              // Each edit is a whole version: when a newer one is already queued (a drag
              // sends one per UI frame), this one is skipped and the newer carries it.
              if (seq != mLatestEdit.load()) return;
              std::string error;
              EditReport r;
              Intervention i;
              i.kind = Intervention::Kind::Edit;
              i.what = what;
              i.scenario = scenario;
              if (!applyIntervention(w, i, &error, &r)) {
                  mStatus.lastError = "edit not applied: " + error;
                  return;
              }
              record(w.state().frame, i, *scenario);
              mScenario = scenario;
              ++mStatus.edits;
              mStatus.lastEditReport = r;
              char b[160];
              if (r.rebaked)
                  std::snprintf(b, sizeof b, "navmesh rebaked in %.1f ms (%d polygons); %d agents replan", r.rebakeMs,
                                r.polygons, r.replans);
              else
                  std::snprintf(b, sizeof b, "applied; %d agents replan", r.replans);
              mStatus.lastEdit = b;
              if (r.droppedRequests > 0)
                  mStatus.lastEdit += "; " + std::to_string(r.droppedRequests) + " pending decisions dropped";
          }});
}
void SimRunner::inject(ScheduledEvent event) {
    post({"inject event", [this, event](World& w) {
              std::string error;
              Intervention i;
              i.kind = Intervention::Kind::Inject;
              i.event = event;
              if (!applyIntervention(w, i, &error)) mStatus.lastError = "event not injected: " + error;
              else record(w.state().frame, i, w.scenario());
          }});
}
void SimRunner::intervene(Intervention i) {
    std::string what = i.what.empty() ? interventionKindName(i.kind) : i.what;
    post({std::move(what), [this, i = std::move(i)](World& w) {
              std::string error;
              if (!isWorldIntervention(i.kind) || i.kind == Intervention::Kind::Edit || i.kind == Intervention::Kind::Inject) {
                  mStatus.lastError = std::string(interventionKindName(i.kind)) + ": use the runner's own command";
                  return;
              }
              if (!applyIntervention(w, i, &error)) mStatus.lastError = i.what + " not applied: " + error;
              else record(w.state().frame, i, w.scenario());
          }});
}
void SimRunner::setBrain(std::string name, BrainFactory factory, std::string recordDir) {
    post({"brain " + name, [this, name, factory, recordDir](World& w) {
              std::unique_ptr<Brain> b = factory ? factory(w.scenario(), mStatus.seed) : nullptr;
              if (factory && !b) {
                  // A mind that fails to start (a record it cannot write, ...) leaves the run
                  // with the one it had, and says so.
                  mStatus.lastError = "the " + name + " mind failed to start; the run keeps the " + mStatus.brain + " mind";
                  return;
              }
              mOptions.brain = factory;
              mOptions.brainName = name;
              mStatus.brain = name;
              w.setBrain(std::move(b));
              Intervention i;
              i.kind = Intervention::Kind::Brain;
              i.text = name;
              i.record = recordDir;
              record(w.state().frame, i, w.scenario());
          }, true});
}
void SimRunner::setSchedule(Schedule schedule) {
    post({"schedule", [this, schedule](World& w) {
              const WorldOptions before = mOptions.world;
              mOptions.world.schedule = schedule;
              std::string error;
              Intervention i;
              i.kind = Intervention::Kind::Schedule;
              i.schedule = schedule;
              const int64_t frame = w.state().frame;
              const std::shared_ptr<const Scenario> current = mScenario;
              if (!rebuild(mScenario, mStatus.seed, &error, [&] { record(frame, i, *current); })) {
                  mOptions.world = before; // the old world, and its schedule, run on
                  mStatus.lastError = error;
                  return;
              }
              mStatus.schedule = schedule;
          }, true});
}

void SimRunner::setViewSource(std::shared_ptr<ViewSource> views, bool images) {
    post({"view source", [this, views, images](World& w) {
              mOptions.views = views;
              mOptions.viewImages = images;
              w.setViewSource(views, images);
          }, true});
}

void SimRunner::record(int64_t frame, const Intervention& i, const Scenario& current) {
    if (mOptions.recorder) mOptions.recorder->intervened(frame, i, current);
}

bool SimRunner::rebuild(std::shared_ptr<const Scenario> scenario, uint64_t seed, std::string* error,
                        const std::function<void()>& recordIt) {
    std::shared_ptr<const Scenario> sc = scenario;
    if (seed != 0 && seed != scenario->params.seed) {
        auto copy = std::make_shared<Scenario>(*scenario);
        copy->params.seed = seed;
        sc = std::move(copy);
    }
    auto world = World::create(sc, error, mOptions.world);
    if (!world) return false; // the old world keeps running
    world->setViewSource(mOptions.views, mOptions.viewImages);
    std::string brainError;
    if (mOptions.brain) {
        world->setBrain(mOptions.brain(*sc, sc->params.seed));
        if (!world->brain()) brainError = "the " + mOptions.brainName + " mind failed to start; the new run has none";
    }
    world->setAbortFlag(&mAbort);
    // The intervention that made it goes on record before the new world's first frame.
    if (recordIt) recordIt();
    mWorld = std::move(world);
    mScenario = scenario;
    mStatus.seed = sc->params.seed;
    ++mStatus.generation;
    mStatus.lastError = brainError;
    mStepsLeft = 0;
    mRunToFrame = -1;
    mStatus.waitingAnswers = 0;
    mStatus.waitingSeconds = 0;
    // Edits held for the old world's tick were made against it: the new world starts from
    // its scenario, and a reset means "start over".
    mHeld.clear();
    mBuilder.reset();
    if (mOptions.recorder) mOptions.recorder->worldBuilt(*mWorld);
    return true;
}

void SimRunner::publish(std::vector<WorldEvent>&& lines) {
    if (mOptions.recorder) mOptions.recorder->logged(lines);
    auto snap = mBuilder.build(*mWorld, mStatus, std::move(lines));
    {
        std::lock_guard<std::mutex> lock(mMutex);
        mSnapshot = std::move(snap);
    }
    mPublished.notify_all();
}

std::shared_ptr<const Snapshot> SimRunner::snapshot() const {
    std::lock_guard<std::mutex> lock(mMutex);
    return mSnapshot;
}

std::shared_ptr<const Snapshot> SimRunner::waitFor(const std::function<bool(const Snapshot&)>& pred,
                                                   double timeoutSeconds) const {
    const auto until = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                          std::chrono::duration<double>(timeoutSeconds));
    std::unique_lock<std::mutex> lock(mMutex);
    mPublished.wait_until(lock, until, [&] { return mSnapshot && pred(*mSnapshot); });
    return mSnapshot;
}

void SimRunner::loop() {
    std::deque<Command> commands;
    std::vector<WorldEvent> lines;
    Clock::time_point nextFrame = Clock::now();
    Clock::time_point fpsWindow = Clock::now();
    int framesInWindow = 0;
    for (;;) {
        {
            std::lock_guard<std::mutex> lock(mMutex);
            if (mStop) return;
            commands.swap(mCommands);
        }
        const bool hadCommands = !commands.empty();
        const uint64_t generation = mStatus.generation;
        // Edits held behind a lockstep wait go first once the tick is applied, in order.
        if (!mWorld->awaitingAnswers() && !mHeld.empty()) {
            for (Command& c : commands) mHeld.push_back(std::move(c));
            commands.swap(mHeld);
            mHeld.clear();
        }
        for (Command& c : commands) {
            if (mWorld->awaitingAnswers() && !c.control) {
                mHeld.push_back(std::move(c));
                continue;
            }
            if (c.apply) c.apply(*mWorld);
            ++mStatus.commandsApplied;
            lines.push_back(CommandApplied{mWorld->state().frame, c.what});
        }
        commands.clear();
        if (mStatus.generation != generation) lines.clear(); // a new world: its log starts empty
        mStatus.heldCommands = int(mHeld.size());

        const int64_t frame = mWorld->state().frame;
        if (mOptions.stopAtFrame >= 0 && frame >= mOptions.stopAtFrame && mStatus.playing) mStatus.playing = false;
        const bool run = mStatus.playing || mStepsLeft > 0 || (mRunToFrame >= 0 && frame < mRunToFrame);
        if (!run) {
            mRunToFrame = -1;
            if (hadCommands) {
                mWorld->drainLog(lines);
                publish(std::move(lines));
                lines.clear();
            }
            std::unique_lock<std::mutex> lock(mMutex);
            mWake.wait(lock, [&] { return mStop || !mCommands.empty(); });
            nextFrame = Clock::now();
            continue;
        }
        // A frame resumed after a lockstep wait is not paced again: it started on time.
        if (mStatus.playing && mStatus.speed > 0 && !mWorld->awaitingAnswers()) {
            const Clock::time_point now = Clock::now();
            if (now < nextFrame) {
                std::unique_lock<std::mutex> lock(mMutex);
                mWake.wait_until(lock, nextFrame, [&] { return mStop || !mCommands.empty(); });
                continue;
            }
            const auto dt = std::chrono::duration<double>(1.0 / (mWorld->scenario().params.fps * mStatus.speed));
            // Fall behind by at most a few frames rather than racing to catch up.
            nextFrame = std::max(nextFrame + std::chrono::duration_cast<Clock::duration>(dt),
                                 now - std::chrono::duration_cast<Clock::duration>(dt * 4));
        }
        if (mWorld->tryStep() == World::StepResult::Waiting) {
            // The tick waits for answers: keep taking commands and show the wait, a few
            // times a second, without spinning.
            const Clock::time_point now = Clock::now();
            if (mStatus.waitingAnswers == 0) mWaitStart = now, mLastWaitPublish = now - std::chrono::seconds(1);
            mStatus.waitingAnswers = std::max(1, mWorld->pendingDecisions());
            mStatus.waitingSeconds = std::chrono::duration<double>(now - mWaitStart).count();
            if (now - mLastWaitPublish >= std::chrono::milliseconds(100)) {
                mLastWaitPublish = now;
                mWorld->drainLog(lines);
                publish(std::move(lines));
                lines.clear();
            }
            std::unique_lock<std::mutex> lock(mMutex);
            mWake.wait_for(lock, std::chrono::milliseconds(2), [&] { return mStop || !mCommands.empty(); });
            continue;
        }
        mStatus.waitingAnswers = 0;
        mStatus.waitingSeconds = 0;
        if (mOptions.recorder) mOptions.recorder->frameDone(*mWorld);
        if (mStepsLeft > 0) --mStepsLeft;
        ++framesInWindow;
        const Clock::time_point now = Clock::now();
        const double window = std::chrono::duration<double>(now - fpsWindow).count();
        if (window >= 1.0) {
            mStatus.achievedFps = framesInWindow / window;
            framesInWindow = 0;
            fpsWindow = now;
        }
        mWorld->drainLog(lines);
        publish(std::move(lines));
        lines.clear();
    }
}

} // namespace crowd::sim

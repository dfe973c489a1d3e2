#include "app/gui/app.h"

#include <glad/gl.h>

#include <GLFW/glfw3.h>
#include <imgui.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "app/gui/automation.h"
#include "app/gui/autosave.h"
#include "app/gui/camera_control.h"
#include "app/gui/inspector_images.h"
#include "app/gui/input.h"
#include "app/gui/minds.h"
#include "app/gui/run_folder.h"
#include "app/gui/panels_host.h"
#include "app/data_dir.h"
#include "app/playback.h"
#include "app/replay.h"
#include "app/gui/timing.h"
#include "app/gui/viewport.h"
#include "app/gui/viewport_scene.h"
#include "render/render_scene.h"
#include "render/renderer.h"
#include "sim/world/runner.h"
#include "ui/editor.h"
#include "ui/panels.h"

namespace crowd::app {

namespace fs = std::filesystem;
using namespace crowd::sim;

App::App(GLFWwindow* window, GuiOptions options, std::shared_ptr<const Scenario> scenario)
    : mWindow(window), mOptions(std::move(options)) {
    start(std::move(scenario));
}

App::~App() {
    mRunner.reset(); // first: its world may wait on the minds' view thread
    mMinds.reset();
    mImages.reset();
}

// The parts, in the order they depend on each other. A part that fails sets the status and
// the rest are still made, so the exit report reads as after any session; the loop then
// does not run.
void App::start(std::shared_ptr<const Scenario> scenario) {
    std::string error;
    mViewport = std::make_unique<Viewport>();
    if (!mViewport->init(&error)) {
        std::fprintf(stderr, "crowdsim gui: %s\n", error.c_str());
        mStatus = 1;
    }
    mUi = std::make_unique<ui::UiState>();
    mMinds = std::make_unique<Minds>(mWindow, mGlLock, mOptions);
    RunnerOptions ro;
    mMinds->configure(ro, *mUi);
    ro.speed = mOptions.smokePng.empty() ? mOptions.speed : 0;
    if (!mOptions.smokePng.empty()) ro.stopAtFrame = mOptions.smokeFrames;
    ro.world.schedule = mOptions.realtime ? Schedule::Realtime : Schedule::Lockstep;
    // The editor works on its own document of the scene; the run starts on that very
    // version (one shared scenario) and then gets each valid edited one.
    mEditor = std::make_unique<ui::EditorState>();
    ui::editorInit(*mEditor, *scenario, mOptions.scenario);
    if (auto same = mEditor->doc.valid()) scenario = same;
    // A session that crashed left its unsaved scene: offer it back (not in a smoke run, whose
    // picture must show the scene it was given).
    mAutosave = std::make_unique<Autosave>();
    if (mOptions.smokePng.empty() && Autosave::findOrphan(&mEditor->recoveryFile, &mEditor->recoveryScene))
        mEditor->offerRecovery = true;
    // Every session is a run folder: what `crowdsim run` writes, plus its interventions.
    mRecord = std::make_shared<RunFolder>(mOptions.out, mOptions.scenario, ro.brainName, ro.world.schedule, ro.world.threads);
    ro.recorder = mRecord;
    if (!mStatus) mRunner = SimRunner::start(scenario, ro, &error);
    if (mRunner) mUi->message(0, "recording this run into " + mOptions.out + "/");
    if (!mStatus && !mRunner) {
        std::fprintf(stderr, "crowdsim gui: %s\n", error.c_str());
        mStatus = 1;
    }
    showOverlays(mOptions.show, *mUi);
    mAutomation = std::make_unique<Automation>(mOptions);
    if (!mAutomation->load(&error)) {
        std::fprintf(stderr, "crowdsim gui: %s\n", error.c_str());
        mStatus = 2;
    }
    if (!mOptions.script.empty()) mEditor->items.recording = true;
    mCamera = std::make_unique<CameraControl>();
    mCamera->frame(scenario->bounds);
    mScene = std::make_unique<ViewportScene>();
    mImages = std::make_unique<InspectorImages>(mWindow, mGlLock, *mUi);
    mViewScale = std::make_unique<ViewScale>(mOptions.renderScale);
    mInput = std::make_unique<ViewportInput>();
    mPanels = std::make_unique<PanelsHost>(mOptions.brain != "rule" && mOptions.brain != "none", !mOptions.smokePng.empty(),
                                           !mOptions.smokePng.empty() || !mOptions.script.empty());
    mClock = std::make_unique<FrameClock>();
    mClock->start();
    if (!mOptions.play.empty()) mUi->playback.openRequest = mOptions.play;
}

int App::run() {
    while (!mStatus && !glfwWindowShouldClose(mWindow))
        if (!frame()) break;
    printExitReport();
    mAutosave->discard(); // a clean exit: nothing to recover
    if (mStatus == 0) { // the window's size and layout, for the next start
        int w = 0, h = 0;
        glfwGetWindowSize(mWindow, &w, &h);
        mPanels->saveLayout(w, h, *mEditor);
    }
    // Ending the run writes its folder's summary.json (the minds' views still run: the
    // runner goes first, as in the destructor).
    mRunner.reset();
    if (mRecord && !mRecord->error().empty())
        std::fprintf(stderr, "crowdsim gui: the run folder is incomplete: %s\n", mRecord->error().c_str());
    else if (mRecord)
        std::printf("crowdsim gui: run recorded in %s/ (crowdsim replay %s simulates it again)\n",
                    mRecord->folder().c_str(), mRecord->folder().c_str());
    return mStatus;
}

// One UI frame; false when the session ends.
bool App::frame() {
    glfwPollEvents();
    mClock->beginFrame(mUi->fps);
    if (mOptions.quitAfter > 0 && mClock->secondsRunning() > mOptions.quitAfter) return false;
    updatePlayback(mClock->frameMs().empty() ? 1.0 / 60 : mClock->frameMs().back() / 1000.0);
    const std::shared_ptr<const Snapshot> snapPtr =
        mPlayback ? mPlayback->at(int64_t(mUi->playback.frame)) : mRunner->snapshot();
    const Snapshot& snap = *snapPtr;
    ui::followEdits(snap, *mUi); // before anything reads an agent index
    mMinds->update(*mRunner, *snap.scenario, *mUi);
    mAutomation->select(snap, mClock->frames(), *mUi);
    const WindowSize size = windowSize();
    if (size.fbWidth <= 0 || size.fbHeight <= 0) { // minimized: nothing to draw
        glfwWaitEvents();
        return true;
    }
    // The camera centres its picture on the part of the window the panels leave free.
    mCamera->setView(mPanels->viewArea(float(size.width), float(size.height), *mUi, *mEditor));
    mCamera->keepFramed(snap.scenario->bounds);
    std::unique_lock<std::mutex> gl(mGlLock);
    beginImGuiFrame(snap, size);
    const Pointer pointer = mInput->mouse(size, *mCamera, *mEditor, *mUi);
    mCamera->track(snap, *mUi);
    mClock->startStages();
    mImages->update(snapPtr, mClock->frameStart(), *mUi);
    mClock->lap(FrameClock::kView);
    float scale = 1;
    if (!drawView(snap, size, &scale)) return false;
    drawPanels(snap, size);
    if (!mEditor->recoveryDone.empty()) Autosave::remove(mEditor->recoveryDone), mEditor->recoveryDone.clear();
    mAutosave->update(mEditor->doc, mClock->secondsRunning());
    finishDraw(snap, size, pointer, scale);
    if (mEditor->quitRequested && mAutomation->fuzzing()) mEditor->quitRequested = false; // random clicks reach Quit too
    if (!mAutomation->afterFrame(snap, *mUi, size, &mStatus) || mEditor->quitRequested) return false;
    confirmClose();
    updateTitle();
    glfwSwapBuffers(mWindow);
    gl.unlock();
    mClock->lap(FrameClock::kSwap);
    mClock->endFrame();
    return true;
}

WindowSize App::windowSize() const {
    WindowSize s;
    glfwGetFramebufferSize(mWindow, &s.fbWidth, &s.fbHeight);
    glfwGetWindowSize(mWindow, &s.width, &s.height);
    return s;
}

void App::beginImGuiFrame(const Snapshot& snap, const WindowSize& size) {
    ImGui_ImplOpenGL3_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    mAutomation->feed(*mCamera, size, (long long)snap.frame, (long long)snap.agentCount(), mEditor->items);
    ImGui::NewFrame();
}

// The 3D view at this frame's resolution (`scale`), and the tooltip of what the mouse is
// over; false (with the status set) when its framebuffer cannot be made.
bool App::drawView(const Snapshot& snap, const WindowSize& size, float* scale) {
    const render::Camera camera = mCamera->camera();
    const render::RenderScene scene = mScene->build(snap, *mUi, *mEditor, *mCamera);
    if (mOptions.smokePng.empty()) mViewScale->adapt(mClock->frameMs(), mClock->frames());
    *scale = mViewScale->scale();
    const int rw = std::max(1, int(std::lround(size.fbWidth * *scale)));
    const int rh = std::max(1, int(std::lround(size.fbHeight * *scale)));
    std::string error;
    if (!mViewport->resize(rw, rh, &error)) {
        std::fprintf(stderr, "crowdsim gui: %s\n", error.c_str());
        mStatus = 1;
        return false;
    }
    mClock->lap(FrameClock::kBuild);
    mViewport->draw(scene, camera, *scale, snap.agentCount());
    mPanels->tooltip(snap, *mUi);
    mClock->lap(FrameClock::kDraw);
    glViewport(0, 0, size.fbWidth, size.fbHeight);
    return true;
}

void App::drawPanels(const Snapshot& snap, const WindowSize& size) {
    mPanels->menuBar(*snap.scenario, *mEditor, *mUi, *mViewScale);
    if (!mPlayback) ViewportInput::shortcuts(snap, *mRunner, *mUi);
    mPanels->windows(snap, *mRunner, *mUi, *mEditor, float(size.width), float(size.height));
    mPanels->viewReadout(*mEditor, *mUi, render::freeRect(mCamera->area()));
    mPanels->viewLegend(snap, *mUi, render::freeRect(mCamera->area()));
    ImGui::Render();
    mClock->lap(FrameClock::kPanels);
}

// After the panels are built: picking in this frame's 3D view, the view on the window
// except under the panels, then the panels.
void App::finishDraw(const Snapshot& snap, const WindowSize& size, const Pointer& pointer, float scale) {
    mInput->pick(pointer, *mViewport, scale, mClock->frames(), snap, *mEditor, *mUi);
    mViewport->composite(size.fbWidth, size.fbHeight, ui::opaqueWindowRects(size.scaleX(), size.scaleY(), size.fbHeight),
                         scale < 1.0f);
    mClock->lap(FrameClock::kDraw);
    ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
    mClock->countTriangles(ImGui::GetDrawData()->TotalIdxCount / 3);
    mClock->lap(FrameClock::kImgui);
}

void App::updatePlayback(double frameSeconds) {
    ui::PlaybackUi& pb = mUi->playback;
    if (!pb.openRequest.empty()) {
        std::string error;
        auto opened = Playback::open(pb.openRequest, &error);
        if (!opened) {
            mUi->message(2, "cannot play " + pb.openRequest + ": " + error);
        } else {
            mPlayback = std::move(opened);
            mRunner->pause(); // the live run waits behind the record
            pb = ui::PlaybackUi{};
            pb.active = true;
            pb.folder = mPlayback->folder();
            pb.first = mPlayback->firstFrame();
            pb.last = mPlayback->lastFrame();
            pb.frame = double(pb.first);
            pb.fps = mPlayback->fps();
            pb.markers = mPlayback->eventFrames();
            pb.openPath = mPlayback->folder();
            mUi->selected = -1;
            mUi->message(0, "playing back " + pb.folder + " (frames " + std::to_string(pb.first) + "-" +
                                std::to_string(pb.last) + ", nothing simulated)");
        }
        pb.openRequest.clear();
    }
    if (!mPlayback) return;
    if (pb.closeRequested) {
        mPlayback.reset();
        const std::string path = pb.openPath;
        pb = ui::PlaybackUi{};
        pb.openPath = path;
        mUi->selected = -1;
        mUi->message(0, "back to the live run (paused)");
        return;
    }
    if (pb.continueRequested) {
        pb.continueRequested = false;
        continueFromPlayback();
        return;
    }
    if (pb.playing) {
        // A long stall (a window drag) does not jump far ahead.
        pb.frame += std::min(frameSeconds, 0.25) * pb.speed * pb.fps;
        if (pb.frame >= double(pb.last)) pb.frame = double(pb.last), pb.playing = false;
    }
    pb.frame = std::clamp(pb.frame, double(pb.first), double(pb.last));
}

void App::continueFromPlayback() {
    ui::PlaybackUi& pb = mUi->playback;
    const int64_t frame = int64_t(pb.frame);
    const std::string from = fs::absolute(mPlayback->folder()).lexically_normal().string();
    // The record simulated again to the shown frame (exact in lockstep), on this thread: a
    // few seconds at most for the paper's scenes; the window waits meanwhile.
    std::unique_ptr<World> world;
    RecordedRun run;
    std::string error;
    if (!rerunRecord(from, dataPath("prompts"), frame, RerunSink{}, &world, &run, nullptr, &error)) {
        mUi->message(2, "cannot continue from frame " + std::to_string(frame) + ": " + error);
        return;
    }
    RunnerOptions ro;
    mMinds->configure(ro, *mUi);
    ro.speed = mOptions.speed;
    ro.world = world->options();
    // Beside the session's own run folder, named after the frame it starts from.
    const std::string out = mOptions.out + "-from-" + std::to_string(frame);
    auto record = std::make_shared<RunFolder>(out, (fs::path(from) / "scenario.json").string(), ro.brainName,
                                              ro.world.schedule, ro.world.threads);
    record->continuesFrom(from, frame);
    ro.recorder = record;
    // The world keeps the record's mind when the app runs the same kind (the rule brain
    // goes on from its state, exactly); a recorded language model is replaced by the app's.
    const bool sameMind = run.brain == ro.brainName && (run.brain == "rule" || run.brain == "none");
    std::unique_ptr<SimRunner> next = SimRunner::adopt(std::move(world), ro, &error);
    if (!next) {
        mUi->message(2, "cannot continue: " + error);
        return;
    }
    mRunner = std::move(next); // the live run ends here and writes its summary
    if (mRecord && !mRecord->error().empty()) mUi->message(2, "the previous run folder is incomplete: " + mRecord->error());
    if (!sameMind) mRunner->setBrain(ro.brainName, ro.brain);
    mRecord = record;
    // The editor holds the continued run's scene from now on, as an untitled document.
    ui::editorInit(*mEditor, *mRunner->snapshot()->scenario, "");
    mPlayback.reset();
    pb = ui::PlaybackUi{};
    mUi->selected = -1;
    mUi->message(0, "continuing " + from + " from frame " + std::to_string(frame) + " (paused), recording into " + out + "/");
}

// Closing the window with unsaved edits asks first (not in scripted runs).
void App::confirmClose() {
    const bool scripted = !mOptions.script.empty() || !mOptions.smokePng.empty() || mOptions.quitAfter != 0;
    if (!glfwWindowShouldClose(mWindow) || !mEditor->doc.dirty() || scripted) return;
    glfwSetWindowShouldClose(mWindow, GLFW_FALSE);
    mEditor->pendingAfterPrompt = "quit";
    mEditor->promptUnsaved = true;
}

void App::updateTitle() {
    const ui::EditorState& ed = *mEditor;
    const std::string name = ed.doc.path().empty() ? std::string("untitled") : fs::path(ed.doc.path()).filename().string();
    const std::string want = "crowdsim - " + name + (ed.doc.dirty() ? " *" : "");
    if (want == mTitle) return;
    glfwSetWindowTitle(mWindow, want.c_str());
    mTitle = want;
}

// Frame times, then what the editor holds and what the run did at exit (scripts and their
// tests read it).
void App::printExitReport() const {
    if (mPlayback) {
        // What the played-back record showed last (the GUI tests read it).
        const std::shared_ptr<const Snapshot> shown = mPlayback->at(int64_t(mUi->playback.frame));
        int fired = 0, changed = 0;
        for (size_t i = 0; i < shown->log->size(); ++i) fired += std::holds_alternative<sim::ScenarioEventFired>(shown->log->at(i));
        for (size_t o = 0; o < shown->objects.size(); ++o) changed += shown->objects[o].state != shown->scenario->objects[o].state;
        std::printf("crowdsim gui: playback of %s at frame %lld of %lld-%lld: %zu events logged, %d scenario events, "
                    "%d objects changed\n",
                    mPlayback->folder().c_str(), (long long)shown->frame, (long long)mPlayback->firstFrame(),
                    (long long)mPlayback->lastFrame(), shown->log->size(), fired, changed);
    }
    const std::shared_ptr<const Snapshot> last = mRunner ? mRunner->snapshot() : nullptr;
    mClock->report(last ? last->agentCount() : size_t(0), last ? (long long)last->frame : 0LL, mViewScale->scale());
    std::printf("crowdsim gui: camera: %s\n", mCamera->describe().c_str());
    // The status line's latest messages, oldest first (what a user saw last).
    const auto& messages = mUi->messages;
    for (size_t i = messages.size() > 5 ? messages.size() - 5 : 0; i < messages.size(); ++i)
        std::printf("crowdsim gui: message: %s\n", messages[i].second.c_str());
    const ui::EditorState& ed = *mEditor;
    std::printf("crowdsim gui: scene %s: %zu agents, %s\n", ed.doc.path().empty() ? "untitled" : ed.doc.path().c_str(),
                ed.doc.current().agents.size(), ed.doc.dirty() ? "unsaved changes" : "saved");
    if (!last) return;
    int events = 0, injected = 0;
    for (size_t i = 0; i < last->log->size(); ++i) {
        const auto* fired = std::get_if<sim::ScenarioEventFired>(&last->log->at(i));
        if (!fired) continue;
        ++events;
        injected += fired->injected;
    }
    const int selected = mUi->selected;
    std::printf("crowdsim gui: run at frame %lld: %d scenario events (%d injected), %lld edits applied; "
                "brain %s, %s schedule, selected %s\n",
                (long long)last->frame, events, injected, (long long)last->status.edits, last->status.brain.c_str(),
                last->status.schedule == Schedule::Realtime ? "realtime" : "lockstep",
                selected >= 0 && selected < int(last->agentCount()) ? ui::agentLabel(*last->scenario, selected).c_str()
                                                                    : "none");
    // What the view's legend said last, so scripts can check the colouring a user chose.
    std::string legend;
    for (const render::LegendEntry& e : viewLegendEntries(*last, *mUi))
        if (!e.ring) legend += (legend.empty() ? "" : "; ") + e.label;
    std::printf("crowdsim gui: colours: %s\n", legend.c_str());
}

} // namespace crowd::app

// The desktop app (DESIGN §8, §10): a GLFW window with the renderer and the ImGui panels.
// Threads: this main thread runs GLFW, ImGui and the window's GL context; the simulation
// runs on the SimRunner's thread and is only ever seen through its snapshots; a mind's
// network traffic runs on that mind's own worker. The UI never waits for the simulation.
//
// The inspector's first-person view is rendered on a view thread in a hidden window's GL
// context (app/view_worker.h). (The glad loader's function pointers are process-wide, so
// the app does not mix in an OSMesa context: both contexts come from the window's driver.)
#include <glad/glad.h>

#include <GLFW/glfw3.h>
#include <imgui.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <mutex>
#include <thread>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <string>
#include <vector>

#include "app/commands.h"
#include "app/gui/automation.h"
#include "app/gui/camera_control.h"
#include "app/gui/input.h"
#include "app/gui/inspector_images.h"
#include "app/gui/minds.h"
#include "app/gui/panels_host.h"
#include "app/gui/viewport.h"
#include "app/gui/viewport_scene.h"
#include "app/gui/timing.h"
#include "app/gui/options.h"
#include "app/llm_cli.h"
#include "app/view_worker.h"
#include "app/vision_worker.h"
#include "render/composite.h"
#include "render/image.h"
#include "llm/llm_brain.h"
#include "render/renderer.h"
#include "render/snapshot_scene.h"
#include "sim/perception/perception.h"
#include "sim/minds/rule_brain.h"
#include "sim/world/runner.h"
#include "ui/editor.h"
#include "ui/panels.h"

namespace crowd::app {

namespace fs = std::filesystem;
using namespace crowd::sim;

namespace {

bool haveDisplay() {
    const char* x = std::getenv("DISPLAY");
    const char* w = std::getenv("WAYLAND_DISPLAY");
    return (x && *x) || (w && *w);
}

int headlessFallback(const std::string& scenario, const std::string& why) {
    std::printf("crowdsim: %s; running %s headless instead (crowdsim run).\n", why.c_str(), scenario.c_str());
    std::fflush(stdout);
    std::vector<std::string> args = {scenario, "--frames", "6000"};
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    return runCommand(int(argv.size()), argv.data());
}

void glfwError(int code, const char* text) { std::fprintf(stderr, "crowdsim gui: GLFW error %d: %s\n", code, text); }

} // namespace

int guiCommand(int argc, char** argv) {
    GuiOptions o;
    if (!parseGuiOptions(argc, argv, &o)) return 2;

    ScenarioLoad load = loadScenarioFile(o.scenario);
    if (!load.ok) {
        for (const auto& e : load.errors) std::fprintf(stderr, "%s\n", e.text().c_str());
        return 1;
    }
    auto scenario = std::make_shared<const Scenario>(std::move(load.scenario));

    if (!haveDisplay()) return headlessFallback(o.scenario, "no display (DISPLAY is not set)");
    glfwSetErrorCallback(glfwError);
    if (!glfwInit()) return headlessFallback(o.scenario, "the display cannot be opened");
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
    // No depth or stencil on the window: the 3D view has its own depth (in its framebuffer),
    // and a window depth buffer keeps llvmpipe off its fast path for 2D work (the
    // composite of the 3D view; it needs a lone colour buffer).
    glfwWindowHint(GLFW_DEPTH_BITS, 0);
    glfwWindowHint(GLFW_STENCIL_BITS, 0);
    GLFWwindow* window = glfwCreateWindow(o.width, o.height, ("crowdsim - " + scenario->name).c_str(), nullptr, nullptr);
    if (!window) {
        glfwTerminate();
        return headlessFallback(o.scenario, "no OpenGL 3.3 core context on this display");
    }
    glfwMakeContextCurrent(window);
    glfwSwapInterval(o.smokePng.empty() ? 1 : 0);
    if (!gladLoadGLLoader(reinterpret_cast<GLADloadproc>(glfwGetProcAddress))) {
        std::fprintf(stderr, "crowdsim gui: cannot load OpenGL functions\n");
        glfwDestroyWindow(window);
        glfwTerminate();
        return 1;
    }

    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    ImGuiIO& io = ImGui::GetIO();
    io.IniFilename = nullptr; // layouts are not written into the user's working folder
    const char* font = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";
    if (fs::exists(font)) {
        // Glyphs rasterized at the size they are shown, on whole pixels: the atlas can then be
        // sampled nearest (below) with no loss.
        ImFontConfig config;
        config.OversampleH = config.OversampleV = 1;
        config.PixelSnapH = true;
        io.Fonts->AddFontFromFileTTF(font, 15.0f, &config);
    }
    ImGui::StyleColorsDark();
    ImGui_ImplGlfw_InitForOpenGL(window, true);
    ImGui_ImplOpenGL3_Init("#version 330 core");
    // On a software renderer the panels' pixels are a third of a frame's work:
    // - opaque windows, so the 3D view is not composited under them (opaqueWindowRects);
    // - the font atlas sampled nearest (cheaper than bilinear): glyphs are drawn at 1:1 on
    //   whole pixels, so they look the same; lines are then anti-aliased by geometry.
    ui::setOpaqueWindows();
    ImGui::GetStyle().AntiAliasedLinesUseTex = false;
    int fbWidth = 0, fbHeight = 0, winWidth = 0, winHeight = 0;
    glfwGetFramebufferSize(window, &fbWidth, &fbHeight);
    glfwGetWindowSize(window, &winWidth, &winHeight);
    const bool oneToOne = fbWidth == winWidth && fbHeight == winHeight; // else (HiDPI) glyphs are scaled: keep bilinear
    if (ImGui_ImplOpenGL3_CreateDeviceObjects() && io.Fonts->TexID && oneToOne) {
        glBindTexture(GL_TEXTURE_2D, GLuint(intptr_t(io.Fonts->TexID)));
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
        glBindTexture(GL_TEXTURE_2D, 0);
    }

    int status = 0;
    {
        Viewport viewport;
        std::string error;
        if (!viewport.init(&error)) {
            std::fprintf(stderr, "crowdsim gui: %s\n", error.c_str());
            status = 1;
        }
        // This thread holds glLock for each frame's GL calls, from the first to the swap, and
        // lets go between frames: the view threads draw then (see ViewWorker). Declared
        // before the workers, so it outlives them.
        std::mutex glLock;
        ui::UiState ui;
        auto minds = std::make_unique<Minds>(window, glLock, o);
        RunnerOptions ro;
        minds->configure(ro, ui);
        ro.speed = o.smokePng.empty() ? o.speed : 0;
        if (!o.smokePng.empty()) ro.stopAtFrame = o.smokeFrames;
        ro.world.schedule = o.realtime ? Schedule::Realtime : Schedule::Lockstep;
        // The editor works on its own document of the scene; the run starts on that very
        // version (one shared scenario) and then gets each valid edited one.
        auto editor = std::make_unique<ui::EditorState>();
        ui::EditorState& ed = *editor;
        ui::editorInit(ed, *scenario, o.scenario);
        if (auto same = ed.doc.valid()) scenario = same;
        std::unique_ptr<SimRunner> runner = status ? nullptr : SimRunner::start(scenario, ro, &error);
        if (!status && !runner) {
            std::fprintf(stderr, "crowdsim gui: %s\n", error.c_str());
            status = 1;
        }

        showOverlays(o.show, ui);
        Automation automation(o);
        if (!automation.load(&error)) {
            std::fprintf(stderr, "crowdsim gui: %s\n", error.c_str());
            status = 2;
        }
        if (!o.script.empty()) ed.items.recording = true;
        std::string title;
        CameraControl camera;
        camera.frame(scenario->bounds);
        auto images = std::make_unique<InspectorImages>(window, glLock, ui);
        ViewScale viewScale(o.renderScale);
        ViewportInput input;
        ViewportScene viewportScene;
        PanelsHost panels(o.brain != "rule" && o.brain != "none", !o.smokePng.empty());
        FrameClock clock;
        clock.start();

        while (!status && !glfwWindowShouldClose(window)) {
            glfwPollEvents();
            clock.beginFrame(ui.fps);
            const auto now = clock.frameStart();
            if (o.quitAfter > 0 && clock.secondsRunning() > o.quitAfter) break;

            const std::shared_ptr<const Snapshot> snapPtr = runner->snapshot();
            const Snapshot& snap = *snapPtr;
            const Scenario& sc = *snap.scenario;
            camera.keepFramed(sc.bounds);

            minds->update(*runner, sc, ui);
            automation.select(snap, clock.frames(), ui);

            int fbw = 0, fbh = 0, ww = 0, wh = 0;
            glfwGetFramebufferSize(window, &fbw, &fbh);
            glfwGetWindowSize(window, &ww, &wh);
            if (fbw <= 0 || fbh <= 0) {
                glfwWaitEvents();
                continue;
            }
            std::unique_lock<std::mutex> gl(glLock);
            ImGui_ImplOpenGL3_NewFrame();
            ImGui_ImplGlfw_NewFrame();
            const WindowSize size{fbw, fbh, ww, wh};
            automation.feed(camera, size, (long long)snap.frame, ed.items);
            ImGui::NewFrame();

            const Pointer pointer = input.mouse(size, camera, ed, ui);
            camera.track(snap, ui);

            clock.startStages();
            images->update(snapPtr, now, ui);
            clock.lap(FrameClock::kView);

            const render::Camera view = camera.camera(float(fbw) / float(fbh));
            const render::RenderScene scene = viewportScene.build(snap, ui, ed, view.target[0], view.target[1]);
            if (o.smokePng.empty()) viewScale.adapt(clock.frameMs(), clock.frames());
            const float scale = viewScale.scale();
            const int rw = std::max(1, int(std::lround(fbw * scale))), rh = std::max(1, int(std::lround(fbh * scale)));
            if (!viewport.resize(rw, rh, &error)) {
                std::fprintf(stderr, "crowdsim gui: %s\n", error.c_str());
                status = 1;
                break;
            }
            clock.lap(FrameClock::kBuild);
            viewport.draw(scene, view, scale, snap.agentCount());
            panels.tooltip(snap, ui);
            clock.lap(FrameClock::kDraw);
            glViewport(0, 0, fbw, fbh);

            panels.menuBar(sc, ed, ui, viewScale);
            ViewportInput::shortcuts(snap, *runner, ui);
            panels.windows(snap, *runner, ui, ed, float(ww), float(wh));
            ImGui::Render();
            clock.lap(FrameClock::kPanels);
            input.pick(pointer, viewport, scale, clock.frames(), snap, ed, ui);
            // The 3D view on the window, stretched, except under the panels.
            viewport.composite(fbw, fbh, ui::opaqueWindowRects(size.scaleX(), size.scaleY(), fbh), scale < 1.0f);
            clock.lap(FrameClock::kDraw);
            ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
            clock.countTriangles(ImGui::GetDrawData()->TotalIdxCount / 3);
            clock.lap(FrameClock::kImgui);

            if (!automation.afterFrame(snap, ui, size, &status)) break;
            if (ed.quitRequested) break;
            // Closing the window with unsaved edits asks first (not in scripted runs).
            if (glfwWindowShouldClose(window) && ed.doc.dirty() && o.script.empty() && o.smokePng.empty() && o.quitAfter == 0) {
                glfwSetWindowShouldClose(window, GLFW_FALSE);
                ed.pendingAfterPrompt = "quit";
                ed.promptUnsaved = true;
            }
            {
                const std::string name = ed.doc.path().empty() ? std::string("untitled") : fs::path(ed.doc.path()).filename().string();
                const std::string want = "crowdsim - " + name + (ed.doc.dirty() ? " *" : "");
                if (want != title) glfwSetWindowTitle(window, want.c_str()), title = want;
            }
            glfwSwapBuffers(window);
            gl.unlock();
            clock.lap(FrameClock::kSwap);
            clock.endFrame();
        }
        {
            const auto snap = runner ? runner->snapshot() : nullptr;
            clock.report(snap ? snap->agentCount() : size_t(0), snap ? (long long)snap->frame : 0LL, viewScale.scale());
        }
        // What the editor holds and what the run did at exit (scripts and their tests read it).
        std::printf("crowdsim gui: scene %s: %zu agents, %s\n", ed.doc.path().empty() ? "untitled" : ed.doc.path().c_str(),
                    ed.doc.current().agents.size(), ed.doc.dirty() ? "unsaved changes" : "saved");
        if (const auto last = runner ? runner->snapshot() : nullptr) {
            int events = 0, injected = 0;
            for (size_t i = 0; i < last->log->size(); ++i) {
                const std::string& line = last->log->at(i);
                if (line.find("\"type\":\"scenario_event\"") == std::string::npos) continue;
                ++events;
                injected += line.find("\"injected\":true") != std::string::npos;
            }
            std::printf("crowdsim gui: run at frame %lld: %d scenario events (%d injected), %lld edits applied; "
                        "brain %s, %s schedule, selected %s\n",
                        (long long)last->frame, events, injected, (long long)last->status.edits, last->status.brain.c_str(),
                        last->status.schedule == Schedule::Realtime ? "realtime" : "lockstep",
                        ui.selected >= 0 && ui.selected < int(last->agentCount()) ? ui::agentLabel(*last->scenario, ui.selected).c_str()
                                                                                   : "none");
        }
        runner.reset(); // first: its world may wait on the vision thread
        minds.reset();
        images.reset();
    }
    ImGui_ImplOpenGL3_Shutdown();
    ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext();
    glfwDestroyWindow(window);
    glfwTerminate();
    return status;
}

} // namespace crowd::app

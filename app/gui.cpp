// The desktop app (DESIGN §8, §10): a GLFW window with the renderer and the ImGui panels.
// Threads: this main thread runs GLFW, ImGui and the window's GL context; the simulation
// runs on the SimRunner's thread and is only ever seen through its snapshots; a mind's
// network traffic runs on that mind's own worker. The UI never waits for the simulation.
//
// The inspector's first-person view is rendered on a view thread in a hidden window's GL
// context (app/view_worker.h). (The glad loader's function pointers are process-wide, so
// the app does not mix in an OSMesa context: both contexts come from the window's driver.)
#include <glad/gl.h>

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

#include "app/args.h"
#include "app/commands.h"
#include "app/llm_cli.h"
#include "app/ui_script.h"
#include "app/view_worker.h"
#include "app/vision_worker.h"
#include "render/composite.h"
#include "render/image.h"
#include "llm/llm_brain.h"
#include "llm/probe.h"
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

constexpr float kPi = 3.14159265358979f;

// An orbit camera around a point on the floor.
struct Orbit {
    float tx = 0, ty = 0;  // target [m]
    float yaw = -90;       // direction from target to eye, CCW from +x [degrees]
    float pitch = 55;      // above the horizon [degrees]
    float distance = 40;   // [m]
    render::Camera camera(float aspect) const {
        render::Camera c;
        const float p = pitch * kPi / 180, y = yaw * kPi / 180;
        c.target[0] = tx, c.target[1] = ty, c.target[2] = 0;
        c.eye[0] = tx + distance * std::cos(p) * std::cos(y);
        c.eye[1] = ty + distance * std::cos(p) * std::sin(y);
        c.eye[2] = distance * std::sin(p);
        if (pitch > 89.0f) c.up[0] = -std::sin(y), c.up[1] = std::cos(y), c.up[2] = 0; // top-down: north up
        (void)aspect;
        c.fovYDeg = 45;
        c.farZ = std::max(500.0f, distance * 4);
        return c;
    }
};

struct GuiOptions {
    std::string scenario;
    std::string smokePng;      // scripted run: screenshot path
    int64_t smokeFrames = 200; // scripted run: frames before the screenshot
    int smokeAgent = -1;       // agent id to select at start (smoke run: -1 selects the first mobile one)
    double quitAfter = 0;      // scripted run: seconds of UI after which to quit (0: never)
    int width = 1600, height = 900;
    double speed = 1.0;
    bool paused = false;
    std::string script;        // UI script to play (GUI tests)
    std::string brain = "rule"; // the mind at start: rule, none, llm or replay:RUN_DIR
    std::string show;           // the overlays shown at start, comma-separated ("none"; empty: the defaults)
    int renderScale = 0;        // 3D view resolution [% of the window, 25..100]; 0: adapts to keep 30 FPS
    bool realtime = false;      // --schedule realtime: decisions land when they arrive, the run never waits
    LlmOptions llm;             // the LLM flags, as crowdsim run takes them (on top of the environment)
};

std::string defaultScenario() {
    const fs::path here = "scenarios/club_fair.json";
    if (fs::exists(here)) return here.string();
    return std::string(CROWD_SOURCE_DIR) + "/scenarios/club_fair.json";
}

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

// Reads the window's back buffer (RGB, rows from the top).
render::Pixels readWindow(int w, int h) {
    render::Pixels p;
    p.width = w, p.height = h, p.channels = 3;
    p.data.resize(size_t(w) * h * 3);
    std::vector<uint8_t> rows(p.data.size());
    glBindFramebuffer(GL_READ_FRAMEBUFFER, 0);
    glReadBuffer(GL_BACK);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, w, h, GL_RGB, GL_UNSIGNED_BYTE, rows.data());
    for (int y = 0; y < h; ++y)
        std::copy_n(rows.data() + size_t(h - 1 - y) * w * 3, size_t(w) * 3, p.data.data() + size_t(y) * w * 3);
    return p;
}

// Tests the LLM endpoints of the environment's settings without blocking the UI.
struct Probe {
    LlmOptions options; ///< The app's LLM settings (flags on top of the environment).
    std::mutex mutex;
    std::string result;
    std::atomic<bool> running{false};
    std::thread thread;
    ~Probe() {
        if (thread.joinable()) thread.join();
    }
    void start() {
        if (thread.joinable()) thread.join();
        running = true;
        result = "testing...";
        thread = std::thread([this] {
            LlmOptions lo = options;
            std::string e, text;
            std::vector<std::string> problems;
            if (!lo.finish(&e)) problems.push_back(e);
            for (const std::string& p : lo.config.check()) problems.push_back(p);
            for (const std::string& p : problems) text += (text.empty() ? "" : "\n") + p;
            if (problems.empty()) {
                const llm::ProbeReport rep = llm::probeServers(lo.config);
                for (const std::string& p : rep.passed) text += (text.empty() ? "" : "\n") + ("ok: " + p);
                for (const std::string& w : rep.warnings) text += (text.empty() ? "" : "\n") + ("warning: " + w);
                if (!rep.ok) text += (text.empty() ? "" : "\n") + ("failed: " + rep.error);
            }
            std::lock_guard<std::mutex> lock(mutex);
            result = text;
            running = false;
        });
    }
    void copyTo(ui::UiState& ui) {
        std::lock_guard<std::mutex> lock(mutex);
        ui.llmProbe = result;
        ui.llmProbing = running;
    }
};

// The LLM window's form from the app's LLM options (the key is never copied into it).
ui::LlmForm formOf(const LlmOptions& lo) {
    const llm::LlmConfig& c = lo.config;
    ui::LlmForm f;
    for (const llm::Endpoint& ep : c.endpoints) f.endpoints += ep.baseUrl + "," + std::to_string(ep.maxInFlight) + "\n";
    f.dialogModel = c.dialogModel;
    f.movementModel = c.movementModel;
    f.keyFromEnvironment = !c.apiKey.empty();
    f.concurrency = lo.concurrency > 0 ? lo.concurrency : 8;
    f.jsonSchema = c.structured == llm::StructuredMode::JsonSchema;
    f.vision = c.vision;
    f.imageWidth = c.imageWidth, f.imageHeight = c.imageHeight;
    f.maxTokens = c.maxTokens;
    f.temperature = float(c.temperature);
    f.context = c.contextTokens;
    return f;
}

// The app's LLM options with the form's values on top of `base`; false with `error` naming
// every wrong setting (the same checks as crowdsim run's flags).
bool optionsOf(const ui::LlmForm& f, const LlmOptions& base, LlmOptions* out, std::string* error) {
    LlmOptions lo = base;
    llm::LlmConfig& c = lo.config;
    c.endpoints.clear();
    lo.explicitLimit.clear();
    lo.endpointFlags = true;
    std::string problems;
    size_t at = 0;
    while (at < f.endpoints.size()) {
        const size_t nl = std::min(f.endpoints.find('\n', at), f.endpoints.size());
        std::string line = f.endpoints.substr(at, nl - at);
        at = nl + 1;
        while (!line.empty() && (line.back() == ' ' || line.back() == '\r')) line.pop_back();
        if (line.empty()) continue;
        llm::Endpoint ep;
        std::string e;
        if (!llm::parseEndpoint(line, ep, &e)) problems += (problems.empty() ? "" : "\n") + e;
        c.endpoints.push_back(ep);
        lo.explicitLimit.push_back(line.find(',') != std::string::npos);
    }
    c.dialogModel = f.dialogModel;
    c.movementModel = f.movementModel;
    if (!f.key.empty()) c.apiKey = f.key;
    lo.concurrency = f.concurrency;
    c.structured = f.jsonSchema ? llm::StructuredMode::JsonSchema : llm::StructuredMode::JsonObject;
    c.vision = f.vision;
    c.imageWidth = f.imageWidth, c.imageHeight = f.imageHeight;
    c.maxTokens = f.maxTokens;
    c.temperature = f.temperature;
    c.contextTokens = f.context;
    std::string e;
    if (!lo.finish(&e)) problems += (problems.empty() ? "" : "\n") + e;
    for (const std::string& p : c.check()) problems += (problems.empty() ? "" : "\n") + p;
    if (!problems.empty()) {
        *error = problems;
        return false;
    }
    *out = std::move(lo);
    return true;
}

} // namespace

int guiCommand(int argc, char** argv) {
    Args args(argc, argv);
    GuiOptions o;
    while (args.ok() && !args.done()) {
        if (args.flag("--smoke")) o.smokePng = args.value("--smoke");
        else if (args.flag("--frames")) o.smokeFrames = args.integer("--frames", 1, 100000000);
        else if (args.flag("--select")) o.smokeAgent = int(args.integer("--select", 0, 1 << 30));
        else if (args.flag("--quit-after")) o.quitAfter = double(args.integer("--quit-after", 1, 86400));
        else if (args.flag("--size")) {
            const std::string v = args.value("--size");
            if (std::sscanf(v.c_str(), "%dx%d", &o.width, &o.height) != 2 || o.width < 320 || o.height < 240 ||
                o.width > 8192 || o.height > 8192)
                args.fail("--size expects WxH (320x240 .. 8192x8192), got '" + v + "'");
        } else if (args.flag("--paused")) o.paused = true;
        else if (args.flag("--show")) o.show = args.value("--show");
        else if (args.flag("--script")) o.script = args.value("--script");
        else if (args.flag("--render-scale")) o.renderScale = int(args.integer("--render-scale", 25, 100));
        else if (args.flag("--schedule")) o.realtime = args.choice("--schedule", {"lockstep", "realtime"}) == "realtime";
        else if (args.flag("--brain")) {
            o.brain = args.value("--brain");
            if (o.brain != "rule" && o.brain != "none" && o.brain != "llm" && o.brain.rfind("replay:", 0) != 0)
                args.fail("--brain expects rule, none, llm or replay:RUN_DIR, got '" + o.brain + "'");
        }
        else if (o.llm.parse(args)) {}
        else if (args.peek().rfind("--", 0) == 0) args.fail("unknown option " + args.peek());
        else if (o.scenario.empty()) o.scenario = args.next();
        else args.fail("unexpected argument " + args.peek());
    }
    if (!args.ok()) {
        std::fprintf(stderr, "crowdsim gui: %s\nusage: crowdsim [gui] [SCENARIO] [--size WxH] [--paused]\n"
                             "       [--smoke PNG [--frames N]] [--select ID] [--quit-after SECONDS] [--script FILE]\n"
                             "       [--brain rule|none|llm|replay:RUN_DIR] [--schedule lockstep|realtime] [--show OVERLAYS]\n"
                             "       [--render-scale PERCENT]\n%s",
                     args.error().c_str(), llmUsage());
        return 2;
    }
    if (o.scenario.empty()) o.scenario = defaultScenario();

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
    if (!gladLoadGL(glfwGetProcAddress)) {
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
        render::Renderer renderer;
        render::Compositor compositor;
        std::string error;
        if (!renderer.init(&error) || !compositor.init(&error)) {
            std::fprintf(stderr, "crowdsim gui: %s\n", error.c_str());
            status = 1;
        }
        RunnerOptions ro;
        ro.brain = [](const Scenario& sc, uint64_t seed) -> std::unique_ptr<Brain> {
            (void)sc;
            return std::make_unique<RuleBrain>(seed);
        };
        ro.brainName = "rule";
        // With another mind asked for, the run waits for it (first UI frame) before playing.
        ro.playing = !o.paused && o.brain == "rule";
        bool startWhenSwitched = !o.paused && o.brain != "rule";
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

        ui::UiState ui;
        ui.llmForm = formOf(o.llm);
        if (!o.show.empty()) ui.overlays = ui::Overlays{false, false, false, false, false, false, false, false, false};
        for (size_t at = 0; at < o.show.size() && o.show != "none";) {
            const size_t end = std::min(o.show.find(',', at), o.show.size());
            const std::string what = o.show.substr(at, end - at);
            at = end + 1;
            bool* flag = what == "paths" ? &ui.overlays.paths : what == "goals" ? &ui.overlays.goals
                       : what == "links" ? &ui.overlays.cohesionLinks : what == "groups" ? &ui.overlays.dialogGroups
                       : what == "trails" ? &ui.overlays.trails : what == "labels" ? &ui.overlays.idLabels
                       : what == "bubbles" ? &ui.overlays.speechBubbles : what == "navmesh" ? &ui.overlays.navmesh
                       : what == "locations" ? &ui.overlays.locations : nullptr;
            if (flag) *flag = true;
            else ui.message(1, "--show: no overlay '" + what + "' (paths, goals, links, groups, trails, labels, bubbles, navmesh, locations)");
        }
        if (o.brain != "rule") {
            // The world starts with the rule brain; the first UI frame switches (with the
            // settings checked and any problem shown in the status line).
            if (o.brain.rfind("replay:", 0) == 0) ui.replayDir = o.brain.substr(7), ui.brainRequest = "replay";
            else ui.brainRequest = o.brain;
        }
        UiScript script;
        if (!o.script.empty()) {
            if (!script.load(o.script, &error)) {
                std::fprintf(stderr, "crowdsim gui: %s\n", error.c_str());
                status = 2;
            }
            ed.items.recording = true;
        }
        std::string title;
        Orbit orbit;
        Rect framed{{0, 0}, {0, 0}}; // bounds the camera was last framed on: a new scene re-frames
        auto frame = [&](const Rect& b) {
            orbit.tx = (b.min.x + b.max.x) / 2, orbit.ty = (b.min.y + b.max.y) / 2;
            orbit.distance = std::max(b.max.x - b.min.x, b.max.y - b.min.y) * 1.25f;
            framed = b;
        };
        frame(scenario->bounds);
        render::Framebuffer sceneFb;
        // First-person views render on their own thread in a hidden window's context.
        glfwWindowHint(GLFW_VISIBLE, GLFW_FALSE);
        GLFWwindow* viewContext = glfwCreateWindow(16, 16, "crowdsim views", nullptr, nullptr);
        glfwMakeContextCurrent(window);
        // This thread holds glLock for each frame's GL calls, from the first to the swap, and
        // lets go between frames: the view worker draws then (see ViewWorker). Declared
        // before the worker, so it outlives it.
        std::mutex glLock;
        std::unique_ptr<ViewWorker> views;
        if (viewContext) views = std::make_unique<ViewWorker>(viewContext, 320, 240, glLock);
        else ui.message(1, "no second GL context: first-person views are off");
        // The minds' first-person views (--llm-vision on): made when a vision mind first
        // starts, in a hidden window of their own, and kept for the session.
        GLFWwindow* visionContext = nullptr;
        std::shared_ptr<VisionWorker> vision;
        auto visionFor = [&](const llm::LlmConfig& cfg) -> std::shared_ptr<VisionWorker> {
            if (vision) return vision;
            glfwWindowHint(GLFW_VISIBLE, GLFW_FALSE);
            visionContext = glfwCreateWindow(16, 16, "crowdsim minds' views", nullptr, nullptr);
            glfwMakeContextCurrent(window);
            if (!visionContext) return nullptr;
            render::VisionOptions vo;
            vo.width = cfg.imageWidth;
            vo.height = cfg.imageHeight;
            vision = std::make_shared<VisionWorker>(visionContext, vo, glLock);
            return vision;
        };
        bool autoScale = o.renderScale == 0;
        float renderScale = 1.0f; // 3D view resolution / window resolution while adapting [0.5..1]
        const float fixedScale = o.renderScale > 0 ? float(o.renderScale) / 100.0f : 1.0f; // when not adapting
        auto viewScale = [&] { return autoScale ? renderScale : fixedScale; };
        double lastMx = -1, lastMy = -1;
        render::Trails trails(150);
        int64_t trailFrame = -1;
        uint64_t trailGeneration = ~0ull;
        GLuint viewTex = 0;
        int viewTexW = 0, viewTexH = 0; // its allocated size [px]
        GLuint sentTex = 0;              // the image of the LLM exchange the inspector shows
        std::chrono::steady_clock::time_point lastViewRequest{};
        bool showRun = true, showAgent = true, showConversations = true, showMetrics = true, showLlm = o.brain != "rule" && o.brain != "none";
        Probe probe;
        bool dragging = false, dragMoved = false;
        double dragX = 0, dragY = 0;
        int uiFrame = 0;
        std::vector<double> frameMs;
        // Where a UI frame's time goes [ms, summed]: scene build, 3D draw + pick + blit,
        // first-person view, panels, ImGui draw, swap.
        enum Stage { kBuild, kDraw, kView, kPanels, kImgui, kSwap, kStages };
        double stageMs[kStages] = {};
        std::vector<std::array<double, kStages>> frameStages; // per frame, to explain the slow ones
        std::array<double, kStages> thisFrame{};
        auto tick = std::chrono::steady_clock::now();
        auto lap = [&](int stage) {
            const auto t = std::chrono::steady_clock::now();
            const double d = std::chrono::duration<double, std::milli>(t - tick).count();
            stageMs[stage] += d;
            thisFrame[stage] += d;
            tick = t;
        };
        auto start = std::chrono::steady_clock::now(), last = start;
        // CPU time of the process (every thread: UI, simulation, the rasterizer's) and of
        // this thread, for the exit report: on a software renderer it says what a frame costs
        // when the wall clock is shared with other work.
        auto threadCpu = [] {
            timespec t{};
            clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
            return double(t.tv_sec) + double(t.tv_nsec) * 1e-9;
        };
        const std::clock_t cpuStart = std::clock();
        long long imguiTriangles = 0; // summed over UI frames: the panels' cost is per triangle
        const double uiCpuStart = threadCpu();
        int smokeReadyFrames = 0;

        while (!status && !glfwWindowShouldClose(window)) {
            glfwPollEvents();
            const auto now = std::chrono::steady_clock::now();
            const double ms = std::chrono::duration<double, std::milli>(now - last).count();
            last = now;
            if (uiFrame > 0) frameMs.push_back(ms);
            ui.fps = ui.fps == 0 ? 1000.0 / std::max(ms, 0.1) : ui.fps * 0.95 + 0.05 * 1000.0 / std::max(ms, 0.1);
            if (o.quitAfter > 0 && std::chrono::duration<double>(now - start).count() > o.quitAfter) break;

            const std::shared_ptr<const Snapshot> snapPtr = runner->snapshot();
            const Snapshot& snap = *snapPtr;
            const Scenario& sc = *snap.scenario;
            if (sc.bounds.min.x != framed.min.x || sc.bounds.min.y != framed.min.y || sc.bounds.max.x != framed.max.x ||
                sc.bounds.max.y != framed.max.y)
                frame(sc.bounds);

            // A brain picked in the run panel. Settings are checked here, on the UI thread,
            // so a bad one is a message, not a silent mind-less world.
            if (ui.llmForm.applyRequested) {
                ui.llmForm.applyRequested = false;
                LlmOptions lo;
                std::string e;
                if (optionsOf(ui.llmForm, o.llm, &lo, &e)) {
                    o.llm = std::move(lo);
                    ui.brainRequest = "llm"; // a new mind on the running scene
                } else {
                    for (size_t a = 0; a < e.size();) {
                        const size_t b = std::min(e.find('\n', a), e.size());
                        ui.message(2, "LLM settings: " + e.substr(a, b - a));
                        a = b + 1;
                    }
                }
            }
            if (!ui.brainRequest.empty()) {
                const std::string want = ui.brainRequest;
                ui.brainRequest.clear();
                if (want == "rule") {
                    runner->setBrain("rule", [](const Scenario&, uint64_t seed) { return std::make_unique<RuleBrain>(seed); });
                    runner->setViewSource(nullptr, false);
                } else if (want == "none") {
                    runner->setBrain("none", nullptr);
                    runner->setViewSource(nullptr, false);
                } else if (want == "llm") {
                    LlmOptions lo = o.llm;
                    std::string problem;
                    std::vector<std::string> problems;
                    if (lo.config.dialogModel.empty()) lo.config.dialogModel = sc.params.llmModel;
                    if (lo.config.movementModel.empty()) lo.config.movementModel = sc.params.llmModel;
                    if (!lo.finish(&problem)) problems.push_back(problem);
                    for (const std::string& p : lo.config.check()) problems.push_back(p);
                    if (!problems.empty()) {
                        for (const std::string& p : problems) ui.message(2, "LLM: " + p);
                    } else {
                        const llm::LlmConfig cfg = lo.config;
                        // One folder per session, and in it one record per mind the runner
                        // makes (brain switch, reset, schedule change): a record is never
                        // truncated, nor written by two minds at once.
                        char stamp[32];
                        const std::time_t now = std::time(nullptr);
                        std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", std::localtime(&now));
                        const std::string dir =
                            (fs::path("out") / ("gui-" + fs::path(o.scenario).stem().string() + "-" + stamp)).string();
                        auto generation = std::make_shared<std::atomic<int>>(0);
                        runner->setBrain("llm", [cfg, dir, generation](const Scenario&, uint64_t) -> std::unique_ptr<Brain> {
                            const std::string genDir = (fs::path(dir) / ("mind-" + std::to_string(++*generation))).string();
                            std::error_code ec;
                            fs::create_directories(genDir, ec);
                            std::string e;
                            // The schedule can change under a mind (a rebuild), so the record does not claim one.
                            auto b = llm::LlmBrain::create(cfg, genDir, &e, "");
                            if (!b) std::fprintf(stderr, "crowdsim gui: the LLM brain cannot start: %s\n", e.c_str());
                            return b;
                        });
                        ui.message(0, "LLM brain on; exchanges recorded in " + dir + "/mind-N/llm.jsonl");
                        // With vision on, deciding agents perceive through rendered views and
                        // the model gets the image; otherwise the geometric perception.
                        std::shared_ptr<VisionWorker> v = cfg.vision ? visionFor(cfg) : nullptr;
                        if (cfg.vision && !v) ui.message(2, "LLM: no GL context for the minds' views: they perceive geometrically, without images");
                        runner->setViewSource(v, v != nullptr);
                    }
                } else if (want == "replay") {
                    const std::string dir = ui.replayDir, prompts = LlmOptions{}.config.promptDir;
                    LlmOptions lo;
                    std::string e;
                    lo.finish(&e);
                    const std::string promptDir = lo.config.promptDir.empty() ? prompts : lo.config.promptDir;
                    if (dir.empty()) ui.message(1, "replay: type the folder of a recorded run (it holds llm.jsonl)");
                    else if (!llm::ReplayBrain::create(dir, promptDir, &e)) ui.message(2, "replay: " + e);
                    else {
                        runner->setBrain("replay:" + dir, [dir, promptDir](const Scenario&, uint64_t) -> std::unique_ptr<Brain> {
                            std::string err;
                            return llm::ReplayBrain::create(dir, promptDir, &err);
                        });
                        runner->reset(); // a replay reproduces a run from its start
                        ui.message(0, "replaying " + dir);
                    }
                }
            }
            if (startWhenSwitched) {
                startWhenSwitched = false;
                runner->play();
            }
            // The LLM panel's test-connection button: probes on a thread of its own.
            if (ui.llmProbeRequested && !probe.running) {
                std::string e;
                if (!optionsOf(ui.llmForm, o.llm, &probe.options, &e)) probe.options = o.llm; // the probe names the problem
                ui.llmProbeRequested = false;
                probe.start();
            }
            probe.copyTo(ui);
            // --select: the agent is selected (and its inspector and view shown) at start, and
            // again if the run is rebuilt in the first second (a replay resets it, which clears
            // the selection); a smoke run selects at its frame.
            const bool selectNow = o.smokePng.empty() ? o.smokeAgent >= 0 && uiFrame < 60 : snap.frame >= o.smokeFrames;
            if (selectNow && ui.selected < 0) {
                for (int i = 0; i < int(sc.agents.size()); ++i)
                    if (o.smokeAgent >= 0 ? sc.agents[i].id == o.smokeAgent : sc.agents[i].mobile) {
                        ui.selected = i;
                        break;
                    }
                ui.selectedGeneration = snap.status.generation;
            }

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
            if (script.active()) {
                const render::Camera cam = orbit.camera(float(fbw) / float(fbh));
                script.feed(io, ed.items, [&](float x, float y, float* wx, float* wy) {
                    const float p[3] = {x, y, 0};
                    return render::projectToWindow(cam, ww, wh, p, wx, wy);
                }, (long long)snap.frame);
                ed.items.centre.clear(); // recorded afresh by this frame's widgets
            }
            ImGui::NewFrame();

            // Camera input on the viewport (when ImGui does not want the mouse).
            // ImGui's mouse, not GLFW's: a UI script drives both the panels and the viewport.
            const bool mouseKnown = io.MousePos.x > -1e30f && io.MousePos.y > -1e30f;
            const double mx = mouseKnown ? double(io.MousePos.x) : -1, my = mouseKnown ? double(io.MousePos.y) : -1;
            const float sx = ww > 0 ? float(fbw) / float(ww) : 1, sy = wh > 0 ? float(fbh) / float(wh) : 1;
            const int px = int(mx * sx), py = fbh - 1 - int(my * sy);
            bool click = false;
            // The editor's viewport tools come first; what they use, the camera ignores.
            bool editorUsed = false;
            if (!io.WantCaptureMouse || ed.dragging) {
                Vec2 ground;
                if (mouseKnown && render::floorUnderPixel(orbit.camera(float(fbw) / float(fbh)), ww, wh, float(mx), float(my), &ground))
                    editorUsed = ui::editorViewport(ed, ui, ground, ui.hovered, ImGui::IsMouseClicked(ImGuiMouseButton_Left),
                                                    ImGui::IsMouseDown(ImGuiMouseButton_Left),
                                                    ImGui::IsMouseReleased(ImGuiMouseButton_Left));
            }
            if (editorUsed) dragging = false;
            if (!io.WantCaptureMouse && !editorUsed) {
                if (ImGui::IsMouseClicked(ImGuiMouseButton_Left)) dragging = true, dragMoved = false, dragX = mx, dragY = my;
                if (io.MouseWheel != 0) orbit.distance = std::clamp(orbit.distance * std::pow(0.9f, io.MouseWheel), 2.0f, 800.0f);
            }
            if (dragging) {
                const float dx = float(mx - dragX), dy = float(my - dragY);
                if (std::abs(dx) + std::abs(dy) > 3) dragMoved = true;
                if (dragMoved) {
                    if (io.KeyShift || ImGui::IsMouseDown(ImGuiMouseButton_Middle)) { // pan
                        const float k = orbit.distance * 0.0015f, y = orbit.yaw * kPi / 180;
                        orbit.tx += k * (dx * std::sin(y) + dy * std::cos(y));
                        orbit.ty += k * (-dx * std::cos(y) + dy * std::sin(y));
                        ui.follow = false;
                    } else if (!ui.topDown) { // orbit
                        orbit.yaw -= dx * 0.3f;
                        orbit.pitch = std::clamp(orbit.pitch + dy * 0.3f, 5.0f, 89.0f);
                    }
                    dragX = mx, dragY = my;
                }
                if (!ImGui::IsMouseDown(ImGuiMouseButton_Left)) {
                    dragging = false;
                    click = !dragMoved;
                }
            }
            if (ui.topDown) orbit.pitch = 89.9f;
            else if (orbit.pitch > 89.0f) orbit.pitch = 60;
            if (ui.follow && ui.selected >= 0 && ui.selected < int(snap.agentCount()))
                orbit.tx = snap.pos[ui.selected].x, orbit.ty = snap.pos[ui.selected].y;
            if (ui.focusGroupAgent >= 0 && ui.focusGroupAgent < int(snap.agentCount())) {
                orbit.tx = snap.pos[ui.focusGroupAgent].x, orbit.ty = snap.pos[ui.focusGroupAgent].y;
                orbit.distance = std::min(orbit.distance, 15.0f);
                ui.focusGroupAgent = -1;
            }

            tick = std::chrono::steady_clock::now();
            // The selected agent's first-person view: asked of the view thread 8 times a
            // second, shown when it is done. On llvmpipe every context's drawing goes through
            // the same rasterizer threads, so each view delays the main view a little; 8 Hz
            // keeps the picture current. Uploaded before this frame's 3D view is queued:
            // llvmpipe makes a texture upload wait for the rendering queued before it.
            if (views) {
                if (ui.selected >= 0 && ui.selected < int(snap.agentCount()) &&
                    std::chrono::duration<double>(now - lastViewRequest).count() >= 0.125) {
                    views->request(snapPtr, ui.selected);
                    lastViewRequest = now;
                }
                render::Pixels px3;
                int64_t viewFrame = -1;
                int viewAgent = -1;
                if (views->take(px3, &viewFrame, &viewAgent) && viewAgent == ui.selected && px3.channels == 4) {
                    // RGBA rows from the bottom into an RGBA texture of the same size: a copy
                    // (the inspector shows it with v flipped).
                    if (!viewTex) glGenTextures(1, &viewTex);
                    glBindTexture(GL_TEXTURE_2D, viewTex);
                    glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
                    if (viewTexW != px3.width || viewTexH != px3.height) {
                        viewTexW = px3.width, viewTexH = px3.height;
                        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
                        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
                        glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, px3.width, px3.height, 0, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
                    }
                    glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, px3.width, px3.height, GL_RGBA, GL_UNSIGNED_BYTE, px3.data.data());
                    ui.viewTexture = viewTex, ui.viewWidth = px3.width, ui.viewHeight = px3.height, ui.viewFrame = viewFrame;
                }
                if (ui.selected < 0) ui.viewFrame = -1, ui.viewTexture = 0;
                if (const std::string e = views->error(); !e.empty() && (ui.messages.empty() || ui.messages.back().second != e))
                    ui.message(2, e);
            }
            // The image of an LLM exchange the inspector asked for, read from the mind's record.
            if (!ui.sentImageWanted.empty() && ui.sentImageWanted != ui.sentImageLoaded) {
                render::Pixels png;
                std::string e;
                ui.sentImageLoaded = ui.sentImageWanted;
                if (render::readPng(ui.sentImageWanted, png, &e) && (png.channels == 3 || png.channels == 4)) {
                    if (!sentTex) glGenTextures(1, &sentTex);
                    glBindTexture(GL_TEXTURE_2D, sentTex);
                    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
                    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
                    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
                    const GLenum fmt = png.channels == 4 ? GL_RGBA : GL_RGB;
                    glTexImage2D(GL_TEXTURE_2D, 0, GLint(fmt), png.width, png.height, 0, fmt, GL_UNSIGNED_BYTE, png.data.data());
                    ui.sentImageTexture = sentTex, ui.sentImageWidth = png.width, ui.sentImageHeight = png.height;
                } else {
                    ui.sentImageTexture = 0;
                    ui.message(1, "inspector: cannot read " + ui.sentImageWanted + ": " + e);
                }
            }
            lap(kView);

            // The scene.
            if (trailGeneration != snap.status.generation) trails = render::Trails(150), trailGeneration = snap.status.generation;
            const SimState drawable = render::drawableState(snap);
            if (snap.frame / 10 != trailFrame) trails.record(drawable), trailFrame = snap.frame / 10;
            render::SceneOptions so;
            so.colorBy = render::ColorBy(std::clamp(ui.colorBy, 0, 2));
            so.paths = ui.overlays.paths;
            so.goals = ui.overlays.goals;
            so.locations = ui.overlays.locations;
            so.cohesionLinks = ui.overlays.cohesionLinks;
            so.dialogGroups = ui.overlays.dialogGroups;
            so.speechBubbles = ui.overlays.speechBubbles;
            so.idLabels = ui.overlays.idLabels;
            so.trails = ui.overlays.trails ? &trails : nullptr;
            so.env = sc.envMesh;
            render::RenderScene scene = render::buildRenderScene(sc, drawable, so);
            if (ui.overlays.navmesh && snap.navPolygons)
                for (const std::vector<Vec2>& poly : *snap.navPolygons) {
                    render::SceneLine l;
                    l.points = poly;
                    l.closed = true;
                    l.width = 0.04f;
                    l.z = 0.03f;
                    l.color = {0.1f, 0.75f, 0.3f, 0.8f};
                    scene.lines.push_back(std::move(l));
                }
            // The editor: the wall being drawn and the picked thing.
            if (!ed.wallDraft.empty()) {
                render::SceneLine l;
                l.points = ed.wallDraft;
                l.width = 0.12f;
                l.z = 0.05f;
                l.color = {1.0f, 0.85f, 0.2f, 0.9f};
                scene.lines.push_back(std::move(l));
            }
            if (ed.pick != ui::Pick::None) {
                const Scenario& doc = ed.doc.current();
                const int k = ed.pickIndex;
                Vec2 c{};
                float r = 0.6f;
                bool any = true;
                if (ed.pick == ui::Pick::Location && k < int(doc.locations.size())) c = doc.locations[k].position, r = doc.locations[k].radius + 0.2f;
                else if (ed.pick == ui::Pick::Obstacle && k < int(doc.obstacles.size())) c = doc.obstacles[k].center, r = 0.5f * std::hypot(doc.obstacles[k].size.x, doc.obstacles[k].size.y) + 0.2f;
                else if (ed.pick == ui::Pick::Object && k < int(doc.objects.size())) c = doc.objects[k].position, r = 0.5f;
                else if (ed.pick == ui::Pick::Wall && k < int(doc.walls.size())) {
                    render::SceneLine l;
                    l.points = doc.walls[k].points;
                    l.width = doc.walls[k].thickness + 0.15f;
                    l.z = 0.06f;
                    l.color = {1.0f, 0.85f, 0.2f, 0.7f};
                    scene.lines.push_back(std::move(l));
                    any = false;
                } else any = false;
                if (any) {
                    render::SceneLine l;
                    for (int s = 0; s < 40; ++s)
                        l.points.push_back({c.x + r * std::cos(s * 2 * kPi / 40), c.y + r * std::sin(s * 2 * kPi / 40)});
                    l.closed = true;
                    l.width = 0.08f;
                    l.z = 0.06f;
                    l.color = {1.0f, 0.85f, 0.2f, 0.9f};
                    scene.lines.push_back(std::move(l));
                }
            }
            // Labels and bubbles: speech bubbles first, then labels, each nearest the camera's
            // target first. The renderer draws them in this order and leaves out any that
            // would overlap one already drawn (DrawOptions::declutterText), so what is shown
            // can be read, and a big crowd's texts cost what the screen holds.
            {
                auto d2 = [&](const render::SceneText& t) {
                    return (t.x - orbit.tx) * (t.x - orbit.tx) + (t.y - orbit.ty) * (t.y - orbit.ty);
                };
                std::sort(scene.texts.begin(), scene.texts.end(), [&](const render::SceneText& a, const render::SceneText& b) {
                    return a.bubble != b.bubble ? a.bubble : d2(a) < d2(b);
                });
            }
            // Dynamic resolution: on a software renderer the 3D view's fill rate decides the
            // frame rate, so its resolution follows the measured UI frame time (the panels
            // stay sharp; they are drawn at full size). It steers by the slow frames (the
            // 27th of the last 30, about the 90th percentile), not the typical one: the aim
            // is to stay at 30 FPS, not to average it. It steps down at 30 ms, leaving the
            // slowest twentieth room below 33 ms, and up below 22 ms (one step up adds about
            // a third of the 3D view's pixels).
            if (autoScale && o.smokePng.empty() && frameMs.size() >= 30 && uiFrame % 30 == 0) {
                std::vector<double> recent(frameMs.end() - 30, frameMs.end());
                std::nth_element(recent.begin(), recent.begin() + 26, recent.end());
                if (recent[26] > 30.0 && renderScale > 0.5f) renderScale -= 0.125f;
                else if (recent[26] < 22.0 && renderScale < 1.0f) renderScale += 0.125f;
            }
            const float scale = viewScale();
            const int rw = std::max(1, int(std::lround(fbw * scale))), rh = std::max(1, int(std::lround(fbh * scale)));
            if (sceneFb.width() != rw || sceneFb.height() != rh) {
                if (!sceneFb.create(rw, rh, &error, render::Framebuffer::kBgra)) {
                    std::fprintf(stderr, "crowdsim gui: %s\n", error.c_str());
                    status = 1;
                    break;
                }
            }
            lap(kBuild);
            sceneFb.bind();
            render::DrawOptions dopt;
            dopt.textScale = std::max(1.0f, 2.0f * scale);
            // Hundreds of bodies: the coarse mesh (on a software renderer vertices dominate).
            dopt.lowDetail = snap.agentCount() > 300;
            // and the coarsest where bodies are a few pixels tall: a crowd seen whole.
            if (dopt.lowDetail) dopt.farLodPixels = 24;
            dopt.declutterText = true;
            renderer.draw(scene, orbit.camera(float(fbw) / float(fbh)), 0, 0, rw, rh, dopt);
            // The rasterizer starts on the 3D view now, while this thread builds the panels;
            // the view is read (pick) and put on the window after them.
            glBindFramebuffer(GL_FRAMEBUFFER, 0);
            glFlush();
            // Hover tooltip: what the mouse was over in the last picked frame (not over a panel).
            if (!io.WantCaptureMouse && ui.hovered >= 0 && ui.hovered < int(snap.agentCount())) {
                const int h = ui.hovered;
                ImGui::SetTooltip("%s (%s)\nstate: %s\ngoal: %s", ui::agentLabel(sc, h).c_str(), sc.agents[h].role.c_str(),
                                  snap.minds[h]->state.empty() ? "-" : snap.minds[h]->state.c_str(),
                                  snap.goal[h] >= 0 ? sc.locations[snap.goal[h]].name.c_str() : "-");
            }

            lap(kDraw);
            glViewport(0, 0, fbw, fbh);

            // Panels.
            if (ImGui::BeginMainMenuBar()) {
                ui::editorMenus(ed, ui);
                const bool editorMenu = ImGui::BeginMenu("Editor");
                ed.items.note("menu/editor");
                if (editorMenu) {
                    ImGui::MenuItem("Environment", nullptr, &ed.showEnvironment);
                    ed.items.note("editor/environment");
                    ImGui::MenuItem("People", nullptr, &ed.showPeople);
                    ed.items.note("editor/people");
                    ImGui::MenuItem("Relations", nullptr, &ed.showRelations);
                    ed.items.note("editor/relations");
                    ImGui::MenuItem("Facts", nullptr, &ed.showFacts);
                    ed.items.note("editor/facts");
                    ImGui::MenuItem("Events", nullptr, &ed.showEvents);
                    ed.items.note("editor/events");
                    ImGui::EndMenu();
                }
                const bool windowsMenu = ImGui::BeginMenu("Windows");
                ed.items.note("menu/windows");
                if (windowsMenu) {
                    ImGui::MenuItem("Run", nullptr, &showRun);
                    ed.items.note("windows/run");
                    ImGui::MenuItem("Agent", nullptr, &showAgent);
                    ed.items.note("windows/agent");
                    ImGui::MenuItem("Conversations", nullptr, &showConversations);
                    ed.items.note("windows/conversations");
                    ImGui::MenuItem("Metrics", nullptr, &showMetrics);
                    ed.items.note("windows/metrics");
                    ImGui::MenuItem("LLM", nullptr, &showLlm);
                    ed.items.note("windows/llm");
                    ImGui::EndMenu();
                }
                if (ImGui::BeginMenu("View")) {
                    ImGui::MenuItem("top-down", "T", &ui.topDown);
                    ImGui::MenuItem("follow selected agent", "F", &ui.follow);
                    ImGui::Separator();
                    ImGui::MenuItem("paths", nullptr, &ui.overlays.paths);
                    ImGui::MenuItem("goals", nullptr, &ui.overlays.goals);
                    ImGui::MenuItem("cohesion links", nullptr, &ui.overlays.cohesionLinks);
                    ImGui::MenuItem("dialog groups", nullptr, &ui.overlays.dialogGroups);
                    ImGui::MenuItem("trails", nullptr, &ui.overlays.trails);
                    ImGui::MenuItem("id labels", nullptr, &ui.overlays.idLabels);
                    ImGui::MenuItem("speech bubbles", nullptr, &ui.overlays.speechBubbles);
                    ImGui::MenuItem("locations", nullptr, &ui.overlays.locations);
                    ImGui::MenuItem("navmesh", nullptr, &ui.overlays.navmesh);
                    ImGui::Separator();
                    ImGui::MenuItem("adapt 3D resolution to keep 30 FPS", nullptr, &autoScale);
                    ImGui::TextDisabled("3D view at %.0f%% of the window", viewScale() * 100);
                    ImGui::Separator();
                    const char* colours[] = {"colour by role", "colour by state", "colour by group"};
                    for (int c = 0; c < 3; ++c)
                        if (ImGui::MenuItem(colours[c], nullptr, ui.colorBy == c)) ui.colorBy = c;
                    ImGui::EndMenu();
                }
                ImGui::TextDisabled("   %s: %s", sc.name.c_str(), sc.description.c_str());
                ImGui::EndMainMenuBar();
            }
            // Debian's ImGui 1.86 with its GLFW backend indexes keys by GLFW key code.
            if (!io.WantCaptureKeyboard) {
                if (ImGui::IsKeyPressed(GLFW_KEY_SPACE)) snap.status.playing ? runner->pause() : runner->play();
                if (ImGui::IsKeyPressed(GLFW_KEY_T)) ui.topDown = !ui.topDown;
                if (ImGui::IsKeyPressed(GLFW_KEY_F)) ui.follow = !ui.follow;
                if (ImGui::IsKeyPressed(GLFW_KEY_PERIOD)) runner->stepFrames(1);
            }
            const float W = float(ww), H = float(wh);
            ImGui::SetNextWindowPos(ImVec2(8, 30), ImGuiCond_FirstUseEver);
            ImGui::SetNextWindowSize(ImVec2(430, 250), ImGuiCond_FirstUseEver);
            if (showRun) ui::runControls(snap, *runner, ui, ed.items, &showRun);
            ImGui::SetNextWindowPos(ImVec2(W - 448, 30), ImGuiCond_FirstUseEver);
            ImGui::SetNextWindowSize(ImVec2(440, H - 70), ImGuiCond_FirstUseEver);
            if (!o.smokePng.empty() && ui.selected >= 0) showAgent = true;
            if (showAgent) ui::agentInspector(snap, *runner, ui, ed.items, &showAgent);
            ImGui::SetNextWindowPos(ImVec2(8, H - 330), ImGuiCond_FirstUseEver);
            ImGui::SetNextWindowSize(ImVec2(430, 290), ImGuiCond_FirstUseEver);
            if (showConversations) ui::conversations(snap, ui, &showConversations);
            ImGui::SetNextWindowPos(ImVec2(W - 800, H - 330), ImGuiCond_FirstUseEver);
            ImGui::SetNextWindowSize(ImVec2(340, 290), ImGuiCond_FirstUseEver);
            if (showMetrics) ui::metricsPanel(snap, ui, &showMetrics);
            ImGui::SetNextWindowPos(ImVec2(440, 30), ImGuiCond_FirstUseEver);
            ImGui::SetNextWindowSize(ImVec2(520, 260), ImGuiCond_FirstUseEver);
            if (showLlm) ui::llmPanel(snap, ui, ed.items, &showLlm);
            // The editor's windows, opened from the Editor menu.
            // Default places keep the middle of the hall free for the viewport tools: the
            // environment under Run on the left, people over the inspector's place on the right.
            ImGui::SetNextWindowPos(ImVec2(8, 290), ImGuiCond_FirstUseEver);
            ImGui::SetNextWindowSize(ImVec2(430, std::max(240.0f, H - 330)), ImGuiCond_FirstUseEver);
            if (ed.showEnvironment) ui::environmentPanel(ed, snap, ui, &ed.showEnvironment);
            ImGui::SetNextWindowPos(ImVec2(W - 448, 30), ImGuiCond_FirstUseEver);
            ImGui::SetNextWindowSize(ImVec2(440, std::min(700.0f, H - 70)), ImGuiCond_FirstUseEver);
            if (ed.showPeople) ui::peoplePanel(ed, snap, ui, &ed.showPeople);
            ImGui::SetNextWindowPos(ImVec2(W / 2 - 330, 60), ImGuiCond_FirstUseEver);
            ImGui::SetNextWindowSize(ImVec2(660, std::min(600.0f, H - 120)), ImGuiCond_FirstUseEver);
            if (ed.showRelations) ui::relationsPanel(ed, ui, &ed.showRelations);
            ImGui::SetNextWindowPos(ImVec2(W - 900, 30), ImGuiCond_FirstUseEver);
            ImGui::SetNextWindowSize(ImVec2(440, 420), ImGuiCond_FirstUseEver);
            if (ed.showFacts) ui::factsPanel(ed, ui, &ed.showFacts);
            ImGui::SetNextWindowPos(ImVec2(W / 2 - 380, H - 360), ImGuiCond_FirstUseEver);
            ImGui::SetNextWindowSize(ImVec2(760, 320), ImGuiCond_FirstUseEver);
            if (ed.showEvents) ui::eventsPanel(ed, snap, *runner, ui, &ed.showEvents);
            ui::editorDialogs(ed, ui);
            ui::editorSync(ed, *runner);
            ImGui::SetNextWindowPos(ImVec2(0, H - 28));
            ImGui::SetNextWindowSize(ImVec2(W, 28));
            ImGui::Begin("##status", nullptr,
                         ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoSavedSettings |
                             ImGuiWindowFlags_NoFocusOnAppearing | ImGuiWindowFlags_NoBringToFrontOnFocus);
            ui::statusLine(snap, ui);
            ImGui::End();

            ImGui::Render();
            lap(kPanels);
            // Hover and click: the ID attachment under the mouse (read when the mouse moved,
            // on a click, or every few frames as agents walk under a still mouse).
            const int qx = int(float(px) * scale), qy = int(float(py) * scale);
            const bool look = click || mx != lastMx || my != lastMy || uiFrame % 6 == 0;
            lastMx = mx, lastMy = my;
            if (io.WantCaptureMouse) ui.hovered = -1;
            else if (look && qx >= 0 && qy >= 0 && qx < rw && qy < rh) {
                const uint32_t id = sceneFb.readId(qx, qy);
                ui.hovered = (id & render::pick::kKindMask) == render::pick::kAgent ? int(id & render::pick::kIndexMask) : -1;
                if (click && !editorUsed && ed.tool == ui::Tool::Select) {
                    ui.selected = ui.hovered;
                    ui.selectedGeneration = snap.status.generation;
                }
            }
            // The 3D view on the window, stretched, except under the panels.
            glBindFramebuffer(GL_FRAMEBUFFER, 0);
            compositor.draw(sceneFb.colorTexture(), fbw, fbh,
                            render::uncoveredRects(fbw, fbh, ui::opaqueWindowRects(sx, sy, fbh)), scale < 1.0f);
            glFlush(); // the composite in a scene of its own, not binned with the panels (see Compositor)
            lap(kDraw);
            ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
            imguiTriangles += ImGui::GetDrawData()->TotalIdxCount / 3;
            lap(kImgui);

            // Scripted run: once the frame is reached and the inspector has shown the agent
            // (and its view) for a few UI frames, save the window and quit.
            if (!o.smokePng.empty() && snap.frame >= o.smokeFrames && ui.selected >= 0 && ui.viewFrame >= 0 &&
                ++smokeReadyFrames > 3) {
                const render::Pixels shot = readWindow(fbw, fbh);
                if (!render::writePng(o.smokePng, shot, &error)) {
                    std::fprintf(stderr, "crowdsim gui: %s\n", error.c_str());
                    status = 1;
                }
                std::printf("crowdsim gui: frame %lld, agent %s selected; screenshot %s (%dx%d)\n", (long long)snap.frame,
                            ui::agentLabel(sc, ui.selected).c_str(), o.smokePng.c_str(), fbw, fbh);
                break;
            }
            if (const std::string shot = script.takeScreenshot(); !shot.empty()) {
                if (!render::writePng(shot, readWindow(fbw, fbh), &error)) {
                    std::fprintf(stderr, "crowdsim gui: %s\n", error.c_str());
                    status = 1;
                } else {
                    std::printf("crowdsim gui: screenshot %s (%dx%d)\n", shot.c_str(), fbw, fbh);
                }
            }
            if (script.quit()) {
                if (!script.error().empty()) {
                    std::fprintf(stderr, "crowdsim gui: script: %s\n", script.error().c_str());
                    status = 3;
                }
                break;
            }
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
            lap(kSwap);
            frameStages.push_back(thisFrame);
            thisFrame = {};
            ++uiFrame;
        }
        if (!frameMs.empty()) {
            std::vector<double> s = frameMs;
            std::sort(s.begin(), s.end());
            const double median = s[s.size() / 2], p95 = s[std::min(s.size() - 1, s.size() * 95 / 100)];
            const auto snap = runner ? runner->snapshot() : nullptr;
            std::printf("crowdsim gui: %zu UI frames, median %.1f ms (%.0f FPS), p95 %.1f ms (%.0f FPS); %zu agents, sim frame %lld\n",
                        s.size(), median, 1000.0 / median, p95, 1000.0 / p95, snap ? snap->agentCount() : size_t(0),
                        snap ? (long long)snap->frame : 0LL);
            // Frames per second as a frame counter shows it: frames in each whole second of the
            // run after the first (start-up) one; the lowest and the median of those seconds.
            std::vector<int> perSecond;
            double clock = 0;
            int inSecond = 0;
            for (double f : frameMs) {
                clock += f;
                ++inSecond;
                if (clock >= 1000.0) {
                    perSecond.push_back(inSecond);
                    clock -= 1000.0, inSecond = 0;
                }
            }
            if (perSecond.size() > 2) {
                std::vector<int> seconds(perSecond.begin() + 1, perSecond.end());
                std::sort(seconds.begin(), seconds.end());
                std::printf("crowdsim gui: FPS per whole second over %zu s: lowest %d, median %d\n", seconds.size(),
                            seconds.front(), seconds[seconds.size() / 2]);
            }
            const double n = double(uiFrame > 0 ? uiFrame : 1);
            std::printf("crowdsim gui: CPU per UI frame: %.1f ms in all threads, %.1f ms in the UI thread; panels: %.0f triangles\n",
                        double(std::clock() - cpuStart) * 1000.0 / CLOCKS_PER_SEC / n, (threadCpu() - uiCpuStart) * 1000.0 / n,
                        double(imguiTriangles) / n);
            std::printf("crowdsim gui: 3D view at %.0f%% of the window at the end\n", viewScale() * 100);
            std::printf("crowdsim gui: per UI frame: scene build %.1f ms, 3D draw %.1f ms, first-person view %.1f ms, "
                        "panels %.1f ms, ImGui draw %.1f ms, swap %.1f ms\n",
                        stageMs[kBuild] / n, stageMs[kDraw] / n, stageMs[kView] / n, stageMs[kPanels] / n,
                        stageMs[kImgui] / n, stageMs[kSwap] / n);
            // The slowest tenth of the frames, stage by stage: what a p95 is made of.
            const double p90 = s[std::min(s.size() - 1, s.size() * 90 / 100)];
            std::array<double, kStages> slow{};
            int slowCount = 0;
            for (size_t k = 0; k < frameMs.size() && k < frameStages.size(); ++k)
                if (frameMs[k] >= p90) {
                    for (int st = 0; st < kStages; ++st) slow[st] += frameStages[k][st];
                    ++slowCount;
                }
            if (slowCount > 0)
                std::printf("crowdsim gui: slowest tenth (>= %.1f ms): scene build %.1f ms, 3D draw %.1f ms, first-person "
                            "view %.1f ms, panels %.1f ms, ImGui draw %.1f ms, swap %.1f ms\n",
                            p90, slow[kBuild] / slowCount, slow[kDraw] / slowCount, slow[kView] / slowCount,
                            slow[kPanels] / slowCount, slow[kImgui] / slowCount, slow[kSwap] / slowCount);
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
        vision.reset();
        if (visionContext) glfwDestroyWindow(visionContext);
        views.reset();
        if (viewContext) glfwDestroyWindow(viewContext);
        if (viewTex) glDeleteTextures(1, &viewTex);
        if (sentTex) glDeleteTextures(1, &sentTex);
    }
    ImGui_ImplOpenGL3_Shutdown();
    ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext();
    glfwDestroyWindow(window);
    glfwTerminate();
    return status;
}

} // namespace crowd::app

// crowdsim gui: the desktop app's entry point and the platform it runs on (a GLFW window
// with an OpenGL 3.3 core context, the GL loader, Dear ImGui with its GLFW and OpenGL 3
// backends), or, without a display, the scene headless. The session itself is the App and
// its parts (app/gui/). The glad loader's function pointers are process-wide, so the app
// does not mix in an OSMesa context: every context it makes comes from the window's driver.
#include <glad/gl.h>

#include <GLFW/glfw3.h>
#include <imgui.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "app/commands.h"
#include "app/gui/app.h"
#include "app/gui/keys.h"
#include "app/gui/options.h"
#include "sim/scenario/scenario.h"
#include "ui/layout.h"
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

int headlessFallback(const std::string& scenario, const std::string& folder, const std::string& why) {
    std::printf("crowdsim: %s; running %s headless instead (crowdsim run).\n", why.c_str(), scenario.c_str());
    std::fflush(stdout);
    // Into the session's own new run folder, as the app's runs: a second start never meets
    // the first one's results.
    std::vector<std::string> args = {scenario, "--frames", "6000", "--out", folder};
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    return runCommand(int(argv.size()), argv.data());
}

void glfwError(int code, const char* text) { std::fprintf(stderr, "crowdsim gui: GLFW error %d: %s\n", code, text); }

// The key names of app/gui/keys.h are what the GLFW backend writes io.KeysDown at.
static_assert(key::kSpace == GLFW_KEY_SPACE && key::kPeriod == GLFW_KEY_PERIOD && key::kEscape == GLFW_KEY_ESCAPE &&
              key::kEnter == GLFW_KEY_ENTER && key::kTab == GLFW_KEY_TAB && key::kHome == GLFW_KEY_HOME);
static_assert(key::kA == GLFW_KEY_A && key::kF == GLFW_KEY_F && key::kS == GLFW_KEY_S && key::kT == GLFW_KEY_T &&
              key::kP == GLFW_KEY_P && key::kY == GLFW_KEY_Y && key::kZ == GLFW_KEY_Z);

// Opens the window (or runs headless without one), sets up Dear ImGui on its context, runs
// the App in it, closes it.
int runInWindow(GuiOptions o, std::shared_ptr<const Scenario> scenario) {
    if (!haveDisplay()) return headlessFallback(o.scenario, o.out, "no display (DISPLAY is not set)");
    glfwSetErrorCallback(glfwError);
    if (!glfwInit()) return headlessFallback(o.scenario, o.out, "the display cannot be opened");
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
    // No depth or stencil on the window: the 3D view has its own depth (in its framebuffer),
    // and a window depth buffer keeps llvmpipe off its fast path for 2D work (the
    // composite of the 3D view; it needs a lone colour buffer).
    glfwWindowHint(GLFW_DEPTH_BITS, 0);
    glfwWindowHint(GLFW_STENCIL_BITS, 0);
    if (!o.sizeGiven && o.smokePng.empty() && o.script.empty()) { // the size the window had when the app last closed
        const ui::Layout last = ui::loadLayout();
        o.width = last.windowWidth, o.height = last.windowHeight;
    }
    GLFWwindow* window = glfwCreateWindow(o.width, o.height, ("crowdsim - " + scenario->name).c_str(), nullptr, nullptr);
    if (!window) {
        glfwTerminate();
        return headlessFallback(o.scenario, o.out, "no OpenGL 3.3 core context on this display");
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
        App app(window, std::move(o), std::move(scenario));
        status = app.run();
    }
    ImGui_ImplOpenGL3_Shutdown();
    ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext();
    glfwDestroyWindow(window);
    glfwTerminate();
    return status;
}

} // namespace

int guiCommand(int argc, char** argv) {
    GuiOptions o;
    if (helpAsked(argc, argv)) return printHelp(guiHelp());
    if (!parseGuiOptions(argc, argv, &o)) return 2;
    ScenarioLoad load = loadScenarioFile(o.scenario);
    if (!load.ok) {
        for (const auto& e : load.errors) std::fprintf(stderr, "%s\n", e.text().c_str());
        return 1;
    }
    return runInWindow(std::move(o), std::make_shared<const Scenario>(std::move(load.scenario)));
}

} // namespace crowd::app

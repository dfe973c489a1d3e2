// A UI script (`crowdsim gui --script FILE`): user actions played through ImGui's input,
// so that GUI tests drive the real widgets and the real viewport, not functions behind
// them. One action per line:
//
//   click NAME          click the widget recorded under NAME (ui::ItemRects)
//   click-world X Y     click the floor point (X, Y) [m] in the 3D view
//   type TEXT           type TEXT into the focused widget
//   key KEY             press enter, escape, tab, ctrl+a, ctrl+s, ctrl+z or ctrl+y
//   wait N              let N UI frames pass
//   wait-sim N          wait until the simulation reaches frame N
//   screenshot PNG      save the window
//   quit                end the app (no unsaved-changes prompt)
//   # ...               a comment
//
// Thread rule: main thread only.
#pragma once

#include <functional>
#include <string>
#include <vector>

struct ImGuiIO;

namespace crowd::ui {
struct ItemRects;
}

namespace crowd::app {

class UiScript {
public:
    /// Reads the script; false with `error` naming the file, line and problem.
    bool load(const std::string& path, std::string* error);
    bool active() const { return mLoaded && !mDone; }
    /// Feeds this UI frame's input; call after the platform backend's NewFrame and before
    /// ImGui::NewFrame. `project` maps a floor point [m] to window pixels (false: off screen).
    void feed(ImGuiIO& io, const ui::ItemRects& items,
              const std::function<bool(float, float, float*, float*)>& project, long long simFrame);
    /// A screenshot the script asks for now (empty: none); cleared by the call.
    std::string takeScreenshot();
    bool quit() const { return mQuit; }
    /// Why the script stopped early (empty: it did not).
    const std::string& error() const { return mError; }

private:
    struct Action {
        std::string verb, arg;
        float x = 0, y = 0;
        int n = 0;
        int line = 0;
    };
    void fail(const Action& a, const std::string& why);
    std::vector<Action> mActions;
    std::string mPath;
    size_t mNext = 0;
    int mPhase = 0;
    int mWaited = 0;
    float mMouseX = -1, mMouseY = -1;
    bool mLoaded = false, mDone = false, mQuit = false;
    std::string mScreenshot, mError;
};

} // namespace crowd::app

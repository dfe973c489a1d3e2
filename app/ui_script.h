// A UI script (`crowdsim gui --script FILE`): user actions played through ImGui's input,
// so that GUI tests drive the real widgets and the real viewport, not functions behind
// them. One action per line:
//
//   click NAME          click the widget recorded under NAME (ui::ItemRects)
//   click-world X Y     click the floor point (X, Y) [m] in the 3D view
//   double-click-world X Y  double-click it
//   move-world X Y      move the mouse over it (no button)
//   drag X0 Y0 X1 Y1 [shift|middle|right]
//                       drag with the left button (or the middle or right one, or with
//                       shift held) from window point (X0, Y0) to (X1, Y1) [window units]
//                       in 8 mouse moves
//   wheel X Y N         turn the wheel N notches (positive: away, zooms in) over (X, Y)
//   probe X Y           print the floor point under window point (X, Y)
//   probe-world X Y     print where the floor point (X, Y) [m] is in the window
//   camera              print the camera (mode, target, distance) and the free part of the window
//   type TEXT           type TEXT into the focused widget
//   key KEY             press enter, escape, tab, home, t, p, f, ctrl+a, ctrl+s, ctrl+z or ctrl+y
//   wait N              let N UI frames pass
//   wait-sim N          wait until the simulation reaches frame N
//   wait-agents N       wait until the shown run has N agents (an edit or a new scene reached it)
//   screenshot PNG      save the window
//   fuzz STEPS SEED     STEPS random user actions, seeded: clicks on the named widgets on
//                       screen, clicks, right-clicks and drags anywhere in the open windows
//                       and the 3D view, typed text and keys; each waits for the UI frames
//                       it takes, never for time. In the Open and Save As dialogs it only
//                       clicks their buttons (the paths the app proposed) or presses Escape,
//                       so it never writes outside the scene's and HOME's folders. Prints
//                       what it did when it ends
//   quit                end the app (no unsaved-changes prompt)
//   crash               end the process at once, as a crash does: no clean exit (tests of
//                       the autosave's recovery file)
//   # ...               a comment
//
// Thread rule: main thread only.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <random>
#include <string>
#include <vector>

struct ImGuiIO;

namespace crowd::ui {
struct ItemRects;
}

namespace crowd::app {

/// What a script asks of the viewport's camera, as of this UI frame.
struct ScriptView {
    /// A floor point [m] to window units; false when it is off screen.
    std::function<bool(float, float, float*, float*)> project;
    /// A window point to the floor point under it [m]; false when it misses the floor.
    std::function<bool(float, float, float*, float*)> unproject;
    /// The camera and the free part of the window, on one line.
    std::function<std::string()> describe;
};

class UiScript {
public:
    /// Reads the script; false with `error` naming the file, line and problem.
    bool load(const std::string& path, std::string* error);
    bool active() const { return mLoaded && !mDone; }
    /// Feeds this UI frame's input; call after the platform backend's NewFrame and before
    /// ImGui::NewFrame.
    void feed(ImGuiIO& io, const ui::ItemRects& items, const ScriptView& view, long long simFrame, long long runAgents);
    /// A screenshot the script asks for now (empty: none); cleared by the call.
    std::string takeScreenshot();
    bool quit() const { return mQuit; }
    /// A fuzz action is running: it may click Quit, which must not end the session.
    bool fuzzing() const { return active() && mNext < mActions.size() && mActions[mNext].verb == "fuzz"; }
    /// Why the script stopped early (empty: it did not).
    const std::string& error() const { return mError; }

private:
    struct Action {
        std::string verb, arg;
        float x = 0, y = 0;
        float x1 = 0, y1 = 0; ///< drag: where it ends.
        int button = 0;       ///< drag: ImGuiMouseButton.
        bool shift = false;   ///< drag: with shift held.
        int n = 0;
        int line = 0;
        uint64_t seed = 0; ///< fuzz: its random sequence.
    };
    void fail(const Action& a, const std::string& why);
    /// One UI frame of the fuzz action; true when its last step is done.
    bool fuzz(ImGuiIO& io, const ui::ItemRects& items, const Action& a);
    /// One random user gesture, played over a few UI frames.
    struct Gesture {
        enum Kind : uint8_t { Click, RightClick, Drag, Type, Key } kind = Click;
        float x0 = 0, y0 = 0, x1 = 0, y1 = 0; ///< Where it starts and (a drag) ends [px].
        std::string text;                     ///< Type: the text; Key: the key's name.
    };
    Gesture randomGesture(const ui::ItemRects& items, const ImGuiIO& io);
    std::mt19937_64 mRandom;
    Gesture mGesture;
    int mFuzzDone = 0;                      ///< Steps of the running fuzz action done.
    std::map<std::string, int> mFuzzCounts; ///< Gestures by kind, for the closing line.
    std::vector<Action> mActions;
    std::string mPath;
    size_t mNext = 0;
    int mPhase = 0;
    int mWaited = 0;
    float mMouseX = -1, mMouseY = -1;
    float mDoubleClickTime = 0.3f; ///< ImGui's, while a double-click stretches it [s].
    bool mLoaded = false, mDone = false, mQuit = false;
    std::string mScreenshot, mError;
};

} // namespace crowd::app

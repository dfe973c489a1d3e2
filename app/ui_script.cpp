#include "app/ui_script.h"

#include <imgui.h>

#include <imgui_internal.h> // the window list: where the fuzzer clicks

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

#include "app/gui/keys.h"
#include "ui/editor.h"

namespace crowd::app {

namespace {
constexpr int kItemPatience = 180; // UI frames to wait for a widget to appear (menus open, windows fade in)

// The keys a script presses (io.KeysDown indices, app/gui/keys.h); ctrl+ sets io.KeyCtrl too.
constexpr int kKeys[] = {key::kEnter, key::kEscape, key::kTab, key::kHome, key::kT, key::kP, key::kF,
                         key::kA,     key::kS,      key::kZ,   key::kY};

// The keys only the fuzzer presses: the viewport's shortcuts and the editor's.
constexpr int kFuzzKeys[] = {key::kSpace, key::kPeriod, key::kT, key::kF, key::kP, key::kHome, 'O'};
constexpr int kGestureFrames = 4; // a click: hover, press, release, one frame for what it opened

constexpr int kDragMoves = 8; // mouse moves a scripted drag takes

int keyOf(const std::string& k) {
    return k == "enter" ? key::kEnter : k == "escape" ? key::kEscape : k == "tab" ? key::kTab
         : k == "home" ? key::kHome : k == "t" ? key::kT : k == "p" ? key::kP : k == "f" ? key::kF
         : k == "ctrl+a" ? key::kA : k == "ctrl+s" ? key::kS : k == "ctrl+z" ? key::kZ : key::kY;
}
} // namespace

bool UiScript::load(const std::string& path, std::string* error) {
    std::ifstream in(path);
    if (!in) {
        *error = path + ": cannot open the script";
        return false;
    }
    mPath = path;
    int number = 0;
    for (std::string line; std::getline(in, line);) {
        ++number;
        const size_t b = line.find_first_not_of(" \t");
        if (b == std::string::npos || line[b] == '#') continue;
        line = line.substr(b);
        Action a;
        a.line = number;
        const size_t sp = line.find(' ');
        a.verb = line.substr(0, sp);
        a.arg = sp == std::string::npos ? "" : line.substr(sp + 1);
        auto bad = [&](const std::string& why) {
            *error = path + ":" + std::to_string(number) + ": " + why;
            return false;
        };
        if (a.verb == "click" || a.verb == "type" || a.verb == "screenshot") {
            if (a.arg.empty()) return bad(a.verb + " needs an argument");
        } else if (a.verb == "click-world" || a.verb == "double-click-world" || a.verb == "move-world" ||
                   a.verb == "probe-world") {
            if (std::sscanf(a.arg.c_str(), "%f %f", &a.x, &a.y) != 2) return bad(a.verb + " expects X Y in metres");
        } else if (a.verb == "probe") {
            if (std::sscanf(a.arg.c_str(), "%f %f", &a.x, &a.y) != 2) return bad("probe expects X Y in window units");
        } else if (a.verb == "drag") {
            char how[16] = {};
            const int n = std::sscanf(a.arg.c_str(), "%f %f %f %f %15s", &a.x, &a.y, &a.x1, &a.y1, how);
            const std::string h = how;
            if (n < 4 || (n == 5 && h != "shift" && h != "middle" && h != "right"))
                return bad("drag expects X0 Y0 X1 Y1 in window units, then shift, middle or right");
            a.shift = h == "shift", a.button = h == "middle" ? 2 : h == "right" ? 1 : 0;
        } else if (a.verb == "wheel") {
            if (std::sscanf(a.arg.c_str(), "%f %f %f", &a.x, &a.y, &a.x1) != 3) return bad("wheel expects X Y NOTCHES");
        } else if (a.verb == "fuzz") {
            unsigned long long seed = 0;
            if (std::sscanf(a.arg.c_str(), "%d %llu", &a.n, &seed) != 2 || a.n < 0) return bad("fuzz expects STEPS SEED");
            a.seed = seed;
        } else if (a.verb == "wait" || a.verb == "wait-sim" || a.verb == "wait-agents") {
            if (std::sscanf(a.arg.c_str(), "%d", &a.n) != 1 || a.n < 0) return bad(a.verb + " expects a count >= 0");
        } else if (a.verb == "key") {
            static const char* keys[] = {"enter", "escape", "tab", "home", "t", "p", "f", "ctrl+a", "ctrl+s", "ctrl+z", "ctrl+y"};
            bool known = false;
            for (const char* k : keys) known = known || a.arg == k;
            if (!known) return bad("key expects enter, escape, tab, home, t, p, f, ctrl+a, ctrl+s, ctrl+z or ctrl+y");
        } else if (a.verb != "quit" && a.verb != "crash" && a.verb != "camera") {
            return bad("unknown action '" + a.verb + "' (click, click-world, double-click-world, move-world, drag, wheel, "
                       "type, key, wait, wait-sim, wait-agents, probe, probe-world, camera, screenshot, fuzz, quit, crash)");
        }
        mActions.push_back(std::move(a));
    }
    mLoaded = true;
    return true;
}

void UiScript::fail(const Action& a, const std::string& why) {
    mError = mPath + ":" + std::to_string(a.line) + ": " + why;
    mDone = true;
    mQuit = true;
}

std::string UiScript::takeScreenshot() {
    std::string s;
    s.swap(mScreenshot);
    return s;
}

void UiScript::feed(ImGuiIO& io, const ui::ItemRects& items, const ScriptView& view, long long simFrame,
                    long long runAgents) {
    if (!active()) return;
    // The script owns the mouse: the real pointer (or its absence under Xvfb) is ignored.
    io.MousePos = ImVec2(mMouseX, mMouseY);
    for (bool& d : io.MouseDown) d = false;
    for (int k : kKeys) io.KeysDown[k] = false;
    for (int k : kFuzzKeys) io.KeysDown[k] = false;
    io.KeyCtrl = false;
    io.KeyShift = false;
    if (mNext >= mActions.size()) {
        mDone = true;
        return;
    }
    const Action& a = mActions[mNext];
    auto next = [&] {
        ++mNext;
        mPhase = 0;
        mWaited = 0;
    };
    if (a.verb == "click" || a.verb == "click-world") {
        // Frame 0: move there (hover); frame 1: press; frame 2: release.
        if (mPhase == 0) {
            float x = 0, y = 0;
            if (a.verb == "click") {
                auto it = items.centre.find(a.arg);
                if (it == items.centre.end()) {
                    if (++mWaited > kItemPatience) fail(a, "no widget named '" + a.arg + "' is on screen");
                    return;
                }
                x = it->second.first, y = it->second.second;
            } else if (!view.project(a.x, a.y, &x, &y)) {
                fail(a, "the floor point is not in the view");
                return;
            }
            mMouseX = x, mMouseY = y;
            io.MousePos = ImVec2(x, y);
            mPhase = 1;
        } else if (mPhase == 1) {
            io.MouseDown[0] = true;
            mPhase = 2;
        } else if (++mPhase > 3) {
            next();
        }
    } else if (a.verb == "double-click-world") {
        // Move, press, release, press, release. ImGui tells a double-click by the time
        // between the presses: stretched for the second one, so a slow frame cannot split it.
        if (mPhase == 0) {
            float x = 0, y = 0;
            if (!view.project(a.x, a.y, &x, &y)) return fail(a, "the floor point is not in the view");
            mMouseX = x, mMouseY = y;
            io.MousePos = ImVec2(x, y);
            mDoubleClickTime = io.MouseDoubleClickTime;
        }
        if (mPhase == 3) io.MouseDoubleClickTime = 1e9f;
        if (mPhase == 4) io.MouseDoubleClickTime = mDoubleClickTime;
        io.MouseDown[0] = mPhase == 1 || mPhase == 3;
        if (++mPhase > 5) next();
    } else if (a.verb == "move-world") {
        float x = 0, y = 0;
        if (!view.project(a.x, a.y, &x, &y)) return fail(a, "the floor point is not in the view");
        mMouseX = x, mMouseY = y;
        io.MousePos = ImVec2(x, y);
        if (++mPhase > 2) next();
    } else if (a.verb == "drag") {
        // Frame 0: move to the start; 1: press; 2..kDragMoves+1: move; then release.
        const float t = std::clamp(float(mPhase - 1) / kDragMoves, 0.0f, 1.0f);
        mMouseX = a.x + (a.x1 - a.x) * t, mMouseY = a.y + (a.y1 - a.y) * t;
        io.MousePos = ImVec2(mMouseX, mMouseY);
        io.MouseDown[a.button] = mPhase >= 1 && mPhase <= kDragMoves + 1;
        io.KeyShift = a.shift;
        if (++mPhase > kDragMoves + 3) next();
    } else if (a.verb == "wheel") {
        mMouseX = a.x, mMouseY = a.y;
        io.MousePos = ImVec2(a.x, a.y);
        if (mPhase == 1) io.MouseWheel += a.x1;
        if (++mPhase > 2) next();
    } else if (a.verb == "probe" || a.verb == "probe-world") {
        // A window point to the floor, or a floor point to the window.
        const bool toFloor = a.verb == "probe";
        float u = 0, v = 0;
        const bool ok = toFloor ? view.unproject(a.x, a.y, &u, &v) : view.project(a.x, a.y, &u, &v);
        std::printf("crowdsim gui: %s %.2f %.2f: ", a.verb.c_str(), a.x, a.y);
        if (ok) std::printf("%s %.3f %.3f\n", toFloor ? "floor" : "window", u, v);
        else std::printf("%s\n", toFloor ? "no floor" : "off screen");
        std::fflush(stdout);
        next();
    } else if (a.verb == "camera") {
        std::printf("crowdsim gui: camera: %s\n", view.describe().c_str());
        std::fflush(stdout);
        next();
    } else if (a.verb == "type") {
        io.AddInputCharactersUTF8(a.arg.c_str());
        next();
    } else if (a.verb == "key") {
        if (mPhase == 0) {
            const std::string& k = a.arg;
            io.KeyCtrl = k.rfind("ctrl+", 0) == 0;
            io.KeysDown[keyOf(k)] = true;
            mPhase = 1;
        } else if (++mPhase > 2) {
            next();
        }
    } else if (a.verb == "wait") {
        if (++mWaited > a.n) next();
    } else if (a.verb == "wait-sim") {
        if (simFrame >= a.n) next();
        else if (++mWaited > 50 * 600) fail(a, "the simulation did not reach frame " + std::to_string(a.n));
    } else if (a.verb == "wait-agents") {
        if (runAgents == a.n) next();
        else if (++mWaited > 50 * 600) fail(a, "the run did not get " + std::to_string(a.n) + " agents");
    } else if (a.verb == "fuzz") {
        if (fuzz(io, items, a)) next();
    } else if (a.verb == "screenshot") {
        mScreenshot = a.arg;
        next();
    } else if (a.verb == "crash") {
        std::fflush(stdout);
        std::_Exit(70);
    } else if (a.verb == "quit") {
        mQuit = true;
        mDone = true;
    }
}

UiScript::Gesture UiScript::randomGesture(const ui::ItemRects& items, const ImGuiIO& io) {
    std::mt19937_64& r = mRandom;
    auto uniform = [&](float lo, float hi) { return std::uniform_real_distribution<float>(lo, hi)(r); };
    Gesture g;
    // A point in a random window on screen (menus, popups and panels), else anywhere.
    auto somewhere = [&](float* x, float* y) {
        std::vector<const ImGuiWindow*> open;
        for (const ImGuiWindow* w : ImGui::GetCurrentContext()->Windows)
            if (w->Active && !w->Hidden && !(w->Flags & ImGuiWindowFlags_Tooltip) && w->Size.x > 1 && w->Size.y > 1) open.push_back(w);
        if (open.empty() || r() % 4 == 0) {
            *x = uniform(0, io.DisplaySize.x), *y = uniform(0, io.DisplaySize.y); // the 3D view, mostly
            return;
        }
        const ImGuiWindow* w = open[r() % open.size()];
        *x = uniform(w->Pos.x, w->Pos.x + w->Size.x), *y = uniform(w->Pos.y, w->Pos.y + w->Size.y);
    };
    // In the file dialogs only their buttons and Escape: a typed path, or a click in their
    // folder lists (which climb with ../), would save or open anywhere on the machine, and a
    // scene opened from elsewhere would then be saved over by Ctrl+S.
    for (const ImGuiPopupData& popup : ImGui::GetCurrentContext()->OpenPopupStack) {
        const char* name = popup.Window ? popup.Window->Name : "";
        if (std::strcmp(name, "Save scene as") != 0 && std::strcmp(name, "Open scene") != 0) continue;
        static const char* buttons[] = {"file/confirm save", "file/replace", "file/keep", "file/confirm open"};
        std::vector<std::pair<float, float>> on;
        for (const char* b : buttons)
            if (auto it = items.centre.find(b); it != items.centre.end()) on.push_back(it->second);
        if (on.empty() || r() % 4 == 0) {
            g.kind = Gesture::Key, g.text = "escape";
        } else {
            const auto& [x, y] = on[r() % on.size()];
            g.kind = Gesture::Click, g.x0 = x, g.y0 = y, g.text = "file dialog";
        }
        return g;
    }
    const unsigned pick = unsigned(r() % 100);
    if (pick < 40 && !items.centre.empty()) {
        // A named widget: the editor's and panels' buttons, fields, menus and tools.
        auto any = [&] { return std::next(items.centre.begin(), long(r() % items.centre.size())); };
        auto it = any();
        if (it->first == "file/new" && r() % 8) it = any(); // a long run stays mostly on the scene it was given
        g.kind = Gesture::Click, g.x0 = it->second.first, g.y0 = it->second.second;
        g.text = it->first;
    } else if (pick < 70) {
        g.kind = r() % 8 ? Gesture::Click : Gesture::RightClick;
        somewhere(&g.x0, &g.y0);
    } else if (pick < 80) {
        g.kind = Gesture::Drag;
        somewhere(&g.x0, &g.y0);
        g.x1 = g.x0 + uniform(-150, 150), g.y1 = g.y0 + uniform(-100, 100);
    } else if (pick < 90) {
        // Text that fields take and text they must refuse.
        static const char* texts[] = {"a", "Zoe", "12", "-3.5", "0", "1e9", "nan", "exit", "fact_1", " ", "../x.json",
                                      "\xc3\xa9t\xc3\xa9", "9999999", "#", "\"quoted\""};
        g.kind = Gesture::Type, g.text = texts[r() % (sizeof texts / sizeof *texts)];
    } else {
        static const char* keys[] = {"enter", "escape", "tab", "ctrl+a", "ctrl+s", "ctrl+z", "ctrl+y", "ctrl+z",
                                     "space", "period", "t", "f", "p", "home", "ctrl+o"};
        g.kind = Gesture::Key, g.text = keys[r() % (sizeof keys / sizeof *keys)];
    }
    return g;
}

bool UiScript::fuzz(ImGuiIO& io, const ui::ItemRects& items, const Action& a) {
    if (mPhase == 0 && mFuzzDone == 0 && mWaited == 0) {
        mRandom.seed(a.seed);
        mFuzzCounts.clear();
        mWaited = 1;
    }
    if (mFuzzDone >= a.n) {
        std::string counts;
        for (const auto& [kind, n] : mFuzzCounts) counts.append(counts.empty() ? "" : ", ").append(kind).append(" ").append(std::to_string(n));
        std::printf("crowdsim gui: fuzz: %d steps (seed %llu): %s\n", mFuzzDone, (unsigned long long)a.seed, counts.c_str());
        std::fflush(stdout);
        mFuzzDone = 0;
        return true;
    }
    if (mPhase == 0) {
        mGesture = randomGesture(items, io);
        static const char* kinds[] = {"clicks", "right-clicks", "drags", "typed", "keys"};
        ++mFuzzCounts[mGesture.kind == Gesture::Click && !mGesture.text.empty() ? "named clicks" : kinds[mGesture.kind]];
    }
    const Gesture& g = mGesture;
    const int phase = mPhase++;
    auto done = [&] {
        mPhase = 0;
        ++mFuzzDone;
        return false;
    };
    switch (g.kind) {
    case Gesture::Click:
    case Gesture::RightClick: {
        const int button = g.kind == Gesture::Click ? 0 : 1;
        mMouseX = g.x0, mMouseY = g.y0;
        io.MousePos = ImVec2(mMouseX, mMouseY);
        io.MouseDown[button] = phase == 1;
        return phase + 1 >= kGestureFrames ? done() : false;
    }
    case Gesture::Drag: {
        constexpr int kMoves = 4;
        const float t = std::clamp(float(phase - 1) / kMoves, 0.0f, 1.0f);
        mMouseX = g.x0 + (g.x1 - g.x0) * t, mMouseY = g.y0 + (g.y1 - g.y0) * t;
        io.MousePos = ImVec2(mMouseX, mMouseY);
        io.MouseDown[0] = phase >= 1 && phase <= kMoves + 1;
        return phase >= kMoves + 3 ? done() : false;
    }
    case Gesture::Type:
        io.AddInputCharactersUTF8(g.text.c_str());
        return done();
    case Gesture::Key: {
        if (phase == 0) {
            const bool ctrl = g.text.rfind("ctrl+", 0) == 0;
            const std::string k = ctrl ? g.text.substr(5) : g.text;
            io.KeyCtrl = ctrl;
            const int code = k == "enter" ? key::kEnter : k == "escape" ? key::kEscape : k == "tab" ? key::kTab
                           : k == "space" ? key::kSpace : k == "period" ? key::kPeriod : k == "home" ? key::kHome
                           : std::toupper((unsigned char)k[0]);
            io.KeysDown[code] = true;
        }
        return phase >= 2 ? done() : false;
    }
    }
    return done();
}

} // namespace crowd::app

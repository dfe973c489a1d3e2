#include "app/ui_script.h"

#include <imgui.h>

#include <cstdio>
#include <fstream>
#include <sstream>

#include "app/gui/keys.h"
#include "ui/editor.h"

namespace crowd::app {

namespace {
constexpr int kItemPatience = 180; // UI frames to wait for a widget to appear (menus open, windows fade in)

// The keys a script presses (io.KeysDown indices, app/gui/keys.h); ctrl+ sets io.KeyCtrl too.
constexpr int kKeys[] = {key::kEnter, key::kEscape, key::kTab, key::kA, key::kS, key::kZ, key::kY};

int keyOf(const std::string& k) {
    return k == "enter" ? key::kEnter : k == "escape" ? key::kEscape : k == "tab" ? key::kTab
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
        } else if (a.verb == "click-world") {
            if (std::sscanf(a.arg.c_str(), "%f %f", &a.x, &a.y) != 2) return bad("click-world expects X Y in metres");
        } else if (a.verb == "wait" || a.verb == "wait-sim") {
            if (std::sscanf(a.arg.c_str(), "%d", &a.n) != 1 || a.n < 0) return bad(a.verb + " expects a count >= 0");
        } else if (a.verb == "key") {
            static const char* keys[] = {"enter", "escape", "tab", "ctrl+a", "ctrl+s", "ctrl+z", "ctrl+y"};
            bool known = false;
            for (const char* k : keys) known = known || a.arg == k;
            if (!known) return bad("key expects enter, escape, tab, ctrl+a, ctrl+s, ctrl+z or ctrl+y");
        } else if (a.verb != "quit") {
            return bad("unknown action '" + a.verb + "' (click, click-world, type, key, wait, wait-sim, screenshot, quit)");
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

void UiScript::feed(ImGuiIO& io, const ui::ItemRects& items,
                    const std::function<bool(float, float, float*, float*)>& project, long long simFrame) {
    if (!active()) return;
    // The script owns the mouse: the real pointer (or its absence under Xvfb) is ignored.
    io.MousePos = ImVec2(mMouseX, mMouseY);
    for (bool& d : io.MouseDown) d = false;
    for (int k : kKeys) io.KeysDown[k] = false;
    io.KeyCtrl = false;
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
            } else if (!project(a.x, a.y, &x, &y)) {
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
    } else if (a.verb == "screenshot") {
        mScreenshot = a.arg;
        next();
    } else if (a.verb == "quit") {
        mQuit = true;
        mDone = true;
    }
}

} // namespace crowd::app

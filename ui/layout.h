// Where the app's panels stand: in a left, a right and a bottom bar around the 3D view,
// each of which collapses to its edge and can be dragged wider or narrower, instead of
// floating over the scene. Debian's Dear ImGui 1.86 has no docking, so the bars are built
// here: this file is their arithmetic and their file (which panels are open, the bars'
// sizes and the window's size, kept from one start to the next); the app places the
// panels' windows in the rectangles it gives. Pure functions but the file's.
#pragma once

#include <string>
#include <vector>

namespace crowd::ui {

/// A rectangle of the window [window units, from the top-left].
struct Box {
    float x = 0, y = 0, w = 0, h = 0;
};

struct Bar {
    float size = 0;         ///< Width of a side bar, height of the bottom bar [window units].
    bool collapsed = false; ///< Folded to the window's edge: the view takes its place.
};

/// What the user arranged; the defaults are View > Reset layout's.
struct Layout {
    Bar left{430}, right{440}, bottom{290};
    // Open panels. The Agent panel shows only while an agent is selected.
    bool run = true, agent = true, conversations = true, metrics = true, llm = false;
    bool environment = false, people = false, relations = false, facts = false, events = false;
    int windowWidth = 1600, windowHeight = 900; ///< At the last exit [window units]. [Limit: 320..8192 x 240..8192]
};

inline constexpr float kMinBar = 160; ///< The narrowest a bar is dragged to [window units].

/// The bars' and the view's rectangles in a `width` x `height` window whose menu bar is `top`
/// and status line `status` high [window units]. A bar with no panel to show (`leftUsed`,
/// ...) or collapsed takes no room; the bottom bar spans the whole width under the side bars;
/// each bar keeps at least kMinBar and leaves the view at least a third of the window.
struct Arrangement {
    Box left, right, bottom; ///< Empty (w or h 0) when the bar takes no room.
    Box view;                ///< What the panels leave to the 3D view.
};
Arrangement arrange(const Layout& layout, float width, float height, float top, float status, bool leftUsed,
                    bool rightUsed, bool bottomUsed);

/// Splits `length` among panels stacked in a bar: a collapsed one (`collapsed[i]`) gets
/// `title` (its title bar), the others share the rest equally. Returns each one's length.
std::vector<float> stack(float length, const std::vector<bool>& collapsed, float title);

/// The layout as text ("key value" lines) and back; unknown keys and bad values are skipped
/// (a file from another version still opens), sizes are clamped to their limits.
std::string layoutText(const Layout& layout);
Layout parseLayout(const std::string& text);

/// $XDG_CONFIG_HOME/crowdsim/layout.txt, else ~/.config/crowdsim/layout.txt; empty when
/// neither can be named.
std::string layoutFile();
/// The saved layout (the defaults when there is none).
Layout loadLayout();
/// Writes it; false when the file cannot be written.
bool saveLayout(const Layout& layout);

} // namespace crowd::ui

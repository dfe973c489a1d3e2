#include "ui/layout.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace crowd::ui {

namespace fs = std::filesystem;

Arrangement arrange(const Layout& l, float W, float H, float top, float status, bool leftUsed, bool rightUsed,
                    bool bottomUsed) {
    Arrangement a;
    const float below = H - status;
    // Each bar at most what leaves the view a third of the window (a small window shrinks
    // the bars, never the view to nothing).
    auto fit = [](float want, float room) { return std::max(0.0f, std::min(std::max(want, kMinBar), room)); };
    const float bottom = bottomUsed && !l.bottom.collapsed ? fit(l.bottom.size, (below - top) * 2 / 3) : 0;
    const float sideTop = top, sideBottom = below - bottom;
    const float left = leftUsed && !l.left.collapsed ? fit(l.left.size, W / 3) : 0;
    const float right = rightUsed && !l.right.collapsed ? fit(l.right.size, W / 3) : 0;
    if (left > 0) a.left = {0, sideTop, left, sideBottom - sideTop};
    if (right > 0) a.right = {W - right, sideTop, right, sideBottom - sideTop};
    if (bottom > 0) a.bottom = {0, below - bottom, W, bottom};
    a.view = {left, top, std::max(1.0f, W - left - right), std::max(1.0f, sideBottom - top)};
    return a;
}

std::vector<float> stack(float length, const std::vector<bool>& collapsed, float title) {
    std::vector<float> out(collapsed.size(), title);
    const long open = std::count(collapsed.begin(), collapsed.end(), false);
    if (open == 0) return out;
    const float share = std::max(title, (length - title * float(long(collapsed.size()) - open)) / float(open));
    for (size_t i = 0; i < collapsed.size(); ++i)
        if (!collapsed[i]) out[i] = share;
    return out;
}

namespace {

struct Field {
    const char* key;
    bool Layout::*flag;
};
constexpr Field kPanels[] = {
    {"panel.run", &Layout::run},
    {"panel.agent", &Layout::agent},
    {"panel.conversations", &Layout::conversations},
    {"panel.metrics", &Layout::metrics},
    {"panel.llm", &Layout::llm},
    {"panel.environment", &Layout::environment},
    {"panel.people", &Layout::people},
    {"panel.relations", &Layout::relations},
    {"panel.facts", &Layout::facts},
    {"panel.events", &Layout::events},
};
struct BarField {
    const char* key;
    Bar Layout::*bar;
};
constexpr BarField kBars[] = {{"bar.left", &Layout::left}, {"bar.right", &Layout::right}, {"bar.bottom", &Layout::bottom}};

} // namespace

std::string layoutText(const Layout& l) {
    std::ostringstream out;
    out << "# crowdsim window layout: written at exit, read at start\n";
    out << "window " << l.windowWidth << " " << l.windowHeight << "\n";
    for (const BarField& b : kBars) out << b.key << " " << (l.*b.bar).size << " " << ((l.*b.bar).collapsed ? 1 : 0) << "\n";
    for (const Field& f : kPanels) out << f.key << " " << (l.*f.flag ? 1 : 0) << "\n";
    return out.str();
}

Layout parseLayout(const std::string& text) {
    Layout l;
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);) {
        std::istringstream words(line);
        std::string key;
        if (!(words >> key) || key[0] == '#') continue;
        if (key == "window") {
            int w = 0, h = 0;
            if (words >> w >> h) l.windowWidth = std::clamp(w, 320, 8192), l.windowHeight = std::clamp(h, 240, 8192);
            continue;
        }
        for (const BarField& b : kBars) {
            float size = 0;
            int collapsed = 0;
            if (key == b.key && words >> size >> collapsed)
                l.*b.bar = Bar{std::clamp(size, kMinBar, 4096.0f), collapsed != 0};
        }
        for (const Field& f : kPanels) {
            int on = 0;
            if (key == f.key && words >> on) l.*f.flag = on != 0;
        }
    }
    return l;
}

std::string layoutFile() {
    if (const char* x = std::getenv("XDG_CONFIG_HOME"); x && *x) return (fs::path(x) / "crowdsim" / "layout.txt").string();
    if (const char* h = std::getenv("HOME"); h && *h) return (fs::path(h) / ".config" / "crowdsim" / "layout.txt").string();
    return {};
}

Layout loadLayout() {
    const std::string path = layoutFile();
    std::ifstream in(path);
    if (path.empty() || !in) return Layout{};
    std::stringstream text;
    text << in.rdbuf();
    return parseLayout(text.str());
}

bool saveLayout(const Layout& l) {
    const std::string path = layoutFile();
    if (path.empty()) return false;
    std::error_code ec;
    fs::create_directories(fs::path(path).parent_path(), ec);
    // Written beside and renamed over: a crash mid-write leaves the old layout.
    const std::string part = path + ".part";
    {
        std::ofstream out(part, std::ios::trunc);
        if (!(out << layoutText(l))) return false;
    }
    fs::rename(part, path, ec);
    return !ec;
}

} // namespace crowd::ui

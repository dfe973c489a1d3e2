#include "render/hud.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "sim/world/state.h"

namespace crowd::render {

namespace {

constexpr Color kPanel{0, 0, 0, 0.6f};
constexpr Color kText{1, 1, 1, 1};
constexpr Color kDim{0.8f, 0.8f, 0.8f, 1};
// Rings are drawn on the floor with some transparency: their swatches are shown on a tile of
// the primitive floor's colour (render_scene.cpp), as they look in the picture.
constexpr Color kFloorTile{0.78f, 0.76f, 0.70f, 1};

/// Glyph metrics at scale s [px].
struct Metrics {
    float s, pad, lineH, glyphH, swatchW;
    explicit Metrics(float scale)
        : s(scale), pad(4 * scale), lineH(11 * scale), glyphH(7 * scale), swatchW(11 * scale) {}
};

void swatch(RenderScene& scene, const LegendEntry& e, float x0, float y0, const Metrics& m) {
    if (e.color.a <= 0) return; // a count of what the legend left out
    const float x1 = x0 + m.glyphH, y1 = y0 + m.glyphH;
    if (!e.ring) {
        scene.screenRects.push_back({x0, y0, x1, y1, {e.color.r, e.color.g, e.color.b, 1}});
        return;
    }
    const float b = std::max(1.0f, m.s);
    scene.screenRects.push_back({x0, y0, x1, y1, kFloorTile});
    scene.screenRects.push_back({x0, y0, x1, y0 + b, e.color});
    scene.screenRects.push_back({x0, y1 - b, x1, y1, e.color});
    scene.screenRects.push_back({x0, y0 + b, x0 + b, y1 - b, e.color});
    scene.screenRects.push_back({x1 - b, y0 + b, x1, y1 - b, e.color});
}

const char* colorByName(ColorBy c) {
    switch (c) {
    case ColorBy::Role: return "role";
    case ColorBy::State: return "state";
    case ColorBy::Group: return "walking group";
    case ColorBy::Mbti: return "MBTI type";
    case ColorBy::Knows: return "knows a fact";
    }
    return "";
}

} // namespace

std::string clockText(double seconds) {
    const long long tenths = std::llround(std::max(0.0, seconds) * 10);
    char buf[48];
    std::snprintf(buf, sizeof buf, "%02lld:%02lld.%lld", tenths / 600, tenths / 10 % 60, tenths % 10);
    return buf;
}

HudLayout addVideoHud(RenderScene& scene, const sim::Scenario& sc, const sim::SimState& s, const SceneOptions& so,
                      const HudOptions& hud) {
    HudLayout out;
    const Metrics m(std::max(1.0f, hud.scale));
    const float margin = 6 * m.s;

    // Top left, over the sky the overview leaves above the far wall: clock, frame, scene.
    std::vector<std::pair<std::string, Color>> lines;
    std::string line = clockText(double(s.frame) / std::max(1.0, double(sc.params.fps)));
    lines.push_back({line.append("   frame ").append(std::to_string(s.frame)), kText});
    lines.push_back({sc.name, kDim});
    if (hud.followId >= 0) {
        std::string follow = "following agent ";
        lines.push_back({follow.append(std::to_string(hud.followId)), kDim});
    }
    float w = 0;
    for (const auto& l : lines) w = std::max(w, textWidth(l.first, m.s));
    out.clock = {margin, margin, margin + w + 2 * m.pad,
                 margin + float(lines.size()) * m.lineH - (m.lineH - m.glyphH) + 2 * m.pad, kPanel};
    scene.screenRects.push_back(out.clock);
    for (size_t k = 0; k < lines.size(); ++k)
        scene.screenTexts.push_back({out.clock.x0 + m.pad, out.clock.y0 + m.pad + float(k) * m.lineH, lines[k].first,
                                     lines[k].second, m.s});
    if (!hud.legend) return out;

    // Bottom, over the near wall: the legend's entries flowed left to right in rows as wide
    // as the frame, its title first.
    const std::vector<LegendEntry> entries = colorLegend(sc, s, so);
    std::string title = "colour by ";
    title.append(colorByName(so.colorBy)).append(":");
    const float gap = 3 * m.glyphH, maxW = float(hud.width) - 2 * margin - 2 * m.pad;
    struct Placed {
        float x;
        int row;
    };
    std::vector<Placed> at; // title, then each entry
    float x = 0, widest = 0;
    int row = 0;
    for (size_t k = 0; k <= entries.size(); ++k) {
        const float itemW = k == 0 ? textWidth(title, m.s) : m.swatchW + textWidth(entries[k - 1].label, m.s);
        if (x > 0 && x + gap + itemW > maxW) x = 0, ++row;
        else if (x > 0) x += gap;
        at.push_back({x, row});
        x += itemW;
        widest = std::max(widest, x);
    }
    const float h = float(row + 1) * m.lineH - (m.lineH - m.glyphH) + 2 * m.pad;
    out.legend = {margin, float(hud.height) - margin - h, margin + widest + 2 * m.pad, float(hud.height) - margin, kPanel};
    scene.screenRects.push_back(out.legend);
    for (size_t k = 0; k < at.size(); ++k) {
        const float ix = out.legend.x0 + m.pad + at[k].x, iy = out.legend.y0 + m.pad + float(at[k].row) * m.lineH;
        if (k == 0) {
            scene.screenTexts.push_back({ix, iy, title, kDim, m.s});
            continue;
        }
        swatch(scene, entries[k - 1], ix, iy, m);
        scene.screenTexts.push_back({ix + m.swatchW, iy, entries[k - 1].label, kText, m.s});
    }
    return out;
}

} // namespace crowd::render

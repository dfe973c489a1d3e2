#include "render/text.h"

#include <glad/gl.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#include <stb_easy_font.h>
#pragma GCC diagnostic pop

#include "render/meshes.h"

namespace crowd::render {

namespace {

/// The glyph atlas: stb_easy_font's printable characters (32..126) in cells of kCellW x
/// kCellH px, kAtlasCols to a row; a character's pixels at its cell's top left, y down,
/// exactly where stb_easy_font_print(0, 0) puts its rectangles.
constexpr int kCellW = 8, kCellH = 10, kAtlasCols = 16, kAtlasRows = 6; // glyphs span x 0..7, y 0..9

/// Screen-space rectangle (pixels, y down) as two triangles at z = 0.
void screenRect(std::vector<FlatVertex>& out, float x0, float y0, float x1, float y1, const Color& c) {
    const FlatVertex q[4] = {{{x0, y0, 0}, {c.r, c.g, c.b, c.a}}, {{x1, y0, 0}, {c.r, c.g, c.b, c.a}},
                             {{x1, y1, 0}, {c.r, c.g, c.b, c.a}}, {{x0, y1, 0}, {c.r, c.g, c.b, c.a}}};
    for (int i : {0, 1, 2, 0, 2, 3}) out.push_back(q[i]);
}

/// One line of stb_easy_font's printable ASCII: a line break becomes a space, a UTF-8
/// character (its lead byte and continuation bytes) one '?'.
void printable(const std::string& in, std::string& out) {
    out.clear();
    for (const char ch : in) {
        const unsigned char u = static_cast<unsigned char>(ch);
        if (u >= 0x80 && u < 0xC0) continue; // continuation byte
        out.push_back(u >= 0x80 ? '?' : u == '\n' || u == '\t' ? ' ' : u < 32 || u > 126 ? '?' : ch);
    }
}

/// stb_easy_font's advance of each printable character [px at scale 1], from ' '.
const float* advances() {
    static const auto table = [] {
        std::array<float, 95> a{};
        for (int c = 32; c < 127; ++c) {
            char one[2] = {char(c), 0};
            a[size_t(c - 32)] = float(stb_easy_font_width(one));
        }
        return a;
    }();
    return table.data();
}

float lineWidth(const std::string& printableText, float scale) {
    float width = 0;
    for (const char ch : printableText) width += advances()[ch - 32];
    return width * scale;
}

} // namespace

float textWidth(const std::string& text, float scale) {
    std::string line;
    printable(text, line);
    return lineWidth(line, std::max(0.5f, scale));
}

void TextLayer::glyphs(const std::string& printableText, float x0, float y0, float s, const Color& tc) {
    constexpr float kAtlasW = float(kAtlasCols * kCellW), kAtlasH = float(kAtlasRows * kCellH);
    float pen = x0;
    for (const char ch : printableText) {
        const int g = ch - 32;
        if (ch != ' ') {
            const float u0 = float((g % kAtlasCols) * kCellW) / kAtlasW, v0 = float((g / kAtlasCols) * kCellH) / kAtlasH;
            const float u1 = u0 + float(kCellW) / kAtlasW, v1 = v0 + float(kCellH) / kAtlasH;
            const float qx1 = pen + float(kCellW) * s, qy1 = y0 + float(kCellH) * s;
            const TextVertex v[4] = {{{pen, y0, 0}, {tc.r, tc.g, tc.b, tc.a}, {u0, v0}},
                                     {{qx1, y0, 0}, {tc.r, tc.g, tc.b, tc.a}, {u1, v0}},
                                     {{qx1, qy1, 0}, {tc.r, tc.g, tc.b, tc.a}, {u1, v1}},
                                     {{pen, qy1, 0}, {tc.r, tc.g, tc.b, tc.a}, {u0, v1}}};
            for (int i : {0, 1, 2, 0, 2, 3}) verts.push_back(v[i]);
        }
        pen += glyphAdvance[g] * s;
    }
}

void TextLayer::flush(std::vector<FlatVertex>& bg, int w, int h, const FlatPass& flat) {
    const glm::mat4 ortho = glm::ortho(0.0f, float(w), float(h), 0.0f, -1.0f, 1.0f);
    glUniformMatrix4fv(flat.viewProj, 1, GL_FALSE, glm::value_ptr(ortho));
    if (!bg.empty()) {
        glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(bg.size() * sizeof(FlatVertex)), bg.data(), GL_STREAM_DRAW);
        glDrawArrays(GL_TRIANGLES, 0, GLsizei(bg.size()));
    }
    if (!verts.empty()) {
        glUseProgram(program);
        glUniformMatrix4fv(viewProj, 1, GL_FALSE, glm::value_ptr(ortho));
        glBindVertexArray(vao);
        glBindBuffer(GL_ARRAY_BUFFER, vbo);
        glActiveTexture(GL_TEXTURE0);
        glBindTexture(GL_TEXTURE_2D, glyphAtlas);
        glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(verts.size() * sizeof(TextVertex)), verts.data(), GL_STREAM_DRAW);
        glDrawArrays(GL_TRIANGLES, 0, GLsizei(verts.size()));
        glBindTexture(GL_TEXTURE_2D, 0);
        // Back to the flat program, its VAO and buffer, for whatever is drawn next.
        glUseProgram(flat.program);
        glBindVertexArray(flat.vao);
        glBindBuffer(GL_ARRAY_BUFFER, flat.vbo);
    }
    bg.clear();
    verts.clear();
}

void TextLayer::build() {
    glGenVertexArrays(1, &vao);
    glBindVertexArray(vao);
    glGenBuffers(1, &vbo);
    glBindBuffer(GL_ARRAY_BUFFER, vbo);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(TextVertex), (void*)offsetof(TextVertex, p));
    glVertexAttribPointer(1, 4, GL_FLOAT, GL_FALSE, sizeof(TextVertex), (void*)offsetof(TextVertex, c));
    glVertexAttribPointer(2, 2, GL_FLOAT, GL_FALSE, sizeof(TextVertex), (void*)offsetof(TextVertex, uv));
    for (GLuint a = 0; a < 3; ++a) glEnableVertexAttribArray(a);
    glBindVertexArray(0);

    // The glyph atlas, from stb_easy_font's own rectangles (integer corners, so a cell's
    // pixels are exactly what its rectangles cover; drawn at scale s with nearest sampling,
    // a screen pixel gets ink exactly when its centre is inside a rectangle scaled by s).
    std::vector<uint8_t> atlas(size_t(kAtlasCols * kCellW) * kAtlasRows * kCellH, 0);
    std::vector<char> quads(1 << 14);
    for (int c = 32; c < 127; ++c) {
        char one[2] = {char(c), 0};
        glyphAdvance[c - 32] = advances()[c - 32];
        const int n = stb_easy_font_print(0, 0, one, nullptr, quads.data(), int(quads.size()));
        const float* q = reinterpret_cast<const float*>(quads.data());
        const int cx = ((c - 32) % kAtlasCols) * kCellW, cy = ((c - 32) / kAtlasCols) * kCellH;
        for (int k = 0; k < n; ++k) {
            // Corners 0 and 2 of the quad (x, y, z, colour per vertex).
            const int x0 = int(std::lround(q[k * 16 + 0])), y0 = int(std::lround(q[k * 16 + 1]));
            const int x1 = int(std::lround(q[k * 16 + 8])), y1 = int(std::lround(q[k * 16 + 9]));
            for (int y = std::max(0, std::min(y0, y1)); y < std::min(kCellH, std::max(y0, y1)); ++y)
                for (int x = std::max(0, std::min(x0, x1)); x < std::min(kCellW, std::max(x0, x1)); ++x)
                    atlas[size_t(cy + y) * (kAtlasCols * kCellW) + size_t(cx + x)] = 255;
        }
    }
    glGenTextures(1, &glyphAtlas);
    glBindTexture(GL_TEXTURE_2D, glyphAtlas);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_R8, kAtlasCols * kCellW, kAtlasRows * kCellH, 0, GL_RED, GL_UNSIGNED_BYTE,
                 atlas.data());
    glPixelStorei(GL_UNPACK_ALIGNMENT, 4); // GL's default, for whoever uploads next
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
}

void TextLayer::release() {
    glDeleteVertexArrays(1, &vao);
    glDeleteBuffers(1, &vbo);
    glDeleteTextures(1, &glyphAtlas);
    glDeleteProgram(program);
    program = vao = vbo = glyphAtlas = 0;
}

void TextLayer::draw(const std::vector<SceneText>& texts, const std::vector<ScreenRect>& screenRects,
                     const std::vector<ScreenText>& screenTexts, const glm::mat4& vp, int w, int h,
                     const DrawOptions& o, const FlatPass& flat) {
    // Screen space, pixels with y down, on top of everything.
    std::vector<FlatVertex> bg;
    verts.clear();
    const float s = std::max(0.5f, o.textScale);
    struct Box {
        float x0, y0, x1, y1;
    };
    // declutterText: the boxes drawn so far [px], starting with the screen panels so no
    // world text hides under them.
    std::vector<Box> kept;
    if (o.declutterText)
        for (const ScreenRect& r : screenRects) kept.push_back({r.x0, r.y0, r.x1, r.y1});
    std::string text; // per text, reused
    for (const SceneText& t : texts) {
        const glm::vec4 c = vp * glm::vec4(t.x, t.y, t.z, 1);
        if (c.w <= 0.01f) continue;
        const float sx = (c.x / c.w * 0.5f + 0.5f) * float(w), sy = (0.5f - c.y / c.w * 0.5f) * float(h);
        if (sx < -w || sx > 2 * w || sy < -h || sy > 2 * h) continue;
        // Decluttered, only texts whose anchor is in view: one kept inside the frame from
        // outside it would take the place of one that belongs there.
        if (o.declutterText && (sx < 0 || sx > float(w) || sy < 0 || sy > float(h))) continue;
        printable(t.text, text);
        // An emphasised label a glyph multiple larger: the pixel font stays crisp.
        const float ts = t.emphasis ? s + 1 : s;
        const float tw = lineWidth(text, ts);
        const float th = 7.0f * ts;
        const float pad = 2.0f * ts;
        float x0 = sx - tw * 0.5f, y0 = sy - th - (t.bubble ? 4 * s : 0);
        // Kept inside the frame so names near the edge stay readable.
        x0 = std::clamp(x0, pad, std::max(pad, float(w) - tw - pad));
        if (o.declutterText) {
            const Box box{x0 - pad, y0 - pad, x0 + tw + pad, y0 + th + pad + (t.bubble ? 4 * s : 0)};
            if (std::any_of(kept.begin(), kept.end(), [&](const Box& k) {
                    return box.x0 < k.x1 && k.x0 < box.x1 && box.y0 < k.y1 && k.y0 < box.y1;
                }))
                continue;
            kept.push_back(box);
        }
        if (t.bubble) {
            screenRect(bg, x0 - pad, y0 - pad, x0 + tw + pad, y0 + th + pad, {1, 1, 1, 0.92f});
            // The tail points down at the speaker.
            const FlatVertex tail[3] = {{{sx - 3 * s, y0 + th + pad, 0}, {1, 1, 1, 0.92f}},
                                        {{sx + 3 * s, y0 + th + pad, 0}, {1, 1, 1, 0.92f}},
                                        {{sx, y0 + th + pad + 4 * s, 0}, {1, 1, 1, 0.92f}}};
            bg.insert(bg.end(), tail, tail + 3);
        } else if (t.emphasis) {
            screenRect(bg, x0 - pad, y0 - pad, x0 + tw + pad, y0 + th + pad, {1.0f, 0.85f, 0.2f, 0.95f});
        } else {
            screenRect(bg, x0 - pad * 0.5f, y0 - pad * 0.5f, x0 + tw + pad * 0.5f, y0 + th + pad * 0.5f,
                       {0, 0, 0, 0.45f});
        }
        const Color tc = t.bubble ? t.color : t.emphasis ? Color{0.05f, 0.05f, 0.08f, 1} : Color{1, 1, 1, 1};
        glyphs(text, x0, y0, ts, {tc.r, tc.g, tc.b, 1});
    }
    glDisable(GL_DEPTH_TEST);
    flush(bg, w, h, flat);
    // The heads-up panels over the world's texts, in a pass of their own.
    for (const ScreenRect& r : screenRects) screenRect(bg, r.x0, r.y0, r.x1, r.y1, r.color);
    for (const ScreenText& t : screenTexts) {
        printable(t.text, text);
        glyphs(text, t.x, t.y, std::max(0.5f, t.scale), t.color);
    }
    flush(bg, w, h, flat);
    glEnable(GL_DEPTH_TEST);
}

} // namespace crowd::render

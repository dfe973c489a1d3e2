#include "render/composite.h"

#include <glad/gl.h>

#include <algorithm>

#include "render/gl_program.h"

namespace crowd::render {

std::vector<PixelRect> uncoveredRects(int w, int h, const std::vector<PixelRect>& covers) {
    std::vector<PixelRect> out;
    if (w <= 0 || h <= 0) return out;
    std::vector<PixelRect> in; // the covers clipped to the frame
    std::vector<int> xs = {0, w};
    for (const PixelRect& c : covers) {
        const PixelRect k{std::max(c.x0, 0), std::max(c.y0, 0), std::min(c.x1, w), std::min(c.y1, h)};
        if (k.empty()) continue;
        in.push_back(k);
        xs.push_back(k.x0);
        xs.push_back(k.x1);
    }
    std::sort(xs.begin(), xs.end());
    xs.erase(std::unique(xs.begin(), xs.end()), xs.end());
    std::vector<PixelRect> open; // the previous strip's pieces, which this strip may extend
    std::vector<std::pair<int, int>> spans;
    for (size_t i = 0; i + 1 < xs.size(); ++i) {
        const int x0 = xs[i], x1 = xs[i + 1];
        // The covers lying across the whole strip (no cover edge falls inside it), merged.
        spans.clear();
        for (const PixelRect& c : in)
            if (c.x0 <= x0 && c.x1 >= x1) spans.push_back({c.y0, c.y1});
        std::sort(spans.begin(), spans.end());
        std::vector<PixelRect> pieces;
        int y = 0;
        for (const auto& [a, b] : spans) {
            if (a > y) pieces.push_back({x0, y, x1, a});
            y = std::max(y, b);
        }
        if (y < h) pieces.push_back({x0, y, x1, h});
        // A piece with the same rows as one of the previous strip's continues it.
        std::vector<PixelRect> next;
        for (PixelRect p : pieces) {
            auto same = std::find_if(open.begin(), open.end(), [&](const PixelRect& o) { return o.y0 == p.y0 && o.y1 == p.y1; });
            if (same != open.end()) {
                p.x0 = same->x0;
                open.erase(same);
            }
            next.push_back(p);
        }
        out.insert(out.end(), open.begin(), open.end()); // ended at this strip
        open = std::move(next);
    }
    out.insert(out.end(), open.begin(), open.end());
    return out;
}

namespace {

const char* kCompositeVs = R"(
layout(location = 0) in vec2 aPos; // [px]
uniform vec2 uSize;                // [px]
out vec2 vUv;
void main() {
    vUv = aPos / uSize;
    gl_Position = vec4(vUv * 2.0 - 1.0, 0.0, 1.0);
}
)";

const char* kCompositeFs = R"(
in vec2 vUv;
uniform sampler2D uTexture;
layout(location = 0) out vec4 oColor;
void main() {
    oColor = texture(uTexture, vUv);
}
)";

} // namespace

Compositor::~Compositor() {
    if (!mProgram) return;
    glDeleteProgram(mProgram);
    glDeleteVertexArrays(1, &mVao);
    glDeleteBuffers(1, &mVbo);
}

bool Compositor::init(std::string* error) {
    if (mProgram) return true;
    if (!glCreateShader) {
        if (error) *error = "no OpenGL context is current (or the GL loader did not run)";
        return false;
    }
    mProgram = linkProgram(kCompositeVs, kCompositeFs, error);
    if (!mProgram) return false;
    mSizeLoc = glGetUniformLocation(mProgram, "uSize");
    glUseProgram(mProgram);
    glUniform1i(glGetUniformLocation(mProgram, "uTexture"), 0);
    glUseProgram(0);
    glGenVertexArrays(1, &mVao);
    glBindVertexArray(mVao);
    glGenBuffers(1, &mVbo);
    glBindBuffer(GL_ARRAY_BUFFER, mVbo);
    glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, 2 * sizeof(float), nullptr);
    glEnableVertexAttribArray(0);
    glBindVertexArray(0);
    return true;
}

void Compositor::draw(unsigned texture, int w, int h, const std::vector<PixelRect>& rects, bool smooth) {
    if (!mProgram || w <= 0 || h <= 0) return;
    glViewport(0, 0, w, h);
    mVerts.clear();
    for (const PixelRect& r : rects) {
        if (r.empty()) continue;
        const float x0 = float(r.x0), y0 = float(r.y0), x1 = float(r.x1), y1 = float(r.y1);
        const float q[12] = {x0, y0, x1, y0, x1, y1, x0, y0, x1, y1, x0, y1};
        mVerts.insert(mVerts.end(), q, q + 12);
    }
    if (mVerts.empty()) return;
    glDisable(GL_DEPTH_TEST);
    glDisable(GL_BLEND);
    glDisable(GL_CULL_FACE);
    glDisable(GL_SCISSOR_TEST);
    glUseProgram(mProgram);
    glUniform2f(mSizeLoc, float(w), float(h));
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_2D, texture);
    const GLint filter = smooth ? GL_LINEAR : GL_NEAREST;
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, filter);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, filter);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    glBindVertexArray(mVao);
    glBindBuffer(GL_ARRAY_BUFFER, mVbo);
    glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(mVerts.size() * sizeof(float)), mVerts.data(), GL_STREAM_DRAW);
    glDrawArrays(GL_TRIANGLES, 0, GLsizei(mVerts.size() / 2));
    glBindVertexArray(0);
    glBindBuffer(GL_ARRAY_BUFFER, 0);
    glBindTexture(GL_TEXTURE_2D, 0);
    glUseProgram(0);
}

} // namespace crowd::render

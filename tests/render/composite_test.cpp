// render: putting the 3D view on the window (render/composite.h): the uncovered part of the
// frame, and the stretched texture drawn only there.
#include <doctest/doctest.h>

#include <glad/gl.h>

#include <algorithm>
#include <cstdlib>
#include <memory>

#include "render/composite.h"
#include "render/osmesa_context.h"
#include "render/renderer.h"

using namespace crowd::render;

namespace {

/// How many of the frame's pixels the rectangles cover, and whether any is covered twice.
struct Coverage {
    long covered = 0;
    bool overlap = false;
};
Coverage coverage(int w, int h, const std::vector<PixelRect>& rects) {
    std::vector<int> count(size_t(w) * h, 0);
    Coverage c;
    for (const PixelRect& r : rects)
        for (int y = std::max(r.y0, 0); y < std::min(r.y1, h); ++y)
            for (int x = std::max(r.x0, 0); x < std::min(r.x1, w); ++x)
                if (++count[size_t(y) * w + x] > 1) c.overlap = true;
    for (int k : count) c.covered += k > 0;
    return c;
}

/// One OSMesa context for the suite's GL cases, current on this thread.
void context() {
    static std::string error;
    static std::unique_ptr<OsMesaContext> c = OsMesaContext::create(&error);
    INFO(error);
    REQUIRE(c);
    REQUIRE(c->makeCurrent());
}

bool inside(const std::vector<PixelRect>& rects, int x, int y) {
    return std::any_of(rects.begin(), rects.end(), [&](const PixelRect& r) { return x >= r.x0 && x < r.x1 && y >= r.y0 && y < r.y1; });
}

} // namespace

TEST_SUITE("render") {

TEST_CASE("uncoveredRects: the frame minus the covers, disjoint, with strips joined") {
    SUBCASE("no covers: the whole frame, one rectangle") {
        const auto r = uncoveredRects(40, 30, {});
        REQUIRE(r.size() == 1);
        CHECK(r[0] == PixelRect{0, 0, 40, 30});
    }
    SUBCASE("a panel on the left edge and one in the middle") {
        const std::vector<PixelRect> covers = {{0, 0, 10, 30}, {20, 10, 30, 20}};
        const auto r = uncoveredRects(40, 30, covers);
        // Right of the left panel: the strip 10..20 is whole, 20..30 is cut into two, 30..40 whole.
        CHECK(r.size() == 4);
        const Coverage c = coverage(40, 30, r);
        CHECK_FALSE(c.overlap);
        CHECK(c.covered == 40 * 30 - 10 * 30 - 10 * 10);
        for (int y = 0; y < 30; ++y)
            for (int x = 0; x < 40; ++x) {
                const bool underPanel = inside(covers, x, y);
                CHECK(inside(r, x, y) == !underPanel);
            }
    }
    SUBCASE("overlapping covers, covers outside the frame, empty covers") {
        const std::vector<PixelRect> covers = {{-5, -5, 12, 8}, {8, 4, 20, 14}, {30, 25, 60, 50}, {5, 5, 5, 9}};
        const auto r = uncoveredRects(32, 28, covers);
        const Coverage c = coverage(32, 28, r);
        CHECK_FALSE(c.overlap);
        long expected = 0;
        for (int y = 0; y < 28; ++y)
            for (int x = 0; x < 32; ++x) {
                const bool under = inside(covers, x, y);
                expected += !under;
                CHECK(inside(r, x, y) == !under);
            }
        CHECK(c.covered == expected);
    }
    SUBCASE("strips with the same cut are joined into one rectangle") {
        // Two covers side by side along the bottom make two strips (x 0..5 and 5..10) with
        // the same free rows 10..30: one rectangle comes out, not two.
        const auto r = uncoveredRects(10, 30, {{0, 0, 5, 10}, {5, 0, 10, 10}});
        REQUIRE(r.size() == 1);
        CHECK(r[0] == PixelRect{0, 10, 10, 30});
    }
    SUBCASE("the frame wholly covered: nothing") {
        CHECK(uncoveredRects(16, 16, {{0, 0, 8, 16}, {8, 0, 16, 16}}).empty());
        CHECK(uncoveredRects(0, 10, {}).empty());
    }
}

TEST_CASE("Compositor: the texture stretched over the frame, drawn only inside the rectangles") {
    context();
    std::string error;
    // A 4 x 2 texture of distinct colours, shown on a 64 x 32 frame: each texel 16 x 16 px.
    const uint8_t texels[4 * 2 * 4] = {
        255, 0, 0, 255, 0, 255, 0, 255, 0, 0, 255, 255, 255, 255, 0, 255,    // bottom row
        0, 255, 255, 255, 255, 0, 255, 255, 128, 128, 128, 255, 0, 0, 0, 255 // top row
    };
    GLuint tex = 0;
    glGenTextures(1, &tex);
    glBindTexture(GL_TEXTURE_2D, tex);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, 4, 2, 0, GL_RGBA, GL_UNSIGNED_BYTE, texels);
    Framebuffer fb;
    REQUIRE(fb.create(64, 32, &error));
    fb.bind();
    glClearColor(1, 1, 1, 1);
    glClear(GL_COLOR_BUFFER_BIT);
    Compositor comp;
    REQUIRE(comp.init(&error));
    // A panel over the middle: the texture goes everywhere else.
    const std::vector<PixelRect> panel = {{20, 8, 44, 24}};
    const std::vector<PixelRect> rects = uncoveredRects(64, 32, panel);
    comp.draw(tex, 64, 32, rects, false);
    Pixels px;
    fb.readColor(0, 0, 64, 32, px);
    REQUIRE(px.width == 64);
    int wrong = 0;
    for (int y = 0; y < 32; ++y)
        for (int x = 0; x < 64; ++x) {
            const uint8_t* p = &px.data[(size_t(31 - y) * 64 + x) * 3]; // readColor rows run from the top
            static const uint8_t white[3] = {255, 255, 255}; // the clear colour, under the panel
            const uint8_t* w = inside(panel, x, y) ? white : &texels[(size_t(y / 16) * 4 + x / 16) * 4];
            wrong += p[0] != w[0] || p[1] != w[1] || p[2] != w[2];
        }
    CHECK(wrong == 0);
    glDeleteTextures(1, &tex);
}

TEST_CASE("Compositor: a bilinear stretch of a BGRA view gives glBlitFramebuffer's picture") {
    context();
    std::string error;
    // A 16 x 8 view of coloured cells, drawn by scissored clears, stretched to 40 x 20 (2.5x).
    Framebuffer view;
    REQUIRE(view.create(16, 8, &error, Framebuffer::kBgra));
    view.bind();
    glEnable(GL_SCISSOR_TEST);
    for (int y = 0; y < 8; y += 2)
        for (int x = 0; x < 16; x += 2) {
            glScissor(x, y, 2, 2);
            glClearColor(float(x) / 15.0f, float(y) / 7.0f, float((x + y) % 3) / 2.0f, 1);
            glClear(GL_COLOR_BUFFER_BIT);
        }
    glDisable(GL_SCISSOR_TEST);
    Framebuffer byBlit, byCompositor;
    REQUIRE(byBlit.create(40, 20, &error));
    REQUIRE(byCompositor.create(40, 20, &error));
    // glBlitFramebuffer: the reference (from the view's colour into byBlit's colour only).
    GLint viewFbo = 0;
    view.bind();
    glGetIntegerv(GL_FRAMEBUFFER_BINDING, &viewFbo);
    byBlit.bind();
    glBindFramebuffer(GL_READ_FRAMEBUFFER, GLuint(viewFbo));
    glReadBuffer(GL_COLOR_ATTACHMENT0);
    const GLenum first[1] = {GL_COLOR_ATTACHMENT0};
    glDrawBuffers(1, first);
    glBlitFramebuffer(0, 0, 16, 8, 0, 0, 40, 20, GL_COLOR_BUFFER_BIT, GL_LINEAR);
    byCompositor.bind();
    Compositor comp;
    REQUIRE(comp.init(&error));
    comp.draw(view.colorTexture(), 40, 20, uncoveredRects(40, 20, {}), true);
    Pixels a, b;
    byBlit.readColor(0, 0, 40, 20, a);
    byCompositor.readColor(0, 0, 40, 20, b);
    REQUIRE(a.data.size() == b.data.size());
    int worst = 0;
    for (size_t k = 0; k < a.data.size(); ++k) worst = std::max(worst, std::abs(int(a.data[k]) - int(b.data[k])));
    // The same texel mapping and filter as the blit. (Here the target has depth and an ID
    // attachment, so llvmpipe takes its general path; on the app's window, which has
    // neither, it takes the 8-bit linear path, which may round by one.)
    CHECK(worst <= 1);
}

} // TEST_SUITE

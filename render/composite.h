#pragma once
// Putting the 3D view on the window: stretched from the resolution it was rendered at, and
// only where no opaque panel is drawn over it. On a software renderer every pixel of the
// window costs, and the panels cover about half of it.

#include <string>
#include <vector>

namespace crowd::render {

/// A rectangle of pixels, [x0, x1) x [y0, y1), y up from the bottom row as in GL.
struct PixelRect {
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
    bool empty() const { return x1 <= x0 || y1 <= y0; }
    bool operator==(const PixelRect& o) const { return x0 == o.x0 && y0 == o.y0 && x1 == o.x1 && y1 == o.y1; }
};

/// The part of [0, w) x [0, h) outside every rectangle of `covers`, as disjoint rectangles:
/// vertical strips between the covers' x edges, each cut where covers lie across it, and
/// neighbouring strips with the same cut joined. Covers may overlap and stick out of the
/// frame. [Limit: w, h >= 0; at most (2n + 1)^2 rectangles for n covers.]
std::vector<PixelRect> uncoveredRects(int w, int h, const std::vector<PixelRect>& covers);

/// Draws a texture stretched over a whole framebuffer, only inside given rectangles.
/// On llvmpipe (Mesa's software rasterizer) this is about three times cheaper than
/// glBlitFramebuffer when its "linear" path applies: the target has one colour buffer and no
/// depth or stencil (a window made without them), the texture is B8G8R8A8
/// (Framebuffer::kBgra), and the draw is flushed before other work is drawn on the same
/// tiles. The shader is the shape that path takes: a texture fetch at a perspective-
/// interpolated coordinate, nothing else.
/// Thread rule as Renderer: every call with its GL context current, the destructor too.
class Compositor {
public:
    Compositor() = default;
    ~Compositor();
    Compositor(const Compositor&) = delete;
    Compositor& operator=(const Compositor&) = delete;

    /// Compiles its shader; false with `error` on failure (or with no context current).
    bool init(std::string* error);
    /// Stretches `texture` (a GL 2D texture name) over [0, w) x [0, h) [px] of the bound draw
    /// framebuffer, writing only inside `rects`; bilinear when `smooth`, else nearest. No
    /// blending, no depth; leaves the viewport at (0, 0, w, h).
    void draw(unsigned texture, int w, int h, const std::vector<PixelRect>& rects, bool smooth);

private:
    unsigned mProgram = 0, mVao = 0, mVbo = 0;
    int mSizeLoc = -1;
    std::vector<float> mVerts; // kept between frames: two triangles per rectangle, x y [px]
};

} // namespace crowd::render

// A tiny deterministic raster painter for the asset generator's textures: fills,
// gradients, soft discs, polygons, brush strokes and bitmap text. Integer-free of any
// clock or global random state, so the same calls give the same bytes everywhere.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace crowd::assetgen {

/// Linear 0..1 colour.
struct Rgb {
    float r = 0, g = 0, b = 0;
};

/// Mixes a toward b by t in 0..1.
Rgb mix(Rgb a, Rgb b, float t);

/// Deterministic pseudo-random numbers (SplitMix64).
class Rng {
  public:
    explicit Rng(uint64_t seed) : mState(seed) {}
    uint64_t next();
    /// Uniform in [0, 1).
    float unit();
    /// Uniform in [lo, hi).
    float range(float lo, float hi) { return lo + (hi - lo) * unit(); }

  private:
    uint64_t mState;
};

/// An RGB8 image, rows from the top; coordinates in pixels, y down.
class Canvas {
  public:
    Canvas(int width, int height, Rgb fill = {});
    int width() const { return mW; }
    int height() const { return mH; }
    const std::vector<uint8_t>& rgb() const { return mPx; }

    Rgb get(int x, int y) const;
    /// Blends `c` over pixel (x, y) with opacity a in 0..1; outside pixels are ignored.
    void blend(int x, int y, Rgb c, float a);

    /// Vertical gradient from `top` to `bottom` over rows y0..y1.
    void gradient(int y0, int y1, Rgb top, Rgb bottom);
    /// Filled axis-aligned rectangle.
    void rect(float x0, float y0, float x1, float y1, Rgb c, float a = 1);
    /// Filled ellipse with a soft edge `soft` px wide.
    void ellipse(float cx, float cy, float rx, float ry, Rgb c, float a = 1, float soft = 1);
    /// Filled polygon (even-odd), points as x, y pairs.
    void polygon(const std::vector<float>& xy, Rgb c, float a = 1);
    /// A round brush dragged along a polyline (x, y pairs), radius `w` px.
    void stroke(const std::vector<float>& xy, float w, Rgb c, float a = 1);
    /// Small strokes of jittered colour all over a region, like visible brushwork.
    void brushwork(Rng& rng, int count, float len, float w, float jitter);
    /// ASCII text in an 8 px bitmap font scaled by `scale`, top-left at (x, y).
    void text(const std::string& s, float x, float y, float scale, Rgb c);
    /// Width and height in px of `s` at `scale`.
    static void textSize(const std::string& s, float scale, float* w, float* h);

  private:
    int mW, mH;
    std::vector<uint8_t> mPx;
};

/// Encodes as PNG (stb_image_write; deterministic bytes). Empty on failure.
std::vector<uint8_t> encodePng(const Canvas& c);

} // namespace crowd::assetgen

#include "tools/assetgen/paint.h"

#include <stb_easy_font.h>
#include <stb_image_write.h>

#include <algorithm>
#include <cmath>

namespace crowd::assetgen {

Rgb mix(Rgb a, Rgb b, float t) {
    return {a.r + (b.r - a.r) * t, a.g + (b.g - a.g) * t, a.b + (b.b - a.b) * t};
}

uint64_t Rng::next() {
    uint64_t z = (mState += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

float Rng::unit() { return float(next() >> 40) / float(1u << 24); }

Canvas::Canvas(int width, int height, Rgb fill) : mW(width), mH(height), mPx(size_t(width) * size_t(height) * 3) {
    rect(0, 0, float(width), float(height), fill);
}

namespace {
uint8_t toByte(float v) { return uint8_t(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f)); }
} // namespace

Rgb Canvas::get(int x, int y) const {
    x = std::clamp(x, 0, mW - 1), y = std::clamp(y, 0, mH - 1);
    const uint8_t* p = &mPx[(size_t(y) * size_t(mW) + size_t(x)) * 3];
    return {p[0] / 255.0f, p[1] / 255.0f, p[2] / 255.0f};
}

void Canvas::blend(int x, int y, Rgb c, float a) {
    if (x < 0 || y < 0 || x >= mW || y >= mH || a <= 0)
        return;
    a = std::min(a, 1.0f);
    uint8_t* p = &mPx[(size_t(y) * size_t(mW) + size_t(x)) * 3];
    const Rgb old{p[0] / 255.0f, p[1] / 255.0f, p[2] / 255.0f};
    const Rgb n = mix(old, c, a);
    p[0] = toByte(n.r), p[1] = toByte(n.g), p[2] = toByte(n.b);
}

void Canvas::gradient(int y0, int y1, Rgb top, Rgb bottom) {
    for (int y = std::max(0, y0); y < std::min(mH, y1); ++y) {
        const Rgb c = mix(top, bottom, y1 > y0 + 1 ? float(y - y0) / float(y1 - y0 - 1) : 0.0f);
        for (int x = 0; x < mW; ++x)
            blend(x, y, c, 1);
    }
}

void Canvas::rect(float x0, float y0, float x1, float y1, Rgb c, float a) {
    for (int y = std::max(0, int(std::floor(y0))); y < std::min(mH, int(std::ceil(y1))); ++y)
        for (int x = std::max(0, int(std::floor(x0))); x < std::min(mW, int(std::ceil(x1))); ++x)
            blend(x, y, c, a);
}

void Canvas::ellipse(float cx, float cy, float rx, float ry, Rgb c, float a, float soft) {
    const int x0 = std::max(0, int(cx - rx - soft - 1)), x1 = std::min(mW, int(cx + rx + soft + 2));
    const int y0 = std::max(0, int(cy - ry - soft - 1)), y1 = std::min(mH, int(cy + ry + soft + 2));
    const float r = std::min(rx, ry);
    for (int y = y0; y < y1; ++y)
        for (int x = x0; x < x1; ++x) {
            const float dx = (x + 0.5f - cx) / rx, dy = (y + 0.5f - cy) / ry;
            const float d = (std::sqrt(dx * dx + dy * dy) - 1.0f) * r; // ~px outside the rim
            const float cover = std::clamp(0.5f - d / std::max(soft, 0.5f), 0.0f, 1.0f);
            blend(x, y, c, a * cover);
        }
}

void Canvas::polygon(const std::vector<float>& xy, Rgb c, float a) {
    const size_t n = xy.size() / 2;
    if (n < 3)
        return;
    float ymin = xy[1], ymax = xy[1];
    for (size_t i = 0; i < n; ++i)
        ymin = std::min(ymin, xy[2 * i + 1]), ymax = std::max(ymax, xy[2 * i + 1]);
    std::vector<float> xs;
    for (int y = std::max(0, int(ymin)); y < std::min(mH, int(ymax) + 1); ++y) {
        const float sy = y + 0.5f;
        xs.clear();
        for (size_t i = 0; i < n; ++i) {
            const float ax = xy[2 * i], ay = xy[2 * i + 1];
            const float bx = xy[2 * ((i + 1) % n)], by = xy[2 * ((i + 1) % n) + 1];
            if ((ay <= sy) != (by <= sy))
                xs.push_back(ax + (sy - ay) / (by - ay) * (bx - ax));
        }
        std::sort(xs.begin(), xs.end());
        for (size_t k = 0; k + 1 < xs.size(); k += 2)
            for (int x = std::max(0, int(std::lround(xs[k]))); x < std::min(mW, int(std::lround(xs[k + 1]))); ++x)
                blend(x, y, c, a);
    }
}

void Canvas::stroke(const std::vector<float>& xy, float w, Rgb c, float a) {
    const size_t n = xy.size() / 2;
    if (n == 0)
        return;
    // Coverage per pixel is the max over the segments, so overlapping dabs do not darken.
    float xmin = xy[0], xmax = xy[0], ymin = xy[1], ymax = xy[1];
    for (size_t i = 0; i < n; ++i) {
        xmin = std::min(xmin, xy[2 * i]), xmax = std::max(xmax, xy[2 * i]);
        ymin = std::min(ymin, xy[2 * i + 1]), ymax = std::max(ymax, xy[2 * i + 1]);
    }
    for (int y = std::max(0, int(ymin - w - 1)); y < std::min(mH, int(ymax + w + 2)); ++y)
        for (int x = std::max(0, int(xmin - w - 1)); x < std::min(mW, int(xmax + w + 2)); ++x) {
            const float px = x + 0.5f, py = y + 0.5f;
            float best = 1e9f;
            for (size_t i = 0; i + 1 < std::max<size_t>(n, 2); ++i) {
                const float ax = xy[2 * i], ay = xy[2 * i + 1];
                const float bx = n > 1 ? xy[2 * i + 2] : ax, by = n > 1 ? xy[2 * i + 3] : ay;
                const float dx = bx - ax, dy = by - ay, l2 = dx * dx + dy * dy;
                const float t = l2 > 0 ? std::clamp(((px - ax) * dx + (py - ay) * dy) / l2, 0.0f, 1.0f) : 0.0f;
                const float ex = ax + t * dx - px, ey = ay + t * dy - py;
                best = std::min(best, std::sqrt(ex * ex + ey * ey));
            }
            blend(x, y, c, a * std::clamp(w - best + 0.5f, 0.0f, 1.0f));
        }
}

void Canvas::brushwork(Rng& rng, int count, float len, float w, float jitter) {
    for (int i = 0; i < count; ++i) {
        const float x = rng.range(0, float(mW)), y = rng.range(0, float(mH));
        const float ang = rng.range(0, 6.2831853f);
        Rgb c = get(int(x), int(y));
        const float j = rng.range(-jitter, jitter);
        c = {c.r + j, c.g + j, c.b + j};
        stroke({x, y, x + std::cos(ang) * len, y + std::sin(ang) * len}, w, c, 0.6f);
    }
}

void Canvas::textSize(const std::string& s, float scale, float* w, float* h) {
    std::string copy = s;
    *w = float(stb_easy_font_width(copy.data())) * scale;
    *h = float(stb_easy_font_height(copy.data())) * scale;
}

void Canvas::text(const std::string& s, float x, float y, float scale, Rgb c) {
    std::string copy = s;
    std::vector<char> buf(s.size() * 300 + 64);
    const int quads = stb_easy_font_print(0, 0, copy.data(), nullptr, buf.data(), int(buf.size()));
    // Each vertex: x, y, z floats and 4 colour bytes (16 bytes); four per quad.
    for (int q = 0; q < quads; ++q) {
        const float* v0 = reinterpret_cast<const float*>(buf.data() + q * 64);
        const float* v2 = reinterpret_cast<const float*>(buf.data() + q * 64 + 32);
        rect(x + v0[0] * scale, y + v0[1] * scale, x + v2[0] * scale, y + v2[1] * scale, c);
    }
}

std::vector<uint8_t> encodePng(const Canvas& c) {
    std::vector<uint8_t> out;
    stbi_write_png_to_func(
        [](void* ctx, void* data, int size) {
            auto* o = static_cast<std::vector<uint8_t>*>(ctx);
            o->insert(o->end(), static_cast<uint8_t*>(data), static_cast<uint8_t*>(data) + size);
        },
        &out, c.width(), c.height(), 3, c.rgb().data(), c.width() * 3);
    return out;
}

} // namespace crowd::assetgen

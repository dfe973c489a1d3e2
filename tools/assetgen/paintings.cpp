#include "tools/assetgen/paintings.h"

#include <algorithm>
#include <cctype>
#include <cmath>

namespace crowd::assetgen {

namespace {

constexpr float kPi = 3.14159265f;

uint64_t hashText(const std::string& s) {
    uint64_t h = 1469598103934665603ull;
    for (unsigned char c : s)
        h = (h ^ c) * 1099511628211ull;
    return h;
}

/// A spiral stroke around (cx, cy) from radius r0 to r1 over `turns`.
std::vector<float> spiral(float cx, float cy, float r0, float r1, float turns, float phase) {
    std::vector<float> xy;
    const int n = std::max(8, int(turns * 40));
    for (int i = 0; i <= n; ++i) {
        const float t = float(i) / float(n);
        const float a = phase + t * turns * 2 * kPi;
        const float r = r0 + (r1 - r0) * t;
        xy.push_back(cx + std::cos(a) * r);
        xy.push_back(cy + std::sin(a) * r * 0.8f);
    }
    return xy;
}

// Swirling night sky over a village, stars with halos, a crescent moon, a flame-like
// cypress in the foreground.
void starryNight(Canvas& c, Rng& rng) {
    const float W = float(c.width()), H = float(c.height());
    c.gradient(0, int(H * 0.72f), {0.05f, 0.12f, 0.38f}, {0.18f, 0.32f, 0.62f});
    c.gradient(int(H * 0.72f), int(H), {0.08f, 0.12f, 0.22f}, {0.04f, 0.06f, 0.12f});
    // Wind: long wavy bands of lighter blue.
    for (int band = 0; band < 26; ++band) {
        const float y0 = rng.range(0.05f, 0.65f) * H, amp = rng.range(4, 12), ph = rng.range(0, 6.28f);
        std::vector<float> xy;
        for (int i = 0; i <= 30; ++i) {
            const float x = W * float(i) / 30.0f;
            xy.push_back(x), xy.push_back(y0 + std::sin(x / W * 7 + ph) * amp);
        }
        const Rgb col = rng.unit() < 0.5f ? Rgb{0.35f, 0.55f, 0.85f} : Rgb{0.55f, 0.70f, 0.90f};
        c.stroke(xy, rng.range(1.2f, 2.6f), col, 0.55f);
    }
    // The great double swirl in the middle of the sky.
    for (int k = 0; k < 5; ++k) {
        c.stroke(spiral(W * 0.45f, H * 0.33f, 4.0f + k * 5, 40.0f + k * 4, 1.6f, k * 0.9f), 2.2f,
                 {0.75f, 0.85f, 0.95f}, 0.7f);
        c.stroke(spiral(W * 0.62f, H * 0.36f, 3.0f + k * 4, 26.0f + k * 3, 1.4f, 2 + k), 1.8f,
                 {0.85f, 0.90f, 0.70f}, 0.6f);
    }
    // Stars: yellow cores, halos of concentric rings.
    const float stars[][3] = {{0.12f, 0.12f, 1.0f}, {0.28f, 0.20f, 0.8f}, {0.55f, 0.10f, 0.9f},
                              {0.72f, 0.18f, 0.8f}, {0.80f, 0.42f, 0.7f}, {0.20f, 0.45f, 0.7f},
                              {0.40f, 0.55f, 0.6f}, {0.65f, 0.58f, 0.6f}};
    for (auto& s : stars) {
        const float x = s[0] * W, y = s[1] * H, r = s[2] * H * 0.05f;
        c.ellipse(x, y, r * 2.6f, r * 2.6f, {0.70f, 0.80f, 0.55f}, 0.35f, 3);
        c.stroke(spiral(x, y, r * 1.4f, r * 2.2f, 1.0f, s[0] * 9), 1.2f, {0.95f, 0.95f, 0.6f}, 0.7f);
        c.ellipse(x, y, r, r, {1.0f, 0.92f, 0.35f}, 1, 1.5f);
    }
    // Crescent moon top right: a bright disc with an orange glow, bitten by a sky disc.
    c.ellipse(W * 0.88f, H * 0.12f, H * 0.11f, H * 0.11f, {0.95f, 0.75f, 0.25f}, 0.5f, 4);
    c.ellipse(W * 0.88f, H * 0.12f, H * 0.07f, H * 0.07f, {1.0f, 0.90f, 0.35f}, 1, 1.5f);
    c.ellipse(W * 0.905f, H * 0.10f, H * 0.055f, H * 0.055f, {0.15f, 0.28f, 0.55f}, 1, 1.5f);
    // Hills and the village: small houses with lit windows and a church spire.
    c.polygon({0, H * 0.74f, W * 0.3f, H * 0.66f, W * 0.6f, H * 0.70f, W, H * 0.62f, W, H * 0.78f, 0, H * 0.80f},
              {0.12f, 0.20f, 0.38f});
    for (int i = 0; i < 16; ++i) {
        const float x = W * (0.32f + 0.04f * float(i)), y = H * (0.80f + 0.02f * float(i % 3));
        c.rect(x, y, x + W * 0.03f, y + H * 0.05f, {0.20f, 0.25f, 0.35f});
        c.polygon({x - 1, y, x + W * 0.015f, y - H * 0.025f, x + W * 0.03f + 1, y}, {0.10f, 0.14f, 0.25f});
        if (i % 2 == 0)
            c.rect(x + W * 0.01f, y + H * 0.015f, x + W * 0.018f, y + H * 0.028f, {1.0f, 0.85f, 0.3f});
    }
    c.polygon({W * 0.56f, H * 0.80f, W * 0.575f, H * 0.60f, W * 0.59f, H * 0.80f}, {0.10f, 0.12f, 0.22f});
    // The cypress: a dark flame rising from the bottom left, in licks of green-black.
    for (int lick = 0; lick < 14; ++lick) {
        const float side = (lick % 2 ? 1.0f : -1.0f);
        std::vector<float> xy;
        for (int i = 0; i <= 12; ++i) {
            const float t = float(i) / 12.0f;
            const float half = (1 - t) * W * 0.07f;
            xy.push_back(W * 0.16f + side * half * std::sin(t * 9 + lick) * 0.8f);
            xy.push_back(H * (1.0f - t * (0.86f + 0.01f * float(lick % 4))));
        }
        c.stroke(xy, W * 0.018f, lick % 3 ? Rgb{0.07f, 0.12f, 0.08f} : Rgb{0.15f, 0.22f, 0.12f}, 0.9f);
    }
    c.brushwork(rng, 2500, 5, 1.0f, 0.06f);
}

// A huge curling wave with claw-like foam over small boats, a small snowy mountain far
// behind, a pale sky.
void greatWave(Canvas& c, Rng& rng) {
    const float W = float(c.width()), H = float(c.height());
    c.gradient(0, int(H), {0.90f, 0.85f, 0.72f}, {0.82f, 0.78f, 0.66f});
    // Sea swells.
    c.polygon({0, H * 0.70f, W * 0.5f, H * 0.62f, W, H * 0.72f, W, H, 0, H}, {0.10f, 0.22f, 0.40f});
    // The great wave: a rising body on the left whose crest curls over to the right.
    std::vector<float> body;
    for (int i = 0; i <= 40; ++i) {
        const float t = float(i) / 40.0f, a = kPi * (1.05f - 1.45f * t);
        body.push_back(W * 0.40f + std::cos(a) * W * 0.30f * (1 - 0.35f * t));
        body.push_back(H * 0.42f - std::sin(a) * H * 0.34f * (1 - 0.2f * t));
    }
    body.insert(body.end(), {W * 0.58f, H * 0.55f, W * 0.45f, H * 0.80f, W * 0.0f, H * 0.95f, 0, H * 0.45f});
    c.polygon(body, {0.06f, 0.20f, 0.45f});
    // Bands of lighter blue inside the wave.
    for (int k = 1; k < 6; ++k) {
        std::vector<float> band;
        for (int i = 0; i <= 30; ++i) {
            const float t = float(i) / 30.0f, a = kPi * (1.05f - 1.3f * t);
            const float s = 1 - 0.12f * float(k);
            band.push_back(W * 0.40f + std::cos(a) * W * 0.30f * s * (1 - 0.35f * t));
            band.push_back(H * 0.42f - std::sin(a) * H * 0.34f * s * (1 - 0.2f * t) + k * 3);
        }
        c.stroke(band, 1.6f, {0.40f, 0.60f, 0.80f}, 0.8f);
    }
    // The hollow under the curling crest: sky and sea show through, so the wave hooks.
    c.ellipse(W * 0.53f, H * 0.50f, W * 0.15f, H * 0.17f, {0.86f, 0.82f, 0.70f}, 1, 2);
    c.ellipse(W * 0.55f, H * 0.62f, W * 0.17f, H * 0.10f, {0.10f, 0.22f, 0.40f}, 1, 2);
    // Mount Fuji: a small dark cone with a white cap, framed by the wave.
    c.polygon({W * 0.56f, H * 0.72f, W * 0.66f, H * 0.56f, W * 0.76f, H * 0.72f}, {0.20f, 0.28f, 0.42f});
    c.polygon({W * 0.63f, H * 0.605f, W * 0.66f, H * 0.56f, W * 0.69f, H * 0.605f}, {0.97f, 0.97f, 0.95f});
    // Foam: white claws along the crest.
    for (int i = 0; i <= 40; ++i) {
        const float t = float(i) / 40.0f, a = kPi * (1.05f - 1.45f * t);
        const float x = W * 0.40f + std::cos(a) * W * 0.30f * (1 - 0.35f * t);
        const float y = H * 0.42f - std::sin(a) * H * 0.34f * (1 - 0.2f * t);
        const float dir = a - kPi * 0.5f;
        for (int f = 0; f < 3; ++f) {
            const float l = rng.range(4, 11);
            const float d = dir + rng.range(-0.6f, 0.6f);
            c.stroke({x, y, x + std::cos(d) * l, y - std::sin(d) * l, x + std::cos(d + 0.8f) * l * 1.3f,
                      y - std::sin(d + 0.8f) * l * 1.3f},
                     1.3f, {0.98f, 0.98f, 0.95f}, 0.95f);
        }
        c.ellipse(x, y, 2.5f, 2.5f, {0.98f, 0.98f, 0.95f}, 1, 1);
    }
    // Spray falling from the crest.
    for (int i = 0; i < 80; ++i)
        c.ellipse(W * rng.range(0.45f, 0.75f), H * rng.range(0.10f, 0.45f), 1.4f, 1.4f, {1, 1, 1}, 0.9f, 0.7f);
    // Small boats with rowers, slanted in the trough.
    for (int b = 0; b < 2; ++b) {
        const float x = W * (0.30f + 0.35f * float(b)), y = H * (0.80f + 0.05f * float(b));
        c.polygon({x - 30, y, x + 30, y - 10, x + 32, y - 4, x - 28, y + 6}, {0.85f, 0.78f, 0.55f});
        for (int r = 0; r < 6; ++r)
            c.ellipse(x - 20 + r * 8, y - 6 - r * 1.3f, 2.2f, 2.2f, {0.15f, 0.15f, 0.25f});
    }
    c.brushwork(rng, 800, 3, 0.7f, 0.03f);
}

// A barren bay at dusk with a cliff, a dead tree branch and soft watches melting over a
// ledge, the branch and a strange sleeping form.
void persistenceOfMemory(Canvas& c, Rng& rng) {
    const float W = float(c.width()), H = float(c.height());
    c.gradient(0, int(H * 0.55f), {0.40f, 0.55f, 0.70f}, {0.95f, 0.85f, 0.55f});
    c.rect(0, H * 0.55f, W, H * 0.60f, {0.55f, 0.60f, 0.62f}); // sea
    c.gradient(int(H * 0.60f), int(H), {0.62f, 0.45f, 0.25f}, {0.30f, 0.20f, 0.12f});
    c.polygon({W * 0.70f, H * 0.56f, W * 0.78f, H * 0.35f, W * 0.95f, H * 0.30f, W, H * 0.32f, W, H * 0.58f},
              {0.70f, 0.50f, 0.25f}); // golden cliff
    // A dark ledge on the left with the dead tree.
    c.rect(0, H * 0.50f, W * 0.32f, H * 0.70f, {0.25f, 0.16f, 0.10f});
    c.stroke({W * 0.22f, H * 0.50f, W * 0.23f, H * 0.30f, W * 0.30f, H * 0.24f, W * 0.42f, H * 0.26f}, 2.5f,
             {0.28f, 0.22f, 0.15f});
    // Melting watches: pale ellipses with numbers' dots and a drooping lower edge.
    auto watch = [&](float cx, float cy, float r, float droop) {
        std::vector<float> xy;
        for (int i = 0; i < 36; ++i) {
            const float a = float(i) / 36.0f * 2 * kPi;
            const float sag = std::sin(a) > 0 ? std::sin(a) * droop : 0.0f;
            xy.push_back(cx + std::cos(a) * r), xy.push_back(cy + std::sin(a) * r * 0.7f + sag);
        }
        c.polygon(xy, {0.82f, 0.70f, 0.35f});
        for (size_t i = 0; i < xy.size(); ++i)
            xy[i] = i % 2 ? cy + (xy[i] - cy) * 0.85f : cx + (xy[i] - cx) * 0.85f;
        c.polygon(xy, {0.92f, 0.90f, 0.82f});
        for (int k = 0; k < 12; ++k) {
            const float a = float(k) / 12.0f * 2 * kPi;
            c.ellipse(cx + std::cos(a) * r * 0.7f, cy + std::sin(a) * r * 0.5f + (std::sin(a) > 0 ? std::sin(a) * droop * 0.8f : 0),
                      0.9f, 0.9f, {0.2f, 0.15f, 0.1f});
        }
        c.stroke({cx, cy, cx + r * 0.4f, cy + r * 0.1f}, 0.8f, {0.1f, 0.1f, 0.1f});
        c.stroke({cx, cy, cx - r * 0.1f, cy - r * 0.35f}, 0.8f, {0.1f, 0.1f, 0.1f});
    };
    watch(W * 0.36f, H * 0.27f, W * 0.06f, H * 0.12f); // hanging from the branch
    watch(W * 0.12f, H * 0.52f, W * 0.07f, H * 0.09f); // over the ledge
    watch(W * 0.55f, H * 0.74f, W * 0.08f, H * 0.06f); // over the sleeping form
    // The sleeping form: a pale soft shape on the ground.
    c.polygon({W * 0.40f, H * 0.80f, W * 0.50f, H * 0.70f, W * 0.68f, H * 0.72f, W * 0.72f, H * 0.82f, W * 0.55f, H * 0.86f},
              {0.85f, 0.78f, 0.65f}, 0.9f);
    // An orange case swarming with ants on the ledge.
    c.ellipse(W * 0.08f, H * 0.62f, W * 0.035f, H * 0.03f, {0.85f, 0.45f, 0.15f});
    for (int i = 0; i < 15; ++i)
        c.ellipse(W * 0.08f + rng.range(-8, 8), H * 0.62f + rng.range(-5, 5), 0.9f, 0.9f, {0.05f, 0.05f, 0.05f});
    c.brushwork(rng, 600, 3, 0.6f, 0.02f);
}

// A man in a dark overcoat and bowler hat before a low wall and the sea under a cloudy
// sky, his face hidden by a floating green apple.
void sonOfMan(Canvas& c, Rng& rng) {
    const float W = float(c.width()), H = float(c.height());
    c.gradient(0, int(H * 0.62f), {0.45f, 0.55f, 0.65f}, {0.75f, 0.80f, 0.82f});
    for (int i = 0; i < 14; ++i)
        c.ellipse(rng.range(0, W), rng.range(0.05f, 0.45f) * H, rng.range(14, 30), rng.range(6, 12),
                  {0.88f, 0.90f, 0.92f}, 0.6f, 5);
    c.rect(0, H * 0.62f, W, H * 0.70f, {0.30f, 0.42f, 0.50f}); // sea
    c.rect(0, H * 0.70f, W, H * 0.82f, {0.62f, 0.60f, 0.55f}); // low wall
    c.rect(0, H * 0.82f, W, H, {0.45f, 0.43f, 0.40f});
    const float cx = W * 0.5f;
    // Overcoat: shoulders and body.
    c.polygon({cx - W * 0.22f, H, cx - W * 0.20f, H * 0.52f, cx - W * 0.08f, H * 0.40f, cx + W * 0.08f, H * 0.40f,
               cx + W * 0.20f, H * 0.52f, cx + W * 0.22f, H},
              {0.12f, 0.13f, 0.17f});
    // Collar, red tie.
    c.polygon({cx - W * 0.04f, H * 0.40f, cx, H * 0.50f, cx + W * 0.04f, H * 0.40f}, {0.95f, 0.95f, 0.95f});
    c.polygon({cx - W * 0.012f, H * 0.43f, cx + W * 0.012f, H * 0.43f, cx + W * 0.008f, H * 0.56f, cx - W * 0.008f, H * 0.56f},
              {0.70f, 0.10f, 0.10f});
    // Head, mostly hidden.
    c.ellipse(cx, H * 0.30f, W * 0.065f, H * 0.11f, {0.90f, 0.75f, 0.62f});
    // Bowler hat.
    c.ellipse(cx, H * 0.19f, W * 0.085f, H * 0.022f, {0.08f, 0.08f, 0.10f});
    c.ellipse(cx, H * 0.155f, W * 0.058f, H * 0.055f, {0.08f, 0.08f, 0.10f});
    // The green apple floating before the face, with a leaf and a highlight.
    c.ellipse(cx, H * 0.31f, W * 0.062f, H * 0.075f, {0.35f, 0.62f, 0.18f});
    c.ellipse(cx - W * 0.02f, H * 0.29f, W * 0.015f, H * 0.018f, {0.70f, 0.85f, 0.45f}, 0.8f, 2);
    c.polygon({cx, H * 0.24f, cx + W * 0.03f, H * 0.215f, cx + W * 0.01f, H * 0.245f}, {0.25f, 0.45f, 0.12f});
    c.brushwork(rng, 500, 3, 0.6f, 0.02f);
}

// A bare-breasted allegorical woman raising the tricolour over a barricade, a crowd with
// muskets around her, smoke behind.
void libertyLeading(Canvas& c, Rng& rng) {
    const float W = float(c.width()), H = float(c.height());
    c.gradient(0, int(H), {0.60f, 0.52f, 0.38f}, {0.30f, 0.24f, 0.18f});
    for (int i = 0; i < 30; ++i)
        c.ellipse(rng.range(0, W), rng.range(0.1f, 0.6f) * H, rng.range(12, 35), rng.range(8, 20),
                  {0.78f, 0.72f, 0.58f}, 0.35f, 8);
    // The crowd: dark figures with raised arms and muskets.
    for (int i = 0; i < 12; ++i) {
        const float x = W * (0.05f + 0.08f * float(i)), y = H * rng.range(0.55f, 0.65f);
        c.ellipse(x, y, W * 0.022f, H * 0.035f, {0.75f, 0.60f, 0.48f});
        c.polygon({x - W * 0.04f, H, x - W * 0.03f, y + H * 0.04f, x + W * 0.03f, y + H * 0.04f, x + W * 0.04f, H},
                  i % 3 ? Rgb{0.15f, 0.12f, 0.10f} : Rgb{0.25f, 0.20f, 0.28f});
        c.stroke({x + W * 0.02f, y + H * 0.1f, x + W * 0.06f, y - H * 0.12f}, 1.0f, {0.1f, 0.08f, 0.06f});
    }
    // The barricade and the fallen in the foreground.
    c.polygon({0, H * 0.85f, W * 0.3f, H * 0.80f, W * 0.7f, H * 0.82f, W, H * 0.86f, W, H, 0, H}, {0.22f, 0.18f, 0.14f});
    // Liberty: pale figure in a yellow dress, in the centre, stepping forward.
    const float lx = W * 0.50f;
    c.polygon({lx - W * 0.08f, H * 0.92f, lx - W * 0.05f, H * 0.45f, lx + W * 0.05f, H * 0.45f, lx + W * 0.10f, H * 0.92f},
              {0.85f, 0.78f, 0.50f});
    c.ellipse(lx, H * 0.40f, W * 0.028f, H * 0.045f, {0.90f, 0.78f, 0.66f});
    c.ellipse(lx, H * 0.36f, W * 0.03f, H * 0.02f, {0.70f, 0.15f, 0.12f}); // Phrygian cap
    // Raised arm and the flag: blue, white, red bands waving.
    c.stroke({lx + W * 0.03f, H * 0.46f, lx + W * 0.08f, H * 0.22f}, 2.0f, {0.90f, 0.78f, 0.66f});
    c.stroke({lx + W * 0.08f, H * 0.25f, lx + W * 0.09f, H * 0.02f}, 1.2f, {0.25f, 0.18f, 0.10f});
    const Rgb bands[3] = {{0.10f, 0.20f, 0.55f}, {0.95f, 0.93f, 0.88f}, {0.80f, 0.12f, 0.10f}};
    for (int b = 0; b < 3; ++b) {
        std::vector<float> xy;
        const float x0 = lx + W * (0.09f + 0.07f * float(b)), x1 = x0 + W * 0.07f;
        for (int i = 0; i <= 10; ++i) {
            const float t = float(i) / 10.0f;
            xy.insert(xy.end(), {x0 + (x1 - x0) * t, H * (0.03f + 0.03f * std::sin(t * 3 + b))});
        }
        for (int i = 10; i >= 0; --i) {
            const float t = float(i) / 10.0f;
            xy.insert(xy.end(), {x0 + (x1 - x0) * t, H * (0.20f + 0.03f * std::sin(t * 3 + b))});
        }
        c.polygon(xy, bands[b]);
    }
    c.brushwork(rng, 900, 4, 0.8f, 0.04f);
}

// A pond surface of blues, violets and greens in horizontal strokes, floating lily pads
// and pink-white blossoms, willow reflections.
void waterLilies(Canvas& c, Rng& rng) {
    const float W = float(c.width()), H = float(c.height());
    c.gradient(0, int(H), {0.35f, 0.50f, 0.65f}, {0.20f, 0.35f, 0.45f});
    for (int i = 0; i < 500; ++i) {
        const float x = rng.range(0, W), y = rng.range(0, H), l = rng.range(6, 20);
        const float pick = rng.unit();
        const Rgb col = pick < 0.3f ? Rgb{0.55f, 0.50f, 0.75f} : pick < 0.6f ? Rgb{0.30f, 0.55f, 0.55f} : Rgb{0.60f, 0.75f, 0.80f};
        c.stroke({x, y, x + l, y + rng.range(-1, 1)}, 1.2f, col, 0.45f);
    }
    // Willow reflections: vertical dark green streaks.
    for (int i = 0; i < 20; ++i) {
        const float x = rng.range(0, W);
        c.stroke({x, 0, x + rng.range(-4, 4), H * rng.range(0.3f, 0.6f)}, 2.0f, {0.15f, 0.30f, 0.25f}, 0.35f);
    }
    // Lily pads in drifting clusters, flattened by perspective.
    for (int i = 0; i < 28; ++i) {
        const float x = rng.range(0, W), y = rng.range(0.15f, 1.0f) * H, r = rng.range(12, 24) * (0.5f + y / H);
        c.ellipse(x, y, r, r * 0.35f, {0.25f, 0.50f, 0.22f}, 0.9f, 1.5f);
        c.ellipse(x - r * 0.2f, y - r * 0.05f, r * 0.5f, r * 0.15f, {0.45f, 0.65f, 0.30f}, 0.6f, 1.5f);
        if (i % 3 == 0) {
            c.ellipse(x + r * 0.2f, y - r * 0.15f, r * 0.28f, r * 0.2f, {0.95f, 0.70f, 0.78f}, 1, 1);
            c.ellipse(x + r * 0.2f, y - r * 0.2f, r * 0.12f, r * 0.1f, {1.0f, 0.95f, 0.85f}, 1, 1);
        }
    }
    c.brushwork(rng, 1500, 4, 0.9f, 0.05f);
}

// A militia company bursting out of the dark: a captain in black with a red sash, his
// lieutenant in luminous yellow, a girl lit in gold, pikes and a banner.
void nightWatch(Canvas& c, Rng& rng) {
    const float W = float(c.width()), H = float(c.height());
    c.gradient(0, int(H), {0.16f, 0.12f, 0.08f}, {0.08f, 0.06f, 0.04f});
    // Architecture: a dim arch behind.
    c.ellipse(W * 0.5f, H * 0.25f, W * 0.20f, H * 0.25f, {0.22f, 0.17f, 0.11f}, 0.8f, 10);
    // Pikes slanting across.
    for (int i = 0; i < 9; ++i) {
        const float x = W * rng.range(0.1f, 0.9f);
        c.stroke({x, H * 0.75f, x + rng.range(-40, 40), H * 0.05f}, 0.9f, {0.30f, 0.24f, 0.16f});
    }
    // The company: heads and dark bodies in a band.
    for (int i = 0; i < 16; ++i) {
        const float x = W * (0.04f + 0.06f * float(i)), y = H * rng.range(0.30f, 0.45f);
        c.ellipse(x, y, W * 0.018f, H * 0.03f, {0.55f, 0.40f, 0.28f}, 0.9f, 2);
        c.ellipse(x, y - H * 0.035f, W * 0.028f, H * 0.012f, {0.05f, 0.04f, 0.03f}); // hats
        c.polygon({x - W * 0.035f, H * 0.9f, x - W * 0.025f, y + H * 0.04f, x + W * 0.025f, y + H * 0.04f, x + W * 0.035f, H * 0.9f},
                  {0.10f, 0.08f, 0.06f}, 0.9f);
    }
    // Captain (black, red sash) and lieutenant (yellow) in front, lit from the left.
    const float cx = W * 0.45f;
    c.ellipse(cx, H * 0.38f, W * 0.03f, H * 0.05f, {0.85f, 0.65f, 0.45f});
    c.ellipse(cx, H * 0.32f, W * 0.045f, H * 0.018f, {0.03f, 0.03f, 0.03f});
    c.polygon({cx - W * 0.07f, H, cx - W * 0.05f, H * 0.44f, cx + W * 0.05f, H * 0.44f, cx + W * 0.07f, H}, {0.04f, 0.04f, 0.04f});
    c.polygon({cx - W * 0.05f, H * 0.48f, cx + W * 0.05f, H * 0.60f, cx + W * 0.05f, H * 0.64f, cx - W * 0.05f, H * 0.52f},
              {0.75f, 0.12f, 0.08f});
    const float lx = W * 0.60f;
    c.ellipse(lx, H * 0.40f, W * 0.027f, H * 0.045f, {0.90f, 0.72f, 0.50f});
    c.ellipse(lx, H * 0.345f, W * 0.04f, H * 0.016f, {0.85f, 0.75f, 0.45f});
    c.polygon({lx - W * 0.06f, H, lx - W * 0.045f, H * 0.45f, lx + W * 0.045f, H * 0.45f, lx + W * 0.06f, H}, {0.92f, 0.82f, 0.45f});
    // The girl in gold on the left, glowing.
    c.ellipse(W * 0.28f, H * 0.55f, W * 0.05f, H * 0.12f, {0.95f, 0.85f, 0.45f}, 0.5f, 8);
    c.ellipse(W * 0.28f, H * 0.50f, W * 0.02f, H * 0.035f, {0.95f, 0.80f, 0.55f});
    c.polygon({W * 0.25f, H * 0.75f, W * 0.265f, H * 0.53f, W * 0.295f, H * 0.53f, W * 0.31f, H * 0.75f}, {0.95f, 0.85f, 0.50f});
    c.brushwork(rng, 900, 3, 0.7f, 0.03f);
}

// A girl turning over her shoulder toward us out of a black ground: a blue and yellow
// turban, an ochre jacket, a large pearl drop catching the light.
void pearlEarring(Canvas& c, Rng& rng) {
    const float W = float(c.width()), H = float(c.height());
    c.gradient(0, int(H), {0.05f, 0.06f, 0.06f}, {0.03f, 0.04f, 0.04f});
    const float cx = W * 0.48f, cy = H * 0.48f;
    // Ochre jacket with a white collar.
    c.polygon({cx - W * 0.25f, H, cx - W * 0.18f, H * 0.70f, cx + W * 0.05f, H * 0.66f, cx + W * 0.20f, H * 0.78f, cx + W * 0.22f, H},
              {0.60f, 0.45f, 0.22f});
    c.polygon({cx - W * 0.05f, H * 0.70f, cx + W * 0.06f, H * 0.66f, cx + W * 0.08f, H * 0.72f, cx - W * 0.02f, H * 0.75f},
              {0.92f, 0.90f, 0.85f});
    // Face: three-quarter view, lit from the left.
    c.ellipse(cx, cy, W * 0.11f, H * 0.18f, {0.90f, 0.76f, 0.62f});
    c.ellipse(cx + W * 0.04f, cy + H * 0.02f, W * 0.07f, H * 0.15f, {0.70f, 0.55f, 0.45f}, 0.5f, 8); // shadow side
    c.ellipse(cx - W * 0.035f, cy - H * 0.02f, W * 0.016f, H * 0.012f, {0.20f, 0.15f, 0.12f});       // eyes
    c.ellipse(cx + W * 0.035f, cy - H * 0.02f, W * 0.014f, H * 0.011f, {0.20f, 0.15f, 0.12f});
    c.ellipse(cx - W * 0.005f, cy + H * 0.10f, W * 0.025f, H * 0.012f, {0.75f, 0.30f, 0.28f});       // lips
    // The turban: blue band over the head, a yellow cloth falling behind.
    c.ellipse(cx - W * 0.01f, cy - H * 0.15f, W * 0.13f, H * 0.11f, {0.18f, 0.35f, 0.65f});
    c.ellipse(cx - W * 0.03f, cy - H * 0.17f, W * 0.06f, H * 0.04f, {0.45f, 0.60f, 0.85f}, 0.7f, 4);
    c.polygon({cx + W * 0.05f, cy - H * 0.22f, cx + W * 0.16f, cy - H * 0.25f, cx + W * 0.20f, cy + H * 0.10f, cx + W * 0.12f, cy + H * 0.18f,
               cx + W * 0.09f, cy - H * 0.05f},
              {0.88f, 0.75f, 0.35f});
    // The pearl: a grey drop with a bright highlight and a soft reflection of the collar.
    c.ellipse(cx + W * 0.07f, cy + H * 0.09f, W * 0.022f, H * 0.028f, {0.55f, 0.58f, 0.60f});
    c.ellipse(cx + W * 0.064f, cy + H * 0.08f, W * 0.006f, H * 0.007f, {1, 1, 1});
    c.ellipse(cx + W * 0.072f, cy + H * 0.105f, W * 0.010f, H * 0.005f, {0.85f, 0.85f, 0.82f}, 0.8f, 1);
    c.brushwork(rng, 500, 3, 0.6f, 0.02f);
}

// Anything else: colour fields seeded by the title.
void abstractWork(Canvas& c, Rng& rng) {
    const float W = float(c.width()), H = float(c.height());
    for (int i = 0; i < 12; ++i)
        c.rect(rng.range(0, W), rng.range(0, H), rng.range(0, W), rng.range(0, H),
               {rng.unit(), rng.unit(), rng.unit()}, 0.6f);
    c.brushwork(rng, 800, 4, 0.8f, 0.05f);
}

std::string upper(std::string s) {
    for (char& ch : s)
        ch = char(std::toupper(static_cast<unsigned char>(ch)));
    return s;
}

} // namespace

Canvas paintPainting(const std::string& title, int width, int height) {
    Canvas c(width, height, {0.5f, 0.5f, 0.5f});
    Rng rng(hashText(title));
    if (title == "The Starry Night")
        starryNight(c, rng);
    else if (title == "The Great Wave off Kanagawa")
        greatWave(c, rng);
    else if (title == "The Persistence of Memory")
        persistenceOfMemory(c, rng);
    else if (title == "The Son of Man")
        sonOfMan(c, rng);
    else if (title == "Liberty Leading the People")
        libertyLeading(c, rng);
    else if (title == "Water Lilies")
        waterLilies(c, rng);
    else if (title == "The Night Watch")
        nightWatch(c, rng);
    else if (title == "Girl with a Pearl Earring")
        pearlEarring(c, rng);
    else
        abstractWork(c, rng);
    return c;
}

Canvas paintSign(const std::string& text, int width, int height, Rgb background, Rgb ink) {
    Canvas c(width, height, background);
    const float border = float(height) * 0.06f;
    c.rect(0, 0, float(width), border, ink);
    c.rect(0, float(height) - border, float(width), float(height), ink);
    c.rect(0, 0, border, float(height), ink);
    c.rect(float(width) - border, 0, float(width), float(height), ink);
    // Largest scale that fits in the inner area, one line or two split at a space.
    const std::string t = upper(text);
    std::vector<std::string> lines{t};
    float w1, h1;
    Canvas::textSize(t, 1, &w1, &h1);
    const float innerW = float(width) - 4 * border, innerH = float(height) - 4 * border;
    float scale = std::min(innerW / w1, innerH / 7.0f);
    const size_t space = t.find(' ', t.size() / 3);
    if (space != std::string::npos) {
        const std::string a = t.substr(0, space), b = t.substr(space + 1);
        float wa, wb, h;
        Canvas::textSize(a, 1, &wa, &h);
        Canvas::textSize(b, 1, &wb, &h);
        const float two = std::min(innerW / std::max(wa, wb), innerH / 16.0f);
        if (two > scale * 1.3f) {
            lines = {a, b};
            scale = two;
        }
    }
    scale = std::floor(scale); // whole pixels keep the glyphs crisp
    const float lineH = 9.0f * scale;
    float y = (float(height) - lineH * float(lines.size()) + 2 * scale) * 0.5f;
    for (const std::string& line : lines) {
        float w, h;
        Canvas::textSize(line, scale, &w, &h);
        c.text(line, std::floor((float(width) - w) * 0.5f), std::floor(y), scale, ink);
        y += lineH;
    }
    return c;
}

} // namespace crowd::assetgen

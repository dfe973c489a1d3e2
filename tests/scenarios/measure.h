// Measurements the validation scenes share (tests/scenarios/*_test.cpp).
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "sim/world/world.h"

namespace crowd::test {

// Lane order parameter over lateral bins of 0.5 m (8 bins: a 4 m corridor from y = 0) of the
// stretch xlo..xhi [m] of a corridor, agents told apart by the role "eastbound":
// φ = Σ_b n_b ((E_b − W_b)/n_b)² / Σ_b n_b, 1 when every bin holds one direction only.
// `chance` is φ's expected value if the same agents had their directions shuffled:
// per bin (2p − 1)² + 4p(1 − p)/n_b, p the eastbound share; lanes mean φ well above it.
inline double laneOrder(const sim::World& w, float xlo, float xhi, int* counted, double* chance) {
    const auto& s = w.state();
    double e[8] = {}, wv[8] = {};
    int total = 0, east = 0;
    for (size_t i = 0; i < s.size(); ++i) {
        if (!s.active[i] || s.pos[i].x < xlo || s.pos[i].x > xhi) continue;
        const int b = std::clamp(int(s.pos[i].y / 0.5f), 0, 7);
        const bool isEast = w.scenario().agents[i].role == "eastbound";
        (isEast ? e : wv)[b] += 1;
        east += isEast;
        ++total;
    }
    *counted = total;
    *chance = 0;
    if (!total) return 0;
    const double p = double(east) / total;
    double num = 0, rnd = 0;
    for (int b = 0; b < 8; ++b) {
        const double nb = e[b] + wv[b];
        if (nb <= 0) continue;
        num += nb * ((e[b] - wv[b]) / nb) * ((e[b] - wv[b]) / nb);
        rnd += nb * ((2 * p - 1) * (2 * p - 1) + 4 * p * (1 - p) / nb);
    }
    *chance = rnd / total;
    return num / total;
}

/// Per-frame heading changes [deg] of agents moving faster than 0.05 m/s in two successive
/// frames, and the fastest speed seen [m/s]: call after every step.
struct MotionStats {
    std::vector<float> prevVel;
    std::vector<float> turns;
    float fastest = 0;
    void sample(const sim::SimState& s) {
        prevVel.resize(2 * s.size(), 0.0f);
        for (size_t i = 0; i < s.size(); ++i) {
            const float vx = s.vel[i].x, vy = s.vel[i].y, px = prevVel[2 * i], py = prevVel[2 * i + 1];
            const float v = std::hypot(vx, vy), pv = std::hypot(px, py);
            if (s.active[i]) fastest = std::max(fastest, v);
            if (s.active[i] && v > 0.05f && pv > 0.05f) {
                const float c = std::clamp((vx * px + vy * py) / (v * pv), -1.0f, 1.0f);
                turns.push_back(std::acos(c) * 57.29578f);
            }
            prevVel[2 * i] = s.active[i] ? vx : 0.0f;
            prevVel[2 * i + 1] = s.active[i] ? vy : 0.0f;
        }
    }
    /// The q-quantile (0..1) of the heading changes [deg]; 0 with none.
    float turnQuantile(double q) {
        if (turns.empty()) return 0;
        const size_t k = std::min(turns.size() - 1, size_t(q * double(turns.size())));
        std::nth_element(turns.begin(), turns.begin() + long(k), turns.end());
        return turns[k];
    }
};

} // namespace crowd::test

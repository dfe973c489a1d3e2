// The one hash mixer of the project: splitmix64 (Steele, Lea, Flood 2014). Its output is the
// same on every platform and standard library, which std::hash and the std distributions
// do not promise; every seeded draw and every pure-function random choice goes through it.
#pragma once

#include <cstdint>

namespace crowd::sim {

/// splitmix64's increment (2^64 / golden ratio).
inline constexpr uint64_t kGoldenGamma = 0x9e3779b97f4a7c15ull;

/// splitmix64's finalizer: a bijective avalanche of 64 bits.
constexpr uint64_t mix64(uint64_t z) {
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
}

/// One splitmix64 step from state x: the output a generator in state x gives next.
constexpr uint64_t splitmix64(uint64_t x) { return mix64(x + kGoldenGamma); }

/// splitmix64 as a generator.
class SplitMix64 {
  public:
    explicit constexpr SplitMix64(uint64_t seed) : mState(seed) {}
    constexpr uint64_t next() { return mix64(mState += kGoldenGamma); }
    /// Uniform in [0, 1) with 53 random bits.
    constexpr double unit() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
    /// Uniform in 0..n-1 (n < 2^32), by multiply-shift.
    constexpr uint32_t below(uint32_t n) { return static_cast<uint32_t>(((next() >> 32) * n) >> 32); }
    constexpr uint64_t state() const { return mState; }

  private:
    uint64_t mState;
};

} // namespace crowd::sim

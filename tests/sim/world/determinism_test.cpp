// Determinism (DESIGN §12): a golden state hash over a busy scene; identical across runs
// and thread counts. If a deliberate change to the model moves the hash, update the golden
// value in the same commit and say why in its message.
#include <doctest/doctest.h>

#include <cstdio>

#include "tests/support.h"

using namespace crowd;

namespace {
constexpr uint64_t kGoldenBidirectional300 = 0x33d136e86005cc64ull;

uint64_t run(int threads, int frames) {
    auto w = test::world(test::scene("tests/bidirectional_corridor.json"), threads);
    for (int f = 0; f < frames; ++f) w->step();
    return w->hash();
}
} // namespace

TEST_SUITE("determinism") {

TEST_CASE("golden state hash of the bidirectional corridor after 300 frames") {
    const uint64_t h = run(1, 300);
    char hex[32];
    std::snprintf(hex, sizeof hex, "0x%016llxull", (unsigned long long)h);
    MESSAGE("state hash after 300 frames: " << hex);
    CHECK(h == kGoldenBidirectional300);
    CHECK(run(1, 300) == h);
    CHECK(run(2, 300) == h);
    CHECK(run(3, 300) == h);
}

} // TEST_SUITE

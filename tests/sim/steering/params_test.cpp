// The steering table (sim/steering/params.h) and the one clamp built on it.
#include "sim/steering/params.h"

#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <set>
#include <string>

using namespace crowd::sim;

TEST_SUITE("steering") {

    TEST_CASE("the steering table names every parameter once, in range, with its default inside") {
        std::set<std::string> keys;
        const SteeringParams defaults;
        for (const SteeringLimit& l : kSteeringLimits) {
            CAPTURE(l.key);
            keys.insert(l.key);
            for (const SteeringLimit& o : kSteeringLimits)
                if (&o != &l) CHECK(o.field != l.field);
            CHECK(l.lo < l.hi);
            CHECK(defaults.*l.field >= l.lo);
            CHECK(defaults.*l.field <= l.hi);
        }
        CHECK(keys.size() == kSteeringLimits.size());
        CHECK(kSteeringLimits.size() == sizeof(SteeringParams) / sizeof(float)); // none left out
    }

    TEST_CASE("clampSteering holds every parameter to its limits and turns non-finite values into the lower one") {
        const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
        for (const SteeringLimit& l : kSteeringLimits) {
            CAPTURE(l.key);
            SteeringParams p;
            p.*l.field = float(l.hi) + 1;
            CHECK(clampSteering(p).*l.field == float(l.hi));
            p.*l.field = float(l.lo) - 1;
            CHECK(clampSteering(p).*l.field == float(l.lo));
            for (float bad : {nan, inf, -inf}) {
                p.*l.field = bad;
                CHECK(clampSteering(p).*l.field == float(l.lo));
            }
            // The others are left alone.
            p = SteeringParams{};
            p.*l.field = float(l.lo + l.hi) / 2;
            const SteeringParams c = clampSteering(p);
            for (const SteeringLimit& o : kSteeringLimits) CHECK(c.*o.field == p.*o.field);
        }
    }
}

#include "sim/steering/params.h"

#include <algorithm>
#include <cmath>

namespace crowd::sim {

SteeringParams clampSteering(const SteeringParams& p) {
    SteeringParams s = p;
    for (const SteeringLimit& l : kSteeringLimits) {
        const float v = p.*l.field;
        s.*l.field = std::isfinite(v) ? std::clamp(v, float(l.lo), float(l.hi)) : l.lo;
    }
    return s;
}

} // namespace crowd::sim

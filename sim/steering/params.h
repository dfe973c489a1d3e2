// The paper's per-agent steering parameters and their limits: the one table the scenario
// loader and writer, the world's clamp, the minds, the LLM protocol's schema and prompt and
// the UI's sliders all read.
#pragma once

#include <array>

namespace crowd::sim {

/// The paper's per-agent steering parameter set d = {γ, φ, κ, α, ρ, f_max, v_max}
/// (κⁿ, the cohesion neighbours, lives beside it as a list of agent indices).
/// These are exactly the numbers the movement planner sets. Forces are accelerations
/// (unit mass) in m/s². Limits: kSteeringLimits.
struct SteeringParams {
    float pathFollowing = 1.0f; ///< γ, path-following weight. [Limit: 0..5]
    float avoidance = 2.0f;     ///< φ, PAM avoidance weight. [Limit: 0..5]
    float cohesion = 0.0f;      ///< κ, pull toward the cohesion neighbours [1/s²]. [Limit: 0..5]
    float alignment = 0.0f;     ///< α, match the neighbours' mean velocity. [Limit: 0..5]
    float separation = 1.0f;    ///< ρ, push away from bodies closer than ρ_r. [Limit: 0..5]
    float maxForce = 5.0f;      ///< f_max, clamp on the total steering force [m/s²]. [Limit: 0.1..20]
    float maxSpeed = 1.8f;      ///< v_max, clamp on speed [m/s]. [Limit: 0..3]
};

/// One steering parameter: its names, limits and meaning.
struct SteeringLimit {
    const char* key;                 ///< Name in scenario files, the LLM schema and records.
    const char* label;               ///< Short name for people (UI sliders, inspector).
    const char* symbol;              ///< The paper's symbol, spelled out in ASCII.
    float SteeringParams::*field;    ///< Where it lives.
    double lo, hi;                   ///< Inclusive limits, in `unit` (double, as files and schemas write them).
    const char* unit;                ///< Unit (UTF-8), or "" for a plain weight.
    const char* meaning;             ///< What it does, for the model's prompt and UI tooltips.
    const char* advice;              ///< Typical values for the model, or "".
};

/// The seven parameters in the paper's order (docs/steering.md has the formulas).
inline constexpr std::array<SteeringLimit, 7> kSteeringLimits = {{
    {"path_following", "path following", "gamma", &SteeringParams::pathFollowing, 0, 5, "",
     "pull along the path to the goal", ""},
    {"avoidance", "avoidance", "phi", &SteeringParams::avoidance, 0, 5, "",
     "predictive avoidance of oncoming people", ""},
    {"cohesion", "cohesion", "kappa", &SteeringParams::cohesion, 0, 5, "1/s²",
     "pull toward the cohesion neighbours", ""},
    {"alignment", "alignment", "alpha", &SteeringParams::alignment, 0, 5, "",
     "matching the neighbours' velocity", ""},
    {"separation", "separation", "rho", &SteeringParams::separation, 0, 5, "",
     "push away from bodies closer than 0.4 m", ""},
    {"max_force", "max force", "f_max", &SteeringParams::maxForce, 0.1, 20, "m/s²",
     "largest steering force", ""},
    {"max_speed", "max speed", "v_max", &SteeringParams::maxSpeed, 0, 3, "m/s",
     "top speed", "1.3 is a stroll, 2 a hurry"},
}};

/// Every parameter clamped to its limits; a value that is not finite becomes the lower
/// limit (std::clamp passes NaN through, and a NaN weight would poison every later frame).
SteeringParams clampSteering(const SteeringParams& p);

} // namespace crowd::sim

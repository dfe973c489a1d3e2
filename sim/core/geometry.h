// The floor plane's geometry: the one set of 2D helpers every system uses (steering,
// perception, grouping, editing, rendering), so that two systems asking the same question
// get the same bits.
#pragma once

#include <algorithm>
#include <cmath>

namespace crowd::sim {

/// 2D point or vector on the floor plane. x east, y north. [m]
struct Vec2 {
    float x = 0.0f;
    float y = 0.0f;
};

/// Axis-aligned rectangle on the floor plane. [m]
struct Rect {
    Vec2 min; ///< Lower corner [m].
    Vec2 max; ///< Upper corner [m]. [Limit: max > min on both axes]
};

inline Vec2 operator+(Vec2 a, Vec2 b) { return {a.x + b.x, a.y + b.y}; }
inline Vec2 operator-(Vec2 a, Vec2 b) { return {a.x - b.x, a.y - b.y}; }
inline Vec2 operator*(Vec2 a, float k) { return {a.x * k, a.y * k}; }
inline Vec2& operator+=(Vec2& a, Vec2 b) { a.x += b.x, a.y += b.y; return a; }
inline float dot(Vec2 a, Vec2 b) { return a.x * b.x + a.y * b.y; }
/// The z of the 3D cross product: > 0 when b is counter-clockwise of a.
inline float cross(Vec2 a, Vec2 b) { return a.x * b.y - a.y * b.x; }
inline float length(Vec2 a) { return std::sqrt(dot(a, a)); }
inline float dist2(Vec2 a, Vec2 b) { return dot(a - b, a - b); }
inline bool finite(Vec2 a) { return std::isfinite(a.x) && std::isfinite(a.y); }

/// a shortened to length m when it is longer (unchanged when zero).
inline Vec2 clampLength(Vec2 a, float m) {
    const float l2 = dot(a, a);
    if (l2 <= m * m || l2 <= 0) return a;
    return a * (m / std::sqrt(l2));
}

/// The point of segment ab nearest to p [m] (a when the segment has no length).
inline Vec2 closestPointOnSegment(Vec2 p, Vec2 a, Vec2 b) {
    const Vec2 ab = b - a;
    const float l2 = dot(ab, ab);
    const float t = l2 > 0 ? std::clamp(dot(p - a, ab) / l2, 0.0f, 1.0f) : 0.0f;
    return a + ab * t;
}

/// Squared distance from p to segment ab [m²].
inline float pointSegmentDist2(Vec2 p, Vec2 a, Vec2 b) { return dist2(p, closestPointOnSegment(p, a, b)); }

/// Squared distance between segments ab and cd [m²]: 0 when they cross, else the nearest
/// of an end point to the other segment.
inline float segmentSegmentDist2(Vec2 a, Vec2 b, Vec2 c, Vec2 d) {
    const float s1 = cross(b - a, c - a), s2 = cross(b - a, d - a);
    const float s3 = cross(d - c, a - c), s4 = cross(d - c, b - c);
    if (((s1 > 0 && s2 < 0) || (s1 < 0 && s2 > 0)) && ((s3 > 0 && s4 < 0) || (s3 < 0 && s4 > 0))) return 0.0f;
    return std::min(std::min(pointSegmentDist2(a, c, d), pointSegmentDist2(b, c, d)),
                    std::min(pointSegmentDist2(c, a, b), pointSegmentDist2(d, a, b)));
}

} // namespace crowd::sim

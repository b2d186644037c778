// Small fixed-size vector and quaternion types with explicitly ordered arithmetic.
//
// Every formula is written out term by term, left to right, exactly as MODEL.md states it: the
// reference traces are reproduced bit for bit only if the order of the floating-point operations
// is the same. Library types with vectorised reductions could reorder sums, so none are used here.
#pragma once

#include <cmath>

namespace voxsim {

struct Vec3 {
    double x = 0.0, y = 0.0, z = 0.0;
};

inline Vec3 operator+(const Vec3& a, const Vec3& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline Vec3 operator-(const Vec3& a, const Vec3& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline Vec3 operator-(const Vec3& a) { return {-a.x, -a.y, -a.z}; }
inline Vec3 operator*(const Vec3& a, double s) { return {a.x * s, a.y * s, a.z * s}; }
inline double length2(const Vec3& a) { return a.x * a.x + a.y * a.y + a.z * a.z; }
inline double length(const Vec3& a) { return std::sqrt(length2(a)); }

// Quaternion (w, x, y, z), Hamilton product.
struct Quat {
    double w = 1.0, x = 0.0, y = 0.0, z = 0.0;
};

inline Quat conj(const Quat& q) { return {q.w, -q.x, -q.y, -q.z}; }

inline Quat operator*(const Quat& a, const Quat& b) {
    return {a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z,
            a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
            a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x,
            a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w};
}

// q* f q: the vector f expressed in the frame rotated by q (MODEL.md 6.6).
inline Vec3 rot_inv(const Quat& q, const Vec3& f) {
    const double tw = q.x * f.x + q.y * f.y + q.z * f.z;
    const double tx = q.w * f.x - q.y * f.z + q.z * f.y;
    const double ty = q.w * f.y + q.x * f.z - q.z * f.x;
    const double tz = q.w * f.z - q.x * f.y + q.y * f.x;
    return {tw * q.x + tx * q.w + ty * q.z - tz * q.y,
            tw * q.y - tx * q.z + ty * q.w + tz * q.x,
            tw * q.z + tx * q.y - ty * q.x + tz * q.w};
}

// Axis permutation that makes a bond along `axis` (0 x, 1 y, 2 z) point along +x (MODEL.md 7.1).
inline Vec3 to_bond(int axis, const Vec3& v) {
    if (axis == 0) return v;
    if (axis == 1) return {v.y, -v.x, v.z};
    return {v.z, v.y, -v.x};
}
inline Vec3 from_bond(int axis, const Vec3& v) {
    if (axis == 0) return v;
    if (axis == 1) return {-v.y, v.x, v.z};
    return {-v.z, v.y, v.x};
}
inline Quat to_bond(int axis, const Quat& q) {
    const Vec3 v = to_bond(axis, Vec3{q.x, q.y, q.z});
    return {q.w, v.x, v.y, v.z};
}

// float32 storage of a double (MODEL.md 10). The volatile store forces the rounding: GCC 12's SLP
// vectoriser was seen to turn two adjacent `(double)(float)x` round trips into a plain copy at -O2/-O3.
inline double f32(double v) {
    volatile float f = static_cast<float>(v);
    return static_cast<double>(f);
}

}  // namespace voxsim

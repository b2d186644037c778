// The lane model (lane_model.inc) with one lane: the scalar path of the bond and voxel updates.
#pragma once

#include "model.hpp"

namespace voxsim {
namespace detail {
namespace scalar {

using Lane = double;
using Mask = bool;
inline double splat(double v) { return v; }
inline double sel(bool m, double a, double b) { return m ? a : b; }
inline bool any(bool m) { return m; }
inline bool mnot(bool m) { return !m; }
inline double vsqrt(double a) { return std::sqrt(a); }
inline double vabs(double a) { return std::fabs(a); }
struct V3;
struct V4;
inline V3 acos_lanes(double w, const V3& v2, double inv, bool, const V3& r);
inline V4 align_turn_lanes(const V3& nv, double k, bool, const V4& P);
inline V3 floor_slide_lanes(const V3& v, double Fd, bool, const V3& s);

#include "lane_model.inc"

inline V3 acos_lanes(double w, const V3& v2, double inv, bool, const V3&) {
    const double ac = std::acos(w);
    return {(v2.x * ac) * inv, (v2.y * ac) * inv, (v2.z * ac) * inv};
}
inline V4 align_turn_lanes(const V3& nv, double k, bool, const V4&) {
    const Quat q = align_turn(nv.x, nv.y, nv.z, k);
    return {q.w, q.x, q.y, q.z};
}
inline V3 floor_slide_lanes(const V3& v, double Fd, bool, const V3&) {
    const double ang = std::atan2(v.y, v.x);
    return {-(std::cos(ang) * Fd), -(std::sin(ang) * Fd), 0.0};
}
inline V3 lane(const Vec3& v) { return {v.x, v.y, v.z}; }
inline V4 lane(const Quat& q) { return {q.w, q.x, q.y, q.z}; }
inline Vec3 vec3(const V3& v) { return {v.x, v.y, v.z}; }
inline Quat quat(const V4& q) { return {q.w, q.x, q.y, q.z}; }

}  // namespace scalar
}  // namespace detail
}  // namespace voxsim

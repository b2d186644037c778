// The lattice bond model of MODEL.md 7.1-7.5, written once over a lane type. A lane is one bond:
// `Lane` is double on the scalar path (bonds.cpp) and a vector of 4 or 8 doubles in the vector
// kernels (bonds_simd.cpp), so that every lane performs the same IEEE operations in the same order
// and all widths give the same bits. The file is included once per instruction set, inside its own
// namespace, after that namespace has defined:
//   Lane, Mask (the type of a Lane comparison: bool or a vector of 64-bit masks), splat(double),
//   sel(Mask, Lane, Lane), any(Mask), all(Mask), mnot(Mask), vsqrt(Lane), vabs(Lane),
//   acos_lanes(w, v2, inv, Mask, V3 r) -> r with the acos branch of rotvec() in the lanes of the mask
//   align_turn_lanes(V3 nv, k, Mask, V4 P) -> P with align_turn() in the lanes of the mask, and
//   floor_slide_lanes(V3 v, Fd, Mask, V3 s) -> s with the kinetic friction (-(cos a) Fd, -(sin a) Fd, 0),
//   a = atan2(v.y, v.x), in the lanes of the mask (libm, one lane at a time).
// Including it in a namespace (not defining a template once) lets each copy compile for its
// instruction set.

struct V3 {
    Lane x, y, z;
};
struct V4 {
    Lane w, x, y, z;
};

inline V3 sel3(Mask m, const V3& a, const V3& b) { return {sel(m, a.x, b.x), sel(m, a.y, b.y), sel(m, a.z, b.z)}; }
inline V4 sel4(Mask m, const V4& a, const V4& b) {
    return {sel(m, a.w, b.w), sel(m, a.x, b.x), sel(m, a.y, b.y), sel(m, a.z, b.z)};
}

// Axis permutation that makes a bond along `axis` (0 x, 1 y, 2 z) point along +x (MODEL.md 7.1).
inline V3 perm_to(int axis, const V3& v) {
    if (axis == 0) return v;
    if (axis == 1) return {v.y, -v.x, v.z};
    return {v.z, v.y, -v.x};
}
inline V3 perm_from(int axis, const V3& v) {
    if (axis == 0) return v;
    if (axis == 1) return {-v.y, v.x, v.z};
    return {-v.z, v.y, v.x};
}
inline V4 perm_to(int axis, const V4& q) {
    const V3 v = perm_to(axis, V3{q.x, q.y, q.z});
    return {q.w, v.x, v.y, v.z};
}

// q* f q: the vector f expressed in the frame rotated by q (MODEL.md 6.6).
inline V3 rot_inv4(const V4& q, const V3& f) {
    const Lane tw = q.x * f.x + q.y * f.y + q.z * f.z;
    const Lane tx = q.w * f.x - q.y * f.z + q.z * f.y;
    const Lane ty = q.w * f.y + q.x * f.z - q.z * f.x;
    const Lane tz = q.w * f.z - q.x * f.y + q.y * f.x;
    return {tw * q.x + tx * q.w + ty * q.z - tz * q.y, tw * q.y - tx * q.z + ty * q.w + tz * q.x,
            tw * q.z + tx * q.y - ty * q.x + tz * q.w};
}
// Hamilton product
inline V4 qmul4(const V4& a, const V4& b) {
    return {a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z, a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
            a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x, a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w};
}

// Rotation vector of a unit quaternion, no shortest-rotation flip (MODEL.md 7.2), for the lanes in
// `need` (the others get unspecified finite or NaN values and must not be used).
inline V3 rotvec_l(const V4& q, Mask need) {
    const Lane c = 1.0 - q.w * q.w;
    const Lane w = sel(q.w < 1.0, q.w, splat(1.0));
    const V3 v2{q.x * 2.0, q.y * 2.0, q.z * 2.0};
    const Mask none = c <= 0.0;  // the identity (or rounding past it): no rotation
    const Mask small = c < kRotvecSmall;
    const Lane fs = vsqrt((2.0 - 2.0 * w) / c);
    V3 r{v2.x * fs, v2.y * fs, v2.z * fs};
    const Mask big = need & mnot(none) & mnot(small);
    if (any(big)) r = acos_lanes(w, v2, 1.0 / vsqrt(c), big, r);
    const Lane zero = splat(0.0);
    return sel3(none, V3{zero, zero, zero}, r);
}

// The rotation that turns a onto +x (MODEL.md 7.2), for the lanes in `need`: the identity for a = 0,
// its first-order form near the x axis, elsewhere align_turn().
inline V4 align_l(const V3& a, Mask need) {
    const Lane ry = a.y / a.x, rz = a.z / a.x;  // NaN for a = 0: not near
    const Mask near = (vabs(ry) < kSmallAngle) & (vabs(rz) < kSmallAngle);
    const Lane y = 0.5 * rz, z = -0.5 * ry;
    const Lane zero = splat(0.0);
    V4 P{1.0 + 0.5 * ((-y) * y - z * z), zero, y, z};
    const Mask far = need & mnot(near);
    if (any(far)) {
        const Mask null = (a.x == 0.0) & (a.y == 0.0) & (a.z == 0.0);
        const Lane il = 1.0 / vsqrt(a.x * a.x + a.y * a.y + a.z * a.z);
        const V3 nv{a.x * il, a.y * il, a.z * il};
        const Lane k = 1.0 / vsqrt(nv.z * nv.z + nv.y * nv.y);
        const Mask turn = far & mnot(null);
        if (any(turn)) P = align_turn_lanes(nv, k, turn, P);
        P = sel4(far & null, V4{splat(1.0), zero, zero, zero}, P);
    }
    return P;
}

// What bond_model() reads about the bonds of its lanes: the ends' positions, orientations and sizes
// (world frame), the axis (one per call) and the mode flag the last step left.
struct BondInputs {
    int axis;
    V3 p1, p2;
    V4 q1, q2;
    Lane s1, s2;
    Mask small;
};

// What it computes: the deformation (the damping state the next step reads, stored only where the
// mode did not change), the world-frame forces and moments on either end, and the mode.
struct BondOutputs {
    V3 del, t1, t2;
    V3 F1w, F2w, M1w, M2w;
    Mask small, changed;
};

// One step of the bonds of the lanes (MODEL.md 7.1-7.5). `src.col(c)` gives column c of the bond
// structure of arrays (BondCol) for the lanes: constants, and the state of the last step. Lanes
// where `symmetric` holds take sigma = E1 eps and F2 = -F1 (bit for bit what the general formulas
// give for them, see setup.cpp); the others balance the two ends' stresses. kAllSymmetric: the
// caller knows that every lane is symmetric (the common case), which leaves that code out.
template <bool kAllSymmetric, class Src>
inline BondOutputs bond_model(const BondInputs& in, const Src& src, Mask symmetric, double L, double dt_var,
                              double bond_damping_z, bool& diverged) {
    const int ax = in.axis;
    const V3 d = perm_to(ax, V3{in.p2.x - in.p1.x, in.p2.y - in.p1.y, in.p2.z - in.p1.z});
    const V4 q1 = perm_to(ax, in.q1);
    const V4 q2 = perm_to(ax, in.q2);
    const V3 a = rot_inv4(q1, d);
    const V4 q1c{q1.w, -q1.x, -q1.y, -q1.z};
    const V4 qr = qmul4(q1c, q2);
    const Lane R = (in.s1 + in.s2) * 0.5;
    const Lane turn = (vabs(a.z) + vabs(a.y)) / a.x;
    const Lane ext = a.x / R;

    // mode switches with hysteresis (MODEL.md 7.1): a bond whose mode changes in this step uses its
    // new mode, gets no damping and keeps its stored state
    const ModeThresholds& mt = mode_thresholds();
    const Mask enter = (qr.w > mt.enter_w) & (turn < kSmallTurn) & (ext < kSmallExt);
    const Mask leave = mnot(qr.w > mt.leave_w) | (turn > kModeHysteresis * kSmallTurn) |
                       (ext > kModeHysteresis * kSmallExt);
    const Mask changed = (in.small & leave) | (mnot(in.small) & enter);
    const Mask small = in.small ^ changed;
    const Mask large = mnot(small);

    // small-angle mode: theta1 = 0, theta2 = rotvec(qr), delta = a - (R, 0, 0), T = q1*
    const Lane zero = splat(0.0);
    V3 t1{zero, zero, zero};
    V3 t2 = rotvec_l(qr, small);
    V3 del{a.x - R, a.y, a.z};
    V4 T = q1c;
    if (any(large)) {  // large-angle mode: Pa = align(a), T = Pa q1*, delta = (|d| - R, 0, 0)
        const V4 Pa = align_l(a, large);
        const V4 TL = qmul4(Pa, q1c);
        const V3 t1L = rotvec_l(Pa, large);
        const V3 t2L = rotvec_l(qmul4(TL, q2), large);
        const Lane dlen = vsqrt(d.x * d.x + d.y * d.y + d.z * d.z);
        T = sel4(large, TL, T);
        t1 = sel3(large, t1L, t1);
        t2 = sel3(large, t2L, t2);
        del = sel3(large, V3{dlen - R, zero, zero}, del);
    }

    const double Ls = (L + L) * 0.5;
    const Lane eps = del.x / Ls;
    if (any(mnot(eps <= 100.0))) diverged = true;
    const Lane E1 = src.col(C_E1);
    Lane sigma = E1 * eps;
    const Mask mixed = mnot(symmetric);
    if (!kAllSymmetric && any(mixed)) {  // balance the stresses of the two ends (at most 3 rounds, per lane)
        const Lane E2 = src.col(C_E2);
        Lane e1 = eps, e2 = eps;
        Lane s1 = E1 * e1, s2 = E2 * e2;
        Mask go = mixed;
        for (int it = 0; it < 3; ++it) {
            go = go & (vabs(s1 - s2) > vabs(s1 + s2) * 0.0005);
            if (!any(go)) break;
            const Lane n1 = ((2.0 * s2) / (s1 + s2)) * e1;
            const Lane n2 = ((2.0 * s1) / (s1 + s2)) * e2;
            e1 = sel(go, n1, e1);
            e2 = sel(go, n2, e2);
            s1 = E1 * e1;
            s2 = E2 * e2;
        }
        sigma = sel(mixed, (s1 + s2) / 2.0, sigma);
    }
    const double A = Ls * Ls;
    const Lane b1 = src.col(C_B1), b2 = src.col(C_B2), b3 = src.col(C_B3), a2 = src.col(C_A2);
    V3 F1{(sigma * (A + A)) / 2.0, b1 * del.y - b2 * (t1.z + t2.z), b1 * del.z + b2 * (t1.y + t2.y)};
    V3 F2{-F1.x, -F1.y, -F1.z};
    V3 M1{a2 * (t1.x - t2.x), b2 * del.z + b3 * (2.0 * t1.y + t2.y), (-b2) * del.y + b3 * (2.0 * t1.z + t2.z)};
    V3 M2{a2 * (t2.x - t1.x), b2 * del.z + b3 * (t1.y + 2.0 * t2.y), (-b2) * del.y + b3 * (t1.z + 2.0 * t2.z)};

    const Mask damped = mnot(changed);
    if (dt_var != 0.0 && any(damped)) {  // damping of the deformation rates (MODEL.md 7.4)
        const double zb = 0.5 * bond_damping_z;
        const double r = 1.0 / dt_var;
        const V3 u{(del.x - src.col(S_DX)) * r, (del.y - src.col(S_DY)) * r, (del.z - src.col(S_DZ)) * r};
        const V3 w1{(t1.x - src.col(S_T1X)) * r, (t1.y - src.col(S_T1Y)) * r, (t1.z - src.col(S_T1Z)) * r};
        const V3 w2{(t2.x - src.col(S_T2X)) * r, (t2.y - src.col(S_T2Y)) * r, (t2.z - src.col(S_T2Z)) * r};
        const Lane cA1 = src.col(C_CA1A), cB1 = src.col(C_CB1A), cB2a = src.col(C_CB2A), cB2b = src.col(C_CB2B);
        const Lane cA2a = src.col(C_CA2A), cA2b = src.col(C_CA2B), cB3a = src.col(C_CB3A), cB3b = src.col(C_CB3B);
        V3 F1d{F1.x + zb * (cA1 * u.x), F1.y + zb * (cB1 * u.y - cB2a * (w1.z + w2.z)),
               F1.z + zb * (cB1 * u.z + cB2a * (w1.y + w2.y))};
        V3 F2d = F2;
        if (!kAllSymmetric && any(mixed)) {
            const Lane cA1b = src.col(C_CA1B), cB1b = src.col(C_CB1B);
            F2d = V3{F2.x + zb * (-cA1b * u.x), F2.y + zb * (-cB1b * u.y + cB2b * (w1.z + w2.z)),
                     F2.z + zb * (-cB1b * u.z - cB2b * (w1.y + w2.y))};
        }
        const double zm = 0.5 * zb;
        V3 M1d{M1.x + zm * (-cA2a * (w2.x - w1.x)), M1.y + zm * (cB2a * u.z + cB3a * (2.0 * w1.y + w2.y)),
               M1.z + zm * (-cB2a * u.y + cB3a * (2.0 * w1.z + w2.z))};
        V3 M2d{M2.x + zm * (cA2b * (w2.x - w1.x)), M2.y + zm * (cB2b * u.z + cB3b * (w1.y + 2.0 * w2.y)),
               M2.z + zm * (-cB2b * u.y + cB3b * (w1.z + 2.0 * w2.z))};
        if (any(changed)) {  // those lanes keep the undamped values
            F1d = sel3(damped, F1d, F1);
            F2d = sel3(damped, F2d, F2);
            M1d = sel3(damped, M1d, M1);
            M2d = sel3(damped, M2d, M2);
        }
        F1 = F1d;
        F2 = F2d;
        M1 = M1d;
        M2 = M2d;
    }

    BondOutputs out;
    out.del = del;
    out.t1 = t1;
    out.t2 = t2;
    out.F1w = perm_from(ax, rot_inv4(T, F1));
    out.M1w = perm_from(ax, rot_inv4(T, M1));
    out.M2w = perm_from(ax, rot_inv4(T, M2));
    out.F2w = V3{-out.F1w.x, -out.F1w.y, -out.F1w.z};
    if (!kAllSymmetric && any(mixed)) out.F2w = sel3(mixed, perm_from(ax, rot_inv4(T, F2)), out.F2w);
    out.small = small;
    out.changed = changed;
    return out;
}

// ---- voxels (MODEL.md 6.2, 6.4, 6.5): the loads that take no branch per voxel, and the motion ----

// slow damping against the voxel's velocity: the load every free voxel starts from
inline V3 slow_damping(const V3& v, Lane c_slow, double zs) {
    return {(zs * v.x) * c_slow, (zs * v.y) * c_slow, (zs * v.z) * c_slow};
}

// drag of a fluid at rest (docs/environment.md): F - ((3 pi mu s) + (0.5 rho Cd s^2 |v|)) (faces / 6) v
inline V3 add_fluid_drag(const V3& F, const V3& v, Lane size, Lane face_share, const Params& p) {
    const Lane speed = vsqrt(v.x * v.x + v.y * v.y + v.z * v.z);
    const Lane c = ((3.0 * kPiLong) * p.fluid_viscosity * size +
                    (0.5 * p.fluid_density * p.fluid_drag_coefficient) * (size * size) * speed) *
                   face_share;
    return {F.x - v.x * c, F.y - v.y * c, F.z - v.z * c};
}

// A free voxel's state after one step under force F and torque tau (semi-implicit Euler for the
// momentum and position, damped angular momentum, the quaternion update); the caller applies
// fixed degrees of freedom. `vel` is the velocity of the new momentum.
struct VoxelMotion {
    V3 P, pos, H;
    V4 q;
    V3 vel;
};
inline VoxelMotion voxel_motion_l(const V3& P0, const V3& pos0, const V3& H0, const V4& q0, const V3& F,
                                  const V3& tau, Lane m_inv, Lane i_inv, Lane k_ang, double dt) {
    VoxelMotion s;
    s.P = V3{P0.x + F.x * dt, P0.y + F.y * dt, P0.z + F.z * dt};
    const Lane sdt = dt * m_inv;
    s.pos = V3{pos0.x + s.P.x * sdt, pos0.y + s.P.y * sdt, pos0.z + s.P.z * sdt};
    const V3 H{H0.x + tau.x * dt, H0.y + tau.y * dt, H0.z + tau.z * dt};
    s.H = V3{H.x * k_ang, H.y * k_ang, H.z * k_ang};
    const V3 w{s.H.x * i_inv, s.H.y * i_inv, s.H.z * i_inv};
    const V4 spin = qmul4(V4{splat(0.0), 0.5 * w.x, 0.5 * w.y, 0.5 * w.z}, q0);
    V4 q{q0.w + spin.w * dt, q0.x + spin.x * dt, q0.y + spin.y * dt, q0.z + spin.z * dt};
    const Lane len = vsqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w);
    const Lane il = 1.0 / len;
    q = sel4(len != 0.0, V4{q.w * il, q.x * il, q.y * il, q.z * il}, q);
    const Lane one = splat(1.0), zero = splat(0.0);
    s.q = sel4(q.w >= 1.0, V4{one, zero, zero, zero}, q);
    s.vel = V3{s.P.x * m_inv, s.P.y * m_inv, s.P.z * m_inv};
    return s;
}

// ---- the scale update of MODEL.md 6.7 ----

// a voxel's expansion: (cte A) sin(phase), +-0 (nothing) for a voxel that does not actuate
inline Lane actuation(Lane cte, Lane sine, double A) {
    const Lane ca = cte * A;
    return sel(ca != 0.0, ca * sine, splat(0.0));
}
// the new size, held where it would leave [lower, upper] moving away from it
inline Lane next_scale(Lane act, Lane s_last, double L, double base, double lower, double upper) {
    const Lane s_new = (act * L + base) + 0.0 * L;
    const Mask hold = ((s_new < s_last) & (s_new < lower)) | ((s_new > s_last) & (s_new > upper));
    return sel(hold, s_last, s_new);
}

// ---- the flat floor (MODEL.md 6.3) ----

// The flat floor's force on the voxels of the lanes, added to their load F (after gravity): a contact
// spring with damping under the voxels that touch it, and friction: static where a voxel at rest is held
// (F keeps no component along the floor), kinetic where it slides (through floor_slide_lanes(), libm one
// lane at a time), and a stop where friction ends the sliding within the step (P loses its components
// along the floor, F too).
inline V3 add_flat_floor(const V3& F, const V3& pos, const V3& v, V3& P, Lane size, Lane E, Lane c_slow, Lane mus,
                         Lane mud, Lane mass, double L, double tan_slope, double col_damping_z, double dt) {
    const Lane pen = 0.5 * size - pos.z + pos.x * tan_slope;
    const Mask touch = pen > 0.0;
    if (!any(touch)) return {F.x + 0.0, F.y + 0.0, F.z + 0.0};  // the floor's force is zero
    const Lane zero = splat(0.0);
    const Lane N = ((2.0 * E) * L) * pen;
    const Lane fz = (zero + N) - (col_damping_z * c_slow) * v.z;
    const Lane Fs = vsqrt(F.x * F.x + F.y * F.y);
    const Lane Fd = mud * N;
    const Mask still = (v.x == 0.0) & (v.y == 0.0);
    const Mask slows = Fd * dt < mass * vsqrt(v.x * v.x + v.y * v.y);
    const Mask slide = touch & mnot(still) & slows;
    const Mask stop = touch & mnot(still) & mnot(slows);
    const Mask flag = (touch & still & (Fs < mus * N)) | stop;
    V3 s{zero, zero, zero};
    if (any(slide)) s = floor_slide_lanes(v, Fd, slide, s);  // (-(cos(ang) Fd), -(sin(ang) Fd)), ang of v
    const V3 Ff{sel(slide, zero + s.x, zero), sel(slide, zero + s.y, zero), sel(touch, sel(slide, fz + 0.0, fz), zero)};
    P = V3{sel(stop, zero, P.x), sel(stop, zero, P.y), P.z};
    const V3 out{F.x + Ff.x, F.y + Ff.y, F.z + Ff.z};
    return {sel(flag, zero, out.x), sel(flag, zero, out.y), out.z};
}

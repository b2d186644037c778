// Body of a vectorised bond kernel, included by bonds_simd.cpp once per instruction set with
// VW (lanes), VD (double vector type), VL (64-bit integer vector type), vsqrt() and KERNEL_NAME
// defined. It evaluates VW consecutive bonds of one axis group in the common case: symmetric bonds
// (MODEL.md 7.1-7.5), including those whose mode (small or large angle) changes in this step. Each lane performs exactly the
// operations of Simulation::bond_forces() in the same order; IEEE add, sub, mul, div and sqrt
// are correctly rounded per lane, so the results are bit-identical to the scalar path.

namespace {

struct V3 {
    VD x, y, z;
};
struct V4 {
    VD w, x, y, z;
};

inline VD splat(double v) {
    VD r;
    for (int l = 0; l < VW; ++l) r[l] = v;
    return r;
}
inline VD load(const double* p) {
    VD r;
    __builtin_memcpy(&r, p, sizeof(VD));
    return r;
}
// a typed (double-vector) unaligned store: unlike memcpy it cannot alias the engine's pointers, so
// the compiler need not reload them after every store
typedef double VDU __attribute__((vector_size(sizeof(VD)), aligned(8)));
inline void store(double* p, VD v) { *reinterpret_cast<VDU*>(p) = VDU(v); }
// bit l set where flag byte p[l] (0 or 1) is 1, l < VW: each byte is multiplied into the top byte
// at its own bit (no carries: the partial sums stay below 256)
inline int lane_bits(const unsigned char* p) {
#if VW == 8
    unsigned long long x;
    __builtin_memcpy(&x, p, 8);
    return int(((x & 0x0101010101010101ULL) * 0x0102040810204080ULL) >> 56);
#else
    unsigned int x;
    __builtin_memcpy(&x, p, 4);
    return int(((x & 0x01010101u) * 0x01020408u) >> 24);
#endif
}
inline VD vabs(VD a) { return (VD)((VL)a & splat_l(0x7fffffffffffffffLL)); }
inline VD sel(VL m, VD a, VD b) { return m ? a : b; }  // per lane: m all ones -> a, 0 -> b
// all ones in lane l where bit l of `bits` is set
inline VL lane_mask(int bits) {
#if VW == 8
    const VL iota{0, 1, 2, 3, 4, 5, 6, 7};
#else
    const VL iota{0, 1, 2, 3};
#endif
    return ((splat_l(bits) >> iota) & 1) != 0;
}
// The rare per-lane scalar paths (libm calls) read and write plain arrays instead of subscripting
// vectors with a loop index, which takes a vector's address and makes GCC keep it in memory (about
// half the kernels' stack traffic went with this change).
struct LaneArr {
    alignas(64) double v[VW];
};
inline LaneArr arr(VD a) {
    LaneArr r;
    __builtin_memcpy(r.v, &a, sizeof(VD));
    return r;
}
inline VD vec(const LaneArr& a) { return load(a.v); }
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
inline V3 rot_inv4(const V4& q, const V3& f) {
    const VD tw = q.x * f.x + q.y * f.y + q.z * f.z;
    const VD tx = q.w * f.x - q.y * f.z + q.z * f.y;
    const VD ty = q.w * f.y + q.x * f.z - q.z * f.x;
    const VD tz = q.w * f.z - q.x * f.y + q.y * f.x;
    return {tw * q.x + tx * q.w + ty * q.z - tz * q.y, tw * q.y - tx * q.z + ty * q.w + tz * q.x,
            tw * q.z + tx * q.y - ty * q.x + tz * q.w};
}
inline V4 qmul4(const V4& a, const V4& b) {
    return {a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z, a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
            a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x, a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w};
}

// the acos branch of rotvec() for the lanes in `big`
__attribute__((noinline)) void rotvec_acos_lanes(const LaneArr& w, const LaneArr& vx, const LaneArr& vy,
                                                 const LaneArr& vz, const LaneArr& inv, int big, LaneArr& rx,
                                                 LaneArr& ry, LaneArr& rz) {
    for (int l = 0; l < VW; ++l) {
        if (!(big >> l & 1)) continue;
        const double ac = std::acos(w.v[l]);
        rx.v[l] = (vx.v[l] * ac) * inv.v[l];
        ry.v[l] = (vy.v[l] * ac) * inv.v[l];
        rz.v[l] = (vz.v[l] * ac) * inv.v[l];
    }
}

// rotvec() of MODEL.md 7.2 for every lane; the acos branch calls the scalar libm per lane (only
// for the lanes in `need`)
inline V3 rotvec_v(const V4& q, int need) {
    const VD c = 1.0 - q.w * q.w;
    const VD w = sel(q.w < 1.0, q.w, splat(1.0));
    const V3 v2{q.x * 2.0, q.y * 2.0, q.z * 2.0};
    const VL none = c <= 0.0;
    const VL small = c < kRotvecSmall;
    const VD fs = vsqrt((2.0 - 2.0 * w) / c);
    V3 r{v2.x * fs, v2.y * fs, v2.z * fs};
    const int big = mask_bits(~none & ~small) & need;
    if (big != 0) {
        LaneArr rx = arr(r.x), ry = arr(r.y), rz = arr(r.z);
        rotvec_acos_lanes(arr(w), arr(v2.x), arr(v2.y), arr(v2.z), arr(1.0 / vsqrt(c)), big, rx, ry, rz);
        r = V3{vec(rx), vec(ry), vec(rz)};
    }
    const VD zero = splat(0.0);
    return {sel(none, zero, r.x), sel(none, zero, r.y), sel(none, zero, r.z)};
}

// Lanes of VW consecutive voxels: array-of-structures <-> one vector per component, by shuffles
// (moves of whole doubles, so the values are exactly those a gather or a per-lane store would give).
inline VD sh(VD a, VD b, VL m) { return __builtin_shuffle(a, b, m); }
#if VW == 8
inline V3 load_v3(const double* p) {
    const VD a0 = load(p), a1 = load(p + 8), a2 = load(p + 16);
    return {sh(sh(a0, a1, VL{0, 3, 6, 9, 12, 15, 0, 0}), a2, VL{0, 1, 2, 3, 4, 5, 10, 13}),
            sh(sh(a0, a1, VL{1, 4, 7, 10, 13, 0, 0, 0}), a2, VL{0, 1, 2, 3, 4, 8, 11, 14}),
            sh(sh(a0, a1, VL{2, 5, 8, 11, 14, 0, 0, 0}), a2, VL{0, 1, 2, 3, 4, 9, 12, 15})};
}
inline void store_v3(double* p, const V3& v) {
    store(p, sh(sh(v.x, v.y, VL{0, 8, 0, 1, 9, 0, 2, 10}), v.z, VL{0, 1, 8, 3, 4, 9, 6, 7}));
    store(p + 8, sh(sh(v.x, v.y, VL{0, 3, 11, 0, 4, 12, 0, 5}), v.z, VL{10, 1, 2, 11, 4, 5, 12, 7}));
    store(p + 16, sh(sh(v.x, v.y, VL{13, 0, 6, 14, 0, 7, 15, 0}), v.z, VL{0, 13, 2, 3, 14, 5, 6, 15}));
}
inline V4 load_v4(const double* p) {
    const VD a0 = load(p), a1 = load(p + 8), a2 = load(p + 16), a3 = load(p + 24);
    const VL lo{0, 4, 8, 12, 1, 5, 9, 13}, hi{2, 6, 10, 14, 3, 7, 11, 15};
    const VL first{0, 1, 2, 3, 8, 9, 10, 11}, second{4, 5, 6, 7, 12, 13, 14, 15};
    const VD s01 = sh(a0, a1, lo), s23 = sh(a2, a3, lo), u01 = sh(a0, a1, hi), u23 = sh(a2, a3, hi);
    return {sh(s01, s23, first), sh(s01, s23, second), sh(u01, u23, first), sh(u01, u23, second)};
}
inline void store_v4(double* p, const V4& q) {
    const VL lo{0, 4, 8, 12, 1, 5, 9, 13}, hi{2, 6, 10, 14, 3, 7, 11, 15};
    const VL first{0, 1, 2, 3, 8, 9, 10, 11}, second{4, 5, 6, 7, 12, 13, 14, 15};
    const VD s01 = sh(q.w, q.x, first), s23 = sh(q.w, q.x, second), u01 = sh(q.y, q.z, first), u23 = sh(q.y, q.z, second);
    store(p, sh(s01, u01, lo));
    store(p + 8, sh(s01, u01, hi));
    store(p + 16, sh(s23, u23, lo));
    store(p + 24, sh(s23, u23, hi));
}
#else
inline V3 load_v3(const double* p) {
    const VD a0 = load(p), a1 = load(p + 4), a2 = load(p + 8);
    return {sh(sh(a0, a1, VL{0, 3, 6, 0}), a2, VL{0, 1, 2, 5}), sh(sh(a0, a1, VL{1, 4, 7, 0}), a2, VL{0, 1, 2, 6}),
            sh(sh(a0, a1, VL{2, 5, 0, 0}), a2, VL{0, 1, 4, 7})};
}
inline void store_v3(double* p, const V3& v) {
    store(p, sh(sh(v.x, v.y, VL{0, 4, 0, 1}), v.z, VL{0, 1, 4, 3}));
    store(p + 4, sh(sh(v.x, v.y, VL{5, 0, 2, 6}), v.z, VL{0, 5, 2, 3}));
    store(p + 8, sh(sh(v.x, v.y, VL{0, 3, 7, 0}), v.z, VL{6, 1, 2, 7}));
}
// 4x4 transpose (its own inverse)
inline V4 transpose4(VD a0, VD a1, VD a2, VD a3) {
    const VD t01 = sh(a0, a1, VL{0, 4, 1, 5}), t23 = sh(a2, a3, VL{0, 4, 1, 5});
    const VD u01 = sh(a0, a1, VL{2, 6, 3, 7}), u23 = sh(a2, a3, VL{2, 6, 3, 7});
    return {sh(t01, t23, VL{0, 1, 4, 5}), sh(t01, t23, VL{2, 3, 6, 7}), sh(u01, u23, VL{0, 1, 4, 5}),
            sh(u01, u23, VL{2, 3, 6, 7})};
}
inline V4 load_v4(const double* p) { return transpose4(load(p), load(p + 4), load(p + 8), load(p + 12)); }
inline void store_v4(double* p, const V4& q) {
    const V4 t = transpose4(q.w, q.x, q.y, q.z);
    store(p, t.w);
    store(p + 4, t.x);
    store(p + 8, t.y);
    store(p + 12, t.z);
}
#endif

// Per-voxel values of VW voxels (indices ids[0..VW)): consecutive voxels, the common case inside a
// body, by plain loads and shuffles, others by gathers; both give the same values.
struct Lanes {
    const int* ids;
    size_t i0;
    bool run;  // ids[l] == ids[0] + l for every lane
};
inline Lanes lanes_of(const int* ids) { return {ids, size_t(ids[0]), idx_run(ids)}; }
inline VD get1(const Lanes& v, const double* a) { return v.run ? load(a + v.i0) : gather(a, load_idx(v.ids)); }
inline V3 get3(const Lanes& v, const double* a) {
    if (v.run) return load_v3(a + 3 * v.i0);
    const VI i = idx_mul_add(load_idx(v.ids), 3, 0);
    return {gather(a, i), gather(a + 1, i), gather(a + 2, i)};
}
inline V4 get4(const Lanes& v, const double* a) {
    if (v.run) return load_v4(a + 4 * v.i0);
    const VI i = idx_mul_add(load_idx(v.ids), 4, 0);
    return {gather(a, i), gather(a + 1, i), gather(a + 2, i), gather(a + 3, i)};
}

}  // namespace

namespace {

// align() of MODEL.md 7.2 for the lanes in `far` (not near the x axis): Pa gets the rotation; returns
// the lanes left to the scalar path (a = 0 and the antiparallel case)
__attribute__((noinline)) int align_far_lanes(const LaneArr& ax, const LaneArr& ay, const LaneArr& az,
                                              const LaneArr& nvx, const LaneArr& nvy, const LaneArr& nvz,
                                              const LaneArr& kk, int far, LaneArr& pw, LaneArr& px, LaneArr& py,
                                              LaneArr& pz) {
    int left = 0;
    for (int l = 0; l < VW; ++l) {
        if (!(far >> l & 1)) continue;
        if (ax.v[l] == 0.0 && ay.v[l] == 0.0 && az.v[l] == 0.0) {
            left |= 1 << l;  // align(0) is the identity: left to the scalar path
            continue;
        }
        const double theta = std::acos(nvx.v[l]);
        if (theta > kPiLong - 1e-7) {
            left |= 1 << l;  // the antiparallel case: left to the scalar path
            continue;
        }
        const double h = 0.5 * theta;
        const double sh = std::sin(h);
        pw.v[l] = std::cos(h);
        px.v[l] = 0.0;
        py.v[l] = (nvz.v[l] * kk.v[l]) * sh;
        pz.v[l] = ((-nvy.v[l]) * kk.v[l]) * sh;
    }
    return left;
}

}  // namespace

static_assert(sizeof(Vec3) == 3 * sizeof(double) && sizeof(Quat) == 4 * sizeof(double),
              "the gathers index Vec3/Quat arrays as plain doubles");

int KERNEL_NAME(Simulation& sim, int k0, double dt_var, bool& diverged) {
    const size_t k = size_t(k0);
    int ok = lane_bits(&sim.symmetric_[k]), small = lane_bits(&sim.small_[k]);
    if (ok == 0) return 0;
    const int ax = k0 >= sim.axis_start_[2] ? 2 : (k0 >= sim.axis_start_[1] ? 1 : 0);
    const int* v1 = &sim.bv1_[k];
    const int* v2 = &sim.bv2_[k];
    const double* pos = &sim.pos_.data()->x;    // Vec3 = 3 doubles
    const double* quat = &sim.quat_.data()->w;  // Quat = 4 doubles (w, x, y, z)
    const double* scale = sim.scale_.data();
    const Lanes e1 = lanes_of(v1), e2 = lanes_of(v2);  // the voxels at either end
    const V3 p1 = get3(e1, pos), p2 = get3(e2, pos);
    V4 q1 = get4(e1, quat), q2 = get4(e2, quat);
    const VD s1 = get1(e1, scale), s2 = get1(e2, scale);
    const V3 d = perm_to(ax, V3{p2.x - p1.x, p2.y - p1.y, p2.z - p1.z});
    {
        const V3 a1 = perm_to(ax, V3{q1.x, q1.y, q1.z});
        const V3 a2 = perm_to(ax, V3{q2.x, q2.y, q2.z});
        q1 = {q1.w, a1.x, a1.y, a1.z};
        q2 = {q2.w, a2.x, a2.y, a2.z};
    }
    const V3 a = rot_inv4(q1, d);
    const V4 q1c{q1.w, -q1.x, -q1.y, -q1.z};
    const V4 qr = qmul4(q1c, q2);
    const VD R = (s1 + s2) * 0.5;
    const VD turn = (vabs(a.z) + vabs(a.y)) / a.x;
    const VD ext = a.x / R;
    const ModeThresholds& mt = mode_thresholds();
    // mode switches with hysteresis (MODEL.md 7.1): a lane whose mode changes in this step uses its
    // new mode, gets no damping and keeps its stored state (as bond_forces() does)
    const int full = (1 << VW) - 1;
    const int leave_small = ~mask_bits((qr.w > mt.leave_w) &
                                       ~((turn > kModeHysteresis * kSmallTurn) | (ext > kModeHysteresis * kSmallExt)));
    const int back_small = mask_bits((qr.w > mt.enter_w) & (turn < kSmallTurn) & (ext < kSmallExt));
    const int changed = ((small & leave_small) | (~small & back_small)) & full;
    const int mode = (small ^ changed) & full;  // lanes in small-angle mode in this step
    const int large = ok & ~mode;

    // small-angle mode: theta1 = 0, theta2 = rotvec(qr), delta = (a.x - R, a.y, a.z), T = conj(q1)
    const VD zero = splat(0.0);
    V3 t1{zero, zero, zero};
    V3 t2 = rotvec_v(qr, ok & mode);
    V3 del{a.x - R, a.y, a.z};
    V4 T = q1c;
    if (large != 0) {
        // large-angle mode: Pa = align(a), T = Pa conj(q1), delta = (|d| - R, 0, 0)
        const VL lm = lane_mask(large);
        const VD ry = a.y / a.x, rz = a.z / a.x;
        const VL near = (vabs(ry) < kSmallAngle) & (vabs(rz) < kSmallAngle);
        const VD sy = 0.5 * rz, sz = -0.5 * ry;
        V4 Pa{1.0 + 0.5 * ((-sy) * sy - sz * sz), zero, sy, sz};
        const int far = large & ~mask_bits(near);
        if (far != 0) {
            const VD la = vsqrt(a.x * a.x + a.y * a.y + a.z * a.z);
            const VD il = 1.0 / la;
            const V3 nv{a.x * il, a.y * il, a.z * il};
            const VD kk = 1.0 / vsqrt(nv.z * nv.z + nv.y * nv.y);
            LaneArr pw = arr(Pa.w), px = arr(Pa.x), py = arr(Pa.y), pz = arr(Pa.z);
            ok &= ~align_far_lanes(arr(a.x), arr(a.y), arr(a.z), arr(nv.x), arr(nv.y), arr(nv.z), arr(kk), far, pw,
                                   px, py, pz);
            Pa = V4{vec(pw), vec(px), vec(py), vec(pz)};
            if (ok == 0) return 0;
        }
        const V4 TL = qmul4(Pa, q1c);
        const V3 t1L = rotvec_v(Pa, ok & large);
        const V3 t2L = rotvec_v(qmul4(TL, q2), ok & large);
        const VD dlen = vsqrt(d.x * d.x + d.y * d.y + d.z * d.z);
        T = V4{sel(lm, TL.w, T.w), sel(lm, TL.x, T.x), sel(lm, TL.y, T.y), sel(lm, TL.z, T.z)};
        t1 = V3{sel(lm, t1L.x, t1.x), sel(lm, t1L.y, t1.y), sel(lm, t1L.z, t1.z)};
        t2 = V3{sel(lm, t2L.x, t2.x), sel(lm, t2L.y, t2.y), sel(lm, t2L.z, t2.z)};
        del = V3{sel(lm, dlen - R, del.x), sel(lm, zero, del.y), sel(lm, zero, del.z)};
    }

    const double Ls = (sim.L_ + sim.L_) * 0.5;
    const VD eps = del.x / Ls;
    if ((~mask_bits(eps <= 100.0) & ok) != 0) diverged = true;
    const VD sigma = load(sim.col(C_E1) + k) * eps;
    const double A = Ls * Ls;
    const VD b1 = load(sim.col(C_B1) + k), b2 = load(sim.col(C_B2) + k), b3 = load(sim.col(C_B3) + k);
    const VD a2 = load(sim.col(C_A2) + k);
    V3 F1{(sigma * (A + A)) / 2.0, b1 * del.y - b2 * (t1.z + t2.z), b1 * del.z + b2 * (t1.y + t2.y)};
    V3 M1{a2 * (t1.x - t2.x), b2 * del.z + b3 * (2.0 * t1.y + t2.y), (-b2) * del.y + b3 * (2.0 * t1.z + t2.z)};
    V3 M2{a2 * (t2.x - t1.x), b2 * del.z + b3 * (t1.y + 2.0 * t2.y), (-b2) * del.y + b3 * (t1.z + 2.0 * t2.z)};
    if (dt_var != 0.0 && (ok & ~changed) != 0) {
        const V3 F1u = F1, M1u = M1, M2u = M2;  // undamped: kept by the lanes whose mode changed
        const double zb = 0.5 * sim.p_->bond_damping_z;
        const double r = 1.0 / dt_var;
        const V3 dp{load(sim.col(S_DX) + k), load(sim.col(S_DY) + k), load(sim.col(S_DZ) + k)};
        const V3 t1p{load(sim.col(S_T1X) + k), load(sim.col(S_T1Y) + k), load(sim.col(S_T1Z) + k)};
        const V3 t2p{load(sim.col(S_T2X) + k), load(sim.col(S_T2Y) + k), load(sim.col(S_T2Z) + k)};
        const V3 u{(del.x - dp.x) * r, (del.y - dp.y) * r, (del.z - dp.z) * r};
        const V3 w1{(t1.x - t1p.x) * r, (t1.y - t1p.y) * r, (t1.z - t1p.z) * r};
        const V3 w2{(t2.x - t2p.x) * r, (t2.y - t2p.y) * r, (t2.z - t2p.z) * r};
        const VD cA1 = load(sim.col(C_CA1A) + k), cB1 = load(sim.col(C_CB1A) + k);
        const VD cB2a = load(sim.col(C_CB2A) + k), cB2b = load(sim.col(C_CB2B) + k);
        const VD cA2a = load(sim.col(C_CA2A) + k), cA2b = load(sim.col(C_CA2B) + k);
        const VD cB3a = load(sim.col(C_CB3A) + k), cB3b = load(sim.col(C_CB3B) + k);
        F1 = V3{F1.x + zb * (cA1 * u.x), F1.y + zb * (cB1 * u.y - cB2a * (w1.z + w2.z)),
                F1.z + zb * (cB1 * u.z + cB2a * (w1.y + w2.y))};
        const double zm = 0.5 * zb;
        M1 = V3{M1.x + zm * (-cA2a * (w2.x - w1.x)), M1.y + zm * (cB2a * u.z + cB3a * (2.0 * w1.y + w2.y)),
                M1.z + zm * (-cB2a * u.y + cB3a * (2.0 * w1.z + w2.z))};
        M2 = V3{M2.x + zm * (cA2b * (w2.x - w1.x)), M2.y + zm * (cB2b * u.z + cB3b * (w1.y + 2.0 * w2.y)),
                M2.z + zm * (-cB2b * u.y + cB3b * (w1.z + 2.0 * w2.z))};
        if (changed & ok) {
            const VL cm = lane_mask(changed);
            F1 = V3{sel(cm, F1u.x, F1.x), sel(cm, F1u.y, F1.y), sel(cm, F1u.z, F1.z)};
            M1 = V3{sel(cm, M1u.x, M1.x), sel(cm, M1u.y, M1.y), sel(cm, M1u.z, M1.z)};
            M2 = V3{sel(cm, M2u.x, M2.x), sel(cm, M2u.y, M2.y), sel(cm, M2u.z, M2.z)};
        }
    }
    const V3 F1w = perm_from(ax, rot_inv4(T, F1));
    const V3 M1w = perm_from(ax, rot_inv4(T, M1));
    const V3 M2w = perm_from(ax, rot_inv4(T, M2));
    // state and outputs: columns S_DX .. O_M2Z, in that order
    double* const out = sim.bcol_.data() + size_t(S_DX) * size_t(sim.nbp_) + k;
    const size_t np = size_t(sim.nbp_);
    if (ok == full && changed == 0) {
        double* o = out;
        store(o, del.x); store(o += np, del.y); store(o += np, del.z);
        store(o += np, t1.x); store(o += np, t1.y); store(o += np, t1.z);
        store(o += np, t2.x); store(o += np, t2.y); store(o += np, t2.z);
        store(o += np, F1w.x); store(o += np, F1w.y); store(o += np, F1w.z);
        store(o += np, -F1w.x); store(o += np, -F1w.y); store(o += np, -F1w.z);
        store(o += np, M1w.x); store(o += np, M1w.y); store(o += np, M1w.z);
        store(o += np, M2w.x); store(o += np, M2w.y); store(o += np, M2w.z);
    } else {
        const int keep = ok & ~changed;  // the state is stored only where the mode did not change
        double* o = out;
        store_mask(o, del.x, keep); store_mask(o += np, del.y, keep); store_mask(o += np, del.z, keep);
        store_mask(o += np, t1.x, keep); store_mask(o += np, t1.y, keep); store_mask(o += np, t1.z, keep);
        store_mask(o += np, t2.x, keep); store_mask(o += np, t2.y, keep); store_mask(o += np, t2.z, keep);
        store_mask(o += np, F1w.x, ok); store_mask(o += np, F1w.y, ok); store_mask(o += np, F1w.z, ok);
        store_mask(o += np, -F1w.x, ok); store_mask(o += np, -F1w.y, ok); store_mask(o += np, -F1w.z, ok);
        store_mask(o += np, M1w.x, ok); store_mask(o += np, M1w.y, ok); store_mask(o += np, M1w.z, ok);
        store_mask(o += np, M2w.x, ok); store_mask(o += np, M2w.y, ok); store_mask(o += np, M2w.z, ok);
        for (int l = 0; l < VW; ++l)
            if (ok & changed & (1 << l)) sim.small_[k + size_t(l)] = (mode >> l) & 1;
    }
    return ok;
}

namespace {

// contact forces of the lanes in `touching`, added per lane in contact-list order
__attribute__((noinline)) void add_contact_lanes(const Simulation& sim, const int* ids, int touching, LaneArr& fx,
                                                 LaneArr& fy, LaneArr& fz) {
    for (int l = 0; l < VW; ++l) {
        if (!(touching >> l & 1)) continue;
        const size_t i = size_t(ids[l]);
        for (int c = sim.contact_start_[i]; c < sim.contact_start_[i + 1]; ++c) {
            const int e = sim.contact_list_[size_t(c)];
            const Vec3& f2 = sim.pair_f2_[size_t(e >> 1)];
            const Vec3 f = (e & 1) ? f2 : -f2;
            fx.v[l] = fx.v[l] + f.x;
            fy.v[l] = fy.v[l] + f.y;
            fz.v[l] = fz.v[l] + f.z;
        }
    }
}

// new state of the lanes in `ok` (voxels not consecutive): P, position, angular momentum, orientation,
// velocity
struct VoxelLanes {
    LaneArr px, py, pz, x, y, z, hx, hy, hz, qw, qx, qy, qz, vx, vy, vz;
};
__attribute__((noinline)) void store_voxel_lanes(Simulation& sim, const int* ids, int ok, const VoxelLanes& s) {
    for (int l = 0; l < VW; ++l) {
        if (!(ok >> l & 1)) continue;
        const size_t i = size_t(ids[l]);
        sim.mom_[i] = {s.px.v[l], s.py.v[l], s.pz.v[l]};
        sim.pos_[i] = {s.x.v[l], s.y.v[l], s.z.v[l]};
        sim.amom_[i] = {s.hx.v[l], s.hy.v[l], s.hz.v[l]};
        sim.quat_[i] = {s.qw.v[l], s.qx.v[l], s.qy.v[l], s.qz.v[l]};
        sim.vel_[i] = {s.vx.v[l], s.vy.v[l], s.vz.v[l]};
    }
}

}  // namespace

// Loads and motion of VW free voxels (MODEL.md 6.2, 6.4, 6.5) for the common case: no fixed DOF
// and no floor. Lane-wise the same operations as voxel_loads() followed by the motion update of
// update_voxels(), in the same order; a lane's contact forces are added per lane, in list order.
int VOXEL_KERNEL_NAME(Simulation& sim, size_t f) {
    const int* ids = &sim.free_[f];
    int ok = 0;
    for (int l = 0; l < VW; ++l)
        if (sim.dof_[size_t(ids[l])] == 0) ok |= 1 << l;
    if (ok == 0) return 0;
    const double dt = sim.dt_;
    const Lanes vox = lanes_of(ids);
    // VW consecutive voxels, all free: contiguous stores instead of per-lane stores
    const bool contig = ok == (1 << VW) - 1 && vox.run;
    const size_t i0 = vox.i0;
    const double* vel = &sim.vel_.data()->x;
    const V3 v = get3(vox, vel);
    const VD cs = get1(vox, sim.c_slow_.data());
    const double zs = -sim.p_->slow_damping_z;
    V3 F{(zs * v.x) * cs, (zs * v.y) * cs, (zs * v.z) * cs};
    V3 tau{splat(0.0), splat(0.0), splat(0.0)};
    // a missing bond reads the dummy bond (F = -0.0, M = +0.0): x + (-0.0) == x and x - (+0.0) == x
    // for every double x, so the sums equal the scalar path's, which skips the slot
    const int* fs = &sim.fslot_[f];
    const size_t nfp = sim.nfp_;
    // slots in order +x -x +y -y +z -z: even slots hold the voxel's bonds as voxel 1 (F1, M1), odd
    // slots as voxel 2 (F2, M2)
    const double* const f1x = sim.col(O_F1X);
    const double* const f2x = sim.col(O_F2X);
    const double* const m1x = sim.col(O_M1X);
    const double* const m2x = sim.col(O_M2X);
    const size_t np = size_t(sim.nbp_);
    // one slot's bond outputs (columns fc, mc): consecutive bonds (the common case inside a body) by
    // plain loads, others by gathers
    auto add_slot = [&](const int* b, const double* fc, const double* mc) {
        if (idx_run(b)) {
            const size_t b0 = size_t(b[0]);
            F = V3{F.x + load(fc + b0), F.y + load(fc + np + b0), F.z + load(fc + 2 * np + b0)};
            tau = V3{tau.x - load(mc + b0), tau.y - load(mc + np + b0), tau.z - load(mc + 2 * np + b0)};
            return;
        }
        const VI bi = load_idx(b);
        F = V3{F.x + gather(fc, bi), F.y + gather(fc + np, bi), F.z + gather(fc + 2 * np, bi)};
        tau = V3{tau.x - gather(mc, bi), tau.y - gather(mc + np, bi), tau.z - gather(mc + 2 * np, bi)};
    };
    for (int a = 0; a < 3; ++a) {
        add_slot(fs + size_t(2 * a) * nfp, f1x, m1x);
        add_slot(fs + size_t(2 * a + 1) * nfp, f2x, m2x);
    }
    if (!sim.pairs_.empty()) {
        int touching = 0;
        for (int l = 0; l < VW; ++l)
            if (sim.contact_start_[size_t(ids[l])] != sim.contact_start_[size_t(ids[l]) + 1]) touching |= 1 << l;
        if (touching != 0) {
            LaneArr fx = arr(F.x), fy = arr(F.y), fz = arr(F.z);
            add_contact_lanes(sim, ids, touching, fx, fy, fz);
            F = V3{vec(fx), vec(fy), vec(fz)};
        }
    }
    if (sim.p_->gravity_enabled) F.z = F.z + get1(vox, sim.mass_.data()) * sim.p_->gravity_acc;

    double* momp = &sim.mom_.data()->x;
    double* posp = &sim.pos_.data()->x;
    double* amomp = &sim.amom_.data()->x;
    double* quatp = &sim.quat_.data()->w;
    V3 P = get3(vox, momp);
    P = V3{P.x + F.x * dt, P.y + F.y * dt, P.z + F.z * dt};
    const VD minv = get1(vox, sim.m_inv_.data());
    const VD sdt = dt * minv;
    const V3 p0 = get3(vox, posp);
    const V3 pos{p0.x + P.x * sdt, p0.y + P.y * sdt, p0.z + P.z * sdt};
    V3 Hm = get3(vox, amomp);
    Hm = V3{Hm.x + tau.x * dt, Hm.y + tau.y * dt, Hm.z + tau.z * dt};
    const VD ka = get1(vox, sim.k_ang_.data());
    Hm = V3{Hm.x * ka, Hm.y * ka, Hm.z * ka};
    const VD ii = get1(vox, sim.i_inv_.data());
    const V3 w{Hm.x * ii, Hm.y * ii, Hm.z * ii};
    V4 q = get4(vox, quatp);
    const V4 spin = qmul4(V4{splat(0.0), 0.5 * w.x, 0.5 * w.y, 0.5 * w.z}, q);
    q = V4{q.w + spin.w * dt, q.x + spin.x * dt, q.y + spin.y * dt, q.z + spin.z * dt};
    const VD len = vsqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w);
    const VL nz = len != 0.0;
    const VD il = 1.0 / len;
    q = V4{sel(nz, q.w * il, q.w), sel(nz, q.x * il, q.x), sel(nz, q.y * il, q.y), sel(nz, q.z * il, q.z)};
    const VL ident = q.w >= 1.0;
    const VD one = splat(1.0), zero = splat(0.0);
    q = V4{sel(ident, one, q.w), sel(ident, zero, q.x), sel(ident, zero, q.y), sel(ident, zero, q.z)};
    // the velocity of the new momentum (MODEL.md 6.4) and the largest squared speed of the lanes
    const V3 v_new{P.x * minv, P.y * minv, P.z * minv};
    const LaneArr v2 = arr(v_new.x * v_new.x + v_new.y * v_new.y + v_new.z * v_new.z);
    for (int l = 0; l < VW; ++l)
        if ((ok >> l & 1) && v2.v[l] > sim.v2max_) sim.v2max_ = v2.v[l];
    if (contig) {
        store_v3(momp + 3 * i0, P);
        store_v3(posp + 3 * i0, pos);
        store_v3(amomp + 3 * i0, Hm);
        store_v4(quatp + 4 * i0, q);
        store_v3(&sim.vel_.data()->x + 3 * i0, v_new);
        return ok;
    }
    store_voxel_lanes(sim, ids, ok, {arr(P.x), arr(P.y), arr(P.z), arr(pos.x), arr(pos.y), arr(pos.z), arr(Hm.x),
                                     arr(Hm.y), arr(Hm.z), arr(q.w), arr(q.x), arr(q.y), arr(q.z), arr(v_new.x),
                                     arr(v_new.y), arr(v_new.z)});
    return ok;
}

// The scale update of MODEL.md 6.7 for the voxels [0, returned count), VW at a time (the caller does
// the rest): per lane the operations of update_voxels(), in the same order. With no actuating voxel
// (usin_ empty) no sine is read.
size_t SCALE_KERNEL_NAME(Simulation& sim, bool cte_on, bool act_on, double base, double lower, double upper) {
    const double L = sim.L_;
    const double A32 = sim.A32_;
    const bool sines = act_on && !sim.usin_.empty();
    const size_t n = size_t(sim.n_);
    size_t i = 0;
    for (; i + VW <= n; i += VW) {
        const VD cte = cte_on ? load(sim.cte_.data() + i) : splat(0.0);
        const VD ca = cte * A32;
        VD act = splat(0.0);
        if (sines) {
            const VD u = gather(sim.usin_.data(), load_idx(sim.uidx_.data() + i));
            act = sel(ca != 0.0, ca * u, act);
        }
        const VD s_new = (act * L + base) + 0.0 * L;
        const VD s_last = load(sim.scale_.data() + i);
        const VL hold = ((s_new < s_last) & (s_new < lower)) | ((s_new > s_last) & (s_new > upper));
        store(sim.scale_.data() + i, sel(hold, s_last, s_new));
    }
    return i;
}

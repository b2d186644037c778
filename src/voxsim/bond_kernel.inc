// Body of the vectorised kernels bond_kernel(), voxel_kernel() and scale_kernel(), included by bonds_simd.cpp
// once per instruction set, inside its namespace, with VW (lanes), VD (double vector type), VL (64-bit integer
// vector type), vsqrt(), gather(), load_flags() and the other helpers defined. The bond kernel evaluates the
// bonds of one axis group, VW consecutive bonds at a time, through the lane model (lane_model.inc, one bond
// per lane); the voxel and scale kernels follow voxel_loads(), voxel_motion() and the scale update of
// update_voxels() lane by lane. IEEE add, sub, mul, div and sqrt are correctly rounded per lane, so every
// width gives the bits of the scalar path.

namespace {

using Lane = VD;
using Mask = VL;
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
inline bool any(VL m) { return mask_bits(m) != 0; }
inline VL mnot(VL m) { return ~m; }
// all ones in lane l where flag byte p[l] (0 or 1) is 1, l < VW
inline VL flag_mask(const unsigned char* p) { return load_flags(p) != 0; }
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

struct V3;
struct V4;
V3 acos_lanes(VD w, const V3& v2, VD inv, VL need, const V3& r);
V4 align_turn_lanes(const V3& nv, VD k, VL need, const V4& P);
V3 floor_slide_lanes(const V3& v, VD Fd, VL need, const V3& s);

#include "lane_model.inc"

// the acos branch of rotvec() for the lanes in `need`, one lane at a time through libm (plain arrays:
// subscripting a vector with a loop index would keep it in memory)
__attribute__((noinline)) V3 acos_lanes(VD w, const V3& v2, VD inv, VL need, const V3& r) {
    const LaneArr wl = arr(w), x = arr(v2.x), y = arr(v2.y), z = arr(v2.z), il = arr(inv);
    LaneArr rx = arr(r.x), ry = arr(r.y), rz = arr(r.z);
    const int bits = mask_bits(need);
    for (int l = 0; l < VW; ++l) {
        if (!(bits >> l & 1)) continue;
        const double ac = std::acos(wl.v[l]);
        rx.v[l] = (x.v[l] * ac) * il.v[l];
        ry.v[l] = (y.v[l] * ac) * il.v[l];
        rz.v[l] = (z.v[l] * ac) * il.v[l];
    }
    return {vec(rx), vec(ry), vec(rz)};
}

// align_turn() for the lanes in `need`, one lane at a time
__attribute__((noinline)) V4 align_turn_lanes(const V3& nv, VD k, VL need, const V4& P) {
    const LaneArr x = arr(nv.x), y = arr(nv.y), z = arr(nv.z), kl = arr(k);
    LaneArr pw = arr(P.w), px = arr(P.x), py = arr(P.y), pz = arr(P.z);
    const int bits = mask_bits(need);
    for (int l = 0; l < VW; ++l) {
        if (!(bits >> l & 1)) continue;
        const Quat q = align_turn(x.v[l], y.v[l], z.v[l], kl.v[l]);
        pw.v[l] = q.w;
        px.v[l] = q.x;
        py.v[l] = q.y;
        pz.v[l] = q.z;
    }
    return {vec(pw), vec(px), vec(py), vec(pz)};
}

// the kinetic friction of the flat floor for the lanes in `need`, one lane at a time
__attribute__((noinline)) V3 floor_slide_lanes(const V3& v, VD Fd, VL need, const V3& s) {
    const LaneArr vx = arr(v.x), vy = arr(v.y), fd = arr(Fd);
    LaneArr sx = arr(s.x), sy = arr(s.y), sz = arr(s.z);
    const int bits = mask_bits(need);
    for (int l = 0; l < VW; ++l) {
        if (!(bits >> l & 1)) continue;
        const double ang = std::atan2(vy.v[l], vx.v[l]);
        sx.v[l] = -(std::cos(ang) * fd.v[l]);
        sy.v[l] = -(std::sin(ang) * fd.v[l]);
        sz.v[l] = 0.0;
    }
    return {vec(sx), vec(sy), vec(sz)};
}

// Per-voxel values of VW voxels (indices ids[0..VW)): consecutive voxels, the common case inside a
// body, by plain loads, others by gathers; both give the same values. Vectors and quaternions are
// stored by component (Vec3Columns, QuatColumns): component c of voxel i is a[c * n + i].
struct Lanes {
    const int* ids;
    size_t i0;
    bool run;  // ids[l] == ids[0] + l for every lane
};
inline Lanes lanes_of(const int* ids) { return {ids, size_t(ids[0]), idx_run(ids)}; }
inline VD get1(const Lanes& v, const double* a) { return v.run ? load(a + v.i0) : gather(a, load_idx(v.ids)); }
inline V3 get3(const Lanes& v, const double* a, size_t n) {
    if (v.run) return {load(a + v.i0), load(a + n + v.i0), load(a + 2 * n + v.i0)};
    const VI i = load_idx(v.ids);
    return {gather(a, i), gather(a + n, i), gather(a + 2 * n, i)};
}
inline V4 get4(const Lanes& v, const double* a, size_t n) {
    if (v.run) return {load(a + v.i0), load(a + n + v.i0), load(a + 2 * n + v.i0), load(a + 3 * n + v.i0)};
    const VI i = load_idx(v.ids);
    return {gather(a, i), gather(a + n, i), gather(a + 2 * n, i), gather(a + 3 * n, i)};
}
// the components of VW consecutive voxels from i0 on
inline void put3(double* a, size_t n, size_t i0, const V3& v) {
    store(a + i0, v.x);
    store(a + n + i0, v.y);
    store(a + 2 * n + i0, v.z);
}
inline void put4(double* a, size_t n, size_t i0, const V4& q) {
    store(a + i0, q.w);
    store(a + n + i0, q.x);
    store(a + 2 * n + i0, q.y);
    store(a + 3 * n + i0, q.z);
}

}  // namespace

namespace {
// the columns of VW consecutive bonds
struct BondLanes {
    const BondView& v;
    size_t k;
    VD col(int c) const { return load(v.col(c) + k); }
};

// VW consecutive bonds [k, k + VW) of axis group ax
__attribute__((always_inline)) inline void bond_group(const BondView& v, int ax, size_t k, double dt_var,
                                                      bool& diverged) {
    const Lanes e1 = lanes_of(v.v1 + k), e2 = lanes_of(v.v2 + k);  // the voxels at either end
    const size_t nv = v.nv;
    const BondInputs in{ax,
                        get3(e1, v.pos, nv),
                        get3(e2, v.pos, nv),
                        get4(e1, v.quat, nv),
                        get4(e2, v.quat, nv),
                        get1(e1, v.scale),
                        get1(e2, v.scale),
                        flag_mask(v.small + k)};
    const BondLanes src{v, k};
    const BondOutputs o =
        lane_bits(v.symmetric + k) == (1 << VW) - 1
            ? bond_model<true>(in, src, flag_mask(v.symmetric + k), v.L, dt_var, v.bond_damping_z, diverged)
            : bond_model<false>(in, src, flag_mask(v.symmetric + k), v.L, dt_var, v.bond_damping_z, diverged);
    // state and outputs: columns S_DX .. O_M2Z, in that order; the state only where the mode held
    double* o_ = v.col(S_DX) + k;
    const size_t np = v.stride;
    const int changed = mask_bits(o.changed);
    if (changed == 0) {
        store(o_, o.del.x); store(o_ += np, o.del.y); store(o_ += np, o.del.z);
        store(o_ += np, o.t1.x); store(o_ += np, o.t1.y); store(o_ += np, o.t1.z);
        store(o_ += np, o.t2.x); store(o_ += np, o.t2.y); store(o_ += np, o.t2.z);
    } else {
        const int keep = ~changed & ((1 << VW) - 1);
        store_mask(o_, o.del.x, keep); store_mask(o_ += np, o.del.y, keep); store_mask(o_ += np, o.del.z, keep);
        store_mask(o_ += np, o.t1.x, keep); store_mask(o_ += np, o.t1.y, keep); store_mask(o_ += np, o.t1.z, keep);
        store_mask(o_ += np, o.t2.x, keep); store_mask(o_ += np, o.t2.y, keep); store_mask(o_ += np, o.t2.z, keep);
        const int small = mask_bits(o.small);
        for (int l = 0; l < VW; ++l)
            if (changed >> l & 1) v.small[k + size_t(l)] = (small >> l) & 1;
    }
    store(o_ += np, o.F1w.x); store(o_ += np, o.F1w.y); store(o_ += np, o.F1w.z);
    store(o_ += np, o.F2w.x); store(o_ += np, o.F2w.y); store(o_ += np, o.F2w.z);
    store(o_ += np, o.M1w.x); store(o_ += np, o.M1w.y); store(o_ += np, o.M1w.z);
    store(o_ += np, o.M2w.x); store(o_ += np, o.M2w.y); store(o_ += np, o.M2w.z);
}
}  // namespace

// The bonds of axis group `axis`, VW at a time (one loop here rather than a call per group: the
// group's set-up is paid once); returns the first bond not done (the scalar path does the rest).
int bond_kernel(const BondView& v, int axis, double dt_var, bool& diverged) {
    const int end = v.axis_start[axis + 1];
    int k = v.axis_start[axis];
    for (; k + VW <= end; k += VW) bond_group(v, axis, size_t(k), dt_var, diverged);
    return k;
}

namespace {

// contact forces of the lanes in `touching`, added per lane in contact-list order
__attribute__((noinline)) void add_contact_lanes(const VoxelView& v, const int* ids, int touching, LaneArr& fx,
                                                 LaneArr& fy, LaneArr& fz) {
    for (int l = 0; l < VW; ++l) {
        if (!(touching >> l & 1)) continue;
        const size_t i = size_t(ids[l]);
        for (int c = v.contact_start[i]; c < v.contact_start[i + 1]; ++c) {
            const int e = v.contact_list[size_t(c)];
            const Vec3& f2 = v.pair_f2[size_t(e >> 1)];
            const Vec3 f = (e & 1) ? f2 : -f2;
            fx.v[l] = fx.v[l] + f.x;
            fy.v[l] = fy.v[l] + f.y;
            fz.v[l] = fz.v[l] + f.z;
        }
    }
}

// the new state of the lanes in `ok` (voxels not consecutive), one lane at a time
struct VoxelLanes {
    LaneArr px, py, pz, x, y, z, hx, hy, hz, qw, qx, qy, qz, vx, vy, vz;
};
__attribute__((noinline)) void store_voxel_lanes(const VoxelView& v, const int* ids, int ok, const VoxelLanes& s) {
    for (int l = 0; l < VW; ++l) {
        if (!(ok >> l & 1)) continue;
        const size_t i = size_t(ids[l]), n = v.nv;
        v.mom[i] = s.px.v[l], v.mom[n + i] = s.py.v[l], v.mom[2 * n + i] = s.pz.v[l];
        v.pos[i] = s.x.v[l], v.pos[n + i] = s.y.v[l], v.pos[2 * n + i] = s.z.v[l];
        v.amom[i] = s.hx.v[l], v.amom[n + i] = s.hy.v[l], v.amom[2 * n + i] = s.hz.v[l];
        v.quat[i] = s.qw.v[l], v.quat[n + i] = s.qx.v[l], v.quat[2 * n + i] = s.qy.v[l], v.quat[3 * n + i] = s.qz.v[l];
        v.vel[i] = s.vx.v[l], v.vel[n + i] = s.vy.v[l], v.vel[2 * n + i] = s.vz.v[l];
    }
}

}  // namespace

// Loads and motion of VW free voxels (MODEL.md 6.2, 6.3, 6.4, 6.5) for the common case: no fixed DOF
// and no inclined floor. The loads are summed in voxel_loads()'s order (a lane's contact forces per lane, in
// list order) and the motion is the lane model's (voxel_motion_l), as on the scalar path.
int voxel_kernel(const VoxelView& v, size_t f) {
    const int* ids = v.free + f;
    const int ok = lane_bits(v.plain + f);
    if (ok == 0) return 0;
    const Lanes vox = lanes_of(ids);
    const size_t nv = v.nv;
    const V3 vel = get3(vox, v.vel, nv);
    V3 F = slow_damping(vel, get1(vox, v.c_slow), -v.p->slow_damping_z);
    V3 tau{splat(0.0), splat(0.0), splat(0.0)};
    // a missing bond reads the dummy bond (F = -0.0, M = +0.0): x + (-0.0) == x and x - (+0.0) == x
    // for every double x, so the sums equal the scalar path's, which skips the slot
    const int* fs = v.fslot + f;
    const size_t np = v.stride;
    // slots in order +x -x +y -y +z -z: even slots hold the voxel's bonds as voxel 1 (F1, M1), odd
    // slots as voxel 2 (F2, M2); consecutive bonds (the common case inside a body) by plain loads,
    // others by gathers
    auto add_slot = [&](int k, const double* fc, const double* mc) {
        const int* b = fs + size_t(k) * v.nfp;
        if (v.fslot_run[size_t(k) * v.nfp + f]) {
            const size_t b0 = size_t(b[0]);
            F = V3{F.x + load(fc + b0), F.y + load(fc + np + b0), F.z + load(fc + 2 * np + b0)};
            tau = V3{tau.x - load(mc + b0), tau.y - load(mc + np + b0), tau.z - load(mc + 2 * np + b0)};
            return;
        }
        const VI bi = load_idx(b);
        F = V3{F.x + gather(fc, bi), F.y + gather(fc + np, bi), F.z + gather(fc + 2 * np, bi)};
        tau = V3{tau.x - gather(mc, bi), tau.y - gather(mc + np, bi), tau.z - gather(mc + 2 * np, bi)};
    };
    const double* const f1 = v.bcol + O_F1X * np;
    const double* const f2 = v.bcol + O_F2X * np;
    const double* const m1 = v.bcol + O_M1X * np;
    const double* const m2 = v.bcol + O_M2X * np;
    for (int a = 0; a < 3; ++a) {
        add_slot(2 * a, f1, m1);
        add_slot(2 * a + 1, f2, m2);
    }
    if (v.contacts) {  // the lanes whose voxel touches another (kContactSome), or only gets + 0.0 (kContactZero)
        VL mode;
        if (vox.run) {
            mode = load_flags(v.contact_mode + vox.i0);
        } else {
            unsigned char b[VW];
            for (int l = 0; l < VW; ++l) b[l] = v.contact_mode[size_t(ids[l])];
            mode = load_flags(b);
        }
        const int touching = mask_bits(mode == splat_l(kContactSome));
        if (touching != 0) {
            LaneArr fx = arr(F.x), fy = arr(F.y), fz = arr(F.z);
            add_contact_lanes(v, ids, touching, fx, fy, fz);
            F = V3{vec(fx), vec(fy), vec(fz)};
        }
        const VL zero = mode == splat_l(kContactZero);
        if (any(zero)) {
            const VD z = splat(0.0);
            F = V3{sel(zero, F.x + z, F.x), sel(zero, F.y + z, F.y), sel(zero, F.z + z, F.z)};
        }
    }
    if (v.fluid) F = add_fluid_drag(F, vel, get1(vox, v.scale), get1(vox, v.face_share), *v.p);
    if (v.p->gravity_enabled) F.z = F.z + get1(vox, v.mass) * v.p->gravity_acc;
    const V3 pos = get3(vox, v.pos, nv);
    V3 P = get3(vox, v.mom, nv);
    if (v.flat_floor)
        F = add_flat_floor(F, pos, vel, P, get1(vox, v.scale), get1(vox, v.E), get1(vox, v.c_slow), get1(vox, v.mus),
                           get1(vox, v.mud), get1(vox, v.mass), v.L, v.tan_slope, v.p->col_damping_z, v.dt);

    const VoxelMotion m = voxel_motion_l(P, pos, get3(vox, v.amom, nv), get4(vox, v.quat, nv), F, tau,
                                         get1(vox, v.m_inv), get1(vox, v.i_inv), get1(vox, v.k_ang), v.dt);
    // each lane's largest squared speed so far (update_voxels() takes the largest of the lanes: a maximum
    // of non-negative numbers does not depend on the order, and a NaN is never taken)
    const VD v2 = m.vel.x * m.vel.x + m.vel.y * m.vel.y + m.vel.z * m.vel.z;
    const VD top = load(v.v2max_lanes);
    store(v.v2max_lanes, sel(flag_mask(v.plain + f) & (v2 > top), v2, top));
    if (ok == (1 << VW) - 1 && vox.run) {  // VW consecutive voxels, all free: contiguous stores
        const size_t i0 = vox.i0;
        put3(v.mom, nv, i0, m.P);
        put3(v.pos, nv, i0, m.pos);
        put3(v.amom, nv, i0, m.H);
        put4(v.quat, nv, i0, m.q);
        put3(v.vel, nv, i0, m.vel);
        return ok;
    }
    store_voxel_lanes(v, ids, ok, {arr(m.P.x), arr(m.P.y), arr(m.P.z), arr(m.pos.x), arr(m.pos.y), arr(m.pos.z),
                                   arr(m.H.x), arr(m.H.y), arr(m.H.z), arr(m.q.w), arr(m.q.x), arr(m.q.y),
                                   arr(m.q.z), arr(m.vel.x), arr(m.vel.y), arr(m.vel.z)});
    return ok;
}

// The scale update of MODEL.md 6.7 for the voxels [0, returned count), VW at a time, by the lane
// model (the caller does the rest). With no actuating voxel no sine is read.
size_t scale_kernel(const ScaleView& v, bool cte_on, double base, double lower, double upper) {
    // locals: the stores to the scales could otherwise alias the view's fields
    double* const scale = v.scale;
    const double *const cte = v.cte, *const usin = v.usin;
    const int* const uidx = v.uidx;
    const double L = v.L, A = v.A;
    const bool sines = v.sines;
    const size_t n = v.n;
    size_t i = 0;
    for (; i + VW <= n; i += VW) {
        const VD c = cte_on ? load(cte + i) : splat(0.0);
        const VD act = sines ? actuation(c, gather(usin, load_idx(uidx + i)), A) : splat(0.0);
        store(scale + i, next_scale(act, load(scale + i), L, base, lower, upper));
    }
    return i;
}

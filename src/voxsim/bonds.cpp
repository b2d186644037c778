// Lattice bond forces and moments (MODEL.md section 7), general scalar path, and the dispatch
// between it and the vectorised kernels of bonds_simd.cpp.
#include "model.hpp"

namespace voxsim {
namespace detail {

void Simulation::bond_forces(int bi, double dt_var, bool& diverged) {
    const BondRef& br = bonds_[size_t(bi)];
    const Bond& b = btempl_[size_t(br.t)];
    const size_t k = size_t(bi);
    bool small = small_[k] != 0;
    const int ax = br.axis;
    const Vec3 d = to_bond(ax, pos_[br.v2] - pos_[br.v1]);
    const Quat q1 = to_bond(ax, quat_[br.v1]);
    const Quat q2 = to_bond(ax, quat_[br.v2]);
    const Vec3 a = rot_inv(q1, d);
    const Quat q1c = conj(q1);
    const Quat qr = q1c * q2;
    const double R = (scale_[br.v1] + scale_[br.v2]) * 0.5;
    const double turn = (std::fabs(a.z) + std::fabs(a.y)) / a.x;
    const double ext = a.x / R;

    const ModeThresholds& mt = mode_thresholds();
    bool changed = false;
    if (!small && qr.w > mt.enter_w && turn < kSmallTurn && ext < kSmallExt) {
        small = true;
        changed = true;
    } else if (small && (!(qr.w > mt.leave_w) || turn > kModeHysteresis * kSmallTurn ||
                         ext > kModeHysteresis * kSmallExt)) {
        small = false;
        changed = true;
    }
    small_[k] = small;

    Vec3 t1, t2, del;
    Quat T;
    if (small) {
        t1 = {0.0, 0.0, 0.0};
        t2 = rotvec(qr);
        del = {a.x - R, a.y, a.z};
        T = q1c;
    } else {
        const Quat Pa = align(a);
        T = Pa * q1c;
        del = {length(d) - R, 0.0, 0.0};
        t1 = rotvec(Pa);
        t2 = rotvec(T * q2);
    }

    const double Ls = (L_ + L_) * 0.5;
    const double eps = del.x / Ls;
    if (!(eps <= 100.0)) diverged = true;
    double sigma;
    if (b.symmetric) {
        sigma = b.E1 * eps;
    } else {
        double e1 = eps, e2 = eps;
        double s1 = b.E1 * e1, s2 = b.E2 * e2;
        for (int it = 0; it < 3 && std::fabs(s1 - s2) > std::fabs(s1 + s2) * 0.0005; ++it) {
            const double n1 = ((2.0 * s2) / (s1 + s2)) * e1;
            const double n2 = ((2.0 * s1) / (s1 + s2)) * e2;
            e1 = n1;
            e2 = n2;
            s1 = b.E1 * e1;
            s2 = b.E2 * e2;
        }
        sigma = (s1 + s2) / 2.0;
    }
    const double A = Ls * Ls;
    Vec3 F1{(sigma * (A + A)) / 2.0, b.b1 * del.y - b.b2 * (t1.z + t2.z), b.b1 * del.z + b.b2 * (t1.y + t2.y)};
    Vec3 F2 = -F1;
    Vec3 M1{b.a2 * (t1.x - t2.x), b.b2 * del.z + b.b3 * (2.0 * t1.y + t2.y),
            (-b.b2) * del.y + b.b3 * (2.0 * t1.z + t2.z)};
    Vec3 M2{b.a2 * (t2.x - t1.x), b.b2 * del.z + b.b3 * (t1.y + 2.0 * t2.y),
            (-b.b2) * del.y + b.b3 * (t1.z + 2.0 * t2.z)};

    if (!changed) {
        if (dt_var != 0.0) {
            const double zb = 0.5 * p_->bond_damping_z;
            const double r = 1.0 / dt_var;
            const Vec3 d_prev{col(S_DX)[k], col(S_DY)[k], col(S_DZ)[k]};
            const Vec3 t1_prev{col(S_T1X)[k], col(S_T1Y)[k], col(S_T1Z)[k]};
            const Vec3 t2_prev{col(S_T2X)[k], col(S_T2Y)[k], col(S_T2Z)[k]};
            const Vec3 u = (del - d_prev) * r;
            const Vec3 w1 = (t1 - t1_prev) * r;
            const Vec3 w2 = (t2 - t2_prev) * r;
            F1 = F1 + Vec3{zb * (b.cA1[0] * u.x), zb * (b.cB1[0] * u.y - b.cB2[0] * (w1.z + w2.z)),
                           zb * (b.cB1[0] * u.z + b.cB2[0] * (w1.y + w2.y))};
            if (!b.symmetric)
                F2 = F2 + Vec3{zb * (-b.cA1[1] * u.x), zb * (-b.cB1[1] * u.y + b.cB2[1] * (w1.z + w2.z)),
                               zb * (-b.cB1[1] * u.z - b.cB2[1] * (w1.y + w2.y))};
            const double zm = 0.5 * zb;
            M1 = M1 + Vec3{zm * (-b.cA2[0] * (w2.x - w1.x)), zm * (b.cB2[0] * u.z + b.cB3[0] * (2.0 * w1.y + w2.y)),
                           zm * (-b.cB2[0] * u.y + b.cB3[0] * (2.0 * w1.z + w2.z))};
            M2 = M2 + Vec3{zm * (b.cA2[1] * (w2.x - w1.x)), zm * (b.cB2[1] * u.z + b.cB3[1] * (w1.y + 2.0 * w2.y)),
                           zm * (-b.cB2[1] * u.y + b.cB3[1] * (w1.z + 2.0 * w2.z))};
        }
        col(S_DX)[k] = del.x;
        col(S_DY)[k] = del.y;
        col(S_DZ)[k] = del.z;
        col(S_T1X)[k] = t1.x;
        col(S_T1Y)[k] = t1.y;
        col(S_T1Z)[k] = t1.z;
        col(S_T2X)[k] = t2.x;
        col(S_T2Y)[k] = t2.y;
        col(S_T2Z)[k] = t2.z;
    }

    const Vec3 F1w = from_bond(ax, rot_inv(T, F1));
    const Vec3 M1w = from_bond(ax, rot_inv(T, M1));
    const Vec3 M2w = from_bond(ax, rot_inv(T, M2));
    const Vec3 F2w = b.symmetric ? -F1w : from_bond(ax, rot_inv(T, F2));
    const Vec3* outs[4] = {&F1w, &F2w, &M1w, &M2w};
    for (int o = 0; o < 4; ++o) {
        col(O_F1X + 3 * o)[k] = outs[o]->x;
        col(O_F1X + 3 * o + 1)[k] = outs[o]->y;
        col(O_F1X + 3 * o + 2)[k] = outs[o]->z;
    }
}


void Simulation::all_bond_forces(double dt_var, bool& diverged) {
    for (int axis = 0; axis < 3; ++axis) {
        int k = axis_start_[axis];
        const int end = axis_start_[axis + 1];
        if (simd_width_ > 1) {
            const int w = simd_width_;
            const int full = (1 << w) - 1;
            for (; k + w <= end; k += w) {
                const int done = w == 8 ? bond_kernel_avx512(*this, k, dt_var, diverged)
                                        : bond_kernel_avx2(*this, k, dt_var, diverged);
                if (done != full)
                    for (int l = 0; l < w; ++l)
                        if (!(done >> l & 1)) bond_forces(k + l, dt_var, diverged);
            }
        }
        for (; k < end; ++k) bond_forces(k, dt_var, diverged);
    }
}

}  // namespace detail
}  // namespace voxsim

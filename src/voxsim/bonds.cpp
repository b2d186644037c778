// Lattice bond forces and moments (MODEL.md section 7): the scalar path (one bond per lane of the
// model in lane_model.inc) and the dispatch between it and the vectorised kernels of bonds_simd.cpp.
#include "scalar_lanes.hpp"

namespace voxsim {
namespace detail {
namespace scalar {

// the columns of one bond: its constants from its Bond record, its state from the columns
struct OneBond {
    const Simulation& sim;
    const Bond& b;
    size_t k;
    double col(int c) const { return c < S_DX ? bond_constant(b, c) : sim.col(c)[k]; }
};

}  // namespace scalar

void Simulation::bond_forces(int bi, double dt_var, bool& diverged) {
    using scalar::lane;
    const BondRef& br = bonds_[size_t(bi)];
    const Bond& b = btempl_[size_t(br.t)];
    const size_t k = size_t(bi);
    const scalar::BondInputs in{br.axis,          lane(pos_[br.v1]),   lane(pos_[br.v2]), lane(quat_[br.v1]),
                                lane(quat_[br.v2]), scale_[br.v1], scale_[br.v2],     small_[k] != 0};
    const scalar::OneBond src{*this, b, k};
    const double damping = p_->bond_damping_z;
    const scalar::BondOutputs o = b.symmetric ? scalar::bond_model<true>(in, src, true, L_, dt_var, damping, diverged)
                                              : scalar::bond_model<false>(in, src, false, L_, dt_var, damping, diverged);
    small_[k] = o.small;
    const scalar::V3* vals[7] = {&o.del, &o.t1, &o.t2, &o.F1w, &o.F2w, &o.M1w, &o.M2w};
    for (int v = o.changed ? 3 : 0; v < 7; ++v) {  // the state (del, t1, t2) only where the mode held
        col(S_DX + 3 * v)[k] = vals[v]->x;
        col(S_DX + 3 * v + 1)[k] = vals[v]->y;
        col(S_DX + 3 * v + 2)[k] = vals[v]->z;
    }
}


BondView Simulation::bond_view() {
    BondView v{pos_.data(), quat_.data(), size_t(n_), scale_.data(), bv1_.data(), bv2_.data(), symmetric_.data(),
               small_.data(), bcol_.data(), size_t(nbp_), {}, L_, p_->bond_damping_z};
    for (int a = 0; a < 4; ++a) v.axis_start[a] = axis_start_[a];
    return v;
}

void Simulation::all_bond_forces(double dt_var, bool& diverged) {
    const BondView v = bond_view();
    for (int axis = 0; axis < 3; ++axis) {
        int k = kernels_->bond(v, axis, dt_var, diverged);
        for (const int end = axis_start_[axis + 1]; k < end; ++k) bond_forces(k, dt_var, diverged);
    }
}

}  // namespace detail
}  // namespace voxsim

// Set-up of a simulation: voxels, regions, bonds and their constants, the time step, surface and
// nearby relations (MODEL.md sections 1-5 and 8.2).
#include <algorithm>
#include <string>

#include "model.hpp"

namespace voxsim {
namespace detail {

Simulation::Simulation(const Body& body, const Params& p) : body_(&body), p_(&p) {
    kernels_ = &select_kernels();
}

void Simulation::reuse(const Body& body, const Params& p) {
    Simulation fresh(body, p);
    // hand this object's arrays, emptied, to the fresh state (an array left off this list is merely
    // not reused: fresh's own empty one is kept)
    auto give = [](auto& from, auto& to) {
        from.clear();
        to.swap(from);
    };
    give(lattice_, fresh.lattice_); give(pos_, fresh.pos_); give(p0_, fresh.p0_); give(mom_, fresh.mom_);
    give(amom_, fresh.amom_); give(vel_, fresh.vel_); give(quat_, fresh.quat_); give(scale_, fresh.scale_);
    give(mass_, fresh.mass_); give(inertia_, fresh.inertia_); give(m_inv_, fresh.m_inv_);
    give(i_inv_, fresh.i_inv_); give(c_slow_, fresh.c_slow_); give(k_ang_, fresh.k_ang_); give(E_, fresh.E_);
    give(cte_, fresh.cte_); give(phi_, fresh.phi_); give(mus_, fresh.mus_); give(mud_, fresh.mud_);
    give(dof_, fresh.dof_); give(free_, fresh.free_); give(fixed_, fresh.fixed_); give(force_, fresh.force_);
    give(torque_, fresh.torque_); give(fslot_, fresh.fslot_); give(slot_, fresh.slot_); give(nbr_, fresh.nbr_);
    give(free_plain_, fresh.free_plain_); give(fslot_run_, fresh.fslot_run_);
    give(bonds_, fresh.bonds_); give(btempl_, fresh.btempl_); give(bcol_, fresh.bcol_); give(bv1_, fresh.bv1_); give(bv2_, fresh.bv2_);
    give(small_, fresh.small_); give(symmetric_, fresh.symmetric_); give(surface_, fresh.surface_);
    give(near_start_, fresh.near_start_); give(near_list_, fresh.near_list_); give(stamp_, fresh.stamp_);
    give(coord_, fresh.coord_); give(vox_of_site_, fresh.vox_of_site_); give(is_surface_, fresh.is_surface_);
    give(pairs_, fresh.pairs_); give(cell_of_, fresh.cell_of_); give(cell_start_, fresh.cell_start_);
    give(cell_items_, fresh.cell_items_); give(cell_fill_, fresh.cell_fill_); give(found_, fresh.found_);
    give(cell_pos_, fresh.cell_pos_); give(offsets_, fresh.offsets_); give(pair_f2_, fresh.pair_f2_);
    give(contact_start_, fresh.contact_start_); give(contact_list_, fresh.contact_list_);
    give(pair_wake_, fresh.pair_wake_); give(contact_mode_, fresh.contact_mode_); give(contact_base_, fresh.contact_base_);
    give(contact_voxels_, fresh.contact_voxels_);
    give(uphi_, fresh.uphi_); give(usin_, fresh.usin_); give(uidx_, fresh.uidx_);
    *this = std::move(fresh);
}

bool Simulation::setup(Result& r) {
    const int nx = body_->nx, ny = body_->ny, nz = body_->nz;
    L_ = p_->lattice_dim;
    const double L = L_;
    const int64_t nsites = int64_t(nx) * ny * nz;
    vox_of_site_.assign(size_t(nsites), -1);
    std::vector<int>& vox_of_site = vox_of_site_;
    for (int64_t s = 0; s < nsites; ++s) {
        const int m = body_->materials[size_t(s)];
        if (m == 0) continue;
        vox_of_site[size_t(s)] = n_++;
        lattice_.push_back(int(s));
    }
    if (n_ == 0) {
        r.status = INVALID;
        r.message = "body has no voxels";
        return false;
    }
    pos_.assign(n_, Vec3{}); p0_.resize(n_); mom_.assign(n_, Vec3{}); amom_.assign(n_, Vec3{}); vel_.assign(n_, Vec3{});
    quat_.assign(n_, Quat{}); scale_.assign(n_, L);
    mass_.resize(n_); inertia_.resize(n_); m_inv_.resize(n_); i_inv_.resize(n_); c_slow_.resize(n_);
    k_ang_.resize(n_); E_.resize(n_); cte_.resize(n_); phi_.resize(n_); mus_.resize(n_); mud_.resize(n_);
    dof_.assign(n_, 0); slot_.assign(size_t(n_) * 6, -1); nbr_.assign(size_t(n_) * 6, -1);
    std::vector<int> matid(n_);
    std::vector<double> fm(n_), nu(n_);
    const double W[3] = {L * nx, L * ny, L * nz};
    for (int i = 0; i < n_; ++i) {
        const int s = lattice_[i];
        const int x = s % nx, y = (s / nx) % ny, z = s / (nx * ny);
        const int m = body_->materials[size_t(s)];
        matid[i] = m;
        const Material& mat = p_->materials[size_t(m)];
        p0_[i] = {L * (x + 0.5), L * (y + 0.5), L * (z + 0.5)};
        pos_.set(i, p0_[i]);
        const double E = f32(mat.elastic_modulus);
        const double mass = ((L * L) * L) * mat.density;
        const double I = (mass * (L * L)) / 6.0;
        E_[i] = E;
        mass_[i] = mass;
        inertia_[i] = I;
        fm[i] = (mass * L) / 2.0;
        m_inv_[i] = 1.0 / mass;
        i_inv_[i] = 1.0 / I;
        c_slow_[i] = 2.0 * std::sqrt((mass * E) * L);
        const double c_rot = 2.0 * std::sqrt((((I * E) * L) * L) * L);
        cte_[i] = mat.cte;
        nu[i] = mat.poisson;
        mus_[i] = mat.mu_static;
        mud_[i] = mat.mu_dynamic;
        k_ang_[i] = c_rot;  // holds c_rot until dt is known (then k_ang, MODEL.md 6.5)
        // boundary regions
        const double c3[3] = {p0_[i].x, p0_[i].y, p0_[i].z};
        for (const Region& reg : p_->regions) {
            const double X[3] = {reg.x, reg.y, reg.z};
            const double D[3] = {reg.dx, reg.dy, reg.dz};
            bool touch = true;
            for (int a = 0; a < 3 && touch; ++a) {
                const double lo = c3[a] / W[a] + (L / 2.0) / W[a];
                const double hi = c3[a] / W[a] - (L / 2.0) / W[a];
                touch = lo > X[a] && hi < X[a] + D[a];
            }
            if (touch) dof_[i] |= reg.dof_fixed;
        }
    }
    // bonds: +x, +y, +z neighbours in simulator order
    const double Ls = (L + L) * 0.5;
    const double A = Ls * Ls;
    const double Iy = (((Ls * Ls) * Ls) * Ls) / 12.0;
    const double J = ((Ls * Ls) * (Ls * Ls + Ls * Ls)) / 12.0;
    std::vector<char> surface(n_, 0);
    std::vector<int> templ_key;
    std::vector<Bond>& templ = btempl_;
    // Processing order: grouped by axis, simulator order within a group, so that a SIMD chunk shares
    // one axis permutation. Each bond's forces depend only on its own state, so the order of
    // evaluation changes nothing.
    bonds_.reserve(size_t(3) * size_t(n_));
    const int dims[3] = {nx, ny, nz};
    const int stride[3] = {1, nx, nx * ny};
    for (int axis = 0; axis < 3; ++axis) {
        axis_start_[axis] = int(bonds_.size());
        for (int i = 0; i < n_; ++i) {
            const int s = lattice_[i];
            const int c[3] = {s % nx, (s / nx) % ny, s / (nx * ny)};
            if (c[axis] + 1 >= dims[axis]) continue;
            const int j = vox_of_site[size_t(s + stride[axis])];
            if (j < 0) continue;
            if (dof_[i] == kFullyFixed && dof_[j] == kFullyFixed) continue;
            // bond constants depend only on the two materials: computed once per ordered pair
            const int key = matid[i] * 256 + matid[j];
            size_t t = 0;
            while (t < templ_key.size() && templ_key[t] != key) ++t;
            if (t == templ_key.size()) {
                Bond b{};
                b.v1 = i;
                b.v2 = j;
                b.axis = axis;
                b.E1 = E_[i];
                b.E2 = E_[j];
                b.homogeneous = matid[i] == matid[j] && E_[i] == E_[j];
                const double Eb = ((E_[i] * E_[j]) / (E_[i] + E_[j])) * 2.0;
                const double nub = (nu[i] == 0.0 && nu[j] == 0.0) ? 0.0 : ((nu[i] * nu[j]) / (nu[i] + nu[j])) * 2.0;
                const double G = Eb / (2.0 * (1.0 + nub));
                b.a1 = (Eb * A) / Ls;
                b.a2 = (G * J) / Ls;
                b.b1 = ((12.0 * Eb) * Iy) / ((Ls * Ls) * Ls);
                b.b2 = ((6.0 * Eb) * Iy) / (Ls * Ls);
                b.b3 = ((2.0 * Eb) * Iy) / Ls;
                const int v[2] = {i, j};
                for (int k = 0; k < 2; ++k) {
                    const int u = v[k];
                    b.cA1[k] = 2.0 * std::sqrt(b.a1 * mass_[u]);
                    b.cA2[k] = 2.0 * std::sqrt(b.a2 * inertia_[u]);
                    b.cB1[k] = 2.0 * std::sqrt(b.b1 * mass_[u]);
                    b.cB2[k] = 2.0 * std::sqrt(b.b2 * fm[u]);
                    b.cB3[k] = 2.0 * std::sqrt(b.b3 * inertia_[u]);
                }
                // A mixed bond whose two ends have equal modulus and equal damping coefficients gives
                // sigma = E1*eps exactly (the balancing loop exits at once) and F2 = -F1 exactly (every
                // term of its damping is the negation of F1's, and RotInv is odd in its vector), so it
                // can take the homogeneous path without changing a bit.
                b.symmetric = b.homogeneous ||
                              (b.E1 == b.E2 && b.cA1[0] == b.cA1[1] && b.cB1[0] == b.cB1[1] && b.cB2[0] == b.cB2[1]);
                templ_key.push_back(key);
                templ.push_back(b);
            }
            const int idx = int(bonds_.size());
            bonds_.push_back(BondRef{i, j, axis, int(t)});
            slot_[size_t(i) * 6 + size_t(2 * axis)] = idx;
            slot_[size_t(j) * 6 + size_t(2 * axis + 1)] = idx;
            nbr_[size_t(i) * 6 + size_t(2 * axis)] = j;
            nbr_[size_t(j) * 6 + size_t(2 * axis + 1)] = i;
        }
    }
    for (int i = 0; i < n_; ++i)
        for (int k = 0; k < 6; ++k)
            if (slot_[size_t(i) * 6 + size_t(k)] < 0) surface[i] = 1;
    axis_start_[3] = int(bonds_.size());
    const int nb = int(bonds_.size());
    nbp_ = (nb + 1 + 7) / 8 * 8;  // room for the dummy bond nb of the voxel kernels
    bcol_.assign(size_t(NCOL) * size_t(nbp_), 0.0);
    bv1_.assign(size_t(nbp_), 0);
    bv2_.assign(size_t(nbp_), 0);
    small_.assign(size_t(nbp_), 1);
    symmetric_.assign(size_t(nbp_), 0);
    for (int k = 0; k < nb; ++k) {
        const BondRef& br = bonds_[size_t(k)];
        const Bond& b = btempl_[size_t(br.t)];
        bv1_[size_t(k)] = br.v1;
        bv2_[size_t(k)] = br.v2;
        symmetric_[size_t(k)] = b.symmetric;
        for (int c = 0; c < S_DX; ++c) col(c)[k] = bond_constant(b, c);
    }

    // stable time step (MODEL.md 5)
    double f2 = 0.0;
    bool any = false;
    for (const BondRef& br : bonds_) {
        const double a1 = btempl_[size_t(br.t)].a1;
        const double r1 = a1 / mass_[br.v1], r2 = a1 / mass_[br.v2];
        if (!any || r1 > f2) f2 = r1;
        if (r2 > f2) f2 = r2;
        any = true;
    }
    if (!any) {
        for (int i = 0; i < n_; ++i) {
            const double r1 = E_[i] / mass_[i];
            if (i == 0 || r1 > f2) f2 = r1;
        }
    }
    r.optimal_dt = 1.0 / ((std::sqrt(f2) * 2.0) * kPiDt);
    dt_ = p_->dt_frac * r.optimal_dt;
    r.dt = dt_;
    if (!(dt_ > 0.0) || !std::isfinite(dt_)) {
        r.status = INVALID;
        r.message = "time step is not a positive finite number (check materials and dt_frac)";
        return false;
    }
    if (p_->stop_time / dt_ > double(p_->max_steps)) {
        r.status = INVALID;
        r.message = "stop_time/dt = " + std::to_string(p_->stop_time / dt_) + " steps exceeds max_steps = " +
                    std::to_string(p_->max_steps);
        return false;
    }
    for (int i = 0; i < n_; ++i) {
        const double c_rot = k_ang_[i];
        k_ang_[i] = 1.0 - (((10.0 * p_->slow_damping_z) * i_inv_[i]) * c_rot) * dt_;
    }

    // collision structures: surface list and nearby lists (bond hops <= int(1.5 H), or the later
    // engines' kLaterHops)
    if (p_->self_collisions) {
        is_surface_.assign(surface.begin(), surface.end());
        for (int i = 0; i < n_; ++i)
            if (surface[i]) surface_.push_back(i);
        hops_ = later_contact() ? kLaterHops : int(1.5 * p_->collision_horizon);
        coord_.resize(size_t(n_) * 3);
        for (int i = 0; i < n_; ++i) {
            const int st = lattice_[i];
            coord_[size_t(i) * 3] = st % nx;
            coord_[size_t(i) * 3 + 1] = (st / nx) % ny;
            coord_[size_t(i) * 3 + 2] = st / (nx * ny);
        }
        stamp_.assign(n_, -1);
        if (hops_ > 3 && !later_contact()) {
            // general horizon: explicit nearby lists by breadth-first search over the bonds (the later
            // engines' search asks only about its close pairs: stamp_within_hops)
            const int hops = hops_;
            stamp_.assign(n_, -1);
            near_start_.assign(n_ + 1, 0);
            std::vector<int> frontier, next;
            for (int i = 0; i < n_; ++i) {
                near_start_[i] = int(near_list_.size());
                if (!surface[i]) continue;
                frontier.assign(1, i);
                stamp_[i] = i;
                near_list_.push_back(i);
                for (int h = 0; h < hops && !frontier.empty(); ++h) {
                    next.clear();
                    for (int u : frontier)
                        for (int k = 0; k < 6; ++k) {
                            const int w = nbr_[size_t(u) * 6 + size_t(k)];
                            if (w < 0) continue;
                            if (stamp_[w] == i) continue;
                            stamp_[w] = i;
                            near_list_.push_back(w);
                            next.push_back(w);
                        }
                    frontier.swap(next);
                }
            }
            near_start_[n_] = int(near_list_.size());
            stamp_.assign(n_, -1);
        }
    }

    A32_ = f32(p_->temp_amplitude);
    set_offsets();
    T32_ = f32(p_->temp_period);
    P32_ = f32(2.0 * f32(kPiDt));
    s0_ = f32(L);
    tan_slope_ = std::tan((f32(p_->floor_slope_deg) * kPiLong) / 180.0);
    sin_slope_ = std::sin((f32(p_->floor_slope_deg) * kPiLong) / 180.0);
    cos_slope_ = std::cos((f32(p_->floor_slope_deg) * kPiLong) / 180.0);
    fluid_ = p_->fluid_viscosity > 0.0 || (p_->fluid_density > 0.0 && p_->fluid_drag_coefficient > 0.0);
    face_share_.assign(size_t(n_), 0.0);
    for (int i = 0; i < n_; ++i) {
        int open = 0;
        for (int k = 0; k < 6; ++k) open += nbr_[size_t(i) * 6 + size_t(k)] < 0;
        face_share_[size_t(i)] = double(open) / 6.0;
    }
    return true;
}

// The phase offsets of body_ (float32, MODEL.md 10) and their distinct values on the voxels that can
// actuate (CTE != 0): the only part of the set-up that depends on the offsets.
void Simulation::set_offsets() {
    for (int i = 0; i < n_; ++i) phi_[i] = f32(body_->phase_offsets[size_t(lattice_[i])]);
    uphi_.clear();
    for (int i = 0; i < n_; ++i)
        if (cte_[i] != 0.0) uphi_.push_back(phi_[i]);
    std::sort(uphi_.begin(), uphi_.end());
    uphi_.erase(std::unique(uphi_.begin(), uphi_.end()), uphi_.end());
    uidx_.assign(size_t(n_), 0);
    for (int i = 0; i < n_; ++i)
        if (cte_[i] != 0.0) uidx_[size_t(i)] = int(std::lower_bound(uphi_.begin(), uphi_.end(), phi_[i]) - uphi_.begin());
    usin_.assign(uphi_.size(), 0.0);
}

namespace {

bool same_material(const Material& a, const Material& b) {
    return a.defined == b.defined && a.elastic_modulus == b.elastic_modulus && a.density == b.density &&
           a.poisson == b.poisson && a.cte == b.cte && a.mu_static == b.mu_static && a.mu_dynamic == b.mu_dynamic;
}

bool same_region(const Region& a, const Region& b) {
    return a.x == b.x && a.y == b.y && a.z == b.z && a.dx == b.dx && a.dy == b.dy && a.dz == b.dz &&
           a.dof_fixed == b.dof_fixed;
}

// Every field of Params (engine.hpp): a field added there must be compared here too.
bool same_params(const Params& a, const Params& b) {
    if (!(a.lattice_dim == b.lattice_dim && a.dt_frac == b.dt_frac && a.bond_damping_z == b.bond_damping_z &&
          a.col_damping_z == b.col_damping_z && a.slow_damping_z == b.slow_damping_z &&
          a.self_collisions == b.self_collisions && a.col_system == b.col_system &&
          a.collision_horizon == b.collision_horizon && a.contact_model == b.contact_model &&
          a.stop_time == b.stop_time &&
          a.init_cm_time == b.init_cm_time && a.actuation_start_time == b.actuation_start_time &&
          a.temp_enabled == b.temp_enabled && a.temp_amplitude == b.temp_amplitude &&
          a.temp_period == b.temp_period && a.min_temp_fact == b.min_temp_fact &&
          a.time_between_traces == b.time_between_traces && a.gravity_enabled == b.gravity_enabled &&
          a.gravity_acc == b.gravity_acc && a.floor_enabled == b.floor_enabled &&
          a.floor_slope_deg == b.floor_slope_deg && a.expand_only == b.expand_only &&
          a.contract_only == b.contract_only && a.max_steps == b.max_steps &&
          a.fluid_viscosity == b.fluid_viscosity && a.fluid_density == b.fluid_density &&
          a.fluid_drag_coefficient == b.fluid_drag_coefficient &&
          a.actuation_ramp_time == b.actuation_ramp_time && a.rest_speed == b.rest_speed &&
          a.rest_window == b.rest_window))
        return false;
    if (a.regions.size() != b.regions.size() || a.materials.size() != b.materials.size()) return false;
    for (size_t k = 0; k < a.regions.size(); ++k)
        if (!same_region(a.regions[k], b.regions[k])) return false;
    for (size_t k = 0; k < a.materials.size(); ++k)
        if (!same_material(a.materials[k], b.materials[k])) return false;
    return true;
}

}  // namespace

bool Simulation::can_rewind(const Body& body, const Params& p) const {
    // (dimensions: the lattice is this object's; same materials bytes and same nx, ny, nz). The kernels
    // must be the ones the process asks for now (VOXSIM_SIMD may have changed since the set-up, which
    // built the voxel kernels' tables for their width): a rewound run would otherwise keep the old ones.
    return rewindable_ && body.nx == last_nx_ && body.ny == last_ny_ && body.nz == last_nz_ &&
           body.materials == last_materials_ && same_params(p, last_params_) && kernels_ == &select_kernels();
}

// The state of a fresh set-up (MODEL.md 3, 6.0) for a body with the last run's materials: what a
// run changes is reset to the values setup() gives it, the offsets are the new body's.
void Simulation::rewind(const Body& body, const Params& p, int64_t record_every) {
    body_ = &body;
    p_ = &p;
    restored_ = settled_.valid && settled_.record_every == record_every;
    if (restored_) {  // the settled state of these materials (see Settled)
        const Settled& k = settled_;
        pos_ = k.pos, mom_ = k.mom, amom_ = k.amom, vel_ = k.vel, force_ = k.force, torque_ = k.torque;
        pair_f2_ = k.pair_f2, quat_ = k.quat, scale_ = k.scale, bcol_ = k.bcol, small_ = k.small;
        pairs_ = k.pairs, contact_start_ = k.contact_start, contact_list_ = k.contact_list;
        col_acc_ = k.col_acc, v2max_ = k.v2max, first_list_ready_ = k.first_list_ready;
        set_offsets();
        return;
    }
    for (int i = 0; i < n_; ++i) {
        pos_.set(i, p0_[i]);
        mom_.set(i, Vec3{});
        amom_.set(i, Vec3{});
        vel_.set(i, Vec3{});
        quat_.set(i, Quat{});
        scale_[i] = L_;
    }
    for (int c = S_DX; c <= S_T2Z; ++c) std::fill(col(c), col(c) + nbp_, 0.0);
    std::fill(small_.begin(), small_.end(), 1);
    col_acc_ = FLT_MAX;
    if (have_first_list_) {
        pairs_ = pairs0_;
        contact_start_ = contact_start0_;
        contact_list_ = contact_list0_;
    } else {
        pairs_.clear();
        contact_start_.clear();
        contact_list_.clear();
    }
    pair_f2_.assign(pairs_.size(), Vec3{});
    first_list_ready_ = have_first_list_;
    set_offsets();
}

// True if voxel j is in voxel i's nearby list: reachable through at most hops_ bonds (MODEL.md 4.2).
// For hops_ <= 3 this is decided from the lattice: every bond joins lattice neighbours, so a walk of
// length h between sites at Manhattan distance m has h >= m and h = m (mod 2). Hence m >= 2 needs a
// monotone (shortest) walk, and m = 1 needs the direct bond or, for 3 hops, a detour i, i+e, j+e, j.
bool Simulation::nearby(int i, int j) const {
    if (i == j) return true;
    if (hops_ > 3) {
        for (int k = near_start_[i]; k < near_start_[i + 1]; ++k)
            if (near_list_[k] == j) return true;
        return false;
    }
    const int* ci = &coord_[size_t(i) * 3];
    const int* cj = &coord_[size_t(j) * 3];
    int steps[3];
    int m = 0;
    for (int a = 0; a < 3; ++a) {
        int d = cj[a] - ci[a];
        const int dir = 2 * a + (d < 0 ? 1 : 0);
        if (d < 0) d = -d;
        if (m + d > 3) return false;
        for (int r = 0; r < d; ++r) steps[m++] = dir;
    }
    if (m > hops_) return false;
    const int* const nbr = nbr_.data();
    auto nb = [nbr](int v, int k) -> int { return nbr[size_t(v) * 6 + size_t(k)]; };
    if (m == 1) {
        if (nb(i, steps[0]) == j) return true;
        if (hops_ < 3) return false;
        const int axis = steps[0] / 2;
        for (int e = 0; e < 6; ++e) {
            if (e / 2 == axis) continue;
            const int a1 = nb(i, e);
            if (a1 < 0) continue;
            const int a2 = nb(a1, steps[0]);
            if (a2 < 0) continue;
            if (nb(a2, e ^ 1) == j) return true;
        }
        return false;
    }
    // m = 2 or 3: try every ordering of the steps (repeated steps just repeat a walk)
    static const int perm2[2][2] = {{0, 1}, {1, 0}};
    static const int perm3[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
    const int np = m == 2 ? 2 : 6;
    for (int p = 0; p < np; ++p) {
        const int* order = m == 2 ? perm2[p] : perm3[p];
        int v = i;
        for (int s = 0; s < m && v >= 0; ++s) v = nb(v, steps[order[s]]);
        if (v == j) return true;
    }
    return false;
}

}  // namespace detail
}  // namespace voxsim

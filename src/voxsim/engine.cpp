// Time stepping of one simulation (MODEL.md section 6, 8.3, 9, 11) and the public entry points.
#include <algorithm>
#include <atomic>
#include <exception>
#include <iterator>
#include <new>
#include <string>
#include <thread>

#include "scalar_lanes.hpp"

namespace voxsim {

const char* version() { return "1.0.0"; }

int simd_width() { return detail::select_kernels().width; }

namespace {
std::atomic<bool> g_interrupt{false};
static_assert(std::atomic<bool>::is_always_lock_free, "the interrupt flag must be async-signal-safe");
}  // namespace

void request_interrupt() noexcept { g_interrupt.store(true, std::memory_order_relaxed); }
void clear_interrupt() noexcept { g_interrupt.store(false, std::memory_order_relaxed); }
bool interrupt_requested() noexcept { return g_interrupt.load(std::memory_order_relaxed); }

namespace detail {

// This step's force on voxel j of every candidate pair (voxel i gets its opposite), from the
// positions and velocities at the end of the previous step.
// Original (MODEL.md 8.3): o = (s_i + s_j) 0.75 - |d|, F = k_c o along d, no damping.
// Later engines (docs/contact.md): o = (s_i + s_j) 0.625 - |d|, F = (k o + c (v_i - v_j).u) along u = d/|d|.
// A pair whose force is zero gets +0 (both laws). A pair that cannot touch yet (pair_wake_) is not
// evaluated: its force is still the +0 of its last evaluation. Marks the voxels in contact (contact_mode_).
void Simulation::contact_forces() {
    if (pairs_.empty()) return;
    const bool later = later_contact();
    const double envelope = later ? kLaterEnvelope : 0.75;
    // every pair's contact distance fl((s_i + s_j) envelope) is at most `reach` (rounding is monotone)
    // (a NaN size is passed over: such a voxel's pairs have no force, evaluated or not)
    double smax = 0.0;
    for (const int i : contact_voxels_) {
        const double s = scale_[size_t(i)];
        smax = s > smax ? s : smax;
        contact_mode_[size_t(i)] = contact_base_[size_t(i)];
    }
    const double reach = ((smax + smax) * envelope) * (1.0 + 1e-12);
    const double now = move_acc_ + 0.5 * reach;
    for (size_t k = 0; k < pairs_.size(); ++k) {
        if (pair_wake_[k] > now) continue;  // still too far apart to touch: its force stays +0
        const Pair& pr = pairs_[k];
        const Vec3 dv = pos_[pr.j] - pos_[pr.i];
        const double len = length(dv);
        const double o = (scale_[pr.i] + scale_[pr.j]) * envelope - len;
        if (!(o > 0.0)) {
            pair_f2_[k] = Vec3{0.0, 0.0, 0.0};
            // apart by len now: it cannot touch while the voxels' further displacement bound stays below
            // (len - reach) / 2 (margins against the rounding of len and of the sums)
            pair_wake_[k] = move_acc_ + 0.5 * (len * (1.0 - 1e-12));
            continue;
        }
        contact_mode_[size_t(pr.i)] = kContactSome;
        contact_mode_[size_t(pr.j)] = kContactSome;
        if (!later) {
            pair_f2_[k] = ((dv * (1.0 / len)) * pr.kc) * o;
            continue;
        }
        const Vec3 u = dv * (1.0 / len);
        const Vec3 vi = vel_[pr.i], vj = vel_[pr.j];
        const double approach = (vi.x * u.x + vi.y * u.y + vi.z * u.z) - (vj.x * u.x + vj.y * u.y + vj.z * u.z);
        pair_f2_[k] = u * (pr.kc * o + pr.cc * approach);
    }
}

// Every pair awake and the displacement bound restarted; each voxel's contact mode when none touches: when a
// list is built or restored and when a run (or its continuation from the settled state) begins.
void Simulation::reset_contact_sleep() {
    pair_wake_.assign(pairs_.size(), -HUGE_VAL);
    contact_base_.assign(size_t(n_), kContactNone);
    contact_mode_.assign(size_t(n_), kContactNone);  // (kContactSome marks a voxel of a pair in contact)
    contact_voxels_.clear();
    for (const Pair& pr : pairs_)
        for (const int i : {pr.i, pr.j})
            if (contact_mode_[size_t(i)] == kContactNone) {
                contact_mode_[size_t(i)] = kContactSome;
                contact_voxels_.push_back(i);
            }
    contact_mode_.assign(size_t(n_), kContactNone);
    for (const Pair& pr : pairs_) contact_base_[size_t(pr.j)] = kContactZero;
    move_acc_ = 0.0;
    double b = 0.0;
    const double* p = pos_.data();
    for (size_t c = 0; c < 3 * size_t(n_); ++c) b = std::fabs(p[c]) > b ? std::fabs(p[c]) : b;  // NaN passed over
    pos_bound_ = b;
}

// Total force and torque on free voxel i (MODEL.md 6.2, 6.3, 6.5), from this step's bond and
// contact forces and the voxel's state at the end of the previous step.
void Simulation::voxel_loads(int i) {
    const int dof = dof_[i];
    const double dt = dt_;
    const int* sl = &slot_[size_t(i) * 6];
    const Vec3 v = vel_[i];
    Vec3 F = scalar::vec3(scalar::slow_damping(scalar::lane(v), c_slow_[i], -p_->slow_damping_z));
    for (int k = 0; k < 6; ++k) {
        const int b = sl[k];
        if (b < 0) continue;
        const int c0 = (k % 2 == 0) ? O_F1X : O_F2X;
        F = F + Vec3{col(c0)[b], col(c0 + 1)[b], col(c0 + 2)[b]};
    }
    if (!pairs_.empty()) {
        const unsigned char mode = contact_mode_[size_t(i)];
        if (mode == kContactSome) {
            for (int c = contact_start_[size_t(i)]; c < contact_start_[size_t(i) + 1]; ++c) {
                const int e = contact_list_[size_t(c)];
                const Vec3& f2 = pair_f2_[size_t(e >> 1)];
                F = F + ((e & 1) ? f2 : -f2);
            }
        } else if (mode == kContactZero) {
            // the pairs' forces are all +0: voxel 1 of a pair adds -0 (no change), voxel 2 adds +0, which
            // changes only a -0 (to +0); once is the same as many times
            F = F + Vec3{0.0, 0.0, 0.0};
        }
    }
    if (fluid_)  // drag of the fluid at rest (docs/environment.md)
        F = scalar::vec3(scalar::add_fluid_drag(scalar::lane(F), scalar::lane(v), scale_[i], face_share_[size_t(i)], *p_));
    if (p_->gravity_enabled) F.z = F.z + mass_[i] * p_->gravity_acc;
    if (p_->floor_enabled && p_->floor_slope_deg != 0.0) {
        bool flag = false;
        const Vec3 Ff = floor_sloped(i, F, flag);
        F = F + Ff;
        if (flag) {  // static friction: no force along the floor
            const Vec3 n{-sin_slope_, 0.0, cos_slope_};
            const double fn = F.x * n.x + F.y * n.y + F.z * n.z;
            F = n * fn;
        }
    } else if (p_->floor_enabled) {
        scalar::V3 P = scalar::lane(mom_[i]);
        F = scalar::vec3(scalar::add_flat_floor(scalar::lane(F), scalar::lane(pos_[i]), scalar::lane(v), P, scale_[i],
                                                E_[i], c_slow_[i], mus_[i], mud_[i], mass_[i], L_, tan_slope_,
                                                p_->col_damping_z, dt));
        mom_.set(i, scalar::vec3(P));
    }
    Vec3 tau{0.0, 0.0, 0.0};
    for (int k = 0; k < 6; ++k) {
        const int b = sl[k];
        if (b < 0) continue;
        const int c0 = (k % 2 == 0) ? O_M1X : O_M2X;
        tau = tau - Vec3{col(c0)[b], col(c0 + 1)[b], col(c0 + 2)[b]};
    }
    if (dof & 8) tau.x = 0.0;
    if (dof & 16) tau.y = 0.0;
    if (dof & 32) tau.z = 0.0;
    force_[i] = F;
    torque_[i] = tau;
}

// Floor force on free voxel i when the floor is inclined (our model; the original only raises the floor
// with x, MODEL.md 6.3 and 12): the floor is the plane z = x tan(slope) with unit normal
// n = (-sin, 0, cos); the contact spring and its damping act along n, and friction in the plane, with the
// same static/kinetic rules as the flat floor (MODEL.md 6.3) applied to the components along the plane.
Vec3 Simulation::floor_sloped(int i, const Vec3& F, bool& flag) {
    const Vec3 n{-sin_slope_, 0.0, cos_slope_};
    const Vec3 p = pos_[i];
    const Vec3 v = vel_[i];
    const double pen = 0.5 * scale_[i] - (p.x * n.x + p.z * n.z);  // depth below the plane, along n
    if (!(pen > 0.0)) return Vec3{0.0, 0.0, 0.0};
    const double N = ((2.0 * E_[i]) * L_) * pen;
    const double vn = v.x * n.x + v.y * n.y + v.z * n.z;
    Vec3 Ff = n * (N - (p_->col_damping_z * c_slow_[i]) * vn);
    const Vec3 vt = v - n * vn;  // velocity along the plane
    const double fn = F.x * n.x + F.y * n.y + F.z * n.z;
    const Vec3 Ft = F - n * fn;  // the other forces' component along the plane
    const double vs = std::sqrt(vt.x * vt.x + vt.y * vt.y + vt.z * vt.z);
    const double Fd = mud_[i] * N;
    if (vs == 0.0) {
        if (std::sqrt(Ft.x * Ft.x + Ft.y * Ft.y + Ft.z * Ft.z) < mus_[i] * N) flag = true;
    } else if (Fd * dt_ < mass_[i] * vs) {
        Ff = Ff - vt * (Fd / vs);
    } else {  // friction stops the sliding within the step
        flag = true;
        const Vec3 P = mom_[i];
        const double pn = P.x * n.x + P.y * n.y + P.z * n.z;
        mom_.set(i, n * pn);
    }
    return Ff;
}

// Motion of free voxel i from its loads (MODEL.md 6.4, 6.5): semi-implicit Euler for P and p,
// damped angular momentum and the quaternion update.
void Simulation::voxel_motion(int i) {
    using scalar::lane;
    const int dof = dof_[i];
    const scalar::VoxelMotion s = scalar::voxel_motion_l(lane(mom_[i]), lane(pos_[i]), lane(amom_[i]), lane(quat_[i]),
                                                         lane(force_[i]), lane(torque_[i]), m_inv_[i], i_inv_[i],
                                                         k_ang_[i], dt_);
    Vec3 P = scalar::vec3(s.P);
    Vec3 pos = scalar::vec3(s.pos);
    if (dof & 7) {
        if (dof & 1) { pos.x = p0_[i].x + 0.0; P.x = 0.0; }
        if (dof & 2) { pos.y = p0_[i].y + 0.0; P.y = 0.0; }
        if (dof & 4) { pos.z = p0_[i].z + 0.0; P.z = 0.0; }
    }
    mom_.set(i, P);
    pos_.set(i, pos);
    const bool spin_fixed = (dof & 56) == 56;
    amom_.set(i, spin_fixed ? Vec3{0.0, 0.0, 0.0} : scalar::vec3(s.H));
    quat_.set(i, spin_fixed ? Quat{} : scalar::quat(s.q));
}

void Simulation::build_free_slots() {
    const int nb = int(bonds_.size());
    // the dummy bond nb: its outputs are the identities of the voxel kernels' sums
    for (int c = O_F1X; c <= O_F2Z; ++c) col(c)[nb] = -0.0;
    for (int c = O_M1X; c <= O_M2Z; ++c) col(c)[nb] = 0.0;
    nfp_ = (free_.size() + 7) / 8 * 8;
    fslot_.assign(6 * nfp_, nb);
    for (size_t f = 0; f < free_.size(); ++f)
        for (int k = 0; k < 6; ++k) {
            const int b = slot_[size_t(free_[f]) * 6 + size_t(k)];
            if (b >= 0) fslot_[size_t(k) * nfp_ + f] = b;
        }
    free_plain_.assign(nfp_, 0);
    for (size_t f = 0; f < free_.size(); ++f) free_plain_[f] = dof_[size_t(free_[f])] == 0;
    // from the end: the length of the run of consecutive bonds that starts at f (at most W)
    const int w = kernels_->width;
    fslot_run_.assign(6 * nfp_, 0);
    for (size_t k = 0; k < 6; ++k) {
        const int* b = &fslot_[k * nfp_];
        int len = 0;
        for (size_t f = nfp_; f-- > 0;) {
            len = f + 1 < nfp_ && b[f + 1] == b[f] + 1 ? std::min(len + 1, w) : 1;
            fslot_run_[k * nfp_ + f] = len == w;
        }
    }
}

VoxelView Simulation::voxel_view() {
    VoxelView v;
    v.free = free_.data();
    v.plain = free_plain_.data();
    v.fslot = fslot_.data();
    v.fslot_run = fslot_run_.data();
    v.nfp = nfp_;
    v.bcol = bcol_.data();
    v.stride = size_t(nbp_);
    v.pos = pos_.data();
    v.quat = quat_.data();
    v.mom = mom_.data();
    v.amom = amom_.data();
    v.vel = vel_.data();
    v.nv = size_t(n_);
    v.scale = scale_.data();
    v.c_slow = c_slow_.data();
    v.m_inv = m_inv_.data();
    v.i_inv = i_inv_.data();
    v.k_ang = k_ang_.data();
    v.mass = mass_.data();
    v.face_share = face_share_.data();
    v.contact_start = contact_start_.data();
    v.contact_list = contact_list_.data();
    v.contact_mode = contact_mode_.data();
    v.pair_f2 = pair_f2_.data();
    v.E = E_.data();
    v.mus = mus_.data();
    v.mud = mud_.data();
    v.contacts = !pairs_.empty();
    v.fluid = fluid_;
    v.flat_floor = p_->floor_enabled;
    v.dt = dt_;
    v.L = L_;
    v.tan_slope = tan_slope_;
    v.p = p_;
    v.v2max_lanes = v2max_lanes_;
    return v;
}

// Step 6 of MODEL.md 6.0 for every voxel. The voxels are independent, so the update runs as
// separate passes (loads, motion and velocity; fixed voxels; scale), vectorised where possible.
double Simulation::update_voxels(double t) {
    // vectorised loads and motion where possible (no floor: its friction branches stay scalar)
    v2max_ = 0.0;
    size_t f = 0;
    const int w = p_->floor_enabled && p_->floor_slope_deg != 0.0 ? 1 : kernels_->width;
    if (w > 1) {
        const int full = (1 << w) - 1;
        std::fill(std::begin(v2max_lanes_), std::end(v2max_lanes_), 0.0);
        const VoxelView v = voxel_view();
        for (; f + size_t(w) <= free_.size(); f += size_t(w)) {
            const int* ids = &free_[f];
            const int done = kernels_->voxel(v, f);
            if (done != full)
                for (int l = 0; l < w; ++l)
                    if (!(done >> l & 1)) {
                        voxel_loads(ids[l]);
                        voxel_motion(ids[l]);
                        voxel_velocity(ids[l]);
                    }
        }
        for (int l = 0; l < w; ++l)
            if (v2max_lanes_[l] > v2max_) v2max_ = v2max_lanes_[l];
    }
    for (; f < free_.size(); ++f) {
        voxel_loads(free_[f]);
        voxel_motion(free_[f]);
        voxel_velocity(free_[f]);
    }
    for (int i : fixed_) {
        mom_.set(i, Vec3{0.0, 0.0, 0.0});
        amom_.set(i, Vec3{0.0, 0.0, 0.0});
        pos_.set(i, p0_[i] + Vec3{0.0, 0.0, 0.0});
        quat_.set(i, Quat{});
        voxel_velocity(i);
    }

    // scale (actuation, MODEL.md 6.7), from the time at the start of the step
    const double L = L_;
    const bool cte_on = t >= p_->actuation_start_time;
    const bool act_on = p_->temp_enabled && t >= p_->init_cm_time;
    const double c = t >= 0.5 * p_->init_cm_time ? 1.0 : (2.0 * t) / p_->init_cm_time;
    const double pre = c * ((s0_ / L) - 1.0);
    const double base = ((1.0 + pre) * 1.0) * L;
    const double lower = p_->expand_only ? L : p_->min_temp_fact * L;
    const double upper = p_->contract_only ? L : 3.0 * L;
    const double phase_t = t / T32_;
    // the sine depends on the voxel only through its float32 offset: once per distinct offset
    if (act_on)
        for (size_t u = 0; u < uphi_.size(); ++u) usin_[u] = std::sin(P32_ * ((phase_t + uphi_[u]) + 0.0));
    if (act_on && p_->actuation_ramp_time > 0.0 && t < p_->actuation_ramp_time) {
        constexpr double kPi = 3.14159265358979323846;
        const double ramp = 0.5 * (1.0 - std::cos(kPi * (t / p_->actuation_ramp_time)));
        for (double& v : usin_) v *= ramp;
    }
    const ScaleView sv{scale_.data(), cte_.data(), usin_.data(), uidx_.data(), size_t(n_), act_on && !usin_.empty(),
                       L, A32_};
    for (int i = int(kernels_->scale(sv, cte_on, base, lower, upper)); i < n_; ++i) {
        const double cte = cte_on ? cte_[i] : 0.0;
        const double sine = act_on && cte != 0.0 ? usin_[size_t(uidx_[i])] : 0.0;  // (uidx_ of actuating voxels)
        const double act = act_on ? scalar::actuation(cte, sine, A32_) : 0.0;
        scale_[i] = scalar::next_scale(act, scale_[i], L, base, lower, upper);
    }
    // the velocities came with the motion, every voxel's once; their largest squared speed does not
    // depend on the order (a maximum of non-negative numbers, NaN never taken)
    return v2max_;
}

void Simulation::voxel_velocity(int i) {
    const Vec3 v = mom_[i] * m_inv_[i];
    vel_.set(i, v);
    const double v2 = length2(v);
    if (v2 > v2max_) v2max_ = v2;
}

Result Simulation::run(int64_t record_every) {
    Result r;
    r.record_every = record_every;
    rewindable_ = false;
    have_first_list_ = false;
    first_list_ready_ = false;
    settled_.valid = false;
    restored_ = false;
    if (!setup(r)) return r;
    optimal_dt_ = r.optimal_dt;
    for (int i = 0; i < n_; ++i) (dof_[i] == kFullyFixed ? fixed_ : free_).push_back(i);
    build_free_slots();
    last_materials_ = body_->materials;
    last_nx_ = body_->nx;
    last_ny_ = body_->ny;
    last_nz_ = body_->nz;
    last_params_ = *p_;
    Result out = run_steps(std::move(r), LoopState{}, record_every);
    rewindable_ = true;  // only once the run is complete (an exception leaves the object unusable)
    return out;
}

Result Simulation::run_again(int64_t record_every) {
    rewindable_ = false;
    Result out;
    if (restored_) {
        restored_ = false;
        out = run_steps(settled_.r, settled_.loop, record_every);
    } else {
        Result r;
        r.record_every = record_every;
        r.optimal_dt = optimal_dt_;
        r.dt = dt_;
        out = run_steps(std::move(r), LoopState{}, record_every);
    }
    rewindable_ = true;
    return out;
}

void Simulation::keep_settled(const Result& r, const LoopState& s, int64_t record_every) {
    Settled& k = settled_;
    k.record_every = record_every;
    k.loop = s;
    k.r = r;
    k.pos = pos_, k.mom = mom_, k.amom = amom_, k.vel = vel_, k.force = force_, k.torque = torque_;
    k.pair_f2 = pair_f2_, k.quat = quat_, k.scale = scale_, k.bcol = bcol_, k.small = small_;
    k.pairs = pairs_, k.contact_start = contact_start_, k.contact_list = contact_list_;
    k.col_acc = col_acc_, k.v2max = v2max_, k.first_list_ready = first_list_ready_;
    k.valid = true;
}

// The time loop (MODEL.md 6.0) from the state set-up (or rewind) leaves, and the result.
Result Simulation::run_steps(Result r, LoopState s, int64_t record_every) {
    r.num_voxels = n_;
    r.num_bonds = int(bonds_.size());
    const int fe = n_ - 1;
    r.free_end = lattice_[size_t(fe)];
    const bool resumed = s.n > 0;  // from the settled state (force_ and torque_ are restored)
    if (!resumed) {
        force_.assign(size_t(n_), Vec3{});
        torque_.assign(size_t(n_), Vec3{});
    }
    auto snapshot = [&]() {
        for (int i = 0; i < n_; ++i) {
            r.history.push_back(pos_[i].x);
            r.history.push_back(pos_[i].y);
            r.history.push_back(pos_[i].z);
        }
    };
    if (record_every > 0 && !resumed) snapshot();
    reset_contact_sleep();

    double t = s.t, dt_var = s.dt_var, vmax = s.vmax;
    bool have_row = s.have_row;
    double t_last_row = s.t_last_row;
    int64_t n = s.n;
    const bool settles = p_->init_cm_time > 0.0;
    const bool stops_at_rest = p_->rest_speed > 0.0;
    const double rest_from = std::max(p_->actuation_ramp_time, p_->init_cm_time);
    double t_moving = 0.0;  // the end of the last step with a voxel at rest_speed or faster
    while (!(t > p_->stop_time)) {
        if (settles && !settled_.valid && t >= p_->init_cm_time)
            keep_settled(r, LoopState{t, dt_var, vmax, t_last_row, have_row, n}, record_every);
        if (interrupt_requested()) {
            r.status = INVALID;
            r.message = "interrupted";
            break;
        }
        if (n >= p_->max_steps) {
            r.status = INVALID;
            r.message = "max_steps reached";
            break;
        }
        if (p_->self_collisions) {
            col_acc_ = col_acc_ + std::fabs((vmax * dt_var) / L_);
            // the later engines rebuild once a voxel may have moved kLaterRebuild * L (their per-voxel
            // test; this accumulated bound is never later, docs/contact.md)
            const bool rebuild = later_contact() ? col_acc_ > kLaterRebuild
                                 : (p_->col_system == 2 || p_->col_system == 3)
                                     ? col_acc_ > (p_->collision_horizon - 1.0) / 2.0
                                     : true;
            if (rebuild) {
                if (first_list_ready_) {
                    first_list_ready_ = false;  // rewind() restored the step-1 list
                } else {
                    build_collision_list();
                    if (!have_first_list_) {  // the step-1 list depends on the materials only
                        pairs0_ = pairs_;
                        contact_start0_ = contact_start_;
                        contact_list0_ = contact_list_;
                        have_first_list_ = true;
                    }
                }
                col_acc_ = 0.0;
                reset_contact_sleep();
            }
        }
        bool diverged = false;
        all_bond_forces(dt_var, diverged);
        if (diverged) {
            r.status = DIVERGED;
            r.message = "a bond strain exceeded 100 (or became NaN) in step " + std::to_string(n + 1);
            break;
        }
        contact_forces();
        dt_var = dt_;
        const double v2max = update_voxels(t);
        t = t + dt_;
        ++n;
        vmax = std::sqrt(v2max);
        // no voxel moved farther than vmax dt in this step (margins: the rounding of the speeds and of the
        // position update, at most an ulp of the largest coordinate)
        move_acc_ = move_acc_ + (vmax * dt_) * (1.0 + 1e-9) + 1e-15 * (pos_bound_ + move_acc_ + L_);
        if (p_->time_between_traces > 0.0 && t > p_->init_cm_time &&
            (!have_row || t_last_row + p_->time_between_traces <= t)) {
            have_row = true;
            t_last_row = t;
            r.trace.push_back(t);
            r.trace.push_back(pos_[fe].x);
            r.trace.push_back(pos_[fe].y);
            r.trace.push_back(pos_[fe].z);
        }
        r.step_free_end.push_back(pos_[fe].x);
        r.step_free_end.push_back(pos_[fe].y);
        r.step_free_end.push_back(pos_[fe].z);
        r.step_num_collisions.push_back(int(pairs_.size()));
        r.step_max_speed.push_back(vmax);
        if (stops_at_rest) {
            if (!(vmax < p_->rest_speed)) t_moving = t;
            if (t >= rest_from && t - t_moving >= p_->rest_window) {
                r.stopped_at_rest = true;
                if (record_every > 0 && n % record_every != 0) snapshot();
                break;
            }
        }
        if (n == 1)
            for (const Pair& pr : pairs_) {
                r.pairs_step1.push_back(lattice_[pr.i]);
                r.pairs_step1.push_back(lattice_[pr.j]);
            }
        if (record_every > 0 && n % record_every == 0) snapshot();
    }
    r.num_steps = n;
    r.final_time = t;
    r.lattice_index = lattice_;
    r.dof_fixed = dof_;
    r.final_pos.resize(size_t(n_) * 3);
    r.final_quat.resize(size_t(n_) * 4);
    r.final_scale = scale_;
    for (int i = 0; i < n_; ++i) {
        r.final_pos[size_t(i) * 3 + 0] = pos_[i].x;
        r.final_pos[size_t(i) * 3 + 1] = pos_[i].y;
        r.final_pos[size_t(i) * 3 + 2] = pos_[i].z;
        r.final_quat[size_t(i) * 4 + 0] = quat_[i].w;
        r.final_quat[size_t(i) * 4 + 1] = quat_[i].x;
        r.final_quat[size_t(i) * 4 + 2] = quat_[i].y;
        r.final_quat[size_t(i) * 4 + 3] = quat_[i].z;
    }
    for (const Pair& pr : pairs_) {
        r.pairs_final.push_back(lattice_[pr.i]);
        r.pairs_final.push_back(lattice_[pr.j]);
    }
    return r;
}

}  // namespace detail

namespace {

// Checks a body and the parameters; returns an empty string when both are usable.
std::string validate(const Body& body, const Params& p) {
    if (body.nx <= 0 || body.ny <= 0 || body.nz <= 0) return "body dimensions must be positive";
    const size_t n = size_t(body.nx) * size_t(body.ny) * size_t(body.nz);
    if (body.materials.size() != n) return "materials size does not match the dimensions";
    if (body.phase_offsets.size() != n) return "phase_offsets size does not match the dimensions";
    for (size_t s = 0; s < n; ++s) {
        const int m = body.materials[s];
        if (m == 0) continue;
        if (size_t(m) >= p.materials.size() || !p.materials[size_t(m)].defined)
            return "material id " + std::to_string(m) + " is not in the palette";
        if (!std::isfinite(body.phase_offsets[s])) return "phase offset is not finite";
    }
    if (!(p.lattice_dim > 0.0) || !std::isfinite(p.lattice_dim)) return "lattice_dim must be positive";
    if (!(p.dt_frac > 0.0)) return "dt_frac must be positive";
    if (!(p.stop_time > 0.0) || !std::isfinite(p.stop_time)) return "stop_time must be positive and finite";
    for (const double v : {p.actuation_ramp_time, p.rest_speed, p.rest_window})
        if (!(v >= 0.0) || !std::isfinite(v)) return "actuation_ramp_time, rest_speed and rest_window must be finite and >= 0";
    return {};
}

}  // namespace

Result simulate(const Body& body, const Params& params, int64_t record_every) {
    Result r;
    try {
        if (interrupt_requested()) {
            r.status = INVALID;
            r.message = "interrupted";
            return r;
        }
        const std::string err = validate(body, params);
        if (!err.empty()) {
            r.status = INVALID;
            r.message = err;
            return r;
        }
        // one simulation object per thread, reused: its arrays keep their storage between runs
        thread_local detail::Simulation sim(body, params);
        Result out;
        if (sim.can_rewind(body, params)) {
            sim.rewind(body, params, record_every);
            out = sim.run_again(record_every);
        } else {
            sim.reuse(body, params);
            out = sim.run(record_every);
        }
        // a very large body's arrays are not kept for the thread's later (typically small) bodies
        if (sim.column_bytes() > (size_t(32) << 20)) sim = detail::Simulation(body, params);
        return out;
    } catch (const std::bad_alloc&) {
        r = Result{};
        r.status = INVALID;
        r.message = "out of memory";
    } catch (const std::exception& e) {
        r = Result{};
        r.status = INVALID;
        r.message = e.what();
    }
    return r;
}

namespace {

// The order in which simulate_many() runs its bodies: bodies with equal materials next to each
// other (by a hash of dimensions and materials; a stable sort keeps the input order within a
// group), so that a thread's consecutive simulations share their set-up (Simulation::rewind).
std::vector<size_t> grouped_order(const std::vector<Body>& bodies) {
    const size_t n = bodies.size();
    std::vector<uint64_t> key(n);
    for (size_t i = 0; i < n; ++i) {
        const Body& b = bodies[i];
        uint64_t h = 1469598103934665603ULL;  // FNV-1a
        auto mix = [&h](uint64_t v) {
            h ^= v;
            h *= 1099511628211ULL;
        };
        mix(uint64_t(b.nx));
        mix(uint64_t(b.ny));
        mix(uint64_t(b.nz));
        for (uint8_t m : b.materials) mix(m);
        key[i] = h;
    }
    std::vector<size_t> order(n);
    for (size_t i = 0; i < n; ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(), [&key](size_t a, size_t b) { return key[a] < key[b]; });
    return order;
}

}  // namespace

std::vector<Result> simulate_many(const std::vector<Body>& bodies, const Params& params, int threads) {
    std::vector<Result> out(bodies.size());
    const size_t n = bodies.size();
    size_t nt = threads < 1 ? 1 : size_t(threads);
    if (nt > n) nt = n;
    const std::vector<size_t> order = grouped_order(bodies);
    if (nt <= 1) {
        for (size_t k = 0; k < n; ++k) out[order[k]] = simulate(bodies[order[k]], params, 0);
        return out;
    }
    // dynamic distribution: each thread claims the next chunk of the grouped order, at most `chunk`
    // bodies and never across a change of materials (bodies of different sizes balance themselves;
    // a chunk keeps a group's set-up on one thread). Every result is written to its own slot, so the
    // output does not depend on which thread ran what. The counter sits on its own cache line.
    std::vector<size_t> starts;  // chunk boundaries in `order`
    {
        // small chunks keep the threads' last claims short (little waiting at the end of a batch); two
        // or more let a group of two (a SAM with two collaborators) share one set-up
        const size_t chunk = std::min<size_t>(8, std::max<size_t>(2, (n + 8 * nt - 1) / (8 * nt)));
        auto same = [&](size_t a, size_t b) {
            const Body& x = bodies[a];
            const Body& y = bodies[b];
            return x.nx == y.nx && x.ny == y.ny && x.nz == y.nz && x.materials == y.materials;
        };
        for (size_t k = 0; k < n; ++k)
            if (k == 0 || k - starts.back() >= chunk || !same(order[k - 1], order[k])) starts.push_back(k);
        starts.push_back(n);
    }
    const size_t nchunks = starts.size() - 1;
    struct alignas(64) Counter {
        std::atomic<size_t> next{0};
    } counter;
    auto work = [&]() {
        for (;;) {
            const size_t c = counter.next.fetch_add(1, std::memory_order_relaxed);
            if (c >= nchunks) break;
            for (size_t k = starts[c]; k < starts[c + 1]; ++k) {
                Result r = simulate(bodies[order[k]], params, 0);
                out[order[k]] = std::move(r);
            }
        }
    };
    std::vector<std::thread> pool;
    pool.reserve(nt - 1);
    try {
        for (size_t k = 1; k < nt; ++k) pool.emplace_back(work);
    } catch (...) {
        // could not start a thread: the threads that did start (and this one) take all the work
    }
    work();
    for (auto& th : pool) th.join();
    return out;
}

}  // namespace voxsim

// Set-up, time stepping and results of one simulation (MODEL.md sections 1-11).
#include "engine.hpp"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <exception>
#include <new>
#include <string>
#include <thread>

#include "vecmath.hpp"

#if defined(__GNUC__) && (defined(__x86_64__) || defined(__i386__)) && !defined(VOXSIM_NO_SIMD)
#define VOXSIM_SIMD 1
#include <immintrin.h>
#else
#define VOXSIM_SIMD 0
#endif

namespace voxsim {

const char* version() { return "1.0.0"; }

namespace {

constexpr int kFullyFixed = 63;
constexpr double kPiDt = 3.1415926;             // pi as truncated in the stable-step formula
constexpr double kPiLong = 3.14159265358979;    // pi of the floor slope and of align()
constexpr double kSmallAngle = 0.01732;         // align() small-angle threshold (rad)
constexpr double kRotvecSmall = 0.0023985599999999385;  // 1 - 0.9988^2

// A lattice bond. Voxel 1 is the lower-index end; `axis` is its direction (0 x, 1 y, 2 z).
struct Bond {
    int v1, v2;
    int axis;
    bool homogeneous;
    bool symmetric;  // sigma = E1*eps and F2w = -F1w bit for bit (see set-up)
    bool small;  // small-angle mode flag (MODEL.md 7.1)
    double E1, E2;
    double a1, a2, b1, b2, b3;
    double cA1[2], cA2[2], cB1[2], cB2[2], cB3[2];
    Vec3 d_prev, t1_prev, t2_prev;
};

// Force and moment outputs of one bond in world coordinates.
struct BondOut {
    Vec3 F1, F2, M1, M2;
};

struct Pair {
    int i, j;
    double kc;
};

// rotation vector of a unit quaternion, no shortest-rotation flip (MODEL.md 7.2)
inline Vec3 rotvec(const Quat& q) {
    const double c = 1.0 - q.w * q.w;
    const double w = q.w < 1.0 ? q.w : 1.0;
    if (c <= 0.0) return {0.0, 0.0, 0.0};
    const Vec3 v2{q.x * 2.0, q.y * 2.0, q.z * 2.0};
    if (c < kRotvecSmall) return v2 * std::sqrt((2.0 - 2.0 * w) / c);
    return (v2 * std::acos(w)) * (1.0 / std::sqrt(c));
}

// rotation that turns a onto +x (MODEL.md 7.2)
inline Quat align(const Vec3& a) {
    if (a.x == 0.0 && a.y == 0.0 && a.z == 0.0) return {1.0, 0.0, 0.0, 0.0};
    const double ry = a.y / a.x;
    const double rz = a.z / a.x;
    if (std::fabs(ry) < kSmallAngle && std::fabs(rz) < kSmallAngle) {
        const double y = 0.5 * rz;
        const double z = -0.5 * ry;
        const double w = 1.0 + 0.5 * ((-y) * y - z * z);
        return {w, 0.0, y, z};
    }
    const Vec3 nv = a * (1.0 / length(a));
    const double theta = std::acos(nv.x);
    if (theta > kPiLong - 1e-7) return {0.0, 0.0, 1.0, 0.0};
    const double k = 1.0 / std::sqrt(nv.z * nv.z + nv.y * nv.y);
    const double h = 0.5 * theta;
    const double sh = std::sin(h);
    return {std::cos(h), 0.0, (nv.z * k) * sh, ((-nv.y) * k) * sh};
}

class Simulation {
public:
    Simulation(const Body& body, const Params& p) : body_(body), p_(p) {
#if VOXSIM_SIMD
        use_simd_ = __builtin_cpu_supports("avx2");
#endif
    }

    Result run(int64_t record_every, bool detailed);

private:
    bool setup(Result& r);
    void build_collision_list();
    bool nearby(int i, int j) const;
    void bond_forces(int b, double dt_var, bool& diverged);
    void all_bond_forces(double dt_var, bool& diverged);
#if VOXSIM_SIMD
    bool bond_forces4(int k, double dt_var, bool& diverged);
#endif
    void update_voxel(int i, double t_prev);

    const Body& body_;
    const Params& p_;
    double L_ = 0.05;
    double dt_ = 0.0;

    // voxels (simulator order), structure of small arrays
    int n_ = 0;
    std::vector<int> lattice_;
    std::vector<Vec3> pos_, p0_, mom_, amom_, vel_;
    std::vector<Quat> quat_;
    std::vector<double> scale_;
    std::vector<double> mass_, inertia_, m_inv_, i_inv_, c_slow_, k_ang_, E_, cte_, phi_, mus_, mud_;
    std::vector<int> dof_;
    std::vector<int> slot_;  // 6 per voxel: bond index or -1, order +x -x +y -y +z -z
    std::vector<Bond> bonds_;
    int axis_start_[4] = {0, 0, 0, 0};
    bool use_simd_ = false;
    std::vector<BondOut> bout_;

    // collisions
    std::vector<int> surface_;
    std::vector<int> near_start_, near_list_;  // nearby lists of surface voxels (CSR, by voxel id)
    std::vector<int> stamp_;
    std::vector<int> coord_;  // lattice (x, y, z) per voxel
    int hops_ = 3;
    std::vector<Pair> pairs_;
    std::vector<int> cell_of_, cell_start_, cell_items_, cell_fill_, found_;  // collision grid scratch
    std::vector<Vec3> cell_pos_;
    std::vector<Vec3> pair_f2_;
    std::vector<int> contact_start_, contact_list_;  // per voxel: pair index*2 + (0 voxel 1, 1 voxel 2)
    double col_acc_ = FLT_MAX;

    // constants of the scale update
    double A32_ = 0, T32_ = 0, P32_ = 0, s0_ = 0, tan_slope_ = 0;
    std::vector<char> static_flag_;
};

bool Simulation::setup(Result& r) {
    const int nx = body_.nx, ny = body_.ny, nz = body_.nz;
    L_ = p_.lattice_dim;
    const double L = L_;
    const int64_t nsites = int64_t(nx) * ny * nz;
    std::vector<int> vox_of_site(size_t(nsites), -1);
    for (int64_t s = 0; s < nsites; ++s) {
        const int m = body_.materials[size_t(s)];
        if (m == 0) continue;
        vox_of_site[size_t(s)] = n_++;
        lattice_.push_back(int(s));
    }
    if (n_ == 0) {
        r.status = INVALID;
        r.message = "body has no voxels";
        return false;
    }
    pos_.resize(n_); p0_.resize(n_); mom_.resize(n_); amom_.resize(n_); vel_.resize(n_);
    quat_.assign(n_, Quat{}); scale_.assign(n_, L);
    mass_.resize(n_); inertia_.resize(n_); m_inv_.resize(n_); i_inv_.resize(n_); c_slow_.resize(n_);
    k_ang_.resize(n_); E_.resize(n_); cte_.resize(n_); phi_.resize(n_); mus_.resize(n_); mud_.resize(n_);
    dof_.assign(n_, 0); slot_.assign(size_t(n_) * 6, -1); static_flag_.assign(n_, 0);
    std::vector<int> matid(n_);
    std::vector<double> fm(n_), nu(n_);
    const double W[3] = {L * nx, L * ny, L * nz};
    const double dt_dummy = 0;
    (void)dt_dummy;
    for (int i = 0; i < n_; ++i) {
        const int s = lattice_[i];
        const int x = s % nx, y = (s / nx) % ny, z = s / (nx * ny);
        const int m = body_.materials[size_t(s)];
        matid[i] = m;
        const Material& mat = p_.materials[size_t(m)];
        p0_[i] = {L * (x + 0.5), L * (y + 0.5), L * (z + 0.5)};
        pos_[i] = p0_[i];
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
        phi_[i] = f32(body_.phase_offsets[size_t(s)]);
        (void)c_rot;
        k_ang_[i] = c_rot;  // finished below, once dt is known
        // boundary regions
        const double c3[3] = {p0_[i].x, p0_[i].y, p0_[i].z};
        for (const Region& reg : p_.regions) {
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
    for (int i = 0; i < n_; ++i) {
        const int s = lattice_[i];
        const int x = s % nx, y = (s / nx) % ny, z = s / (nx * ny);
        const int c[3] = {x, y, z};
        const int dims[3] = {nx, ny, nz};
        const int stride[3] = {1, nx, nx * ny};
        for (int axis = 0; axis < 3; ++axis) {
            if (c[axis] + 1 >= dims[axis]) continue;
            const int j = vox_of_site[size_t(s + stride[axis])];
            if (j < 0) continue;
            if (dof_[i] == kFullyFixed && dof_[j] == kFullyFixed) continue;
            Bond b{};
            b.v1 = i;
            b.v2 = j;
            b.axis = axis;
            b.small = true;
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
            const int idx = int(bonds_.size());
            bonds_.push_back(b);
            slot_[size_t(i) * 6 + size_t(2 * axis)] = idx;
            slot_[size_t(j) * 6 + size_t(2 * axis + 1)] = idx;
        }
    }
    for (int i = 0; i < n_; ++i)
        for (int k = 0; k < 6; ++k)
            if (slot_[size_t(i) * 6 + size_t(k)] < 0) surface[i] = 1;
    // Processing order: grouped by axis (stable), so that a SIMD chunk shares one axis permutation.
    // Each bond's forces depend only on its own state, so the order of evaluation changes nothing.
    {
        std::vector<Bond> sorted;
        sorted.reserve(bonds_.size());
        std::vector<int> new_index(bonds_.size());
        for (int axis = 0; axis < 3; ++axis) {
            axis_start_[axis] = int(sorted.size());
            for (size_t k = 0; k < bonds_.size(); ++k)
                if (bonds_[k].axis == axis) {
                    new_index[k] = int(sorted.size());
                    sorted.push_back(bonds_[k]);
                }
        }
        axis_start_[3] = int(sorted.size());
        bonds_.swap(sorted);
        for (int& sl : slot_)
            if (sl >= 0) sl = new_index[size_t(sl)];
    }
    bout_.assign(bonds_.size(), BondOut{});

    // stable time step (MODEL.md 5)
    double f2 = 0.0;
    bool any = false;
    for (const Bond& b : bonds_) {
        const double r1 = b.a1 / mass_[b.v1], r2 = b.a1 / mass_[b.v2];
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
    dt_ = p_.dt_frac * r.optimal_dt;
    r.dt = dt_;
    if (!(dt_ > 0.0) || !std::isfinite(dt_)) {
        r.status = INVALID;
        r.message = "time step is not a positive finite number (check materials and dt_frac)";
        return false;
    }
    if (p_.stop_time / dt_ > double(p_.max_steps)) {
        r.status = INVALID;
        r.message = "stop_time/dt = " + std::to_string(p_.stop_time / dt_) + " steps exceeds max_steps = " +
                    std::to_string(p_.max_steps);
        return false;
    }
    for (int i = 0; i < n_; ++i) {
        const double c_rot = k_ang_[i];
        k_ang_[i] = 1.0 - (((10.0 * p_.slow_damping_z) * i_inv_[i]) * c_rot) * dt_;
    }

    // collision structures: surface list and nearby lists (bond hops <= int(1.5 H))
    if (p_.self_collisions) {
        for (int i = 0; i < n_; ++i)
            if (surface[i]) surface_.push_back(i);
        hops_ = int(1.5 * p_.collision_horizon);
        coord_.resize(size_t(n_) * 3);
        for (int i = 0; i < n_; ++i) {
            const int st = lattice_[i];
            coord_[size_t(i) * 3] = st % nx;
            coord_[size_t(i) * 3 + 1] = (st / nx) % ny;
            coord_[size_t(i) * 3 + 2] = st / (nx * ny);
        }
        stamp_.assign(n_, -1);
        if (hops_ > 3) {
            // general horizon: explicit nearby lists by breadth-first search over the bonds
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
                            const int b = slot_[size_t(u) * 6 + size_t(k)];
                            if (b < 0) continue;
                            const int w = (k % 2 == 0) ? bonds_[b].v2 : bonds_[b].v1;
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

    A32_ = f32(p_.temp_amplitude);
    T32_ = f32(p_.temp_period);
    P32_ = f32(2.0 * f32(kPiDt));
    s0_ = f32(L);
    tan_slope_ = std::tan((f32(p_.floor_slope_deg) * kPiLong) / 180.0);
    return true;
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
    auto nb = [&](int v, int k) -> int {
        const int b = slot_[size_t(v) * 6 + size_t(k)];
        if (b < 0) return -1;
        return (k % 2 == 0) ? bonds_[size_t(b)].v2 : bonds_[size_t(b)].v1;
    };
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
    // m = 2 or 3: try every ordering of the steps
    std::sort(steps, steps + m);
    do {
        int v = i;
        for (int s = 0; s < m && v >= 0; ++s) v = nb(v, steps[s]);
        if (v == j) return true;
    } while (std::next_permutation(steps, steps + m));
    return false;
}

void Simulation::build_collision_list() {
    pairs_.clear();
    const double H = p_.collision_horizon;
    const double cut = (H * 1.5) * L_;
    const double cut2 = cut * cut;
    const double Ls = (L_ + L_) * 0.5;
    const int ns = int(surface_.size());
    auto add_pair = [&](int i, int j) {
        const double Eb = ((E_[i] * E_[j]) / (E_[i] + E_[j])) * 2.0;
        pairs_.push_back({i, j, (Eb * (Ls * Ls)) / Ls});
    };
    // The selection test (MODEL.md 8.2) is d2 < cut^2, not nearby, d2 < r_i^2 with r_i = H*s_i. A
    // pair can pass only if |d| < c = min(cut, max r_i), so a uniform grid of cell size c (slightly
    // enlarged against rounding) finds every candidate in the 27 cells around voxel i; candidates
    // are then tested with the exact expressions and kept in surface-list order.
    double rmax = 0.0;
    double lo[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
    bool finite = true;
    for (int a = 0; a < ns; ++a) {
        const int i = surface_[a];
        const double r = (H * (scale_[i] + scale_[i])) * 0.5;
        if (r > rmax) rmax = r;
        const double c[3] = {pos_[i].x, pos_[i].y, pos_[i].z};
        for (int k = 0; k < 3; ++k) {
            if (!std::isfinite(c[k])) finite = false;
            if (c[k] < lo[k]) lo[k] = c[k];
            if (c[k] > hi[k]) hi[k] = c[k];
        }
    }
    const double cell = std::fmin(cut, rmax) * (1.0 + 1e-9) + 1e-300;
    int64_t dims[3] = {1, 1, 1};
    int64_t ncells = 1;
    if (finite && rmax > 0.0 && ns > 0) {
        for (int k = 0; k < 3; ++k) {
            const double span = (hi[k] - lo[k]) / cell;
            dims[k] = span < 1e6 ? int64_t(span) + 1 : int64_t(1) << 40;
            ncells = ncells > (int64_t(1) << 40) / dims[k] ? (int64_t(1) << 40) : ncells * dims[k];
        }
    }
    if (!finite || ns == 0 || ncells > 8 * int64_t(ns) + 64) {
        // degenerate spread (or non-finite positions): the plain all-pairs loop
        for (int a = 0; a < ns; ++a) {
            const int i = surface_[a];
            const double r = (H * (scale_[i] + scale_[i])) * 0.5;
            for (int b = a + 1; b < ns; ++b) {
                const int j = surface_[b];
                const double d2 = length2(pos_[i] - pos_[j]);
                if (d2 < cut2 && d2 < r * r && !nearby(i, j)) add_pair(i, j);
            }
        }
    } else {
        cell_of_.resize(size_t(ns));
        cell_start_.assign(size_t(ncells) + 1, 0);
        for (int a = 0; a < ns; ++a) {
            const Vec3& p = pos_[surface_[a]];
            int64_t cx = int64_t((p.x - lo[0]) / cell), cy = int64_t((p.y - lo[1]) / cell), cz = int64_t((p.z - lo[2]) / cell);
            if (cx >= dims[0]) cx = dims[0] - 1;
            if (cy >= dims[1]) cy = dims[1] - 1;
            if (cz >= dims[2]) cz = dims[2] - 1;
            cell_of_[size_t(a)] = int(cx + dims[0] * (cy + dims[1] * cz));
            ++cell_start_[size_t(cell_of_[size_t(a)]) + 1];
        }
        for (int64_t c = 0; c < ncells; ++c) cell_start_[size_t(c) + 1] += cell_start_[size_t(c)];
        cell_items_.resize(size_t(ns));
        {
            std::vector<int>& fill = cell_fill_;
            fill.assign(cell_start_.begin(), cell_start_.end() - 1);
            for (int a = 0; a < ns; ++a) cell_items_[size_t(fill[size_t(cell_of_[size_t(a)])]++)] = a;
            cell_pos_.resize(size_t(ns));
            for (int k = 0; k < ns; ++k) cell_pos_[size_t(k)] = pos_[surface_[cell_items_[size_t(k)]]];
        }
        std::vector<int>& found = found_;
        for (int a = 0; a < ns; ++a) {
            const int i = surface_[a];
            const Vec3 pi = pos_[i];
            const double r = (H * (scale_[i] + scale_[i])) * 0.5;
            const double r2 = r * r;
            const int c = cell_of_[size_t(a)];
            const int64_t cx = c % dims[0], cy = (c / dims[0]) % dims[1], cz = c / (dims[0] * dims[1]);
            found.clear();
            for (int64_t z = cz - 1; z <= cz + 1; ++z) {
                if (z < 0 || z >= dims[2]) continue;
                for (int64_t y = cy - 1; y <= cy + 1; ++y) {
                    if (y < 0 || y >= dims[1]) continue;
                    for (int64_t x = cx - 1; x <= cx + 1; ++x) {
                        if (x < 0 || x >= dims[0]) continue;
                        const int64_t cc = x + dims[0] * (y + dims[1] * z);
                        // items of a cell are in increasing surface order: walk down to a
                        for (int k = cell_start_[size_t(cc) + 1] - 1; k >= cell_start_[size_t(cc)]; --k) {
                            const int b = cell_items_[size_t(k)];
                            if (b <= a) break;
                            const Vec3& pj = cell_pos_[size_t(k)];
                            const double d2 = length2(pi - pj);
                            if (!(d2 < cut2 && d2 < r2)) continue;
                            if (!nearby(i, surface_[b])) found.push_back(b);
                        }
                    }
                }
            }
            if (found.size() > 1) std::sort(found.begin(), found.end());
            for (int b : found) add_pair(i, surface_[b]);
        }
    }
    // per-voxel contact lists in candidate-list order
    contact_start_.assign(size_t(n_) + 1, 0);
    for (const Pair& pr : pairs_) {
        ++contact_start_[size_t(pr.i) + 1];
        ++contact_start_[size_t(pr.j) + 1];
    }
    for (int i = 0; i < n_; ++i) contact_start_[size_t(i) + 1] += contact_start_[size_t(i)];
    contact_list_.resize(pairs_.size() * 2);
    std::vector<int> fill(contact_start_.begin(), contact_start_.end() - 1);
    for (size_t k = 0; k < pairs_.size(); ++k) {
        contact_list_[size_t(fill[size_t(pairs_[k].i)]++)] = int(2 * k);
        contact_list_[size_t(fill[size_t(pairs_[k].j)]++)] = int(2 * k + 1);
    }
    pair_f2_.assign(pairs_.size(), Vec3{});
}

void Simulation::bond_forces(int bi, double dt_var, bool& diverged) {
    Bond& b = bonds_[size_t(bi)];
    const int ax = b.axis;
    const Vec3 d = to_bond(ax, pos_[b.v2] - pos_[b.v1]);
    const Quat q1 = to_bond(ax, quat_[b.v1]);
    const Quat q2 = to_bond(ax, quat_[b.v2]);
    const Vec3 a = rot_inv(q1, d);
    const Quat q1c = conj(q1);
    const Quat qr = q1c * q2;
    const double R = (scale_[b.v1] + scale_[b.v2]) * 0.5;
    const double turn = (std::fabs(a.z) + std::fabs(a.y)) / a.x;
    const double ext = a.x / R;

    static const double W1 = std::cos(0.01732 * 0.5);
    static const double W2 = std::cos((1.1 * 0.01732) * 0.5);
    bool changed = false;
    if (!b.small && qr.w > W1 && turn < 0.05 && ext < 1.3) {
        b.small = true;
        changed = true;
    } else if (b.small && (!(qr.w > W2) || turn > 1.1 * 0.05 || ext > 1.1 * 1.3)) {
        b.small = false;
        changed = true;
    }

    Vec3 t1, t2, del;
    Quat T;
    if (b.small) {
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
            const double zb = 0.5 * p_.bond_damping_z;
            const double r = 1.0 / dt_var;
            const Vec3 u = (del - b.d_prev) * r;
            const Vec3 w1 = (t1 - b.t1_prev) * r;
            const Vec3 w2 = (t2 - b.t2_prev) * r;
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
        b.d_prev = del;
        b.t1_prev = t1;
        b.t2_prev = t2;
    }

    BondOut& o = bout_[size_t(bi)];
    o.F1 = from_bond(ax, rot_inv(T, F1));
    o.M1 = from_bond(ax, rot_inv(T, M1));
    o.M2 = from_bond(ax, rot_inv(T, M2));
    o.F2 = b.symmetric ? -o.F1 : from_bond(ax, rot_inv(T, F2));
}


#if VOXSIM_SIMD
// ---------------------------------------------------------------------------------------------
// Four bonds at once (AVX2 lanes), for the common case only: four small-angle bonds of one axis
// that stay small and are symmetric. Every lane performs exactly the scalar operations of
// bond_forces() in the same order (IEEE add/sub/mul/div/sqrt are exact per lane), so results are
// bit-identical. Returns false, having written nothing, when a lane needs the general path.
// ---------------------------------------------------------------------------------------------
typedef double v4d __attribute__((vector_size(32)));
typedef long long v4l __attribute__((vector_size(32)));

struct V3 {
    v4d x, y, z;
};
struct V4 {
    v4d w, x, y, z;
};

__attribute__((target("avx2"))) static inline v4d vabs(v4d a) {
    const v4l m = {0x7fffffffffffffffLL, 0x7fffffffffffffffLL, 0x7fffffffffffffffLL, 0x7fffffffffffffffLL};
    return (v4d)((v4l)a & m);
}
__attribute__((target("avx2"))) static inline v4d vsqrt(v4d a) { return (v4d)_mm256_sqrt_pd((__m256d)a); }
__attribute__((target("avx2"))) static inline bool any(v4l m) {
    return _mm256_movemask_pd((__m256d)m) != 0;
}
__attribute__((target("avx2"))) static inline v4d sel(v4l m, v4d a, v4d b) {
    return (v4d)_mm256_blendv_pd((__m256d)b, (__m256d)a, (__m256d)m);
}
__attribute__((target("avx2"))) static inline V3 vperm_to(int axis, const V3& v) {
    if (axis == 0) return v;
    if (axis == 1) return {v.y, -v.x, v.z};
    return {v.z, v.y, -v.x};
}
__attribute__((target("avx2"))) static inline V3 vperm_from(int axis, const V3& v) {
    if (axis == 0) return v;
    if (axis == 1) return {-v.y, v.x, v.z};
    return {-v.z, v.y, v.x};
}
__attribute__((target("avx2"))) static inline V3 vrot_inv(const V4& q, const V3& f) {
    const v4d tw = q.x * f.x + q.y * f.y + q.z * f.z;
    const v4d tx = q.w * f.x - q.y * f.z + q.z * f.y;
    const v4d ty = q.w * f.y + q.x * f.z - q.z * f.x;
    const v4d tz = q.w * f.z - q.x * f.y + q.y * f.x;
    return {tw * q.x + tx * q.w + ty * q.z - tz * q.y, tw * q.y - tx * q.z + ty * q.w + tz * q.x,
            tw * q.z + tx * q.y - ty * q.x + tz * q.w};
}
__attribute__((target("avx2"))) static inline V4 vmul(const V4& a, const V4& b) {
    return {a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z, a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
            a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x, a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w};
}

__attribute__((target("avx2"))) bool Simulation::bond_forces4(int k0, double dt_var, bool& diverged) {
    Bond* B[4] = {&bonds_[size_t(k0)], &bonds_[size_t(k0) + 1], &bonds_[size_t(k0) + 2], &bonds_[size_t(k0) + 3]};
    for (int l = 0; l < 4; ++l)
        if (!B[l]->small || !B[l]->symmetric) return false;
    const int ax = B[0]->axis;
#define LANES(expr) v4d{B[0]->expr, B[1]->expr, B[2]->expr, B[3]->expr}
#define VOX(arr, end, f) v4d{arr[B[0]->end].f, arr[B[1]->end].f, arr[B[2]->end].f, arr[B[3]->end].f}
    const V3 p1{VOX(pos_, v1, x), VOX(pos_, v1, y), VOX(pos_, v1, z)};
    const V3 p2{VOX(pos_, v2, x), VOX(pos_, v2, y), VOX(pos_, v2, z)};
    const V3 d = vperm_to(ax, V3{p2.x - p1.x, p2.y - p1.y, p2.z - p1.z});
    V4 q1{VOX(quat_, v1, w), VOX(quat_, v1, x), VOX(quat_, v1, y), VOX(quat_, v1, z)};
    V4 q2{VOX(quat_, v2, w), VOX(quat_, v2, x), VOX(quat_, v2, y), VOX(quat_, v2, z)};
    {
        const V3 a1 = vperm_to(ax, V3{q1.x, q1.y, q1.z});
        const V3 a2 = vperm_to(ax, V3{q2.x, q2.y, q2.z});
        q1 = {q1.w, a1.x, a1.y, a1.z};
        q2 = {q2.w, a2.x, a2.y, a2.z};
    }
    const V3 a = vrot_inv(q1, d);
    const V4 q1c{q1.w, -q1.x, -q1.y, -q1.z};
    const V4 qr = vmul(q1c, q2);
    const v4d s1 = v4d{scale_[B[0]->v1], scale_[B[1]->v1], scale_[B[2]->v1], scale_[B[3]->v1]};
    const v4d s2 = v4d{scale_[B[0]->v2], scale_[B[1]->v2], scale_[B[2]->v2], scale_[B[3]->v2]};
    const v4d R = (s1 + s2) * 0.5;
    const v4d turn = (vabs(a.z) + vabs(a.y)) / a.x;
    const v4d ext = a.x / R;
    static const double W2 = std::cos((1.1 * 0.01732) * 0.5);
    // leaves small mode if !(qr.w > W2) || turn > 0.055 || ext > 1.43: then the general path
    const v4l stay = (qr.w > W2) & ~((turn > 1.1 * 0.05) | (ext > 1.1 * 1.3));
    if (_mm256_movemask_pd((__m256d)stay) != 0xF) return false;
    // rotvec(qr): with qr.w > W2, c = 1 - w*w is below the small-angle threshold (sqrt branch) or <= 0
    const v4d c = 1.0 - qr.w * qr.w;
    const v4d wp = sel(qr.w < 1.0, qr.w, v4d{1.0, 1.0, 1.0, 1.0});
    if (any(~(c <= 0.0) & ~(c < kRotvecSmall))) return false;
    const v4l zero_rot = c <= 0.0;
    const v4d fac = vsqrt((2.0 - 2.0 * wp) / c);
    const v4d zero{0.0, 0.0, 0.0, 0.0};
    const V3 t1{zero, zero, zero};
    const V3 t2{sel(zero_rot, zero, (qr.x * 2.0) * fac), sel(zero_rot, zero, (qr.y * 2.0) * fac),
                sel(zero_rot, zero, (qr.z * 2.0) * fac)};
    const V3 del{a.x - R, a.y, a.z};
    const V4& T = q1c;

    const double Ls = (L_ + L_) * 0.5;
    const v4d eps = del.x / Ls;
    if (_mm256_movemask_pd((__m256d)(eps <= 100.0)) != 0xF) diverged = true;
    const v4d sigma = LANES(E1) * eps;
    const double A = Ls * Ls;
    const v4d b1 = LANES(b1), b2 = LANES(b2), b3 = LANES(b3), a2 = LANES(a2);
    V3 F1{(sigma * (A + A)) / 2.0, b1 * del.y - b2 * (t1.z + t2.z), b1 * del.z + b2 * (t1.y + t2.y)};
    V3 M1{a2 * (t1.x - t2.x), b2 * del.z + b3 * (2.0 * t1.y + t2.y), (-b2) * del.y + b3 * (2.0 * t1.z + t2.z)};
    V3 M2{a2 * (t2.x - t1.x), b2 * del.z + b3 * (t1.y + 2.0 * t2.y), (-b2) * del.y + b3 * (t1.z + 2.0 * t2.z)};
    if (dt_var != 0.0) {
        const double zb = 0.5 * p_.bond_damping_z;
        const double r = 1.0 / dt_var;
        const V3 dp{LANES(d_prev.x), LANES(d_prev.y), LANES(d_prev.z)};
        const V3 t1p{LANES(t1_prev.x), LANES(t1_prev.y), LANES(t1_prev.z)};
        const V3 t2p{LANES(t2_prev.x), LANES(t2_prev.y), LANES(t2_prev.z)};
        const V3 u{(del.x - dp.x) * r, (del.y - dp.y) * r, (del.z - dp.z) * r};
        const V3 w1{(t1.x - t1p.x) * r, (t1.y - t1p.y) * r, (t1.z - t1p.z) * r};
        const V3 w2{(t2.x - t2p.x) * r, (t2.y - t2p.y) * r, (t2.z - t2p.z) * r};
        const v4d cA1 = LANES(cA1[0]), cB1 = LANES(cB1[0]), cB2a = LANES(cB2[0]), cB2b = LANES(cB2[1]);
        const v4d cA2a = LANES(cA2[0]), cA2b = LANES(cA2[1]), cB3a = LANES(cB3[0]), cB3b = LANES(cB3[1]);
        F1 = V3{F1.x + zb * (cA1 * u.x), F1.y + zb * (cB1 * u.y - cB2a * (w1.z + w2.z)),
                F1.z + zb * (cB1 * u.z + cB2a * (w1.y + w2.y))};
        const double zm = 0.5 * zb;
        M1 = V3{M1.x + zm * (-cA2a * (w2.x - w1.x)), M1.y + zm * (cB2a * u.z + cB3a * (2.0 * w1.y + w2.y)),
                M1.z + zm * (-cB2a * u.y + cB3a * (2.0 * w1.z + w2.z))};
        M2 = V3{M2.x + zm * (cA2b * (w2.x - w1.x)), M2.y + zm * (cB2b * u.z + cB3b * (w1.y + 2.0 * w2.y)),
                M2.z + zm * (-cB2b * u.y + cB3b * (w1.z + 2.0 * w2.z))};
    }
    const V3 F1w = vperm_from(ax, vrot_inv(T, F1));
    const V3 M1w = vperm_from(ax, vrot_inv(T, M1));
    const V3 M2w = vperm_from(ax, vrot_inv(T, M2));
    for (int l = 0; l < 4; ++l) {
        Bond& b = *B[l];
        b.d_prev = {del.x[l], del.y[l], del.z[l]};
        b.t1_prev = {t1.x[l], t1.y[l], t1.z[l]};
        b.t2_prev = {t2.x[l], t2.y[l], t2.z[l]};
        BondOut& o = bout_[size_t(k0 + l)];
        o.F1 = {F1w.x[l], F1w.y[l], F1w.z[l]};
        o.F2 = -o.F1;
        o.M1 = {M1w.x[l], M1w.y[l], M1w.z[l]};
        o.M2 = {M2w.x[l], M2w.y[l], M2w.z[l]};
    }
#undef LANES
#undef VOX
    return true;
}
#endif

void Simulation::all_bond_forces(double dt_var, bool& diverged) {
    for (int axis = 0; axis < 3; ++axis) {
        int k = axis_start_[axis];
        const int end = axis_start_[axis + 1];
#if VOXSIM_SIMD
        if (use_simd_)
            for (; k + 4 <= end; k += 4)
                if (!bond_forces4(k, dt_var, diverged))
                    for (int l = 0; l < 4; ++l) bond_forces(k + l, dt_var, diverged);
#endif
        for (; k < end; ++k) bond_forces(k, dt_var, diverged);
    }
}

void Simulation::update_voxel(int i, double t) {
    const int dof = dof_[i];
    const double dt = dt_;
    if (dof == kFullyFixed) {
        mom_[i] = {0.0, 0.0, 0.0};
        amom_[i] = {0.0, 0.0, 0.0};
        pos_[i] = p0_[i] + Vec3{0.0, 0.0, 0.0};
        quat_[i] = Quat{};
    } else {
        const Vec3 v = vel_[i];
        const double zs = -p_.slow_damping_z;
        Vec3 F{(zs * v.x) * c_slow_[i], (zs * v.y) * c_slow_[i], (zs * v.z) * c_slow_[i]};
        const int* sl = &slot_[size_t(i) * 6];
        for (int k = 0; k < 6; ++k) {
            const int b = sl[k];
            if (b < 0) continue;
            F = F + ((k % 2 == 0) ? bout_[size_t(b)].F1 : bout_[size_t(b)].F2);
        }
        if (!pairs_.empty()) {
            for (int c = contact_start_[size_t(i)]; c < contact_start_[size_t(i) + 1]; ++c) {
                const int e = contact_list_[size_t(c)];
                const Vec3& f2 = pair_f2_[size_t(e >> 1)];
                F = F + ((e & 1) ? f2 : -f2);
            }
        }
        if (p_.gravity_enabled) F.z = F.z + mass_[i] * p_.gravity_acc;
        if (p_.floor_enabled) {
            bool flag = false;
            Vec3 Ff{0.0, 0.0, 0.0};
            const Vec3& p = pos_[i];
            const double pen = 0.5 * scale_[i] - p.z + p.x * tan_slope_;
            if (pen > 0.0) {
                const double kf = (2.0 * E_[i]) * L_;
                const double N = kf * pen;
                Ff.z = Ff.z + N;
                Ff.z = Ff.z - (p_.col_damping_z * c_slow_[i]) * v.z;
                const double vs = std::sqrt(v.x * v.x + v.y * v.y);
                const double ang = std::atan2(v.y, v.x);
                const double Fs = std::sqrt(F.x * F.x + F.y * F.y);
                const double Fd = mud_[i] * N;
                if (v.x == 0.0 && v.y == 0.0) {
                    if (Fs < mus_[i] * N) flag = true;
                } else if (Fd * dt < mass_[i] * vs) {
                    Ff = Ff + Vec3{-(std::cos(ang) * Fd), -(std::sin(ang) * Fd), 0.0};
                } else {
                    flag = true;
                    mom_[i].x = 0.0;
                    mom_[i].y = 0.0;
                }
            }
            F = F + Ff;
            if (flag) {
                F.x = 0.0;
                F.y = 0.0;
            }
            static_flag_[i] = flag;
        }
        Vec3& P = mom_[i];
        P = P + F * dt;
        Vec3& pos = pos_[i];
        pos = pos + P * (dt * m_inv_[i]);
        if (dof & 1) { pos.x = p0_[i].x + 0.0; P.x = 0.0; }
        if (dof & 2) { pos.y = p0_[i].y + 0.0; P.y = 0.0; }
        if (dof & 4) { pos.z = p0_[i].z + 0.0; P.z = 0.0; }

        Vec3 tau{0.0, 0.0, 0.0};
        for (int k = 0; k < 6; ++k) {
            const int b = sl[k];
            if (b < 0) continue;
            tau = tau - ((k % 2 == 0) ? bout_[size_t(b)].M1 : bout_[size_t(b)].M2);
        }
        if (dof & 8) tau.x = 0.0;
        if (dof & 16) tau.y = 0.0;
        if (dof & 32) tau.z = 0.0;
        Vec3& Hm = amom_[i];
        Hm = Hm + tau * dt;
        Hm = Hm * k_ang_[i];
        const Vec3 w = Hm * i_inv_[i];
        Quat& q = quat_[i];
        const Quat spin = Quat{0.0, 0.5 * w.x, 0.5 * w.y, 0.5 * w.z} * q;
        q = Quat{q.w + spin.w * dt, q.x + spin.x * dt, q.y + spin.y * dt, q.z + spin.z * dt};
        const double l = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w);
        if (l != 0.0) {
            const double il = 1.0 / l;
            q = Quat{q.w * il, q.x * il, q.y * il, q.z * il};
        }
        if (q.w >= 1.0) q = Quat{};
        if ((dof & 56) == 56) {
            q = Quat{};
            Hm = {0.0, 0.0, 0.0};
        }
    }

    // scale (actuation), from the time at the start of the step
    const double L = L_;
    const double cte = t >= p_.actuation_start_time ? cte_[i] : 0.0;
    double act = 0.0;
    // (0*A)*sin(...) is +-0 and adds nothing to the scale, so passive voxels skip the sine
    if (p_.temp_enabled && t >= p_.init_cm_time && cte * A32_ != 0.0)
        act = (cte * A32_) * std::sin(P32_ * ((t / T32_ + phi_[i]) + 0.0));
    const double c = t >= 0.5 * p_.init_cm_time ? 1.0 : (2.0 * t) / p_.init_cm_time;
    const double pre = c * ((s0_ / L) - 1.0);
    const double s_new = (act * L + ((1.0 + pre) * 1.0) * L) + 0.0 * L;
    const double s_last = scale_[i];
    const double lower = p_.expand_only ? L : p_.min_temp_fact * L;
    const double upper = p_.contract_only ? L : 3.0 * L;
    if (!((s_new < s_last && s_new < lower) || (s_new > s_last && s_new > upper))) scale_[i] = s_new;

    vel_[i] = mom_[i] * m_inv_[i];
}

Result Simulation::run(int64_t record_every, bool detailed) {
    Result r;
    r.record_every = record_every;
    if (!setup(r)) return r;
    r.num_voxels = n_;
    r.num_bonds = int(bonds_.size());
    const int fe = n_ - 1;
    r.free_end = lattice_[size_t(fe)];
    auto snapshot = [&]() {
        for (int i = 0; i < n_; ++i) {
            r.history.push_back(pos_[i].x);
            r.history.push_back(pos_[i].y);
            r.history.push_back(pos_[i].z);
        }
    };
    if (record_every > 0) snapshot();

    double t = 0.0, dt_var = 0.0, vmax = 0.0;
    bool have_row = false;
    double t_last_row = 0.0;
    int64_t n = 0;
    while (!(t > p_.stop_time)) {
        if (n >= p_.max_steps) {
            r.status = INVALID;
            r.message = "max_steps reached";
            break;
        }
        if (p_.self_collisions) {
            col_acc_ = col_acc_ + std::fabs((vmax * dt_var) / L_);
            const bool rebuild = (p_.col_system == 2 || p_.col_system == 3)
                                     ? col_acc_ > (p_.collision_horizon - 1.0) / 2.0
                                     : true;
            if (rebuild) {
                build_collision_list();
                col_acc_ = 0.0;
            }
        }
        bool diverged = false;
        all_bond_forces(dt_var, diverged);
        if (diverged) {
            r.status = DIVERGED;
            r.message = "a bond strain exceeded 100 (or became NaN) in step " + std::to_string(n + 1);
            break;
        }
        for (size_t k = 0; k < pairs_.size(); ++k) {
            const Pair& pr = pairs_[k];
            const Vec3 dv = pos_[pr.j] - pos_[pr.i];
            const double len = length(dv);
            const double o = (scale_[pr.i] + scale_[pr.j]) * 0.75 - len;
            pair_f2_[k] = o > 0.0 ? ((dv * (1.0 / len)) * pr.kc) * o : Vec3{0.0, 0.0, 0.0};
        }
        dt_var = dt_;
        for (int i = 0; i < n_; ++i) update_voxel(i, t);
        t = t + dt_;
        ++n;
        double v2max = 0.0;
        for (int i = 0; i < n_; ++i) {
            const double v2 = length2(vel_[i]);
            if (v2 > v2max) v2max = v2;
        }
        vmax = std::sqrt(v2max);
        if (p_.time_between_traces > 0.0 && t > p_.init_cm_time &&
            (!have_row || t_last_row + p_.time_between_traces <= t)) {
            have_row = true;
            t_last_row = t;
            r.trace.push_back(t);
            r.trace.push_back(pos_[fe].x);
            r.trace.push_back(pos_[fe].y);
            r.trace.push_back(pos_[fe].z);
        }
        if (detailed) {
            r.step_free_end.push_back(pos_[fe].x);
            r.step_free_end.push_back(pos_[fe].y);
            r.step_free_end.push_back(pos_[fe].z);
            r.step_num_collisions.push_back(int(pairs_.size()));
            if (n == 1)
                for (const Pair& pr : pairs_) {
                    r.pairs_step1.push_back(lattice_[pr.i]);
                    r.pairs_step1.push_back(lattice_[pr.j]);
                }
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
    if (detailed)
        for (const Pair& pr : pairs_) {
            r.pairs_final.push_back(lattice_[pr.i]);
            r.pairs_final.push_back(lattice_[pr.j]);
        }
    return r;
}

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
    return {};
}

}  // namespace

Result simulate(const Body& body, const Params& params, int64_t record_every, bool detailed) {
    Result r;
    try {
        const std::string err = validate(body, params);
        if (!err.empty()) {
            r.status = INVALID;
            r.message = err;
            return r;
        }
        Simulation sim(body, params);
        return sim.run(record_every, detailed);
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

std::vector<Result> simulate_many(const std::vector<Body>& bodies, const Params& params, int threads,
                                  bool detailed) {
    std::vector<Result> out(bodies.size());
    const size_t n = bodies.size();
    size_t nt = threads < 1 ? 1 : size_t(threads);
    if (nt > n) nt = n;
    auto work = [&](size_t k) {
        for (size_t i = k; i < n; i += nt) out[i] = simulate(bodies[i], params, 0, detailed);
    };
    if (nt <= 1) {
        work(0);
        return out;
    }
    std::vector<std::thread> pool;
    pool.reserve(nt - 1);
    size_t started = 0;
    try {
        for (size_t k = 1; k < nt; ++k) {
            pool.emplace_back(work, k);
            ++started;
        }
    } catch (...) {
        // could not start a thread: its share runs on this thread instead
    }
    work(0);
    for (auto& th : pool) th.join();
    for (size_t k = started + 1; k < nt; ++k) work(k);
    return out;
}

}  // namespace voxsim

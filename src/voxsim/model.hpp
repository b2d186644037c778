// Internal declarations of the engine: bond and pair records, bond geometry helpers and the
// Simulation class (set-up in setup.cpp, collisions in collisions.cpp, bonds in bonds.cpp and
// bonds_simd.cpp, time stepping in engine.cpp). Not part of the public interface (engine.hpp).
#pragma once

#include <cfloat>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include "engine.hpp"
#include "vecmath.hpp"

namespace voxsim {
namespace detail {

inline constexpr int kFullyFixed = 63;
inline constexpr double kPiDt = 3.1415926;             // pi as truncated in the stable-step formula
inline constexpr double kPiLong = 3.14159265358979;    // pi of the floor slope and of align()
inline constexpr double kSmallAngle = 0.01732;         // align() small-angle threshold (rad)
// A bond's small-angle mode (MODEL.md 7.1): entered when its relative rotation is under kSmallAngle
// (as cos of half of it), its transverse turn under kSmallTurn and its extension under kSmallExt; left
// when any of them exceeds kModeHysteresis times its threshold.
inline constexpr double kSmallTurn = 0.05;
inline constexpr double kSmallExt = 1.3;
inline constexpr double kModeHysteresis = 1.1;
// The later engines' self-collision (Voxelyze 2 VX_Collision / Voxelyze::updateCollisions, voxcraft-sim;
// docs/contact.md): contact at (s_i + s_j) * kLaterEnvelope, candidates within kLaterWatch * L of each
// other and more than kLaterHops bonds apart (link depth 2 * (2 * 0.75 + 1)), rebuilt before any voxel
// can have moved kLaterRebuild * L.
inline constexpr double kLaterEnvelope = 0.625;
inline constexpr double kLaterWatch = 2.5;
inline constexpr int kLaterHops = 5;
inline constexpr double kLaterRebuild = 0.5;
// a voxel's contacts this step (Simulation::contact_mode_)
inline constexpr unsigned char kContactNone = 0, kContactZero = 1, kContactSome = 2;
// The mode thresholds as a bond's code compares them: relative rotation as the quaternion's w.
struct ModeThresholds {
    double enter_w, leave_w;
};
inline const ModeThresholds& mode_thresholds() {
    static const ModeThresholds t{std::cos(kSmallAngle * 0.5), std::cos((kModeHysteresis * kSmallAngle) * 0.5)};
    return t;
}
inline constexpr double kRotvecSmall = 0.0023985599999999385;  // 1 - 0.9988^2

// Constants of a lattice bond (per ordered material pair; v1, v2, axis: the first bond that created
// it). Voxel 1 is the lower-index end; `axis` is its direction (0 x, 1 y, 2 z).
struct Bond {
    int v1, v2;
    int axis;
    bool homogeneous;
    bool symmetric;  // sigma = E1*eps and F2w = -F1w bit for bit (see set-up)
    double E1, E2;
    double a1, a2, b1, b2, b3;
    double cA1[2], cA2[2], cB1[2], cB2[2], cB3[2];
};

// A bond of the lattice: its two voxels, its axis and the index of its constants (a Bond record
// shared by every bond between the same two materials).
struct BondRef {
    int v1, v2;
    int axis;
    int t;
};

struct Pair {
    int i, j;
    double kc;
    double cc = 0.0;  // contact damping of the later engines' law (0 in the original's)
};

// The time loop's own variables (MODEL.md 6.0), carried across a settled-state restore.
struct LoopState {
    double t = 0.0, dt_var = 0.0, vmax = 0.0, t_last_row = 0.0;
    bool have_row = false;
    int64_t n = 0;
};

// The libm part of align() (MODEL.md 7.2) away from the x axis, for a unit vector nv not along +x and
// k = 1 / |(nv.y, nv.z)|: the turn by acos(nv.x) about (0, nv.z, -nv.y); a half turn about y when nv
// points along -x. The rest of align() is in the lane model (lane_model.inc).
inline Quat align_turn(double nvx, double nvy, double nvz, double k) {
    const double theta = std::acos(nvx);
    if (theta > kPiLong - 1e-7) return {0.0, 0.0, 1.0, 0.0};
    const double h = 0.5 * theta;
    const double sh = std::sin(h);
    return {std::cos(h), 0.0, (nvz * k) * sh, ((-nvy) * k) * sh};
}


// Columns of the bond structure-of-arrays: constants, damping state (previous deformation) and
// outputs (world-frame forces and moments on voxel 1 and voxel 2).
enum BondCol : int {
    C_E1, C_A2, C_B1, C_B2, C_B3, C_CA1A, C_CB1A, C_CB2A, C_CB2B, C_CA2A, C_CA2B, C_CB3A, C_CB3B,
    C_E2, C_CA1B, C_CB1B,  // read only for bonds that are not symmetric
    S_DX, S_DY, S_DZ, S_T1X, S_T1Y, S_T1Z, S_T2X, S_T2Y, S_T2Z,
    O_F1X, O_F1Y, O_F1Z, O_F2X, O_F2Y, O_F2Z, O_M1X, O_M1Y, O_M1Z, O_M2X, O_M2Y, O_M2Z,
    NCOL
};

// Constant column c (< S_DX) of a bond with constants b: the one mapping of Bond fields to columns, used
// by the set-up (which fills the columns) and by the scalar path (which reads its Bond record instead).
inline double bond_constant(const Bond& b, int c) {
    switch (c) {
        case C_E1: return b.E1;
        case C_A2: return b.a2;
        case C_B1: return b.b1;
        case C_B2: return b.b2;
        case C_B3: return b.b3;
        case C_CA1A: return b.cA1[0];
        case C_CB1A: return b.cB1[0];
        case C_CB2A: return b.cB2[0];
        case C_CB2B: return b.cB2[1];
        case C_CA2A: return b.cA2[0];
        case C_CA2B: return b.cA2[1];
        case C_CB3A: return b.cB3[0];
        case C_CB3B: return b.cB3[1];
        case C_E2: return b.E2;
        case C_CA1B: return b.cA1[1];
        case C_CB1B: return b.cB1[1];
        default: return 0.0;  // not a constant column
    }
}

// Per-voxel vectors and quaternions stored by component (all x, then all y, ...; size() values each), so
// that the kernels read the components of VW consecutive voxels with plain vector loads and write them
// with plain stores instead of shuffling (x, y, z) records. `[i]` reads a whole value, `set` writes one.
template <class T>
struct ComponentsOf;
template <>
struct ComponentsOf<Vec3> {
    static constexpr double Vec3::*member[3] = {&Vec3::x, &Vec3::y, &Vec3::z};
};
template <>
struct ComponentsOf<Quat> {
    static constexpr double Quat::*member[4] = {&Quat::w, &Quat::x, &Quat::y, &Quat::z};
};
template <class T>
class Columns {
public:
    static constexpr int kComponents = int(sizeof(ComponentsOf<T>::member) / sizeof(ComponentsOf<T>::member[0]));
    void assign(size_t count, const T& v) {
        n_ = count;
        d_.resize(size_t(kComponents) * count);
        for (size_t i = 0; i < count; ++i) set(i, v);
    }
    void clear() {
        d_.clear();
        n_ = 0;
    }
    void swap(Columns& o) noexcept {
        d_.swap(o.d_);
        std::swap(n_, o.n_);
    }
    const T operator[](size_t i) const {
        T v;
        for (int c = 0; c < kComponents; ++c) v.*ComponentsOf<T>::member[c] = d_[size_t(c) * n_ + i];
        return v;
    }
    void set(size_t i, const T& v) {
        for (int c = 0; c < kComponents; ++c) d_[size_t(c) * n_ + i] = v.*ComponentsOf<T>::member[c];
    }
    double* data() { return d_.data(); }  // component c (in T's order) starts at data() + c * size()
    size_t size() const { return n_; }

private:
    std::vector<double> d_;
    size_t n_ = 0;
};
using Vec3Columns = Columns<Vec3>;
using QuatColumns = Columns<Quat>;

// What the vectorised kernels (bonds_simd.cpp) read and write, taken from a Simulation once per step:
// plain pointers and values, so that the kernels see nothing else of it.
struct BondView {
    const double* pos;    // per voxel, by component (Vec3Columns): x, y, z columns of `nv` values
    const double* quat;   // w, x, y, z columns (QuatColumns)
    size_t nv;
    const double* scale;  // per voxel
    const int* v1;        // per bond: its voxels
    const int* v2;
    const unsigned char* symmetric;
    unsigned char* small;  // per bond: the mode flag (state)
    double* bcol;          // the bond columns (BondCol), `stride` values apart
    size_t stride;
    int axis_start[4];
    double L, bond_damping_z;
    double* col(int c) const { return bcol + size_t(c) * stride; }
};
struct VoxelView {
    const int* free;               // the free voxels
    const unsigned char* plain;    // per free voxel f: 1 if it has no fixed degree of freedom
    const int* fslot;              // slot k of free voxel f: fslot[k * nfp + f] (see Simulation::fslot_)
    const unsigned char* fslot_run;  // fslot_run[k * nfp + f]: slot k of free voxels f .. f+W-1 holds consecutive bonds
    size_t nfp;
    const double* bcol;  // the bond columns (outputs)
    size_t stride;
    double *pos, *quat, *mom, *amom, *vel;  // by component (Vec3Columns, QuatColumns): columns of `nv` values
    size_t nv;
    const double *scale, *c_slow, *m_inv, *i_inv, *k_ang, *mass, *face_share;
    const int* contact_start;  // per voxel: its contacts (see Simulation::contact_list_)
    const int* contact_list;
    const unsigned char* contact_mode;  // per voxel: kContactNone, kContactZero or kContactSome
    const Vec3* pair_f2;
    const double *E, *mus, *mud;  // the flat floor's contact and friction
    bool contacts, fluid, flat_floor;
    double dt, L, tan_slope;
    const Params* p;
    double* v2max_lanes;  // VW values: lane l is raised to the largest squared speed of the voxels it did
};
struct ScaleView {
    double* scale;
    const double* cte;
    const double* usin;  // the sines of the distinct offsets; uidx per voxel indexes them
    const int* uidx;
    size_t n;
    bool sines;  // act_on and some voxel actuates
    double L, A;
};
// The vectorised kernels of one instruction set (bonds_simd.cpp), `width` lanes each. The bond kernel evaluates
// the bonds of axis group `axis`, width at a time, and returns the first bond it left to the scalar path (the
// group's last bonds when its size is not a multiple of width). The voxel kernel returns the mask of the lanes it
// did (the others are left to the scalar path). The scale kernel updates the voxels [0, returned count) and leaves
// the rest to the caller. The width-1 set does nothing: the scalar path does all the work.
struct Kernels {
    int width;  // 1, 4 or 8
    int (*bond)(const BondView& v, int axis, double dt_var, bool& diverged);
    int (*voxel)(const VoxelView& v, size_t f);
    size_t (*scale)(const ScaleView& v, bool cte_on, double base, double lower, double upper);
};
// The kernels to use now: the widest this CPU runs (AVX-512, AVX2, none), or the ones VOXSIM_SIMD asks for
// (read at every call, since tests change it): "1" none, "4" AVX2, "8" AVX-512 where the CPU has them (the widest
// it has otherwise), and "8e", the 8-lane code compiled for AVX2, so that the AVX-512 kernels' code runs and is
// tested on CPUs without AVX-512 (its few AVX-512 intrinsics done lane by lane; slower, same bits).
const Kernels& select_kernels();

class Simulation {
public:
    Simulation(const Body& body, const Params& p);

    // Prepares this object for a new simulation of `body`: every member as a fresh Simulation(body, p)
    // has it, except that the arrays keep their heap storage (capacity) from earlier runs, so a
    // thread that runs many simulations does not allocate and fault in new memory for each.
    void reuse(const Body& body, const Params& p);

    Result run(int64_t record_every);

    // Another body with the materials of the last run on this object, under equal parameters:
    // everything set-up derives from the materials (lattice, bonds and their constants, time step,
    // surface, the step-1 collision list) is still here, so rewind() resets only the state a run
    // changes and takes the new phase offsets. rewind() + run_again() give the bits of a fresh
    // Simulation's run() (tests/test_physics_inputs.py checks this).
    bool can_rewind(const Body& body, const Params& p) const;
    void rewind(const Body& body, const Params& p, int64_t record_every);
    Result run_again(int64_t record_every);

    // bond columns (structure of arrays in processing order, see BondCol)
    double* col(int c) { return &bcol_[size_t(c) * size_t(nbp_)]; }
    const double* col(int c) const { return &bcol_[size_t(c) * size_t(nbp_)]; }

    // heap storage held by the bond columns (simulate() drops a very large body's arrays)
    size_t column_bytes() const { return bcol_.capacity() * sizeof(double); }

private:
    // the kernels get views (BondView, VoxelView, ScaleView), never the object
    bool setup(Result& r);
    void build_collision_list();
    bool build_collision_list_nominal();
    void search_collision_pairs();
    void search_watch_pairs();
    void stamp_within_hops(int i, const std::vector<int>& targets);
    int nominal_offsets(double reach);
    bool nominal_state() const;
    template <class Visit> void visit_offset_sites(int i, int n_offs, Visit&& visit) const;
    bool surface_grid(double cell);
    template <class Visit> void visit_grid_successors(int a, Visit&& visit) const;
    bool later_contact() const { return p_->contact_model == 1; }
    void contact_forces();
    bool nearby(int i, int j) const;
    void bond_forces(int b, double dt_var, bool& diverged);
    void all_bond_forces(double dt_var, bool& diverged);
    BondView bond_view();
    VoxelView voxel_view();
    void voxel_loads(int i);
    double update_voxels(double t_prev);  // returns the largest squared voxel speed
    void voxel_motion(int i);
    void voxel_velocity(int i);  // velocity from the momentum; raises v2max_

    const Body* body_;
    const Params* p_;
    double L_ = 0.05;
    double dt_ = 0.0;

    // voxels (simulator order), structure of small arrays
    int n_ = 0;
    std::vector<int> lattice_;
    Vec3Columns pos_, mom_, amom_, vel_;
    QuatColumns quat_;
    std::vector<Vec3> p0_;  // nominal centres
    std::vector<double> scale_;
    std::vector<double> mass_, inertia_, m_inv_, i_inv_, c_slow_, k_ang_, E_, cte_, phi_, mus_, mud_;
    std::vector<int> dof_;
    std::vector<int> free_, fixed_;     // voxels not fully fixed / fully fixed (DofFixed 63)
    // slots of the free voxels for the voxel kernels: fslot_[k * nfp_ + f] is the bond in slot k of
    // voxel free_[f], or the dummy bond nb (outputs F = -0.0, M = +0.0: adding -0.0 and subtracting
    // +0.0 leave every double unchanged, so a missing bond needs no mask)
    std::vector<int> fslot_;
    size_t nfp_ = 0;
    // for the voxel kernels (W = kernels_->width): per free voxel f, 1 if it has no fixed DOF; per slot k and
    // free voxel f, 1 if fslot_[k * nfp_ + f + l] == fslot_[k * nfp_ + f] + l for l < W (plain loads)
    std::vector<unsigned char> free_plain_, fslot_run_;
    void build_free_slots();
    std::vector<Vec3> force_, torque_;  // this step's total load on each free voxel
    std::vector<int> slot_;  // 6 per voxel: bond index or -1, order +x -x +y -y +z -z
    std::vector<int> nbr_;   // 6 per voxel: the voxel across that bond or -1 (walks of nearby())
    std::vector<BondRef> bonds_;       // processing order (grouped by axis)
    std::vector<Bond> btempl_;         // bond constants, indexed by BondRef::t
    int axis_start_[4] = {0, 0, 0, 0};
    int nbp_ = 0;                      // bond count + 1 (the dummy bond) rounded up to a multiple of 8
    std::vector<double> bcol_;         // NCOL columns of nbp_ values
    std::vector<int> bv1_, bv2_;       // voxel ends per bond
    std::vector<unsigned char> small_, symmetric_;  // mode flag (state) and symmetric flag
    const Kernels* kernels_ = nullptr;  // the vector kernels (select_kernels() at set-up)

    // collisions
    std::vector<int> surface_;
    std::vector<int> near_start_, near_list_;  // nearby lists of surface voxels (CSR, by voxel id)
    std::vector<int> stamp_;
    std::vector<int> coord_;  // lattice (x, y, z) per voxel
    std::vector<int> vox_of_site_;  // voxel index per lattice site, -1 where empty
    std::vector<unsigned char> is_surface_;
    int hops_ = 3;
    std::vector<Pair> pairs_;
    std::vector<int> cell_of_, cell_start_, cell_items_, cell_fill_, found_;  // collision grid scratch
    std::vector<Vec3> cell_pos_;
    int64_t grid_dims_[3] = {1, 1, 1};
    std::vector<int> kept_, bfs_frontier_, bfs_next_;  // scratch of the later engines' candidate search
    std::vector<int> offsets_;  // lattice offsets of the nominal first build
    std::vector<Vec3> pair_f2_;
    std::vector<int> contact_start_, contact_list_;  // per voxel: pair index*2 + (0 voxel 1, 1 voxel 2)
    // Pairs that cannot touch (docs/speed.md, "contacts that cannot touch"): a pair found apart at
    // |d| = len when the voxels' accumulated displacement bound was move_acc_ cannot touch while
    // move_acc_ + C / 2 < move_acc_then + len / 2 (C: the largest contact distance now), so its force
    // stays the +0 it was given and it is not evaluated: pair_wake_[k] holds the right side (-inf: awake).
    std::vector<double> pair_wake_;
    double move_acc_ = 0.0;  // a bound on how far any voxel has moved since the run (or its restore) began
    double pos_bound_ = 0.0;  // the largest |coordinate| of any voxel then (rounding of the position update)
    // per voxel, this step: kContactNone (no candidate, or none in contact and the voxel is no pair's
    // voxel 2), kContactZero (none in contact, voxel 2 of some pair: its load gets + 0.0, as adding the
    // pairs' +0 forces gives), kContactSome (some pair in contact: its contacts are added one by one)
    std::vector<unsigned char> contact_mode_, contact_base_;
    std::vector<int> contact_voxels_;  // the voxels of some pair, each once
    void reset_contact_sleep();
    double col_acc_ = FLT_MAX;

    // rewinding: the last body's materials and parameters, and what set-up and step 1 derived from them
    bool rewindable_ = false;
    std::vector<uint8_t> last_materials_;
    int last_nx_ = 0, last_ny_ = 0, last_nz_ = 0;
    Params last_params_;
    double optimal_dt_ = 0.0;
    bool have_first_list_ = false;  // pairs0_ etc. hold the step-1 collision list
    bool first_list_ready_ = false;  // pairs_ etc. already hold it for this run's first build
    std::vector<Pair> pairs0_;
    std::vector<int> contact_start0_, contact_list0_;
    void set_offsets();
    Result run_steps(Result r, LoopState s, int64_t record_every);

    // Settling (Params::init_cm_time > 0): until the step that starts at t >= init_cm_time nothing a
    // run computes depends on the phase offsets (no actuation), so the state there is a function of
    // the materials and parameters alone. The first run of a body keeps it; rewind() restores it for
    // the next body with those materials (same record_every), which then simulates only
    // the actuated part. The bits are those of a run from the start (tests/test_physics_inputs.py).
    struct Settled {
        bool valid = false;
        int64_t record_every = 0;
        LoopState loop;
        Result r;
        Vec3Columns pos, mom, amom, vel;
        QuatColumns quat;
        std::vector<Vec3> force, torque, pair_f2;
        std::vector<double> scale, bcol;
        std::vector<unsigned char> small;
        std::vector<Pair> pairs;
        std::vector<int> contact_start, contact_list;
        double col_acc = 0.0, v2max = 0.0;
        bool first_list_ready = false;
    };
    Settled settled_;
    bool restored_ = false;  // rewind() restored settled_: run_again() continues from it
    void keep_settled(const Result& r, const LoopState& s, int64_t record_every);

    // constants of the scale update and of the floor (sin/cos of a non-zero slope: floor_sloped())
    double A32_ = 0, T32_ = 0, P32_ = 0, s0_ = 0, tan_slope_ = 0, sin_slope_ = 0, cos_slope_ = 1;
    bool fluid_ = false;                 // a fluid is set (Params::fluid_*)
    std::vector<double> face_share_;     // per voxel: its faces without a neighbour / 6 (fluid drag)
    Vec3 floor_sloped(int i, const Vec3& F, bool& flag);  // floor force on a non-zero slope
    double v2max_ = 0.0;  // this step's largest squared voxel speed (update_voxels)
    alignas(64) double v2max_lanes_[8] = {};  // the voxel kernels' share of it, per lane
    std::vector<double> uphi_, usin_;  // distinct float32 offsets of actuating voxels, their sines
    std::vector<int> uidx_;            // per voxel: index into uphi_
};


}  // namespace detail
}  // namespace voxsim

// voxsim: an engine for the Voxelyze voxel model described in ../shared/voxelyze_ref/MODEL.md.
//
// The public surface is plain data (Params in, Result out) and two functions, simulate() and
// simulate_many(). Nothing here throws for a diverging or malformed run: problems are reported in
// Result::status / Result::message so that callers in other languages never see a C++ exception.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace voxsim {

const char* version();

// Lanes of the bond and voxel kernels this process uses: 8 (AVX-512), 4 (AVX2) or 1 (scalar).
// The environment variable VOXSIM_SIMD=1|4|8 lowers it, and VOXSIM_SIMD=8e runs the AVX-512 kernels' 8-lane
// code compiled for AVX2 (for tests); results never depend on it.
int simd_width();

// One palette entry (linear material model). Ids index Params::materials.
struct Material {
    bool defined = false;  // false: the id is not in the palette
    double elastic_modulus = 5e6;  // Pa (stored by the engine as float32)
    double density = 1e6;          // kg/m^3
    double poisson = 0.35;
    double cte = 0.0;              // 1/K
    double mu_static = 1.0;
    double mu_dynamic = 0.5;
};

// A boundary region: a box in fractions of the workspace (corner + size) and the DOF bits it fixes
// (1 x, 2 y, 4 z, 8 rx, 16 ry, 32 rz). Prescribed displacements and loads are zero (MODEL.md 3, 12).
struct Region {
    double x = 0, y = 0, z = 0, dx = 0, dy = 0, dz = 0;
    int dof_fixed = 0;
};

// A field added here must also be compared in same_params() (setup.cpp): equal parameters and
// materials let a thread rewind its last run instead of setting the body up again.
struct Params {
    double lattice_dim = 0.05;
    double dt_frac = 0.9;
    double bond_damping_z = 1.0;
    double col_damping_z = 0.8;
    double slow_damping_z = 0.01;
    bool self_collisions = true;
    int col_system = 3;
    double collision_horizon = 2.0;
    // Self-collision contact law: 0 = the original program's (MODEL.md 8), 1 = the later Voxelyze
    // engines' (Voxelyze 2, voxcraft-sim; docs/contact.md): radius 0.625 of the base sizes, stiffness
    // the harmonic mean of 2 E L, damping col_damping_z * 2 sqrt(m E L) on the approach speed, pairs
    // more than 5 bond hops apart within a watch radius of 2.5 L.
    int contact_model = 0;
    double stop_time = 0.07;
    double init_cm_time = 0.0;
    double actuation_start_time = 0.0;
    bool temp_enabled = true;
    double temp_amplitude = 14.4714242553;  // the amplitude actually used (TempAmp - TempBase)
    double temp_period = 0.25;
    double min_temp_fact = 0.1;
    double time_between_traces = 0.01;
    bool gravity_enabled = false;
    double gravity_acc = 0.0;
    bool floor_enabled = false;
    double floor_slope_deg = 0.0;
    bool expand_only = false;
    bool contract_only = false;
    // A viscous fluid at rest around the body (our model, docs/environment.md; off while all are 0):
    // on each free voxel F = -((3 pi mu s) + (0.5 rho Cd s^2 |v|)) (faces / 6) v, with s its current size
    // and faces its faces without a neighbour.
    double fluid_viscosity = 0.0;         // mu, Pa s
    double fluid_density = 0.0;           // rho, kg/m^3
    double fluid_drag_coefficient = 0.0;  // Cd of the quadratic term
    std::vector<Region> regions;
    std::vector<Material> materials;  // indexed by material id; [0] is unused (empty)
    int64_t max_steps = 100000000;    // safety bound; exceeding it is reported, never looped
    // Extensions for held actuation (docs/bend.md), off at 0 so that the model's bits are unchanged:
    // the actuation rises over actuation_ramp_time as (1 - cos(pi t / t_ramp)) / 2 instead of at once;
    // with rest_speed > 0 the run ends once every voxel has moved slower than rest_speed for rest_window
    // seconds (and the ramp is over).
    double actuation_ramp_time = 0.0;
    double rest_speed = 0.0;
    double rest_window = 0.0;
};

// A body: nx*ny*nz material ids and phase offsets (cycles) in flat order x + nx*(y + ny*z).
struct Body {
    int nx = 0, ny = 0, nz = 0;
    std::vector<uint8_t> materials;
    std::vector<double> phase_offsets;
};

enum Status : int { OK = 0, DIVERGED = 1, INVALID = 2 };

struct Result {
    int status = OK;
    std::string message;
    double optimal_dt = 0, dt = 0, final_time = 0;
    int64_t num_steps = 0;
    int num_voxels = 0, num_bonds = 0;
    int free_end = -1;                       // lattice index of the traced voxel
    std::vector<double> trace;               // rows of (t, x, y, z)
    std::vector<int> lattice_index;          // per voxel (simulator order)
    std::vector<int> dof_fixed;              // per voxel
    std::vector<double> final_pos;           // per voxel, 3 values
    std::vector<double> final_scale;         // per voxel
    std::vector<double> final_quat;          // per voxel, (w, x, y, z)
    std::vector<double> step_free_end;       // per step, 3 values (free end after the step)
    std::vector<int> step_num_collisions;    // per step, size of the collision candidate list
    std::vector<double> step_max_speed;      // per step, the largest voxel speed after the step (m/s)
    bool stopped_at_rest = false;            // the run ended by the rest_speed rule, before stop_time
    std::vector<int> pairs_step1;            // lattice index pairs after step 1
    std::vector<int> pairs_final;            // lattice index pairs at the end
    int64_t record_every = 0;
    std::vector<double> history;             // frames x voxels x 3 (frame 0 = initial state)
};

// Interrupts (Ctrl-C): request_interrupt() makes every simulation in progress stop before its next step
// and every later one stop before its first, with status INVALID and the message "interrupted", until
// clear_interrupt(). Async-signal-safe (a lock-free atomic flag), so a SIGINT handler may call it.
void request_interrupt() noexcept;
void clear_interrupt() noexcept;
bool interrupt_requested() noexcept;

// Runs one simulation. Never throws for bad data: returns status INVALID with a message instead.
// Each thread keeps its simulation object: when the body has the materials of the thread's previous
// one under equal parameters, only the state a run changes is reset (the result is the same bits).
Result simulate(const Body& body, const Params& params, int64_t record_every = 0);

// Runs independent simulations on `threads` std::threads. Bodies with equal materials are run one
// after another on the same thread where possible (a body with the materials of its thread's last
// one skips the set-up); threads claim chunks of that order from an atomic counter. Results are placed
// by index and are bit-identical to serial runs, whatever the thread count or the order in which
// threads finish.
std::vector<Result> simulate_many(const std::vector<Body>& bodies, const Params& params, int threads);

}  // namespace voxsim

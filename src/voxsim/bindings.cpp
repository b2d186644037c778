// nanobind module softcoevo._voxsim: a thin layer over voxsim::simulate / simulate_many.
// Inputs are copied into plain C++ data while the GIL is held; simulation runs with it released.
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>

#include <csignal>
#include <cmath>
#include <cstring>
#include <mutex>
#include <utility>

#include "engine.hpp"

namespace nb = nanobind;
using namespace nb::literals;

namespace {

using U8Array = nb::ndarray<const uint8_t, nb::ndim<1>, nb::c_contig, nb::device::cpu>;
using F64Array = nb::ndarray<const double, nb::ndim<1>, nb::c_contig, nb::device::cpu>;

// Ctrl-C during a simulation: Python's own SIGINT handler only sets a flag that the interpreter reads
// between bytecodes, which never come while the engine runs with the GIL released. While a call is in
// the engine, SIGINT stops the engine instead (voxsim::request_interrupt); when the call returns, the
// signal is handed back to Python, which raises KeyboardInterrupt (or runs the user's handler).
std::mutex g_sigint_mutex;
int g_sigint_users = 0;
bool g_sigint_taken = false;  // false while SIGINT is ignored: a process that ignores it keeps ignoring it
struct sigaction g_sigint_saved;

extern "C" void on_sigint(int) { voxsim::request_interrupt(); }

class SigintToEngine {
public:
    SigintToEngine() {
        std::lock_guard<std::mutex> lock(g_sigint_mutex);
        if (g_sigint_users++ == 0) {
            voxsim::clear_interrupt();
            sigaction(SIGINT, nullptr, &g_sigint_saved);
            g_sigint_taken = g_sigint_saved.sa_handler != SIG_IGN;
            if (g_sigint_taken) {
                struct sigaction sa {};
                sa.sa_handler = on_sigint;
                sigemptyset(&sa.sa_mask);
                sigaction(SIGINT, &sa, nullptr);
            }
        }
    }
    ~SigintToEngine() {
        std::lock_guard<std::mutex> lock(g_sigint_mutex);
        if (--g_sigint_users == 0 && g_sigint_taken) sigaction(SIGINT, &g_sigint_saved, nullptr);
    }
    SigintToEngine(const SigintToEngine&) = delete;
    SigintToEngine& operator=(const SigintToEngine&) = delete;
};

// Before the engine starts (GIL held, SigintToEngine in place): a SIGINT that reached Python's own handler
// after the interpreter last looked (during this call's argument conversion, say) is handled now; left
// pending, it would wait for the whole engine call, which can take hours.
void raise_pending_signals() {
    if (PyErr_CheckSignals() != 0) throw nb::python_error();
}

// After the engine returned (GIL held): a SIGINT that arrived meanwhile goes to Python now.
void deliver_interrupt() {
    if (!voxsim::interrupt_requested()) return;
    voxsim::clear_interrupt();
    PyErr_SetInterrupt();
    if (PyErr_CheckSignals() != 0) throw nb::python_error();
}

// Runs `call` (an engine call) with the GIL released and SIGINT routed to the engine, then hands a SIGINT
// that arrived meanwhile to Python.
template <class Call>
auto in_engine(Call&& call) {
    decltype(call()) out;
    {
        SigintToEngine sigint;
        raise_pending_signals();
        nb::gil_scoped_release release;
        out = call();
    }
    deliver_interrupt();
    return out;
}

voxsim::Body make_body(U8Array materials, F64Array offsets, int nx, int ny, int nz) {
    voxsim::Body b;
    b.nx = nx;
    b.ny = ny;
    b.nz = nz;
    b.materials.assign(materials.data(), materials.data() + materials.shape(0));
    b.phase_offsets.assign(offsets.data(), offsets.data() + offsets.shape(0));
    return b;
}

template <class T>
nb::object to_numpy(std::vector<T>&& v, std::initializer_list<size_t> shape) {
    auto* heap = new std::vector<T>(std::move(v));
    nb::capsule owner(heap, [](void* p) noexcept { delete static_cast<std::vector<T>*>(p); });
    return nb::cast(nb::ndarray<nb::numpy, T>(heap->data(), shape, owner));
}

// Per-voxel values (simulator order, `width` per voxel) spread onto the lattice: an array of shape
// (nz, ny, nx, width) in flat site order, NaN where a site is empty.
nb::object to_grid(const std::vector<double>& v, const std::vector<int>& site, size_t nsites, size_t width,
                   size_t frames = 1) {
    const size_t n = site.size();
    std::vector<double> g(frames * nsites * width, std::nan(""));
    for (size_t f = 0; f < frames; ++f) {
        const double* src = v.data() + f * n * width;
        double* dst = g.data() + f * nsites * width;
        for (size_t i = 0; i < n; ++i)
            for (size_t c = 0; c < width; ++c) dst[size_t(site[i]) * width + c] = src[i * width + c];
    }
    return to_numpy(std::move(g), {frames * nsites * width});
}

nb::dict to_dict(voxsim::Result&& r, int nx, int ny, int nz) {
    nb::dict d;
    d["status"] = r.status;
    d["message"] = r.message;
    d["optimal_dt"] = r.optimal_dt;
    d["dt"] = r.dt;
    d["final_time"] = r.final_time;
    d["num_steps"] = r.num_steps;
    d["num_voxels"] = r.num_voxels;
    d["num_bonds"] = r.num_bonds;
    d["free_end"] = r.free_end;
    const size_t n = r.lattice_index.size();
    const size_t nsites = size_t(nx) * size_t(ny) * size_t(nz);
    const size_t rows = r.trace.size() / 4;
    const size_t steps = r.step_free_end.size() / 3;
    d["trace"] = to_numpy(std::move(r.trace), {rows, 4});
    // lattice grids (flat, site order; the Python side reshapes them to (nz, ny, nx, ...) views)
    d["pos_grid"] = to_grid(r.final_pos, r.lattice_index, nsites, 3);
    d["scale_grid"] = to_grid(r.final_scale, r.lattice_index, nsites, 1);
    d["quat_grid"] = to_grid(r.final_quat, r.lattice_index, nsites, 4);
    d["step_free_end"] = to_numpy(std::move(r.step_free_end), {steps, 3});
    const size_t nsc = r.step_num_collisions.size();
    d["step_num_collisions"] = to_numpy(std::move(r.step_num_collisions), {nsc});
    const size_t nms = r.step_max_speed.size();
    d["step_max_speed"] = to_numpy(std::move(r.step_max_speed), {nms});
    d["stopped_at_rest"] = r.stopped_at_rest;
    const size_t p1 = r.pairs_step1.size() / 2, pf = r.pairs_final.size() / 2;
    d["pairs_step1"] = to_numpy(std::move(r.pairs_step1), {p1, 2});
    d["pairs_final"] = to_numpy(std::move(r.pairs_final), {pf, 2});
    if (r.record_every > 0 && n > 0) {
        const size_t frames = r.history.size() / (3 * n);
        d["history_grid"] = to_grid(r.history, r.lattice_index, nsites, 3, frames);
        d["history_frames"] = frames;
    } else {
        d["history_grid"] = nb::none();
    }
    d["lattice_index"] = to_numpy(std::move(r.lattice_index), {n});
    return d;
}

}  // namespace

NB_MODULE(_voxsim, m) {
    m.doc() = "Voxelyze-model engine (C++17); use softcoevo.physics instead of this module.";
    m.def("version", &voxsim::version);
    m.def("simd_width", &voxsim::simd_width);

    nb::class_<voxsim::Material>(m, "Material")
        .def(nb::init<>())
        .def_rw("defined", &voxsim::Material::defined)
        .def_rw("elastic_modulus", &voxsim::Material::elastic_modulus)
        .def_rw("density", &voxsim::Material::density)
        .def_rw("poisson", &voxsim::Material::poisson)
        .def_rw("cte", &voxsim::Material::cte)
        .def_rw("mu_static", &voxsim::Material::mu_static)
        .def_rw("mu_dynamic", &voxsim::Material::mu_dynamic);

    nb::class_<voxsim::Region>(m, "Region")
        .def(nb::init<>())
        .def_rw("x", &voxsim::Region::x)
        .def_rw("y", &voxsim::Region::y)
        .def_rw("z", &voxsim::Region::z)
        .def_rw("dx", &voxsim::Region::dx)
        .def_rw("dy", &voxsim::Region::dy)
        .def_rw("dz", &voxsim::Region::dz)
        .def_rw("dof_fixed", &voxsim::Region::dof_fixed);

    nb::class_<voxsim::Params>(m, "Params")
        .def(nb::init<>())
        .def_rw("lattice_dim", &voxsim::Params::lattice_dim)
        .def_rw("dt_frac", &voxsim::Params::dt_frac)
        .def_rw("bond_damping_z", &voxsim::Params::bond_damping_z)
        .def_rw("col_damping_z", &voxsim::Params::col_damping_z)
        .def_rw("slow_damping_z", &voxsim::Params::slow_damping_z)
        .def_rw("self_collisions", &voxsim::Params::self_collisions)
        .def_rw("col_system", &voxsim::Params::col_system)
        .def_rw("collision_horizon", &voxsim::Params::collision_horizon)
        .def_rw("contact_model", &voxsim::Params::contact_model)
        .def_rw("stop_time", &voxsim::Params::stop_time)
        .def_rw("init_cm_time", &voxsim::Params::init_cm_time)
        .def_rw("actuation_start_time", &voxsim::Params::actuation_start_time)
        .def_rw("temp_enabled", &voxsim::Params::temp_enabled)
        .def_rw("temp_amplitude", &voxsim::Params::temp_amplitude)
        .def_rw("temp_period", &voxsim::Params::temp_period)
        .def_rw("min_temp_fact", &voxsim::Params::min_temp_fact)
        .def_rw("time_between_traces", &voxsim::Params::time_between_traces)
        .def_rw("gravity_enabled", &voxsim::Params::gravity_enabled)
        .def_rw("gravity_acc", &voxsim::Params::gravity_acc)
        .def_rw("floor_enabled", &voxsim::Params::floor_enabled)
        .def_rw("floor_slope_deg", &voxsim::Params::floor_slope_deg)
        .def_rw("fluid_viscosity", &voxsim::Params::fluid_viscosity)
        .def_rw("fluid_density", &voxsim::Params::fluid_density)
        .def_rw("fluid_drag_coefficient", &voxsim::Params::fluid_drag_coefficient)
        .def_rw("expand_only", &voxsim::Params::expand_only)
        .def_rw("contract_only", &voxsim::Params::contract_only)
        .def_rw("regions", &voxsim::Params::regions)
        .def_rw("materials", &voxsim::Params::materials)
        .def_rw("max_steps", &voxsim::Params::max_steps)
        .def_rw("actuation_ramp_time", &voxsim::Params::actuation_ramp_time)
        .def_rw("rest_speed", &voxsim::Params::rest_speed)
        .def_rw("rest_window", &voxsim::Params::rest_window);

    m.def(
        "simulate",
        [](U8Array materials, F64Array offsets, int nx, int ny, int nz, const voxsim::Params& params,
           int64_t record_every) {
            voxsim::Body body = make_body(materials, offsets, nx, ny, nz);
            voxsim::Result r = in_engine([&] { return voxsim::simulate(body, params, record_every); });
            return to_dict(std::move(r), nx, ny, nz);
        },
        "materials"_a, "offsets"_a, "nx"_a, "ny"_a, "nz"_a, "params"_a, "record_every"_a = 0);

    m.def(
        "simulate_many",
        [](std::vector<U8Array> materials, std::vector<F64Array> offsets, std::vector<int> dims,
           const voxsim::Params& params, int threads) {
            if (materials.size() != offsets.size() || dims.size() != 3 * materials.size())
                throw nb::value_error("simulate_many: materials, offsets and dims lengths differ");
            std::vector<voxsim::Body> bodies;
            bodies.reserve(materials.size());
            for (size_t i = 0; i < materials.size(); ++i)
                bodies.push_back(make_body(materials[i], offsets[i], dims[3 * i], dims[3 * i + 1], dims[3 * i + 2]));
            std::vector<voxsim::Result> rs = in_engine([&] { return voxsim::simulate_many(bodies, params, threads); });
            nb::list out;
            for (size_t i = 0; i < rs.size(); ++i)
                out.append(to_dict(std::move(rs[i]), dims[3 * i], dims[3 * i + 1], dims[3 * i + 2]));
            return out;
        },
        "materials"_a, "offsets"_a, "dims"_a, "params"_a, "threads"_a = 1);
}

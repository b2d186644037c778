// nanobind module softcoevo._cppn: exact native evaluation of compiled CPPN programs
// (softcoevo/encoding/native.py). Arguments are copied into C++ data while the GIL is held; the
// evaluation runs with it released.
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/optional.h>
#include <nanobind/stl/pair.h>
#include <nanobind/stl/tuple.h>
#include <nanobind/stl/vector.h>

#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include "activations.hpp"
#include "body.hpp"
#include "genome.hpp"
#include "program.hpp"
#include "substrate.hpp"

namespace nb = nanobind;
using namespace nb::literals;

namespace {

// (num_inputs, act, bias, response, start, src, weight, out): see cppn::Program
using ProgramTuple = std::tuple<int32_t, std::vector<int32_t>, std::vector<double>, std::vector<double>,
                                std::vector<int32_t>, std::vector<int32_t>, std::vector<double>,
                                std::vector<int32_t>>;
using AnyArray = nb::ndarray<nb::ro, nb::ndim<3>, nb::c_contig, nb::device::cpu>;  // read-only views too
using F64In = nb::ndarray<const double, nb::c_contig, nb::device::cpu>;

cppn::Program make_program(ProgramTuple&& t, bool feed_forward, int num_inputs, int num_outputs,
                           const char* what) {
    cppn::Program p;
    std::tie(p.num_inputs, p.act, p.bias, p.response, p.start, p.src, p.weight, p.out) = std::move(t);
    p.validate(feed_forward);
    if ((num_inputs >= 0 && p.num_inputs != num_inputs) ||
        (num_outputs >= 0 && static_cast<int>(p.out.size()) != num_outputs))
        throw std::invalid_argument(std::string("program: a ") + what + " program needs " +
                                    std::to_string(num_inputs) + " inputs and " +
                                    std::to_string(num_outputs) + " outputs");
    return p;
}

template <class T>
nb::ndarray<nb::numpy, T> new_array(std::initializer_list<size_t> shape) {
    size_t n = 1;
    for (size_t s : shape) n *= s;
    T* data = new T[n > 0 ? n : 1];
    nb::capsule owner(data, [](void* p) noexcept { delete[] static_cast<T*>(p); });
    return nb::ndarray<nb::numpy, T>(data, shape, owner);
}

void check_dims(int nx, int ny, int nz) {
    if (nx < 0 || ny < 0 || nz < 0) throw std::invalid_argument("dims: expected non-negative extents");
}

nb::ndarray<nb::numpy, double> feedforward_grid(ProgramTuple program, F64In xs, F64In ys, F64In zs,
                                                std::optional<F64In> extra) {
    if (xs.ndim() != 1 || ys.ndim() != 1 || zs.ndim() != 1)
        throw std::invalid_argument("xs, ys, zs: expected 1-d arrays");
    const size_t nx = xs.shape(0), ny = ys.shape(0), nz = zs.shape(0);
    const int nin = extra ? 4 : 3;
    cppn::Program p = make_program(std::move(program), true, nin, -1, "grid");
    if (extra && (extra->ndim() != 3 || extra->shape(0) != nz || extra->shape(1) != ny || extra->shape(2) != nx))
        throw std::invalid_argument("extra: expected shape (len(zs), len(ys), len(xs))");
    auto out = new_array<double>({p.out.size(), nz, ny, nx});
    double* data = out.data();
    {
        nb::gil_scoped_release release;
        cppn::feedforward_grid(p, xs.data(), int(nx), ys.data(), int(ny), zs.data(), int(nz),
                               extra ? extra->data() : nullptr, data);
    }
    return out;
}

nb::ndarray<nb::numpy, double> recurrent_rows(ProgramTuple program, F64In inputs) {
    cppn::Program p = make_program(std::move(program), false, -1, -1, "recurrent");
    if (inputs.ndim() != 2 || inputs.shape(1) != size_t(p.num_inputs))
        throw std::invalid_argument("inputs: expected shape (T, " + std::to_string(p.num_inputs) + ")");
    const size_t T = inputs.shape(0);
    auto out = new_array<double>({T, p.out.size()});
    double* data = out.data();
    {
        nb::gil_scoped_release release;
        cppn::recurrent_rows(p, inputs.data(), T, data);
    }
    return out;
}

// --- genomes read directly (softcoevo.encoding.decode's fast path) -----------------------------
// Each returns the bodies and the indices of the genomes that read_genome rejected (their
// entries are left unset: the caller decodes those in Python, which also raises the errors).

void check_controller_materials(const std::vector<AnyArray>& materials, size_t& nx, size_t& ny, size_t& nz) {
    for (size_t i = 0; i < materials.size(); ++i) {
        const AnyArray& m = materials[i];
        if (i == 0) {
            nx = m.shape(0), ny = m.shape(1), nz = m.shape(2);
        } else if (m.shape(0) != nx || m.shape(1) != ny || m.shape(2) != nz) {
            throw std::invalid_argument("materials: all arrays must have the same shape");
        }
        if (m.dtype() != nb::dtype<uint8_t>() && m.dtype() != nb::dtype<double>())
            throw nb::type_error("materials: expected uint8 or float64 arrays");
    }
}

std::vector<std::optional<cppn::Program>> read_all(nb::sequence genomes, int n_in, int n_out, bool recurrent,
                                                   nb::dict scalar, nb::dict native_ids) {
    std::vector<std::optional<cppn::Program>> ps;
    const size_t n = nb::len(genomes);
    ps.reserve(n);
    for (size_t i = 0; i < n; ++i)
        ps.push_back(cppn::read_genome(genomes[i].ptr(), n_in, n_out, recurrent, scalar.ptr(), native_ids.ptr()));
    return ps;
}

nb::tuple morphologies_from_genomes(nb::sequence genomes, bool recurrent, std::tuple<int, int, int> dims,
                                    bool shell, double presence, double material, nb::dict scalar,
                                    nb::dict native_ids) {
    auto [nx, ny, nz] = dims;
    check_dims(nx, ny, nz);
    auto ps = read_all(genomes, 3, 2, recurrent, scalar, native_ids);
    auto out = new_array<uint8_t>({ps.size(), size_t(nx), size_t(ny), size_t(nz)});
    const size_t body = size_t(nx) * ny * nz;
    uint8_t* data = out.data();
    nb::list rejected;
    for (size_t i = 0; i < ps.size(); ++i)
        if (!ps[i]) rejected.append(i);
    {
        nb::gil_scoped_release release;
        for (size_t i = 0; i < ps.size(); ++i)
            if (ps[i])
                cppn::decode_morphology(*ps[i], recurrent, nx, ny, nz, shell, presence, material, data + i * body);
    }
    return nb::make_tuple(out, rejected);
}

nb::tuple controllers_from_genomes(nb::sequence genomes, bool recurrent, std::vector<AnyArray> materials,
                                   double clamp, nb::dict scalar, nb::dict native_ids) {
    if (materials.size() != nb::len(genomes))
        throw std::invalid_argument("materials: expected one array per genome");
    size_t nx = 0, ny = 0, nz = 0;
    check_controller_materials(materials, nx, ny, nz);
    auto ps = read_all(genomes, 4, 1, recurrent, scalar, native_ids);
    auto out = new_array<double>({ps.size(), nx, ny, nz});
    const size_t body = nx * ny * nz;
    double* data = out.data();
    nb::list rejected;
    for (size_t i = 0; i < ps.size(); ++i)
        if (!ps[i]) rejected.append(i);
    {
        nb::gil_scoped_release release;
        for (size_t i = 0; i < ps.size(); ++i) {
            if (!ps[i]) continue;
            const AnyArray& m = materials[i];
            if (m.dtype() == nb::dtype<uint8_t>())
                cppn::decode_controller(*ps[i], recurrent, int(nx), int(ny), int(nz),
                                        static_cast<const uint8_t*>(m.data()), clamp, data + i * body);
            else
                cppn::decode_controller(*ps[i], recurrent, int(nx), int(ny), int(nz),
                                        static_cast<const double*>(m.data()), clamp, data + i * body);
        }
    }
    return nb::make_tuple(out, rejected);
}

// One genome: the body, or None when read_genome rejects it.
nb::object morphology_from_genome(nb::handle genome, bool recurrent, std::tuple<int, int, int> dims, bool shell,
                                  double presence, double material, nb::dict scalar, nb::dict native_ids) {
    auto [nx, ny, nz] = dims;
    check_dims(nx, ny, nz);
    auto p = cppn::read_genome(genome.ptr(), 3, 2, recurrent, scalar.ptr(), native_ids.ptr());
    if (!p) return nb::none();
    auto out = new_array<uint8_t>({size_t(nx), size_t(ny), size_t(nz)});
    uint8_t* data = out.data();
    {
        nb::gil_scoped_release release;
        cppn::decode_morphology(*p, recurrent, nx, ny, nz, shell, presence, material, data);
    }
    return nb::cast(out);
}

nb::object controller_from_genome(nb::handle genome, bool recurrent, AnyArray materials, double clamp,
                                  nb::dict scalar, nb::dict native_ids) {
    size_t nx = 0, ny = 0, nz = 0;
    check_controller_materials({materials}, nx, ny, nz);
    auto p = cppn::read_genome(genome.ptr(), 4, 1, recurrent, scalar.ptr(), native_ids.ptr());
    if (!p) return nb::none();
    auto out = new_array<double>({nx, ny, nz});
    double* data = out.data();
    {
        nb::gil_scoped_release release;
        if (materials.dtype() == nb::dtype<uint8_t>())
            cppn::decode_controller(*p, recurrent, int(nx), int(ny), int(nz),
                                    static_cast<const uint8_t*>(materials.data()), clamp, data);
        else
            cppn::decode_controller(*p, recurrent, int(nx), int(ny), int(nz),
                                    static_cast<const double*>(materials.data()), clamp, data);
    }
    return nb::cast(out);
}

// --- HyperNEAT substrates (softcoevo.encoding.hyperneat) ---------------------------------------

// (authors, link_threshold, weight_max, bias_max, hidden activation id, output activation id)
using RulesTuple = std::tuple<bool, double, double, double, int32_t, int32_t>;

struct Substrate {
    cppn::Program program;
    bool authors = false;
};

cppn::SubstrateRules make_rules(const RulesTuple& t) {
    cppn::SubstrateRules r;
    std::tie(r.authors, r.link_threshold, r.weight_max, r.bias_max, r.hidden_act, r.output_act) = t;
    return r;
}

// The substrate a genome paints, or None when read_genome rejects it (the caller then queries
// neat's own network and calls substrate_from_values).
nb::object substrate_from_genome(nb::handle genome, const cppn::SubstrateLayout& layout, const RulesTuple& rules,
                                 nb::dict scalar, nb::dict native_ids) {
    auto p = cppn::read_genome(genome.ptr(), 4, 1, false, scalar.ptr(), native_ids.ptr());
    if (!p) return nb::none();
    const cppn::SubstrateRules r = make_rules(rules);
    const std::vector<double> values = cppn::query_layout(*p, layout);
    return nb::cast(Substrate{cppn::paint_substrate(values.data(), layout, r), r.authors});
}

Substrate substrate_from_values(F64In values, const cppn::SubstrateLayout& layout, const RulesTuple& rules) {
    if (values.ndim() != 1 || values.shape(0) != layout.num_queries())
        throw std::invalid_argument("values: expected one CPPN output per query (" +
                                    std::to_string(layout.num_queries()) + ")");
    const cppn::SubstrateRules r = make_rules(rules);
    return Substrate{cppn::paint_substrate(values.data(), layout, r), r.authors};
}

using U8Body = nb::ndarray<const uint8_t, nb::ndim<3>, nb::c_contig, nb::device::cpu>;
using U8Ids = nb::ndarray<const uint8_t, nb::ndim<1>, nb::c_contig, nb::device::cpu>;

nb::ndarray<nb::numpy, double> substrate_offsets(const Substrate& sub, U8Body materials, std::optional<U8Ids> actuated,
                                                 double clamp) {
    const size_t nx = materials.shape(0), ny = materials.shape(1), nz = materials.shape(2);
    bool flags[256] = {};
    if (actuated)
        for (size_t i = 0; i < actuated->shape(0); ++i) flags[actuated->data()[i]] = true;
    auto out = new_array<double>({nx, ny, nz});
    double* data = out.data();
    {
        nb::gil_scoped_release release;
        cppn::substrate_offsets(sub.program, sub.authors, materials.data(), int(nx), int(ny), int(nz),
                                actuated ? flags : nullptr, clamp, data);
    }
    return out;
}

// Per non-input neuron, its links as (source neuron, weight), in order.
std::vector<std::vector<std::pair<int32_t, double>>> substrate_links(const Substrate& sub) {
    const cppn::Program& p = sub.program;
    std::vector<std::vector<std::pair<int32_t, double>>> out(p.num_nodes());
    for (size_t j = 0; j < p.num_nodes(); ++j)
        for (int32_t l = p.start[j]; l < p.start[j + 1]; ++l) out[j].emplace_back(p.src[l], p.weight[l]);
    return out;
}

}  // namespace

NB_MODULE(_cppn, m) {
    m.doc() = "Exact native evaluation of compiled CPPN programs (neat-python semantics).";
    nb::list names;
    for (const char* n : cppn::kActivationNames) names.append(n);
    m.attr("ACTIVATIONS") = nb::tuple(names);
    m.attr("ZERO") = cppn::kZero;
    m.def("feedforward_grid", &feedforward_grid, "program"_a, "xs"_a, "ys"_a, "zs"_a, "extra"_a = nb::none());
    m.def("recurrent_rows", &recurrent_rows, "program"_a, "inputs"_a);
    m.def("morphology_from_genome", &morphology_from_genome, "genome"_a, "recurrent"_a, "dims"_a, "shell"_a,
          "presence"_a, "material"_a, "scalar"_a, "native_ids"_a);
    m.def("morphologies_from_genomes", &morphologies_from_genomes, "genomes"_a, "recurrent"_a, "dims"_a,
          "shell"_a, "presence"_a, "material"_a, "scalar"_a, "native_ids"_a);
    m.def("controller_from_genome", &controller_from_genome, "genome"_a, "recurrent"_a, "materials"_a,
          "clamp"_a, "scalar"_a, "native_ids"_a);
    m.def("controllers_from_genomes", &controllers_from_genomes, "genomes"_a, "recurrent"_a, "materials"_a,
          "clamp"_a, "scalar"_a, "native_ids"_a);

    nb::class_<cppn::SubstrateLayout>(m, "SubstrateLayout", "Candidate links and bias queries of a HyperNEAT substrate.")
        .def("__init__",
             [](cppn::SubstrateLayout* self, int32_t num_inputs, int32_t num_neurons, std::vector<int32_t> source,
                std::vector<int32_t> target, std::vector<double> link_points, std::vector<double> bias_points) {
                 cppn::SubstrateLayout l{num_inputs, num_neurons, std::move(source), std::move(target),
                                         std::move(link_points), std::move(bias_points)};
                 l.validate();
                 new (self) cppn::SubstrateLayout(std::move(l));
             },
             "num_inputs"_a, "num_neurons"_a, "link_source"_a, "link_target"_a, "link_points"_a, "bias_points"_a)
        .def_prop_ro("num_queries", &cppn::SubstrateLayout::num_queries);
    nb::class_<Substrate>(m, "Substrate", "A painted substrate network (see softcoevo.encoding.hyperneat).")
        .def_prop_ro("biases", [](const Substrate& s) { return s.program.bias; })
        .def_prop_ro("links", &substrate_links)
        .def("offsets", &substrate_offsets, "materials"_a, "actuated"_a = nb::none(), "clamp"_a);
    m.def("substrate_from_genome", &substrate_from_genome, "genome"_a, "layout"_a, "rules"_a, "scalar"_a,
          "native_ids"_a);
    m.def("substrate_from_values", &substrate_from_values, "values"_a, "layout"_a, "rules"_a);
}

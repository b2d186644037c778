#include "substrate.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "activations.hpp"
#include "body.hpp"

namespace cppn {

void SubstrateLayout::validate() const {
    auto fail = [](const std::string& what) { throw std::invalid_argument("substrate layout: " + what); };
    if (num_inputs < 1 || num_neurons <= num_inputs) fail("needs inputs and at least one other neuron");
    const size_t links = link_source.size();
    if (link_target.size() != links || link_points.size() != 4 * links) fail("link arrays differ in length");
    if (bias_points.size() != 4 * static_cast<size_t>(num_neurons - num_inputs)) fail("one bias query per non-input neuron");
    for (size_t l = 0; l < links; ++l) {
        if (link_target[l] < num_inputs || link_target[l] >= num_neurons) fail("link target out of range");
        if (link_source[l] < 0 || link_source[l] >= link_target[l]) fail("a link must read an earlier neuron");
        if (l > 0 && link_target[l] < link_target[l - 1]) fail("links must be grouped by target in order");
    }
}

namespace {

// A CPPN output as a link weight; false: no link. As hyperneat.py documents (and its oracle does).
bool map_weight(double w, const SubstrateRules& r, double& out) {
    if (!std::isfinite(w) || std::fabs(w) <= r.link_threshold) return false;
    if (r.authors) {
        out = w > 1.0 ? 3.0 : (w < -1.0 ? -3.0 : 3.0 * w);
    } else if (std::fabs(w) > 1.0) {
        out = std::copysign(r.weight_max, w);
    } else {
        out = std::copysign((std::fabs(w) - r.link_threshold) / (1.0 - r.link_threshold) * r.weight_max, w);
    }
    return true;
}

double map_bias(double b, const SubstrateRules& r) {
    if (!std::isfinite(b)) return 0.0;
    if (r.authors) return std::fabs(b) > 3.0 ? py_clamp(b, -3.0, 3.0) : 3.0 * b;
    return py_clamp(b, -1.0, 1.0) * r.bias_max;
}

}  // namespace

Program paint_substrate(const double* values, const SubstrateLayout& layout, const SubstrateRules& rules) {
    Program p;
    p.num_inputs = layout.num_inputs;
    const int32_t n_nodes = layout.num_neurons - layout.num_inputs;
    p.start.push_back(0);
    size_t l = 0;
    for (int32_t j = 0; j < n_nodes; ++j) {
        const int32_t target = layout.num_inputs + j;
        for (; l < layout.num_links() && layout.link_target[l] == target; ++l) {
            double w;
            if (map_weight(values[l], rules, w)) {
                p.src.push_back(layout.link_source[l]);
                p.weight.push_back(w);
            }
        }
        p.start.push_back(static_cast<int32_t>(p.src.size()));
        p.act.push_back(j == n_nodes - 1 ? rules.output_act : rules.hidden_act);
        p.bias.push_back(map_bias(values[layout.num_links() + static_cast<size_t>(j)], rules));
        p.response.push_back(1.0);
    }
    p.out.push_back(layout.num_neurons - 1);
    p.validate(true);
    return p;
}

std::vector<double> query_layout(const Program& cppn, const SubstrateLayout& layout) {
    const size_t nl = layout.num_links(), n = layout.num_queries();
    std::vector<double> in(4 * n), out(n);
    for (size_t q = 0; q < n; ++q) {
        const double* pt = q < nl ? &layout.link_points[4 * q] : &layout.bias_points[4 * (q - nl)];
        for (size_t i = 0; i < 4; ++i) in[i * n + q] = pt[i];
    }
    feedforward_points(cppn, in.data(), n, out.data());
    return out;
}

void substrate_offsets(const Program& substrate, bool authors, const uint8_t* materials, int nx, int ny, int nz,
                       const bool* actuated, double clamp, double* offsets) {
    const size_t total = static_cast<size_t>(nx) * ny * nz;
    std::vector<size_t> sites;
    sites.reserve(total);
    for (size_t s = 0; s < total; ++s)
        if (!actuated || actuated[materials[s]]) sites.push_back(s);
    const size_t n = sites.size();
    // Inputs per site: standard, x, y, z scaled to [-1, 1] over the lattice and the material id / 4;
    // authors, raw x and y, the material id on the third neuron and 0.0 on the (unwired) fourth.
    auto unit = [](int i, int len) { return len > 1 ? static_cast<double>(i) * 2.0 / static_cast<double>(len - 1) - 1.0 : 0.0; };
    std::vector<double> in(4 * n), out(n);
    for (size_t t = 0; t < n; ++t) {
        const size_t s = sites[t];
        const int z = static_cast<int>(s % nz), y = static_cast<int>((s / nz) % ny), x = static_cast<int>(s / (static_cast<size_t>(ny) * nz));
        const double m = static_cast<double>(materials[s]);
        if (authors) {
            in[t] = x, in[n + t] = y, in[2 * n + t] = m, in[3 * n + t] = 0.0;
        } else {
            in[t] = unit(x, nx), in[n + t] = unit(y, ny), in[2 * n + t] = unit(z, nz), in[3 * n + t] = m / 4.0;
        }
    }
    feedforward_points(substrate, in.data(), n, out.data());
    std::fill(offsets, offsets + total, 0.0);
    for (size_t t = 0; t < n; ++t) offsets[sites[t]] = clamp_offset(out[t], clamp);
}

}  // namespace cppn

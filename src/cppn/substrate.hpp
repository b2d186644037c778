// HyperNEAT substrates (softcoevo/encoding/hyperneat.py): a 4-input CPPN queried at the substrate's
// candidate links and biases paints a small feed-forward network, which is then evaluated at the
// lattice sites of a body to give their phase offsets.
//
// The geometry (which neuron may link to which, and where each link and bias is queried) is the
// Python module's, handed over once as a SubstrateLayout; this file holds the rules that turn CPPN
// outputs into weights and biases, the sites' inputs, and the evaluation. Every operation repeats
// the Python oracle's (tests/test_encoding_hyperneat.py) in the same order, so that a decode equals
// the per-point construction with neat-python's networks bit for bit.
#pragma once

#include <cstdint>
#include <vector>

#include "program.hpp"

namespace cppn {

struct SubstrateLayout {
    int32_t num_inputs = 0;              // input neurons (slots 0..num_inputs-1)
    int32_t num_neurons = 0;             // all neurons: inputs, hidden, output (the last)
    std::vector<int32_t> link_source;    // per candidate link: source neuron
    std::vector<int32_t> link_target;    // per candidate link: target neuron (non-decreasing)
    std::vector<double> link_points;     // per candidate link: (xA, yA, xB, yB)
    std::vector<double> bias_points;     // per non-input neuron: its bias query (4 values)

    size_t num_links() const { return link_source.size(); }
    size_t num_queries() const { return num_links() + static_cast<size_t>(num_neurons - num_inputs); }
    // Throws std::invalid_argument when the arrays do not describe a feed-forward layout.
    void validate() const;
};

struct SubstrateRules {
    bool authors = false;         // the authors' quirks (weights 3w, their bias rule, their inputs)
    double link_threshold = 0.2;  // |w| <= threshold: no link
    double weight_max = 1.0;
    double bias_max = 1.0;
    int32_t hidden_act = 0;       // activation ids (activations.hpp)
    int32_t output_act = 0;
};

// The substrate network as a Program: inputs are the layout's input neurons, node j is neuron
// num_inputs + j, links in candidate order, response 1.0. `values` holds the CPPN's outputs at the
// layout's queries, links first then biases (num_queries() values).
Program paint_substrate(const double* values, const SubstrateLayout& layout, const SubstrateRules& rules);

// The CPPN's outputs at the layout's queries (a 4-input, 1-output feed-forward program).
std::vector<double> query_layout(const Program& cppn, const SubstrateLayout& layout);

// Phase offsets of the substrate at the sites of a C-order [x][y][z] body: clamped to
// [-clamp, clamp], NaN -> 0.0. With `actuated` (256 flags by material id), only the sites whose
// material actuates are evaluated and the others get 0.0 (the engine reads no other offset).
void substrate_offsets(const Program& substrate, bool authors, const uint8_t* materials, int nx, int ny, int nz,
                       const bool* actuated, double clamp, double* offsets);

}  // namespace cppn

// A CPPN program (genome.cpp reads it from a genome; tests/native_program.py flattens a CompiledGenome) and its
// two evaluators: feed-forward on a grid and recurrent in scan order.
//
// Slots 0..num_inputs-1 hold the inputs; slot num_inputs + j holds node j. Node j's value is
// act(bias + response * s) with s = 0.0 + v[src_0] * w_0 + v[src_1] * w_1 + ... summed left to
// right in the given link order, as Python's sum() over a list of floats (< 3.12) in neat's
// networks. A node whose activation is kZero is never evaluated and stays 0.0 (recurrent
// programs: relevant nodes without an enabled incoming connection, as in RecurrentNetwork).
#pragma once

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <vector>

namespace cppn {

inline constexpr int32_t kZero = -1;

struct Program {
    int32_t num_inputs = 0;
    std::vector<int32_t> act;      // per node: activation id or kZero
    std::vector<double> bias;      // per node
    std::vector<double> response;  // per node
    std::vector<int32_t> start;    // per node + 1: links of node j are [start[j], start[j+1])
    std::vector<int32_t> src;      // per link: source slot
    std::vector<double> weight;    // per link
    std::vector<int32_t> out;      // output slots

    size_t num_nodes() const { return act.size(); }
    size_t num_slots() const { return static_cast<size_t>(num_inputs) + act.size(); }
    // Throws std::invalid_argument when the arrays do not describe a program; with
    // feed_forward, links must read inputs or earlier nodes only.
    void validate(bool feed_forward) const;
};

// Feed-forward outputs on a grid: the inputs are x = xs[i], y = ys[j], z = zs[k] (slots 0, 1, 2)
// and, when extra is given, a fourth input per grid point (slot 3, extra[(k*ny + j)*nx + i]).
// Each node is computed once per combination of the grid axes it depends on (numpy-style
// broadcasting), which changes no value. Writes out[o][(k*ny + j)*nx + i].
void feedforward_grid(const Program& p, const double* xs, int nx, const double* ys, int ny,
                      const double* zs, int nz, const double* extra, double* out);

// Feed-forward outputs at n points given input by input: inputs[i * n + t] is input i at point t;
// writes out[o * n + t]. The same arithmetic as feedforward_grid, point by point.
void feedforward_points(const Program& p, const double* inputs, size_t n, double* out);

// Recurrent (RecurrentNetwork) queries from a zero state, one per row of inputs (T, num_inputs),
// state carried across rows; out is (T, num_outputs).
void recurrent_rows(const Program& p, const double* inputs, size_t T, double* out);

}  // namespace cppn

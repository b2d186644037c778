// Reading a neat-python genome straight into a cppn::Program: the same network that
// softcoevo.encoding.network.compile_genome extracts in Python, without the Python round trip.
#pragma once

#include <Python.h>

#include <optional>

#include "program.hpp"

namespace cppn {

// The program of `genome` (a neat DefaultGenome) for a config with num_inputs inputs (keys -1..)
// and num_outputs outputs (keys 0..): the nodes that feed an output through enabled
// connections, links in genome order; feed-forward programs in topological order, recurrent ones
// with every relevant node (those without an enabled incoming connection as kZero nodes).
// Activation ids come from native_ids[scalar[node.activation]] (the Python function registered
// under the name must be the one the native table reproduces).
//
// Returns nullopt whenever the Python compiler must decide instead: an invalid genome (missing
// output, dangling connection, input out of range), a cycle in a feed-forward program, an
// aggregation other than 'sum', an activation outside the native table, or any attribute that is
// not what neat stores. Never leaves a Python error set. Requires the GIL.
std::optional<Program> read_genome(PyObject* genome, int num_inputs, int num_outputs, bool recurrent,
                                   PyObject* scalar, PyObject* native_ids);

}  // namespace cppn

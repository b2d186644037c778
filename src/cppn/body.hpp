// The authors' decoding rules (softcoevo/encoding/decode.py) on top of the program evaluators:
// bodies are C-order [x][y][z] arrays of shape (nx, ny, nz); queries run in scan order
// z, then y, then x (x fastest).
#pragma once

#include <cmath>
#include <cstdint>

#include "program.hpp"

namespace cppn {

// A CPPN output as a phase offset: np.clip(v, -clamp, clamp) (maximum, then minimum), then NaN -> 0.0.
inline double clamp_offset(double v, double clamp) {
    if (std::isnan(v)) return 0.0;
    const double r = v < -clamp ? -clamp : v;
    return r > clamp ? clamp : r;
}

// Materials of a 3-input, 2-output program: the shell (when shell) is passive (1) and not
// queried; an interior site is empty (0) when |out0| < presence, else passive (1) when
// |out1| < material, else active (3); NaN compares false. Recurrent programs run from a zero
// state over the queried sites in scan order.
void decode_morphology(const Program& p, bool recurrent, int nx, int ny, int nz, bool shell,
                       double presence, double material, uint8_t* body);

// Phase offsets of a 4-input, 1-output program queried at every site with (x, y, z, material):
// clamped to [-clamp, clamp], NaN -> 0.0. Recurrent programs run from a zero state over all
// sites in scan order.
template <class M>
void decode_controller(const Program& p, bool recurrent, int nx, int ny, int nz, const M* materials,
                       double clamp, double* offsets);

}  // namespace cppn

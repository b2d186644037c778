// CPPN activation functions with neat-python 2.0.0's exact semantics (and the project's guarded
// square/cube and the authors' five custom functions, softcoevo/encoding/activations.py).
//
// Each function repeats the Python definition operation by operation: Python's min(b, q) keeps b
// unless q < b and max(b, q) keeps b unless q > b (so NaN gives b), `x if x > 0.0 else 0.0`
// maps NaN and -0.0 to 0.0, and the transcendental calls are glibc's (the ones Python's math
// module and float ** make). The target is built with -fno-builtin-{exp,sin,tanh,log,pow} so that the compiler neither
// folds nor rewrites those calls (pow(z, 2.0) into z * z, exp(-60.0) into a constant), and with
// -ffp-contract=off so that no multiply-add is fused.
#pragma once

#include <math.h>

#include <cstdint>

namespace cppn {

// Ids are the positions in kActivationNames (the Python side maps names to ids through it).
enum Act : int32_t {
    kSigmoid, kTanh, kSin, kGauss, kRelu, kElu, kLelu, kSelu, kSoftplus, kIdentity, kClamped,
    kInv, kLog, kExp, kAbs, kHat, kSquare, kCube, kNegAbs, kNegSquare, kSqrtAbs, kNegSqrtAbs,
    kNegSin, kNumActivations
};

inline constexpr const char* kActivationNames[kNumActivations] = {
    "sigmoid", "tanh", "sin", "gauss", "relu", "elu", "lelu", "selu", "softplus", "identity",
    "clamped", "inv", "log", "exp", "abs", "hat", "square", "cube", "neg_abs", "neg_square",
    "sqrt_abs", "neg_sqrt_abs", "neg_sin"};

inline constexpr double kNegSquareGuard = 5e20;            // authors' neg_square guard
inline constexpr double kNegSinArgCap = 1.1377716103523e307;  // authors' neg_sin cap
inline constexpr double kSeluLam = 1.0507009873554804934193349852946;
inline constexpr double kSeluAlpha = 1.6732632423543772848170429916717;

// max(lo, min(hi, q)) as Python evaluates it.
inline double py_clamp(double q, double lo, double hi) {
    q = (q < hi) ? q : hi;
    return (q > lo) ? q : lo;
}

__attribute__((always_inline)) inline double activate(int32_t id, double z) {
    switch (id) {
        case kSigmoid: return 1.0 / (1.0 + ::exp(-py_clamp(5.0 * z, -60.0, 60.0)));
        case kTanh: return ::tanh(py_clamp(2.5 * z, -60.0, 60.0));
        case kSin: return ::sin(py_clamp(5.0 * z, -60.0, 60.0));
        case kGauss: {
            const double q = py_clamp(z, -3.4, 3.4);
            return ::exp(-5.0 * ::pow(q, 2.0));
        }
        case kRelu: return z > 0.0 ? z : 0.0;
        case kElu: return z > 0.0 ? z : ::exp(z) - 1.0;
        case kLelu: return z > 0.0 ? z : 0.005 * z;
        case kSelu: return z > 0.0 ? kSeluLam * z : kSeluLam * kSeluAlpha * (::exp(z) - 1.0);
        case kSoftplus: return 0.2 * ::log(1.0 + ::exp(py_clamp(5.0 * z, -60.0, 60.0)));
        case kIdentity: return z;
        case kClamped: return py_clamp(z, -1.0, 1.0);
        case kInv: return z == 0.0 ? 0.0 : 1.0 / z;  // Python raises ZeroDivisionError -> 0.0
        case kLog: return ::log(z > 1e-7 ? z : 1e-7);
        case kExp: return ::exp(py_clamp(z, -60.0, 60.0));
        case kAbs: return ::fabs(z);
        case kHat: {
            const double q = 1.0 - ::fabs(z);
            return q > 0.0 ? q : 0.0;
        }
        // float ** int calls pow(); on overflow glibc returns +-inf, which is what the guarded
        // Python versions return instead of raising OverflowError.
        case kSquare: return ::pow(z, 2.0);
        case kCube: return ::pow(z, 3.0);
        case kNegAbs: return -::fabs(z);
        case kNegSquare: return ::fabs(z) > kNegSquareGuard ? -z : -::pow(z, 2.0);
        case kSqrtAbs: return ::sqrt(::fabs(z));
        case kNegSqrtAbs: return -::sqrt(::fabs(z));
        case kNegSin: {
            double q = z;
            if (q > kNegSinArgCap) q = kNegSinArgCap;
            else if (q < -kNegSinArgCap) q = -kNegSinArgCap;
            return -::sin(q);
        }
        default: return NAN;  // unreachable: ids are validated when a program is read
    }
}

}  // namespace cppn

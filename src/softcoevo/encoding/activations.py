"""CPPN activation functions: scalar definitions registered with neat and their numpy twins.

Two families, one name space:

* ``SCALAR[name]`` -- one-argument Python functions on floats, the definitions neat-python's
  networks call. They are neat-python 2.0.0's own built-ins, except ``square`` and ``cube``, which
  are replaced by guarded versions (neat's plain ``z ** 2`` raises OverflowError once a recurrent
  state blows up; ours returns +-inf there and equals neat's value everywhere else), plus the
  authors' five custom functions (study-setup.md section 4). All are module-level functions, so
  genome configs and networks that reference them pickle.
* ``VECTOR[name]`` -- numpy twins of the same definitions for the vectorised feed-forward
  evaluator. They reproduce neat's clamping, scaling and NaN handling (Python's ``min``/``max``
  keep their first argument when compared with NaN, so ``sin(NaN)`` is ``sin(60)``), may
  overwrite their float64 argument, and are meant to run inside ``np.errstate(all="ignore")``
  (as in the evaluator) so that overflow gives +-inf/NaN without warnings. Transcendental
  functions may differ from the scalar ones by a few units in the last place (numpy's SIMD
  ``exp``/``tanh``/``log`` are not glibc's).
* ``EXACT[name]`` -- array forms whose values equal ``SCALAR[name]`` bit for bit: IEEE-exact
  numpy steps (``VECTOR_EXACT`` twins, clamps, +, *, /) around the same libm calls, run with
  ``map(math.f, ...)``. The authors' recurrent mode uses them to vectorise over queries exactly.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable

import numpy as np
from neat import activations as _neat_act

__all__ = [
    "AUTHORS_CUSTOM",
    "EXACT",
    "NEG_SIN_ARG_CAP",
    "NEG_SQUARE_GUARD",
    "SCALAR",
    "VECTOR",
    "VECTOR_EXACT",
    "cube_guarded",
    "neg_abs",
    "neg_sin",
    "neg_sqrt_abs",
    "neg_square",
    "register_activations",
    "sqrt_abs",
    "square_guarded",
]

#: |z| above which the authors' neg_square returns -z instead of -z**2 (their overflow guard).
NEG_SQUARE_GUARD = 5e20
#: Largest |argument| the authors' neg_sin passes to sin (math.sin(inf) raises ValueError).
NEG_SIN_ARG_CAP = 1.1377716103523e307


# ---------------------------------------------------------------------------------------------
# Scalar definitions (the authors' custom bank and the guarded power functions)
# ---------------------------------------------------------------------------------------------
def neg_abs(z: float) -> float:
    """-|z| (authors' custom activation)."""
    return -abs(z)


def neg_square(z: float) -> float:
    """-z**2, or -z when |z| > 5e20 (the authors' overflow guard)."""
    if abs(z) > NEG_SQUARE_GUARD:
        return -z
    return -(z**2)


def sqrt_abs(z: float) -> float:
    """sqrt(|z|) (authors' custom activation)."""
    return math.sqrt(abs(z))


def neg_sqrt_abs(z: float) -> float:
    """-sqrt(|z|) (authors' custom activation)."""
    return -math.sqrt(abs(z))


def neg_sin(z: float) -> float:
    """-sin(z) with z capped to [-1.1377716103523e307, +cap]; no 5x scaling, unlike neat's sin.

    NaN passes through (gives NaN); +-inf are capped, so the function never raises.
    """
    if z > NEG_SIN_ARG_CAP:
        z = NEG_SIN_ARG_CAP
    elif z < -NEG_SIN_ARG_CAP:
        z = -NEG_SIN_ARG_CAP
    return -math.sin(z)


def square_guarded(z: float) -> float:
    """neat's ``z ** 2``, but +inf instead of OverflowError."""
    try:
        return z**2
    except OverflowError:
        return math.inf


def cube_guarded(z: float) -> float:
    """neat's ``z ** 3``, but +-inf (sign of z) instead of OverflowError."""
    try:
        return z**3
    except OverflowError:
        return math.copysign(math.inf, z)


#: The authors' registered custom activations (the bank's unregistered cos/neg_cos/gelu are not).
AUTHORS_CUSTOM: dict[str, Callable[[float], float]] = {
    "neg_abs": neg_abs,
    "neg_square": neg_square,
    "sqrt_abs": sqrt_abs,
    "neg_sqrt_abs": neg_sqrt_abs,
    "neg_sin": neg_sin,
}

#: Every activation name the encoding knows -> the scalar function neat's networks use.
SCALAR: dict[str, Callable[[float], float]] = {
    **_neat_act.ActivationFunctionSet().functions,
    "square": square_guarded,
    "cube": cube_guarded,
    **AUTHORS_CUSTOM,
}


# ---------------------------------------------------------------------------------------------
# numpy twins (call inside np.errstate(all="ignore")). They may overwrite their argument: the
# evaluator passes a scratch array it owns; pass a copy if you need the input afterwards.
# Python's min(b, z) keeps b unless z < b, so NaN gives b: that is np.fmin (NaN-ignoring);
# likewise max(b, z) is np.fmax. Only the sign of a zero result can differ, which no
# activation downstream distinguishes (inv maps both zeros to 0.0).
# ---------------------------------------------------------------------------------------------
def _clip(z: np.ndarray, lo: float, hi: float) -> np.ndarray:
    """Python's max(lo, min(hi, z)) in place: NaN -> hi, as in neat."""
    np.fmin(z, hi, out=z)
    return np.maximum(z, lo, out=z)


def v_sigmoid(z: np.ndarray) -> np.ndarray:
    # exp(-max(-60, min(60, 5z))) == exp(min(60, max(-60, -5z))) exactly, NaN -> exp(-60)
    np.multiply(z, -5.0, out=z)
    np.fmax(z, -60.0, out=z)
    np.minimum(z, 60.0, out=z)
    np.exp(z, out=z)
    np.add(z, 1.0, out=z)
    return np.divide(1.0, z, out=z)


def v_tanh(z: np.ndarray) -> np.ndarray:
    np.multiply(z, 2.5, out=z)
    return np.tanh(_clip(z, -60.0, 60.0), out=z)


def v_sin(z: np.ndarray) -> np.ndarray:
    np.multiply(z, 5.0, out=z)
    return np.sin(_clip(z, -60.0, 60.0), out=z)


def v_gauss(z: np.ndarray) -> np.ndarray:
    _clip(z, -3.4, 3.4)
    np.square(z, out=z)
    np.multiply(z, -5.0, out=z)
    return np.exp(z, out=z)


def v_relu(z: np.ndarray) -> np.ndarray:
    return np.fmax(z, 0.0, out=z)  # z if z > 0 else 0.0 (NaN -> 0.0)


def v_elu(z: np.ndarray) -> np.ndarray:
    return np.where(z > 0.0, z, np.exp(z) - 1)


def v_lelu(z: np.ndarray) -> np.ndarray:
    return np.where(z > 0.0, z, 0.005 * z)


_SELU_LAM = 1.0507009873554804934193349852946
_SELU_ALPHA = 1.6732632423543772848170429916717


def v_selu(z: np.ndarray) -> np.ndarray:
    return np.where(z > 0.0, _SELU_LAM * z, _SELU_LAM * _SELU_ALPHA * (np.exp(z) - 1))


def v_softplus(z: np.ndarray) -> np.ndarray:
    np.multiply(z, 5.0, out=z)
    _clip(z, -60.0, 60.0)
    np.exp(z, out=z)
    np.add(1.0, z, out=z)
    np.log(z, out=z)
    return np.multiply(z, 0.2, out=z)


def v_identity(z: np.ndarray) -> np.ndarray:
    return z


def v_clamped(z: np.ndarray) -> np.ndarray:
    return _clip(z, -1.0, 1.0)


def v_inv(z: np.ndarray) -> np.ndarray:
    # neat: 1/z, and 0.0 where Python raises ZeroDivisionError (z == +-0.0)
    return np.where(z == 0.0, 0.0, 1.0 / z)


def v_log(z: np.ndarray) -> np.ndarray:
    np.fmax(z, 1e-7, out=z)
    return np.log(z, out=z)


def v_exp(z: np.ndarray) -> np.ndarray:
    return np.exp(_clip(z, -60.0, 60.0), out=z)


def v_abs(z: np.ndarray) -> np.ndarray:
    return np.abs(z, out=z)


def v_hat(z: np.ndarray) -> np.ndarray:
    np.abs(z, out=z)
    np.subtract(1.0, z, out=z)
    return np.fmax(z, 0.0, out=z)


def v_square(z: np.ndarray) -> np.ndarray:
    return np.square(z, out=z)


def v_cube(z: np.ndarray) -> np.ndarray:
    return np.power(z, 3.0, out=z)


def v_neg_abs(z: np.ndarray) -> np.ndarray:
    np.abs(z, out=z)
    return np.negative(z, out=z)


def v_neg_square(z: np.ndarray) -> np.ndarray:
    r = np.square(z)
    np.negative(r, out=r)
    if np.fmax.reduce(np.abs(z), axis=None, initial=0.0) > NEG_SQUARE_GUARD:  # rare: the guard
        big = np.abs(z) > NEG_SQUARE_GUARD
        r[big] = -z[big]
    return r


def v_sqrt_abs(z: np.ndarray) -> np.ndarray:
    np.abs(z, out=z)
    return np.sqrt(z, out=z)


def v_neg_sqrt_abs(z: np.ndarray) -> np.ndarray:
    np.abs(z, out=z)
    np.sqrt(z, out=z)
    return np.negative(z, out=z)


def v_neg_sin(z: np.ndarray) -> np.ndarray:
    # cap |z| (NaN passes through, as in the scalar version)
    np.minimum(z, NEG_SIN_ARG_CAP, out=z)
    np.maximum(z, -NEG_SIN_ARG_CAP, out=z)
    np.sin(z, out=z)
    return np.negative(z, out=z)


#: Activation name -> numpy twin (same definitions as SCALAR, elementwise).
VECTOR: dict[str, Callable[[np.ndarray], np.ndarray]] = {
    "sigmoid": v_sigmoid,
    "tanh": v_tanh,
    "sin": v_sin,
    "gauss": v_gauss,
    "relu": v_relu,
    "elu": v_elu,
    "lelu": v_lelu,
    "selu": v_selu,
    "softplus": v_softplus,
    "identity": v_identity,
    "clamped": v_clamped,
    "inv": v_inv,
    "log": v_log,
    "exp": v_exp,
    "abs": v_abs,
    "hat": v_hat,
    "square": v_square,
    "cube": v_cube,
    "neg_abs": v_neg_abs,
    "neg_square": v_neg_square,
    "sqrt_abs": v_sqrt_abs,
    "neg_sqrt_abs": v_neg_sqrt_abs,
    "neg_sin": v_neg_sin,
}

assert set(VECTOR) == set(SCALAR), "every activation needs a scalar and a vector form"

#: Twins built from correctly rounded IEEE operations only (+, *, /, sqrt, abs, comparisons), so
#: their values equal the scalar functions' exactly (up to the sign of a zero), on any machine.
VECTOR_EXACT = frozenset(
    {"identity", "abs", "neg_abs", "sqrt_abs", "neg_sqrt_abs", "clamped", "relu", "lelu", "hat", "inv"}
)


# ---------------------------------------------------------------------------------------------
# Exact array forms: IEEE-exact numpy steps around the very libm calls the scalar functions make
# (map(math.f, ...) runs them at C speed). Values equal SCALAR[name] bit for bit, up to the sign
# of a zero; used where the authors' recurrent mode vectorises over queries.
# ---------------------------------------------------------------------------------------------
def _libm(f: Callable[..., float], z: np.ndarray, *extra: object) -> np.ndarray:
    return np.fromiter(map(f, z.tolist(), *extra), np.float64, z.size).reshape(z.shape)


def _pow_or(z: np.ndarray, p: float, fallback: Callable[[float], float]) -> np.ndarray:
    try:
        return _libm(pow, z, itertools.repeat(p))
    except OverflowError:
        return _libm(fallback, z)


def x_sigmoid(z: np.ndarray) -> np.ndarray:
    z = _clip(5.0 * z, -60.0, 60.0)
    return 1.0 / (1.0 + _libm(math.exp, -z))


def x_tanh(z: np.ndarray) -> np.ndarray:
    return _libm(math.tanh, _clip(2.5 * z, -60.0, 60.0))


def x_sin(z: np.ndarray) -> np.ndarray:
    return _libm(math.sin, _clip(5.0 * z, -60.0, 60.0))


def x_gauss(z: np.ndarray) -> np.ndarray:
    z = _clip(np.array(z, dtype=np.float64), -3.4, 3.4)
    return _libm(math.exp, -5.0 * _libm(pow, z, itertools.repeat(2.0)))


def x_softplus(z: np.ndarray) -> np.ndarray:
    z = _clip(5.0 * z, -60.0, 60.0)
    return 0.2 * _libm(math.log, 1 + _libm(math.exp, z))


def x_exp(z: np.ndarray) -> np.ndarray:
    return _libm(math.exp, _clip(np.array(z, dtype=np.float64), -60.0, 60.0))


def x_log(z: np.ndarray) -> np.ndarray:
    return _libm(math.log, np.fmax(z, 1e-7))


def x_square(z: np.ndarray) -> np.ndarray:
    return _pow_or(z, 2.0, square_guarded)


def x_cube(z: np.ndarray) -> np.ndarray:
    return _pow_or(z, 3.0, cube_guarded)


def x_neg_square(z: np.ndarray) -> np.ndarray:
    big = np.abs(z) > NEG_SQUARE_GUARD
    sq = _libm(pow, np.where(big, 0.0, z), itertools.repeat(2.0))
    return np.where(big, -z, -sq)


def x_neg_sin(z: np.ndarray) -> np.ndarray:
    z = np.minimum(np.maximum(z, -NEG_SIN_ARG_CAP), NEG_SIN_ARG_CAP)
    return -_libm(math.sin, z)


def _scalar_map(name: str) -> Callable[[np.ndarray], np.ndarray]:
    f = SCALAR[name]

    def apply(z: np.ndarray) -> np.ndarray:
        return _libm(f, z)

    apply.__name__ = f"x_{name}"
    return apply


#: Activation name -> array function whose values equal SCALAR[name] exactly.
EXACT: dict[str, Callable[[np.ndarray], np.ndarray]] = {
    **{name: VECTOR[name] for name in VECTOR_EXACT},
    "sigmoid": x_sigmoid,
    "tanh": x_tanh,
    "sin": x_sin,
    "gauss": x_gauss,
    "softplus": x_softplus,
    "exp": x_exp,
    "log": x_log,
    "square": x_square,
    "cube": x_cube,
    "neg_square": x_neg_square,
    "neg_sin": x_neg_sin,
    "elu": _scalar_map("elu"),
    "selu": _scalar_map("selu"),
}
assert set(EXACT) == set(SCALAR)


def register_activations(genome_config: object) -> None:
    """Register the custom and guarded activations on a neat DefaultGenomeConfig.

    Overwrites neat's ``square``/``cube`` with the guarded versions so that neat's own networks
    built from this config never raise OverflowError either.
    """
    if not hasattr(genome_config, "add_activation"):
        raise TypeError(
            f"genome_config must be a neat DefaultGenomeConfig, got {type(genome_config).__name__}"
        )
    for name in ("square", "cube", *AUTHORS_CUSTOM):
        genome_config.add_activation(name, SCALAR[name])

"""The Python definitions of the CPPN activations, registered with every NEAT config.

``SCALAR[name]`` is the one-argument function neat-python's networks call for ``name``: neat-python
2.0.0's own built-ins, except ``square`` and ``cube``, which are replaced by guarded versions (neat's
plain ``z ** 2`` raises OverflowError once a recurrent state blows up; ours returns +-inf there and
equals neat's value everywhere else), plus the authors' five custom functions (study-setup.md
section 4). src/cppn/activations.hpp reproduces each of them bit for bit; the native reader runs a
node in C++ only while ``SCALAR[its activation]`` is still the function C++ reproduces
(``native.NATIVE_IDS``), and neat's networks are the fallback for anything else. All are
module-level functions, so genome configs and networks that reference them pickle.
"""

from __future__ import annotations

import math
from collections.abc import Callable

from neat import activations as _neat_act

__all__ = [
    "AUTHORS_CUSTOM",
    "NEG_SIN_ARG_CAP",
    "NEG_SQUARE_GUARD",
    "SCALAR",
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

#: Every activation name the encoding knows -> the function neat's networks call.
SCALAR: dict[str, Callable[[float], float]] = {
    **_neat_act.ActivationFunctionSet().functions,
    "square": square_guarded,
    "cube": cube_guarded,
    **AUTHORS_CUSTOM,
}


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

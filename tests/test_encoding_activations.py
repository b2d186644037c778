"""The Python activations (softcoevo.encoding.activations) against neat-python's own and hand values."""

from __future__ import annotations

import math
import pickle

import numpy as np
import pytest
from neat import activations as neat_act

from softcoevo.encoding.activations import (
    AUTHORS_CUSTOM,
    SCALAR,
    cube_guarded,
    neg_abs,
    neg_sin,
    neg_sqrt_abs,
    neg_square,
    sqrt_abs,
    square_guarded,
)

SPECIAL = [0.0, -0.0, 1e-300, -1e-300, 5e-324, 1e-7, 0.2, -0.2, 0.5, 1.0, -1.0, 3.4, -3.4, 3.5,
           11.9, 12.0, 12.1, -12.1, 24.0, 59.9, 60.0, 61.0, -61.0, 709.0, 710.0, -745.0, 1e20,
           5e20, 6e20, -6e20, 1e154, -1e155, 1e200, -1e200, 1.7e308, -1.7e308,
           math.inf, -math.inf, math.nan]


def _sample():
    rng = np.random.default_rng(0)
    return SPECIAL + rng.normal(0, 3, 400).tolist() + rng.normal(0, 100, 100).tolist() + \
        (10.0 ** rng.uniform(-10, 300, 100) * rng.choice([-1, 1], 100)).tolist()


def _call(f, z):
    try:
        return f(z)
    except (OverflowError, ValueError) as exc:
        return exc


def test_builtins_are_neats_own_except_guarded_powers():
    stock = neat_act.ActivationFunctionSet().functions
    for name, f in stock.items():
        if name in ("square", "cube"):
            assert SCALAR[name] is not f
        else:
            assert SCALAR[name] is f
    assert set(SCALAR) == set(stock) | set(AUTHORS_CUSTOM)
    assert set(AUTHORS_CUSTOM) == {"neg_abs", "neg_square", "sqrt_abs", "neg_sqrt_abs", "neg_sin"}


def test_guarded_powers_equal_neat_where_neat_is_defined():
    raised = 0
    for z in _sample():
        for mine, theirs, sign in ((square_guarded, neat_act.square_activation, False),
                                   (cube_guarded, neat_act.cube_activation, True)):
            ref = _call(theirs, z)
            got = mine(z)
            if isinstance(ref, OverflowError):
                raised += 1
                assert got == (math.copysign(math.inf, z) if sign else math.inf)
            elif math.isnan(ref):
                assert math.isnan(got)
            else:
                assert got == ref
    assert raised > 10  # the hazard exists for large finite z


def test_authors_custom_values():
    assert neg_abs(-2.5) == -2.5 and neg_abs(3.0) == -3.0
    assert neg_square(3.0) == -9.0 and neg_square(-4.0) == -16.0
    assert neg_square(1e21) == -1e21 and neg_square(-1e21) == 1e21  # the guard returns -z
    assert neg_square(5e20) == -(5e20 ** 2)
    assert sqrt_abs(-16.0) == 4.0 and neg_sqrt_abs(-9.0) == -3.0
    assert neg_sin(math.pi / 2) == -1.0  # no 5x scaling, unlike neat's sin
    assert neat_act.sin_activation(math.pi / 10) == pytest.approx(1.0)
    assert neg_sin(math.inf) == -math.sin(1.1377716103523e307)
    assert neg_sin(-math.inf) == math.sin(1.1377716103523e307)
    assert math.isnan(neg_sin(math.nan))
    for f in AUTHORS_CUSTOM.values():  # never raise
        for z in SPECIAL:
            f(z)


def test_functions_pickle_by_reference():
    for name, f in SCALAR.items():
        assert pickle.loads(pickle.dumps(f)) is f, name

"""Pareto selection on hand-made (fitness, age[, active]) sets, and against a brute-force reference."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from softcoevo.afpo.pareto import dominates, pareto_fronts, pareto_select

FIT = [3.0, 3.0, 2.0, 1.0, 1.0, 0.5]
AGE = [5, 2, 0, 0, 0, 7]
# by hand: 1 dominates 0; 2 dominates 3, 4, 5; 3 and 4 are identical; 0 dominates 5.


def test_fronts_by_hand():
    assert pareto_fronts(FIT, AGE) == [[1, 2], [0, 3, 4], [5]]


def test_select_cuts_last_front_by_fitness_then_age_then_id():
    assert pareto_select(FIT, AGE, [0, 1, 2, 3, 4, 5], 4) == [1, 2, 0, 3]
    # identical objective vectors (3 and 4): the smaller id wins
    assert pareto_select(FIT, AGE, [10, 11, 12, 14, 13, 15], 4) == [1, 2, 0, 4]
    assert pareto_select(FIT, AGE, [0, 1, 2, 3, 4, 5], 2) == [1, 2]
    assert sorted(pareto_select(FIT, AGE, [0, 1, 2, 3, 4, 5], 6)) == [0, 1, 2, 3, 4, 5]


def test_third_objective_active_voxels():
    active = [100, 100, 50, 10, 20, 0]
    # 3 now dominates 4 (fewer active voxels); 5 has the fewest active voxels and joins front 0.
    assert pareto_fronts(FIT, AGE, active=active) == [[1, 2, 3, 5], [0, 4]]
    assert pareto_select(FIT, AGE, list(range(6)), 5, active=active) == [1, 2, 3, 5, 0]


def test_dominates():
    assert dominates(np.array([-3.0, 2.0]), np.array([-3.0, 5.0]))
    assert not dominates(np.array([-1.0, 0.0]), np.array([-1.0, 0.0]))


def test_bad_input():
    with pytest.raises(ValueError, match="unique"):
        pareto_select([1.0, 2.0], [0, 0], [1, 1], 1)
    with pytest.raises(ValueError, match="size"):
        pareto_select([1.0, 2.0], [0, 0], [1, 2], 3)
    with pytest.raises(ValueError, match="finite"):
        pareto_fronts([1.0, float("nan")], [0, 0])


def _brute_fronts(obj):
    remaining = list(range(len(obj)))
    fronts = []
    while remaining:
        front = [i for i in remaining if not any(dominates(obj[j], obj[i]) for j in remaining if j != i)]
        fronts.append(front)
        remaining = [i for i in remaining if i not in front]
    return fronts


@settings(max_examples=60, deadline=None)
@given(
    st.lists(st.tuples(st.integers(0, 5), st.integers(0, 4), st.integers(0, 3)), min_size=1, max_size=25),
    st.booleans(),
    st.data(),
)
def test_matches_brute_force(points, three, data):
    fit = [float(p[0]) for p in points]
    age = [p[1] for p in points]
    active = [p[2] for p in points] if three else None
    cols = [-np.array(fit), np.array(age, float)] + ([np.array(active, float)] if three else [])
    obj = np.stack(cols, axis=1)
    assert pareto_fronts(fit, age, active=active) == _brute_fronts(obj)
    size = data.draw(st.integers(1, len(points)))
    chosen = pareto_select(fit, age, list(range(len(points))), size, active=active)
    assert len(chosen) == size == len(set(chosen))
    assert max(fit[i] for i in chosen) == max(fit)  # the fittest always survives

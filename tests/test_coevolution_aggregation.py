"""Aggregation of collaborator results: hand-computed values and scipy as a second implementation."""

import numpy as np
import pytest
from scipy import stats

from softcoevo.coevolution.aggregation import (
    WEIGHTS,
    aggregate,
    aggregate_rows,
    check_aggregation,
    weighted_k_values,
)


def test_arithmetic_is_the_plain_mean():
    assert aggregate([1.0, 2.0, 4.0], "arithmetic") == pytest.approx(7.0 / 3.0, rel=1e-15)


@pytest.mark.parametrize(
    "values, expected",
    [
        ([5.0], 5.0),                                # k = 1: the value itself
        ([1.0, 3.0], 0.6 * 3 + 0.4 * 1),             # sorted descending, then weighted
        ([0.1, 0.3, 0.2], 0.5 * 0.3 + 0.3 * 0.2 + 0.2 * 0.1),
        ([1.0, 2.0, 3.0, 4.0], 0.6 * 3.5 + 0.4 * 1.5),  # k = 4: pairs (4,3), (2,1) averaged first
        ([6.0, 1.0, 5.0, 2.0, 4.0, 3.0], 0.5 * 5.5 + 0.3 * 3.5 + 0.2 * 1.5),  # k = 6
    ],
)
def test_weighted_hand_computed(values, expected):
    assert aggregate(values, "weighted") == pytest.approx(expected, rel=1e-12)


def test_weighted_k20_pairs_then_ten_weights():
    values = np.arange(20, dtype=float)
    pairs = [(19 + 18) / 2, (17 + 16) / 2, (15 + 14) / 2, (13 + 12) / 2, (11 + 10) / 2,
             (9 + 8) / 2, (7 + 6) / 2, (5 + 4) / 2, (3 + 2) / 2, (1 + 0) / 2]
    w = [0.3, 0.2, 0.15, 0.12, 0.08, 0.05, 0.04, 0.03, 0.02, 0.01]
    assert aggregate(values, "weighted") == pytest.approx(sum(a * b for a, b in zip(w, pairs)), rel=1e-12)


@pytest.mark.parametrize("k", sorted(WEIGHTS))
def test_weight_tables_sum_to_one(k):
    # A constant result vector must aggregate to that constant, which needs normalised weights.
    assert sum(WEIGHTS[k]) == pytest.approx(1.0, abs=1e-12)
    assert aggregate([0.004] * k, "weighted") == pytest.approx(0.004, rel=1e-12)


def test_geometric_and_harmonic_hand_computed():
    assert aggregate([1.0, 4.0], "geometric") == pytest.approx(2.0, rel=1e-14)
    assert aggregate([1.0, 4.0], "harmonic") == pytest.approx(1.6, rel=1e-14)
    # values <= 0 become 1e-5
    assert aggregate([-3.0, 1e-3], "geometric") == pytest.approx(1e-4, rel=1e-12)
    assert aggregate([0.0, 1.0], "harmonic") == pytest.approx(2.0 / (1e5 + 1.0), rel=1e-12)


def test_geometric_and_harmonic_match_scipy():
    rng = np.random.default_rng(5)
    for _ in range(20):
        x = rng.uniform(-0.002, 0.01, size=int(rng.integers(1, 12)))
        p = np.where(x <= 0, 1e-5, x)
        assert aggregate(x, "geometric") == pytest.approx(stats.gmean(p), rel=1e-12)
        assert aggregate(x, "harmonic") == pytest.approx(stats.hmean(p), rel=1e-12)


def test_rows():
    m = np.array([[1.0, 3.0], [2.0, 2.0]])
    np.testing.assert_allclose(aggregate_rows(m, "arithmetic"), [2.0, 2.0])
    np.testing.assert_allclose(aggregate_rows(m, "weighted"), [2.2, 2.0])


def test_bad_input_names_key_and_allowed_values():
    with pytest.raises(ValueError, match="coevolution.aggregation.*'median'.*arithmetic, weighted, geometric, harmonic"):
        check_aggregation("median", 2)
    with pytest.raises(ValueError, match="k=8.*allowed k: 1, 2, 3, 4, 5, 6, 7, 10, 20"):
        aggregate([1.0] * 8, "weighted")
    with pytest.raises(ValueError, match="NaN"):
        aggregate([1.0, float("nan")], "arithmetic")
    assert weighted_k_values() == (1, 2, 3, 4, 5, 6, 7, 10, 20)

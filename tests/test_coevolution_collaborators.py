"""Collaborator choice on hand-made fitness lists, ties included."""

import numpy as np
import pytest

from softcoevo.coevolution.collaborators import (
    check_collaborators,
    choose_collaborators,
    collaborator_count,
    rank_by_fitness,
)

FIT = {5: 0.3, 2: 0.3, 9: 0.1, 1: 0.5, 7: 0.1, 4: 0.2}
# ranking by hand: 1 (0.5), then the tie 2, 5 (0.3) by key, 4 (0.2), then the tie 7, 9 (0.1)


def test_ranking():
    assert rank_by_fitness(FIT) == [1, 2, 5, 4, 7, 9]


@pytest.mark.parametrize(
    "strategy, n, expected",
    [
        ("NF", 1, [1]),
        ("NF", 3, [1, 2, 5]),
        ("NW", 1, [9]),
        ("NW", 3, [9, 7, 4]),
        ("NFW", 1, [1, 9]),
        ("NFW", 2, [1, 9, 2, 7]),
        ("NFW", 3, [1, 9, 2, 7, 5, 4]),
    ],
)
def test_deterministic_strategies(strategy, n, expected):
    assert choose_collaborators(FIT, strategy, n) == expected


def test_all_tied():
    tied = {3: 0.0, 1: 0.0, 2: 0.0, 4: 0.0}
    assert choose_collaborators(tied, "NF", 2) == [1, 2]
    assert choose_collaborators(tied, "NW", 2) == [4, 3]
    assert choose_collaborators(tied, "NFW", 2) == [1, 4, 2, 3]  # best and worst never overlap


def test_dict_order_does_not_matter():
    reordered = dict(reversed(list(FIT.items())))
    for s in ("NF", "NW", "NFW"):
        assert choose_collaborators(reordered, s, 2) == choose_collaborators(FIT, s, 2)


def test_random_draw_matches_numpy_and_is_redrawn():
    keys = sorted(FIT)
    ref = np.random.default_rng(11)
    rng = np.random.default_rng(11)
    seen = set()
    for _ in range(10):
        expected = [keys[i] for i in ref.choice(len(keys), size=3, replace=False)]
        got = choose_collaborators(FIT, "NR", 3, rng=rng)
        assert got == expected
        assert len(set(got)) == 3
        seen.add(tuple(got))
    assert len(seen) > 1  # a new draw every call
    with pytest.raises(TypeError, match="rng"):
        choose_collaborators(FIT, "NR", 2)


def test_counts_and_errors():
    assert collaborator_count("NFW", 3) == 6
    assert collaborator_count("NR", 3) == 3
    with pytest.raises(ValueError, match="strategy.*'XX'.*NF, NW, NFW, NR"):
        check_collaborators("XX", 1, 25)
    with pytest.raises(ValueError, match="n: .*>= 1.*0"):
        check_collaborators("NF", 0, 25)
    with pytest.raises(ValueError, match="2n=26.*population_size is 25.*n <= 12"):
        check_collaborators("NFW", 13, 25)
    with pytest.raises(ValueError, match="n=26.*n <= 25"):
        check_collaborators("NF", 26, 25)
    check_collaborators("NFW", 12, 25)
    with pytest.raises(ValueError, match="finite fitness"):
        choose_collaborators({1: 0.1, 2: float("nan")}, "NF", 1)

"""Choosing the collaborators an evolving population is evaluated with.

All strategies rank the other population by its latest fitness, descending, ties broken by ascending
genome key, so the choice is deterministic whatever the dict order. NF takes the head of that
ranking, NW the tail (worst first), NFW interleaves best1, worst1, best2, worst2, ... (2n
collaborators, as the authors' code), and NR draws n keys without replacement from a numpy Generator.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from softcoevo.coevolution import STRATEGIES


def collaborator_count(strategy: str, n: int) -> int:
    """How many collaborators a strategy uses: n, or 2n for NFW."""
    check_strategy(strategy)
    return 2 * n if strategy == "NFW" else n


def check_strategy(strategy: str) -> None:
    """Raise ValueError for an unknown strategy name, listing the allowed ones."""
    if strategy not in STRATEGIES:
        raise ValueError(f"strategy: unknown collaborator strategy {strategy!r}; allowed values: {', '.join(STRATEGIES)}")


def check_collaborators(strategy: str, n: int, population_size: int) -> None:
    """Validate (strategy, n) against the population size before any simulation runs."""
    check_strategy(strategy)
    if not isinstance(n, (int, np.integer)) or isinstance(n, bool) or n < 1:
        raise ValueError(f"n: the number of collaborators must be an integer >= 1, got {n!r}")
    k = collaborator_count(strategy, int(n))
    if k > population_size:
        need = "2n" if strategy == "NFW" else "n"
        raise ValueError(
            f"n: strategy {strategy} with n={n} needs {need}={k} collaborators but "
            f"coevolution.population_size is {population_size}; allowed: n <= "
            f"{population_size // (2 if strategy == 'NFW' else 1)}"
        )


def rank_by_fitness(fitness: Mapping[int, float]) -> list[int]:
    """Genome keys ordered best first: fitness descending, then key ascending."""
    for key, value in fitness.items():
        if value is None or not np.isfinite(value):
            raise ValueError(f"fitness of genome {key} is {value!r}; every collaborator candidate needs a finite fitness")
    return sorted(fitness, key=lambda k: (-float(fitness[k]), k))


def choose_collaborators(
    fitness: Mapping[int, float], strategy: str, n: int, *, rng: np.random.Generator | None = None
) -> list[int]:
    """Keys of the collaborators, in the order their results are listed.

    ``fitness`` maps genome key -> latest fitness of the other population. ``rng`` is required for NR
    and is advanced by exactly one ``Generator.choice`` call.
    """
    check_collaborators(strategy, n, len(fitness))
    ranked = rank_by_fitness(fitness)
    if strategy == "NF":
        return ranked[:n]
    if strategy == "NW":
        return ranked[::-1][:n]
    if strategy == "NFW":
        best, worst = ranked[:n], ranked[::-1][:n]
        return [k for pair in zip(best, worst) for k in pair]
    if rng is None:
        raise TypeError("choose_collaborators: strategy NR needs rng=numpy.random.Generator")
    keys = sorted(fitness)
    picks = rng.choice(len(keys), size=n, replace=False)
    return [keys[int(i)] for i in picks]

"""Reproducible samples of evolved CPPN genomes for the parity tests and benchmarks/encoding.py (not a test module).

Random initial genomes have no hidden nodes; a few generations of NEAT with random fitness give
genomes with hidden nodes, disabled links and (for recurrent configs) recurrent connections.
"""

from __future__ import annotations

import os
import random

import neat

from softcoevo.encoding.neatconfig import load_neat_config

__all__ = ["evolved_genomes"]


def evolved_genomes(
    config_path: str | os.PathLike[str], *, n: int = 200, generations: int = 20, seed: int = 0
) -> tuple[neat.Config, list[neat.DefaultGenome]]:
    """Run ``generations`` NEAT generations of ``n`` genomes with random fitness in [0, 0.01)
    (the study's fitness range, so reproduction sees the same nearly flat landscape) and return
    (config, final population sorted by genome key).

    Deterministic for a given seed: neat draws from the global ``random`` module, which is
    seeded here (and its previous state restored afterwards).
    """
    if n < 2 or generations < 0:
        raise ValueError(f"n must be >= 2 and generations >= 0, got n={n}, generations={generations}")
    config = load_neat_config(config_path)
    config.pop_size = int(n)
    config.no_fitness_termination = True
    saved = random.getstate()
    try:
        pop = neat.Population(config, seed=seed)
        rng = random.Random(seed + 1)

        def fitness(genomes: list, _config: neat.Config) -> None:
            for _, g in genomes:
                g.fitness = rng.random() * 0.01

        if generations:
            pop.run(fitness, generations)
    finally:
        random.setstate(saved)
    return config, [pop.population[k] for k in sorted(pop.population)]

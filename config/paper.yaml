# The full study with the paper's numbers: 10 seeds x 4 strategies x 5 n values of coevolution
# (200 generations, populations of 25), 10 AFPO runs (200 generations, population 50), and the
# robustness test with 1000 random controllers. About 20 CPU-hours of simulation (see
# `softcoevo estimate --config config/paper.yaml`); docs/workflow.md shows how to run it on one big
# machine or on SLURM.
results_dir: results
threads: 1
physics:
  preset: paper
encoding:
  mode: feedforward
  sam_neat_config: config/neat/morphology.cfg
  controller_neat_config: config/neat/controller.cfg
coevolution:
  strategies: [NF, NW, NFW, NR]
  n_values: [1, 2, 3, 5, 10]
  seeds: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]
  generations: 200
  population_size: 25
  aggregation: arithmetic
  diverged_fitness: 0.0
afpo:
  seeds: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]
  generations: 200
  population_size: 50
  active_voxels_objective: false
robustness:
  n_controllers: 1000
  seed: 2024
  strategy: NF
  published_sams: ../shared/published_sams/catheters.json
stats:
  threshold_voxel_lengths: 0.1
  p_adjust: holm
  alpha: 0.05
  samples: [final, pooled, auc]  # the readings of "all the data collected" (docs/statistics.md)

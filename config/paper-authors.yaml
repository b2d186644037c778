# The paper-scale study with the authors' encoding (issue 11's second arm): the authors' recurrent,
# never-reset CPPNs queried in their scan order (encoding.mode: authors, config/neat/authors/), with
# the paper's numbers otherwise. NF only (the strategy the paper reports as the best) with every n and
# 10 seeds, 10 AFPO runs, the robustness test with 1000 random controllers, statistics and figures.
# Its own results_dir, so that it never mixes with config/paper.yaml's outputs.
results_dir: results/paper-authors
threads: 1
physics:
  preset: paper
encoding:
  mode: authors
  sam_neat_config: config/neat/authors/morphology.cfg
  controller_neat_config: config/neat/authors/controller.cfg
coevolution:
  strategies: [NF]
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

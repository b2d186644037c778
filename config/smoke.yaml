# CI smoke test: every rule of the workflow runs once on tiny inputs (a few minutes at most on two
# cores). Two strategies, two n values, three seeds (the statistics need at least three runs per
# group), one generation, populations of 6, 20 random controllers.
results_dir: results/smoke
threads: 1
coevolution:
  strategies: [NF, NFW]
  n_values: [1, 2]
  seeds: [0, 1, 2]
  generations: 1
  population_size: 6
afpo:
  seeds: [0, 1, 2]
  generations: 2
  population_size: 6
robustness:
  n_controllers: 20
  strategy: NF

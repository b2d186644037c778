# Default study: the paper's shape (4 strategies x 5 n values, AFPO, robustness, statistics, every
# figure) at a size that finishes on a 2-core machine in under 15 minutes: 3 seeds instead of 10,
# 5 generations instead of 200, populations of 20, 100 random controllers instead of 1000.
# Every key not named here takes the schema's default (workflow/schemas/config.schema.yaml);
# config/README.md documents them all.
results_dir: results
threads: 1
coevolution:
  strategies: [NF, NW, NFW, NR]
  n_values: [1, 2, 3, 5, 10]
  seeds: [0, 1, 2]          # three runs per group: the smallest sample Shapiro-Wilk accepts
  generations: 5
  population_size: 20        # the smallest size that admits NFW with n = 10 (2n = 20 collaborators)
afpo:
  seeds: [0, 1, 2]
  generations: 20
  population_size: 20
robustness:
  n_controllers: 100
  seed: 2024
  strategy: NF

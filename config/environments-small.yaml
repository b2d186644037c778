# config/environments.yaml at a size that runs in a few minutes on 2 cores: 3 seeds x 10 generations,
# populations of 10, 100 random controllers. Same presets and tables.
results_dir: results/environments-small
threads: 1
physics:
  preset: paper
coevolution:
  strategies: [NF]
  n_values: [2]
  seeds: [0, 1, 2]
  generations: 10
  population_size: 10
afpo:
  seeds: [0, 1, 2]
  generations: 10
  population_size: 10
robustness:
  n_controllers: 100
  strategy: NF
environments:
  presets: [paper, bench, vessel]
  strategy: NF
  n: 2

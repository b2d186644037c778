# The environment study at paper scale (docs/environment.md): NF n = 2 coevolution, 10 seeds x 200
# generations, populations of 25, evolved in each preset (the paper's vacuum, a bench top, a blood
# vessel); every run's fittest SAM tested in every preset; the fittest SAM of each preset under 1000
# random controllers in every preset; the home-advantage tests (a line of the claims table); the paper's
# AFPO baseline, robustness test and statistics for the vacuum runs. About 3 CPU-hours (the bench's
# 0.5 s of settling makes its runs up to 8x longer; `softcoevo estimate --config config/environments.yaml`).
# A small version for trying it: config/environments-small.yaml.
results_dir: results/environments-study
threads: 1
physics:
  preset: paper
encoding:
  mode: feedforward
  sam_neat_config: config/neat/morphology.cfg
  controller_neat_config: config/neat/controller.cfg
coevolution:
  strategies: [NF]
  n_values: [2]
  seeds: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]
  generations: 200
  population_size: 25
afpo:
  seeds: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]
  generations: 200
  population_size: 50
robustness:
  n_controllers: 1000
  strategy: NF
environments:
  presets: [paper, bench, vessel]
  strategy: NF
  n: 2

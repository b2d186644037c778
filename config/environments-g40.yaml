# The environment study of config/environments.yaml at what one session on 2 cores runs beside the paper
# study: NF n = 2, 10 seeds, 40 generations (not 200), populations of 25; AFPO with 3 seeds x 40
# generations; 1000 random controllers. Published in reproduction/environments-g40.
results_dir: results/environments-g40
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
  generations: 40
  population_size: 25
afpo:
  seeds: [0, 1, 2]
  generations: 40
  population_size: 50
robustness:
  n_controllers: 1000
  strategy: NF
environments:
  presets: [paper, bench, vessel]
  strategy: NF
  n: 2

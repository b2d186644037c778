# A few minutes of HyperNEAT coevolution on 2 cores (the shape of config/hyperneat.yaml: NF with every
# n, AFPO, robustness, statistics, figures; 3 seeds, 10 generations, populations of 20).
results_dir: results/hyperneat-small
threads: 1
encoding:
  controller: hyperneat
  controller_neat_config: config/neat/hyperneat_controller.cfg
coevolution:
  strategies: [NF]
  n_values: [1, 2, 3, 5, 10]
  seeds: [0, 1, 2]
  generations: 10
  population_size: 20
afpo:
  seeds: [0, 1, 2]
  generations: 10
  population_size: 20
robustness:
  n_controllers: 100
  strategy: NF

# The HyperNEAT study of config/hyperneat.yaml restricted to NF n = 2 (what one session on 2 cores runs
# beside the paper study): 10 seeds, 200 generations, populations of 25, 10 AFPO runs with HyperNEAT
# controllers, the robustness test, statistics against the CPPN arm (reproduction/paper).
# The SAM CPPNs are the paper's (feed-forward); only the controllers differ from config/paper.yaml.
# A small version for trying it: config/hyperneat-small.yaml.
results_dir: results/hyperneat-n2
threads: 1
physics:
  preset: paper
encoding:
  mode: feedforward
  controller: hyperneat
  sam_neat_config: config/neat/morphology.cfg
  controller_neat_config: config/neat/hyperneat_controller.cfg
hyperneat:
  substrate: standard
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
stats:
  samples: [final, pooled, auc]
  compare_with: {label: CPPN controllers, results: reproduction/paper}  # the paper-scale CPPN arm

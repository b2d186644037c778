# config/paper-contact.yaml's AFPO with twice the generations (400), beside its NF runs with n = 1: the
# same runs (their best.json, best.vxa and genomes.json are byte-identical to paper-contact's). AFPO's 200
# generations make about half the simulations of an NF run (evidence runs.tsv); this arm asks whether
# AFPO's lower fitness there is its budget. Published in reproduction/paper-contact-afpo400.
results_dir: results/paper-contact-afpo400
threads: 1
physics:
  preset: paper
  contact_model: voxelyze2
encoding:
  mode: feedforward
  sam_neat_config: config/neat/morphology.cfg
  controller_neat_config: config/neat/controller.cfg
coevolution:
  strategies: [NF]
  n_values: [1]
  seeds: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]
  generations: 200
  population_size: 25
  aggregation: arithmetic
  diverged_fitness: 0.0
afpo:
  seeds: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]
  generations: 400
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

# The paper's study (config/paper.yaml, unchanged otherwise) in the contact model of the later Voxelyze
# engines (physics.contact_model: voxelyze2, docs/contact.md): voxels diagonal across an empty site no
# longer touch, so a body rises only by actuation. Published in reproduction/paper-contact.
results_dir: results/paper-contact
threads: 1
physics:
  preset: paper
  contact_model: voxelyze2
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

# The bending task (docs/bend.md): each active voxel holds the strain its controller gives it, the body
# bends to a rest shape, and the fitness reads the free end's slab at rest after 12 s (the paper reads one
# corner after 0.07 s, in which a bar of this material cannot bend). The later Voxelyze contact law.
# NF n = 1, NR n = 1 and AFPO, 10 seeds each. Published in reproduction/bend.
results_dir: results/bend
threads: 1
physics:
  preset: paper
  contact_model: voxelyze2
  actuation: held
  reading: end_rise
  stop_time_s: 12.0
  slow_damping_z: 0.015
  rest_speed_m_s: 1.0e-4
  rest_window_s: 1.0
encoding:
  mode: feedforward
  sam_neat_config: config/neat/morphology.cfg
  controller_neat_config: config/neat/controller.cfg
coevolution:
  strategies: [NF, NR]
  n_values: [1]
  seeds: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]
  generations: 50
  population_size: 25
  aggregation: arithmetic
  diverged_fitness: 0.0
afpo:
  seeds: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]
  generations: 50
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
  samples: [final, pooled, auc]

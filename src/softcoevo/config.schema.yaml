$schema: "https://json-schema.org/draft/2020-12/schema"
title: softcoevo study configuration
description: >
  One file configures the whole study: the Snakemake workflow and every `softcoevo` command read it.
  Every key has a default here; a config file only names what differs.
type: object
additionalProperties: false
properties:
  results_dir:
    type: string
    default: results
    description: Directory that receives every output of the study (git-ignored).
  threads:
    type: integer
    minimum: 1
    maximum: 1024
    default: 1
    description: C++ simulation threads per evolution job (simulate_many). Snakemake's --cores bounds the total.
  physics:
    type: object
    default: {}
    additionalProperties: false
    description: Physics settings; the authors' Voxelyze setup, with optional overrides.
    properties:
      preset:
        type: string
        enum: [paper, bench, vessel]
        default: paper
        description: >
          Base environment (softcoevo.physics.presets, docs/environment.md). paper: the authors' cantilever
          in vacuum. bench: gravity, a floor with dry silicone-on-plastic friction. vessel: net gravity
          after blood's buoyancy, a wet vessel wall, blood's drag. Gravity and the fluid are put into the
          authors' slowed time (their density is 870 times a silicone's); the keys below override a preset's.
      stop_time_s:
        type: number
        exclusiveMinimum: 0
        description: Override of the simulated time in seconds (paper 0.07 s, 22 steps).
      gravity_m_s2:
        type: number
        minimum: 0
        description: Gravity in m/s^2, pulling along -z (9.81 on Earth); absent or 0 means none. docs/environment.md.
      floor:
        type: boolean
        description: A floor under the body (the plane z = x tan(floor_slope_deg)), with contact and friction; absent means none.
      floor_static_friction:
        type: number
        minimum: 0
        description: Static friction coefficient mu_s between every material and the floor (dimensionless; paper materials 1.0).
      floor_kinetic_friction:
        type: number
        minimum: 0
        description: Kinetic friction coefficient mu_k between every material and the floor (dimensionless; paper materials 0.5).
      floor_slope_deg:
        type: number
        exclusiveMinimum: -90
        exclusiveMaximum: 90
        description: Inclination of the floor in degrees (rising with x); absent means 0 (flat).
      fluid_viscosity_pa_s:
        type: number
        minimum: 0
        description: Dynamic viscosity of a fluid at rest around the body, Pa s (linear, Stokes-like drag; blood about 3.5e-3); absent means no fluid.
      fluid_density_kg_m3:
        type: number
        minimum: 0
        description: Density of the fluid, kg/m^3, for the quadratic drag term (blood about 1060); absent means none.
      fluid_drag_coefficient:
        type: number
        minimum: 0
        description: Drag coefficient Cd of the quadratic term (dimensionless; about 1.05 for a cube face-on); absent means none.
      contact_model:
        type: string
        enum: [original, voxelyze2]
        description: >
          Self-collision contact law (docs/contact.md). original: the authors' program's (contact spheres of
          radius 0.75 voxel, so voxels diagonal across an empty site repel at rest). voxelyze2: the later
          Voxelyze engines' (Voxelyze 2, voxcraft-sim: radius 0.625, stiffness 2 E L, damped by the
          collision damping). Absent means original; no schema default, so that a config without it
          records what it recorded before.
      actuation:
        type: string
        enum: [oscillating, held]
        description: >
          How active voxels are driven (docs/bend.md). oscillating: the paper's sinusoid of period 0.25 s,
          each voxel at its phase offset. held: each active voxel holds the strain its offset gives
          (CTE A sin(2 pi offset)) from t = 0, so that the body bends to a rest shape. Absent means oscillating.
      reading:
        type: string
        enum: [corner_rise, end_rise, tip_angle]
        description: >
          What the fitness reads at the end of the run (softcoevo.physics.readings). corner_rise: the paper's,
          the free end's top corner's rise. end_rise: the rise of the free-end slab's centroid (metres).
          tip_angle: the free-end slab's rotation about y, pitch-up positive (radians). Every best SAM
          records all three. Absent means corner_rise.
      slow_damping_z:
        type: number
        minimum: 0
        exclusiveMaximum: 0.14
        description: >
          The model's global damping ratio (SlowDampingZ; paper 0.01). Below 0.14 only: beyond it the model's
          per-step spin factor is negative and the damping drives the body instead of damping it (docs/bend.md).
      rest_speed_m_s:
        type: number
        exclusiveMinimum: 0
        description: >
          Rest, for a reading at rest: every voxel slower than this (m/s) over the last rest_window_s of the
          run. A body not at rest when read gets coevolution.diverged_fitness and is counted (run.json
          counts.n_unsettled, a warning in the log). Absent means no rest rule (the paper's reading).
      rest_window_s:
        type: number
        minimum: 0
        description: Seconds over which rest_speed_m_s must hold (see rest_speed_m_s). Absent means 0 (the last step).
      stop_at_rest:
        type: boolean
        description: >
          End each simulation once the body is at rest (rest_speed_m_s over rest_window_s), before
          stop_time_s: saves steps; a settled body reads the same within 1e-4 (docs/bend.md). Absent means false.
      settle_time_s:
        type: number
        minimum: 0
        description: >
          Seconds the body rests (no actuation, no trace) before the stop_time_s of actuation, so that under
          gravity the fitness is the free end's rise from the rest position it reached, not from the
          unloaded lattice. Absent means 0.
  encoding:
    type: object
    default: {}
    additionalProperties: false
    description: How CPPN genomes become bodies and phase offsets.
    properties:
      mode:
        type: string
        enum: [feedforward, authors]
        default: feedforward
        description: feedforward (stateless CPPNs, the paper's description) or authors (recurrent networks queried in scan order, as the authors' code).
      sam_neat_config:
        type: string
        default: config/neat/morphology.cfg
        description: neat-python config file of the SAM (morphology) population, relative to the working directory.
      controller_neat_config:
        type: string
        default: config/neat/controller.cfg
        description: neat-python config file of the controller population.
      controller:
        type: string
        enum: [cppn, hyperneat]
        description: >
          How a controller genome becomes phase offsets. cppn (absent means cppn): the genome is the
          CPPN queried at every site. hyperneat: the genome is a CPPN that paints a substrate network
          (the hyperneat section), and the substrate gives each site its offset; controller_neat_config
          must then be a 4-input, 1-output CPPN config such as config/neat/hyperneat_controller.cfg.
          No schema default, so that a config without it records what it recorded before.
  hyperneat:
    type: object
    default: {}
    additionalProperties: false
    description: >
      The HyperNEAT substrate of encoding.controller = hyperneat (softcoevo.encoding.hyperneat,
      docs/deviations.md E8): four inputs at y = -1, hidden layers of 5, 3 and 5 neurons at y = 0, 1, 2,
      one output at (0, 3); link weights CPPN(xA, yA, xB, yB).
    properties:
      substrate:
        type: string
        enum: [standard, authors]
        default: standard
        description: standard (four distinct inputs scaled to [-1, 1], bias query (x, y, 0, 0), a CPPN without cycles) or authors (their substrate with its quirks; the ranges and activations below do not apply to it).
      link_threshold:
        type: number
        minimum: 0
        exclusiveMaximum: 1
        default: 0.2
        description: CPPN outputs with |w| at or below it give no link (dimensionless).
      weight_max:
        type: number
        exclusiveMinimum: 0
        default: 1.0
        description: Largest substrate weight; |w| in (threshold, 1] maps linearly onto (0, weight_max].
      bias_max:
        type: number
        exclusiveMinimum: 0
        default: 1.0
        description: Largest substrate bias; the CPPN's bias output, clamped to [-1, 1], times this.
      hidden_activation:
        type: string
        enum: [relu, identity, tanh, sigmoid, sin]
        default: sin
        description: Activation of the hidden neurons (neat-python's definition).
      output_activation:
        type: string
        enum: [relu, identity, tanh, sigmoid, sin]
        default: identity
        description: Activation of the output neuron; identity reaches the whole [-2 pi, 2 pi] offset range (a ReLU output is never negative).
  coevolution:
    type: object
    default: {}
    additionalProperties: false
    description: Cooperative coevolution runs (one job per strategy, n and seed).
    properties:
      strategies:
        type: array
        items: {type: string, enum: [NF, NW, NFW, NR]}
        minItems: 1
        uniqueItems: true
        default: [NF, NW, NFW, NR]
        description: Collaborator strategies (n fittest, n worst, n fittest and n worst, n random).
      n_values:
        type: array
        items: {type: integer, minimum: 1}
        minItems: 1
        uniqueItems: true
        default: [1, 2, 3, 5, 10]
        description: Numbers of collaborators n (NFW uses 2n).
      seeds:
        type: array
        items: {type: integer, minimum: 0}
        minItems: 1
        uniqueItems: true
        default: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]
        description: Random seeds; one run per seed.
      generations:
        type: integer
        minimum: 0
        default: 200
        description: Generations of each population; the loop runs 2*generations+1 half-steps (SAMs first).
      population_size:
        type: integer
        minimum: 2
        default: 25
        description: Size of each population (overrides pop_size of both NEAT configs).
      aggregation:
        type: string
        enum: [arithmetic, weighted, geometric, harmonic]
        default: arithmetic
        description: How an individual's results with its collaborators become its fitness.
      diverged_fitness:
        type: number
        default: 0.0
        description: Fitness (metres) given to a pair whose simulation diverged.
  afpo:
    type: object
    default: {}
    additionalProperties: false
    description: Age-Fitness Pareto Optimisation baseline runs (one job per seed).
    properties:
      seeds:
        type: array
        items: {type: integer, minimum: 0}
        minItems: 1
        uniqueItems: true
        default: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]
        description: Random seeds; one run per seed.
      generations:
        type: integer
        minimum: 0
        default: 200
        description: Generations of AFPO.
      population_size:
        type: integer
        minimum: 2
        default: 50
        description: Population size kept after each Pareto selection.
      active_voxels_objective:
        type: boolean
        default: false
        description: Add a third objective, the number of active voxels (minimised).
  robustness:
    type: object
    default: {}
    additionalProperties: false
    description: The robustness test of the fittest SAMs under random controllers.
    properties:
      n_controllers:
        type: integer
        minimum: 1
        default: 1000
        description: Number K of random phase-offset sets (every site uniform in [-2pi, 2pi] cycles).
      seed:
        type: integer
        minimum: 0
        default: 2024
        description: Seed of the offset sets (the same sets drive every SAM).
      strategy:
        type: string
        enum: [NF, NW, NFW, NR]
        default: NF
        description: Coevolution strategy whose fittest SAM (over all its n and seeds) is tested.
      published_sams:
        type: string
        default: ../shared/published_sams/catheters.json
        description: The authors' published SAMs; when the file exists, their AFPO SAM (catheter_1) is a third arm. Optional.
  methods_robustness:
    type: object
    default: {}
    additionalProperties: false
    description: >
      The robustness of the methods (docs/statistics.md): every run's best SAM (each planned strategy x n,
      and AFPO) under the robustness test's random controllers, so that methods are compared with their
      runs as the unit rather than by one fittest SAM each.
    properties:
      enabled:
        type: boolean
        default: true
        description: Run it (a rule of the workflow, a line of the claims table and a figure).
      n_controllers:
        type: [integer, "null"]
        minimum: 1
        default: null
        description: >
          How many of the robustness test's offset sets drive each body (the first ones of the same draw);
          null means all robustness.n_controllers of them. At most robustness.n_controllers.
      equivalence_margin:
        type: number
        exclusiveMinimum: 0
        default: 0.1
        description: >
          Equivalence margin of the methods' comparison, as a fraction of AFPO's median per-body mean
          displacement_yz: the methods are called equivalent when a two one-sided tests procedure
          (Mann-Whitney, shifted by the margin) rejects a difference of that size at stats.alpha.
  stats:
    type: object
    default: {}
    additionalProperties: false
    description: Statistics and the claims table.
    properties:
      threshold_voxel_lengths:
        type: number
        minimum: 0
        default: 0.1
        description: The paper's displacement threshold, in voxel lengths (0.1 x 0.05 m = 0.005 m).
      p_adjust:
        type: string
        enum: [holm, bonferroni, sidak, holm-sidak, simes-hochberg, hommel, fdr_bh, fdr_by, none]
        default: holm
        description: p-value adjustment of Dunn's post hoc test.
      alpha:
        type: number
        exclusiveMinimum: 0
        exclusiveMaximum: 1
        default: 0.05
        description: Significance level of every test.
      compare_with:
        type: object
        additionalProperties: false
        required: [label, results]
        description: >
          Another study to compare with (e.g. CPPN controllers for a HyperNEAT study): a line of the claims
          table and versus.tsv test, per n of NF, whether this study's final best fitness is higher than
          the other's (Mann-Whitney U, independent runs; Holm across n). Absent: no comparison.
        properties:
          label:
            type: string
            description: Name of the other study in the table, e.g. "CPPN controllers".
          results:
            type: string
            description: Its results directory or published folder (reproduction/...), relative to the working directory.
      samples:
        type: array
        minItems: 1
        uniqueItems: true
        items:
          type: string
          enum: [final, pooled, auc]
        description: >
          Readings of the paper's "all the data collected" under which the n-group claims (normality,
          Dunn ranking) are tested, one verdict column each in summary.md: `final` (one value per run:
          the best-ever fitness at the last generation), `pooled` (every generation's best-ever value of
          every run; pseudo-replicated), `auc` (one value per run: its mean best-ever fitness over
          generations). `final` when listed, else the first one, gives claims.tsv and the table's numbers. Absent means [final]; it
          has no schema default because a filled-in key would change the study config that every
          existing run records in its run.json.
  environments:
    type: object
    additionalProperties: false
    required: [presets]
    description: >
      The environment study (softcoevo.environments, docs/environment.md): coevolution runs of one strategy
      and n, with the coevolution section's settings and seeds, evolved in each preset; then the fittest
      SAM of every run is tested in every preset (evolved-in x tested-in) and the fittest SAM of each
      preset meets robustness.n_controllers random controllers in every preset. The runs of the config's
      own physics.preset are the main study's. Absent: no environment study.
    properties:
      presets:
        type: array
        minItems: 2
        uniqueItems: true
        items:
          type: string
          enum: [paper, bench, vessel]
        description: The environments, evolved in and tested in (softcoevo.physics.presets).
      strategy:
        type: string
        enum: [NF, NW, NFW, NR]
        default: NF
        description: Collaborator strategy of the runs (one of coevolution.strategies).
      n:
        type: integer
        minimum: 1
        default: 2
        description: Number of collaborators of the runs (one of coevolution.n_values).
  resources:
    type: object
    default: {}
    additionalProperties: false
    description: >
      Scheduler hints of the Snakemake workflow (runtime requests of the evolution and robustness
      jobs, in minutes, derived from each job's simulation count). They never change results and
      never trigger reruns; `snakemake --set-resources RULE:runtime=MIN` overrides them.
    properties:
      seconds_per_simulation:
        type: number
        exclusiveMinimum: 0
        default: 0.02
        description: >
          CPU seconds assumed per simulation including decoding and NEAT overhead (measured here:
          about 0.006 s per simulation in whole coevolution jobs, 0.007 s engine-only in
          `softcoevo estimate`'s benchmark); with the safety factor this covers nodes several times
          slower. It is the cost at the paper preset's 0.07 s of simulated time: runtime requests
          scale it by physics.stop_time_s / 0.07 (the step count).
      runtime_safety_factor:
        type: number
        minimum: 1
        default: 3.0
        description: Factor applied to the projected job time before requesting it from the scheduler.
      min_runtime_minutes:
        type: integer
        minimum: 1
        default: 10
        description: Smallest runtime request of any job (minutes).

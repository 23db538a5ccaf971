# yaml-language-server: $schema=../../schemas/study.schema.json
study: ts1-calibrated-platform
description: >
  The second study of a chain (docs/study-format.md "Chaining"): BM1 with the parameters that
  studies/ts1-calibration-bm1.yaml calibrated to TS1's 34 crossings (its calibration.parquet as
  the cases: the chosen v and ξ of each crossing, labelled by case_label), walking on rigid
  ground (the calibrated gait again, bit for bit the chosen candidate) and on a platform
  moving at the crossing's own step frequency with 0.5, 1.0 and 1.5 m/s² (the resonance
  scenarios of Table 21). Run the calibration first, from the repository's root:
  `stride run studies/ts1-calibration-bm1.yaml`, then `stride run
  studies/chain/ts1-calibrated-platform.yaml` (the path below is relative to this file).
seed: 20261218
solver: { dt: 0.001 }

structures:
  ground: { surface: rigid }
  platform:
    surface:
      sine: { acceleration: { grid: [0.5, 1.0, 1.5] }, frequency: { expr: "{cohorts.ts1.step_frequency}" }, phase: 0 }

cohorts:
  ts1:
    mass: 71.7
    step_frequency: 1.7          # placeholders: every case row sets these
    speed: 1.0
    model:
      bipedal: { dof: 1, rest_length: 1.16, leg_stiffness: 19000, damping_ratio: 0.05,
                 attack_angle: 70, initial_conditions: converge,
                 foot_placement: fixed_step_length }

scenarios:
  - { name: rigid, structure: ground, duration: 20.0, transient: 5.0, pedestrians: [{ cohort: ts1 }] }
  - { name: platform, structure: platform, duration: 20.0, transient: 5.0, pedestrians: [{ cohort: ts1 }] }

cases:
  parquet: ../../results/ts1-calibration-bm1/calibration.parquet

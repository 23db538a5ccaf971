# yaml-language-server: $schema=../schemas/study.schema.json
study: ts1-calibration-bm2-nelder-mead
description: >
  The TS1 BM2 calibration of ts1-calibration-bm2.yaml (the same Table A.1 rows, Table 32
  ranges of v, ξ and E0, BM2 with fixed step length, its energy control and converged starts,
  20 s walks, f_s and DLF1 matched to two decimals) with the seeded local optimiser instead of
  10 000 draws: 200 Monte Carlo candidates a row, then Nelder–Mead over v, ξ and E0 (inside
  their ranges) from the three nearest valid ones, at most 800 optimiser runs a row, so at most
  a tenth of the Monte Carlo study's runs. A row stops as soon as it is matched.
seed: 20261218
solver: { dt: 0.001 }

structures:
  ground: { surface: rigid }

cohorts:
  ts1:
    mass: 71.7
    step_frequency: 1.7          # placeholders: every case row sets these
    speed: { uniform: [{ expr: "v_factor_min * v_exp" }, { expr: "v_factor_max * v_exp" }] }
    model:
      bipedal: { dof: 2, rest_length: 1.16, leg_stiffness: 19000,
                 damping_ratio: { uniform: [0.03, 0.13] },
                 energy: { uniform: [{ expr: "e0_factor_min * e0_exp" }, { expr: "e0_factor_max * e0_exp" }] },
                 attack_angle: 70, initial_conditions: converge,
                 foot_placement: fixed_step_length }

scenarios:
  - { name: bm2, structure: ground, duration: 20.0, transient: 5.0, pedestrians: [{ cohort: ts1 }] }

cases:
  csv: cases/table_a1_ts1.csv
  # The ref_ columns are Table A.4's published calibration, carried into calibration.parquet.
  carry: [ref_bm1_v, ref_bm1_xi, ref_bm2_v, ref_bm2_xi, ref_bm2_e0]

calibrate:
  samples: 200
  method: nelder_mead
  nelder_mead: { starts: 3, evaluations: 800, step: 0.05, simplex_tolerance: 1e-4 }
  valid: gait_valid
  targets:
    - { metric: fs, column: cohorts.ts1.step_frequency }
    - { metric: dlf1, column: dlf1_exp }

expect:
  - { scenario: bm2, metric: calibration.matched, value: 34, abs_tol: 4, source: "issue 11: at least 30 of the 34 Table A.1 rows matched to two decimals, with at most a tenth of the Monte Carlo study's runs (measured: 33 of 34 in 7 942 runs)" }

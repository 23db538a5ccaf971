# yaml-language-server: $schema=../schemas/study.schema.json
study: ts1-calibration-bm1-nelder-mead
description: >
  The TS1 BM1 calibration of ts1-calibration-bm1.yaml (the same Table A.1 rows, Table 32
  ranges, BM1 with fixed step length and converged starts, 20 s walks, f_s and DLF1 matched to
  two decimals) with a seeded local optimiser instead of 5 000 draws: 100 Monte Carlo
  candidates a row, then Nelder–Mead over v and ξ (inside their ranges) from the three nearest
  valid ones, at most 400 optimiser runs a row, so at most a tenth of the Monte Carlo study's
  runs. A row stops as soon as it is matched.
seed: 20261217
solver: { dt: 0.001 }

structures:
  ground: { surface: rigid }

cohorts:
  ts1:
    mass: 71.7
    step_frequency: 1.7          # placeholders: every case row sets these
    speed: { uniform: [{ expr: "v_factor_min * v_exp" }, { expr: "v_factor_max * v_exp" }] }
    model:
      bipedal: { dof: 1, rest_length: 1.16, leg_stiffness: 19000,
                 damping_ratio: { uniform: [0.03, 0.13] },
                 attack_angle: 70, initial_conditions: converge,
                 foot_placement: fixed_step_length }

scenarios:
  - { name: bm1, structure: ground, duration: 20.0, transient: 5.0, pedestrians: [{ cohort: ts1 }] }

cases:
  csv: cases/table_a1_ts1.csv
  # As in ts1-calibration-bm1.yaml: the E0 columns are BM2's, the ref_ columns Table A.4's.
  carry: [e0_exp, e0_factor_min, e0_factor_max, ref_bm1_v, ref_bm1_xi, ref_bm2_v, ref_bm2_xi, ref_bm2_e0]

calibrate:
  samples: 100
  method: nelder_mead
  nelder_mead: { starts: 3, evaluations: 400, step: 0.05, simplex_tolerance: 1e-4 }
  valid: gait_valid
  targets:
    - { metric: fs, column: cohorts.ts1.step_frequency }
    - { metric: dlf1, column: dlf1_exp }

expect:
  - { scenario: bm1, metric: calibration.matched, value: 34, abs_tol: 1, source: "issue 11: at least as many rows as the Monte Carlo study (33 of 34 with 5 000 candidates a row), with at most a tenth of its runs" }

# yaml-language-server: $schema=../schemas/study.schema.json
study: ts1-calibration-bm1
description: >
  Calibration of BM1 to the walking tests of test subject TS1 (71.7 kg, Table 20), as the
  thesis does it (Sec. 3.4.1, Fig. 38): for each of the 34 crossings of Table A.1
  (studies/cases/table_a1_ts1.csv: the measured f_s, v, DLF1, L_p, k_leg, θ0 as printed, and
  the Table 32 speed range of the walking scenario) 5 000 candidates draw v from the Table 32
  range (0.80–1.10 v_exp; 0.70–1.10 for fast walking) and ξ from 3–13 %. BM1 walks with fixed
  step length d_s = v / f_s and converged initial conditions on rigid ground; the valid gaits
  (gait_valid) compete on the distance to the measured f_s and DLF1, matched to the printed
  two decimals (|Δ| ≤ 0.005). Another subject: swap the cases file and the body mass.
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
  # Not read by BM1: the E0 columns are BM2's (ts1-calibration-bm2.yaml); the ref_ columns are
  # Table A.4's published calibration, carried into calibration.parquet to compare with.
  carry: [e0_exp, e0_factor_min, e0_factor_max, ref_bm1_v, ref_bm1_xi, ref_bm2_v, ref_bm2_xi, ref_bm2_e0]

calibrate:
  samples: 5000
  method: monte_carlo
  valid: gait_valid
  targets:
    - { metric: fs, column: cohorts.ts1.step_frequency }
    - { metric: dlf1, column: dlf1_exp }

expect:
  - { scenario: bm1, metric: calibration.matched, value: 34, abs_tol: 2, source: "issue 11: at least 32 of the 34 Table A.1 rows matched to two decimals" }

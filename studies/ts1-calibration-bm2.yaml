# yaml-language-server: $schema=../schemas/study.schema.json
study: ts1-calibration-bm2
description: >
  Calibration of BM2 to the walking tests of test subject TS1 (71.7 kg, Table 20), as the
  thesis does it (Sec. 3.4.1, Fig. 38): for each of the 34 crossings of Table A.1
  (studies/cases/table_a1_ts1.csv: the measured f_s, v, DLF1, L_p, k_leg, θ0 and E0 as
  printed, and the Table 32 ranges of the walking scenario) 10 000 candidates draw v from the
  Table 32 range (0.80–1.10 v_exp; 0.70–1.10 for fast walking), ξ from 3–13 % and the target
  energy E0 from 0.95–1.05 E0_exp (0.90–1.10 for fast walking). BM2 walks with fixed step
  length d_s = v / f_s, its energy control holding E0, from converged initial conditions on
  rigid ground; the valid gaits (gait_valid) compete on the distance to the measured f_s and
  DLF1, matched to the printed two decimals (|Δ| ≤ 0.005). Table A.4's published v, ξ and E0
  are carried into calibration.parquet beside ours. Another subject: swap the cases file and
  the body mass.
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
  samples: 10000
  method: monte_carlo
  valid: gait_valid
  targets:
    - { metric: fs, column: cohorts.ts1.step_frequency }
    - { metric: dlf1, column: dlf1_exp }

expect:
  # Monte Carlo at 10 000 candidates a row matches 23 of 34 (measured, seed 20261218), short of
  # the 30 that issue 11 asks for: docs/findings.md says why (f_s matches only in a band of
  # about ±0.2 J of E0). This expectation guards that figure; the issue's 30 is met by
  # ts1-calibration-bm2-nelder-mead.yaml (33 of 34, with 2.3 % of these runs).
  - { scenario: bm2, metric: calibration.matched, value: 23, abs_tol: 3, source: "measured here with 10 000 Monte Carlo candidates a row (issue 11 asks for 30 of 34: missed, docs/findings.md)" }

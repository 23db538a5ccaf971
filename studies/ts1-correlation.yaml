# yaml-language-server: $schema=../schemas/study.schema.json
study: ts1-correlation
description: >
  The experimental-numerical correlation of Section 4.2.1.1 for test subject TS1 (71.7 kg,
  Table 20): BM1 and BM2 on rigid ground with the experimental parameters of each of the 34
  crossings of Table A.1 before calibration (studies/cases/table_a1_ts1_models.csv, from
  data/thesis/tableA1_ts1_precalibration.csv: the measured f_s, v, L_p and k_leg, and each
  model's printed ξ, θ0, ż0 and, for BM2, ẋ0). Both walk with the fixed step length
  d_s = v / f_s (Sec. 4.2.1.1). BM2 takes E0 = the energy of its initial state (Eq. 30;
  within 4.4 J of the printed E0, which itself gives a worse match: docs/findings.md). Each
  run reports its model's DLF1 (pedestrians) and, as the `dlf1_err_pct` column of runs, the
  DLF1 error against the crossing's measured DLF1 as Table A.1 prints it: in percent of the
  measured value, positive when the model overestimates, rounded to a whole percent.
  `stride check` compares each crossing with the table's printed DLF1, error and max force.
seed: 20261218
solver: { dt: 0.001 }

structures:
  ground: { surface: rigid }

cohorts:
  bm1:
    mass: 71.7
    speed: { expr: v_exp }
    step_frequency: { expr: fs_exp }
    model:
      bipedal: { dof: 1, rest_length: 1.16, leg_stiffness: 19000, damping_ratio: 0.03,  # placeholders:
                 attack_angle: 70, vertical_velocity: -0.2,                          # every case row
                 foot_placement: fixed_step_length }                                 # sets these
  bm2:
    mass: 71.7
    speed: { expr: v_exp }
    step_frequency: { expr: fs_exp }
    model:
      bipedal: { dof: 2, rest_length: 1.16, leg_stiffness: 19000, damping_ratio: 0.03,
                 attack_angle: 70, vertical_velocity: -0.2, forward_velocity: 1.3,
                 energy: initial, foot_placement: fixed_step_length }

scenarios:
  - { name: bm1, structure: ground, duration: 20.0, transient: 5.0, pedestrians: [{ cohort: bm1 }] }
  - { name: bm2, structure: ground, duration: 20.0, transient: 5.0, pedestrians: [{ cohort: bm2 }] }

cases:
  csv: cases/table_a1_ts1_models.csv

derived:
  dlf1_err_pct: { pedestrian: 0, expr: "round(100 * (dlf1 - dlf1_exp) / dlf1_exp)" }

# Tolerances. The printed DLF1 has two decimals (±0.005), and so do the inputs it came from
# (θ0 to 0.01°, ż0, ẋ0, v, L_p to 0.01): ±0.01 is one unit of the last printed digit. The
# printed error was computed from the unrounded measured DLF1, which Table A.1 gives to two
# decimals: that alone moves an error by up to ±(1 + err/100)·0.005/DLF1_exp, 2.5–6 points.
# The row counts are what stride reaches (docs/findings.md lists every crossing); a row that
# misses is printed by `stride check` with its value.
expect:
  - { scenario: bm1, pedestrian: 0, metric: dlf1, value: { column: bm1_dlf1 }, abs_tol: 0.01, rows: 28, source: "Table A.1 BM1 DLF1, ±0.01 on ≥ 28 of 34 crossings" }
  - { scenario: bm1, pedestrian: 0, metric: dlf1, value: { column: bm1_dlf1 }, abs_tol: 0.03, rows: 33, source: "Table A.1 BM1 DLF1, ±0.03 on ≥ 33 of 34" }
  - { scenario: bm1, metric: dlf1_err_pct, value: { column: bm1_dlf1_err_pct }, abs_tol: 3, rows: 26, source: "Table A.1 BM1 DLF1 error (%), ±3 points on ≥ 26 of 34" }
  - { scenario: bm1, metric: dlf1_err_pct, value: { column: bm1_dlf1_err_pct }, abs_tol: 12, source: "Table A.1 BM1 DLF1 error (%), ±12 points on every crossing" }
  - { scenario: bm1, metric: dlf1_err_pct, value: 94.41, abs_tol: 1, source: "Table A.1 BM1 DLF1 error, mean of the 34 printed (94.41 %)" }
  - { scenario: bm1, metric: dlf1_err_pct, statistic: min, value: 38, abs_tol: 3, source: "Table A.1 BM1 DLF1 error, smallest printed (slow 1)" }
  - { scenario: bm1, metric: dlf1_err_pct, statistic: max, value: 189, abs_tol: 4, source: "Table A.1 BM1 DLF1 error, largest printed (fast 5)" }
  - { scenario: bm1, pedestrian: 0, metric: grf_max, value: { column: bm1_max_force_n }, rel_tol: 0.02, source: "Table A.1 BM1 max force, ±2 % on every crossing" }
  - { scenario: bm2, pedestrian: 0, metric: dlf1, value: { column: bm2_dlf1 }, abs_tol: 0.01, rows: 22, source: "Table A.1 BM2 DLF1, ±0.01 on ≥ 22 of 34" }
  - { scenario: bm2, pedestrian: 0, metric: dlf1, value: { column: bm2_dlf1 }, abs_tol: 0.03, rows: 32, source: "Table A.1 BM2 DLF1, ±0.03 on ≥ 32 of 34" }
  - { scenario: bm2, metric: dlf1_err_pct, value: { column: bm2_dlf1_err_pct }, abs_tol: 3, rows: 21, source: "Table A.1 BM2 DLF1 error (%), ±3 points on ≥ 21 of 34" }
  - { scenario: bm2, metric: dlf1_err_pct, value: 95.88, abs_tol: 3, source: "Table A.1 BM2 DLF1 error, mean of the 34 printed (95.88 %)" }
  - { scenario: bm2, pedestrian: 0, metric: grf_max, value: { column: bm2_max_force_n }, rel_tol: 0.035, source: "Table A.1 BM2 max force, ±3.5 % on every crossing" }
  - { scenario: bm2, pedestrian: 0, metric: e0, value: { column: bm2_e0_j }, abs_tol: 5, source: "Table A.1 BM2 E0: the initial energy within 5 J of the printed" }

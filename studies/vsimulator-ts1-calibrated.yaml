# yaml-language-server: $schema=../schemas/study.schema.json
study: vsimulator-ts1-calibrated
description: >
  Test subject TS1 (71.7 kg, Table 20) walking on rigid ground with the calibrated BM1 and BM2
  parameters of all 34 crossings of thesis Table A.4 (slow, normal, free, fast). Each row is a
  case (studies/cases/table_a4_ts1.csv, transcribed from data/thesis/tableA4_ts1_calibrated.csv,
  k_leg in N/m and ξ as fractions). BM1 walks at the tabulated v with fixed step length
  d_s = v / f_s (docs/models.md); BM2 starts at the tabulated ẋ0 with E0 = the initial energy
  of Eq. 30 (`energy: initial`; docs/models.md: the printed E0 does not reproduce the gait).
  Published values: target DLF1 and f_s, and the BM1 single-foot max force. The bar is
  32/34 rows for BM1 DLF1, 30/34 for max force, 29/34 for BM2 (f_s and DLF1): a few rows are
  expected to miss, and `stride check` reports them.
seed: 20261213
solver: { dt: 0.001 }

structures:
  ground: { surface: rigid }

cohorts:
  bm1:
    mass: 71.7
    speed: 1.0                 # placeholders: every row of the cases table sets these
    step_frequency: 1.7
    model:
      bipedal: { dof: 1, rest_length: 1.16, leg_stiffness: 19000, damping_ratio: 0.05,
                 attack_angle: 71.5, vertical_velocity: -0.2, foot_placement: fixed_step_length }
  bm2:
    mass: 71.7
    speed: 1.0
    step_frequency: 1.7
    model:
      bipedal: { dof: 2, rest_length: 1.16, leg_stiffness: 19000, damping_ratio: 0.05,
                 attack_angle: 71.5, vertical_velocity: -0.2, forward_velocity: 1.1,
                 energy: initial, foot_placement: fixed_step_length }

scenarios:
  - { name: bm1, structure: ground, duration: 20.0, transient: 5.0, pedestrians: [{ cohort: bm1 }] }
  - { name: bm2, structure: ground, duration: 20.0, transient: 5.0, pedestrians: [{ cohort: bm2 }] }

cases:
  csv: cases/table_a4_ts1.csv

expect:
  - { scenario: bm1, case: "A.4 slow 1", pedestrian: 0, metric: dlf1, value: 0.22, abs_tol: 0.02, source: "Table A.4 target DLF1" }
  - { scenario: bm1, case: "A.4 slow 1", pedestrian: 0, metric: grf_max, value: 699.31, rel_tol: 0.03, source: "Table A.4 BM1 max force" }
  - { scenario: bm2, case: "A.4 slow 1", pedestrian: 0, metric: fs, value: 1.73, abs_tol: 0.04, source: "Table A.4 target fs" }
  - { scenario: bm2, case: "A.4 slow 1", pedestrian: 0, metric: dlf1, value: 0.22, abs_tol: 0.02, source: "Table A.4 target DLF1" }
  - { scenario: bm1, case: "A.4 slow 2", pedestrian: 0, metric: dlf1, value: 0.20, abs_tol: 0.02, source: "Table A.4 target DLF1" }
  - { scenario: bm1, case: "A.4 slow 2", pedestrian: 0, metric: grf_max, value: 720.92, rel_tol: 0.03, source: "Table A.4 BM1 max force" }
  - { scenario: bm2, case: "A.4 slow 2", pedestrian: 0, metric: fs, value: 1.59, abs_tol: 0.04, source: "Table A.4 target fs" }
  - { scenario: bm2, case: "A.4 slow 2", pedestrian: 0, metric: dlf1, value: 0.20, abs_tol: 0.02, source: "Table A.4 target DLF1" }
  - { scenario: bm1, case: "A.4 slow 3", pedestrian: 0, metric: dlf1, value: 0.19, abs_tol: 0.02, source: "Table A.4 target DLF1" }
  - { scenario: bm1, case: "A.4 slow 3", pedestrian: 0, metric: grf_max, value: 724.58, rel_tol: 0.03, source: "Table A.4 BM1 max force" }
  - { scenario: bm2, case: "A.4 slow 3", pedestrian: 0, metric: fs, value: 1.64, abs_tol: 0.04, source: "Table A.4 target fs" }
  - { scenario: bm2, case: "A.4 slow 3", pedestrian: 0, metric: dlf1, value: 0.19, abs_tol: 0.02, source: "Table A.4 target DLF1" }
  - { scenario: bm1, case: "A.4 slow 4", pedestrian: 0, metric: dlf1, value: 0.19, abs_tol: 0.02, source: "Table A.4 target DLF1" }
  - { scenario: bm1, case: "A.4 slow 4", pedestrian: 0, metric: grf_max, value: 697.42, rel_tol: 0.03, source: "Table A.4 BM1 max force" }
  - { scenario: bm2, case: "A.4 slow 4", pedestrian: 0, metric: fs, value: 1.61, abs_tol: 0.04, source: "Table A.4 target fs" }
  - { scenario: bm2, case: "A.4 slow 4", pedestrian: 0, metric: dlf1, value: 0.19, abs_tol: 0.02, source: "Table A.4 target DLF1" }
  - { scenario: bm1, case: "A.4 slow 5", pedestrian: 0, metric: dlf1, value: 0.17, abs_tol: 0.02, source: "Table A.4 target DLF1" }
  - { scenario: bm1, case: "A.4 slow 5", pedestrian: 0, metric: grf_max, value: 678.41, rel_tol: 0.03, source: "Table A.4 BM1 max force" }
  - { scenario: bm2, case: "A.4 slow 5", pedestrian: 0, metric: fs, value: 1.59, abs_tol: 0.04, source: "Table A.4 target fs" }
  - { scenario: bm2, case: "A.4 slow 5", pedestrian: 0, metric: dlf1, value: 0.17, abs_tol: 0.02, source: "Table A.4 target DLF1" }
  - { scenario: bm1, case: "A.4 slow 6", pedestrian: 0, metric: dlf1, value: 0.19, abs_tol: 0.02, source: "Table A.4 target DLF1" }
  - { scenario: bm1, case: "A.4 slow 6", pedestrian: 0, metric: grf_max, value: 677.47, rel_tol: 0.03, source: "Table A.4 BM1 max force" }
  - { scenario: bm2, case: "A.4 slow 6", pedestrian: 0, metric: fs, value: 1.64, abs_tol: 0.04, source: "Table A.4 target fs" }
  - { scenario: bm2, case: "A.4 slow 6", pedestrian: 0, metric: dlf1, value: 0.19, abs_tol: 0.02, source: "Table A.4 target DLF1" }
  - { scenario: bm1, case: "A.4 slow 7", pedestrian: 0, metric: dlf1, value: 0.16, abs_tol: 0.02, source: "Table A.4 target DLF1" }
  - { scenario: bm1, case: "A.4 slow 7", pedestrian: 0, metric: grf_max, value: 672.55, rel_tol: 0.03, source: "Table A.4 BM1 max force" }
  - { scenario: bm2, case: "A.4 slow 7", pedestrian: 0, metric: fs, value: 1.58, abs_tol: 0.04, source: "Table A.4 target fs" }
  - { scenario: bm2, case: "A.4 slow 7", pedestrian: 0, metric: dlf1, value: 0.16, abs_tol: 0.02, source: "Table A.4 target DLF1" }
  - { scenario: bm1, case: "A.4 slow 8", pedestrian: 0, metric: dlf1, value: 0.15, abs_tol: 0.02, source: "Table A.4 target DLF1" }
  - { scenario: bm1, case: "A.4 slow 8", pedestrian: 0, metric: grf_max, value: 658.93, rel_tol: 0.03, source: "Table A.4 BM1 max force" }
  - { scenario: bm2, case: "A.4 slow 8", pedestrian: 0, metric: fs, value: 1.61, abs_tol: 0.04, source: "Table A.4 target fs" }
  - { scenario: bm2, case: "A.4 slow 8", pedestrian: 0, metric: dlf1, value: 0.15, abs_tol: 0.02, source: "Table A.4 target DLF1" }
  - { scenario: bm1, case: "A.4 normal 1", pedestrian: 0, metric: dlf1, value: 0.33, abs_tol: 0.02, source: "Table A.4 target DLF1" }
  - { scenario: bm1, case: "A.4 normal 1", pedestrian: 0, metric: grf_max, value: 775.64, rel_tol: 0.03, source: "Table A.4 BM1 max force" }
  - { scenario: bm2, case: "A.4 normal 1", pedestrian: 0, metric: fs, value: 1.83, abs_tol: 0.04, source: "Table A.4 target fs" }
  - { scenario: bm2, case: "A.4 normal 1", pedestrian: 0, metric: dlf1, value: 0.33, abs_tol: 0.02, source: "Table A.4 target DLF1" }
  - { scenario: bm1, case: "A.4 normal 2", pedestrian: 0, metric: dlf1, value: 0.28, abs_tol: 0.02, source: "Table A.4 target DLF1" }
  - { scenario: bm1, case: "A.4 normal 2", pedestrian: 0, metric: grf_max, value: 770.16, rel_tol: 0.03, source: "Table A.4 BM1 max force" }
  - { scenario: bm2, case: "A.4 normal 2", pedestrian: 0, metric: fs, value: 1.75, abs_tol: 0.04, source: "Table A.4 target fs" }
  - { scenario: bm2, case: "A.4 normal 2", pedestrian: 0, metric: dlf1, value: 0.28, abs_tol: 0.02, source: "Table A.4 target DLF1" }
  - { scenario: bm1, case: "A.4 normal 3", pedestrian: 0, metric: dlf1, value: 0.27, abs_tol: 0.02, source: "Table A.4 target DLF1" }
  - { scenario: bm1, case: "A.4 normal 3", pedestrian: 0, metric: grf_max, value: 735.08, rel_tol: 0.03, source: "Table A.4 BM1 max force" }
  - { scenario: bm2, case: "A.4 normal 3", pedestrian: 0, metric: fs, value: 1.75, abs_tol: 0.04, source: "Table A.4 target fs" }
  - { scenario: bm2, case: "A.4 normal 3", pedestrian: 0, metric: dlf1, value: 0.27, abs_tol: 0.02, source: "Table A.4 target DLF1" }
  - { scenario: bm1, case: "A.4 normal 4", pedestrian: 0, metric: dlf1, value: 0.29, abs_tol: 0.02, source: "Table A.4 target DLF1" }
  - { scenario: bm1, case: "A.4 normal 4", pedestrian: 0, metric: grf_max, value: 720.33, rel_tol: 0.03, source: "Table A.4 BM1 max force" }
  - { scenario: bm2, case: "A.4 normal 4", pedestrian: 0, metric: fs, value: 1.79, abs_tol: 0.04, source: "Table A.4 target fs" }
  - { scenario: bm2, case: "A.4 normal 4", pedestrian: 0, metric: dlf1, value: 0.29, abs_tol: 0.02, source: "Table A.4 target DLF1" }
  - { scenario: bm1, case: "A.4 normal 5", pedestrian: 0, metric: dlf1, value: 0.30, abs_tol: 0.02, source: "Table A.4 target DLF1" }
  - { scenario: bm1, case: "A.4 normal 5", pedestrian: 0, metric: grf_max, value: 767.11, rel_tol: 0.03, source: "Table A.4 BM1 max force" }
  - { scenario: bm2, case: "A.4 normal 5", pedestrian: 0, metric: fs, value: 1.83, abs_tol: 0.04, source: "Table A.4 target fs" }
  - { scenario: bm2, case: "A.4 normal 5", pedestrian: 0, metric: dlf1, value: 0.30, abs_tol: 0.02, source: "Table A.4 target DLF1" }
  - { scenario: bm1, case: "A.4 normal 6", pedestrian: 0, metric: dlf1, value: 0.30, abs_tol: 0.02, source: "Table A.4 target DLF1" }
  - { scenario: bm1, case: "A.4 normal 6", pedestrian: 0, metric: grf_max, value: 718.62, rel_tol: 0.03, source: "Table A.4 BM1 max force" }
  - { scenario: bm2, case: "A.4 normal 6", pedestrian: 0, metric: fs, value: 1.87, abs_tol: 0.04, source: "Table A.4 target fs" }
  - { scenario: bm2, case: "A.4 normal 6", pedestrian: 0, metric: dlf1, value: 0.30, abs_tol: 0.02, source: "Table A.4 target DLF1" }
  - { scenario: bm1, case: "A.4 normal 7", pedestrian: 0, metric: dlf1, value: 0.25, abs_tol: 0.02, source: "Table A.4 target DLF1" }
  - { scenario: bm1, case: "A.4 normal 7", pedestrian: 0, metric: grf_max, value: 711.89, rel_tol: 0.03, source: "Table A.4 BM1 max force" }
  - { scenario: bm2, case: "A.4 normal 7", pedestrian: 0, metric: fs, value: 1.84, abs_tol: 0.04, source: "Table A.4 target fs" }
  - { scenario: bm2, case: "A.4 normal 7", pedestrian: 0, metric: dlf1, value: 0.25, abs_tol: 0.02, source: "Table A.4 target DLF1" }
  - { scenario: bm1, case: "A.4 normal 8", pedestrian: 0, metric: dlf1, value: 0.27, abs_tol: 0.02, source: "Table A.4 target DLF1" }
  - { scenario: bm1, case: "A.4 normal 8", pedestrian: 0, metric: grf_max, value: 743.19, rel_tol: 0.03, source: "Table A.4 BM1 max force" }
  - { scenario: bm2, case: "A.4 normal 8", pedestrian: 0, metric: fs, value: 1.83, abs_tol: 0.04, source: "Table A.4 target fs" }
  - { scenario: bm2, case: "A.4 normal 8", pedestrian: 0, metric: dlf1, value: 0.27, abs_tol: 0.02, source: "Table A.4 target DLF1" }
  - { scenario: bm1, case: "A.4 free 1", pedestrian: 0, metric: dlf1, value: 0.31, abs_tol: 0.02, source: "Table A.4 target DLF1" }
  - { scenario: bm1, case: "A.4 free 1", pedestrian: 0, metric: grf_max, value: 772.54, rel_tol: 0.03, source: "Table A.4 BM1 max force" }
  - { scenario: bm2, case: "A.4 free 1", pedestrian: 0, metric: fs, value: 1.79, abs_tol: 0.04, source: "Table A.4 target fs" }
  - { scenario: bm2, case: "A.4 free 1", pedestrian: 0, metric: dlf1, value: 0.31, abs_tol: 0.02, source: "Table A.4 target DLF1" }
  - { scenario: bm1, case: "A.4 free 2", pedestrian: 0, metric: dlf1, value: 0.25, abs_tol: 0.02, source: "Table A.4 target DLF1" }
  - { scenario: bm1, case: "A.4 free 2", pedestrian: 0, metric: grf_max, value: 706.12, rel_tol: 0.03, source: "Table A.4 BM1 max force" }
  - { scenario: bm2, case: "A.4 free 2", pedestrian: 0, metric: fs, value: 1.72, abs_tol: 0.04, source: "Table A.4 target fs" }
  - { scenario: bm2, case: "A.4 free 2", pedestrian: 0, metric: dlf1, value: 0.25, abs_tol: 0.02, source: "Table A.4 target DLF1" }
  - { scenario: bm1, case: "A.4 free 3", pedestrian: 0, metric: dlf1, value: 0.29, abs_tol: 0.02, source: "Table A.4 target DLF1" }
  - { scenario: bm1, case: "A.4 free 3", pedestrian: 0, metric: grf_max, value: 768.06, rel_tol: 0.03, source: "Table A.4 BM1 max force" }
  - { scenario: bm2, case: "A.4 free 3", pedestrian: 0, metric: fs, value: 1.73, abs_tol: 0.04, source: "Table A.4 target fs" }
  - { scenario: bm2, case: "A.4 free 3", pedestrian: 0, metric: dlf1, value: 0.29, abs_tol: 0.02, source: "Table A.4 target DLF1" }
  - { scenario: bm1, case: "A.4 free 4", pedestrian: 0, metric: dlf1, value: 0.26, abs_tol: 0.02, source: "Table A.4 target DLF1" }
  - { scenario: bm1, case: "A.4 free 4", pedestrian: 0, metric: grf_max, value: 721.88, rel_tol: 0.03, source: "Table A.4 BM1 max force" }
  - { scenario: bm2, case: "A.4 free 4", pedestrian: 0, metric: fs, value: 1.71, abs_tol: 0.04, source: "Table A.4 target fs" }
  - { scenario: bm2, case: "A.4 free 4", pedestrian: 0, metric: dlf1, value: 0.26, abs_tol: 0.02, source: "Table A.4 target DLF1" }
  - { scenario: bm1, case: "A.4 free 5", pedestrian: 0, metric: dlf1, value: 0.24, abs_tol: 0.02, source: "Table A.4 target DLF1" }
  - { scenario: bm1, case: "A.4 free 5", pedestrian: 0, metric: grf_max, value: 726.60, rel_tol: 0.03, source: "Table A.4 BM1 max force" }
  - { scenario: bm2, case: "A.4 free 5", pedestrian: 0, metric: fs, value: 1.71, abs_tol: 0.04, source: "Table A.4 target fs" }
  - { scenario: bm2, case: "A.4 free 5", pedestrian: 0, metric: dlf1, value: 0.24, abs_tol: 0.02, source: "Table A.4 target DLF1" }
  - { scenario: bm1, case: "A.4 free 6", pedestrian: 0, metric: dlf1, value: 0.24, abs_tol: 0.02, source: "Table A.4 target DLF1" }
  - { scenario: bm1, case: "A.4 free 6", pedestrian: 0, metric: grf_max, value: 731.57, rel_tol: 0.03, source: "Table A.4 BM1 max force" }
  - { scenario: bm2, case: "A.4 free 6", pedestrian: 0, metric: fs, value: 1.73, abs_tol: 0.04, source: "Table A.4 target fs" }
  - { scenario: bm2, case: "A.4 free 6", pedestrian: 0, metric: dlf1, value: 0.24, abs_tol: 0.02, source: "Table A.4 target DLF1" }
  - { scenario: bm1, case: "A.4 free 7", pedestrian: 0, metric: dlf1, value: 0.24, abs_tol: 0.02, source: "Table A.4 target DLF1" }
  - { scenario: bm1, case: "A.4 free 7", pedestrian: 0, metric: grf_max, value: 702.99, rel_tol: 0.03, source: "Table A.4 BM1 max force" }
  - { scenario: bm2, case: "A.4 free 7", pedestrian: 0, metric: fs, value: 1.72, abs_tol: 0.04, source: "Table A.4 target fs" }
  - { scenario: bm2, case: "A.4 free 7", pedestrian: 0, metric: dlf1, value: 0.24, abs_tol: 0.02, source: "Table A.4 target DLF1" }
  - { scenario: bm1, case: "A.4 free 8", pedestrian: 0, metric: dlf1, value: 0.26, abs_tol: 0.02, source: "Table A.4 target DLF1" }
  - { scenario: bm1, case: "A.4 free 8", pedestrian: 0, metric: grf_max, value: 762.57, rel_tol: 0.03, source: "Table A.4 BM1 max force" }
  - { scenario: bm2, case: "A.4 free 8", pedestrian: 0, metric: fs, value: 1.71, abs_tol: 0.04, source: "Table A.4 target fs" }
  - { scenario: bm2, case: "A.4 free 8", pedestrian: 0, metric: dlf1, value: 0.26, abs_tol: 0.02, source: "Table A.4 target DLF1" }
  - { scenario: bm1, case: "A.4 fast 1", pedestrian: 0, metric: dlf1, value: 0.42, abs_tol: 0.02, source: "Table A.4 target DLF1" }
  - { scenario: bm1, case: "A.4 fast 1", pedestrian: 0, metric: grf_max, value: 858.80, rel_tol: 0.03, source: "Table A.4 BM1 max force" }
  - { scenario: bm2, case: "A.4 fast 1", pedestrian: 0, metric: fs, value: 2.03, abs_tol: 0.04, source: "Table A.4 target fs" }
  - { scenario: bm2, case: "A.4 fast 1", pedestrian: 0, metric: dlf1, value: 0.42, abs_tol: 0.02, source: "Table A.4 target DLF1" }
  - { scenario: bm1, case: "A.4 fast 2", pedestrian: 0, metric: dlf1, value: 0.36, abs_tol: 0.02, source: "Table A.4 target DLF1" }
  - { scenario: bm1, case: "A.4 fast 2", pedestrian: 0, metric: grf_max, value: 785.67, rel_tol: 0.03, source: "Table A.4 BM1 max force" }
  - { scenario: bm2, case: "A.4 fast 2", pedestrian: 0, metric: fs, value: 2.03, abs_tol: 0.04, source: "Table A.4 target fs" }
  - { scenario: bm2, case: "A.4 fast 2", pedestrian: 0, metric: dlf1, value: 0.36, abs_tol: 0.02, source: "Table A.4 target DLF1" }
  - { scenario: bm1, case: "A.4 fast 3", pedestrian: 0, metric: dlf1, value: 0.38, abs_tol: 0.02, source: "Table A.4 target DLF1" }
  - { scenario: bm1, case: "A.4 fast 3", pedestrian: 0, metric: grf_max, value: 824.29, rel_tol: 0.03, source: "Table A.4 BM1 max force" }
  - { scenario: bm2, case: "A.4 fast 3", pedestrian: 0, metric: fs, value: 2.02, abs_tol: 0.04, source: "Table A.4 target fs" }
  - { scenario: bm2, case: "A.4 fast 3", pedestrian: 0, metric: dlf1, value: 0.38, abs_tol: 0.02, source: "Table A.4 target DLF1" }
  - { scenario: bm1, case: "A.4 fast 4", pedestrian: 0, metric: dlf1, value: 0.39, abs_tol: 0.02, source: "Table A.4 target DLF1" }
  - { scenario: bm1, case: "A.4 fast 4", pedestrian: 0, metric: grf_max, value: 789.75, rel_tol: 0.03, source: "Table A.4 BM1 max force" }
  - { scenario: bm2, case: "A.4 fast 4", pedestrian: 0, metric: fs, value: 2.11, abs_tol: 0.04, source: "Table A.4 target fs" }
  - { scenario: bm2, case: "A.4 fast 4", pedestrian: 0, metric: dlf1, value: 0.39, abs_tol: 0.02, source: "Table A.4 target DLF1" }
  - { scenario: bm1, case: "A.4 fast 5", pedestrian: 0, metric: dlf1, value: 0.38, abs_tol: 0.02, source: "Table A.4 target DLF1" }
  - { scenario: bm1, case: "A.4 fast 5", pedestrian: 0, metric: grf_max, value: 773.25, rel_tol: 0.03, source: "Table A.4 BM1 max force" }
  - { scenario: bm2, case: "A.4 fast 5", pedestrian: 0, metric: fs, value: 2.13, abs_tol: 0.04, source: "Table A.4 target fs" }
  - { scenario: bm2, case: "A.4 fast 5", pedestrian: 0, metric: dlf1, value: 0.38, abs_tol: 0.02, source: "Table A.4 target DLF1" }
  - { scenario: bm1, case: "A.4 fast 6", pedestrian: 0, metric: dlf1, value: 0.36, abs_tol: 0.02, source: "Table A.4 target DLF1" }
  - { scenario: bm1, case: "A.4 fast 6", pedestrian: 0, metric: grf_max, value: 817.02, rel_tol: 0.03, source: "Table A.4 BM1 max force" }
  - { scenario: bm2, case: "A.4 fast 6", pedestrian: 0, metric: fs, value: 1.98, abs_tol: 0.04, source: "Table A.4 target fs" }
  - { scenario: bm2, case: "A.4 fast 6", pedestrian: 0, metric: dlf1, value: 0.36, abs_tol: 0.02, source: "Table A.4 target DLF1" }
  - { scenario: bm1, case: "A.4 fast 7", pedestrian: 0, metric: dlf1, value: 0.35, abs_tol: 0.02, source: "Table A.4 target DLF1" }
  - { scenario: bm1, case: "A.4 fast 7", pedestrian: 0, metric: grf_max, value: 777.53, rel_tol: 0.03, source: "Table A.4 BM1 max force" }
  - { scenario: bm2, case: "A.4 fast 7", pedestrian: 0, metric: fs, value: 2.11, abs_tol: 0.04, source: "Table A.4 target fs" }
  - { scenario: bm2, case: "A.4 fast 7", pedestrian: 0, metric: dlf1, value: 0.35, abs_tol: 0.02, source: "Table A.4 target DLF1" }
  - { scenario: bm1, case: "A.4 fast 8", pedestrian: 0, metric: dlf1, value: 0.35, abs_tol: 0.02, source: "Table A.4 target DLF1" }
  - { scenario: bm1, case: "A.4 fast 8", pedestrian: 0, metric: grf_max, value: 795.88, rel_tol: 0.03, source: "Table A.4 BM1 max force" }
  - { scenario: bm2, case: "A.4 fast 8", pedestrian: 0, metric: fs, value: 2.01, abs_tol: 0.04, source: "Table A.4 target fs" }
  - { scenario: bm2, case: "A.4 fast 8", pedestrian: 0, metric: dlf1, value: 0.35, abs_tol: 0.02, source: "Table A.4 target DLF1" }
  - { scenario: bm1, case: "A.4 fast 9", pedestrian: 0, metric: dlf1, value: 0.37, abs_tol: 0.02, source: "Table A.4 target DLF1" }
  - { scenario: bm1, case: "A.4 fast 9", pedestrian: 0, metric: grf_max, value: 773.24, rel_tol: 0.03, source: "Table A.4 BM1 max force" }
  - { scenario: bm2, case: "A.4 fast 9", pedestrian: 0, metric: fs, value: 2.09, abs_tol: 0.04, source: "Table A.4 target fs" }
  - { scenario: bm2, case: "A.4 fast 9", pedestrian: 0, metric: dlf1, value: 0.37, abs_tol: 0.02, source: "Table A.4 target DLF1" }
  - { scenario: bm1, case: "A.4 fast 10", pedestrian: 0, metric: dlf1, value: 0.38, abs_tol: 0.02, source: "Table A.4 target DLF1" }
  - { scenario: bm1, case: "A.4 fast 10", pedestrian: 0, metric: grf_max, value: 792.29, rel_tol: 0.03, source: "Table A.4 BM1 max force" }
  - { scenario: bm2, case: "A.4 fast 10", pedestrian: 0, metric: fs, value: 2.05, abs_tol: 0.04, source: "Table A.4 target fs" }
  - { scenario: bm2, case: "A.4 fast 10", pedestrian: 0, metric: dlf1, value: 0.38, abs_tol: 0.02, source: "Table A.4 target DLF1" }

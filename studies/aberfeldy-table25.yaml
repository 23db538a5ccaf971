# yaml-language-server: $schema=../schemas/study.schema.json
study: aberfeldy-table25
description: >
  One pedestrian (TS-P2: 80 kg, step length 0.90 m) crossing the 63 m main span of the
  Aberfeldy footbridge (Table 18; mode shape Eq. 44 with x from the first tower), every SMD
  parameter set of Table 25 and the moving force. PACING ASSUMPTION: the thesis fed a
  measured, varying pacing rate that is not published; this study walks at a constant
  f_s = 1.56 Hz (Table 18's average), so Table 25 is a loose check (±20 %, see docs/findings.md).
  To use a measured history, add `pacing: { csv: pacing.csv }` (columns t, fs) to a cohort.
seed: 20261213
solver: { dt: 0.001, integrator: rk4 }

structures:
  aberfeldy:
    length: 63.0
    modes:
      - { mass: 2547, frequency: 1.59, damping: 0.0084,
          shape: { expr: "0.11867 - 1845.64/(4*pi*(x-31.881)^2 + 513.413*pi)" } }
    points: { midspan: 31.5 }
    uk_na: { k1: 1.6, k2: 0.7, k3: 1.0 }   # rural, sole access, 4–8 m: the 1.12 m/s² limit of Section 3.2.1

cohorts:
  mf: &tsp2
    mass: 80
    step_frequency: 1.56
    step_length: 0.90
    model: { moving_force: {} }
    dlf: [0.26]
  gomez-1: { <<: *tsp2, model: { smd: { parameters: gomez-2016, damping_ratio: 0.12, natural_frequency: 2.29 } }, dlf: [0.27] }
  gomez-2: { <<: *tsp2, model: { smd: { parameters: gomez-2016, damping_ratio: 0.18, natural_frequency: 2.29 } }, dlf: [0.27] }
  gomez-3: { <<: *tsp2, model: { smd: { parameters: gomez-2016, damping_ratio: 0.12, natural_frequency: 2.52 } }, dlf: [0.26] }
  gomez-4: { <<: *tsp2, model: { smd: { parameters: gomez-2016, damping_ratio: 0.18, natural_frequency: 2.52 } }, dlf: [0.26] }
  shahabpoor-1: { <<: *tsp2, model: { smd: { parameters: shahabpoor-2016, damping_ratio: 0.275, natural_frequency: 2.75 } }, dlf: [0.26] }
  shahabpoor-2: { <<: *tsp2, model: { smd: { parameters: shahabpoor-2016, damping_ratio: 0.30, natural_frequency: 2.75 } }, dlf: [0.26] }
  shahabpoor-3: { <<: *tsp2, model: { smd: { parameters: shahabpoor-2016, damping_ratio: 0.275, natural_frequency: 3.00 } }, dlf: [0.25] }
  shahabpoor-4: { <<: *tsp2, model: { smd: { parameters: shahabpoor-2016, damping_ratio: 0.30, natural_frequency: 3.00 } }, dlf: [0.25] }
  jimenez-alonso-saez: { <<: *tsp2, model: { smd: { parameters: jimenez-alonso-saez-2014 } }, dlf: [0.26] }
  silva-pimentel: { <<: *tsp2, model: { smd: { parameters: silva-pimentel-2011 } }, dlf: [0.27] }
  silva-2013: { <<: *tsp2, model: { smd: { parameters: silva-2013 } }, dlf: [0.27] }
  toso: { <<: *tsp2, model: { smd: { parameters: toso-2016 } }, dlf: [0.29] }

scenarios:
  - { name: mf, structure: aberfeldy, pedestrians: [{ cohort: mf }] }
  - { name: gomez-1, structure: aberfeldy, pedestrians: [{ cohort: gomez-1 }] }
  - { name: gomez-2, structure: aberfeldy, pedestrians: [{ cohort: gomez-2 }] }
  - { name: gomez-3, structure: aberfeldy, pedestrians: [{ cohort: gomez-3 }] }
  - { name: gomez-4, structure: aberfeldy, pedestrians: [{ cohort: gomez-4 }] }
  - { name: shahabpoor-1, structure: aberfeldy, pedestrians: [{ cohort: shahabpoor-1 }] }
  - { name: shahabpoor-2, structure: aberfeldy, pedestrians: [{ cohort: shahabpoor-2 }] }
  - { name: shahabpoor-3, structure: aberfeldy, pedestrians: [{ cohort: shahabpoor-3 }] }
  - { name: shahabpoor-4, structure: aberfeldy, pedestrians: [{ cohort: shahabpoor-4 }] }
  - { name: jimenez-alonso-saez, structure: aberfeldy, pedestrians: [{ cohort: jimenez-alonso-saez }] }
  - { name: silva-pimentel, structure: aberfeldy, pedestrians: [{ cohort: silva-pimentel }] }
  - { name: silva-2013, structure: aberfeldy, pedestrians: [{ cohort: silva-2013 }] }
  - { name: toso, structure: aberfeldy, pedestrians: [{ cohort: toso }] }

expect:   # Table 25 (a_max, a_rms in m/s²), ±20 % because the pacing history is not published
  - { scenario: mf, metric: a_max_midspan, value: 2.40, rel_tol: 0.20, source: "Table 25 MF" }
  - { scenario: mf, metric: a_rms_midspan, value: 1.03, rel_tol: 0.20, source: "Table 25 MF" }
  - { scenario: gomez-1, metric: a_max_midspan, value: 2.19, rel_tol: 0.20, source: "Table 25 Gomez (1)" }
  - { scenario: gomez-1, metric: a_rms_midspan, value: 0.93, rel_tol: 0.20, source: "Table 25 Gomez (1)" }
  - { scenario: gomez-2, metric: a_max_midspan, value: 2.08, rel_tol: 0.20, source: "Table 25 Gomez (2)" }
  - { scenario: gomez-2, metric: a_rms_midspan, value: 0.90, rel_tol: 0.20, source: "Table 25 Gomez (2)" }
  - { scenario: gomez-3, metric: a_max_midspan, value: 2.25, rel_tol: 0.20, source: "Table 25 Gomez (3)" }
  - { scenario: gomez-3, metric: a_rms_midspan, value: 0.95, rel_tol: 0.20, source: "Table 25 Gomez (3)" }
  - { scenario: gomez-4, metric: a_max_midspan, value: 2.17, rel_tol: 0.20, source: "Table 25 Gomez (4)*" }
  - { scenario: gomez-4, metric: a_rms_midspan, value: 0.93, rel_tol: 0.20, source: "Table 25 Gomez (4)*" }
  - { scenario: shahabpoor-1, metric: a_max_midspan, value: 2.18, rel_tol: 0.20, source: "Table 25 Shahabpoor (1)" }
  - { scenario: shahabpoor-1, metric: a_rms_midspan, value: 0.94, rel_tol: 0.20, source: "Table 25 Shahabpoor (1)" }
  - { scenario: shahabpoor-2, metric: a_max_midspan, value: 2.17, rel_tol: 0.20, source: "Table 25 Shahabpoor (2)" }
  - { scenario: shahabpoor-2, metric: a_rms_midspan, value: 0.93, rel_tol: 0.20, source: "Table 25 Shahabpoor (2)" }
  - { scenario: shahabpoor-3, metric: a_max_midspan, value: 2.16, rel_tol: 0.20, source: "Table 25 Shahabpoor (3)" }
  - { scenario: shahabpoor-3, metric: a_rms_midspan, value: 0.93, rel_tol: 0.20, source: "Table 25 Shahabpoor (3)" }
  - { scenario: shahabpoor-4, metric: a_max_midspan, value: 2.15, rel_tol: 0.20, source: "Table 25 Shahabpoor (4)*" }
  - { scenario: shahabpoor-4, metric: a_rms_midspan, value: 0.92, rel_tol: 0.20, source: "Table 25 Shahabpoor (4)*" }
  - { scenario: jimenez-alonso-saez, metric: a_max_midspan, value: 2.16, rel_tol: 0.20, source: "Table 25 Jiménez-Alonso & Sáez" }
  - { scenario: jimenez-alonso-saez, metric: a_rms_midspan, value: 0.94, rel_tol: 0.20, source: "Table 25 Jiménez-Alonso & Sáez" }
  - { scenario: silva-pimentel, metric: a_max_midspan, value: 2.15, rel_tol: 0.20, source: "Table 25 Silva & Pimentel" }
  - { scenario: silva-pimentel, metric: a_rms_midspan, value: 0.94, rel_tol: 0.20, source: "Table 25 Silva & Pimentel" }
  - { scenario: silva-2013, metric: a_max_midspan, value: 2.17, rel_tol: 0.20, source: "Table 25 Silva et al. 2013" }
  - { scenario: silva-2013, metric: a_rms_midspan, value: 0.95, rel_tol: 0.20, source: "Table 25 Silva et al. 2013" }
  - { scenario: toso, metric: a_max_midspan, value: 1.88, rel_tol: 0.20, source: "Table 25 Toso" }
  - { scenario: toso, metric: a_rms_midspan, value: 0.86, rel_tol: 0.20, source: "Table 25 Toso" }

# yaml-language-server: $schema=../schemas/study.schema.json
study: zlotnicka-group
description: >
  Groups of N = 2, 4, 8, 16 fully synchronised pedestrians on the Złotnicka footbridge,
  moving force (MF) against SMD (Silva & Pimentel 2011), thesis Section 4.1.1 and Fig. 45.
  Structure: Tables 19 and 28 (modal mass 22 205.8 kg, fn 2.07 Hz) with 2.5 % damping;
  mode shape Eq. 45 on the first 34 m span, mirrored antisymmetrically onto the second
  (docs/models.md: Eq. 45 as printed diverges beyond ~31 m). Response 16 m from the edge.
seed: 20261213
solver: { dt: 0.001, integrator: rk4 }

structures:
  zlotnicka:
    length: 68.0
    modes:
      - mass: 22205.8
        frequency: 2.07
        damping: 0.025
        shape:
          mirror:
            about: 34.0
            shape: { polynomial: [2.96e-3, 1.32e-1, 3.79e-3, -1.24e-3, 6.41e-5, -1.48e-6, 1.60e-8, -6.54e-11, -1.37e-14] }
    points: { p16: 16.0 }

cohorts:
  mf:
    mass: 72.3
    step_frequency: 2.07
    speed: 1.51
    model: { moving_force: {} }
    dlf: [0.273]
  smd:
    mass: 72.3
    step_frequency: 2.07
    speed: 1.51
    model: { smd: { parameters: silva-pimentel-2011 } }
    dlf: [0.273]

scenarios:
  - name: mf
    structure: zlotnicka
    pedestrians: [{ cohort: mf, count: { grid: [2, 4, 8, 16] } }]
  - name: smd
    structure: zlotnicka
    pedestrians: [{ cohort: smd, count: { grid: [2, 4, 8, 16] } }]

expect:
  # Fig. 45: MF peak 0.29 m/s² for 2 pedestrians and 2.3 for 16 (read off the figure), within 5 %.
  - { scenario: mf, at: { scenarios.mf.pedestrians.0.count: 2 }, metric: a_max_p16, value: 0.29, rel_tol: 0.05, source: "Fig. 45" }
  - { scenario: mf, at: { scenarios.mf.pedestrians.0.count: 16 }, metric: a_max_p16, value: 2.32, rel_tol: 0.05, source: "Fig. 45" }
  # SMD at N = 2 within 5 % of MF; at N = 16 20–30 % below MF (1.624–1.856 m/s²).
  - { scenario: smd, at: { scenarios.smd.pedestrians.0.count: 2 }, metric: a_max_p16, value: 0.29, rel_tol: 0.05, source: "Fig. 45" }
  - { scenario: smd, at: { scenarios.smd.pedestrians.0.count: 16 }, metric: a_max_p16, value: 1.74, abs_tol: 0.116, source: "Fig. 45 (25 ± 5 % below MF)" }

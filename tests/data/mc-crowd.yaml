# A cheap Monte Carlo study for the interop and summary tests (tests/suite/interop.rs).
study: mc-crowd
seed: 11
solver: { dt: 0.002 }
structures:
  bridge:
    length: 8.0
    modes:
      - { mass: 9000, frequency: 2.0, damping: { grid: [0.005, 0.01] }, shape: { sine: { length: 8 } } }
    points: { mid: 4.0 }
    uk_na: { k1: 1.0, k2: 1.0, k3: 1.0 }
cohorts:
  walker:
    mass: { normal: { mean: 75, sd: 10 } }
    step_frequency: { normal: { mean: 1.87, sd: 0.186 } }
    step_length: 0.7
    model: { smd: { parameters: { choice: [silva-pimentel-2011, silva-2013] } } }
    dlf: [0.4]
scenarios:
  - { name: walk, structure: bridge, pedestrians: [{ cohort: walker, count: { grid: [1, 4] } }] }
monte_carlo: { samples: 50 }

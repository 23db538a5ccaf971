# yaml-language-server: $schema=../schemas/study.schema.json
study: guidelines-aberfeldy
description: >
  The three design-guideline procedures of Section 2.2 on the Aberfeldy footbridge (Table 18:
  63 m main span, 1.59 Hz, ξ 0.84 %, mode shape Eq. 44): the Sétra 2006 and HiVoSS 2008
  equivalent crowds (Eq. 7) for every class, and the UK NA crowd, walkers and joggers (Eq. 8)
  for bridge classes A–D against the Eq. 2 limit of 1.12 m/s² (rural, sole access, 4–8 m);
  beside them one MF pedestrian, one SMD pedestrian (Silva & Pimentel 2011) and a seeded
  Sétra class III crowd stream of MF walkers. Deck width 2.12 m (thesis Section 3.2.1, after
  Harvey 1993: "the 2.12m wide deck"). The UK NA k(f_v) and γ are the DynSys digitisation of
  Figs. NA.8–NA.9 (docs/study-format.md "Design guidelines": source, points, accuracy).
seed: 20261217
solver: { dt: 0.001, integrator: rk4 }

structures:
  aberfeldy:
    length: 63.0
    modes:
      - { mass: 2547, frequency: 1.59, damping: 0.0084,
          shape: { expr: "0.11867 - 1845.64/(4*pi*(x-31.881)^2 + 513.413*pi)" } }
    points: { midspan: 31.5 }
    uk_na: { k1: 1.6, k2: 0.7, k3: 1.0 }

cohorts:
  mf: &tsp2
    mass: 80
    step_frequency: 1.56
    step_length: 0.90
    model: { moving_force: {} }
    dlf: [0.26]
  smd: { <<: *tsp2, model: { smd: { parameters: silva-pimentel-2011 } }, dlf: [0.27] }
  crowd:
    mass: { truncated_normal: { mean: 75, sd: 15, min: 40, max: 120 } }
    step_frequency: { truncated_normal: { mean: 1.87, sd: 0.186, min: 1.4, max: 2.4 } }
    step_length: 0.71
    model: { moving_force: {} }
    dlf: young-2001

scenarios:
  - name: setra
    structure: aberfeldy
    guideline: { procedure: setra-2006, class: { grid: [i, ii, iii] }, width: 2.12 }
  - name: hivoss
    structure: aberfeldy
    guideline: { procedure: hivoss-2008, class: { grid: [tc1, tc2, tc3, tc4, tc5] }, width: 2.12 }
  - name: uk-na
    structure: aberfeldy
    guideline: { procedure: uk-na-2008, class: { grid: [a, b, c, d] }, load: { grid: [crowd, walkers, joggers] }, width: 2.12 }
  - { name: mf, structure: aberfeldy, pedestrians: [{ cohort: mf }] }
  - { name: smd, structure: aberfeldy, pedestrians: [{ cohort: smd }] }
  - name: setra-iii-crowd
    structure: aberfeldy
    pedestrians: [{ cohort: crowd, stream: { class: setra-iii, width: 2.12, duration: 60 } }]

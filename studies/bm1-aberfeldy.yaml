# yaml-language-server: $schema=../schemas/study.schema.json
study: bm1-aberfeldy
description: >
  BM1 pedestrian with the adjusted parameters of thesis Table 42 set 3 (80 kg, L_p 1.17 m,
  k_leg 15.6 kN/m, ξ 3 %, d_s 0.68 m, v 1.06 m/s) crossing the Aberfeldy footbridge
  (Table 18, Eq. 44 over the 63 m main span, response at mid-span), Section 4.3.1 and Fig. 91.
  Initial conditions converge on rigid ground first (the thesis' "optimal initial
  conditions"); the converged θ0 and ż0 are in the pedestrians table (theta0, zdot0).
  Both foot-placement rules: fixed step length (Table 42 peak 2.82 m/s²) and fixed attack
  angle (1.92 m/s², with the step frequency drifting down over the crossing).
seed: 20261213
solver: { dt: 0.001 }

structures:
  aberfeldy:
    length: 63.0
    modes:
      - { mass: 2547, frequency: 1.59, damping: 0.0084,
          shape: { expr: "0.11867 - 1845.64/(4*pi*(x-31.881)^2 + 513.413*pi)" } }
    points: { midspan: 31.5 }
  ground: { surface: rigid }

cohorts:
  tsp2: &tsp2
    mass: 80
    speed: 1.06
    step_length: 0.68
    model:
      bipedal: { dof: 1, rest_length: 1.17, leg_stiffness: 15600, damping_ratio: 0.03,
                 attack_angle: 69.84, vertical_velocity: -0.14,     # Ruiz 2022 start (Table 42 set 2)
                 initial_conditions: converge, foot_placement: fixed_step_length }
  tsp2-faa:                     # fixed attack angle = the converged θ0 of the fixed-step gait
    <<: *tsp2
    model:
      bipedal: { dof: 1, rest_length: 1.17, leg_stiffness: 15600, damping_ratio: 0.03,
                 attack_angle: 68.78, vertical_velocity: -0.244,   # Table 42 set 3, converged
                 foot_placement: fixed_attack_angle }

scenarios:
  - { name: rigid, structure: ground, duration: 20.0, pedestrians: [{ cohort: tsp2 }] }
  - { name: fixed-step-length, structure: aberfeldy, pedestrians: [{ cohort: tsp2 }] }
  - { name: fixed-attack-angle, structure: aberfeldy, pedestrians: [{ cohort: tsp2-faa }] }

expect:
  - { scenario: rigid, pedestrian: 0, metric: dlf1, value: 0.24, abs_tol: 0.01, source: "Table 42 set 3" }
  - { scenario: rigid, pedestrian: 0, metric: theta0, value: 68.78, abs_tol: 0.3, source: "Table 42 set 3 (converged θ0)" }
  - { scenario: rigid, pedestrian: 0, metric: zdot0, value: -0.24, abs_tol: 0.01, source: "Table 42 set 3 (converged ż0)" }
  - { scenario: fixed-step-length, metric: a_max_midspan, value: 2.82, rel_tol: 0.08, source: "Section 4.3.1, Fig. 91" }
  - { scenario: fixed-attack-angle, metric: a_max_midspan, value: 1.92, rel_tol: 0.08, source: "Section 4.3.1, Fig. 91" }

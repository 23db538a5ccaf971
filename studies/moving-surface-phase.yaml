# yaml-language-server: $schema=../schemas/study.schema.json
study: moving-surface-phase
description: >
  TS1 on the vibrating platform (thesis Section 4.2.2, Figs. 79–80 and 83–85): BM1 with the
  Table 40 set 1 parameters (slow crossing 8 of Table A.4: f_s 1.61 Hz, v 0.93 m/s, L_p 1.16 m,
  k_leg 18.66 kN/m, ξ 12.7 %, θ0 72.1°, ż0 −0.203 m/s) and BM2 with set 2, on a platform moving
  at the gait's 1.61 Hz with the surface phase at the first touch-down 0°, 90°, 180° or 270°
  (phase cases of Table 35) and acceleration amplitudes 0.5, 1.0 and 1.5 m/s², plus the rigid
  reference. td_phase (pedestrians table) is the circular mean of the surface phase at the
  steady touch-downs. With a fixed attack angle BM1 locks to one phase whatever the start
  (Fig. 79: about 199°); with a fixed step length the phase stays near its start.
  BM2 energy: Eq. 30's potential energy uses the CoM height z (see docs/findings.md).
seed: 20261213
solver: { dt: 0.001 }

structures:
  ground: { surface: rigid }
  platform:
    surface:
      sine: { acceleration: { grid: [0.5, 1.0, 1.5] }, frequency: 1.61, phase: { grid: [0, 90, 180, 270] } }

cohorts:
  bm1-fsl: &bm1
    mass: 71.7
    step_frequency: 1.61
    speed: 0.93
    model:
      bipedal: { dof: 1, rest_length: 1.16, leg_stiffness: 18660, damping_ratio: 0.127,
                 attack_angle: 72.1, vertical_velocity: -0.203, foot_placement: fixed_step_length }
  bm1-faa:
    <<: *bm1
    model:
      bipedal: { dof: 1, rest_length: 1.16, leg_stiffness: 18660, damping_ratio: 0.127,
                 attack_angle: 72.1, vertical_velocity: -0.203, foot_placement: fixed_attack_angle }
  bm2-fsl:
    mass: 71.7
    step_frequency: 1.61
    speed: 0.92
    model:
      bipedal: { dof: 2, rest_length: 1.16, leg_stiffness: 18660, damping_ratio: 0.089,
                 attack_angle: 72.2, vertical_velocity: -0.162, forward_velocity: 1.02,
                 energy: initial, foot_placement: fixed_step_length }

scenarios:
  - { name: bm1-rigid, structure: ground, duration: 30.0, pedestrians: [{ cohort: bm1-fsl }] }
  - { name: bm1-fixed-step-length, structure: platform, duration: 30.0, pedestrians: [{ cohort: bm1-fsl }] }
  - { name: bm1-fixed-attack-angle, structure: platform, duration: 30.0, pedestrians: [{ cohort: bm1-faa }] }
  - { name: bm2-rigid, structure: ground, duration: 30.0, pedestrians: [{ cohort: bm2-fsl }] }
  - { name: bm2-fixed-step-length, structure: platform, duration: 30.0, pedestrians: [{ cohort: bm2-fsl }] }

expect:
  - { scenario: bm1-rigid, pedestrian: 0, metric: dlf1, value: 0.15, abs_tol: 0.02, source: "Table 40 set 1" }
  - { scenario: bm1-fixed-attack-angle, at: { structures.platform.surface.sine.acceleration: 1.5, structures.platform.surface.sine.phase: 0 }, pedestrian: 0, metric: td_phase, value: 199, abs_tol: 10, source: "Fig. 79 (one TD phase from any start)" }
  - { scenario: bm1-fixed-attack-angle, at: { structures.platform.surface.sine.acceleration: 1.5, structures.platform.surface.sine.phase: 90 }, pedestrian: 0, metric: td_phase, value: 199, abs_tol: 10, source: "Fig. 79 (one TD phase from any start)" }
  - { scenario: bm1-fixed-attack-angle, at: { structures.platform.surface.sine.acceleration: 1.5, structures.platform.surface.sine.phase: 180 }, pedestrian: 0, metric: td_phase, value: 199, abs_tol: 10, source: "Fig. 79 (one TD phase from any start)" }
  - { scenario: bm1-fixed-attack-angle, at: { structures.platform.surface.sine.acceleration: 1.5, structures.platform.surface.sine.phase: 270 }, pedestrian: 0, metric: td_phase, value: 199, abs_tol: 10, source: "Fig. 79 (one TD phase from any start)" }
  - { scenario: bm1-fixed-step-length, at: { structures.platform.surface.sine.acceleration: 1.5, structures.platform.surface.sine.phase: 0 }, pedestrian: 0, metric: td_phase, value: 360, abs_tol: 15, source: "Fig. 80 (phase stays near its start; 0° written as 360°)" }
  - { scenario: bm1-fixed-step-length, at: { structures.platform.surface.sine.acceleration: 1.5, structures.platform.surface.sine.phase: 90 }, pedestrian: 0, metric: td_phase, value: 90, abs_tol: 15, source: "Fig. 80 (phase stays near its start)" }
  - { scenario: bm1-fixed-step-length, at: { structures.platform.surface.sine.acceleration: 1.5, structures.platform.surface.sine.phase: 180 }, pedestrian: 0, metric: td_phase, value: 180, abs_tol: 15, source: "Fig. 80 (phase stays near its start)" }
  - { scenario: bm1-fixed-step-length, at: { structures.platform.surface.sine.acceleration: 1.5, structures.platform.surface.sine.phase: 270 }, pedestrian: 0, metric: td_phase, value: 270, abs_tol: 15, source: "Fig. 80 (phase stays near its start)" }
  - { scenario: bm1-fixed-step-length, at: { structures.platform.surface.sine.acceleration: 1.0, structures.platform.surface.sine.phase: 90 }, pedestrian: 0, metric: dlf1, value: 0.1123, abs_tol: 0.005, source: "below rigid at 90° (Figs. 83–85); value: tools/crosscheck/bm1_platform.py" }
  - { scenario: bm1-fixed-step-length, at: { structures.platform.surface.sine.acceleration: 1.5, structures.platform.surface.sine.phase: 180 }, pedestrian: 0, metric: dlf1, value: 0.3489, abs_tol: 0.005, source: "above rigid at 180° (Figs. 83–85); value: tools/crosscheck/bm1_platform.py" }
  - { scenario: bm1-fixed-step-length, at: { structures.platform.surface.sine.acceleration: 1.5, structures.platform.surface.sine.phase: 270 }, pedestrian: 0, metric: dlf1, value: 0.3529, abs_tol: 0.005, source: "above rigid at 270° (Figs. 83–85); value: tools/crosscheck/bm1_platform.py" }

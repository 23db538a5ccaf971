# yaml-language-server: $schema=../schemas/study.schema.json
study: crowd-stream-montecarlo
description: >
  Pedestrian streams of Sétra traffic classes II (0.8 persons/m²) and III (0.5 persons/m²)
  (thesis Table 5) on a 50 m, 2.5 m wide two-mode footbridge (first and second vertical
  bending modes), as moving forces and as SMD bodies (Silva & Pimentel 2011). Arrivals are a
  Poisson process over 60 s at rate density × width × speed; every arrival draws its own mass
  and step frequency (normal, mean 1.87 Hz, sd 0.186 Hz: Živanović et al. 2005a, Table 11),
  with the Young (2001) DLF law of Table 10 at its own pacing rate. 1 000 samples per class
  and model; summary.parquet gives the distribution of the peak accelerations and the
  probability of exceeding the Table 6 comfort limits (p_exceed_0_5, p_exceed_1_0,
  p_exceed_2_5) and the UK NA limit of Eq. 2 (p_exceed_uk_na). `expect:` asserts the MF
  crowds' 95th percentile against the Sétra equivalent crowd (Eq. 7) of the same deck.
seed: 20261213

structures:
  footbridge:
    length: 50.0
    modes:
      - { mass: 30000, frequency: 1.9, damping: 0.005, shape: { sine: { length: 50, half_waves: 1 } } }
      - { mass: 30000, frequency: 7.6, damping: 0.005, shape: { sine: { length: 50, half_waves: 2 } } }
    points: { midspan: 25.0, quarter: 12.5 }
    uk_na: { k1: 1.0, k2: 1.0, k3: 1.0 }    # major urban centre, primary route, 4–8 m high

cohorts:
  mf: &walker
    mass: { truncated_normal: { mean: 75, sd: 15, min: 40, max: 120 } }
    step_frequency: { truncated_normal: { mean: 1.87, sd: 0.186, min: 1.4, max: 2.4 } }
    step_length: 0.71
    model: { moving_force: {} }
    dlf: young-2001
  smd:
    <<: *walker
    model: { smd: { parameters: silva-pimentel-2011 } }

scenarios:
  - name: mf
    structure: footbridge
    pedestrians: [{ cohort: mf, stream: { class: { grid: [setra-ii, setra-iii] }, width: 2.5, duration: 60 } }]
  - name: smd
    structure: footbridge
    pedestrians: [{ cohort: smd, stream: { class: { grid: [setra-ii, setra-iii] }, width: 2.5, duration: 60 } }]

monte_carlo: { samples: 1000 }

# The 95th percentile of the MF crowds' peak at mid-span against the Sétra 2006 equivalent
# crowd (Eq. 7) on the same deck and class, whose n′ was derived as the 95 % fractile of
# random crowds: steady resonant peak of mode 1 (1.9 Hz, Ψ = 1) with S = 50 × 2.5 = 125 m²,
# n = d S, n′ = 10.8 √(ξ n) / S, p = 280 n′, F = p b 2L/π, a = F / (2 ξ m), m = 30 000 kg,
# ξ = 0.5 %:
#   class II (d = 0.8): n = 100,  n′ = 0.061094 P/m², p = 17.106 N/m², F = 1361.3 N, a = 4.5376
#   class III (d = 0.5): n = 62.5, n′ = 0.048299 P/m², p = 13.524 N/m², F = 1076.2 N, a = 3.5873
# (stride's own `guideline::EquivalentCrowd` on this structure gives the same to 5e-4:
# tests/suite/guideline_expect.rs). Full run, 1 000 samples a class, p95 / code:
#   MF  class II 3.947 / 4.538 = 0.870, class III 3.242 / 3.587 = 0.904
#   SMD class II 1.743 / 4.538 = 0.384, class III 1.694 / 3.587 = 0.472 (not asserted: the
#   code's load is a force, and the SMD bodies' damping takes half of it away)
# so the code value bounds the MF crowds' 95 % fractile from above by 10–13 %. The bootstrap
# standard error of each p95 is 1.4 % (II) and 2.0 % (III); rel_tol 0.2 holds the measured
# gap with about 5 of them to spare and fails if the MF crowd rises above the code value by
# 20 % or falls below 0.8 of it. The ratio depends on the sample count only through the p95's
# scatter: on disjoint 40-sample subsets of this run it spreads over 0.76–1.06 (II) and
# 0.78–0.98 (III), on 100-sample subsets 0.78–0.94 and 0.84–0.93, on 500 within ±0.02 of
# the full run; keep the 1 000 samples for this check.
expect:
  - { scenario: mf, at: { scenarios.mf.pedestrians.0.stream.class: setra-ii }, metric: a_max_midspan, statistic: p95, value: 4.5376, rel_tol: 0.2, source: "Sétra 2006 equivalent crowd, class II (Eq. 7)" }
  - { scenario: mf, at: { scenarios.mf.pedestrians.0.stream.class: setra-iii }, metric: a_max_midspan, statistic: p95, value: 3.5873, rel_tol: 0.2, source: "Sétra 2006 equivalent crowd, class III (Eq. 7)" }

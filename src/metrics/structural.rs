//! Structural response metrics per response point: peak and RMS acceleration while pedestrians
//! are on the structure, the largest 1-s running RMS, the Sétra/HiVoSS comfort class (Table 6)
//! and the UK NA acceleration limit (Eq. 2, Tables 7–9).
//!
//! The peak is read between samples ([`interpolated_peak`]), so it does not depend on where
//! the samples fall and a larger step keeps it (docs/models.md "Default step").

use crate::solver::modal::crest::crest_at;
use crate::solver::response::Response;
use std::ops::Range;

/// Comfort class of Table 6 (HiVoSS 2008 CL1–CL4; Sétra 2006 maximum/average/minimum/
/// uncomfortable) from the vertical peak acceleration a_max.
///
/// Bounds belong to the better class, since a published limit is a value still accepted:
/// CL1 a < 0.5, CL2 0.5 ≤ a ≤ 1.0, CL3 1.0 < a ≤ 2.5, CL4 a > 2.5 m/s².
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum ComfortClass {
    /// Maximum comfort: practically imperceptible (a < 0.5 m/s²).
    Cl1,
    /// Medium comfort: merely perceptible (0.5–1.0 m/s²).
    Cl2,
    /// Minimum comfort: perceived but not intolerable (1.0–2.5 m/s²).
    Cl3,
    /// Uncomfortable: not acceptable (a > 2.5 m/s²).
    Cl4,
}

impl ComfortClass {
    /// Class of a peak vertical acceleration, m/s² (Table 6).
    pub fn from_peak(a_max_mps2: f64) -> Self {
        if a_max_mps2 < 0.5 {
            ComfortClass::Cl1
        } else if a_max_mps2 <= 1.0 {
            ComfortClass::Cl2
        } else if a_max_mps2 <= 2.5 {
            ComfortClass::Cl3
        } else {
            ComfortClass::Cl4
        }
    }

    /// `CL1` … `CL4`, as output columns spell it.
    pub fn name(self) -> &'static str {
        match self {
            ComfortClass::Cl1 => "CL1",
            ComfortClass::Cl2 => "CL2",
            ComfortClass::Cl3 => "CL3",
            ComfortClass::Cl4 => "CL4",
        }
    }
}

/// Figures of one response point over the window with pedestrians on the structure.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointMetrics {
    /// Largest |a|, m/s².
    pub a_max_mps2: f64,
    /// RMS of a over the window, m/s².
    pub a_rms_mps2: f64,
    /// Largest RMS over any 1 s of the window (the whole window if shorter), m/s².
    pub a_rms_1s_max_mps2: f64,
    /// Table 6 class of `a_max_mps2`.
    pub comfort: ComfortClass,
}

impl PointMetrics {
    /// A structure nobody walked on (a crowd stream with no arrivals in its duration): at
    /// rest, so every acceleration is zero. Such runs count in the exceedance probabilities.
    pub fn at_rest() -> Self {
        PointMetrics {
            a_max_mps2: 0.0,
            a_rms_mps2: 0.0,
            a_rms_1s_max_mps2: 0.0,
            comfort: ComfortClass::from_peak(0.0),
        }
    }
}

/// Metrics of an acceleration history sampled every `dt_s` over the sample ranges `window`
/// (sorted, disjoint). A 1-s RMS never spans a gap between ranges.
///
/// Each range is read twice and nothing is allocated: once for its sums ([`range_sums`]), once
/// for its peak ([`interpolated_peak`]).
pub fn point_metrics(
    acceleration_mps2: &[f64],
    dt_s: f64,
    window: &[Range<usize>],
) -> Result<PointMetrics, String> {
    if !(dt_s.is_finite() && dt_s > 0.0) {
        return Err(format!("sample interval must be positive, got {dt_s} s"));
    }
    let span = (1.0 / dt_s).round().max(1.0) as usize;
    let (mut peak, mut sum_sq, mut count, mut rms_1s) = (0.0_f64, 0.0, 0usize, 0.0_f64);
    for r in window {
        let samples = acceleration_mps2.get(r.clone()).ok_or_else(|| {
            format!(
                "window {r:?} exceeds the {} samples",
                acceleration_mps2.len()
            )
        })?;
        if samples.is_empty() {
            continue;
        }
        peak = peak.max(interpolated_peak(samples));
        let w = span.min(samples.len());
        let sums = range_sums(samples, w);
        sum_sq += sums.total;
        count += samples.len();
        rms_1s = rms_1s.max((sums.running_max.max(0.0) / w as f64).sqrt());
    }
    if count == 0 {
        return Err("no samples while a pedestrian is on the structure".into());
    }
    Ok(PointMetrics {
        a_max_mps2: peak,
        a_rms_mps2: (sum_sq / count as f64).sqrt(),
        a_rms_1s_max_mps2: rms_1s,
        comfort: ComfortClass::from_peak(peak),
    })
}

/// The sums of squares of one range of samples.
#[derive(Clone, Copy, Debug, PartialEq)]
struct RangeSums {
    /// Σ a² over the range, added in sample order.
    total: f64,
    /// The largest Σ a² over `w` consecutive samples, as a running sum: the first `w` squares
    /// added in order, then each next square added and the one `w` back taken off.
    running_max: f64,
}

/// [`RangeSums`] of `samples` with a running sum over `w` samples (1 ≤ `w` ≤ `samples.len()`),
/// in one pass. The running sum starts as the total's first `w` terms, so both are the chains
/// of additions a sum of the stored squares and a sliding window over them make, and keep
/// their bits; the squares are recomputed instead of stored. The largest running sum is kept
/// as two maxima, of even and of odd steps, so that no step waits for the previous one's
/// comparison (a maximum does not depend on the order it is taken in).
fn range_sums(samples: &[f64], w: usize) -> RangeSums {
    let (head, tail) = samples.split_at(w);
    let mut total = 0.0_f64;
    for a in head {
        total += a * a;
    }
    let (mut running, mut largest) = (total, [total; 2]);
    let mut step = |a: f64, gone: f64, parity: usize| {
        let square = a * a;
        total += square;
        running += square - gone * gone;
        largest[parity] = largest[parity].max(running);
    };
    let pairs = tail.chunks_exact(2);
    let odd = pairs.remainder().first().copied();
    for (a, gone) in pairs.zip(samples.chunks_exact(2)) {
        step(a[0], gone[0], 0);
        step(a[1], gone[1], 1);
    }
    if let Some(a) = odd {
        step(a, samples[tail.len() - 1], 0);
    }
    RangeSums {
        total,
        running_max: largest[0].max(largest[1]),
    }
}

/// Largest |a| of a history sampled at a constant step, read between the samples: through
/// each sampled extremum of |a| and its two neighbours on each side goes a quartic, whose
/// maximum is the peak there ([`crest_at`]; the parabola through three samples one sample from
/// either end). For a sinusoid at ω sampled every h the quartic misses at most 5 (ω h)⁶/1024
/// of the crest, the parabola 3 (ω h)⁴/128, the largest sample alone up to (ω h)²/8;
/// docs/models.md "Default step" gives the three. The end samples count as they are. Both
/// assume a smooth history: at the edge of a jump (0, 0, J, J, J) the quartic reads a crest
/// 0.134 J above the samples (the parabola, at (0, J, J), J/8); the solvers' accelerations have
/// no such jumps inside a run unless a mode shape is non-zero where a pedestrian steps on, or a
/// bipedal walker enters or falls on a structure.
pub fn interpolated_peak(samples: &[f64]) -> f64 {
    // Blocks of BLOCK middle samples: |a| goes into as many running maxima, and a cheap test
    // says whether a middle sample of the block lies between a step up and a step down (or
    // beside a flat step), as every crest of |a| does; the rare block that has one is read
    // again by `crest_max`. A maximum does not depend on the order it is taken in (no value
    // here is −0, and NaN is skipped either way), so the peak has the bits of a plain pass's.
    // (A NaN product of steps, skipped by the test, comes only of an infinite step beside a
    // flat one, whose vertex is NaN and skipped by `crest_max` as well.)
    const BLOCK: usize = 8;
    let (mut largest, mut vertex) = ([0.0_f64; BLOCK], 0.0_f64);
    let mut next = 1;
    for block in samples.windows(BLOCK + 2).step_by(BLOCK) {
        let Ok(block) = <&[f64; BLOCK + 2]>::try_from(block) else {
            break;
        };
        let mut steps = [0.0_f64; BLOCK + 1];
        for j in 0..BLOCK + 1 {
            steps[j] = block[j + 1] - block[j];
        }
        let mut turns = [1.0_f64; BLOCK];
        for j in 0..BLOCK {
            let a = block[j + 1].abs();
            largest[j] = if a > largest[j] { a } else { largest[j] };
            turns[j] = steps[j] * steps[j + 1];
        }
        let turn = turns
            .into_iter()
            .fold(1.0, |m, t| if t < m { t } else { m });
        if turn <= 0.0 {
            vertex = (next..next + BLOCK).fold(vertex, |v, j| crest_max(v, samples, j));
        }
        next += BLOCK;
    }
    // The first sample, and the middles and end the blocks left.
    let rest = samples.get(next..).unwrap_or(&[]);
    let peak = (samples.iter().take(1).chain(rest))
        .chain(&largest)
        .fold(0.0_f64, |m, a| m.max(a.abs()));
    let middles = next..samples.len().saturating_sub(1);
    peak.max(middles.fold(vertex, |v, j| crest_max(v, samples, j)))
}

/// `peak`, or the crest read between the samples at middle sample `j` ([`crest_at`]) if it is
/// one and higher.
#[inline(always)]
fn crest_max(peak: f64, samples: &[f64], j: usize) -> f64 {
    crest_at(samples, j).map_or(peak, |c| peak.max(c))
}

/// [`point_metrics`] of every response point of a solve (either solver), in point order.
pub fn response_metrics<P>(response: &Response<P>) -> Result<Vec<PointMetrics>, String> {
    response
        .points
        .iter()
        .map(|p| {
            point_metrics(&p.acceleration_mps2, response.dt_s, &response.window)
                .map_err(|e| format!("response point {}: {e}", p.name))
        })
        .collect()
}

/// Site usage, Table 7 (UK NA to BS EN 1991-2, 2008).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SiteUsage {
    /// Primary route for hospitals or other high-sensitivity routes: k1 = 0.6.
    Hospital,
    /// Primary route for a school: k1 = 0.8.
    School,
    /// Primary route for sports stadia or other high-usage routes: k1 = 0.8.
    Stadium,
    /// Major urban centre: k1 = 1.0.
    UrbanCentre,
    /// Suburban crossing: k1 = 1.3.
    Suburban,
    /// Rural environment: k1 = 1.6.
    Rural,
}

impl SiteUsage {
    /// k1 of Table 7.
    pub fn k1(self) -> f64 {
        match self {
            SiteUsage::Hospital => 0.6,
            SiteUsage::School | SiteUsage::Stadium => 0.8,
            SiteUsage::UrbanCentre => 1.0,
            SiteUsage::Suburban => 1.3,
            SiteUsage::Rural => 1.6,
        }
    }
}

/// Route redundancy, Table 8.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RouteRedundancy {
    /// Sole means of access: k2 = 0.7.
    SoleMeans,
    /// Primary route: k2 = 1.0.
    Primary,
    /// Alternative routes readily available: k2 = 1.3.
    Alternative,
}

impl RouteRedundancy {
    /// k2 of Table 8.
    pub fn k2(self) -> f64 {
        match self {
            RouteRedundancy::SoleMeans => 0.7,
            RouteRedundancy::Primary => 1.0,
            RouteRedundancy::Alternative => 1.3,
        }
    }
}

/// Height of the structure, Table 9.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BridgeHeight {
    /// Greater than 8 m: k3 = 0.7.
    Over8m,
    /// 4 m to 8 m: k3 = 1.0.
    From4To8m,
    /// Less than 4 m: k3 = 1.1.
    Under4m,
}

impl BridgeHeight {
    /// k3 of Table 9.
    pub fn k3(self) -> f64 {
        match self {
            BridgeHeight::Over8m => 0.7,
            BridgeHeight::From4To8m => 1.0,
            BridgeHeight::Under4m => 1.1,
        }
    }
}

/// The four factors of the UK NA limit, Eq. 2.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UkNaFactors {
    /// Site usage factor k1 (Table 7).
    pub k1: f64,
    /// Route redundancy factor k2 (Table 8).
    pub k2: f64,
    /// Structure height factor k3 (Table 9).
    pub k3: f64,
    /// Exposure factor k4, 1.0 unless determined otherwise for the project.
    pub k4: f64,
}

impl UkNaFactors {
    /// Factors from Tables 7–9, with k4 = 1.0.
    pub fn from_tables(
        usage: SiteUsage,
        redundancy: RouteRedundancy,
        height: BridgeHeight,
    ) -> Self {
        Self {
            k1: usage.k1(),
            k2: redundancy.k2(),
            k3: height.k3(),
            k4: 1.0,
        }
    }

    /// a_limit = 1.0 k1 k2 k3 k4 clamped to 0.5–2.0 m/s² (Eq. 2).
    pub fn limit_mps2(&self) -> f64 {
        (self.k1 * self.k2 * self.k3 * self.k4).clamp(0.5, 2.0)
    }

    /// True if a peak acceleration `a_max_mps2` does not exceed the limit.
    pub fn passes(&self, a_max_mps2: f64) -> bool {
        a_max_mps2 <= self.limit_mps2()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solver::modal::crest::quartic_crest;

    #[test]
    fn comfort_bounds_belong_to_the_better_class() {
        use ComfortClass::*;
        let cases = [
            (0.49, Cl1),
            (0.5, Cl2),
            (1.0, Cl2),
            (1.01, Cl3),
            (2.5, Cl3),
            (2.51, Cl4),
        ];
        for (a, class) in cases {
            assert_eq!(ComfortClass::from_peak(a), class, "a = {a}");
        }
    }

    /// Table 24: Aberfeldy, rural, sole means of access, 4–8 m high → 1.12 m/s²; the measured
    /// 2.14 m/s² fails it and is CL3 (Sec. 4.1.1.1).
    #[test]
    fn uk_na_aberfeldy_table24() {
        let f = UkNaFactors::from_tables(
            SiteUsage::Rural,
            RouteRedundancy::SoleMeans,
            BridgeHeight::From4To8m,
        );
        assert!((f.limit_mps2() - 1.12).abs() < 1e-12);
        assert!(!f.passes(2.14));
        assert_eq!(ComfortClass::from_peak(2.14), ComfortClass::Cl3);
    }

    /// Table 26: Złotnicka, suburban, primary route, ≤ 8 m → 1.3 m/s².
    #[test]
    fn uk_na_zlotnicka_table26() {
        let f = UkNaFactors::from_tables(
            SiteUsage::Suburban,
            RouteRedundancy::Primary,
            BridgeHeight::From4To8m,
        );
        assert!((f.limit_mps2() - 1.3).abs() < 1e-12);
        assert!(f.passes(0.14));
    }

    /// Eq. 2: the limit is clamped to 0.5–2.0 m/s².
    #[test]
    fn uk_na_limit_is_clamped() {
        let low = UkNaFactors::from_tables(
            SiteUsage::Hospital,
            RouteRedundancy::SoleMeans,
            BridgeHeight::Over8m,
        );
        assert_eq!(low.limit_mps2(), 0.5);
        let high = UkNaFactors {
            k1: 1.6,
            k2: 1.3,
            k3: 1.1,
            k4: 1.0,
        };
        assert_eq!(high.limit_mps2(), 2.0);
    }

    /// A sine of amplitude A has RMS A/√2 over whole periods; the 1-s RMS of a burst is
    /// found inside a longer quiet record; the window excludes what lies outside it.
    #[test]
    fn rms_and_running_rms() {
        let dt = 1e-3;
        let sine: Vec<f64> = (0..4000)
            .map(|i| 2.0 * (std::f64::consts::TAU * i as f64 * dt).sin())
            .collect();
        let m = point_metrics(
            &sine,
            dt,
            &[Range {
                start: 0,
                end: 4000,
            }],
        )
        .unwrap();
        assert!((m.a_rms_mps2 - 2.0 / 2f64.sqrt()).abs() < 1e-9);
        assert!((m.a_rms_1s_max_mps2 - 2.0 / 2f64.sqrt()).abs() < 1e-9);
        assert!((m.a_max_mps2 - 2.0).abs() < 1e-4);

        let mut burst = vec![0.0; 10_000];
        burst[5000..6000].fill(3.0);
        burst[9000] = 50.0;
        let m = point_metrics(
            &burst,
            dt,
            &[Range {
                start: 0,
                end: 8000,
            }],
        )
        .unwrap();
        // The burst's jumps (0, 0, 3, 3, 3) are read as crests between samples
        // (interpolated_peak): the quartic's maximum, 0.134 of the jump above it.
        let jump = quartic_crest([0.0, 0.0, 3.0, 3.0, 3.0]).unwrap();
        assert!((jump / 3.0 - 1.1336).abs() < 1e-4, "{jump}");
        assert_eq!(m.a_max_mps2, jump);
        assert!((m.a_rms_1s_max_mps2 - 3.0).abs() < 1e-12);
        assert!((m.a_rms_mps2 - (9.0_f64 / 8.0).sqrt()).abs() < 1e-12);
        assert_eq!(m.comfort, ComfortClass::Cl4);
    }

    #[test]
    fn the_running_crest_reads_what_the_stored_samples_read() {
        // Every length from none to a dozen samples, crests near both ends included: the
        // running crest gives the stored history's peak to the bit.
        let a: Vec<f64> = (0..12)
            .map(|i| (1.3 * i as f64 + 0.4).sin() + 0.2 * (3.1 * i as f64).cos())
            .collect();
        for n in 0..=a.len() {
            let mut crest = crate::solver::modal::crest::Crest::default();
            for &x in &a[..n] {
                crest.push(x);
            }
            let stored = interpolated_peak(&a[..n]);
            assert_eq!(crest.peak().to_bits(), stored.to_bits(), "{n} samples");
        }
    }

    /// A sinusoid at ω sampled every h, its crest anywhere from on a sample to halfway
    /// between two: the peak never overshoots; read by the quartic through five samples it
    /// misses at most 5 (ω h)⁶/1024 (the worst offset comes within 10 % of it), by the parabola
    /// through three (a crest one sample from an end) at most 1 − c − c (1 − c²)/2
    /// (c = cos(ω h/2)), which is below 3 (ω h)⁴/128 and reached halfway, where the largest
    /// sample alone misses 1 − c ≈ (ω h)²/8.
    #[test]
    fn interpolated_peak_of_a_sinusoid_misses_at_most_the_sixth_order_bound() {
        let dt = 1e-3;
        let peak_of = |samples: &[f64]| {
            let window = [Range {
                start: 0,
                end: samples.len(),
            }];
            point_metrics(samples, dt, &window).unwrap().a_max_mps2
        };
        for wh in [0.05_f64, 0.1, 0.2, 0.4, 0.8] {
            let quartic = 5.0 * wh.powi(6) / 1024.0;
            let mut worst = 0.0_f64;
            for k in 0..=50 {
                // Crest at sample 3 + k/100 of seven: two samples on each side of either
                // sample next to it.
                let offset = f64::from(k) / 100.0;
                let samples: Vec<f64> = (0..7)
                    .map(|n| 2.0 * (wh * (f64::from(n) - 3.0 - offset)).cos())
                    .collect();
                let miss = 1.0 - peak_of(&samples) / 2.0;
                assert!(
                    (-1e-15..=quartic + 1e-15).contains(&miss),
                    "ω h {wh}, crest offset {offset}: missed {miss:e}, bound {quartic:e}"
                );
                worst = worst.max(miss);
            }
            assert!(worst >= 0.9 * quartic, "ω h {wh}: worst {worst:e}");
            // Three samples, the crest halfway and upside down: the parabola's miss, and the
            // samples alone off by (ω h)²/8.
            let c = (0.5 * wh).cos();
            let parabola = 1.0 - c - c * (1.0 - c * c) / 2.0;
            assert!(parabola <= 3.0 * wh.powi(4) / 128.0, "ω h {wh}");
            let halfway: Vec<f64> = (0..3)
                .map(|n| -2.0 * (wh * (f64::from(n) - 1.5)).cos())
                .collect();
            assert!(
                (1.0 - peak_of(&halfway) / 2.0 - parabola).abs() < 1e-12,
                "ω h {wh}"
            );
            let sampled = halfway.iter().fold(0.0_f64, |m, a| m.max(a.abs()));
            assert!((1.0 - sampled / 2.0 - (1.0 - c)).abs() < 1e-12);
        }
    }

    /// The metrics as first written: squares stored, a plain pass for the peak, a sum of the
    /// squares, and a sliding window over them. The one-pass code must give their bits.
    fn reference(a: &[f64], dt_s: f64, window: &[Range<usize>]) -> (f64, f64, f64) {
        let span = (1.0 / dt_s).round().max(1.0) as usize;
        let (mut peak, mut sum_sq, mut count, mut rms_1s) = (0.0_f64, 0.0, 0usize, 0.0_f64);
        for r in window {
            let samples = &a[r.clone()];
            if samples.is_empty() {
                continue;
            }
            let squares: Vec<f64> = samples.iter().map(|a| a * a).collect();
            let mut p = samples.iter().fold(0.0_f64, |m, a| m.max(a.abs()));
            for j in 1..samples.len().saturating_sub(1) {
                if let Some(c) = crest_at(samples, j) {
                    p = p.max(c);
                }
            }
            peak = peak.max(p);
            sum_sq += squares.iter().sum::<f64>();
            count += samples.len();
            let w = span.min(squares.len());
            let mut running: f64 = squares[..w].iter().sum();
            let mut best = running;
            for i in w..squares.len() {
                running += squares[i] - squares[i - w];
                best = best.max(running);
            }
            rms_1s = rms_1s.max((best.max(0.0) / w as f64).sqrt());
        }
        (peak, (sum_sq / count as f64).sqrt(), rms_1s)
    }

    /// Histories of every length up to 70 and one of 9 000 samples (a swelling crossing
    /// response with a second harmonic and some noise, flat stretches, exact zeros and −0),
    /// with one to three ranges and running windows of 1 to 300 samples: every figure has the
    /// reference's bits.
    #[test]
    fn one_pass_metrics_keep_the_bits_of_the_plain_passes() {
        let mut state = 0x2545_f491_4f6c_dd1d_u64;
        let mut noise = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let history = |n: usize, noise: &mut dyn FnMut() -> f64| -> Vec<f64> {
            (0..n)
                .map(|i| {
                    let t = i as f64 * 0.005;
                    let a = (t / 45.0 * 3.0).sin() * 0.8 * (std::f64::consts::TAU * 1.59 * t).sin()
                        + 0.05 * (std::f64::consts::TAU * 3.18 * t).cos()
                        + 1e-3 * noise();
                    match i % 97 {
                        10..=13 => 0.25,
                        20 => 0.0,
                        21 => -0.0,
                        _ => a,
                    }
                })
                .collect()
        };
        let mut cases = 0;
        for n in (1..=70).chain([9000]) {
            let a = history(n, &mut noise);
            let windows = [
                vec![Range { start: 0, end: n }],
                vec![Range {
                    start: n / 3,
                    end: n,
                }],
                vec![0..n / 2, n / 2 + 1..n],
                vec![0..n / 4, n / 4..n / 2, (n / 2 + n / 8)..n],
            ];
            for window in &windows {
                for dt_s in [1.0, 0.5, 1.0 / 3.0, 0.2, 0.1, 1.0 / 7.0, 0.005, 1.0 / 300.0] {
                    if window.iter().all(|r| r.is_empty()) {
                        continue;
                    }
                    let m = point_metrics(&a, dt_s, window).unwrap();
                    let got = (m.a_max_mps2, m.a_rms_mps2, m.a_rms_1s_max_mps2);
                    let want = reference(&a, dt_s, window);
                    assert_eq!(
                        [got.0.to_bits(), got.1.to_bits(), got.2.to_bits()],
                        [want.0.to_bits(), want.1.to_bits(), want.2.to_bits()],
                        "{n} samples, window {window:?}, dt {dt_s}: {got:?} against {want:?}"
                    );
                    cases += 1;
                }
            }
        }
        assert!(cases > 2000, "{cases} cases");
    }

    #[test]
    fn empty_or_bad_window_is_an_error() {
        assert!(point_metrics(&[1.0; 10], 1e-3, &[]).is_err());
        assert!(point_metrics(&[1.0; 10], 1e-3, &[Range { start: 5, end: 20 }]).is_err());
        assert!(point_metrics(&[1.0; 10], 0.0, &[Range { start: 0, end: 10 }]).is_err());
    }
}

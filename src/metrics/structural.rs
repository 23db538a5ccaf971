//! Structural response metrics per response point: peak and RMS acceleration while pedestrians
//! are on the structure, the largest 1-s running RMS, the Sétra/HiVoSS comfort class (Table 6)
//! and the UK NA acceleration limit (Eq. 2, Tables 7–9).
//!
//! The peak is read between samples ([`interpolated_peak`]), so it does not depend on where
//! the samples fall and a larger step keeps it (docs/models.md "Default step").

use crate::solver::modal::crest::crest_at;
use crate::solver::response::{Interval, Response};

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

/// Metrics of an acceleration history sampled every `dt_s` over the intervals `window`
/// (sorted, disjoint, within the record). A 1-s RMS never spans a gap between intervals.
///
/// The peak is read among the samples inside each interval ([`interpolated_peak`]). The mean
/// square is the integral of a² over the window ([`integral_sq`]: exact ends, so an edge
/// between two samples does not move it by O(h) as a mean of the samples inside would),
/// divided by its length. The 1-s RMS is the largest such mean over 1 s (round(1/h) steps):
/// over every second that starts on an edge between two steps inside an interval (the
/// largest read between such starts, [`largest_second`]) and its first and last second, from
/// its edge; over the whole interval if that is shorter (docs/models.md "Default step").
pub fn point_metrics(
    acceleration_mps2: &[f64],
    dt_s: f64,
    window: &[Interval],
) -> Result<PointMetrics, String> {
    if !(dt_s.is_finite() && dt_s > 0.0) {
        return Err(format!("sample interval must be positive, got {dt_s} s"));
    }
    let a = acceleration_mps2;
    let last = a.len().saturating_sub(1) as f64;
    let span = (1.0 / dt_s).round().max(1.0) as usize;
    let (mut peak, mut sum_sq, mut length, mut rms_1s) = (0.0_f64, 0.0, 0.0, 0.0_f64);
    for w in window {
        // In steps from the first sample; an end up to a billionth past the last sample (a
        // product n·h divided by h again, a few ulps of n off) is on it.
        let (from, to) = (w.start_s / dt_s, w.end_s / dt_s);
        if !(from >= 0.0 && from <= to && to <= last + 1e-9 * last.max(1.0)) || a.is_empty() {
            return Err(format!(
                "window {}–{} s is not within the record of {} samples every {dt_s} s",
                w.start_s,
                w.end_s,
                a.len()
            ));
        }
        let (from, to) = (from.min(last), to.min(last));
        let inside = &a[w.samples(dt_s, a.len())];
        if !inside.is_empty() {
            peak = peak.max(interpolated_peak(inside));
        }
        if to == from {
            continue;
        }
        let total = integral_sq(a, from, to);
        let seconds = span as f64;
        let mean_1s = if to - from <= seconds {
            total / (to - from)
        } else {
            let first = integral_sq(a, from, from + seconds);
            let end = integral_sq(a, to - seconds, to);
            largest_second(a, whole_steps(from, to), span)
                .map_or(first, |r| r.max(first))
                .max(end)
                / seconds
        };
        rms_1s = rms_1s.max(mean_1s.max(0.0).sqrt());
        sum_sq += total;
        length += to - from;
    }
    if length == 0.0 {
        return Err("the window has no length: no pedestrian was on the structure".into());
    }
    Ok(PointMetrics {
        a_max_mps2: peak,
        a_rms_mps2: (sum_sq / length).sqrt(),
        a_rms_1s_max_mps2: rms_1s,
        comfort: ComfortClass::from_peak(peak),
    })
}

/// ∫ a² dt from `from` to `to` (in steps from the first sample, 0 ≤ from ≤ to ≤ the last
/// sample), in steps (times h: m²/s³). Sample j stands for its step, j − ½ to j + ½: the
/// whole steps inside are summed (the midpoint rule) with the rule's end correction
/// (f′(q) − f′(p))/24 at their outer edges p, q (Euler–Maclaurin, f = a², f′ at an edge the
/// difference of the two samples beside it), which leaves O(h⁴) of the O(h²) a plain sum
/// misses; the parts of a step at the two ends go by Gauss–Legendre on a cubic through the
/// four samples around them ([`piece_sq`]). Exact for a linear a.
fn integral_sq(a: &[f64], from: f64, to: f64) -> f64 {
    let (p, q) = whole_steps(from, to);
    if q < p {
        return piece_sq(a, from, to);
    }
    let f = |j: usize| a[j] * a[j];
    let slope = |j: usize| f(j) - f(j - 1);
    let whole: f64 = (p..q).map(f).sum();
    whole
        + (slope(q) - slope(p)) / 24.0
        + piece_sq(a, from, p as f64 - 0.5)
        + piece_sq(a, q as f64 - 0.5, to)
}

/// The whole steps of samples inside `from`–`to` (in steps), as the edges p − ½ and q − ½ of
/// the first and last: samples p..q (none if q ≤ p; q = p − 1 when both ends lie in one step).
fn whole_steps(from: f64, to: f64) -> (usize, usize) {
    ((from + 0.5).ceil() as usize, (to + 0.5).floor() as usize)
}

/// ∫ a² over `from`–`to` (in steps, at most one step apart): three-point Gauss–Legendre on
/// the cubic through the four samples around (exact for a cubic a² of a linear a and for a²
/// up to degree five).
fn piece_sq(a: &[f64], from: f64, to: f64) -> f64 {
    if to <= from {
        return 0.0;
    }
    let (mid, half) = (0.5 * (from + to), 0.5 * (to - from));
    let node = half * (0.6_f64).sqrt();
    let sq = |x: f64| {
        let v = cubic_at(a, x);
        v * v
    };
    half * (5.0 * sq(mid - node) + 8.0 * sq(mid) + 5.0 * sq(mid + node)) / 9.0
}

/// The history at `x` (in steps) by the cubic through the four samples around it (the
/// nearest four at the record's ends; the line through two if it has fewer than four).
fn cubic_at(a: &[f64], x: f64) -> f64 {
    let n = a.len();
    if n < 4 {
        let i = (x.floor().max(0.0) as usize).min(n.saturating_sub(2));
        let t = x - i as f64;
        return a[i] + t * (a[(i + 1).min(n - 1)] - a[i]);
    }
    let i = (x.floor().max(0.0) as usize).clamp(1, n - 3);
    let t = x - i as f64;
    let (y0, y1, y2, y3) = (a[i - 1], a[i], a[i + 1], a[i + 2]);
    let (tm, t1, t2) = (t + 1.0, t - 1.0, t - 2.0);
    (-t * t1 * t2 * y0 + 3.0 * tm * t1 * t2 * y1 - 3.0 * tm * t * t2 * y2 + tm * t * t1 * y3) / 6.0
}

/// The largest ∫ a² (in steps) over `w` whole steps between the edges `p` − ½ and `q` − ½
/// ([`integral_sq`]'s sum with its end correction, at every start one step apart), read
/// between starts as the peak is between samples ([`crest_at`]: the running integral ripples
/// at twice the response's frequency, and its starts alone would be O(h²) low); None if fewer
/// than `w` steps. Only crests within the largest change between neighbouring starts of the
/// largest start are read: a crest's parabola rises above it by at most an eighth of its
/// bend, a quarter of that change (the quartic differs from it by a sixth-order term), so a
/// lower crest cannot come out on top, and the run's few hundred crests are not all read.
fn largest_second(a: &[f64], (p, q): (usize, usize), w: usize) -> Option<f64> {
    if q < p + w {
        return None;
    }
    // The squares from the sample before the first whole step to the one after the last.
    let f: Vec<f64> = a[p - 1..=q].iter().map(|x| x * x).collect();
    // The second from edge i − ½ (i = 1 the first) sums f[i..i + w]: each start adds the
    // square that enters (f[i + w − 1], the first of `enter`) and drops the one that left
    // (f[i − 1], the first of `leave`); slices walked in step, with no index to check.
    let mut running: f64 = f[1..=w].iter().sum();
    let mut integrals = Vec::with_capacity(q + 1 - w - p);
    for (i, (enter, leave)) in f[w..].windows(2).zip(f.windows(2)).enumerate() {
        if i > 0 {
            running += enter[0] - leave[0];
        }
        integrals.push(running + ((enter[1] - enter[0]) - (leave[1] - leave[0])) * (1.0 / 24.0));
    }
    let largest = integrals.iter().fold(f64::NEG_INFINITY, |m, &x| m.max(x));
    let change = integrals
        .windows(2)
        .fold(0.0_f64, |m, d| m.max((d[1] - d[0]).abs()));
    let read = (1..integrals.len().saturating_sub(1))
        .filter(|&j| integrals[j] >= largest - change)
        .filter_map(|j| crest_at(&integrals, j))
        .fold(largest, f64::max);
    Some(read)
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
    // Blocks of BLOCK samples: |a| goes into as many running maxima, which give the largest
    // sample. A crest read between samples is a polynomial through them at most a step from
    // its middle, at most CREST_GAIN times the largest |a| of its samples, so a crest whose
    // samples all lie below the largest sample over that cannot come out on top and is not
    // read. A maximum does not depend on the order it is taken in (no value here is −0, and
    // NaN is skipped either way), so the peak has the bits of a plain pass's.
    const BLOCK: usize = 8;
    let mut largest = [0.0_f64; BLOCK];
    let blocks = samples.chunks_exact(BLOCK);
    let rest = blocks.remainder();
    for block in blocks {
        for (m, a) in largest.iter_mut().zip(block) {
            let a = a.abs();
            *m = if a > *m { a } else { *m };
        }
    }
    let sampled = rest
        .iter()
        .chain(&largest)
        .fold(0.0_f64, |m, a| m.max(a.abs()));
    // Then blocks of BLOCK middle samples: a cheap test says whether a middle sample lies
    // between a step up and a step down (or beside a flat step), as every crest of |a| does;
    // only those go to `crest_max`, and of them only the ones high enough. (A NaN product of
    // steps, skipped by the test, comes only of an infinite step beside a flat one, whose
    // vertex is NaN and skipped by `crest_max` as well.)
    let high = |j: usize| {
        let near = &samples[j.saturating_sub(2)..(j + 3).min(samples.len())];
        CREST_GAIN * near.iter().fold(0.0_f64, |m, a| m.max(a.abs())) >= sampled
    };
    let mut vertex = 0.0_f64;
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
            turns[j] = steps[j] * steps[j + 1];
        }
        let turn = turns
            .into_iter()
            .fold(1.0, |m, t| if t < m { t } else { m });
        if turn <= 0.0 {
            // A middle sample between two steps of one sign is no crest (`crest_at` says None).
            for (j, &t) in (next..).zip(&turns) {
                if t <= 0.0 && high(j) {
                    vertex = crest_max(vertex, samples, j);
                }
            }
        }
        next += BLOCK;
    }
    // The middles the blocks left.
    let middles = next..samples.len().saturating_sub(1);
    sampled.max(middles.fold(vertex, |v, j| crest_max(v, samples, j)))
}

/// How far above the largest |a| of its samples a crest read between them can rise, with a
/// margin for rounding: the quartic through five samples a step apart (nodes −2..2) reaches at
/// most their Lebesgue constant on [−1, 1], 89/64 = 1.390625 (at ±½), times their largest
/// |a|; the parabola through three, its vertex within half a step, at most 5/4.
const CREST_GAIN: f64 = 1.4;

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

    /// The quartic through nodes −2..2 reaches at most 89/64 of its largest sample on [−1, 1]
    /// (the Lebesgue constant there, at ±½) and the parabola through −1..1 at most 5/4 on
    /// [−½, ½]: [`CREST_GAIN`] holds both.
    #[test]
    fn crest_gain_bounds_the_interpolants() {
        let lebesgue = |nodes: &[f64], u: f64| -> f64 {
            (0..nodes.len())
                .map(|i| {
                    (0..nodes.len())
                        .filter(|&k| k != i)
                        .map(|k| (u - nodes[k]) / (nodes[i] - nodes[k]))
                        .product::<f64>()
                        .abs()
                })
                .sum()
        };
        let quartic = (0..=2000)
            .map(|k| lebesgue(&[-2.0, -1.0, 0.0, 1.0, 2.0], -1.0 + f64::from(k) / 1000.0))
            .fold(0.0_f64, f64::max);
        let parabola = (0..=1000)
            .map(|k| lebesgue(&[-1.0, 0.0, 1.0], -0.5 + f64::from(k) / 1000.0))
            .fold(0.0_f64, f64::max);
        assert!((quartic - 89.0 / 64.0).abs() < 1e-12, "{quartic}");
        assert!((parabola - 1.25).abs() < 1e-12, "{parabola}");
        assert!(CREST_GAIN > quartic * (1.0 + 1e-3) && CREST_GAIN > parabola);
    }

    /// Skipping the low crests changes no bit: the peak equals the largest of every sample
    /// and every crest read, on histories whose crests rise and fall around the cut-off (a
    /// swelling beat of two sinusoids and steps near the Nyquist rate, with noise).
    #[test]
    fn skipping_low_crests_changes_no_bit() {
        let mut seed = 0x2545_f491_4f6c_dd1d_u64;
        let mut noise = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        for case in 0..200_u32 {
            let wh = 0.05 + 2.5 * f64::from(case) / 200.0;
            let len = 5 + (case * 7 % 400) as usize;
            let samples: Vec<f64> = (0..len)
                .map(|n| {
                    let t = n as f64;
                    (wh * t).sin() * (1.0 + 0.6 * (0.013 * t).sin())
                        + 0.7 * (1.7 * wh * t + 1.0).cos()
                        + 0.05 * noise()
                })
                .collect();
            let every = (1..len.saturating_sub(1)).fold(0.0_f64, |v, j| crest_max(v, &samples, j));
            let plain = samples.iter().fold(every, |m, a| m.max(a.abs()));
            assert_eq!(
                interpolated_peak(&samples).to_bits(),
                plain.to_bits(),
                "case {case}"
            );
        }
    }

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

    /// The whole record as the window: from the first sample to the last.
    fn whole(samples: &[f64], dt_s: f64) -> [Interval; 1] {
        [Interval {
            start_s: 0.0,
            end_s: samples.len().saturating_sub(1) as f64 * dt_s,
        }]
    }

    /// A sine of amplitude A has RMS A/√2 over whole periods; the 1-s RMS of a burst is
    /// found inside a longer quiet record; the window excludes what lies outside it.
    #[test]
    fn rms_and_running_rms() {
        let dt = 1e-3;
        let sine: Vec<f64> = (0..=4000)
            .map(|i| 2.0 * (std::f64::consts::TAU * i as f64 * dt).sin())
            .collect();
        let m = point_metrics(&sine, dt, &whole(&sine, dt)).unwrap();
        assert!((m.a_rms_mps2 - 2.0 / 2f64.sqrt()).abs() < 1e-9);
        assert!((m.a_rms_1s_max_mps2 - 2.0 / 2f64.sqrt()).abs() < 1e-9);
        assert!((m.a_max_mps2 - 2.0).abs() < 1e-4);

        // A smooth burst 3 sin²(π (t − 5)) from 5 to 6 s: ∫ a² = 9 · 3/8 over that second.
        let mut burst = vec![0.0; 10_000];
        for (i, a) in burst.iter_mut().enumerate().take(6000).skip(5000) {
            *a = 3.0 * (std::f64::consts::PI * (i as f64 * dt - 5.0)).sin().powi(2);
        }
        burst[9000] = 50.0;
        let eight = [Interval {
            start_s: 0.0,
            end_s: 8.0,
        }];
        let m = point_metrics(&burst, dt, &eight).unwrap();
        assert!((m.a_max_mps2 - 3.0).abs() < 1e-12, "{}", m.a_max_mps2);
        let second: f64 = 9.0 * 3.0 / 8.0;
        assert!((m.a_rms_1s_max_mps2 / second.sqrt() - 1.0).abs() < 1e-9);
        assert!((m.a_rms_mps2 / (second / 8.0).sqrt() - 1.0).abs() < 1e-9);
        assert_eq!(m.comfort, ComfortClass::Cl4);
        // At a jump (0, 0, 3, 3, 3) the quartic reads a crest between samples, 0.134 of the
        // jump above it (interpolated_peak).
        let mut step = vec![0.0; 10];
        step[5..].fill(3.0);
        let jump = quartic_crest([0.0, 0.0, 3.0, 3.0, 3.0]).unwrap();
        assert!((jump / 3.0 - 1.1336).abs() < 1e-4, "{jump}");
        assert_eq!(
            point_metrics(&step, dt, &whole(&step, dt))
                .unwrap()
                .a_max_mps2,
            jump
        );
    }

    /// A window whose edges fall between samples, 0.3004 s to 2.7007 s. For a = t the
    /// integrals are t³/3 and the scheme is exact (to rounding), where a plain mean of the
    /// samples inside is off by O(h) (5e-5 at h = 1 ms); the largest second is the last.
    #[test]
    fn window_edges_between_samples_keep_the_rms() {
        let dt = 1e-3;
        let ramp: Vec<f64> = (0..3000).map(|i| i as f64 * dt).collect();
        let (s, e) = (0.3004, 2.7007);
        let window = [Interval {
            start_s: s,
            end_s: e,
        }];
        let m = point_metrics(&ramp, dt, &window).unwrap();
        let cube = |t: f64| t * t * t / 3.0;
        let rms = ((cube(e) - cube(s)) / (e - s)).sqrt();
        let rms_1s = (cube(e) - cube(e - 1.0)).sqrt();
        assert!((m.a_rms_mps2 / rms - 1.0).abs() < 1e-12, "{}", m.a_rms_mps2);
        assert!(
            (m.a_rms_1s_max_mps2 / rms_1s - 1.0).abs() < 1e-12,
            "{}",
            m.a_rms_1s_max_mps2
        );
        let inside = &ramp[window[0].samples(dt, ramp.len())];
        let plain = (inside.iter().map(|a| a * a).sum::<f64>() / inside.len() as f64).sqrt();
        assert!((plain / rms - 1.0).abs() > 3e-5, "{plain}");
    }

    /// A 1.59 Hz sine swelling as a resonant crossing does, sampled at 50, 25 and 12.5 ms,
    /// over a window with edges between samples: the RMS and the 1-s RMS against the
    /// integrals of the sampled function itself (its mean square by Simpson's rule at 1 µs,
    /// the 1-s mean square at every start 0.1 ms apart, then read between starts as the
    /// scheme does). The misses fall about as h⁴ (at least tenfold per halving of the step:
    /// 1.6e-4, 6.9e-6, 3.1e-7 for the RMS) and stay within the rule's term for them at the
    /// signal's highest frequency (docs/models.md "Default step").
    #[test]
    fn rms_of_a_swelling_sine_converges_as_h_to_the_fourth() {
        let omega = std::f64::consts::TAU * 1.59;
        let signal = |t: f64| (0.2 + t / 6.0) * (omega * t).sin() + 0.1 * (2.0 * omega * t).cos();
        let (s, e) = (0.5137, 4.2211);
        let simpson = |from: f64, to: f64, n: usize| {
            let h = (to - from) / n as f64;
            let sq = |t: f64| signal(t).powi(2);
            let inner: f64 = (1..n)
                .map(|i| sq(from + i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 })
                .sum();
            (sq(from) + sq(to) + inner) * h / 3.0
        };
        let rms = (simpson(s, e, 4_000_000) / (e - s)).sqrt();
        let starts: Vec<f64> = (0..)
            .map(|i| s + f64::from(i) * 1e-4)
            .take_while(|&t| t + 1.0 <= e)
            .map(|t| simpson(t, t + 1.0, 2000))
            .collect();
        let rms_1s = interpolated_peak(&starts).sqrt();
        let miss = |dt: f64| {
            let a: Vec<f64> = (0..=(5.0 / dt) as usize)
                .map(|i| signal(i as f64 * dt))
                .collect();
            let window = [Interval {
                start_s: s,
                end_s: e,
            }];
            let m = point_metrics(&a, dt, &window).unwrap();
            [m.a_rms_mps2 / rms - 1.0, m.a_rms_1s_max_mps2 / rms_1s - 1.0]
        };
        let [coarse, middle, fine] = [0.05, 0.025, 0.0125].map(miss);
        // The rule's term at the signal's highest frequency: 1.2e-3 at 50 ms.
        let bound = |dt: f64| 17.0 / 5760.0 * (2.0 * 2.0 * omega * dt).powi(3) * dt;
        for k in 0..2 {
            let all = format!("{k}: {coarse:?} {middle:?} {fine:?}");
            for (dt, m) in [(0.05, coarse[k]), (0.025, middle[k]), (0.0125, fine[k])] {
                assert!(m.abs() <= bound(dt), "{all}");
            }
            assert!(coarse[k].abs() >= 10.0 * middle[k].abs(), "{all}");
            assert!(middle[k].abs() >= 10.0 * fine[k].abs(), "{all}");
        }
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
            point_metrics(samples, dt, &whole(samples, dt))
                .unwrap()
                .a_max_mps2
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

    #[test]
    fn empty_or_bad_window_is_an_error() {
        let span = |start_s, end_s| [Interval { start_s, end_s }];
        assert!(point_metrics(&[1.0; 10], 1e-3, &[]).is_err());
        assert!(point_metrics(&[1.0; 10], 1e-3, &span(5e-3, 20e-3)).is_err());
        assert!(point_metrics(&[1.0; 10], 1e-3, &span(5e-3, 4e-3)).is_err());
        assert!(point_metrics(&[1.0; 10], 1e-3, &span(5e-3, 5e-3)).is_err());
        assert!(point_metrics(&[1.0; 10], 0.0, &span(0.0, 9e-3)).is_err());
        // A window of no length on the last sample, its start a few ulps past it (n·h / h):
        // no length, not a negative one.
        assert!(point_metrics(&[1.0, 1.0], 1.0, &span(1.0 + 5e-10, 1.0 + 5e-10)).is_err());
        // An end past the last sample by rounding alone counts as on it in a long record too
        // (the rounding grows with the sample count).
        let long: Vec<f64> = (0..3000).map(|i| (0.01 * f64::from(i)).sin()).collect();
        let end_s = 2999.0 * 1e-3;
        let exact = point_metrics(&long, 1e-3, &span(0.0, end_s)).unwrap();
        let over = point_metrics(&long, 1e-3, &span(0.0, end_s * (1.0 + 1e-12))).unwrap();
        assert!((over.a_rms_mps2 / exact.a_rms_mps2 - 1.0).abs() < 1e-12);
    }
}

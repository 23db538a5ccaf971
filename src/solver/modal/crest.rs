//! A peak read between samples: through a sampled crest of |a| and its neighbours goes a
//! polynomial whose maximum is the crest's height, the quartic through five samples where the
//! crest has two on each side, else the parabola through three (docs/models.md "Default step"
//! derives their errors). The structural peak (`metrics::structural::interpolated_peak`) and
//! the SMD body peak of every step loop read their crests here, so both follow the step the
//! same way.

/// The vertex of the parabola through three samples a step apart when the middle one is a
/// crest of |a| (at least as large as both neighbours in its own sign, the three bending
/// down); None otherwise.
#[inline(always)]
pub fn parabola_crest(left: f64, middle: f64, right: f64) -> Option<f64> {
    // A middle sample between two steps of one sign is no crest: the cheap test first, for the
    // every-step callers (the body's streaming `Crest`). The test below says None to each
    // such sample, and to every NaN product of steps too.
    let turn = (middle - left) * (right - middle);
    if turn > 0.0 || turn.is_nan() {
        return None;
    }
    // In the sign of the middle sample, an extremum of |a| is a maximum of s·a.
    let s = if middle < 0.0 { -1.0 } else { 1.0 };
    let (left, middle, right) = (s * left, s * middle, s * right);
    let curvature = left - 2.0 * middle + right;
    (middle >= left && middle >= right && curvature < 0.0).then(|| {
        // Vertex of the parabola: middle + b²/(4|c|), b = (right − left)/2, c = curvature/2;
        // it lies within half a step of the middle sample, so it adds at most |c|/4.
        let slope = right - left;
        middle - slope * slope / (8.0 * curvature)
    })
}

/// Newton steps from the parabola's vertex to the quartic's: each squares the offset's
/// relative error, which starts at O((ω h)²), so three leave it below rounding.
const NEWTON_STEPS: usize = 3;

/// The largest value of the quartic through five samples a step apart (`w`, the crest in the
/// middle) when the middle one is a crest of |a| as [`parabola_crest`] tells it from its two
/// neighbours; None otherwise. For a sinusoid at ω sampled every h it misses at most
/// 5 (ω h)⁶/1024 of the crest, against the parabola's 3 (ω h)⁴/128. Where the quartic does
/// not bend down along the way from the parabola's vertex, or its vertex lies more than a step
/// from the middle sample (no smooth crest does), the parabola's vertex stands.
#[inline(always)]
pub fn quartic_crest(w: [f64; 5]) -> Option<f64> {
    let parabola = parabola_crest(w[1], w[2], w[3])?;
    let s = if w[2] < 0.0 { -1.0 } else { 1.0 };
    let [l2, l1, m, r1, r2] = w.map(|a| s * a);
    // p(u) = m + a1 u + a2 u² + a3 u³ + a4 u⁴ through u = −2..2, from the samples' odd and even
    // parts one and two steps out.
    let (odd1, odd2) = (r1 - l1, r2 - l2);
    let (even1, even2) = (r1 + l1 - 2.0 * m, r2 + l2 - 2.0 * m);
    let a3 = (odd2 - 2.0 * odd1) / 12.0;
    let a1 = 0.5 * odd1 - a3;
    let a4 = (even2 - 4.0 * even1) / 24.0;
    let a2 = 0.5 * even1 - a4;
    let mut u = -odd1 / (2.0 * even1);
    for _ in 0..NEWTON_STEPS {
        let slope = a1 + u * (2.0 * a2 + u * (3.0 * a3 + u * 4.0 * a4));
        let bend = 2.0 * a2 + u * (6.0 * a3 + u * 12.0 * a4);
        if !bend.is_finite() || bend >= 0.0 {
            return Some(parabola);
        }
        u -= slope / bend;
    }
    if u.is_nan() || u.abs() > 1.0 {
        return Some(parabola);
    }
    Some(m + u * (a1 + u * (a2 + u * (a3 + u * a4))))
}

/// The crest of |a| at middle sample `j` of `samples` (1 ≤ j ≤ len − 2), read between the
/// samples: by [`quartic_crest`] where two samples stand on each side, else by
/// [`parabola_crest`]; None if sample `j` is no crest.
#[inline(always)]
pub fn crest_at(samples: &[f64], j: usize) -> Option<f64> {
    match samples.get(j.wrapping_sub(2)..j + 3) {
        Some(&[l2, l1, m, r1, r2]) => quartic_crest([l2, l1, m, r1, r2]),
        _ => parabola_crest(samples[j - 1], samples[j], samples[j + 1]),
    }
}

/// The largest |a| of a run of consecutive samples fed one at a time, read between them as
/// [`crest_at`] reads a stored run: what a step loop keeps of an SMD body's acceleration.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Crest {
    /// The four latest samples, oldest first (the latest last).
    recent: [f64; 4],
    /// Samples fed so far, up to 4.
    fed: u8,
    peak: f64,
}

impl Crest {
    /// Feed the next sample. From the fifth on, the sample two back now has two samples on
    /// each side and is read by the quartic; the third reads the first middle (the second
    /// sample, one from the start) by the parabola, as [`crest_at`] does.
    #[inline(always)]
    pub fn push(&mut self, a: f64) {
        let [r0, r1, r2, r3] = self.recent;
        match self.fed {
            4 => {
                if let Some(crest) = quartic_crest([r0, r1, r2, r3, a]) {
                    self.peak = self.peak.max(crest);
                }
            }
            2 => {
                if let Some(crest) = parabola_crest(r2, r3, a) {
                    self.peak = self.peak.max(crest);
                }
                self.fed += 1;
            }
            _ => self.fed += 1,
        }
        self.peak = self.peak.max(a.abs());
        self.recent = [r1, r2, r3, a];
    }

    /// The largest |a| so far, between the samples (0 before any sample): with the crest the
    /// last-but-one sample makes with the parabola (its right side has one sample).
    pub fn peak(&self) -> f64 {
        let [_, r1, r2, r3] = self.recent;
        let pending = (self.fed >= 4)
            .then(|| parabola_crest(r1, r2, r3))
            .flatten();
        pending.map_or(self.peak, |c| self.peak.max(c))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_crest_is_read_at_the_parabola_vertex() {
        // Samples of 1 − (t − 0.3)² at t = −1, 0, 1: the vertex is 1 at t = 0.3.
        let f = |t: f64| 1.0 - (t - 0.3) * (t - 0.3);
        let c = parabola_crest(f(-1.0), f(0.0), f(1.0)).unwrap();
        assert!((c - 1.0).abs() < 1e-15, "{c}");
        // The same crest of −a, and no crest on a slope or in a trough.
        let c = parabola_crest(-f(-1.0), -f(0.0), -f(1.0)).unwrap();
        assert!((c - 1.0).abs() < 1e-15, "{c}");
        assert_eq!(parabola_crest(0.0, 1.0, 2.0), None);
        assert_eq!(parabola_crest(1.0, 0.5, 1.0), None);
    }

    #[test]
    fn a_crest_with_two_samples_a_side_is_read_at_the_quartic_maximum() {
        // Samples of 1 − (t − 0.3)² − (t − 0.3)⁴/10 at t = −2..2: the quartic is itself, its
        // maximum 1 at t = 0.3, where the parabola through the middle three reads more.
        let f = |t: f64| 1.0 - (t - 0.3).powi(2) - 0.1 * (t - 0.3).powi(4);
        let w = [-2.0, -1.0, 0.0, 1.0, 2.0].map(f);
        let c = quartic_crest(w).unwrap();
        assert!((c - 1.0).abs() < 1e-14, "{c}");
        assert!(parabola_crest(w[1], w[2], w[3]).unwrap() > 1.0 + 1e-4);
        assert_eq!(quartic_crest(w.map(|a| -a)), Some(c));
        assert_eq!(quartic_crest([0.0, 0.0, 1.0, 2.0, 3.0]), None);
    }

    #[test]
    fn the_running_crest_is_the_peak_of_its_samples_between_them() {
        let samples: Vec<f64> = (0..400).map(|i| (0.37 * i as f64 + 0.2).sin()).collect();
        let mut crest = Crest::default();
        for &a in &samples {
            crest.push(a);
        }
        let sampled = samples.iter().fold(0.0_f64, |m, a| m.max(a.abs()));
        assert!(crest.peak() > sampled && crest.peak() <= 1.0 + 1e-9);
        // Two samples have no crest between them.
        let mut two = Crest::default();
        two.push(0.5);
        two.push(-0.7);
        assert_eq!(two.peak(), 0.7);
    }
}

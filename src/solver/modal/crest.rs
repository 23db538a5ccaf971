//! A peak read between samples: the parabola through a sampled crest of |a| and its two
//! neighbours gives the crest's height (docs/models.md "Default step" derives its error). The
//! structural peak (`metrics::structural::interpolated_peak`) and the SMD body peak of every
//! step loop read their crests here, so both follow the step the same way.

/// The vertex of the parabola through three samples a step apart when the middle one is a
/// crest of |a| (at least as large as both neighbours in its own sign, the three bending
/// down); None otherwise.
#[inline(always)]
pub fn parabola_crest(left: f64, middle: f64, right: f64) -> Option<f64> {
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

/// The largest |a| of a run of consecutive samples fed one at a time, read between them as
/// [`parabola_crest`] does: what a step loop keeps of an SMD body's acceleration.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Crest {
    /// The two latest samples, oldest first.
    before: f64,
    last: f64,
    /// Samples fed so far, up to 2 (a crest needs both neighbours).
    fed: u8,
    peak: f64,
}

impl Crest {
    /// Feed the next sample.
    #[inline(always)]
    pub fn push(&mut self, a: f64) {
        if self.fed < 2 {
            self.fed += 1;
        } else if let Some(crest) = parabola_crest(self.before, self.last, a) {
            self.peak = self.peak.max(crest);
        }
        self.peak = self.peak.max(a.abs());
        (self.before, self.last) = (self.last, a);
    }

    /// The largest |a| so far, between the samples (0 before any sample).
    pub fn peak(&self) -> f64 {
        self.peak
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

//! The motion of a vibrating platform under the plates (docs/records.md "Vibrating floors"):
//! its vertical acceleration, for the plates' inertial force, and its displacement, for the
//! height of a foot standing on it, both at the force rate.

use super::filter::{Butterworth, resample};
use super::{PlatformMotion, Trial};

/// The platform's vertical motion at the force rate, upward positive.
pub(super) struct Motion {
    /// Acceleration, m/s².
    pub acceleration: Vec<f64>,
    /// Displacement from its mean position, m.
    pub displacement: Vec<f64>,
}

/// Highest power of t removed from the doubly integrated acceleration (the unknown initial
/// displacement and velocity, and an accelerometer's constant bias).
const DRIFT_ORDER: usize = 2;

impl Motion {
    /// The motion of `n` force samples from the trial's recorded platform motion.
    pub fn new(trial: &Trial, motion: &PlatformMotion, n: usize) -> Result<Self, String> {
        let rate = trial.force_rate_hz;
        match motion {
            PlatformMotion::Acceleration(a) => {
                if a.len() < n {
                    return Err(format!(
                        "the platform acceleration has {} samples, the forces {n}",
                        a.len()
                    ));
                }
                let a = &a[..n];
                if a.iter().any(|v| !v.is_finite()) {
                    return Err(
                        "the platform acceleration holds a value that is not a number".into(),
                    );
                }
                let dt = 1.0 / rate;
                let mut d = integral(&integral(a, dt), dt);
                remove_polynomial(&mut d, DRIFT_ORDER);
                Ok(Self {
                    acceleration: a.to_vec(),
                    displacement: d,
                })
            }
            PlatformMotion::Markers(tracks) => {
                let m = tracks.iter().map(Vec::len).min().unwrap_or(0);
                if tracks.is_empty() || m < 4 {
                    return Err(format!("the platform markers have {m} samples"));
                }
                let mut z = vec![0.0; m];
                for track in tracks {
                    let mut t = track[..m].to_vec();
                    super::process::fill_gaps(&mut t)
                        .map_err(|_| "a platform marker is never seen".to_string())?;
                    for (s, v) in z.iter_mut().zip(t) {
                        *s += v / tracks.len() as f64;
                    }
                }
                let z = Butterworth::low_pass(2, 6.0, trial.marker_rate_hz)?.filtfilt(&z);
                let mean = z.iter().sum::<f64>() / m as f64;
                let h2 = trial.marker_rate_hz * trial.marker_rate_hz;
                let acc: Vec<f64> = (0..m)
                    .map(|k| {
                        let k = k.clamp(1, m - 2);
                        (z[k + 1] - 2.0 * z[k] + z[k - 1]) * h2
                    })
                    .collect();
                let at_force_rate =
                    |x: &[f64]| resample(x, 0.0, trial.marker_rate_hz, 0.0, rate, n);
                let d: Vec<f64> = z.iter().map(|v| v - mean).collect();
                Ok(Self {
                    acceleration: at_force_rate(&acc),
                    displacement: at_force_rate(&d),
                })
            }
        }
    }
}

/// The running trapezoidal integral of `x` sampled every `dt`, from 0.
fn integral(x: &[f64], dt: f64) -> Vec<f64> {
    let mut sum = 0.0;
    let mut out = Vec::with_capacity(x.len());
    out.extend(x.first().map(|_| 0.0));
    for w in x.windows(2) {
        sum += 0.5 * (w[0] + w[1]) * dt;
        out.push(sum);
    }
    out
}

/// `x` less its least-squares polynomial of `order` in time: projected out along an
/// orthonormal basis of the polynomials (Gram–Schmidt on the index scaled to −1..1).
fn remove_polynomial(x: &mut [f64], order: usize) {
    let n = x.len();
    let half = 0.5 * n.saturating_sub(1) as f64;
    let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(p, q)| p * q).sum::<f64>();
    let mut basis: Vec<Vec<f64>> = Vec::with_capacity(order + 1);
    for power in 0..=order as i32 {
        let mut p: Vec<f64> = (0..n)
            .map(|i| ((i as f64 - half) / half.max(1.0)).powi(power))
            .collect();
        for b in &basis {
            let c = dot(&p, b);
            p.iter_mut().zip(b).for_each(|(v, w)| *v -= c * w);
        }
        let norm = dot(&p, &p).sqrt();
        if norm > 1e-9 {
            p.iter_mut().for_each(|v| *v /= norm);
            basis.push(p);
        }
    }
    for b in &basis {
        let c = dot(x, b);
        x.iter_mut().zip(b).for_each(|(v, w)| *v -= c * w);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn trial(rate: f64, marker_rate: f64) -> Trial {
        Trial {
            force_rate_hz: rate,
            marker_rate_hz: marker_rate,
            ..Trial::default()
        }
    }

    /// Table 21's 1.60 Hz, 1.0 m/s² platform over 8 s: the doubly integrated acceleration
    /// (with an accelerometer bias) gives its displacement within 7 % of its 9.9 mm amplitude
    /// at worst (near the ends) and 3.6 % RMS: what the quadratic's projection of 12.8
    /// cycles leaves.
    #[test]
    fn displacement_from_acceleration() {
        let (rate, n, w) = (1000.0, 8000, 2.0 * PI * 1.6);
        let a: Vec<f64> = (0..n)
            .map(|i| -(w * i as f64 / rate + 0.7).sin() + 0.03)
            .collect();
        let m = Motion::new(&trial(rate, 100.0), &PlatformMotion::Acceleration(a), n).unwrap();
        let amp = 1.0 / (w * w);
        let error: Vec<f64> = (0..n)
            .map(|i| (m.displacement[i] - amp * (w * i as f64 / rate + 0.7).sin()).abs())
            .collect();
        let worst = error.iter().copied().fold(0.0, f64::max);
        let rms = (error.iter().map(|e| e * e).sum::<f64>() / n as f64).sqrt();
        assert!(
            worst < 0.07 * amp && rms < 0.036 * amp,
            "{worst}, {rms} of {amp}"
        );
    }

    /// A platform marker's height, filtered and differentiated twice, gives its acceleration
    /// within 1 % away from the ends (the 6 Hz filter passes 1.6 Hz at 0.998), and its
    /// displacement from its mean height over the record.
    #[test]
    fn acceleration_from_a_marker() {
        let (rate, mrate, w) = (1000.0, 100.0, 2.0 * PI * 1.6);
        let amp = 1.0 / (w * w);
        let z: Vec<f64> = (0..800)
            .map(|i| 0.02 + amp * (w * i as f64 / mrate).sin())
            .collect();
        let want = z[400] - z.iter().sum::<f64>() / 800.0;
        let m = Motion::new(
            &trial(rate, mrate),
            &PlatformMotion::Markers(vec![z.clone(), z]),
            8000,
        )
        .unwrap();
        let worst = (500..7500)
            .map(|i| (m.acceleration[i] + (w * i as f64 / rate).sin()).abs())
            .fold(0.0, f64::max);
        assert!(worst < 0.01, "{worst}");
        assert!(
            (m.displacement[4000] - want).abs() < 5e-5,
            "{}",
            m.displacement[4000]
        );
    }
}

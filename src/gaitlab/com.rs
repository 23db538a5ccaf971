//! The CoM the leg fits use (docs/records.md "Leg fit"): the markers' CoM below the marker
//! filter's cut-off and the forces' CoM above it, a complementary filter.
//!
//! The 6 Hz marker filter also takes part of the CoM's own motion off: 2 % of a 2.8 Hz bounce,
//! and a leg fit of force against length then overestimates k_leg by about as much. The plates
//! measure the CoM's acceleration, (GRF − W)/m, at the force rate, filtered at 24 Hz only. Its
//! double integral Z is exact above a few hertz but drifts below, where the markers are exact.
//! With H the marker filter, the leg fit's CoM is H[markers] + (1 − H)[Z]: H + (1 − H) passes
//! the CoM unchanged. The zero-phase filter passes polynomials up to cubic, so (1 − H) drops the
//! double integral's unknown start position and velocity, and the drift of a slightly wrong W.

use super::PROCESS_RATE_HZ;
use super::filter::{Butterworth, resample};
use crate::pedestrian::G;

/// The band of the CoM's motion (longitudinal, vertical), m, that the marker filter removes,
/// from the total GRF (`longitudinal`, `vertical`, N at `force_rate_hz`) of a body of `mass_kg`:
/// (1 − H) of the doubly integrated acceleration, with H = `filter` run at `marker_rate_hz`, on
/// the 100 Hz grid's first `count` samples. Exact while every foot in contact stands on the
/// plates; a foot off them is missing from the total, which biases the band within about 0.1 s
/// (the high pass's memory).
pub(super) fn force_band(
    longitudinal: &[f64],
    vertical: &[f64],
    force_rate_hz: f64,
    mass_kg: f64,
    filter: &Butterworth,
    marker_rate_hz: f64,
    count: usize,
) -> [Vec<f64>; 2] {
    let weight = mass_kg * G;
    let at_markers = |x: &[f64]| {
        let duration = x.len().saturating_sub(1) as f64 / force_rate_hz;
        let m = (duration * marker_rate_hz).floor() as usize + 1;
        resample(x, 0.0, force_rate_hz, 0.0, marker_rate_hz, m)
    };
    [(longitudinal, 0.0), (vertical, weight)].map(|(force, minus)| {
        let z = at_markers(&double_integral(force, minus, mass_kg, force_rate_hz));
        let low = filter.filtfilt(&z);
        let high: Vec<f64> = z.iter().zip(&low).map(|(a, b)| a - b).collect();
        resample(&high, 0.0, marker_rate_hz, 0.0, PROCESS_RATE_HZ, count)
    })
}

/// The trapezoidal double integral of (`force` − `minus`) / `mass_kg`, sampled at `rate_hz`,
/// from rest at 0.
fn double_integral(force: &[f64], minus: f64, mass_kg: f64, rate_hz: f64) -> Vec<f64> {
    let dt = 1.0 / rate_hz;
    let (mut v, mut z) = (0.0, 0.0);
    let mut out = Vec::with_capacity(force.len());
    out.extend(force.first().map(|_| 0.0));
    for w in force.windows(2) {
        let dv = 0.5 * (w[0] + w[1] - 2.0 * minus) / mass_kg * dt;
        z += (v + 0.5 * dv) * dt;
        v += dv;
        out.push(z);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// A CoM that bounces at 2.8 Hz by 1 cm on a ramp and a 1.6 Hz sway: the 6 Hz
    /// marker filter takes 1.9 % off the bounce (the zero-phase gain 1 / (1 + (2.8 / 7.48)⁴)),
    /// and the markers plus the band from its force give it back within 0.05 % away from the
    /// record's ends, though the force's integral starts from a wrong position and velocity
    /// and the weight is 0.5 % off.
    #[test]
    fn markers_and_forces_give_back_the_bounce() {
        let (rate, mrate, mass) = (1000.0, 100.0, 70.0);
        let (wb, ws) = (2.0 * PI * 2.8, 2.0 * PI * 1.6);
        let rest = |t: f64| 1.0 + 0.02 * (ws * t).cos() + 0.003 * t;
        let z = |t: f64| rest(t) + 0.01 * (wb * t).sin();
        let zdd = |t: f64| -0.01 * wb * wb * (wb * t).sin() - 0.02 * ws * ws * (ws * t).cos();
        let n = 6000;
        let vertical: Vec<f64> = (0..n)
            .map(|i| 1.005 * mass * (G + zdd(i as f64 / rate)))
            .collect();
        let longitudinal = vec![0.0; n];
        let filter = Butterworth::low_pass(2, 6.0, mrate).unwrap();
        let markers: Vec<f64> = (0..600).map(|i| z(i as f64 / mrate)).collect();
        let low = filter.filtfilt(&markers);
        let count = 600;
        let [x, band] = force_band(&longitudinal, &vertical, rate, mass, &filter, mrate, count);
        assert!(
            x.iter().all(|v| v.abs() < 1e-12),
            "no longitudinal force, no band"
        );
        let bounce = |y: &dyn Fn(usize) -> f64| {
            let (mut s, mut c) = (0.0, 0.0);
            // 14 whole periods of the bounce (8 of the sway) in 100..600 (5 s), away from the
            // start; what is not the bounce is taken off first.
            for k in 100..600 {
                let t = k as f64 / mrate;
                let b = y(k) - rest(t);
                s += b * (wb * t).sin();
                c += b * (wb * t).cos();
            }
            2.0 / 500.0 * s.hypot(c)
        };
        let filtered = bounce(&|k| low[k]);
        let fused = bounce(&|k| low[k] + band[k]);
        let gain = 1.0 / (1.0 + (2.8 / (6.0 / (2.0_f64.sqrt() - 1.0).powf(0.25))).powi(4));
        assert!(
            (filtered / 0.01 - gain).abs() < 2e-3 && gain < 0.982,
            "the marker filter keeps {filtered} of 0.01 m (gain {gain})"
        );
        assert!((fused / 0.01 - 1.0).abs() < 5e-4, "fused bounce {fused} m");
        let worst = (100..500)
            .map(|k| (low[k] + band[k] - z(k as f64 / mrate)).abs())
            .fold(0.0, f64::max);
        assert!(worst < 2e-5, "fused CoM off by {worst} m");
    }
}

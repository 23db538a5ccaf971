//! Gait figures of a bipedal walk (docs/models.md "Gait figures", Section 4.2, Fig. 38).
//!
//! Everything is measured over the *steady* steps: the touch-downs (TDs) after a transient,
//! from the first to the last one, so Fourier amplitudes cover an integer number of TD-to-TD
//! steps (an FFT over an arbitrary window biases DLF1 by about −0.03).

use crate::solver::bipedal::PedestrianOutcome;
use crate::solver::response::StepRecord;
use std::f64::consts::PI;

/// A leg whose axial force falls below this fraction of the body weight (tension) makes the
/// gait invalid; a little slack absorbs round-off at touch-down and toe-off, where it is zero.
pub const TENSION_TOLERANCE: f64 = 0.01;

/// What [`gait_metrics`] reads: the step list and the total vertical GRF sampled every dt.
#[derive(Clone, Copy, Debug)]
pub struct GaitTrace<'a> {
    /// Sampling interval of `grf_total_n`, s.
    pub dt_s: f64,
    /// Time of `grf_total_n[0]`, s.
    pub t0_s: f64,
    /// Total vertical GRF of both legs, N.
    pub grf_total_n: &'a [f64],
    /// Steps in order; the last one is unfinished.
    pub steps: &'a [StepRecord],
    /// m_h g, N.
    pub weight_n: f64,
    /// Time before which steps are transient (entry time + transient), s.
    pub steady_from_s: f64,
}

impl<'a> GaitTrace<'a> {
    /// The trace a bipedal solve left for one pedestrian, sampled every `dt_s`.
    pub fn of(outcome: &'a PedestrianOutcome, dt_s: f64) -> Self {
        Self {
            dt_s,
            t0_s: outcome.grf_t0_s,
            grf_total_n: &outcome.grf_total_n,
            steps: &outcome.steps,
            weight_n: outcome.weight_n,
            steady_from_s: outcome.steady_from_s,
        }
    }
}

/// The gait figures of one pedestrian of a bipedal solve at time step `dt_s`; none for a walk
/// that failed (its steps are not a gait).
pub fn pedestrian_metrics(outcome: &PedestrianOutcome, dt_s: f64) -> Result<GaitMetrics, String> {
    if outcome.status.is_walking() {
        gait_metrics(&GaitTrace::of(outcome, dt_s))
    } else {
        Err(format!(
            "no gait figures: the walk ended as {:?}",
            outcome.status
        ))
    }
}

/// Gait figures over the steady steps (docs/study-format.md "pedestrians": `fs`, `v`,
/// `step_length`, `dlf1`..`dlf4`, `grf_max`, `ds_duration`, `td_phase`, `gait_valid`).
#[derive(Clone, Debug, PartialEq)]
pub struct GaitMetrics {
    /// Number of whole steady steps N used.
    pub steps: usize,
    /// First and last steady touch-down, s: the Fourier window.
    pub window_s: (f64, f64),
    /// Step frequency N / window, Hz.
    pub fs_hz: f64,
    /// Mean forward speed, CoM travel / window, m/s.
    pub v_mps: f64,
    /// Mean step length (foot travel / N), m.
    pub step_length_m: f64,
    /// DLF1..DLF4: Fourier amplitudes of the total vertical GRF at h·f_s over the window / m g.
    pub dlf: [f64; 4],
    /// Single-foot vertical GRF peak, N ("Max force" of Tables A.x).
    pub grf_max_n: f64,
    /// Mean double-support duration, s.
    pub ds_duration_s: f64,
    /// Circular mean of the surface phase at touch-down, degrees in [0, 360).
    pub td_phase_deg: Option<f64>,
    /// Smallest leg axial force over the steady steps, N.
    pub min_axial_n: f64,
    /// Fig. 38: DLF2 ≤ DLF1 and no leg in tension (no negative mid-stance force).
    pub gait_valid: bool,
}

/// Compute the gait figures; fails when fewer than two touch-downs follow the transient.
pub fn gait_metrics(trace: &GaitTrace<'_>) -> Result<GaitMetrics, String> {
    let first = trace
        .steps
        .partition_point(|s| s.td_time_s < trace.steady_from_s);
    let tds = &trace.steps[first..];
    if tds.len() < 2 {
        return Err(format!(
            "only {} touch-down(s) after t = {:.2} s: too few for gait figures (shorten the transient or run longer)",
            tds.len(),
            trace.steady_from_s
        ));
    }
    let (a, b) = (tds[0], tds[tds.len() - 1]);
    let whole = &tds[..tds.len() - 1];
    let n = whole.len();
    let span = b.td_time_s - a.td_time_s;
    let fs = n as f64 / span;
    let amplitudes = fourier_amplitudes(trace, a.td_time_s, b.td_time_s, fs);
    let dlf = amplitudes.map(|x| x / trace.weight_n);
    let ds: Vec<f64> = whole
        .iter()
        .filter_map(|s| s.to_time_s.map(|t| t - s.td_time_s))
        .collect();
    let min_axial = whole
        .iter()
        .map(|s| s.min_axial_n)
        .fold(f64::INFINITY, f64::min);
    let phases: Vec<f64> = tds.iter().filter_map(|s| s.surface_phase_deg).collect();
    Ok(GaitMetrics {
        steps: n,
        window_s: (a.td_time_s, b.td_time_s),
        fs_hz: fs,
        v_mps: (b.td_com_x_m - a.td_com_x_m) / span,
        step_length_m: (b.foot_x_m - a.foot_x_m) / n as f64,
        dlf,
        grf_max_n: whole.iter().map(|s| s.max_leg_grf_n).fold(0.0, f64::max),
        ds_duration_s: if ds.is_empty() {
            0.0
        } else {
            ds.iter().sum::<f64>() / ds.len() as f64
        },
        td_phase_deg: circular_mean_deg(&phases),
        min_axial_n: min_axial,
        gait_valid: dlf[1] <= dlf[0] && min_axial >= -TENSION_TOLERANCE * trace.weight_n,
    })
}

/// Harmonics summed by [`fourier_amplitudes`].
const HARMONICS: usize = 4;

/// Samples per block of the grid sum: a block is summed against a table of exact phasors and
/// then turned by its own phasor, which follows from block to block by rotation (a rotation
/// per block, not per sample: less work, and less rounding carried along).
const BLOCK: usize = 64;

/// e^{iω_k τ} for the harmonics k = 1..4 as (cos, sin) lanes.
#[derive(Clone, Copy)]
struct Phasors {
    cos: [f64; HARMONICS],
    sin: [f64; HARMONICS],
}

impl Phasors {
    /// Exact phasors at lag τ for the fundamental angular frequency ω, rad/s.
    fn at(omega: f64, tau_s: f64) -> Self {
        let mut p = Self {
            cos: [0.0; HARMONICS],
            sin: [0.0; HARMONICS],
        };
        for k in 0..HARMONICS {
            (p.sin[k], p.cos[k]) = (omega * (k + 1) as f64 * tau_s).sin_cos();
        }
        p
    }

    /// Rotate by `r` (multiply the complex numbers lane-wise).
    #[inline]
    fn rotate(&mut self, r: &Phasors) {
        for k in 0..HARMONICS {
            let (c, s) = (self.cos[k], self.sin[k]);
            self.cos[k] = c * r.cos[k] - s * r.sin[k];
            self.sin[k] = s * r.cos[k] + c * r.sin[k];
        }
    }
}

/// Running Σ w F e^{iωτ} per harmonic.
#[derive(Clone, Copy, Default)]
struct Sums {
    cos: [f64; HARMONICS],
    sin: [f64; HARMONICS],
}

impl Sums {
    /// Add w·F·e^{iω_k τ} for the phasors `p` of one node.
    #[inline]
    fn add(&mut self, weight_force: f64, p: &Phasors) {
        for k in 0..HARMONICS {
            self.cos[k] += weight_force * p.cos[k];
            self.sin[k] += weight_force * p.sin[k];
        }
    }

    /// Add w·(block sums)·e^{iω_k τ} for a block's sums `block` and its phasors `p`.
    #[inline]
    fn add_turned(&mut self, weight: f64, block: &Sums, p: &Phasors) {
        for k in 0..HARMONICS {
            let (c, s) = (block.cos[k], block.sin[k]);
            self.cos[k] += weight * (c * p.cos[k] - s * p.sin[k]);
            self.sin[k] += weight * (s * p.cos[k] + c * p.sin[k]);
        }
    }
}

/// |(2/T) ∫ F(t) e^{−i 2π h f t} dt| for h = 1..4 over [a, b], F linear between samples
/// (trapezoidal rule on the samples inside the window plus the interpolated ends a and b).
/// Interior samples carry weight dt and are summed in blocks of [`BLOCK`].
fn fourier_amplitudes(trace: &GaitTrace<'_>, a: f64, b: f64, f: f64) -> [f64; HARMONICS] {
    let samples = trace.grf_total_n;
    let dt = trace.dt_s;
    let at = |t: f64| {
        let s = ((t - trace.t0_s) / dt).clamp(0.0, (samples.len() - 1) as f64);
        let i = (s as usize).min(samples.len().saturating_sub(2));
        let w = s - i as f64;
        samples[i] * (1.0 - w) + samples[(i + 1).min(samples.len() - 1)] * w
    };
    let omega = 2.0 * PI * f;
    let grid_t = |i: usize| trace.t0_s + i as f64 * dt;
    let i0 = ((a - trace.t0_s) / dt).floor() as usize + 1;
    let i1 = (((b - trace.t0_s) / dt).ceil() as usize).min(samples.len());
    let (fa, fb) = (at(a), at(b));
    let (pa, pb) = (Phasors::at(omega, 0.0), Phasors::at(omega, b - a));
    let mut sums = Sums::default();
    if i0 >= i1 {
        sums.add(0.5 * (b - a) * fa, &pa);
        sums.add(0.5 * (b - a) * fb, &pb);
        return magnitudes(&sums, a, b);
    }
    // End segments a → first sample and last sample → b (zero length when on the grid).
    let (first, last) = (i0, i1 - 1);
    let h_first = (grid_t(first) - a).max(0.0);
    let h_last = (b - grid_t(last)).max(0.0);
    let (p_first, p_last) = (
        Phasors::at(omega, grid_t(first) - a),
        Phasors::at(omega, grid_t(last) - a),
    );
    sums.add(0.5 * h_first * fa, &pa);
    sums.add(0.5 * (h_first - dt) * samples[first], &p_first);
    sums.add(0.5 * (h_last - dt) * samples[last], &p_last);
    sums.add(0.5 * h_last * fb, &pb);
    // Interior: dt Σ F_i e^{iω(t_i − a)} over first..=last, block by block:
    // e^{iω(t_b − a)} Σ_j F_{b+j} e^{iω j dt}.
    let table: [Phasors; BLOCK] = std::array::from_fn(|j| Phasors::at(omega, j as f64 * dt));
    let advance = Phasors::at(omega, BLOCK as f64 * dt);
    let mut turn = Phasors::at(omega, grid_t(first) - a);
    for block in samples[first..=last].chunks(BLOCK) {
        let mut partial = Sums::default();
        for (&y, p) in block.iter().zip(&table) {
            partial.add(y, p);
        }
        sums.add_turned(dt, &partial, &turn);
        turn.rotate(&advance);
    }
    magnitudes(&sums, a, b)
}

/// 2/(b − a) |Σ| per harmonic.
fn magnitudes(sums: &Sums, a: f64, b: f64) -> [f64; HARMONICS] {
    std::array::from_fn(|k| 2.0 / (b - a) * sums.cos[k].hypot(sums.sin[k]))
}

/// Circular mean of angles in degrees, in [0, 360); `None` for no angles.
pub fn circular_mean_deg(angles_deg: &[f64]) -> Option<f64> {
    if angles_deg.is_empty() {
        return None;
    }
    let (s, c) = angles_deg.iter().fold((0.0, 0.0), |(s, c), a| {
        let (sa, ca) = a.to_radians().sin_cos();
        (s + sa, c + ca)
    });
    Some(s.atan2(c).to_degrees().rem_euclid(360.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn step(t: f64, x: f64) -> StepRecord {
        StepRecord {
            td_time_s: t,
            td_com_x_m: x,
            foot_x_m: x + 0.4,
            foot_y_m: 0.0,
            attack_angle_deg: 70.0,
            td_vertical_velocity_mps: -0.2,
            td_forward_velocity_mps: 1.0,
            step_length_m: 0.6,
            surface_phase_deg: Some(350.0 + 20.0 * (t % 2.0)),
            to_time_s: Some(t + 0.1),
            max_leg_grf_n: 700.0,
            min_axial_n: 0.0,
        }
    }

    /// A synthetic W (1 + 0.3 sin 2π f t + 0.1 cos 4π f t) gives DLF1 0.3 and DLF2 0.1 exactly
    /// over whole periods, even with touch-downs between samples.
    #[test]
    fn dlf_of_a_known_signal() {
        let (w, f, dt) = (700.0, 1.7, 1e-3);
        let grf: Vec<f64> = (0..20_000)
            .map(|i| {
                let t = i as f64 * dt;
                w * (1.0 + 0.3 * (2.0 * PI * f * t).sin() + 0.1 * (4.0 * PI * f * t).cos())
            })
            .collect();
        let steps: Vec<StepRecord> = (0..30)
            .map(|k| step(0.00037 + k as f64 / f, k as f64 * 0.6))
            .collect();
        let trace = GaitTrace {
            dt_s: dt,
            t0_s: 0.0,
            grf_total_n: &grf,
            steps: &steps,
            weight_n: w,
            steady_from_s: 5.0,
        };
        let m = gait_metrics(&trace).unwrap();
        assert!((m.fs_hz - f).abs() < 1e-9);
        assert!((m.dlf[0] - 0.3).abs() < 1e-5, "{:?}", m.dlf);
        assert!((m.dlf[1] - 0.1).abs() < 1e-5, "{:?}", m.dlf);
        assert!(m.dlf[2] < 1e-5 && m.dlf[3] < 1e-5);
        assert!((m.v_mps - 0.6 * f).abs() < 1e-9 && (m.step_length_m - 0.6).abs() < 1e-12);
        assert!((m.ds_duration_s - 0.1).abs() < 1e-12);
        assert!(m.gait_valid);
        let phase = m.td_phase_deg.unwrap();
        assert!(
            !(10.0..350.0).contains(&phase),
            "circular mean around 0°: {phase}"
        );
    }

    #[test]
    fn too_few_steps_is_an_error() {
        let steps = [step(6.0, 1.0)];
        let trace = GaitTrace {
            dt_s: 1e-3,
            t0_s: 0.0,
            grf_total_n: &[0.0; 10],
            steps: &steps,
            weight_n: 1.0,
            steady_from_s: 5.0,
        };
        assert!(gait_metrics(&trace).unwrap_err().contains("too few"));
    }

    #[test]
    fn circular_mean_wraps() {
        assert!((circular_mean_deg(&[350.0, 10.0]).unwrap() % 360.0).abs() < 1e-9);
        assert!((circular_mean_deg(&[90.0, 180.0]).unwrap() - 135.0).abs() < 1e-9);
        assert_eq!(circular_mean_deg(&[]), None);
    }
}

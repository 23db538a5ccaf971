//! Gait figures of a bipedal walk (MODELS.md "Gait figures", Section 4.2, Fig. 38).
//!
//! Everything is measured over the *steady* steps: the touch-downs (TDs) after a transient,
//! from the first to the last one, so Fourier amplitudes cover an integer number of TD-to-TD
//! steps (an FFT over an arbitrary window biases DLF1 by about −0.03).

use std::f64::consts::PI;

/// Default transient skipped before the steady steps, s (MODELS.md).
pub const DEFAULT_TRANSIENT_S: f64 = 5.0;

/// A leg whose axial force falls below this fraction of the body weight (tension) makes the
/// gait invalid; a little slack absorbs round-off at touch-down and toe-off, where it is zero.
pub const TENSION_TOLERANCE: f64 = 0.01;

/// How a pedestrian's walk ended.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum GaitStatus {
    /// Walked until the end of the run.
    Walking,
    /// The CoM fell to half the rest length above the surface (the "z → 0" failure), at t_s.
    Fell {
        /// Time of the fall, s.
        t_s: f64,
    },
    /// BM2's forward speed became negative, at t_s.
    Backwards {
        /// Time the speed changed sign, s.
        t_s: f64,
    },
    /// No touch-down for so long that the walker is stuck, since t_s.
    Stalled {
        /// Time of the last touch-down (or of the start), s.
        t_s: f64,
    },
}

impl GaitStatus {
    /// True for a walk that did not fail.
    pub fn is_walking(&self) -> bool {
        matches!(self, GaitStatus::Walking)
    }
}

/// One step: from its touch-down to the next one.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepRecord {
    /// Touch-down time, s.
    pub td_time_s: f64,
    /// CoM position at touch-down, m.
    pub td_com_x_m: f64,
    /// New foot point, m along the path.
    pub foot_x_m: f64,
    /// Surface height under the new foot at touch-down, m.
    pub foot_y_m: f64,
    /// Angle of the new leg at touch-down, degrees from the horizontal (θ0 after convergence).
    pub attack_angle_deg: f64,
    /// ż at touch-down, m/s.
    pub td_vertical_velocity_mps: f64,
    /// ẋ at touch-down, m/s.
    pub td_forward_velocity_mps: f64,
    /// Distance from the trailing foot to the new foot, m.
    pub step_length_m: f64,
    /// Phase of the surface motion under the new foot at touch-down, degrees in [0, 360);
    /// `None` on rigid ground.
    pub surface_phase_deg: Option<f64>,
    /// Toe-off of the trailing leg that ended this step's double support, s.
    pub to_time_s: Option<f64>,
    /// Largest single-leg vertical GRF during the step, N.
    pub max_leg_grf_n: f64,
    /// Smallest axial force of a leg in contact during the step, N (negative = tension).
    pub min_axial_n: f64,
}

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

/// Gait figures over the steady steps (DESIGN.md "Outputs": `fs`, `v`, `step_length`,
/// `dlf1`..`dlf4`, `grf_max`, `ds_duration`, `td_phase`, `gait_valid`).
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

/// (sin, cos) of the four harmonic phases at one node.
type Phasors = [(f64, f64); 4];

/// |(2/T) ∫ F(t) e^{−i 2π h f t} dt| for h = 1..4 over [a, b], F linear between samples.
fn fourier_amplitudes(trace: &GaitTrace<'_>, a: f64, b: f64, f: f64) -> [f64; 4] {
    let samples = trace.grf_total_n;
    let at = |t: f64| {
        let s = ((t - trace.t0_s) / trace.dt_s).clamp(0.0, (samples.len() - 1) as f64);
        let i = (s as usize).min(samples.len().saturating_sub(2));
        let w = s - i as f64;
        samples[i] * (1.0 - w) + samples[(i + 1).min(samples.len() - 1)] * w
    };
    let i0 = ((a - trace.t0_s) / trace.dt_s).floor() as usize + 1;
    let i1 = ((b - trace.t0_s) / trace.dt_s).ceil() as usize;
    let nodes = std::iter::once((a, at(a)))
        .chain(
            (i0..i1.min(samples.len())).map(|i| (trace.t0_s + i as f64 * trace.dt_s, samples[i])),
        )
        .chain(std::iter::once((b, at(b))));
    // e^{iω_k (t − a)} for k = 1..4, advanced by rotation over the uniform sample spacing and
    // recomputed exactly at the (off-grid) window ends.
    let mut sums = [(0.0, 0.0); 4];
    let mut prev: Option<(f64, f64, Phasors)> = None;
    let step_rot: Phasors =
        std::array::from_fn(|k| (2.0 * PI * (k + 1) as f64 * f * trace.dt_s).sin_cos());
    let exact = |t: f64| -> Phasors {
        std::array::from_fn(|k| (2.0 * PI * (k + 1) as f64 * f * (t - a)).sin_cos())
    };
    for (index, (t, y)) in nodes.enumerate() {
        let rot = match prev {
            Some((tp, _, r))
                if index > 1
                    && t < b
                    && (t - tp - trace.dt_s).abs() < 1e-9 * trace.dt_s + 1e-12 =>
            {
                std::array::from_fn(|k| {
                    let ((s0, c0), (sd, cd)) = (r[k], step_rot[k]);
                    (s0 * cd + c0 * sd, c0 * cd - s0 * sd)
                })
            }
            _ => exact(t),
        };
        if let Some((tp, yp, r0)) = prev
            && t > tp
        {
            let h = t - tp;
            for (k, sum) in sums.iter_mut().enumerate() {
                let ((s0, c0), (s1, c1)) = (r0[k], rot[k]);
                sum.0 += 0.5 * h * (yp * c0 + y * c1);
                sum.1 += 0.5 * h * (yp * s0 + y * s1);
            }
        }
        prev = Some((t, y, rot));
    }
    sums.map(|(c, s)| 2.0 / (b - a) * c.hypot(s))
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

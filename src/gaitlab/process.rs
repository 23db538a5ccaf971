//! The processing chain of Section 3.3.2.1–2: offsets, filters, 100 Hz grid, gait events,
//! the line spectrum of the repeated record, and the per-step leg fits.

use super::com;
use super::filter::{Butterworth, at_time, resample};
use super::platform::Motion;
use super::{
    Crossing, Figures, MIN_VALID_STEPS, PROCESS_RATE_HZ, Setup, Side, Step, Track, Trial,
    r2_threshold,
};
use crate::pedestrian::G;
use std::f64::consts::PI;

/// Height of the CoM above the mean of the four pelvis markers, m (Section 3.3.2.2).
const COM_ABOVE_HIPS_M: f64 = 0.10;

/// Step frequencies searched for the spectrum's peak, Hz.
const FS_RANGE_HZ: (f64, f64) = (1.0, 3.5);

/// The peak is searched within this fraction of the touch-down cadence either side: on a
/// vibrating floor the body's bounce on its legs (2.8 Hz for an undamped BM1 on the 1.60 Hz
/// platform) can outgrow the step line.
const CADENCE_BAND: f64 = 0.2;

/// Signals on the common 100 Hz grid, x along the walking direction.
struct Grid {
    /// Per foot vertical and longitudinal GRF, N.
    fz: [Vec<f64>; 2],
    fx: [Vec<f64>; 2],
    /// CoM (x, z) from the markers, m.
    com: Vec<[f64; 2]>,
    /// The CoM the leg fits use: `com` plus the band its filter removed, from the forces
    /// (docs/records.md "Leg fit"); `com` when the body's mass is not known.
    leg_com: Vec<[f64; 2]>,
    /// Heel and toe (x, z) per foot, m.
    heel: [Vec<[f64; 2]>; 2],
    toe: [Vec<[f64; 2]>; 2],
    /// Total vertical GRF at the force rate, N, and that rate, Hz: the spectrum's source.
    total_native: Vec<f64>,
    native_rate_hz: f64,
    /// The floor's height at rest, m, and a vibrating platform's displacement from it on the
    /// grid (empty on a rigid floor).
    floor_z_m: f64,
    platform_m: Vec<f64>,
}

impl Grid {
    fn len(&self) -> usize {
        self.com.len()
    }

    fn com_at(&self, t_s: f64) -> [f64; 2] {
        pair_at(&self.com, t_s)
    }

    /// Height of the floor (a foot on it) at grid sample `k`.
    fn floor(&self, k: usize) -> f64 {
        match self.platform_m.get(k) {
            Some(d) => self.floor_z_m + d,
            None => self.floor_z_m,
        }
    }

    /// Height of the floor at `t_s`.
    fn floor_at(&self, t_s: f64) -> f64 {
        if self.platform_m.is_empty() {
            self.floor_z_m
        } else {
            self.floor_z_m + at_time(&self.platform_m, 0.0, PROCESS_RATE_HZ, t_s)
        }
    }

    /// CoM velocity at `t_s` by a central difference over one grid interval each side.
    fn com_velocity(&self, t_s: f64) -> [f64; 2] {
        let h = 1.0 / PROCESS_RATE_HZ;
        let (a, b) = (self.com_at(t_s - h), self.com_at(t_s + h));
        [(b[0] - a[0]) / (2.0 * h), (b[1] - a[1]) / (2.0 * h)]
    }
}

/// A (x, z) track on the 100 Hz grid linearly interpolated at `t_s`, held at its ends.
fn pair_at(track: &[[f64; 2]], t_s: f64) -> [f64; 2] {
    let n = track.len();
    if n < 2 {
        return track.first().copied().unwrap_or([f64::NAN; 2]);
    }
    let s = (t_s * PROCESS_RATE_HZ).clamp(0.0, (n - 1) as f64);
    let i = (s as usize).min(n - 2);
    let w = s - i as f64;
    [
        track[i][0] * (1.0 - w) + track[i + 1][0] * w,
        track[i][1] * (1.0 - w) + track[i + 1][1] * w,
    ]
}

/// Process one crossing. Fails (with the reason) only when the record cannot be processed at
/// all; a crossing with too few valid steps comes back with its steps and the reason as its
/// figures.
pub fn process(trial: &Trial, setup: &Setup) -> Result<Crossing, String> {
    check(trial, setup)?;
    let n = force_samples(trial)?;
    let motion = match (&trial.platform, &setup.plate_mass_kg) {
        (Some(m), Some(_)) => Some(Motion::new(trial, m, n)?),
        (None, Some(_)) => {
            return Err(
                "the floor is vibrating (`platform:` in the configuration) but the record has no platform motion"
                    .into(),
            );
        }
        _ => None,
    };
    let (fz_native, fx_native) = foot_forces(trial, setup, n, motion.as_ref())?;
    let mut events = Vec::new();
    for side in Side::BOTH {
        let i = side as usize;
        let contacts = contacts(&fz_native[i], trial.force_rate_hz, setup.threshold_n);
        events.extend(contacts.into_iter().map(|(td, to)| (td, to, side)));
    }
    events.sort_by(|a, b| a.0.total_cmp(&b.0));
    let total: Vec<f64> = fz_native[0]
        .iter()
        .zip(&fz_native[1])
        .map(|(a, b)| a + b)
        .collect();
    let mass = match (setup.mass_kg, events.get(1), events.last()) {
        (Some(m), _, _) => Some(m),
        (None, Some(second), Some(last)) if events.len() >= 3 => Some(body_mass_kg(
            &fourier_window(&total, trial.force_rate_hz, second.0, last.0),
        )),
        _ => None,
    };
    let grid = to_grid(
        trial,
        setup,
        [&fz_native, &fx_native],
        total,
        motion.as_ref(),
        mass,
    )?;
    let mut steps: Vec<Step> = events
        .iter()
        .map(|&(td, to, foot)| stance(&grid, setup, foot, td, to))
        .collect();
    for i in 1..steps.len() {
        steps[i].step_length_m = Some(steps[i].foot_x_m - steps[i - 1].foot_x_m);
    }
    let figures = figures(&grid, setup, &mut steps);
    Ok(Crossing { steps, figures })
}

fn check(trial: &Trial, setup: &Setup) -> Result<(), String> {
    for (what, rate) in [
        ("force", trial.force_rate_hz),
        ("marker", trial.marker_rate_hz),
    ] {
        if !(rate.is_finite() && rate > 0.0) {
            return Err(format!("the {what} sampling rate is {rate} Hz"));
        }
    }
    if trial.marker_rate_hz < 2.0 * 6.0 || trial.force_rate_hz < 2.0 * 24.0 {
        return Err(format!(
            "forces at {} Hz and markers at {} Hz are too slow for the 24 Hz and 6 Hz filters",
            trial.force_rate_hz, trial.marker_rate_hz
        ));
    }
    for (side, plates) in Side::BOTH.iter().zip(&setup.feet) {
        if plates.is_empty() {
            return Err(format!("no plate is assigned to the {} foot", side.name()));
        }
        if let Some(p) = plates.iter().find(|&&p| p >= trial.plates.len()) {
            return Err(format!(
                "the {} foot's plate {} is not in the record ({} plates)",
                side.name(),
                p + 1,
                trial.plates.len()
            ));
        }
    }
    Ok(())
}

/// One signal per foot, left then right.
type PerFoot = [Vec<f64>; 2];

/// Force samples every plate has (at least 4).
fn force_samples(trial: &Trial) -> Result<usize, String> {
    let n = trial
        .plates
        .iter()
        .map(|p| p.vertical_n.len())
        .min()
        .unwrap_or(0);
    if n < 4 {
        return Err(format!("the force record has {n} samples"));
    }
    Ok(n)
}

/// Each foot's vertical and longitudinal force at the force rate: each plate less its offset,
/// summed over the foot's plates, low-passed (4th order, 24 Hz, zero phase). On a vibrating
/// floor each plate's vertical signal first loses its mass above the sensors times the
/// platform's acceleration, and the offset is the mean of what is left (centring).
fn foot_forces(
    trial: &Trial,
    setup: &Setup,
    n: usize,
    motion: Option<&Motion>,
) -> Result<(PerFoot, PerFoot), String> {
    let window = ((setup.offset_window_s * trial.force_rate_hz).round() as usize).clamp(1, n);
    let filter = Butterworth::low_pass(4, 24.0, trial.force_rate_hz)?;
    let mut fz = [vec![0.0; n], vec![0.0; n]];
    let mut fx = [vec![0.0; n], vec![0.0; n]];
    for (foot, plates) in setup.feet.iter().enumerate() {
        for &p in plates {
            let plate = &trial.plates[p];
            let vertical = match (motion, &setup.plate_mass_kg) {
                (Some(m), Some(masses)) => {
                    let mass = masses
                        .get(p)
                        .copied()
                        .ok_or_else(|| format!("plate {} has no mass above its sensors", p + 1))?;
                    std::borrow::Cow::Owned(inertia_removed(&plate.vertical_n, mass, m))
                }
                _ => std::borrow::Cow::Borrowed(&plate.vertical_n),
            };
            for (sum, signal) in [
                (&mut fz[foot], vertical.as_ref()),
                (&mut fx[foot], &plate.longitudinal_n),
            ] {
                let signal = &signal[..n.min(signal.len())];
                let k = window.min(signal.len()).max(1);
                let offset = signal.iter().take(k).sum::<f64>() / k as f64;
                for (s, v) in sum.iter_mut().zip(signal) {
                    *s += v - offset;
                }
            }
        }
        fz[foot] = filter.filtfilt(&fz[foot]);
        fx[foot] = filter.filtfilt(&fx[foot]);
    }
    if fz
        .iter()
        .flatten()
        .chain(fx.iter().flatten())
        .any(|v| !v.is_finite())
    {
        return Err("a force channel holds a value that is not a number".into());
    }
    Ok((fz, fx))
}

/// A plate's vertical GRF signal less its inertial force: the sensors carry the mass above
/// them, so on a platform accelerating upward by a they read the GRF plus mass · a.
fn inertia_removed(vertical_n: &[f64], mass_kg: f64, motion: &Motion) -> Vec<f64> {
    vertical_n
        .iter()
        .zip(&motion.acceleration)
        .map(|(f, a)| f - mass_kg * a)
        .collect()
}

/// Gaps (NaN) of one coordinate filled linearly between seen samples (held at the ends).
pub(super) fn fill_gaps(x: &mut [f64]) -> Result<(), ()> {
    let seen: Vec<usize> = (0..x.len()).filter(|&i| x[i].is_finite()).collect();
    let (&first, &last) = (seen.first().ok_or(())?, seen.last().ok_or(())?);
    for i in 0..first {
        x[i] = x[first];
    }
    for i in last + 1..x.len() {
        x[i] = x[last];
    }
    for w in seen.windows(2) {
        let (a, b) = (w[0], w[1]);
        for i in a + 1..b {
            let t = (i - a) as f64 / (b - a) as f64;
            x[i] = x[a] * (1.0 - t) + x[b] * t;
        }
    }
    Ok(())
}

/// Forces and markers on the common 100 Hz grid; markers gap-filled and low-passed (2nd
/// order, 6 Hz, zero phase); x flipped when the subject walks towards −x. `forces` are each
/// foot's vertical and longitudinal force and `total` the vertical sum, at the force rate;
/// with the body's `mass_kg` the leg fits' CoM gets the band the marker filter removes.
fn to_grid(
    trial: &Trial,
    setup: &Setup,
    forces: [&PerFoot; 2],
    total: Vec<f64>,
    motion: Option<&Motion>,
    mass_kg: Option<f64>,
) -> Result<Grid, String> {
    let [fz, fx] = forces;
    let filter = Butterworth::low_pass(2, 6.0, trial.marker_rate_hz)?;
    let m = &trial.markers;
    let nm = m
        .heels
        .iter()
        .chain(&m.toes)
        .chain(&m.hips)
        .map(Vec::len)
        .min()
        .unwrap_or(0);
    if nm < 4 {
        return Err(format!("the marker record has {nm} samples"));
    }
    let duration = ((fz[0].len() - 1) as f64 / trial.force_rate_hz)
        .min((nm - 1) as f64 / trial.marker_rate_hz);
    let count = (duration * PROCESS_RATE_HZ).floor() as usize + 1;
    let on_grid_markers = |track: &Track, name: &str| -> Result<[Vec<f64>; 3], String> {
        let mut out: [Vec<f64>; 3] = Default::default();
        for (k, o) in out.iter_mut().enumerate() {
            let mut x: Vec<f64> = track[..nm].iter().map(|p| p[k]).collect();
            fill_gaps(&mut x).map_err(|_| format!("marker {name} is never seen"))?;
            *o = resample(
                &filter.filtfilt(&x),
                0.0,
                trial.marker_rate_hz,
                0.0,
                PROCESS_RATE_HZ,
                count,
            );
        }
        Ok(out)
    };
    let hip_names = [
        "first pelvis",
        "second pelvis",
        "third pelvis",
        "fourth pelvis",
    ];
    let mut com = vec![[0.0; 2]; count];
    for (track, name) in m.hips.iter().zip(hip_names) {
        let [x, _, z] = on_grid_markers(track, name)?;
        for (c, (x, z)) in com.iter_mut().zip(x.iter().zip(&z)) {
            c[0] += 0.25 * x;
            c[1] += 0.25 * z;
        }
    }
    for c in &mut com {
        c[1] += COM_ABOVE_HIPS_M;
    }
    let sign = if com[count - 1][0] >= com[0][0] {
        1.0
    } else {
        -1.0
    };
    let mut leg_com = com.clone();
    if let Some(mass) = mass_kg {
        let longitudinal: Vec<f64> = fx[0].iter().zip(&fx[1]).map(|(a, b)| a + b).collect();
        let band = com::force_band(
            &longitudinal,
            &total,
            trial.force_rate_hz,
            mass,
            &filter,
            trial.marker_rate_hz,
            count,
        );
        for (k, c) in leg_com.iter_mut().enumerate() {
            c[0] += band[0][k];
            c[1] += band[1][k];
        }
    }
    let flip = |t: &mut Vec<[f64; 2]>| t.iter_mut().for_each(|p| p[0] *= sign);
    flip(&mut com);
    flip(&mut leg_com);
    let mut heel: [Vec<[f64; 2]>; 2] = Default::default();
    let mut toe: [Vec<[f64; 2]>; 2] = Default::default();
    for side in Side::BOTH {
        let i = side as usize;
        for (out, track, what) in [
            (&mut heel[i], &m.heels[i], "heel"),
            (&mut toe[i], &m.toes[i], "toe"),
        ] {
            let [x, _, z] = on_grid_markers(track, &format!("{} {what}", side.name()))?;
            *out = x.into_iter().zip(z).map(|(x, z)| [x, z]).collect();
            flip(out);
        }
    }
    let on_grid = |f: &Vec<f64>, s: f64| -> Vec<f64> {
        resample(f, 0.0, trial.force_rate_hz, 0.0, PROCESS_RATE_HZ, count)
            .into_iter()
            .map(|v| s * v)
            .collect()
    };
    Ok(Grid {
        fz: [on_grid(&fz[0], 1.0), on_grid(&fz[1], 1.0)],
        fx: [on_grid(&fx[0], sign), on_grid(&fx[1], sign)],
        com,
        leg_com,
        heel,
        toe,
        total_native: total,
        native_rate_hz: trial.force_rate_hz,
        floor_z_m: setup.floor_z_m,
        platform_m: motion.map_or_else(Vec::new, |m| on_grid(&m.displacement, 1.0)),
    })
}

/// Levels (× the threshold) whose crossings fix the line that events are extrapolated along:
/// high enough above zero that the low-pass's rounding of the force's kink at contact has
/// died out (4 × 20 N lies about 20 ms into a stance).
const EVENT_LEVELS: (f64, f64) = (4.0, 10.0);

/// Contacts (touch-down, toe-off) of one foot from its filtered vertical force: where it
/// crosses the threshold, with each event extrapolated to zero force along the line through
/// its crossings of [`EVENT_LEVELS`] (the force's rise or fall), so it neither lags by the
/// threshold nor leads by the filter's rounding. A contact at the record's start is not a
/// touch-down and is skipped; one still open at the end has no toe-off.
fn contacts(f: &[f64], rate_hz: f64, threshold: f64) -> Vec<(f64, Option<f64>)> {
    let (low, high) = (EVENT_LEVELS.0 * threshold, EVENT_LEVELS.1 * threshold);
    // Fractional index where f crosses `level` between i − 1 and i.
    let cross = |i: usize, level: f64| {
        let (a, b) = (f[i - 1], f[i]);
        (i - 1) as f64 + (level - a) / (b - a)
    };
    // The event where the line through (a, low) and (b, high) reaches zero.
    let zero = |a: f64, b: f64| a - low * (b - a) / (high - low);
    let mut out = Vec::new();
    let mut i = 1;
    while i < f.len() && f[0] > threshold && f[i] > threshold {
        i += 1;
    }
    while i < f.len() {
        if !(f[i - 1] <= threshold && f[i] > threshold) {
            i += 1;
            continue;
        }
        // Toe-off: the next fall through the threshold (k: first sample at or below it).
        let k = (i..f.len()).find(|&k| f[k] <= threshold).unwrap_or(f.len());
        let stance = i..k;
        let up = |level: f64| {
            stance
                .clone()
                .find(|&j| f[j] > level)
                .map(|j| cross(j, level))
        };
        let td = match (up(low), up(high)) {
            (Some(a), Some(b)) => zero(a, b),
            _ => cross(i, threshold),
        };
        if k >= f.len() {
            out.push((td / rate_hz, None));
            break;
        }
        let down = |level: f64| {
            stance
                .clone()
                .rev()
                .find(|&j| f[j] > level)
                .map(|j| cross(j + 1, level))
        };
        let to = match (down(low), down(high)) {
            (Some(a), Some(b)) => zero(a, b),
            _ => cross(k, threshold),
        };
        out.push((td / rate_hz, Some(to / rate_hz)));
        i = k + 1;
    }
    out
}

/// One stance: foot point, marker checks, leg fit and θ0 (E0 follows with the crossing's
/// k_leg and L_p).
fn stance(grid: &Grid, setup: &Setup, foot: Side, td: f64, to: Option<f64>) -> Step {
    let i = foot as usize;
    let idx = |t: f64| (t * PROCESS_RATE_HZ).ceil().max(0.0) as usize;
    let end = to.unwrap_or((grid.len() - 1) as f64 / PROCESS_RATE_HZ);
    let (a, b) = (idx(td), (idx(end)).min(grid.len()));
    let samples: Vec<usize> = (a..b).collect();
    let foot_x = if samples.is_empty() {
        0.5 * (pair_at(&grid.heel[i], td)[0] + pair_at(&grid.toe[i], td)[0])
    } else {
        samples
            .iter()
            .map(|&k| 0.5 * (grid.heel[i][k][0] + grid.toe[i][k][0]))
            .sum::<f64>()
            / samples.len() as f64
    };
    let com = grid.com_at(td);
    let theta0 = (com[1] - grid.floor_at(td))
        .atan2(foot_x - com[0])
        .to_degrees();
    let mut step = Step {
        foot,
        td_s: td,
        to_s: to,
        foot_x_m: foot_x,
        step_length_m: None,
        kleg_n_per_m: None,
        lp_m: None,
        r2: None,
        theta0_deg: theta0,
        e0_j: None,
        excluded: None,
    };
    let lowest = |t: &[[f64; 2]]| t.iter().map(|p| p[1]).fold(f64::INFINITY, f64::min);
    let near_floor =
        |t: &[[f64; 2]], at: f64| pair_at(t, at)[1] <= lowest(t) + setup.contact_height_m;
    if !(near_floor(&grid.heel[i], td) || near_floor(&grid.toe[i], td)) {
        step.excluded = Some(format!(
            "touch-down at {td:.3} s not confirmed: heel and toe more than {} m above their lowest",
            setup.contact_height_m
        ));
    } else if let Some(to) = to.filter(|&to| !near_floor(&grid.toe[i], to)) {
        step.excluded = Some(format!(
            "toe-off at {to:.3} s not confirmed: toe more than {} m above its lowest",
            setup.contact_height_m
        ));
    }
    if to.is_none() {
        step.excluded = Some("stance not finished when the record ends".into());
        return step;
    }
    let used = fit_samples(grid, i, &samples, setup.fast);
    let points: Vec<(f64, f64)> = used
        .iter()
        .map(|&k| {
            let c = grid.leg_com[k];
            let (rx, rz) = (c[0] - foot_x, c[1] - grid.floor(k));
            let l = rx.hypot(rz);
            (l, (grid.fx[i][k] * rx + grid.fz[i][k] * rz) / l)
        })
        .collect();
    match line_fit(&points) {
        Some((intercept, slope, r2)) => {
            let lp = -intercept / slope;
            step.kleg_n_per_m = Some(slope.abs());
            step.lp_m = Some(lp);
            step.r2 = Some(r2);
            if step.excluded.is_none() {
                let threshold = r2_threshold(setup.fast);
                if r2 < threshold {
                    step.excluded = Some(format!("leg fit R² {r2:.3} below {threshold}"));
                } else if slope >= 0.0 {
                    step.excluded = Some("leg force grows with leg length".into());
                } else if let Some(leg) =
                    setup.leg_length_m.filter(|&l| !(lp > 0.0 && lp < 1.5 * l))
                {
                    step.excluded = Some(format!(
                        "fitted rest length {lp:.3} m is not within (0, 1.5 × {leg} m)"
                    ));
                }
            }
        }
        None => {
            step.excluded
                .get_or_insert_with(|| "too few samples in the stance for the leg fit".into());
        }
    }
    step
}

/// Grid samples of a stance that enter the leg fit: all of them, or for fast walking those
/// outside the segment between the two vertical force peaks.
fn fit_samples(grid: &Grid, foot: usize, samples: &[usize], fast: bool) -> Vec<usize> {
    if !fast || samples.len() < 6 {
        return samples.to_vec();
    }
    let half = samples.len() / 2;
    let peak = |range: &[usize]| {
        range
            .iter()
            .copied()
            .max_by(|&a, &b| grid.fz[foot][a].total_cmp(&grid.fz[foot][b]))
    };
    match (peak(&samples[..half]), peak(&samples[half..])) {
        (Some(p1), Some(p2)) => samples
            .iter()
            .copied()
            .filter(|&k| k <= p1 || k >= p2)
            .collect(),
        _ => samples.to_vec(),
    }
}

/// Least-squares line y = a + b x through `points` (x, y): (a, b, R²); `None` below five
/// points or without spread in x.
fn line_fit(points: &[(f64, f64)]) -> Option<(f64, f64, f64)> {
    if points.len() < 5 {
        return None;
    }
    let n = points.len() as f64;
    let mx = points.iter().map(|p| p.0).sum::<f64>() / n;
    let my = points.iter().map(|p| p.1).sum::<f64>() / n;
    let sxx: f64 = points.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let sxy: f64 = points.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let syy: f64 = points.iter().map(|p| (p.1 - my).powi(2)).sum();
    if !(sxx > 0.0 && syy > 0.0) {
        return None;
    }
    let b = sxy / sxx;
    let r2 = sxy * sxy / (sxx * syy);
    Some((my - b * mx, b, r2))
}

/// The crossing's figures; sets each step's E0 and excludes steps without one.
fn figures(grid: &Grid, setup: &Setup, steps: &mut [Step]) -> Result<Figures, String> {
    if steps.len() < 3 {
        return Err(format!(
            "{} touch-down(s) on the plates: at least 3 are needed for one whole step with both feet on the plates",
            steps.len()
        ));
    }
    let (first, last) = (steps[0].td_s, steps[steps.len() - 1].td_s);
    let v = (grid.com_at(last)[0] - grid.com_at(first)[0]) / (last - first);
    // The Fourier window: from the second touch-down (whose trailing foot landed on the plates
    // too) to the last one: whole steps with every foot in contact on the plates.
    // It is sampled at 100 Hz from the force-rate signal, on a grid that spans it exactly.
    let (a, span) = (steps[1].td_s, last - steps[1].td_s);
    let total = fourier_window(&grid.total_native, grid.native_rate_hz, a, last);
    let n = total.len();
    let (i0, i1) = (
        (a * PROCESS_RATE_HZ).round() as usize,
        ((last * PROCESS_RATE_HZ).round() as usize).min(grid.len() - 1),
    );
    let window_steps = steps.len() - 2;
    let mass = setup.mass_kg.unwrap_or_else(|| body_mass_kg(&total));
    let weight = mass * G;
    let cadence_hz = window_steps as f64 / span;
    let (fs, amplitudes) = line_spectrum(&total, n as f64 / span, cadence_hz).ok_or_else(|| {
        format!(
            "no spectral line within {:.0} % of the touch-down cadence {cadence_hz:.3} Hz inside 1–3.5 Hz: the whole steps on the plates are too short",
            100.0 * CADENCE_BAND
        )
    })?;
    let fitted: Vec<&Step> = steps.iter().filter(|s| s.excluded.is_none()).collect();
    let mean = |f: &dyn Fn(&Step) -> Option<f64>| {
        let v: Vec<f64> = fitted.iter().filter_map(|s| f(s)).collect();
        (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
    };
    let (lp, kleg) = match (mean(&|s| s.lp_m), mean(&|s| s.kleg_n_per_m)) {
        (Some(lp), Some(k)) => (lp, k),
        _ => (f64::NAN, f64::NAN),
    };
    for i in 0..steps.len() {
        let com = grid.com_at(steps[i].td_s);
        let vel = grid.com_velocity(steps[i].td_s);
        let floor = grid.floor_at(steps[i].td_s);
        let leg = |x: f64| (com[0] - x).hypot(com[1] - floor);
        let mut springs = 0.5 * kleg * (leg(steps[i].foot_x_m) - lp).powi(2);
        if i > 0 && steps[i - 1].to_s.is_some_and(|to| to > steps[i].td_s) {
            springs += 0.5 * kleg * (leg(steps[i - 1].foot_x_m) - lp).powi(2);
        }
        let e = 0.5 * mass * (vel[0] * vel[0] + vel[1] * vel[1])
            + springs
            + weight * (com[1] - setup.floor_z_m);
        steps[i].e0_j = e.is_finite().then_some(e);
    }
    let used: Vec<&Step> = steps.iter().filter(|s| s.excluded.is_none()).collect();
    let n_used = used.len();
    if n_used < MIN_VALID_STEPS {
        return Err(format!(
            "only {n_used} valid step(s) of {}: {MIN_VALID_STEPS} are needed",
            steps.len()
        ));
    }
    let avg = |f: fn(&Step) -> f64| used.iter().map(|s| f(s)).sum::<f64>() / n_used as f64;
    let r2: Vec<f64> = used.iter().filter_map(|s| s.r2).collect();
    let lengths: Vec<f64> = steps.iter().filter_map(|s| s.step_length_m).collect();
    let dt = 1.0 / PROCESS_RATE_HZ;
    let check: Vec<f64> = (i0.max(1)..i1.min(grid.len() - 1))
        .map(|k| {
            let a = (grid.com[k + 1][1] - 2.0 * grid.com[k][1] + grid.com[k - 1][1]) / (dt * dt);
            a - ((grid.fz[0][k] + grid.fz[1][k]) - weight) / mass
        })
        .collect();
    Ok(Figures {
        fs_hz: fs,
        v_mps: v,
        dlf: amplitudes.map(|a| a / weight),
        step_length_m: lengths.iter().sum::<f64>() / lengths.len().max(1) as f64,
        lp_m: lp,
        kleg_n_per_m: kleg,
        kleg_model_n_per_m: None,
        e0_j: avg(|s| s.e0_j.unwrap_or(f64::NAN)),
        theta0_deg: avg(|s| s.theta0_deg),
        steps_used: n_used,
        steps_excluded: steps.len() - n_used,
        r2_min: r2.iter().copied().fold(f64::INFINITY, f64::min),
        r2_mean: r2.iter().sum::<f64>() / r2.len().max(1) as f64,
        mass_kg: mass,
        com_check_rms_mps2: (check.iter().map(|d| d * d).sum::<f64>() / check.len().max(1) as f64)
            .sqrt(),
        window_steps,
    })
}

/// The Fourier window's total vertical GRF: `total` (at `rate_hz`) from `from_s` to `to_s`,
/// sampled at about 100 Hz on a grid that spans it exactly (its last sample one interval
/// before `to_s`).
fn fourier_window(total: &[f64], rate_hz: f64, from_s: f64, to_s: f64) -> Vec<f64> {
    let span = to_s - from_s;
    let n = ((span * PROCESS_RATE_HZ).round() as usize).max(1);
    (0..n)
        .map(|j| at_time(total, 0.0, rate_hz, from_s + j as f64 * span / n as f64))
        .collect()
}

/// The subject's mass when not given, kg: the mean total vertical GRF over whole steps
/// (the Fourier window) / g.
fn body_mass_kg(window: &[f64]) -> f64 {
    window.iter().sum::<f64>() / window.len().max(1) as f64 / G
}

/// Step frequency and the amplitudes at its first four harmonics from the spectrum of `x`
/// (sampled at `rate_hz`) repeated end to end. The repeated record is periodic with the
/// record's length T, so its spectrum has lines only at k / T, free of leakage when `x` spans
/// whole steps (Fig. 35): f_s is the highest line in [`FS_RANGE_HZ`] within [`CADENCE_BAND`]
/// of `cadence_hz`, and the amplitude of line k is (2/n)|Σ x_j e^{−i2πkj/n}|, what an FFT of
/// ≥ 100 repetitions shows there.
fn line_spectrum(x: &[f64], rate_hz: f64, cadence_hz: f64) -> Option<(f64, [f64; 4])> {
    let n = x.len();
    let span = n as f64 / rate_hz;
    let amplitude = |k: usize| {
        let w = 2.0 * PI * k as f64 / n as f64;
        let (mut re, mut im) = (0.0, 0.0);
        for (j, v) in x.iter().enumerate() {
            let (s, c) = (w * j as f64).sin_cos();
            re += v * c;
            im -= v * s;
        }
        2.0 / n as f64 * re.hypot(im)
    };
    let lo = (FS_RANGE_HZ.0.max((1.0 - CADENCE_BAND) * cadence_hz) * span).ceil() as usize;
    let hi = (FS_RANGE_HZ.1.min((1.0 + CADENCE_BAND) * cadence_hz) * span).floor() as usize;
    let k = (lo.max(1)..=hi)
        .filter(|&k| 4 * k < n / 2)
        .max_by(|&a, &b| amplitude(a).total_cmp(&amplitude(b)))?;
    Some((
        k as f64 / span,
        std::array::from_fn(|h| amplitude((h + 1) * k)),
    ))
}

/// Fig. 36: per scenario, the line of k_leg,exp on L_p,exp over its crossings gives each
/// crossing's model k_leg at its L_p. `crossings` pairs each crossing's scenario with its
/// figures; a scenario with fewer than two crossings of distinct L_p keeps each crossing's own
/// mean k_leg.
pub fn fit_scenario_stiffness(crossings: &mut [(&str, &mut Figures)]) {
    let mut scenarios: Vec<&str> = crossings.iter().map(|c| c.0).collect();
    scenarios.sort_unstable();
    scenarios.dedup();
    for scenario in scenarios {
        let points: Vec<(f64, f64)> = crossings
            .iter()
            .filter(|c| c.0 == scenario)
            .map(|c| (c.1.lp_m, c.1.kleg_n_per_m))
            .collect();
        let line = line_fit_any(&points);
        for (_, f) in crossings.iter_mut().filter(|c| c.0 == scenario) {
            f.kleg_model_n_per_m = Some(match line {
                Some((a, b)) => a + b * f.lp_m,
                None => f.kleg_n_per_m,
            });
        }
    }
}

/// Least-squares line through two or more points with spread in x: (a, b).
fn line_fit_any(points: &[(f64, f64)]) -> Option<(f64, f64)> {
    let n = points.len() as f64;
    if points.len() < 2 {
        return None;
    }
    let mx = points.iter().map(|p| p.0).sum::<f64>() / n;
    let my = points.iter().map(|p| p.1).sum::<f64>() / n;
    let sxx: f64 = points.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let sxy: f64 = points.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    (sxx > 1e-12).then(|| (my - sxy / sxx * mx, sxy / sxx))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The line spectrum finds a tone on a line exactly, without leakage into its harmonics.
    #[test]
    fn line_spectrum_of_whole_periods() {
        let rate = 100.0;
        let (fs, n) = (1.8, 500);
        let x: Vec<f64> = (0..n)
            .map(|j| {
                let t = j as f64 / rate;
                700.0 + 200.0 * (2.0 * PI * fs * t).cos() + 50.0 * (4.0 * PI * fs * t).sin()
            })
            .collect();
        let (f, a) = line_spectrum(&x, rate, 1.7).unwrap();
        assert!((f - fs).abs() < 1e-12, "f_s {f}");
        assert!(
            (a[0] - 200.0).abs() < 1e-9 && (a[1] - 50.0).abs() < 1e-9 && a[2].abs() < 1e-9,
            "{a:?}"
        );
    }

    /// A force pulse gives one contact whose events are extrapolated back to zero force.
    #[test]
    fn contacts_extrapolate_to_zero_force() {
        let rate = 1000.0;
        // A trapezoid: rises from 0 at 0.2 s at 10 kN/s, flat at 800 N, falls to 0 at 0.8 s.
        let f: Vec<f64> = (0..1000)
            .map(|i| {
                let t = i as f64 / rate;
                (10_000.0 * (t - 0.2))
                    .min(800.0)
                    .min(10_000.0 * (0.8 - t))
                    .max(0.0)
            })
            .collect();
        let c = contacts(&f, rate, 20.0);
        assert_eq!(c.len(), 1);
        let (td, to) = (c[0].0, c[0].1.unwrap());
        assert!(
            (td - 0.2).abs() < 1e-9 && (to - 0.8).abs() < 1e-9,
            "{td} {to}"
        );
    }

    /// Fast walking (Section 3.3.2.2): the leg fit leaves out the segment between the
    /// stance's two vertical force peaks; slow to normal walking fits the whole stance.
    #[test]
    fn fast_walking_leaves_out_the_segment_between_the_force_peaks() {
        // A stance on grid samples 100..140 of the right foot, its peaks at 110 and 130.
        let force: Vec<f64> = (0..200)
            .map(|k| match k {
                100..140 => 600.0 + 300.0 * (PI * (k - 100) as f64 / 20.0).sin().abs(),
                _ => 0.0,
            })
            .collect();
        let grid = Grid {
            fz: [vec![0.0; 200], force],
            fx: [vec![0.0; 200], vec![0.0; 200]],
            com: Vec::new(),
            leg_com: Vec::new(),
            heel: [Vec::new(), Vec::new()],
            toe: [Vec::new(), Vec::new()],
            total_native: Vec::new(),
            native_rate_hz: 1000.0,
            floor_z_m: 0.0,
            platform_m: Vec::new(),
        };
        let stance: Vec<usize> = (100..140).collect();
        assert_eq!(fit_samples(&grid, 1, &stance, false), stance);
        let fast: Vec<usize> = (100..=110).chain(130..140).collect();
        assert_eq!(fit_samples(&grid, 1, &stance, true), fast);
        assert_eq!((r2_threshold(false), r2_threshold(true)), (0.77, 0.55));
    }

    /// Crossing figures with only the leg fit's mean L_p and k_leg set.
    fn with_fit(lp_m: f64, kleg_n_per_m: f64) -> Figures {
        Figures {
            fs_hz: 1.8,
            v_mps: 1.2,
            dlf: [0.3, 0.1, 0.05, 0.02],
            step_length_m: 0.65,
            lp_m,
            kleg_n_per_m,
            kleg_model_n_per_m: None,
            e0_j: 840.0,
            theta0_deg: 70.0,
            steps_used: 8,
            steps_excluded: 0,
            r2_min: 0.99,
            r2_mean: 0.995,
            mass_kg: 71.7,
            com_check_rms_mps2: 0.3,
            window_steps: 8,
        }
    }

    /// Fig. 36: the crossings of one scenario get the least-squares line of k_leg on L_p at
    /// their own L_p; a scenario with one crossing, or none of distinct L_p, keeps each
    /// crossing's own k_leg.
    #[test]
    fn scenario_line_gives_the_model_stiffness() {
        // Points (1.15, 18 000), (1.16, 17 000), (1.17, 16 600): the line k = a + b L_p has
        // b = −70 000 N/m², a = 98 400 N/m: 17 900, 17 200 and 16 500 N/m at their L_p.
        let mut normal = [
            with_fit(1.15, 18_000.0),
            with_fit(1.16, 17_000.0),
            with_fit(1.17, 16_600.0),
        ];
        let mut fast = with_fit(1.20, 15_000.0);
        let mut same = [with_fit(1.18, 14_000.0), with_fit(1.18, 14_400.0)];
        let [n0, n1, n2] = &mut normal;
        let [s0, s1] = &mut same;
        let mut all: Vec<(&str, &mut Figures)> = vec![
            ("normal", n0),
            ("fast", &mut fast),
            ("normal", n1),
            ("slow", s0),
            ("normal", n2),
            ("slow", s1),
        ];
        fit_scenario_stiffness(&mut all);
        let model: Vec<f64> = normal
            .iter()
            .map(|f| f.kleg_model_n_per_m.unwrap())
            .collect();
        for (got, want) in model.iter().zip([17_900.0, 17_200.0, 16_500.0]) {
            assert!((got - want).abs() < 1e-6, "{model:?}");
        }
        assert_eq!(fast.kleg_model_n_per_m, Some(15_000.0));
        assert_eq!(
            same.map(|f| f.kleg_model_n_per_m),
            [Some(14_000.0), Some(14_400.0)]
        );
    }

    #[test]
    fn line_fit_of_a_spring() {
        let pts: Vec<(f64, f64)> = (0..10)
            .map(|i| {
                let l = 1.0 + 0.01 * i as f64;
                (l, 20_000.0 * (1.16 - l))
            })
            .collect();
        let (a, b, r2) = line_fit(&pts).unwrap();
        assert!(
            (b + 20_000.0).abs() < 1e-6
                && (-a / b - 1.16).abs() < 1e-12
                && (r2 - 1.0).abs() < 1e-12
        );
    }
}

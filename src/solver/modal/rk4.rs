//! The RK4 step loop of the coupled modal system (Eqs. 12–16).
//!
//! Built for speed on the common case (one mode, a few groups, constant pacing) without a
//! second code path:
//! - vectors over modes are `[f64; N]` for one to three modes, so every loop over modes is
//!   unrolled at compile time; more modes use a heap vector ([`ModeVector`]);
//! - only the groups on the structure during a step are visited (an active set fed in entry
//!   order and pruned after exit), so a crowd costs what is on the structure, not what was
//!   created;
//! - the load phase advances by rotation (resynchronised every 1024 half steps), each
//!   group's inputs at the end of a step are reused at the start of the next, and nothing is
//!   allocated per step.

use super::LinearSystem;
use super::groups::{ActiveGroup, ActiveSet};
use super::record::{Outputs, PointRecorder};
use super::vector::{ModeVector, dot};
use crate::solver::error::SolverError;
use crate::solver::response::SeriesSink;

/// out = x + a·d, element-wise.
#[inline(always)]
fn axpy<V: ModeVector>(out: &mut V, x: &V, a: f64, d: &V) {
    for ((o, x), d) in out.values_mut().iter_mut().zip(x.values()).zip(d.values()) {
        *o = x + a * d;
    }
}

/// acc += a·d, element-wise.
#[inline(always)]
fn add_scaled<V: ModeVector>(acc: &mut V, a: f64, d: &V) {
    for (o, d) in acc.values_mut().iter_mut().zip(d.values()) {
        *o += a * d;
    }
}

/// The RK4 part of an SMD body's state: the weighted sums of its stage derivatives.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct Rk4Sums {
    sum_du_mps: f64,
    sum_dw_mps2: f64,
}

impl<V: ModeVector> ActiveGroup<'_, V, Rk4Sums> {
    /// Add this group's load under input `slot` at the structure's stage state (ys, vs) to
    /// `load` (Eq. 15 with F_int of Eq. 11); for an SMD body also take its derivative
    /// (Eq. 12) into the step sums with `weight` and move it to the next stage state,
    /// `next_dt_s` past the step start. `record` keeps |ü_p| at a step start.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn stage(
        &mut self,
        slot: usize,
        ys: &V,
        vs: &V,
        next_dt_s: f64,
        weight: f64,
        record: bool,
        load: &mut V,
    ) {
        let phi = &self.phi[slot];
        let mut f_n = self.force_n[slot];
        if let Some(b) = &mut self.body {
            let us = dot(phi, ys);
            let vs = dot(phi, vs);
            let f_int = b.damping_n_s_per_m * (b.stage_w_mps - vs)
                + b.stiffness_n_per_m * (b.stage_u_m - us);
            let dw = -f_int * b.inv_mass_per_kg;
            if record && self.on_at_start {
                b.acceleration.push(dw);
            }
            b.scheme.sum_du_mps += weight * b.stage_w_mps;
            b.scheme.sum_dw_mps2 += weight * dw;
            b.stage_u_m = b.u_m + next_dt_s * b.stage_w_mps;
            b.stage_w_mps = b.w_mps + next_dt_s * dw;
            f_n += f_int;
        }
        for (l, p) in load.values_mut().iter_mut().zip(phi.values()) {
            *l += p * f_n;
        }
    }

    /// Complete the step: the body moves by `h6` (h/6) times its weighted sums, and the end
    /// inputs become the next step's start inputs.
    #[inline(always)]
    fn finish_step(&mut self, h6: f64) {
        if let Some(b) = &mut self.body {
            b.u_m += h6 * b.scheme.sum_du_mps;
            b.w_mps += h6 * b.scheme.sum_dw_mps2;
            (b.stage_u_m, b.stage_w_mps) = (b.u_m, b.w_mps);
            b.scheme = Rk4Sums::default();
        }
        self.next_step();
    }
}

/// The structure's modal coefficients as mode vectors.
struct ModeCoefficientVectors<V> {
    inv_mass: V,
    damping: V,
    stiffness: V,
}

impl<V: ModeVector> ModeCoefficientVectors<V> {
    /// One RK4 stage for the whole system at the stage state (ys, vs) under input `slot`:
    /// every active group adds its load (see [`ActiveGroup::stage`]), then `ydd` gets
    /// ÿ_i = (load_i − c_i ẏ_i − k_i y_i) / m_i (Eq. 14).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn stage(
        &self,
        walkers: &mut [ActiveGroup<'_, V, Rk4Sums>],
        slot: usize,
        ys: &V,
        vs: &V,
        next_dt_s: f64,
        weight: f64,
        record: bool,
        ydd: &mut V,
    ) {
        ydd.values_mut().fill(0.0);
        for w in walkers.iter_mut() {
            w.stage(slot, ys, vs, next_dt_s, weight, record, ydd);
        }
        for ((((a, m), c), k), (y, v)) in ydd
            .values_mut()
            .iter_mut()
            .zip(self.inv_mass.values())
            .zip(self.damping.values())
            .zip(self.stiffness.values())
            .zip(ys.values().iter().zip(vs.values()))
        {
            *a = (*a - c * v - k * y) * m;
        }
    }
}

/// RK4 with loads and shapes sampled at t, t + h/2 and t + h.
pub(super) fn step_loop<V: ModeVector>(
    model: &LinearSystem,
    steps: usize,
    sink: Option<&mut dyn SeriesSink>,
) -> Result<Outputs, SolverError> {
    let modes = &model.modes;
    let m = modes.len();
    let h = model.dt_s;
    let half = 0.5 * h;
    let modal = ModeCoefficientVectors::<V> {
        inv_mass: V::from_fn(m, |i| 1.0 / modes[i].mass_kg),
        damping: V::from_fn(m, |i| modes[i].damping_n_s_per_m),
        stiffness: V::from_fn(m, |i| modes[i].stiffness_n_per_m),
    };
    let mut recorder = PointRecorder::<V>::new(model, steps, sink);
    let mut set = ActiveSet::<V, Rk4Sums>::new(model);
    let zeros = V::from_fn(m, |_| 0.0);
    let (mut y, mut v) = (zeros.clone(), zeros.clone());
    let (mut ys, mut vs, mut ydd) = (zeros.clone(), zeros.clone(), zeros.clone());
    let (mut sum_y, mut sum_v, mut next) = (zeros.clone(), zeros.clone(), zeros);
    for step in 0..=steps {
        let k = 2 * step as u64;
        let t_s = k as f64 * half;
        let step_end_s = (k + 2) as f64 * half;
        set.update(k, half, modes);
        let active = &mut set.active;
        modal.stage(active, 0, &y, &v, half, 1.0, true, &mut ydd);
        recorder.record(t_s, &y, &ydd);
        if step == steps {
            break;
        }
        for w in active.iter_mut() {
            w.sample_step(half, modes);
        }
        sum_y.clone_from(&v);
        sum_v.clone_from(&ydd);
        axpy(&mut ys, &y, half, &v);
        axpy(&mut vs, &v, half, &ydd);
        // Stages 2–4: (input slot, RK4 weight, offset of the following stage).
        for (slot, weight, next_dt_s) in [(1, 2.0, half), (1, 2.0, h), (2, 1.0, 0.0)] {
            modal.stage(active, slot, &ys, &vs, next_dt_s, weight, false, &mut ydd);
            add_scaled(&mut sum_y, weight, &vs);
            add_scaled(&mut sum_v, weight, &ydd);
            axpy(&mut next, &y, next_dt_s, &vs);
            axpy(&mut vs, &v, next_dt_s, &ydd);
            std::mem::swap(&mut ys, &mut next);
        }
        let h6 = h / 6.0;
        add_scaled(&mut y, h6, &sum_y);
        add_scaled(&mut v, h6, &sum_v);
        for w in active.iter_mut() {
            w.finish_step(h6);
        }
        if !y.values().iter().chain(v.values()).all(|x| x.is_finite()) {
            return Err(SolverError::BlewUp { t_s: step_end_s });
        }
    }
    Ok(recorder.finish(set))
}

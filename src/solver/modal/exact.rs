//! The exact-propagator step loop ([`Integrator::Exact`](super::Integrator::Exact)).
//!
//! Every mode i (Eq. 14) and every SMD body p (Eq. 12, with its own c_p, k_p) is a damped
//! oscillator ẍ + d ẋ + ω² x = q(t). Over a step each is advanced exactly for q linear between
//! its values at the step ends (Nigam & Jennings 1969):
//! (x, ẋ)(t + h) = E (x, ẋ)(t) + g0 q(t) + g1 q(t + h).
//! The forcings carry the walking load and the coupling through φ(x_p(t)):
//! - mode i: q_i = Σ_p φ_pi [−N F_p + F_int,p] / m_i, F_int,p = c_p (u̇_p − u̇_s) + k_p (u_p − u_s)
//!   (Eqs. 11, 15);
//! - body p: q_p = (c_p u̇_s + k_p u_s) / m_p, u_s = Σ_i φ_pi y_i (Eq. 13).
//!
//! The end forcings depend on the end state, so each step solves (I − Q) q1 = b for the modal
//! forcings, where Q (O(h) small, from the bodies only) depends on φ alone: the state enters
//! the step through a few multiply-adds, which is what makes this faster than RK4.
//!
//! With the quadratic hold and a body on, a step is the collocation of [`coupling`]: the
//! forcings held quadratic through the step's start, middle and end, (q_m, q1) solved for
//! together. A step with no body on is the same either way.

use super::coupling::{self, Held};
use super::crowd::Crowd;
use super::record::{Outputs, PointRecorder};
use super::vector::ModeVector;
use super::{BodyCoefficients, LinearSystem, ModeCoefficients};
use crate::solver::error::SolverError;
use crate::solver::response::SeriesSink;
use nalgebra::{Matrix4, Matrix5};

/// Exact step of ẍ + d ẋ + ω² x = q(t) for q linear over the step.
#[derive(Clone, Copy, Debug)]
pub(super) struct Propagator {
    /// E, row-major.
    pub(super) e: [[f64; 2]; 2],
    /// Response to q at the step start.
    pub(super) g0: [f64; 2],
    /// Response to q at the step end.
    pub(super) g1: [f64; 2],
}

/// The response (y, ẏ) over a step to the curvature of a quadratic forcing: for q through
/// q0, qm, q1 at the step's start, middle and end, the exact step is the linear one
/// ([`Propagator`]) plus this gain times δ = qm − (q0 + q1)/2.
pub(super) fn curvature_gain(omega_sq: f64, damping_per_s: f64, dt_s: f64) -> [f64; 2] {
    // δ's Lagrange basis 4 s (1 − s) gives 4 (G1 − G2).
    let x = quadratic_exponential(omega_sq, damping_per_s, dt_s, dt_s);
    [4.0 * (x[(0, 3)] - x[(0, 4)]), 4.0 * (x[(1, 3)] - x[(1, 4)])]
}

/// The exponential at time `tau_s` into a step of `h_s` of the oscillator (ω², damping d, 1/s)
/// augmented with a forcing q(t) = c0 + c1 s + c2 s², s = t/h: its columns 2, 3 and 4 give
/// the responses (y, ẏ) G0, G1, G2 to c0, c1 and c2.
pub(super) fn quadratic_exponential(
    omega_sq: f64,
    damping_per_s: f64,
    h_s: f64,
    tau_s: f64,
) -> Matrix5<f64> {
    let h = h_s;
    #[rustfmt::skip]
    let augmented = Matrix5::new(
        0.0, 1.0, 0.0, 0.0, 0.0,
        -omega_sq, -damping_per_s, 1.0, 0.0, 0.0,
        0.0, 0.0, 0.0, 1.0 / h, 0.0,
        0.0, 0.0, 0.0, 0.0, 2.0 / h,
        0.0, 0.0, 0.0, 0.0, 0.0,
    ) * tau_s;
    augmented.exp()
}

/// A mode's curvature gain ([`curvature_gain`]) for the quadratic hold, zero for the linear.
pub(super) fn mode_curvature(md: &ModeCoefficients, quadratic: bool, dt_s: f64) -> [f64; 2] {
    if quadratic {
        curvature_gain(
            md.stiffness_n_per_m / md.mass_kg,
            md.damping_n_s_per_m / md.mass_kg,
            dt_s,
        )
    } else {
        [0.0; 2]
    }
}

impl Propagator {
    /// A mode's step over `dt_s` (from its k/m and c/m).
    pub(super) fn of_mode(md: &ModeCoefficients, dt_s: f64) -> Self {
        Self::new(
            md.stiffness_n_per_m / md.mass_kg,
            md.damping_n_s_per_m / md.mass_kg,
            dt_s,
        )
    }

    /// From ω² = k/m (1/s²) and d = c/m (1/s): the exponential of the oscillator augmented
    /// with q(t) = q0 + (q1 − q0) t/h, whose last two columns give g0 + g1 and g1.
    pub(super) fn new(omega_sq: f64, damping_per_s: f64, dt_s: f64) -> Self {
        let h = dt_s;
        #[rustfmt::skip]
        let augmented = Matrix4::new(
            0.0, 1.0, 0.0, 0.0,
            -omega_sq, -damping_per_s, 1.0, 0.0,
            0.0, 0.0, 0.0, 1.0 / h,
            0.0, 0.0, 0.0, 0.0,
        ) * h;
        let x = augmented.exp();
        Self {
            e: [[x[(0, 0)], x[(0, 1)]], [x[(1, 0)], x[(1, 1)]]],
            g0: [x[(0, 2)] - x[(0, 3)], x[(1, 2)] - x[(1, 3)]],
            g1: [x[(0, 3)], x[(1, 3)]],
        }
    }
}

/// A body's propagator and how its interaction force at the step end depends on the surface
/// there: F_int = c_p ŵ + k_p û + α u̇_s + β u_s, with (û, ŵ) its free-motion predictor.
#[derive(Clone, Copy, Debug)]
pub(super) struct BodyPropagator {
    pub(super) step: Propagator,
    pub(super) alpha_n_s_per_m: f64,
    pub(super) beta_n_per_m: f64,
}

impl BodyPropagator {
    pub(super) fn new(b: &BodyCoefficients, dt_s: f64) -> Self {
        let (c, k, m) = (b.damping_n_s_per_m, b.stiffness_n_per_m, b.mass_kg);
        let step = Propagator::new(k / m, c / m, dt_s);
        let [g1u, g1w] = step.g1;
        Self {
            step,
            alpha_n_s_per_m: c * (g1w * c / m - 1.0) + k * g1u * c / m,
            beta_n_per_m: c * g1w * k / m + k * (g1u * k / m - 1.0),
        }
    }
}

/// The mode propagators as mode vectors.
struct ModePropagators<V> {
    e00: V,
    e01: V,
    e10: V,
    e11: V,
    g0y: V,
    g0v: V,
    g1y: V,
    g1v: V,
    /// [`curvature_gain`] per mode (zero for the linear hold).
    cy: V,
    cv: V,
}

impl<V: ModeVector> ModePropagators<V> {
    /// Free motion plus the response to the start forcings `q`: (ys, vs) = E (y, v) + g0 q.
    #[inline(always)]
    fn predict(&self, y: &V, v: &V, q: &V, ys: &mut V, vs: &mut V) {
        let rows = (self.e00.values().iter().zip(self.e01.values()))
            .zip(self.e10.values().iter().zip(self.e11.values()))
            .zip(self.g0y.values().iter().zip(self.g0v.values()));
        let state = y.values().iter().zip(v.values()).zip(q.values());
        let out = ys.values_mut().iter_mut().zip(vs.values_mut());
        for ((((ey, ev), (gy, gv)), ((y, v), q)), (ys, vs)) in rows.zip(state).zip(out) {
            *ys = ey.0 * y + ey.1 * v + gy * q;
            *vs = ev.0 * y + ev.1 * v + gv * q;
        }
    }

    /// Add the response to the curvature `delta` of the load over the step to the
    /// predictors: (ys, vs) += c δ.
    #[inline(always)]
    fn bend(&self, delta: &V, ys: &mut V, vs: &mut V) {
        let gains = self.cy.values().iter().zip(self.cv.values());
        let out = ys.values_mut().iter_mut().zip(vs.values_mut());
        for (((cy, cv), d), (ys, vs)) in gains.zip(delta.values()).zip(out) {
            *ys += cy * d;
            *vs += cv * d;
        }
    }

    /// Add the response to the end forcings `q`: (y, v) = (ys, vs) + g1 q.
    #[inline(always)]
    fn complete(&self, ys: &V, vs: &V, q: &V, y: &mut V, v: &mut V) {
        let gains = self.g1y.values().iter().zip(self.g1v.values());
        let pred = ys.values().iter().zip(vs.values()).zip(q.values());
        let out = y.values_mut().iter_mut().zip(v.values_mut());
        for (((gy, gv), ((ys, vs), q)), (y, v)) in gains.zip(pred).zip(out) {
            *y = ys + gy * q;
            *v = vs + gv * q;
        }
    }
}

/// Solve (I − Q) x = b in place (`q` row-major n × n, overwritten): Gaussian elimination
/// without pivoting, sound since Q is O(h) small. The pivots are inverted from Q alone, so
/// b (which carries the state) meets multiplications only.
pub(super) fn solve_near_identity(q: &mut [f64], b: &mut [f64]) {
    let n = b.len();
    if n == 1 {
        b[0] *= 1.0 / (1.0 - q[0]);
        return;
    }
    for v in q.iter_mut() {
        *v = -*v;
    }
    for i in 0..n {
        q[i * n + i] += 1.0;
    }
    for col in 0..n {
        let inv_pivot = 1.0 / q[col * n + col];
        q[col * n + col] = inv_pivot;
        for row in col + 1..n {
            let f = q[row * n + col] * inv_pivot;
            for j in col + 1..n {
                q[row * n + j] -= f * q[col * n + j];
            }
            b[row] -= f * b[col];
        }
    }
    for row in (0..n).rev() {
        let tail: f64 = (row + 1..n).map(|j| q[row * n + j] * b[j]).sum();
        b[row] = (b[row] - tail) * q[row * n + row];
    }
}

/// One step of the coupling held quadratic ([`coupling`]) with a body on: (y, v) move from the
/// step start, with `q` the scaled start forcings, to the step end, and so do the bodies.
/// Kept out of [`step_loop`]'s body so that the steps with no body on compile as they did.
#[inline(never)]
fn held_step<V: ModeVector>(
    crowd: &mut Crowd<'_, V>,
    modes: &[ModeCoefficients],
    held: &[Held<f64>],
    inv_mass: &V,
    (nodes, z, system): (&mut [[f64; 4]], &mut [f64], &mut [f64]),
    (y, v): (&mut V, &mut V),
    q: &V,
) {
    let m = held.len();
    crowd.sample_step(modes);
    let state = y.values().iter().zip(v.values()).zip(q.values());
    for ((node, held), ((y, v), q)) in nodes.iter_mut().zip(held).zip(state) {
        *node = held.predict(*y, *v, *q);
    }
    z.fill(0.0);
    system.fill(0.0);
    crowd.assemble(nodes, z, system);
    for (i, im) in inv_mass.values().iter().enumerate() {
        for row in [i, m + i] {
            z[row] *= im;
            for c in &mut system[row * 2 * m..(row + 1) * 2 * m] {
                *c *= im;
            }
        }
    }
    coupling::solve(system, z);
    let state = y.values_mut().iter_mut().zip(v.values_mut());
    for (i, ((node, held), (y, v))) in nodes.iter_mut().zip(held).zip(state).enumerate() {
        *node = held.complete(*node, z[i], z[m + i]);
        (*y, *v) = (node[2], node[3]);
    }
    crowd.finish_held(nodes);
}

/// The exact-propagator scheme (module docs): with `QUADRATIC`, the walking load (and, with SMD
/// bodies on, the coupling) is held quadratic through its values at the step's start, middle
/// and end
/// ([`Integrator::ExactQuadratic`](super::Integrator::ExactQuadratic)); without, linear through
/// one sample per step.
pub(super) fn step_loop<V: ModeVector, const QUADRATIC: bool>(
    model: &LinearSystem,
    steps: usize,
    sink: Option<&mut dyn SeriesSink>,
) -> Result<Outputs, SolverError> {
    let modes = &model.modes;
    let m = modes.len();
    let h = model.dt_s;
    let half = 0.5 * h;
    let props: Vec<Propagator> = modes.iter().map(|md| Propagator::of_mode(md, h)).collect();
    let curvature: Vec<[f64; 2]> = modes
        .iter()
        .map(|md| mode_curvature(md, QUADRATIC, h))
        .collect();
    let of = |f: fn(&Propagator) -> f64| V::from_fn(m, |i| f(&props[i]));
    let mp = ModePropagators::<V> {
        e00: of(|p| p.e[0][0]),
        e01: of(|p| p.e[0][1]),
        e10: of(|p| p.e[1][0]),
        e11: of(|p| p.e[1][1]),
        g0y: of(|p| p.g0[0]),
        g0v: of(|p| p.g0[1]),
        g1y: of(|p| p.g1[0]),
        g1v: of(|p| p.g1[1]),
        cy: V::from_fn(m, |i| curvature[i][0]),
        cv: V::from_fn(m, |i| curvature[i][1]),
    };
    let inv_mass = V::from_fn(m, |i| 1.0 / modes[i].mass_kg);
    let damping = V::from_fn(m, |i| modes[i].damping_n_s_per_m / modes[i].mass_kg);
    let stiffness = V::from_fn(m, |i| modes[i].stiffness_n_per_m / modes[i].mass_kg);
    let mut recorder = PointRecorder::<V>::new(model, steps, sink);
    // With SMD bodies the quadratic hold takes the coupling too (module `coupling`).
    let held: Vec<Held<f64>> = if QUADRATIC && model.groups.iter().any(|g| g.body.is_some()) {
        modes.iter().map(|md| Held::of_mode(md, h)).collect()
    } else {
        Vec::new()
    };
    let mut crowd = Crowd::<V>::new(model).holding(held.clone());
    let (mut nodes, mut z, mut system) =
        (vec![[0.0; 4]; m], vec![0.0; 2 * m], vec![0.0; 4 * m * m]);
    let zeros = V::from_fn(m, |_| 0.0);
    let (mut y, mut v, mut q, mut ydd) =
        (zeros.clone(), zeros.clone(), zeros.clone(), zeros.clone());
    let (mut ys, mut vs, mut delta) = (zeros.clone(), zeros.clone(), zeros.clone());
    // The end loads of the last step before scaling: with no body on and the set unchanged,
    // they are the start loads of the next (the same products summed in the same order).
    let mut end_load = zeros;
    let mut coupling = vec![0.0; m * m];
    for step in 0..=steps {
        let k = 2 * step as u64;
        let t_s = k as f64 * half;
        let changed = crowd.update(k, modes);
        if step == 0 || changed || crowd.coupled() {
            q.values_mut().fill(0.0);
            crowd.start_forcing(&y, &v, &mut q);
        } else {
            q.values_mut().copy_from_slice(end_load.values());
        }
        for ((((q, a), im), (c, kk)), (y, v)) in q
            .values_mut()
            .iter_mut()
            .zip(ydd.values_mut())
            .zip(inv_mass.values())
            .zip(damping.values().iter().zip(stiffness.values()))
            .zip(y.values().iter().zip(v.values()))
        {
            *q *= im;
            *a = *q - c * v - kk * y;
        }
        recorder.record(t_s, &y, &ydd);
        if step == steps {
            break;
        }
        if QUADRATIC && crowd.coupled() {
            let scratch = (&mut nodes[..], &mut z[..], &mut system[..]);
            held_step(
                &mut crowd,
                modes,
                &held,
                &inv_mass,
                scratch,
                (&mut y, &mut v),
                &q,
            );
            if !y.values().iter().chain(v.values()).all(|x| x.is_finite()) {
                return Err(SolverError::BlewUp { t_s: t_s + h });
            }
            continue;
        }
        mp.predict(&y, &v, &q, &mut ys, &mut vs);
        q.values_mut().fill(0.0);
        coupling.fill(0.0);
        if QUADRATIC {
            crowd.sample_step(modes);
            delta.values_mut().fill(0.0);
            crowd.load_curvature(&mut delta);
            for (d, im) in delta.values_mut().iter_mut().zip(inv_mass.values()) {
                *d *= im;
            }
            mp.bend(&delta, &mut ys, &mut vs);
        } else {
            crowd.sample_end(modes);
        }
        crowd.end_forcing(&ys, &vs, (&mp.g1y, &mp.g1v), &mut q, &mut coupling);
        end_load.values_mut().copy_from_slice(q.values());
        for (i, im) in inv_mass.values().iter().enumerate() {
            q.values_mut()[i] *= im;
            for c in &mut coupling[i * m..(i + 1) * m] {
                *c *= im;
            }
        }
        if crowd.coupled() {
            solve_near_identity(&mut coupling, q.values_mut());
        }
        mp.complete(&ys, &vs, &q, &mut y, &mut v);
        crowd.finish(&y, &v);
        if !y.values().iter().chain(v.values()).all(|x| x.is_finite()) {
            return Err(SolverError::BlewUp { t_s: t_s + h });
        }
    }
    Ok(recorder.outputs(crowd.body_max()))
}

//! The SMD coupling held quadratic over a step: `exact_quadratic` with bodies on
//! (docs/models.md "Default step", "The SMD coupling").
//!
//! Each mode's forcing q_i (walking load and interaction force F_int through φ) and each body's
//! forcing r_p = (c_p u̇_s + k_p u_s)/m_p are held quadratic through their values at the step's
//! start, middle and end, and both the middle and the end values are implicit: an exponential
//! collocation at the nodes 0, ½, 1 (fourth order, as the load's hold). A body's state at the
//! two nodes is its free motion plus its gains times (r_m, r_1), so F_int there is linear in the
//! deck drives D = φ · (c_p v + k_p y) at the two nodes, and those are linear in the modal
//! forcings: the step solves (I − Q) z = b for z = (q_m, q_1), 2M unknowns, Q of O(h) from the
//! bodies.
//!
//! The scalar loop (`f64`) and the lanes (`Lanes<W>`) call the same generic functions below,
//! so they perform the same operations in the same order and agree to the bit.

use super::lanevec::Lanes;
use super::{BodyCoefficients, ModeCoefficients};
use std::ops::{Add, Mul, Sub};

/// The arithmetic the collocation needs, for one value (`f64`) or one per lane.
pub(super) trait Num:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self>
{
    /// `x` (in every lane).
    fn splat(x: f64) -> Self;
    /// 1 / self.
    fn recip(self) -> Self;
}

impl Num for f64 {
    #[inline(always)]
    fn splat(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn recip(self) -> Self {
        1.0 / self
    }
}

impl<const W: usize> Num for Lanes<W> {
    #[inline(always)]
    fn splat(x: f64) -> Self {
        Lanes::splat(x)
    }
    #[inline(always)]
    fn recip(self) -> Self {
        Lanes::recip(self)
    }
}

/// The exact state at τ of ẍ + d ẋ + ω² x = q(t), q quadratic through q0, qm, q1 at the step's
/// start, middle and end (step h): (x, ẋ)(τ) = E (x, ẋ)(0) + Σ_j g_j q_j.
#[derive(Clone, Copy, Debug)]
pub(super) struct HeldStep<T> {
    /// E(τ), row-major.
    pub(super) e: [T; 4],
    /// Responses (x, ẋ) to q0, qm, q1.
    pub(super) g: [[T; 2]; 3],
}

impl HeldStep<f64> {
    /// From ω² (1/s²), d (1/s), the step h and the time τ into it (s): the exponential of the
    /// oscillator augmented with q(t) = c0 + c1 s + c2 s², s = t/h, whose last three columns
    /// give the responses to c0, c1, c2; the Lagrange basis through 0, ½, 1 turns them into
    /// the responses to q0, qm, q1.
    fn new(omega_sq: f64, damping_per_s: f64, h: f64, tau: f64) -> Self {
        let x = super::exact::quadratic_exponential(omega_sq, damping_per_s, h, tau);
        let g = |r: usize| {
            let (c0, c1, c2) = (x[(r, 2)], x[(r, 3)], x[(r, 4)]);
            [c0 - 3.0 * c1 + 2.0 * c2, 4.0 * c1 - 4.0 * c2, 2.0 * c2 - c1]
        };
        let (x0, x1) = (g(0), g(1));
        Self {
            e: [x[(0, 0)], x[(0, 1)], x[(1, 0)], x[(1, 1)]],
            g: [[x0[0], x1[0]], [x0[1], x1[1]], [x0[2], x1[2]]],
        }
    }
}

impl<T: Copy> HeldStep<T> {
    /// E, then the gains, in order.
    fn values(&self) -> [T; 10] {
        let ([e0, e1, e2, e3], [[a, b], [c, d], [f, g]]) = (self.e, self.g);
        [e0, e1, e2, e3, a, b, c, d, f, g]
    }

    fn from_values([e0, e1, e2, e3, a, b, c, d, f, g]: [T; 10]) -> Self {
        Self {
            e: [e0, e1, e2, e3],
            g: [[a, b], [c, d], [f, g]],
        }
    }
}

impl<T: Num> HeldStep<T> {
    /// The state at τ as far as it is known at the step start: E (x, ẋ) + g0 q0.
    #[inline(always)]
    fn predict(&self, x: T, xd: T, q0: T) -> [T; 2] {
        let [e00, e01, e10, e11] = self.e;
        [
            e00 * x + e01 * xd + self.g[0][0] * q0,
            e10 * x + e11 * xd + self.g[0][1] * q0,
        ]
    }

    /// `at` (from [`Self::predict`]) plus the responses to qm and q1.
    #[inline(always)]
    fn complete(&self, at: [T; 2], qm: T, q1: T) -> [T; 2] {
        [
            at[0] + self.g[1][0] * qm + self.g[2][0] * q1,
            at[1] + self.g[1][1] * qm + self.g[2][1] * q1,
        ]
    }
}

/// A mode's (or a body's) held steps to the middle and to the end of the step.
#[derive(Clone, Copy, Debug)]
pub(super) struct Held<T> {
    pub(super) mid: HeldStep<T>,
    pub(super) end: HeldStep<T>,
}

impl Held<f64> {
    fn new(omega_sq: f64, damping_per_s: f64, h: f64) -> Self {
        Self {
            mid: HeldStep::new(omega_sq, damping_per_s, h, 0.5 * h),
            end: HeldStep::new(omega_sq, damping_per_s, h, h),
        }
    }

    /// A mode's held steps over `h`.
    pub(super) fn of_mode(md: &ModeCoefficients, h: f64) -> Self {
        Self::new(
            md.stiffness_n_per_m / md.mass_kg,
            md.damping_n_s_per_m / md.mass_kg,
            h,
        )
    }
}

impl<const W: usize> Held<Lanes<W>> {
    /// Lane l's steps from `lanes[l]`.
    pub(super) fn gather(lanes: [&Held<f64>; W]) -> Self {
        let step = |f: fn(&Held<f64>) -> &HeldStep<f64>| {
            let values = lanes.map(|h| f(h).values());
            HeldStep::from_values(std::array::from_fn(|i| Lanes::from_fn(|l| values[l][i])))
        };
        Self {
            mid: step(|h| &h.mid),
            end: step(|h| &h.end),
        }
    }
}

impl<T: Num> Held<T> {
    /// The states at the middle and the end as far as they are known at the start:
    /// [y_m, ẏ_m, y_1, ẏ_1].
    #[inline(always)]
    pub(super) fn predict(&self, x: T, xd: T, q0: T) -> [T; 4] {
        let [m0, m1] = self.mid.predict(x, xd, q0);
        let [e0, e1] = self.end.predict(x, xd, q0);
        [m0, m1, e0, e1]
    }

    /// The states at the middle and the end from their predictors and (qm, q1).
    #[inline(always)]
    pub(super) fn complete(&self, at: [T; 4], qm: T, q1: T) -> [T; 4] {
        let [m0, m1] = self.mid.complete([at[0], at[1]], qm, q1);
        let [e0, e1] = self.end.complete([at[2], at[3]], qm, q1);
        [m0, m1, e0, e1]
    }
}

/// A body's collocation constants: N c_p, N k_p, 1/(N m_p), its held steps and Γ (how F_int
/// at the middle and the end depends on the deck drives there). With them, per mode k, κ
/// ([`kappa`]: how the deck drives depend on the modal forcings).
#[derive(Clone, Copy, Debug)]
pub(super) struct BodyHold<T> {
    pub(super) c: T,
    pub(super) k: T,
    pub(super) inv_m: T,
    pub(super) held: Held<T>,
    /// [Γ_mm, Γ_m1, Γ_1m, Γ_11]: F_int(m) = P_m + Γ_mm D_m + Γ_m1 D_1, F_int(1) likewise, with
    /// P the body's predicted c_p u̇_p + k_p u_p.
    pub(super) gamma: [T; 4],
}

impl BodyHold<f64> {
    /// Zeros: an MF walker among SMD bodies adds exactly nothing through them.
    pub(super) fn zero() -> Self {
        let z = HeldStep {
            e: [0.0; 4],
            g: [[0.0; 2]; 3],
        };
        Self {
            c: 0.0,
            k: 0.0,
            inv_m: 0.0,
            held: Held { mid: z, end: z },
            gamma: [0.0; 4],
        }
    }

    /// The constants of body `b` at step `h`.
    pub(super) fn new(b: &BodyCoefficients, h: f64) -> Self {
        let (c, k, m) = (b.damping_n_s_per_m, b.stiffness_n_per_m, b.mass_kg);
        let held = Held::new(k / m, c / m, h);
        // F_int = c u̇_p + k u_p − m r at a node, u_p there its predictor plus the gains to
        // r_m, r_1, and r = D/m.
        let drive = |g: [f64; 2]| c * g[1] + k * g[0];
        Self {
            c,
            k,
            inv_m: 1.0 / m,
            held,
            gamma: [
                (drive(held.mid.g[1]) - m) / m,
                drive(held.mid.g[2]) / m,
                drive(held.end.g[1]) / m,
                (drive(held.end.g[2]) - m) / m,
            ],
        }
    }
}

impl<const W: usize> BodyHold<Lanes<W>> {
    /// Lane l's constants from `lanes[l]`.
    pub(super) fn gather(lanes: [&BodyHold<f64>; W]) -> Self {
        let lane = |f: &dyn Fn(&BodyHold<f64>) -> f64| Lanes::from_fn(|l| f(lanes[l]));
        Self {
            c: lane(&|b| b.c),
            k: lane(&|b| b.k),
            inv_m: lane(&|b| b.inv_m),
            held: Held::gather(lanes.map(|b| &b.held)),
            gamma: std::array::from_fn(|i| lane(&|b| b.gamma[i])),
        }
    }
}

/// Per mode k of `modes` (their held steps), [κ_mm, κ_m1, κ_1m, κ_11] of body `b` (zeros
/// without one): the deck drive D at node ρ grows by φ_k(ρ) κ_ρc per unit of q_c,k.
pub(super) fn kappa(
    b: Option<&BodyCoefficients>,
    modes: &[Held<f64>],
) -> impl Iterator<Item = [f64; 4]> {
    let (c, k) = b.map_or((0.0, 0.0), |b| (b.damping_n_s_per_m, b.stiffness_n_per_m));
    let drive = move |g: [f64; 2]| c * g[1] + k * g[0];
    modes.iter().map(move |md| {
        [
            drive(md.mid.g[1]),
            drive(md.mid.g[2]),
            drive(md.end.g[1]),
            drive(md.end.g[2]),
        ]
    })
}

/// Σ_k a_k b_k in mode order, from the first product (as `vector::dot` sums).
#[inline(always)]
fn dot<T: Num>(a: &[T], b: impl Iterator<Item = T>) -> T {
    let mut it = a.iter().zip(b).map(|(a, b)| *a * b);
    let first = it.next().unwrap_or(T::splat(0.0));
    it.fold(first, |s, x| s + x)
}

/// One walker's share of the collocation system, added to `b` ([q_m; q_1], 2M) and `q`
/// (row-major 2M × 2M): its load `force` at the middle and end, φ there (`phi_m`, `phi_1`),
/// and, through its body, the interaction forces from the modes' predictors `modes`
/// ([y_m, ẏ_m, y_1, ẏ_1] per mode) and the body's own `body` ([u_m, u̇_m, u_1, u̇_1]). An MF
/// walker (zero body) adds its load alone.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(super) fn assemble<T: Num>(
    bh: &BodyHold<T>,
    kappa: &[[T; 4]],
    body: [T; 4],
    force: [T; 2],
    phi_m: &[T],
    phi_1: &[T],
    modes: &[[T; 4]],
    b: &mut [T],
    q: &mut [T],
) {
    let m = phi_m.len();
    let (c, k) = (bh.c, bh.k);
    let [gmm, gm1, g1m, g11] = bh.gamma;
    let d_m = dot(phi_m, modes.iter().map(|x| c * x[1] + k * x[0]));
    let d_1 = dot(phi_1, modes.iter().map(|x| c * x[3] + k * x[2]));
    let f_m = force[0] + (c * body[1] + k * body[0]) + gmm * d_m + gm1 * d_1;
    let f_1 = force[1] + (c * body[3] + k * body[2]) + g1m * d_m + g11 * d_1;
    for i in 0..m {
        b[i] = b[i] + phi_m[i] * f_m;
        b[m + i] = b[m + i] + phi_1[i] * f_1;
    }
    let n = 2 * m;
    for (kk, kappa) in kappa.iter().enumerate() {
        let [kmm, km1, k1m, k11] = *kappa;
        // The deck drives' growth with q_m,k and q_1,k, then F_int's at both nodes.
        let (sm_m, sm_1) = (phi_m[kk] * kmm, phi_m[kk] * km1);
        let (s1_m, s1_1) = (phi_1[kk] * k1m, phi_1[kk] * k11);
        let fm = [gmm * sm_m + gm1 * s1_m, gmm * sm_1 + gm1 * s1_1];
        let f1 = [g1m * sm_m + g11 * s1_m, g1m * sm_1 + g11 * s1_1];
        for i in 0..m {
            let (row_m, row_1) = (i * n, (m + i) * n);
            q[row_m + kk] = q[row_m + kk] + phi_m[i] * fm[0];
            q[row_m + m + kk] = q[row_m + m + kk] + phi_m[i] * fm[1];
            q[row_1 + kk] = q[row_1 + kk] + phi_1[i] * f1[0];
            q[row_1 + m + kk] = q[row_1 + m + kk] + phi_1[i] * f1[1];
        }
    }
}

/// A body's state at the step end from the modes' states at the middle and the end
/// (`modes`, [y_m, ẏ_m, y_1, ẏ_1] per mode) and its own predictor at the end: (u_1, u̇_1).
#[inline(always)]
pub(super) fn finish_body<T: Num>(
    bh: &BodyHold<T>,
    predicted: [T; 2],
    phi_m: &[T],
    phi_1: &[T],
    modes: &[[T; 4]],
) -> [T; 2] {
    let (c, k) = (bh.c, bh.k);
    let r_m = dot(phi_m, modes.iter().map(|x| c * x[1] + k * x[0])) * bh.inv_m;
    let r_1 = dot(phi_1, modes.iter().map(|x| c * x[3] + k * x[2])) * bh.inv_m;
    bh.held.end.complete(predicted, r_m, r_1)
}

/// Solve (I − Q) x = b in place (`q` row-major n × n, overwritten): Gaussian elimination
/// without pivoting, sound since Q is O(h) small; the pivots are inverted from Q alone.
#[inline(always)]
pub(super) fn solve<T: Num>(q: &mut [T], b: &mut [T]) {
    let n = b.len();
    let one = T::splat(1.0);
    for (at, v) in q.iter_mut().enumerate() {
        *v = if at % (n + 1) == 0 {
            one - *v
        } else {
            T::splat(0.0) - *v
        };
    }
    for col in 0..n {
        let inv_pivot = q[col * n + col].recip();
        q[col * n + col] = inv_pivot;
        for row in col + 1..n {
            let f = q[row * n + col] * inv_pivot;
            for j in col + 1..n {
                q[row * n + j] = q[row * n + j] - f * q[col * n + j];
            }
            b[row] = b[row] - f * b[col];
        }
    }
    for row in (0..n).rev() {
        let mut x = b[row];
        for j in row + 1..n {
            x = x - q[row * n + j] * b[j];
        }
        b[row] = x * q[row * n + row];
    }
}

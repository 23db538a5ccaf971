//! The state algebra of the gait integrator: the state vector (modal coordinates, then one
//! block per pedestrian), the RK4 and Adams–Bashforth 4 combinations, and which of a
//! pedestrian's entries a model integrates.

/// State entries per pedestrian: x, z, ẋ, ż, W.
pub(super) const PED_DOFS: usize = 5;

/// One pedestrian's state: x, z, ẋ, ż (m, m/s) and W (J).
pub(super) type PedState = [f64; PED_DOFS];

/// The full state: modal coordinates then velocities, and one block per pedestrian.
#[derive(Clone)]
pub(super) struct State {
    pub(super) modes: Vec<f64>,
    pub(super) peds: Vec<PedState>,
}

impl State {
    pub(super) fn zeros(n_modes: usize, n_peds: usize) -> Self {
        Self {
            modes: vec![0.0; 2 * n_modes],
            peds: vec![[0.0; PED_DOFS]; n_peds],
        }
    }

    /// self = y + h k.
    pub(super) fn set_axpy(&mut self, y: &State, h: f64, k: &State) {
        for ((o, yi), ki) in self.modes.iter_mut().zip(&y.modes).zip(&k.modes) {
            *o = yi + h * ki;
        }
        for ((o, yi), ki) in self.peds.iter_mut().zip(&y.peds).zip(&k.peds) {
            *o = axpy(yi, h, ki);
        }
    }

    /// The modal coordinates of y + Σ b_j f_j, the Adams–Bashforth 4 step with weights `b`
    /// (see [`ab4_weights`]) and the rates `f` at samples n, n − 1, n − 2, n − 3 (the
    /// pedestrians take their model's [`Integrated::ab4`]).
    pub(super) fn set_ab4_modes(&mut self, y: &State, b: &[f64; 4], f: [&State; 4]) {
        let [f0, f1, f2, f3] = f;
        for (i, o) in self.modes.iter_mut().enumerate() {
            *o = ab4_combine(
                y.modes[i],
                b,
                [f0.modes[i], f1.modes[i], f2.modes[i], f3.modes[i]],
            );
        }
    }

    /// self = y + h/6 (k1 + 2 (k2 + k3) + k4).
    pub(super) fn set_rk4(&mut self, y: &State, sixth: f64, k: [&State; 4]) {
        let [k1, k2, k3, k4] = k;
        for (i, o) in self.modes.iter_mut().enumerate() {
            *o = rk4_combine(
                y.modes[i],
                sixth,
                [k1.modes[i], k2.modes[i], k3.modes[i], k4.modes[i]],
            );
        }
        for (p, o) in self.peds.iter_mut().enumerate() {
            *o = std::array::from_fn(|j| {
                rk4_combine(
                    y.peds[p][j],
                    sixth,
                    [k1.peds[p][j], k2.peds[p][j], k3.peds[p][j], k4.peds[p][j]],
                )
            });
        }
    }
}

/// What a walker's stages integrate. BM1 holds ẋ exactly (its rate is 0), and the work W of
/// the BM1 constraint or BM2 control is only read by the recorded series, so it is integrated
/// only when they are asked (W stays 0 otherwise). The state entries a model holds are copied,
/// not updated with a zero rate: the same values without the arithmetic.
#[derive(Clone, Copy)]
pub(super) struct Integrated {
    /// BM2 (ẋ is a DOF).
    pub(super) two: bool,
    /// W is integrated.
    pub(super) work: bool,
}

impl Integrated {
    /// y + h k.
    #[inline(always)]
    pub(super) fn axpy(self, y: &PedState, h: f64, k: &PedState) -> PedState {
        self.held(y, axpy(y, h, k))
    }

    /// y + h/6 (k1 + 2 (k2 + k3) + k4).
    #[inline(always)]
    pub(super) fn combine(
        self,
        y: &PedState,
        sixth: f64,
        [k1, k2, k3, k4]: [&PedState; 4],
    ) -> PedState {
        self.held(
            y,
            std::array::from_fn(|j| rk4_combine(y[j], sixth, [k1[j], k2[j], k3[j], k4[j]])),
        )
    }

    /// y + Σ b_j f_j (Adams–Bashforth 4, rates at samples n … n − 3).
    #[inline(always)]
    pub(super) fn ab4(
        self,
        y: &PedState,
        b: &[f64; 4],
        [f0, f1, f2, f3]: [&PedState; 4],
    ) -> PedState {
        self.held(
            y,
            std::array::from_fn(|j| ab4_combine(y[j], b, [f0[j], f1[j], f2[j], f3[j]])),
        )
    }

    /// `next` with the entries the model holds taken from `y`.
    #[inline(always)]
    pub(super) fn held(self, y: &PedState, mut next: PedState) -> PedState {
        if !self.two {
            next[2] = y[2];
        }
        if !self.work {
            next[4] = y[4];
        }
        next
    }
}

/// y + h k, per pedestrian.
#[inline(always)]
pub(super) fn axpy(y: &PedState, h: f64, k: &PedState) -> PedState {
    std::array::from_fn(|j| y[j] + h * k[j])
}

/// Adams–Bashforth 4 weights h/24 · (55, −59, 37, −9) for the rates at n, n − 1, n − 2, n − 3.
pub(super) fn ab4_weights(h: f64) -> [f64; 4] {
    let u = h / 24.0;
    [55.0 * u, -59.0 * u, 37.0 * u, -9.0 * u]
}

/// y + Σ b_j f_j for one entry, the older rates summed first: the newest rate f0 is then one
/// multiply-add from the result.
#[inline(always)]
pub(super) fn ab4_combine(y: f64, b: &[f64; 4], [f0, f1, f2, f3]: [f64; 4]) -> f64 {
    (y + (b[3] * f3 + b[2] * f2 + b[1] * f1)) + b[0] * f0
}

/// y + h/6 (k1 + 2 (k2 + k3) + k4) for one entry.
#[inline(always)]
pub(super) fn rk4_combine(y: f64, sixth: f64, [a, b, c, d]: [f64; 4]) -> f64 {
    y + sixth * (a + 2.0 * (b + c) + d)
}

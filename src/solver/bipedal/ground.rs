//! What the feet stand on: rigid ground, a prescribed platform (Eqs. 34–38) or a modal
//! structure (Eqs. 39–43). The run loop is generic over [`Ground`], so each kind compiles to
//! its own derivative: rigid ground and a platform carry no modal bookkeeping and no match.

use std::f64::consts::PI;

use crate::structure::{Direction, ShapeTable, SineMotion, Structure};

/// A surface kind as the integrator sees it.
pub(super) trait Ground {
    /// Data cached for a foot in contact (mode-shape values under it on a structure).
    type Spot;
    /// Surface state shared by all feet at one instant (the platform's phase).
    type Frame: Copy;
    /// The surface never moves (heights and velocities are all 0).
    const STILL: bool = false;

    /// Number of modes (state entries 2·n: coordinates, then velocities).
    fn n_modes(&self) -> usize {
        0
    }

    /// Cached data of a foot at `s_m` along the path of a walker going `direction`, m (a
    /// structure maps it to x once here; the other grounds do not depend on x).
    fn spot(&self, s_m: f64, direction: Direction) -> Self::Spot;

    /// Shared surface state at time t, s.
    fn frame(&self, t_s: f64) -> Self::Frame;

    /// Frames at t + h/2 and t + h of an RK4 step from `base`, the frame at t.
    fn stage_frames(&self, base: Self::Frame, t_s: f64, h_s: f64) -> (Self::Frame, Self::Frame) {
        let _ = base;
        (self.frame(t_s + 0.5 * h_s), self.frame(t_s + h_s))
    }

    /// Height and vertical velocity under a foot, (m, m/s); `modes` is the modal state.
    fn motion(&self, frame: Self::Frame, spot: &Self::Spot, modes: &[f64]) -> (f64, f64);

    /// Height at an arbitrary point `s_m` along the walker's path (next foot point), m.
    fn height_at(&self, frame: Self::Frame, s_m: f64, direction: Direction, modes: &[f64]) -> f64;

    /// Phase of the surface motion under a foot at time t, degrees in [0, 360); `None` on
    /// rigid ground.
    fn phase_deg(
        &self,
        t_s: f64,
        frame: Self::Frame,
        spot: &Self::Spot,
        modes: &[f64],
    ) -> Option<f64>;

    /// Free modal dynamics into `d_modes` (no-op without modes).
    #[inline]
    fn modal_derivative(&self, modes: &[f64], d_modes: &mut [f64]) {
        let _ = (modes, d_modes);
    }

    /// Load the modes with the reaction of a foot's vertical GRF `fz_n` (Eq. 43).
    #[inline]
    fn load(&self, spot: &Self::Spot, fz_n: f64, d_modes: &mut [f64]) {
        let _ = (spot, fz_n, d_modes);
    }

    /// Walkway length of a structure, m (`None`: walk until the duration).
    fn length_m(&self) -> Option<f64> {
        None
    }
}

/// Rigid, motionless ground.
pub(super) struct Rigid;

impl Ground for Rigid {
    type Spot = ();
    type Frame = ();
    const STILL: bool = true;

    #[inline]
    fn spot(&self, _: f64, _: Direction) {}

    #[inline]
    fn frame(&self, _: f64) {}

    #[inline]
    fn motion(&self, _: (), _: &(), _: &[f64]) -> (f64, f64) {
        (0.0, 0.0)
    }

    #[inline]
    fn height_at(&self, _: (), _: f64, _: Direction, _: &[f64]) -> f64 {
        0.0
    }

    fn phase_deg(&self, _: f64, _: (), _: &(), _: &[f64]) -> Option<f64> {
        None
    }
}

/// A platform in prescribed motion y(t) = d_max sin(ω t + φ) (Eqs. 34–35). Its frame is
/// (sin, cos) of the argument; over a whole time step it follows by rotation from the frame at
/// the step start instead of two libm calls per RK4 stage.
pub(super) struct Platform {
    motion: SineMotion,
    omega: f64,
    phase_rad: f64,
    amplitude_m: f64,
    velocity_amplitude_mps: f64,
    dt_s: f64,
    /// (sin, cos) of ω dt/2 and ω dt.
    half_step: (f64, f64),
    full_step: (f64, f64),
}

impl Platform {
    /// The platform for a run at time step `dt_s`.
    pub(super) fn new(motion: SineMotion, dt_s: f64) -> Self {
        let omega = 2.0 * PI * motion.frequency_hz;
        let amplitude_m = motion.amplitude_m();
        Self {
            motion,
            omega,
            phase_rad: motion.phase_deg.to_radians(),
            amplitude_m,
            velocity_amplitude_mps: amplitude_m * omega,
            dt_s,
            half_step: (omega * 0.5 * dt_s).sin_cos(),
            full_step: (omega * dt_s).sin_cos(),
        }
    }
}

/// (sin, cos) of a + b from those of a and b.
#[inline]
fn rotate((s, c): (f64, f64), (sd, cd): (f64, f64)) -> (f64, f64) {
    (s * cd + c * sd, c * cd - s * sd)
}

impl Ground for Platform {
    type Spot = ();
    type Frame = (f64, f64);

    #[inline]
    fn spot(&self, _: f64, _: Direction) {}

    #[inline]
    fn frame(&self, t_s: f64) -> (f64, f64) {
        (self.omega * t_s + self.phase_rad).sin_cos()
    }

    #[inline]
    fn stage_frames(&self, base: (f64, f64), t_s: f64, h_s: f64) -> ((f64, f64), (f64, f64)) {
        if h_s == self.dt_s {
            (rotate(base, self.half_step), rotate(base, self.full_step))
        } else {
            (self.frame(t_s + 0.5 * h_s), self.frame(t_s + h_s))
        }
    }

    #[inline]
    fn motion(&self, (s, c): (f64, f64), _: &(), _: &[f64]) -> (f64, f64) {
        (self.amplitude_m * s, self.velocity_amplitude_mps * c)
    }

    #[inline]
    fn height_at(&self, (s, _): (f64, f64), _: f64, _: Direction, _: &[f64]) -> f64 {
        self.amplitude_m * s
    }

    fn phase_deg(&self, t_s: f64, _: (f64, f64), _: &(), _: &[f64]) -> Option<f64> {
        Some(self.motion.phase_at_deg(t_s))
    }
}

/// Vertical mode in the integrator's terms.
struct ModeDyn {
    mass_kg: f64,
    stiffness_n_per_m: f64,
    damping_n_s_per_m: f64,
    omega: f64,
}

/// A modal structure coupled to the pedestrians (Eqs. 39–43); a foot caches φ_i at its point.
pub(super) struct Modal {
    modes: Vec<ModeDyn>,
    tables: Vec<ShapeTable>,
    length_m: f64,
}

impl Modal {
    /// The integrator's view of `s` (mode shapes tabulated along the walkway).
    pub(super) fn new(s: &Structure) -> Self {
        Self {
            modes: s
                .modes
                .iter()
                .map(|m| ModeDyn {
                    mass_kg: m.mass_kg,
                    stiffness_n_per_m: m.stiffness_n_per_m(),
                    damping_n_s_per_m: m.damping_n_s_per_m(),
                    omega: m.omega(),
                })
                .collect(),
            tables: s.shape_tables(),
            length_m: s.length_m,
        }
    }
}

impl Ground for Modal {
    type Spot = Box<[f64]>;
    type Frame = ();

    fn n_modes(&self) -> usize {
        self.modes.len()
    }

    fn spot(&self, s_m: f64, direction: Direction) -> Box<[f64]> {
        let x_m = direction.to_structure_m(s_m, self.length_m);
        self.tables.iter().map(|t| t.value(x_m)).collect()
    }

    #[inline]
    fn frame(&self, _: f64) {}

    #[inline]
    fn motion(&self, _: (), phi: &Box<[f64]>, modes: &[f64]) -> (f64, f64) {
        let n = self.modes.len();
        phi.iter().enumerate().fold((0.0, 0.0), |(d, v), (i, p)| {
            (d + p * modes[i], v + p * modes[n + i])
        })
    }

    fn height_at(&self, _: (), s_m: f64, direction: Direction, modes: &[f64]) -> f64 {
        let x_m = direction.to_structure_m(s_m, self.length_m);
        self.tables
            .iter()
            .enumerate()
            .map(|(i, tab)| tab.value(x_m) * modes[i])
            .sum()
    }

    /// From y = A sin ψ, ẏ = A ω1 cos ψ with ω1 of the first mode.
    fn phase_deg(&self, _: f64, _: (), phi: &Box<[f64]>, modes: &[f64]) -> Option<f64> {
        let (d, v) = self.motion((), phi, modes);
        self.modes
            .first()
            .map(|m| (m.omega * d).atan2(v).to_degrees().rem_euclid(360.0))
    }

    #[inline]
    fn modal_derivative(&self, modes: &[f64], d_modes: &mut [f64]) {
        let nm = self.modes.len();
        for (i, m) in self.modes.iter().enumerate() {
            d_modes[i] = modes[nm + i];
            d_modes[nm + i] =
                -(m.damping_n_s_per_m * modes[nm + i] + m.stiffness_n_per_m * modes[i]) / m.mass_kg;
        }
    }

    #[inline]
    fn load(&self, phi: &Box<[f64]>, fz_n: f64, d_modes: &mut [f64]) {
        let nm = self.modes.len();
        for (i, mode) in self.modes.iter().enumerate() {
            d_modes[nm + i] -= fz_n * phi[i] / mode.mass_kg;
        }
    }

    fn length_m(&self) -> Option<f64> {
        Some(self.length_m)
    }
}

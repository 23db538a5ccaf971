//! Structures a pedestrian walks on: modal structures (Eqs. 13–14), rigid ground and
//! prescribed sinusoidal surface motion (Eqs. 34–35).

mod direction;
pub mod expr;
mod shape;

pub use direction::Direction;
pub use shape::{GridPoint, ModeShape, ShapeExpr, ShapeTable, TableLanes};

use std::f64::consts::PI;

/// Grid spacing used to tabulate mode shapes for the solver, m.
pub const SHAPE_DX_M: f64 = 0.001;

/// One vertical mode, scaled so that `mass_kg` is the modal mass of `shape` as given.
#[derive(Clone, Debug)]
pub struct Mode {
    /// Modal mass m_i for the shape as scaled by the user, kg.
    pub mass_kg: f64,
    /// Natural frequency f_i, Hz.
    pub frequency_hz: f64,
    /// Damping ratio ζ_i (fraction of critical).
    pub damping_ratio: f64,
    /// φ_i(x) along the walking path.
    pub shape: ModeShape,
}

impl Mode {
    /// ω_i = 2π f_i, rad/s.
    pub fn omega(&self) -> f64 {
        2.0 * PI * self.frequency_hz
    }

    /// k_i = m_i ω_i², N/m (Eq. 14).
    pub fn stiffness_n_per_m(&self) -> f64 {
        self.mass_kg * self.omega().powi(2)
    }

    /// c_i = 2 ζ_i m_i ω_i, N·s/m (Eq. 14).
    pub fn damping_n_s_per_m(&self) -> f64 {
        2.0 * self.damping_ratio * self.mass_kg * self.omega()
    }
}

/// A named point where the structure's response is reported.
#[derive(Clone, Debug, PartialEq)]
pub struct ResponsePoint {
    /// Name used in output columns, e.g. `midspan` → `a_max_midspan`.
    pub name: String,
    /// Position along the walking path, m.
    pub x_m: f64,
}

/// A modal structure: a walking path of given length carrying any number of vertical modes.
#[derive(Clone, Debug)]
pub struct Structure {
    /// Walking path on the structure, m; pedestrians enter at 0 and leave at this length.
    pub length_m: f64,
    /// Vertical modes.
    pub modes: Vec<Mode>,
    /// Response points.
    pub points: Vec<ResponsePoint>,
}

impl Structure {
    /// Every mode shape sampled at [`SHAPE_DX_M`], in mode order.
    pub fn shape_tables(&self) -> Vec<ShapeTable> {
        self.modes
            .iter()
            .map(|m| m.shape.tabulate(self.length_m, SHAPE_DX_M))
            .collect()
    }
}

/// Prescribed vertical motion of a whole surface (vibrating platform, Eqs. 34–35):
/// y(t) = d_max sin(2π f t + φ), with t = 0 the first touch-down and d_max = a_max / (2π f)².
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SineMotion {
    /// Acceleration amplitude a_max, m/s².
    pub acceleration_mps2: f64,
    /// Frequency f, Hz.
    pub frequency_hz: f64,
    /// Phase φ at t = 0, degrees (0° = at zero moving up, 90° = top; Table 35).
    pub phase_deg: f64,
}

impl SineMotion {
    fn omega(&self) -> f64 {
        2.0 * PI * self.frequency_hz
    }

    fn arg(&self, t_s: f64) -> f64 {
        self.omega() * t_s + self.phase_deg.to_radians()
    }

    /// Displacement amplitude d_max, m.
    pub fn amplitude_m(&self) -> f64 {
        self.acceleration_mps2 / self.omega().powi(2)
    }

    /// y(t), m, upward positive.
    pub fn displacement(&self, t_s: f64) -> f64 {
        self.amplitude_m() * self.arg(t_s).sin()
    }

    /// ẏ(t), m/s.
    pub fn velocity(&self, t_s: f64) -> f64 {
        self.amplitude_m() * self.omega() * self.arg(t_s).cos()
    }

    /// ÿ(t), m/s².
    pub fn acceleration(&self, t_s: f64) -> f64 {
        -self.acceleration_mps2 * self.arg(t_s).sin()
    }

    /// Phase of the motion at time t, degrees in [0, 360).
    pub fn phase_at_deg(&self, t_s: f64) -> f64 {
        self.arg(t_s).to_degrees().rem_euclid(360.0)
    }
}

/// What a pedestrian walks on.
#[derive(Clone, Debug)]
pub enum Surface {
    /// Rigid, motionless ground.
    Rigid,
    /// Prescribed motion, no feedback from the pedestrian.
    Prescribed(SineMotion),
    /// A modal structure, coupled to the pedestrians.
    Modal(Structure),
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Table 21: the displacement amplitudes equal a / (2π f)².
    #[test]
    fn sine_motion_amplitude() {
        let m = SineMotion {
            acceleration_mps2: 1.5,
            frequency_hz: 1.6,
            phase_deg: 270.0,
        };
        assert!((m.amplitude_m() - 1.5 / (2.0 * PI * 1.6_f64).powi(2)).abs() < 1e-15);
        assert!((m.displacement(0.0) + m.amplitude_m()).abs() < 1e-15);
        assert!((m.acceleration(0.0) - 1.5).abs() < 1e-12);
    }

    #[test]
    fn modal_stiffness_and_damping() {
        let m = Mode {
            mass_kg: 2547.0,
            frequency_hz: 1.59,
            damping_ratio: 0.0084,
            shape: ModeShape::Sine {
                length_m: 63.0,
                half_waves: 1,
            },
        };
        let w = 2.0 * PI * 1.59;
        assert!((m.stiffness_n_per_m() - 2547.0 * w * w).abs() < 1e-6);
        assert!((m.damping_n_s_per_m() - 2.0 * 0.0084 * 2547.0 * w).abs() < 1e-9);
    }
}

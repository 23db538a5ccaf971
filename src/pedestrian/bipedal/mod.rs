//! Damped bipedal inverted pendulum (DBIP) pedestrians: BM1 (1 DOF, constant forward speed,
//! Eq. 32/43) and BM2 (2 DOF with energy control, Eqs. 22, 29–31, 39, 42), Section 2.4.2.
//!
//! Each leg is a massless spring k_leg in parallel with a time-varying damper, written as a force
//! vector from its foot point to the centre of mass (docs/models.md "Bipedal models"). This is
//! equivalent to the matrix form of Eqs. 22–28 and 39–43 with the printed sign typos resolved,
//! and it needs no special cases for moving or coupled surfaces: the foot's vertical position
//! and velocity simply enter the leg vector (Eqs. 36–41).

pub mod laws;

use super::G;

/// Model version (Section 2.4.2.1).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dof {
    /// BM1: vertical DOF only, forward speed ẋ held constant by a constraint (Eq. 32).
    One,
    /// BM2: vertical and forward DOFs, energy loss compensated by a control force (Eqs. 29–31).
    Two,
}

/// Reference energy E0 of BM2's control (Eq. 29).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Energy {
    /// E0 = E of the initial state by Eq. 30 (default: the printed E0 of Table A.4 does not
    /// reproduce the tabulated gait, this does; docs/models.md).
    Initial,
    /// E0 given, J.
    Joules(f64),
}

/// How the next foot point is chosen (Fig. 18).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FootPlacement {
    /// Next foot at x_l + d_s (Eq. 33, Fig. 18b); touch-down when the CoM is at L_p from it.
    FixedStepLength,
    /// Touch-down when the leg at θ0 reaches the surface, foot at x + L_p cos θ0 (Fig. 18c).
    FixedAttackAngle,
}

/// Parameters and initial conditions of one bipedal pedestrian (Tables 40–42, A.4).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BipedalParams {
    /// Body mass m_h, kg.
    pub mass_kg: f64,
    /// BM1 or BM2.
    pub dof: Dof,
    /// Leg rest length L_p, m.
    pub rest_length_m: f64,
    /// Leg stiffness k_leg, N/m.
    pub leg_stiffness_n_per_m: f64,
    /// Leg damping ratio ξ (fraction), c_leg = 2 ξ √(k_leg m_h) (Eq. 21).
    pub damping_ratio: f64,
    /// Attack angle θ0 at the first touch-down, degrees from the horizontal (Eq. 18); with
    /// [`FootPlacement::FixedAttackAngle`] also the angle of every later touch-down.
    pub attack_angle_deg: f64,
    /// ż(0) at the first touch-down, m/s (upward positive).
    pub vertical_velocity_mps: f64,
    /// ẋ: the constant forward speed of BM1, or ẋ(0) of BM2, m/s.
    pub forward_velocity_mps: f64,
    /// Step length d_s, m: the trailing foot's distance behind the leading one at t = 0, and the
    /// fixed foot spacing with [`FootPlacement::FixedStepLength`] (Eq. 33).
    pub step_length_m: f64,
    /// BM2 reference energy (ignored by BM1).
    pub energy: Energy,
    /// Next-foot-point rule.
    pub foot_placement: FootPlacement,
}

impl BipedalParams {
    /// c_leg = 2 ξ √(k_leg m_h), N·s/m (Eq. 21).
    pub fn leg_damping_n_s_per_m(&self) -> f64 {
        2.0 * self.damping_ratio * (self.leg_stiffness_n_per_m * self.mass_kg).sqrt()
    }

    /// Weight m_h g, N: the scale of the DLFs.
    pub fn weight_n(&self) -> f64 {
        self.mass_kg * G
    }

    /// Check that the parameters describe a walker that can start: positive mass, stiffness,
    /// rest length, forward speed and step length, an attack angle in (0°, 90°), and a first
    /// touch-down geometry with the trailing leg not longer than L_p.
    pub fn validate(&self) -> Result<(), String> {
        let positive = [
            ("mass (kg)", self.mass_kg),
            ("rest_length (m)", self.rest_length_m),
            ("leg_stiffness (N/m)", self.leg_stiffness_n_per_m),
            ("forward speed (m/s)", self.forward_velocity_mps),
            ("step_length (m)", self.step_length_m),
        ];
        for (name, value) in positive {
            if !(value.is_finite() && value > 0.0) {
                return Err(format!(
                    "bipedal {name} must be positive and finite, got {value}"
                ));
            }
        }
        for (name, value) in [
            ("damping_ratio", self.damping_ratio),
            ("vertical_velocity (m/s)", self.vertical_velocity_mps),
        ] {
            if !value.is_finite() {
                return Err(format!("bipedal {name} must be finite, got {value}"));
            }
        }
        if !(self.attack_angle_deg > 0.0 && self.attack_angle_deg < 90.0) {
            return Err(format!(
                "bipedal attack_angle must lie in (0, 90) degrees from the horizontal, got {}",
                self.attack_angle_deg
            ));
        }
        if let Energy::Joules(e) = self.energy
            && !(e.is_finite() && e > 0.0)
        {
            return Err(format!(
                "bipedal energy must be positive and finite, got {e} J"
            ));
        }
        let (s, c) = self.attack_angle_deg.to_radians().sin_cos();
        let behind = self.step_length_m - self.rest_length_m * c;
        let trailing = (behind * behind + (self.rest_length_m * s).powi(2)).sqrt();
        if trailing > self.rest_length_m {
            return Err(format!(
                "bipedal start is not a double support: with step length {} m and attack angle {}° \
                 the trailing leg would be {trailing:.4} m, longer than the rest length {} m",
                self.step_length_m, self.attack_angle_deg, self.rest_length_m
            ));
        }
        Ok(())
    }
}

/// Force of one leg on the centre of mass (Eqs. 26–28, signs of docs/models.md "Leg forces").
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LegForce {
    /// Leg length L = |CoM − foot|, m (Eqs. 25, 36, 40).
    pub length_m: f64,
    /// Axial force P = −(k_leg (L − L_p) + c L̇), N, compression positive; negative = tension.
    pub axial_n: f64,
    /// Horizontal component on the CoM, N (forward positive).
    pub fx_n: f64,
    /// Vertical component on the CoM = vertical GRF of the leg P sin θ, N (Eq. 26 with the
    /// sign of docs/models.md); the surface is loaded by its reaction −fz.
    pub fz_n: f64,
}

/// Spring and damper of one leg: its stiffness and its share c of the leg damping (Eq. 19).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LegSpring {
    /// Rest length L_p, m.
    pub rest_length_m: f64,
    /// k_leg, N/m.
    pub stiffness_n_per_m: f64,
    /// c = α c_leg (leading) or (1 − α) c_leg (trailing), N·s/m.
    pub damping_n_s_per_m: f64,
}

/// Leg vector from a foot point to the CoM (Eqs. 25, 36, 40). It is formed once per leg and
/// derivative evaluation: its length sets both the damping transition (Eq. 20) and the force.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LegVector {
    /// Horizontal component x − x_f, m.
    pub rx_m: f64,
    /// Vertical component z − y_f, m.
    pub rz_m: f64,
    /// Leg length L = |CoM − foot|, m.
    pub length_m: f64,
}

impl LegVector {
    /// The leg from `foot` (x_f, y_f) to `com` (x, z).
    #[inline]
    pub fn new(com: [f64; 2], foot: [f64; 2]) -> Self {
        let rx = com[0] - foot[0];
        let rz = com[1] - foot[1];
        Self {
            rx_m: rx,
            rz_m: rz,
            length_m: (rx * rx + rz * rz).sqrt(),
        }
    }

    /// Force of this leg for a CoM moving at (ẋ, ż) on a foot whose surface moves vertically
    /// at ẏ_f: L̇ is the time derivative of the length (Eqs. 28, 37, 41).
    #[inline]
    pub fn force(&self, com_velocity: [f64; 2], foot_vz: f64, spring: LegSpring) -> LegForce {
        self.force_with(com_velocity, spring, |c_uz| c_uz * foot_vz)
    }

    /// [`Self::force`] on a foot that does not move (ẏ_f = 0, rigid ground): the same value
    /// without the foot-motion term.
    #[inline]
    pub fn force_still(&self, com_velocity: [f64; 2], spring: LegSpring) -> LegForce {
        self.force_with(com_velocity, spring, |_| 0.0)
    }

    /// The force with the foot-motion part c u_z ẏ_f of the axial force given by `foot_term`
    /// of c u_z.
    #[inline(always)]
    fn force_with(
        &self,
        com_velocity: [f64; 2],
        spring: LegSpring,
        foot_term: impl FnOnce(f64) -> f64,
    ) -> LegForce {
        let length = self.length_m;
        let inv = 1.0 / length;
        let (ux, uz) = (self.rx_m * inv, self.rz_m * inv);
        let c = spring.damping_n_s_per_m;
        // P = P0 − c u·v with P0 (spring and foot motion) independent of the CoM velocity v,
        // and f = P u. Written so that v enters last, in one multiply-add per component: the
        // velocity → force → velocity path is the critical path of the RK4 stages.
        let p0 = foot_term(c * uz) - spring.stiffness_n_per_m * (length - spring.rest_length_m);
        let (cxx, cxz, czz) = (c * ux * ux, c * ux * uz, c * uz * uz);
        let [vx, vz] = com_velocity;
        LegForce {
            length_m: length,
            axial_n: p0 - c * (ux * vx + uz * vz),
            fx_n: p0 * ux - cxz * vz - cxx * vx,
            fz_n: p0 * uz - cxz * vx - czz * vz,
        }
    }
}

/// Leg force for a CoM at (x, z) moving at (ẋ, ż) on a foot at (x_f, y_f) whose surface moves
/// vertically at ẏ_f: L̇ is the time derivative of |CoM − foot| (Eqs. 28, 37, 41).
#[inline]
pub fn leg_force(
    com: [f64; 2],
    com_velocity: [f64; 2],
    foot: [f64; 2],
    foot_vz: f64,
    spring: LegSpring,
) -> LegForce {
    LegVector::new(com, foot).force(com_velocity, foot_vz, spring)
}

/// Damping transition α (Eq. 20) of one double support: 0 at touch-down, 1 when the trailing
/// leg reaches L_p, with L_t0 the trailing-leg length at touch-down, clipped to [0, 1]
/// (docs/models.md). 1 / (L_p − L_t0) is kept because α is evaluated at every RK4 stage.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DampingTransition {
    at_td_m: f64,
    /// 1 / (L_p − L_t0), 1/m; `None` when L_t0 ≥ L_p (α = 1 throughout).
    inv_span_per_m: Option<f64>,
}

impl DampingTransition {
    /// Transition for a trailing leg of length `trailing_length_at_td_m` at touch-down.
    #[inline]
    pub fn new(trailing_length_at_td_m: f64, rest_length_m: f64) -> Self {
        let span = rest_length_m - trailing_length_at_td_m;
        Self {
            at_td_m: trailing_length_at_td_m,
            inv_span_per_m: (span > 0.0).then(|| 1.0 / span),
        }
    }

    /// α for the current trailing-leg length.
    #[inline]
    pub fn alpha(&self, trailing_length_m: f64) -> f64 {
        match self.inv_span_per_m {
            Some(inv) => ((trailing_length_m - self.at_td_m) * inv).clamp(0.0, 1.0),
            None => 1.0,
        }
    }
}

/// Damping transition α (Eq. 20) for one trailing-leg length; see [`DampingTransition`].
#[inline]
pub fn damping_transition(
    trailing_length_m: f64,
    trailing_length_at_td_m: f64,
    rest_length_m: f64,
) -> f64 {
    DampingTransition::new(trailing_length_at_td_m, rest_length_m).alpha(trailing_length_m)
}

/// Body energy E of Eq. 30, J: kinetic + leg springs + gravity, for a CoM height z_m measured
/// in the same (inertial) frame as the velocities; `leg_lengths_m` are the legs in contact.
pub fn energy_j(
    params: &BipedalParams,
    z_m: f64,
    velocity: [f64; 2],
    leg_lengths_m: &[f64],
) -> f64 {
    let kinetic = 0.5 * params.mass_kg * (velocity[0] * velocity[0] + velocity[1] * velocity[1]);
    let springs: f64 = leg_lengths_m
        .iter()
        .map(|l| 0.5 * params.leg_stiffness_n_per_m * (l - params.rest_length_m).powi(2))
        .sum();
    kinetic + springs + params.mass_kg * G * z_m
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table40_set1() -> BipedalParams {
        BipedalParams {
            mass_kg: 71.7,
            dof: Dof::One,
            rest_length_m: 1.16,
            leg_stiffness_n_per_m: 18_660.0,
            damping_ratio: 0.127,
            attack_angle_deg: 72.1,
            vertical_velocity_mps: -0.203,
            forward_velocity_mps: 0.93,
            step_length_m: 0.93 / 1.61,
            energy: Energy::Initial,
            foot_placement: FootPlacement::FixedStepLength,
        }
    }

    /// Eq. 21: c_leg = 2 ξ √(k m).
    #[test]
    fn leg_damping_eq21() {
        let p = table40_set1();
        assert!(
            (p.leg_damping_n_s_per_m() - 2.0 * 0.127 * (18_660.0_f64 * 71.7).sqrt()).abs() < 1e-9
        );
    }

    /// A compressed, motionless vertical leg pushes the CoM straight up with k (L_p − L).
    #[test]
    fn compressed_leg_pushes_up() {
        let spring = LegSpring {
            rest_length_m: 1.0,
            stiffness_n_per_m: 1000.0,
            damping_n_s_per_m: 50.0,
        };
        let f = leg_force([0.0, 0.9], [0.0, 0.0], [0.0, 0.0], 0.0, spring);
        assert!(
            (f.axial_n - 100.0).abs() < 1e-9
                && (f.fz_n - 100.0).abs() < 1e-9
                && f.fx_n.abs() < 1e-12
        );
        let moving = leg_force([0.0, 0.9], [0.0, -0.1], [0.0, 0.0], 0.0, spring);
        assert!(
            (moving.axial_n - 105.0).abs() < 1e-9,
            "shortening adds damper force"
        );
        let surface_up = leg_force([0.0, 0.9], [0.0, 0.0], [0.0, 0.0], 0.1, spring);
        assert!(
            (surface_up.axial_n - 105.0).abs() < 1e-9,
            "a rising foot shortens the leg (Eq. 37)"
        );
    }

    #[test]
    fn transition_is_clipped() {
        assert_eq!(damping_transition(1.0, 1.1, 1.16), 0.0);
        assert!((damping_transition(1.13, 1.1, 1.16) - 0.5).abs() < 1e-12);
        assert_eq!(damping_transition(1.2, 1.1, 1.16), 1.0);
        assert_eq!(damping_transition(1.2, 1.17, 1.16), 1.0);
    }

    #[test]
    fn validation_rejects_bad_input() {
        assert!(table40_set1().validate().is_ok());
        let mut p = table40_set1();
        p.mass_kg = -1.0;
        assert!(p.validate().unwrap_err().contains("mass (kg)"));
        let mut p = table40_set1();
        p.step_length_m = 2.0;
        assert!(p.validate().unwrap_err().contains("double support"));
        let mut p = table40_set1();
        p.attack_angle_deg = 95.0;
        assert!(p.validate().is_err());
    }
}

//! Regression laws for DBIP parameters from body and gait data (Tables 14–16).
//!
//! Each law returns the values it defines and a list of warnings for inputs outside its
//! published validity range (footnotes of Tables 14–16); out-of-range inputs are not an error,
//! since the thesis itself applies the laws at the range limits (Table 42: h = 1.75 m).

/// A published parameter law (Section 2.4.2.3).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Law {
    /// Ruiz et al. (2021), Table 14.
    Ruiz2021,
    /// Ruiz et al. (2022), Table 14.
    Ruiz2022,
    /// Ruiz et al. (2023) cubic regressions, Table 15.
    Ruiz2023,
    /// Lin et al. (2023), Table 16 (BM2 with fixed attack angle), k_leg intercept −14073.014.
    Lin2023,
}

impl Law {
    /// Look a law up by its study-file name (`ruiz-2021`, `ruiz-2022`, `ruiz-2023`, `lin-2023`).
    pub fn from_name(name: &str) -> Result<Self, String> {
        match name {
            "ruiz-2021" => Ok(Law::Ruiz2021),
            "ruiz-2022" => Ok(Law::Ruiz2022),
            "ruiz-2023" => Ok(Law::Ruiz2023),
            "lin-2023" => Ok(Law::Lin2023),
            other => Err(format!(
                "unknown bipedal law `{other}` (known: ruiz-2021, ruiz-2022, ruiz-2023, lin-2023)"
            )),
        }
    }
}

/// Independent variables of the laws.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LawInputs {
    /// Body mass m_h, kg.
    pub mass_kg: f64,
    /// Body height h, m.
    pub height_m: f64,
    /// Walking speed v = ẋ, m/s.
    pub speed_mps: f64,
    /// Step frequency f_s, Hz (Lin 2023 only).
    pub step_frequency_hz: f64,
    /// Target DLF1 (Lin 2023 only; required there).
    pub dlf1: Option<f64>,
}

/// Parameters produced by a law; `None` where the law does not define the value.
#[derive(Clone, Debug, PartialEq)]
pub struct LawParams {
    /// L_p, m.
    pub rest_length_m: f64,
    /// k_leg, N/m.
    pub leg_stiffness_n_per_m: f64,
    /// ξ as a fraction (the tables give percent).
    pub damping_ratio: Option<f64>,
    /// θ0, degrees.
    pub attack_angle_deg: f64,
    /// ż0, m/s.
    pub vertical_velocity_mps: Option<f64>,
    /// d_s, m.
    pub step_length_m: Option<f64>,
    /// E0, J (Lin 2023).
    pub energy_j: Option<f64>,
    /// Inputs outside the law's validity range, and values that promise no stable gait.
    pub warnings: Vec<String>,
}

struct Range {
    mass_kg: (f64, f64),
    height_m: (f64, f64),
    speed_mps: (f64, f64),
}

/// Footnote (**) of Tables 14 and 15.
const RUIZ_RANGE: Range = Range {
    mass_kg: (55.0, 95.0),
    height_m: (1.60, 1.75),
    speed_mps: (0.90, 1.40),
};
/// Footnote (*) of Table 16.
const LIN_RANGE: Range = Range {
    mass_kg: (52.0, 87.0),
    height_m: (1.60, 1.83),
    speed_mps: (1.04, 1.33),
};

fn range_warnings(law: Law, range: &Range, inputs: &LawInputs) -> Vec<String> {
    [
        ("mass", "kg", inputs.mass_kg, range.mass_kg),
        ("height", "m", inputs.height_m, range.height_m),
        ("speed", "m/s", inputs.speed_mps, range.speed_mps),
    ]
    .into_iter()
    .filter(|(_, _, v, (lo, hi))| v < lo || v > hi)
    .map(|(name, unit, v, (lo, hi))| {
        format!("{law:?}: {name} {v} {unit} outside the validity range {lo}–{hi} {unit}")
    })
    .collect()
}

/// Evaluate `law` at `inputs`. Fails only when an input the law needs is missing or not finite.
pub fn evaluate(law: Law, inputs: &LawInputs) -> Result<LawParams, String> {
    let LawInputs {
        mass_kg: m,
        height_m: h,
        speed_mps: v,
        step_frequency_hz: fs,
        dlf1,
    } = *inputs;
    for (name, value) in [("mass", m), ("height", h), ("speed", v)] {
        if !value.is_finite() {
            return Err(format!("{law:?}: {name} must be finite, got {value}"));
        }
    }
    let mut out = match law {
        Law::Ruiz2022 => {
            let lp = 0.24 + 0.37 * h + 0.21 * v;
            LawParams {
                rest_length_m: lp,
                leg_stiffness_n_per_m: 222.7 * m + 5531.0,
                damping_ratio: Some((2.98 + 0.05 * m + 0.01 * v) / 100.0),
                attack_angle_deg: 71.3 + 2.66 * lp - 2.74 * v,
                vertical_velocity_mps: Some(-0.13 * v - 0.05),
                step_length_m: Some(0.13 + 0.28 * h + 0.22 * v),
                energy_j: None,
                warnings: range_warnings(law, &RUIZ_RANGE, inputs),
            }
        }
        Law::Ruiz2021 => {
            let lp = 0.52 + 0.11 * h + 0.34 * v;
            LawParams {
                rest_length_m: lp,
                leg_stiffness_n_per_m: 233.0 * m + 2989.0,
                damping_ratio: Some((-0.27 + 0.02 * m + 4.98 * v) / 100.0),
                attack_angle_deg: 63.1 + 9.67 * lp - 3.19 * v,
                vertical_velocity_mps: Some(-0.16 * v - 0.06),
                step_length_m: Some(-0.16 + 0.28 * h + 0.27 * v),
                energy_j: None,
                warnings: range_warnings(law, &RUIZ_RANGE, inputs),
            }
        }
        Law::Ruiz2023 => {
            let lp = 48.69 - 51.8 * h - 51.79 * v + 14.16 * h * h + 51.39 * h * v + 7.85 * v * v
                - 12.99 * h * h * v
                - 3.40 * h * v * v
                - 0.59 * v.powi(3);
            let hb = (h - 1.671) / 0.078;
            let xb = (v - 1.195) / 0.178;
            let ds = 0.64 + 0.03 * hb + 0.07 * xb
                - 0.001 * hb * hb
                - 0.007 * hb * xb
                - 0.005 * xb * xb
                - 0.001 * hb * hb * xb
                - 0.008 * hb * xb * xb
                - 0.014 * xb.powi(3);
            let k_kn =
                -384.1 + 2.051 * m + 938.6 * v - 0.017 * m * m - 2.024 * m * v - 756.8 * v * v
                    + 0.017 * m * m * v
                    + 0.114 * m * v * v
                    + 211.6 * v.powi(3);
            let zeta_pct =
                -512.6 + 15.13 * m + 464.2 * v - 0.121 * m * m - 11.58 * m * v - 71.08 * v * v
                    + 0.06 * m * m * v
                    + 1.3 * m * v * v
                    + 0.0002 * m.powi(3);
            let theta =
                114.7 - 49.53 * lp - 34.86 * v - 14.94 * lp * lp + 78.03 * lp * v - 23.27 * v * v;
            let mut warnings = range_warnings(law, &RUIZ_RANGE, inputs);
            warnings.push(
                "Ruiz2023: ż0 = 0.4486 ẋ − 0.1457 is positive at walking speeds, unlike every other ż0 \
                 in the thesis (possible sign error in the source, Table 15)"
                    .to_string(),
            );
            LawParams {
                rest_length_m: lp,
                leg_stiffness_n_per_m: k_kn * 1000.0,
                damping_ratio: Some(zeta_pct / 100.0),
                attack_angle_deg: theta,
                vertical_velocity_mps: Some(0.4486 * v - 0.1457),
                step_length_m: Some(ds),
                energy_j: None,
                warnings,
            }
        }
        Law::Lin2023 => {
            let dlf1 = dlf1.ok_or("Lin2023 needs the target DLF1 as an input (Table 16)")?;
            if !(fs.is_finite() && dlf1.is_finite()) {
                return Err(format!(
                    "Lin2023: step frequency {fs} Hz and DLF1 {dlf1} must be finite"
                ));
            }
            let a_e = 7.339 - 74.799 * dlf1 + 0.290 * m + 21.064 * v - 9.869 * fs;
            let b_e = -87.926 + 13.579 * m;
            let a_t = 11.624 + 24.274 * dlf1 - 4.932 * fs - 2.971 * v;
            let b_t = 47.147 - 58.499 * dlf1 + 16.091 * fs;
            LawParams {
                rest_length_m: 0.394 + 0.507 * h,
                // Printed intercept +14073.014 gives 43.19 kN/m for TS-P2 (80 kg, 1.56 Hz,
                // 1.06 m/s), Table 41 reports 15.04 kN/m, reproduced exactly by −14073.014.
                leg_stiffness_n_per_m: -14073.014 + 213.814 * m + 21414.521 * fs - 20183.358 * v,
                damping_ratio: None,
                attack_angle_deg: a_t * fs + b_t,
                vertical_velocity_mps: None,
                step_length_m: None,
                energy_j: Some(a_e * fs + b_e),
                warnings: range_warnings(law, &LIN_RANGE, inputs),
            }
        }
    };
    if let Some(z) = out.damping_ratio
        && z < 0.0
    {
        out.warnings.push(format!(
            "{law:?}: negative damping ratio {z:.3}; no stable gait expected (Table 42 set 1)"
        ));
    }
    if out.leg_stiffness_n_per_m <= 0.0 || out.rest_length_m <= 0.0 {
        out.warnings.push(format!(
            "{law:?}: non-physical k_leg {:.1} N/m or L_p {:.3} m",
            out.leg_stiffness_n_per_m, out.rest_length_m
        ));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tsp2() -> LawInputs {
        LawInputs {
            mass_kg: 80.0,
            height_m: 1.75,
            speed_mps: 1.06,
            step_frequency_hz: 1.56,
            dlf1: Some(0.22),
        }
    }

    /// Table 42 set 2 (Ruiz 2022 at 80 kg, 1.75 m, 1.06 m/s): L_p 1.11 m, k_leg 23.35 kN/m, ξ 7 %.
    #[test]
    fn ruiz2022_reproduces_table42_set2() {
        let p = evaluate(Law::Ruiz2022, &tsp2()).unwrap();
        assert!(
            (p.rest_length_m - 1.11).abs() < 0.005,
            "{}",
            p.rest_length_m
        );
        assert!(
            (p.leg_stiffness_n_per_m - 23_350.0).abs() < 5.0,
            "{}",
            p.leg_stiffness_n_per_m
        );
        assert!((p.damping_ratio.unwrap() - 0.07).abs() < 0.0005);
        assert!(
            p.warnings.is_empty(),
            "h = 1.75 is on the range limit: {:?}",
            p.warnings
        );
    }

    /// Table 42 set 1 (Ruiz 2023): L_p 1.10 m, k_leg 21.72 kN/m, ξ −20 % (and a warning).
    #[test]
    fn ruiz2023_reproduces_table42_set1() {
        let p = evaluate(Law::Ruiz2023, &tsp2()).unwrap();
        assert!(
            (p.rest_length_m - 1.10).abs() < 0.005,
            "{}",
            p.rest_length_m
        );
        assert!(
            (p.leg_stiffness_n_per_m - 21_720.0).abs() < 10.0,
            "{}",
            p.leg_stiffness_n_per_m
        );
        assert!(
            (p.damping_ratio.unwrap() + 0.20).abs() < 0.005,
            "{:?}",
            p.damping_ratio
        );
        assert!(p.warnings.iter().any(|w| w.contains("negative damping")));
    }

    /// Table 41 (TS-P2, Lin 2023): k_leg 15.04 kN/m (intercept −14073.014), L_p 1.28 m, θ0 68.93°.
    #[test]
    fn lin2023_reproduces_table41() {
        let p = evaluate(Law::Lin2023, &tsp2()).unwrap();
        assert!(
            (p.leg_stiffness_n_per_m - 15_040.0).abs() < 5.0,
            "{}",
            p.leg_stiffness_n_per_m
        );
        assert!((p.rest_length_m - 1.28).abs() < 0.005);
        assert!(
            (p.attack_angle_deg - 68.93).abs() < 0.005,
            "{}",
            p.attack_angle_deg
        );
        // a_E f_s + b_E = 1031.2 J; Table 41's 1033.7 J is Eq. 46's estimate 1.028 m g L_p.
        assert!(
            (p.energy_j.unwrap() - 1031.2).abs() < 0.1,
            "{:?}",
            p.energy_j
        );
    }

    #[test]
    fn out_of_range_inputs_warn() {
        let inputs = LawInputs {
            mass_kg: 100.0,
            height_m: 1.9,
            ..tsp2()
        };
        let p = evaluate(Law::Ruiz2021, &inputs).unwrap();
        assert_eq!(p.warnings.len(), 2, "{:?}", p.warnings);
        assert!(
            evaluate(
                Law::Lin2023,
                &LawInputs {
                    dlf1: None,
                    ..tsp2()
                }
            )
            .is_err()
        );
        assert!(Law::from_name("ruiz-2024").is_err());
        assert_eq!(Law::from_name("lin-2023"), Ok(Law::Lin2023));
    }
}

//! Spring–mass–damper body parameters (Pfeil et al. 2014 model, Eqs. 9–12) and the literature
//! laws that give them: regressions of Table 12 and fixed or ranged sets of Table 13.

use std::f64::consts::TAU;
use std::ops::RangeInclusive;

/// The pedestrian body as one oscillator: m_p, k_p, c_p of Eq. 12.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SmdBody {
    /// Modal mass m_p, kg.
    pub mass_kg: f64,
    /// Stiffness k_p, N/m.
    pub stiffness_n_per_m: f64,
    /// Damping c_p, N·s/m.
    pub damping_n_s_per_m: f64,
}

impl SmdBody {
    /// From m_p, ξ_p and f_np: k_p = m_p (2π f_np)², c_p = 2 ξ_p m_p 2π f_np (Table 13 sets).
    pub fn from_modal(mass_kg: f64, damping_ratio: f64, natural_frequency_hz: f64) -> Self {
        let omega = TAU * natural_frequency_hz;
        Self {
            mass_kg,
            stiffness_n_per_m: mass_kg * omega * omega,
            damping_n_s_per_m: 2.0 * damping_ratio * mass_kg * omega,
        }
    }

    /// f_np = √(k_p/m_p) / 2π, Hz (Table 25 reports it).
    pub fn natural_frequency_hz(&self) -> f64 {
        (self.stiffness_n_per_m / self.mass_kg).sqrt() / TAU
    }

    /// ξ_p = c_p / (2 √(k_p m_p)) (Table 25 reports it).
    pub fn damping_ratio(&self) -> f64 {
        self.damping_n_s_per_m / (2.0 * (self.stiffness_n_per_m * self.mass_kg).sqrt())
    }

    /// Checks all three parameters are positive and finite (a regression can leave its range).
    pub fn validate(&self) -> Result<(), String> {
        let fields = [
            ("m_p", self.mass_kg, "kg"),
            ("k_p", self.stiffness_n_per_m, "N/m"),
            ("c_p", self.damping_n_s_per_m, "N s/m"),
        ];
        for (name, value, unit) in fields {
            if !(value.is_finite() && value > 0.0) {
                return Err(format!(
                    "SMD {name} must be positive and finite, got {value} {unit}"
                ));
            }
        }
        Ok(())
    }
}

/// ξ_p and f_np chosen by the user inside a published range (Gomez 2016, Shahabpoor 2016b).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RangedSet {
    /// Body damping ratio ξ_p (fraction, e.g. 0.18).
    pub damping_ratio: f64,
    /// Body natural frequency f_np, Hz.
    pub natural_frequency_hz: f64,
}

/// A literature source of SMD parameters (Tables 12–13).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SmdLaw {
    /// Silva & Pimentel (2011) regressions in M and f_s (Table 12).
    SilvaPimentel2011,
    /// Silva et al. (2013) regressions (Table 12; same m_p as 2011).
    Silva2013,
    /// Toso et al. (2016) regressions in M and f_s (Table 12).
    Toso2016,
    /// Jiménez-Alonso & Sáez (2014): m_p = 0.8397 M, ξ_p 47.18 %, f_np 2.76 Hz (Table 13).
    JimenezAlonsoSaez2014,
    /// Gomez et al. (2016): m_p = M, ξ_p 12–18 %, f_np 2.29–2.52 Hz (Table 13).
    Gomez2016(RangedSet),
    /// Shahabpoor et al. (2016b): m_p = M, ξ_p 27.5–30 %, f_np 2.75–3.00 Hz (Table 13).
    Shahabpoor2016(RangedSet),
}

/// Table 13 ranges (ξ_p as a fraction, f_np in Hz) of the ranged laws.
const GOMEZ_RANGES: (RangeInclusive<f64>, RangeInclusive<f64>) = (0.12..=0.18, 2.29..=2.52);
const SHAHABPOOR_RANGES: (RangeInclusive<f64>, RangeInclusive<f64>) = (0.275..=0.30, 2.75..=3.00);

impl SmdLaw {
    /// Kebab-case names accepted by [`SmdLaw::from_name`], in Table 12–13 order.
    pub const NAMES: [&'static str; 6] = [
        "silva-pimentel-2011",
        "silva-2013",
        "toso-2016",
        "jimenez-alonso-saez-2014",
        "gomez-2016",
        "shahabpoor-2016",
    ];

    /// The law called `name`. `ranged` gives ξ_p and f_np for gomez-2016 and shahabpoor-2016
    /// (required there, refused elsewhere) and must lie in the Table 13 range.
    pub fn from_name(name: &str, ranged: Option<RangedSet>) -> Result<Self, String> {
        let law = match (name, ranged) {
            ("silva-pimentel-2011", None) => SmdLaw::SilvaPimentel2011,
            ("silva-2013", None) => SmdLaw::Silva2013,
            ("toso-2016", None) => SmdLaw::Toso2016,
            ("jimenez-alonso-saez-2014", None) => SmdLaw::JimenezAlonsoSaez2014,
            ("gomez-2016", Some(set)) => SmdLaw::Gomez2016(set),
            ("shahabpoor-2016", Some(set)) => SmdLaw::Shahabpoor2016(set),
            ("gomez-2016" | "shahabpoor-2016", None) => {
                return Err(format!(
                    "SMD law {name} needs a damping ratio and a natural frequency"
                ));
            }
            (_, Some(_)) if Self::NAMES.contains(&name) => {
                return Err(format!(
                    "SMD law {name} is a regression or fixed set; it takes no damping ratio or frequency"
                ));
            }
            _ => {
                return Err(format!(
                    "unknown SMD law `{name}` (known: {})",
                    Self::NAMES.join(", ")
                ));
            }
        };
        law.check_range()?;
        Ok(law)
    }

    /// Kebab-case name, the inverse of [`SmdLaw::from_name`].
    pub fn name(&self) -> &'static str {
        match self {
            SmdLaw::SilvaPimentel2011 => Self::NAMES[0],
            SmdLaw::Silva2013 => Self::NAMES[1],
            SmdLaw::Toso2016 => Self::NAMES[2],
            SmdLaw::JimenezAlonsoSaez2014 => Self::NAMES[3],
            SmdLaw::Gomez2016(_) => Self::NAMES[4],
            SmdLaw::Shahabpoor2016(_) => Self::NAMES[5],
        }
    }

    fn check_range(&self) -> Result<(), String> {
        let (set, (xi_range, f_range)) = match self {
            SmdLaw::Gomez2016(set) => (set, GOMEZ_RANGES),
            SmdLaw::Shahabpoor2016(set) => (set, SHAHABPOOR_RANGES),
            _ => return Ok(()),
        };
        let checks = [
            ("damping ratio", set.damping_ratio, xi_range, ""),
            (
                "natural frequency",
                set.natural_frequency_hz,
                f_range,
                " Hz",
            ),
        ];
        for (what, value, range, unit) in checks {
            if !range.contains(&value) {
                return Err(format!(
                    "SMD law {}: {what} {value}{unit} outside the Table 13 range {}–{}{unit}",
                    self.name(),
                    range.start(),
                    range.end()
                ));
            }
        }
        Ok(())
    }

    /// Body parameters for a pedestrian of total mass M = `mass_kg` pacing at `fs_hz`.
    /// Fails on non-positive inputs, on a ranged set outside Table 13, or where a regression
    /// leaves its range and gives a non-positive parameter.
    pub fn body(&self, mass_kg: f64, fs_hz: f64) -> Result<SmdBody, String> {
        if !(mass_kg.is_finite() && mass_kg > 0.0 && fs_hz.is_finite() && fs_hz > 0.0) {
            return Err(format!(
                "SMD law {}: mass and step frequency must be positive, got {mass_kg} kg, {fs_hz} Hz",
                self.name()
            ));
        }
        self.check_range()?;
        let m = mass_kg;
        let body = match self {
            SmdLaw::SilvaPimentel2011 => {
                let m_p = silva_mass_kg(m, fs_hz);
                let c_p = 29.041 * m_p.powf(0.883);
                let k_p = 30351.744 - 50.261 * c_p + 0.035 * c_p * c_p;
                SmdBody {
                    mass_kg: m_p,
                    stiffness_n_per_m: k_p,
                    damping_n_s_per_m: c_p,
                }
            }
            SmdLaw::Silva2013 => {
                let m_p = silva_mass_kg(m, fs_hz);
                let c_p = 107.455 + 16.208 * m_p;
                let k_p = 5758.441 + 11.103 * c_p;
                SmdBody {
                    mass_kg: m_p,
                    stiffness_n_per_m: k_p,
                    damping_n_s_per_m: c_p,
                }
            }
            SmdLaw::Toso2016 => {
                let f = fs_hz;
                let m_p =
                    -231.34 + 3.69 * m + 154.06 * f - 1.97 * m * f + 0.005 * m * m - 15.25 * f * f;
                let c_p = -1115.69 + 92.56 * m - 108.94 * m_p + 2.91 * m * m_p
                    - 1.33 * m * m
                    - 1.30 * m_p * m_p;
                let k_p = 75601.45 - 1295.32 * m - 33786.75 * f
                    + 506.44 * m * f
                    + 3.59 * m * m
                    + 539.39 * f * f;
                SmdBody {
                    mass_kg: m_p,
                    stiffness_n_per_m: k_p,
                    damping_n_s_per_m: c_p,
                }
            }
            SmdLaw::JimenezAlonsoSaez2014 => SmdBody::from_modal(0.8397 * m, 0.4718, 2.76),
            SmdLaw::Gomez2016(set) | SmdLaw::Shahabpoor2016(set) => {
                SmdBody::from_modal(m, set.damping_ratio, set.natural_frequency_hz)
            }
        };
        body.validate().map_err(|e| {
            format!(
                "SMD law {} at M = {mass_kg} kg, f_s = {fs_hz} Hz: {e}",
                self.name()
            )
        })?;
        Ok(body)
    }
}

/// m_p(M, f_s) shared by Silva & Pimentel (2011) and Silva et al. (2013), Table 12, kg.
fn silva_mass_kg(mass_kg: f64, fs_hz: f64) -> f64 {
    97.082 + 0.275 * mass_kg - 37.52 * fs_hz
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip() {
        let set = RangedSet {
            damping_ratio: 0.28,
            natural_frequency_hz: 2.8,
        };
        for name in SmdLaw::NAMES {
            let ranged = (name == "shahabpoor-2016").then_some(set).or_else(|| {
                (name == "gomez-2016").then_some(RangedSet {
                    damping_ratio: 0.15,
                    natural_frequency_hz: 2.4,
                })
            });
            assert_eq!(SmdLaw::from_name(name, ranged).unwrap().name(), name);
        }
        assert!(
            SmdLaw::from_name("silva", None)
                .unwrap_err()
                .contains("unknown")
        );
        assert!(SmdLaw::from_name("gomez-2016", None).is_err());
        assert!(SmdLaw::from_name("toso-2016", Some(set)).is_err());
    }

    /// Table 13 ranges are enforced: Gomez ξ_p 12–18 %, Shahabpoor f_np 2.75–3.00 Hz.
    #[test]
    fn ranged_sets_outside_table13_are_rejected() {
        let low_xi = RangedSet {
            damping_ratio: 0.10,
            natural_frequency_hz: 2.4,
        };
        assert!(
            SmdLaw::from_name("gomez-2016", Some(low_xi))
                .unwrap_err()
                .contains("12")
        );
        let high_f = SmdLaw::Shahabpoor2016(RangedSet {
            damping_ratio: 0.3,
            natural_frequency_hz: 3.1,
        });
        assert!(high_f.body(80.0, 1.56).unwrap_err().contains("3.1"));
    }

    /// Table 13 / Table 25: Jiménez-Alonso & Sáez at 80 kg → m_p 67.18 kg, ξ_p 47.18 %,
    /// f_np 2.76 Hz (to the printed two decimals).
    #[test]
    fn jimenez_alonso_fixed_set() {
        let b = SmdLaw::JimenezAlonsoSaez2014.body(80.0, 1.56).unwrap();
        assert!((b.mass_kg - 67.18).abs() < 0.005, "{b:?}");
        assert!((b.damping_ratio() - 0.4718).abs() < 1e-12);
        assert!((b.natural_frequency_hz() - 2.76).abs() < 1e-12);
    }

    #[test]
    fn regression_out_of_range_is_an_error() {
        // Silva m_p is negative for a very light, fast pedestrian.
        let err = SmdLaw::SilvaPimentel2011.body(1.0, 3.0).unwrap_err();
        assert!(err.contains("m_p"), "{err}");
        assert!(SmdLaw::Toso2016.body(-80.0, 1.5).is_err());
    }
}

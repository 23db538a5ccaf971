//! Dynamic load factor laws of Table 10: DLF_1 (and DLF_2 where the law gives one) as a
//! function of the step frequency f_s.

use super::Harmonic;

/// One of the nine DLF proposals of Table 10, so a study can name a law instead of a number.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DlfLaw {
    /// Sétra (2006): DLF_1 0.4, DLF_2 0.1 (Eq. 4).
    Setra2006,
    /// ISO 10137 (2007): 0.37 (f_s − 1.0), DLF_2 0.1.
    Iso10137,
    /// Blanchard et al. (1977): 0.257, no second harmonic.
    Blanchard1977,
    /// Kerr & Bishop (2001): cubic in f_s, DLF_2 0.07.
    KerrBishop2001,
    /// Bachmann & Ammann (1987): 0.25 f_s − 0.1, DLF_2 0.1.
    BachmannAmmann1987,
    /// Young (2001): 0.41 (f_s − 0.95), DLF_2 0.069 + 0.0056 f_s.
    Young2001,
    /// Brownjohn (2004): 0.37 f_s − 0.42, DLF_2 0.053.
    Brownjohn2004,
    /// Butz et al. (2008): quadratics in f_s for both harmonics.
    Butz2008,
    /// Dang & Živanović (2015): quadratic in f_s, no second harmonic.
    DangZivanovic2015,
}

/// Polynomial Σ c_k f^k, coefficients from k = 0 (Table 10 expanded, as the c0..c3 columns
/// of data/thesis/table10_dlf_proposals.csv).
fn poly(coefficients: &[f64], f: f64) -> f64 {
    coefficients.iter().rev().fold(0.0, |acc, &c| acc * f + c)
}

impl DlfLaw {
    /// Every law of Table 10, in table order.
    pub const ALL: [DlfLaw; 9] = [
        DlfLaw::Setra2006,
        DlfLaw::Iso10137,
        DlfLaw::Blanchard1977,
        DlfLaw::KerrBishop2001,
        DlfLaw::BachmannAmmann1987,
        DlfLaw::Young2001,
        DlfLaw::Brownjohn2004,
        DlfLaw::Butz2008,
        DlfLaw::DangZivanovic2015,
    ];

    /// Kebab-case name used in study files, e.g. `young-2001`.
    pub fn name(self) -> &'static str {
        match self {
            DlfLaw::Setra2006 => "setra-2006",
            DlfLaw::Iso10137 => "iso-10137",
            DlfLaw::Blanchard1977 => "blanchard-1977",
            DlfLaw::KerrBishop2001 => "kerr-bishop-2001",
            DlfLaw::BachmannAmmann1987 => "bachmann-ammann-1987",
            DlfLaw::Young2001 => "young-2001",
            DlfLaw::Brownjohn2004 => "brownjohn-2004",
            DlfLaw::Butz2008 => "butz-2008",
            DlfLaw::DangZivanovic2015 => "dang-zivanovic-2015",
        }
    }

    /// The law called `name` (see [`DlfLaw::name`]), if any.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|law| law.name() == name)
    }

    /// (DLF_1 coefficients, DLF_2 coefficients if given), polynomials in f_s (Table 10).
    fn coefficients(self) -> (&'static [f64], Option<&'static [f64]>) {
        match self {
            DlfLaw::Setra2006 => (&[0.4], Some(&[0.1])),
            DlfLaw::Iso10137 => (&[-0.37, 0.37], Some(&[0.1])),
            DlfLaw::Blanchard1977 => (&[0.257], None),
            DlfLaw::KerrBishop2001 => (&[0.7613, -1.7597, 1.3206, -0.2649], Some(&[0.07])),
            DlfLaw::BachmannAmmann1987 => (&[-0.1, 0.25], Some(&[0.1])),
            DlfLaw::Young2001 => (&[-0.41 * 0.95, 0.41], Some(&[0.069, 0.0056])),
            DlfLaw::Brownjohn2004 => (&[-0.42, 0.37], Some(&[0.053])),
            DlfLaw::Butz2008 => (&[-0.2902, 0.2803, 0.0115], Some(&[-0.0417, 0.1067, 0.0669])),
            DlfLaw::DangZivanovic2015 => (&[-0.7165, 0.6493, -0.0542], None),
        }
    }

    /// Harmonics at step frequency `fs_hz` with the default phases of Eq. 3 (θ_1 = 0,
    /// θ_2 = π/2). Fails where the law gives a negative DLF (e.g. ISO 10137 below 1 Hz), since
    /// that is outside the range the law was fitted on.
    pub fn harmonics(self, fs_hz: f64) -> Result<Vec<Harmonic>, String> {
        if !(fs_hz.is_finite() && fs_hz > 0.0) {
            return Err(format!(
                "DLF law {}: step frequency must be positive, got {fs_hz} Hz",
                self.name()
            ));
        }
        let (first, second) = self.coefficients();
        let dlfs: Vec<f64> = std::iter::once(first)
            .chain(second)
            .map(|c| poly(c, fs_hz))
            .collect();
        if let Some(bad) = dlfs.iter().find(|d| **d < 0.0) {
            return Err(format!(
                "DLF law {} gives a negative DLF ({bad:.4}) at f_s = {fs_hz} Hz",
                self.name()
            ));
        }
        Ok(Harmonic::with_default_phases(&dlfs))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip() {
        for law in DlfLaw::ALL {
            assert_eq!(DlfLaw::from_name(law.name()), Some(law));
        }
        assert_eq!(DlfLaw::from_name("setra"), None);
    }

    /// data/thesis/README.md and the thesis' Sec. 4.2 text: the mean DLF_1 of the eight
    /// non-Sétra laws of Table 10 at 1.56 Hz is 0.216 (printed 0.22). Tolerance 5e-4 (three printed decimals).
    #[test]
    fn mean_non_setra_dlf1_at_1_56_hz() {
        let sum: f64 = DlfLaw::ALL
            .iter()
            .filter(|l| **l != DlfLaw::Setra2006)
            .map(|l| l.harmonics(1.56).unwrap()[0].dlf)
            .sum();
        let mean = sum / 8.0;
        assert!((mean - 0.216).abs() < 5e-4, "mean DLF1 = {mean}");
    }

    /// Table 10: second harmonic where given, with θ_2 = π/2 (Eq. 3).
    #[test]
    fn second_harmonic_where_given() {
        let young = DlfLaw::Young2001.harmonics(2.0).unwrap();
        assert_eq!(young.len(), 2);
        assert!((young[0].dlf - 0.41 * 1.05).abs() < 1e-12);
        assert!((young[1].dlf - (0.069 + 0.0112)).abs() < 1e-12);
        assert_eq!(young[0].phase_rad, 0.0);
        assert_eq!(young[1].phase_rad, std::f64::consts::FRAC_PI_2);
        assert_eq!(DlfLaw::Blanchard1977.harmonics(2.0).unwrap().len(), 1);
    }

    #[test]
    fn negative_dlf_is_an_error() {
        let err = DlfLaw::Iso10137.harmonics(0.9).unwrap_err();
        assert!(err.contains("negative"), "{err}");
        assert!(DlfLaw::Setra2006.harmonics(f64::NAN).is_err());
    }
}

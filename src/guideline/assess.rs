//! One procedure on one structure: every mode loaded at its own frequency, the inputs of the
//! load, the response at each point, the governing mode and the verdict.

use super::{
    EquivalentCrowd, Limit, SetraRange, UkNaClass, UkNaCrowd, UkNaGroup, UkNaLoad, Verdict,
    hivoss_critical, outside_fig_na9, setra_range,
};
use crate::structure::Structure;

/// A design guideline.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Procedure {
    /// HiVoSS 2008: traffic classes TC1–TC5 (Table 3), equivalent crowd (Eq. 7).
    Hivoss2008,
    /// Sétra 2006: classes I–IV (Table 5), equivalent crowd (Eq. 7).
    Setra2006,
    /// UK NA to BS EN 1991-2 (2008): bridge classes A–D (Table NA.7), Eq. 8.
    UkNa2008,
}

/// A traffic or bridge class of any procedure; [`Class::density_per_m2`] says which belong
/// to which.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
#[allow(missing_docs)]
pub enum Class {
    Tc1,
    Tc2,
    Tc3,
    Tc4,
    Tc5,
    I,
    Ii,
    Iii,
    Iv,
    A,
    B,
    C,
    D,
}

impl Class {
    /// The crowd density of this class under `procedure` on a deck of `area_m2`, persons/m²
    /// (HiVoSS TC1 is 15 persons on the deck); Err when the procedure has no such class, or
    /// asks no dynamic check for it (Sétra IV), saying which classes it has.
    pub fn density_per_m2(self, procedure: Procedure, area_m2: f64) -> Result<f64, String> {
        use Class::*;
        let d = match (procedure, self) {
            (Procedure::Hivoss2008, Tc1) => 15.0 / area_m2,
            (Procedure::Hivoss2008, Tc2) => 0.2,
            (Procedure::Hivoss2008, Tc3) => 0.5,
            (Procedure::Hivoss2008, Tc4) => 1.0,
            (Procedure::Hivoss2008, Tc5) => 1.5,
            (Procedure::Setra2006, I) => 1.0,
            (Procedure::Setra2006, Ii) => 0.8,
            (Procedure::Setra2006, Iii) => 0.5,
            (Procedure::Setra2006, Iv) => {
                return Err("Sétra class IV (seldom used) asks for no dynamic check (Table 5): use class III or above".into());
            }
            (Procedure::UkNa2008, c) => match self.uk_na() {
                Some(u) => u.crowd_density_per_m2(),
                None => {
                    return Err(format!(
                        "the UK NA has bridge classes a, b, c, d, not {c:?}"
                    ));
                }
            },
            (Procedure::Hivoss2008, _) => {
                return Err("HiVoSS has traffic classes tc1 … tc5 (Table 3)".into());
            }
            (Procedure::Setra2006, _) => {
                return Err("Sétra has classes i, ii, iii, iv (Table 5)".into());
            }
        };
        Ok(d)
    }

    /// The UK NA bridge class, for A–D.
    pub fn uk_na(self) -> Option<UkNaClass> {
        Some(match self {
            Class::A => UkNaClass::A,
            Class::B => UkNaClass::B,
            Class::C => UkNaClass::C,
            Class::D => UkNaClass::D,
            _ => return None,
        })
    }
}

/// What to assess.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Request {
    /// The guideline.
    pub procedure: Procedure,
    /// Its class.
    pub class: Class,
    /// Deck width b, m.
    pub width_m: f64,
    /// The UK NA load case (ignored by HiVoSS and Sétra).
    pub load: UkNaLoad,
    /// k(f_v) instead of Fig. NA.8.
    pub k: Option<f64>,
    /// γ instead of Fig. NA.9.
    pub gamma: Option<f64>,
    /// Time step of the time-domain solves, s.
    pub dt_s: f64,
}

/// The inputs of the load on one mode.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LoadInputs {
    /// HiVoSS or Sétra.
    Crowd(EquivalentCrowd),
    /// UK NA walkers or joggers.
    Group(UkNaGroup),
    /// UK NA crowd.
    UkCrowd(UkNaCrowd),
}

/// One mode under the procedure's load.
#[derive(Clone, Debug, PartialEq)]
pub struct ModeResult {
    /// Mode index, 0-based.
    pub mode: usize,
    /// Its frequency, Hz.
    pub frequency_hz: f64,
    /// Its Sétra range (Fig. 2).
    pub setra_range: SetraRange,
    /// In the HiVoSS critical range.
    pub hivoss_critical: bool,
    /// The load and its inputs; None when the class has no such load (UK NA class A joggers).
    pub load: Option<LoadInputs>,
    /// The procedure's peak at each response point, m/s²: the steady-state resonant value
    /// for a crowd, the peak of the crossing for a group.
    pub peaks_mps2: Vec<f64>,
    /// A crowd's load built up from rest through the solver until within 0.1 % of steady
    /// (ln 1000 / (2π ξ) cycles): the peak at each point, m/s² (empty for a group).
    pub build_up_mps2: Vec<f64>,
}

impl ModeResult {
    /// The warnings of this mode under `request`: the procedure applied outside the frequency
    /// range it was written for, and a γ of Fig. NA.9 read beyond the figure's edges.
    pub fn warnings(&self, request: &Request) -> Vec<String> {
        let f = self.frequency_hz;
        let mode = self.mode + 1;
        let range = match request.procedure {
            Procedure::Hivoss2008 if !self.hivoss_critical => Some(format!(
                "mode {mode} at {f} Hz is outside the HiVoSS critical ranges (1.25–2.3, 2.5–4.6 Hz)"
            )),
            Procedure::Setra2006 if self.setra_range == SetraRange::R4 => Some(format!(
                "mode {mode} at {f} Hz is in Sétra range 4 (negligible risk): no check asked"
            )),
            Procedure::UkNa2008 if f > 8.0 => Some(format!(
                "mode {mode} at {f} Hz is above the 8 Hz the UK NA vertical check covers"
            )),
            _ => None,
        };
        let figure = match (&self.load, request.gamma) {
            (Some(LoadInputs::Group(g)), None) => outside_fig_na9(g.delta, Some(g.s_eff_m)),
            (Some(LoadInputs::UkCrowd(c)), None) => outside_fig_na9(c.delta, None),
            _ => None,
        };
        range
            .into_iter()
            .chain(figure.map(|w| format!("mode {mode}: {w}; `gamma:` sets γ")))
            .collect()
    }
}

/// Every mode of `structure` under `request`.
pub fn assess(structure: &Structure, request: &Request) -> Result<Vec<ModeResult>, String> {
    let area = structure.length_m * request.width_m;
    let density = request.class.density_per_m2(request.procedure, area)?;
    (0..structure.modes.len())
        .map(|i| {
            let mode = &structure.modes[i];
            let (load, peaks, build_up) = match (request.procedure, request.class.uk_na()) {
                (Procedure::UkNa2008, Some(class)) => match request.load {
                    UkNaLoad::Crowd => {
                        let c = UkNaCrowd::new(
                            structure,
                            i,
                            class,
                            request.width_m,
                            request.k,
                            request.gamma,
                        );
                        let steady = c.steady_peaks(structure, i);
                        (Some(LoadInputs::UkCrowd(c)), steady, Vec::new())
                    }
                    load => {
                        match UkNaGroup::new(structure, i, class, load, request.k, request.gamma) {
                            Some(g) => {
                                let peaks = g.time_domain_peaks(structure, i, request.dt_s)?;
                                (Some(LoadInputs::Group(g)), peaks, Vec::new())
                            }
                            None => (None, vec![0.0; structure.points.len()], Vec::new()),
                        }
                    }
                },
                _ => {
                    let c = EquivalentCrowd::for_mode(structure, i, density, request.width_m);
                    let cycles =
                        (1000f64.ln() / (std::f64::consts::TAU * mode.damping_ratio)).ceil();
                    let build_up = c.time_domain_peaks(structure, i, cycles, request.dt_s)?;
                    (
                        Some(LoadInputs::Crowd(c)),
                        c.steady_peaks(structure, i),
                        build_up,
                    )
                }
            };
            Ok(ModeResult {
                mode: i,
                frequency_hz: mode.frequency_hz,
                setra_range: setra_range(mode.frequency_hz),
                hivoss_critical: hivoss_critical(mode.frequency_hz),
                load,
                peaks_mps2: peaks,
                build_up_mps2: build_up,
            })
        })
        .collect()
}

/// The governing mode (0-based) and its peak at response point `point`.
pub fn governing(modes: &[ModeResult], point: usize) -> Option<(usize, f64)> {
    modes
        .iter()
        .map(|m| (m.mode, m.peaks_mps2[point]))
        .max_by(|a, b| a.1.total_cmp(&b.1))
}

/// The verdict at each point: the governing mode's peak against `limit`.
pub fn verdicts(
    modes: &[ModeResult],
    points: usize,
    limit: Limit,
) -> Vec<Option<(usize, Verdict)>> {
    (0..points)
        .map(|p| governing(modes, p).map(|(m, a)| (m, Verdict::of(a, limit))))
        .collect()
}

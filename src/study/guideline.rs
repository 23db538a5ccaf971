//! The `guideline:` of a scenario: its load-time checks and its per-run request.

use super::Study;
use super::located::StudyError;
use super::param::{Kind, Pick};
use super::spec::{GuidelineSpec, ScenarioSpec, loc_of};
use crate::guideline::{Class, Procedure, Request, UkNaLoad};
use crate::metrics::structural::ComfortClass;

/// A guideline scenario takes no pedestrians, a modal structure, and only classes its
/// procedures have (every listed procedure × class); the UK NA needs the structure's Eq. 2
/// factors for its verdict.
pub fn check(study: &Study, s: &ScenarioSpec, g: &GuidelineSpec) -> Result<(), StudyError> {
    let key = format!("scenarios.{}", s.name.value);
    if !s.pedestrians.is_empty() {
        return Err(study
            .error(
                g.procedure.loc,
                &format!("{key}.pedestrians"),
                "a guideline scenario takes no pedestrians: its load is the procedure's",
            )
            .help("put the pedestrians in a scenario of their own beside it"));
    }
    let structure = &study.spec.structures[&s.structure.value];
    if structure.surface.is_some() {
        return Err(study
            .error(
                loc_of(&s.structure),
                &format!("{key}.structure"),
                format!(
                    "the guideline procedures load the modes of a structure: `{}` is a surface with none",
                    s.structure.value
                ),
            )
            .help("name a structure with `modes`"));
    }
    let procedures = g.procedure.listed_values();
    for (procedure, class) in pairs(g) {
        if let Err(e) = class.density_per_m2(*procedure, 1.0) {
            return Err(study
                .error(
                    g.class.loc,
                    &format!("{key}.guideline.class"),
                    format!(
                        "class `{}` does not exist for `{}`: {e}",
                        super::names::Named::name(*class),
                        super::names::Named::name(*procedure)
                    ),
                )
                .help("HiVoSS: tc1 … tc5; Sétra: i, ii, iii; UK NA: a, b, c, d"));
        }
    }
    if procedures.iter().any(|p| **p == Procedure::UkNa2008) && structure.uk_na.is_none() {
        return Err(study
            .error(
                g.procedure.loc,
                &format!("structures.{}.uk_na", s.structure.value),
                "the UK NA verdict compares with the limit of Eq. 2: the structure needs its `uk_na` factors",
            )
            .help("e.g. `uk_na: { k1: 1.6, k2: 0.7, k3: 1.0 }` (Tables 7–9)"));
    }
    Ok(())
}

/// The (procedure, class) pairs the scenario's runs can take: row by row when `cases:` sets
/// both (no class name belongs to two procedures, so that is how both vary), every pair of
/// their listed values otherwise.
fn pairs(g: &GuidelineSpec) -> Vec<(&Procedure, &Class)> {
    match (&g.procedure.kind, &g.class.kind) {
        (Kind::Case(p), Kind::Case(c)) => p.iter().zip(c).collect(),
        _ => {
            let classes = g.class.listed_values();
            g.procedure
                .listed_values()
                .into_iter()
                .flat_map(|p| classes.iter().map(move |c| (p, *c)))
                .collect()
        }
    }
}

/// The request of one run, and the Table 6 class of a HiVoSS/Sétra verdict.
pub fn request(g: &GuidelineSpec, picks: &[Pick], dt_s: f64) -> (Request, ComfortClass) {
    let request = Request {
        procedure: g.procedure.get(picks),
        class: g.class.get(picks),
        width_m: g.width.get(picks),
        load: g.load.as_ref().map_or(UkNaLoad::Crowd, |l| l.get(picks)),
        k: g.k.as_ref().map(|k| k.get(picks)),
        gamma: g.gamma.as_ref().map(|v| v.get(picks)),
        dt_s,
    };
    let comfort = g
        .comfort
        .as_ref()
        .map_or(ComfortClass::Cl2, |c| c.get(picks));
    (request, comfort)
}

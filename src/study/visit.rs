//! Walking every [`Param`] of a study with its dotted key path, so that grid axes, case
//! columns and validation can address any scalar by the path the user writes
//! (e.g. `cohorts.ts1.model.bipedal.damping_ratio`).

use super::check::Bound;
use super::located::Loc;
use super::param::{Cell, Dist, Kind, Param, ParamValue};
use super::spec::*;
use serde::de::IntoDeserializer;
use serde_saphyr::Spanned;
use std::collections::BTreeMap;

/// How a parameter varies, without its value type.
#[derive(Clone, Debug)]
pub enum Variation {
    /// Does not vary.
    Fixed,
    /// Grid axis with these values.
    Grid(Vec<Cell>),
    /// Numeric distribution.
    Random(Dist),
    /// Choice among values with optional weights.
    Choice(Vec<Cell>, Option<Vec<f64>>),
    /// Set by case rows.
    Case(Vec<Cell>),
    /// An expression of other values of the run (its text).
    Expr(String),
}

impl Variation {
    /// Whether every value is a number (an F64 output column, usable in expressions).
    pub fn is_numeric(&self) -> bool {
        match self {
            Variation::Grid(c) | Variation::Case(c) | Variation::Choice(c, _) => {
                c.iter().all(|c| matches!(c, Cell::Num(_)))
            }
            Variation::Random(_) | Variation::Expr(_) | Variation::Fixed => true,
        }
    }
}

/// A type-erased view of a [`Param`].
pub trait Slot {
    /// Dotted path.
    fn path(&self) -> &str;
    /// Where it was written.
    fn loc(&self) -> Loc;
    /// Its physical bound.
    fn bound(&self) -> Bound;
    /// How it varies.
    fn variation(&self) -> Variation;
    /// Every known value as an output cell.
    fn cells(&self) -> Vec<Cell>;
    /// Assign the slot index used in run picks.
    fn set_slot(&mut self, slot: usize);
    /// Make it a case column with one value per row; an error names the row it is about.
    fn set_case(&mut self, cells: &[CellSpec]) -> Result<(), (Option<usize>, String)>;
}

impl<T: ParamValue> Slot for Param<T> {
    fn path(&self) -> &str {
        &self.path
    }
    fn loc(&self) -> Loc {
        self.loc
    }
    fn bound(&self) -> Bound {
        self.bound
    }
    fn variation(&self) -> Variation {
        let cells = |v: &[T]| v.iter().map(ParamValue::cell).collect();
        match &self.kind {
            Kind::Fixed(_) => Variation::Fixed,
            Kind::Grid(v) => Variation::Grid(cells(v)),
            Kind::Random(d) => Variation::Random(d.clone()),
            Kind::Choice { values, weights } => Variation::Choice(cells(values), weights.clone()),
            Kind::Case(v) => Variation::Case(cells(v)),
            Kind::Expr(e) => Variation::Expr(e.clone()),
        }
    }
    fn cells(&self) -> Vec<Cell> {
        self.listed_values()
            .into_iter()
            .map(ParamValue::cell)
            .collect()
    }
    fn set_slot(&mut self, slot: usize) {
        self.slot = slot;
    }
    fn set_case(&mut self, cells: &[CellSpec]) -> Result<(), (Option<usize>, String)> {
        match self.kind {
            Kind::Fixed(_) => {}
            Kind::Expr(_) => {
                return Err((
                    None,
                    "this key is an expression: a case column must replace a single value (name the column in the expression instead)".into(),
                ));
            }
            _ => {
                return Err((
                    None,
                    "this parameter already varies (grid, choice or random): a case column must replace a single value".into(),
                ));
            }
        }
        let values = cells
            .iter()
            .enumerate()
            .map(|(row, c)| {
                let r: Result<T, serde::de::value::Error> = match c {
                    CellSpec::Num(x) => T::deserialize(x.into_deserializer()),
                    CellSpec::Str(s) => T::deserialize(s.as_str().into_deserializer()),
                };
                r.map_err(|e| {
                    let e = super::located::plain_types(&e.to_string());
                    (Some(row), format!("case value `{}`: {e}", cell_text(c)))
                })
            })
            .collect::<Result<Vec<T>, _>>()?;
        self.kind = Kind::Case(values);
        Ok(())
    }
}

/// A case cell as text.
pub fn cell_text(c: &CellSpec) -> String {
    match c {
        CellSpec::Num(x) => x.to_string(),
        CellSpec::Str(s) => s.clone(),
    }
}

/// Anything holding params.
pub trait Visit {
    /// Call `f` on every param below `path`, after recording its path and its `bound`
    /// (the bound a struct's field declares; a struct passes its own to each field).
    fn visit(&mut self, path: &str, bound: Bound, f: &mut dyn FnMut(&mut dyn Slot));
}

fn join(path: &str, key: &str) -> String {
    if path.is_empty() {
        key.to_string()
    } else {
        format!("{path}.{key}")
    }
}

impl<T: ParamValue> Visit for Param<T> {
    fn visit(&mut self, path: &str, bound: Bound, f: &mut dyn FnMut(&mut dyn Slot)) {
        self.path = path.to_string();
        self.bound = bound;
        f(self);
    }
}

impl<V: Visit> Visit for Option<V> {
    fn visit(&mut self, path: &str, bound: Bound, f: &mut dyn FnMut(&mut dyn Slot)) {
        if let Some(v) = self {
            v.visit(path, bound, f);
        }
    }
}

impl<V: Visit> Visit for Vec<V> {
    fn visit(&mut self, path: &str, bound: Bound, f: &mut dyn FnMut(&mut dyn Slot)) {
        for (i, v) in self.iter_mut().enumerate() {
            v.visit(&join(path, &i.to_string()), bound, f);
        }
    }
}

impl<V: Visit> Visit for BTreeMap<String, V> {
    fn visit(&mut self, path: &str, bound: Bound, f: &mut dyn FnMut(&mut dyn Slot)) {
        for (k, v) in self.iter_mut() {
            v.visit(&join(path, k), bound, f);
        }
    }
}

impl<V: Visit> Visit for Spanned<V> {
    fn visit(&mut self, path: &str, bound: Bound, f: &mut dyn FnMut(&mut dyn Slot)) {
        self.value.visit(path, bound, f);
    }
}

impl<V: Visit> Visit for Box<V> {
    fn visit(&mut self, path: &str, bound: Bound, f: &mut dyn FnMut(&mut dyn Slot)) {
        (**self).visit(path, bound, f);
    }
}

/// The one place a study key is declared besides its spec field: `field: BOUND` visits the
/// field as `<path>.field` with [`Bound`]`::BOUND`; the fields after `fixed` cannot vary.
/// The struct is destructured without `..`, so a new spec field that is not listed here
/// does not compile.
macro_rules! visit_fields {
    ($ty:ident { $($field:ident: $bound:ident),* $(,)? } $(fixed { $($fixed:ident),* $(,)? })?) => {
        impl Visit for $ty {
            fn visit(&mut self, path: &str, _: Bound, f: &mut dyn FnMut(&mut dyn Slot)) {
                let $ty { $($field,)* $($($fixed: _,)*)? } = self;
                $( $field.visit(&join(path, stringify!($field)), Bound::$bound, f); )*
            }
        }
    };
}

visit_fields!(SolverSpec {
    dt: DT,
    integrator: NONE
} fixed { series_every });
visit_fields!(StructureSpec {
    length: LENGTH,
    modes: NONE,
    points: NONE,
    uk_na: NONE,
    surface: NONE
});
visit_fields!(UkNaSpec {
    k1: K1,
    k2: K2,
    k3: K3,
    k4: K4
});
visit_fields!(SineSpec {
    acceleration: ACCELERATION,
    frequency: FREQUENCY,
    phase: NONE
});
visit_fields!(ModeSpec { mass: MASS, frequency: FREQUENCY, damping: MODAL_DAMPING } fixed { shape });
visit_fields!(CohortSpec {
    mass: MASS,
    height: HEIGHT,
    step_frequency: STEP_FREQUENCY,
    speed: SPEED,
    step_length: STEP_LENGTH,
    model: NONE,
    dlf: NONE,
    dlf_phases: NONE,
} fixed { pacing });
visit_fields!(SmdSpec {
    parameters: NONE,
    mass: MASS,
    stiffness: STIFFNESS,
    damping: SMD_DAMPING,
    damping_ratio: DAMPING_RATIO,
    natural_frequency: NATURAL_FREQUENCY,
});
visit_fields!(BipedalSpec {
    dof: DOF,
    rest_length: REST_LENGTH,
    leg_stiffness: LEG_STIFFNESS,
    damping_ratio: DAMPING_RATIO,
    attack_angle: ATTACK_ANGLE,
    vertical_velocity: NONE,
    forward_velocity: NONE,
    energy: NONE,
    foot_placement: NONE,
    initial_conditions: NONE,
    law: NONE,
});
visit_fields!(ScenarioSpec {
    duration: DURATION,
    tail: TAIL,
    transient: TRANSIENT,
    pedestrians: NONE,
    guideline: NONE,
} fixed { name, structure, record });
visit_fields!(GuidelineSpec {
    procedure: NONE,
    class: NONE,
    width: WIDTH,
    load: NONE,
    comfort: NONE,
    k: GUIDELINE_K,
    gamma: GUIDELINE_GAMMA,
});
visit_fields!(PedestrianSpec { count: COUNT, group: NONE, enter_at: ENTER_AT, direction: NONE, stream: NONE } fixed { cohort });
visit_fields!(StreamSpec {
    density: DENSITY,
    class: NONE,
    flow: FLOW,
    width: WIDTH,
    duration: DURATION
});

impl Visit for SurfaceSpec {
    fn visit(&mut self, path: &str, _: Bound, f: &mut dyn FnMut(&mut dyn Slot)) {
        if let SurfaceSpec::Sine(s) = self {
            s.visit(&join(path, "sine"), Bound::NONE, f);
        }
    }
}

impl Visit for ModelSpec {
    fn visit(&mut self, path: &str, _: Bound, f: &mut dyn FnMut(&mut dyn Slot)) {
        match self {
            ModelSpec::MovingForce(_) => {}
            ModelSpec::Smd(s) => s.visit(&join(path, "smd"), Bound::NONE, f),
            ModelSpec::Bipedal(b) => b.visit(&join(path, "bipedal"), Bound::NONE, f),
        }
    }
}

impl Visit for DlfSpec {
    fn visit(&mut self, path: &str, _: Bound, f: &mut dyn FnMut(&mut dyn Slot)) {
        match self {
            DlfSpec::Values(v) => v.visit(path, Bound::NONE, f),
            DlfSpec::Law(l) => l.visit(&join(path, "law"), Bound::NONE, f),
        }
    }
}

impl Visit for StudySpec {
    fn visit(&mut self, _path: &str, _: Bound, f: &mut dyn FnMut(&mut dyn Slot)) {
        let StudySpec {
            solver,
            structures,
            cohorts,
            scenarios,
            study: _,
            description: _,
            seed: _,
            monte_carlo: _,
            cases: _,
            correlations: _,
            expect: _,
            calibrate: _,
            derived: _,
            records: _,
        } = self;
        solver.visit("solver", Bound::NONE, f);
        structures.visit("structures", Bound::NONE, f);
        cohorts.visit("cohorts", Bound::NONE, f);
        // Scenarios are addressed by name: `scenarios.<name>.duration`.
        for s in scenarios.iter_mut() {
            let path = join("scenarios", &s.name.value);
            s.visit(&path, Bound::NONE, f);
        }
    }
}

//! Walking every [`Param`] of a study with its dotted key path, so that grid axes, case
//! columns and validation can address any scalar by the path the user writes
//! (e.g. `cohorts.ts1.model.bipedal.damping_ratio`).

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
    /// Call `f` on every param below `path`, after recording its path.
    fn visit(&mut self, path: &str, f: &mut dyn FnMut(&mut dyn Slot));
}

fn join(path: &str, key: &str) -> String {
    if path.is_empty() {
        key.to_string()
    } else {
        format!("{path}.{key}")
    }
}

impl<T: ParamValue> Visit for Param<T> {
    fn visit(&mut self, path: &str, f: &mut dyn FnMut(&mut dyn Slot)) {
        self.path = path.to_string();
        f(self);
    }
}

impl<V: Visit> Visit for Option<V> {
    fn visit(&mut self, path: &str, f: &mut dyn FnMut(&mut dyn Slot)) {
        if let Some(v) = self {
            v.visit(path, f);
        }
    }
}

impl<V: Visit> Visit for Vec<V> {
    fn visit(&mut self, path: &str, f: &mut dyn FnMut(&mut dyn Slot)) {
        for (i, v) in self.iter_mut().enumerate() {
            v.visit(&join(path, &i.to_string()), f);
        }
    }
}

impl<V: Visit> Visit for BTreeMap<String, V> {
    fn visit(&mut self, path: &str, f: &mut dyn FnMut(&mut dyn Slot)) {
        for (k, v) in self.iter_mut() {
            v.visit(&join(path, k), f);
        }
    }
}

impl<V: Visit> Visit for Spanned<V> {
    fn visit(&mut self, path: &str, f: &mut dyn FnMut(&mut dyn Slot)) {
        self.value.visit(path, f);
    }
}

impl<V: Visit> Visit for Box<V> {
    fn visit(&mut self, path: &str, f: &mut dyn FnMut(&mut dyn Slot)) {
        (**self).visit(path, f);
    }
}

macro_rules! visit_fields {
    ($ty:ty; $($field:ident),*) => {
        impl Visit for $ty {
            fn visit(&mut self, path: &str, f: &mut dyn FnMut(&mut dyn Slot)) {
                $( self.$field.visit(&join(path, stringify!($field)), f); )*
            }
        }
    };
}

visit_fields!(SolverSpec; dt, integrator);
visit_fields!(StructureSpec; length, modes, points, uk_na, surface);
visit_fields!(UkNaSpec; k1, k2, k3, k4);
visit_fields!(SineSpec; acceleration, frequency, phase);
visit_fields!(ModeSpec; mass, frequency, damping);
visit_fields!(CohortSpec; mass, height, step_frequency, speed, step_length, model, dlf, dlf_phases);
visit_fields!(SmdSpec; parameters, mass, stiffness, damping, damping_ratio, natural_frequency);
visit_fields!(BipedalSpec; dof, rest_length, leg_stiffness, damping_ratio, attack_angle,
    vertical_velocity, forward_velocity, energy, foot_placement, initial_conditions, law);
visit_fields!(PedestrianSpec; count, group, enter_at, stream);
visit_fields!(StreamSpec; density, class, flow, width, duration);

impl Visit for SurfaceSpec {
    fn visit(&mut self, path: &str, f: &mut dyn FnMut(&mut dyn Slot)) {
        if let SurfaceSpec::Sine(s) = self {
            s.visit(&join(path, "sine"), f);
        }
    }
}

impl Visit for ModelSpec {
    fn visit(&mut self, path: &str, f: &mut dyn FnMut(&mut dyn Slot)) {
        match self {
            ModelSpec::MovingForce(_) => {}
            ModelSpec::Smd(s) => s.visit(&join(path, "smd"), f),
            ModelSpec::Bipedal(b) => b.visit(&join(path, "bipedal"), f),
        }
    }
}

impl Visit for DlfSpec {
    fn visit(&mut self, path: &str, f: &mut dyn FnMut(&mut dyn Slot)) {
        match self {
            DlfSpec::Values(v) => v.visit(path, f),
            DlfSpec::Law(l) => l.visit(&join(path, "law"), f),
        }
    }
}

impl Visit for StudySpec {
    fn visit(&mut self, _path: &str, f: &mut dyn FnMut(&mut dyn Slot)) {
        self.solver.visit("solver", f);
        self.structures.visit("structures", f);
        self.cohorts.visit("cohorts", f);
        // Scenarios are addressed by name: `scenarios.<name>.duration`.
        for s in self.scenarios.iter_mut() {
            let p = join("scenarios", &s.name.value);
            s.duration.visit(&join(&p, "duration"), f);
            s.tail.visit(&join(&p, "tail"), f);
            s.transient.visit(&join(&p, "transient"), f);
            s.pedestrians.visit(&join(&p, "pedestrians"), f);
        }
    }
}

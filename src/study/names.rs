//! The named choices of a study file (integrators, foot placement, initial conditions,
//! groups, laws, SMD sets, traffic classes), each with one table of names: parsing, the JSON
//! Schema's `enum`, the output columns and the "known:" help all read that table, so the
//! study holds typed values and the builder never matches strings.

use super::param::{Cell, ParamValue};
use crate::guideline::{Class, Procedure, UkNaLoad};
use crate::metrics::structural::ComfortClass;
use crate::pedestrian::bipedal::{FootPlacement, laws::Law};
use crate::pedestrian::crowd;
use crate::pedestrian::linear::{DlfLaw, SmdLaw};
use crate::solver::bipedal::{GaitIntegrator, InitialConditions};
use crate::solver::modal::Integrator;
use crate::structure::Direction;
use std::fmt;

/// A choice written in a study file by name.
pub trait Named: Copy + PartialEq + fmt::Debug + 'static {
    /// Every choice, in the order the help lists them.
    fn all() -> Vec<Self>;
    /// Its study-file name.
    fn name(self) -> &'static str;

    /// Every study-file name, in table order.
    fn names() -> Vec<&'static str> {
        Self::all().into_iter().map(Self::name).collect()
    }

    /// The choice called `name`; an unknown name lists the known ones.
    fn from_name(name: &str) -> Result<Self, String> {
        Self::all()
            .into_iter()
            .find(|v| v.name() == name)
            .ok_or_else(|| {
                format!(
                    "unknown name `{name}` (known: {})",
                    Self::names().join(", ")
                )
            })
    }
}

/// Implements [`Named`] from a table `Variant => "name"` (a `match`, so the compiler checks
/// that every variant has a name).
macro_rules! named_table {
    ($ty:ty; $($variant:path => $name:literal),+ $(,)?) => {
        impl Named for $ty {
            fn all() -> Vec<Self> {
                vec![$($variant),+]
            }
            fn name(self) -> &'static str {
                match self {
                    $($variant => $name),+
                }
            }
        }
    };
}

/// Makes a [`Named`] type a study value: parsed from its name, an `enum` in the JSON
/// Schema, its name in output columns.
macro_rules! named_value {
    ($ty:ty, $schema:literal, $doc:literal) => {
        impl<'de> serde::Deserialize<'de> for $ty {
            fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                let name = <String as serde::Deserialize>::deserialize(d)?;
                <$ty as Named>::from_name(&name).map_err(serde::de::Error::custom)
            }
        }

        impl schemars::JsonSchema for $ty {
            fn schema_name() -> std::borrow::Cow<'static, str> {
                $schema.into()
            }
            fn json_schema(_: &mut schemars::SchemaGenerator) -> schemars::Schema {
                schemars::json_schema!({
                    "description": $doc,
                    "type": "string",
                    "enum": <$ty as Named>::names()
                })
            }
        }

        impl ParamValue for $ty {
            fn from_f64(_: f64) -> Option<Self> {
                None
            }
            fn cell(&self) -> Cell {
                Cell::Str(Named::name(*self).into())
            }
        }
    };
}

/// `solver.integrator`: one key for both solvers; [`Scheme::modal`] and [`Scheme::gait`] say
/// which schemes each takes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scheme {
    /// Classical RK4 (every model).
    Rk4,
    /// Exact oscillator propagators (MF/SMD runs).
    Exact,
    /// Adams–Bashforth 4 between gait events (bipedal runs).
    Ab4,
    /// Exact oscillator propagators with the load and the SMD coupling held quadratic over the
    /// step (MF/SMD runs).
    ExactQuadratic,
}

named_table!(Scheme; Scheme::Rk4 => "rk4", Scheme::Exact => "exact", Scheme::Ab4 => "ab4",
    Scheme::ExactQuadratic => "exact_quadratic");
named_value!(Scheme, "Integrator", "Time-stepping scheme");

impl Scheme {
    /// The MF/SMD scheme, if this one applies to their linear system.
    pub fn modal(self) -> Option<Integrator> {
        match self {
            Scheme::Rk4 => Some(Integrator::Rk4),
            Scheme::Exact => Some(Integrator::Exact),
            Scheme::ExactQuadratic => Some(Integrator::ExactQuadratic),
            Scheme::Ab4 => None,
        }
    }

    /// The bipedal scheme, if this one applies to gaits.
    pub fn gait(self) -> Option<GaitIntegrator> {
        match self {
            Scheme::Rk4 => Some(GaitIntegrator::Rk4),
            Scheme::Ab4 => Some(GaitIntegrator::Ab4),
            Scheme::Exact | Scheme::ExactQuadratic => None,
        }
    }
}

named_table!(FootPlacement;
    FootPlacement::FixedStepLength => "fixed_step_length",
    FootPlacement::FixedAttackAngle => "fixed_attack_angle");
named_value!(
    FootPlacement,
    "FootPlacement",
    "How the next foot point is chosen (Fig. 18)"
);

named_table!(InitialConditions;
    InitialConditions::Given => "given",
    InitialConditions::Converged => "converge");
named_value!(
    InitialConditions,
    "InitialConditions",
    "`given` state, or `converge`: walk on rigid ground until the touch-down state repeats"
);

/// How the `count` pedestrians of a group walk together.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Grouping {
    /// In step: one load N·F(t) (the UK NA groups, Sec. 4.1.1.2).
    Synchronised,
    /// Each with its own phase, uniform on [0, 2π).
    RandomPhase,
}

named_table!(Grouping;
    Grouping::Synchronised => "synchronised",
    Grouping::RandomPhase => "random_phase");
named_value!(
    Grouping,
    "Group",
    "How the `count` pedestrians of a group walk together"
);

named_table!(Direction;
    Direction::Forward => "forward",
    Direction::Backward => "backward");
named_value!(
    Direction,
    "Direction",
    "The end a pedestrian enters at: `forward` (x = 0, towards +x) or `backward` (x = L, towards 0)"
);

named_table!(Law;
    Law::Ruiz2021 => "ruiz-2021",
    Law::Ruiz2022 => "ruiz-2022",
    Law::Ruiz2023 => "ruiz-2023",
    Law::Lin2023 => "lin-2023");
named_value!(Law, "BipedalLaw", "Bipedal parameter law (Tables 14–16)");

impl Named for DlfLaw {
    fn all() -> Vec<Self> {
        DlfLaw::ALL.to_vec()
    }
    fn name(self) -> &'static str {
        DlfLaw::name(self)
    }
}
named_value!(DlfLaw, "DlfLaw", "DLF law of Table 10");

/// A [`Named`] study value over a list of names kept by a model module (the list is the
/// table).
macro_rules! named_list {
    ($(#[$doc:meta])* $ty:ident = $list:expr, $schema:literal, $desc:literal) => {
        $(#[$doc])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq)]
        pub struct $ty(&'static str);

        impl Named for $ty {
            fn all() -> Vec<Self> {
                $list.map($ty).to_vec()
            }
            fn name(self) -> &'static str {
                self.0
            }
        }
        named_value!($ty, $schema, $desc);
    };
}

named_list!(
    /// A named SMD parameter set of Tables 12–13 (the names of [`SmdLaw::NAMES`]); the
    /// ranged sets take their ξ_p and f_np when the body is built.
    SmdSet = SmdLaw::NAMES,
    "SmdSet",
    "Named SMD parameter set (Tables 12–13)"
);

named_list!(
    /// A traffic class of Tables 3–5 (the names of [`crowd::CLASSES`]).
    TrafficClass = crowd::CLASSES,
    "TrafficClass",
    "Traffic class (Tables 3–5)"
);

impl TrafficClass {
    /// The class's crowd density, persons/m².
    pub fn density_per_m2(self) -> f64 {
        crowd::class_density(self.0).expect("every name of crowd::CLASSES has a density")
    }
}

named_table!(Procedure;
    Procedure::Hivoss2008 => "hivoss-2008",
    Procedure::Setra2006 => "setra-2006",
    Procedure::UkNa2008 => "uk-na-2008");
named_value!(
    Procedure,
    "Procedure",
    "Design guideline: hivoss-2008, setra-2006, uk-na-2008"
);

named_table!(Class;
    Class::Tc1 => "tc1", Class::Tc2 => "tc2", Class::Tc3 => "tc3", Class::Tc4 => "tc4",
    Class::Tc5 => "tc5", Class::I => "i", Class::Ii => "ii", Class::Iii => "iii",
    Class::Iv => "iv", Class::A => "a", Class::B => "b", Class::C => "c", Class::D => "d");
named_value!(
    Class,
    "GuidelineClass",
    "Class of the procedure: HiVoSS tc1–tc5 (Table 3), Sétra i–iv (Table 5), UK NA a–d (Table NA.7)"
);

named_table!(UkNaLoad;
    UkNaLoad::Crowd => "crowd",
    UkNaLoad::Walkers => "walkers",
    UkNaLoad::Joggers => "joggers");
named_value!(
    UkNaLoad,
    "UkNaLoad",
    "UK NA load case: crowd, walkers or joggers"
);

named_table!(ComfortClass;
    ComfortClass::Cl1 => "cl1",
    ComfortClass::Cl2 => "cl2",
    ComfortClass::Cl3 => "cl3",
    ComfortClass::Cl4 => "cl4");
named_value!(
    ComfortClass,
    "ComfortClass",
    "Comfort class of Table 6 whose upper bound a HiVoSS/Sétra verdict compares with"
);

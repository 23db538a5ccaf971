//! The `derived:` columns of a run's `runs/` row ([`crate::study::derived`]): each metric's
//! inputs found by position once per study, its value computed after the run's metrics.

use crate::output::{Cells, Value};
use crate::study::derived::{Derived, Input};
use std::collections::HashMap;

/// Where an input of a derived metric sits: a `runs/` column, or a column of a pedestrian row.
#[derive(Clone, Copy, Debug)]
enum Position {
    Run(usize),
    Pedestrian(usize),
}

/// The study's derived metrics with the positions of their columns and inputs.
#[derive(Debug, Default)]
pub(super) struct DerivedColumns {
    items: Vec<(usize, Derived, Vec<Option<Position>>)>,
}

impl DerivedColumns {
    /// Lay out `derived` against the `runs/` columns `index` and the pedestrian columns that
    /// `pedestrian_column` finds by name.
    pub(super) fn new(
        derived: Vec<Derived>,
        index: &HashMap<String, usize>,
        pedestrian_column: impl Fn(&str) -> Option<usize>,
    ) -> Self {
        let items = derived
            .into_iter()
            .filter_map(|d| {
                let at = *index.get(&d.name)?;
                let inputs = d
                    .inputs
                    .iter()
                    .map(|i| match i {
                        Input::Run(n) => index.get(n).map(|&p| Position::Run(p)),
                        Input::Pedestrian(n) => pedestrian_column(n).map(Position::Pedestrian),
                    })
                    .collect();
                Some((at, d, inputs))
            })
            .collect();
        DerivedColumns { items }
    }

    /// Fill each derived column of `row` from the row and the run's `pedestrians` rows; a
    /// metric with a missing input or no finite value stays null.
    pub(super) fn fill(&self, row: &mut Cells, pedestrians: &[Cells]) {
        for (at, d, positions) in &self.items {
            let ped = d.pedestrian.and_then(|p| pedestrians.get(p as usize));
            let value = d.eval(|k| match positions[k]? {
                Position::Run(p) => row.get(p).and_then(Value::as_f64),
                Position::Pedestrian(p) => ped?.get(p).and_then(Value::as_f64),
            });
            if let Some(v) = value {
                row.set(*at, Value::F64(v));
            }
        }
    }
}

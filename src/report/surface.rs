//! Walkers on a moving surface (thesis Figs. 79–85): the touch-down phase and DLF1 of each
//! walker against the grid axes of its runs (e.g. the surface phase at the first touch-down
//! and the platform's acceleration amplitude).

use super::chart::{Chart, Line};
use super::data::{self, Coord, SurfaceWalker};
use super::sections::positions;
use super::{Figures, Section};
use std::collections::BTreeSet;

/// The axes to plot against: the surface phases (`….surface.<motion>.phase`, the x of Figs.
/// 79–85) if any axis is one, else every axis; of these the ones with at least two values
/// among the walkers' runs, in order of appearance; the scenarios (as categories) when none.
fn axes(walkers: &[SurfaceWalker]) -> Vec<String> {
    let mut seen: Vec<String> = Vec::new();
    for w in walkers {
        for (a, _) in &w.group.axes {
            if !seen.contains(a) {
                seen.push(a.clone());
            }
        }
    }
    seen.retain(|a| {
        let values: BTreeSet<String> = walkers
            .iter()
            .filter_map(|w| w.group.at(a).map(|c| c.text()))
            .collect();
        values.len() > 1
    });
    let phase = |a: &String| a.contains(".surface.") && a.ends_with(".phase");
    if seen.iter().any(phase) {
        seen.retain(phase);
    }
    if seen.is_empty() {
        seen.push(data::SCENARIO.to_string());
    }
    seen
}

/// The x label of `axis`, with the unit and meaning of a surface phase or amplitude.
fn x_label(axis: &str) -> String {
    if axis.ends_with(".phase") {
        format!("surface phase at the first touch-down, {axis} (°)")
    } else if axis.ends_with(".acceleration") {
        format!("{axis} (m/s²)")
    } else {
        axis.to_string()
    }
}

/// The plotted columns: name, axis label, and what the caption says of it.
const COLUMNS: [(&str, &str, &str); 2] = [
    (
        "td_phase",
        "td_phase (°)",
        "the circular mean of the surface phase at the steady touch-downs, degrees: 0° the surface at its mean position moving up, 90° at its top, 180° moving down, 270° at its bottom. As in Figs. 79–80, against the surface phase at the first touch-down a phase that stays where it started lies on the diagonal and a phase that locks lies on a level line",
    ),
    (
        "dlf1",
        "dlf1",
        "the first-harmonic DLF of the walker's vertical GRF on the moving surface, as in Figs. 83–85",
    ),
];

/// TD phase and DLF1 of every walker on a moving (or coupled) surface against each axis, one
/// colour per scenario (and cohort and other axes' values), as points: a phase wraps at 360°.
pub(super) fn surface(
    dir: &std::path::Path,
    keys: &[String],
    figs: &mut Figures,
) -> Result<Section, String> {
    let mut s = Section {
        title: "TD phase on moving surfaces".into(),
        ..Section::default()
    };
    let walkers = data::surface_walkers(dir, keys)?;
    if walkers.is_empty() {
        return Ok(s);
    }
    // The cohort goes into the legend only where a scenario has several.
    let cohorts: BTreeSet<(&str, &str)> = walkers
        .iter()
        .map(|w| (w.group.scenario.as_str(), w.cohort.as_str()))
        .collect();
    let several = |sc: &str| cohorts.iter().filter(|c| c.0 == sc).count() > 1;
    for axis in axes(&walkers) {
        let coords: Vec<Option<Coord>> = walkers.iter().map(|w| w.group.at(&axis)).collect();
        let (xs, categories) = positions(&coords);
        for (column, y_label, meaning) in COLUMNS {
            let mut lines: Vec<Line> = Vec::new();
            for (w, x) in walkers.iter().zip(&xs) {
                let y = if column == "td_phase" {
                    Some(w.td_phase)
                } else {
                    w.dlf1
                };
                let (Some(x), Some(y)) = (x, y) else {
                    continue;
                };
                let mut label = w.group.label(Some(&axis));
                if several(&w.group.scenario) {
                    label = format!("{label} {}", w.cohort);
                }
                if label.is_empty() {
                    label = column.to_string();
                }
                match lines.iter_mut().find(|l| l.label == label) {
                    Some(l) => l.points.push((*x, y)),
                    None => lines.push(Line {
                        label,
                        points: vec![(*x, y)],
                        line: false,
                        markers: true,
                    }),
                }
            }
            if lines.is_empty() {
                continue;
            }
            let n: usize = lines.iter().map(|l| l.points.len()).sum();
            let against = if axis == data::SCENARIO {
                "the scenario".to_string()
            } else {
                format!("the grid axis {axis} (runs/, joined by run_id)")
            };
            let chart = Chart {
                title: format!("{column} against {axis}"),
                x_label: x_label(&axis),
                y_label: y_label.into(),
                lines,
                categories: categories.clone(),
                y_from_zero: true,
                ..Chart::default()
            };
            figs.add(
                &mut s,
                format!("surface-{column}-{axis}"),
                chart,
                format!(
                    "pedestrians/: column {column} of the {n} walker(s) on a moving or coupled surface (the rows with a td_phase) against {against}, one point per walker, one colour per scenario, cohort and other axes' values. {column}: {meaning}."
                ),
            )?;
        }
    }
    Ok(s)
}

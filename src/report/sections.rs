//! The sections of a report, each chosen from what the dataset holds.

use super::chart::{Chart, Line, Mark};
use super::data::{self, Coord, Group, SummaryRow};
use super::{BINS, Figures, MAX_POINTS, Section, escape};
use crate::output::summary::{COMFORT_LIMITS_MPS2, quantile};
use crate::study::Study;
use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write as _;
use std::path::Path;

/// What the page shows only with the study file at hand.
pub(super) const NEEDS_STUDY: &str =
    "the study's description, the expectations and the shaded on-structure window";

/// Header: the manifest's provenance and run counts (and, without the study file, what is
/// left out and why).
pub(super) fn header(m: &serde_json::Value, study: &Result<Study, String>) -> Section {
    let s = |k: &str| m[k].as_str().unwrap_or("-").to_string();
    let n = |k: &str| m[k].as_f64();
    let runs = n("runs").unwrap_or(0.0);
    let failed = n("failed").unwrap_or(0.0);
    let mut body = String::new();
    match study {
        Ok(st) => {
            if let Some(d) = st.spec.description.as_deref() {
                let _ = writeln!(body, "<p>{}</p>", escape(d.trim()));
            }
        }
        Err(why) => {
            let _ = writeln!(
                body,
                "<p class=\"note\">Left out: {NEEDS_STUDY}, because {}.</p>",
                escape(why)
            );
        }
    }
    let rows = [
        ("study", s("study")),
        ("study file", s("study_file")),
        ("study SHA-256", s("study_sha256")),
        ("stride version", s("stride_version")),
        ("seed", m["seed"].to_string()),
        ("runs", format!("{} ok, {} failed", runs - failed, failed)),
        (
            "wall time",
            n("wall_time_s").map_or("-".into(), |t| format!("{t:.2} s")),
        ),
        (
            "peak memory",
            n("peak_rss_mb").map_or("-".into(), |t| format!("{t:.0} MB")),
        ),
    ];
    body += "<table class=\"header\">\n";
    for (k, v) in rows {
        let _ = writeln!(body, "<tr><th>{k}</th><td>{}</td></tr>", escape(&v));
    }
    body += "</table>\n";
    Section {
        title: "Study".into(),
        body,
        figures: Vec::new(),
    }
}

/// The `stride check` table, when the study file is at hand and has `expect:` entries.
pub(super) fn expectations(dir: &Path, study: &Result<Study, String>) -> Result<Section, String> {
    let mut s = Section {
        title: "Expectations (stride check)".into(),
        ..Section::default()
    };
    let study = match study {
        Ok(st) if st.spec.expect.is_empty() => return Ok(s),
        Ok(st) => st,
        Err(why) => {
            s.body = format!(
                "<p class=\"note\">Expectations not compared: {}.</p>\n",
                escape(why)
            );
            return Ok(s);
        }
    };
    let rows = super::compare(dir, study)?;
    let met = rows.iter().filter(|r| r.pass).count();
    let _ = writeln!(
        s.body,
        "<p>{met} of {} expectation(s) met. <i>got</i> is the mean over the <i>n</i> matching ok runs.</p>",
        rows.len()
    );
    s.body += "<table class=\"expect\">\n<tr><th>pass</th><th>scenario</th><th>selection</th><th>metric</th><th>expected</th><th>got</th><th>n</th><th>tolerance</th><th>source</th></tr>\n";
    for r in &rows {
        let _ = writeln!(
            s.body,
            "<tr class=\"{}\"><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td class=\"n\">{:.4}</td><td class=\"n\">{}</td><td class=\"n\">{}</td><td>{}</td><td>{}</td></tr>",
            if r.pass { "ok" } else { "miss" },
            if r.pass { "ok" } else { "MISS" },
            escape(&r.scenario),
            escape(&r.selection),
            escape(&r.metric),
            r.expected,
            r.got.map_or("-".into(), |g| format!("{g:.4}")),
            r.n,
            escape(&r.tolerance),
            escape(&r.source)
        );
    }
    s.body += "</table>\n";
    Ok(s)
}

/// Axis label and unit of a metric column.
fn metric_label(metric: &str) -> String {
    let unit = if metric.starts_with("a_") {
        " (m/s²)"
    } else {
        ""
    };
    format!("{metric}{unit}")
}

/// Structure metrics (`a_max_*`, `a_rms_*`) in the summary, in order of first appearance.
fn structure_metrics(rows: &[SummaryRow]) -> Vec<String> {
    let mut seen = Vec::new();
    for r in rows {
        if r.metric.starts_with("a_") && !seen.contains(&r.metric) {
            seen.push(r.metric.clone());
        }
    }
    seen
}

/// Axes of the summary groups (names without the scenario prefix), in order of appearance,
/// and the cases ([`data::CASE`]) if there are any.
fn axes(rows: &[SummaryRow]) -> Vec<String> {
    let mut seen = Vec::new();
    if rows.iter().any(|r| r.group.case.is_some()) {
        seen.push(data::CASE.to_string());
    } else if rows.iter().all(|r| r.group.axes.is_empty()) {
        seen.push(data::SCENARIO.to_string());
    }
    for r in rows {
        for (a, _) in &r.group.axes {
            if !seen.contains(a) {
                seen.push(a.clone());
            }
        }
    }
    seen
}

/// The x position of each coordinate on one axis: numbers as they are; labels as 0, 1, … in
/// order of appearance, with their names.
pub(super) fn positions(coords: &[Option<Coord>]) -> (Vec<Option<f64>>, Option<Vec<String>>) {
    if coords.iter().flatten().all(|c| matches!(c, Coord::Num(_))) {
        let xs = coords
            .iter()
            .map(|c| match c {
                Some(Coord::Num(v)) => Some(*v),
                _ => None,
            })
            .collect();
        return (xs, None);
    }
    let mut names: Vec<String> = Vec::new();
    for c in coords.iter().flatten() {
        if !names.contains(&c.text()) {
            names.push(c.text());
        }
    }
    let xs = coords
        .iter()
        .map(|c| {
            c.as_ref()
                .and_then(|c| names.iter().position(|n| *n == c.text()))
                .map(|i| i as f64)
        })
        .collect();
    (xs, Some(names))
}

/// Lines of `stat` of `rows` against `axis`, one per group with that axis left out.
fn lines_against(rows: &[&SummaryRow], axis: &str, stat: &str) -> (Vec<Line>, Option<Vec<String>>) {
    let coords: Vec<Option<Coord>> = rows.iter().map(|r| r.group.at(axis)).collect();
    let (xs, categories) = positions(&coords);
    let mut lines: Vec<(String, Vec<(f64, f64)>)> = Vec::new();
    for (r, x) in rows.iter().zip(xs) {
        let (Some(x), Some(y)) = (x, r.stats.get(stat)) else {
            continue;
        };
        let label = r.group.label(Some(axis));
        match lines.iter_mut().find(|(l, _)| *l == label) {
            Some((_, pts)) => pts.push((x, *y)),
            None => lines.push((label, vec![(x, *y)])),
        }
    }
    let lines = lines
        .into_iter()
        .map(|(label, mut points)| {
            points.sort_by(|a, b| a.0.total_cmp(&b.0));
            Line {
                label,
                points,
                line: true,
                markers: true,
            }
        })
        .collect();
    (lines, categories)
}

/// Every structure metric against every grid axis, one line per scenario (and case and other
/// axes' values); Monte Carlo groups plot their mean.
pub(super) fn grid(rows: &[SummaryRow], figs: &mut Figures) -> Result<Section, String> {
    let mut s = Section {
        title: "Metrics against the grid axes".into(),
        ..Section::default()
    };
    for axis in axes(rows) {
        for metric in structure_metrics(rows) {
            let sel: Vec<&SummaryRow> = rows
                .iter()
                .filter(|r| r.metric == metric && r.group.at(&axis).is_some())
                .collect();
            let distinct: BTreeSet<String> = sel
                .iter()
                .filter_map(|r| r.group.at(&axis).map(|c| c.text()))
                .collect();
            if distinct.len() < 2 {
                continue;
            }
            let pooled = sel.iter().any(|r| r.count > 1);
            let (mut lines, categories) = lines_against(&sel, &axis, "mean");
            if axis == data::SCENARIO {
                // One value per scenario: points, not a line across unrelated scenarios.
                for l in &mut lines {
                    l.line = false;
                    l.label = metric.clone();
                }
            }
            let chart = Chart {
                title: format!("{metric} against {axis}"),
                x_label: axis.clone(),
                y_label: metric_label(&metric),
                lines,
                categories,
                y_from_zero: true,
                ..Chart::default()
            };
            let against = match axis.as_str() {
                data::SCENARIO => "the scenario".to_string(),
                data::CASE => "the case (case_label)".to_string(),
                _ => format!("the grid axis {axis}"),
            };
            let per = if axis == data::SCENARIO {
                "point per scenario"
            } else if sel
                .iter()
                .any(|r| r.group.axes.len() > 1 || r.group.case.is_some())
            {
                "line per scenario, case and other axes' values"
            } else {
                "line per scenario"
            };
            let caption = format!(
                "summary.parquet: column mean of metric {metric} against {against}, one {per}.{}",
                if pooled {
                    " Each point is the mean over the group's Monte Carlo samples."
                } else {
                    ""
                }
            );
            figs.add(&mut s, format!("grid-{metric}-{axis}"), chart, caption)?;
        }
    }
    Ok(s)
}

/// The Table 6 bounds and the UK NA limit as marks, with the group's p95.
fn limit_marks(p95: Option<f64>, uk: Option<f64>) -> Vec<Mark> {
    let mut marks: Vec<Mark> = p95
        .map(|p| Mark {
            label: format!("p95 = {p:.3}"),
            x: p,
        })
        .into_iter()
        .collect();
    marks.extend(COMFORT_LIMITS_MPS2.map(|(_, l)| Mark {
        label: format!("Table 6 bound {l} m/s²"),
        x: l,
    }));
    marks.extend(uk.map(|l| Mark {
        label: format!("UK NA limit {l:.2} m/s²"),
        x: l,
    }));
    marks
}

/// Histogram bars of `values` (sorted) over their range.
fn histogram(sorted: &[f64]) -> Vec<(f64, f64, f64)> {
    let (lo, hi) = (sorted[0], sorted[sorted.len() - 1]);
    let width = if hi > lo {
        (hi - lo) / BINS as f64
    } else {
        1e-3
    };
    let mut counts = [0u64; BINS];
    for v in sorted {
        let b = (((v - lo) / width) as usize).min(BINS - 1);
        counts[b] += 1;
    }
    counts
        .iter()
        .enumerate()
        .filter(|(_, c)| **c > 0)
        .map(|(i, c)| {
            let x0 = lo + i as f64 * width;
            (x0, x0 + width, *c as f64)
        })
        .collect()
}

/// The empirical CDF of `sorted` at no more than [`MAX_POINTS`] points (quantiles spread
/// evenly in probability, ends included).
pub fn ecdf(sorted: &[f64]) -> Vec<(f64, f64)> {
    let n = sorted.len();
    if n <= MAX_POINTS {
        return sorted
            .iter()
            .enumerate()
            .map(|(i, v)| (*v, (i + 1) as f64 / n as f64))
            .collect();
    }
    (0..MAX_POINTS)
        .map(|k| {
            let q = k as f64 / (MAX_POINTS - 1) as f64;
            (quantile(sorted, q), q)
        })
        .collect()
}

/// Monte Carlo groups: histogram and empirical CDF of each peak metric with its p95, the
/// Table 6 bounds and the UK NA limit; the exceedance probabilities against each grid axis.
pub(super) fn monte_carlo(
    dir: &Path,
    rows: &[SummaryRow],
    keys: &[String],
    figs: &mut Figures,
) -> Result<Section, String> {
    let mut s = Section {
        title: "Monte Carlo".into(),
        ..Section::default()
    };
    let peaks: Vec<&SummaryRow> = rows
        .iter()
        .filter(|r| r.metric.starts_with("a_max_") && r.count > 1)
        .collect();
    if peaks.is_empty() {
        return Ok(s);
    }
    let mut groups: Vec<Group> = Vec::new();
    for r in &peaks {
        if !groups.contains(&r.group) {
            groups.push(r.group.clone());
        }
    }
    let metrics: Vec<String> =
        structure_metrics(&peaks.iter().map(|r| (*r).clone()).collect::<Vec<_>>());
    // Exceedances first: with many groups, the page cap leaves out distributions, not them.
    let stats: Vec<String> = {
        let mut v: Vec<String> = COMFORT_LIMITS_MPS2
            .iter()
            .map(|(n, _)| n.to_string())
            .collect();
        v.push("p_exceed_uk_na".into());
        v
    };
    for axis in axes(&peaks.iter().map(|r| (*r).clone()).collect::<Vec<_>>()) {
        for metric in &metrics {
            let sel: Vec<&SummaryRow> = peaks
                .iter()
                .copied()
                .filter(|r| r.metric == *metric && r.group.at(&axis).is_some())
                .collect();
            let mut lines = Vec::new();
            let mut categories = None;
            for stat in &stats {
                let (ls, c) = lines_against(&sel, &axis, stat);
                categories = c;
                lines.extend(ls.into_iter().map(|mut l| {
                    l.label = format!("{stat} {}", l.label);
                    l
                }));
            }
            if lines.is_empty() {
                continue;
            }
            let chart = Chart {
                title: format!("Exceedance of {metric} against {axis}"),
                x_label: axis.clone(),
                y_label: "probability".into(),
                lines,
                categories,
                y_from_zero: true,
                ..Chart::default()
            };
            figs.add(
                &mut s,
                format!("mc-exceed-{metric}-{axis}"),
                chart,
                format!(
                    "summary.parquet: columns {} of metric {metric} (the share of runs whose peak exceeds the Table 6 bounds 0.5, 1.0, 2.5 m/s² and the UK NA limit) against {axis}, one line per column and group.",
                    stats.join(", ")
                ),
            )?;
        }
    }
    let (samples, uk) = data::samples(dir, keys, &groups, &metrics)?;
    for ((metric, g), mut values) in samples {
        if values.len() < 2 {
            continue;
        }
        values.sort_by(f64::total_cmp);
        let group = &groups[g];
        let p95 = peaks
            .iter()
            .find(|r| r.metric == metric && r.group == *group)
            .and_then(|r| r.stats.get("p95").copied());
        let marks = limit_marks(p95, uk.get(&g).copied());
        let name = group.label(None);
        let n = values.len();
        let hist = Chart {
            title: format!("{metric}, {name}: histogram of {n} runs"),
            x_label: metric_label(&metric),
            y_label: "runs".into(),
            bars: histogram(&values),
            marks: marks.clone(),
            y_from_zero: true,
            ..Chart::default()
        };
        let marked = "its p95 (summary.parquet) and the Table 6 comfort bounds 0.5, 1.0 and 2.5 m/s² (and the UK NA limit, runs column uk_na_limit, where the structure has uk_na) marked";
        figs.add(
            &mut s,
            format!("mc-hist-{metric}-{name}"),
            hist,
            format!(
                "runs/: column {metric} of the {n} ok runs of group {name} in {BINS} equal bins, {marked}."
            ),
        )?;
        let cdf = Chart {
            title: format!("{metric}, {name}: empirical CDF"),
            x_label: metric_label(&metric),
            y_label: "P(peak ≤ x)".into(),
            lines: vec![Line {
                label: format!("{name} ({n} runs)"),
                points: ecdf(&values),
                line: true,
                markers: false,
            }],
            marks,
            y_from_zero: true,
            ..Chart::default()
        };
        figs.add(
            &mut s,
            format!("mc-cdf-{metric}-{name}"),
            cdf,
            format!(
                "runs/: empirical CDF of column {metric} over the {n} ok runs of group {name} (at most {MAX_POINTS} quantiles), {marked}."
            ),
        )?;
    }
    Ok(s)
}

/// Bipedal walkers: DLF1 against step frequency per cohort, and the gait validity counts.
pub(super) fn gait(dir: &Path, figs: &mut Figures) -> Result<Section, String> {
    let mut s = Section {
        title: "Gait (bipedal walkers)".into(),
        ..Section::default()
    };
    let rows = data::gait(dir)?;
    if rows.is_empty() {
        return Ok(s);
    }
    let mut counts: BTreeMap<(String, String), BTreeMap<String, u64>> = BTreeMap::new();
    let mut by_cohort: BTreeMap<String, Vec<(f64, f64)>> = BTreeMap::new();
    for g in &rows {
        let c = counts
            .entry((g.scenario.clone(), g.cohort.clone()))
            .or_default();
        *c.entry(g.status.clone()).or_default() += 1;
        let v = match g.valid {
            Some(true) => "gait valid",
            Some(false) => "gait not valid",
            None => "no gait figures",
        };
        *c.entry(v.into()).or_default() += 1;
        if let (Some(fs), Some(d)) = (g.fs, g.dlf1) {
            by_cohort.entry(g.cohort.clone()).or_default().push((fs, d));
        }
    }
    let columns: BTreeSet<String> = counts.values().flat_map(|c| c.keys().cloned()).collect();
    s.body += "<p>Walkers by outcome (pedestrians columns status and gait_valid, Fig. 38).</p>\n<table class=\"gait\">\n<tr><th>scenario</th><th>cohort</th>";
    for c in &columns {
        let _ = write!(s.body, "<th>{}</th>", escape(c));
    }
    s.body += "</tr>\n";
    for ((sc, co), c) in &counts {
        let _ = write!(s.body, "<tr><td>{}</td><td>{}</td>", escape(sc), escape(co));
        for k in &columns {
            let _ = write!(s.body, "<td class=\"n\">{}</td>", c.get(k).unwrap_or(&0));
        }
        s.body += "</tr>\n";
    }
    s.body += "</table>\n";
    if !by_cohort.is_empty() {
        let lines = by_cohort
            .into_iter()
            .map(|(cohort, points)| Line {
                label: cohort,
                points,
                line: false,
                markers: true,
            })
            .collect();
        let chart = Chart {
            title: "DLF1 against step frequency".into(),
            x_label: "f_s (Hz)".into(),
            y_label: "DLF1".into(),
            lines,
            ..Chart::default()
        };
        figs.add(
            &mut s,
            "gait-dlf1-fs".into(),
            chart,
            "pedestrians/: columns dlf1 against fs of every bipedal walker with gait figures, one colour per cohort.".into(),
        )?;
    }
    Ok(s)
}

/// The union of the intervals, merged where they overlap.
fn union(mut spans: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
    spans.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut out: Vec<(f64, f64)> = Vec::new();
    for (a, b) in spans {
        match out.last_mut() {
            Some(last) if a <= last.1 => last.1 = last.1.max(b),
            _ => out.push((a, b)),
        }
    }
    out
}

/// The kind of a series channel: (figure key, y label) for the channels plotted.
fn channel_kind(ch: &str) -> Option<(String, &'static str)> {
    if ch.starts_with("a_") && ch.ends_with("_mps2") {
        return Some((ch.to_string(), "acceleration (m/s²)"));
    }
    let (p, rest) = ch.split_once('_')?;
    if !p.starts_with('p') {
        return None;
    }
    match rest {
        "grf_right_n" | "grf_left_n" => Some((format!("{p}_grf"), "vertical GRF (N)")),
        "z_m" => Some((ch.to_string(), "CoM height (m)")),
        "energy_j" => Some((ch.to_string(), "body energy (J)")),
        _ => None,
    }
}

/// Recorded runs: acceleration at each point with the on-structure window shaded, GRF per
/// leg, CoM height and energy of each walker.
pub(super) fn recorded(
    dir: &Path,
    study: Option<&Study>,
    figs: &mut Figures,
) -> Result<Section, String> {
    let mut s = Section {
        title: "Recorded runs (series)".into(),
        ..Section::default()
    };
    let runs = data::recorded(dir)?;
    if runs.is_empty() {
        return Ok(s);
    }
    let ids: Vec<&str> = runs.iter().map(|r| r.run_id.as_str()).collect();
    let entries = data::entries(dir, &ids)?;
    let scenarios = data::scenarios_of(dir, &ids)?;
    let _ = writeln!(
        s.body,
        "<p>The first {} recorded run(s) of series/ (at most {}).</p>",
        runs.len(),
        data::MAX_RECORDED_RUNS
    );
    for run in &runs {
        let scenario = scenarios.get(&run.run_id).cloned().unwrap_or_default();
        let length = study.and_then(|st| {
            let sc = st
                .spec
                .scenarios
                .iter()
                .find(|sc| sc.name.value == scenario)?;
            let structure = st.spec.structures.get(&sc.structure.value)?;
            structure.length.as_ref()?.as_fixed().copied()
        });
        let window = match (length, entries.get(&run.run_id)) {
            (Some(l), Some(e)) => union(
                e.iter()
                    .filter(|(_, v)| *v > 0.0)
                    .map(|(at, v)| (*at, at + l / v))
                    .collect(),
            ),
            _ => Vec::new(),
        };
        let mut kinds: Vec<(String, &str, Vec<Line>)> = Vec::new();
        for (ch, points) in &run.channels {
            let Some((key, y_label)) = channel_kind(ch) else {
                continue;
            };
            let line = Line {
                label: ch.clone(),
                points: points.clone(),
                line: true,
                markers: false,
            };
            match kinds.iter_mut().find(|(k, _, _)| *k == key) {
                Some((_, _, lines)) => lines.push(line),
                None => kinds.push((key, y_label, vec![line])),
            }
        }
        for (key, y_label, lines) in kinds {
            let channels: Vec<String> = lines.iter().map(|l| l.label.clone()).collect();
            let shaded = key.starts_with("a_") && !window.is_empty();
            let chart = Chart {
                title: format!("{key}, run {} ({scenario})", run.run_id),
                x_label: "t (s)".into(),
                y_label: y_label.into(),
                lines,
                bands: if shaded { window.clone() } else { Vec::new() },
                band_label: "pedestrians on the structure".into(),
                ..Chart::default()
            };
            let caption = format!(
                "series/: channel(s) {} of run {} against t.{}",
                channels.join(", "),
                run.run_id,
                if shaded {
                    " Shaded: while pedestrians are on the structure (pedestrians columns enter_at and v, structure length), the window of the a_max and a_rms metrics."
                } else {
                    ""
                }
            );
            figs.add(
                &mut s,
                format!("series-{}-{key}", run.run_id),
                chart,
                caption,
            )?;
        }
    }
    Ok(s)
}

/// Most rows a result table shows on the page (the Parquet file holds them all).
pub const MAX_TABLE_ROWS: usize = 200;

/// A result table of the dataset as an HTML table, when the study wrote it: the guideline
/// verdicts (`verdicts.parquet`: each procedure's peak, limit and pass) or the calibration
/// (`calibration.parquet`: each target achieved beside its target), every column as written.
pub(super) fn result_table(dir: &Path, file: &str, title: &str) -> Result<Section, String> {
    let mut s = Section {
        title: title.into(),
        ..Section::default()
    };
    let path = dir.join(file);
    if !path.exists() {
        return Ok(s);
    }
    let t = crate::output::read_parquet(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let shown = t.len().min(MAX_TABLE_ROWS);
    let _ = writeln!(
        s.body,
        "<p>From <code>{}</code>: {} row(s){}.</p>",
        escape(file),
        t.len(),
        if shown < t.len() {
            format!(", the first {shown} shown")
        } else {
            String::new()
        }
    );
    s.body += "<table class=\"result\">\n<tr>";
    for name in t.names() {
        let _ = write!(s.body, "<th>{}</th>", escape(name));
    }
    s.body += "</tr>\n";
    for r in 0..shown {
        s.body += "<tr>";
        for name in t.names() {
            let cell = t.column(name).and_then(|c| c[r].as_ref());
            let text = match cell {
                None => "-".to_string(),
                Some(crate::output::Value::F64(v)) => format!("{v:.4}"),
                Some(crate::output::Value::U32(v)) => v.to_string(),
                Some(crate::output::Value::U64(v)) => v.to_string(),
                Some(crate::output::Value::Bool(v)) => v.to_string(),
                Some(crate::output::Value::Str(v)) => v.clone(),
            };
            let _ = write!(s.body, "<td>{}</td>", escape(&text));
        }
        s.body += "</tr>\n";
    }
    s.body += "</table>\n";
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ecdf_is_bounded_and_ends_at_one() {
        let v: Vec<f64> = (0..100_000).map(f64::from).collect();
        let c = ecdf(&v);
        assert_eq!(c.len(), MAX_POINTS);
        assert_eq!(c.last(), Some(&(99_999.0, 1.0)));
        assert_eq!(ecdf(&[1.0, 2.0]), vec![(1.0, 0.5), (2.0, 1.0)]);
        let h = histogram(&v);
        assert_eq!(h.iter().map(|b| b.2).sum::<f64>(), 100_000.0);
        assert_eq!(
            union(vec![(2.0, 3.0), (0.0, 1.0), (0.5, 1.5)]),
            vec![(0.0, 1.5), (2.0, 3.0)]
        );
    }
}

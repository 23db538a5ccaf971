//! `stride report` (issue 14): one self-contained HTML page per dataset. The plotted points
//! are read back out of the page's SVG and compared with `summary.parquet`.

use std::path::{Path, PathBuf};
use std::process::Command;
use stride::output::{Value, read_parquet};

fn stride(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_stride"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(args)
        .env_remove("SLURM_ARRAY_TASK_ID")
        .env_remove("JOB_COMPLETION_INDEX")
        .output()
        .unwrap()
}

fn ok(args: &[&str]) -> String {
    let o = stride(args);
    assert!(
        o.status.success(),
        "stride {args:?}: {}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// Run `study` (a path, or a file written from `text`) with `--report` into a fresh folder;
/// returns the dataset folder.
fn run_with_report(out: &Path, study: &Path, extra: &[&str]) -> PathBuf {
    run_with_report_as(out, study, extra, true)
}

/// [`run_with_report`], for a study whose runs may fail (`all_ok` false: exit 0 or 1, the
/// code of a run with failed runs, as a calibration's fallen candidates are).
fn run_with_report_as(out: &Path, study: &Path, extra: &[&str], all_ok: bool) -> PathBuf {
    let mut args = vec![
        "run",
        study.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--report",
    ];
    args.extend(extra);
    if all_ok {
        ok(&args);
    } else {
        let o = stride(&args);
        assert!(
            matches!(o.status.code(), Some(0 | 1)),
            "stride {args:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
    let name = std::fs::read_dir(out)
        .unwrap()
        .filter_map(|e| e.ok())
        .find(|e| e.path().join("manifest.json").exists())
        .expect("a dataset folder");
    name.path()
}

/// The value of attribute `name` in the tag text `tag`.
fn attr<'a>(tag: &'a str, name: &str) -> Option<&'a str> {
    let at = tag.find(&format!(" {name}=\""))? + name.len() + 3;
    Some(&tag[at..at + tag[at..].find('"')?])
}

fn pair(s: &str) -> (f64, f64) {
    let v: Vec<f64> = s.split(' ').map(|x| x.parse().unwrap()).collect();
    (v[0], v[1])
}

/// One `<figure>` of the page: its frame and the SVG between its tags.
struct Fig {
    x: (f64, f64),
    y: (f64, f64),
    px: (f64, f64),
    py: (f64, f64),
    svg: String,
}

fn figure(html: &str, id: &str) -> Fig {
    let start = html
        .find(&format!("<figure id=\"{id}\""))
        .unwrap_or_else(|| panic!("no figure {id}"));
    let tag = &html[start..start + html[start..].find('>').unwrap()];
    let end = start + html[start..].find("</figure>").unwrap();
    Fig {
        x: pair(attr(tag, "data-x").unwrap()),
        y: pair(attr(tag, "data-y").unwrap()),
        px: pair(attr(tag, "data-px").unwrap()),
        py: pair(attr(tag, "data-py").unwrap()),
        svg: html[start..end].to_string(),
    }
}

/// Every `<tag …/>` of `svg`.
fn tags<'a>(svg: &'a str, tag: &str) -> Vec<&'a str> {
    svg.match_indices(&format!("<{tag} "))
        .map(|(i, _)| &svg[i..i + svg[i..].find('>').unwrap()])
        .collect()
}

/// The trimmed contents of every `<text>` of `svg`.
fn texts(svg: &str) -> Vec<&str> {
    svg.split("<text ")
        .skip(1)
        .filter_map(|t| Some(t[t.find('>')? + 1..t.find("</text>")?].trim()))
        .collect()
}

impl Fig {
    /// Marker centres in data units, with their fill colour.
    fn markers(&self) -> Vec<(f64, f64, String)> {
        tags(&self.svg, "circle")
            .into_iter()
            .map(|c| {
                let cx: f64 = attr(c, "cx").unwrap().parse().unwrap();
                let cy: f64 = attr(c, "cy").unwrap().parse().unwrap();
                let (x, y) = self.data(cx, cy);
                (x, y, attr(c, "fill").unwrap().to_string())
            })
            .collect()
    }

    fn data(&self, px: f64, py: f64) -> (f64, f64) {
        let x = self.x.0 + (px - self.px.0) / (self.px.1 - self.px.0) * (self.x.1 - self.x.0);
        let y = self.y.0 + (py - self.py.0) / (self.py.1 - self.py.0) * (self.y.1 - self.y.0);
        (x, y)
    }

    /// Data units of one pixel on each axis.
    fn pixel(&self) -> (f64, f64) {
        (
            (self.x.1 - self.x.0) / (self.px.1 - self.px.0).abs(),
            (self.y.1 - self.y.0) / (self.py.1 - self.py.0).abs(),
        )
    }
}

fn no_url(html: &str) {
    assert!(
        !html.contains("http://") && !html.contains("https://"),
        "the page references a URL"
    );
}

/// Fig. 45: the page's a_max_p16 figure plots the eight peaks of summary.parquet (MF and SMD
/// at N = 2, 4, 8, 16), one line (one colour) per scenario; the header and the check table are
/// there; the page holds no URL.
#[test]
fn fig45_points_are_the_summary_peaks() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = run_with_report(tmp.path(), Path::new("studies/zlotnicka-group.yaml"), &[]);
    let html = std::fs::read_to_string(dir.join("report.html")).unwrap();
    no_url(&html);
    let manifest = std::fs::read_to_string(dir.join("manifest.json")).unwrap();
    let sha = manifest
        .split("\"study_sha256\": \"")
        .nth(1)
        .and_then(|s| s.split('"').next())
        .unwrap();
    for text in [
        sha,
        "20261213",
        "8 ok, 0 failed",
        "4 of 4 expectation(s) met",
        "Fig. 45",
    ] {
        assert!(html.contains(text), "the page lacks {text}");
    }
    let summary = read_parquet(&dir.join("summary.parquet")).unwrap();
    let col = |n: &str| summary.column(n).unwrap();
    let mut peaks = Vec::new();
    for r in 0..summary.len() {
        if col("metric")[r] != Some(Value::Str("a_max_p16".into())) {
            continue;
        }
        let Some(Value::Str(sc)) = &col("scenario")[r] else {
            panic!()
        };
        let n = col(&format!("scenarios.{sc}.pedestrians.0.count"))[r]
            .as_ref()
            .and_then(Value::as_f64)
            .unwrap();
        let mean = col("mean")[r].as_ref().and_then(Value::as_f64).unwrap();
        peaks.push((sc.clone(), n, mean));
    }
    assert_eq!(peaks.len(), 8);
    let fig = figure(&html, "grid-a_max_p16-pedestrians.0.count");
    let markers = fig.markers();
    assert_eq!(markers.len(), 8, "one marker per peak");
    let (dx, dy) = fig.pixel();
    let mut by_colour: std::collections::BTreeMap<&str, Vec<(f64, f64)>> = Default::default();
    for (x, y, c) in &markers {
        by_colour.entry(c).or_default().push((*x, *y));
    }
    assert_eq!(by_colour.len(), 2, "one colour per scenario: {by_colour:?}");
    let mut used = Vec::new();
    for sc in ["mf", "smd"] {
        let mut want: Vec<(f64, f64)> = peaks
            .iter()
            .filter(|p| p.0 == sc)
            .map(|p| (p.1, p.2))
            .collect();
        want.sort_by(|a, b| a.0.total_cmp(&b.0));
        let colour = by_colour
            .iter()
            .find(|(_, got)| {
                let mut got = (*got).clone();
                got.sort_by(|a, b| a.0.total_cmp(&b.0));
                got.len() == want.len()
                    && got
                        .iter()
                        .zip(&want)
                        .all(|(g, w)| (g.0 - w.0).abs() <= dx && (g.1 - w.1).abs() <= dy)
            })
            .map(|(c, _)| *c)
            .unwrap_or_else(|| panic!("{sc}: no line plots {want:?} (±{dy}): {by_colour:?}"));
        used.push(colour);
    }
    assert_ne!(used[0], used[1], "MF and SMD in one colour");
    let texts = texts(&fig.svg);
    assert!(
        texts.contains(&"mf") && texts.contains(&"smd"),
        "legend: {texts:?}"
    );
}

/// A Monte Carlo page: histogram and CDF of each peak with the p95 and the Table 6 bounds and
/// UK NA limit marked, exceedances against the grid axis; bounded however many runs.
#[test]
fn monte_carlo_figures_are_marked_and_bounded() {
    let tmp = tempfile::tempdir().unwrap();
    let study = tmp.path().join("mc.yaml");
    std::fs::write(&study, MC).unwrap();
    let dir = run_with_report(&tmp.path().join("out"), &study, &[]);
    let html = std::fs::read_to_string(dir.join("report.html")).unwrap();
    no_url(&html);
    let hist = figure(&html, "mc-hist-a_max_mid-cross-0.count-2");
    for mark in [
        "p95 = ",
        "Table 6 bound 0.5 m/s²",
        "Table 6 bound 1 m/s²",
        "Table 6 bound 2.5 m/s²",
        "UK NA limit 1.00 m/s²",
    ] {
        assert!(hist.svg.contains(mark), "histogram lacks the mark {mark}");
    }
    assert!(tags(&hist.svg, "rect").len() <= 40 + 20, "bars bounded");
    let cdf = figure(&html, "mc-cdf-a_max_mid-cross-0.count-2");
    let longest = tags(&cdf.svg, "polyline")
        .iter()
        .map(|p| attr(p, "points").unwrap().split_whitespace().count())
        .max()
        .unwrap();
    assert!(
        (1200..=1200 + 2).contains(&longest),
        "the CDF of 1500 runs is drawn at the 1200-point bound, got {longest}"
    );
    figure(&html, "mc-exceed-a_max_mid-pedestrians.0.count");
    assert!(html.len() < 2_000_000, "{} bytes for 3000 runs", html.len());
}

/// Cheap Monte Carlo study: 1 500 samples of a walker of random step frequency, groups of 1 and 2.
const MC: &str = r#"study: mc
seed: 3
solver: { dt: 0.01, integrator: exact }
structures:
  bridge:
    length: 10.0
    modes:
      - { mass: 5000, frequency: 2.0, damping: 0.01, shape: { sine: { length: 10 } } }
    points: { mid: 5.0 }
    uk_na: { k1: 1.0, k2: 1.0, k3: 1.0 }
cohorts:
  walker:
    mass: 75
    step_frequency: { normal: { mean: 2.0, sd: 0.1 } }
    speed: 1.5
    model: { moving_force: {} }
    dlf: [0.4]
scenarios:
  - name: cross
    structure: bridge
    pedestrians: [{ cohort: walker, count: { grid: [1, 2] } }]
monte_carlo: { samples: 1500 }
"#;

/// `--svg DIR` writes each figure of the page as its own SVG document, in page order.
#[test]
fn svg_folder_holds_each_figure() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = run_with_report(tmp.path(), Path::new("studies/zlotnicka-group.yaml"), &[]);
    let svg = tmp.path().join("svg");
    let page = tmp.path().join("page.html");
    let said = ok(&[
        "report",
        dir.to_str().unwrap(),
        "-o",
        page.to_str().unwrap(),
        "--svg",
        svg.to_str().unwrap(),
    ]);
    assert!(said.contains("3 figure(s)"), "{said}");
    let html = std::fs::read_to_string(&page).unwrap();
    let mut files: Vec<_> = std::fs::read_dir(&svg)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    let names: Vec<String> = files
        .iter()
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    assert_eq!(
        names,
        [
            "01-grid-a_max_p16-pedestrians.0.count.svg",
            "02-grid-a_rms_p16-pedestrians.0.count.svg",
            "03-grid-a_rms_1s_max_p16-pedestrians.0.count.svg"
        ]
    );
    let first = std::fs::read_to_string(&files[0]).unwrap();
    assert!(first.starts_with("<svg") && first.contains("xmlns=\"http://www.w3.org/2000/svg\""));
    let inline = figure(&html, "grid-a_max_p16-pedestrians.0.count").svg;
    let circles = |s: &str| tags(s, "circle").join("\n");
    assert_eq!(circles(&first), circles(&inline));
}

/// A recorded run: the acceleration history with the on-structure window shaded (10 m at
/// 1.5 m/s from t = 0: 0 to 6.67 s).
#[test]
fn recorded_acceleration_has_the_window_shaded() {
    let tmp = tempfile::tempdir().unwrap();
    let study = tmp.path().join("one.yaml");
    std::fs::write(
        &study,
        MC.replace("monte_carlo: { samples: 1500 }\n", "")
            .replace("{ normal: { mean: 2.0, sd: 0.1 } }", "2.0")
            .replace("count: { grid: [1, 2] }", "count: 1")
            .replace("scenarios:\n", "scenarios:\n  # one run, recorded\n"),
    )
    .unwrap();
    let dir = run_with_report(&tmp.path().join("out"), &study, &["--series"]);
    let html = std::fs::read_to_string(dir.join("report.html")).unwrap();
    no_url(&html);
    let id = html
        .split("<figure id=\"")
        .skip(1)
        .map(|s| &s[..s.find('"').unwrap()])
        .find(|id| id.ends_with("-a_mid_mps2"))
        .expect("an acceleration figure");
    let fig = figure(&html, id);
    assert!(fig.svg.contains("pedestrians on the structure"));
    let (dx, _) = fig.pixel();
    let band = tags(&fig.svg, "rect")
        .into_iter()
        .find(|r| attr(r, "fill") == Some("#FFC850"))
        .expect("a shaded window");
    let x0: f64 = attr(band, "x").unwrap().parse().unwrap();
    let w: f64 = attr(band, "width").unwrap().parse().unwrap();
    let (t0, _) = fig.data(x0, 0.0);
    let (t1, _) = fig.data(x0 + w, 0.0);
    assert!(t0.abs() <= 2.0 * dx, "window starts at {t0}");
    assert!((t1 - 10.0 / 1.5).abs() <= 2.0 * dx, "window ends at {t1}");
}

/// A folder without a finished dataset: exit 2, naming it and what to do.
#[test]
fn report_of_no_dataset_says_what_to_give() {
    let tmp = tempfile::tempdir().unwrap();
    let o = stride(&["report", tmp.path().to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains(&tmp.path().display().to_string())
            && err.contains("manifest.json")
            && err.contains("help:"),
        "{err}"
    );
}

/// Every shipped study gives a page with at least one figure and no URL (the Monte Carlo
/// studies at 3 samples per group, so that the suite stays quick; copied with their case
/// files into a temporary folder).
#[test]
fn every_shipped_study_has_a_page() {
    let tmp = tempfile::tempdir().unwrap();
    let studies = Path::new(env!("CARGO_MANIFEST_DIR")).join("studies");
    std::fs::create_dir_all(tmp.path().join("cases")).unwrap();
    for e in std::fs::read_dir(studies.join("cases")).unwrap() {
        let p = e.unwrap().path();
        std::fs::copy(&p, tmp.path().join("cases").join(p.file_name().unwrap())).unwrap();
    }
    let mut names: Vec<PathBuf> = std::fs::read_dir(&studies)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "yaml"))
        .collect();
    names.sort();
    assert!(names.len() >= 7, "{names:?}");
    for p in names {
        let text = std::fs::read_to_string(&p).unwrap();
        let text = match text.find("monte_carlo: { samples:") {
            Some(at) => {
                let end = at + text[at..].find('}').unwrap() + 1;
                format!(
                    "{}monte_carlo: {{ samples: 3 }}{}",
                    &text[..at],
                    &text[end..]
                )
            }
            None => text,
        };
        // A calibration's candidates are its samples: 3 a case row, some of which may fall.
        let calibration = text.contains("\ncalibrate:\n  samples:");
        let text = match text.find("\ncalibrate:\n  samples:") {
            Some(at) => {
                let line = at + "\ncalibrate:\n".len();
                let end = line + text[line..].find('\n').unwrap();
                format!("{}  samples: 3{}", &text[..line], &text[end..])
            }
            None => text,
        };
        // And an optimiser's evaluations: 10 a case row.
        let text = match text.find("evaluations: ") {
            Some(at) => {
                let start = at + "evaluations: ".len();
                let end = start + text[start..].find([',', ' ', '}']).unwrap();
                format!("{}10{}", &text[..start], &text[end..])
            }
            None => text,
        };
        let study = tmp.path().join(p.file_name().unwrap());
        std::fs::write(&study, text).unwrap();
        let out = tmp.path().join("out").join(p.file_stem().unwrap());
        let dir = run_with_report_as(&out, &study, &[], !calibration);
        let html = std::fs::read_to_string(dir.join("report.html")).unwrap();
        no_url(&html);
        // The result tables a study wrote are on its page, cell for cell.
        for (file, title, column) in [
            ("verdicts.parquet", "Guideline verdicts", "a_max"),
            ("calibration.parquet", "Calibration", "distance"),
        ] {
            let path = dir.join(file);
            if !path.exists() {
                continue;
            }
            let section = html
                .split("<h2>")
                .find(|s| s.starts_with(&format!("{title}</h2>")))
                .unwrap_or_else(|| panic!("{}: no {title} section", p.display()));
            let t = read_parquet(&path).unwrap();
            assert!(!t.is_empty(), "{file} is empty");
            for cell in t.column(column).unwrap().iter().take(200) {
                let text = match cell {
                    Some(Value::F64(v)) => format!("<td>{v:.4}</td>"),
                    _ => "<td>-</td>".into(),
                };
                assert!(
                    section.contains(&text),
                    "{}: {file} {column} {text} not on the page",
                    p.display()
                );
            }
            let rows = section.matches("<tr>").count();
            assert_eq!(rows, t.len().min(200) + 1, "{}: {title} rows", p.display());
        }
        let figures = html.matches("<figure id=").count();
        assert!(figures >= 1, "{}: no figure", p.display());
        assert_eq!(html.matches("<figcaption><b>Figure ").count(), figures);
    }
}

/// A page holds at most 60 figures: 40 Monte Carlo groups (80 distributions) give 60, and
/// the page says how many were left out.
#[test]
fn figures_are_capped_at_sixty() {
    let tmp = tempfile::tempdir().unwrap();
    let study = tmp.path().join("many.yaml");
    std::fs::write(
        &study,
        MC.replace("damping: 0.01", "damping: { linspace: [0.005, 0.02, 40] }")
            .replace("count: { grid: [1, 2] }", "count: 1")
            .replace("samples: 1500", "samples: 3"),
    )
    .unwrap();
    let dir = run_with_report(&tmp.path().join("out"), &study, &[]);
    let html = std::fs::read_to_string(dir.join("report.html")).unwrap();
    assert_eq!(html.matches("<figure id=").count(), 60);
    let grid = figure(&html, "grid-a_max_mid-structures.bridge.modes.0.damping");
    assert_eq!(grid.markers().len(), 40);
    assert!(
        html.contains("more figure(s) left out (a page holds at most 60)"),
        "no note of the figures left out"
    );
}

/// The SVG elements a figure draws before its legend box (the data) and in it (the legend
/// keys): the legend is the last thing drawn, on a white box.
fn split_legend(svg: &str) -> (&str, &str) {
    let at = svg
        .find("opacity=\"0.85\" fill=\"#FFFFFF\"")
        .expect("a legend box");
    svg.split_at(at)
}

/// Every data point of `(x, y)` has its own marker in `fig` within a pixel, and there are
/// no other markers.
fn assert_markers(fig: &Fig, want: &[(f64, f64)], what: &str) {
    let (data, _) = split_legend(&fig.svg);
    let only = Fig {
        svg: data.to_string(),
        ..*fig
    };
    let mut got = only.markers();
    assert_eq!(got.len(), want.len(), "{what}: one marker per value");
    let (dx, dy) = fig.pixel();
    for w in want {
        let i = got
            .iter()
            .position(|g| (g.0 - w.0).abs() <= dx && (g.1 - w.1).abs() <= dy)
            .unwrap_or_else(|| panic!("{what}: no marker at {w:?} (±{dx}, ±{dy})"));
        got.swap_remove(i);
    }
}

/// TD phase on a moving surface (Figs. 79–80): `td_phase` of every walker on the platform
/// against the surface phase at the first touch-down (a grid axis), and DLF1 likewise
/// (Figs. 83–85), the plotted points being the `pedestrians/` values; a study on rigid ground
/// has no such figure.
#[test]
fn td_phase_on_moving_surfaces_is_plotted_from_pedestrians() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = run_with_report(
        tmp.path(),
        Path::new("studies/moving-surface-phase.yaml"),
        &[],
    );
    let html = std::fs::read_to_string(dir.join("report.html")).unwrap();
    no_url(&html);
    let runs = stride::output::read_dataset(&dir.join("runs")).unwrap();
    let peds = stride::output::read_dataset(&dir.join("pedestrians")).unwrap();
    let axis = "structures.platform.surface.sine.phase";
    let phase_of: std::collections::BTreeMap<String, f64> = (0..runs.len())
        .filter_map(|r| {
            let Some(Value::Str(id)) = &runs.column("run_id").unwrap()[r] else {
                return None;
            };
            let p = runs.column(axis).unwrap()[r].as_ref()?.as_f64()?;
            Some((id.clone(), p))
        })
        .collect();
    for (column, id) in [
        ("td_phase", format!("surface-td_phase-{axis}")),
        ("dlf1", format!("surface-dlf1-{axis}")),
    ] {
        let want: Vec<(f64, f64)> = (0..peds.len())
            .filter_map(|r| {
                let Some(Value::Str(id)) = &peds.column("run_id").unwrap()[r] else {
                    return None;
                };
                peds.column("td_phase").unwrap()[r].as_ref()?;
                let v = peds.column(column).unwrap()[r].as_ref()?.as_f64()?;
                Some((*phase_of.get(id)?, v))
            })
            .collect();
        assert_eq!(
            want.len(),
            36,
            "three platform scenarios × 12 surface motions"
        );
        let fig = figure(&html, &id);
        assert_markers(&fig, &want, column);
        let texts = texts(&fig.svg);
        assert!(
            texts.iter().any(|t| t.starts_with(column)),
            "{column}: axis label: {texts:?}"
        );
        let caption = &html[html[..].find(&format!("<figure id=\"{id}\"")).unwrap()..];
        let caption =
            &caption[caption.find("<figcaption>").unwrap()..caption.find("</figcaption>").unwrap()];
        assert!(
            caption.contains(&format!("column {column}")) && caption.contains(axis),
            "{caption}"
        );
    }
    let rigid = run_with_report(
        &tmp.path().join("rigid"),
        Path::new("studies/vsimulator-ts1-calibrated.yaml"),
        &[],
    );
    let html = std::fs::read_to_string(rigid.join("report.html")).unwrap();
    assert!(html.contains("<figure id=\"gait-dlf1-fs\""));
    assert!(
        !html.contains("<figure id=\"surface-"),
        "a TD-phase figure on rigid ground"
    );
}

/// A scatter's legend key is a dot in the series' colour, not a line (DLF1 against f_s).
#[test]
fn scatter_legends_show_a_dot() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = run_with_report(tmp.path(), Path::new("studies/bm1-aberfeldy.yaml"), &[]);
    let html = std::fs::read_to_string(dir.join("report.html")).unwrap();
    let fig = figure(&html, "gait-dlf1-fs");
    let (data, legend) = split_legend(&fig.svg);
    assert!(
        tags(legend, "polyline").is_empty(),
        "legend keys drawn as lines: {legend}"
    );
    let colours = |s: &str| {
        let mut c: Vec<String> = tags(s, "circle")
            .iter()
            .map(|t| attr(t, "fill").unwrap().to_string())
            .collect();
        c.sort();
        c.dedup();
        c
    };
    let keys = tags(legend, "circle");
    assert_eq!(keys.len(), 2, "one dot per cohort: {legend}");
    assert_eq!(
        colours(legend),
        colours(data),
        "legend dots in the series' colours"
    );
}

/// The report finds the study the dataset was written from without the run's working folder
/// (the manifest's `study_file` is relative to it), checking its SHA-256; with the file gone it
/// warns, on standard error and on the page, and leaves out only what needs the study.
#[test]
fn report_finds_the_study_from_elsewhere_or_says_it_is_gone() {
    let tmp = tempfile::tempdir().unwrap();
    let proj = tmp.path().join("proj");
    std::fs::create_dir_all(proj.join("inputs")).unwrap();
    std::fs::copy(
        "studies/zlotnicka-group.yaml",
        proj.join("inputs/fig45-copy.yaml"),
    )
    .unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_stride"))
        .current_dir(&proj)
        .args(["run", "inputs/fig45-copy.yaml", "-o", "results"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let dir = proj.join("results/zlotnicka-group");
    let page = tmp.path().join("page.html");
    let report = || {
        let o = stride(&[
            "report",
            dir.to_str().unwrap(),
            "-o",
            page.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        (
            std::fs::read_to_string(&page).unwrap(),
            String::from_utf8_lossy(&o.stderr).into_owned(),
        )
    };
    let (html, err) = report();
    assert!(html.contains("4 of 4 expectation(s) met"), "{err}");
    assert!(html.contains("Fig. 45"), "the description is on the page");
    std::fs::rename(
        proj.join("inputs/fig45-copy.yaml"),
        proj.join("inputs/moved.yaml"),
    )
    .unwrap();
    let (html, err) = report();
    assert!(
        err.contains("warning:") && err.contains("inputs/fig45-copy.yaml"),
        "{err}"
    );
    assert!(!html.contains("expectation(s) met"));
    assert!(html.contains("inputs/fig45-copy.yaml") && html.contains("not found"));
    assert_eq!(html.matches("<figure id=").count(), 3, "the figures stay");
}

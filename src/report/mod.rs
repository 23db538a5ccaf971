//! `stride report`: one self-contained HTML page per finished dataset, with the figures an
//! engineer looks at first (metric against grid axis, Monte Carlo distributions against the
//! comfort limits, gait figures, recorded time histories). A reader of the dataset: it runs
//! nothing, and the page references no external resource (SVG inline, no script, no font).
//!
//! Size is bounded whatever the dataset: at most [`MAX_FIGURES`] figures, each line thinned
//! to at most [`MAX_POINTS`] points, a Monte Carlo distribution drawn as [`BINS`] bars and an
//! empirical CDF of at most [`MAX_POINTS`] points, at most [`data::MAX_RECORDED_RUNS`]
//! recorded runs.

pub mod chart;
pub mod data;
mod sections;
mod surface;

use crate::run::{check, dataset};
use crate::study::Study;
use chart::{Chart, Frame};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Figures on one page at most; further ones are listed as left out.
pub const MAX_FIGURES: usize = 60;
/// Points of one plotted line at most (longer lines keep each bucket's first, lowest and
/// highest point, so peaks stay visible).
pub const MAX_POINTS: usize = 1200;
/// Histogram bars.
pub const BINS: usize = 40;

/// One drawn figure.
#[derive(Clone, Debug)]
pub struct Figure {
    /// File-name-safe id, unique in the report, e.g. `grid-a_max_p16-pedestrians.0.count`.
    pub id: String,
    /// Caption: what is plotted, from which columns.
    pub caption: String,
    /// The standalone SVG document.
    pub svg: String,
    /// How data maps to the SVG's pixels.
    pub frame: Frame,
}

/// A report: the HTML page and its figures.
#[derive(Clone, Debug)]
pub struct Report {
    /// The page.
    pub html: String,
    /// Every figure on it, in page order.
    pub figures: Vec<Figure>,
    /// What the page had to leave out, and why (e.g. the study file is gone).
    pub warnings: Vec<String>,
}

/// A section of the page: heading, HTML body, figures.
#[derive(Default)]
struct Section {
    title: String,
    body: String,
    figures: Vec<Figure>,
}

/// Collects figures up to [`MAX_FIGURES`], counting the ones left out.
#[derive(Default)]
struct Figures {
    made: usize,
    left_out: Vec<String>,
}

impl Figures {
    /// Draw `chart` (its lines thinned to [`MAX_POINTS`]) unless the page is full.
    fn add(
        &mut self,
        section: &mut Section,
        id: String,
        mut chart: Chart,
        caption: String,
    ) -> Result<(), String> {
        if self.made == MAX_FIGURES {
            self.left_out.push(chart.title);
            return Ok(());
        }
        let mut thinned = false;
        for l in &mut chart.lines {
            if l.points.len() > MAX_POINTS {
                l.points = thin(&l.points, MAX_POINTS);
                thinned = true;
            }
        }
        let (svg, frame) = chart::render(&chart)?;
        self.made += 1;
        let caption = if thinned {
            format!(
                "{caption} Lines of more than {MAX_POINTS} points are thinned to each stretch's first, lowest and highest point."
            )
        } else {
            caption
        };
        section.figures.push(Figure {
            id: slug(&id),
            caption,
            svg,
            frame,
        });
        Ok(())
    }
}

/// At most `max` points of `points`: per bucket its first, lowest and highest point, in order.
pub fn thin(points: &[(f64, f64)], max: usize) -> Vec<(f64, f64)> {
    let buckets = (max / 3).max(1);
    let size = points.len().div_ceil(buckets);
    let mut out = Vec::with_capacity(max);
    for chunk in points.chunks(size) {
        let lo = chunk
            .iter()
            .enumerate()
            .min_by(|a, b| a.1.1.total_cmp(&b.1.1));
        let hi = chunk
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.1.total_cmp(&b.1.1));
        let mut keep = vec![0];
        keep.extend(lo.map(|l| l.0));
        keep.extend(hi.map(|h| h.0));
        keep.sort_unstable();
        keep.dedup();
        out.extend(keep.into_iter().map(|i| chunk[i]));
    }
    out
}

/// A file-name-safe id.
fn slug(s: &str) -> String {
    s.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '.' || c == '_' || c == '-' {
                c
            } else {
                '-'
            }
        })
        .collect()
}

/// Text for HTML.
pub fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The study a dataset was written from (for its description, the expectations and the
/// structure length), else why not. The dataset names the file as the run was given it, often
/// relative to the folder the run started in, which the dataset does not record; so the file
/// is looked for as named (from where `stride report` runs), then below each folder above the
/// dataset (a run in a project folder writes `results/<study>/` below it). Only a file whose
/// SHA-256 (with the files it reads) is the dataset's is taken.
fn study_of(dir: &Path) -> Result<Study, String> {
    let version = dataset::read_version(dir)?
        .ok_or_else(|| format!("{} has no {}/study.json", dir.display(), dataset::META))?;
    let named = Path::new(&version.study_file);
    let mut places = vec![named.to_path_buf()];
    if named.is_relative()
        && let Ok(abs) = dir.canonicalize()
    {
        places.extend(abs.ancestors().skip(1).map(|a| a.join(named)));
    }
    let mut other = None;
    for place in places.iter().filter(|p| p.is_file()) {
        match Study::load(place) {
            Ok(study) if study.hash == version.study_sha256 => return Ok(study),
            Ok(_) => other.get_or_insert_with(|| {
                format!(
                    "the study file {} changed since the dataset was written (its SHA-256 is not the dataset's {})",
                    place.display(),
                    version.study_sha256.get(..12).unwrap_or("")
                )
            }),
            Err(_) => other.get_or_insert_with(|| {
                format!(
                    "the study file {} no longer loads (`stride validate` it)",
                    place.display()
                )
            }),
        };
    }
    Err(other.unwrap_or_else(|| {
        format!(
            "the study file {} is not found (looked for from here and below each folder above {})",
            version.study_file,
            dir.display()
        )
    }))
}

/// Build the report of the finished dataset in `dir` (`<out>/<study>/`).
pub fn build(dir: &Path) -> Result<Report, String> {
    let text = std::fs::read_to_string(dir.join("manifest.json")).map_err(|e| {
        format!(
            "{} is not a finished stride dataset: cannot read its manifest.json ({e}).\n  = help: give the folder `stride run` wrote, e.g. results/<study>; after sharded runs, `stride merge` it first",
            dir.display()
        )
    })?;
    let manifest: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| format!("{}/manifest.json: {e}", dir.display()))?;
    let study = study_of(dir);
    let (summary, keys) = data::summary(dir)?;
    let mut figs = Figures::default();
    let mut sections = vec![
        sections::header(&manifest, &study),
        sections::expectations(dir, &study)?,
        sections::result_table(dir, crate::run::verdicts::FILE, "Guideline verdicts")?,
        sections::result_table(dir, crate::run::calibrate::FILE, "Calibration")?,
    ];
    sections.push(sections::grid(&summary, &mut figs)?);
    sections.push(sections::monte_carlo(dir, &summary, &keys, &mut figs)?);
    sections.push(sections::gait(dir, &mut figs)?);
    sections.push(surface::surface(dir, &keys, &mut figs)?);
    sections.push(sections::recorded(dir, study.as_ref().ok(), &mut figs)?);
    let name = manifest["study"].as_str().unwrap_or("study");
    let mut report = page(name, sections, &figs.left_out);
    if let Err(why) = &study {
        report.warnings.push(format!(
            "{}: {why}; the page leaves out {}.\n  = help: run `stride report` from the folder the run started in, or put the study file back unchanged",
            dir.display(),
            sections::NEEDS_STUDY
        ));
    }
    Ok(report)
}

fn page(name: &str, sections: Vec<Section>, left_out: &[String]) -> Report {
    let mut html = String::new();
    let _ = write!(
        html,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>stride report: {}</title>\n<style>{}</style>\n</head>\n<body>\n<h1>stride report: {}</h1>\n",
        escape(name),
        CSS,
        escape(name)
    );
    let mut figures = Vec::new();
    for s in sections {
        if s.body.is_empty() && s.figures.is_empty() {
            continue;
        }
        let _ = write!(html, "<section>\n<h2>{}</h2>\n{}", escape(&s.title), s.body);
        for f in s.figures {
            figures.push(f);
            let f = figures.last().expect("pushed above");
            let fr = f.frame;
            let _ = write!(
                html,
                "<figure id=\"{}\" data-x=\"{} {}\" data-y=\"{} {}\" data-px=\"{} {}\" data-py=\"{} {}\">\n{}\n<figcaption><b>Figure {}.</b> {}</figcaption>\n</figure>\n",
                f.id,
                fr.x.0,
                fr.x.1,
                fr.y.0,
                fr.y.1,
                fr.px.0,
                fr.px.1,
                fr.py.0,
                fr.py.1,
                svg_body(&f.svg),
                figures.len(),
                escape(&f.caption)
            );
        }
        html += "</section>\n";
    }
    if !left_out.is_empty() {
        let _ = writeln!(
            html,
            "<p class=\"note\">{} more figure(s) left out (a page holds at most {MAX_FIGURES}): {}{}.</p>",
            left_out.len(),
            escape(&left_out[..left_out.len().min(20)].join("; ")),
            if left_out.len() > 20 { "; …" } else { "" }
        );
    }
    let _ = write!(
        html,
        "<footer>Written by stride {} from the dataset's Parquet tables; self-contained (inline SVG, no script, no external resource).</footer>\n</body>\n</html>\n",
        env!("CARGO_PKG_VERSION")
    );
    Report {
        html,
        figures,
        warnings: Vec::new(),
    }
}

/// An SVG document as inline HTML: without its XML declaration and namespace (HTML gives
/// inline `<svg>` its namespace, so the page holds no URL at all).
fn svg_body(svg: &str) -> String {
    let body = svg.find("<svg").map_or(svg, |i| &svg[i..]);
    body.replacen(" xmlns=\"http://www.w3.org/2000/svg\"", "", 1)
}

const CSS: &str = "body{font-family:sans-serif;max-width:820px;margin:2em auto;padding:0 1em;color:#222}\
h1{font-size:1.5em}h2{font-size:1.2em;border-bottom:1px solid #ccc;padding-bottom:.2em;margin-top:2em}\
table{border-collapse:collapse;font-size:.9em;margin:.5em 0}td,th{border:1px solid #ccc;padding:.2em .5em;text-align:left}\
td.n{text-align:right;font-variant-numeric:tabular-nums}tr.miss td{background:#fde0dc}tr.ok td:first-child{color:#1a7f37}\
figure{margin:1.5em 0}figure svg{max-width:100%;height:auto}figcaption{font-size:.9em;color:#444}\
.note{color:#666;font-size:.9em}footer{margin-top:3em;color:#888;font-size:.8em}";

/// `stride report DIR [-o FILE] [--svg DIR]`: write the page (default `DIR/report.html`) and,
/// with `svg`, each figure as `<svg>/<NN>-<id>.svg`.
pub fn cli_report(dir: &Path, out: Option<&Path>, svg: Option<&Path>) -> Result<u8, String> {
    let report = build(dir)?;
    for w in &report.warnings {
        eprintln!("warning: {w}");
    }
    let out = out.map_or_else(|| dir.join("report.html"), Path::to_path_buf);
    write(&out, &report, svg)?;
    crate::run::stdout::print(format_args!(
        "{}: {} figure(s), {} KB → {}\n",
        dir.display(),
        report.figures.len(),
        report.html.len().div_ceil(1024),
        out.display()
    ));
    Ok(0)
}

/// Write the page to `out` and the figures into `svg`, if given.
pub fn write(out: &Path, report: &Report, svg: Option<&Path>) -> Result<(), String> {
    let io = |p: &Path, e: std::io::Error| format!("cannot write {}: {e}", p.display());
    std::fs::write(out, &report.html).map_err(|e| io(out, e))?;
    if let Some(svg) = svg {
        std::fs::create_dir_all(svg).map_err(|e| io(svg, e))?;
        for (i, f) in report.figures.iter().enumerate() {
            let p: PathBuf = svg.join(format!("{:02}-{}.svg", i + 1, f.id));
            std::fs::write(&p, &f.svg).map_err(|e| io(&p, e))?;
        }
    }
    Ok(())
}

/// The expectations of `study` against the dataset in `dir`, as [`check::compare`] gives them.
fn compare(dir: &Path, study: &Study) -> Result<Vec<check::CheckRow>, String> {
    let read = |t: &str| {
        crate::output::read_dataset(&dir.join(t))
            .map_err(|e| format!("{}: {e}", dir.join(t).display()))
    };
    Ok(check::compare(study, &read("runs")?, &read("pedestrians")?))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thinning_keeps_the_extremes_and_the_bound() {
        let pts: Vec<(f64, f64)> = (0..10_000).map(|i| (i as f64, (i % 97) as f64)).collect();
        let t = thin(&pts, 300);
        assert!(t.len() <= 300, "{}", t.len());
        assert!(t.iter().any(|p| p.1 == 96.0) && t.iter().any(|p| p.1 == 0.0));
        assert!(t.windows(2).all(|w| w[0].0 < w[1].0));
        assert_eq!(slug("a b/c"), "a-b-c");
    }
}

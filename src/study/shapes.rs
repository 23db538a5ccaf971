//! Mode shapes as declared: built from their spec, checked over the structure's path and,
//! where the length is fixed, sampled once for all runs.

use super::inputs::InputFiles;
use super::located::StudyError;
use super::spec::{ShapeSpec, StudySpec, loc_of};
use crate::structure::{ModeShape, SHAPE_DX_M, ShapeExpr};
use std::collections::BTreeMap;
use std::path::Path;

/// Build a mode shape as declared; CSV files are read relative to `dir`, into `files`.
pub fn mode_shape(
    spec: &ShapeSpec,
    dir: &Path,
    files: &mut InputFiles,
) -> Result<ModeShape, String> {
    Ok(match spec {
        ShapeSpec::Expr(e) => ModeShape::Expr(ShapeExpr::parse(e)?),
        ShapeSpec::Polynomial(c) => {
            if c.is_empty() {
                return Err("a polynomial needs at least one coefficient".into());
            }
            ModeShape::Polynomial(c.clone())
        }
        ShapeSpec::Sine(s) => {
            if s.length.is_nan() || s.length <= 0.0 || s.half_waves == 0 {
                return Err("sine needs length > 0 and half_waves >= 1".into());
            }
            ModeShape::Sine {
                length_m: s.length,
                half_waves: s.half_waves,
            }
        }
        ShapeSpec::Table(points) => {
            ModeShape::Table(table_points(points.iter().map(|p| (p[0], p[1])).collect())?)
        }
        ShapeSpec::Csv(name) => {
            let file = dir.join(name);
            let text = files
                .read(dir, name)
                .map_err(|e| format!("mode shape CSV: {e}"))?;
            let mut rdr = csv::Reader::from_reader(text.as_bytes());
            let header = rdr
                .headers()
                .map_err(|e| format!("{}: {e}", file.display()))?
                .clone();
            let col = |n: &str| header.iter().position(|h| h.trim() == n);
            let (Some(xi), Some(pi)) = (col("x"), col("phi")) else {
                return Err(format!(
                    "{}: needs columns `x` and `phi` (found: {})",
                    file.display(),
                    header.iter().collect::<Vec<_>>().join(", ")
                ));
            };
            let mut pts = Vec::new();
            for (i, rec) in rdr.records().enumerate() {
                let rec = rec.map_err(|e| format!("{}:{}: {e}", file.display(), i + 2))?;
                let num = |j: usize| {
                    rec.get(j)
                        .and_then(|v| v.trim().parse::<f64>().ok())
                        .ok_or_else(|| {
                            format!(
                                "{}:{}: not a number in column {}",
                                file.display(),
                                i + 2,
                                j + 1
                            )
                        })
                };
                pts.push((num(xi)?, num(pi)?));
            }
            ModeShape::Table(table_points(pts).map_err(|e| format!("{}: {e}", file.display()))?)
        }
        ShapeSpec::Mirror(m) => ModeShape::Mirror {
            about_m: m.about,
            shape: Box::new(mode_shape(&m.shape.value, dir, files)?),
        },
    })
}

fn table_points(mut pts: Vec<(f64, f64)>) -> Result<Vec<(f64, f64)>, String> {
    if pts.len() < 2 {
        return Err("a shape table needs at least two (x, phi) points".into());
    }
    if pts.iter().any(|p| !p.0.is_finite() || !p.1.is_finite()) {
        return Err("a shape table has a non-finite value".into());
    }
    pts.sort_by(|a, b| a.0.total_cmp(&b.0));
    if pts.windows(2).any(|w| w[0].0 == w[1].0) {
        return Err("a shape table has two points at the same x".into());
    }
    Ok(pts)
}

/// Every declared mode shape, checked over its structure's path (at its first listed length)
/// and, where the length is fixed, sampled once for all runs. Every listed length is held to
/// the shape sample limit before anything is tabulated.
pub fn sample_shapes(
    study_path: &Path,
    text: &str,
    spec: &StudySpec,
    files: &mut InputFiles,
) -> Result<BTreeMap<String, Vec<ModeShape>>, StudyError> {
    let dir = study_path.parent().unwrap_or(Path::new("."));
    let mut out = BTreeMap::new();
    for (name, s) in &spec.structures {
        let Some(l) = &s.length else { continue };
        let lengths = l.listed_values();
        for &&length in &lengths {
            super::check::shape_samples(length).map_err(|msg| {
                StudyError::new(study_path, l.loc, format!("structures.{name}.length"), msg)
                    .with_source(text)
            })?;
        }
        let mut shapes = Vec::new();
        for (i, m) in s.modes.iter().enumerate() {
            let key = format!("structures.{name}.modes.{i}.shape");
            let err = |msg: String| {
                StudyError::new(study_path, loc_of(&m.shape), key.as_str(), msg).with_source(text)
            };
            let shape = mode_shape(&m.shape.value, dir, files).map_err(err)?;
            // A drawn length has no value to check the shape at before the runs.
            let Some(&&length) = lengths.first() else {
                shapes.push(shape);
                continue;
            };
            let table = shape.tabulate(length, SHAPE_DX_M);
            if table.has_non_finite() {
                return Err(err(
                    "the shape is not finite everywhere on the path (check the expression)".into(),
                ));
            }
            if table.max_abs() == 0.0 {
                return Err(err("the shape is zero everywhere on the path".into()));
            }
            let fixed = s.length.as_ref().and_then(|l| l.as_fixed()).is_some();
            shapes.push(if fixed {
                ModeShape::Sampled(table)
            } else {
                shape
            });
        }
        out.insert(name.clone(), shapes);
    }
    Ok(out)
}

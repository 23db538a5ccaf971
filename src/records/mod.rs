//! Walking-test records at the I/O edge (issue 12, docs/records.md): C3D and CSV readers, the
//! configuration YAML, and `stride gait`, which processes each record with [`crate::gaitlab`]
//! and writes `crossings.parquet` and `steps.parquet`.

pub mod c3d;
pub mod config;
pub mod csv;

use crate::gaitlab::{self, Crossing, Markers, PlateForce, PlatformMotion, Trial};
use crate::output::{self, ColumnType, Provenance, Row, Schema, Table, Value};
use config::GaitConfig;
use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};

/// A record as read, before the configuration picks plates and markers.
#[derive(Clone, Debug, Default)]
pub struct Raw {
    /// Force samples per second, Hz.
    pub force_rate_hz: f64,
    /// Plate `n` at index n − 1, or why it cannot be used.
    pub plates: Vec<Result<PlateForce, String>>,
    /// Marker samples per second, Hz.
    pub marker_rate_hz: f64,
    /// Markers by name.
    pub markers: Vec<(String, gaitlab::Track)>,
    /// The other analog channels at the force rate (e.g. a platform accelerometer).
    pub analog: Vec<Channel>,
}

/// An analog channel as recorded.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Channel {
    /// Its label (C3D ANALOG:LABELS, or the CSV column's stem).
    pub name: String,
    /// Its units (C3D ANALOG:UNITS; `m/s2` for a CSV `_mps2` column).
    pub units: String,
    /// Its samples, scaled.
    pub samples: Vec<f64>,
}

/// One g of an accelerometer's units, m/s² (the standard gravity).
const STANDARD_GRAVITY_MPS2: f64 = 9.80665;

/// An acceleration channel's samples in m/s², or why its units are not an acceleration's.
fn acceleration_mps2(channel: &Channel) -> Result<Vec<f64>, String> {
    let per_unit = match channel.units.as_str() {
        "m/s2" | "m/s^2" | "m/s²" | "m s-2" => 1.0,
        "mm/s2" | "mm/s^2" | "mm/s²" => 1e-3,
        "g" => STANDARD_GRAVITY_MPS2,
        other => {
            return Err(format!(
                "unknown units '{other}' of analog channel {}: stride reads a platform acceleration in m/s2 or g",
                channel.name
            ));
        }
    };
    Ok(channel.samples.iter().map(|v| v * per_unit).collect())
}

/// The platform motion the configuration names: its accelerometer channel or markers' heights.
fn platform_motion(raw: &Raw, platform: &config::PlatformConfig) -> Result<PlatformMotion, String> {
    if let Some(name) = &platform.acceleration {
        let channel = raw.analog.iter().find(|c| &c.name == name).ok_or_else(|| {
            let have: Vec<&str> = raw.analog.iter().map(|c| c.name.as_str()).collect();
            format!(
                "the platform's acceleration channel {name} is missing (the record's other analog channels: {}); name it under `platform: {{ acceleration: … }}`",
                if have.is_empty() { "none".to_string() } else { have.join(", ") }
            )
        })?;
        return acceleration_mps2(channel).map(PlatformMotion::Acceleration);
    }
    let names = platform
        .marker
        .as_ref()
        .map(|m| m.to_vec())
        .unwrap_or_default();
    names
        .iter()
        .map(|name| find_marker(&raw.markers, name).map(|t| t.iter().map(|p| p[2]).collect()))
        .collect::<Result<_, _>>()
        .map(PlatformMotion::Markers)
}

/// The track of marker `name`, or an error listing the record's markers.
fn find_marker<'r>(
    markers: &'r [(String, gaitlab::Track)],
    name: &str,
) -> Result<&'r gaitlab::Track, String> {
    let track = markers
        .iter()
        .find(|(n, _)| n == name)
        .map(|(_, t)| t)
        .ok_or_else(|| {
            let have: Vec<&str> = markers.iter().map(|(n, _)| n.as_str()).collect();
            format!(
                "marker {name} is missing (the record has {}); name it under `markers:` in the configuration",
                if have.is_empty() { "none".to_string() } else { have.join(", ") }
            )
        })?;
    if !track.iter().any(|p| p.iter().all(|v| v.is_finite())) {
        return Err(format!("marker {name} is never seen in the record"));
    }
    Ok(track)
}

/// Largest record read, bytes: a 10-minute 1 kHz record of 64 channels is far below.
const MAX_RECORD_BYTES: u64 = 1 << 30;

/// Read a record by its extension (`.c3d` or `.csv`); the error does not name the file.
pub fn read_record(path: &Path, bytes: &[u8]) -> Result<Raw, String> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    match ext.as_deref() {
        Some("c3d") => {
            let c3d = c3d::parse(bytes)?;
            let plates = (0..c3d.platforms.len())
                .map(|i| c3d.plate_force(i))
                .collect();
            let analog = c3d
                .analog_labels
                .into_iter()
                .zip(c3d.analog_units)
                .zip(c3d.analog)
                .map(|((name, units), samples)| Channel {
                    name,
                    units,
                    samples,
                })
                .collect();
            Ok(Raw {
                force_rate_hz: c3d.analog_rate_hz,
                plates,
                marker_rate_hz: c3d.point_rate_hz,
                markers: c3d.point_labels.into_iter().zip(c3d.points).collect(),
                analog,
            })
        }
        Some("csv") => {
            csv::parse(std::str::from_utf8(bytes).map_err(|_| "it is not UTF-8 text".to_string())?)
        }
        _ => Err("stride reads records ending in .c3d or .csv".into()),
    }
}

/// The trial the configuration picks from a record: the plates under the feet and the named
/// markers.
pub fn trial(raw: Raw, config: &GaitConfig) -> Result<Trial, String> {
    let platform = config
        .platform
        .as_ref()
        .map(|p| platform_motion(&raw, p))
        .transpose()?;
    let mut plates = Vec::with_capacity(raw.plates.len());
    let used: Vec<usize> = config
        .feet
        .left
        .iter()
        .chain(&config.feet.right)
        .copied()
        .collect();
    for (i, p) in raw.plates.into_iter().enumerate() {
        plates.push(match p {
            Ok(p) => p,
            Err(e) if used.contains(&(i + 1)) => return Err(e),
            Err(_) => PlateForce::default(),
        });
    }
    if let Some(&n) = used.iter().find(|&&n| n > plates.len()) {
        return Err(format!(
            "plate {n} (feet in the configuration) is not in the record, which has {} plates",
            plates.len()
        ));
    }
    let names = config.marker_names();
    let mut tracks: Vec<gaitlab::Track> = Vec::with_capacity(8);
    for name in names {
        tracks.push(find_marker(&raw.markers, name)?.clone());
    }
    let mut t = tracks.into_iter();
    let mut next = || t.next().unwrap_or_default();
    let markers = Markers {
        heels: [next(), next()],
        toes: [next(), next()],
        hips: [next(), next(), next(), next()],
    };
    Ok(Trial {
        force_rate_hz: raw.force_rate_hz,
        plates,
        marker_rate_hz: raw.marker_rate_hz,
        markers,
        platform,
    })
}

/// One record's outcome: its crossing, or why it could not be read or processed.
struct Outcome {
    record: String,
    result: Result<Crossing, String>,
}

/// `stride gait RECORD… [--config FILE] -o DIR`: one crossing per record into
/// DIR/crossings.parquet and DIR/steps.parquet. Exit code 0, or 1 when a crossing failed (its
/// row says why; the others are written); errors in the configuration or the output folder
/// are `Err` (exit 2).
pub fn cli_gait(records: &[PathBuf], config_path: Option<&Path>, out: &Path) -> Result<u8, String> {
    let mut hasher = Sha256::new();
    let config = match config_path {
        Some(path) => {
            let text = std::fs::read_to_string(path)
                .map_err(|e| format!("{}: cannot be read: {e}", path.display()))?;
            hasher.update(text.as_bytes());
            GaitConfig::parse(path, &text).map_err(|e| e.to_string())?
        }
        None => GaitConfig::default(),
    };
    let base = config_path.and_then(Path::parent).unwrap_or(Path::new(""));
    let records: Vec<PathBuf> = config
        .files
        .iter()
        .map(|f| base.join(f))
        .chain(records.iter().cloned())
        .collect();
    if records.is_empty() {
        return Err(
            "stride gait needs at least one record (.c3d or .csv): give them on the command line or under `files:` in the configuration"
                .into(),
        );
    }
    let setup = config.setup();
    let mut outcomes = Vec::with_capacity(records.len());
    for path in &records {
        let result = read_bounded(path).and_then(|bytes| {
            hasher.update(Sha256::digest(&bytes));
            read_record(path, &bytes)
                .and_then(|raw| trial(raw, &config))
                .and_then(|t| gaitlab::process(&t, &setup))
        });
        outcomes.push(Outcome {
            record: path.display().to_string(),
            result,
        });
    }
    let mut figures: Vec<(&str, &mut gaitlab::Figures)> = outcomes
        .iter_mut()
        .filter_map(|o| o.result.as_mut().ok())
        .filter_map(|c| c.figures.as_mut().ok())
        .map(|f| (config.scenario.as_str(), f))
        .collect();
    gaitlab::fit_scenario_stiffness(&mut figures);
    let prov = Provenance {
        version: env!("CARGO_PKG_VERSION").to_string(),
        study: "gait".into(),
        study_hash: format!("{:x}", hasher.finalize()),
        seed: 0,
        study_file: config_path
            .map(|p| p.display().to_string())
            .unwrap_or_default(),
    };
    let (crossings, steps) = tables(&outcomes, &config);
    for (name, table) in [("crossings.parquet", &crossings), ("steps.parquet", &steps)] {
        output::write_parquet(&out.join(name), table, &prov, &[])
            .map_err(|e| format!("{}: cannot be written: {e}", out.join(name).display()))?;
    }
    let mut failed = 0;
    for o in &outcomes {
        let error = match &o.result {
            Err(e) => Some(e.as_str()),
            Ok(c) => c.figures.as_ref().err().map(String::as_str),
        };
        match error {
            Some(e) => {
                failed += 1;
                say(format_args!("{}: failed: {e}", o.record));
            }
            None => say(format_args!("{}: ok", o.record)),
        }
    }
    say(format_args!(
        "{} crossing(s), {failed} failed: {}",
        outcomes.len(),
        out.join("crossings.parquet").display()
    ));
    Ok(u8::from(failed > 0))
}

/// One line to stdout (a closed pipe is not an error).
fn say(line: std::fmt::Arguments) {
    crate::run::stdout::print(format_args!("{line}\n"));
}

/// A record's bytes, if it is a regular file within [`MAX_RECORD_BYTES`]; the error names it.
fn read_bounded(path: &Path) -> Result<Vec<u8>, String> {
    let meta = std::fs::metadata(path).map_err(|e| format!("cannot be read: {e}"))?;
    if !meta.is_file() {
        return Err("is not a regular file".into());
    }
    if meta.len() > MAX_RECORD_BYTES {
        return Err(format!(
            "is {} bytes, more than the {MAX_RECORD_BYTES} bytes stride reads",
            meta.len()
        ));
    }
    std::fs::read(path).map_err(|e| format!("cannot be read: {e}"))
}

fn crossings_schema() -> Schema {
    use ColumnType::*;
    [
        ("record", Str),
        ("crossing", U32),
        ("scenario", Str),
        ("status", Str),
        ("error", Str),
        ("steps_used", U32),
        ("steps_excluded", U32),
        ("exp_fs_hz", F64),
        ("exp_v_m_s", F64),
        ("exp_dlf1", F64),
        ("exp_dlf2", F64),
        ("exp_dlf3", F64),
        ("exp_dlf4", F64),
        ("exp_lp_m", F64),
        ("exp_kleg_kn_m", F64),
        ("model_kleg_kn_m", F64),
        ("exp_e0_j", F64),
        ("exp_theta0_deg", F64),
        ("step_length_m", F64),
        ("r2_min", F64),
        ("r2_mean", F64),
        ("mass_kg", F64),
        ("leg_length_m", F64),
        ("window_steps", U32),
        ("com_check_rms_mps2", F64),
    ]
    .into_iter()
    .map(|(n, t)| (n.to_string(), t))
    .collect()
}

fn steps_schema() -> Schema {
    use ColumnType::*;
    [
        ("record", Str),
        ("crossing", U32),
        ("step", U32),
        ("foot", Str),
        ("td_s", F64),
        ("to_s", F64),
        ("foot_x_m", F64),
        ("step_length_m", F64),
        ("kleg_kn_m", F64),
        ("lp_m", F64),
        ("r2", F64),
        ("theta0_deg", F64),
        ("e0_j", F64),
        ("included", Bool),
        ("reason", Str),
    ]
    .into_iter()
    .map(|(n, t)| (n.to_string(), t))
    .collect()
}

fn cell(row: &mut Row, name: &str, value: Option<Value>) {
    if let Some(v) = value {
        row.push((name.to_string(), v));
    }
}

fn f64_cell(v: f64) -> Option<Value> {
    v.is_finite().then_some(Value::F64(v))
}

fn tables(outcomes: &[Outcome], config: &GaitConfig) -> (Table, Table) {
    let mut crossings = Table::with_schema(&crossings_schema());
    let mut steps = Table::with_schema(&steps_schema());
    for (i, o) in outcomes.iter().enumerate() {
        let mut row: Row = vec![
            ("record".into(), Value::Str(o.record.clone())),
            ("crossing".into(), Value::U32(i as u32)),
            ("scenario".into(), Value::Str(config.scenario.clone())),
        ];
        cell(&mut row, "mass_kg", config.subject.mass_kg.map(Value::F64));
        cell(
            &mut row,
            "leg_length_m",
            config.subject.leg_length_m.map(Value::F64),
        );
        let figures = match &o.result {
            Err(e) => Err(e.clone()),
            Ok(c) => {
                for (k, s) in c.steps.iter().enumerate() {
                    let mut r: Row = vec![
                        ("record".into(), Value::Str(o.record.clone())),
                        ("crossing".into(), Value::U32(i as u32)),
                        ("step".into(), Value::U32(k as u32)),
                        ("foot".into(), Value::Str(s.foot.name().into())),
                        ("included".into(), Value::Bool(s.excluded.is_none())),
                    ];
                    cell(&mut r, "td_s", f64_cell(s.td_s));
                    cell(&mut r, "to_s", s.to_s.and_then(f64_cell));
                    cell(&mut r, "foot_x_m", f64_cell(s.foot_x_m));
                    cell(&mut r, "step_length_m", s.step_length_m.and_then(f64_cell));
                    cell(
                        &mut r,
                        "kleg_kn_m",
                        s.kleg_n_per_m.and_then(|k| f64_cell(k / 1000.0)),
                    );
                    cell(&mut r, "lp_m", s.lp_m.and_then(f64_cell));
                    cell(&mut r, "r2", s.r2.and_then(f64_cell));
                    cell(&mut r, "theta0_deg", f64_cell(s.theta0_deg));
                    cell(&mut r, "e0_j", s.e0_j.and_then(f64_cell));
                    cell(&mut r, "reason", s.excluded.clone().map(Value::Str));
                    steps.push(r);
                }
                c.figures.clone()
            }
        };
        match figures {
            Ok(f) => {
                row.push(("status".into(), Value::Str("ok".into())));
                row.push(("steps_used".into(), Value::U32(f.steps_used as u32)));
                row.push(("steps_excluded".into(), Value::U32(f.steps_excluded as u32)));
                row.push(("window_steps".into(), Value::U32(f.window_steps as u32)));
                let values = [
                    ("exp_fs_hz", f.fs_hz),
                    ("exp_v_m_s", f.v_mps),
                    ("exp_dlf1", f.dlf[0]),
                    ("exp_dlf2", f.dlf[1]),
                    ("exp_dlf3", f.dlf[2]),
                    ("exp_dlf4", f.dlf[3]),
                    ("exp_lp_m", f.lp_m),
                    ("exp_kleg_kn_m", f.kleg_n_per_m / 1000.0),
                    (
                        "model_kleg_kn_m",
                        f.kleg_model_n_per_m.unwrap_or(f64::NAN) / 1000.0,
                    ),
                    ("exp_e0_j", f.e0_j),
                    ("exp_theta0_deg", f.theta0_deg),
                    ("step_length_m", f.step_length_m),
                    ("r2_min", f.r2_min),
                    ("r2_mean", f.r2_mean),
                    ("com_check_rms_mps2", f.com_check_rms_mps2),
                ];
                for (name, v) in values {
                    cell(&mut row, name, f64_cell(v));
                }
                if config.subject.mass_kg.is_none() {
                    cell(&mut row, "mass_kg", f64_cell(f.mass_kg));
                }
            }
            Err(e) => {
                row.push(("status".into(), Value::Str("failed".into())));
                row.push(("error".into(), Value::Str(e)));
            }
        }
        crossings.push(row);
    }
    (crossings, steps)
}

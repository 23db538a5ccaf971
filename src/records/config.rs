//! The small YAML that says how a walking-test record is laid out (docs/records.md
//! "Configuration"): plates per foot, marker names, subject and scenario.

use crate::gaitlab::Setup;
use crate::study::keypath::key_path_at;
use crate::study::located::{Loc, StudyError, yaml_problem};
use serde::Deserialize;
use std::path::Path;

/// The configuration file of `stride gait --config`, or a study's `records:` key.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct GaitConfig {
    /// Record files (one crossing each), relative to the configuration's (or study's) folder;
    /// the command line's records are added to them.
    #[serde(default)]
    pub files: Vec<String>,
    /// The test subject.
    #[serde(default)]
    pub subject: Subject,
    /// Walking scenario (`slow`, `normal`, `free`, `fast`, …): `fast` sets the fast-walking
    /// leg fit; crossings of one scenario share the k_leg–L_p line of Fig. 36.
    #[serde(default = "default_scenario")]
    pub scenario: String,
    /// Plate numbers (1-based, in FORCE_PLATFORM order or the CSV's `fp<N>_…` columns)
    /// summed into each foot's force.
    #[serde(default)]
    pub feet: Feet,
    /// Marker names.
    #[serde(default)]
    pub markers: MarkerNames,
    /// Vertical force that marks contact, N (default 20).
    pub threshold_n: Option<f64>,
    /// Plate offsets are the mean over this first part of the record, s (default 0.25).
    pub offset_window_s: Option<f64>,
    /// Floor height in the lab frame, m (default 0).
    pub floor_z_m: Option<f64>,
    /// Heel/toe height above its lowest that still counts as on the floor, m (default 0.05).
    pub contact_height_m: Option<f64>,
    /// A vibrating floor: how the platform moved and the plates' mass above the sensors
    /// (absent: a rigid floor).
    pub platform: Option<PlatformConfig>,
}

/// How to remove a vibrating platform's inertial force from the plates (docs/records.md
/// "Vibrating floors"): the platform's motion from one source, and the plate masses.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PlatformConfig {
    /// The analog channel (C3D ANALOG:LABELS, CSV `<NAME>_mps2`) of an accelerometer on the
    /// platform: vertical, upward positive, in m/s² or g.
    pub acceleration: Option<String>,
    /// One or more platform markers whose mean height is the platform's.
    pub marker: Option<OneOrMore>,
    /// Each plate's mass above its sensors, kg: one number for every plate, or a list by plate
    /// number (FORCE_PLATFORM order).
    pub plate_mass_kg: OneOrMore<f64>,
}

/// One value or a list of them.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum OneOrMore<T = String> {
    /// A single value.
    One(T),
    /// A list.
    More(Vec<T>),
}

impl<T: Clone> OneOrMore<T> {
    /// The values as a list.
    pub fn to_vec(&self) -> Vec<T> {
        match self {
            OneOrMore::One(v) => vec![v.clone()],
            OneOrMore::More(v) => v.clone(),
        }
    }
}

/// The subject's mass and leg length.
#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Subject {
    /// Body mass, kg (default: mean total GRF over whole steps / g).
    pub mass_kg: Option<f64>,
    /// Leg length, m (a fitted L_p beyond 1.5 times it excludes the step).
    pub leg_length_m: Option<f64>,
}

/// Plates under each foot.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Feet {
    /// Left foot's plates (default 1, 4, 7).
    pub left: Vec<usize>,
    /// Right foot's plates (default 3, 6, 9).
    pub right: Vec<usize>,
}

impl Default for Feet {
    fn default() -> Self {
        Self {
            left: vec![1, 4, 7],
            right: vec![3, 6, 9],
        }
    }
}

/// Marker names (Plug-in Gait by default).
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct MarkerNames {
    /// Left heel (LHEE).
    pub left_heel: String,
    /// Right heel (RHEE).
    pub right_heel: String,
    /// Left toe (LTOE).
    pub left_toe: String,
    /// Right toe (RTOE).
    pub right_toe: String,
    /// The four pelvis markers (LASI, RASI, LPSI, RPSI).
    pub hips: [String; 4],
}

impl Default for MarkerNames {
    fn default() -> Self {
        Self {
            left_heel: "LHEE".into(),
            right_heel: "RHEE".into(),
            left_toe: "LTOE".into(),
            right_toe: "RTOE".into(),
            hips: ["LASI", "RASI", "LPSI", "RPSI"].map(String::from),
        }
    }
}

/// Whether a YAML text is a study: its top-level `study:` key.
#[derive(Deserialize)]
struct Probe {
    study: Option<serde::de::IgnoredAny>,
}

/// A study's `records:` key (its other keys are the study's own).
#[derive(Deserialize)]
struct InStudy {
    records: Option<GaitConfig>,
}

fn default_scenario() -> String {
    "normal".into()
}

impl Default for GaitConfig {
    fn default() -> Self {
        Self {
            files: Vec::new(),
            subject: Subject::default(),
            scenario: default_scenario(),
            feet: Feet::default(),
            markers: MarkerNames::default(),
            threshold_n: None,
            offset_window_s: None,
            floor_z_m: None,
            contact_height_m: None,
            platform: None,
        }
    }
}

impl GaitConfig {
    /// Parse the configuration `text` of `path`, or its `records:` key when it is a study
    /// (it has the top-level `study:` key); errors are located like study errors, with key
    /// paths from the file's top (`records.feet.left` in a study).
    pub fn parse(path: &Path, text: &str) -> Result<Self, StudyError> {
        let in_study = serde_saphyr::from_str::<Probe>(text).is_ok_and(|p| p.study.is_some());
        let located = |e: serde_saphyr::Error| {
            let loc = e.location().map(Loc::from).unwrap_or_default();
            let key = key_path_at(text, loc.line as usize, loc.column as usize);
            let problem = yaml_problem(&e);
            // The study's hints name the study's keys; this file's keys are in records.md.
            StudyError::new(path, loc, key, problem.message)
                .with_source(text)
                .help("check the key against docs/records.md, \"Configuration\"")
        };
        let config = if in_study {
            serde_saphyr::from_str::<InStudy>(text)
                .map_err(located)?
                .records
                .ok_or_else(|| {
                    StudyError::new(
                        path,
                        Loc::default(),
                        "records",
                        "the study has no `records:` key, which `stride gait` reads",
                    )
                    .help("add `records:` with the records' layout (docs/records.md, \"Configuration\"), or pass a layout file")
                })?
        } else {
            serde_saphyr::from_str::<GaitConfig>(text).map_err(located)?
        };
        config.check().map_err(|(key, message)| {
            // The key's line: its last part's first mention (inside `records:` in a study).
            let start = if in_study {
                text.lines()
                    .position(|l| l.starts_with("records:"))
                    .unwrap_or(0)
            } else {
                0
            };
            let last = key.rsplit('.').next().unwrap_or(&key);
            let line = text
                .lines()
                .enumerate()
                .skip(start)
                .find(|(_, l)| l.contains(last))
                .map_or(0, |(i, _)| i as u32 + 1);
            let key = if in_study {
                format!("records.{key}")
            } else {
                key
            };
            StudyError::new(path, Loc { line, column: 1 }, key, message)
                .with_source(text)
                .help("see docs/records.md, \"Configuration\"")
        })?;
        Ok(config)
    }

    fn check(&self) -> Result<(), (String, String)> {
        let positive = [
            ("subject.mass_kg", self.subject.mass_kg),
            ("subject.leg_length_m", self.subject.leg_length_m),
            ("threshold_n", self.threshold_n),
            ("offset_window_s", self.offset_window_s),
            ("contact_height_m", self.contact_height_m),
        ];
        for (key, value) in positive {
            if let Some(v) = value.filter(|v| !(v.is_finite() && *v > 0.0)) {
                return Err((key.into(), format!("must be positive, got {v}")));
            }
        }
        for (key, plates) in [
            ("feet.left", &self.feet.left),
            ("feet.right", &self.feet.right),
        ] {
            if plates.is_empty() || plates.contains(&0) {
                return Err((
                    key.into(),
                    format!("lists plate numbers from 1, got {plates:?}"),
                ));
            }
        }
        if let Some(p) = &self.platform {
            self.check_platform(p)?;
        }
        Ok(())
    }

    fn check_platform(&self, p: &PlatformConfig) -> Result<(), (String, String)> {
        let markers = p.marker.as_ref().map(OneOrMore::to_vec);
        match (&p.acceleration, &markers) {
            (Some(_), Some(_)) | (None, None) => {
                return Err((
                    "platform".into(),
                    "names the platform's motion once: `acceleration: CHANNEL` or `marker: NAME` (or a list of names)"
                        .into(),
                ));
            }
            (_, Some(m)) if m.is_empty() => {
                return Err(("platform.marker".into(), "lists no marker".into()));
            }
            _ => {}
        }
        let masses = p.plate_mass_kg.to_vec();
        if let Some(m) = masses.iter().find(|m| !(m.is_finite() && **m >= 0.0)) {
            return Err((
                "platform.plate_mass_kg".into(),
                format!("must be zero or positive, got {m}"),
            ));
        }
        if let OneOrMore::More(list) = &p.plate_mass_kg
            && let Some(n) = self
                .feet
                .left
                .iter()
                .chain(&self.feet.right)
                .find(|&&n| n > list.len())
        {
            return Err((
                "platform.plate_mass_kg".into(),
                format!(
                    "lists {} plate(s), but plate {n} is under a foot: give one mass per plate up to the last one used, or one number for all",
                    list.len()
                ),
            ));
        }
        Ok(())
    }

    /// The processing setup (plates 0-based).
    pub fn setup(&self) -> Setup {
        let d = Setup::default();
        Setup {
            feet: [&self.feet.left, &self.feet.right].map(|p| p.iter().map(|n| n - 1).collect()),
            mass_kg: self.subject.mass_kg,
            leg_length_m: self.subject.leg_length_m,
            fast: self.scenario.eq_ignore_ascii_case("fast"),
            threshold_n: self.threshold_n.unwrap_or(d.threshold_n),
            offset_window_s: self.offset_window_s.unwrap_or(d.offset_window_s),
            floor_z_m: self.floor_z_m.unwrap_or(d.floor_z_m),
            contact_height_m: self.contact_height_m.unwrap_or(d.contact_height_m),
            plate_mass_kg: self.platform.as_ref().map(|p| match &p.plate_mass_kg {
                OneOrMore::One(m) => {
                    let last = self.feet.left.iter().chain(&self.feet.right).max();
                    vec![*m; last.copied().unwrap_or(0)]
                }
                OneOrMore::More(list) => list.clone(),
            }),
        }
    }

    /// Marker names in the order of [`crate::gaitlab::Markers`]: heels, toes, hips.
    pub fn marker_names(&self) -> [&str; 8] {
        let m = &self.markers;
        [
            &m.left_heel,
            &m.right_heel,
            &m.left_toe,
            &m.right_toe,
            &m.hips[0],
            &m.hips[1],
            &m.hips[2],
            &m.hips[3],
        ]
        .map(String::as_str)
    }
}

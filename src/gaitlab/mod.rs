//! From a walking-test record (force plates and markers of one crossing) to the experimental
//! gait and model parameters of Section 3.3.2 and Table A.1: f_s, v, DLF1–4, step lengths,
//! and per step the leg stiffness and rest length (Fig. 33), the attack angle θ0 and the
//! energy E0 of Eq. 30 (docs/records.md).
//!
//! Numerical core: the readers in `records` hand over a [`Trial`] (SI units, lab frame with x
//! along the walkway and z up); nothing here reads a file.

mod com;
pub mod filter;
mod platform;
mod process;

pub use process::{fit_scenario_stiffness, process};

/// Left or right foot.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Side {
    /// Left foot.
    Left,
    /// Right foot.
    Right,
}

impl Side {
    /// Both sides, in the order of every per-foot pair.
    pub const BOTH: [Side; 2] = [Side::Left, Side::Right];

    /// `left` or `right`, as in the outputs.
    pub fn name(self) -> &'static str {
        match self {
            Side::Left => "left",
            Side::Right => "right",
        }
    }
}

/// One force plate's ground reaction force on the foot, lab frame, N.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PlateForce {
    /// Vertical component, upward positive.
    pub vertical_n: Vec<f64>,
    /// Component along the walkway (lab +x).
    pub longitudinal_n: Vec<f64>,
}

/// A marker trajectory, m, lab frame; NaN where the marker was not seen.
pub type Track = Vec<[f64; 3]>;

/// The markers the processing needs, left then right.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Markers {
    /// Heel markers (LHEE, RHEE).
    pub heels: [Track; 2],
    /// Toe markers (LTOE, RTOE).
    pub toes: [Track; 2],
    /// The four pelvis markers (LASI, RASI, LPSI, RPSI): the CoM is 10 cm above their mean.
    pub hips: [Track; 4],
}

/// One crossing as recorded: every plate's force at the analog rate and the markers at the
/// camera rate, both from t = 0.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Trial {
    /// Force samples per second, Hz.
    pub force_rate_hz: f64,
    /// Every plate, in the record's order.
    pub plates: Vec<PlateForce>,
    /// Marker samples per second, Hz.
    pub marker_rate_hz: f64,
    /// Marker trajectories.
    pub markers: Markers,
    /// How the platform under the plates moved (a vibrating floor), or `None` (rigid).
    pub platform: Option<PlatformMotion>,
}

/// A vibrating platform's vertical motion as recorded (upward positive).
#[derive(Clone, Debug, PartialEq)]
pub enum PlatformMotion {
    /// An accelerometer on the platform, m/s², at the force rate.
    Acceleration(Vec<f64>),
    /// The heights of one or more platform markers, m, at the marker rate (NaN where not
    /// seen): their mean is filtered like every marker (6 Hz) and differentiated twice.
    Markers(Vec<Vec<f64>>),
}

/// How a trial is processed: which plates a foot treads on, the subject and the scenario.
#[derive(Clone, Debug, PartialEq)]
pub struct Setup {
    /// Plate indices (0-based, into [`Trial::plates`]) summed into each foot's force, left
    /// then right (FP1 + FP4 + FP7 in Fig. 28b).
    pub feet: [Vec<usize>; 2],
    /// Subject mass, kg; `None`: the mean total vertical GRF over whole steps / g.
    pub mass_kg: Option<f64>,
    /// Subject leg length, m: a fitted rest length beyond 1.5 times it excludes the step.
    pub leg_length_m: Option<f64>,
    /// Fast walking: the R² threshold is 0.55 and the fit leaves out the segment between the
    /// two force peaks (else 0.77 with the whole stance).
    pub fast: bool,
    /// Vertical force that marks contact, N.
    pub threshold_n: f64,
    /// Each plate's offset is its mean over this first part of the record, s.
    pub offset_window_s: f64,
    /// Floor height in the lab frame, m (the foot points lie on it).
    pub floor_z_m: f64,
    /// A touch-down (toe-off) counts as confirmed when the heel or toe (the toe) is within this
    /// height of its lowest position in the record, m (Fig. 34).
    pub contact_height_m: f64,
    /// A vibrating floor: each plate's mass above its sensors, kg (index as
    /// [`Trial::plates`]), whose inertial force is subtracted; `None`: a rigid floor.
    pub plate_mass_kg: Option<Vec<f64>>,
}

impl Default for Setup {
    fn default() -> Self {
        Self {
            feet: [Vec::new(), Vec::new()],
            mass_kg: None,
            leg_length_m: None,
            fast: false,
            threshold_n: 20.0,
            offset_window_s: 0.25,
            floor_z_m: 0.0,
            contact_height_m: 0.05,
            plate_mass_kg: None,
        }
    }
}

/// R² below which a step's leg fit is excluded: 0.77 for slow to normal walking, 0.55 for fast
/// walking (Section 3.3.2.2).
pub fn r2_threshold(fast: bool) -> f64 {
    if fast { 0.55 } else { 0.77 }
}

/// Grid of the processed signals, Hz (Section 3.3.2.1).
pub const PROCESS_RATE_HZ: f64 = 100.0;

/// One stance of one foot (a step in `steps.parquet`).
#[derive(Clone, Debug, PartialEq)]
pub struct Step {
    /// The foot.
    pub foot: Side,
    /// Touch-down, s.
    pub td_s: f64,
    /// Toe-off, s (`None`: still in contact when the record ends).
    pub to_s: Option<f64>,
    /// Foot point along the walkway (mean of heel and toe over the stance), m.
    pub foot_x_m: f64,
    /// Distance from the previous touch-down's foot point, m.
    pub step_length_m: Option<f64>,
    /// Leg force vs leg length fit: k_leg,exp = |slope|, N/m.
    pub kleg_n_per_m: Option<f64>,
    /// The fit's length intercept L_p,exp, m.
    pub lp_m: Option<f64>,
    /// The fit's R².
    pub r2: Option<f64>,
    /// Attack angle at touch-down, degrees from the horizontal.
    pub theta0_deg: f64,
    /// E of Eq. 30 at touch-down with the crossing's k_leg and L_p, J.
    pub e0_j: Option<f64>,
    /// Why the step is left out of the crossing's means (`None`: it is used).
    pub excluded: Option<String>,
}

/// The figures of one crossing (Table A.1's experimental columns and how they were got).
#[derive(Clone, Debug, PartialEq)]
pub struct Figures {
    /// Step frequency, Hz: the spectrum's peak line.
    pub fs_hz: f64,
    /// Forward speed from the first and last touch-down, m/s.
    pub v_mps: f64,
    /// DLF1..DLF4: amplitudes of the total vertical GRF at h·f_s / W.
    pub dlf: [f64; 4],
    /// Mean step length, m.
    pub step_length_m: f64,
    /// Mean L_p,exp over the used steps, m.
    pub lp_m: f64,
    /// Mean k_leg,exp over the used steps, N/m.
    pub kleg_n_per_m: f64,
    /// Model k_leg of the scenario's k_leg–L_p line at this crossing's L_p (Fig. 36), N/m;
    /// set by [`fit_scenario_stiffness`].
    pub kleg_model_n_per_m: Option<f64>,
    /// Mean E0,exp, J.
    pub e0_j: f64,
    /// Mean θ0,exp, degrees.
    pub theta0_deg: f64,
    /// Steps used and left out.
    pub steps_used: usize,
    /// Steps left out (fit, markers, incomplete stance).
    pub steps_excluded: usize,
    /// Smallest and mean R² of the used steps.
    pub r2_min: f64,
    /// Mean R² of the used steps.
    pub r2_mean: f64,
    /// Mass used, kg.
    pub mass_kg: f64,
    /// RMS of the CoM's vertical acceleration (markers) minus (GRF − W)/m, m/s² (Fig. 32).
    pub com_check_rms_mps2: f64,
    /// Whole steps in the Fourier window.
    pub window_steps: usize,
}

/// A processed crossing: its steps, and its figures or why it has none.
#[derive(Clone, Debug, PartialEq)]
pub struct Crossing {
    /// Every stance found, in touch-down order.
    pub steps: Vec<Step>,
    /// The crossing's figures, or why there are none (e.g. fewer than four valid steps).
    pub figures: Result<Figures, String>,
}

/// Valid steps a crossing needs for figures.
pub const MIN_VALID_STEPS: usize = 4;

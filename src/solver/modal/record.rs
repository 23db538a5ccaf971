//! The outputs of the modal step loops, collected sample by sample: the accelerations at the
//! response points, the bodies' peaks and the series when recorded.

use super::LinearSystem;
use super::groups::ActiveSet;
use super::vector::{ModeVector, dot};
use crate::solver::response::Series;

/// What the step loop produces, before it is named.
pub(super) struct Outputs {
    /// Per response point, the acceleration at every sample, m/s².
    pub(super) accelerations: Vec<Vec<f64>>,
    /// Per group, the largest |ü_p| of its SMD body (None for MF), m/s².
    pub(super) body_max: Vec<Option<f64>>,
    /// The series, when recorded.
    pub(super) series: Option<Series>,
}

/// Collects the outputs sample by sample.
pub(super) struct PointRecorder<V> {
    /// Per response point, φ_i(x_r).
    point_phi: Vec<V>,
    accelerations: Vec<Vec<f64>>,
    series: Option<Series>,
}

impl<V: ModeVector> PointRecorder<V> {
    pub(super) fn new(model: &LinearSystem, steps: usize, record_series: bool) -> Self {
        let samples = steps + 1;
        let m = model.modes.len();
        let series = record_series.then(|| {
            let mut channels = Vec::new();
            for name in &model.point_names {
                channels.push((format!("a_{name}_mps2"), Vec::with_capacity(samples)));
                channels.push((format!("y_{name}_m"), Vec::with_capacity(samples)));
            }
            for i in 0..m {
                channels.push((format!("y_mode{}_m", i + 1), Vec::with_capacity(samples)));
            }
            Series {
                t_s: Vec::with_capacity(samples),
                channels,
            }
        });
        Self {
            point_phi: model
                .point_phi
                .iter()
                .map(|phi| V::from_fn(m, |i| phi[i]))
                .collect(),
            accelerations: vec![Vec::with_capacity(samples); model.point_names.len()],
            series,
        }
    }

    /// The outputs, with the body peaks of `set`.
    pub(super) fn finish<B: Default>(self, set: ActiveSet<'_, V, B>) -> Outputs {
        Outputs {
            accelerations: self.accelerations,
            body_max: set.body_max(),
            series: self.series,
        }
    }

    /// Record the sample at `t_s` from the modal displacements and accelerations.
    #[inline(always)]
    pub(super) fn record(&mut self, t_s: f64, y: &V, ydd: &V) {
        for (acc, phi) in self.accelerations.iter_mut().zip(&self.point_phi) {
            acc.push(dot(phi, ydd));
        }
        if let Some(series) = &mut self.series {
            series.t_s.push(t_s);
            let (per_point, per_mode) = series.channels.split_at_mut(2 * self.point_phi.len());
            for ((pair, acc), phi) in per_point
                .chunks_mut(2)
                .zip(&self.accelerations)
                .zip(&self.point_phi)
            {
                pair[0].1.push(acc[acc.len() - 1]);
                pair[1].1.push(dot(phi, y));
            }
            for (c, yi) in per_mode.iter_mut().zip(y.values()) {
                c.1.push(*yi);
            }
        }
    }
}

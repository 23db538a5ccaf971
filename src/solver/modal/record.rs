//! The outputs of the modal step loops, collected sample by sample: the accelerations at the
//! response points, the bodies' peaks, and the series handed to a sink when recorded.

use super::LinearSystem;
use super::groups::ActiveSet;
use super::vector::{ModeVector, dot};
use crate::solver::response::SeriesSink;

/// What the step loop produces, before it is named.
pub(super) struct Outputs {
    /// Per response point, the acceleration at every sample, m/s².
    pub(super) accelerations: Vec<Vec<f64>>,
    /// Per group, the largest |ü_p| of its SMD body (None for MF), m/s².
    pub(super) body_max: Vec<Option<f64>>,
}

/// Collects the outputs sample by sample.
pub(super) struct PointRecorder<'s, V> {
    /// Per response point, φ_i(x_r).
    point_phi: Vec<V>,
    accelerations: Vec<Vec<f64>>,
    /// Where the series go, with the values of one sample (reused).
    sink: Option<(&'s mut dyn SeriesSink, Vec<f64>)>,
}

impl<'s, V: ModeVector> PointRecorder<'s, V> {
    /// Channels: per point `a_<name>_mps2` and `y_<name>_m`, then per mode `y_mode<i>_m`.
    pub(super) fn new(
        model: &LinearSystem,
        steps: usize,
        sink: Option<&'s mut dyn SeriesSink>,
    ) -> Self {
        let samples = steps + 1;
        let m = model.modes.len();
        let sink = sink.map(|sink| {
            let mut channels = Vec::new();
            for name in &model.point_names {
                channels.push(format!("a_{name}_mps2"));
                channels.push(format!("y_{name}_m"));
            }
            channels.extend((0..m).map(|i| format!("y_mode{}_m", i + 1)));
            let values = Vec::with_capacity(channels.len());
            sink.channels(channels);
            (sink, values)
        });
        Self {
            point_phi: model
                .point_phi
                .iter()
                .map(|phi| V::from_fn(m, |i| phi[i]))
                .collect(),
            accelerations: vec![Vec::with_capacity(samples); model.point_names.len()],
            sink,
        }
    }

    /// The outputs, with the body peaks of `set`.
    pub(super) fn finish<B: Default>(self, set: ActiveSet<'_, V, B>) -> Outputs {
        self.outputs(set.body_max())
    }

    /// The outputs, with the bodies' peaks `body_max` (per group, in input order).
    pub(super) fn outputs(self, body_max: Vec<Option<f64>>) -> Outputs {
        Outputs {
            accelerations: self.accelerations,
            body_max,
        }
    }

    /// Record the sample at `t_s` from the modal displacements and accelerations.
    #[inline(always)]
    pub(super) fn record(&mut self, t_s: f64, y: &V, ydd: &V) {
        for (acc, phi) in self.accelerations.iter_mut().zip(&self.point_phi) {
            acc.push(dot(phi, ydd));
        }
        if let Some((sink, values)) = &mut self.sink {
            values.clear();
            for (acc, phi) in self.accelerations.iter().zip(&self.point_phi) {
                values.push(acc[acc.len() - 1]);
                values.push(dot(phi, y));
            }
            values.extend_from_slice(y.values());
            sink.sample(t_s, values);
        }
    }
}

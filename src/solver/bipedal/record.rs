//! Recording: the gait samples and response points of each sample, and the time series handed
//! to a sink when they are asked.

use super::Foot;
use super::ground::Ground;
use super::run::Run;
use crate::pedestrian::bipedal::LegForce;
use crate::solver::response::SeriesSink;

/// Where the series go (when asked), with the values of one sample (reused).
pub(super) struct SeriesRecorder<'s> {
    sink: &'s mut dyn SeriesSink,
    values: Vec<f64>,
}

const WALKER_CHANNELS: [&str; 9] = [
    "x_m",
    "z_m",
    "grf_right_n",
    "grf_left_n",
    "grf_total_n",
    "y_right_m",
    "y_left_m",
    "energy_j",
    "work_j",
];

impl<Gr: Ground> Run<'_, Gr> {
    /// Record sample n from the k1 evaluation (forces, accelerations, channels).
    pub(super) fn record(&mut self) {
        let k1 = &self.scratch.k1;
        let nm = self.ground.n_modes();
        for ((_, phi), series) in self.points_phi.iter().zip(&mut self.points) {
            series.push(
                phi.iter()
                    .enumerate()
                    .map(|(i, p)| p * k1.modes[nm + i])
                    .sum(),
            );
        }
        for (w, a) in self.walkers.iter_mut().zip(&self.legs) {
            if w.active {
                w.sample(self.n, a);
            }
        }
        let Some(rec) = &mut self.recorder else {
            return;
        };
        rec.values.clear();
        let walkers = self.walkers.iter().zip(&self.y.peds).zip(&self.legs);
        for ((w, s), a) in walkers {
            let (active, lead_right) = (w.active, w.lead.foot == Foot::Right);
            let f = |l: Option<LegForce>| {
                if active {
                    l.map_or(0.0, |f| f.fz_n)
                } else {
                    0.0
                }
            };
            let (fl, ft) = (f(Some(a.lead)), f(a.trail));
            let (yl, yt) = (
                a.y_lead,
                if w.trail.is_some() {
                    a.y_trail
                } else {
                    a.y_lead
                },
            );
            let (fr, fle, yr, yle) = if lead_right {
                (fl, ft, yl, yt)
            } else {
                (ft, fl, yt, yl)
            };
            let energy = if active {
                w.energy(&self.ground, self.frame, s, &self.y.modes)
            } else {
                0.0
            };
            rec.values
                .extend([s[0], s[1], fr, fle, fl + ft, yr, yle, energy, s[4]]);
        }
        rec.values
            .extend(self.points.iter().map(|p| p[p.len() - 1]));
        rec.sink.sample(self.t, &rec.values);
    }
}

impl<'s> SeriesRecorder<'s> {
    /// Declare the channels to `sink`: per walker `p{i}_…`, then per response point of
    /// `points_phi` `a_{name}_mps2`.
    pub(super) fn new(
        sink: &'s mut dyn SeriesSink,
        walkers: usize,
        points_phi: &[(String, Vec<f64>)],
    ) -> Self {
        let mut channels = Vec::new();
        for i in 0..walkers {
            channels.extend(WALKER_CHANNELS.iter().map(|name| format!("p{i}_{name}")));
        }
        channels.extend(points_phi.iter().map(|(name, _)| format!("a_{name}_mps2")));
        let values = Vec::with_capacity(channels.len());
        sink.channels(channels);
        Self { sink, values }
    }
}

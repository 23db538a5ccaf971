//! Recording: the gait samples and response points of each sample, and the time series when
//! they are asked.

use super::Foot;
use super::ground::Ground;
use super::run::Run;
use crate::pedestrian::bipedal::LegForce;
use crate::solver::response::Series;

/// Recorded channels (when asked).
pub(super) struct SeriesRecorder {
    pub(super) t: Vec<f64>,
    pub(super) per_walker: Vec<[Vec<f64>; 9]>,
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

impl<Gr: Ground> Run<Gr> {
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
        rec.t.push(self.t);
        let walkers = self.walkers.iter().zip(&self.y.peds).zip(&self.legs);
        for (((w, s), a), ch) in walkers.zip(&mut rec.per_walker) {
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
            for (c, v) in ch
                .iter_mut()
                .zip([s[0], s[1], fr, fle, fl + ft, yr, yle, energy, s[4]])
            {
                c.push(v);
            }
        }
    }
}

impl SeriesRecorder {
    /// The series: per walker its channels `p{i}_…`, then per response point `a_{name}_mps2`
    /// from the point names of `points_phi` and the histories `points`.
    pub(super) fn into_series(
        self,
        points_phi: &[(String, Vec<f64>)],
        points: &[Vec<f64>],
    ) -> Series {
        let mut channels = Vec::new();
        for (i, ch) in self.per_walker.into_iter().enumerate() {
            for (name, values) in WALKER_CHANNELS.iter().zip(ch) {
                channels.push((format!("p{i}_{name}"), values));
            }
        }
        for ((name, _), values) in points_phi.iter().zip(points) {
            channels.push((format!("a_{name}_mps2"), values.clone()));
        }
        Series {
            t_s: self.t,
            channels,
        }
    }
}

//! A run in progress: its setup per ground kind, the entry of each pedestrian, the walker
//! checks after a step, the run loops and the response.

use super::biped::{Biped, Contact, Legs, Trail, norm};
use super::events::toe_off;
use super::ground::{Ground, Modal, Platform, Rigid};
use super::quiet::Resume;
use super::record::SeriesRecorder;
use super::state::{State, ab4_weights};
use super::step::{Multistep, Scratch, Stages};
use super::{
    BipedalPedestrian, EventKind, Foot, GaitEvent, GaitIntegrator, GaitResponse, GaitSettings,
    PedestrianOutcome, StartState,
};
use crate::pedestrian::bipedal::{DampingTransition, Dof, Energy, energy_j};
use crate::solver::response::{
    Counters, GaitStatus, Interval, PointResponse, Response, SeriesSink, StepRecord,
};
use crate::structure::{Structure, Surface};

/// Simulate `pedestrians` (with resolved `starts`) on `surface`, monomorphised for its kind.
pub(super) fn run_on(
    surface: &Surface,
    pedestrians: &[BipedalPedestrian],
    starts: &[StartState],
    settings: &GaitSettings,
    sink: Option<&mut dyn SeriesSink>,
) -> GaitResponse {
    fn complete<Gr: Ground>(mut run: Run<'_, Gr>) -> GaitResponse {
        run.run_to_end();
        run.finish()
    }
    let args = (pedestrians, starts, settings);
    match surface {
        Surface::Rigid => complete(Run::new(Rigid, Vec::new(), args, sink)),
        Surface::Prescribed(m) => complete(Run::new(
            Platform::new(*m, settings.dt_s),
            Vec::new(),
            args,
            sink,
        )),
        Surface::Modal(s) => complete(Run::new(Modal::new(s), response_points(s), args, sink)),
    }
}

/// Response points of a structure with the mode-shape values there.
pub(super) fn response_points(s: &Structure) -> Vec<(String, Vec<f64>)> {
    s.points
        .iter()
        .map(|p| {
            (
                p.name.clone(),
                s.modes.iter().map(|m| m.shape.value(p.x_m)).collect(),
            )
        })
        .collect()
}

/// A run in progress.
pub(super) struct Run<'s, Gr: Ground> {
    pub(super) ground: Gr,
    pub(super) walkers: Vec<Biped<Gr::Spot>>,
    pub(super) points_phi: Vec<(String, Vec<f64>)>,
    pub(super) points: Vec<Vec<f64>>,
    pub(super) y: State,
    /// The ground's frame at `t`.
    pub(super) frame: Gr::Frame,
    pub(super) t: f64,
    pub(super) n: usize,
    pub(super) end_n: Option<usize>,
    pub(super) dt: f64,
    pub(super) tail_s: f64,
    pub(super) transient_s: f64,
    pub(super) events: Vec<GaitEvent>,
    pub(super) legs: Vec<Legs>,
    pub(super) scratch: Scratch,
    /// Rates for Adams–Bashforth 4 (`None`: RK4 throughout).
    pub(super) multistep: Option<Multistep>,
    pub(super) recorder: Option<SeriesRecorder<'s>>,
    /// Steps by Adams–Bashforth 4 and event-location iterations so far (the rest of
    /// [`Counters`] is counted at the end).
    pub(super) counters: Counters,
}

impl<'s, Gr: Ground> Run<'s, Gr> {
    /// A run on `ground` with modal response points `points_phi` (name, φ_i there); `args` are
    /// the pedestrians, their start states and the settings; the series go to `sink`.
    pub(super) fn new(
        ground: Gr,
        points_phi: Vec<(String, Vec<f64>)>,
        args: (&[BipedalPedestrian], &[StartState], &GaitSettings),
        sink: Option<&'s mut dyn SeriesSink>,
    ) -> Self {
        let (pedestrians, starts, settings) = args;
        let record = sink.is_some();
        let nm = ground.n_modes();
        let dt = settings.dt_s;
        let walkers: Vec<Biped<Gr::Spot>> = pedestrians
            .iter()
            .zip(starts)
            .map(|(p, s)| Biped::new(p, *s, settings, record, ground.spot(0.0, p.direction)))
            .collect();
        let np = walkers.len();
        let end_n = settings.duration_s.map(|d| (d / dt).round() as usize);
        let buf = || State::zeros(nm, np);
        let recorder = sink.map(|sink| SeriesRecorder::new(sink, np, &points_phi));
        Self {
            points: vec![Vec::new(); points_phi.len()],
            points_phi,
            legs: vec![Legs::default(); np],
            recorder,
            frame: ground.frame(0.0),
            counters: Counters::default(),
            ground,
            walkers,
            y: buf(),
            t: 0.0,
            n: 0,
            end_n,
            dt,
            tail_s: settings.tail_s,
            transient_s: settings.transient_s,
            events: Vec::new(),
            scratch: Scratch {
                k1: buf(),
                stages: Stages {
                    k2: buf(),
                    k3: buf(),
                    k4: buf(),
                    tmp: buf(),
                },
                trial: buf(),
                next: buf(),
                on_ab4: vec![false; np],
                event: vec![false; np],
                path: Default::default(),
            },
            multistep: (settings.integrator == GaitIntegrator::Ab4).then(|| Multistep {
                weights: ab4_weights(dt),
                now: buf(),
                past: [buf(), buf(), buf()],
                modes_filled: if nm == 0 { 3 } else { 0 },
                filled: vec![0; np],
            }),
        }
    }

    /// Place walkers whose entry is at sample n at their first touch-down.
    pub(super) fn activate(&mut self) {
        let (g, frame) = (&self.ground, self.frame);
        for (wi, w) in self.walkers.iter_mut().enumerate() {
            if w.entry_step != self.n || w.active || w.done {
                continue;
            }
            if let Some(ms) = &mut self.multistep {
                if g.n_modes() == 0 {
                    ms.restart_walker(wi);
                } else {
                    ms.restart();
                }
            }
            let st = w.start;
            let lp = w.p.rest_length_m;
            let (sin0, cos0) = st.attack_angle_deg.to_radians().sin_cos();
            let x_lead = w.x0_m + lp * cos0;
            let x_trail = x_lead - st.step_length_m;
            let (spot_l, spot_t) = (g.spot(x_lead, w.direction), g.spot(x_trail, w.direction));
            let (y_lead, _) = g.motion(frame, &spot_l, &self.y.modes);
            let (y_trail, _) = g.motion(frame, &spot_t, &self.y.modes);
            let z = y_lead + lp * sin0;
            self.y.peds[wi] = [
                w.x0_m,
                z,
                st.forward_velocity_mps,
                st.vertical_velocity_mps,
                0.0,
            ];
            let lt0 = norm(w.x0_m - x_trail, z - y_trail);
            w.lead = Contact {
                x_m: x_lead,
                foot: Foot::Right,
                spot: spot_l,
            };
            w.trail = Some(Trail {
                contact: Contact {
                    x_m: x_trail,
                    foot: Foot::Left,
                    spot: spot_t,
                },
                transition: DampingTransition::new(lt0, lp),
            });
            w.active = true;
            w.passed = false;
            w.last_td_s = self.t;
            if let Some(end) = self.end_n {
                w.grf
                    .reserve((end + 1).saturating_sub(w.entry_step + w.grf_skip));
            }
            w.e0 = match (w.p.dof, st.energy_j, w.p.energy) {
                (Dof::One, _, _) => 0.0,
                (Dof::Two, Some(e), _) | (Dof::Two, None, Energy::Joules(e)) => e,
                (Dof::Two, None, Energy::Initial) => energy_j(
                    &w.p,
                    z,
                    [st.forward_velocity_mps, st.vertical_velocity_mps],
                    &[lp, lt0],
                ),
            };
            if w.p.dof == Dof::Two {
                w.start.energy_j = Some(w.e0);
            }
            let phase = g.phase_deg(self.t, frame, &w.lead.spot, &self.y.modes);
            w.steps.push(StepRecord {
                td_time_s: self.t,
                td_com_x_m: w.x0_m,
                foot_x_m: x_lead,
                foot_y_m: y_lead,
                attack_angle_deg: st.attack_angle_deg,
                td_vertical_velocity_mps: st.vertical_velocity_mps,
                td_forward_velocity_mps: st.forward_velocity_mps,
                step_length_m: st.step_length_m,
                surface_phase_deg: phase,
                to_time_s: None,
                max_leg_grf_n: 0.0,
                min_axial_n: f64::INFINITY,
            });
            self.events.push(GaitEvent {
                pedestrian: wi,
                kind: EventKind::TouchDown,
                t_s: self.t,
                foot: Foot::Right,
                foot_x_m: x_lead,
            });
            if lt0 >= lp {
                toe_off(w, wi, self.t, &mut self.events);
            }
        }
    }

    /// Fall, backwards, stall and exit checks after a step; the end time is set once every
    /// walker is done. A walker that changes starts a new AB4 stretch; one that stops on a
    /// structure takes its load off at once, and restarts everything.
    pub(super) fn check_walkers(&mut self) {
        let length = self.ground.length_m();
        let modes = self.ground.n_modes() > 0;
        let mut changed = false;
        for (wi, (w, s)) in self.walkers.iter_mut().zip(&self.y.peds).enumerate() {
            if !(w.active && w.check(&self.ground, self.frame, s, &self.y.modes, self.t, length)) {
                continue;
            }
            changed = true;
            if let Some(ms) = &mut self.multistep {
                if modes && !w.active {
                    ms.restart();
                } else {
                    ms.restart_walker(wi);
                }
            }
        }
        if changed {
            self.end_if_all_done();
        }
    }

    /// Set the end time `tail_s` from now once every walker is done.
    pub(super) fn end_if_all_done(&mut self) {
        if self.walkers.iter().all(|w| w.done) {
            let stop = ((self.t + self.tail_s) / self.dt).round() as usize;
            self.end_n = Some(self.end_n.map_or(stop, |e| e.min(stop)));
        }
    }

    /// Run until the end time (duration, or all pedestrians gone plus the tail).
    pub(super) fn run_to_end(&mut self) {
        let mut resume = Resume::Top;
        loop {
            if resume == Resume::Top {
                self.activate();
                self.control();
                self.first_stage(true);
                self.record();
            }
            if self.end_n.is_some_and(|e| self.n >= e) {
                break;
            }
            self.step();
            self.check_walkers();
            resume = self.quiet_steps(true);
        }
    }

    /// Step until walker 0 has at least `steps` touch-downs or stops walking; false if stopped.
    pub(super) fn run_until_steps(&mut self, steps: usize) -> bool {
        let mut resume = Resume::Top;
        while self.walkers[0].steps.len() < steps {
            if !self.walkers[0].status.is_walking() || self.end_n.is_some_and(|e| self.n >= e) {
                return false;
            }
            if resume == Resume::Top {
                self.activate();
                self.control();
                self.first_stage(false);
            }
            self.step();
            self.check_walkers();
            resume = if self.walkers[0].steps.len() < steps {
                self.quiet_steps(false)
            } else {
                Resume::Top
            };
        }
        true
    }

    /// Biped 0's steps, status and resolved start (for convergence).
    pub(super) fn first_walker(&self) -> (&[StepRecord], GaitStatus, StartState) {
        let w = &self.walkers[0];
        (&w.steps, w.status, w.start)
    }

    /// The work done so far: every step is an RK4 step but those Adams–Bashforth 4 took.
    pub(super) fn counters(&self) -> Counters {
        let steps = self.n as u64;
        Counters {
            steps,
            rk4_steps: steps - self.counters.ab4_steps,
            gait_events: self.events.len() as u64,
            ..self.counters
        }
    }

    /// The response: points and window on a structure, each walker's trace with its events,
    /// the series when recorded.
    pub(super) fn finish(self) -> GaitResponse {
        let dt = self.dt;
        let counters = self.counters();
        let window = match self.ground.length_m() {
            Some(_) => {
                let start = self
                    .walkers
                    .iter()
                    .map(|w| w.entry_time_s)
                    .fold(f64::INFINITY, f64::min);
                let end = self
                    .walkers
                    .iter()
                    .map(|w| w.exited_at.unwrap_or(self.t))
                    .fold(0.0, f64::max);
                let samples = self.points.first().map_or(0, Vec::len);
                let record_end_s = samples.saturating_sub(1) as f64 * dt;
                vec![Interval {
                    start_s: start.min(record_end_s),
                    end_s: end.min(record_end_s),
                }]
            }
            None => Vec::new(),
        };
        let transient = self.transient_s;
        let mut pedestrians: Vec<PedestrianOutcome> = self
            .walkers
            .into_iter()
            .map(|w| PedestrianOutcome {
                status: w.status,
                start: w.start,
                events: Vec::new(),
                grf_total_n: w.grf,
                grf_t0_s: w.grf_t0_s,
                weight_n: w.p.weight_n(),
                steady_from_s: w.entry_time_s + transient,
                steps: w.steps,
            })
            .collect();
        let mut events = self.events;
        events.sort_by(|a, b| a.t_s.total_cmp(&b.t_s));
        for e in events {
            pedestrians[e.pedestrian].events.push(e);
        }
        let points = self
            .points_phi
            .into_iter()
            .zip(self.points)
            .map(|((name, _), acceleration_mps2)| PointResponse {
                name,
                acceleration_mps2,
            })
            .collect();
        Response {
            dt_s: dt,
            window,
            points,
            pedestrians,
            series: None,
            counters,
        }
    }
}

//! Initial conditions from post-convergence step cycles (Section 4.2.1.1): walk on rigid
//! ground until the touch-down state repeats, and start the real run from it.

use super::ground::Rigid;
use super::run::Run;
use super::{BipedalPedestrian, GaitSettings, InitialConditions, StartState};
use crate::pedestrian::bipedal::BipedalParams;
use crate::solver::error::SolverError;
use crate::solver::response::Counters;
use crate::structure::Direction;

/// Walk `params` on rigid ground from its given initial conditions until two successive
/// touch-downs agree within `settings.convergence`; return that touch-down state (θ0, ż0, ẋ0,
/// step length) and the E0 in force, to start a run from a settled gait. Errors name
/// pedestrian 0; [`super::simulate`] puts in the real index.
pub fn converge_start(
    params: &BipedalParams,
    settings: &GaitSettings,
) -> Result<StartState, SolverError> {
    converge(params, settings).map(|(start, _)| start)
}

/// [`converge_start`] with the work the rigid-ground walk did.
pub(super) fn converge(
    params: &BipedalParams,
    settings: &GaitSettings,
) -> Result<(StartState, Counters), SolverError> {
    params
        .validate()
        .map_err(|reason| SolverError::Pedestrian {
            pedestrian: 0,
            reason,
        })?;
    let ped = BipedalPedestrian {
        params: *params,
        x0_m: 0.0,
        direction: Direction::Forward,
        entry_time_s: 0.0,
        initial: InitialConditions::Given,
    };
    let rigid = GaitSettings {
        duration_s: None,
        record_series: false,
        ..*settings
    };
    let mut run = Run::new(
        Rigid,
        Vec::new(),
        (&[ped], &[StartState::given(params)], &rigid),
        None,
    );
    let c = settings.convergence;
    for count in 2..=c.max_steps + 1 {
        if !run.run_until_steps(count) {
            let (_, status, _) = run.first_walker();
            return Err(SolverError::NotConverged {
                pedestrian: 0,
                reason: format!(
                    "the rigid-ground walk stopped ({status:?}) after {} steps",
                    count - 2
                ),
            });
        }
        let (steps, _, start) = run.first_walker();
        let (a, b) = (&steps[count - 2], &steps[count - 1]);
        if (a.attack_angle_deg - b.attack_angle_deg).abs() <= c.angle_tol_deg
            && (a.td_vertical_velocity_mps - b.td_vertical_velocity_mps).abs() <= c.velocity_tol_mps
            && (a.td_forward_velocity_mps - b.td_forward_velocity_mps).abs() <= c.velocity_tol_mps
            && (a.step_length_m - b.step_length_m).abs() <= c.length_tol_m
        {
            let start = StartState {
                attack_angle_deg: b.attack_angle_deg,
                vertical_velocity_mps: b.td_vertical_velocity_mps,
                forward_velocity_mps: b.td_forward_velocity_mps,
                step_length_m: b.step_length_m,
                energy_j: start.energy_j,
                converged_after_steps: Some(count - 1),
            };
            return Ok((start, run.counters()));
        }
    }
    Err(SolverError::NotConverged {
        pedestrian: 0,
        reason: format!(
            "the touch-down state still changed after {} steps",
            c.max_steps
        ),
    })
}

//! The belief update of Eq. 1 as the method applies it: `b <- UB(b, tau(e), o)`, with the
//! trajectory's observation function placed where it was executed, its failure function, the
//! models' transition and sensor noise. Every caller (the controllers, the episode replay, the
//! belief estimator node) updates through here, so they cannot disagree.

use super::{FailuresOf, WrtModels};
use crate::Result;
use crate::belief::{Belief, GaussianLikelihood, Observation, UpdateReport};
use crate::world::Pose2;

/// `b <- UB(b, tau(e), o)`: updates `b` with reading `observation` of trajectory `wrt` placed at
/// estimate `e`.
///
/// # Errors
/// [`ErrorKind::ShapeMismatch`](crate::ErrorKind::ShapeMismatch) or
/// [`ErrorKind::NonFiniteObservation`](crate::ErrorKind::NonFiniteObservation) for a reading
/// the sensor model cannot read; [`ErrorKind::ImpossibleObservation`](crate::ErrorKind::ImpossibleObservation)
/// when it has zero likelihood under `b`. On an error `b` is unchanged.
///
/// # Performance
/// Places the trajectory's tables at `e` first; a caller holding them placed already calls
/// [`observe_placed`].
pub fn observe<M: WrtModels>(
    models: &M,
    wrt: usize,
    e: &Pose2,
    observation: &Observation,
    b: &mut Belief,
) -> Result<UpdateReport> {
    observe_placed(models, &models.placed(wrt, e), observation, b)
}

/// [`observe`] with the trajectory already placed at its estimate.
///
/// # Errors
/// As [`observe`].
pub fn observe_placed<M: WrtModels>(
    models: &M,
    placed: &M::Placed<'_>,
    observation: &Observation,
    b: &mut Belief,
) -> Result<UpdateReport> {
    let (next, report) = posterior_placed(models, placed, observation, b)?;
    *b = next;
    Ok(report)
}

/// [`observe_placed`] into a new belief, leaving `b` as it is: what a search needs, which
/// updates one belief on many readings.
///
/// # Errors
/// As [`observe`].
pub fn posterior_placed<M: WrtModels>(
    models: &M,
    placed: &M::Placed<'_>,
    observation: &Observation,
    b: &Belief,
) -> Result<(Belief, UpdateReport)> {
    let likelihood = GaussianLikelihood::new(placed, models.sensor(), observation)?;
    b.updated(models.transition(), &FailuresOf(placed), &likelihood)
}

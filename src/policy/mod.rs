//! The decision rules of the method: which trajectory to run next.
//!
//! * [`belief_preimage`]: is the belief in the pre-image of the goal under a trajectory?
//! * [`failure_probability`]: how likely is the trajectory to knock the object?
//! * [`info_gain`]: how much does the trajectory's first contact reduce the entropy?
//! * [`select`]: the selection step of Section 3.6 combining the three.
//!
//! Every rule takes the trajectory already relativised to an estimate `e` (in the method, always
//! the most likely state `w*(b)`): its result function `R_tau(e, .)` and observation function
//! `Omega_tau(., e)` over true states.

pub mod controller;
mod info_gain;
mod preimage;
mod result;
pub mod script;
mod select;

pub use info_gain::{info_gain, info_gain_naive};
pub use preimage::{belief_preimage, failure_probability, goal_probability};
pub use result::{FailuresOf, Outcome, ResultFn, TabulatedResultFn};
pub use select::{Candidate, Choice, Role, Score, Selection, SelectionParams, select};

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

//!
//! On top of the rules: the seams a controller works through ([`WrtModels`], [`TrueWorld`]),
//! the belief update they all share ([`observe`]), the controllers of the experiment
//! ([`run_open_loop`], [`Robust`], [`run_guarded_script`]), what an episode records
//! ([`Episode`]) and its replay ([`replay`]).

mod controllers;
mod goal_info;
mod guarded_script;
mod info_gain;
mod kept;
mod lookahead;
mod observe;
mod preimage;
mod readings;
mod records;
mod replay;
mod result;
mod robust;
mod seams;
mod select;

pub use controllers::{ControllerKind, ControllerParams, run_open_loop};
pub use goal_info::{goal_info_gain, goal_info_gain_naive};
pub use guarded_script::{
    GuardedScript, MAX_MOVE, ScriptConfig, ScriptEnd, ScriptRun, ScriptStep, ScriptStepConfig,
    ScriptWorld, run_guarded_script,
};
pub use info_gain::{InfoGainWork, info_gain, info_gain_naive, info_gain_work};
pub use kept::KeptPlacements;
pub use lookahead::{
    Lookahead, LookaheadParams, LookaheadWork, MAX_DEPTH, lookahead, lookahead_work,
};
pub use observe::{observe, observe_placed, posterior_placed};
pub use preimage::{belief_preimage, failure_probability, goal_probability, uncovered_probability};
pub use records::{Decision, Ending, Episode, Planned};
pub use replay::{ReplayedStep, replay, updates_belief};
pub use result::{FailuresOf, Outcome, ResultFn, TabulatedResultFn};
pub use robust::{Conclusion, Mode, Next, Robust, run_robust, run_robust_from};
pub use seams::{Executed, TrueWorld, WrtModels};
pub use select::{
    Candidate, Choice, InformationTerm, Role, Score, Selection, SelectionParams, select,
    select_with,
};

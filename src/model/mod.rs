//! The off-line models of each trajectory: feasibility `F_tau(e)`, observation function
//! `Omega_tau(w, e)` and result function `R_tau(w, e)`, and their cache on disk.
//!
//! The arm's models are built from the guarded-move simulator: what it observes
//! ([`arm_observation`]), how an execution ends ([`arm_outcome`]), the tables and their
//! placement ([`ArmModels`]), the simulated arm as a true world ([`ArmTrueWorld`]) and the guarded
//! script run on it ([`arm_script`]).

mod arm_models;
pub mod arm_observation;
pub mod arm_outcome;
pub mod arm_script;
mod arm_world;
pub mod cache;
pub mod relative;
pub mod tables;

pub use arm_models::{ArmModels, build_table, roles, sensor_model};
pub use arm_observation::{
    MODEL_VERSION, ObservationSpec, SENSOR_ELEMENTS, SENSORS, Stop, observation_from_stop,
    sensor_bit, touched_flags,
};
pub use arm_world::ArmTrueWorld;
pub use relative::{Placed, RelativeTable};

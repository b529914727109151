//! The off-line models of each trajectory: feasibility `F_tau(e)`, observation function
//! `Omega_tau(w, e)` and result function `R_tau(w, e)`, and their cache on disk.

pub mod arm;
pub mod cache;
pub mod relative;
pub mod score;
pub mod script;
pub mod tables;

pub use relative::{Placed, RelativeTable};

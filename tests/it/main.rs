//! The integration tests, compiled as one test binary.

mod belief_update;
mod decision_rules;
mod demo;
mod properties;
mod robot;
mod support;
mod wrt;

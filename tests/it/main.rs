//! The integration tests, compiled as one test binary: a module per concept.

mod belief_update;
mod decision_rules;
mod demo;
mod experiment;
mod generate;
mod properties;
mod render;
mod render_cli;
mod robot;
mod sim;
mod stepwise;
mod support;
mod tables;
mod tables_cli;
mod world;
mod wrt;

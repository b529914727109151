//! The integration tests, compiled as one test binary: a module per concept.

#![warn(missing_docs)]

mod anywhere_cli;
mod assembly;
mod belief_picture;
mod belief_update;
mod decision_rules;
mod demo;
mod episode;
mod episode_cli;
mod experiment;
mod experiment_cli;
mod generate;
mod layers;
mod open_loop;
mod properties;
mod relative_table;
mod render;
mod render_cli;
mod replay_cli;
mod robot;
mod script;
mod sim;
mod stepwise;
mod support;
mod tables;
mod tables_cli;
mod world;
mod wrt;

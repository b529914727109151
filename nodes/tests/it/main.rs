//! The integration tests of wrt_nodes, compiled as one test binary: a module per concept.

#![warn(missing_docs)]

mod replay_cli;

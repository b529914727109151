//! The integration tests of wrt_nodes, compiled as one test binary: a module per concept.

mod replay_cli;

//! Integration tests: one binary, a module per concept.

mod render;
mod world;

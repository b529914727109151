//! Integration tests, one binary (see the workspace conventions).

mod robot;

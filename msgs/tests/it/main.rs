//! Integration tests of wrt_msgs, one binary.

mod mirror;
mod round_trip;
mod schema;

//! Integration tests of wrt_msgs, one binary.

#![warn(missing_docs)]

mod mirror;
mod round_trip;
mod schema;

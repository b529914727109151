//! Parameters: params files, `-p` values and the typed declaration table of a node.
//!
//! A params file has the ROS 2 layout: a map from node names to `ros__parameters:` maps.
//!
//! ```yaml
//! /**:                       # every node
//!   ros__parameters:
//!     frame_id: wam/base_link
//! /**/belief_estimator:      # a node of that name in any namespace
//!   ros__parameters:
//!     max_markers: 200
//!     grid:                  # nested maps give dotted names: grid.x
//!       x: 0.6
//! /wrt/belief_estimator:     # exactly that node
//!   ros__parameters: {}
//! ```
//!
//! Node keys are fully qualified names in which `*` matches one name segment and `**` any number
//! of them; a key without a leading `/` is taken as absolute, as rcl does, and keys may also be
//! nested (`wrt: belief_estimator: ros__parameters:`). Matching sections apply in file order,
//! files in command-line order, and `-p` values last: file < `-p`.
//!
//! - [`value`]: YAML values and their parameter values (`-p name:=value` is parsed the same way).
//! - [`file`](mod@file): which sections of a params file apply to a node.
//! - [`table`]: a node's declarations ([`ParamTable`]) and the values checked against them
//!   ([`Params`]).

pub mod file;
pub mod table;
pub mod value;

pub use file::{key_matches, params_from_yaml, read_params_file};
pub use table::{
    ParamKind, ParamRange, ParamSpec, ParamTable, Params, input_limit_params, input_limits,
    value_text,
};
pub use value::{Yaml, parse_value, to_parameter};

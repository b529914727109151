//! Every parameter of every node of the set, as `describe_parameters` answers it: the one table
//! `docs/parameters.md` shows.
//!
//! Each node declares its parameters from its own table ([`crate::sim_arm::node::params_table`],
//! [`crate::estimator::node::params_table`], [`crate::selector::node::params_table`],
//! [`crate::bag::recorder::params_table`]) with each row's
//! [`ParamSpec::descriptor`](crate::ros::params::ParamSpec::descriptor), so the page cannot drift
//! from the code; [`EVERY_NODE`] is what ros2-client declares on every node itself. A unit test
//! checks that `docs/parameters.md` holds [`markdown_table`] exactly, and
//! `tests/ros/test_parameters.py` reads that table and checks each row against
//! `describe_parameters`, `get_parameter_types` and `set_parameters` over DDS from rclpy.

use ros2_client::ParameterValue;
use ros2_client::parameters::{NumericRange, ParameterDescriptor, ParameterType};

use crate::endpoints::EVERY_NODE_NAME;
use crate::ros::params::{ParamTable, value_text};

/// ros2-client's own parameter on every node: `use_sim_time` (a boolean, default false), declared
/// without a descriptor of its own, so described by its name and type alone, as rcl does.
pub const EVERY_NODE: (&str, ParameterValue) = ("use_sim_time", ParameterValue::Boolean(false));

/// The parameter tables of the four nodes of the set, under their default names.
pub fn node_tables() -> [(&'static str, ParamTable); 4] {
    [
        (
            crate::sim_arm::node::NODE_NAME,
            crate::sim_arm::node::params_table(),
        ),
        (
            crate::estimator::node::NODE_NAME,
            crate::estimator::node::params_table(),
        ),
        (
            crate::selector::node::NODE_NAME,
            crate::selector::node::params_table(),
        ),
        (crate::bag::NODE_NAME, crate::bag::recorder::params_table()),
    ]
}

/// The first line of the table in `docs/parameters.md` (the rclpy test finds the table by it).
pub const TABLE_HEADER: &str = "| node | name | type | default | from | to | step | read_only | additional_constraints | description |";

/// The `rcl_interfaces/msg/ParameterType` constant of `t` without its `PARAMETER_` prefix,
/// lower case (what `ros2 param describe` shows, give or take the underscore).
fn type_cell(t: ParameterType) -> &'static str {
    match t {
        ParameterType::NotSet => "not_set",
        ParameterType::Bool => "bool",
        ParameterType::Integer => "integer",
        ParameterType::Double => "double",
        ParameterType::String => "string",
        ParameterType::ByteArray => "byte_array",
        ParameterType::BoolArray => "bool_array",
        ParameterType::IntegerArray => "integer_array",
        ParameterType::DoubleArray => "double_array",
        ParameterType::StringArray => "string_array",
    }
}

/// A table cell holding `s`: a `|` would end the cell.
fn cell(s: &str) -> String {
    s.replace('|', "\\|")
}

fn row(node: &str, d: &ParameterDescriptor, default: &ParameterValue) -> String {
    let [from, to, step] = match d.range {
        NumericRange::NotSpecified => [String::new(), String::new(), String::new()],
        NumericRange::IntegerRange {
            from_value,
            to_value,
            step,
        } => [from_value, to_value, step].map(|v| v.to_string()),
        NumericRange::FloatingPointRange {
            from_value,
            to_value,
            step,
        } => [from_value, to_value, step].map(|v| v.to_string()),
    };
    format!(
        "| {node} | `{}` | {} | `{}` | {from} | {to} | {step} | {} | {} | {} |\n",
        d.name,
        type_cell(d.param_type),
        cell(&value_text(default)),
        if d.read_only { "yes" } else { "no" },
        cell(&d.additional_constraints),
        cell(&d.description),
    )
}

/// The table as `docs/parameters.md` shows it: one row per parameter of each node, its
/// descriptor (range columns empty without a range; step 0 means any value in the range) and
/// default, then [`EVERY_NODE`]'s.
pub fn markdown_table() -> String {
    let mut out = String::from(TABLE_HEADER);
    out.push('\n');
    out.push_str("|---|---|---|---|---|---|---|---|---|---|\n");
    for (node, table) in node_tables() {
        for spec in table.specs() {
            out.push_str(&row(node, &spec.descriptor(), &spec.default));
        }
    }
    let (name, value) = EVERY_NODE;
    out.push_str(&row(
        EVERY_NODE_NAME,
        &ParameterDescriptor::from_value(name, &value),
        &value,
    ));
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `docs/parameters.md` holds the table the code declares. With `WRT_BLESS=1` the test
    /// rewrites the table in the page instead (review the diff).
    #[test]
    fn docs_parameters_table_is_the_code() {
        crate::docs_table::assert_page_holds("parameters.md", TABLE_HEADER, &markdown_table());
    }

    /// Every row has the node's, the name's and the nine fields' cells, whatever a description
    /// holds, and every parameter of every node is there once.
    #[test]
    fn every_parameter_is_one_row_of_ten_cells() {
        let table = markdown_table();
        let rows: Vec<&str> = table.lines().skip(2).collect();
        let mut want = 1;
        for (node, t) in node_tables() {
            want += t.specs().len();
            for s in t.specs() {
                let prefix = format!("| {node} | `{}` |", s.name);
                assert_eq!(rows.iter().filter(|r| r.starts_with(&prefix)).count(), 1);
            }
        }
        assert_eq!(rows.len(), want);
        for r in rows {
            let unescaped = r.replace("\\|", "");
            assert_eq!(unescaped.matches('|').count(), 11, "{r}");
        }
    }
}

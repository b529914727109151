//! A node's typed parameter declarations: kinds, ranges, defaults, help, and the checked values.

use std::collections::BTreeMap;

use ros2_client::parameters::{NumericRange, ParameterType};
use ros2_client::{ParameterValue, parameters::ParameterDescriptor};

use crate::{Error, Result};

/// The type of a declared parameter.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ParamKind {
    /// `bool`.
    Bool,
    /// `int64`.
    Integer,
    /// `float64`.
    Double,
    /// `string`.
    String,
    /// `string[]`.
    StringArray,
}

impl ParamKind {
    fn ros_type(self) -> ParameterType {
        match self {
            ParamKind::Bool => ParameterType::Bool,
            ParamKind::Integer => ParameterType::Integer,
            ParamKind::Double => ParameterType::Double,
            ParamKind::String => ParameterType::String,
            ParamKind::StringArray => ParameterType::StringArray,
        }
    }
}

/// The allowed values of a declared parameter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ParamRange {
    /// Any value of the type.
    Any,
    /// An integer in `from..=to`.
    Integer {
        /// Smallest allowed value.
        from: i64,
        /// Largest allowed value.
        to: i64,
    },
    /// A finite double in `from..=to`.
    Double {
        /// Smallest allowed value.
        from: f64,
        /// Largest allowed value.
        to: f64,
    },
    /// A non-empty string, or a non-empty array of non-empty strings.
    NonEmpty,
    /// One of these strings.
    OneOf(&'static [&'static str]),
}

/// One row of a node's parameter declaration table.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamSpec {
    /// The parameter's name (dotted for nested ones).
    pub name: &'static str,
    /// Its type.
    pub kind: ParamKind,
    /// Its default value, of `kind` and within `range`.
    pub default: ParameterValue,
    /// Its allowed values.
    pub range: ParamRange,
    /// What it does, with its unit.
    pub description: &'static str,
    /// Whether it can be changed only at start (command line, params file), not while running.
    pub read_only: bool,
}

impl ParamSpec {
    /// The ROS descriptor of this parameter: type, description, range (step 0: any value in it),
    /// read-only, and in `additional_constraints` what a range cannot say (non-empty, one of).
    ///
    /// The node declares each parameter with it (patches/ros2-client), so it is what
    /// `describe_parameters` (`ros2 param describe`, rqt_reconfigure) answers, and ros2-client
    /// refuses a set that breaks it before [`ParamTable::validate`] sees it.
    pub fn descriptor(&self) -> ParameterDescriptor {
        ParameterDescriptor {
            name: self.name.to_owned(),
            param_type: self.kind.ros_type(),
            description: self.description.to_owned(),
            additional_constraints: match self.range {
                ParamRange::NonEmpty => "non-empty".to_owned(),
                ParamRange::OneOf(c) => format!("one of {}", c.join(", ")),
                _ => String::new(),
            },
            read_only: self.read_only,
            dynamic_typing: false,
            range: match self.range {
                ParamRange::Integer { from, to } => NumericRange::IntegerRange {
                    from_value: from,
                    to_value: to,
                    step: 0,
                },
                ParamRange::Double { from, to } => NumericRange::FloatingPointRange {
                    from_value: from,
                    to_value: to,
                    step: 0.0,
                },
                _ => NumericRange::NotSpecified,
            },
        }
    }
}

/// A node's parameter declarations: the one place that says which parameters exist.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamTable {
    specs: Vec<ParamSpec>,
}

/// Resolved parameter values, every declared one present and valid.
#[derive(Debug, Clone, PartialEq)]
pub struct Params {
    values: BTreeMap<String, ParameterValue>,
}

impl ParamTable {
    /// A table of `specs`, checked: unique names, defaults of their type and in range.
    ///
    /// # Errors
    /// [`ErrorKind::Parameter`](crate::ErrorKind::Parameter) naming the parameter.
    pub fn new(specs: Vec<ParamSpec>) -> Result<ParamTable> {
        let table = ParamTable { specs };
        for (i, s) in table.specs.iter().enumerate() {
            if table.specs[..i].iter().any(|o| o.name == s.name) {
                return Err(Error::parameter(s.name, "is declared twice"));
            }
            table
                .check(s, &s.default)
                .map_err(|e| Error::parameter(s.name, format!("its default is invalid: {e}")))?;
        }
        Ok(table)
    }

    /// The declarations, in table order.
    pub fn specs(&self) -> &[ParamSpec] {
        &self.specs
    }

    /// The declaration of `name`.
    pub fn spec(&self, name: &str) -> Option<&ParamSpec> {
        self.specs.iter().find(|s| s.name == name)
    }

    /// The table as text for `--help`: one line per parameter with its type, default, range,
    /// whether it is read-only, and its description.
    pub fn help(&self) -> String {
        let mut out = String::new();
        for s in &self.specs {
            let range = match s.range {
                ParamRange::Any => String::new(),
                ParamRange::Integer { from, to } => format!(" in [{from}, {to}]"),
                ParamRange::Double { from, to } => format!(" in [{from}, {to}]"),
                ParamRange::NonEmpty => " non-empty".to_owned(),
                ParamRange::OneOf(c) => format!(" one of {}", c.join(", ")),
            };
            let default = value_text(&s.default);
            let ro = if s.read_only { ", read-only" } else { "" };
            out.push_str(&format!(
                "  {} ({:?}{range}{ro}; default {default})\n      {}\n",
                s.name, s.kind, s.description
            ));
        }
        out
    }

    /// `value` converted to the declared type where that loses nothing: an integer for a double
    /// parameter (rcl would refuse `1` for a double; writing `1.0` should not be needed), an
    /// empty array for any array.
    pub fn coerce(&self, name: &str, value: ParameterValue) -> ParameterValue {
        match (self.spec(name).map(|s| s.kind), value) {
            (Some(ParamKind::Double), ParameterValue::Integer(i)) => {
                ParameterValue::Double(i as f64)
            }
            (_, v) => v,
        }
    }

    fn check(&self, spec: &ParamSpec, value: &ParameterValue) -> std::result::Result<(), String> {
        use ParameterValue as V;
        match (spec.kind, value, spec.range) {
            (ParamKind::Bool, V::Boolean(_), _) => Ok(()),
            (ParamKind::Integer, V::Integer(v), ParamRange::Integer { from, to }) => {
                if (from..=to).contains(v) {
                    Ok(())
                } else {
                    Err(format!("{v} is outside [{from}, {to}]"))
                }
            }
            (ParamKind::Integer, V::Integer(_), _) => Ok(()),
            (ParamKind::Double, V::Double(v), range) => {
                if !v.is_finite() {
                    return Err(format!("{v} is not finite"));
                }
                match range {
                    ParamRange::Double { from, to } if !(from..=to).contains(v) => {
                        Err(format!("{v} is outside [{from}, {to}]"))
                    }
                    _ => Ok(()),
                }
            }
            (ParamKind::String, V::String(s), ParamRange::NonEmpty) if s.is_empty() => {
                Err("must not be empty".into())
            }
            (ParamKind::String, V::String(s), ParamRange::OneOf(choices)) => {
                if choices.contains(&s.as_str()) {
                    Ok(())
                } else {
                    Err(format!("{s:?} is not one of {}", choices.join(", ")))
                }
            }
            (ParamKind::String, V::String(_), _) => Ok(()),
            (ParamKind::StringArray, V::StringArray(items), ParamRange::NonEmpty) => {
                if items.is_empty() {
                    Err("must not be an empty list".into())
                } else if let Some(i) = items.iter().position(String::is_empty) {
                    Err(format!("item {i} must not be empty"))
                } else {
                    Ok(())
                }
            }
            (ParamKind::StringArray, V::StringArray(_), _) => Ok(()),
            (kind, v, _) => Err(format!(
                "must be of type {kind:?}, got {:?}",
                v.to_parameter_type()
            )),
        }
    }

    /// Checks a value for `name` at start (`at_start`) or while running.
    ///
    /// # Errors
    /// A message naming the parameter when it is undeclared, of the wrong type, out of range,
    /// or read-only and set while running. This is what the parameter services answer.
    pub fn validate(
        &self,
        name: &str,
        value: &ParameterValue,
        at_start: bool,
    ) -> std::result::Result<(), String> {
        self.refusal(name, value, at_start)
            .map_err(|e| format!("parameter {name:?}: {e}"))
    }

    /// Why [`ParamTable::validate`] refuses, without the parameter's name.
    fn refusal(
        &self,
        name: &str,
        value: &ParameterValue,
        at_start: bool,
    ) -> std::result::Result<(), String> {
        if name == "use_sim_time" {
            return Ok(());
        }
        let spec = self
            .spec(name)
            .ok_or_else(|| "is not declared by this node".to_owned())?;
        if spec.read_only && !at_start {
            return Err("is read-only: set it on the command line or in a params file".to_owned());
        }
        self.check(spec, value)
    }

    /// The values now: what `get` says for each declared parameter (e.g. the node's store, which
    /// the parameter services change), its default where `get` has none.
    pub fn current(&self, get: impl Fn(&str) -> Option<ParameterValue>) -> Params {
        let values = self
            .specs
            .iter()
            .map(|s| {
                (
                    s.name.to_owned(),
                    get(s.name).unwrap_or_else(|| s.default.clone()),
                )
            })
            .collect();
        Params { values }
    }

    /// The start-up values: defaults, then the params files' values, then `-p` values.
    ///
    /// # Errors
    /// [`ErrorKind::Parameter`](crate::ErrorKind::Parameter) naming the first parameter that is
    /// undeclared or invalid.
    pub fn resolve(
        &self,
        layers: impl IntoIterator<Item = (String, ParameterValue)>,
    ) -> Result<Params> {
        let mut values: BTreeMap<String, ParameterValue> = self
            .specs
            .iter()
            .map(|s| (s.name.to_owned(), s.default.clone()))
            .collect();
        for (name, value) in layers {
            let value = self.coerce(&name, value);
            self.refusal(&name, &value, true)
                .map_err(|e| Error::parameter(&name, e))?;
            values.insert(name, value);
        }
        Ok(Params { values })
    }
}

/// `v` as `--help` and `docs/parameters.md` show a default: a string quoted, a double with its
/// point, an array in brackets.
pub fn value_text(v: &ParameterValue) -> String {
    match v {
        ParameterValue::String(v) => format!("{v:?}"),
        ParameterValue::Integer(v) => v.to_string(),
        ParameterValue::Double(v) => format!("{v:?}"),
        ParameterValue::Boolean(v) => v.to_string(),
        ParameterValue::StringArray(v) => format!("[{}]", v.join(", ")),
        other => format!("{other:?}"),
    }
}

/// The declarations of the input bounds every node that decodes messages shares (`sim_arm`,
/// `belief_estimator`, `wrt_selector`), all read-only; `docs/limits.md` says why each default.
///
/// - `max_array_length` (default [`DEFAULT_MAX_ARRAY_LENGTH`](crate::wire::DEFAULT_MAX_ARRAY_LENGTH)):
///   most elements in any array of an incoming message; a longer one is refused. A belief's
///   cell arrays are bounded by the grid instead.
/// - `max_string_length` (default [`DEFAULT_MAX_STRING_LENGTH`](crate::wire::DEFAULT_MAX_STRING_LENGTH)):
///   most bytes in any string of an incoming message.
/// - `queue_depth` (default [`DEFAULT_QUEUE_DEPTH`](crate::wire::DEFAULT_QUEUE_DEPTH)): the
///   history depth of the reliable, volatile subscriptions (commands, contacts): RustDDS keeps
///   at most max(64, depth) received samples per subscription that the node has not yet taken.
pub fn input_limit_params() -> Vec<ParamSpec> {
    use crate::wire::{DEFAULT_MAX_ARRAY_LENGTH, DEFAULT_MAX_STRING_LENGTH, DEFAULT_QUEUE_DEPTH};
    let integer = |name, default: usize, from, to, description| ParamSpec {
        name,
        kind: ParamKind::Integer,
        default: ParameterValue::Integer(default as i64),
        range: ParamRange::Integer { from, to },
        description,
        read_only: true,
    };
    vec![
        integer(
            "max_array_length",
            DEFAULT_MAX_ARRAY_LENGTH,
            16,
            1_000_000,
            "most elements in any array of an incoming message (names, values, via-points); longer is refused with a warning (a belief's cells are bounded by the grid)",
        ),
        integer(
            "max_string_length",
            DEFAULT_MAX_STRING_LENGTH,
            16,
            1_000_000,
            "most bytes in any string of an incoming message (names, frame ids, the WRT name); longer is refused with a warning",
        ),
        integer(
            "queue_depth",
            DEFAULT_QUEUE_DEPTH,
            1,
            10_000,
            "history depth of the reliable, volatile subscriptions (commands, contacts): most received samples held before the node takes them",
        ),
    ]
}

/// The input limits that parameters `p` (with [`input_limit_params`]) describe.
///
/// # Errors
/// [`ErrorKind::Parameter`](crate::ErrorKind::Parameter) when one is missing or negative.
pub fn input_limits(p: &Params) -> Result<crate::wire::Limits> {
    Ok(crate::wire::Limits {
        max_array_length: p.usize("max_array_length")?,
        max_string_length: p.usize("max_string_length")?,
    })
}

impl Params {
    /// All values, by name.
    pub fn values(&self) -> &BTreeMap<String, ParameterValue> {
        &self.values
    }

    /// The value of `name`, if it exists.
    pub fn get(&self, name: &str) -> Option<&ParameterValue> {
        self.values.get(name)
    }

    /// The value of `name` as `pick` reads it; `what` names the expected type in the error.
    fn typed<'a, T>(
        &'a self,
        name: &str,
        what: &str,
        pick: impl FnOnce(&'a ParameterValue) -> Option<T>,
    ) -> Result<T> {
        let value = self.get(name);
        value
            .and_then(pick)
            .ok_or_else(|| Error::parameter(name, format!("is not {what}: {value:?}")))
    }

    /// The double parameter `name`.
    ///
    /// # Errors
    /// [`ErrorKind::Parameter`](crate::ErrorKind::Parameter) when it is missing or not a double.
    pub fn f64(&self, name: &str) -> Result<f64> {
        self.typed(name, "a double", |v| match v {
            ParameterValue::Double(v) => Some(*v),
            _ => None,
        })
    }

    /// The integer parameter `name`.
    ///
    /// # Errors
    /// [`ErrorKind::Parameter`](crate::ErrorKind::Parameter) when it is missing or not an integer.
    pub fn i64(&self, name: &str) -> Result<i64> {
        self.typed(name, "an integer", |v| match v {
            ParameterValue::Integer(v) => Some(*v),
            _ => None,
        })
    }

    /// The integer parameter `name` as a count.
    ///
    /// # Errors
    /// [`ErrorKind::Parameter`](crate::ErrorKind::Parameter) when it is missing, not an integer
    /// or negative.
    pub fn usize(&self, name: &str) -> Result<usize> {
        let n = self.i64(name)?;
        usize::try_from(n).map_err(|_| Error::parameter(name, format!("{n} is negative")))
    }

    /// The string parameter `name`.
    ///
    /// # Errors
    /// [`ErrorKind::Parameter`](crate::ErrorKind::Parameter) when it is missing or not a string.
    pub fn str(&self, name: &str) -> Result<&str> {
        self.typed(name, "a string", |v| match v {
            ParameterValue::String(v) => Some(v.as_str()),
            _ => None,
        })
    }

    /// The string-array parameter `name`.
    ///
    /// # Errors
    /// [`ErrorKind::Parameter`](crate::ErrorKind::Parameter) when it is missing or not a string
    /// array.
    pub fn strings(&self, name: &str) -> Result<&[String]> {
        self.typed(name, "a string array", |v| match v {
            ParameterValue::StringArray(v) => Some(v.as_slice()),
            _ => None,
        })
    }

    /// The boolean parameter `name`.
    ///
    /// # Errors
    /// [`ErrorKind::Parameter`](crate::ErrorKind::Parameter) when it is missing or not a boolean.
    pub fn bool(&self, name: &str) -> Result<bool> {
        self.typed(name, "a boolean", |v| match v {
            ParameterValue::Boolean(v) => Some(*v),
            _ => None,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ErrorKind;
    use ParameterValue as V;

    fn table() -> ParamTable {
        ParamTable::new(vec![
            ParamSpec {
                name: "frame_id",
                kind: ParamKind::String,
                default: V::String("base".into()),
                range: ParamRange::NonEmpty,
                description: "frame",
                read_only: false,
            },
            ParamSpec {
                name: "max_markers",
                kind: ParamKind::Integer,
                default: V::Integer(100),
                range: ParamRange::Integer { from: 0, to: 1000 },
                description: "cap",
                read_only: false,
            },
            ParamSpec {
                name: "scale",
                kind: ParamKind::Double,
                default: V::Double(0.01),
                range: ParamRange::Double { from: 0.0, to: 1.0 },
                description: "m",
                read_only: false,
            },
            ParamSpec {
                name: "model",
                kind: ParamKind::String,
                default: V::String("probe".into()),
                range: ParamRange::OneOf(&["probe", "arm"]),
                description: "backend",
                read_only: true,
            },
        ])
        .unwrap()
    }

    #[test]
    fn resolve_applies_layers_in_order_and_coerces() {
        let t = table();
        let p = t
            .resolve([
                ("max_markers".to_owned(), V::Integer(5)),
                ("scale".to_owned(), V::Integer(1)),
                ("max_markers".to_owned(), V::Integer(7)),
                ("model".to_owned(), V::String("arm".into())),
            ])
            .unwrap();
        assert_eq!(p.i64("max_markers").unwrap(), 7);
        assert_eq!(p.f64("scale").unwrap(), 1.0);
        assert_eq!(p.str("frame_id").unwrap(), "base");
        assert_eq!(p.str("model").unwrap(), "arm");
        assert_eq!(p.bool("frame_id").unwrap_err().kind(), ErrorKind::Parameter);
        assert_eq!(p.f64("nope").unwrap_err().kind(), ErrorKind::Parameter);
        let now = t.current(|n| (n == "max_markers").then_some(V::Integer(9)));
        assert_eq!(now.i64("max_markers").unwrap(), 9);
        assert_eq!(now.str("frame_id").unwrap(), "base");
        assert_eq!(now.values().len(), t.specs().len());
    }

    #[test]
    fn bad_values_are_named() {
        let t = table();
        for (name, v) in [
            ("max_markers", V::Integer(-1)),
            ("max_markers", V::Double(3.0)),
            ("scale", V::Double(f64::NAN)),
            ("scale", V::Double(2.0)),
            ("frame_id", V::String(String::new())),
            ("model", V::String("magic".into())),
            ("undeclared", V::Integer(1)),
        ] {
            let e = t.resolve([(name.to_owned(), v.clone())]).unwrap_err();
            assert_eq!(e.kind(), ErrorKind::Parameter);
            assert_eq!(e.to_string().matches(name).count(), 1, "{e}");
        }
        let e = t
            .validate("model", &V::String("arm".into()), false)
            .unwrap_err();
        assert!(e.contains("read-only"), "{e}");
        assert!(t.validate("scale", &V::Double(0.5), false).is_ok());
        assert!(t.validate("use_sim_time", &V::Boolean(true), false).is_ok());
    }

    #[test]
    fn string_arrays_are_typed_and_non_empty_when_declared_so() {
        let spec = |name, range| ParamSpec {
            name,
            kind: ParamKind::StringArray,
            default: V::StringArray(vec!["/a".into()]),
            range,
            description: "names",
            read_only: true,
        };
        let t = ParamTable::new(vec![
            spec("topics", ParamRange::NonEmpty),
            spec("extra", ParamRange::Any),
        ])
        .unwrap();
        let p = t
            .resolve([("extra".to_owned(), V::StringArray(vec![]))])
            .unwrap();
        assert_eq!(p.strings("topics").unwrap(), ["/a"]);
        assert!(p.strings("extra").unwrap().is_empty());
        assert_eq!(p.str("topics").unwrap_err().kind(), ErrorKind::Parameter);
        for (v, why) in [
            (V::StringArray(vec![]), "empty list"),
            (V::StringArray(vec!["/b".into(), String::new()]), "item 1"),
            (V::String("/b".into()), "StringArray"),
        ] {
            let e = t.resolve([("topics".to_owned(), v)]).unwrap_err();
            assert_eq!(e.kind(), ErrorKind::Parameter);
            assert!(
                e.to_string().contains("topics") && e.to_string().contains(why),
                "{e}"
            );
        }
        assert!(
            t.help()
                .contains("topics (StringArray non-empty, read-only; default [/a])")
        );
    }

    #[test]
    fn bad_tables_are_refused() {
        let mut specs = table().specs().to_vec();
        specs.push(specs[0].clone());
        assert!(
            ParamTable::new(specs)
                .unwrap_err()
                .to_string()
                .contains("twice")
        );
        let mut specs = table().specs().to_vec();
        specs[1].default = V::Integer(5000);
        let e = ParamTable::new(specs).unwrap_err();
        assert!(
            e.to_string().contains("max_markers") && e.to_string().contains("default"),
            "{e}"
        );
    }

    #[test]
    fn help_lists_every_parameter_with_its_range() {
        let h = table().help();
        assert!(
            h.contains("max_markers (Integer in [0, 1000]; default 100)"),
            "{h}"
        );
        assert!(
            h.contains("model (String one of probe, arm, read-only; default \"probe\")"),
            "{h}"
        );
        assert!(h.contains("scale (Double in [0, 1]; default 0.01)"), "{h}");
        assert_eq!(h.lines().count(), 2 * table().specs().len());
    }

    #[test]
    fn descriptors_carry_ranges() {
        let d = table().spec("scale").unwrap().descriptor();
        assert!(
            matches!(d.range, NumericRange::FloatingPointRange { to_value, .. } if to_value == 1.0)
        );
        assert_eq!(d.param_type, ParameterType::Double);
        let d = table().spec("model").unwrap().descriptor();
        assert!(d.read_only && d.additional_constraints.contains("probe, arm"));
    }
}

//! YAML values as params files and `-p` hold them, and their ROS parameter values.

use std::fmt;

use ros2_client::ParameterValue;
use serde::de::{self, Deserialize, Deserializer, MapAccess, SeqAccess, Visitor};

/// A YAML value as a params file holds it: scalars, sequences and maps in file order.
#[derive(Debug, Clone, PartialEq)]
pub enum Yaml {
    /// `~` or `null`.
    Null,
    /// `true` / `false`.
    Bool(bool),
    /// An integer.
    Int(i64),
    /// A floating-point number.
    Float(f64),
    /// A string.
    Str(String),
    /// A sequence.
    Seq(Vec<Yaml>),
    /// A map with string keys, in file order.
    Map(Vec<(String, Yaml)>),
}

impl<'de> Deserialize<'de> for Yaml {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Yaml;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a YAML value")
            }
            fn visit_unit<E>(self) -> std::result::Result<Yaml, E> {
                Ok(Yaml::Null)
            }
            fn visit_none<E>(self) -> std::result::Result<Yaml, E> {
                Ok(Yaml::Null)
            }
            fn visit_some<D: Deserializer<'de>>(self, d: D) -> std::result::Result<Yaml, D::Error> {
                Yaml::deserialize(d)
            }
            fn visit_bool<E>(self, v: bool) -> std::result::Result<Yaml, E> {
                Ok(Yaml::Bool(v))
            }
            fn visit_i64<E>(self, v: i64) -> std::result::Result<Yaml, E> {
                Ok(Yaml::Int(v))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> std::result::Result<Yaml, E> {
                i64::try_from(v)
                    .map(Yaml::Int)
                    .map_err(|_| E::custom(format!("integer {v} does not fit a ROS int64")))
            }
            fn visit_f64<E>(self, v: f64) -> std::result::Result<Yaml, E> {
                Ok(Yaml::Float(v))
            }
            fn visit_str<E>(self, v: &str) -> std::result::Result<Yaml, E> {
                Ok(Yaml::Str(v.to_owned()))
            }
            fn visit_string<E>(self, v: String) -> std::result::Result<Yaml, E> {
                Ok(Yaml::Str(v))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut a: A) -> std::result::Result<Yaml, A::Error> {
                let mut out = Vec::new();
                while let Some(v) = a.next_element()? {
                    out.push(v);
                }
                Ok(Yaml::Seq(out))
            }
            fn visit_map<A: MapAccess<'de>>(self, mut a: A) -> std::result::Result<Yaml, A::Error> {
                let mut out = Vec::new();
                while let Some((k, v)) = a.next_entry::<Yaml, Yaml>()? {
                    let key = match k {
                        Yaml::Str(s) => s,
                        Yaml::Int(i) => i.to_string(),
                        Yaml::Bool(b) => b.to_string(),
                        other => {
                            return Err(de::Error::custom(format!(
                                "map key {other:?} is not a string"
                            )));
                        }
                    };
                    out.push((key, v));
                }
                Ok(Yaml::Map(out))
            }
        }
        d.deserialize_any(V)
    }
}

/// Converts a YAML value into a ROS parameter value.
///
/// Sequences must be homogeneous: all booleans, all strings, or all numbers (integers only give
/// an integer array; any float makes it a double array). An empty sequence is an empty string
/// array until a declaration says otherwise (see [`ParamTable::coerce`](super::ParamTable::coerce)).
///
/// # Errors
/// A message naming the problem: a null, a nested map or sequence, a mixed sequence.
pub fn to_parameter(v: &Yaml) -> std::result::Result<ParameterValue, String> {
    Ok(match v {
        Yaml::Null => return Err("a null value is not a parameter value".into()),
        Yaml::Bool(b) => ParameterValue::Boolean(*b),
        Yaml::Int(i) => ParameterValue::Integer(*i),
        Yaml::Float(f) => ParameterValue::Double(*f),
        Yaml::Str(s) => ParameterValue::String(s.clone()),
        Yaml::Map(_) => return Err("a map is not a parameter value".into()),
        Yaml::Seq(items) => {
            if items.is_empty() {
                return Ok(ParameterValue::StringArray(vec![]));
            }
            if let Some(b) = all(items, |i| match i {
                Yaml::Bool(b) => Some(*b),
                _ => None,
            }) {
                ParameterValue::BooleanArray(b)
            } else if let Some(s) = all(items, |i| match i {
                Yaml::Str(s) => Some(s.clone()),
                _ => None,
            }) {
                ParameterValue::StringArray(s)
            } else if let Some(n) = all(items, |i| match i {
                Yaml::Int(n) => Some(*n),
                _ => None,
            }) {
                ParameterValue::IntegerArray(n)
            } else if let Some(f) = all(items, |i| match i {
                Yaml::Int(n) => Some(*n as f64),
                Yaml::Float(f) => Some(*f),
                _ => None,
            }) {
                ParameterValue::DoubleArray(f)
            } else {
                return Err(format!(
                    "the sequence mixes types ({items:?}); a parameter array has one type"
                ));
            }
        }
    })
}

/// Every item as `pick` reads it, or `None` if one is of another type.
fn all<T>(items: &[Yaml], pick: impl Fn(&Yaml) -> Option<T>) -> Option<Vec<T>> {
    items.iter().map(pick).collect()
}

/// Parses the value of `-p name:=value` as YAML, as rcl does.
///
/// # Errors
/// A message when the text is not YAML or not a parameter value.
pub fn parse_value(text: &str) -> std::result::Result<ParameterValue, String> {
    if text.trim().is_empty() {
        // rcl reads an empty value as an empty string; YAML would read null.
        return Ok(ParameterValue::String(String::new()));
    }
    let y: Yaml = serde_saphyr::from_str(text).map_err(|e| format!("not YAML: {e}"))?;
    to_parameter(&y)
}

//! Deterministic sample values of any generated type, for byte-exact tests against other
//! implementations (rclpy in `tests/ros/`) that build the same value by the same rule.
//!
//! # The rule
//! Walk the type depth first in field order. Every primitive value takes the next number `n` of a
//! counter that starts at 1, and becomes: `bool` `n` odd; an unsigned integer `n % 100`; a signed
//! one `-(n % 100)`; `float32` `n + 0.25`; `float64` `n + 0.5`; a string `"s{n}"`. An unbounded or
//! bounded sequence gets 2 elements, a fixed array all of its elements. rosidl's placeholder field
//! of an empty structure stays 0 and takes no number.

use std::fmt;

use serde::de::{self, DeserializeSeed, Deserializer, SeqAccess, Visitor};

use crate::RosType;
use crate::idl::EMPTY_STRUCT_FIELD;

/// Elements given to every variable-length sequence.
pub const SEQUENCE_LEN: usize = 2;

/// The sample value of `T` (see the module documentation for the rule).
///
/// # Panics
/// Never for the types of this crate: they use only the primitives, strings, sequences, arrays and
/// structs the rule covers (a test builds every one).
///
/// # Example
/// ```
/// let t: wrt_msgs::builtin_interfaces::Time = wrt_msgs::sample::sample();
/// assert_eq!((t.sec, t.nanosec), (-1, 2));
/// ```
pub fn sample<T: RosType>() -> T {
    let mut n = 0;
    T::deserialize(Filler {
        n: &mut n,
        zero: false,
    })
    .unwrap_or_else(|e| panic!("sample of {}: {e}", T::TYPE_NAME))
}

#[derive(Debug)]
struct FillError(String);

impl fmt::Display for FillError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for FillError {}

impl de::Error for FillError {
    fn custom<T: fmt::Display>(msg: T) -> Self {
        FillError(msg.to_string())
    }
}

/// A `Deserializer` that invents values instead of reading them.
struct Filler<'a> {
    n: &'a mut u64,
    /// The placeholder field: 0, without taking a number.
    zero: bool,
}

impl Filler<'_> {
    fn next(&mut self) -> u64 {
        if self.zero {
            return 0;
        }
        *self.n += 1;
        *self.n
    }

    fn small(&mut self) -> u8 {
        u8::try_from(self.next() % 100).expect("below 100")
    }
}

macro_rules! unsigned {
    ($($method:ident $visit:ident $t:ty),*) => {$(
        fn $method<V: Visitor<'de>>(mut self, v: V) -> Result<V::Value, FillError> {
            v.$visit(<$t>::from(self.small()))
        }
    )*};
}

macro_rules! signed {
    ($($method:ident $visit:ident $t:ty),*) => {$(
        fn $method<V: Visitor<'de>>(mut self, v: V) -> Result<V::Value, FillError> {
            v.$visit(-<$t>::from(i8::try_from(self.small()).expect("below 100")))
        }
    )*};
}

macro_rules! refuse {
    ($($method:ident),*) => {$(
        fn $method<V: Visitor<'de>>(self, _v: V) -> Result<V::Value, FillError> {
            Err(de::Error::custom(concat!("the sample rule has no ", stringify!($method))))
        }
    )*};
}

impl<'de> Deserializer<'de> for Filler<'_> {
    type Error = FillError;

    unsigned!(deserialize_u8 visit_u8 u8, deserialize_u16 visit_u16 u16,
              deserialize_u32 visit_u32 u32, deserialize_u64 visit_u64 u64);
    signed!(deserialize_i8 visit_i8 i8, deserialize_i16 visit_i16 i16,
            deserialize_i32 visit_i32 i32, deserialize_i64 visit_i64 i64);
    refuse!(
        deserialize_any,
        deserialize_char,
        deserialize_bytes,
        deserialize_byte_buf,
        deserialize_option,
        deserialize_unit,
        deserialize_map,
        deserialize_identifier,
        deserialize_ignored_any
    );

    fn deserialize_bool<V: Visitor<'de>>(mut self, v: V) -> Result<V::Value, FillError> {
        v.visit_bool(self.next() % 2 == 1)
    }

    fn deserialize_f32<V: Visitor<'de>>(mut self, v: V) -> Result<V::Value, FillError> {
        #[allow(clippy::cast_precision_loss)] // counters stay far below 2^24
        v.visit_f32(self.next() as f32 + 0.25)
    }

    fn deserialize_f64<V: Visitor<'de>>(mut self, v: V) -> Result<V::Value, FillError> {
        #[allow(clippy::cast_precision_loss)] // counters stay far below 2^53
        v.visit_f64(self.next() as f64 + 0.5)
    }

    fn deserialize_str<V: Visitor<'de>>(mut self, v: V) -> Result<V::Value, FillError> {
        v.visit_string(format!("s{}", self.next()))
    }

    fn deserialize_string<V: Visitor<'de>>(self, v: V) -> Result<V::Value, FillError> {
        self.deserialize_str(v)
    }

    fn deserialize_seq<V: Visitor<'de>>(self, v: V) -> Result<V::Value, FillError> {
        v.visit_seq(Elements {
            n: self.n,
            left: SEQUENCE_LEN,
        })
    }

    fn deserialize_tuple<V: Visitor<'de>>(self, len: usize, v: V) -> Result<V::Value, FillError> {
        v.visit_seq(Elements {
            n: self.n,
            left: len,
        })
    }

    fn deserialize_tuple_struct<V: Visitor<'de>>(
        self,
        _name: &'static str,
        len: usize,
        v: V,
    ) -> Result<V::Value, FillError> {
        self.deserialize_tuple(len, v)
    }

    fn deserialize_struct<V: Visitor<'de>>(
        self,
        _name: &'static str,
        fields: &'static [&'static str],
        v: V,
    ) -> Result<V::Value, FillError> {
        v.visit_seq(Fields {
            n: self.n,
            fields,
            next: 0,
        })
    }

    fn deserialize_newtype_struct<V: Visitor<'de>>(
        self,
        _name: &'static str,
        v: V,
    ) -> Result<V::Value, FillError> {
        v.visit_newtype_struct(self)
    }

    fn deserialize_unit_struct<V: Visitor<'de>>(
        self,
        _name: &'static str,
        v: V,
    ) -> Result<V::Value, FillError> {
        v.visit_unit()
    }

    fn deserialize_enum<V: Visitor<'de>>(
        self,
        _name: &'static str,
        _variants: &'static [&'static str],
        _v: V,
    ) -> Result<V::Value, FillError> {
        Err(de::Error::custom("the sample rule has no enums"))
    }
}

struct Elements<'a> {
    n: &'a mut u64,
    left: usize,
}

impl<'de> SeqAccess<'de> for Elements<'_> {
    type Error = FillError;

    fn next_element_seed<S: DeserializeSeed<'de>>(
        &mut self,
        seed: S,
    ) -> Result<Option<S::Value>, FillError> {
        if self.left == 0 {
            return Ok(None);
        }
        self.left -= 1;
        seed.deserialize(Filler {
            n: self.n,
            zero: false,
        })
        .map(Some)
    }

    fn size_hint(&self) -> Option<usize> {
        Some(self.left)
    }
}

struct Fields<'a> {
    n: &'a mut u64,
    fields: &'static [&'static str],
    next: usize,
}

impl<'de> SeqAccess<'de> for Fields<'_> {
    type Error = FillError;

    fn next_element_seed<S: DeserializeSeed<'de>>(
        &mut self,
        seed: S,
    ) -> Result<Option<S::Value>, FillError> {
        let Some(name) = self.fields.get(self.next) else {
            return Ok(None);
        };
        self.next += 1;
        seed.deserialize(Filler {
            n: self.n,
            zero: *name == EMPTY_STRUCT_FIELD,
        })
        .map(Some)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn follows_the_rule() {
        let p: crate::geometry_msgs::PoseWithCovariance = sample();
        assert_eq!(p.pose.position.x, 1.5);
        assert_eq!(p.pose.orientation.w, 7.5);
        assert_eq!(p.covariance[0], 8.5);
        assert_eq!(p.covariance[35], 43.5);
        let j: crate::sensor_msgs::JointState = sample();
        assert_eq!(j.header.stamp.sec, -1);
        assert_eq!(j.header.frame_id, "s3");
        assert_eq!(j.name, ["s4", "s5"]);
        assert_eq!(j.effort, [10.5, 11.5]);
        let c: crate::msg::ContactObservation = sample();
        assert_eq!(c.outcome, 5);
        assert_eq!(c.touched, [true, false]);
        let r: crate::std_srvs::TriggerRequest = sample();
        assert_eq!(r.structure_needs_at_least_one_member, 0);
    }
}

//! RIHS01 type hashes (REP 2011): the SHA-256 of a type's canonical description.
//!
//! Since Iron, ROS 2 identifies an interface by a hash of its
//! `type_description_interfaces/msg/TypeDescription`: the type's own
//! [`IndividualTypeDescription`] plus those of every type it references, directly or not,
//! sorted by name. The hash is `RIHS01_` and the lowercase hex SHA-256 of that description
//! serialised as JSON exactly as `rosidl_generator_type_description` does (Python's `json.dumps`
//! with `", "` and `": "` separators, keys in message order, ASCII only, default values
//! dropped). Constants, comments and default values are not part of it, so editing them keeps
//! the hash; renaming, reordering or retyping a field changes it.
//!
//! The build script uses this module (through `#[path]`) for the `TYPE_HASH` of every
//! generated type and service, and the bag recorder uses it at run time for types it only
//! knows as text, so both agree by construction.
//!
//! # Example
//! ```
//! use wrt_msgs::idl::parse_msg;
//! use wrt_msgs::type_hash::TypeDescription;
//! let point = parse_msg("geometry_msgs", "Point", "float64 x\nfloat64 y\nfloat64 z\n").unwrap();
//! let d = TypeDescription::of_msg(&point, |name| Err(format!("no {name}"))).unwrap();
//! assert_eq!(
//!     d.rihs01(),
//!     "RIHS01_6963084842a9b04494d6b2941d11444708d892da2f4b09843b9c43f42a7f6881"
//! );
//! ```

use std::collections::BTreeMap;
use std::fmt::Write as _;

use sha2::{Digest, Sha256};

use crate::idl::{Array, BaseType, MsgSpec, Primitive};

/// The prefix of a RIHS version 1 hash string.
pub const RIHS01_PREFIX: &str = "RIHS01_";

/// The type every service event message nests (`info`), with the event's time and client.
pub const SERVICE_EVENT_INFO: &str = "service_msgs/msg/ServiceEventInfo";

/// The goal id of an action's derived types.
pub const UUID: &str = "unique_identifier_msgs/msg/UUID";

/// The stamp of an action's `SendGoal` response.
pub const TIME: &str = "builtin_interfaces/msg/Time";

/// The descriptions of the five message types rosidl derives from an action
/// `pkg/action/Name` (rosidl_parser's `Action`), which its DDS endpoints advertise.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ActionParts {
    /// `Name_SendGoal_Request`: `UUID goal_id`, `Name_Goal goal`.
    pub send_goal_request: TypeDescription,
    /// `Name_SendGoal_Response`: `bool accepted`, `builtin_interfaces/Time stamp`.
    pub send_goal_response: TypeDescription,
    /// `Name_GetResult_Request`: `UUID goal_id`.
    pub get_result_request: TypeDescription,
    /// `Name_GetResult_Response`: `int8 status`, `Name_Result result`.
    pub get_result_response: TypeDescription,
    /// `Name_FeedbackMessage`: `UUID goal_id`, `Name_Feedback feedback`.
    pub feedback_message: TypeDescription,
}

/// `type_description_interfaces/msg/FieldType`: a field's type as the description carries it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FieldTypeDescription {
    /// One of FieldType.msg's `FIELD_TYPE_*` ids (see [`field_type_id`]).
    pub type_id: u8,
    /// The length of a fixed array or the bound of a bounded sequence; 0 otherwise.
    pub capacity: u64,
    /// The bound of a `string<=N` (also as an array's element); 0 otherwise.
    pub string_capacity: u64,
    /// `pkg/msg/Type` of a nested type (also as an array's element); empty otherwise.
    pub nested_type_name: String,
}

/// `type_description_interfaces/msg/Field`, without its default value (never hashed).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FieldDescription {
    /// The field name.
    pub name: String,
    /// Its type.
    pub ty: FieldTypeDescription,
}

/// `type_description_interfaces/msg/IndividualTypeDescription`: one type, its fields only.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct IndividualTypeDescription {
    /// `pkg/msg/Type` (or `pkg/srv/Type_Request`, `pkg/srv/Type`, ...).
    pub type_name: String,
    /// The fields in declaration order.
    pub fields: Vec<FieldDescription>,
}

/// `type_description_interfaces/msg/TypeDescription`: a type and every type it references.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TypeDescription {
    /// The described type.
    pub type_description: IndividualTypeDescription,
    /// Every type reachable through its fields, each once, sorted by type name.
    pub referenced_type_descriptions: Vec<IndividualTypeDescription>,
}

/// The FieldType.msg id of a field type.
///
/// The element's id (1 for a nested type, 2..=11 the integers and floats, 15 `bool`, 16 `byte`,
/// 17 `string`, 21 `string<=N`) plus 48 for a fixed array, 96 for a bounded and 144 for an
/// unbounded sequence. A `.msg` `char` is `uint8` (3): rosidl turns it into an IDL `uint8`
/// before describing it, so `FIELD_TYPE_CHAR` (13) never appears for a `.msg` type.
pub fn field_type_id(base: &BaseType, array: Array) -> u8 {
    let element = match base {
        BaseType::Named(_) => 1,
        BaseType::BoundedString(_) => 21,
        BaseType::Primitive(p) => match p {
            Primitive::Int8 => 2,
            Primitive::UInt8 | Primitive::Char => 3,
            Primitive::Int16 => 4,
            Primitive::UInt16 => 5,
            Primitive::Int32 => 6,
            Primitive::UInt32 => 7,
            Primitive::Int64 => 8,
            Primitive::UInt64 => 9,
            Primitive::Float32 => 10,
            Primitive::Float64 => 11,
            Primitive::Bool => 15,
            Primitive::Byte => 16,
            Primitive::String => 17,
        },
    };
    element + array_offset(array)
}

/// What FieldType.msg adds to an element's id for each array form.
fn array_offset(array: Array) -> u8 {
    match array {
        Array::Single => 0,
        Array::Fixed(_) => 48,
        Array::Bounded(_) => 96,
        Array::Unbounded => 144,
    }
}

/// The length of a fixed array or the bound of a bounded sequence; 0 otherwise.
fn capacity(array: Array) -> u64 {
    match array {
        Array::Fixed(n) | Array::Bounded(n) => n as u64,
        Array::Single | Array::Unbounded => 0,
    }
}

impl IndividualTypeDescription {
    /// The description of a parsed message (or service half): its wire fields, so an empty
    /// structure has rosidl's `structure_needs_at_least_one_member` placeholder.
    pub fn of_msg(spec: &MsgSpec) -> Self {
        let fields = spec
            .wire_fields()
            .iter()
            .map(|f| FieldDescription {
                name: f.name.clone(),
                ty: FieldTypeDescription {
                    type_id: field_type_id(&f.ty.base, f.ty.array),
                    capacity: capacity(f.ty.array),
                    string_capacity: match f.ty.base {
                        BaseType::BoundedString(n) => n as u64,
                        _ => 0,
                    },
                    nested_type_name: match &f.ty.base {
                        BaseType::Named(t) => t.to_string(),
                        _ => String::new(),
                    },
                },
            })
            .collect();
        Self {
            type_name: spec.type_name(),
            fields,
        }
    }

    /// A type whose fields all hold nested types: `(name, nested type, array form)`.
    fn nested(type_name: &str, fields: &[(&str, &str, Array)]) -> Self {
        Self {
            type_name: type_name.to_owned(),
            fields: fields
                .iter()
                .map(|(name, nested, array)| FieldDescription {
                    name: (*name).to_owned(),
                    ty: FieldTypeDescription {
                        type_id: 1 + array_offset(*array),
                        capacity: capacity(*array),
                        string_capacity: 0,
                        nested_type_name: (*nested).to_owned(),
                    },
                })
                .collect(),
        }
    }

    fn write_json(&self, out: &mut String) {
        out.push_str("{\"type_name\": ");
        json_string(out, &self.type_name);
        out.push_str(", \"fields\": [");
        for (i, f) in self.fields.iter().enumerate() {
            if i > 0 {
                out.push_str(", ");
            }
            out.push_str("{\"name\": ");
            json_string(out, &f.name);
            write!(
                out,
                ", \"type\": {{\"type_id\": {}, \"capacity\": {}, \"string_capacity\": {}, \
                 \"nested_type_name\": ",
                f.ty.type_id, f.ty.capacity, f.ty.string_capacity
            )
            .expect("writing to a String cannot fail");
            json_string(out, &f.ty.nested_type_name);
            out.push_str("}}");
        }
        out.push_str("]}");
    }
}

impl TypeDescription {
    /// The full description of the message (or service half) `root`.
    ///
    /// `resolve` gives the parsed definition of a nested type by name (`pkg/msg/Type`); it is
    /// called once per referenced type, and its error is returned as is.
    ///
    /// # Errors
    /// The first error of `resolve` (a definition it does not have or cannot parse).
    pub fn of_msg<E>(
        root: &MsgSpec,
        resolve: impl FnMut(&str) -> Result<MsgSpec, E>,
    ) -> Result<Self, E> {
        Self::complete(IndividualTypeDescription::of_msg(root), Vec::new(), resolve)
    }

    /// The full description of the service whose halves are `request` (`pkg/srv/Name_Request`)
    /// and `response` (`pkg/srv/Name_Response`), as rosidl builds it: the service type
    /// `pkg/srv/Name` with fields `request_message`, `response_message` and `event_message`,
    /// the latter `pkg/srv/Name_Event` (`info`, a [`SERVICE_EVENT_INFO`], then the request and
    /// the response each as a sequence of at most one). This hash names the service type; its
    /// DDS request and reply topics carry the hashes of the halves, as rmw makes them.
    ///
    /// # Errors
    /// As [`TypeDescription::of_msg`]; `resolve` is also asked for [`SERVICE_EVENT_INFO`].
    pub fn of_service<E>(
        request: &MsgSpec,
        response: &MsgSpec,
        resolve: impl FnMut(&str) -> Result<MsgSpec, E>,
    ) -> Result<Self, E> {
        let req = IndividualTypeDescription::of_msg(request);
        let resp = IndividualTypeDescription::of_msg(response);
        let service = req
            .type_name
            .strip_suffix("_Request")
            .unwrap_or(&req.type_name)
            .to_owned();
        let event_name = format!("{service}_Event");
        let event = IndividualTypeDescription::nested(
            &event_name,
            &[
                ("info", SERVICE_EVENT_INFO, Array::Single),
                ("request", &req.type_name, Array::Bounded(1)),
                ("response", &resp.type_name, Array::Bounded(1)),
            ],
        );
        let root = IndividualTypeDescription::nested(
            &service,
            &[
                ("request_message", &req.type_name, Array::Single),
                ("response_message", &resp.type_name, Array::Single),
                ("event_message", &event_name, Array::Single),
            ],
        );
        Self::complete(root, vec![req, resp, event], resolve)
    }

    /// The derived types of the action whose parts are `goal` (`pkg/action/Name_Goal`),
    /// `result` and `feedback`, as rosidl builds them (see [`ActionParts`]).
    ///
    /// # Errors
    /// As [`TypeDescription::of_msg`]; `resolve` is also asked for [`UUID`] and [`TIME`].
    pub fn of_action<E>(
        goal: &MsgSpec,
        result: &MsgSpec,
        feedback: &MsgSpec,
        mut resolve: impl FnMut(&str) -> Result<MsgSpec, E>,
    ) -> Result<ActionParts, E> {
        let [goal, result, feedback] =
            [goal, result, feedback].map(IndividualTypeDescription::of_msg);
        let action = goal
            .type_name
            .strip_suffix("_Goal")
            .unwrap_or(&goal.type_name)
            .to_owned();
        let part = |suffix: &str, fields: Vec<FieldDescription>| IndividualTypeDescription {
            type_name: format!("{action}{suffix}"),
            fields,
        };
        let send_goal_request = part(
            "_SendGoal_Request",
            vec![
                nested_field("goal_id", UUID),
                nested_field("goal", &goal.type_name),
            ],
        );
        let send_goal_response = part(
            "_SendGoal_Response",
            vec![
                primitive_field("accepted", Primitive::Bool),
                nested_field("stamp", TIME),
            ],
        );
        let get_result_request = part("_GetResult_Request", vec![nested_field("goal_id", UUID)]);
        let get_result_response = part(
            "_GetResult_Response",
            vec![
                primitive_field("status", Primitive::Int8),
                nested_field("result", &result.type_name),
            ],
        );
        let feedback_message = part(
            "_FeedbackMessage",
            vec![
                nested_field("goal_id", UUID),
                nested_field("feedback", &feedback.type_name),
            ],
        );
        Ok(ActionParts {
            send_goal_request: Self::complete(send_goal_request, vec![goal], &mut resolve)?,
            send_goal_response: Self::complete(send_goal_response, Vec::new(), &mut resolve)?,
            get_result_request: Self::complete(get_result_request, Vec::new(), &mut resolve)?,
            get_result_response: Self::complete(get_result_response, vec![result], &mut resolve)?,
            feedback_message: Self::complete(feedback_message, vec![feedback], &mut resolve)?,
        })
    }

    /// `root` with every type it reaches: from `known`, else from `resolve`.
    fn complete<E>(
        root: IndividualTypeDescription,
        known: Vec<IndividualTypeDescription>,
        mut resolve: impl FnMut(&str) -> Result<MsgSpec, E>,
    ) -> Result<Self, E> {
        let mut known: BTreeMap<String, IndividualTypeDescription> = known
            .into_iter()
            .map(|d| (d.type_name.clone(), d))
            .collect();
        let mut reached: BTreeMap<String, IndividualTypeDescription> = BTreeMap::new();
        let mut queue: Vec<String> = nested_names(&root);
        while let Some(name) = queue.pop() {
            if reached.contains_key(&name) {
                continue;
            }
            let d = match known.remove(&name) {
                Some(d) => d,
                None => IndividualTypeDescription::of_msg(&resolve(&name)?),
            };
            queue.extend(nested_names(&d));
            reached.insert(name, d);
        }
        // The root never references itself in a valid interface; if it did, rosidl would list
        // it among the references too, and so does this.
        Ok(Self {
            type_description: root,
            referenced_type_descriptions: reached.into_values().collect(),
        })
    }

    /// The JSON text that is hashed, byte for byte as rosidl writes it.
    pub fn to_json(&self) -> String {
        let mut out = String::from("{\"type_description\": ");
        self.type_description.write_json(&mut out);
        out.push_str(", \"referenced_type_descriptions\": [");
        for (i, d) in self.referenced_type_descriptions.iter().enumerate() {
            if i > 0 {
                out.push_str(", ");
            }
            d.write_json(&mut out);
        }
        out.push_str("]}");
        out
    }

    /// `RIHS01_` and the 64 lowercase hex digits of the SHA-256 of [`TypeDescription::to_json`].
    pub fn rihs01(&self) -> String {
        let digest = Sha256::digest(self.to_json().as_bytes());
        let mut s = String::with_capacity(RIHS01_PREFIX.len() + 64);
        s.push_str(RIHS01_PREFIX);
        for b in digest.iter() {
            write!(s, "{b:02x}").expect("writing to a String cannot fail");
        }
        s
    }
}

/// A field holding one value of the nested type `type_name`.
fn nested_field(name: &str, type_name: &str) -> FieldDescription {
    FieldDescription {
        name: name.to_owned(),
        ty: FieldTypeDescription {
            type_id: 1,
            capacity: 0,
            string_capacity: 0,
            nested_type_name: type_name.to_owned(),
        },
    }
}

/// A field holding one `p`.
fn primitive_field(name: &str, p: Primitive) -> FieldDescription {
    FieldDescription {
        name: name.to_owned(),
        ty: FieldTypeDescription {
            type_id: field_type_id(&BaseType::Primitive(p), Array::Single),
            capacity: 0,
            string_capacity: 0,
            nested_type_name: String::new(),
        },
    }
}

fn nested_names(d: &IndividualTypeDescription) -> Vec<String> {
    d.fields
        .iter()
        .filter(|f| !f.ty.nested_type_name.is_empty())
        .map(|f| f.ty.nested_type_name.clone())
        .collect()
}

/// Appends `s` as a JSON string the way Python's `json.dumps(ensure_ascii=True)` writes it.
fn json_string(out: &mut String, s: &str) {
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\r' => out.push_str("\\r"),
            '\t' => out.push_str("\\t"),
            '\u{8}' => out.push_str("\\b"),
            '\u{c}' => out.push_str("\\f"),
            ' '..='~' => out.push(c),
            _ => {
                let mut units = [0u16; 2];
                for u in c.encode_utf16(&mut units) {
                    write!(out, "\\u{u:04x}").expect("writing to a String cannot fail");
                }
            }
        }
    }
    out.push('"');
}

#[cfg(test)]
mod tests {
    //! The expected JSON texts and hashes are rosidl's own: the `type_description_msg` of the
    //! `.json` files `rosidl_generator_type_description` installs beside each Kilted `.msg`
    //! (in the Python peer's `share/`), with the `default_value` keys removed and dumped with
    //! rosidl's separators; the hashes are those files' `type_hashes`.

    use super::*;
    use crate::idl::{parse_msg, parse_srv};

    /// A resolver over `(type name, .msg text)` pairs.
    fn resolver(defs: &[(&str, &str)]) -> impl FnMut(&str) -> Result<MsgSpec, String> {
        let defs: Vec<(String, String)> = defs
            .iter()
            .map(|(n, t)| ((*n).to_owned(), (*t).to_owned()))
            .collect();
        move |name| {
            let (_, text) = defs
                .iter()
                .find(|(n, _)| n == name)
                .ok_or_else(|| format!("no definition of {name}"))?;
            let (pkg, rest) = name.split_once("/msg/").expect("pkg/msg/Type");
            parse_msg(pkg, rest, text).map_err(|e| e.to_string())
        }
    }

    const POINT: (&str, &str) = (
        "geometry_msgs/msg/Point",
        "float64 x\nfloat64 y\nfloat64 z\n",
    );
    const QUATERNION: (&str, &str) = (
        "geometry_msgs/msg/Quaternion",
        "float64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n",
    );

    #[test]
    fn a_nested_type_lists_its_references_sorted_by_name() {
        let pose = parse_msg(
            "geometry_msgs",
            "Pose",
            "Point position\nQuaternion orientation\n",
        )
        .unwrap();
        // QUATERNION first: the order of definitions must not matter, only the names.
        let d = TypeDescription::of_msg(&pose, resolver(&[QUATERNION, POINT])).unwrap();
        assert_eq!(
            d.to_json(),
            r#"{"type_description": {"type_name": "geometry_msgs/msg/Pose", "fields": [{"name": "position", "type": {"type_id": 1, "capacity": 0, "string_capacity": 0, "nested_type_name": "geometry_msgs/msg/Point"}}, {"name": "orientation", "type": {"type_id": 1, "capacity": 0, "string_capacity": 0, "nested_type_name": "geometry_msgs/msg/Quaternion"}}]}, "referenced_type_descriptions": [{"type_name": "geometry_msgs/msg/Point", "fields": [{"name": "x", "type": {"type_id": 11, "capacity": 0, "string_capacity": 0, "nested_type_name": ""}}, {"name": "y", "type": {"type_id": 11, "capacity": 0, "string_capacity": 0, "nested_type_name": ""}}, {"name": "z", "type": {"type_id": 11, "capacity": 0, "string_capacity": 0, "nested_type_name": ""}}]}, {"type_name": "geometry_msgs/msg/Quaternion", "fields": [{"name": "x", "type": {"type_id": 11, "capacity": 0, "string_capacity": 0, "nested_type_name": ""}}, {"name": "y", "type": {"type_id": 11, "capacity": 0, "string_capacity": 0, "nested_type_name": ""}}, {"name": "z", "type": {"type_id": 11, "capacity": 0, "string_capacity": 0, "nested_type_name": ""}}, {"name": "w", "type": {"type_id": 11, "capacity": 0, "string_capacity": 0, "nested_type_name": ""}}]}]}"#
        );
        assert_eq!(
            d.rihs01(),
            "RIHS01_d501954e9476cea2996984e812054b68026ae0bfae789d9a10b23daf35cc90fa"
        );
    }

    #[test]
    fn bounded_strings_unbounded_sequences_and_constants() {
        // Two of FieldType.msg's many constants and its `type_id` default: neither is hashed.
        let field_type = "uint8 FIELD_TYPE_NOT_SET = 0\nuint8 FIELD_TYPE_NESTED_TYPE = 1\n\
                          uint8 type_id 0\nuint64 capacity\nuint64 string_capacity\n\
                          string<=255 nested_type_name\n";
        let defs = [
            (
                "type_description_interfaces/msg/Field",
                "string name\nFieldType type\nstring default_value\n",
            ),
            ("type_description_interfaces/msg/FieldType", field_type),
        ];
        let root = parse_msg(
            "type_description_interfaces",
            "IndividualTypeDescription",
            "string<=255 type_name\nField[] fields\n",
        )
        .unwrap();
        let d = TypeDescription::of_msg(&root, resolver(&defs)).unwrap();
        assert_eq!(
            d.to_json(),
            r#"{"type_description": {"type_name": "type_description_interfaces/msg/IndividualTypeDescription", "fields": [{"name": "type_name", "type": {"type_id": 21, "capacity": 0, "string_capacity": 255, "nested_type_name": ""}}, {"name": "fields", "type": {"type_id": 145, "capacity": 0, "string_capacity": 0, "nested_type_name": "type_description_interfaces/msg/Field"}}]}, "referenced_type_descriptions": [{"type_name": "type_description_interfaces/msg/Field", "fields": [{"name": "name", "type": {"type_id": 17, "capacity": 0, "string_capacity": 0, "nested_type_name": ""}}, {"name": "type", "type": {"type_id": 1, "capacity": 0, "string_capacity": 0, "nested_type_name": "type_description_interfaces/msg/FieldType"}}, {"name": "default_value", "type": {"type_id": 17, "capacity": 0, "string_capacity": 0, "nested_type_name": ""}}]}, {"type_name": "type_description_interfaces/msg/FieldType", "fields": [{"name": "type_id", "type": {"type_id": 3, "capacity": 0, "string_capacity": 0, "nested_type_name": ""}}, {"name": "capacity", "type": {"type_id": 9, "capacity": 0, "string_capacity": 0, "nested_type_name": ""}}, {"name": "string_capacity", "type": {"type_id": 9, "capacity": 0, "string_capacity": 0, "nested_type_name": ""}}, {"name": "nested_type_name", "type": {"type_id": 21, "capacity": 0, "string_capacity": 255, "nested_type_name": ""}}]}]}"#
        );
        assert_eq!(
            d.rihs01(),
            "RIHS01_55c827d86c3c141bdd318fe6c22e11190e4d3b37c8f4f9751a084aa05ce96560"
        );
    }

    #[test]
    fn bounded_sequences_carry_their_bound_and_defaults_are_dropped() {
        let defs = [
            (
                "rcl_interfaces/msg/FloatingPointRange",
                "float64 from_value\nfloat64 to_value\nfloat64 step\n",
            ),
            (
                "rcl_interfaces/msg/IntegerRange",
                "int64 from_value\nint64 to_value\nuint64 step\n",
            ),
        ];
        let root = parse_msg(
            "rcl_interfaces",
            "ParameterDescriptor",
            "string name\nuint8 type\nstring description\nstring additional_constraints\n\
             bool read_only false\nbool dynamic_typing false\n\
             FloatingPointRange[<=1] floating_point_range\nIntegerRange[<=1] integer_range\n",
        )
        .unwrap();
        let d = TypeDescription::of_msg(&root, resolver(&defs)).unwrap();
        let json = d.to_json();
        assert!(
            json.contains(r#"{"name": "read_only", "type": {"type_id": 15, "capacity": 0, "string_capacity": 0, "nested_type_name": ""}}"#),
            "{json}"
        );
        assert!(
            json.contains(r#"{"name": "integer_range", "type": {"type_id": 97, "capacity": 1, "string_capacity": 0, "nested_type_name": "rcl_interfaces/msg/IntegerRange"}}"#),
            "{json}"
        );
        assert_eq!(
            d.rihs01(),
            "RIHS01_52175dbfda6c51153101d33d2a9da05743f66f02d5ab2ca9ec4709b46b73d704"
        );
    }

    #[test]
    fn char_is_uint8_and_byte_is_byte() {
        let none = |name: &str| Err::<MsgSpec, _>(format!("no {name}"));
        let char_msg = parse_msg("std_msgs", "Char", "char data\n").unwrap();
        let d = TypeDescription::of_msg(&char_msg, none).unwrap();
        assert_eq!(
            d.to_json(),
            r#"{"type_description": {"type_name": "std_msgs/msg/Char", "fields": [{"name": "data", "type": {"type_id": 3, "capacity": 0, "string_capacity": 0, "nested_type_name": ""}}]}, "referenced_type_descriptions": []}"#
        );
        assert_eq!(
            d.rihs01(),
            "RIHS01_3ad2d04dd29ba19d04b16659afa3ccaedd691914b02a64e82e252f2fa6a586a9"
        );
        let byte_msg = parse_msg("std_msgs", "Byte", "byte data\n").unwrap();
        assert_eq!(
            TypeDescription::of_msg(&byte_msg, none).unwrap().rihs01(),
            "RIHS01_41e1a3345f73fe93ede006da826a6ee274af23dd4653976ff249b0f44e3e798f"
        );
    }

    #[test]
    fn field_type_ids_follow_field_type_msg() {
        // (type text, FieldType.msg constant) for the combinations no reference type above has.
        let cases = [
            ("string<=5[3]", 69),    // FIELD_TYPE_BOUNDED_STRING_ARRAY
            ("string<=5[<=3]", 117), // FIELD_TYPE_BOUNDED_STRING_BOUNDED_SEQUENCE
            ("string<=5[]", 165),    // FIELD_TYPE_BOUNDED_STRING_UNBOUNDED_SEQUENCE
            ("float64[36]", 59),     // FIELD_TYPE_DOUBLE_ARRAY
            ("byte[]", 160),         // FIELD_TYPE_BYTE_UNBOUNDED_SEQUENCE
            ("char[16]", 51),        // FIELD_TYPE_UINT8_ARRAY (ServiceEventInfo.client_gid)
            ("Point[4]", 49),        // FIELD_TYPE_NESTED_TYPE_ARRAY
            ("float32[<=2]", 106),   // FIELD_TYPE_FLOAT_BOUNDED_SEQUENCE
        ];
        for (text, id) in cases {
            let spec = parse_msg("p", "T", &format!("{text} f\n")).unwrap();
            let f = &IndividualTypeDescription::of_msg(&spec).fields[0];
            assert_eq!(f.ty.type_id, id, "{text}");
        }
        let spec = parse_msg("p", "T", "string<=5[<=3] f\n").unwrap();
        let f = &IndividualTypeDescription::of_msg(&spec).fields[0].ty;
        assert_eq!((f.capacity, f.string_capacity), (3, 5));
    }

    #[test]
    fn a_service_nests_its_halves_and_event() {
        let (req, resp) =
            parse_srv("std_srvs", "Trigger", "---\nbool success\nstring message\n").unwrap();
        let defs = [
            ("builtin_interfaces/msg/Time", "int32 sec\nuint32 nanosec\n"),
            (
                SERVICE_EVENT_INFO,
                "uint8 REQUEST_SENT = 0\nuint8 event_type\nbuiltin_interfaces/Time stamp\n\
                 char[16] client_gid\nint64 sequence_number\n",
            ),
        ];
        let d = TypeDescription::of_service(&req, &resp, resolver(&defs)).unwrap();
        assert_eq!(
            d.rihs01(),
            "RIHS01_eeff2cd6fa5ad9d27cdf4dec64818317839b62f212a91e6b5304b634b2062c5f"
        );
        let names: Vec<&str> = d
            .referenced_type_descriptions
            .iter()
            .map(|t| t.type_name.as_str())
            .collect();
        assert_eq!(
            names,
            [
                "builtin_interfaces/msg/Time",
                SERVICE_EVENT_INFO,
                "std_srvs/srv/Trigger_Event",
                "std_srvs/srv/Trigger_Request",
                "std_srvs/srv/Trigger_Response",
            ]
        );
        assert!(d.to_json().contains(r#"{"type_name": "std_srvs/srv/Trigger_Event", "fields": [{"name": "info", "type": {"type_id": 1, "capacity": 0, "string_capacity": 0, "nested_type_name": "service_msgs/msg/ServiceEventInfo"}}, {"name": "request", "type": {"type_id": 97, "capacity": 1, "string_capacity": 0, "nested_type_name": "std_srvs/srv/Trigger_Request"}}, {"name": "response", "type": {"type_id": 97, "capacity": 1, "string_capacity": 0, "nested_type_name": "std_srvs/srv/Trigger_Response"}}]}"#));
        // The empty request is described with rosidl's placeholder field.
        assert_eq!(
            TypeDescription::of_msg(&req, resolver(&[]))
                .unwrap()
                .rihs01(),
            "RIHS01_d010825374ce8918e72bfd826c82603e60f45419e932ea976f807b74a863a199"
        );
    }

    #[test]
    fn a_missing_nested_definition_is_the_resolvers_error() {
        let pose = parse_msg("geometry_msgs", "Pose", "Point a\nQuaternion b\n").unwrap();
        let e = TypeDescription::of_msg(&pose, resolver(&[POINT])).unwrap_err();
        assert_eq!(e, "no definition of geometry_msgs/msg/Quaternion");
    }

    #[test]
    fn json_strings_escape_as_python_does() {
        // json.dumps("a\u00e9\"\\\n\x01\U0001F600") in Python.
        let mut s = String::new();
        json_string(&mut s, "a\u{e9}\"\\\n\u{1}\u{1F600}");
        assert_eq!(s, r#""a\u00e9\"\\\n\u0001\ud83d\ude00""#);
    }
}

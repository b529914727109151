//! A parser for ROS 2 `.msg` and `.srv` texts.
//!
//! The build script uses it to generate this crate's Rust types, and the mirror test uses it to
//! check them, so the `.msg` files stay the single source of truth. It follows the rosidl
//! grammar that the project's interfaces use: primitive types, `string<=N`, fixed (`[N]`),
//! bounded (`[<=N]`) and unbounded (`[]`) arrays, nested types with or without a package,
//! default values and constants. `wstring` is refused: its CDR form differs and no interface
//! here needs it.

use std::fmt;

use crate::error::{Error, Result};

/// A rosidl primitive type.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Primitive {
    /// `bool`
    Bool,
    /// `byte` (an opaque octet)
    Byte,
    /// `char` (an octet in ROS 2)
    Char,
    /// `float32`
    Float32,
    /// `float64`
    Float64,
    /// `int8`
    Int8,
    /// `uint8`
    UInt8,
    /// `int16`
    Int16,
    /// `uint16`
    UInt16,
    /// `int32`
    Int32,
    /// `uint32`
    UInt32,
    /// `int64`
    Int64,
    /// `uint64`
    UInt64,
    /// `string` (unbounded; `string<=N` is [`BaseType::BoundedString`])
    String,
}

impl Primitive {
    /// The primitive named `name` in a `.msg`, if it is one.
    pub fn from_name(name: &str) -> Option<Self> {
        Some(match name {
            "bool" => Self::Bool,
            "byte" => Self::Byte,
            "char" => Self::Char,
            "float32" => Self::Float32,
            "float64" => Self::Float64,
            "int8" => Self::Int8,
            "uint8" => Self::UInt8,
            "int16" => Self::Int16,
            "uint16" => Self::UInt16,
            "int32" => Self::Int32,
            "uint32" => Self::UInt32,
            "int64" => Self::Int64,
            "uint64" => Self::UInt64,
            "string" => Self::String,
            _ => return None,
        })
    }

    /// The name as written in a `.msg`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Bool => "bool",
            Self::Byte => "byte",
            Self::Char => "char",
            Self::Float32 => "float32",
            Self::Float64 => "float64",
            Self::Int8 => "int8",
            Self::UInt8 => "uint8",
            Self::Int16 => "int16",
            Self::UInt16 => "uint16",
            Self::Int32 => "int32",
            Self::UInt32 => "uint32",
            Self::Int64 => "int64",
            Self::UInt64 => "uint64",
            Self::String => "string",
        }
    }

    /// The Rust type that carries it (`byte` and `char` are octets in ROS 2, hence `u8`).
    pub fn rust_type(self) -> &'static str {
        match self {
            Self::Bool => "bool",
            Self::Byte | Self::Char | Self::UInt8 => "u8",
            Self::Float32 => "f32",
            Self::Float64 => "f64",
            Self::Int8 => "i8",
            Self::Int16 => "i16",
            Self::UInt16 => "u16",
            Self::Int32 => "i32",
            Self::UInt32 => "u32",
            Self::Int64 => "i64",
            Self::UInt64 => "u64",
            Self::String => "String",
        }
    }

    /// The inclusive integer range, for integer types only.
    fn int_range(self) -> Option<(i128, i128)> {
        Some(match self {
            Self::Byte | Self::Char | Self::UInt8 => (0, u8::MAX.into()),
            Self::Int8 => (i8::MIN.into(), i8::MAX.into()),
            Self::Int16 => (i16::MIN.into(), i16::MAX.into()),
            Self::UInt16 => (0, u16::MAX.into()),
            Self::Int32 => (i32::MIN.into(), i32::MAX.into()),
            Self::UInt32 => (0, u32::MAX.into()),
            Self::Int64 => (i64::MIN.into(), i64::MAX.into()),
            Self::UInt64 => (0, u64::MAX.into()),
            _ => return None,
        })
    }
}

/// A reference to a message type: `package/msg/Name`.
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct TypeRef {
    /// The ROS package, e.g. `geometry_msgs`.
    pub package: String,
    /// The type, e.g. `Pose`.
    pub name: String,
}

impl fmt::Display for TypeRef {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/msg/{}", self.package, self.name)
    }
}

/// The element type of a field.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum BaseType {
    /// A primitive.
    Primitive(Primitive),
    /// `string<=N`: at most N characters.
    BoundedString(usize),
    /// A nested message, with its package resolved.
    Named(TypeRef),
}

/// Whether and how a field is an array.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Array {
    /// A single value.
    Single,
    /// `T[N]`: exactly N values.
    Fixed(usize),
    /// `T[<=N]`: at most N values.
    Bounded(usize),
    /// `T[]`: any number of values.
    Unbounded,
}

/// A field's full type.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FieldType {
    /// The element type.
    pub base: BaseType,
    /// The array form.
    pub array: Array,
}

/// A literal: a default value or a constant's value.
#[derive(Debug, Clone, PartialEq)]
pub enum Literal {
    /// `true` / `false` (also `1` / `0`, as rosidl allows).
    Bool(bool),
    /// An integer, range-checked against its type.
    Int(i128),
    /// A float.
    Float(f64),
    /// A string, unquoted.
    Str(String),
    /// An array default, `[a, b, ...]`.
    Array(Vec<Literal>),
}

/// One field of a message.
#[derive(Debug, Clone, PartialEq)]
pub struct Field {
    /// The field name (lower case).
    pub name: String,
    /// Its type.
    pub ty: FieldType,
    /// The default value, if the `.msg` gives one.
    pub default: Option<Literal>,
    /// The comments attached to it (lines above and the rest of its line).
    pub doc: String,
}

/// A constant of a message.
#[derive(Debug, Clone, PartialEq)]
pub struct Constant {
    /// The constant name (upper case).
    pub name: String,
    /// Its type (constants are always primitive scalars).
    pub ty: Primitive,
    /// Its value.
    pub value: Literal,
    /// The comments attached to it.
    pub doc: String,
}

/// A parsed message (or one half of a service).
#[derive(Debug, Clone, PartialEq)]
pub struct MsgSpec {
    /// The package it belongs to.
    pub package: String,
    /// `msg` for messages, `srv` for service requests and responses, `action` for an action's
    /// goal, result and feedback.
    pub interface: &'static str,
    /// The type name (`Trigger_Request` for a service request).
    pub name: String,
    /// The comment block at the top.
    pub doc: String,
    /// The fields, in order.
    pub fields: Vec<Field>,
    /// The constants, in order.
    pub constants: Vec<Constant>,
}

/// The field rosidl adds to a structure that has none, because C structs cannot be empty.
pub const EMPTY_STRUCT_FIELD: &str = "structure_needs_at_least_one_member";

impl MsgSpec {
    /// `package/interface/Name`, as ROS tools write it.
    pub fn type_name(&self) -> String {
        format!("{}/{}/{}", self.package, self.interface, self.name)
    }

    /// The fields as they travel: the declared ones, or rosidl's one `uint8` placeholder when
    /// there are none (as in `std_srvs/srv/Trigger_Request`).
    pub fn wire_fields(&self) -> Vec<Field> {
        if self.fields.is_empty() {
            vec![Field {
                name: EMPTY_STRUCT_FIELD.to_owned(),
                ty: FieldType {
                    base: BaseType::Primitive(Primitive::UInt8),
                    array: Array::Single,
                },
                default: None,
                doc: "Placeholder rosidl adds to an empty structure; always 0.".to_owned(),
            }]
        } else {
            self.fields.clone()
        }
    }

    /// The nested message types its fields use, in field order, each once.
    pub fn dependencies(&self) -> Vec<TypeRef> {
        let mut out: Vec<TypeRef> = Vec::new();
        for f in &self.fields {
            if let BaseType::Named(t) = &f.ty.base
                && !out.contains(t)
            {
                out.push(t.clone());
            }
        }
        out
    }
}

/// Parses a `.msg` text of `package`, type `name`.
///
/// # Errors
/// [`ErrorKind::Parse`](crate::ErrorKind::Parse) naming `package/msg/name` and the line, for an
/// unknown or malformed type, a bad name, a duplicate name, a literal out of range or of the wrong
/// type, or a `---` separator.
pub fn parse_msg(package: &str, name: &str, text: &str) -> Result<MsgSpec> {
    let file = format!("{package}/msg/{name}");
    let mut parts = parse_parts(package, &file, text)?;
    if parts.len() != 1 {
        return Err(Error::parse(
            &file,
            parts[1].0,
            "'---' separates the parts of a .srv, not of a .msg",
        ));
    }
    let (_, doc, fields, constants) = parts.remove(0);
    Ok(MsgSpec {
        package: package.to_owned(),
        interface: "msg",
        name: name.to_owned(),
        doc,
        fields,
        constants,
    })
}

/// Parses a `.srv` text into its request (`Name_Request`) and response (`Name_Response`).
///
/// # Errors
/// As [`parse_msg`], and when the text does not have exactly one `---` separator.
pub fn parse_srv(package: &str, name: &str, text: &str) -> Result<(MsgSpec, MsgSpec)> {
    let [request, response] = parse_halves(package, "srv", name, text, ["Request", "Response"])?;
    Ok((request, response))
}

/// Parses a `.action` text into its goal (`Name_Goal`), result (`Name_Result`) and feedback
/// (`Name_Feedback`), as rosidl names them.
///
/// # Errors
/// As [`parse_msg`], and when the text does not have exactly two `---` separators.
pub fn parse_action(package: &str, name: &str, text: &str) -> Result<[MsgSpec; 3]> {
    parse_halves(
        package,
        "action",
        name,
        text,
        ["Goal", "Result", "Feedback"],
    )
}

/// The `N` parts of a `.srv` or `.action` text, named `Name_<suffix>`.
fn parse_halves<const N: usize>(
    package: &str,
    interface: &'static str,
    name: &str,
    text: &str,
    suffixes: [&str; N],
) -> Result<[MsgSpec; N]> {
    let file = format!("{package}/{interface}/{name}");
    let parts = parse_parts(package, &file, text)?;
    if parts.len() != N {
        let line = parts.get(N).map_or(text.lines().count(), |p| p.0);
        return Err(Error::parse(
            &file,
            line,
            format!(
                "a .{interface} needs exactly {} '---' line{}, found {}",
                N - 1,
                if N == 2 { "" } else { "s" },
                parts.len() - 1
            ),
        ));
    }
    let specs: Vec<MsgSpec> = parts
        .into_iter()
        .zip(suffixes)
        .map(|((_, doc, fields, constants), suffix)| MsgSpec {
            package: package.to_owned(),
            interface,
            name: format!("{name}_{suffix}"),
            doc,
            fields,
            constants,
        })
        .collect();
    Ok(specs.try_into().expect("N parts zipped with N suffixes"))
}

/// A part of an interface text: its first line number, doc, fields and constants.
type Part = (usize, String, Vec<Field>, Vec<Constant>);

fn parse_parts(package: &str, file: &str, text: &str) -> Result<Vec<Part>> {
    let mut parts: Vec<Part> = vec![(1, String::new(), Vec::new(), Vec::new())];
    let mut pending: Vec<String> = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let line_no = i + 1;
        let (code, comment) = split_comment(raw);
        let code = code.trim();
        let part = parts.last_mut().expect("parts starts non-empty");
        if code == "---" {
            parts.push((line_no, String::new(), Vec::new(), Vec::new()));
            pending.clear();
            continue;
        }
        if code.is_empty() {
            match comment {
                Some(c) => pending.push(c.to_owned()),
                None => {
                    // A blank line ends the leading block: it documents the message, not the
                    // first field.
                    if part.2.is_empty() && part.3.is_empty() && part.1.is_empty() {
                        part.1 = pending.join("\n");
                    }
                    pending.clear();
                }
            }
            continue;
        }
        if let Some(c) = comment {
            pending.push(c.to_owned());
        }
        let doc = std::mem::take(&mut pending).join("\n");
        let item = parse_item(package, file, line_no, code, doc)?;
        let (_, _, fields, constants) = part;
        let name = match &item {
            Item::Field(f) => &f.name,
            Item::Constant(c) => &c.name,
        };
        if fields.iter().any(|f| &f.name == name) || constants.iter().any(|c| &c.name == name) {
            return Err(Error::parse(
                file,
                line_no,
                format!("'{name}' is declared twice"),
            ));
        }
        match item {
            Item::Field(f) => fields.push(f),
            Item::Constant(c) => constants.push(c),
        }
    }
    Ok(parts)
}

enum Item {
    Field(Field),
    Constant(Constant),
}

/// Splits a line at its comment: the first `#` outside quotes.
fn split_comment(line: &str) -> (&str, Option<&str>) {
    let mut quote: Option<char> = None;
    for (i, c) in line.char_indices() {
        match (quote, c) {
            (None, '#') => {
                let comment = line[i + 1..].strip_prefix(' ').unwrap_or(&line[i + 1..]);
                return (&line[..i], Some(comment.trim_end()));
            }
            (None, '"' | '\'') => quote = Some(c),
            (Some(q), c) if c == q => quote = None,
            _ => {}
        }
    }
    (line, None)
}

fn parse_item(package: &str, file: &str, line: usize, code: &str, doc: String) -> Result<Item> {
    let err = |reason: String| Error::parse(file, line, reason);
    let (ty_text, rest) = code
        .split_once(char::is_whitespace)
        .ok_or_else(|| err(format!("'{code}' needs a type and a name")))?;
    let rest = rest.trim_start();
    let ty = parse_type(package, ty_text).map_err(err)?;
    let name_end = rest
        .find(|c: char| c.is_whitespace() || c == '=')
        .unwrap_or(rest.len());
    let (name, after) = rest.split_at(name_end);
    let after = after.trim_start();
    if let Some(value) = after.strip_prefix('=') {
        let BaseType::Primitive(prim) = ty.base else {
            return Err(err(format!(
                "constant {name}: constants must be primitive, not '{ty_text}'"
            )));
        };
        if ty.array != Array::Single {
            return Err(err(format!("constant {name}: constants cannot be arrays")));
        }
        check_name(name, true).map_err(err)?;
        let value =
            parse_literal(prim, value.trim()).map_err(|r| err(format!("constant {name}: {r}")))?;
        return Ok(Item::Constant(Constant {
            name: name.to_owned(),
            ty: prim,
            value,
            doc,
        }));
    }
    check_name(name, false).map_err(err)?;
    let default = if after.is_empty() {
        None
    } else {
        Some(parse_default(&ty, after).map_err(|r| err(format!("field {name}: {r}")))?)
    };
    Ok(Item::Field(Field {
        name: name.to_owned(),
        ty,
        default,
        doc,
    }))
}

fn check_name(name: &str, constant: bool) -> std::result::Result<(), String> {
    let mut chars = name.chars();
    let first_ok = chars.next().is_some_and(|c| c.is_ascii_alphabetic());
    let rest_ok = name.chars().all(|c| {
        c == '_'
            || c.is_ascii_digit()
            || if constant {
                c.is_ascii_uppercase()
            } else {
                c.is_ascii_lowercase()
            }
    });
    if first_ok && rest_ok && !name.ends_with('_') && !name.contains("__") {
        Ok(())
    } else if constant {
        Err(format!(
            "'{name}' is not a valid constant name (UPPER_CASE)"
        ))
    } else {
        Err(format!("'{name}' is not a valid field name (lower_case)"))
    }
}

fn parse_type(package: &str, text: &str) -> std::result::Result<FieldType, String> {
    let (base_text, array) = match text.find('[') {
        None => (text, Array::Single),
        Some(i) => {
            let inner = text[i + 1..]
                .strip_suffix(']')
                .ok_or_else(|| format!("'{text}': unclosed '['"))?;
            let array = if inner.is_empty() {
                Array::Unbounded
            } else if let Some(n) = inner.strip_prefix("<=") {
                Array::Bounded(parse_size(text, n)?)
            } else {
                Array::Fixed(parse_size(text, inner)?)
            };
            (&text[..i], array)
        }
    };
    let base = if let Some(n) = base_text.strip_prefix("string<=") {
        BaseType::BoundedString(parse_size(text, n)?)
    } else if base_text == "wstring" || base_text.starts_with("wstring<=") {
        return Err(format!("'{text}': wstring is not supported"));
    } else if let Some(p) = Primitive::from_name(base_text) {
        BaseType::Primitive(p)
    } else {
        let (pkg, name) = match base_text.split_once('/') {
            Some((pkg, name)) => (pkg, name),
            None => (package, base_text),
        };
        let pkg_ok = !pkg.is_empty()
            && pkg
                .chars()
                .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_');
        let name_ok = name.chars().next().is_some_and(|c| c.is_ascii_uppercase())
            && name.chars().all(|c| c.is_ascii_alphanumeric());
        if !pkg_ok || !name_ok {
            return Err(format!("'{text}' is not a known type"));
        }
        BaseType::Named(TypeRef {
            package: pkg.to_owned(),
            name: name.to_owned(),
        })
    };
    Ok(FieldType { base, array })
}

fn parse_size(text: &str, n: &str) -> std::result::Result<usize, String> {
    match n.parse::<usize>() {
        Ok(v) if v > 0 => Ok(v),
        _ => Err(format!("'{text}': '{n}' is not a positive size")),
    }
}

fn parse_default(ty: &FieldType, text: &str) -> std::result::Result<Literal, String> {
    let prim = match &ty.base {
        BaseType::Primitive(p) => *p,
        BaseType::BoundedString(_) => Primitive::String,
        BaseType::Named(t) => return Err(format!("a field of type {t} cannot have a default")),
    };
    let lit = match ty.array {
        Array::Single => parse_literal(prim, text)?,
        array => {
            let inner = text
                .strip_prefix('[')
                .and_then(|t| t.strip_suffix(']'))
                .ok_or_else(|| format!("array default '{text}' must be '[a, b, ...]'"))?;
            let items = if inner.trim().is_empty() {
                Vec::new()
            } else {
                split_items(inner)
                    .into_iter()
                    .map(|s| parse_literal(prim, s.trim()))
                    .collect::<std::result::Result<Vec<_>, _>>()?
            };
            let (ok, allowed) = match array {
                Array::Fixed(n) => (items.len() == n, format!("exactly {n}")),
                Array::Bounded(n) => (items.len() <= n, format!("at most {n}")),
                _ => (true, String::new()),
            };
            if !ok {
                return Err(format!(
                    "array default has {} values, the type allows {allowed}",
                    items.len()
                ));
            }
            Literal::Array(items)
        }
    };
    if let (BaseType::BoundedString(bound), Literal::Str(s)) = (&ty.base, &lit)
        && s.chars().count() > *bound
    {
        return Err(format!("default '{s}' is longer than {bound}"));
    }
    Ok(lit)
}

/// Splits `a, "b,c", d` at the commas outside quotes.
fn split_items(text: &str) -> Vec<&str> {
    let mut out = Vec::new();
    let mut quote: Option<char> = None;
    let mut start = 0;
    for (i, c) in text.char_indices() {
        match (quote, c) {
            (None, ',') => {
                out.push(&text[start..i]);
                start = i + 1;
            }
            (None, '"' | '\'') => quote = Some(c),
            (Some(q), c) if c == q => quote = None,
            _ => {}
        }
    }
    out.push(&text[start..]);
    out
}

fn parse_literal(prim: Primitive, text: &str) -> std::result::Result<Literal, String> {
    let bad = || format!("'{text}' is not a valid {} value", prim.name());
    match prim {
        Primitive::Bool => match text {
            "true" | "True" | "1" => Ok(Literal::Bool(true)),
            "false" | "False" | "0" => Ok(Literal::Bool(false)),
            _ => Err(bad()),
        },
        Primitive::Float32 | Primitive::Float64 => {
            let v: f64 = text.parse().map_err(|_| bad())?;
            if v.is_finite() {
                Ok(Literal::Float(v))
            } else {
                Err(bad())
            }
        }
        Primitive::String => {
            let unquoted = ['"', '\'']
                .iter()
                .find_map(|q| text.strip_prefix(*q).and_then(|t| t.strip_suffix(*q)))
                .unwrap_or(text);
            Ok(Literal::Str(unquoted.to_owned()))
        }
        _ => {
            let (lo, hi) = prim.int_range().ok_or_else(bad)?;
            let v: i128 = text.parse().map_err(|_| bad())?;
            if (lo..=hi).contains(&v) {
                Ok(Literal::Int(v))
            } else {
                Err(format!(
                    "{v} is out of range for {} ({lo}..={hi})",
                    prim.name()
                ))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ErrorKind;

    fn field_names(spec: &MsgSpec) -> Vec<&str> {
        spec.fields.iter().map(|f| f.name.as_str()).collect()
    }

    #[test]
    fn parses_fields_constants_defaults_and_docs() {
        let text = "# A test message.\n\n\
                    uint8 MODE_A=1 # first mode\n\
                    # the header\n\
                    std_msgs/Header header\n\
                    Pose pose\n\
                    float64[36] covariance\n\
                    string<=8[<=3] names\n\
                    float64 w 1\n\
                    int32[] xs [1, -2]\n\
                    string s \"a, # b\"\n";
        let spec = parse_msg("geometry_msgs", "Test", text).unwrap();
        assert_eq!(spec.doc, "A test message.");
        assert_eq!(spec.type_name(), "geometry_msgs/msg/Test");
        assert_eq!(
            field_names(&spec),
            ["header", "pose", "covariance", "names", "w", "xs", "s"]
        );
        assert_eq!(spec.constants[0].name, "MODE_A");
        assert_eq!(spec.constants[0].value, Literal::Int(1));
        assert_eq!(spec.constants[0].doc, "first mode");
        assert_eq!(spec.fields[0].doc, "the header");
        assert_eq!(
            spec.fields[1].ty.base,
            BaseType::Named(TypeRef {
                package: "geometry_msgs".into(),
                name: "Pose".into()
            })
        );
        assert_eq!(spec.fields[2].ty.array, Array::Fixed(36));
        assert_eq!(spec.fields[3].ty.base, BaseType::BoundedString(8));
        assert_eq!(spec.fields[3].ty.array, Array::Bounded(3));
        assert_eq!(spec.fields[4].default, Some(Literal::Float(1.0)));
        assert_eq!(
            spec.fields[5].default,
            Some(Literal::Array(vec![Literal::Int(1), Literal::Int(-2)]))
        );
        assert_eq!(spec.fields[6].default, Some(Literal::Str("a, # b".into())));
        assert_eq!(spec.dependencies().len(), 2);
    }

    #[test]
    fn parses_a_service_and_fills_empty_requests() {
        let (req, resp) =
            parse_srv("std_srvs", "Trigger", "---\nbool success\nstring message\n").unwrap();
        assert_eq!(req.type_name(), "std_srvs/srv/Trigger_Request");
        assert!(req.fields.is_empty());
        assert_eq!(req.wire_fields()[0].name, EMPTY_STRUCT_FIELD);
        assert_eq!(field_names(&resp), ["success", "message"]);
    }

    fn parse_error(text: &str) -> String {
        let e = parse_msg("p", "T", text).unwrap_err();
        assert_eq!(e.kind(), ErrorKind::Parse);
        e.to_string()
    }

    #[test]
    fn bad_inputs_name_the_file_and_line() {
        let cases = [
            ("float64 x\nfloat65 y\n", "p/msg/T:2", "float65"),
            ("float64\n", "p/msg/T:1", "needs a type and a name"),
            ("float64 X\n", "p/msg/T:1", "not a valid field name"),
            ("int32 lower=1\n", "p/msg/T:1", "not a valid constant name"),
            ("uint8 A=256\n", "p/msg/T:1", "out of range"),
            ("bool b maybe\n", "p/msg/T:1", "not a valid bool"),
            ("float64 x\nfloat64 x\n", "p/msg/T:2", "declared twice"),
            ("float64[0] x\n", "p/msg/T:1", "not a positive size"),
            ("float64[3 x\n", "p/msg/T:1", "unclosed"),
            ("wstring w\n", "p/msg/T:1", "wstring"),
            ("Pose p 3\n", "p/msg/T:1", "cannot have a default"),
            ("Pose P=3\n", "p/msg/T:1", "must be primitive"),
            ("int32[] A=3\n", "p/msg/T:1", "cannot be arrays"),
            ("int32[2] a [1]\n", "p/msg/T:1", "1 values"),
            ("int32[] a 1\n", "p/msg/T:1", "must be '[a, b, ...]'"),
            ("float64 x nan\n", "p/msg/T:1", "not a valid float64"),
            ("string<=2 s \"abc\"\n", "p/msg/T:1", "longer than 2"),
            ("bad/type/x y\n", "p/msg/T:1", "not a known type"),
            ("float64 x\n---\nfloat64 y\n", "p/msg/T:2", "'---'"),
        ];
        for (text, at, what) in cases {
            let msg = parse_error(text);
            assert!(msg.contains(at), "{text:?}: {msg}");
            assert!(msg.contains(what), "{text:?}: {msg}");
        }
    }

    #[test]
    fn a_service_needs_one_separator() {
        let e = parse_srv("p", "S", "bool a\n").unwrap_err();
        assert!(e.to_string().contains("p/srv/S"), "{e}");
        assert!(e.to_string().contains("found 0"), "{e}");
        let e = parse_srv("p", "S", "---\n---\n").unwrap_err();
        assert!(e.to_string().contains("found 2"), "{e}");
    }

    #[test]
    fn parses_an_action_into_goal_result_and_feedback() {
        let [goal, result, feedback] = parse_action(
            "p",
            "Grasp",
            "uint32 n\n---\nbool ok\n---\n# per step\nfloat64 x\n",
        )
        .unwrap();
        assert_eq!(goal.type_name(), "p/action/Grasp_Goal");
        assert_eq!(result.type_name(), "p/action/Grasp_Result");
        assert_eq!(feedback.type_name(), "p/action/Grasp_Feedback");
        assert_eq!(field_names(&goal), ["n"]);
        assert_eq!(field_names(&result), ["ok"]);
        assert_eq!(field_names(&feedback), ["x"]);
    }

    #[test]
    fn an_action_needs_two_separators() {
        for (text, found) in [("bool a\n", 0), ("---\n", 1), ("---\n---\n---\n", 3)] {
            let e = parse_action("p", "A", text).unwrap_err();
            assert!(e.to_string().contains("p/action/A"), "{e}");
            assert!(
                e.to_string()
                    .contains(&format!("2 '---' lines, found {found}")),
                "{e}"
            );
        }
    }
}

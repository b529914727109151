//! Every generated type mirrors its `.msg` field for field: names, order and types.
//!
//! The Rust side is read through serde (a recording `Deserializer` sees exactly the fields the
//! derive produced), the `.msg` side by parsing the files on disk, so neither depends on the code
//! generator being right.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::de::{self, DeserializeSeed, Deserializer, SeqAccess, Visitor};
use wrt_msgs::idl::{self, Array, BaseType, MsgSpec};
use wrt_msgs::{RosType, for_each_type};

/// The shape of a type as serde sees it.
#[derive(Debug, Clone, PartialEq)]
enum Shape {
    Prim(&'static str),
    Str,
    Seq(Box<Shape>),
    Array(usize, Box<Shape>),
    Struct(String, Vec<(String, Shape)>),
}

#[derive(Debug)]
struct RecError(String);
impl std::fmt::Display for RecError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}
impl std::error::Error for RecError {}
impl de::Error for RecError {
    fn custom<T: std::fmt::Display>(msg: T) -> Self {
        RecError(msg.to_string())
    }
}

/// Pushes the shape of what is deserialised through it onto `out`.
struct Recorder<'a> {
    out: &'a mut Vec<Shape>,
}

macro_rules! prim {
    ($($method:ident $visit:ident $name:literal $zero:expr),*) => {$(
        fn $method<V: Visitor<'de>>(self, v: V) -> Result<V::Value, RecError> {
            self.out.push(Shape::Prim($name));
            v.$visit($zero)
        }
    )*};
}

impl<'de> Deserializer<'de> for Recorder<'_> {
    type Error = RecError;

    prim!(deserialize_bool visit_bool "bool" false, deserialize_u8 visit_u8 "u8" 0,
          deserialize_u16 visit_u16 "u16" 0, deserialize_u32 visit_u32 "u32" 0,
          deserialize_u64 visit_u64 "u64" 0, deserialize_i8 visit_i8 "i8" 0,
          deserialize_i16 visit_i16 "i16" 0, deserialize_i32 visit_i32 "i32" 0,
          deserialize_i64 visit_i64 "i64" 0, deserialize_f32 visit_f32 "f32" 0.0,
          deserialize_f64 visit_f64 "f64" 0.0);

    fn deserialize_str<V: Visitor<'de>>(self, v: V) -> Result<V::Value, RecError> {
        self.out.push(Shape::Str);
        v.visit_string(String::new())
    }
    fn deserialize_string<V: Visitor<'de>>(self, v: V) -> Result<V::Value, RecError> {
        self.deserialize_str(v)
    }
    fn deserialize_seq<V: Visitor<'de>>(self, v: V) -> Result<V::Value, RecError> {
        let mut inner = Vec::new();
        let value = v.visit_seq(Elements {
            out: &mut inner,
            left: 1,
        })?;
        self.out.push(Shape::Seq(Box::new(single(inner)?)));
        Ok(value)
    }
    fn deserialize_tuple<V: Visitor<'de>>(self, len: usize, v: V) -> Result<V::Value, RecError> {
        let mut inner = Vec::new();
        let value = v.visit_seq(Elements {
            out: &mut inner,
            left: len,
        })?;
        let first = inner
            .first()
            .cloned()
            .ok_or_else(|| RecError("empty tuple".into()))?;
        if inner.iter().any(|s| *s != first) {
            return Err(RecError("tuple elements of different shapes".into()));
        }
        self.out.push(Shape::Array(len, Box::new(first)));
        Ok(value)
    }
    fn deserialize_struct<V: Visitor<'de>>(
        self,
        name: &'static str,
        fields: &'static [&'static str],
        v: V,
    ) -> Result<V::Value, RecError> {
        let mut inner = Vec::new();
        let value = v.visit_seq(Elements {
            out: &mut inner,
            left: fields.len(),
        })?;
        if inner.len() != fields.len() {
            return Err(RecError(format!(
                "{name}: {} shapes for {} fields",
                inner.len(),
                fields.len()
            )));
        }
        let named = fields.iter().map(|f| (*f).to_owned()).zip(inner).collect();
        self.out.push(Shape::Struct(name.to_owned(), named));
        Ok(value)
    }
    fn deserialize_any<V: Visitor<'de>>(self, _v: V) -> Result<V::Value, RecError> {
        Err(RecError(
            "deserialize_any: not a CDR-expressible type".into(),
        ))
    }
    serde::forward_to_deserialize_any! {
        char bytes byte_buf option unit unit_struct newtype_struct tuple_struct map enum
        identifier ignored_any
    }
}

fn single(mut v: Vec<Shape>) -> Result<Shape, RecError> {
    if v.len() == 1 {
        Ok(v.remove(0))
    } else {
        Err(RecError(format!("expected one shape, got {}", v.len())))
    }
}

struct Elements<'a> {
    out: &'a mut Vec<Shape>,
    left: usize,
}

impl<'de> SeqAccess<'de> for Elements<'_> {
    type Error = RecError;
    fn next_element_seed<S: DeserializeSeed<'de>>(
        &mut self,
        seed: S,
    ) -> Result<Option<S::Value>, RecError> {
        if self.left == 0 {
            return Ok(None);
        }
        self.left -= 1;
        seed.deserialize(Recorder { out: self.out }).map(Some)
    }
}

fn rust_shape<T: RosType>() -> Shape {
    let mut out = Vec::new();
    T::deserialize(Recorder { out: &mut out }).unwrap_or_else(|e| panic!("{}: {e}", T::TYPE_NAME));
    single(out).unwrap()
}

/// Every interface file under msgs/, parsed: type name -> spec.
fn specs_on_disk() -> BTreeMap<String, MsgSpec> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files: Vec<(String, PathBuf)> = Vec::new();
    for own in ["msg", "action"] {
        for f in std::fs::read_dir(root.join(own)).unwrap() {
            files.push(("wrt_msgs".into(), f.unwrap().path()));
        }
    }
    for pkg in std::fs::read_dir(root.join("std")).unwrap() {
        let pkg = pkg.unwrap().path();
        let name = pkg.file_name().unwrap().to_string_lossy().into_owned();
        for sub in ["msg", "srv", "action"] {
            if let Ok(dir) = std::fs::read_dir(pkg.join(sub)) {
                for f in dir {
                    files.push((name.clone(), f.unwrap().path()));
                }
            }
        }
    }
    let mut specs = BTreeMap::new();
    for (pkg, path) in files {
        let text = std::fs::read_to_string(&path).unwrap();
        let stem = path.file_stem().unwrap().to_string_lossy().into_owned();
        match path.extension().and_then(|e| e.to_str()) {
            Some("msg") => {
                let s = idl::parse_msg(&pkg, &stem, &text).unwrap();
                specs.insert(s.type_name(), s);
            }
            Some("srv") => {
                let (req, resp) = idl::parse_srv(&pkg, &stem, &text).unwrap();
                specs.insert(req.type_name(), req);
                specs.insert(resp.type_name(), resp);
            }
            Some("action") => {
                for part in idl::parse_action(&pkg, &stem, &text).unwrap() {
                    specs.insert(part.type_name(), part);
                }
            }
            other => panic!("{}: unexpected file ({other:?})", path.display()),
        }
    }
    specs
}

fn expected_shape(spec: &MsgSpec, specs: &BTreeMap<String, MsgSpec>) -> Shape {
    let fields = spec
        .wire_fields()
        .into_iter()
        .map(|f| {
            let elem = match &f.ty.base {
                BaseType::Primitive(idl::Primitive::String) | BaseType::BoundedString(_) => {
                    Shape::Str
                }
                BaseType::Primitive(p) => Shape::Prim(p.rust_type()),
                BaseType::Named(t) => expected_shape(&specs[&t.to_string()], specs),
            };
            let shape = match f.ty.array {
                Array::Single => elem,
                Array::Fixed(n) => Shape::Array(n, Box::new(elem)),
                Array::Bounded(_) | Array::Unbounded => Shape::Seq(Box::new(elem)),
            };
            (f.name, shape)
        })
        .collect();
    Shape::Struct(spec.name.replace('_', ""), fields)
}

#[test]
fn every_type_mirrors_its_msg_file() {
    let specs = specs_on_disk();
    let mut seen = Vec::new();
    macro_rules! check {
        ($t:ty) => {{
            let name = <$t as RosType>::TYPE_NAME;
            let spec = specs
                .get(name)
                .unwrap_or_else(|| panic!("{name}: no interface file"));
            assert_eq!(rust_shape::<$t>(), expected_shape(spec, &specs), "{name}");
            seen.push(name.to_owned());
        }};
    }
    for_each_type!(check);
    let on_disk: Vec<String> = specs.keys().cloned().collect();
    assert_eq!(
        seen, on_disk,
        "every interface file has exactly one Rust type"
    );
}

#[test]
fn constants_and_defaults_follow_the_msg_files() {
    use wrt_msgs::geometry_msgs::Quaternion;
    use wrt_msgs::msg::{ContactObservation, ExecutionStatus};
    use wrt_msgs::visualization_msgs::Marker;
    let specs = specs_on_disk();
    let value_of = |ty: &str, name: &str| {
        specs[ty]
            .constants
            .iter()
            .find(|c| c.name == name)
            .unwrap()
            .value
            .clone()
    };
    let int = |ty: &str, name: &str| match value_of(ty, name) {
        idl::Literal::Int(v) => v,
        other => panic!("{ty} {name}: {other:?}"),
    };
    let co = "wrt_msgs/msg/ContactObservation";
    assert_eq!(
        i128::from(ContactObservation::OUTCOME_CONTACT),
        int(co, "OUTCOME_CONTACT")
    );
    assert_eq!(
        i128::from(ContactObservation::OUTCOME_COMPLETED),
        int(co, "OUTCOME_COMPLETED")
    );
    assert_eq!(
        i128::from(ContactObservation::OUTCOME_FAILED),
        int(co, "OUTCOME_FAILED")
    );
    assert_eq!(
        i128::from(ContactObservation::OUTCOME_INFEASIBLE),
        int(co, "OUTCOME_INFEASIBLE")
    );
    let es = "wrt_msgs/msg/ExecutionStatus";
    assert_eq!(i128::from(ExecutionStatus::MODE_GOAL), int(es, "MODE_GOAL"));
    assert_eq!(
        i128::from(ExecutionStatus::MODE_INFORMATION),
        int(es, "MODE_INFORMATION")
    );
    let mk = "visualization_msgs/msg/Marker";
    assert_eq!(i128::from(Marker::DELETEALL), int(mk, "DELETEALL"));
    assert_eq!(i128::from(Marker::TRIANGLE_LIST), int(mk, "TRIANGLE_LIST"));
    let q = Quaternion::default();
    let defaults: Vec<_> = specs["geometry_msgs/msg/Quaternion"]
        .fields
        .iter()
        .map(|f| f.default.clone())
        .collect();
    let f = |v: f64| Some(idl::Literal::Float(v));
    assert_eq!(defaults, [f(q.x), f(q.y), f(q.z), f(q.w)]);
    assert_eq!(q.w, 1.0);
}

//! Generates the Rust types from the `.msg` / `.srv` files, so those files stay the single
//! source of truth: `msg/` (this package, `wrt_msgs`) and `std/<package>/{msg,srv}/` (the
//! standard ROS 2 interfaces the project uses, as text).

#![warn(missing_docs)]

#[allow(dead_code)]
#[path = "src/error.rs"]
mod error;
#[allow(dead_code)]
#[path = "src/idl.rs"]
mod idl;
#[allow(dead_code)]
#[path = "src/type_hash.rs"]
mod type_hash;

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use idl::{Array, BaseType, Literal, MsgSpec, Primitive, TypeRef};

/// This package's name; its types live in the crate's `msg` module.
const OWN_PACKAGE: &str = "wrt_msgs";
/// The rosbag2 separator between a schema's nested definitions.
const SCHEMA_RULE: &str =
    "================================================================================";

/// One parsed type with the text it came from.
struct Entry {
    spec: MsgSpec,
    text: String,
}

fn main() {
    if let Err(e) = run() {
        eprintln!("wrt_msgs build: {e}");
        std::process::exit(1);
    }
}

fn run() -> Result<(), String> {
    let root = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").map_err(|e| e.to_string())?);
    println!("cargo:rerun-if-changed=msg");
    println!("cargo:rerun-if-changed=action");
    println!("cargo:rerun-if-changed=std");
    println!("cargo:rerun-if-changed=src/idl.rs");
    println!("cargo:rerun-if-changed=src/error.rs");
    println!("cargo:rerun-if-changed=src/type_hash.rs");

    let mut entries: BTreeMap<String, Entry> = BTreeMap::new();
    let mut services: Vec<(String, String)> = Vec::new();
    let mut actions: Vec<(String, String)> = Vec::new();
    let mut sources: Vec<(String, PathBuf)> = vec![
        (OWN_PACKAGE.to_owned(), root.join("msg")),
        (OWN_PACKAGE.to_owned(), root.join("action")),
    ];
    for pkg in sorted_dir(&root.join("std"))? {
        let name = file_name(&pkg);
        for interface in ["msg", "srv", "action"] {
            sources.push((name.clone(), pkg.join(interface)));
        }
    }
    for (package, dir) in &sources {
        if !dir.is_dir() {
            continue;
        }
        for path in sorted_dir(dir)? {
            let text =
                std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
            let stem = path
                .file_stem()
                .and_then(|s| s.to_str())
                .ok_or_else(|| format!("{}: bad file name", path.display()))?
                .to_owned();
            match path.extension().and_then(|e| e.to_str()) {
                Some("msg") => {
                    let spec = idl::parse_msg(package, &stem, &text).map_err(|e| e.to_string())?;
                    entries.insert(spec.type_name(), Entry { spec, text });
                }
                Some("srv") => {
                    let (req, resp) =
                        idl::parse_srv(package, &stem, &text).map_err(|e| e.to_string())?;
                    services.push((package.clone(), stem.clone()));
                    for (spec, text) in [req, resp].into_iter().zip(split_parts(&text)) {
                        entries.insert(spec.type_name(), Entry { spec, text });
                    }
                }
                Some("action") => {
                    let specs =
                        idl::parse_action(package, &stem, &text).map_err(|e| e.to_string())?;
                    actions.push((package.clone(), stem.clone()));
                    for (spec, text) in specs.into_iter().zip(split_parts(&text)) {
                        entries.insert(spec.type_name(), Entry { spec, text });
                    }
                }
                _ => {}
            }
        }
    }
    check_references(&entries)?;

    let mut by_package: BTreeMap<String, Vec<&Entry>> = BTreeMap::new();
    for e in entries.values() {
        by_package
            .entry(e.spec.package.clone())
            .or_default()
            .push(e);
    }
    let mut out = String::new();
    for (package, list) in &by_package {
        let module = module_name(package);
        if package == OWN_PACKAGE {
            writeln!(
                out,
                "/// The `{package}` interfaces: this project's own messages."
            )
            .unwrap();
        } else {
            writeln!(
                out,
                "/// The standard `{package}` interfaces the project uses."
            )
            .unwrap();
        }
        writeln!(out, "pub mod {module} {{").unwrap();
        for e in list {
            gen_struct(&mut out, e, &entries)?;
        }
        for (pkg, srv) in services.iter().filter(|(p, _)| p == package) {
            gen_service(&mut out, pkg, srv, &entries)?;
        }
        for (pkg, action) in actions.iter().filter(|(p, _)| p == package) {
            gen_action(&mut out, pkg, action, &entries)?;
        }
        writeln!(out, "}}").unwrap();
    }
    gen_registry(&mut out, &entries, &services, &actions);

    let dest =
        PathBuf::from(std::env::var("OUT_DIR").map_err(|e| e.to_string())?).join("generated.rs");
    std::fs::write(&dest, out).map_err(|e| format!("{}: {e}", dest.display()))
}

fn sorted_dir(dir: &Path) -> Result<Vec<PathBuf>, String> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(|e| format!("{}: {e}", dir.display()))?
        .filter_map(|d| d.ok().map(|d| d.path()))
        .collect();
    v.sort();
    Ok(v)
}

fn file_name(p: &Path) -> String {
    p.file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default()
}

/// The texts of the parts of a `.srv` or `.action`, split at its `---` lines.
fn split_parts(text: &str) -> Vec<String> {
    let mut parts = vec![String::new()];
    for line in text.lines() {
        if line.trim() == "---" {
            parts.push(String::new());
        } else {
            let last = parts.last_mut().expect("starts non-empty");
            last.push_str(line);
            last.push('\n');
        }
    }
    parts
}

fn check_references(entries: &BTreeMap<String, Entry>) -> Result<(), String> {
    for e in entries.values() {
        for f in &e.spec.fields {
            if let BaseType::Named(t) = &f.ty.base
                && !entries.contains_key(&t.to_string())
            {
                return Err(format!(
                    "{}: field {} uses {t}, which has no .msg file in msg/ or std/",
                    e.spec.type_name(),
                    f.name
                ));
            }
        }
    }
    Ok(())
}

fn module_name(package: &str) -> &str {
    if package == OWN_PACKAGE {
        "msg"
    } else {
        package
    }
}

/// The Rust name of a type: `Trigger_Request` becomes `TriggerRequest`.
fn rust_name(spec_name: &str) -> String {
    spec_name.replace('_', "")
}

/// A field name as a Rust identifier: raw only where it is a keyword (`type`).
fn ident(name: &str) -> String {
    const KEYWORDS: &[&str] = &[
        "as", "async", "await", "box", "break", "const", "continue", "crate", "do", "dyn", "else",
        "enum", "extern", "false", "final", "fn", "for", "gen", "if", "impl", "in", "let", "loop",
        "macro", "match", "mod", "move", "mut", "override", "priv", "pub", "ref", "return",
        "static", "struct", "super", "trait", "true", "try", "type", "typeof", "unsafe", "unsized",
        "use", "virtual", "where", "while", "yield", "abstract", "become",
    ];
    if KEYWORDS.contains(&name) {
        format!("r#{name}")
    } else {
        name.to_owned()
    }
}

fn rust_path(t: &TypeRef) -> String {
    format!("crate::{}::{}", module_name(&t.package), rust_name(&t.name))
}

/// The generated code names the string type by its full path: `std_msgs/String` is a struct
/// `String` in the module its fields are generated in.
const RUST_STRING: &str = "::std::string::String";

fn element_type(base: &BaseType) -> String {
    match base {
        BaseType::Primitive(Primitive::String) | BaseType::BoundedString(_) => {
            RUST_STRING.to_owned()
        }
        BaseType::Primitive(p) => p.rust_type().to_owned(),
        BaseType::Named(t) => rust_path(t),
    }
}

fn field_type(f: &idl::Field) -> String {
    let elem = element_type(&f.ty.base);
    match f.ty.array {
        Array::Single => elem,
        Array::Fixed(n) => format!("[{elem}; {n}]"),
        Array::Bounded(_) | Array::Unbounded => format!("Vec<{elem}>"),
    }
}

fn literal(prim: Primitive, lit: &Literal) -> String {
    match lit {
        Literal::Bool(b) => b.to_string(),
        Literal::Int(v) => v.to_string(),
        Literal::Float(v) => {
            let s = format!("{v:?}");
            if prim == Primitive::Float32 {
                format!("{s}_f32")
            } else {
                format!("{s}_f64")
            }
        }
        Literal::Str(s) => format!("{RUST_STRING}::from({s:?})"),
        Literal::Array(items) => items
            .iter()
            .map(|i| literal(prim, i))
            .collect::<Vec<_>>()
            .join(", "),
    }
}

fn default_expr(f: &idl::Field) -> String {
    let prim = match f.ty.base {
        BaseType::Primitive(p) => p,
        _ => Primitive::String,
    };
    match (&f.default, f.ty.array) {
        (Some(lit @ Literal::Array(_)), Array::Fixed(_)) => format!("[{}]", literal(prim, lit)),
        (Some(lit @ Literal::Array(_)), _) => format!("vec![{}]", literal(prim, lit)),
        (Some(lit), _) => literal(prim, lit),
        (None, Array::Fixed(_)) => "::std::array::from_fn(|_| Default::default())".to_owned(),
        (None, _) => "Default::default()".to_owned(),
    }
}

fn doc_lines(out: &mut String, indent: &str, doc: &str) {
    for line in doc.lines() {
        if line.is_empty() {
            writeln!(out, "{indent}///").unwrap();
        } else {
            writeln!(out, "{indent}/// {}", linked_urls(line)).unwrap();
        }
    }
}

/// `line` with each bare `http://` or `https://` URL in angle brackets: a `.msg` comment's URL
/// becomes a rustdoc link rather than a `bare_urls` warning (unique_identifier_msgs/UUID has two).
fn linked_urls(line: &str) -> String {
    line.split(' ')
        .map(|word| {
            if word.starts_with("http://") || word.starts_with("https://") {
                format!("<{word}>")
            } else {
                word.to_owned()
            }
        })
        .collect::<Vec<_>>()
        .join(" ")
}

/// The nested types of `root`, depth first, each once.
fn nested(root: &MsgSpec, entries: &BTreeMap<String, Entry>) -> Vec<String> {
    fn walk(spec: &MsgSpec, entries: &BTreeMap<String, Entry>, out: &mut Vec<String>) {
        for dep in spec.dependencies() {
            let name = dep.to_string();
            if !out.contains(&name) {
                out.push(name.clone());
                walk(&entries[&name].spec, entries, out);
            }
        }
    }
    let mut out = Vec::new();
    walk(root, entries, &mut out);
    out
}

fn schema(e: &Entry, entries: &BTreeMap<String, Entry>) -> String {
    let mut s = e.text.clone();
    for dep in nested(&e.spec, entries) {
        if !s.ends_with('\n') {
            s.push('\n');
        }
        write!(s, "{SCHEMA_RULE}\nMSG: {dep}\n{}", entries[&dep].text).unwrap();
    }
    s
}

/// The parsed definition of `type_name`, for the type hashes' nested types.
fn resolve<'a>(
    entries: &'a BTreeMap<String, Entry>,
    nested_in: &'a str,
) -> impl FnMut(&str) -> Result<MsgSpec, String> + 'a {
    move |name| {
        entries.get(name).map(|e| e.spec.clone()).ok_or_else(|| {
            format!(
                "{nested_in}: its type hash needs {name}, which has no .msg file in msg/ or std/"
            )
        })
    }
}

fn gen_struct(
    out: &mut String,
    e: &Entry,
    entries: &BTreeMap<String, Entry>,
) -> Result<(), String> {
    let spec = &e.spec;
    let name = rust_name(&spec.name);
    let type_name = spec.type_name();
    writeln!(out, "/// `{type_name}`.").unwrap();
    if !spec.doc.is_empty() {
        writeln!(out, "///").unwrap();
        doc_lines(out, "", &spec.doc);
    }
    writeln!(
        out,
        "///\n/// Generated from its `.{}` file; `Default` gives the file's default values.",
        spec.interface
    )
    .unwrap();
    // std derives Default only for arrays up to 32; the .msg defaults need a hand-written impl.
    let derive_default = spec
        .wire_fields()
        .iter()
        .all(|f| f.default.is_none() && !matches!(f.ty.array, Array::Fixed(n) if n > 32));
    let extra = if derive_default { ", Default" } else { "" };
    writeln!(
        out,
        "#[derive(Debug, Clone, PartialEq{extra}, serde::Serialize, serde::Deserialize)]"
    )
    .unwrap();
    writeln!(out, "pub struct {name} {{").unwrap();
    for f in spec.wire_fields() {
        let doc = if f.doc.is_empty() {
            format!("`{}` (`{}`).", f.name, type_text(&f.ty))
        } else {
            f.doc.clone()
        };
        doc_lines(out, "    ", &doc);
        if matches!(f.ty.array, Array::Fixed(_)) {
            writeln!(out, "    #[serde(with = \"serde_big_array::BigArray\")]").unwrap();
        }
        writeln!(out, "    pub {}: {},", ident(&f.name), field_type(&f)).unwrap();
    }
    writeln!(out, "}}").unwrap();

    if !spec.constants.is_empty() {
        writeln!(out, "impl {name} {{").unwrap();
        for c in &spec.constants {
            let doc = if c.doc.is_empty() {
                format!("`{}`.", c.name)
            } else {
                c.doc.clone()
            };
            doc_lines(out, "    ", &doc);
            let (ty, value) = match &c.value {
                Literal::Str(s) => ("&'static str".to_owned(), format!("{s:?}")),
                v => (c.ty.rust_type().to_owned(), literal(c.ty, v)),
            };
            writeln!(out, "    pub const {}: {ty} = {value};", c.name).unwrap();
        }
        writeln!(out, "}}").unwrap();
    }

    if !derive_default {
        writeln!(out, "impl Default for {name} {{").unwrap();
        writeln!(out, "    fn default() -> Self {{\n        Self {{").unwrap();
        for f in spec.wire_fields() {
            writeln!(out, "            {}: {},", ident(&f.name), default_expr(&f)).unwrap();
        }
        writeln!(out, "        }}\n    }}\n}}").unwrap();
    }

    writeln!(out, "impl crate::RosType for {name} {{").unwrap();
    writeln!(out, "    const PACKAGE: &'static str = {:?};", spec.package).unwrap();
    writeln!(
        out,
        "    const INTERFACE: &'static str = {:?};",
        spec.interface
    )
    .unwrap();
    writeln!(out, "    const NAME: &'static str = {:?};", spec.name).unwrap();
    writeln!(out, "    const TYPE_NAME: &'static str = {type_name:?};").unwrap();
    writeln!(out, "    const DEFINITION: &'static str = {:?};", e.text).unwrap();
    writeln!(
        out,
        "    const SCHEMA: &'static str = {:?};",
        schema(e, entries)
    )
    .unwrap();
    let hash = type_hash::TypeDescription::of_msg(spec, resolve(entries, &type_name))?.rihs01();
    writeln!(out, "    const TYPE_HASH: &'static str = {hash:?};").unwrap();
    writeln!(out, "}}").unwrap();
    writeln!(
        out,
        "#[cfg(feature = \"ros2\")]\nimpl ros2_client::Message for {name} {{}}"
    )
    .unwrap();
    Ok(())
}

fn type_text(ty: &idl::FieldType) -> String {
    let base = match &ty.base {
        BaseType::Primitive(p) => p.name().to_owned(),
        BaseType::BoundedString(n) => format!("string<={n}"),
        BaseType::Named(t) => format!("{}/{}", t.package, t.name),
    };
    match ty.array {
        Array::Single => base,
        Array::Fixed(n) => format!("{base}[{n}]"),
        Array::Bounded(n) => format!("{base}[<={n}]"),
        Array::Unbounded => format!("{base}[]"),
    }
}

fn gen_service(
    out: &mut String,
    package: &str,
    srv: &str,
    entries: &BTreeMap<String, Entry>,
) -> Result<(), String> {
    let type_name = format!("{package}/srv/{srv}");
    let half = |h: &str| &entries[&format!("{type_name}_{h}")].spec;
    let hash = type_hash::TypeDescription::of_service(
        half("Request"),
        half("Response"),
        resolve(entries, &type_name),
    )?
    .rihs01();
    writeln!(
        out,
        "/// `{package}/srv/{srv}`: pairs [`{srv}Request`] with [`{srv}Response`]."
    )
    .unwrap();
    writeln!(out, "#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]").unwrap();
    writeln!(out, "pub struct {srv};").unwrap();
    writeln!(out, "impl crate::RosService for {srv} {{").unwrap();
    writeln!(out, "    type Request = {srv}Request;").unwrap();
    writeln!(out, "    type Response = {srv}Response;").unwrap();
    writeln!(out, "    const PACKAGE: &'static str = {package:?};").unwrap();
    writeln!(out, "    const NAME: &'static str = {srv:?};").unwrap();
    writeln!(
        out,
        "    const TYPE_NAME: &'static str = \"{package}/srv/{srv}\";"
    )
    .unwrap();
    writeln!(out, "    const TYPE_HASH: &'static str = {hash:?};").unwrap();
    writeln!(out, "}}").unwrap();
    Ok(())
}

fn gen_action(
    out: &mut String,
    package: &str,
    action: &str,
    entries: &BTreeMap<String, Entry>,
) -> Result<(), String> {
    let type_name = format!("{package}/action/{action}");
    let part = |p: &str| &entries[&format!("{type_name}_{p}")].spec;
    let parts = type_hash::TypeDescription::of_action(
        part("Goal"),
        part("Result"),
        part("Feedback"),
        resolve(entries, &type_name),
    )?;
    writeln!(
        out,
        "/// `{package}/action/{action}`: pairs [`{action}Goal`], [`{action}Result`] and [`{action}Feedback`]."
    )
    .unwrap();
    writeln!(out, "#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]").unwrap();
    writeln!(out, "pub struct {action};").unwrap();
    writeln!(out, "impl crate::RosAction for {action} {{").unwrap();
    writeln!(out, "    type Goal = {action}Goal;").unwrap();
    writeln!(out, "    type Result = {action}Result;").unwrap();
    writeln!(out, "    type Feedback = {action}Feedback;").unwrap();
    writeln!(out, "    const PACKAGE: &'static str = {package:?};").unwrap();
    writeln!(out, "    const NAME: &'static str = {action:?};").unwrap();
    writeln!(
        out,
        "    const TYPE_NAME: &'static str = \"{package}/action/{action}\";"
    )
    .unwrap();
    writeln!(
        out,
        "    const TYPE_HASHES: crate::ActionTypeHashes = crate::ActionTypeHashes {{"
    )
    .unwrap();
    for (field, d) in [
        ("send_goal_request", &parts.send_goal_request),
        ("send_goal_response", &parts.send_goal_response),
        ("get_result_request", &parts.get_result_request),
        ("get_result_response", &parts.get_result_response),
        ("feedback_message", &parts.feedback_message),
    ] {
        writeln!(out, "        {field}: {:?},", d.rihs01()).unwrap();
    }
    writeln!(out, "    }};").unwrap();
    writeln!(out, "}}").unwrap();
    Ok(())
}

fn gen_registry(
    out: &mut String,
    entries: &BTreeMap<String, Entry>,
    services: &[(String, String)],
    actions: &[(String, String)],
) {
    let paths: Vec<String> = entries
        .values()
        .map(|e| {
            format!(
                "$crate::{}::{}",
                module_name(&e.spec.package),
                rust_name(&e.spec.name)
            )
        })
        .collect();
    writeln!(
        out,
        "/// Calls `$m!(Type)` once for every type of this crate (messages and service halves),"
    )
    .unwrap();
    writeln!(
        out,
        "/// in type-name order: for code that must treat them all alike (registries, tests)."
    )
    .unwrap();
    writeln!(
        out,
        "///\n/// # Example\n/// ```\n/// let mut names = Vec::new();"
    )
    .unwrap();
    writeln!(out, "/// macro_rules! push {{ ($t:ty) => {{ names.push(<$t as wrt_msgs::RosType>::TYPE_NAME); }}; }}").unwrap();
    writeln!(out, "/// wrt_msgs::for_each_type!(push);\n/// assert!(names.contains(&\"std_msgs/msg/Header\"));\n/// ```").unwrap();
    writeln!(out, "#[macro_export]\nmacro_rules! for_each_type {{").unwrap();
    writeln!(out, "    ($m:ident) => {{").unwrap();
    for p in &paths {
        writeln!(out, "        $m!({p});").unwrap();
    }
    writeln!(out, "    }};\n}}").unwrap();

    let types: Vec<String> = paths.iter().map(|p| p.replace("$crate", "crate")).collect();
    write_table(
        out,
        "Every type of this crate, in type-name order, for lookups by name (bag schemas).",
        "TYPES: &[TypeEntry]",
        &types,
        |p| {
            format!(
                "TypeEntry {{ type_name: <{p} as RosType>::TYPE_NAME, definition: <{p} as RosType>::DEFINITION, schema: <{p} as RosType>::SCHEMA, type_hash: <{p} as RosType>::TYPE_HASH }}"
            )
        },
    );
    write_table(
        out,
        "Every service type of this crate, in type-name order, for lookups by name.",
        "SERVICES: &[ServiceEntry]",
        &sorted_paths(services),
        |p| {
            format!(
                "ServiceEntry {{ type_name: <{p} as RosService>::TYPE_NAME, type_hash: <{p} as RosService>::TYPE_HASH }}"
            )
        },
    );
    write_table(
        out,
        "Every action type of this crate, in type-name order, for lookups by name.",
        "ACTIONS: &[ActionEntry]",
        &sorted_paths(actions),
        |p| {
            format!(
                "ActionEntry {{ type_name: <{p} as RosAction>::TYPE_NAME, type_hashes: <{p} as RosAction>::TYPE_HASHES }}"
            )
        },
    );
}

/// The Rust paths of `(package, type)` pairs, in the pairs' order once sorted.
fn sorted_paths(items: &[(String, String)]) -> Vec<String> {
    let mut items = items.to_vec();
    items.sort();
    items
        .iter()
        .map(|(pkg, name)| format!("crate::{}::{name}", module_name(pkg)))
        .collect()
}

/// A `pub static` table documented `doc`, declared `decl`, with the entry `entry(path)` of each
/// of `paths` in their order.
fn write_table(
    out: &mut String,
    doc: &str,
    decl: &str,
    paths: &[String],
    entry: impl Fn(&str) -> String,
) {
    writeln!(out, "/// {doc}").unwrap();
    writeln!(out, "pub static {decl} = &[").unwrap();
    for p in paths {
        writeln!(out, "    {},", entry(p)).unwrap();
    }
    writeln!(out, "];").unwrap();
}

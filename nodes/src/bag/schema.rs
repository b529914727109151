//! Message definitions by type name, and the rosbag2 `ros2msg` schemas built from them.
//!
//! A bag stores, per type, the type's `.msg` text followed by every nested type's text (a line
//! of 80 `=`, a line `MSG: pkg/msg/Dep`, the text), so a reader can decode it without having the
//! package installed. The recorder never decodes a message, so any type can be recorded once its
//! definition (and those of its nested types) is known: from `wrt_msgs` (the project's types
//! and the standard ones it mirrors), from the few extra ones this crate ships
//! (`nodes/msg/`), or from folders of `.msg` files laid out as `<pkg>/msg/<Type>.msg` (a ROS
//! install's `share/` folder is one).

use std::collections::BTreeMap;
use std::path::Path;

use wrt_msgs::idl::{self, Array, BaseType, MsgSpec, TypeRef};
use wrt_msgs::type_hash::TypeDescription;

use crate::{Error, Result};

/// The line between a schema's definitions: exactly 80 `=`.
pub const SCHEMA_RULE: &str =
    "================================================================================";

/// Definitions this crate ships for types `wrt_msgs` has no struct for but the node set's graph
/// carries (`/rosout`) or tests publish.
const SHIPPED: &[(&str, &str)] = &[
    (
        "rcl_interfaces/msg/Log",
        include_str!("../../msg/rcl_interfaces/msg/Log.msg"),
    ),
    (
        "std_msgs/msg/String",
        include_str!("../../msg/std_msgs/msg/String.msg"),
    ),
];

/// What [`Definitions::add_dir`] did.
#[derive(Debug, Default)]
pub struct AddedDefinitions {
    /// Definitions added.
    pub added: usize,
    /// `.msg` files that did not parse, each error naming its file.
    pub skipped: Vec<Error>,
}

/// The known `.msg` definitions, by type name (`pkg/msg/Type`).
///
/// `wrt_msgs`' own definitions always win over added ones of the same name, so the project's
/// types have one source of truth.
#[derive(Debug, Clone)]
pub struct Definitions {
    extra: BTreeMap<String, String>,
}

impl Default for Definitions {
    fn default() -> Self {
        Self::new()
    }
}

impl Definitions {
    /// The built-in set: every `wrt_msgs` type plus the definitions this crate ships.
    pub fn new() -> Self {
        let extra = SHIPPED
            .iter()
            .map(|(n, t)| ((*n).to_owned(), (*t).to_owned()))
            .collect();
        Self { extra }
    }

    /// Adds (or replaces) the definition of `type_name` with the `.msg` text `text`.
    ///
    /// # Errors
    /// [`ErrorKind::Invalid`](crate::ErrorKind::Invalid) when `type_name` is not `pkg/msg/Type`
    /// or the text does not parse as a `.msg` (the message names the type and line).
    pub fn add(&mut self, type_name: &str, text: &str) -> Result<()> {
        let (pkg, name) = split_type_name(type_name)?;
        idl::parse_msg(pkg, name, text).map_err(|e| Error::invalid(type_name, e))?;
        self.extra.insert(type_name.to_owned(), text.to_owned());
        Ok(())
    }

    /// Adds every `<dir>/<pkg>/msg/<Type>.msg` file that parses.
    ///
    /// Other files and folders are ignored, so a ROS install's `share/` folder works as is. A
    /// `.msg` file that does not parse (e.g. one using `wstring`, which the parser refuses) is
    /// skipped and reported in [`AddedDefinitions::skipped`], so one odd package does not stop
    /// the others from being recorded.
    ///
    /// # Errors
    /// [`ErrorKind::Io`](crate::ErrorKind::Io) when `dir` or a `.msg` file cannot be read.
    pub fn add_dir(&mut self, dir: &Path) -> Result<AddedDefinitions> {
        let mut report = AddedDefinitions::default();
        let packages = std::fs::read_dir(dir).map_err(|e| Error::io(dir, e))?;
        for pkg in packages {
            let pkg = pkg.map_err(|e| Error::io(dir, e))?;
            let msg_dir = pkg.path().join("msg");
            if !msg_dir.is_dir() {
                continue;
            }
            let Some(pkg_name) = pkg.file_name().to_str().map(str::to_owned) else {
                continue;
            };
            for f in std::fs::read_dir(&msg_dir).map_err(|e| Error::io(&msg_dir, e))? {
                let path = f.map_err(|e| Error::io(&msg_dir, e))?.path();
                if path.extension().and_then(|e| e.to_str()) != Some("msg") {
                    continue;
                }
                let Some(stem) = path.file_stem().and_then(|s| s.to_str()) else {
                    continue;
                };
                let text = std::fs::read_to_string(&path).map_err(|e| Error::io(&path, e))?;
                match self.add(&format!("{pkg_name}/msg/{stem}"), &text) {
                    Ok(()) => report.added += 1,
                    Err(e) => report
                        .skipped
                        .push(Error::invalid(path.display().to_string(), e)),
                }
            }
        }
        Ok(report)
    }

    /// The `.msg` text of `type_name`, if known.
    pub fn definition(&self, type_name: &str) -> Option<&str> {
        wrt_msgs::type_entry(type_name)
            .map(|e| e.definition)
            .or_else(|| self.extra.get(type_name).map(String::as_str))
    }

    /// The rosbag2 `ros2msg` schema of `type_name`: its definition, then each nested type's
    /// (depth first, each once), separated by [`SCHEMA_RULE`] and `MSG:` lines.
    ///
    /// # Errors
    /// [`ErrorKind::UnknownType`](crate::ErrorKind::UnknownType) naming the type (and the type
    /// that nests it) when a definition is missing; `Invalid` when one does not parse.
    pub fn schema(&self, type_name: &str) -> Result<String> {
        if let Some(e) = wrt_msgs::type_entry(type_name) {
            return Ok(e.schema.to_owned());
        }
        let root = self.spec(type_name, "")?;
        let mut order: Vec<String> = Vec::new();
        self.nested(&root, &mut order)?;
        let mut s = self.definition(type_name).unwrap_or_default().to_owned();
        for dep in order {
            if !s.ends_with('\n') {
                s.push('\n');
            }
            let text = self.definition(&dep).unwrap_or_default();
            s.push_str(&format!("{SCHEMA_RULE}\nMSG: {dep}\n{text}"));
        }
        Ok(s)
    }

    /// The RIHS01 type hash of `type_name` (REP 2011), as rosidl computes it from the same
    /// definitions [`Definitions::schema`] uses: `wrt_msgs`' precomputed
    /// [`TYPE_HASH`](wrt_msgs::RosType::TYPE_HASH) for its types, else
    /// [`wrt_msgs::type_hash`](mod@wrt_msgs::type_hash) over the added definitions, so a type loaded from a folder gets
    /// its hash with no code of its own.
    ///
    /// # Errors
    /// As [`Definitions::schema`]: a type whose definition, or a nested type's, is missing
    /// has no hash.
    pub fn type_hash(&self, type_name: &str) -> Result<String> {
        if let Some(e) = wrt_msgs::type_entry(type_name) {
            return Ok(e.type_hash.to_owned());
        }
        let root = self.spec(type_name, "")?;
        let description = TypeDescription::of_msg(&root, |dep| self.spec(dep, type_name))?;
        Ok(description.rihs01())
    }

    /// Whether messages of `type_name` start with a `std_msgs/Header` (their publish time is
    /// then the header stamp).
    ///
    /// # Errors
    /// As [`Definitions::schema`] for the type itself.
    pub fn starts_with_header(&self, type_name: &str) -> Result<bool> {
        let spec = self.spec(type_name, "")?;
        Ok(spec.fields.first().is_some_and(|f| {
            f.ty.array == Array::Single
                && f.ty.base
                    == BaseType::Named(TypeRef {
                        package: "std_msgs".into(),
                        name: "Header".into(),
                    })
        }))
    }

    fn spec(&self, type_name: &str, nested_in: &str) -> Result<MsgSpec> {
        let (pkg, name) = split_type_name(type_name)?;
        let context = if nested_in.is_empty() {
            String::new()
        } else {
            format!(" (nested in {nested_in}); add its .msg with --definitions")
        };
        let text = self
            .definition(type_name)
            .ok_or_else(|| Error::unknown_type(type_name, context))?;
        idl::parse_msg(pkg, name, text).map_err(|e| Error::invalid(type_name, e))
    }

    fn nested(&self, spec: &MsgSpec, out: &mut Vec<String>) -> Result<()> {
        for dep in spec.dependencies() {
            let dep = dep.to_string();
            if !out.contains(&dep) {
                out.push(dep.clone());
                let dep_spec = self.spec(&dep, &spec.type_name())?;
                self.nested(&dep_spec, out)?;
            }
        }
        Ok(())
    }
}

/// `pkg/msg/Type` into (`pkg`, `Type`).
///
/// # Errors
/// [`ErrorKind::Invalid`](crate::ErrorKind::Invalid) for any other shape.
pub fn split_type_name(type_name: &str) -> Result<(&str, &str)> {
    let mut parts = type_name.split('/');
    match (parts.next(), parts.next(), parts.next(), parts.next()) {
        (Some(pkg), Some("msg"), Some(name), None) if !pkg.is_empty() && !name.is_empty() => {
            Ok((pkg, name))
        }
        _ => Err(Error::invalid(
            format!("type name {type_name:?}"),
            "expected pkg/msg/Type",
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ErrorKind;

    #[test]
    fn wrt_msgs_types_use_their_own_schema() {
        let d = Definitions::new();
        let s = d.schema("sensor_msgs/msg/JointState").unwrap();
        assert_eq!(
            s,
            wrt_msgs::type_entry("sensor_msgs/msg/JointState")
                .unwrap()
                .schema
        );
        assert!(s.contains(&format!("{SCHEMA_RULE}\nMSG: std_msgs/msg/Header\n")));
        assert!(d.starts_with_header("sensor_msgs/msg/JointState").unwrap());
        assert!(!d.starts_with_header("geometry_msgs/msg/Pose").unwrap());
    }

    #[test]
    fn shipped_log_nests_builtin_time_from_wrt_msgs() {
        let d = Definitions::new();
        let s = d.schema("rcl_interfaces/msg/Log").unwrap();
        let time = wrt_msgs::type_entry("builtin_interfaces/msg/Time").unwrap();
        assert!(s.starts_with(d.definition("rcl_interfaces/msg/Log").unwrap()));
        assert!(s.ends_with(&format!(
            "{SCHEMA_RULE}\nMSG: builtin_interfaces/msg/Time\n{}",
            time.definition
        )));
        assert!(!d.starts_with_header("rcl_interfaces/msg/Log").unwrap());
    }

    #[test]
    fn added_types_nest_depth_first_each_once() {
        let mut d = Definitions::new();
        d.add("t/msg/Inner", "int32 a\n").unwrap();
        d.add("t/msg/Mid", "Inner i\ngeometry_msgs/Point p\n")
            .unwrap();
        d.add("t/msg/Outer", "std_msgs/Header header\nMid m\nInner j")
            .unwrap();
        let s = d.schema("t/msg/Outer").unwrap();
        let msgs: Vec<&str> = s.lines().filter(|l| l.starts_with("MSG: ")).collect();
        assert_eq!(
            msgs,
            [
                "MSG: std_msgs/msg/Header",
                "MSG: builtin_interfaces/msg/Time",
                "MSG: t/msg/Mid",
                "MSG: t/msg/Inner",
                "MSG: geometry_msgs/msg/Point",
            ]
        );
        // The root text lacked a final newline; the rule still starts a line of its own.
        assert!(s.contains(&format!("Inner j\n{SCHEMA_RULE}\n")));
        assert!(d.starts_with_header("t/msg/Outer").unwrap());
    }

    #[test]
    fn type_hashes_of_wrt_msgs_and_added_types() {
        let mut d = Definitions::new();
        assert_eq!(
            d.type_hash("geometry_msgs/msg/Pose").unwrap(),
            "RIHS01_d501954e9476cea2996984e812054b68026ae0bfae789d9a10b23daf35cc90fa"
        );
        // std_msgs/String is shipped as text, not a wrt_msgs type: computed at run time. The
        // value is rosidl's (share/std_msgs/msg/String.json of the Kilted wheels).
        assert_eq!(
            d.type_hash("std_msgs/msg/String").unwrap(),
            "RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18"
        );
        // The same fields under another name hash differently: the type names are hashed.
        d.add(
            "t/msg/Pose",
            "geometry_msgs/Point position\ngeometry_msgs/Quaternion orientation\n",
        )
        .unwrap();
        let added = d.type_hash("t/msg/Pose").unwrap();
        assert!(added.starts_with("RIHS01_") && added.len() == 71, "{added}");
        assert_ne!(added, d.type_hash("geometry_msgs/msg/Pose").unwrap());
        // Comments, constants and defaults do not change a hash; a field's type does.
        d.add("t/msg/A", "int32 a\n").unwrap();
        let plain = d.type_hash("t/msg/A").unwrap();
        d.add("t/msg/A", "# doc\nint32 K=3\nint32 a 7 # the a\n")
            .unwrap();
        assert_eq!(d.type_hash("t/msg/A").unwrap(), plain);
        d.add("t/msg/A", "int64 a\n").unwrap();
        assert_ne!(d.type_hash("t/msg/A").unwrap(), plain);
    }

    #[test]
    fn a_type_without_its_definitions_has_no_hash() {
        let mut d = Definitions::new();
        let e = d.type_hash("nope_msgs/msg/Nope").unwrap_err();
        assert_eq!(e.kind(), ErrorKind::UnknownType);
        assert!(e.to_string().contains("nope_msgs/msg/Nope"), "{e}");
        d.add(
            "t/msg/Holder",
            "geometry_msgs/Pose p\nnope_msgs/Missing m\n",
        )
        .unwrap();
        let e = d.type_hash("t/msg/Holder").unwrap_err();
        assert_eq!(e.kind(), ErrorKind::UnknownType);
        assert!(e.to_string().contains("nope_msgs/msg/Missing"), "{e}");
        assert!(e.to_string().contains("nested in t/msg/Holder"), "{e}");
    }

    #[test]
    fn unknown_and_bad_types_are_refused_by_name() {
        let mut d = Definitions::new();
        let e = d.schema("nope_msgs/msg/Nope").unwrap_err();
        assert_eq!(e.kind(), ErrorKind::UnknownType);
        assert!(e.to_string().contains("nope_msgs/msg/Nope"), "{e}");

        d.add("t/msg/Holder", "nope_msgs/Missing m\n").unwrap();
        let e = d.schema("t/msg/Holder").unwrap_err();
        assert_eq!(e.kind(), ErrorKind::UnknownType);
        assert!(e.to_string().contains("nope_msgs/msg/Missing"), "{e}");
        assert!(e.to_string().contains("nested in t/msg/Holder"), "{e}");

        for bad in ["Holder", "t/srv/X", "t/msg/", "/msg/X", "t/msg/X/Y"] {
            let e = d.add(bad, "int32 a\n").unwrap_err();
            assert_eq!(e.kind(), ErrorKind::Invalid, "{bad}");
            assert!(e.to_string().contains(bad), "{e}");
        }
        let e = d.add("t/msg/Bad", "int32 a\nfloat99 b\n").unwrap_err();
        assert_eq!(e.kind(), ErrorKind::Invalid);
        assert!(e.to_string().contains("t/msg/Bad"), "{e}");
    }

    #[test]
    fn add_dir_reads_a_share_layout_and_skips_bad_files_by_name() {
        let dir = tempfile::tempdir().unwrap();
        let msg = dir.path().join("demo_msgs/msg");
        std::fs::create_dir_all(&msg).unwrap();
        std::fs::write(msg.join("Twistish.msg"), "geometry_msgs/Vector3 linear\n").unwrap();
        std::fs::write(msg.join("README.md"), "not a definition").unwrap();
        std::fs::create_dir_all(dir.path().join("no_msgs_here")).unwrap();
        let mut d = Definitions::new();
        let r = d.add_dir(dir.path()).unwrap();
        assert_eq!((r.added, r.skipped.len()), (1, 0));
        assert!(
            d.schema("demo_msgs/msg/Twistish")
                .unwrap()
                .contains("MSG: geometry_msgs/msg/Vector3")
        );

        std::fs::write(msg.join("Broken.msg"), "int32 a b c\n").unwrap();
        let r = d.add_dir(dir.path()).unwrap();
        assert_eq!((r.added, r.skipped.len()), (1, 1));
        let e = &r.skipped[0];
        assert_eq!(e.kind(), ErrorKind::Invalid);
        assert!(e.to_string().contains("Broken.msg"), "{e}");
        assert!(d.definition("demo_msgs/msg/Broken").is_none());

        let e = d.add_dir(&dir.path().join("missing")).unwrap_err();
        assert_eq!(e.kind(), ErrorKind::Io);
        assert!(e.to_string().contains("missing"), "{e}");
    }
}

//! `--ros-args` parsing: remapping, namespace and node name, parameters and params files.
//!
//! The command line of a ROS 2 node is its own arguments plus any number of blocks that start
//! with `--ros-args` and end with `--` or the end of the line. Inside a block:
//!
//! | argument | meaning |
//! |---|---|
//! | `-r from:=to`, `--remap from:=to` | remap a topic or service name (`node:from:=to` for one node only) |
//! | `-r __ns:=/ns` | the node's namespace |
//! | `-r __node:=name` (or `__name`) | the node's name |
//! | `-p name:=value`, `--param name:=value` | a parameter; the value is YAML (`3`, `2.5`, `true`, `'text'`, `[1, 2]`) |
//! | `--params-file file.yaml` | a params file (see [`super::params`]) |
//! | `-e /enclave`, `--enclave /enclave` | the SROS2 enclave (see [`super::security`]) |
//! | `--log-level level` | `debug`, `info`, `warn`, `error` or `fatal` (optionally `name:=level`) |
//! | `--enable-rosout-logs`, `--disable-rosout-logs`, `--enable-stdout-logs`, `--disable-stdout-logs` | accepted |
//!
//! Anything else inside a block is an error naming the argument, as rcl does.

use std::path::PathBuf;

use ros2_client::ParameterValue;

use super::params::parse_value;
use crate::{Error, Result};

/// One `-r from:=to` rule.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Remap {
    /// The node the rule is limited to (`node:from:=to`), if any.
    pub node: Option<String>,
    /// The name as the node's code writes it (relative, absolute or `~/private`).
    pub from: String,
    /// The name to use instead.
    pub to: String,
}

/// The ROS arguments of one command line.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RosArgs {
    /// Topic and service remaps, in command-line order.
    pub remaps: Vec<Remap>,
    /// `-r __ns:=...`: the node's namespace (the last one given wins).
    pub namespace: Option<String>,
    /// `-r __node:=...`: the node's name (the last one given wins).
    pub node_name: Option<String>,
    /// `-p name:=value`, in command-line order (later ones win).
    pub params: Vec<(String, ParameterValue)>,
    /// `--params-file` paths, in command-line order (later files win).
    pub params_files: Vec<PathBuf>,
    /// `--log-level`: the level for the node's console and `/rosout` output.
    pub log_level: Option<LogLevel>,
    /// `--enclave` / `-e`: the SROS2 enclave (the last one given wins).
    pub enclave: Option<String>,
}

/// A log severity, as `--log-level` names it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum LogLevel {
    /// `debug`.
    Debug,
    /// `info` (the default).
    Info,
    /// `warn`.
    Warn,
    /// `error`.
    Error,
    /// `fatal`.
    Fatal,
}

impl LogLevel {
    fn parse(s: &str) -> Option<LogLevel> {
        Some(match s.to_ascii_lowercase().as_str() {
            "debug" => LogLevel::Debug,
            "info" => LogLevel::Info,
            "warn" | "warning" => LogLevel::Warn,
            "error" => LogLevel::Error,
            "fatal" => LogLevel::Fatal,
            _ => return None,
        })
    }
}

/// The command line split into the node's own arguments and its ROS arguments.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CommandLine {
    /// The arguments outside every `--ros-args` block (the program name excluded).
    pub user: Vec<String>,
    /// What the `--ros-args` blocks said.
    pub ros: RosArgs,
}

/// Parses a command line, the program name excluded (`std::env::args().skip(1)`).
///
/// # Errors
/// [`ErrorKind::Args`](crate::ErrorKind::Args) naming the argument when a flag inside a
/// `--ros-args` block is unknown or lacks its value, a rule has no `:=`, a name is empty, a
/// parameter value is not YAML, or a log level is unknown.
///
/// # Example
/// ```
/// use wrt_nodes::ros::args::parse;
/// let line = parse(["--ros-args", "-r", "__ns:=/wrt", "-p", "max_markers:=50"].map(String::from))?;
/// assert_eq!(line.ros.namespace.as_deref(), Some("/wrt"));
/// assert_eq!(line.ros.params[0].0, "max_markers");
/// # Ok::<(), wrt_nodes::Error>(())
/// ```
pub fn parse(args: impl IntoIterator<Item = String>) -> Result<CommandLine> {
    let mut line = CommandLine::default();
    let mut args = args.into_iter();
    let mut in_ros = false;
    while let Some(arg) = args.next() {
        if !in_ros {
            if arg == "--ros-args" {
                in_ros = true;
            } else {
                line.user.push(arg);
            }
            continue;
        }
        let mut value_of = |flag: &str| {
            args.next()
                .ok_or_else(|| Error::args(flag, "needs a value after it"))
        };
        match arg.as_str() {
            "--" => in_ros = false,
            "--ros-args" => {}
            "-r" | "--remap" => {
                let rule = value_of(&arg)?;
                apply_remap(&mut line.ros, &rule)?;
            }
            "-p" | "--param" => {
                let rule = value_of(&arg)?;
                let (name, value) = split_rule(&rule)?;
                let value = parse_value(value).map_err(|e| Error::args(&rule, e))?;
                line.ros.params.push((name.to_owned(), value));
            }
            "--params-file" => {
                let path = value_of(&arg)?;
                if path.is_empty() {
                    return Err(Error::args("--params-file", "the path is empty"));
                }
                line.ros.params_files.push(path.into());
            }
            "-e" | "--enclave" => {
                let enclave = value_of(&arg)?;
                if enclave.is_empty() {
                    return Err(Error::args(&arg, "the enclave is empty"));
                }
                line.ros.enclave = Some(enclave);
            }
            "--log-level" => {
                let level = value_of(&arg)?;
                // `name:=level` sets one logger's level; this node has one logger.
                let text = level.rsplit(":=").next().unwrap_or(&level);
                let parsed = LogLevel::parse(text).ok_or_else(|| {
                    Error::args(
                        &level,
                        "is not a log level (debug, info, warn, error, fatal)",
                    )
                })?;
                line.ros.log_level = Some(parsed);
            }
            "--enable-rosout-logs"
            | "--disable-rosout-logs"
            | "--enable-stdout-logs"
            | "--disable-stdout-logs"
            | "--enable-external-lib-logs"
            | "--disable-external-lib-logs" => {}
            other => {
                return Err(Error::args(
                    other,
                    "is not a ROS argument this node understands (-r, -p, --params-file, -e, --log-level)",
                ));
            }
        }
    }
    Ok(line)
}

/// `name:=value` into its halves, both non-empty for the name.
fn split_rule(rule: &str) -> Result<(&str, &str)> {
    let (name, value) = rule
        .split_once(":=")
        .ok_or_else(|| Error::args(rule, "must have the form name:=value"))?;
    if name.is_empty() {
        return Err(Error::args(rule, "the name before := is empty"));
    }
    Ok((name, value))
}

fn apply_remap(ros: &mut RosArgs, rule: &str) -> Result<()> {
    let (lhs, to) = split_rule(rule)?;
    if to.is_empty() {
        return Err(Error::args(rule, "the name after := is empty"));
    }
    // `node:from` limits the rule to one node; `~/x` and `/x` never contain ':' otherwise.
    let (node, from) = match lhs.split_once(':') {
        Some((node, from)) if !node.is_empty() && !from.is_empty() => (Some(node.to_owned()), from),
        Some(_) => return Err(Error::args(rule, "a node-limited rule reads node:from:=to")),
        None => (None, lhs),
    };
    match from {
        "__ns" => ros.namespace = Some(to.to_owned()),
        "__node" | "__name" => ros.node_name = Some(to.to_owned()),
        _ => ros.remaps.push(Remap {
            node,
            from: from.to_owned(),
            to: to.to_owned(),
        }),
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ErrorKind;

    fn p(args: &[&str]) -> Result<CommandLine> {
        parse(args.iter().map(|s| s.to_string()))
    }

    fn err(args: &[&str]) -> String {
        let e = p(args).unwrap_err();
        assert_eq!(e.kind(), ErrorKind::Args, "{e}");
        e.to_string()
    }

    #[test]
    fn user_arguments_outside_blocks_are_kept_in_order() {
        let l = p(&[
            "a",
            "--ros-args",
            "-r",
            "x:=y",
            "--",
            "b",
            "--ros-args",
            "-p",
            "k:=1",
        ])
        .unwrap();
        assert_eq!(l.user, ["a", "b"]);
        assert_eq!(l.ros.remaps.len(), 1);
        assert_eq!(l.ros.params, [("k".to_owned(), ParameterValue::Integer(1))]);
    }

    #[test]
    fn enclave_long_and_short_the_last_wins() {
        let l = p(&[
            "--ros-args",
            "--enclave",
            "/wrt/a",
            "-e",
            "/wrt/belief_estimator",
        ])
        .unwrap();
        assert_eq!(l.ros.enclave.as_deref(), Some("/wrt/belief_estimator"));
        assert_eq!(p(&["--ros-args"]).unwrap().ros.enclave, None);
        for bad in [&["--ros-args", "-e"][..], &["--ros-args", "--enclave", ""]] {
            let e = p(bad).unwrap_err();
            assert_eq!(e.kind(), crate::ErrorKind::Args);
            assert!(e.to_string().contains(bad[1]), "{e}");
        }
    }

    #[test]
    fn no_ros_args_is_all_user() {
        let l = p(&["-r", "x:=y"]).unwrap();
        assert_eq!(l.user, ["-r", "x:=y"]);
        assert_eq!(l.ros, RosArgs::default());
    }

    #[test]
    fn namespace_node_and_remaps() {
        let l = p(&[
            "--ros-args",
            "-r",
            "__ns:=/wrt",
            "--remap",
            "__node:=est",
            "-r",
            "belief:=/other/belief",
            "-r",
            "est:~/x:=y",
            "-r",
            "__name:=est2",
        ])
        .unwrap();
        assert_eq!(l.ros.namespace.as_deref(), Some("/wrt"));
        assert_eq!(l.ros.node_name.as_deref(), Some("est2"));
        assert_eq!(
            l.ros.remaps,
            [
                Remap {
                    node: None,
                    from: "belief".into(),
                    to: "/other/belief".into()
                },
                Remap {
                    node: Some("est".into()),
                    from: "~/x".into(),
                    to: "y".into()
                },
            ]
        );
    }

    #[test]
    fn parameters_take_yaml_values() {
        let l = p(&[
            "--ros-args",
            "-p",
            "a:=3",
            "--param",
            "b:=2.5",
            "-p",
            "c:=true",
            "-p",
            "d:=hello",
            "-p",
            "e:=[1, 2]",
            "-p",
            "f:='7'",
            "-p",
            "g:=[0.5, 1.5]",
            "-p",
            "h:=",
        ])
        .unwrap();
        use ParameterValue as V;
        assert_eq!(
            l.ros.params,
            [
                ("a".into(), V::Integer(3)),
                ("b".into(), V::Double(2.5)),
                ("c".into(), V::Boolean(true)),
                ("d".into(), V::String("hello".into())),
                ("e".into(), V::IntegerArray(vec![1, 2])),
                ("f".into(), V::String("7".into())),
                ("g".into(), V::DoubleArray(vec![0.5, 1.5])),
                ("h".into(), V::String(String::new())),
            ]
        );
    }

    #[test]
    fn params_files_and_log_level() {
        let l = p(&[
            "--ros-args",
            "--params-file",
            "a.yaml",
            "--params-file",
            "b.yaml",
            "--log-level",
            "WARN",
            "--enable-rosout-logs",
        ])
        .unwrap();
        assert_eq!(
            l.ros.params_files,
            [PathBuf::from("a.yaml"), "b.yaml".into()]
        );
        assert_eq!(l.ros.log_level, Some(LogLevel::Warn));
        let l = p(&["--ros-args", "--log-level", "est:=debug"]).unwrap();
        assert_eq!(l.ros.log_level, Some(LogLevel::Debug));
    }

    #[test]
    fn bad_arguments_are_named() {
        assert!(err(&["--ros-args", "-r"]).contains("\"-r\""));
        assert!(err(&["--ros-args", "-p"]).contains("\"-p\""));
        assert!(err(&["--ros-args", "--params-file"]).contains("--params-file"));
        assert!(err(&["--ros-args", "--params-file", ""]).contains("empty"));
        assert!(err(&["--ros-args", "-r", "nocolon"]).contains("\"nocolon\""));
        assert!(err(&["--ros-args", "-r", ":=x"]).contains("\":=x\""));
        assert!(err(&["--ros-args", "-r", "x:="]).contains("\"x:=\""));
        assert!(err(&["--ros-args", "-r", ":x:=y"]).contains("node:from"));
        assert!(err(&["--ros-args", "-p", "a=1"]).contains("\"a=1\""));
        assert!(err(&["--ros-args", "-p", "a:=[1, 'x'"]).contains("\"a:=[1, 'x'\""));
        assert!(err(&["--ros-args", "-p", "a:=[1, x]"]).contains("a:=[1, x]"));
        assert!(err(&["--ros-args", "--log-level", "loud"]).contains("\"loud\""));
        assert!(err(&["--ros-args", "--log-config-file", "f"]).contains("\"--log-config-file\""));
        assert!(err(&["--ros-args", "stray"]).contains("\"stray\""));
    }
}

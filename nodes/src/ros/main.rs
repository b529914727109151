//! The `main` every node binary shares: command line, `--help`, set-up, runtime, participant.

use std::future::Future;
use std::io::Write;

use super::args;
use super::node::{NodeSetup, RosNode};
use super::params::ParamTable;
use super::participant;
use crate::Error;

/// What a node binary tells [`main`] about itself.
#[derive(Debug, Clone)]
pub struct NodeMain {
    /// The node's default name (`-r __node:=...` changes it).
    pub name: &'static str,
    /// What the node does, the first paragraph of `--help`.
    pub about: &'static str,
    /// The node's parameter declarations.
    pub table: ParamTable,
}

impl NodeMain {
    /// The `--help` text: what the node does, its usage (the ROS arguments every node takes)
    /// and its parameters.
    pub fn help(&self) -> String {
        let usage = format!("usage: {} ", self.name);
        format!(
            "{}\n\n{usage}[--ros-args [-r from:=to] [-r __ns:=/ns] [-r __node:=name]\n{:w$}[-p name:=value] [--params-file file.yaml] [--log-level level]]\n\nparameters:\n{}",
            self.about.trim_end(),
            "",
            self.table.help(),
            w = usage.len(),
        )
    }

    /// The node's set-up from the arguments after the program name, or `None` after writing the
    /// help to `out` for `--help` / `-h`.
    ///
    /// # Errors
    /// As [`args::parse`] and [`NodeSetup::new`];
    /// [`ErrorKind::Args`](crate::ErrorKind::Args) for an argument outside `--ros-args` (the
    /// node takes none).
    pub fn setup(
        self,
        argv: impl IntoIterator<Item = String>,
        out: &mut impl Write,
    ) -> crate::Result<Option<NodeSetup>> {
        let line = args::parse(argv)?;
        if line.user.iter().any(|a| a == "--help" || a == "-h") {
            write!(out, "{}", self.help())
                .map_err(|e| Error::io(std::path::Path::new("standard output"), e))?;
            return Ok(None);
        }
        let setup = NodeSetup::new(self.name, self.table, &line)?;
        if let Some(extra) = setup.user_args.first() {
            return Err(Error::args(
                extra,
                "unexpected argument (ROS arguments go after --ros-args)",
            ));
        }
        Ok(Some(setup))
    }
}

/// A node binary's `main`: reads the process arguments ([`NodeMain::setup`]; `--help` prints
/// the usage and the parameter table, then `Ok(None)`), runs `prepare` on the set-up (the
/// checks and loading to do before touching DDS), then on a current-thread tokio runtime creates
/// the participant (`ROS_DOMAIN_ID`) and the node, and awaits `run` with it.
///
/// # Errors
/// As [`NodeMain::setup`], `prepare` and `run`; [`ErrorKind::Io`](crate::ErrorKind::Io) when the
/// runtime cannot be built; [`ErrorKind::DomainId`](crate::ErrorKind::DomainId) and
/// [`ErrorKind::Ros`](crate::ErrorKind::Ros) from the participant and the node.
pub fn main<P, T, E, Fut>(
    node: NodeMain,
    prepare: impl FnOnce(&NodeSetup) -> Result<P, E>,
    run: impl FnOnce(RosNode, P) -> Fut,
) -> Result<Option<T>, E>
where
    E: From<Error>,
    Fut: Future<Output = Result<T, E>>,
{
    let Some(setup) = node.setup(std::env::args().skip(1), &mut std::io::stdout())? else {
        return Ok(None);
    };
    let prepared = prepare(&setup)?;
    let runtime = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .map_err(|e| Error::io(std::path::Path::new("tokio runtime"), e))?;
    runtime
        .block_on(async {
            let ctx = participant::context_from_env(setup.enclave.as_deref())?;
            let node = setup.create(&ctx)?;
            run(node, prepared).await
        })
        .map(Some)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ErrorKind;
    use crate::ros::params::{ParamKind, ParamRange, ParamSpec};
    use ros2_client::ParameterValue;

    fn node() -> NodeMain {
        NodeMain {
            name: "n",
            about: "n: a node",
            table: ParamTable::new(vec![ParamSpec {
                name: "k",
                kind: ParamKind::Integer,
                default: ParameterValue::Integer(1),
                range: ParamRange::Integer { from: 0, to: 9 },
                description: "a count",
                read_only: false,
            }])
            .unwrap(),
        }
    }

    fn setup(argv: &[&str]) -> (crate::Result<Option<NodeSetup>>, String) {
        let mut out = Vec::new();
        let r = node().setup(argv.iter().map(|a| a.to_string()), &mut out);
        (r, String::from_utf8(out).unwrap())
    }

    #[test]
    fn help_prints_the_usage_then_the_parameters_and_sets_nothing_up() {
        for flag in ["--help", "-h"] {
            let (r, out) = setup(&[flag]);
            assert!(r.unwrap().is_none());
            assert!(
                out.starts_with(
                    "n: a node\n\nusage: n [--ros-args [-r from:=to] [-r __ns:=/ns] [-r __node:=name]\n         [-p name:=value]"
                ),
                "{out}"
            );
            assert!(out.contains("\n\nparameters:\n  k ("), "{out}");
            assert!(out.contains("a count"), "{out}");
        }
    }

    #[test]
    fn the_set_up_has_the_names_and_parameters_and_refuses_extra_arguments() {
        let (r, out) = setup(&["--ros-args", "-r", "__ns:=/w", "-p", "k:=4"]);
        let s = r.unwrap().unwrap();
        assert!(out.is_empty());
        assert_eq!(s.names.fully_qualified(), "/w/n");
        assert_eq!(s.params.i64("k").unwrap(), 4);
        let e = setup(&["extra", "--ros-args"]).0.unwrap_err();
        assert_eq!(e.kind(), ErrorKind::Args);
        assert!(e.to_string().contains("\"extra\""), "{e}");
        let e = setup(&["--ros-args", "-p", "k:=10"]).0.unwrap_err();
        assert_eq!(e.kind(), ErrorKind::Parameter);
    }
}

//! `wrt replay ARGS...`: runs the `wrt_replay` program with ARGS, the way git and cargo run
//! their external subcommands. Replay drives the ROS nodes' estimator, which lives in the
//! `wrt_nodes` crate; that crate depends on this one, so the code cannot be linked in here.

use std::ffi::{OsStr, OsString};
use std::path::{Path, PathBuf};

use anyhow::{Context as _, bail};

/// The program `wrt replay` runs.
const PROGRAM: &str = "wrt_replay";

#[derive(clap::Args)]
pub struct Args {
    /// The arguments of wrt_replay: BAG [--params-file FILE] [-p NAME:=VALUE]... (see `wrt replay --help`).
    #[arg(trailing_var_arg = true, allow_hyphen_values = true, num_args = 0..)]
    args: Vec<OsString>,
}

/// Whether `p` is a file this user may run.
fn is_executable(p: &Path) -> bool {
    let Ok(meta) = p.metadata() else {
        return false;
    };
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        meta.is_file() && meta.permissions().mode() & 0o111 != 0
    }
    #[cfg(not(unix))]
    {
        meta.is_file()
    }
}

/// `wrt_replay` in the folder of `exe` (a build puts both binaries in `target/<profile>/`, an
/// install in the same `bin/`), else the first one on `path` (the `PATH` variable's value).
fn find(exe: Option<&Path>, path: Option<&OsStr>) -> Option<PathBuf> {
    find_program(PROGRAM, exe, path)
}

/// The program `program` of the `wrt_nodes` crate beside `exe`, else on `path`: as [`find`].
pub fn find_program(program: &str, exe: Option<&Path>, path: Option<&OsStr>) -> Option<PathBuf> {
    let name = format!("{program}{}", std::env::consts::EXE_SUFFIX);
    let beside = exe.and_then(Path::parent).map(|dir| dir.join(&name));
    let on_path = path
        .into_iter()
        .flat_map(std::env::split_paths)
        .map(|dir| dir.join(&name));
    beside.into_iter().chain(on_path).find(|p| is_executable(p))
}

/// Runs `wrt_replay` with the arguments; on Unix it replaces this process, so its exit status
/// (0 all reproduced, 1 a mismatch, 2 unusable input) is `wrt replay`'s.
pub fn run(a: &Args) -> anyhow::Result<()> {
    let exe = std::env::current_exe().ok();
    let Some(program) = find(exe.as_deref(), std::env::var_os("PATH").as_deref()) else {
        let beside = exe
            .as_deref()
            .and_then(Path::parent)
            .map_or_else(|| "this program".to_owned(), |d| d.display().to_string());
        bail!(
            "`wrt replay` runs the {PROGRAM} program, which is neither in {beside} nor on PATH; \
             build it with `cargo build -p wrt_nodes --bin {PROGRAM}` (add --release for a release build of wrt)"
        );
    };
    let mut command = std::process::Command::new(&program);
    command.args(&a.args);
    #[cfg(unix)]
    {
        use std::os::unix::process::CommandExt;
        let e = command.exec();
        Err(e).with_context(|| format!("running {}", program.display()))
    }
    #[cfg(not(unix))]
    {
        let status = command
            .status()
            .with_context(|| format!("running {}", program.display()))?;
        std::process::exit(status.code().unwrap_or(2));
    }
}

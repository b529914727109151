//! The simulated WAM + BH8 as the nodes load it: the scene, the object's WRT library, the belief
//! grid and the reporting noise from the shipped configuration files, and the off-line tables.
//!
//! The `belief_estimator` (`model: arm`) and `sim_arm` read the same files through the core's
//! assembly ([`ArmFiles::load`]), as the `wrt` command line does, so they agree on the table,
//! the object, the nominal pose and the grid.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc::{self, RecvTimeoutError};
use std::time::{Duration, Instant};

use wrt::experiment::{ArmFiles, ArmParts};
use wrt::model::ArmModels;

use crate::ros::params::{ParamKind, ParamRange, ParamSpec, Params};
use crate::{Error, Result};

/// The objects the arm nodes know (each has a WRT library `<wrts_dir>/<object>.toml`).
pub const OBJECTS: &[&str] = &["box", "pitcher"];

/// The declarations of the parameters [`files_from_params`] reads, read-only.
pub fn file_params() -> Vec<ParamSpec> {
    let text = |name: &'static str, default: &str, description: &'static str| ParamSpec {
        name,
        kind: ParamKind::String,
        default: ros2_client::ParameterValue::String(default.into()),
        range: ParamRange::NonEmpty,
        description,
        read_only: true,
    };
    vec![
        ParamSpec {
            range: ParamRange::OneOf(OBJECTS),
            ..text(
                "object",
                "pitcher",
                "the object, whose WRT library is <wrts_dir>/<object>.toml",
            )
        },
        text(
            "scene",
            wrt::shipped::SCENE,
            "the scene file: the table and the nominal object pose (its object is replaced by `object`)",
        ),
        text(
            "tables",
            wrt::shipped::TABLES,
            "the off-line tables' file: reference placement, relative grid, observation quanta, sensor model",
        ),
        text(
            "experiment",
            wrt::shipped::EXPERIMENT,
            "the experiment file: belief grid, prune_below and the simulated arm's reporting noise",
        ),
        text(
            "wrts_dir",
            wrt::shipped::WRTS_DIR,
            "the folder of the WRT libraries",
        ),
    ]
}

/// The files the parameters `object`, `scene`, `tables`, `experiment` and `wrts_dir` name.
///
/// # Errors
/// [`ErrorKind::Parameter`](crate::ErrorKind::Parameter) when one is missing or of the wrong
/// type (the declaration refuses an object not among [`OBJECTS`]).
pub fn files_from_params(p: &Params) -> Result<ArmFiles> {
    let object = p.str("object")?;
    Ok(ArmFiles {
        scene: p.str("scene")?.into(),
        tables: p.str("tables")?.into(),
        experiment: p.str("experiment")?.into(),
        wrts_dir: p.str("wrts_dir")?.into(),
        ..ArmFiles::shipped(object)
    })
}

/// Reads and checks every file the parameters name ([`ArmFiles::load`]).
///
/// # Errors
/// As [`files_from_params`]; [`ErrorKind::Model`](crate::ErrorKind::Model) with the core's
/// error, which names the file and the field.
pub fn load(p: &Params) -> Result<ArmParts> {
    files_from_params(p)?
        .load()
        .map_err(|e| Error::model("the arm's configuration", e))
}

/// The arm's models: the tables of every WRT, from `cache_dir` when cached, otherwise built
/// with the simulator (which takes minutes for the shipped grid) and stored.
///
/// # Arguments
/// * `log`: told before the tables are loaded, every [`PROGRESS_EVERY`] while they are built
///   and, per WRT, whether it was built or cached and how long it took.
///
/// # Errors
/// [`ErrorKind::Model`](crate::ErrorKind::Model) when a table cannot be built or stored.
pub fn models(parts: &ArmParts, cache_dir: &Path, log: &dyn Fn(&str)) -> Result<ArmModels> {
    {
        let cells = parts.tables.relative_grid().map(|g| g.len()).unwrap_or(0);
        let wrts = &parts.library.wrts;
        log(&format!(
            "loading the tables of {} WRTs of {} from {} (building those not cached: {cells} \
             relative transforms each)",
            wrts.len(),
            parts.library.object,
            cache_dir.display(),
        ));
        let mut table_start: Option<(usize, Instant, u64)> = None;
        let report = |i: usize, done: u64| {
            let now = Instant::now();
            let rate = match table_start {
                Some((j, t, n)) if j == i => {
                    let rate = (done - n) as f64 / (now - t).as_secs_f64().max(1e-9);
                    format!(", {rate:.0} per second")
                }
                _ => {
                    table_start = Some((i, now, done));
                    String::new()
                }
            };
            log(&format!(
                "building the table of {} ({} of {}): {:.0} % ({done} of {cells} relative \
                 transforms){rate}",
                wrts[i].name,
                i + 1,
                wrts.len(),
                100.0 * done as f64 / cells.max(1) as f64,
            ));
        };
        let loaded = report_progress(PROGRESS_EVERY, report, |progress| {
            parts.load_tables(cache_dir, progress)
        })
        .map_err(|e| Error::model(format!("the tables of {}", parts.library.object), e))?;
        for (w, l) in parts.library.wrts.iter().zip(&loaded) {
            let how = match &l.rebuilt {
                Some(miss) => format!("built ({miss:?})"),
                None => "cached".into(),
            };
            log(&format!(
                "table of {}: {how} in {:.2} s ({})",
                w.name,
                l.seconds,
                l.path.display()
            ));
        }
        parts
            .models(loaded)
            .map_err(|e| Error::model("arm models", e))
    }
}

/// How often a table build's progress is logged: a newcomer watching the first run must be
/// able to tell work from a hang.
pub const PROGRESS_EVERY: Duration = Duration::from_secs(5);

/// Runs `work` on a thread of its own, giving it a progress callback (an index and a count,
/// from any thread, each call at least as far as the last), and calls `report` on this thread
/// with the latest progress every `every` while it changes. `report` need not be `Sync` (a
/// node's logger is not), which the library's callback must be.
///
/// Indices and counts must fit in 32 bits each.
pub fn report_progress<T: Send>(
    every: Duration,
    mut report: impl FnMut(usize, u64),
    work: impl FnOnce(&(dyn Fn(usize, u64) + Sync)) -> T + Send,
) -> T {
    // Index and count packed into one word, so one `fetch_max` keeps the furthest of both.
    let latest = AtomicU64::new(0);
    let progress = |i: usize, n: u64| {
        latest.fetch_max(((i as u64) << 32) | (n & 0xffff_ffff), Ordering::Relaxed);
    };
    let result = std::thread::scope(|s| {
        let (tx, rx) = mpsc::channel();
        s.spawn(move || {
            // The receiver outlives this thread; a send cannot fail.
            let _ = tx.send(work(&progress));
        });
        let mut shown = 0;
        loop {
            match rx.recv_timeout(every) {
                Ok(result) => return Some(result),
                Err(RecvTimeoutError::Timeout) => {
                    let now = latest.load(Ordering::Relaxed);
                    if now != shown {
                        shown = now;
                        report((now >> 32) as usize, now & 0xffff_ffff);
                    }
                }
                // The work panicked: the scope passes that panic on as it ends.
                Err(RecvTimeoutError::Disconnected) => return None,
            }
        }
    });
    result.expect("thread::scope re-raises the panic of a thread that sent no result")
}

/// The parameter `tables_cache`, an empty value meaning the `wrt` command line's default
/// ([`wrt::model::cache::default_dir`]).
pub fn cache_dir_param(value: &str) -> PathBuf {
    if value.is_empty() {
        wrt::model::cache::default_dir()
    } else {
        PathBuf::from(value)
    }
}

/// A coarse arm for tests: the shipped files with 3 x 3 x 3 relative transforms (seconds to
/// build in debug), the tables in a temporary folder.
#[cfg(test)]
pub(crate) mod testing {
    use super::*;
    use wrt::belief::AxisConfig;

    /// The shipped configuration for `object`, read from the repository's `config/`.
    pub fn files(object: &str) -> ArmFiles {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
        ArmFiles {
            scene: root.join("config/scene.toml"),
            tables: root.join("config/tables.toml"),
            experiment: root.join("config/experiment.toml"),
            wrts_dir: root.join("config/wrts"),
            ..ArmFiles::shipped(object)
        }
    }

    /// The pitcher's world with a coarse relative grid (1 cm and 0.05 rad steps).
    pub fn world() -> ArmParts {
        let mut w = files("pitcher").load().unwrap();
        let axis = |resolution| AxisConfig {
            resolution,
            half_extent: resolution,
        };
        w.tables.relative.x = axis(0.01);
        w.tables.relative.y = axis(0.01);
        w.tables.relative.theta = axis(0.05);
        w
    }

    /// The coarse world's models, the tables cached across test runs (they are keyed by
    /// everything they depend on, so a stale file is rebuilt).
    pub fn models(w: &ArmParts) -> ArmModels {
        let dir = std::env::temp_dir().join("wrt-nodes-test-tables");
        super::models(w, &dir, &|_| {}).unwrap()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ErrorKind;

    #[test]
    fn the_declared_defaults_load_without_the_repositorys_config_folder() {
        // Tests run in nodes/, which has no config/: the defaults come built in.
        assert!(!Path::new("config").exists());
        let table = crate::ros::params::ParamTable::new(file_params()).unwrap();
        let p = table.resolve([]).unwrap();
        let files = files_from_params(&p).unwrap();
        assert_eq!(files.scene, Path::new(wrt::shipped::SCENE));
        let w = load(&p).unwrap();
        assert_eq!(w.library.object, "pitcher");
        assert!(w.library.get("handle_grasp").is_some());
    }

    #[test]
    fn an_unknown_object_or_a_bad_file_is_refused_naming_it() {
        let table = crate::ros::params::ParamTable::new(file_params()).unwrap();
        let string = |v: &str| ros2_client::ParameterValue::String(v.into());
        let e = table
            .resolve([("object".into(), string("cup"))])
            .unwrap_err();
        assert_eq!(e.kind(), ErrorKind::Parameter);
        assert!(e.to_string().contains("cup"), "{e}");
        let p = table
            .resolve([("tables".into(), string("/nonexistent/tables.toml"))])
            .unwrap();
        let e = load(&p).unwrap_err();
        assert_eq!(e.kind(), ErrorKind::Model);
        assert!(e.to_string().contains("/nonexistent/tables.toml"), "{e}");
    }

    #[test]
    fn progress_is_reported_while_it_changes_in_order_and_once_each() {
        // The work waits until each step has been reported, so no step can be missed.
        let (seen_tx, seen_rx) = mpsc::channel::<(usize, u64)>();
        let mut reports = Vec::new();
        let steps = [(0, 1), (0, 2), (1, 1), (1, 3)];
        let every = Duration::from_millis(2);
        let out = report_progress(
            every,
            |i, n| {
                reports.push((i, n));
                seen_tx.send((i, n)).unwrap();
            },
            move |progress| {
                for (i, n) in steps {
                    progress(i, n);
                    // A stale call from another worker must not move it back.
                    progress(i, n.saturating_sub(1));
                    assert_eq!(seen_rx.recv().unwrap(), (i, n));
                }
                // Nothing changes for many periods: nothing more is reported.
                std::thread::sleep(every * 20);
                "done"
            },
        );
        assert_eq!(out, "done");
        assert_eq!(reports, steps);
    }

    #[test]
    fn a_panic_in_the_reported_work_is_passed_on() {
        let r = std::panic::catch_unwind(|| {
            report_progress(
                Duration::from_millis(1),
                |_, _| {},
                |_| -> () { panic!("boom") },
            )
        });
        assert!(r.is_err());
    }

    #[test]
    fn an_empty_cache_parameter_is_the_command_lines_default() {
        assert_eq!(cache_dir_param(""), wrt::model::cache::default_dir());
        assert_eq!(cache_dir_param("/tmp/t"), PathBuf::from("/tmp/t"));
    }
}

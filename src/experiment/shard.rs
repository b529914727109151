//! Shards of an experiment: run a subset of the trials here, the rest elsewhere (a Slurm job
//! array, `xargs -P` on one machine), then merge the outputs into what one run would have
//! written.
//!
//! Every trial is seeded by its (level, trial, controller) alone, so shard `k/n` runs trial
//! indices `t` with `t % n == k - 1` at every level and for every controller, and merging is
//! sorting the records back into [`run`](super::run)'s (level, controller, trial) order. Each
//! shard leaves a manifest beside its CSVs ([`ShardManifest`]) naming what it ran (object, seed,
//! trials, levels, controllers, digests of the parameters and of the config files, and of its own
//! CSVs), so that [`merge_shards`] can refuse shards that do not fit together.

use super::output::atomically;
use super::{ExperimentParams, Level, TrialRecord, write_decisions_csv, write_trials_csv};
use crate::model::cache::CacheKey;
use crate::policy::ControllerKind;
use crate::{Error, Result};
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::fmt;
use std::path::{Path, PathBuf};

/// One shard of the trials: `index` of `count`, counted from 1 (`--shard 2/8`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Shard {
    index: usize,
    count: usize,
}

impl Shard {
    /// Every trial: an unsharded run.
    pub const WHOLE: Shard = Shard { index: 1, count: 1 };

    /// Shard `index` of `count`.
    ///
    /// # Errors
    /// [`ErrorKind::InvalidConfig`](crate::ErrorKind::InvalidConfig) unless
    /// `1 <= index <= count`.
    pub fn new(index: usize, count: usize) -> Result<Shard> {
        if index == 0 || index > count {
            return Err(Error::invalid_config(
                "shard",
                format!("{index}/{count}: K/N needs 1 <= K <= N"),
            ));
        }
        Ok(Shard { index, count })
    }

    /// Which shard, from 1.
    pub fn index(self) -> usize {
        self.index
    }

    /// How many shards there are.
    pub fn count(self) -> usize {
        self.count
    }

    /// Whether trial index `trial` (from 0, the same at every level and for every controller)
    /// belongs to this shard. Interleaved rather than in blocks, so every shard gets early and
    /// late trial indices alike whatever the trial count.
    pub fn contains(self, trial: usize) -> bool {
        trial % self.count == self.index - 1
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl std::str::FromStr for Shard {
    type Err = Error;

    /// `K/N`, e.g. `2/8`.
    fn from_str(s: &str) -> Result<Shard> {
        let parsed = s
            .split_once('/')
            .and_then(|(k, n)| Some((k.trim().parse().ok()?, n.trim().parse().ok()?)));
        let Some((k, n)) = parsed else {
            return Err(Error::invalid_config(
                "shard",
                format!("{s:?} is not K/N (e.g. 2/8)"),
            ));
        };
        Shard::new(k, n)
    }
}

/// The version of [`ShardManifest`]'s layout; a merge refuses manifests of another.
pub const MANIFEST_FORMAT: u32 = 1;

/// What one shard ran, written beside its CSVs as `<object>-shard-<k>-of-<n>.toml`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShardManifest {
    /// [`MANIFEST_FORMAT`] when written.
    pub format: u32,
    /// The version of the wrt crate that ran the shard.
    pub wrt_version: String,
    /// The object.
    pub object: String,
    /// Which shard, from 1.
    pub shard: usize,
    /// How many shards the trials were split into.
    pub shards: usize,
    /// Master seed.
    pub seed: u64,
    /// Trials per controller and level over all shards.
    pub trials: usize,
    /// The controllers, in the order reported.
    pub controllers: Vec<ControllerKind>,
    /// Digest of every experiment parameter (levels, controllers, trials, seed, controller
    /// parameters, guarded script).
    pub params_digest: String,
    /// Digest of the config files the setup was assembled from
    /// ([`ArmFiles::digest`](super::ArmFiles::digest)).
    pub files_digest: String,
    /// SHA-256 of this shard's trial CSV, as written.
    pub trials_csv_sha256: String,
    /// SHA-256 of this shard's decision CSV, as written.
    pub decisions_csv_sha256: String,
    /// The uncertainty levels, in column order.
    pub levels: Vec<Level>,
}

/// Where one shard's files are, in the folder it was written to.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ShardFiles {
    /// The manifest, `<object>-shard-<k>-of-<n>.toml`.
    pub manifest: PathBuf,
    /// The trial CSV, `<object>-shard-<k>-of-<n>-trials.csv`.
    pub trials_csv: PathBuf,
    /// The decision CSV, `<object>-shard-<k>-of-<n>-decisions.csv`.
    pub decisions_csv: PathBuf,
}

impl ShardFiles {
    /// The files of `object`'s shard `shard` in `dir`. The names differ from shard to shard, so
    /// every shard may write to the same folder.
    pub fn new(dir: &Path, object: &str, shard: Shard) -> ShardFiles {
        let stem = format!("{object}-shard-{}-of-{}", shard.index, shard.count);
        ShardFiles {
            manifest: dir.join(format!("{stem}.toml")),
            trials_csv: dir.join(format!("{stem}-trials.csv")),
            decisions_csv: dir.join(format!("{stem}-decisions.csv")),
        }
    }
}

fn sha256_of_file(path: &Path) -> Result<String> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path.display(), e))?;
    let mut key = CacheKey::new("wrt-shard-csv");
    key.add("contents", &bytes);
    Ok(key.hex())
}

/// Writes shard `shard`'s records of `object`'s experiment `params` into `dir`: its trial and
/// decision CSVs (as [`write_trials_csv`] and [`write_decisions_csv`] write them), then its
/// manifest, each atomically. The manifest comes last and holds the CSVs' digests, so a shard
/// that stopped half way is found missing or stale by the merge, never half read.
///
/// `files_digest` is [`ArmFiles::digest`](super::ArmFiles::digest) of the files the setup was
/// assembled from.
///
/// # Errors
/// [`ErrorKind::Io`](crate::ErrorKind::Io) naming the file;
/// [`ErrorKind::Parse`](crate::ErrorKind::Parse) if the parameters cannot be digested.
pub fn write_shard(
    dir: &Path,
    object: &str,
    params: &ExperimentParams,
    files_digest: &str,
    shard: Shard,
    records: &[TrialRecord],
) -> Result<ShardFiles> {
    let files = ShardFiles::new(dir, object, shard);
    // A manifest left by an earlier run would vouch for the CSVs about to be replaced.
    match std::fs::remove_file(&files.manifest) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
            return Err(Error::io(files.manifest.display(), e));
        }
        _ => {}
    }
    write_trials_csv(&files.trials_csv, records)?;
    write_decisions_csv(&files.decisions_csv, records)?;
    let mut params_key = CacheKey::new("wrt-experiment-params");
    params_key.add_value("params", params)?;
    let manifest = ShardManifest {
        format: MANIFEST_FORMAT,
        wrt_version: env!("CARGO_PKG_VERSION").to_owned(),
        object: object.to_owned(),
        shard: shard.index,
        shards: shard.count,
        seed: params.seed,
        trials: params.trials,
        controllers: params.controllers.clone(),
        params_digest: params_key.hex(),
        files_digest: files_digest.to_owned(),
        trials_csv_sha256: sha256_of_file(&files.trials_csv)?,
        decisions_csv_sha256: sha256_of_file(&files.decisions_csv)?,
        levels: params.levels.clone(),
    };
    let text = toml::to_string(&manifest)
        .map_err(|e| Error::io(files.manifest.display(), std::io::Error::other(e)))?;
    atomically(&files.manifest, |w| {
        w.write_all(text.as_bytes())
            .map_err(|e| Error::io(files.manifest.display(), e))
    })?;
    Ok(files)
}

/// Shards merged: the records of the whole run, in [`run`](super::run)'s order, and what the
/// run was.
#[derive(Debug, Clone, PartialEq)]
pub struct Merged {
    /// The object.
    pub object: String,
    /// Master seed.
    pub seed: u64,
    /// Trials per controller and level.
    pub trials: usize,
    /// The levels, in column order.
    pub levels: Vec<Level>,
    /// The controllers, in the order reported.
    pub controllers: Vec<ControllerKind>,
    /// How many shards were merged.
    pub shards: usize,
    /// Every trial's record, decision times included, in (level, controller, trial) order.
    pub records: Vec<TrialRecord>,
}

/// Is `name` a manifest's file name (`<object>-shard-<k>-of-<n>.toml`)?
fn is_manifest_name(name: &str) -> bool {
    name.strip_suffix(".toml")
        .and_then(|s| s.rsplit_once("-shard-"))
        .and_then(|(_, kn)| kn.split_once("-of-"))
        .is_some_and(|(k, n)| k.parse::<usize>().is_ok() && n.parse::<usize>().is_ok())
}

/// The manifests in `dir`, by file name.
fn manifests_in(dir: &Path) -> Result<Vec<(PathBuf, ShardManifest)>> {
    let io = |e| Error::io(dir.display(), e);
    let mut paths = Vec::new();
    for entry in std::fs::read_dir(dir).map_err(io)? {
        let path = entry.map_err(io)?.path();
        if path
            .file_name()
            .and_then(|n| n.to_str())
            .is_some_and(is_manifest_name)
        {
            paths.push(path);
        }
    }
    paths.sort();
    if paths.is_empty() {
        return Err(Error::shard_mismatch(
            dir.display(),
            "no shard manifest (<object>-shard-<k>-of-<n>.toml) in this folder",
        ));
    }
    paths
        .into_iter()
        .map(|path| {
            let text = std::fs::read_to_string(&path).map_err(|e| Error::io(path.display(), e))?;
            let m: ShardManifest =
                toml::from_str(&text).map_err(|e| Error::parse(path.display(), e))?;
            if m.format != MANIFEST_FORMAT {
                return Err(Error::shard_mismatch(
                    path.display(),
                    format!(
                        "manifest format {}, this wrt reads {MANIFEST_FORMAT}",
                        m.format
                    ),
                ));
            }
            Ok((path, m))
        })
        .collect()
}

/// The first field in which `m` differs from `first` and how, or `None`.
fn differs(m: &ShardManifest, first: &ShardManifest) -> Option<(&'static str, String, String)> {
    let pair = |name, a: &dyn fmt::Debug, b: &dyn fmt::Debug| {
        Some((name, format!("{a:?}"), format!("{b:?}")))
    };
    if m.object != first.object {
        pair("object", &m.object, &first.object)
    } else if m.shards != first.shards {
        pair("the shard count", &m.shards, &first.shards)
    } else if m.seed != first.seed {
        pair("seed", &m.seed, &first.seed)
    } else if m.trials != first.trials {
        pair("trials", &m.trials, &first.trials)
    } else if m.controllers != first.controllers {
        pair("controllers", &m.controllers, &first.controllers)
    } else if m.levels != first.levels {
        pair("levels", &m.levels, &first.levels)
    } else if m.params_digest != first.params_digest {
        pair(
            "the experiment parameters' digest",
            &m.params_digest,
            &first.params_digest,
        )
    } else if m.files_digest != first.files_digest {
        pair(
            "the config files' digest",
            &m.files_digest,
            &first.files_digest,
        )
    } else if m.wrt_version != first.wrt_version {
        pair("wrt_version", &m.wrt_version, &first.wrt_version)
    } else {
        None
    }
}

/// One row of a decision CSV.
#[derive(Deserialize)]
struct DecisionRow {
    controller: ControllerKind,
    level: usize,
    trial: usize,
    decision: usize,
    seconds: f64,
    uncovered: f64,
}

/// The records of one shard, checked against its manifest: the CSVs are the ones it vouches for
/// and hold exactly the shard's trials, each once.
fn read_shard(manifest_path: &Path, m: &ShardManifest, shard: Shard) -> Result<Vec<TrialRecord>> {
    let dir = manifest_path.parent().unwrap_or(Path::new("."));
    let files = ShardFiles::new(dir, &m.object, shard);
    for (csv, want) in [
        (&files.trials_csv, &m.trials_csv_sha256),
        (&files.decisions_csv, &m.decisions_csv_sha256),
    ] {
        if sha256_of_file(csv)? != *want {
            return Err(Error::shard_mismatch(
                csv.display(),
                format!(
                    "not the file {} was written with (rewritten since?)",
                    manifest_path.display()
                ),
            ));
        }
    }
    let path = &files.trials_csv;
    let mut reader = csv::Reader::from_path(path)
        .map_err(|e| Error::io(path.display(), std::io::Error::other(e)))?;
    let mut records = Vec::new();
    let mut at: HashMap<(ControllerKind, usize, usize), usize> = HashMap::new();
    for (row, r) in reader.deserialize::<TrialRecord>().enumerate() {
        let r = r.map_err(|e| Error::parse(path.display(), format!("row {}: {e}", row + 1)))?;
        let key = (r.controller, r.level, r.trial);
        let name = format!(
            "trial {} of level {} for {}",
            r.trial,
            r.level,
            r.controller.name()
        );
        if r.level >= m.levels.len() || !m.controllers.contains(&r.controller) {
            return Err(Error::shard_mismatch(
                path.display(),
                format!("{name}: no such level or controller in the experiment"),
            ));
        }
        if r.trial >= m.trials || !shard.contains(r.trial) {
            return Err(Error::shard_mismatch(
                path.display(),
                format!("{name} is not one of shard {shard}'s"),
            ));
        }
        if at.insert(key, records.len()).is_some() {
            return Err(Error::shard_mismatch(
                path.display(),
                format!("{name} appears twice"),
            ));
        }
        records.push(r);
    }
    for l in 0..m.levels.len() {
        for &c in &m.controllers {
            if let Some(t) =
                (0..m.trials).find(|&t| shard.contains(t) && !at.contains_key(&(c, l, t)))
            {
                return Err(Error::shard_mismatch(
                    path.display(),
                    format!("trial {t} of level {l} for {} is missing", c.name()),
                ));
            }
        }
    }
    let path = &files.decisions_csv;
    let mut reader = csv::Reader::from_path(path)
        .map_err(|e| Error::io(path.display(), std::io::Error::other(e)))?;
    for (row, d) in reader.deserialize::<DecisionRow>().enumerate() {
        let d = d.map_err(|e| Error::parse(path.display(), format!("row {}: {e}", row + 1)))?;
        let Some(&i) = at.get(&(d.controller, d.level, d.trial)) else {
            return Err(Error::shard_mismatch(
                path.display(),
                format!(
                    "row {}: trial {} of level {} for {} is not in {}",
                    row + 1,
                    d.trial,
                    d.level,
                    d.controller.name(),
                    files.trials_csv.display()
                ),
            ));
        };
        let r = &mut records[i];
        let valid = d.seconds.is_finite() && d.seconds >= 0.0 && (0.0..=1.0).contains(&d.uncovered);
        if d.decision != r.decide_seconds.len() || !valid {
            return Err(Error::shard_mismatch(
                path.display(),
                format!(
                    "row {}: decision {} ({} s, {} beyond the tables) after {} decisions of its trial",
                    row + 1,
                    d.decision,
                    d.seconds,
                    d.uncovered,
                    r.decide_seconds.len()
                ),
            ));
        }
        r.decide_seconds.push(d.seconds);
        r.uncovered.push(d.uncovered);
    }
    Ok(records)
}

/// Reads the shards that [`write_shard`] left in `dirs` (any number per folder) and merges them:
/// the records of the whole run, in [`run`](super::run)'s order.
///
/// # Errors
/// [`ErrorKind::ShardMismatch`](crate::ErrorKind::ShardMismatch) naming the file (or the
/// folder) when the shards do not fit together: a folder with no manifest; a manifest of
/// another format; a shard whose object, shard count, seed, trials, levels, controllers,
/// parameters, config files or wrt version differ from the first's; a shard given twice; a
/// shard missing; a CSV rewritten since its manifest; a trial missing, doubled or not the
/// shard's; a decision of no trial, out of order, or with a time or a mass beyond the tables
/// out of range.
/// [`ErrorKind::Io`](crate::ErrorKind::Io) or [`ErrorKind::Parse`](crate::ErrorKind::Parse)
/// naming a file that cannot be read or parsed.
pub fn merge_shards(dirs: &[impl AsRef<Path>]) -> Result<Merged> {
    let mut found = Vec::new();
    for dir in dirs {
        found.extend(manifests_in(dir.as_ref())?);
    }
    let Some((first_path, first)) = found.first() else {
        return Err(Error::shard_mismatch("merge", "no folders given"));
    };
    for (path, m) in &found[1..] {
        if let Some((field, got, want)) = differs(m, first) {
            return Err(Error::shard_mismatch(
                path.display(),
                format!("{field} is {got}, but {} has {want}", first_path.display()),
            ));
        }
    }
    let n = first.shards;
    let mut by_index: Vec<Option<&Path>> = vec![None; n];
    let mut shards = Vec::with_capacity(n);
    for (path, m) in &found {
        let shard =
            Shard::new(m.shard, m.shards).map_err(|e| Error::shard_mismatch(path.display(), e))?;
        let expected = ShardFiles::new(path.parent().unwrap_or(Path::new(".")), &m.object, shard);
        if expected.manifest != *path {
            return Err(Error::shard_mismatch(
                path.display(),
                format!(
                    "records shard {shard} of {:?}, so should be named {}",
                    m.object,
                    expected.manifest.display()
                ),
            ));
        }
        if let Some(other) = by_index[shard.index - 1].replace(path) {
            return Err(Error::shard_mismatch(
                path.display(),
                format!(
                    "shard {shard} is given twice: {} is the same shard",
                    other.display()
                ),
            ));
        }
        shards.push((path, m, shard));
    }
    let missing: Vec<String> = (1..=n)
        .filter(|k| by_index[k - 1].is_none())
        .map(|k| format!("{k}/{n}"))
        .collect();
    if !missing.is_empty() {
        let given: Vec<String> = dirs
            .iter()
            .map(|d| d.as_ref().display().to_string())
            .collect();
        return Err(Error::shard_mismatch(
            given.join(", "),
            format!(
                "shard {} of {:?} missing (the others are here)",
                missing.join(", "),
                first.object
            ),
        ));
    }
    let mut records =
        Vec::with_capacity(first.levels.len() * first.controllers.len() * first.trials);
    shards.sort_by_key(|s| s.2.index);
    for (path, m, shard) in shards {
        records.extend(read_shard(path, m, shard)?);
    }
    let position = |c: ControllerKind| first.controllers.iter().position(|&k| k == c);
    records.sort_by_key(|r| (r.level, position(r.controller), r.trial));
    Ok(Merged {
        object: first.object.clone(),
        seed: first.seed,
        trials: first.trials,
        levels: first.levels.clone(),
        controllers: first.controllers.clone(),
        shards: n,
        records,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ErrorKind;
    use crate::belief::Delta;
    use crate::policy::{ControllerParams, Ending, SelectionParams};

    fn params() -> ExperimentParams {
        ExperimentParams {
            levels: vec![Level {
                std_xy: 0.01,
                std_theta: 0.05,
            }],
            controllers: vec![ControllerKind::Robust, ControllerKind::OpenLoop],
            trials: 4,
            seed: 3,
            controller: ControllerParams {
                selection: SelectionParams {
                    delta: Delta::new(0.1).unwrap(),
                    failure_penalty: 1.0,
                    goals_inform: true,
                },
                max_attempts: 5,
            },
            guarded_script: None,
            lookahead: None,
        }
    }

    /// Records as `run` orders them, each with `trial + 1` decisions; trial `t` succeeds when
    /// `t` is even; trial 1 is off the grid.
    fn records(p: &ExperimentParams) -> Vec<TrialRecord> {
        let mut out = Vec::new();
        for level in 0..p.levels.len() {
            for &controller in &p.controllers {
                for trial in 0..p.trials {
                    let success = trial % 2 == 0;
                    out.push(TrialRecord {
                        controller,
                        level,
                        trial,
                        true_x: 0.1 * trial as f64 + 1e-17,
                        true_y: -0.3 / (1.0 + trial as f64),
                        true_theta: std::f64::consts::PI / 7.0,
                        on_grid: trial != 1,
                        success,
                        ending: if success {
                            Ending::Success
                        } else {
                            Ending::GaveUp
                        },
                        executions: trial + 1,
                        information_actions: trial,
                        final_entropy: 1.0 / 3.0,
                        decide_seconds: (0..=trial).map(|i| 1e-3 * (i + 1) as f64).collect(),
                        uncovered: (0..=trial).map(|i| 1e-7 / 3.0 * i as f64).collect(),
                    });
                }
            }
        }
        out
    }

    fn shard_of(records: &[TrialRecord], shard: Shard) -> Vec<TrialRecord> {
        records
            .iter()
            .filter(|r| shard.contains(r.trial))
            .cloned()
            .collect()
    }

    #[test]
    fn every_trial_is_in_exactly_one_shard() {
        for n in 1..6 {
            for t in 0..30 {
                let owners = (1..=n)
                    .filter(|&k| Shard::new(k, n).unwrap().contains(t))
                    .count();
                assert_eq!(owners, 1, "trial {t} of {n} shards");
            }
        }
        assert!(Shard::WHOLE.contains(17));
        assert_eq!("2/8".parse::<Shard>().unwrap(), Shard::new(2, 8).unwrap());
        for bad in ["0/3", "4/3", "3", "1/0", "-1/2", "x/y", ""] {
            let e = bad.parse::<Shard>().unwrap_err();
            assert_eq!(e.kind(), ErrorKind::InvalidConfig, "{bad}");
        }
    }

    #[test]
    fn merged_shards_give_back_every_record_in_run_order_with_its_decision_times() {
        let dir = tempfile::tempdir().unwrap();
        let p = params();
        let all = records(&p);
        for k in 1..=3 {
            let s = Shard::new(k, 3).unwrap();
            write_shard(dir.path(), "pitcher", &p, "files", s, &shard_of(&all, s)).unwrap();
        }
        let m = merge_shards(&[dir.path()]).unwrap();
        assert_eq!(m.records, all);
        assert_eq!((m.shards, m.trials, m.seed), (3, 4, 3));
        assert_eq!(m.levels, p.levels);
        assert_eq!(m.controllers, p.controllers);
    }

    /// Shard 1/2 written from `edit` of its records (digests and all, as a faulty writer would),
    /// shard 2/2 as it should be; the merge's error.
    fn merge_with_shard_1(edit: impl FnOnce(&mut Vec<TrialRecord>)) -> (Error, PathBuf) {
        let dir = tempfile::tempdir().unwrap();
        let p = params();
        let all = records(&p);
        let (one, two) = (Shard::new(1, 2).unwrap(), Shard::new(2, 2).unwrap());
        let mut first = shard_of(&all, one);
        edit(&mut first);
        let files = write_shard(dir.path(), "pitcher", &p, "files", one, &first).unwrap();
        write_shard(
            dir.path(),
            "pitcher",
            &p,
            "files",
            two,
            &shard_of(&all, two),
        )
        .unwrap();
        let e = merge_shards(&[dir.path()]).unwrap_err();
        assert_eq!(e.kind(), ErrorKind::ShardMismatch, "{e}");
        (e, files.trials_csv)
    }

    #[test]
    fn a_shard_missing_a_trial_is_refused_naming_its_csv_and_the_trial() {
        let (e, csv) = merge_with_shard_1(|r| {
            r.remove(1);
        });
        let want = format!(
            "{}: shard mismatch: trial 2 of level 0 for robust is missing",
            csv.display()
        );
        assert_eq!(e.to_string(), want);
    }

    #[test]
    fn a_shard_with_a_trial_twice_is_refused() {
        let (e, csv) = merge_with_shard_1(|r| {
            let again = r[0].clone();
            r.push(again);
        });
        let shown = e.to_string();
        assert!(
            shown.starts_with(&format!("{}: ", csv.display())),
            "{shown}"
        );
        assert!(
            shown.ends_with("trial 0 of level 0 for robust appears twice"),
            "{shown}"
        );
    }

    #[test]
    fn a_shard_with_another_shards_trial_is_refused() {
        let (e, _) = merge_with_shard_1(|r| {
            r[0].trial = 1;
        });
        assert!(
            e.to_string()
                .ends_with("trial 1 of level 0 for robust is not one of shard 1/2's"),
            "{e}"
        );
    }

    #[test]
    fn a_shard_of_a_level_or_controller_not_in_the_experiment_is_refused() {
        let (e, _) = merge_with_shard_1(|r| {
            r[0].controller = ControllerKind::RobustIg;
        });
        assert!(
            e.to_string()
                .ends_with("no such level or controller in the experiment"),
            "{e}"
        );
    }

    #[test]
    fn a_decision_with_a_mass_beyond_the_tables_out_of_range_is_refused() {
        let (e, _) = merge_with_shard_1(|r| {
            r[0].uncovered[0] = 1.5;
        });
        assert!(
            e.to_string()
                .contains("decision 0 (0.001 s, 1.5 beyond the tables) after 0 decisions"),
            "{e}"
        );
    }

    #[test]
    fn manifest_names_are_recognised_and_nothing_else() {
        for yes in ["pitcher-shard-1-of-3.toml", "my-box-shard-10-of-12.toml"] {
            assert!(is_manifest_name(yes), "{yes}");
        }
        for no in [
            "pitcher-shard-1-of-3-trials.csv",
            "pitcher-shard-a-of-3.toml",
            "experiment.toml",
            "pitcher-shard-1.toml",
        ] {
            assert!(!is_manifest_name(no), "{no}");
        }
    }
}

//! `wrt experiment --quick` on the simulated arm: same seed, same CSV; the CSV and the chart are
//! valid; every failure has a cause; `--bench` reports its figures; a bad script is named.

use std::path::{Path, PathBuf};
use std::process::Output;

use crate::support::run_wrt as wrt;

fn shipped(name: &str) -> String {
    std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("config")
            .join(name),
    )
    .unwrap()
}

/// Replaces `from` (which must occur) by `to`.
fn edit(text: String, from: &str, to: &str) -> String {
    assert!(
        text.contains(from),
        "the shipped config no longer has {from:?}"
    );
    text.replace(from, to)
}

/// The shipped configs made small enough for a debug build: a 3 x 3 x 3 relative table grid,
/// a 7 x 7 x 7 belief grid and the two smallest levels. Returns (experiment, tables) paths.
pub(crate) fn small_configs(dir: &Path) -> (String, String) {
    let mut experiment = shipped("experiment.toml");
    for (from, to) in [
        (
            "x = { resolution = 0.01, half_extent = 0.2 }",
            "x = { resolution = 0.02, half_extent = 0.06 }",
        ),
        (
            "y = { resolution = 0.01, half_extent = 0.2 }",
            "y = { resolution = 0.02, half_extent = 0.06 }",
        ),
        (
            "theta = { resolution = 0.05236, half_extent = 2.0944 }",
            "theta = { resolution = 0.1, half_extent = 0.3 }",
        ),
        (
            "  { std_xy = 0.05, std_theta = 0.26180 },   # 5 cm, 15 degrees\n",
            "",
        ),
        (
            "  { std_xy = 0.05, std_theta = 0.52360 },   # 5 cm, 30 degrees\n",
            "",
        ),
    ] {
        experiment = edit(experiment, from, to);
    }
    let path = |name: &str, text: &str| {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p.to_str().unwrap().to_owned()
    };
    (
        path("experiment.toml", &experiment),
        crate::support::coarse_tables_config(dir, (0.02, 0.02), (0.1, 0.1)),
    )
}

fn ok(o: Output) -> String {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8(o.stdout).unwrap()
}

const CONTROLLERS: [&str; 6] = [
    "perfect-info",
    "open-loop",
    "guarded-script",
    "robust",
    "robust-ig",
    "goal-directed",
];
const CAUSES: [&str; 5] = [
    "wrong-grasp",
    "knocked",
    "infeasible",
    "gave-up",
    "impossible-observation",
];

#[test]
fn quick_runs_are_reproducible_and_write_valid_csv_and_png() {
    let dir = tempfile::tempdir().unwrap();
    let (config, tables) = small_configs(dir.path());
    let cache = dir.path().join("cache");
    let run = |out: &PathBuf| {
        ok(wrt(&[
            "experiment",
            "--object",
            "pitcher",
            "--quick",
            "--trials",
            "3",
            "--seed",
            "7",
            "--config",
            &config,
            "--tables-config",
            &tables,
            "--cache",
            cache.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]))
    };
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    let stdout = run(&a);
    run(&b);
    let csv_a = std::fs::read(a.join("pitcher-trials.csv")).unwrap();
    assert_eq!(
        csv_a,
        std::fs::read(b.join("pitcher-trials.csv")).unwrap(),
        "same seed, different CSV"
    );
    for c in CONTROLLERS {
        assert!(stdout.contains(c), "the table lacks {c}:\n{stdout}");
    }

    let mut reader = csv::Reader::from_reader(csv_a.as_slice());
    let header = reader.headers().unwrap().clone();
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let (controller, level, success, ending) = (
        col("controller"),
        col("level"),
        col("success"),
        col("ending"),
    );
    let rows: Vec<csv::StringRecord> = reader.records().map(|r| r.unwrap()).collect();
    assert_eq!(rows.len(), 2 * CONTROLLERS.len() * 3);
    for c in CONTROLLERS {
        for l in ["0", "1"] {
            let n = rows
                .iter()
                .filter(|r| &r[controller] == c && &r[level] == l)
                .count();
            assert_eq!(n, 3, "{c} at level {l}");
        }
    }
    for r in &rows {
        match &r[success] {
            "true" => assert_eq!(&r[ending], "success", "{r:?}"),
            "false" => assert!(CAUSES.contains(&&r[ending]), "no cause: {r:?}"),
            other => panic!("success is {other:?}"),
        }
    }

    let png = std::fs::read(a.join("pitcher-success.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    let mut decoder = png::Decoder::new(std::io::Cursor::new(&png))
        .read_info()
        .unwrap();
    let mut pixels = vec![0; decoder.output_buffer_size()];
    let frame = decoder.next_frame(&mut pixels).unwrap();
    assert!(frame.width > 0 && frame.height > 0);
    // not a blank canvas: the bars and text differ from the background
    let first = &pixels[..3];
    assert!(pixels[..frame.buffer_size()].chunks(3).any(|p| p != first));
}

/// The trial CSV of `wrt experiment --object pitcher --quick --trials 3` on seed 1, with the experiment
/// config of [`small_configs`] and a finer relative table, against tests/golden/pitcher_experiment_quick_seed1.csv: pins the arm's
/// whole pipeline (tables with cell-integrated observations and goal fractions, the belief
/// update, the five controllers, the guarded script), as the point robot's golden files pin the
/// probe's. A change to the shipped experiment or tables config changes it too. `WRT_BLESS=1`
/// rewrites it (only for an intended change of behaviour).
#[test]
fn the_quick_pitcher_experiment_equals_the_golden_file() {
    let name = "pitcher_experiment_quick_seed1.csv";
    let dir = tempfile::tempdir().unwrap();
    let (config, _) = small_configs(dir.path());
    // relative transforms half as far apart as the belief cells (2 cm, 0.1 rad), so that each
    // cell's predictions and goal fraction integrate over three table cells per axis; at equal
    // steps the integration would be the centre's value and go unpinned
    let tables = crate::support::coarse_tables_config(dir.path(), (0.01, 0.02), (0.05, 0.1));
    let out = dir.path().join("out");
    ok(wrt(&[
        "experiment",
        "--object",
        "pitcher",
        "--quick",
        "--trials",
        "3",
        "--seed",
        "1",
        "--config",
        &config,
        "--tables-config",
        &tables,
        "--cache",
        dir.path().join("cache").to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]));
    let got = std::fs::read_to_string(out.join("pitcher-trials.csv")).unwrap();
    let golden = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden");
    let want_path = golden.join(name);
    if std::env::var_os("WRT_BLESS").is_some() {
        std::fs::create_dir_all(&golden).unwrap();
        std::fs::write(&want_path, &got).unwrap();
    }
    let want = std::fs::read_to_string(&want_path)
        .unwrap_or_else(|e| panic!("{}: {e}", want_path.display()));
    assert_eq!(got, want, "{name} differs from the golden file");
}

#[test]
fn bench_reports_rates_and_decision_times_as_json() {
    let dir = tempfile::tempdir().unwrap();
    let (config, tables) = small_configs(dir.path());
    let cache = dir.path().join("cache");
    let stdout = ok(wrt(&[
        "experiment",
        "--bench",
        "--trials",
        "1",
        "--config",
        &config,
        "--tables-config",
        &tables,
        "--cache",
        cache.to_str().unwrap(),
    ]));
    let v: serde_json::Value = serde_json::from_str(stdout.trim()).unwrap();
    assert_eq!(v["trials"], 2 * 2 * CONTROLLERS.len());
    for c in ["robust", "robust-ig", "goal-directed"] {
        let t = &v["decision_times"][c];
        assert!(t["decisions"].as_u64().unwrap() > 0, "{c}: {t}");
        let (median, p99) = (
            t["median_ms"].as_f64().unwrap(),
            t["p99_ms"].as_f64().unwrap(),
        );
        assert!(0.0 <= median && median <= p99, "{c}: {t}");
    }
    for k in [
        "trials_per_second",
        "open_loop_trials_per_second",
        "robust_ig_decision_median_ms",
        "robust_ig_decision_p99_ms",
    ] {
        let x = v[k].as_f64().unwrap_or(f64::NAN);
        assert!(x.is_finite() && x > 0.0, "{k} = {}", v[k]);
    }
    assert!(v["robust_ig_decision_p99_ms"].as_f64() >= v["robust_ig_decision_median_ms"].as_f64());
}

#[test]
fn a_script_in_millimetres_is_named_before_any_table_is_built() {
    let dir = tempfile::tempdir().unwrap();
    let config = dir.path().join("experiment.toml");
    std::fs::write(
        &config,
        edit(
            shipped("experiment.toml"),
            "{ move = [0.0, 0.07, 0.0], until_touch = true }",
            "{ move = [0.0, 70.0, 0.0], until_touch = true }",
        ),
    )
    .unwrap();
    let o = wrt(&[
        "experiment",
        "--object",
        "pitcher",
        "--quick",
        "--config",
        config.to_str().unwrap(),
        "--cache",
        dir.path().join("cache").to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("experiment.toml: guarded_script.pitcher: steps[1].move")
            && err.contains("millimetres"),
        "{err}"
    );
    assert!(
        !dir.path().join("cache").exists(),
        "tables were built first"
    );
}

/// The arguments of a small pitcher run (the configs of [`small_configs`]), then `extra`.
fn small_run(config: &str, tables: &str, cache: &Path, out: &Path, extra: &[&str]) -> Output {
    let mut args = vec![
        "experiment",
        "--quick",
        "--config",
        config,
        "--tables-config",
        tables,
        "--cache",
        cache.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    if !extra.contains(&"--object") {
        args.extend(["--object", "pitcher"]);
    }
    if !extra.contains(&"--seed") {
        args.extend(["--seed", "7"]);
    }
    if !extra.contains(&"--trials") {
        args.extend(["--trials", "4"]);
    }
    args.extend(extra);
    wrt(&args)
}

/// The deterministic part of a report: the lines before the first decision time.
fn table_part(stdout: &str) -> String {
    stdout
        .lines()
        .take_while(|l| !l.contains(" decision time: "))
        .map(|l| format!("{l}\n"))
        .collect()
}

/// The decision CSV without its wall-time column (the fifth): which decisions were made, by
/// which trial, in which order.
fn decisions_without_times(path: &Path) -> Vec<String> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .map(|l| {
            // controller,level,trial,decision,seconds,uncovered: all but the wall time.
            let mut fields: Vec<&str> = l.split(',').collect();
            fields.remove(4);
            fields.join(",")
        })
        .collect()
}

/// `merge` with `dirs`, which must fail; its stderr.
fn refused_merge(dirs: &[&Path], out: &Path) -> String {
    let mut args = vec!["experiment", "merge"];
    args.extend(dirs.iter().map(|d| d.to_str().unwrap()));
    args.extend(["--out", out.to_str().unwrap()]);
    let o = wrt(&args);
    assert!(!o.status.success(), "the merge of {dirs:?} succeeded");
    assert!(
        !out.join("pitcher-trials.csv").exists(),
        "a refused merge wrote its output"
    );
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let p = e.unwrap().path();
        std::fs::copy(&p, to.join(p.file_name().unwrap())).unwrap();
    }
}

/// Three shards (two written to one folder, one to another) merged give the unsharded run's
/// trial CSV, chart and table byte for byte, and its decision CSV but for the wall times; every
/// way of giving shards that do not fit together is refused, naming the file.
#[test]
fn three_shards_merge_into_the_unsharded_run_and_misfits_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let (config, tables) = small_configs(d);
    let cache = d.join("cache");
    let run = |out: &Path, extra: &[&str]| ok(small_run(&config, &tables, &cache, out, extra));

    let whole = d.join("whole");
    let whole_stdout = run(&whole, &[]);
    let (s12, s3) = (d.join("s12"), d.join("s3"));
    run(&s12, &["--shard", "1/3"]);
    run(&s12, &["--shard", "2/3"]);
    run(&s3, &["--shard", "3/3"]);
    let merged = d.join("merged");
    let merged_stdout = ok(wrt(&[
        "experiment",
        "merge",
        s12.to_str().unwrap(),
        s3.to_str().unwrap(),
        "--out",
        merged.to_str().unwrap(),
    ]));
    for name in ["pitcher-trials.csv", "pitcher-success.png"] {
        assert!(
            std::fs::read(whole.join(name)).unwrap() == std::fs::read(merged.join(name)).unwrap(),
            "merged {name} differs from the unsharded run's"
        );
    }
    let table = table_part(&whole_stdout);
    assert!(
        table.starts_with("pitcher: 4 trials per cell, seed 7\n"),
        "{table}"
    );
    for c in CONTROLLERS {
        assert!(table.contains(c), "the table lacks {c}:\n{table}");
    }
    assert_eq!(table_part(&merged_stdout), table);
    let decisions = decisions_without_times(&whole.join("pitcher-decisions.csv"));
    assert!(
        decisions.iter().any(|l| l.starts_with("robust-ig,")),
        "no robust-ig decision: {decisions:?}"
    );
    assert_eq!(
        decisions_without_times(&merged.join("pitcher-decisions.csv")),
        decisions
    );
    for c in CONTROLLERS {
        let decided = decisions.iter().any(|l| l.starts_with(&format!("{c},")));
        assert_eq!(
            merged_stdout.contains(&format!("{c:<14} decision time: median ")),
            decided,
            "decision time of {c} (decided: {decided}):\n{merged_stdout}"
        );
    }

    let o = small_run(
        &config,
        &tables,
        &cache,
        &d.join("five"),
        &["--shard", "5/5"],
    );
    assert!(!o.status.success(), "5 shards of 4 trials ran");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("5/5: more shards than the 4 trials"), "{err}");

    let refused = d.join("refused");
    let manifest = |dir: &Path, k: usize, n: usize| {
        dir.join(format!("pitcher-shard-{k}-of-{n}.toml"))
            .display()
            .to_string()
    };
    let err = refused_merge(&[&s12], &refused);
    assert!(err.contains("shard 3/3 of \"pitcher\" missing"), "{err}");

    let empty = d.join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    let err = refused_merge(&[&s12, &s3, &empty], &refused);
    assert!(
        err.contains(&format!(
            "{}: shard mismatch: no shard manifest",
            empty.display()
        )),
        "{err}"
    );

    let again = d.join("again");
    copy_dir(&s3, &again);
    let err = refused_merge(&[&s12, &s3, &again], &refused);
    assert!(
        err.contains(&format!(
            "{}: shard mismatch: shard 3/3 is given twice",
            manifest(&again, 3, 3)
        )),
        "{err}"
    );

    let other_seed = d.join("seed8");
    run(&other_seed, &["--shard", "3/3", "--seed", "8"]);
    let err = refused_merge(&[&s12, &other_seed], &refused);
    assert!(
        err.contains(&format!(
            "{}: shard mismatch: seed is 8, but",
            manifest(&other_seed, 3, 3)
        )),
        "{err}"
    );

    let other_trials = d.join("trials5");
    run(&other_trials, &["--shard", "3/3", "--trials", "5"]);
    let err = refused_merge(&[&s12, &other_trials], &refused);
    assert!(err.contains("shard mismatch: trials is 5, but"), "{err}");

    let four = d.join("four");
    run(&four, &["--shard", "4/4"]);
    let err = refused_merge(&[&s12, &s3, &four], &refused);
    assert!(
        err.contains(&format!(
            "{}: shard mismatch: the shard count is 4, but",
            manifest(&four, 4, 4)
        )),
        "{err}"
    );

    // another sensor noise: not an experiment parameter, but in the config files' digest
    let noisier = d.join("noisier.toml");
    std::fs::write(
        &noisier,
        edit(
            std::fs::read_to_string(&config).unwrap(),
            "joint_sigma = 0.001",
            "joint_sigma = 0.002",
        ),
    )
    .unwrap();
    let other_files = d.join("noisier");
    ok(small_run(
        noisier.to_str().unwrap(),
        &tables,
        &cache,
        &other_files,
        &["--shard", "3/3"],
    ));
    let err = refused_merge(&[&s12, &other_files], &refused);
    assert!(
        err.contains(&format!(
            "{}: shard mismatch: the config files' digest",
            manifest(&other_files, 3, 3)
        )),
        "{err}"
    );

    let other_object = d.join("box");
    run(&other_object, &["--shard", "3/3", "--object", "box"]);
    let err = refused_merge(&[&s12, &other_object], &refused);
    assert!(
        err.contains("shard mismatch: object is \"box\", but"),
        "{err}"
    );

    let edited = d.join("edited");
    copy_dir(&s3, &edited);
    let csv = edited.join("pitcher-shard-3-of-3-trials.csv");
    let text = std::fs::read_to_string(&csv).unwrap();
    let flipped = if text.contains(",true,") {
        text.replacen(",true,", ",false,", 1)
    } else {
        text.replacen(",false,", ",true,", 1)
    };
    assert_ne!(text, flipped, "the edit changed nothing");
    std::fs::write(&csv, flipped).unwrap();
    let err = refused_merge(&[&s12, &edited], &refused);
    assert!(
        err.contains(&format!("{}: shard mismatch: not the file", csv.display())),
        "{err}"
    );
}

#[test]
fn a_bad_shard_is_refused_before_any_table_is_built() {
    let dir = tempfile::tempdir().unwrap();
    let cache = dir.path().join("cache");
    for (shard, says) in [
        ("0/3", "1 <= K <= N"),
        ("4/3", "1 <= K <= N"),
        ("2", "is not K/N"),
        ("a/b", "is not K/N"),
    ] {
        let o = wrt(&[
            "experiment",
            "--object",
            "pitcher",
            "--shard",
            shard,
            "--cache",
            cache.to_str().unwrap(),
        ]);
        assert!(!o.status.success(), "--shard {shard} ran");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(says), "--shard {shard}: {err}");
    }
    assert!(!cache.exists(), "tables were built first");
}

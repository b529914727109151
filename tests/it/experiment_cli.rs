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
            "x = { resolution = 0.01, half_extent = 0.12 }",
            "x = { resolution = 0.02, half_extent = 0.06 }",
        ),
        (
            "y = { resolution = 0.01, half_extent = 0.12 }",
            "y = { resolution = 0.02, half_extent = 0.06 }",
        ),
        (
            "theta = { resolution = 0.05236, half_extent = 0.7854 }",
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

const CONTROLLERS: [&str; 5] = [
    "perfect-info",
    "open-loop",
    "guarded-script",
    "robust",
    "robust-ig",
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

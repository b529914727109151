//! `wrt episode` on a coarse arm grid: the table, one picture per step, the same for a seed;
//! bad arguments are named.

use std::collections::HashSet;
use std::path::Path;

use crate::support::run_wrt as wrt;

/// `name` of config/ with some lines replaced, written to `dir`.
fn coarse(dir: &Path, name: &str, replace: &[(&str, &str)]) -> String {
    let mut text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("config")
            .join(name),
    )
    .unwrap();
    for (from, to) in replace {
        assert!(text.contains(from), "{name} has no {from:?}");
        text = text.replace(from, to);
    }
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path.to_str().unwrap().to_owned()
}

/// A 5 x 5 x 5 belief grid and 3 x 3 x 3 relative tables, so that a debug build is quick.
fn configs(dir: &Path) -> (String, String) {
    let experiment = coarse(
        dir,
        "experiment.toml",
        &[
            (
                "x = { resolution = 0.01, half_extent = 0.2 }",
                "x = { resolution = 0.01, half_extent = 0.02 }",
            ),
            (
                "y = { resolution = 0.01, half_extent = 0.2 }",
                "y = { resolution = 0.01, half_extent = 0.02 }",
            ),
            (
                "theta = { resolution = 0.05236, half_extent = 2.0944 }",
                "theta = { resolution = 0.1, half_extent = 0.2 }",
            ),
        ],
    );
    let tables = crate::support::coarse_tables_config(dir, (0.02, 0.02), (0.1, 0.1));
    (experiment, tables)
}

use crate::support::decode_rgb_png as decode;

#[test]
fn episode_prints_its_steps_and_writes_one_picture_each_the_same_for_a_seed() {
    let dir = tempfile::tempdir().unwrap();
    let (experiment, tables) = configs(dir.path());
    let cache = dir.path().join("cache");
    let run = |out: &Path| {
        let o = wrt(&[
            "episode",
            "--object",
            "box",
            "--level",
            "3",
            "--controller",
            "robust-ig",
            "--seed",
            "7",
            "--panel",
            "200",
            "--config",
            &experiment,
            "--tables",
            &tables,
            "--cache",
            cache.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8(o.stdout).unwrap()
    };
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    let first = run(&a);
    let second = run(&b);
    assert!(first.starts_with("box at level 3 (5cm/15deg), robust-ig controller, seed 7, trial 0"));
    assert!(
        first.contains("true pose (hidden)") && first.contains("outcome: "),
        "{first}"
    );
    let rows: Vec<&str> = first
        .lines()
        .filter(|l| l.trim_start().starts_with(|c: char| c.is_ascii_digit()))
        .collect();
    assert!(!rows.is_empty(), "{first}");
    for (i, row) in rows.iter().enumerate() {
        assert!(
            row.trim_start().starts_with(&format!("{} ", i + 1)),
            "{row}"
        );
        assert!(row.contains("information") || row.contains("goal"), "{row}");
    }
    let strip = |s: &str| {
        s.replace(a.to_str().unwrap(), "")
            .replace(b.to_str().unwrap(), "")
    };
    assert_eq!(strip(&first), strip(&second), "same seed, other steps");
    let mut files: Vec<String> = std::fs::read_dir(&a)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    files.sort();
    let expected: Vec<String> = (1..=rows.len())
        .map(|i| format!("step-{i:02}.png"))
        .collect();
    assert_eq!(files, expected);
    for f in &files {
        let (w, h, rgb) = decode(&a.join(f));
        assert_eq!((w, h), (1000, 244));
        let colours: HashSet<&[u8]> = rgb.chunks_exact(3).collect();
        assert!(colours.len() > 50, "{f}: {} colours", colours.len());
        assert_eq!(
            std::fs::read(a.join(f)).unwrap(),
            std::fs::read(b.join(f)).unwrap(),
            "{f}"
        );
    }
}

#[test]
fn episode_refuses_bad_arguments_naming_them() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("a-file");
    std::fs::write(&file, b"x").unwrap();
    let out = dir.path().join("out");
    let under_file = file.join("sub");
    let under_file = under_file.to_str().unwrap();
    let cases: [(&[&str], &str); 5] = [
        (
            &["--object", "box", "--level", "1", "--out", under_file],
            "creating",
        ),
        (&["--object", "box", "--level", "0"], "--level: 0"),
        (&["--object", "box", "--level", "5"], "--level: 5"),
        (
            &["--object", "box", "--level", "1", "--controller", "best"],
            "best",
        ),
        (
            &["--object", "no-such-object", "--level", "1"],
            "no-such-object",
        ),
    ];
    for (args, expected) in cases {
        let mut all = vec!["episode"];
        all.extend_from_slice(args);
        if !args.contains(&"--out") {
            all.extend(["--out", out.to_str().unwrap()]);
        }
        let o = wrt(&all);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{args:?} succeeded");
        assert!(err.contains(expected), "{args:?}: {err}");
        // nothing drawn (the folder itself is made before the tables are loaded)
        let written = std::fs::read_dir(&out).map_or(0, |d| d.count());
        assert_eq!(written, 0, "{args:?}");
    }
}

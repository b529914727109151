//! `wrt render scene`: writes a picture; bad arguments fail with messages naming them.

use crate::support::run_wrt as wrt;

#[test]
fn render_scene_writes_a_png_of_arm_hand_and_pitcher() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("scene.png");
    let o = wrt(&[
        "render",
        "scene",
        "--object",
        "pitcher",
        "--joints",
        "0.1857,0.9703,-0.3660,1.6232,0.5132,0.6452,1.1201",
        "--hand",
        "0,1.35,1.88,1.35",
        "--pose",
        "0.55,0,0",
        "--close-up",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let bytes = std::fs::read(&out).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
}

#[test]
fn render_scene_refuses_bad_arguments_naming_them() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("bad.png");
    let out = out.to_str().unwrap();
    let cases: [(&[&str], &str); 5] = [
        (&["--joints", "0,0.6,0,1.9"], "--joints needs 7"),
        (&["--joints", "0,0.6,0,1.9,0,0.64,NaN"], "not a finite"),
        (&["--joints", "0,0.6,0,1.9,0,0.64,9"], "wam/palm_yaw_joint"),
        (&["--hand", "0,1,1"], "--hand needs 4"),
        (&["--object", "no-such-object"], "no-such-object"),
    ];
    for (args, expected) in cases {
        let mut all = vec!["render", "scene", "--out", out];
        all.extend_from_slice(args);
        let o = wrt(&all);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{args:?} succeeded");
        assert!(err.contains(expected), "{args:?}: {err}");
        assert!(!std::path::Path::new(out).exists());
    }
}

#[test]
fn render_omega_draws_the_matrix_and_names_an_unknown_wrt() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("omega.png");
    let run = wrt;
    let o = run(&[
        "render",
        "omega",
        "--object",
        "box",
        "--wrt",
        "top_grasp",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&out).unwrap()));
    let info = decoder.read_info().unwrap().info().clone();
    assert_eq!((info.width, info.height), (960, 990));
    let o = run(&[
        "render",
        "omega",
        "--object",
        "box",
        "--wrt",
        "no_such",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("no_such") && err.contains("top_grasp"),
        "{err}"
    );
}

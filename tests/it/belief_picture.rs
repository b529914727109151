//! The belief picture: balls at the grid points, radius by probability; bad input is typed.

use std::collections::HashSet;
use std::path::Path;
use std::sync::Arc;
use wrt::ErrorKind;
use wrt::belief::{AxisConfig, Belief, CellIndex, GaussianPrior, Grid, GridConfig, Likelihood};
use wrt::render::Rgb;
use wrt::render::belief::{BeliefPicture, CellValues, belief_png, cells_png, cells_rgb};
use wrt::world::Pose2;

fn grid() -> Arc<Grid> {
    let axis = AxisConfig {
        resolution: 0.01,
        half_extent: 0.03,
    };
    Arc::new(
        Grid::new(&GridConfig {
            nominal: Pose2::new(0.55, 0.0, 0.0),
            x: axis,
            y: axis,
            theta: AxisConfig {
                resolution: 0.1,
                half_extent: 0.2,
            },
        })
        .unwrap(),
    )
}

fn prior() -> Belief {
    let g = grid();
    let p = GaussianPrior {
        mean: Pose2::new(0.55, 0.0, 0.0),
        std: [0.015, 0.015, 0.1],
    };
    Belief::gaussian(g, &p, 1e-9).unwrap()
}

fn small() -> BeliefPicture {
    BeliefPicture {
        width: 320,
        height: 260,
        title: "prior".into(),
        ..BeliefPicture::default()
    }
}

fn decode(path: &Path) -> (u32, u32, Vec<u8>) {
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    buf.truncate(info.buffer_size());
    assert_eq!(info.color_type, png::ColorType::Rgb);
    (info.width, info.height, buf)
}

fn count(rgb: &[u8], colour: Rgb) -> usize {
    rgb.chunks_exact(3)
        .filter(|p| p == &[colour.0, colour.1, colour.2])
        .count()
}

#[test]
fn a_belief_picture_is_a_valid_png_with_balls_of_the_belief_colour() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("prior.png");
    let opts = small();
    belief_png(&path, &prior(), &opts).unwrap();
    let (w, h, rgb) = decode(&path);
    assert_eq!((w, h), (opts.width, opts.height));
    let colours: HashSet<&[u8]> = rgb.chunks_exact(3).collect();
    assert!(colours.len() > 10, "{} colours", colours.len());
    // filled balls of the belief colour cover a visible part of the picture
    let balls = count(&rgb, opts.colour);
    assert!(balls > 500, "{balls} ball pixels");
    // no temporary file is left beside the picture
    let names: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
    assert_eq!(names.len(), 1);
}

#[test]
fn a_concentrated_belief_draws_one_ball_of_the_maximum_size() {
    let g = grid();
    let centre = g.locate(&Pose2::new(0.55, 0.0, 0.0)).unwrap();
    let one = Belief::from_masses(g.clone(), vec![centre], vec![1.0], 0.0, 0.0).unwrap();
    let spread = prior();
    let opts = small();
    let a = cells_rgb(&CellValues::of_belief(&one), None, &opts).unwrap();
    let b = cells_rgb(&CellValues::of_belief(&spread), None, &opts).unwrap();
    let disc = count(&a, opts.colour);
    // one filled disc of radius max_radius less its one-pixel outline
    let r = opts.max_radius - 1.0;
    let area = std::f64::consts::PI * r * r;
    assert!(
        (disc as f64) > 0.7 * area && (disc as f64) < 1.3 * area,
        "{disc} px for a disc of about {area:.0}"
    );
    assert!(count(&b, opts.colour) > disc, "many balls cover more");
}

#[test]
fn floor_and_top_leave_out_small_cells() {
    let b = prior();
    let all = BeliefPicture {
        floor: 0.0,
        top: None,
        ..small()
    };
    let top1 = BeliefPicture {
        top: Some(1),
        ..all.clone()
    };
    let high_floor = BeliefPicture {
        floor: 0.99,
        ..all.clone()
    };
    let v = CellValues::of_belief(&b);
    let n_all = count(&cells_rgb(&v, None, &all).unwrap(), all.colour);
    let n_top = count(&cells_rgb(&v, None, &top1).unwrap(), all.colour);
    let n_floor = count(&cells_rgb(&v, None, &high_floor).unwrap(), all.colour);
    assert!(n_top < n_all, "{n_top} vs {n_all}");
    // the Gaussian's mode is one cell: a 99 % floor keeps only it
    assert_eq!(n_floor, n_top);
}

struct Ramp;

impl Likelihood for Ramp {
    fn likelihood(&self, cell: CellIndex) -> f64 {
        f64::from(cell % 7)
    }

    fn failed_likelihood(&self) -> f64 {
        0.0
    }
}

#[test]
fn balls_coloured_by_a_likelihood_use_the_colour_scale() {
    let b = prior();
    let opts = small();
    let size = CellValues::of_belief(&b);
    let colour =
        CellValues::of_likelihood(b.grid().clone(), b.cells().iter().copied(), &Ramp).unwrap();
    assert_eq!(colour.get(b.cells()[3]), f64::from(b.cells()[3] % 7));
    let rgb = cells_rgb(&size, Some(&colour), &opts).unwrap();
    assert_eq!(
        count(&rgb, opts.colour),
        0,
        "coloured balls replace the plain colour"
    );
    let plain = cells_rgb(&size, None, &opts).unwrap();
    assert_ne!(rgb, plain);
}

#[test]
fn bad_input_is_a_typed_error_naming_what_was_wrong() {
    let g = grid();
    let opts = small();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("x.png");
    // all the mass on `failed`: no cell to draw
    let failed = Belief::from_masses(g.clone(), vec![], vec![], 1.0, 0.0).unwrap();
    let e = belief_png(&out, &failed, &opts).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::Render, "{e}");
    assert!(e.to_string().contains("nothing to draw"), "{e}");
    let zeros = CellValues::new(g.clone(), vec![0, 1], vec![0.0, 0.0]).unwrap();
    assert_eq!(
        cells_png(&out, &zeros, None, &opts).unwrap_err().kind(),
        ErrorKind::Render
    );
    assert!(!out.exists());

    let e = CellValues::new(g.clone(), vec![0, 1], vec![0.5]).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::ShapeMismatch, "{e}");
    let e = CellValues::new(g.clone(), vec![g.len() as CellIndex], vec![0.5]).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::ShapeMismatch, "{e}");
    for v in [f64::NAN, -0.1, f64::INFINITY] {
        let e = CellValues::new(g.clone(), vec![4], vec![v]).unwrap_err();
        assert_eq!(e.kind(), ErrorKind::InvalidConfig, "{e}");
        assert!(e.to_string().contains("cell 4"), "{e}");
    }
    let e = CellValues::of_likelihood(g.clone(), [g.len() as CellIndex + 3], &Ramp).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::ShapeMismatch, "{e}");

    let b = prior();
    let bad_opts: [(BeliefPicture, &str); 7] = [
        (
            BeliefPicture {
                max_per_axis: 0,
                ..small()
            },
            "max_per_axis",
        ),
        (
            BeliefPicture {
                width: 10,
                ..small()
            },
            "width",
        ),
        (
            BeliefPicture {
                max_radius: f64::NAN,
                ..small()
            },
            "max_radius",
        ),
        (
            BeliefPicture {
                floor: 1.0,
                ..small()
            },
            "floor",
        ),
        (
            BeliefPicture {
                top: Some(0),
                ..small()
            },
            "top",
        ),
        (
            BeliefPicture {
                yaw: f64::INFINITY,
                ..small()
            },
            "yaw",
        ),
        (
            BeliefPicture {
                mark: Some(Pose2::new(f64::NAN, 0.0, 0.0)),
                ..small()
            },
            "mark",
        ),
    ];
    for (o, field) in bad_opts {
        let e = belief_png(&out, &b, &o).unwrap_err();
        assert_eq!(e.kind(), ErrorKind::InvalidConfig, "{e}");
        assert!(e.to_string().contains(field), "{field}: {e}");
    }

    // colour values over another grid
    let other = CellValues::new(super::support::grid_with_cells(3), vec![0], vec![1.0]).unwrap();
    let e = cells_rgb(&CellValues::of_belief(&b), Some(&other), &opts).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::ShapeMismatch, "{e}");

    // an output folder that does not exist (or cannot be written) is an Io error naming the path
    let missing = dir.path().join("no-such-dir").join("b.png");
    let e = belief_png(&missing, &b, &opts).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::Io, "{e}");
    assert!(e.to_string().contains("no-such-dir"), "{e}");
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let ro = dir.path().join("read-only");
        std::fs::create_dir(&ro).unwrap();
        std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o555)).unwrap();
        // root writes anywhere: only check where permissions are enforced
        if std::fs::write(ro.join("probe"), b"x").is_err() {
            let e = belief_png(&ro.join("b.png"), &b, &opts).unwrap_err();
            assert_eq!(e.kind(), ErrorKind::Io, "{e}");
            assert!(e.to_string().contains("read-only"), "{e}");
        }
        std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o755)).unwrap();
    }
}

#[test]
fn same_belief_same_picture() {
    let opts = BeliefPicture {
        mark: Some(Pose2::new(0.56, 0.01, 0.1)),
        ..small()
    };
    let v = CellValues::of_belief(&prior());
    assert_eq!(
        cells_rgb(&v, None, &opts).unwrap(),
        cells_rgb(&v, None, &opts).unwrap()
    );
}

#[test]
fn a_fine_grid_is_summed_into_display_bins() {
    let b = prior();
    let v = CellValues::of_belief(&b);
    let fine = BeliefPicture {
        floor: 0.0,
        top: None,
        ..small()
    };
    // 7 x 7 x 5 cells in bins of at most 2 per axis: one ball per bin, mass summed
    let binned = BeliefPicture {
        max_per_axis: 2,
        ..fine.clone()
    };
    let one = BeliefPicture {
        max_per_axis: 1,
        ..fine.clone()
    };
    let a = cells_rgb(&v, None, &fine).unwrap();
    let c = cells_rgb(&v, None, &binned).unwrap();
    let d = cells_rgb(&v, None, &one).unwrap();
    assert_ne!(a, c);
    // a single bin holds everything: one ball of the largest size, as for a one-cell belief
    let g = b.grid().clone();
    let centre = g.locate(&Pose2::new(0.55, 0.0, 0.0)).unwrap();
    let single = Belief::from_masses(g, vec![centre], vec![1.0], 0.0, 0.0).unwrap();
    let e = cells_rgb(&CellValues::of_belief(&single), None, &fine).unwrap();
    let (nd, ne) = (count(&d, fine.colour), count(&e, fine.colour));
    assert!(nd.abs_diff(ne) * 10 < ne, "{nd} vs {ne}");
    assert!(count(&c, fine.colour) > nd);
}

#[test]
fn averaged_values_show_the_mean_of_a_bin_not_the_sum() {
    let g = grid();
    // 7 cells along x in bins of 2: the last bin holds one cell
    let cells: Vec<CellIndex> = (0..g.len() as CellIndex).collect();
    let ones = vec![1.0; cells.len()];
    let opts = BeliefPicture {
        floor: 0.0,
        top: None,
        max_per_axis: 4,
        ..small()
    };
    let summed = CellValues::new(g.clone(), cells.clone(), ones.clone()).unwrap();
    let averaged = summed.clone().averaged();
    assert!(averaged.is_averaged() && !summed.is_averaged());
    let from_likelihood = CellValues::of_likelihood(g.clone(), cells, &Ramp).unwrap();
    assert!(from_likelihood.is_averaged());
    // a constant averaged field draws every bin at the largest size: more ball pixels than
    // the summed one, whose edge bins (fewer cells) are smaller
    let a = count(&cells_rgb(&averaged, None, &opts).unwrap(), opts.colour);
    let s = count(&cells_rgb(&summed, None, &opts).unwrap(), opts.colour);
    assert!(a > s, "{a} vs {s}");
}

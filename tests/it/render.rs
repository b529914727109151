//! The PNG renderer: a real file of the right size, with the object where the layout says.

use nalgebra::{Isometry3, Point3, Vector3};
use parry3d_f64::shape::{Ball, HalfSpace};
use wrt::ErrorKind;
use wrt::render::{self, Item, ItemKind, RenderOptions, Rgb};
use wrt::world::{Object, Pose2, Scene, Table};

fn pitcher_scene() -> Scene {
    let table = Table::new(-0.35, [0.6, 0.0], [0.8, 1.2], 0.04).unwrap();
    Scene::new(
        table,
        Object::load("pitcher").unwrap(),
        Pose2::new(0.55, 0.05, 0.4),
    )
    .unwrap()
}

fn options() -> RenderOptions {
    RenderOptions {
        width: 900,
        height: 450,
        title: "pitcher on the table".into(),
        // The table is large: frame the pitcher so it spans many pixels.
        bounds: Some((
            Point3::new(0.35, -0.15, -0.40),
            Point3::new(0.75, 0.25, -0.05),
        )),
        ..RenderOptions::default()
    }
}

fn decode(path: &std::path::Path) -> (png::OutputInfo, Vec<u8>) {
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    buf.truncate(info.buffer_size());
    (info, buf)
}

fn pixel(buf: &[u8], width: u32, (c, r): (i32, i32)) -> [u8; 3] {
    let i = (r as usize * width as usize + c as usize) * 3;
    [buf[i], buf[i + 1], buf[i + 2]]
}

/// Blue dominates the object's shades; the table is brown, the background white or grey.
fn is_object_colour(p: [u8; 3]) -> bool {
    u16::from(p[2]) > u16::from(p[0]) + 40 && p[2] > p[1]
}

#[test]
fn pitcher_scene_png_has_the_object_where_the_layout_puts_it() {
    let scene = pitcher_scene();
    let bodies = scene.bodies();
    let items = render::world_items(&bodies);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("scene.png");
    let opts = options();
    let layout = render::scene_png(&path, &items, &opts).unwrap();
    let (info, buf) = decode(&path);
    assert_eq!((info.width, info.height), (opts.width, opts.height));
    assert_eq!(info.color_type, png::ColorType::Rgb);
    // No temporary file is left beside the picture.
    let names: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names, vec![std::ffi::OsString::from("scene.png")]);

    let iso = scene.object_isometry();
    // Top view: the body's centre (seen on its lid) and the handle bar.
    let lid = iso * Point3::new(0.0, 0.0, 0.26);
    assert!(is_object_colour(pixel(
        &buf,
        opts.width,
        layout.top_pixel(&lid)
    )));
    let bar = iso * Point3::new(0.08 + 0.04 + 0.0125, 0.0, 0.23);
    assert!(is_object_colour(pixel(
        &buf,
        opts.width,
        layout.top_pixel(&bar)
    )));
    // ...and beyond the bar, the table shows.
    let beyond = iso * Point3::new(0.2, 0.0, 0.0);
    let table = pixel(&buf, opts.width, layout.top_pixel(&beyond));
    assert!(u16::from(table[0]) > u16::from(table[2]) + 40, "{table:?}");
    // Side view: the body's middle is object-coloured; above the lid is background.
    let middle = iso * Point3::new(0.0, 0.0, 0.13);
    assert!(is_object_colour(pixel(
        &buf,
        opts.width,
        layout.side_pixel(&middle)
    )));
    let above = iso * Point3::new(0.0, 0.0, 0.30);
    assert!(!is_object_colour(pixel(
        &buf,
        opts.width,
        layout.side_pixel(&above)
    )));
    // Seen from the side at theta = 0, the finger gap between handle and body is open.
    let mut square = pitcher_scene();
    square.set_pose(Pose2::new(0.55, 0.05, 0.0)).unwrap();
    let bodies = square.bodies();
    let (rgb, layout0) = render::render_rgb(&render::world_items(&bodies), &opts).unwrap();
    let gap = square.object_isometry() * Point3::new(0.08 + 0.02, 0.0, 0.14);
    let seen = pixel(&rgb, opts.width, layout0.side_pixel(&gap));
    assert!(!is_object_colour(seen), "{seen:?}");
    let bar = square.object_isometry() * Point3::new(0.08 + 0.04 + 0.0125, 0.0, 0.14);
    assert!(is_object_colour(pixel(
        &rgb,
        opts.width,
        layout0.side_pixel(&bar)
    )));
    // Undistorted views: one metre is as many pixels across as up.
    for p in [layout.top, layout.side] {
        let rows = f64::from(p.rows.1 - p.rows.0 - 1);
        assert!(((p.vertical.1 - p.vertical.0) / rows - p.metres_per_pixel()).abs() < 1e-12);
    }
}

#[test]
fn table_colour_and_custom_items_render() {
    let ball = Ball::new(0.05);
    let items = vec![
        Item::shape(
            Isometry3::translation(0.0, 0.0, 0.0),
            &ball,
            ItemKind::SensedPad,
        ),
        Item::shape(
            Isometry3::translation(0.3, 0.0, 0.0),
            &ball,
            ItemKind::Marker,
        )
        .with_colour(Rgb(0, 0, 0))
        .with_label("black ball"),
    ];
    let (rgb, layout) = render::render_rgb(&items, &RenderOptions::default()).unwrap();
    let w = RenderOptions::default().width;
    let red = pixel(&rgb, w, layout.top_pixel(&Point3::new(0.0, 0.0, 0.05)));
    assert!(red[0] > 150 && red[1] < 100, "{red:?}");
    let black = pixel(&rgb, w, layout.side_pixel(&Point3::new(0.3, -0.05, 0.0)));
    assert!(black.iter().all(|&c| c < 60), "{black:?}");
}

#[test]
fn object_mesh_renders_like_its_collision_shape() {
    let pitcher = Object::load("pitcher").unwrap();
    let at = Isometry3::translation(0.5, 0.0, 0.0);
    let opts = RenderOptions {
        width: 600,
        height: 300,
        ..RenderOptions::default()
    };
    let from_mesh = [Item::mesh(at, pitcher.mesh(), ItemKind::Object)];
    let from_shape = [Item::shape(
        at,
        pitcher.collision_shape().as_ref(),
        ItemKind::Object,
    )];
    let (a, la) = render::render_rgb(&from_mesh, &opts).unwrap();
    let (b, lb) = render::render_rgb(&from_shape, &opts).unwrap();
    assert_eq!(la, lb);
    // Same silhouette: every pixel is object-coloured in both pictures or in neither.
    let object = |buf: &[u8]| -> Vec<bool> {
        buf.chunks_exact(3)
            .map(|p| is_object_colour([p[0], p[1], p[2]]))
            .collect()
    };
    let (oa, ob) = (object(&a), object(&b));
    let differ = oa.iter().zip(&ob).filter(|(x, y)| x != y).count();
    let covered = oa.iter().filter(|&&x| x).count();
    assert!(covered > 5000, "{covered}");
    // Outlines differ where the hull and the mesh have different edges; fills coincide.
    assert!(differ * 50 < covered, "{differ} of {covered}");
}

#[test]
fn bad_render_input_is_an_error() {
    let half = HalfSpace::new(Vector3::z_axis());
    let items = [Item::shape(Isometry3::identity(), &half, ItemKind::Table)];
    let e = render::render_rgb(&items, &RenderOptions::default()).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::Render);
    assert!(e.to_string().contains("HalfSpace"), "{e}");

    let e = render::render_rgb(&[], &RenderOptions::default()).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::Render);

    let ball = Ball::new(0.1);
    let nan = Isometry3::translation(f64::NAN, 0.0, 0.0);
    let e = render::render_rgb(
        &[Item::shape(nan, &ball, ItemKind::Object)],
        &RenderOptions::default(),
    )
    .unwrap_err();
    assert_eq!(e.kind(), ErrorKind::Render);
    assert!(e.to_string().contains("non-finite"), "{e}");

    let ok = [Item::shape(Isometry3::identity(), &ball, ItemKind::Object)];
    let tiny = RenderOptions {
        width: 10,
        ..RenderOptions::default()
    };
    assert_eq!(
        render::render_rgb(&ok, &tiny).unwrap_err().kind(),
        ErrorKind::InvalidConfig
    );
    let flat = RenderOptions {
        bounds: Some((Point3::origin(), Point3::new(1.0, 1.0, 0.0))),
        ..RenderOptions::default()
    };
    let e = render::render_rgb(&ok, &flat).unwrap_err();
    assert!(e.to_string().contains("render.bounds"), "{e}");

    let e = render::scene_png(
        "/nonexistent-dir/x.png".as_ref(),
        &ok,
        &RenderOptions::default(),
    )
    .unwrap_err();
    assert_eq!(e.kind(), ErrorKind::Io);
    assert!(e.to_string().contains("/nonexistent-dir/x.png"), "{e}");
}

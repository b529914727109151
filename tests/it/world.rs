//! The world: shipped objects, mesh validation, table and scene.

use nalgebra::{Isometry3, Point3, Vector3};
use parry3d_f64::query::{self, ShapeCastOptions};
use parry3d_f64::shape::{Ball, Cuboid};
use std::f64::consts::{FRAC_PI_2, PI};
use wrt::ErrorKind;
use wrt::world::object::{PitcherSpec, ShapeSpec, pitcher_volume};
use wrt::world::{BodyKind, Mesh, Object, ObjectSpec, Pose2, Scene, Table};

fn pitcher_spec() -> PitcherSpec {
    let text = include_str!("../../assets/objects/pitcher.toml");
    let spec: ObjectSpec = toml::from_str(text).unwrap();
    match spec.shape {
        ShapeSpec::Pitcher(p) => p,
        other => panic!("pitcher.toml is not a pitcher: {other:?}"),
    }
}

fn table() -> Table {
    Table::new(-0.35, [0.6, 0.0], [0.8, 1.2], 0.04).unwrap()
}

/// A unit cube's corners and outward triangles, for breaking on purpose.
fn cube() -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
    let v = (0..8)
        .map(|i| [(i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64])
        .collect();
    let t = vec![
        [0, 2, 1],
        [1, 2, 3],
        [4, 5, 6],
        [5, 7, 6],
        [0, 1, 4],
        [1, 5, 4],
        [2, 6, 3],
        [3, 6, 7],
        [0, 4, 2],
        [2, 4, 6],
        [1, 3, 5],
        [3, 7, 5],
    ];
    (v, t)
}

fn mesh_of(v: &[[f64; 3]], t: &[[u32; 3]]) -> wrt::Result<Mesh> {
    Mesh::new(
        v.iter().map(|p| Point3::new(p[0], p[1], p[2])).collect(),
        t.to_vec(),
        "broken.toml",
    )
}

#[test]
fn shipped_objects_load_by_name() {
    let names = Object::shipped_names();
    assert_eq!(names, vec!["box", "pitcher"]);
    for name in names {
        let o = Object::load(name).unwrap();
        assert_eq!(o.name(), name);
        let (lo, _) = o.mesh().bounds();
        assert_eq!(lo.z, 0.0, "{name} must rest on z = 0");
        assert!(o.mesh().volume() > 0.0);
    }
}

#[test]
fn box_volume_faces_and_collision_shape() {
    let b = Object::load("box").unwrap();
    assert!((b.mesh().volume() - 0.06 * 0.20 * 0.12).abs() < 1e-15);
    assert!((b.height() - 0.12).abs() < 1e-15);
    let faces = b.faces();
    assert_eq!(faces.len(), 6);
    // Largest first: the two 0.20 x 0.12 sides, normals along +-x, 0.06 apart.
    for f in &faces[..2] {
        assert!((f.area - 0.20 * 0.12).abs() < 1e-15);
        assert!((f.normal.x.abs() - 1.0).abs() < 1e-12);
        assert!((f.offset - 0.03).abs() < 1e-12);
        assert_eq!(f.boundary.len(), 1);
        assert_eq!(f.boundary[0].len(), 4);
    }
    let parts = b.collision_parts();
    assert_eq!(parts.len(), 1);
    let cuboid = parts[0].1.as_cuboid().unwrap();
    assert_eq!(cuboid.half_extents, Vector3::new(0.03, 0.10, 0.06));
    assert_eq!(parts[0].0.translation.vector, Vector3::new(0.0, 0.0, 0.06));
}

#[test]
fn pitcher_is_watertight_with_the_analytic_volume() {
    let spec = pitcher_spec();
    let p = Object::load("pitcher").unwrap();
    let exact = pitcher_volume(&spec).unwrap();
    // The tessellated solid's volume is known exactly...
    assert!((p.mesh().volume() - exact).abs() < 1e-12 * exact);
    // ...and the smooth one (round corners, pi r^2) is within the tessellation error.
    let (b, h) = (spec.body, spec.handle);
    let smooth = (b.length * b.width - (4.0 - PI) * b.corner_radius.powi(2)) * b.height
        + h.width
            * (2.0 * (h.gap + h.thickness) * h.thickness
                + h.thickness * (h.top - h.bottom - 2.0 * h.thickness));
    assert!(exact < smooth);
    assert!((smooth - exact) / smooth < 2e-3, "{exact} vs {smooth}");
    // The mesh spans the body and the handle.
    let (lo, hi) = p.mesh().bounds();
    let reach = b.length / 2.0 + h.gap + h.thickness;
    assert!((hi.x - reach).abs() < 1e-15 && (lo.x + b.length / 2.0).abs() < 1e-15);
    assert!((hi.z - b.height).abs() < 1e-15);
}

#[test]
fn pitcher_faces_include_the_handle_bar_and_the_holed_side() {
    let spec = pitcher_spec();
    let (b, h) = (spec.body, spec.handle);
    let p = Object::load("pitcher").unwrap();
    let faces = p.faces();
    let total: f64 = faces.iter().map(|f| f.area).sum();
    assert!((total - p.mesh().area()).abs() < 1e-12);
    // The body's +x side: flat, with the two arm roots cut out.
    let side_x = b.length / 2.0;
    let side = faces
        .iter()
        .find(|f| f.normal.x > 0.999 && (f.offset - side_x).abs() < 1e-12)
        .expect("the +x side");
    let flat = b.width - 2.0 * b.corner_radius;
    let expected = flat * b.height - 2.0 * h.width * h.thickness;
    assert!(
        (side.area - expected).abs() < 1e-12,
        "{} vs {expected}",
        side.area
    );
    assert_eq!(side.boundary.len(), 3, "outer loop and two holes");
    assert_eq!(side.boundary[0].len(), 4);
    // The bar's outer face, the one a finger wraps around.
    let bar_x = side_x + h.gap + h.thickness;
    let bar = faces
        .iter()
        .find(|f| f.normal.x > 0.999 && (f.offset - bar_x).abs() < 1e-12)
        .expect("the bar's outer face");
    assert!((bar.area - h.width * (h.top - h.bottom)).abs() < 1e-12);
    // The inner face of the bar faces the body across the finger gap.
    let inner = faces
        .iter()
        .find(|f| f.normal.x < -0.999 && (f.offset + side_x + h.gap).abs() < 1e-12)
        .expect("the bar's inner face");
    let inner_height = h.top - h.bottom - 2.0 * h.thickness;
    assert!((inner.area - h.width * inner_height).abs() < 1e-12);
}

#[test]
fn pitcher_collision_is_a_compound_that_shape_casts() {
    let spec = pitcher_spec();
    let h = spec.handle;
    let p = Object::load("pitcher").unwrap();
    assert_eq!(p.collision_parts().len(), 4);
    assert!(p.collision_shape().as_compound().is_some());
    // A ball dropped from above onto the middle of the bar lands on the upper arm's top.
    let bar_x = spec.body.length / 2.0 + h.gap + h.thickness / 2.0;
    let ball = Ball::new(0.01);
    let start = Isometry3::translation(bar_x, 0.0, 0.5);
    let hit = query::cast_shapes(
        &Isometry3::identity(),
        &Vector3::zeros(),
        p.collision_shape().as_ref(),
        &start,
        &Vector3::new(0.0, 0.0, -1.0),
        &ball,
        ShapeCastOptions::with_max_time_of_impact(1.0),
    )
    .unwrap()
    .expect("the ball hits the handle");
    assert!((hit.time_of_impact - (0.5 - h.top - 0.01)).abs() < 1e-6);
    // A thin rod pushed along +y through the finger gap touches nothing.
    let rod = Cuboid::new(Vector3::new(0.005, 0.005, 0.02));
    let gap_x = spec.body.length / 2.0 + h.gap / 2.0;
    let through_gap = query::cast_shapes(
        &Isometry3::identity(),
        &Vector3::zeros(),
        p.collision_shape().as_ref(),
        &Isometry3::translation(gap_x, -0.3, (h.top + h.bottom) / 2.0),
        &Vector3::new(0.0, 1.0, 0.0),
        &rod,
        ShapeCastOptions::with_max_time_of_impact(0.6),
    )
    .unwrap();
    assert!(through_gap.is_none(), "{through_gap:?}");
}

#[test]
fn cube_is_valid_with_six_square_faces() {
    let (v, t) = cube();
    let m = mesh_of(&v, &t).unwrap();
    assert!((m.volume() - 1.0).abs() < 1e-12);
    assert!((m.area() - 6.0).abs() < 1e-12);
    let faces = m.faces();
    assert_eq!(faces.len(), 6);
    for f in &faces {
        assert!((f.area - 1.0).abs() < 1e-12);
        assert_eq!(f.triangles.len(), 2);
        assert_eq!(f.boundary.len(), 1);
        assert_eq!(f.boundary[0].len(), 4);
        // The centroid of a unit-cube face is half a unit from the cube's centre.
        let c = Point3::new(0.5, 0.5, 0.5);
        assert!(((f.centroid - c).dot(&f.normal) - 0.5).abs() < 1e-12);
        assert!((f.normal.dot(&f.centroid.coords) - f.offset).abs() < 1e-12);
    }
}

#[test]
fn out_of_range_index_is_rejected() {
    let (v, mut t) = cube();
    t[3] = [5, 7, 99];
    let e = mesh_of(&v, &t).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::InvalidMesh);
    assert!(e.to_string().contains("triangle 3 uses vertex 99"), "{e}");
}

#[test]
fn degenerate_triangle_is_rejected() {
    let (mut v, mut t) = cube();
    v.push([2.0, 0.0, 0.0]);
    t.push([0, 1, 8]);
    let e = mesh_of(&v, &t).unwrap_err();
    assert!(e.to_string().contains("triangle 12"), "{e}");
    assert!(e.to_string().contains("degenerate"), "{e}");
}

#[test]
fn missing_triangle_is_not_watertight() {
    let (v, mut t) = cube();
    t.remove(5);
    let e = mesh_of(&v, &t).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::InvalidMesh);
    let msg = e.to_string();
    assert!(
        msg.starts_with("broken.toml: invalid mesh: not watertight"),
        "{msg}"
    );
    assert!(msg.contains("3 edges belong to one triangle only"), "{msg}");
}

#[test]
fn flipped_triangle_is_inconsistent() {
    let (v, mut t) = cube();
    t[7].swap(1, 2);
    let e = mesh_of(&v, &t).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::InvalidMesh);
    assert!(e.to_string().contains("in the same direction"), "{e}");
    assert!(e.to_string().contains("and 7"), "{e}");
}

#[test]
fn inside_out_mesh_has_negative_volume() {
    let (v, mut t) = cube();
    for tri in &mut t {
        tri.swap(1, 2);
    }
    let e = mesh_of(&v, &t).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::InvalidMesh);
    assert!(e.to_string().contains("volume is -1e0"), "{e}");
}

#[test]
fn nan_vertex_is_rejected() {
    let (mut v, t) = cube();
    v[4][1] = f64::NAN;
    let e = mesh_of(&v, &t).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::InvalidMesh);
    assert!(e.to_string().contains("vertex 4 is not finite"), "{e}");
}

#[test]
fn empty_mesh_is_rejected() {
    let e = mesh_of(&[], &[]).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::InvalidMesh);
    assert!(e.to_string().contains("empty"), "{e}");
}

fn temp_dir() -> tempfile::TempDir {
    tempfile::tempdir().unwrap()
}

const CUBE_OBJ: &str = "# unit cube\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nv 0 0 1\nv 1 0 1\nv 0 1 1\nv 1 1 1\n\
f 1 3 4 2\nf 5 6 8 7\nf 1 2 6 5\nf 3 7 8 4\nf 1 5 7 3\nf 2 4 8 6\n";

#[test]
fn obj_mesh_object_loads_relative_to_its_definition() {
    let dir = temp_dir();
    std::fs::write(dir.path().join("cube.obj"), CUBE_OBJ).unwrap();
    let def = dir.path().join("cube.toml");
    std::fs::write(&def, "name = \"cube\"\n[shape.mesh]\nobj = \"cube.obj\"\n").unwrap();
    let o = Object::load(def.to_str().unwrap()).unwrap();
    assert_eq!(o.name(), "cube");
    assert!((o.mesh().volume() - 1.0).abs() < 1e-12);
    assert_eq!(o.faces().len(), 6);
    assert!(o.collision_parts()[0].1.as_convex_polyhedron().is_some());
}

#[test]
fn obj_with_a_missing_face_names_the_obj_file() {
    let dir = temp_dir();
    let open = CUBE_OBJ.replace("f 2 4 8 6\n", "");
    std::fs::write(dir.path().join("open.obj"), open).unwrap();
    let def = dir.path().join("open.toml");
    std::fs::write(&def, "name = \"open\"\n[shape.mesh]\nobj = \"open.obj\"\n").unwrap();
    let e = Object::load(def.to_str().unwrap()).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::InvalidMesh);
    assert!(
        e.to_string()
            .contains("open.obj: invalid mesh: not watertight"),
        "{e}"
    );
}

#[test]
fn empty_obj_file_is_an_empty_mesh() {
    let dir = temp_dir();
    std::fs::write(dir.path().join("empty.obj"), "").unwrap();
    let def = dir.path().join("empty.toml");
    std::fs::write(&def, "name = \"e\"\n[shape.mesh]\nobj = \"empty.obj\"\n").unwrap();
    let e = Object::load(def.to_str().unwrap()).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::InvalidMesh);
    assert!(
        e.to_string().contains("empty.obj: invalid mesh: empty"),
        "{e}"
    );
}

#[test]
fn missing_obj_file_is_io() {
    let dir = temp_dir();
    let def = dir.path().join("gone.toml");
    std::fs::write(&def, "name = \"g\"\n[shape.mesh]\nobj = \"gone.obj\"\n").unwrap();
    let e = Object::load(def.to_str().unwrap()).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::Io);
    assert!(e.to_string().contains("gone.obj"), "{e}");
}

fn inline_cube_toml(extra: &str, z_shift: f64) -> String {
    let (v, t) = cube();
    let v: Vec<String> = v
        .iter()
        .map(|p| format!("[{:?}, {:?}, {:?}]", p[0], p[1], p[2] + z_shift))
        .collect();
    let t: Vec<String> = t.iter().map(|t| format!("{t:?}")).collect();
    format!(
        "name = \"inline\"\n[shape.mesh]\nvertices = [{}]\ntriangles = [{}]\n{extra}",
        v.join(", "),
        t.join(", ")
    )
}

#[test]
fn inline_mesh_with_each_collision_mode() {
    for (mode, check) in [
        ("convex_hull", "convex"),
        ("convex_decomposition", "convex"),
        ("trimesh", "trimesh"),
    ] {
        let text = inline_cube_toml(&format!("collision = \"{mode}\"\n"), 0.0);
        let o = Object::from_toml_str(&text, "inline.toml", None).unwrap();
        let parts = o.collision_parts();
        assert!(!parts.is_empty());
        for (_, s) in parts {
            let ok = match check {
                "convex" => s.is_convex(),
                _ => s.as_trimesh().is_some(),
            };
            assert!(ok, "{mode}: {:?}", s.shape_type());
        }
    }
}

#[test]
fn millimetre_mesh_is_rejected() {
    let (v, t) = cube();
    let v: Vec<String> = v
        .iter()
        .map(|p| format!("[{:?}, {:?}, {:?}]", p[0] * 60.0, p[1] * 60.0, p[2] * 60.0))
        .collect();
    let t: Vec<String> = t.iter().map(|t| format!("{t:?}")).collect();
    let text = format!(
        "name = \"mm\"\n[shape.mesh]\nvertices = [{}]\ntriangles = [{}]\n",
        v.join(", "),
        t.join(", ")
    );
    let e = Object::from_toml_str(&text, "mm.toml", None).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::InvalidMesh);
    assert!(e.to_string().contains("must be metres"), "{e}");
}

#[test]
fn scene_file_finds_a_user_object_beside_it() {
    let dir = temp_dir();
    // Scale the unit cube to 0.1 m by rewriting only the vertex lines.
    let small: String = CUBE_OBJ
        .lines()
        .map(|l| {
            if let Some(rest) = l.strip_prefix("v ") {
                let c: Vec<String> = rest
                    .split_whitespace()
                    .map(|x| format!("{}", x.parse::<f64>().unwrap() * 0.1))
                    .collect();
                format!("v {}\n", c.join(" "))
            } else {
                format!("{l}\n")
            }
        })
        .collect();
    std::fs::write(dir.path().join("cube.obj"), small).unwrap();
    std::fs::create_dir(dir.path().join("objects")).unwrap();
    std::fs::write(
        dir.path().join("objects/cube.toml"),
        "name = \"cube\"\n[shape.mesh]\nobj = \"../cube.obj\"\n",
    )
    .unwrap();
    let scene_path = dir.path().join("scene.toml");
    std::fs::write(
        &scene_path,
        "object = \"objects/cube.toml\"\npose = { x = 0.5, y = 0.0, theta = 0.0 }\n[table]\n\
         height = 0.0\ncenter = [0.5, 0.0]\nsize = [1.0, 1.0]\n",
    )
    .unwrap();
    let scene = Scene::load(&scene_path).unwrap();
    assert_eq!(scene.object().name(), "cube");
    assert!((scene.object().mesh().volume() - 1e-3).abs() < 1e-15);
    assert_eq!(scene.table().thickness(), 0.05);
}

#[test]
fn mesh_above_the_table_is_rejected() {
    let text = inline_cube_toml("", 0.25);
    let e = Object::from_toml_str(&text, "lifted.toml", None).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::InvalidMesh);
    assert!(
        e.to_string().contains("lowest vertex is at z = 0.25"),
        "{e}"
    );
}

#[test]
fn bad_definitions_name_the_file_and_field() {
    let cases = [
        (
            "name = \"b\"\n[shape.box]\nsize = [0.1, -0.2, 0.1]\n",
            ErrorKind::InvalidConfig,
            "shape.box.size.y",
        ),
        (
            "name = \"b\"\n[shape.box]\nsize = [0.1, 0.2, nan]\n",
            ErrorKind::InvalidConfig,
            "shape.box.size.z",
        ),
        (
            "name = \"b\"\ncolour = 3\n[shape.box]\nsize = [0.1, 0.2, 0.1]\n",
            ErrorKind::Parse,
            "colour",
        ),
        (
            "name = \"b\"\n[shape.box]\nsize = [0.1, 0.2, 0.1]\nmass = 1\n",
            ErrorKind::Parse,
            "mass",
        ),
        (
            "name = \"\"\n[shape.box]\nsize = [0.1, 0.2, 0.1]\n",
            ErrorKind::InvalidConfig,
            "name",
        ),
        (
            "name = \"m\"\n[shape.mesh]\nvertices = [[0.0, 0.0, 0.0]]\n",
            ErrorKind::InvalidConfig,
            "shape.mesh",
        ),
        ("", ErrorKind::Parse, "name"),
    ];
    for (text, kind, needle) in cases {
        let e = Object::from_toml_str(text, "bad.toml", None).unwrap_err();
        assert_eq!(e.kind(), kind, "{text}: {e}");
        let msg = e.to_string();
        assert!(
            msg.contains("bad.toml") && msg.contains(needle),
            "{text}: {msg}"
        );
    }
}

#[test]
fn bad_pitcher_dimensions_name_the_field() {
    let base = include_str!("../../assets/objects/pitcher.toml");
    let cases = [
        (
            "corner_radius = 0.03",
            "corner_radius = 0.06",
            "body.corner_radius",
        ),
        ("width = 0.03", "width = 0.06", "handle.width"),
        ("top = 0.23", "top = 0.3", "handle.top"),
        ("top = 0.23", "top = 0.09", "handle.top"),
        (
            "corner_segments = 6",
            "corner_segments = 0",
            "body.corner_segments",
        ),
        ("gap = 0.04", "gap = 0.0", "handle.gap"),
    ];
    for (from, to, field) in cases {
        assert!(base.contains(from), "{from}");
        let text = base.replacen(from, to, 1);
        let e = Object::from_toml_str(&text, "pitcher.toml", None).unwrap_err();
        assert_eq!(e.kind(), ErrorKind::InvalidConfig, "{to}: {e}");
        assert!(e.to_string().contains(field), "{to}: {e}");
    }
}

#[test]
fn unknown_object_lists_the_shipped_ones() {
    let e = Object::load("teapot").unwrap_err();
    assert_eq!(e.kind(), ErrorKind::UnknownObject);
    assert!(e.to_string().contains("\"teapot\""), "{e}");
    assert!(e.to_string().contains("box, pitcher"), "{e}");
}

#[test]
fn table_top_is_at_its_height() {
    let t = table();
    let aabb = t.shape().compute_aabb(&t.isometry());
    assert!((aabb.maxs.z - -0.35).abs() < 1e-15);
    assert!((aabb.mins.z - -0.39).abs() < 1e-15);
    assert!((aabb.mins.x - 0.2).abs() < 1e-15 && (aabb.maxs.y - 0.6).abs() < 1e-15);
    assert!(t.contains_xy(0.95, -0.55) && !t.contains_xy(1.05, 0.0));
}

#[test]
fn bad_tables_name_the_field() {
    for (t, field) in [
        (
            Table::new(f64::NAN, [0.0, 0.0], [1.0, 1.0], 0.1),
            "table.height",
        ),
        (
            Table::new(0.0, [0.0, f64::INFINITY], [1.0, 1.0], 0.1),
            "table.center.y",
        ),
        (Table::new(0.0, [0.0, 0.0], [0.0, 1.0], 0.1), "table.size.x"),
        (
            Table::new(0.0, [0.0, 0.0], [1.0, 1.0], -0.1),
            "table.thickness",
        ),
    ] {
        let e = t.unwrap_err();
        assert_eq!(e.kind(), ErrorKind::InvalidConfig);
        assert!(e.to_string().contains(field), "{e}");
    }
}

#[test]
fn scene_places_the_object_on_the_table() {
    let pose = Pose2::new(0.55, 0.1, FRAC_PI_2);
    let scene = Scene::new(table(), Object::load("pitcher").unwrap(), pose).unwrap();
    let iso = scene.object_isometry();
    // The handle (+x in the object frame) points along +y in the world at theta = pi/2.
    let handle = iso * Point3::new(0.1, 0.0, 0.0);
    assert!((handle - Point3::new(0.55, 0.2, -0.35)).norm() < 1e-12);
    let bodies = scene.bodies();
    assert_eq!(bodies.len(), 2);
    assert_eq!(bodies[0].kind, BodyKind::Table);
    assert_eq!(bodies[1].kind, BodyKind::Object);
    assert_eq!(bodies[1].name, "pitcher");
    // Resting: the object's lowest point touches the table top, without overlap.
    let object_aabb = bodies[1].shape.compute_aabb(&bodies[1].isometry);
    let table_aabb = bodies[0].shape.compute_aabb(&bodies[0].isometry);
    assert!((object_aabb.mins.z - table_aabb.maxs.z).abs() < 1e-12);
}

#[test]
fn bodies_at_a_relative_pose_match_composition() {
    let scene = Scene::new(
        table(),
        Object::load("box").unwrap(),
        Pose2::new(0.6, 0.0, 0.3),
    )
    .unwrap();
    let e = Pose2::new(0.6, 0.0, 0.3);
    let w = Pose2::new(0.62, -0.03, 0.45);
    let rel = e.relative(&w);
    let via_relative = scene.object_isometry_at(&e) * rel.to_isometry(0.0);
    let direct = scene.bodies_at(&w)[1].isometry;
    let p = Point3::new(0.03, 0.1, 0.12);
    assert!((via_relative * p - direct * p).norm() < 1e-12);
}

#[test]
fn off_table_and_nan_poses_are_rejected() {
    let obj = Object::load("box").unwrap();
    let e = Scene::new(table(), obj.clone(), Pose2::new(2.0, 0.0, 0.0)).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::InvalidConfig);
    assert!(e.to_string().contains("off the table"), "{e}");
    let mut scene = Scene::new(table(), obj, Pose2::new(0.6, 0.0, 0.0)).unwrap();
    let e = scene.set_pose(Pose2::new(f64::NAN, 0.0, 0.0)).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::InvalidConfig);
    assert_eq!(scene.pose(), Pose2::new(0.6, 0.0, 0.0));
}

#[test]
fn scene_file_loads_and_rejects_unknown_fields() {
    let scene = Scene::load(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/config/scene.toml"
    )))
    .unwrap();
    assert_eq!(scene.object().name(), "pitcher");
    assert_eq!(scene.table().height(), -0.35);
    let dir = temp_dir();
    let bad = dir.path().join("scene.toml");
    std::fs::write(
        &bad,
        "object = \"box\"\npose = { x = 0.5, y = 0.0, theta = 0.0 }\n[table]\nheight = 0.0\n\
         center = [0.5, 0.0]\nsize = [1.0, 1.0]\nlegs = 4\n",
    )
    .unwrap();
    let e = Scene::load(&bad).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::Parse);
    assert!(e.to_string().contains("legs"), "{e}");
    std::fs::write(
        &bad,
        "object = \"box\"\npose = { x = 0.5, y = 0.0, theta = 0.0 }\n[table]\nheight = 0.0\n\
         center = [0.5, 0.0]\nsize = [1.0, -1.0]\n",
    )
    .unwrap();
    let e = Scene::load(&bad).unwrap_err();
    assert!(e.to_string().contains("table.size.y"), "{e}");
}

#[test]
fn pose_inverse_and_lift_agree_with_se3() {
    let p = Pose2::new(0.4, -0.3, 2.9);
    let lifted_inverse = p.to_isometry(0.0).inverse();
    let inverse_lifted = p.inverse().to_isometry(0.0);
    let q = Point3::new(0.2, -0.1, 0.05);
    assert!((lifted_inverse * q - inverse_lifted * q).norm() < 1e-12);
}

mod pose_properties {
    use super::*;
    use proptest::prelude::*;

    fn pose() -> impl Strategy<Value = Pose2> {
        (-2.0..2.0f64, -2.0..2.0f64, -10.0..10.0f64).prop_map(|(x, y, t)| Pose2::new(x, y, t))
    }

    fn close(a: &Pose2, b: &Pose2) -> bool {
        (a.x - b.x).abs() < 1e-9
            && (a.y - b.y).abs() < 1e-9
            && wrt::world::pose::wrap_angle(a.theta - b.theta).abs() < 1e-9
    }

    proptest! {
        #[test]
        fn composition_is_associative(a in pose(), b in pose(), c in pose()) {
            prop_assert!(close(&a.compose(&b).compose(&c), &a.compose(&b.compose(&c))));
        }

        #[test]
        fn relative_undoes_the_estimate(e in pose(), w in pose()) {
            prop_assert!(close(&e.compose(&e.relative(&w)), &w));
            prop_assert!(close(&e.relative(&w).inverse(), &w.relative(&e)));
        }

        #[test]
        fn lift_is_a_homomorphism(a in pose(), b in pose(), z in -1.0..1.0f64) {
            let p = Point3::new(0.1, -0.2, 0.3);
            let lifted = a.to_isometry(z) * b.to_isometry(0.0);
            prop_assert!((lifted * p - a.compose(&b).to_isometry(z) * p).norm() < 1e-9);
            prop_assert!(a.theta > -PI && a.theta <= PI);
        }
    }
}

#[test]
fn the_built_in_nominal_pose_is_the_shipped_scenes() {
    let shipped: wrt::world::SceneConfig = wrt::config::load_toml(
        &std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("config/scene.toml"),
    )
    .unwrap();
    assert_eq!(wrt::world::Scene::built_in_nominal(), shipped.pose);
}

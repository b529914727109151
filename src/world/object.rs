//! Objects of known shape: definitions (TOML), procedural meshes and collision shapes.
//!
//! An object definition is a TOML file with a name and one `[shape.*]` table: a `box` by its
//! size, a Brita-like `pitcher` by the parameters of a procedural model, or a user `mesh`
//! (inline vertices and triangles, or a Wavefront OBJ file). The shipped definitions live in
//! `assets/objects/` and are compiled in, so [`Object::load`] works from any directory.
//!
//! Every object's frame has its origin on the table plane under the object (z = 0 is the
//! resting bottom face), +z up; a world pose [`Pose2`](super::Pose2) places this frame.

use super::mesh::{Face, Mesh, weld};
use crate::error::{Error, Result};
use nalgebra::{Isometry3, Point3};
use parry3d_f64::shape::SharedShape;
use serde::{Deserialize, Serialize};
use std::f64::consts::FRAC_PI_2;
use std::path::{Path, PathBuf};

/// How far (metres) the lowest vertex of a user mesh may be from z = 0.
const BOTTOM_TOLERANCE: f64 = 1e-6;

/// The largest side (metres) a user mesh may have: anything bigger is almost surely in millimetres.
const MAX_OBJECT_SPAN: f64 = 5.0;

/// An object definition as written in TOML.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectSpec {
    /// The object's name, as used in scenes and reports.
    pub name: String,
    /// Free text for people.
    #[serde(default)]
    pub description: String,
    /// The geometry.
    pub shape: ShapeSpec,
}

/// The geometry of an object definition (one of the `[shape.*]` tables).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum ShapeSpec {
    /// A rectangular box.
    Box(BoxSpec),
    /// A Brita-like water pitcher: a rounded-rectangle body and a C-shaped handle.
    Pitcher(PitcherSpec),
    /// A user-supplied closed triangle mesh.
    Mesh(MeshSpec),
}

/// A rectangular box resting on one face, centred on the frame's z axis.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoxSpec {
    /// Side lengths along the object's x, y and z axes, metres.
    pub size: [f64; 3],
}

/// The procedural pitcher: a body prism with a handle standing off its +x side.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PitcherSpec {
    /// The body.
    pub body: PitcherBody,
    /// The handle.
    pub handle: PitcherHandle,
}

/// A vertical prism over a rounded rectangle, centred on the frame's z axis.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PitcherBody {
    /// Extent along x, metres (the handle side is +x).
    pub length: f64,
    /// Extent along y, metres.
    pub width: f64,
    /// Extent along z, metres.
    pub height: f64,
    /// Radius of the four vertical rounded edges, metres.
    pub corner_radius: f64,
    /// Flat segments per quarter-circle corner.
    pub corner_segments: u32,
}

/// A C-shaped handle of square-ish section: two arms out of the body's +x face joined by a bar.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PitcherHandle {
    /// Clear distance between the body and the bar, for the fingers, metres.
    pub gap: f64,
    /// Thickness of the bar (along x) and of the arms (along z), metres.
    pub thickness: f64,
    /// Extent along y, metres; at most the flat part of the body's side.
    pub width: f64,
    /// Height of the lower arm's underside above the table, metres.
    pub bottom: f64,
    /// Height of the upper arm's top above the table, metres.
    pub top: f64,
}

/// A user mesh: either `obj` (a path, relative to the definition file) or inline lists.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeshSpec {
    /// A Wavefront OBJ file; polygons are fan-triangulated, vertices with equal coordinates merged.
    #[serde(default)]
    pub obj: Option<PathBuf>,
    /// Inline vertices, metres.
    #[serde(default)]
    pub vertices: Option<Vec<[f64; 3]>>,
    /// Inline triangles, indices into `vertices`, counter-clockwise seen from outside.
    #[serde(default)]
    pub triangles: Option<Vec<[u32; 3]>>,
    /// How the collision shape is made from the mesh.
    #[serde(default)]
    pub collision: MeshCollision,
}

/// How a user mesh becomes a collision shape.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MeshCollision {
    /// The convex hull: exact for convex meshes, fills in concavities otherwise.
    #[default]
    ConvexHull,
    /// An approximate convex decomposition (parry's V-HACD): for non-convex meshes.
    ConvexDecomposition,
    /// The triangle mesh itself: exact surface, but hollow (no inside).
    Trimesh,
}

/// An object of known shape: its mesh, planar faces and collision shape, in the object frame.
#[derive(Clone)]
pub struct Object {
    name: String,
    mesh: Mesh,
    faces: Vec<Face>,
    parts: Vec<(Isometry3<f64>, SharedShape)>,
    shape: SharedShape,
}

impl std::fmt::Debug for Object {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Object")
            .field("name", &self.name)
            .field("vertices", &self.mesh.vertices().len())
            .field("triangles", &self.mesh.triangles().len())
            .field("faces", &self.faces.len())
            .field("collision_parts", &self.parts.len())
            .finish()
    }
}

impl Object {
    /// The names of the shipped objects, for [`Object::load`].
    pub fn shipped_names() -> Vec<&'static str> {
        crate::shipped::object_names()
    }

    /// Loads an object by shipped name (`"box"`, `"pitcher"`) or from a definition file path.
    ///
    /// A shipped name wins over a file of that name in the working directory; write `./box`
    /// for the file.
    ///
    /// # Errors
    /// [`ErrorKind::UnknownObject`](crate::ErrorKind::UnknownObject) if `name_or_path` is neither;
    /// otherwise those of [`Object::from_toml_str`] and, for files, `Io`.
    ///
    /// # Example
    /// ```
    /// let pitcher = wrt::world::Object::load("pitcher").unwrap();
    /// assert_eq!(pitcher.name(), "pitcher");
    /// ```
    pub fn load(name_or_path: &str) -> Result<Object> {
        if let Some(text) = crate::shipped::object_text(name_or_path) {
            let origin = format!("assets/objects/{name_or_path}.toml");
            return Object::from_toml_str(text, &origin, None);
        }
        let path = Path::new(name_or_path);
        if !path.is_file() {
            return Err(Error::unknown_object(
                name_or_path,
                &Object::shipped_names(),
            ));
        }
        Object::from_file(path)
    }

    /// Loads an object definition file; an `obj` mesh path in it is relative to the file.
    ///
    /// # Errors
    /// `Io` if the file cannot be read; see [`Object::from_toml_str`].
    pub fn from_file(path: &Path) -> Result<Object> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path.display(), e))?;
        Object::from_toml_str(&text, &path.display().to_string(), path.parent())
    }

    /// Parses and builds an object definition.
    ///
    /// # Arguments
    /// - `text`: the TOML definition.
    /// - `source`: its name for error messages.
    /// - `base_dir`: where relative `obj` paths start (the working directory if `None`).
    ///
    /// # Errors
    /// `Parse` for TOML that does not match [`ObjectSpec`] (unknown fields included);
    /// see [`Object::from_spec`].
    pub fn from_toml_str(text: &str, source: &str, base_dir: Option<&Path>) -> Result<Object> {
        let spec: ObjectSpec = toml::from_str(text).map_err(|e| Error::parse(source, e))?;
        Object::from_spec(&spec, source, base_dir)
    }

    /// Builds an object from its definition.
    ///
    /// # Errors
    /// `InvalidConfig` naming the field for out-of-range dimensions (non-positive, non-finite,
    /// a handle that does not fit the body); `InvalidMesh` for a mesh that is not a closed solid
    /// or whose bottom is not at z = 0; `Io`/`Parse` for an unreadable OBJ file.
    pub fn from_spec(spec: &ObjectSpec, source: &str, base_dir: Option<&Path>) -> Result<Object> {
        if spec.name.trim().is_empty() {
            return Err(Error::invalid_config(
                format!("{source}: name"),
                "must not be empty",
            ));
        }
        let (mesh, parts) = match &spec.shape {
            ShapeSpec::Box(b) => box_object(b, source)?,
            ShapeSpec::Pitcher(p) => pitcher_object(p, source)?,
            ShapeSpec::Mesh(m) => mesh_object(m, source, base_dir)?,
        };
        let faces = mesh.faces();
        // parry forbids composites inside a compound, so a lone trimesh stays itself.
        let shape = match parts.as_slice() {
            [(iso, only)] if *iso == Isometry3::identity() => only.clone(),
            _ => SharedShape::compound(parts.clone()),
        };
        Ok(Object {
            name: spec.name.clone(),
            mesh,
            faces,
            parts,
            shape,
        })
    }

    /// The object's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The closed triangle mesh, in the object frame.
    pub fn mesh(&self) -> &Mesh {
        &self.mesh
    }

    /// The planar faces of the mesh, largest first, in the object frame.
    pub fn faces(&self) -> &[Face] {
        &self.faces
    }

    /// The convex collision pieces, each placed in the object frame.
    pub fn collision_parts(&self) -> &[(Isometry3<f64>, SharedShape)] {
        &self.parts
    }

    /// The collision shape in the object frame, usable with `parry3d_f64::query::cast_shapes`
    /// against any convex shape: a parry `Compound` of [`Object::collision_parts`], or the only
    /// part itself when it sits at the object origin.
    pub fn collision_shape(&self) -> &SharedShape {
        &self.shape
    }

    /// The object's height above the table, metres.
    pub fn height(&self) -> f64 {
        self.mesh.bounds().1.z
    }
}

fn positive(field: String, v: f64) -> Result<f64> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(Error::invalid_config(
            field,
            format!("must be a positive number of metres, got {v}"),
        ))
    }
}

type Built = (Mesh, Vec<(Isometry3<f64>, SharedShape)>);
type Triangles = (Vec<Point3<f64>>, Vec<[u32; 3]>);

fn box_object(b: &BoxSpec, source: &str) -> Result<Built> {
    let mut half = [0.0; 3];
    for (k, axis) in ["x", "y", "z"].iter().enumerate() {
        half[k] = positive(format!("{source}: shape.box.size.{axis}"), b.size[k])? / 2.0;
    }
    let [hx, hy, hz] = half;
    let mut builder = Builder::default();
    builder.cuboid(Point3::new(-hx, -hy, 0.0), Point3::new(hx, hy, 2.0 * hz));
    let mesh = builder.finish(source)?;
    let parts = vec![(
        Isometry3::translation(0.0, 0.0, hz),
        SharedShape::cuboid(hx, hy, hz),
    )];
    Ok((mesh, parts))
}

/// The pitcher's dimensions, checked and resolved into the coordinates the mesh is built from.
struct PitcherGeometry {
    hl: f64,
    hw: f64,
    h: f64,
    r: f64,
    segments: u32,
    /// x of the body's +x face, where the arms start.
    x0: f64,
    /// x of the bar's inner face.
    xi: f64,
    /// x of the bar's outer face.
    x1: f64,
    hy: f64,
    /// z levels: lower arm underside and top, upper arm underside and top.
    z: [f64; 4],
}

impl PitcherGeometry {
    fn new(p: &PitcherSpec, source: &str) -> Result<Self> {
        let field = |f: &str| format!("{source}: shape.pitcher.{f}");
        let length = positive(field("body.length"), p.body.length)?;
        let width = positive(field("body.width"), p.body.width)?;
        let h = positive(field("body.height"), p.body.height)?;
        let r = positive(field("body.corner_radius"), p.body.corner_radius)?;
        let gap = positive(field("handle.gap"), p.handle.gap)?;
        let t = positive(field("handle.thickness"), p.handle.thickness)?;
        let hw_handle = positive(field("handle.width"), p.handle.width)? / 2.0;
        let bottom = positive(field("handle.bottom"), p.handle.bottom)?;
        let top = positive(field("handle.top"), p.handle.top)?;
        if !(1..=64).contains(&p.body.corner_segments) {
            return Err(Error::invalid_config(
                field("body.corner_segments"),
                format!("must be 1 to 64, got {}", p.body.corner_segments),
            ));
        }
        let (hl, hw) = (length / 2.0, width / 2.0);
        if r >= hl.min(hw) {
            return Err(Error::invalid_config(
                field("body.corner_radius"),
                format!(
                    "must be less than half the body's smaller side ({}), got {r}",
                    hl.min(hw)
                ),
            ));
        }
        if hw_handle >= hw - r {
            return Err(Error::invalid_config(
                field("handle.width"),
                format!(
                    "must be less than the flat part of the body's side ({}), got {}",
                    2.0 * (hw - r),
                    2.0 * hw_handle
                ),
            ));
        }
        if top > h {
            return Err(Error::invalid_config(
                field("handle.top"),
                format!("must not exceed body.height ({h}), got {top}"),
            ));
        }
        if top - bottom <= 2.0 * t {
            return Err(Error::invalid_config(
                field("handle.top"),
                format!(
                    "must exceed handle.bottom + 2 * handle.thickness ({}) so the bar has \
                     length, got {top}",
                    bottom + 2.0 * t
                ),
            ));
        }
        Ok(PitcherGeometry {
            hl,
            hw,
            h,
            r,
            segments: p.body.corner_segments,
            x0: hl,
            xi: hl + gap,
            x1: hl + gap + t,
            hy: hw_handle,
            z: [bottom, bottom + t, top - t, top],
        })
    }

    /// The body's outline, counter-clockwise from +z, with extra points where the arms meet
    /// the +x side.
    fn outline(&self) -> Vec<[f64; 2]> {
        let n = self.segments;
        let corners = [
            (self.hl - self.r, self.hw - self.r, 0.0),
            (-self.hl + self.r, self.hw - self.r, FRAC_PI_2),
            (-self.hl + self.r, -self.hw + self.r, 2.0 * FRAC_PI_2),
            (self.hl - self.r, -self.hw + self.r, 3.0 * FRAC_PI_2),
        ];
        let mut out = Vec::new();
        for (k, &(cx, cy, a0)) in corners.iter().enumerate() {
            if k == 0 {
                // The +x side runs from the last corner to the first: split it at the handle.
                out.push([self.x0, -self.hy]);
                out.push([self.x0, self.hy]);
            }
            for s in 0..=n {
                let a = a0 + FRAC_PI_2 * f64::from(s) / f64::from(n);
                // Exact axis points keep the flat sides exactly planar.
                let (sin, cos) = match (s, k) {
                    (0, 0) => (0.0, 1.0),
                    (0, 1) => (1.0, 0.0),
                    (0, 2) => (0.0, -1.0),
                    (0, 3) => (-1.0, 0.0),
                    _ if s == n => match k {
                        0 => (1.0, 0.0),
                        1 => (0.0, -1.0),
                        2 => (-1.0, 0.0),
                        _ => (0.0, 1.0),
                    },
                    _ => a.sin_cos(),
                };
                out.push([cx + self.r * cos, cy + self.r * sin]);
            }
        }
        out
    }
}

fn pitcher_object(p: &PitcherSpec, source: &str) -> Result<Built> {
    let g = PitcherGeometry::new(p, source)?;
    let outline = g.outline();
    let levels = [0.0, g.z[0], g.z[1], g.z[2], g.z[3], g.h];
    let mut b = Builder::default();
    // Body: caps fanned from the axis, walls in bands between the levels the arms need.
    let bottom_centre = Point3::new(0.0, 0.0, 0.0);
    let top_centre = Point3::new(0.0, 0.0, g.h);
    let m = outline.len();
    let at = |i: usize, z: f64| Point3::new(outline[i % m][0], outline[i % m][1], z);
    for i in 0..m {
        b.triangle(bottom_centre, at(i + 1, 0.0), at(i, 0.0));
        b.triangle(top_centre, at(i, g.h), at(i + 1, g.h));
    }
    for band in 0..levels.len() - 1 {
        // Bands 1 and 3 hold the arms; outline edge 0 is the side segment they cover.
        let hole = band == 1 || band == 3;
        for i in 0..m {
            if hole && i == 0 {
                continue;
            }
            let (lo, hi) = (levels[band], levels[band + 1]);
            b.quad(at(i, lo), at(i + 1, lo), at(i + 1, hi), at(i, hi));
        }
    }
    // Handle: the C profile in x-z (from the body face out and back) extruded along y.
    let [z0, z1, z2, z3] = g.z;
    let profile = [
        [g.x0, z0],
        [g.x1, z0],
        [g.x1, z1],
        [g.x1, z2],
        [g.x1, z3],
        [g.x0, z3],
        [g.x0, z2],
        [g.xi, z2],
        [g.xi, z1],
        [g.x0, z1],
    ];
    let pt = |k: usize, y: f64| Point3::new(profile[k][0], y, profile[k][1]);
    for k in 0..profile.len() {
        // Edges 5->6 and 9->0 lie on the body face: they are the arms' open ends.
        if k == 5 || k == 9 {
            continue;
        }
        let k1 = (k + 1) % profile.len();
        b.quad(pt(k, -g.hy), pt(k, g.hy), pt(k1, g.hy), pt(k1, -g.hy));
    }
    // Caps at y = -hy (facing -y) and y = +hy: lower arm, bar, upper arm, without T-junctions.
    let cap_fans: [&[usize]; 3] = [&[0, 1, 2, 8, 9], &[8, 2, 3, 7], &[5, 6, 7, 3, 4]];
    for fan in cap_fans {
        for w in 1..fan.len() - 1 {
            let (a, c, d) = (fan[0], fan[w], fan[w + 1]);
            b.triangle(pt(a, -g.hy), pt(c, -g.hy), pt(d, -g.hy));
            b.triangle(pt(a, g.hy), pt(d, g.hy), pt(c, g.hy));
        }
    }
    let mesh = b.finish(source)?;

    let mut body_points: Vec<Point3<f64>> = outline
        .iter()
        .map(|p| Point3::new(p[0], p[1], 0.0))
        .collect();
    body_points.extend(outline.iter().map(|p| Point3::new(p[0], p[1], g.h)));
    let body = SharedShape::convex_hull(&body_points).ok_or_else(|| {
        Error::invalid_config(
            format!("{source}: shape.pitcher.body"),
            "the body has no convex hull",
        )
    })?;
    let cuboid = |x: (f64, f64), z: (f64, f64)| {
        (
            Isometry3::translation((x.0 + x.1) / 2.0, 0.0, (z.0 + z.1) / 2.0),
            SharedShape::cuboid((x.1 - x.0) / 2.0, g.hy, (z.1 - z.0) / 2.0),
        )
    };
    let parts = vec![
        (Isometry3::identity(), body),
        cuboid((g.x0, g.x1), (z0, z1)),
        cuboid((g.xi, g.x1), (z1, z2)),
        cuboid((g.x0, g.x1), (z2, z3)),
    ];
    Ok((mesh, parts))
}

fn mesh_object(m: &MeshSpec, source: &str, base_dir: Option<&Path>) -> Result<Built> {
    let (points, triangles, mesh_source) = match (&m.obj, &m.vertices, &m.triangles) {
        (Some(obj), None, None) => {
            let path = base_dir.map_or_else(|| obj.clone(), |d| d.join(obj));
            let (p, t) = read_obj(&path)?;
            (p, t, path.display().to_string())
        }
        (None, Some(v), Some(t)) => (
            v.iter().map(|p| Point3::new(p[0], p[1], p[2])).collect(),
            t.clone(),
            source.to_string(),
        ),
        _ => {
            return Err(Error::invalid_config(
                format!("{source}: shape.mesh"),
                "give either `obj` or both `vertices` and `triangles`",
            ));
        }
    };
    let mesh = Mesh::new(points, triangles, &mesh_source)?;
    let (lo, hi) = mesh.bounds();
    let span = (hi - lo).max();
    if span > MAX_OBJECT_SPAN {
        return Err(Error::invalid_mesh(
            &mesh_source,
            format!(
                "it spans {span} m, more than {MAX_OBJECT_SPAN} m: coordinates must be metres \
                 (a millimetre CAD export needs scaling by 0.001)"
            ),
        ));
    }
    let bottom = lo.z;
    if bottom.abs() > BOTTOM_TOLERANCE {
        return Err(Error::invalid_mesh(
            &mesh_source,
            format!(
                "the lowest vertex is at z = {bottom}; the object frame must have z = 0 on the \
                 table (move the mesh by {} along z)",
                -bottom
            ),
        ));
    }
    let parts = match m.collision {
        MeshCollision::ConvexHull => {
            let hull = SharedShape::convex_hull(mesh.vertices()).ok_or_else(|| {
                Error::invalid_mesh(&mesh_source, "its convex hull could not be computed")
            })?;
            vec![(Isometry3::identity(), hull)]
        }
        MeshCollision::ConvexDecomposition => {
            let shape = SharedShape::convex_decomposition(mesh.vertices(), mesh.triangles());
            match shape.as_compound() {
                Some(c) => c.shapes().to_vec(),
                None => vec![(Isometry3::identity(), shape)],
            }
        }
        MeshCollision::Trimesh => {
            vec![(Isometry3::identity(), SharedShape::new(mesh.to_trimesh()?))]
        }
    };
    Ok((mesh, parts))
}

/// Reads every model of an OBJ file into one welded triangle list.
fn read_obj(path: &Path) -> Result<Triangles> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path.display(), e))?;
    let options = tobj::LoadOptions {
        triangulate: true,
        single_index: false,
        ignore_points: true,
        ignore_lines: true,
    };
    // Materials do not matter for geometry; an empty set keeps `mtllib` lines harmless.
    let (models, _) = tobj::load_obj_buf(&mut text.as_bytes(), &options, |_| {
        Ok((Vec::new(), Default::default()))
    })
    .map_err(|e| Error::parse(path.display(), format!("not a readable OBJ file: {e}")))?;
    let mut points = Vec::new();
    let mut triangles = Vec::new();
    for model in &models {
        let base = points.len() as u32;
        points.extend(
            model
                .mesh
                .positions
                .chunks_exact(3)
                .map(|c| Point3::new(c[0], c[1], c[2])),
        );
        triangles.extend(
            model
                .mesh
                .indices
                .chunks_exact(3)
                .map(|c| [base + c[0], base + c[1], base + c[2]]),
        );
    }
    Ok(weld(&points, &triangles))
}

/// Collects triangles by corner coordinates and welds them into a [`Mesh`].
#[derive(Default)]
struct Builder {
    points: Vec<Point3<f64>>,
    triangles: Vec<[u32; 3]>,
}

impl Builder {
    fn triangle(&mut self, a: Point3<f64>, b: Point3<f64>, c: Point3<f64>) {
        let i = self.points.len() as u32;
        self.points.extend([a, b, c]);
        self.triangles.push([i, i + 1, i + 2]);
    }

    /// A planar quad, counter-clockwise seen from outside.
    fn quad(&mut self, a: Point3<f64>, b: Point3<f64>, c: Point3<f64>, d: Point3<f64>) {
        self.triangle(a, b, c);
        self.triangle(a, c, d);
    }

    /// An axis-aligned box.
    fn cuboid(&mut self, lo: Point3<f64>, hi: Point3<f64>) {
        let p = |x: bool, y: bool, z: bool| {
            Point3::new(
                if x { hi.x } else { lo.x },
                if y { hi.y } else { lo.y },
                if z { hi.z } else { lo.z },
            )
        };
        let (f, t) = (false, true);
        let quads = [
            [p(f, f, f), p(f, f, t), p(f, t, t), p(f, t, f)],
            [p(t, f, f), p(t, t, f), p(t, t, t), p(t, f, t)],
            [p(f, f, f), p(t, f, f), p(t, f, t), p(f, f, t)],
            [p(f, t, f), p(f, t, t), p(t, t, t), p(t, t, f)],
            [p(f, f, f), p(f, t, f), p(t, t, f), p(t, f, f)],
            [p(f, f, t), p(t, f, t), p(t, t, t), p(f, t, t)],
        ];
        for q in quads {
            self.quad(q[0], q[1], q[2], q[3]);
        }
    }

    fn finish(self, source: &str) -> Result<Mesh> {
        let (v, t) = weld(&self.points, &self.triangles);
        Mesh::new(v, t, source)
    }
}

/// The analytic volume of a pitcher made by `spec` with its tessellated corners, cubic metres.
///
/// # Errors
/// As [`Object::from_spec`] for invalid dimensions.
pub fn pitcher_volume(spec: &PitcherSpec) -> Result<f64> {
    let g = PitcherGeometry::new(spec, "pitcher")?;
    let n = f64::from(g.segments);
    // Each quarter corner is n isosceles triangles of apex angle pi / (2 n).
    let corner_area = 4.0 * n * 0.5 * g.r * g.r * (FRAC_PI_2 / n).sin();
    let footprint = 4.0 * g.hl * g.hw - 4.0 * g.r * g.r + corner_area;
    let t = g.x1 - g.xi;
    let profile = 2.0 * (g.x1 - g.x0) * t + t * (g.z[2] - g.z[1]);
    Ok(footprint * g.h + profile * 2.0 * g.hy)
}

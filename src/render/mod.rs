//! Orthographic pictures of placed shapes: a view from above (x-y) and from the side (x-z).
//!
//! The renderer is generic: it draws any list of [`Item`]s (a parry shape or a [`Mesh`] placed
//! by an isometry, coloured by its [`ItemKind`]), so the world, the robot's links and belief
//! pictures share it. Triangles are flat-shaded, back faces culled and painted far to near;
//! creases, silhouettes and open edges are outlined. The painter's order is exact for the
//! convex, non-interpenetrating bodies of a scene, approximate where large triangles overlap
//! in depth.
//!
//! Text needs a font found through fontconfig (`fonts-dejavu-core` on Debian/Ubuntu).

pub mod belief;
pub mod episode;
mod geometry;
pub mod omega;

use crate::error::{Error, Result};
use crate::world::{BodyKind, Mesh, WorldBody};
use geometry::Triangle;
use nalgebra::{Isometry3, Point3, Vector3};
use parry3d_f64::shape::Shape;
use plotters::prelude::*;
use std::io::Write;
use std::path::Path;

/// An sRGB colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Rgb(pub u8, pub u8, pub u8);

impl Rgb {
    fn scaled(self, k: f64) -> RGBColor {
        let s = |c: u8| (f64::from(c) * k).clamp(0.0, 255.0) as u8;
        RGBColor(s(self.0), s(self.1), s(self.2))
    }
}

/// What a drawn item is; sets its default colour and legend entry.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ItemKind {
    /// The table slab.
    Table,
    /// The object to grasp.
    Object,
    /// A robot link (arm, palm, finger) without sensing.
    RobotLink,
    /// A sensed surface (a fingertip pad or tactile cell): contacts here are observed.
    SensedPad,
    /// Anything else drawn for explanation (a belief cell, a target frame).
    Marker,
}

impl ItemKind {
    /// The role's default fill colour.
    pub fn colour(self) -> Rgb {
        match self {
            ItemKind::Table => Rgb(196, 164, 120),
            ItemKind::Object => Rgb(70, 130, 210),
            ItemKind::RobotLink => Rgb(150, 150, 160),
            ItemKind::SensedPad => Rgb(220, 60, 50),
            ItemKind::Marker => Rgb(60, 170, 80),
        }
    }

    /// The role's legend text.
    pub fn label(self) -> &'static str {
        match self {
            ItemKind::Table => "table",
            ItemKind::Object => "object",
            ItemKind::RobotLink => "robot link",
            ItemKind::SensedPad => "sensed pad",
            ItemKind::Marker => "marker",
        }
    }
}

impl From<BodyKind> for ItemKind {
    fn from(kind: BodyKind) -> ItemKind {
        match kind {
            BodyKind::Table => ItemKind::Table,
            BodyKind::Object => ItemKind::Object,
        }
    }
}

/// The geometry of an [`Item`].
#[derive(Clone, Copy)]
pub enum Geometry<'a> {
    /// A parry shape: cuboid, ball, cylinder, cone, capsule, convex polyhedron, triangle mesh,
    /// or a compound of these.
    Shape(&'a dyn Shape),
    /// A validated mesh.
    Mesh(&'a Mesh),
}

/// One placed thing to draw.
#[derive(Clone)]
pub struct Item<'a> {
    /// Pose of the geometry's frame in the picture's (world) frame.
    pub isometry: Isometry3<f64>,
    /// What to draw.
    pub geometry: Geometry<'a>,
    /// What it is: default colour and legend entry.
    pub role: ItemKind,
    /// Legend text instead of the role's.
    pub label: Option<String>,
    /// Fill colour instead of the role's.
    pub colour: Option<Rgb>,
}

impl<'a> Item<'a> {
    /// A parry shape placed at `isometry`.
    pub fn shape(isometry: Isometry3<f64>, shape: &'a dyn Shape, role: ItemKind) -> Self {
        Item {
            isometry,
            geometry: Geometry::Shape(shape),
            role,
            label: None,
            colour: None,
        }
    }

    /// A mesh placed at `isometry`.
    pub fn mesh(isometry: Isometry3<f64>, mesh: &'a Mesh, role: ItemKind) -> Self {
        Item {
            isometry,
            geometry: Geometry::Mesh(mesh),
            role,
            label: None,
            colour: None,
        }
    }

    /// The same item with its own legend text.
    pub fn with_label(mut self, label: impl Into<String>) -> Self {
        self.label = Some(label.into());
        self
    }

    /// The same item with its own fill colour.
    pub fn with_colour(mut self, colour: Rgb) -> Self {
        self.colour = Some(colour);
        self
    }

    fn fill(&self) -> Rgb {
        self.colour.unwrap_or(self.role.colour())
    }

    fn legend(&self) -> String {
        self.label
            .clone()
            .unwrap_or_else(|| self.role.label().to_string())
    }
}

impl<'a> From<&'a WorldBody> for Item<'a> {
    /// The body's collision shape, labelled with its name.
    fn from(body: &'a WorldBody) -> Item<'a> {
        Item::shape(body.isometry, body.shape.as_ref(), body.kind.into()).with_label(&body.name)
    }
}

/// Size, title and extent of a picture.
#[derive(Debug, Clone, PartialEq)]
pub struct RenderOptions {
    /// Image width, pixels (both panels).
    pub width: u32,
    /// Image height, pixels.
    pub height: u32,
    /// The title above both panels.
    pub title: String,
    /// The world box `(min, max)` to show; all items' bounds plus a margin if `None`.
    pub bounds: Option<(Point3<f64>, Point3<f64>)>,
    /// Flat segments around round shapes (balls, cylinders, capsules, cones).
    pub curve_segments: u32,
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions {
            width: 1400,
            height: 700,
            title: "wrt scene".into(),
            bounds: None,
            curve_segments: 24,
        }
    }
}

/// Where one panel's world rectangle landed in the image.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PanelLayout {
    /// The horizontal world axis range shown, metres.
    pub horizontal: (f64, f64),
    /// The vertical world axis range shown, metres.
    pub vertical: (f64, f64),
    /// The plotting area's pixel columns `[left, right)`.
    pub columns: (i32, i32),
    /// The plotting area's pixel rows `[top, bottom)`.
    pub rows: (i32, i32),
}

impl PanelLayout {
    /// The pixel (column, row) of world coordinates (h, v) in this panel.
    pub fn pixel(&self, h: f64, v: f64) -> (i32, i32) {
        let fx = (h - self.horizontal.0) / (self.horizontal.1 - self.horizontal.0);
        let fy = (v - self.vertical.0) / (self.vertical.1 - self.vertical.0);
        let span_c = f64::from(self.columns.1 - self.columns.0 - 1);
        let span_r = f64::from(self.rows.1 - self.rows.0 - 1);
        // plotters' own rounding, so the pixel is the one it drew.
        (
            self.columns.0 + (fx * span_c + 1e-3).floor() as i32,
            self.rows.1 - 1 - (fy * span_r + 1e-3).floor() as i32,
        )
    }

    /// Metres per pixel (the same along both axes: the views are undistorted).
    pub fn metres_per_pixel(&self) -> f64 {
        (self.horizontal.1 - self.horizontal.0) / f64::from(self.columns.1 - self.columns.0 - 1)
    }
}

/// Where the two views landed in the image.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Layout {
    /// The view from above: x to the right, y up.
    pub top: PanelLayout,
    /// The view from the side (from -y): x to the right, z up.
    pub side: PanelLayout,
}

impl Layout {
    /// The pixel of a world point in the top view.
    pub fn top_pixel(&self, p: &Point3<f64>) -> (i32, i32) {
        self.top.pixel(p.x, p.y)
    }

    /// The pixel of a world point in the side view.
    pub fn side_pixel(&self, p: &Point3<f64>) -> (i32, i32) {
        self.side.pixel(p.x, p.z)
    }
}

/// One view: which world axes map to the picture, and where the viewer is.
#[derive(Clone, Copy)]
struct View {
    title: &'static str,
    axes: (usize, usize),
    names: (&'static str, &'static str),
    /// Unit vector from the scene toward the viewer.
    toward_viewer: Vector3<f64>,
    light: Vector3<f64>,
}

const TOP: View = View {
    title: "from above (x-y)",
    axes: (0, 1),
    names: ("x (m)", "y (m)"),
    toward_viewer: Vector3::new(0.0, 0.0, 1.0),
    light: Vector3::new(-0.3, -0.5, 1.0),
};

const SIDE: View = View {
    title: "from the side (x-z, looking along +y)",
    axes: (0, 2),
    names: ("x (m)", "z (m)"),
    toward_viewer: Vector3::new(0.0, -1.0, 0.0),
    light: Vector3::new(-0.4, -1.0, 0.6),
};

/// Renders the items into an RGB8 buffer (`width * height * 3` bytes, rows top to bottom).
///
/// # Errors
/// `InvalidConfig` for a zero-sized image, `curve_segments` < 3 or non-finite/empty bounds;
/// `Render` for an undrawable shape (a half-space, a heightfield), an empty or non-finite
/// scene, or a drawing failure (no font: install `fonts-dejavu-core`).
pub fn render_rgb(items: &[Item], options: &RenderOptions) -> Result<(Vec<u8>, Layout)> {
    if options.width < 200 || options.height < 150 {
        return Err(Error::invalid_config(
            "render.width/height",
            format!(
                "must be at least 200 x 150 pixels, got {} x {}",
                options.width, options.height
            ),
        ));
    }
    if options.curve_segments < 3 {
        return Err(Error::invalid_config(
            "render.curve_segments",
            format!("must be at least 3, got {}", options.curve_segments),
        ));
    }
    let meshes: Vec<(Vec<Triangle>, Rgb)> = items
        .iter()
        .map(|item| {
            Ok((
                geometry::world_triangles(item, options.curve_segments)?,
                item.fill(),
            ))
        })
        .collect::<Result<_>>()?;
    let (lo, hi) = match options.bounds {
        Some(b) => check_bounds(b)?,
        None => auto_bounds(meshes.iter().flat_map(|(t, _)| t.iter()))?,
    };
    let mut buffer = vec![255u8; options.width as usize * options.height as usize * 3];
    let layout = {
        let root = BitMapBackend::with_buffer(&mut buffer, (options.width, options.height))
            .into_drawing_area();
        root.fill(&WHITE).map_err(Error::render)?;
        let root = root
            .titled(&options.title, ("sans-serif", 26))
            .map_err(font_error)?;
        let (left, right) = root.split_horizontally(options.width / 2);
        let top = draw_view(&left, &TOP, &meshes, (lo, hi), None)?;
        let side = draw_view(&right, &SIDE, &meshes, (lo, hi), Some(items))?;
        root.present().map_err(Error::render)?;
        Layout { top, side }
    };
    Ok((buffer, layout))
}

/// Renders the items and writes a PNG to `path`, atomically: the picture is written to a
/// temporary file beside `path` and renamed over it, so no half-written file is ever seen.
///
/// # Errors
/// Those of [`render_rgb`]; `Io` naming the path if the file cannot be written.
///
/// # Example
/// ```no_run
/// use wrt::render::{self, Item, RenderOptions};
/// use wrt::world::{Object, Pose2, Scene, Table};
/// let table = Table::new(-0.35, [0.6, 0.0], [0.8, 1.2], 0.04)?;
/// let scene = Scene::new(table, Object::load("pitcher")?, Pose2::new(0.55, 0.0, 0.3))?;
/// let bodies = scene.bodies();
/// let items: Vec<Item> = bodies.iter().map(Item::from).collect();
/// render::scene_png("scene.png".as_ref(), &items, &RenderOptions::default())?;
/// # Ok::<(), wrt::Error>(())
/// ```
pub fn scene_png(path: &Path, items: &[Item], options: &RenderOptions) -> Result<Layout> {
    let (rgb, layout) = render_rgb(items, options)?;
    write_png(path, &rgb, options.width, options.height)?;
    Ok(layout)
}

/// Writes an 8-bit RGB image (`width * height * 3` bytes, rows top to bottom) as a PNG, atomically:
/// to a temporary file beside `path`, then renamed over it, so no half-written picture is left.
///
/// # Errors
/// [`ErrorKind::Io`](crate::ErrorKind::Io) naming the path; [`ErrorKind::Render`](crate::ErrorKind::Render)
/// when the buffer does not hold `width * height` pixels.
pub fn write_png(path: &Path, rgb: &[u8], width: u32, height: u32) -> Result<()> {
    if rgb.len() != width as usize * height as usize * 3 {
        return Err(Error::render(format!(
            "an RGB buffer of {} bytes is not a {width} x {height} image",
            rgb.len()
        )));
    }
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let io = |e: std::io::Error| Error::io(path.display(), e);
    let mut builder = tempfile::Builder::new();
    builder.prefix(".wrt-render-").suffix(".png.tmp");
    // A temporary file is private (0600); the picture is an ordinary file for everyone to read.
    #[cfg(unix)]
    builder.permissions(std::os::unix::fs::PermissionsExt::from_mode(0o644));
    let mut tmp = builder.tempfile_in(dir).map_err(io)?;
    {
        let mut encoder =
            png::Encoder::new(std::io::BufWriter::new(tmp.as_file_mut()), width, height);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        // Flat-shaded pictures come out about ten times smaller with per-row filter choice.
        encoder.set_compression(png::Compression::Best);
        encoder.set_adaptive_filter(png::AdaptiveFilterType::Adaptive);
        let png_error = |e: png::EncodingError| Error::io(path.display(), std::io::Error::other(e));
        let mut writer = encoder.write_header().map_err(png_error)?;
        writer.write_image_data(rgb).map_err(png_error)?;
        writer.finish().map_err(png_error)?;
    }
    tmp.as_file_mut().flush().map_err(io)?;
    tmp.persist(path).map_err(|e| io(e.error))?;
    Ok(())
}

/// The items for a world's bodies, for [`scene_png`].
pub fn world_items(bodies: &[WorldBody]) -> Vec<Item<'_>> {
    bodies.iter().map(Item::from).collect()
}

fn font_error<E: std::error::Error + Send + Sync>(
    e: plotters::drawing::DrawingAreaErrorKind<E>,
) -> Error {
    Error::render(format!(
        "{e} (text needs a font found by fontconfig: install fonts-dejavu-core)"
    ))
}

fn check_bounds(b: (Point3<f64>, Point3<f64>)) -> Result<(Point3<f64>, Point3<f64>)> {
    let ok = b.0.iter().chain(b.1.iter()).all(|c| c.is_finite()) && (0..3).all(|k| b.1[k] > b.0[k]);
    if ok {
        Ok(b)
    } else {
        Err(Error::invalid_config(
            "render.bounds",
            format!("must be finite with max > min on every axis, got {b:?}"),
        ))
    }
}

fn auto_bounds<'t>(tris: impl Iterator<Item = &'t Triangle>) -> Result<(Point3<f64>, Point3<f64>)> {
    let mut lo = Point3::from(Vector3::repeat(f64::INFINITY));
    let mut hi = Point3::from(Vector3::repeat(f64::NEG_INFINITY));
    for t in tris {
        for p in &t.corners {
            lo = lo.inf(p);
            hi = hi.sup(p);
        }
    }
    if !(lo.iter().chain(hi.iter()).all(|c| c.is_finite())) {
        return Err(Error::render(
            "nothing to draw: no items, or non-finite poses",
        ));
    }
    let margin = 0.05 * (hi - lo).max().max(0.01);
    Ok((lo - Vector3::repeat(margin), hi + Vector3::repeat(margin)))
}

/// Widens the smaller of two ranges so that one metre is as many pixels on both axes.
fn equal_aspect(h: (f64, f64), v: (f64, f64), columns: i32, rows: i32) -> ((f64, f64), (f64, f64)) {
    let per_px =
        ((h.1 - h.0) / f64::from(columns.max(1))).max((v.1 - v.0) / f64::from(rows.max(1)));
    let widen = |r: (f64, f64), px: i32| {
        let c = (r.0 + r.1) / 2.0;
        let half = per_px * f64::from(px) / 2.0;
        (c - half, c + half)
    };
    (widen(h, columns), widen(v, rows))
}

type Area<'b> = DrawingArea<BitMapBackend<'b>, plotters::coord::Shift>;

fn draw_view(
    area: &Area<'_>,
    view: &View,
    meshes: &[(Vec<Triangle>, Rgb)],
    (lo, hi): (Point3<f64>, Point3<f64>),
    legend: Option<&[Item]>,
) -> Result<PanelLayout> {
    let area = area
        .titled(view.title, ("sans-serif", 18))
        .map_err(font_error)?;
    let (a, b) = view.axes;
    let build = |h: (f64, f64), v: (f64, f64)| {
        ChartBuilder::on(&area)
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(h.0..h.1, v.0..v.1)
            .map_err(Error::render)
    };
    // The pixel size of the plotting area does not depend on the ranges: build once to learn it.
    let probe = build((lo[a], hi[a]), (lo[b], hi[b]))?;
    let (pc, pr) = probe.plotting_area().get_pixel_range();
    // plotters maps a range onto the area's pixels less the last one.
    let (h, v) = equal_aspect(
        (lo[a], hi[a]),
        (lo[b], hi[b]),
        pc.end - pc.start - 1,
        pr.end - pr.start - 1,
    );
    drop(probe);
    let mut chart = build(h, v)?;
    chart
        .configure_mesh()
        .x_desc(view.names.0)
        .y_desc(view.names.1)
        .light_line_style(RGBColor(235, 235, 235))
        .bold_line_style(RGBColor(210, 210, 210))
        .draw()
        .map_err(font_error)?;
    let light = view.light.normalize();
    let mut visible: Vec<(f64, &Triangle, Rgb)> = Vec::new();
    for (tris, base) in meshes {
        for t in tris {
            if t.normal.dot(&view.toward_viewer) > 1e-9 {
                visible.push((t.centroid().coords.dot(&view.toward_viewer), t, *base));
            }
        }
    }
    // Painter's order: farthest from the viewer first.
    visible.sort_by(|x, y| x.0.total_cmp(&y.0));
    let plot = chart.plotting_area();
    for (_, t, base) in &visible {
        let shade = 0.45 + 0.55 * t.normal.dot(&light).max(0.0);
        let fill = base.scaled(shade);
        let pts: Vec<(f64, f64)> = t.corners.iter().map(|p| (p[a], p[b])).collect();
        plot.draw(&Polygon::new(pts.clone(), fill.filled()))
            .map_err(Error::render)?;
        // The triangle's own colour on its border closes the rasteriser's seams between neighbours.
        plot.draw(&PathElement::new(
            vec![pts[0], pts[1], pts[2], pts[0]],
            fill.stroke_width(1),
        ))
        .map_err(Error::render)?;
        let outline = base.scaled(0.35);
        for k in 0..3 {
            if t.outlined[k] || t.silhouette(k, &view.toward_viewer) {
                plot.draw(&PathElement::new(
                    vec![pts[k], pts[(k + 1) % 3]],
                    outline.stroke_width(2),
                ))
                .map_err(Error::render)?;
            }
        }
    }
    if let Some(items) = legend {
        let mut seen: Vec<(String, Rgb)> = Vec::new();
        for item in items {
            let entry = (item.legend(), item.fill());
            if !seen.contains(&entry) {
                seen.push(entry);
            }
        }
        for (label, colour) in seen {
            let c = colour.scaled(1.0);
            chart
                .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())
                .map_err(Error::render)?
                .label(label)
                .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 14, y + 6)], c.filled()));
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 16))
            .draw()
            .map_err(font_error)?;
    }
    let (columns, rows) = chart.plotting_area().get_pixel_range();
    Ok(PanelLayout {
        horizontal: h,
        vertical: v,
        columns: (columns.start, columns.end),
        rows: (rows.start, rows.end),
    })
}

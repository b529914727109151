//! One row of the paper's Figure 2 per executed trajectory: the belief the decision was made in,
//! the hand where the guarded move stopped over the object, the likelihood of what it read in
//! every world state, and the updated belief.
//!
//! The four panels go into one picture per step, in the paper's reading order (left to right),
//! so that a step is understood at a glance and a sequence of steps is a sequence of files.

use super::belief::{BeliefPicture, CellValues, draw_cells};
use super::omega::footprint;
use super::{Item, ItemKind, RenderOptions, Rgb, render_rgb, write_png};
use crate::policy::ReplayedStep;
use crate::sim::{Environment, Execution, MotionEnd, Simulator, Trajectory};
use crate::world::{Pose2, Scene};
use crate::wrt::Wrt;
use crate::{Error, Result};
use nalgebra::{Point3, Vector3};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// An RGB8 picture: `width * height * 3` bytes, rows top to bottom.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Picture {
    /// Width, pixels.
    pub width: u32,
    /// Height, pixels.
    pub height: u32,
    /// The pixels.
    pub rgb: Vec<u8>,
}

/// How a step picture is drawn.
#[derive(Debug, Clone, PartialEq)]
pub struct StepPicture {
    /// Side of one belief panel, pixels (at least 200); the contact panel is twice as wide.
    pub panel: u32,
    /// The line above the panels.
    pub title: String,
    /// Ball options of the three belief panels (their size and title are set per panel).
    pub balls: BeliefPicture,
    /// The true pose, marked in the belief panels.
    pub true_pose: Option<Pose2>,
}

impl Default for StepPicture {
    fn default() -> Self {
        StepPicture {
            panel: 440,
            title: String::new(),
            balls: BeliefPicture::default(),
            true_pose: None,
        }
    }
}

/// Height of the title strip above the panels, pixels.
const TITLE: u32 = 44;

/// The likelihood panel's ball colour (the belief panels use the picture's own).
const LIKELIHOOD: Rgb = Rgb(230, 140, 40);

impl StepPicture {
    /// The size of the contact panel this picture expects: two panels wide, one high.
    pub fn contact_size(&self) -> (u32, u32) {
        (2 * self.panel, self.panel)
    }

    /// The size of the whole picture.
    pub fn size(&self) -> (u32, u32) {
        (5 * self.panel, self.panel + TITLE)
    }
}

/// Draws one step (prior, contact, likelihood, posterior, left to right) and writes the PNG
/// atomically.
///
/// # Arguments
/// * `contact`: the hand at the stop, [`StepPicture::contact_size`] pixels (from
///   [`contact_picture`] on the arm); a grey placeholder when `None`.
///
/// # Errors
/// [`ErrorKind::InvalidConfig`](crate::ErrorKind::InvalidConfig) for a panel under 200 pixels;
/// [`ErrorKind::ShapeMismatch`](crate::ErrorKind::ShapeMismatch) for a contact picture of
/// another size or a likelihood not one per grid cell; errors of
/// [`cells_rgb`](super::belief::cells_rgb) (nothing to draw) and of [`write_png`] (the path).
pub fn step_png(
    path: &Path,
    step: &ReplayedStep,
    contact: Option<&Picture>,
    opts: &StepPicture,
) -> Result<()> {
    let picture = step_picture(step, contact, opts)?;
    write_png(path, &picture.rgb, picture.width, picture.height)
}

/// [`step_png`] into a buffer.
///
/// # Errors
/// As [`step_png`], without the file.
pub fn step_picture(
    step: &ReplayedStep,
    contact: Option<&Picture>,
    opts: &StepPicture,
) -> Result<Picture> {
    if opts.panel < 200 {
        return Err(Error::invalid_config(
            "step picture panel",
            format!("must be at least 200 pixels, got {}", opts.panel),
        ));
    }
    let (cw, ch) = opts.contact_size();
    if let Some(c) = contact
        && (c.width, c.height, c.rgb.len()) != (cw, ch, cw as usize * ch as usize * 3)
    {
        return Err(Error::shape_mismatch(
            "contact picture pixels (two panels wide, one high)",
            cw as usize * ch as usize,
            c.rgb.len() / 3,
        ));
    }
    let grid = step.prior.grid().clone();
    if step.likelihood.len() != grid.len() {
        return Err(Error::shape_mismatch(
            "step likelihood (one per grid cell)",
            grid.len(),
            step.likelihood.len(),
        ));
    }
    let likelihood = CellValues::new(
        grid.clone(),
        (0..step.likelihood.len() as u32).collect(),
        step.likelihood.clone(),
    )?
    .averaged();
    let (width, height) = opts.size();
    let mut rgb = vec![255u8; width as usize * height as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (width, height)).into_drawing_area();
        root.fill(&WHITE).map_err(Error::render)?;
        let (title, body) = root.split_vertically(TITLE);
        title
            .titled(&opts.title, ("sans-serif", 20))
            .map_err(super::font_error)?;
        let p = opts.panel as i32;
        let panel = |k: i32, w: i32| body.clone().shrink((k * p, 0), (w * p, p));
        let balls = |title: String, colour: Rgb| BeliefPicture {
            width: opts.panel,
            height: opts.panel,
            title,
            colour,
            mark: opts.true_pose,
            ..opts.balls.clone()
        };
        let prior = CellValues::of_belief(&step.prior);
        let posterior = CellValues::of_belief(&step.posterior);
        let entropy = |b: &crate::belief::Belief| {
            format!("H {:.2} nats, {} cells", b.entropy(), b.cells().len())
        };
        let blank = |area: &DrawingArea<BitMapBackend<'_>, Shift>, note: &str| -> Result<()> {
            area.fill(&RGBColor(235, 235, 235)).map_err(Error::render)?;
            area.titled(note, ("sans-serif", 16))
                .map_err(super::font_error)?;
            Ok(())
        };
        // A panel with no positive value has no balls: the note says why instead.
        let cells_or = |area: DrawingArea<BitMapBackend<'_>, Shift>,
                        values: &CellValues,
                        pic: &BeliefPicture,
                        note: &str|
         -> Result<()> {
            if values.max() > 0.0 {
                draw_cells(&area, values, None, pic)
            } else {
                blank(&area, note)
            }
        };
        cells_or(
            panel(0, 1),
            &prior,
            &balls(
                format!("belief before ({})", entropy(&step.prior)),
                opts.balls.colour,
            ),
            "(before: all mass on failed)",
        )?;
        cells_or(
            panel(3, 1),
            &likelihood,
            &balls("likelihood of the reading".into(), LIKELIHOOD),
            "(reading impossible in every cell)",
        )?;
        cells_or(
            panel(4, 1),
            &posterior,
            &balls(
                format!("belief after ({})", entropy(&step.posterior)),
                opts.balls.colour,
            ),
            "(after: all mass on failed)",
        )?;
        if contact.is_none() {
            blank(&panel(1, 2), "(no contact picture)")?;
        }
        root.present().map_err(Error::render)?;
    }
    if let Some(c) = contact {
        // Row by row into the panel's place: columns [panel, 3 * panel), below the title.
        let (x0, y0) = (opts.panel as usize, TITLE as usize);
        for row in 0..ch as usize {
            let src = &c.rgb[row * cw as usize * 3..(row + 1) * cw as usize * 3];
            let at = ((y0 + row) * width as usize + x0) * 3;
            rgb[at..at + src.len()].copy_from_slice(src);
        }
    }
    Ok(Picture { width, height, rgb })
}

/// The hand where `wrt` placed at `placed_at` stops when the object is really at `true_pose`
/// (the guarded move re-simulated without reporting noise, so this is what the arm did), over
/// the object, from above and from the side: the object at its true pose (filled), where the
/// estimate put it (red outline, from above), the tool's path (black) and its stop (a yellow
/// disc on a sensed contact, green at the end of the path, a red cross where it knocked the
/// object, grey where the arm could not follow).
///
/// # Returns
/// The picture and the execution it shows.
///
/// # Errors
/// Errors of the simulator and of [`render_rgb`]; a size under 200 x 150 pixels.
pub fn contact_picture(
    sim: &Simulator,
    scene: &Scene,
    wrt: &Wrt,
    placed_at: &Pose2,
    true_pose: &Pose2,
    (width, height): (u32, u32),
) -> Result<(Picture, Execution)> {
    let table_height = scene.table().height();
    let env = Environment::from_scene_at(scene, true_pose)?;
    let exec = sim.execute(&Trajectory::from_wrt(wrt, placed_at, table_height)?, &env)?;
    let robot = sim.robot();
    let bodies = scene.bodies_at(true_pose);
    let mut items: Vec<Item> = super::world_items(&bodies);
    for (body, pose) in robot
        .bodies()
        .iter()
        .zip(robot.body_poses(&exec.joints, &exec.hand))
    {
        let role = match body.surface {
            crate::robot::Surface::Sensed(_) => ItemKind::SensedPad,
            crate::robot::Surface::Unsensed => ItemKind::RobotLink,
        };
        items.push(Item::shape(pose, body.shape.as_ref(), role));
    }
    let tool = exec.tool_pose.translation.vector;
    let object = scene.object_isometry_at(true_pose).translation.vector;
    let lo = tool.inf(&object) - Vector3::new(0.15, 0.15, 0.04);
    let hi = tool.sup(&object) + Vector3::new(0.15, 0.15, 0.15);
    let stop = match &exec.outcome {
        MotionEnd::Contact(_) => "sensed contact",
        MotionEnd::Completed => "path completed",
        MotionEnd::Failed { .. } => "unsensed contact: knocked",
        MotionEnd::Infeasible { .. } => "infeasible",
    };
    let options = RenderOptions {
        width,
        height,
        title: format!("{} at w*: {stop}", wrt.name),
        bounds: Some((Point3::from(lo), Point3::from(hi))),
        curve_segments: 16,
    };
    let (mut rgb, layout) = render_rgb(&items, &options)?;
    let footprint = footprint(scene.object());
    let estimate = scene.object_isometry_at(placed_at);
    let mut outline: Vec<(i32, i32)> = footprint
        .iter()
        .map(|&(x, y)| layout.top_pixel(&(estimate * Point3::new(x, y, 0.0))))
        .collect();
    if let Some(&first) = outline.first() {
        outline.push(first);
    }
    let path: Vec<Point3<f64>> = exec
        .path
        .iter()
        .map(|p| Point3::from(p.translation.vector))
        .collect();
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (width, height)).into_drawing_area();
        let draw = |e: DrawingAreaErrorKind<_>| Error::render(format!("contact picture: {e}"));
        root.draw(&PathElement::new(outline, RED.stroke_width(2)))
            .map_err(draw)?;
        for (panel, side) in [(layout.top, false), (layout.side, true)] {
            let px = |p: &Point3<f64>| {
                if side {
                    layout.side_pixel(p)
                } else {
                    layout.top_pixel(p)
                }
            };
            let line: Vec<(i32, i32)> = path.iter().map(px).collect();
            for w in line.windows(2) {
                if let Some((a, b)) = clip(w[0], w[1], &panel) {
                    root.draw(&PathElement::new(vec![a, b], BLACK.stroke_width(2)))
                        .map_err(draw)?;
                }
            }
            let Some(&end) = line.last() else { continue };
            let inside = (panel.columns.0..panel.columns.1).contains(&end.0)
                && (panel.rows.0..panel.rows.1).contains(&end.1);
            if !inside {
                continue;
            }
            match &exec.outcome {
                MotionEnd::Contact(_) => {
                    root.draw(&Circle::new(end, 7, RGBColor(240, 200, 0).filled()))
                }
                MotionEnd::Completed => {
                    root.draw(&Circle::new(end, 6, RGBColor(40, 170, 60).filled()))
                }
                MotionEnd::Failed { .. } => root.draw(&Cross::new(end, 7, RED.stroke_width(3))),
                MotionEnd::Infeasible { .. } => root.draw(&Rectangle::new(
                    [(end.0 - 6, end.1 - 6), (end.0 + 6, end.1 + 6)],
                    RGBColor(128, 128, 128).filled(),
                )),
            }
            .map_err(draw)?;
        }
        root.present().map_err(draw)?;
    }
    Ok((Picture { width, height, rgb }, exec))
}

/// The part of the segment `a`-`b` inside a panel's plotting area (Liang-Barsky), in pixels: the
/// start of a path (the home pose) lies far outside a close-up.
fn clip(
    a: (i32, i32),
    b: (i32, i32),
    panel: &super::PanelLayout,
) -> Option<((i32, i32), (i32, i32))> {
    let (x0, y0) = (f64::from(a.0), f64::from(a.1));
    let (dx, dy) = (f64::from(b.0) - x0, f64::from(b.1) - y0);
    let (left, right) = (f64::from(panel.columns.0), f64::from(panel.columns.1 - 1));
    let (top, bottom) = (f64::from(panel.rows.0), f64::from(panel.rows.1 - 1));
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (p, q) in [
        (-dx, x0 - left),
        (dx, right - x0),
        (-dy, y0 - top),
        (dy, bottom - y0),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let t = q / p;
            if p < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
        }
    }
    if t0 > t1 {
        return None;
    }
    let at = |t: f64| ((x0 + t * dx).round() as i32, (y0 + t * dy).round() as i32);
    Some((at(t0), at(t1)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clip_keeps_the_inside_part_of_a_segment() {
        let panel = crate::render::PanelLayout {
            horizontal: (0.0, 1.0),
            vertical: (0.0, 1.0),
            columns: (10, 111),
            rows: (20, 121),
        };
        assert_eq!(clip((20, 30), (40, 50), &panel), Some(((20, 30), (40, 50))));
        assert_eq!(
            clip((0, 70), (200, 70), &panel),
            Some(((10, 70), (110, 70)))
        );
        assert_eq!(
            clip((60, 0), (60, 300), &panel),
            Some(((60, 20), (60, 120)))
        );
        assert_eq!(clip((0, 0), (5, 300), &panel), None);
    }
}

//! The picture of the paper's Figure 1: the observation function `Omega_tau(w, e)` of one
//! trajectory as a matrix, rows true poses `w`, columns estimated poses `e`.
//!
//! Each panel shows, from above, the object at its true pose (filled) and where the estimate
//! puts it (outline), the tool's path of `tau(e)` run in world `w` (black), and where it stopped:
//! a yellow disc on a sensed contact, a green one where it completed, a red cross where an
//! unsensed contact knocked the object, a grey square where the arm could not follow the path.

use super::write_png;
use crate::sim::{Environment, MotionEnd, Simulator, Trajectory};
use crate::world::{Pose2, Scene};
use crate::wrt::Wrt;
use crate::{Error, Result};
use nalgebra::Point3;
use plotters::prelude::*;
use std::path::Path;

/// One panel's simulation: the tool path and how it ended.
struct Panel {
    path: Vec<(f64, f64)>,
    outcome: MotionEnd,
}

/// Draws `Omega_tau(w, e)` for every pair of `poses` (rows true, columns estimated) and writes the
/// PNG atomically.
///
/// # Errors
/// [`ErrorKind::InvalidConfig`](crate::ErrorKind::InvalidConfig) for no poses or more than 6;
/// errors of the simulator; [`ErrorKind::Render`](crate::ErrorKind::Render) when drawing fails.
pub fn omega_png(
    path: &Path,
    sim: &Simulator,
    scene: &Scene,
    wrt: &Wrt,
    poses: &[Pose2],
) -> Result<()> {
    if poses.is_empty() || poses.len() > 6 {
        return Err(Error::invalid_config(
            "poses",
            format!("between 1 and 6 are drawn, got {}", poses.len()),
        ));
    }
    let height = scene.table().height();
    let mut panels = Vec::new();
    for w in poses {
        let env = Environment::from_scene_at(scene, w)?;
        for e in poses {
            let exec = sim.execute(&Trajectory::from_wrt(wrt, e, height)?, &env)?;
            let path = exec
                .path
                .iter()
                .map(|p| (p.translation.x, p.translation.y))
                .collect();
            panels.push(Panel {
                path,
                outcome: exec.outcome,
            });
        }
    }
    let footprint = footprint(scene.object());
    let place = |pose: &Pose2| -> Vec<(f64, f64)> {
        footprint
            .iter()
            .map(|&(x, y)| {
                let p = pose.to_isometry(0.0) * Point3::new(x, y, 0.0);
                (p.x, p.y)
            })
            .collect()
    };
    // One frame for every panel: the objects and the part of the paths near them.
    let (mut lo, mut hi) = (
        (f64::INFINITY, f64::INFINITY),
        (f64::NEG_INFINITY, f64::NEG_INFINITY),
    );
    for p in poses.iter().flat_map(place) {
        lo = (lo.0.min(p.0), lo.1.min(p.1));
        hi = (hi.0.max(p.0), hi.1.max(p.1));
    }
    let margin = 0.08;
    let (x0, x1, y0, y1) = (lo.0 - margin, hi.0 + margin, lo.1 - margin, hi.1 + margin);
    let n = poses.len();
    let cell = 300u32;
    let (w_px, h_px) = (cell * n as u32 + 60, cell * n as u32 + 90);
    let mut rgb = vec![0u8; w_px as usize * h_px as usize * 3];
    let draw = |rgb: &mut [u8]| -> std::result::Result<(), Box<dyn std::error::Error>> {
        let root = BitMapBackend::with_buffer(rgb, (w_px, h_px)).into_drawing_area();
        root.fill(&WHITE)?;
        let (title, body) = root.split_vertically(50);
        title.titled(
            &format!(
                "Omega of {}: rows true pose w, columns estimated pose e",
                wrt.name
            ),
            ("sans-serif", 20),
        )?;
        let (_, grid) = body.split_horizontally(60);
        let areas = grid.split_evenly((n, n));
        for (k, area) in areas.iter().enumerate() {
            let (i, j) = (k / n, k % n);
            let caption = format!(
                "w ({:.2},{:.2},{:.0}°)  e ({:.2},{:.2},{:.0}°)",
                poses[i].x,
                poses[i].y,
                poses[i].theta.to_degrees(),
                poses[j].x,
                poses[j].y,
                poses[j].theta.to_degrees()
            );
            let mut chart = ChartBuilder::on(area)
                .caption(caption, ("sans-serif", 11))
                .margin(6)
                .build_cartesian_2d(x0..x1, y0..y1)?;
            chart
                .configure_mesh()
                .disable_mesh()
                .x_labels(3)
                .y_labels(3)
                .label_style(("sans-serif", 9))
                .draw()?;
            chart.draw_series(std::iter::once(Polygon::new(
                place(&poses[i]),
                RGBColor(70, 130, 200).filled(),
            )))?;
            let mut outline = place(&poses[j]);
            outline.push(outline[0]);
            chart.draw_series(std::iter::once(PathElement::new(
                outline,
                RED.stroke_width(2),
            )))?;
            let panel = &panels[k];
            chart.draw_series(std::iter::once(PathElement::new(
                panel.path.clone(),
                BLACK.stroke_width(2),
            )))?;
            if let Some(&stop) = panel.path.last() {
                match &panel.outcome {
                    MotionEnd::Contact(_) => {
                        chart.draw_series(std::iter::once(Circle::new(
                            stop,
                            7,
                            RGBColor(240, 200, 0).filled(),
                        )))?;
                    }
                    MotionEnd::Completed => {
                        chart.draw_series(std::iter::once(Circle::new(
                            stop,
                            6,
                            RGBColor(40, 170, 60).filled(),
                        )))?;
                    }
                    MotionEnd::Failed { .. } => {
                        chart.draw_series(std::iter::once(Cross::new(
                            stop,
                            7,
                            RED.stroke_width(3),
                        )))?;
                    }
                    MotionEnd::Infeasible { .. } => {
                        chart.draw_series(std::iter::once(Rectangle::new(
                            [
                                (stop.0 - 0.01, stop.1 - 0.01),
                                (stop.0 + 0.01, stop.1 + 0.01),
                            ],
                            RGBColor(128, 128, 128).filled(),
                        )))?;
                    }
                }
            }
        }
        root.present()?;
        Ok(())
    };
    draw(&mut rgb).map_err(|e| Error::render(format!("omega picture: {e}")))?;
    write_png(path, &rgb, w_px, h_px)
}

/// The object's outline on the table in its own frame: the convex hull of its mesh seen from
/// above, counter-clockwise.
pub(super) fn footprint(object: &crate::world::Object) -> Vec<(f64, f64)> {
    hull(
        object
            .mesh()
            .vertices()
            .iter()
            .map(|p| (p.x, p.y))
            .collect(),
    )
}

/// The convex hull of points in the plane (Andrew's monotone chain), counter-clockwise.
pub(super) fn hull(mut p: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
    p.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    p.dedup();
    if p.len() < 3 {
        return p;
    }
    let cross = |o: (f64, f64), a: (f64, f64), b: (f64, f64)| {
        (a.0 - o.0) * (b.1 - o.1) - (a.1 - o.1) * (b.0 - o.0)
    };
    let mut h: Vec<(f64, f64)> = Vec::new();
    for pass in 0..2 {
        let start = h.len();
        let points: Box<dyn Iterator<Item = &(f64, f64)>> = if pass == 0 {
            Box::new(p.iter())
        } else {
            Box::new(p.iter().rev())
        };
        for &q in points {
            while h.len() >= start + 2 && cross(h[h.len() - 2], h[h.len() - 1], q) <= 0.0 {
                h.pop();
            }
            h.push(q);
        }
        h.pop();
    }
    h
}

#[cfg(test)]
mod tests {
    #[test]
    fn hull_of_a_square_with_an_inside_point() {
        let h = super::hull(vec![
            (0.0, 0.0),
            (1.0, 0.0),
            (1.0, 1.0),
            (0.0, 1.0),
            (0.5, 0.5),
        ]);
        assert_eq!(h, vec![(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)]);
    }
}

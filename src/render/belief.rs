//! The belief as balls at the (x, y, theta) grid points: the belief pictures of the paper's
//! Figure 2.
//!
//! A [`CellValues`] is a non-negative value per grid cell: a belief's probabilities, or the
//! likelihood of one reading in each world state. It is drawn in an oblique 3D view of the state
//! space (x to the right, y into the picture, theta up) as one ball per cell, with radius
//! proportional to the square root of the value (so that a ball's area is proportional to it)
//! and the largest ball [`BeliefPicture::max_radius`] pixels. Cells below a floor (a fraction of
//! the largest value) or outside the top `N` are left out, which keeps the picture readable and
//! the drawing time bounded. On a grid with more than [`BeliefPicture::max_per_axis`] cells along
//! an axis, neighbouring cells are summed into one ball (averaged, for values that are not
//! masses), so that the balls stay apart. Balls can be coloured by a second quantity, such as the
//! observation likelihood of each cell, on the viridis scale.
//!
//! The view shows the whole grid, so that pictures of successive beliefs over one grid are
//! directly comparable.

use super::{Rgb, font_error, write_png};
use crate::belief::{Belief, CellIndex, Grid, Likelihood};
use crate::world::Pose2;
use crate::world::pose::wrap_angle;
use crate::{Error, Result};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::colors::colormaps::ViridisRGB;
use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Arc;

/// A non-negative value for some cells of a grid: what the balls of a picture show.
#[derive(Debug, Clone, PartialEq)]
pub struct CellValues {
    grid: Arc<Grid>,
    cells: Vec<CellIndex>,
    values: Vec<f64>,
    // A display bin shows the mean of its cells (a likelihood), not their sum (a mass).
    averaged: bool,
}

impl CellValues {
    /// Values at explicit cells.
    ///
    /// # Errors
    /// [`ErrorKind::ShapeMismatch`](crate::ErrorKind::ShapeMismatch) for unequal lengths or a cell
    /// outside the grid; [`ErrorKind::InvalidConfig`](crate::ErrorKind::InvalidConfig) for a
    /// negative or non-finite value (naming the cell).
    pub fn new(grid: Arc<Grid>, cells: Vec<CellIndex>, values: Vec<f64>) -> Result<CellValues> {
        if cells.len() != values.len() {
            return Err(Error::shape_mismatch(
                "cell values (one per cell)",
                cells.len(),
                values.len(),
            ));
        }
        if let Some(&c) = cells.iter().find(|&&c| c as usize >= grid.len()) {
            return Err(Error::shape_mismatch(
                "cell index of a picture (must be below the grid size)",
                grid.len(),
                c as usize,
            ));
        }
        if let Some((c, v)) = cells
            .iter()
            .zip(&values)
            .find(|(_, v)| !(v.is_finite() && **v >= 0.0))
        {
            return Err(Error::invalid_config(
                format!("cell values: cell {c}"),
                format!("must be non-negative and finite, got {v}"),
            ));
        }
        Ok(CellValues {
            grid,
            cells,
            values,
            averaged: false,
        })
    }

    /// The same values marked as not being masses (a likelihood, a density): where a picture
    /// sums cells into one ball, it shows their mean instead of their sum, so that a bin at the
    /// grid's edge holding fewer cells is not drawn smaller.
    pub fn averaged(mut self) -> CellValues {
        self.averaged = true;
        self
    }

    /// Whether [`CellValues::averaged`] marked these values.
    pub fn is_averaged(&self) -> bool {
        self.averaged
    }

    /// A belief's probabilities on its cells with mass (the `failed` state has no place in the
    /// grid and is left out).
    pub fn of_belief(belief: &Belief) -> CellValues {
        CellValues {
            grid: belief.grid().clone(),
            cells: belief.cells().to_vec(),
            values: belief.masses().to_vec(),
            averaged: false,
        }
    }

    /// The likelihood `P(o | s')` of one reading at each of `cells`, [averaged](CellValues::averaged)
    /// in display bins.
    ///
    /// # Errors
    /// As [`CellValues::new`]: a cell outside the grid, a likelihood that is NaN, infinite or
    /// negative.
    pub fn of_likelihood(
        grid: Arc<Grid>,
        cells: impl IntoIterator<Item = CellIndex>,
        likelihood: &(impl Likelihood + ?Sized),
    ) -> Result<CellValues> {
        let cells: Vec<CellIndex> = cells.into_iter().collect();
        // The cells are checked before a likelihood table is indexed with them.
        let values = match cells.iter().find(|&&c| c as usize >= grid.len()) {
            Some(_) => vec![0.0; cells.len()],
            None => cells.iter().map(|&c| likelihood.likelihood(c)).collect(),
        };
        Ok(CellValues::new(grid, cells, values)?.averaged())
    }

    /// The grid the cells belong to.
    pub fn grid(&self) -> &Arc<Grid> {
        &self.grid
    }

    /// The cells, in the order given.
    pub fn cells(&self) -> &[CellIndex] {
        &self.cells
    }

    /// The values of [`CellValues::cells`], in the same order.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// The largest value, 0 when there are no cells.
    pub fn max(&self) -> f64 {
        self.values.iter().copied().fold(0.0, f64::max)
    }

    /// The value at `cell`, 0 where none is given. Linear in the number of cells.
    pub fn get(&self, cell: CellIndex) -> f64 {
        self.cells
            .iter()
            .position(|&c| c == cell)
            .map_or(0.0, |i| self.values[i])
    }
}

/// How a belief picture is drawn.
#[derive(Debug, Clone, PartialEq)]
pub struct BeliefPicture {
    /// Image width, pixels (at least 200).
    pub width: u32,
    /// Image height, pixels (at least 150).
    pub height: u32,
    /// The title above the view.
    pub title: String,
    /// Radius of the ball of the largest value, pixels (at least 1).
    pub max_radius: f64,
    /// Cells whose value is below this fraction of the largest are not drawn; in [0, 1).
    pub floor: f64,
    /// Only the largest this many balls are drawn, if set (at least 1).
    pub top: Option<usize>,
    /// At most this many balls along each axis (at least 1): on a finer grid, neighbouring
    /// cells are summed into one ball at their centre, so that balls stay apart.
    pub max_per_axis: usize,
    /// The balls' colour when they are not coloured by a second quantity.
    pub colour: Rgb,
    /// Horizontal rotation of the view, radians (0 looks along +y).
    pub yaw: f64,
    /// Elevation of the view, radians (0 looks horizontally).
    pub pitch: f64,
    /// A pose marked with a black cross (the true pose, in an experiment).
    pub mark: Option<Pose2>,
}

impl Default for BeliefPicture {
    fn default() -> Self {
        BeliefPicture {
            width: 700,
            height: 600,
            title: "belief".into(),
            max_radius: 14.0,
            floor: 1e-3,
            top: Some(2000),
            max_per_axis: 10,
            colour: Rgb(70, 110, 200),
            yaw: 0.6,
            pitch: 0.35,
            mark: None,
        }
    }
}

impl BeliefPicture {
    fn validate(&self) -> Result<()> {
        let bad = |field: &str, reason: String| Err(Error::invalid_config(field, reason));
        if self.width < 200 || self.height < 150 {
            return bad(
                "belief picture width/height",
                format!(
                    "must be at least 200 x 150 pixels, got {} x {}",
                    self.width, self.height
                ),
            );
        }
        if !(self.max_radius.is_finite() && self.max_radius >= 1.0) {
            return bad(
                "belief picture max_radius",
                format!("must be at least 1 pixel, got {}", self.max_radius),
            );
        }
        if !(0.0..1.0).contains(&self.floor) {
            return bad(
                "belief picture floor",
                format!("must be in [0, 1), got {}", self.floor),
            );
        }
        if self.max_per_axis == 0 {
            return bad("belief picture max_per_axis", "must be at least 1".into());
        }
        if self.top == Some(0) {
            return bad("belief picture top", "must be at least 1".into());
        }
        if !(self.yaw.is_finite() && self.pitch.is_finite()) {
            return bad(
                "belief picture yaw/pitch",
                format!("must be finite, got {} / {}", self.yaw, self.pitch),
            );
        }
        if self.mark.is_some_and(|m| !m.is_finite()) {
            return bad(
                "belief picture mark",
                format!("must be finite, got {:?}", self.mark),
            );
        }
        Ok(())
    }
}

/// Draws a belief's probabilities as balls and writes the PNG atomically.
///
/// # Errors
/// As [`cells_png`].
///
/// # Example
/// ```no_run
/// use wrt::belief::{AxisConfig, Belief, GaussianPrior, Grid, GridConfig};
/// use wrt::render::belief::{BeliefPicture, belief_png};
/// use wrt::world::Pose2;
/// let axis = AxisConfig { resolution: 0.01, half_extent: 0.05 };
/// let grid = Grid::new(&GridConfig {
///     nominal: Pose2::new(0.6, 0.0, 0.0),
///     x: axis,
///     y: axis,
///     theta: AxisConfig { resolution: 0.1, half_extent: 0.3 },
/// })?;
/// let prior = GaussianPrior { mean: Pose2::new(0.6, 0.0, 0.0), std: [0.02, 0.02, 0.1] };
/// let b = Belief::gaussian(grid.into(), &prior, 1e-9)?;
/// belief_png("belief.png".as_ref(), &b, &BeliefPicture::default())?;
/// # Ok::<(), wrt::Error>(())
/// ```
pub fn belief_png(path: &Path, belief: &Belief, opts: &BeliefPicture) -> Result<()> {
    cells_png(path, &CellValues::of_belief(belief), None, opts)
}

/// Draws `size` as balls (radius by the square root of the value), coloured by `colour` when
/// given (viridis, from 0 to its largest value; a cell it does not list counts as 0), and writes
/// the PNG atomically (a temporary file beside `path`, renamed over it).
///
/// # Errors
/// As [`cells_rgb`]; [`ErrorKind::Io`](crate::ErrorKind::Io) naming the path when it cannot be
/// written (a missing or read-only folder).
pub fn cells_png(
    path: &Path,
    size: &CellValues,
    colour: Option<&CellValues>,
    opts: &BeliefPicture,
) -> Result<()> {
    let rgb = cells_rgb(size, colour, opts)?;
    write_png(path, &rgb, opts.width, opts.height)
}

/// Draws `size` as balls into an RGB8 buffer (`width * height * 3` bytes, rows top to bottom).
///
/// # Errors
/// * [`ErrorKind::Render`](crate::ErrorKind::Render) when there is nothing to draw (no cell, or
///   every value 0: a belief with all its mass on `failed`), or drawing fails (no font).
/// * [`ErrorKind::InvalidConfig`](crate::ErrorKind::InvalidConfig) for bad options (naming the
///   field).
/// * [`ErrorKind::ShapeMismatch`](crate::ErrorKind::ShapeMismatch) when `colour` is over another
///   grid.
///
/// # Performance
/// Linear in the number of cells plus `N log N` for the `N` balls drawn: about 5 ms for a
/// 700 x 600 picture of a 25 x 25 x 31 grid (`cargo bench --bench render`).
pub fn cells_rgb(
    size: &CellValues,
    colour: Option<&CellValues>,
    opts: &BeliefPicture,
) -> Result<Vec<u8>> {
    opts.validate()?;
    let mut rgb = vec![255u8; opts.width as usize * opts.height as usize * 3];
    {
        let root =
            BitMapBackend::with_buffer(&mut rgb, (opts.width, opts.height)).into_drawing_area();
        draw_cells(&root, size, colour, opts)?;
        root.present().map_err(Error::render)?;
    }
    Ok(rgb)
}

/// One ball: where, how big, what colour.
struct Ball {
    at: (f64, f64, f64),
    radius: f64,
    fill: RGBColor,
}

/// A display bin: per-axis bin indices `(x, y, theta)`.
type Bin = (usize, usize, usize);

/// The balls to draw: above the floor, the top `N`, largest first.
fn balls(
    size: &CellValues,
    colour: Option<&CellValues>,
    opts: &BeliefPicture,
) -> Result<Vec<Ball>> {
    let max = size.max();
    if max <= 0.0 {
        return Err(Error::render(format!(
            "nothing to draw: {} cells, none with a positive value (a belief with all its \
             mass on `failed`, or an empty one)",
            size.cells.len()
        )));
    }
    let tint = match colour {
        Some(c) if *c.grid != *size.grid => {
            return Err(Error::shape_mismatch(
                "colour values of a belief picture (same grid as the sizes)",
                size.grid.len(),
                c.grid.len(),
            ));
        }
        Some(c) => {
            let mut dense = vec![0.0; size.grid.len()];
            for (&cell, &v) in c.cells.iter().zip(&c.values) {
                dense[cell as usize] = v;
            }
            Some((dense, c.max()))
        }
        None => None,
    };
    // Cells are summed into display bins of at most `max_per_axis` per axis, so that a fine grid
    // still shows as separate balls; a bin's colour is the largest of its cells'.
    let grid = &*size.grid;
    let factor = |n: usize| n.div_ceil(opts.max_per_axis).max(1);
    let k = (factor(grid.x.n), factor(grid.y.n), factor(grid.theta.n));
    // (sum of values, largest colour value, cells)
    let mut bins: BTreeMap<Bin, (f64, f64, u32)> = BTreeMap::new();
    for (&cell, &v) in size.cells.iter().zip(&size.values) {
        let (ix, iy, it) = grid.coords(cell);
        let c = tint.as_ref().map_or(0.0, |(dense, _)| dense[cell as usize]);
        let bin = bins.entry((ix / k.0, iy / k.1, it / k.2)).or_default();
        bin.0 += v;
        bin.1 = bin.1.max(c);
        bin.2 += 1;
    }
    let bins: BTreeMap<Bin, (f64, f64)> = bins
        .into_iter()
        .map(|(k, (sum, c, n))| {
            let v = if size.averaged {
                sum / f64::from(n)
            } else {
                sum
            };
            (k, (v, c))
        })
        .collect();
    let max = bins.values().map(|b| b.0).fold(0.0, f64::max);
    let mut chosen: Vec<(Bin, (f64, f64))> = bins
        .into_iter()
        .filter(|&(_, (v, _))| v > 0.0 && v >= opts.floor * max)
        .collect();
    chosen.sort_by(|a, b| b.1.0.total_cmp(&a.1.0).then(a.0.cmp(&b.0)));
    if let Some(n) = opts.top {
        chosen.truncate(n);
    }
    let centre = |axis: &crate::belief::Axis, b: usize, k: usize| {
        let (lo, hi) = (b * k, ((b + 1) * k).min(axis.n) - 1);
        let c = axis.first + axis.step * (lo + hi) as f64 / 2.0;
        if axis.wraps { wrap_angle(c) } else { c }
    };
    let base = opts.colour.scaled(1.0);
    Ok(chosen
        .into_iter()
        .map(|((bx, by, bt), (v, c))| {
            let p = Pose2::new(
                centre(&grid.x, bx, k.0),
                centre(&grid.y, by, k.1),
                centre(&grid.theta, bt, k.2),
            );
            let fill = match &tint {
                Some((_, cmax)) if *cmax > 0.0 => ViridisRGB.get_color((c / cmax) as f32),
                Some(_) => ViridisRGB.get_color(0.0),
                None => base,
            };
            Ball {
                at: view_point(&p),
                radius: (opts.max_radius * (v / max).sqrt()).max(1.0),
                fill,
            }
        })
        .collect())
}

/// Where a pose sits in plotters' 3D coordinates: x across, theta up, and -y into the picture
/// (plotters' depth axis points toward the viewer; negating y keeps the view right-handed).
fn view_point(p: &Pose2) -> (f64, f64, f64) {
    (p.x, p.theta, -p.y)
}

/// The extent of an axis: from the first cell's lower bound to the last one's upper bound.
fn extent(axis: &crate::belief::Axis) -> (f64, f64) {
    (axis.bounds(0).0, axis.bounds(axis.n - 1).1)
}

/// Draws the balls of `size` (and the title) into `area`.
pub(super) fn draw_cells<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    size: &CellValues,
    colour: Option<&CellValues>,
    opts: &BeliefPicture,
) -> Result<()> {
    opts.validate()?;
    let balls = balls(size, colour, opts)?;
    let render = |e: DrawingAreaErrorKind<DB::ErrorType>| Error::render(e.to_string());
    area.fill(&WHITE).map_err(render)?;
    let grid = &size.grid;
    let (x, y, th) = (extent(&grid.x), extent(&grid.y), extent(&grid.theta));
    let mut chart = ChartBuilder::on(area)
        .caption(&opts.title, ("sans-serif", 18))
        .margin(10)
        .build_cartesian_3d(x.0..x.1, th.0..th.1, -y.1..-y.0)
        .map_err(font_error)?;
    chart.with_projection(|mut pb| {
        pb.yaw = opts.yaw;
        pb.pitch = opts.pitch;
        pb.scale = 0.8;
        pb.into_matrix()
    });
    let metres = |v: &f64| format!("{v:.2}");
    // A tick at y = 0 would read "-0.00".
    let minus_metres = |v: &f64| format!("{:.2}", -v).replace("-0.00", "0.00");
    let radians = |v: &f64| format!("{v:.2}");
    chart
        .configure_axes()
        .x_labels(4)
        .y_labels(4)
        .z_labels(4)
        .max_light_lines(1)
        .label_style(("sans-serif", 11))
        .x_formatter(&metres)
        .y_formatter(&radians)
        .z_formatter(&minus_metres)
        .draw()
        .map_err(font_error)?;
    let name = |text: &str, at: (f64, f64, f64)| {
        Text::new(
            text.to_string(),
            at,
            ("sans-serif", 13).into_font().color(&BLACK),
        )
    };
    let below = th.0 - 0.12 * (th.1 - th.0);
    chart
        .draw_series([
            name("x (m)", ((x.0 + x.1) / 2.0, below, -y.0)),
            name("y (m)", (x.1, below, -(y.0 + y.1) / 2.0)),
            name("theta (rad)", (x.0, th.1, -y.0)),
        ])
        .map_err(font_error)?;
    let coord = chart.as_coord_spec().clone();
    let depth = |at: &(f64, f64, f64)| coord.projected_depth(&at.0, &at.1, &at.2);
    let mut order: Vec<&Ball> = balls.iter().collect();
    // Painter's order: plotters' projected depth grows away from the viewer.
    order.sort_by_key(|b| std::cmp::Reverse(depth(&b.at)));
    chart
        .draw_series(order.iter().flat_map(|b| {
            let r = b.radius.round() as i32;
            [
                Circle::new(b.at, r, b.fill.filled()),
                Circle::new(b.at, r, RGBColor(40, 40, 40).stroke_width(1)),
            ]
        }))
        .map_err(render)?;
    if let Some(m) = opts.mark {
        let at = view_point(&m);
        chart
            .draw_series([
                Cross::new(at, 9, WHITE.stroke_width(5)),
                Cross::new(at, 8, BLACK.stroke_width(2)),
            ])
            .map_err(render)?;
    }
    if let Some(c) = colour {
        colour_bar(area, c.max())?;
    }
    Ok(())
}

/// The colour scale of coloured balls, in the area's top right corner: 0 to `max`.
fn colour_bar<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, max: f64) -> Result<()> {
    let render = |e: DrawingAreaErrorKind<DB::ErrorType>| Error::render(e.to_string());
    let (w, _) = area.dim_in_pixel();
    let (len, high) = (100i32, 10i32);
    let (x0, y0) = (w as i32 - len - 12, 30);
    for i in 0..len {
        let fill = ViridisRGB.get_color(i as f32 / (len - 1) as f32);
        area.draw(&Rectangle::new(
            [(x0 + i, y0), (x0 + i + 1, y0 + high)],
            fill.filled(),
        ))
        .map_err(render)?;
    }
    let font = ("sans-serif", 11).into_font().color(&BLACK);
    area.draw(&Text::new(
        "0".to_string(),
        (x0, y0 + high + 2),
        font.clone(),
    ))
    .map_err(super::font_error)?;
    area.draw(&Text::new(
        if (0.01..1000.0).contains(&max) {
            format!("{max:.3}")
        } else {
            format!("{max:.2e}")
        },
        (x0 + len - 40, y0 + high + 2),
        font,
    ))
    .map_err(super::font_error)?;
    Ok(())
}

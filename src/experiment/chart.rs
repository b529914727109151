//! The bar chart of the paper's Figure 4: success rate per controller at each uncertainty level.

use super::{Level, Summary};
use crate::render::write_png;
use crate::{Error, Result};
use plotters::prelude::*;
use std::path::Path;

const COLOURS: [RGBColor; 5] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
];

/// Draws success rates (bars) with their 95 % intervals (whiskers), grouped by level, one colour
/// per controller, and writes the PNG atomically.
///
/// # Errors
/// [`ErrorKind::Render`](crate::ErrorKind::Render) when drawing fails or there is nothing to
/// draw; [`ErrorKind::Io`](crate::ErrorKind::Io) when the file cannot be written.
pub fn bar_chart_png(
    path: &Path,
    title: &str,
    levels: &[Level],
    summaries: &[Summary],
) -> Result<()> {
    if summaries.is_empty() || levels.is_empty() {
        return Err(Error::render("no results to draw"));
    }
    let (w, h) = (1000u32, 560u32);
    let mut rgb = vec![0u8; w as usize * h as usize * 3];
    let mut controllers = Vec::new();
    for s in summaries {
        if !controllers.contains(&s.controller) {
            controllers.push(s.controller);
        }
    }
    let draw = |rgb: &mut [u8]| -> std::result::Result<(), Box<dyn std::error::Error>> {
        let root = BitMapBackend::with_buffer(rgb, (w, h)).into_drawing_area();
        root.fill(&WHITE)?;
        let groups = levels.len() as f64;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 22))
            .margin(15)
            .x_label_area_size(40)
            .y_label_area_size(55)
            // Room above 100 % for the legend, which would otherwise hide the tallest bars.
            .build_cartesian_2d(0.0..groups, 0.0..150.0)?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(levels.len() * 2 + 1)
            .x_label_formatter(&|x| {
                let i = (x - 0.5).round();
                if (x - 0.5 - i).abs() < 1e-6 && i >= 0.0 && (i as usize) < levels.len() {
                    levels[i as usize].label()
                } else {
                    String::new()
                }
            })
            .y_label_formatter(&|v| {
                if *v <= 100.0 {
                    format!("{v:.0}")
                } else {
                    String::new()
                }
            })
            .y_desc("success rate (%)")
            .x_desc("uncertainty (standard deviation in x, y / theta)")
            .draw()?;
        let width = 0.8 / controllers.len() as f64;
        for (k, c) in controllers.iter().enumerate() {
            let colour = COLOURS[k % COLOURS.len()];
            let bars: Vec<&Summary> = summaries.iter().filter(|s| s.controller == *c).collect();
            chart
                .draw_series(bars.iter().map(|s| {
                    let x0 = s.level as f64 + 0.1 + k as f64 * width;
                    Rectangle::new(
                        [(x0, 0.0), (x0 + width * 0.9, s.rate * 100.0)],
                        colour.filled(),
                    )
                }))?
                .label(c.name())
                .legend(move |(x, y)| {
                    Rectangle::new([(x, y - 5), (x + 12, y + 5)], colour.filled())
                });
            chart.draw_series(bars.iter().map(|s| {
                let xm = s.level as f64 + 0.1 + (k as f64 + 0.45) * width;
                PathElement::new(
                    vec![(xm, s.ci.0 * 100.0), (xm, s.ci.1 * 100.0)],
                    BLACK.stroke_width(2),
                )
            }))?;
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperMiddle)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()?;
        root.present()?;
        Ok(())
    };
    draw(&mut rgb).map_err(|e| Error::render(format!("bar chart: {e}")))?;
    write_png(path, &rgb, w, h)
}

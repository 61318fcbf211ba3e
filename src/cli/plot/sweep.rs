//! The figure of `sweep`: a metric's mean (with +-1 std over episodes) against the values of
//! an env option, and optionally the diagonal `y = x` (a commanded speed against the speed
//! reached).

use std::path::Path;

use plotters::prelude::*;

use super::{PlotResult, figure, short_number};

/// One value of the option: `(value, mean, std)` of the metric there.
pub type SweepPoint = (f64, f64, f64);

/// Draws `points` as a line with error bars, `x_name` against `y_name`, with the diagonal
/// when `diagonal`; writes `path` (SVG) and a PNG beside it.
///
/// # Errors
/// If there is nothing to draw or a file cannot be written.
pub fn plot_sweep(
    points: &[SweepPoint],
    (x_name, y_name): (&str, &str),
    diagonal: bool,
    title: &str,
    path: &Path,
) -> PlotResult {
    if points.is_empty() {
        return Err("no values to plot".into());
    }
    let mut sorted = points.to_vec();
    sorted.sort_by(|a, b| a.0.total_cmp(&b.0));
    let points = &sorted[..];
    let xs = points.iter().map(|p| p.0);
    let (x_lo, x_hi) = xs.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
        (a.min(x), b.max(x))
    });
    let ys = points.iter().flat_map(|p| [p.1 - p.2, p.1 + p.2]);
    let (mut y_lo, mut y_hi) = ys
        .filter(|y| y.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), y| {
            (a.min(y), b.max(y))
        });
    if diagonal {
        (y_lo, y_hi) = (y_lo.min(x_lo), y_hi.max(x_hi));
    }
    if !y_lo.is_finite() {
        (y_lo, y_hi) = (0.0, 1.0);
    }
    let x_pad = 0.05 * (x_hi - x_lo).max(1e-3);
    let y_pad = 0.05 * (y_hi - y_lo).max(1e-3);
    figure(path, (800, 600), |root| {
        let (top, area) = root.split_vertically(36);
        top.titled(title, ("sans-serif", 20))?;
        let mut chart = ChartBuilder::on(&area)
            .margin(14)
            .x_label_area_size(42)
            .y_label_area_size(72)
            .build_cartesian_2d(
                (x_lo - x_pad)..(x_hi + x_pad),
                (y_lo - y_pad)..(y_hi + y_pad),
            )?;
        chart
            .configure_mesh()
            .x_desc(x_name)
            .y_desc(y_name)
            .x_label_formatter(&|x| short_number(*x))
            .y_label_formatter(&|y| short_number(*y))
            .label_style(("sans-serif", 15))
            .axis_desc_style(("sans-serif", 16))
            .draw()?;
        if diagonal {
            chart
                .draw_series(LineSeries::new(
                    [(x_lo, x_lo), (x_hi, x_hi)],
                    BLACK.mix(0.4).stroke_width(1),
                ))?
                .label("y = x")
                .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], BLACK.mix(0.4)));
        }
        let color = Palette99::pick(0).to_rgba();
        chart
            .draw_series(LineSeries::new(
                points.iter().map(|p| (p.0, p.1)),
                color.stroke_width(3),
            ))?
            .label(format!("{y_name}: mean, +-1 std over episodes"))
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], color.stroke_width(3)));
        chart.draw_series(points.iter().map(|&(x, mean, std)| {
            ErrorBar::new_vertical(x, mean - std, mean, mean + std, color.filled(), 8)
        }))?;
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .background_style(WHITE.mix(0.9))
            .border_style(BLACK.mix(0.3))
            .label_font(("sans-serif", 15))
            .draw()?;
        Ok(())
    })
}

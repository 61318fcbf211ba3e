//! Learning-curve figures of `train`, `compare` and `plot`, as SVG with a PNG copy beside
//! each: the evaluation curves, and the study's figures (average return, standard deviation
//! of return, average policy std, against iteration and env steps). Each algorithm (or run,
//! where runs of one algorithm and seed come from several directories) is drawn
//! as its mean over seeds with the spread (min to max) as a band, seeds interpolated onto one
//! grid where their batches ended at different step counts (`rl_runner::bands`); the legend sits
//! beside the panels, never over the data.

pub mod command;
mod png;
pub mod sweep;

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

pub use png::write_png;
use rl_runner::CurvePoint;
use rl_runner::bands::{BandPoint, band};

type Figure<'a> = DrawingArea<SVGBackend<'a>, Shift>;
type PlotResult<T = ()> = Result<T, Box<dyn std::error::Error>>;

/// Points on a band's grid.
const GRID: usize = 200;
/// Width of the legend column, px.
const LEGEND_WIDTH: u32 = 260;

/// Draws evaluation return against env steps: one thin line per (algorithm, seed), each
/// algorithm's mean over seeds as a thick line over its min-max band. Writes `path` (SVG)
/// and the same figure as PNG beside it.
///
/// # Errors
/// If nothing was evaluated or a file cannot be written.
pub fn plot_eval_curves(points: &[CurvePoint], title: &str, path: &Path) -> PlotResult {
    let evaluated: Vec<&CurvePoint> = points.iter().filter(|p| p.eval.is_some()).collect();
    if evaluated.is_empty() {
        return Err("no evaluated iterations to plot".into());
    }
    let groups = by_label(&evaluated, |p| {
        (p.stats.total_env_steps as f64, p.eval_return())
    });
    figure(path, (1100, 600), |root| {
        let (plot, legend) = root.split_horizontally(1100 - LEGEND_WIDTH);
        let (plot_title, plot) = plot.split_vertically(36);
        plot_title.titled(title, ("sans-serif", 20))?;
        let entries = panel(&plot, &groups, "env steps", "mean-action return", true)?;
        draw_legend(&legend, &entries)
    })
}

/// The study's figures: average return, standard deviation of return and average policy
/// std of the exploring policy's batches, against iteration (left) and env steps (right).
/// Writes `path` (SVG) and the same figure as PNG beside it.
///
/// # Errors
/// If there is nothing to plot or a file cannot be written.
pub fn plot_study_figures(points: &[CurvePoint], title: &str, path: &Path) -> PlotResult {
    if points.is_empty() {
        return Err("no iterations to plot".into());
    }
    let all: Vec<&CurvePoint> = points.iter().collect();
    type Stat = fn(&CurvePoint) -> f64;
    let stats: [(&str, Stat); 3] = [
        ("average return", |p| p.stats.average_return),
        ("std of return", |p| p.stats.std_return),
        ("average policy std", |p| p.stats.average_policy_std),
    ];
    figure(path, (1400, 1150), |root| {
        let (panels, legend) = root.split_horizontally(1400 - LEGEND_WIDTH);
        let (top, panels) = panels.split_vertically(40);
        top.titled(title, ("sans-serif", 22))?;
        let mut entries = Vec::new();
        for (row, (name, stat)) in panels.split_evenly((3, 2)).chunks(2).zip(stats) {
            let by_iteration = by_label(&all, |p| (p.stats.iteration as f64, stat(p)));
            let by_steps = by_label(&all, |p| (p.stats.total_env_steps as f64, stat(p)));
            entries = panel(&row[0], &by_iteration, "iteration", name, false)?;
            panel(&row[1], &by_steps, "env steps", name, false)?;
        }
        draw_legend(&legend, &entries)
    })
}

/// One algorithm's (or labelled run's) curves, one per seed.
struct Group {
    label: String,
    seeds: Vec<Vec<(f64, f64)>>,
}

/// A seed's curve while it is being gathered.
type SeedCurve = (u64, Vec<(f64, f64)>);

/// `points` split by label (algorithm, and run where several; in order of appearance) and seed, as `(x, y)` by `xy`.
fn by_label(points: &[&CurvePoint], xy: impl Fn(&CurvePoint) -> (f64, f64)) -> Vec<Group> {
    let mut groups: Vec<(String, Vec<SeedCurve>)> = Vec::new();
    for p in points {
        let label = label(p);
        let i = match groups.iter().position(|(a, _)| *a == label) {
            Some(i) => i,
            None => {
                groups.push((label, Vec::new()));
                groups.len() - 1
            }
        };
        let seeds = &mut groups[i].1;
        let j = match seeds.iter().position(|(s, _)| *s == p.seed) {
            Some(j) => j,
            None => {
                seeds.push((p.seed, Vec::new()));
                seeds.len() - 1
            }
        };
        seeds[j].1.push(xy(p));
    }
    groups
        .into_iter()
        .map(|(label, seeds)| Group {
            label,
            seeds: seeds
                .into_iter()
                .map(|(_, mut c)| {
                    c.sort_by(|a, b| a.0.total_cmp(&b.0));
                    c
                })
                .collect(),
        })
        .collect()
}

/// A point's legend label: its algorithm, and its run where that tells runs apart.
fn label(p: &CurvePoint) -> String {
    if p.run.is_empty() {
        p.algorithm.to_string()
    } else {
        format!("{} ({})", p.algorithm, p.run)
    }
}

/// One panel: per algorithm its band and mean (and, with `seed_lines`, each seed's own
/// curve). Returns the legend entries.
fn panel(
    area: &Figure<'_>,
    groups: &[Group],
    x_name: &str,
    y_name: &str,
    seed_lines: bool,
) -> PlotResult<Vec<(String, RGBAColor)>> {
    let bands: Vec<Vec<BandPoint>> = groups.iter().map(|g| band(&g.seeds, GRID)).collect();
    let xs = groups
        .iter()
        .flat_map(|g| g.seeds.iter().flatten().map(|p| p.0));
    let x_max = xs.fold(1.0, f64::max);
    let ys = groups
        .iter()
        .flat_map(|g| g.seeds.iter().flatten().map(|p| p.1))
        .filter(|y| y.is_finite());
    let (lo, hi) = ys.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), y| {
        (lo.min(y), hi.max(y))
    });
    let (lo, hi) = if lo.is_finite() { (lo, hi) } else { (0.0, 1.0) };
    let pad = 0.05 * (hi - lo).max(1e-3);
    let mut chart = ChartBuilder::on(area)
        .margin(14)
        .x_label_area_size(42)
        .y_label_area_size(72)
        .build_cartesian_2d(0.0..x_max, (lo - pad)..(hi + pad))?;
    chart
        .configure_mesh()
        .x_desc(x_name)
        .y_desc(y_name)
        .x_labels(6)
        .y_labels(6)
        .x_label_formatter(&|x| short_number(*x))
        .y_label_formatter(&|y| short_number(*y))
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 16))
        .draw()?;
    let mut entries = Vec::new();
    for (i, (group, band)) in groups.iter().zip(&bands).enumerate() {
        let color = Palette99::pick(i).to_rgba();
        if seed_lines {
            for seed in &group.seeds {
                chart.draw_series(LineSeries::new(
                    seed.iter().copied(),
                    color.mix(0.35).stroke_width(1),
                ))?;
            }
        }
        let outline: Vec<(f64, f64)> = band
            .iter()
            .map(|p| (p.x, p.max))
            .chain(band.iter().rev().map(|p| (p.x, p.min)))
            .collect();
        chart.draw_series(std::iter::once(Polygon::new(
            outline,
            color.mix(0.18).filled(),
        )))?;
        chart.draw_series(LineSeries::new(
            band.iter().map(|p| (p.x, p.mean)),
            color.stroke_width(3),
        ))?;
        let n = group.seeds.len();
        entries.push((
            format!(
                "{}: mean of {n} seed{}",
                group.label,
                if n == 1 { "" } else { "s" }
            ),
            color,
        ));
    }
    Ok(entries)
}

/// The legend, in its own column beside the panels: a line of each algorithm's colour and
/// its name, then what the band shows.
fn draw_legend(area: &Figure<'_>, entries: &[(String, RGBAColor)]) -> PlotResult {
    let style = ("sans-serif", 16).into_font();
    let top = 70;
    for (i, (label, color)) in entries.iter().enumerate() {
        let y = top + 28 * i as i32;
        area.draw(&PathElement::new(
            vec![(10, y), (40, y)],
            color.stroke_width(3),
        ))?;
        area.draw(&Text::new(label.clone(), (48, y - 9), style.clone()))?;
    }
    let y = top + 28 * entries.len() as i32 + 10;
    area.draw(&Text::new(
        "bands: min to max over seeds",
        (10, y),
        ("sans-serif", 14).into_font(),
    ))?;
    Ok(())
}

/// Tick labels people read at a glance: 1.5M, 300k, 0.25.
pub fn short_number(x: f64) -> String {
    let trim = |s: String| {
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    };
    match x.abs() {
        a if a >= 1e6 => format!("{}M", trim(format!("{:.2}", x / 1e6))),
        a if a >= 1e4 => format!("{}k", trim(format!("{:.1}", x / 1e3))),
        a if a >= 100.0 || a == 0.0 => format!("{x:.0}"),
        a if a >= 1.0 => trim(format!("{x:.1}")),
        _ => trim(format!("{x:.3}")),
    }
}

/// Draws a figure of `size` px with `draw`, writes it as SVG at `path` and as PNG beside it
/// (same name, `.png`), each atomically.
fn figure(
    path: &Path,
    size: (u32, u32),
    draw: impl FnOnce(&Figure<'_>) -> PlotResult,
) -> PlotResult {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        root.fill(&WHITE)?;
        draw(&root)?;
        root.present()?;
    }
    rl_core::checkpoint::write_atomically(path, svg.as_bytes())
        .map_err(|e| format!("{}: {e}", path.display()))?;
    write_png(&svg, &path.with_extension("png"))
}

#[cfg(test)]
mod tests {
    #[test]
    fn tick_labels_are_short() {
        use super::short_number;
        assert_eq!(short_number(1_500_000.0), "1.5M");
        assert_eq!(short_number(300_000.0), "300k");
        assert_eq!(short_number(-250.0), "-250");
        assert_eq!(short_number(0.25), "0.25");
    }
}

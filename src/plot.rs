//! Learning-curve plots (SVG) for `compare`.

use plotters::prelude::*;

use crate::experiment::{Algorithm, CurvePoint};

/// Draws evaluation return against env steps: one thin line per (algorithm, seed) and a thick
/// line for each algorithm's mean over seeds, into an SVG file at `path`.
///
/// # Errors
/// If the file cannot be written.
pub fn plot_eval_curves(
    points: &[CurvePoint],
    title: &str,
    path: &std::path::Path,
) -> Result<(), Box<dyn std::error::Error>> {
    let evaluated: Vec<&CurvePoint> = points
        .iter()
        .filter(|p| p.eval_return.is_finite())
        .collect();
    if evaluated.is_empty() {
        return Err("no evaluated iterations to plot".into());
    }
    let max_steps = evaluated
        .iter()
        .map(|p| p.stats.total_env_steps)
        .max()
        .unwrap_or(1) as f64;
    let (lo, hi) = evaluated
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
            (lo.min(p.eval_return), hi.max(p.eval_return))
        });
    let pad = 0.05 * (hi - lo).max(1.0);
    let root = SVGBackend::new(path, (900, 560)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 22))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d(0.0..max_steps, (lo - pad)..(hi + pad))?;
    chart
        .configure_mesh()
        .x_desc("env steps")
        .y_desc("mean-action return")
        .draw()?;

    let mut algorithms: Vec<Algorithm> = Vec::new();
    for p in &evaluated {
        if !algorithms.contains(&p.algorithm) {
            algorithms.push(p.algorithm);
        }
    }
    for (i, algorithm) in algorithms.iter().enumerate() {
        let color = Palette99::pick(i).to_rgba();
        let mine: Vec<&&CurvePoint> = evaluated
            .iter()
            .filter(|p| p.algorithm == *algorithm)
            .collect();
        let mut seeds: Vec<u64> = mine.iter().map(|p| p.seed).collect();
        seeds.dedup();
        for seed in &seeds {
            let line = mine
                .iter()
                .filter(|p| p.seed == *seed)
                .map(|p| (p.stats.total_env_steps as f64, p.eval_return));
            chart.draw_series(LineSeries::new(line, color.mix(0.3).stroke_width(1)))?;
        }
        let mut steps: Vec<usize> = mine.iter().map(|p| p.stats.total_env_steps).collect();
        steps.sort_unstable();
        steps.dedup();
        let mean = steps.into_iter().filter_map(|s| {
            let at: Vec<f64> = mine
                .iter()
                .filter(|p| p.stats.total_env_steps == s)
                .map(|p| p.eval_return)
                .collect();
            (at.len() == seeds.len()).then(|| (s as f64, at.iter().sum::<f64>() / at.len() as f64))
        });
        chart
            .draw_series(LineSeries::new(mean, color.stroke_width(3)))?
            .label(format!("{algorithm:?} (mean of {} seeds)", seeds.len()))
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(3))
            });
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .position(SeriesLabelPosition::LowerRight)
        .draw()?;
    root.present()?;
    Ok(())
}

/// One x of a band plot: (x, mean, min, max).
type BandPoint = (f64, f64, f64, f64);

/// The study's figures for a comparison: average return, standard deviation of return and
/// average policy std of the exploring policy's batches against iteration, one panel each,
/// for every algorithm its mean over seeds as a line and the spread over seeds (min to max)
/// as a band, into an SVG file at `path`.
///
/// # Errors
/// If there is nothing to plot or the file cannot be written.
pub fn plot_study_figures(
    points: &[CurvePoint],
    title: &str,
    path: &std::path::Path,
) -> Result<(), Box<dyn std::error::Error>> {
    if points.is_empty() {
        return Err("no iterations to plot".into());
    }
    type Stat = fn(&CurvePoint) -> f64;
    let panels: [(&str, Stat); 3] = [
        ("average return", |p| p.stats.average_return),
        ("std of return", |p| p.stats.std_return),
        ("average policy std", |p| p.stats.average_policy_std),
    ];
    let mut algorithms: Vec<Algorithm> = Vec::new();
    for p in points {
        if !algorithms.contains(&p.algorithm) {
            algorithms.push(p.algorithm);
        }
    }
    let root = SVGBackend::new(path, (900, 1200)).into_drawing_area();
    root.fill(&WHITE)?;
    let (top, body) = root.split_vertically(40);
    top.titled(title, ("sans-serif", 22))?;
    for (area, (name, stat)) in body.split_evenly((3, 1)).iter().zip(panels) {
        // Per algorithm: (iteration, mean, min, max) over the seeds that reached it.
        let series: Vec<(Algorithm, Vec<BandPoint>)> = algorithms
            .iter()
            .map(|&a| {
                let mine: Vec<&CurvePoint> = points.iter().filter(|p| p.algorithm == a).collect();
                let last = mine.iter().map(|p| p.stats.iteration).max().unwrap_or(0);
                let line = (0..=last)
                    .filter_map(|it| {
                        let at: Vec<f64> = mine
                            .iter()
                            .filter(|p| p.stats.iteration == it)
                            .map(|p| stat(p))
                            .filter(|v| v.is_finite())
                            .collect();
                        (!at.is_empty()).then(|| {
                            let mean = at.iter().sum::<f64>() / at.len() as f64;
                            let lo = at.iter().copied().fold(f64::INFINITY, f64::min);
                            let hi = at.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                            (it as f64, mean, lo, hi)
                        })
                    })
                    .collect();
                (a, line)
            })
            .collect();
        let x_max = series
            .iter()
            .flat_map(|(_, l)| l.iter().map(|p| p.0))
            .fold(1.0, f64::max);
        let (lo, hi) = series
            .iter()
            .flat_map(|(_, l)| l.iter().flat_map(|p| [p.2, p.3]))
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                (lo.min(v), hi.max(v))
            });
        let pad = 0.05 * (hi - lo).max(1e-3);
        let mut chart = ChartBuilder::on(area)
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d(0.0..x_max, (lo - pad)..(hi + pad))?;
        chart
            .configure_mesh()
            .x_desc("iteration")
            .y_desc(name)
            .label_style(("sans-serif", 14))
            .draw()?;
        for (i, (algorithm, line)) in series.iter().enumerate() {
            let color = Palette99::pick(i).to_rgba();
            let band: Vec<(f64, f64)> = line
                .iter()
                .map(|p| (p.0, p.3))
                .chain(line.iter().rev().map(|p| (p.0, p.2)))
                .collect();
            chart.draw_series(std::iter::once(Polygon::new(band, color.mix(0.2).filled())))?;
            chart
                .draw_series(LineSeries::new(
                    line.iter().map(|p| (p.0, p.1)),
                    color.stroke_width(2),
                ))?
                .label(format!("{algorithm:?}: mean over seeds, band min-max"))
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
                });
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperLeft)
            .draw()?;
    }
    root.present()?;
    Ok(())
}

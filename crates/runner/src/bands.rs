//! Mean and spread over seeds of curves sampled at different x (each seed's batches end at
//! its own env-step counts): each seed's curve is interpolated linearly onto one grid.

/// One x of a band: the mean over seeds and the spread (min to max).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BandPoint {
    /// x (e.g. env steps).
    pub x: f64,
    /// Mean over the seeds.
    pub mean: f64,
    /// Smallest seed's value.
    pub min: f64,
    /// Largest seed's value.
    pub max: f64,
}

/// The band of `curves` (each a seed's `(x, y)` points, x increasing) on `points` x values
/// evenly spaced over the range every curve covers, so that each point averages all seeds.
/// Curves with no finite point are left out; with no curve left, the band is empty.
///
/// ```
/// use rl_runner::bands::band;
/// // Two seeds whose batches ended at different step counts.
/// let a = vec![(0.0, 0.0), (10.0, 10.0)];
/// let b = vec![(0.0, 2.0), (4.0, 2.0), (12.0, 2.0)];
/// let band = band(&[a, b], 3);
/// assert_eq!(band.len(), 3);
/// assert_eq!((band[2].x, band[2].mean, band[2].min, band[2].max), (10.0, 6.0, 2.0, 10.0));
/// ```
pub fn band(curves: &[Vec<(f64, f64)>], points: usize) -> Vec<BandPoint> {
    let curves: Vec<Vec<(f64, f64)>> = curves
        .iter()
        .map(|c| {
            c.iter()
                .copied()
                .filter(|(x, y)| x.is_finite() && y.is_finite())
                .collect::<Vec<_>>()
        })
        .filter(|c| !c.is_empty())
        .collect();
    if curves.is_empty() || points == 0 {
        return Vec::new();
    }
    let start = curves
        .iter()
        .map(|c| c[0].0)
        .fold(f64::NEG_INFINITY, f64::max);
    let end = curves
        .iter()
        .map(|c| c[c.len() - 1].0)
        .fold(f64::INFINITY, f64::min);
    if end < start {
        return Vec::new();
    }
    let n = if end > start { points.max(2) } else { 1 };
    (0..n)
        .map(|i| {
            let x = if n == 1 {
                start
            } else {
                start + (end - start) * i as f64 / (n - 1) as f64
            };
            let ys: Vec<f64> = curves.iter().map(|c| interpolate(c, x)).collect();
            BandPoint {
                x,
                mean: ys.iter().sum::<f64>() / ys.len() as f64,
                min: ys.iter().copied().fold(f64::INFINITY, f64::min),
                max: ys.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            }
        })
        .collect()
}

/// `curve` (x increasing) at `x`, linearly between its neighbours, clamped at its ends.
fn interpolate(curve: &[(f64, f64)], x: f64) -> f64 {
    let after = curve.partition_point(|p| p.0 < x);
    match (after.checked_sub(1).map(|i| curve[i]), curve.get(after)) {
        (Some((x0, y0)), Some(&(x1, y1))) if x1 > x0 => y0 + (y1 - y0) * (x - x0) / (x1 - x0),
        (_, Some(&(_, y))) | (Some((_, y)), None) => y,
        (None, None) => f64::NAN,
    }
}

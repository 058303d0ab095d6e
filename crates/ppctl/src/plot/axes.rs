//! Automatic axis ranges that fit the finite data, and tick labels that share their decimals.

use super::Series;
use plotters::coord::ranged1d::Ranged;
use plotters::coord::types::RangedCoordf64;

/// Tick labels for an axis over `range` with at most `ticks` labels: every label with the
/// decimals the finest tick needs (`0.05, 0.10`; `10, 20`), and `0` rather than `-0.0`.
pub(super) fn tick_format(range: (f64, f64), ticks: usize) -> impl Fn(&f64) -> String {
    // The same key points the mesh will label.
    let coord: RangedCoordf64 = (range.0..range.1).into();
    let decimals = coord
        .key_points(ticks)
        .into_iter()
        .map(decimals_needed)
        .max()
        .unwrap_or(0);
    move |&v| {
        let s = format!("{v:.decimals$}");
        match s.strip_prefix('-') {
            Some(abs) if abs.chars().all(|c| c == '0' || c == '.') => abs.to_owned(),
            _ => s,
        }
    }
}

/// Fewest decimals (at most 6) that print `v` exactly, up to rounding noise.
fn decimals_needed(v: f64) -> usize {
    (0..=6)
        .find(|&d| {
            let scaled = v * 10f64.powi(d as i32);
            (scaled - scaled.round()).abs() < 1e-6 * scaled.abs().max(1.0)
        })
        .unwrap_or(6)
}

/// Smallest and largest finite value, if any.
pub(super) fn finite_extent(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    values
        .filter(|v| v.is_finite())
        .fold(None, |acc, v| match acc {
            None => Some((v, v)),
            Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
        })
}

/// The ordinate extent of the finite samples whose abscissa lies in `xr`, widened if flat.
pub(super) fn fit_y(series: &[Series], xr: (f64, f64)) -> (f64, f64) {
    let ys = series
        .iter()
        .flat_map(|s| s.points())
        .filter(|&(x, _)| xr.0 <= x && x <= xr.1)
        .map(|p| p.1);
    nondegenerate(finite_extent(ys).unwrap_or((0.0, 1.0)))
}

/// Widens an empty or inverted range so that a chart can be built on it.
pub(super) fn nondegenerate((lo, hi): (f64, f64)) -> (f64, f64) {
    if !(lo.is_finite() && hi.is_finite()) {
        return (0.0, 1.0);
    }
    let scale = lo.abs().max(hi.abs());
    if hi - lo > 1e-12 * scale && hi > lo {
        (lo, hi)
    } else {
        let d = if scale > 0.0 { 0.1 * scale } else { 1.0 };
        let mid = 0.5 * (lo + hi);
        (mid - d, mid + d)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tick_labels_share_their_decimals() {
        let f = tick_format((-0.1, 0.1), 5);
        assert_eq!(f(&0.05), "0.05");
        assert_eq!(f(&0.1), "0.10");
        assert_eq!(f(&-1e-17), "0.00");
        let f = tick_format((0.0, 30.0), 8);
        assert_eq!(f(&10.0), "10");
        assert_eq!(f(&-0.0), "0");
        let f = tick_format((-0.37, 6.8), 8);
        assert_eq!(f(&2.0), "2");
    }
}

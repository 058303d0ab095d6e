//! Helpers the crate's own tests share (unit tests and `tests/`); not part of the API.

/// The largest $|a_i - b_i|$.
///
/// # Panics
/// If the lengths differ.
pub fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

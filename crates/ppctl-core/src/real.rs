//! The floating-point type the controller computes in: `f64` on a desktop, `f32` on a
//! microcontroller without a double-precision unit.

use core::fmt::Debug;
use num_traits::{Float, FloatConst};

/// A real scalar: [`Float`] plus the two conversions the controller needs.
///
/// Implemented for `f32` and `f64`. Every type of this crate is generic over it, so the
/// same control law runs in either precision.
pub trait Real: Float + FloatConst + Debug + Default + Send + Sync + 'static {
    /// Converts a literal or a parameter given in `f64` (rounding to nearest for `f32`).
    fn lit(x: f64) -> Self;
    /// Widens to `f64`, for error reports and recording.
    fn as_f64(self) -> f64;
    /// Truncates towards zero to an index, saturating: negative and NaN give 0. For values
    /// already clamped to an index range, where [`num_traits::ToPrimitive::to_usize`]'s range
    /// checks are wasted work.
    fn to_index(self) -> usize;
}

impl Real for f64 {
    #[inline(always)]
    fn lit(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn as_f64(self) -> f64 {
        self
    }
    #[inline(always)]
    fn to_index(self) -> usize {
        self as usize
    }
}

impl Real for f32 {
    #[inline(always)]
    fn lit(x: f64) -> Self {
        x as f32
    }
    #[inline(always)]
    fn as_f64(self) -> f64 {
        f64::from(self)
    }
    #[inline(always)]
    fn to_index(self) -> usize {
        self as usize
    }
}

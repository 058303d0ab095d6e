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
    /// Truncates towards zero to an index, saturating at 0 and $2^{32} - 1$ (NaN gives 0).
    /// For values already clamped to a small index range, where
    /// [`num_traits::ToPrimitive::to_usize`]'s range checks are wasted work; the conversion
    /// goes through `u32`, which costs fewer instructions than one to a 64-bit `usize`.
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
        self as u32 as usize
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
        self as u32 as usize
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn to_index_truncates_and_saturates() {
        for (x, i) in [
            (3.7, 3),
            (0.0, 0),
            (-0.0, 0),
            (-2.5, 0),
            (f64::NAN, 0),
            (10.0, 10),
        ] {
            assert_eq!(x.to_index(), i, "{x}");
            assert_eq!((x as f32).to_index(), i, "{x} as f32");
        }
        assert_eq!(1e20_f64.to_index(), u32::MAX as usize);
        assert_eq!(f32::INFINITY.to_index(), u32::MAX as usize);
    }
}

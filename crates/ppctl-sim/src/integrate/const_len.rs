//! The state length as a compile-time constant for small states.
//!
//! A stepper's loops run over the state: $y_i + h\sum_j a_{ij} k_{j,i}$ for $i < n$. With $n$
//! known only at run time, each such loop is a vectorised body, a remainder loop and their
//! bookkeeping, four to seven times per step. With $n$ a constant the loops unroll into
//! straight-line vector code. [`with_const_len!`] runs a kernel with its length as a constant
//! for $n \le$ [`MAX_CONST_LEN`] (one copy of the kernel for each length) and as the run-time
//! value beyond; the kernel must be `#[inline(always)]` for the copies to be specialised.
//!
//! The copies execute the same operations in the same order as the run-time one, so the
//! results are identical bit for bit (tested for every length by each stepper).

/// Largest state length given to a kernel as a constant: the paper's loop has 15 entries, the
/// third- and fourth-order examples 17 and 19.
#[cfg_attr(not(test), allow(dead_code))] // read by the tests, named by the docs
pub const MAX_CONST_LEN: usize = 24;

/// `with_const_len!(len, |n| body)`: `body` with `n: usize` bound to `len`, a literal in each
/// arm for `len` in `1..=`[`MAX_CONST_LEN`], the run-time value otherwise.
macro_rules! with_const_len {
    ($len:expr, |$n:ident| $body:expr) => {
        $crate::integrate::const_len::with_const_len!(
            @arms $len, $n, $body,
            1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24
        )
    };
    (@arms $len:expr, $n:ident, $body:expr, $($k:literal)*) => {
        match $len {
            $($k => {
                let $n: usize = $k;
                $body
            })*
            len => {
                let $n: usize = len;
                $body
            }
        }
    };
}
pub(crate) use with_const_len;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_length_is_bound_to_itself() {
        for len in 0..=MAX_CONST_LEN + 3 {
            let got = with_const_len!(std::hint::black_box(len), |n| n);
            assert_eq!(got, len);
        }
    }

    #[test]
    fn the_arms_end_at_max_const_len() {
        // The macro's literal list and MAX_CONST_LEN are written separately (macro_rules
        // cannot count to a constant); this keeps them the same.
        let source = include_str!("const_len.rs");
        let arms = source
            .lines()
            .find(|l| l.trim_start().starts_with("1 2 3"))
            .expect("the literal list");
        let last: usize = arms.split_whitespace().last().unwrap().parse().unwrap();
        assert_eq!(last, MAX_CONST_LEN);
        assert_eq!(arms.split_whitespace().count(), MAX_CONST_LEN);
    }
}

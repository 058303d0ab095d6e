//! The steppers' element-wise loops, written two entries at a time.
//!
//! A stage combination $o_i = y_i + h \sum_j a_j k_{j,i}$ does the same operations on every
//! entry, which suits vector instructions (two `f64` per SSE2 register). LLVM's loop vectoriser
//! leaves some of these loops scalar: Dormand–Prince's five-stage sums and its error estimate,
//! RK4's final combination, one `mulsd`/`addsd` per term and entry. [`fill_pairs`] spells out
//! two neighbouring entries per iteration; the SLP vectoriser then packs each pair of
//! identical operations into one. Every entry still gets exactly the operations of the plain
//! loop, in the same order, so the results are the same bit for bit.

/// `fill_pairs!(out, |i, old| entry)`: `out[i] = entry` for every `i`, with `old` bound to
/// the entry's value before, two entries per iteration (the last one alone if the length is
/// odd). A macro, not a function taking a closure: the compiler left a closure of a long
/// `entry` out of line, called once per entry.
macro_rules! fill_pairs {
    ($out:expr, |$i:ident, $old:pat_param| $entry:expr) => {{
        let out: &mut [f64] = $out;
        let n = out.len();
        let mut base = 0;
        while base + 1 < n {
            let first = {
                let ($i, $old) = (base, out[base]);
                $entry
            };
            let second = {
                let ($i, $old) = (base + 1, out[base + 1]);
                $entry
            };
            out[base] = first;
            out[base + 1] = second;
            base += 2;
        }
        if base < n {
            let ($i, $old) = (base, out[base]);
            out[base] = $entry;
        }
    }};
}
pub(super) use fill_pairs;

/// `out = y + a k`.
#[inline(always)]
pub(super) fn axpy(out: &mut [f64], y: &[f64], a: f64, k: &[f64]) {
    let n = out.len();
    let (y, k) = (&y[..n], &k[..n]);
    fill_pairs!(out, |i, _| y[i] + a * k[i]);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_entry_is_filled_once_for_even_and_odd_lengths() {
        for n in 0..8 {
            let mut out: Vec<f64> = (0..n).map(|i| i as f64).collect();
            fill_pairs!(&mut out, |i, old| old + i as f64 * 10.0);
            let expected: Vec<f64> = (0..n).map(|i| i as f64 * 11.0).collect();
            assert_eq!(out, expected, "length {n}");
        }
    }

    #[test]
    fn axpy_is_y_plus_a_k() {
        let (y, k) = ([1.0, 2.0, 3.0], [0.5, -1.0, 4.0]);
        let mut out = [0.0; 3];
        axpy(&mut out, &y, 2.0, &k);
        assert_eq!(out, [2.0, 0.0, 11.0]);
    }
}

//! A table of named, typed columns of equal length: a study's runs, one row per run, and its
//! CSV text. `ppctl` writes it as `runs.csv` and `runs.parquet`; the Python package reads the
//! same text.
//!
//! A [`Table`] holds three kinds of [`Column`]: `f64` values that may be missing (a metric a
//! failed run never reached, the time the funnel was left when it was not), `u64` counters
//! (the run index, the seed, the steps) and strings (the status, the reason).
//!
//! **CSV**: a header row of the column names, then one line per row, ends of line `\n`.
//! Numbers are written in Rust's shortest round-trip form (`{}` of `f64`: parsing the text
//! gives the same bits back), a missing value as an empty field, and a field is quoted only if
//! it holds a comma, a double quote or an end of line, quotes inside doubled (RFC 4180). NaN and
//! infinities are values, not missing: `NaN`, `inf` and `-inf`.

use std::fmt::Write as _;

/// Why a column could not be added.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct TableError(String);

/// One column of a [`Table`].
#[derive(Debug, Clone)]
pub enum Column {
    /// Real values; `None` is missing (an empty CSV field, a Parquet null).
    F64(Vec<Option<f64>>),
    /// Counters and indices (run, seed, steps); never missing.
    U64(Vec<u64>),
    /// Text (status, reason); never missing, possibly empty.
    Str(Vec<String>),
}

impl Column {
    /// The number of values.
    pub fn len(&self) -> usize {
        match self {
            Column::F64(v) => v.len(),
            Column::U64(v) => v.len(),
            Column::Str(v) => v.len(),
        }
    }

    /// Whether the column has no values.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// Equal when every value is: `f64`s compare by their bits, so NaN equals NaN and `-0.0` does
/// not equal `0.0`. Two equal tables write the same bytes.
impl PartialEq for Column {
    fn eq(&self, other: &Column) -> bool {
        match (self, other) {
            (Column::F64(a), Column::F64(b)) => {
                a.len() == b.len()
                    && a.iter()
                        .zip(b)
                        .all(|(x, y)| x.map(f64::to_bits) == y.map(f64::to_bits))
            }
            (Column::U64(a), Column::U64(b)) => a == b,
            (Column::Str(a), Column::Str(b)) => a == b,
            _ => false,
        }
    }
}

/// Named columns of equal length, in the order they were pushed; names are unique.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Table {
    names: Vec<String>,
    columns: Vec<Column>,
}

impl Table {
    /// A table with no columns and no rows.
    pub fn new() -> Self {
        Self::default()
    }

    /// Appends a column; refuses an empty or repeated name and a length other than the
    /// table's.
    pub fn push_column(
        &mut self,
        name: impl Into<String>,
        column: Column,
    ) -> Result<(), TableError> {
        let name = name.into();
        if name.is_empty() {
            return Err(TableError("a column needs a name".into()));
        }
        if self.names.contains(&name) {
            return Err(TableError(format!(
                "column `{name}` is in the table already"
            )));
        }
        if let Some(first) = self.columns.first() {
            if column.len() != first.len() {
                return Err(TableError(format!(
                    "column `{name}` has {} rows, the table {}",
                    column.len(),
                    first.len()
                )));
            }
        }
        self.names.push(name);
        self.columns.push(column);
        Ok(())
    }

    /// The number of rows (0 for a table without columns).
    pub fn len(&self) -> usize {
        self.columns.first().map_or(0, Column::len)
    }

    /// Whether the table has no rows.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The column names, in order.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// The columns with their names, in order.
    pub fn columns(&self) -> impl Iterator<Item = (&str, &Column)> {
        self.names.iter().map(String::as_str).zip(&self.columns)
    }

    /// The column named `name`, if there is one.
    pub fn column(&self, name: &str) -> Option<&Column> {
        let i = self.names.iter().position(|n| n == name)?;
        Some(&self.columns[i])
    }
}

/// Appends `s` as a CSV field, quoted only if it must be (RFC 4180).
fn push_csv_field(out: &mut String, s: &str) {
    if s.contains([',', '"', '\n', '\r']) {
        out.push('"');
        out.push_str(&s.replace('"', "\"\""));
        out.push('"');
    } else {
        out.push_str(s);
    }
}

/// `x` as a file writes it: Rust's shortest round-trip form (parsing the text gives the same
/// bits back), in exponent form (`5.6e84`) from $10^{16}$ up, where the plain form would
/// spell out every digit of the integer part. Smaller numbers keep the plain form, so files
/// written before are written the same. A writer of many numbers keeps a [`NumberText`].
pub fn number(x: f64) -> impl std::fmt::Display {
    struct Number(f64);
    impl std::fmt::Display for Number {
        fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
            f.write_str(NumberText::new().format(self.0))
        }
    }
    Number(x)
}

/// Where [`number`]'s text is made, for a writer of many numbers (a table, a trajectory).
/// Zero and the numbers from $10^{-5}$ up to $10^{16}$, a trajectory's values but a few, are
/// written by zmij (the formatter serde_json uses: Rust's shortest digits by a quicker
/// algorithm, Schubfach's), less the `.0` it puts after a whole number. The rest are written
/// by Rust itself: zmij would give them an exponent (`1e-7`, `1e+16`), and a number halfway
/// between two shortest forms its even one (`may_tie`).
#[derive(Default)]
pub struct NumberText {
    zmij: zmij::Buffer,
    by_std: String,
}

impl NumberText {
    /// An empty one; it allocates only for a number that Rust itself writes.
    pub fn new() -> Self {
        Self::default()
    }

    /// [`number`]`(x)`, valid until the next call.
    #[inline]
    pub fn format(&mut self, x: f64) -> &str {
        if (x == 0.0 || (1e-5..1e16).contains(&x.abs())) && !may_tie(x) {
            let text = self.zmij.format_finite(x);
            text.strip_suffix(".0").unwrap_or(text)
        } else {
            self.by_std.clear();
            let _ = write_number_by_std(&mut self.by_std, x); // a String takes any text
            &self.by_std
        }
    }
}

/// [`number`]'s rule by Rust's own formatting: `{}`, and `{:e}` for a finite number from
/// $10^{16}$ up. `NaN`, `inf` and `-inf` are `{}`'s.
fn write_number_by_std(out: &mut impl std::fmt::Write, x: f64) -> std::fmt::Result {
    if x.is_finite() && x.abs() >= 1e16 {
        write!(out, "{x:e}")
    } else {
        write!(out, "{x}")
    }
}

/// Whether `x` (finite) may lie exactly halfway between two shortest decimal forms, where
/// zmij takes the one with the even last digit and Rust's `{}` the one further from zero
/// (`1639638401524398.25`: zmij `…398.2`, Rust `…398.3`). A tie needs the exact value of
/// $x$ to be $D \cdot 10^q$ with $D$ ending in 5 and at most 18 digits, one more than the
/// shortest form has at most. With $x = m\,2^e$, $m$ odd, that is: for $e < 0$,
/// $D = m\,5^{-e} < 10^{18}$; for $e > 0$, $D = m / 5^e$ ending in 5, so $5^{e+1}$ divides
/// $m$; for $e = 0$ never ($x$ is an integer below $2^{53}$ and is its own shortest form).
/// Most values of a trajectory fail the test at its first comparison, $e > -26$.
#[inline]
fn may_tie(x: f64) -> bool {
    let bits = x.to_bits();
    // With the implicit bit set whatever the exponent: a subnormal or zero gets a wrong m but
    // an e below -1000, which no tie has.
    let significand = (bits & ((1 << 52) - 1)) | (1 << 52);
    let zeros = significand.trailing_zeros();
    let (m, e) = (
        significand >> zeros,
        ((bits >> 52) & 0x7ff) as i32 - 1075 + zeros as i32,
    );
    match e {
        // 5^26 > 10^18 already
        ..0 => e > -26 && u128::from(m) * 5u128.pow(e.unsigned_abs()) < 10u128.pow(18),
        0 => false,
        // 5^23 > 2^53 > m
        _ => e < 22 && m % 5u64.pow(e as u32 + 1) == 0,
    }
}

/// The table as CSV text (see the module doc for the format).
pub fn csv_text(t: &Table) -> String {
    let mut s = String::with_capacity((t.len() + 1) * t.names.len() * 12);
    let mut numbers = NumberText::new();
    for (j, name) in t.names.iter().enumerate() {
        if j > 0 {
            s.push(',');
        }
        push_csv_field(&mut s, name);
    }
    s.push('\n');
    for i in 0..t.len() {
        for (j, c) in t.columns.iter().enumerate() {
            if j > 0 {
                s.push(',');
            }
            match c {
                Column::F64(v) => {
                    if let Some(x) = v[i] {
                        s.push_str(numbers.format(x));
                    }
                }
                Column::U64(v) => {
                    let _ = write!(s, "{}", v[i]);
                }
                Column::Str(v) => push_csv_field(&mut s, &v[i]),
            }
        }
        s.push('\n');
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_tables_numbers_are_written_round_trip_with_an_exponent_from_1e16_up() {
        let mut t = Table::new();
        let xs = [Some(5.6e84), Some(0.1), None, Some(9999999999999998.0)];
        t.push_column("v", Column::F64(xs.to_vec())).unwrap();
        assert_eq!(csv_text(&t), "v\n5.6e84\n0.1\n\n9999999999999998\n");
        assert_eq!(number(-1.373e91).to_string(), "-1.373e91");
        assert_eq!("5.6e84".parse::<f64>().unwrap(), 5.6e84);
    }

    /// The rule `number` followed before it wrote through zmij.
    fn old_rule(x: f64) -> String {
        let mut s = String::new();
        write_number_by_std(&mut s, x).unwrap();
        s
    }

    #[test]
    fn numbers_are_written_as_before_on_tricky_values() {
        let tie = 6558553606097593.0 / 4.0; // 1639638401524398.25, exactly
        let tricky = [
            0.0,
            -0.0,
            1.0,
            -3.0,
            123.0,
            1e15,
            9999999999999998.0,
            1e16,
            -1e16,
            1e21,
            1.5e300,
            f64::MAX,
            f64::MIN,
            0.1 + 0.2,
            0.1,
            -0.000015,
            1e-5,
            f64::from_bits(1e-5f64.to_bits() - 1),
            f64::from_bits(1e-5f64.to_bits() + 1),
            9.999999999999999e-6,
            1e-7,
            -1.373e-91,
            f64::MIN_POSITIVE,
            f64::MIN_POSITIVE / 3.0, // subnormal
            -5e-324,                 // the smallest subnormal
            f64::EPSILON,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            // halfway between two shortest forms: Rust rounds away from zero, zmij to even
            tie,
            -tie,
            8388608.0 + 1.0 / 1024.0,
            0.5,
            4.75,
        ];
        for x in tricky {
            assert_eq!(number(x).to_string(), old_rule(x), "{x:e}");
        }
        assert_eq!(number(-0.0).to_string(), "-0");
        assert_eq!(number(1e21).to_string(), "1e21");
        assert_eq!(number(5e-324).to_string().len(), 326);
        assert_eq!(number(tie).to_string(), "1639638401524398.3");
        assert!(may_tie(tie) && may_tie(0.5) && may_tie(1.5e17));
        assert!(!may_tie(0.1) && !may_tie(4.99) && !may_tie(5.0) && !may_tie(1e-7));
        assert!(!may_tie(0.0) && !may_tie(-0.0) && !may_tie(5e-324) && !may_tie(f64::MAX));
    }

    #[test]
    fn numbers_are_written_as_before_on_any_bits() {
        // A fixed xorshift sequence of bit patterns, each taken as it is (every exponent and
        // sign, subnormals, NaNs with payloads) and with its binary exponent moved into
        // [-40, 59], where a trajectory's values lie and the plain and exponent forms meet.
        let mut bits = 0x9e37_79b9_7f4a_7c15_u64;
        let mut numbers = NumberText::new();
        for _ in 0..100_000 {
            bits ^= bits << 13;
            bits ^= bits >> 7;
            bits ^= bits << 17;
            let near = (bits & 0x800f_ffff_ffff_ffff) | ((1023 - 40 + (bits >> 52) % 100) << 52);
            for x in [f64::from_bits(bits), f64::from_bits(near)] {
                assert_eq!(numbers.format(x), old_rule(x), "bits {:#018x}", x.to_bits());
            }
        }
    }
}

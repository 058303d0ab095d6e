//! The runs table of a study: named, typed columns of equal length, written as `runs.parquet`
//! and `runs.csv` (issue 17), one row per run.
//!
//! A [`Table`] holds three kinds of [`Column`]: `f64` values that may be missing (a metric a
//! failed run never reached, the time the funnel was left when it was not), `u64` counters
//! (the run index, the seed, the steps) and strings (the status, the reason).
//!
//! ## The two files
//!
//! - **Parquet**, for pandas, polars, pyarrow, DuckDB and the like: typed, compact, and read
//!   column by column. `F64` is a nullable `DOUBLE`, `U64` a non-null `INT64` annotated
//!   `UINT_64` (pandas and polars read it as `uint64`), `Str` a non-null `BYTE_ARRAY` annotated
//!   `UTF8`. One row group, Snappy-compressed: Snappy is pyarrow's own default, so every
//!   reader that reads Parquet at all reads it, and the `snap` crate behind it is small and
//!   pure Rust (zstd would pull in a C build for files of a few hundred kilobytes).
//!   The file is written column by column with the `parquet` crate's own writer, without its
//!   Arrow bridge: a flat table of three types needs none of Arrow, and the bridge (the
//!   `arrow-*` crates and parquet's `arrow` module) would triple the release build of ppctl.
//!   Readers take the types from Parquet's own annotations; no Arrow schema is embedded.
//!   `read_parquet` reads back what [`write_parquet`] wrote (the tests check the round trip).
//! - **CSV**, for a spreadsheet or `grep`: a header row of the column names, then one line per
//!   row, ends of line `\n`. Numbers are written in Rust's shortest round-trip form (`{}` of
//!   `f64`: parsing the text gives the same bits back), a missing value as an empty field, and a
//!   field is quoted only if it holds a comma, a double quote or an end of line, quotes inside
//!   doubled (RFC 4180).
//!
//! **NaN and infinities are values, not missing**: Parquet stores their bits as they are, the
//! CSV writes `NaN`, `inf` and `-inf` (pandas and polars read all three as floats). pandas then
//! shows both NaN and missing as `NaN`; polars and pyarrow keep them apart (`NaN` vs `null`).
//!
//! **Byte for byte**: the same table gives the same bytes on every write: nothing in either file
//! depends on the time, the machine or the thread count. The Parquet footer names its writer
//! (`parquet-rs version 59.3.3`), which changes only with a new version of that crate, as the
//! numbers may with a new ppctl; the study's manifest records the ppctl version for that reason.
//!
//! Every file goes through [`crate::output::write_atomic_with`]: a crash never leaves a file
//! with the final name that is incomplete.

use crate::output::write_atomic_with;
#[cfg(test)]
use anyhow::bail;
use anyhow::{ensure, Context, Result};
use parquet::basic::{Compression, LogicalType, Repetition, Type as PhysicalType};
#[cfg(test)]
use parquet::column::reader::ColumnReader;
use parquet::data_type::{ByteArray, ByteArrayType, DoubleType, Int64Type};
use parquet::file::properties::{WriterProperties, WriterVersion};
#[cfg(test)]
use parquet::file::reader::{FileReader, SerializedFileReader};
use parquet::file::writer::SerializedFileWriter;
#[cfg(test)]
use parquet::schema::types::ColumnDescriptor;
use parquet::schema::types::Type;
use std::io::Write as _;
use std::path::Path;
use std::sync::Arc;

pub use ppctl_lab::table::{csv_text, Column, Table};

/// The Parquet field a column is stored as (see the module doc).
fn parquet_type(column: &Column, name: &str) -> Result<Type> {
    let (physical, logical, repetition) = match column {
        Column::F64(_) => (PhysicalType::DOUBLE, None, Repetition::OPTIONAL),
        Column::U64(_) => (
            PhysicalType::INT64,
            Some(LogicalType::integer(64, false)),
            Repetition::REQUIRED,
        ),
        Column::Str(_) => (
            PhysicalType::BYTE_ARRAY,
            Some(LogicalType::String),
            Repetition::REQUIRED,
        ),
    };
    Ok(Type::primitive_type_builder(name, physical)
        .with_logical_type(logical)
        .with_repetition(repetition)
        .build()?)
}

/// Writes `t` to `path` as CSV, atomically.
pub fn write_csv(path: &Path, t: &Table) -> Result<()> {
    let text = csv_text(t);
    write_atomic_with(path, |tmp| {
        let mut f = std::fs::File::create(tmp)?;
        f.write_all(text.as_bytes())?;
        Ok(())
    })
}

/// The writer's settings, every one that shapes the bytes set here rather than left to the
/// crate's defaults, so that an upgrade does not change the files silently.
fn writer_properties() -> WriterProperties {
    WriterProperties::builder()
        .set_writer_version(WriterVersion::PARQUET_1_0)
        .set_compression(Compression::SNAPPY)
        .set_dictionary_enabled(true)
        .build()
}

/// Writes `t` to `path` as Parquet, atomically. A table needs at least one column.
pub fn write_parquet(path: &Path, t: &Table) -> Result<()> {
    ensure!(
        !t.names().is_empty(),
        "cannot write {}: the table has no columns",
        path.display()
    );
    let fields = t
        .columns()
        .map(|(n, c)| parquet_type(c, n).map(Arc::new))
        .collect::<Result<Vec<_>>>()?;
    let schema = Arc::new(
        Type::group_type_builder("runs")
            .with_fields(fields)
            .build()?,
    );
    write_atomic_with(path, |tmp| {
        let file = std::fs::File::create(tmp)?;
        let mut w = SerializedFileWriter::new(file, schema, Arc::new(writer_properties()))?;
        // One row group; none for no rows, as Arrow's writer does.
        if !t.is_empty() {
            let mut rg = w.next_row_group()?;
            for (_, c) in t.columns() {
                let mut cw = rg.next_column()?.context("fewer columns than the schema")?;
                match c {
                    Column::F64(v) => {
                        // Present values, and a definition level per row: 1 present, 0 missing.
                        let values: Vec<f64> = v.iter().flatten().copied().collect();
                        let defined: Vec<i16> = v.iter().map(|x| i16::from(x.is_some())).collect();
                        cw.typed::<DoubleType>()
                            .write_batch(&values, Some(&defined), None)?;
                    }
                    Column::U64(v) => {
                        // UINT_64 is stored as the bits of an INT64.
                        let values: Vec<i64> = v.iter().map(|&x| x as i64).collect();
                        cw.typed::<Int64Type>().write_batch(&values, None, None)?;
                    }
                    Column::Str(v) => {
                        let values: Vec<ByteArray> =
                            v.iter().map(|s| ByteArray::from(s.as_str())).collect();
                        cw.typed::<ByteArrayType>()
                            .write_batch(&values, None, None)?;
                    }
                }
                cw.close()?;
            }
            rg.close()?;
        }
        w.close()?;
        Ok(())
    })
}

#[cfg(test)]
/// Reads a Parquet file that [`write_parquet`] wrote: its flat columns of optional `DOUBLE`
/// as `F64`, required unsigned `INT64` as `U64` and required UTF-8 `BYTE_ARRAY` as `Str`.
/// Any other column is an error naming the file and the column.
pub fn read_parquet(path: &Path) -> Result<Table> {
    read_parquet_inner(path).with_context(|| format!("cannot read {}", path.display()))
}

#[cfg(test)]
/// The empty column a Parquet leaf column is read into, if it is one [`write_parquet`] writes.
fn column_for(d: &ColumnDescriptor) -> Result<Column> {
    let optional = d.self_type().get_basic_info().repetition() == Repetition::OPTIONAL;
    let logical = d.logical_type_ref();
    Ok(match (d.physical_type(), logical, optional) {
        (PhysicalType::DOUBLE, None, true) => Column::F64(Vec::new()),
        (PhysicalType::INT64, Some(LogicalType::Integer(i)), false)
            if i.bit_width == 64 && !i.is_signed =>
        {
            Column::U64(Vec::new())
        }
        (PhysicalType::BYTE_ARRAY, Some(LogicalType::String), false) => Column::Str(Vec::new()),
        (physical, logical, optional) => bail!(
            "column `{}` is {} {physical} ({logical:?}), not optional double, \
             required uint64 or required utf8",
            d.path(),
            if optional { "optional" } else { "required" }
        ),
    })
}

#[cfg(test)]
fn read_parquet_inner(path: &Path) -> Result<Table> {
    let reader = SerializedFileReader::new(std::fs::File::open(path)?)?;
    let schema = reader.metadata().file_metadata().schema_descr();
    ensure!(
        schema.root_schema().get_fields().len() == schema.num_columns(),
        "the columns are nested; a runs table is flat"
    );
    let mut columns = schema
        .columns()
        .iter()
        .map(|d| column_for(d))
        .collect::<Result<Vec<_>>>()?;
    for g in 0..reader.num_row_groups() {
        let rg = reader.get_row_group(g)?;
        let rows = usize::try_from(rg.metadata().num_rows())?;
        for (i, c) in columns.iter_mut().enumerate() {
            let name = schema.column(i).path().string();
            let short = || format!("column `{name}` ends before its row group's {rows} rows");
            match (c, rg.get_column_reader(i)?) {
                (Column::F64(v), ColumnReader::DoubleColumnReader(mut r)) => {
                    let (mut values, mut defined) = (Vec::new(), Vec::new());
                    let (n, ..) = r.read_records(rows, Some(&mut defined), None, &mut values)?;
                    ensure!(n == rows, short());
                    let mut present = values.into_iter();
                    for d in defined {
                        v.push(if d == 1 { present.next() } else { None });
                    }
                }
                (Column::U64(v), ColumnReader::Int64ColumnReader(mut r)) => {
                    let mut values = Vec::new();
                    let (n, ..) = r.read_records(rows, None, None, &mut values)?;
                    ensure!(n == rows, short());
                    v.extend(values.into_iter().map(|x| x as u64));
                }
                (Column::Str(v), ColumnReader::ByteArrayColumnReader(mut r)) => {
                    let mut values = Vec::new();
                    let (n, ..) = r.read_records(rows, None, None, &mut values)?;
                    ensure!(n == rows, short());
                    for s in values {
                        v.push(
                            s.as_utf8()
                                .with_context(|| format!("column `{name}` holds invalid UTF-8"))?
                                .to_owned(),
                        );
                    }
                }
                _ => unreachable!("column_for chose the column by its physical type"),
            }
        }
    }
    let mut t = Table::new();
    for (d, c) in schema.columns().iter().zip(columns) {
        t.push_column(d.name(), c)?;
    }
    Ok(t)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::PathBuf;

    fn temp_dir(tag: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("ppctl-table-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    /// A runs table as a study writes it, with every awkward value: missing, NaN, ±inf, -0,
    /// the extremes of u64, strings that need quotes and one that is not ASCII.
    fn sample() -> Table {
        let mut t = Table::new();
        t.push_column("run", Column::U64(vec![0, 1, 2, 3])).unwrap();
        t.push_column("seed", Column::U64(vec![u64::MAX, 0, 42, 7]))
            .unwrap();
        t.push_column(
            "controller.ts",
            Column::F64(vec![Some(3.0), Some(0.1), Some(-0.0), Some(1e-7)]),
        )
        .unwrap();
        t.push_column(
            "funnel_left_at",
            Column::F64(vec![
                None,
                Some(f64::NAN),
                Some(f64::INFINITY),
                Some(-2.5e10),
            ]),
        )
        .unwrap();
        t.push_column(
            "status",
            Column::Str(
                ["complete", "incomplete", "error", "complete"]
                    .map(String::from)
                    .to_vec(),
            ),
        )
        .unwrap();
        t.push_column(
            "reason",
            Column::Str(
                [
                    "",
                    "left the funnel, lower bound",
                    "said \"no\"\nthen stopped",
                    "τ ≤ 0",
                ]
                .map(String::from)
                .to_vec(),
            ),
        )
        .unwrap();
        t
    }

    #[test]
    fn push_column_refuses_a_length_a_repeat_and_no_name() {
        let mut t = Table::new();
        t.push_column("a", Column::U64(vec![1, 2])).unwrap();
        let e = t.push_column("b", Column::F64(vec![None])).unwrap_err();
        assert_eq!(e.to_string(), "column `b` has 1 rows, the table 2");
        let e = t.push_column("a", Column::U64(vec![3, 4])).unwrap_err();
        assert_eq!(e.to_string(), "column `a` is in the table already");
        assert!(t.push_column("", Column::U64(vec![3, 4])).is_err());
        assert_eq!(t.len(), 2);
        assert_eq!(t.names(), ["a"]);
        assert!(t.column("b").is_none());
    }

    #[test]
    fn parquet_round_trip_keeps_every_value_and_bit() {
        let d = temp_dir("round-trip");
        let p = d.join("runs.parquet");
        let t = sample();
        write_parquet(&p, &t).unwrap();
        let back = read_parquet(&p).unwrap();
        assert_eq!(back, t);
        // Equality is by bits, so this checks NaN stayed NaN and -0 stayed -0.
        let Some(Column::F64(v)) = back.column("funnel_left_at") else {
            panic!("funnel_left_at is not f64");
        };
        assert!(v[0].is_none() && v[1].unwrap().is_nan());
    }

    #[test]
    fn parquet_round_trip_of_a_table_without_rows() {
        let d = temp_dir("no-rows");
        let p = d.join("runs.parquet");
        let mut t = Table::new();
        t.push_column("run", Column::U64(vec![])).unwrap();
        t.push_column("x", Column::F64(vec![])).unwrap();
        t.push_column("status", Column::Str(vec![])).unwrap();
        write_parquet(&p, &t).unwrap();
        assert_eq!(read_parquet(&p).unwrap(), t);
    }

    #[test]
    fn a_table_of_many_pages_round_trips() {
        // Some 2.4 MB of doubles: several data pages, read back across their boundaries.
        let n = 300_000u64;
        let mut t = Table::new();
        t.push_column("run", Column::U64((0..n).collect())).unwrap();
        let x = (0..n).map(|i| (i % 7 != 0).then(|| (i as f64).sqrt()));
        t.push_column("x", Column::F64(x.collect())).unwrap();
        let s = (0..n).map(|i| format!("s{}", i % 1000));
        t.push_column("s", Column::Str(s.collect())).unwrap();
        let d = temp_dir("pages");
        let p = d.join("runs.parquet");
        write_parquet(&p, &t).unwrap();
        assert_eq!(read_parquet(&p).unwrap(), t);
    }

    #[test]
    fn a_table_without_columns_is_no_parquet_file() {
        let d = temp_dir("no-columns");
        let p = d.join("runs.parquet");
        assert!(write_parquet(&p, &Table::new()).is_err());
        assert!(!p.exists());
    }

    #[test]
    fn repeated_writes_give_identical_bytes() {
        let d = temp_dir("repeat");
        let t = sample();
        for name in ["a", "b"] {
            write_parquet(&d.join(format!("{name}.parquet")), &t).unwrap();
            write_csv(&d.join(format!("{name}.csv")), &t).unwrap();
        }
        for ext in ["parquet", "csv"] {
            let a = std::fs::read(d.join(format!("a.{ext}"))).unwrap();
            let b = std::fs::read(d.join(format!("b.{ext}"))).unwrap();
            assert_eq!(a, b, "two writes of the same table differ ({ext})");
        }
        // A copy built anew (not a clone) writes the same file too.
        write_parquet(&d.join("c.parquet"), &sample()).unwrap();
        assert_eq!(
            std::fs::read(d.join("a.parquet")).unwrap(),
            std::fs::read(d.join("c.parquet")).unwrap()
        );
    }

    #[test]
    fn csv_quotes_only_what_must_be_and_writes_floats_round_trip() {
        let expected = "run,seed,controller.ts,funnel_left_at,status,reason\n\
                        0,18446744073709551615,3,,complete,\n\
                        1,0,0.1,NaN,incomplete,\"left the funnel, lower bound\"\n\
                        2,42,-0,inf,error,\"said \"\"no\"\"\nthen stopped\"\n\
                        3,7,0.0000001,-25000000000,complete,τ ≤ 0\n";
        assert_eq!(csv_text(&sample()), expected);
        let d = temp_dir("csv");
        let p = d.join("runs.csv");
        write_csv(&p, &sample()).unwrap();
        assert_eq!(std::fs::read_to_string(&p).unwrap(), expected);
    }

    #[test]
    fn csv_floats_parse_back_to_the_same_bits() {
        let xs = [
            0.1 + 0.2,
            1.0 / 3.0,
            f64::MIN_POSITIVE,
            f64::MAX,
            5e-324,
            -1e21,
        ];
        let mut t = Table::new();
        t.push_column("x", Column::F64(xs.map(Some).to_vec()))
            .unwrap();
        let text = csv_text(&t);
        let back: Vec<u64> = text
            .lines()
            .skip(1)
            .map(|l| l.parse::<f64>().unwrap().to_bits())
            .collect();
        assert_eq!(back, xs.map(f64::to_bits));
    }

    #[test]
    fn a_failed_write_leaves_no_file() {
        let d = temp_dir("atomic");
        // The file cannot even be created: nothing appears.
        let missing = d.join("no-such-folder").join("runs.parquet");
        assert!(write_parquet(&missing, &sample()).is_err());
        assert!(write_csv(&missing.with_extension("csv"), &sample()).is_err());
        assert_eq!(std::fs::read_dir(&d).unwrap().count(), 0);

        // The whole file is written, then the rename fails (a non-empty folder holds the
        // final name): the complete temporary file is removed, no file takes the name.
        for name in ["runs.parquet", "runs.csv"] {
            let p = d.join(name);
            std::fs::create_dir_all(p.join("occupied")).unwrap();
            let result = if name.ends_with("parquet") {
                write_parquet(&p, &sample())
            } else {
                write_csv(&p, &sample())
            };
            let e = format!("{:#}", result.unwrap_err());
            assert!(
                e.starts_with(&format!("cannot write {}", p.display())),
                "{e}"
            );
            assert!(p.is_dir());
        }
        let mut left: Vec<_> = std::fs::read_dir(&d)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        left.sort();
        assert_eq!(left, ["runs.csv", "runs.parquet"]);
    }

    #[test]
    fn reading_a_file_that_is_not_parquet_names_it() {
        let d = temp_dir("not-parquet");
        let p = d.join("runs.parquet");
        std::fs::write(&p, b"run,seed\n0,1\n").unwrap();
        let e = format!("{:#}", read_parquet(&p).unwrap_err());
        assert!(
            e.starts_with(&format!("cannot read {}", p.display())),
            "{e}"
        );
    }
}

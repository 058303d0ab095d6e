"""Checks by hand that pandas and polars read a runs table as ppctl writes it.

Not part of CI (ppctl's tests do not need Python). With pandas, pyarrow and polars in a venv:

    cargo test -p ppctl --bin ppctl table::tests::repeated_writes_give_identical_bytes
    python crates/ppctl/tests/read_parquet.py /tmp/ppctl-table-repeat-*/a.parquet

The file named is `sample()` of crates/ppctl/src/table.rs, written as Parquet, with its CSV
beside it (`a.csv`). Both are read with each library and compared with the values the Rust
test wrote; the script exits non-zero on the first difference.
"""

import math
import sys
from pathlib import Path

import pandas as pd
import polars as pl

RUN = [0, 1, 2, 3]
SEED = [2**64 - 1, 0, 42, 7]
TS = [3.0, 0.1, -0.0, 1e-7]
LEFT = [None, math.nan, math.inf, -2.5e10]  # None: missing; NaN: a value
STATUS = ["complete", "incomplete", "error", "complete"]
REASON = ["", "left the funnel, lower bound", 'said "no"\nthen stopped', "τ ≤ 0"]


def same_float(a, b):
    if b is None:
        return a is None or (isinstance(a, float) and math.isnan(a))
    if a is None:
        return False
    return (math.isnan(a) and math.isnan(b)) or (a == b and math.copysign(1, a) == math.copysign(1, b))


def check(label, cols, keeps_null_apart):
    assert cols["run"] == RUN, (label, "run", cols["run"])
    assert cols["seed"] == SEED, (label, "seed", cols["seed"])
    assert all(same_float(a, b) for a, b in zip(cols["controller.ts"], TS)), (label, cols["controller.ts"])
    left = cols["funnel_left_at"]
    assert all(same_float(a, b) for a, b in zip(left, LEFT)), (label, left)
    if keeps_null_apart:
        assert left[0] is None and math.isnan(left[1]), (label, "null vs NaN", left)
    assert cols["status"] == STATUS, (label, cols["status"])
    reason = ["" if r is None or (isinstance(r, float) and math.isnan(r)) else r for r in cols["reason"]]
    assert reason == REASON, (label, reason)
    print(f"ok  {label}")


def main():
    parquet = Path(sys.argv[1])
    csv = parquet.with_suffix(".csv")
    print(f"pandas {pd.__version__}, polars {pl.__version__}")

    df = pd.read_parquet(parquet)
    print(df.dtypes.to_string())
    check("pandas read_parquet", {c: df[c].tolist() for c in df.columns}, keeps_null_apart=False)

    # A CSV has no types: left to infer, pandas reads run as int64 and polars the seed as
    # Int128 (it exceeds i64). The Parquet file says uint64; here the CSV reader is told.
    dc = pd.read_csv(csv, dtype={"run": "uint64", "seed": "uint64"})
    check("pandas read_csv", {c: dc[c].tolist() for c in dc.columns}, keeps_null_apart=False)

    pf = pl.read_parquet(parquet)
    print(pf.schema)
    check("polars read_parquet", {c: pf[c].to_list() for c in pf.columns}, keeps_null_apart=True)

    pc = pl.read_csv(csv, schema_overrides={"run": pl.UInt64, "seed": pl.UInt64})
    print(pc.schema)
    check("polars read_csv", {c: pc[c].to_list() for c in pc.columns}, keeps_null_apart=True)


if __name__ == "__main__":
    main()

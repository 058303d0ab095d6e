#!/usr/bin/env python3
"""Builds benchmarks/fmu/FlexibleJoint.fmu, the benchmark's flexible-joint arm as an FMI 2.0
model-exchange FMU, from flexible_joint.c and modelDescription.xml beside this file.

The C file is compiled with the system's C compiler ($CC, else cc) against the FMI 2.0 headers
vendored at crates/ppctl-fmi-import/include, and zipped with its model description and its
source:

    modelDescription.xml
    binaries/linux64/FlexibleJoint.so
    sources/flexible_joint.c

Standard library only; Linux (x86-64) only, as the importer is tested. The FMU is written to a
temporary name and renamed, so a reader never sees half of it. benchmarks/table.py runs this
before the benchmark; crates/ppctl/tests/it/benchmark.rs builds the same FMU in Rust.

    python3 benchmarks/fmu/build.py              # benchmarks/fmu/FlexibleJoint.fmu
    python3 benchmarks/fmu/build.py --out X.fmu
"""

import argparse
import os
import re
import subprocess
import sys
import tempfile
import zipfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parent.parent
HEADERS = REPO / "crates" / "ppctl-fmi-import" / "include"
SOURCE = HERE / "flexible_joint.c"
DESCRIPTION = HERE / "modelDescription.xml"
MODEL_IDENTIFIER = "FlexibleJoint"
FMU = HERE / f"{MODEL_IDENTIFIER}.fmu"


def check_guid():
    """The GUID the C code checks at instantiation must be the one the description names."""
    guid = re.search(r'#define GUID "([^"]+)"', SOURCE.read_text()).group(1)
    if f'guid="{guid}"' not in DESCRIPTION.read_text():
        sys.exit(f"{DESCRIPTION}: does not name the GUID {guid} of {SOURCE.name}")


def compile_binary(so):
    cc = os.environ.get("CC", "cc")
    command = [cc, "-std=c99", "-O2", "-fPIC", "-shared", "-Wall", "-Wextra", "-I", str(HEADERS),
               "-o", str(so), str(SOURCE), "-lm"]
    try:
        done = subprocess.run(command, capture_output=True, text=True)
    except OSError as e:
        sys.exit(f"cannot run the C compiler `{cc}`: {e}")
    if done.returncode != 0:
        sys.exit(f"{' '.join(command)}: exit {done.returncode}\n{done.stderr}")


def build(fmu=FMU):
    """Compiles and zips the FMU into `fmu`; returns its path."""
    check_guid()
    fmu = Path(fmu)
    fmu.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        so = Path(tmp) / f"{MODEL_IDENTIFIER}.so"
        compile_binary(so)
        partial = fmu.with_name(f"{fmu.name}.{os.getpid()}.tmp")
        with zipfile.ZipFile(partial, "w", zipfile.ZIP_DEFLATED) as archive:
            archive.write(DESCRIPTION, "modelDescription.xml")
            archive.write(so, f"binaries/linux64/{MODEL_IDENTIFIER}.so")
            archive.write(SOURCE, f"sources/{SOURCE.name}")
        os.replace(partial, fmu)
    return fmu


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=FMU, help=f"the FMU to write ({FMU.name} here)")
    print(build(ap.parse_args().out))


if __name__ == "__main__":
    main()

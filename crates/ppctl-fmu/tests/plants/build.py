"""Builds every test plant FMU into a folder, fresh, as a user of pythonfmu and of FMPy's C
headers makes them:

    OUT/Duffing.fmu        FMI 2.0 co-simulation, pythonfmu, from duffing.py
    OUT/FlexibleJoint.fmu  FMI 2.0 co-simulation, pythonfmu, from flexible_joint.py
    OUT/Duffing3.fmu       FMI 3.0 co-simulation, pythonfmu3, from duffing3.py
    OUT/DuffingME2.fmu     FMI 2.0 model exchange, C (duffing_me/), see build_me.py
    OUT/DuffingME3.fmu     FMI 3.0 model exchange, C (duffing_me/), see build_me.py

The co-simulation FMUs are ``pythonfmu build -f SCRIPT -d OUT`` (``pythonfmu3 build`` for FMI
3.0), run with this interpreter.

Usage: ``python build.py OUT [NAME ...]`` (NAME among the FMU names above, without .fmu; all
by default). Prints the path of each FMU built. Needs pythonfmu (for the first two), pythonfmu3
(for Duffing3), fmpy and ``cc`` (for the last two).
"""

import argparse
import pathlib
import subprocess
import sys

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import build_me  # noqa: E402  (beside this file)

# The pythonfmu plants: FMU name (the class name, which pythonfmu makes the model identifier) -> script.
PYTHONFMU = {"Duffing": "duffing.py", "FlexibleJoint": "flexible_joint.py"}
# The pythonfmu3 plants (FMI 3.0), likewise.
PYTHONFMU3 = {"Duffing3": "duffing3.py"}
MODEL_EXCHANGE = {"DuffingME2": "2", "DuffingME3": "3"}
NAMES = [*PYTHONFMU, *PYTHONFMU3, *MODEL_EXCHANGE]


def build_pythonfmu(out, name):
    out = pathlib.Path(out)
    out.mkdir(parents=True, exist_ok=True)
    tool, script = ("pythonfmu3", HERE / PYTHONFMU3[name]) if name in PYTHONFMU3 else ("pythonfmu", HERE / PYTHONFMU[name])
    subprocess.run([sys.executable, "-m", tool, "build", "-f", str(script), "-d", str(out)], check=True,
                   stdout=subprocess.DEVNULL)
    fmu = out / f"{name}.fmu"
    if not fmu.exists():
        raise RuntimeError(f"pythonfmu build -f {script} wrote no {fmu}")
    return fmu


def build(out, names=None):
    """Builds the FMUs `names` (all by default) into `out`; returns {name: path}."""
    built = {}
    for name in names or NAMES:
        if name in PYTHONFMU or name in PYTHONFMU3:
            built[name] = build_pythonfmu(out, name)
        elif name in MODEL_EXCHANGE:
            built[name] = build_me.build(out, MODEL_EXCHANGE[name])
        else:
            raise ValueError(f"unknown test FMU {name!r} (known: {', '.join(NAMES)})")
    return built


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", help="folder to write the FMUs to")
    parser.add_argument("names", nargs="*", metavar="NAME", help=f"which FMUs ({', '.join(NAMES)}; all by default)")
    args = parser.parse_args(argv)
    unknown = [name for name in args.names if name not in NAMES]
    if unknown:
        parser.error(f"unknown FMU {unknown[0]!r} (known: {', '.join(NAMES)})")
    for path in build(args.out, args.names).values():
        print(path)


if __name__ == "__main__":
    sys.exit(main())

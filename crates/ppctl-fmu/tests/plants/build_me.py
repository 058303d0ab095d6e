"""Builds the model-exchange Duffing FMUs from the C sources in duffing_me/:

    OUT/DuffingME2.fmu   FMI 2.0, binaries/linux64/DuffingME.so
    OUT/DuffingME3.fmu   FMI 3.0, binaries/x86_64-linux/DuffingME.so

Each FMU is laid out in a temporary folder (its hand-written modelDescription.xml, the sources
under sources/, and for FMI 3.0 sources/buildDescription.xml), its binary compiled there, and the
folder zipped. The compiler is ``cc`` against the FMI headers that FMPy ships (fmpy/c-code), or,
with ``--compiler fmpy``, FMPy's own build tool (``fmpy.build.build_platform_binary``, which
needs cmake: ``pip install cmake``). Both FMUs are source FMUs too: FMPy can rebuild them.

Usage: ``python build_me.py OUT [--fmi 2|3|both] [--compiler cc|fmpy]``
"""

import argparse
import os
import pathlib
import re
import shutil
import subprocess
import sys
import tempfile
import zipfile

HERE = pathlib.Path(__file__).resolve().parent
SOURCES = HERE / "duffing_me"
MODEL_IDENTIFIER = "DuffingME"

# What each version's FMU holds: its model description, its C file, where its binary goes.
VERSIONS = {
    "2": {"description": "modelDescription2.xml", "source": "duffing_me2.c", "platform": "linux64",
          "extra": []},
    "3": {"description": "modelDescription3.xml", "source": "duffing_me3.c", "platform": "x86_64-linux",
          "extra": ["buildDescription.xml"]},
}


def fmi_headers():
    """The folder of FMI 2.0 and 3.0 headers inside the installed fmpy package."""
    import fmpy

    headers = pathlib.Path(fmpy.__file__).resolve().parent / "c-code"
    if not (headers / "fmi2Functions.h").exists():
        raise RuntimeError(f"no FMI headers in {headers}: is fmpy installed?")
    return headers


def token():
    """The GUID / instantiation token the C code checks at instantiation."""
    text = (SOURCES / "duffing_model.h").read_text()
    return re.search(r'#define DUFFING_TOKEN "([^"]+)"', text).group(1)


def lay_out(version, folder):
    spec = VERSIONS[version]
    description = (SOURCES / spec["description"]).read_text()
    if token() not in description:
        raise RuntimeError(f"{spec['description']} does not carry the token {token()} of duffing_model.h")
    (folder / "modelDescription.xml").write_text(description)
    sources = folder / "sources"
    sources.mkdir()
    for name in [spec["source"], "duffing_model.h", *spec["extra"]]:
        shutil.copy(SOURCES / name, sources / name)
    return spec


def compile_cc(spec, folder):
    binary = folder / "binaries" / spec["platform"] / f"{MODEL_IDENTIFIER}.so"
    binary.parent.mkdir(parents=True)
    cc = os.environ.get("CC", "cc")
    command = [cc, "-std=c99", "-O2", "-fPIC", "-shared", "-Wall", "-Wextra", "-Werror",
               "-I", str(fmi_headers()), "-I", str(folder / "sources"),
               "-o", str(binary), str(folder / "sources" / spec["source"])]
    subprocess.run(command, check=True)


def compile_fmpy(folder):
    from fmpy.build import build_platform_binary

    with tempfile.TemporaryDirectory() as build_dir:
        build_platform_binary(folder, build_dir=build_dir)


def zip_folder(folder, fmu):
    with zipfile.ZipFile(fmu, "w", zipfile.ZIP_DEFLATED) as archive:
        for path in sorted(folder.rglob("*")):
            if path.is_file():
                archive.write(path, path.relative_to(folder).as_posix())


def build(out, version="2", compiler="cc"):
    """Builds the FMI `version` ("2" or "3") FMU into the folder `out`; returns its path."""
    out = pathlib.Path(out)
    out.mkdir(parents=True, exist_ok=True)
    fmu = out / f"{MODEL_IDENTIFIER}{version}.fmu"
    with tempfile.TemporaryDirectory() as tmp:
        folder = pathlib.Path(tmp)
        spec = lay_out(version, folder)
        if compiler == "fmpy":
            compile_fmpy(folder)
        else:
            compile_cc(spec, folder)
        zip_folder(folder, fmu)
    return fmu


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", help="folder to write the FMUs to")
    parser.add_argument("--fmi", choices=["2", "3", "both"], default="both")
    parser.add_argument("--compiler", choices=["cc", "fmpy"], default="cc")
    args = parser.parse_args(argv)
    versions = ["2", "3"] if args.fmi == "both" else [args.fmi]
    for version in versions:
        print(build(args.out, version, args.compiler))


if __name__ == "__main__":
    sys.exit(main())

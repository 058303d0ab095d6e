#!/usr/bin/env python3
"""Regenerates the benchmark's tables in docs/benchmark.md.

For each plant of the benchmark (every file under benchmarks/plants/, and the flexible joint of
benchmarks/), it runs the ppctl binary three times:

1. `ppctl compare PLANT`: every controller kind that fits the plant's order with its defaults
   (the plant's [controller] table names only the kind, ts and the funnel);
2. `ppctl tune PLANT --budget B --seed 1`: the proposed law's main gains, searched as the plant
   stands;
3. `ppctl compare PLANT --tune B`: every kind tuned by the same search, then ranked.

and writes the tables between `<!-- benchmark:begin -->` and `<!-- benchmark:end -->` of
docs/benchmark.md. Standard library only. The binary is $PPCTL_BIN, else target/release/ppctl.
A plant given as an FMU (`[plant] kind = "fmu"`) needs its FMU built: when one is asked for, the
script first runs benchmarks/fmu/build.py, which needs a C compiler.

    python3 benchmarks/table.py                 # every plant, budget 200
    python3 benchmarks/table.py --only two-mass,dc-motor --budget 40 --doc /tmp/b.md
"""

import argparse
import csv
import json
import os
import platform
import shutil
import subprocess
import sys
import time
import tomllib
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
PLANTS = REPO / "benchmarks" / "plants"
# Plants kept elsewhere in benchmarks/ (their path is referenced from other docs and tests).
EXTRA = [REPO / "benchmarks" / "flexible-joint.toml"]
# Builds the FMUs the plants given as FMUs name (benchmarks/fmu/FlexibleJoint.fmu).
BUILD_FMU = REPO / "benchmarks" / "fmu" / "build.py"
BEGIN, END = "<!-- benchmark:begin -->", "<!-- benchmark:end -->"
# The objective both searches minimise: ppctl tune's default for a scenario (docs/tuning.md).
# Each file under plants/ says so in its [compare.tune]; a plant without that section is tuned
# by compare --tune through a copy with it appended, so every plant is asked the same.
OBJECTIVE = "[compare.tune]\nseed = 1\nobjective = { iae = 1.0, peak_abs_u = 0.001 }\n"


def controller_kinds(ppctl):
    """The controller kinds, in the registry's order: the choices of the key controller.kind as
    `ppctl keys --json` lists them, so that a new kind gets its column with no edit here."""
    done = subprocess.run([str(ppctl), "keys", "--json"], capture_output=True, text=True,
                          check=True)
    row = next(r for r in json.loads(done.stdout) if r["key"] == "controller.kind")
    return [k.strip().strip('"') for k in row["type"].split("|")]


def ppctl_bin():
    path = Path(os.environ.get("PPCTL_BIN", REPO / "target" / "release" / "ppctl"))
    if not path.is_file():
        sys.exit(f"{path}: no ppctl binary (build it: cargo build --release -p ppctl; or set "
                 "PPCTL_BIN)")
    return path


def run(args, expect=(0, 1)):
    """Runs ppctl with args; returns the seconds it took. Exit 1 is an outcome, not an error."""
    start = time.monotonic()
    done = subprocess.run([str(a) for a in args], capture_output=True, text=True)
    if done.returncode not in expect:
        sys.exit(f"{' '.join(map(str, args))}: exit {done.returncode}\n{done.stderr}")
    return time.monotonic() - start


def rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def num(text):
    return float(text) if text not in ("", None) else None


def fmt(x):
    """Four significant figures, exponent form (1.094e4) outside 1e-3..1e4."""
    if x is None:
        return "—"
    if x == 0:
        return "0"
    if 1e-3 <= abs(x) < 1e4:
        return f"{x:.4g}"
    mantissa, exponent = f"{x:.3e}".split("e")
    return f"{mantissa}e{int(exponent)}"


def outcome(row):
    """A comparison row's outcome in a few words: `kept`, `left 0.78 s`, `stopped 1.90 s`."""
    what = row["outcome"]
    if what == "kept":
        return "kept"
    at = num(row["funnel_left_at"]) if what == "left" else num(row["ended_at"])
    if at is None:
        return what
    return f"{what} {at:.2f} s" if at >= 0.01 else f"{what} {at:.2g} s"


def plant(path):
    """What the tables say of a plant, from its file."""
    doc = tomllib.loads(path.read_text())
    act = doc.get("actuator", {})
    kind = act.get("kind", "none")
    if kind == "dead-zone":
        left, right = act.get("left", 6.0), act.get("right", 6.0)
        gain = f"{act.get('slope', 5.0):g}, dead-zone (-{left:g}, {right:g})"
    elif kind == "saturation":
        gain = f"1, saturation [{act['min']:g}, {act['max']:g}]"
    else:
        gain = "1, none"
    funnel = doc["controller"].get("funnel", {})
    # An FMU's order is the number of its variables the controller measures.
    order = doc["plant"]["order"] if "order" in doc["plant"] else len(doc["plant"]["states"])
    return {
        "path": path,
        "name": path.stem,
        "doc": doc,
        "order": order,
        "description": doc.get("description", ""),
        "gain": gain,
        "funnel": f"({funnel.get('lower0')}, {funnel.get('upper0')}) → "
        f"({funnel.get('lower_inf')}, {funnel.get('upper_inf')})",
        "ts": doc["controller"].get("ts", 15.0),
        "duration": doc.get("simulation", {}).get("duration", 30.0),
    }


def measure(p, ppctl, work, budget):
    """Runs the three commands on plant p in work/; returns what the tables need."""
    out = work / p["name"]
    shutil.rmtree(out, ignore_errors=True)
    out.mkdir(parents=True)
    times = {}
    times["defaults"] = run([ppctl, "compare", p["path"], "--out", out / "defaults",
                             "--no-plots"])
    defaults = {r["kind"]: r for r in rows(out / "defaults" / "comparison.csv")}

    times["tune"] = run([ppctl, "tune", p["path"], "--budget", budget, "--seed", 1,
                         "--out", out / "tune", "--no-plots"])
    summary = json.loads((out / "tune" / "summary.json").read_text())
    evaluations = rows(out / "tune" / "evaluations.csv")
    first = next((int(r["evaluation"]) for r in evaluations if r["feasible"] == "true"), None)

    scenario = p["path"]
    if "tune" not in p["doc"].get("compare", {}):
        scenario = out / p["path"].name
        scenario.write_text(p["path"].read_text() + "\n" + OBJECTIVE)
    times["compare"] = run(
        [ppctl, "compare", scenario, "--tune", budget, "--out", out / "tuned", "--no-plots"]
    )
    tuned = {r["kind"]: r for r in rows(out / "tuned" / "comparison.csv")}
    feasible = {}
    for kind in tuned:
        t = json.loads((out / "tuned" / kind / "tuning.json").read_text())
        feasible[kind] = t["feasible"]
    return {
        "defaults": defaults,
        "tune": summary,
        "first": first,
        "tuned": tuned,
        "feasible": feasible,
        "times": times,
        "copied": scenario != p["path"],
    }


def build_fmus(plants):
    """Builds the FMU before any plant that names one runs, so that it is the source's."""
    if not any(p["doc"]["plant"].get("kind") == "fmu" for p in plants):
        return
    done = subprocess.run([sys.executable, str(BUILD_FMU)], capture_output=True, text=True)
    if done.returncode != 0:
        sys.exit(f"{BUILD_FMU}: exit {done.returncode}\n{done.stderr}")
    print(f"built {done.stdout.strip()}", flush=True)


def row(cells):
    return "| " + " | ".join(str(c) for c in cells) + " |"


def header(names):
    return [row(names), "|" + "---|" * len(names)]


def partial(value, r):
    """A metric of a comparison row, marked when the run ended early."""
    return fmt(num(value)) + (" (partial)" if r["partial"] == "true" else "")


def plants_table(plants, results):
    lines = header(["plant", "n", "what", "input gain, actuator", "funnel (at 0 → final)",
                    "t_s", "T", "time (s)"])
    for p in plants:
        link = f"[`{p['name']}`](../{p['path'].relative_to(REPO).as_posix()})"
        seconds = sum(results[p["name"]]["times"].values())
        lines.append(row([link, p["order"], p["description"], p["gain"], p["funnel"],
                          f"{p['ts']:g}", f"{p['duration']:g}", f"{seconds:.0f}"]))
    lines += ["", "Time: the three commands for that plant (defaults, tune, compare --tune), in "
              "seconds. The input gain is the factor from the controller's $\\mu$ to "
              "$\\dot x_n$; the peak $|u|$ of the tables below is $|u_\\mu|$, the actuator's "
              "output in the plant's units (divide by the gain for the command)."]
    return lines


def defaults_table(plants, results, kinds):
    lines = header(["plant"] + kinds)
    for p in plants:
        d = results[p["name"]]["defaults"]
        lines.append(row([p["name"]] + [bold_kept(outcome(d[k])) if k in d else "n/a"
                                        for k in kinds]))
    lines += ["", "Each cell: the outcome of that kind with its defaults, and when it left the "
              "funnel or stopped; n/a: the kind does not fit the order (Qiu's law is for n = 2)."]
    return lines


def tune_table(plants, results, budget):
    lines = header(["plant", "defaults", "feasible found", f"feasible of {budget}",
                    "first feasible", "IAE", "peak \\|u\\|", "max \\|e\\| after t_s",
                    "defaults' IAE", "defaults' peak \\|u\\|", "time (s)"])
    for p in plants:
        r = results[p["name"]]
        s, d = r["tune"], r["defaults"]["proposed"]
        m = s["metrics"]
        lines.append(row([
            p["name"],
            outcome(d),
            "yes" if s["feasible_found"] else "**no**",
            s["feasible"],
            "—" if r["first"] is None else r["first"],
            fmt(m["iae"]) + ("" if s["feasible_found"] else " (least violating)"),
            fmt(m["peak_abs_u"]),
            fmt(m.get("max_abs_error_after_ts")),
            partial(d["iae"], d),
            partial(d["peak_abs_u"], d),
            f"{r['times']['tune']:.0f}",
        ]))
    lines += ["", "First feasible: the evaluation, numbered from 0 as `ppctl tune` prints it, of "
              "the first candidate that kept the funnel; 0 is the plant's own values, which the "
              "search runs first, so it took that number plus one evaluations. IAE, peak and "
              "max |e| are the best design's, by IAE + 0.001 peak |u|. The defaults' metrics of "
              "a run that stopped cover only the seconds it ran (partial)."]
    return lines


def compare_table(plants, results, budget, kinds):
    lines = header(["plant"] + kinds + ["best"])
    for p in plants:
        r = results[p["name"]]
        t = r["tuned"]
        cells = [p["name"] + (" ¹" if r["copied"] else "")]
        for k in kinds:
            if k not in t:
                cells.append("n/a")
                continue
            kept = t[k]["outcome"] == "kept"
            cells.append(f"{t[k]['rank']}{'' if kept else ' ' + outcome(t[k])} "
                         f"({r['feasible'][k]})")
        kept = sorted((int(x["rank"]), x["kind"]) for x in t.values() if x["outcome"] == "kept")
        if kept:
            w = t[kept[0][1]]
            cells.append(f"{w['kind']}: IAE {fmt(num(w['iae']))}, peak "
                         f"{fmt(num(w['peak_abs_u']))}")
        else:
            cells.append("none kept the funnel")
        lines.append(row(cells))
    lines += ["", "Each cell: the kind's rank among the tuned laws (those that kept the funnel "
              "first, by IAE; then the others, by how long they kept it), its outcome where it "
              f"did not keep the funnel, and in brackets how many of its {budget} candidates "
              "did. Every law is tuned over its own main gains, within the boxes of "
              "[comparison](comparison.md#tuned-the-same-budget-for-every-law), for IAE + 0.001 "
              "peak |u| with the funnel kept."]
    if any(results[p["name"]]["copied"] for p in plants):
        lines += ["", "¹ The file has no `[compare.tune]`: it is tuned through a copy with the "
                  "others' objective appended, unchanged otherwise."]
    return lines


def tables(plants, results, budget, seconds, built, kinds):
    lines = [f"Generated by `python3 benchmarks/table.py` (budget {budget}) in {seconds:.0f} s "
             f"on {machine()}, with {built}."]
    lines += ["", "### The plants", ""] + plants_table(plants, results)
    lines += ["", "### The defaults: `ppctl compare PLANT`", ""]
    lines += defaults_table(plants, results, kinds)
    lines += ["", f"### The proposed law tuned: `ppctl tune PLANT --budget {budget} --seed 1`", ""]
    lines += tune_table(plants, results, budget)
    lines += ["", f"### Every law tuned: `ppctl compare PLANT --tune {budget}`", ""]
    lines += compare_table(plants, results, budget, kinds)
    return "\n".join(lines)


def bold_kept(cell):
    return f"**{cell}**" if cell == "kept" else cell


def machine():
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return f"{os.cpu_count()} cores ({cpu})"


def version(ppctl):
    """The binary's version, and the commit checked out when the run started (the binary's
    own build is the user's to match to it)."""
    done = subprocess.run([str(ppctl), "--version"], capture_output=True, text=True)
    text = done.stdout.strip()
    commit = subprocess.run(
        ["git", "-C", str(REPO), "rev-parse", "--short", "HEAD"], capture_output=True, text=True
    )
    if commit.returncode != 0:
        return f"`{text}`"
    dirty = subprocess.run(
        ["git", "-C", str(REPO), "status", "--porcelain", "--untracked-files=no"],
        capture_output=True,
        text=True,
    )
    changed = " with changes not yet committed" if dirty.stdout.strip() else ""
    return f"`{text}`, the repository at {commit.stdout.strip()}{changed}"


def write(doc, body):
    text = doc.read_text()
    if BEGIN not in text or END not in text:
        sys.exit(f"{doc}: no {BEGIN} … {END} markers to write between")
    head, rest = text.split(BEGIN, 1)
    _, tail = rest.split(END, 1)
    doc.write_text(f"{head}{BEGIN}\n{body}\n{END}{tail}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--budget", type=int, default=200, help="evaluations of each search (200)")
    ap.add_argument("--only", help="comma-separated plant names (file stems); default: all")
    ap.add_argument("--work", type=Path, default=REPO / "target" / "benchmark",
                    help="where the runs go (target/benchmark)")
    ap.add_argument("--doc", type=Path, default=REPO / "docs" / "benchmark.md",
                    help="the page to write into (docs/benchmark.md)")
    args = ap.parse_args()
    if args.budget < 1:
        sys.exit("--budget must be at least 1")
    ppctl = ppctl_bin()
    plants = [plant(f) for f in sorted(PLANTS.glob("*.toml")) + EXTRA]
    plants.sort(key=lambda p: (p["order"], p["name"]))
    if args.only:
        names = args.only.split(",")
        unknown = sorted(set(names) - {p["name"] for p in plants})
        if unknown:
            sys.exit(f"--only: no plant {', '.join(unknown)}")
        plants = [p for p in plants if p["name"] in names]
    build_fmus(plants)
    built = version(ppctl)
    start = time.monotonic()
    results = {}
    for p in plants:
        print(f"{p['name']} (n = {p['order']}) …", end=" ", flush=True)
        results[p["name"]] = measure(p, ppctl, args.work, args.budget)
        print(f"{sum(results[p['name']]['times'].values()):.1f} s", flush=True)
    seconds = time.monotonic() - start
    write(args.doc, tables(plants, results, args.budget, seconds, built, controller_kinds(ppctl)))
    print(f"wrote {args.doc} in {seconds:.0f} s")


if __name__ == "__main__":
    main()

"""Fig. 4b of the paper: the tracking error e(t) of the proposed method inside its funnel.

    python examples/python/fig4b.py [--out fig4b.png]

Runs scenarios/paper-proposed.toml (t_s = 15 s; the same run as `ppctl run`) and draws e(t)
between its bounds, with the final band (-0.05, 0.05) and the preset time marked.
"""

import argparse
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import ppctl  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[2]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="fig4b.png", help="the PNG to write")
    args = parser.parse_args()

    run = ppctl.run(ROOT / "scenarios" / "paper-proposed.toml")
    lo, up = run.final_band
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(run.t, run.upper, "r--", lw=1, label="upper bound")
    ax.plot(run.t, run.lower, "b--", lw=1, label="lower bound")
    ax.plot(run.t, run.e, "k", lw=1.2, label="e(t)")
    ax.axhline(up, color="0.6", lw=0.6)
    ax.axhline(lo, color="0.6", lw=0.6)
    ax.axvline(run.ts, color="0.6", ls=":", lw=0.8)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("e")
    ax.set_title(
        f"Fig. 4b: proposed method, t_s = {run.ts:g} s; "
        f"max |e| after t_s = {run.metrics['max_abs_error_after_ts']:.5f}"
    )
    ax.legend(loc="upper right")
    fig.tight_layout()
    fig.savefig(args.out, dpi=150)
    print(f"{run.outcome}: wrote {args.out}")


if __name__ == "__main__":
    main()

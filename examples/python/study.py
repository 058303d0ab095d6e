"""A small study and a comparison from Python, with pandas.

    python examples/python/study.py

1. The study studies/paper-ts-gain.toml (the proposed method over the preset time t_s and the
   gains k, 35 runs on every core; shortened here to 10 s of simulated time): where does the
   funnel hold, and what is the worst margin, by k?
2. ppctl compare on the paper's case with the proposed law and three baselines: the
   comparison.csv table.
"""

import pathlib

import ppctl

ROOT = pathlib.Path(__file__).resolve().parents[2]


def main() -> None:
    runs, summary = ppctl.study(
        ROOT / "studies" / "paper-ts-gain.toml", set={"simulation.duration": 10.0}
    )
    complete = runs["outcome"].isin(["kept", "left"])
    print(f"{len(runs)} runs, {int(complete.sum())} complete; funnel kept in "
          f"{summary['all']['funnel_kept']['count']} of {summary['all']['funnel_kept']['of']}")
    table = runs.groupby("controller.k")["min_funnel_margin"].min()
    print("smallest funnel margin by k:")
    print(table.to_string())

    df = ppctl.compare(
        ROOT / "scenarios" / "paper-proposed.toml",
        controllers=["proposed", "qiu", "pid", "smc"],
    )
    print(df[["rank", "controller", "outcome", "max_abs_error_after_ts",
              "control_total_variation", "peak_abs_u"]].to_string(index=False))


if __name__ == "__main__":
    main()

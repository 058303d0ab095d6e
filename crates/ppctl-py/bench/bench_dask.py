"""Runs per second of `ppctl.certify` on a Dask `LocalCluster` of worker processes against one
process, in one run of the script (alternated rounds, the median of each), so that the ratio
is taken on the same machine at the same time. Checks first that both give the same
certificate.

    python crates/ppctl-py/bench/bench_dask.py [--file certify/third-order.toml] [--rounds 3]
"""

import argparse
import pathlib
import statistics
import time

import ppctl
from dask.distributed import Client, LocalCluster

REPO = pathlib.Path(__file__).resolve().parents[3]


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--file", default=str(REPO / "certify" / "third-order.toml"))
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args()

    with LocalCluster(
        n_workers=args.workers, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster, Client(cluster) as client:
        one, _ = ppctl.certify(args.file, threads=args.workers)
        many, _ = ppctl.certify(args.file, client=client, threads=1)
        assert one == many, "the cluster's certificate differs from one process's"
        n = one["samples"]
        times = {"one process": [], "dask": []}
        for _ in range(args.rounds):
            start = time.perf_counter()
            ppctl.certify(args.file, threads=args.workers)
            times["one process"].append(time.perf_counter() - start)
            start = time.perf_counter()
            ppctl.certify(args.file, client=client, threads=1)
            times["dask"].append(time.perf_counter() - start)
    for what, ts in times.items():
        median = statistics.median(ts)
        print(f"{what}: {n} runs, median {median:.2f} s ({n / median:.1f} runs/s); rounds {ts}")
    ratio = statistics.median(times["one process"]) / statistics.median(times["dask"])
    print(f"dask against one process ({args.workers} threads): {ratio:.3f}")


if __name__ == "__main__":
    main()

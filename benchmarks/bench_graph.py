"""Time to load every catalogue robot and build its morphology graph.

Usage: python benchmarks/bench_graph.py [--repeats 5] [--sharing paper branch]

Each repeat loads every registered robot from its description (xacro expanded, URDF parsed) and
builds its graph under each sharing policy; the report gives the median per robot and in total.
"""

from __future__ import annotations

import argparse
import statistics
import time

import morphgnn
from morphgnn.registry import ROBOTS


def time_robot(name: str, sharing: list[str]) -> float:
    start = time.perf_counter()
    robot = morphgnn.load_robot(name)
    for policy in sharing:
        morphgnn.build_graph(robot, sharing=policy)
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--sharing", nargs="+", default=["paper", "branch"])
    args = parser.parse_args()
    names = ROBOTS.names()
    for name in names:  # warm-up: imports and registry loading are not part of the figure
        time_robot(name, args.sharing)
    per_robot = {name: [] for name in names}
    totals = []
    for _ in range(args.repeats):
        start = time.perf_counter()
        for name in names:
            per_robot[name].append(time_robot(name, args.sharing))
        totals.append(time.perf_counter() - start)
    print(f"| robot | median ms (load + {' + '.join(args.sharing)}) |")
    print("|---|---|")
    for name in names:
        print(f"| {name} | {1000 * statistics.median(per_robot[name]):.1f} |")
    print(f"\n{len(names)} robots: median total {statistics.median(totals):.3f} s "
          f"over {args.repeats} repeats (min {min(totals):.3f} s, max {max(totals):.3f} s)")


if __name__ == "__main__":
    main()

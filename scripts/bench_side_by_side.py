#!/usr/bin/env python3
"""Runs two builds of one Google Benchmark program side by side, in alternating order, and
prints each pair's ratio (new / base) of a counter and the median over the pairs.

On a shared, noisy machine a speed figure means something only against a baseline run in
the same minutes: this is how docs/benchmarks.md's ratios are measured.

  python3 scripts/bench_side_by_side.py BASE_BINARY NEW_BINARY \\
      --filter 'BM_RtiSolveTimesOverALap|BM_RtiGpSolveTimesOverALap' --pairs 6 \\
      --counter mean_ms --show max_ms driving_mean_ms rescues

A baseline build: git worktree add /tmp/base REV && cd /tmp/base && cmake --preset release
&& cmake --build build/release -j2 --target nmpc_bench.
"""
import argparse
import json
import statistics
import subprocess
import sys


def run(binary, benchmark_filter):
    """One run of `binary`: {benchmark name: {counter: value}}."""
    done = subprocess.run([binary, "--benchmark_filter=" + benchmark_filter,
                           "--benchmark_format=json"], capture_output=True, text=True)
    if done.returncode != 0:
        sys.exit(f"{binary}: exit {done.returncode}: {done.stderr.strip()[:300]}")
    return {b["name"]: b for b in json.loads(done.stdout)["benchmarks"]}


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("base")
    parser.add_argument("new")
    parser.add_argument("--filter", required=True, help="--benchmark_filter of both runs")
    parser.add_argument("--pairs", type=int, default=6)
    parser.add_argument("--counter", default="real_time", help="the counter compared")
    parser.add_argument("--show", nargs="*", default=[], help="counters printed as well")
    args = parser.parse_args()

    ratios, values = {}, {}
    for pair in range(args.pairs):
        order = ("base", "new") if pair % 2 == 0 else ("new", "base")
        runs = {which: run(getattr(args, which), args.filter) for which in order}
        for name, new in runs["new"].items():
            base = runs["base"].get(name)
            if base is None or args.counter not in new or not base.get(args.counter):
                continue
            ratio = new[args.counter] / base[args.counter]
            ratios.setdefault(name, []).append(ratio)
            values.setdefault(name, []).append((base[args.counter], new[args.counter]))
            extra = " ".join(f"{c} {base.get(c, float('nan')):.4g} / {new.get(c, float('nan')):.4g}"
                             for c in args.show)
            print(f"pair {pair} {name}: {args.counter} base {base[args.counter]:.4g} "
                  f"new {new[args.counter]:.4g} ratio {ratio:.3f}  {extra}", flush=True)
    for name, r in ratios.items():
        base_median = statistics.median(b for b, _ in values[name])
        new_median = statistics.median(n for _, n in values[name])
        print(f"{name}: median ratio {statistics.median(r):.3f} ({min(r):.3f}-{max(r):.3f}), "
              f"median {args.counter} base {base_median:.4g} new {new_median:.4g}")


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""The figure of a learning run (kart learn): per round, the LbNMPC's flying lap beside the
nominal and the informed NMPC's on the same plant, and its largest track violation, with the
coverage (the share of its plans' nodes where the GP has data).

Usage: learning.py --table DIR/rounds.csv --out DIR/rounds.png [--title TEXT]
Bad input is one line on stderr and exit status 2.
"""
import argparse
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def fail(message):
    print(f"kart learn figure: error: {message}", file=sys.stderr)
    sys.exit(2)


def number(text):
    try:
        return float(text)
    except (TypeError, ValueError):
        return None


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--table", required=True)
    parser.add_argument("--out", required=True)
    parser.add_argument("--title", default="")
    args = parser.parse_args()
    try:
        with open(args.table, newline="") as file:
            rows = list(csv.DictReader(file))
    except OSError as e:
        fail(f"{args.table}: {e.strerror}")
    needed = ["round", "flying_lap_s", "laps_completed", "laps_requested", "max_violation_m",
              "coverage", "nominal_flying_lap_s", "informed_flying_lap_s"]
    if not rows:
        fail(f"{args.table}: no rounds")
    for key in needed:
        if key not in rows[0]:
            fail(f"{args.table}: column {key} missing")

    rounds = [int(r["round"]) for r in rows]
    figure, (lap_axes, violation_axes) = plt.subplots(1, 2, figsize=(11, 4.2))
    complete = [r for r in rows if r["laps_completed"] == r["laps_requested"]]
    partial = [r for r in rows if r["laps_completed"] != r["laps_requested"]]
    lap_axes.plot([int(r["round"]) for r in complete], [number(r["flying_lap_s"]) for r in complete],
                  "o-", label="LbNMPC (all laps raced)")
    if partial:
        lap_axes.plot([int(r["round"]) for r in partial],
                      [number(r["flying_lap_s"]) or float("nan") for r in partial], "x",
                      color="tab:red", markersize=9, label="LbNMPC (race not finished)")
    for key, style, label in (("nominal_flying_lap_s", "--", "nominal NMPC"),
                              ("informed_flying_lap_s", ":", "informed NMPC")):
        value = number(rows[0][key])
        if value:
            lap_axes.axhline(value, linestyle=style, color="grey" if style == "--" else "black",
                             label=label)
    lap_axes.set_xlabel("round")
    lap_axes.set_ylabel("flying-lap mean [s]")
    lap_axes.set_xticks(rounds)
    lap_axes.legend()
    lap_axes.grid(alpha=0.3)

    violations = [number(r["max_violation_m"]) or 0.0 for r in rows]
    violation_axes.bar(rounds, violations, color="tab:red", alpha=0.7,
                       label="max track violation [m]")
    violation_axes.set_ylim(0.0, max(0.05, 1.2 * max(violations)))
    violation_axes.set_xlabel("round")
    violation_axes.set_ylabel("max track violation [m]")
    violation_axes.set_xticks(rounds)
    coverage_axes = violation_axes.twinx()
    coverage_axes.plot(rounds, [number(r["coverage"]) for r in rows], "s-", color="tab:green",
                       label="coverage")
    coverage_axes.set_ylabel("coverage (plan nodes where the GP has data)")
    coverage_axes.set_ylim(0.0, 1.05)
    violation_axes.grid(alpha=0.3)
    handles = violation_axes.get_legend_handles_labels()
    more = coverage_axes.get_legend_handles_labels()
    violation_axes.legend(handles[0] + more[0], handles[1] + more[1], loc="upper right")
    if args.title:
        figure.suptitle(args.title)
    figure.tight_layout()
    temporary = args.out + ".tmp.png"
    figure.savefig(temporary, dpi=120)
    os.replace(temporary, args.out)


if __name__ == "__main__":
    main()

#!/usr/bin/env python3
"""Figures of a campaign (kart campaign): for each swept setting, the flying-lap mean and the
solve time (mean, and p99 dashed) against it, one line per combination of the sweep's other
settings (and per case, for a sweep key).

Usage: campaign.py --table DIR/table.csv --out DIR/figures --keys KEY... --sweep-keys KEY...
Bad input is one line on stderr and exit status 2.
"""
import argparse
import csv
import os
import re
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def fail(message):
    print(f"kart campaign figures: error: {message}", file=sys.stderr)
    sys.exit(2)


def number(text):
    try:
        return float(text)
    except ValueError:
        return None


def save(figure, path):
    """Writes the PNG to a temporary file beside `path`, then renames it."""
    temporary = path + ".tmp.png"
    figure.savefig(temporary, dpi=120)
    os.replace(temporary, path)
    plt.close(figure)


def together(rows, a, b):
    """Whether settings a and b move in step: each value of one comes with one of the other."""
    pairs = {(row[a], row[b]) for row in rows}
    return len(pairs) == len({row[a] for row in rows}) == len({row[b] for row in rows})


def figure_of(rows, key, others, out_dir):
    values = []
    for row in rows:
        if row[key] not in values:
            values.append(row[key])
    numeric = all(number(v) is not None for v in values)
    position = {v: (number(v) if numeric else i) for i, v in enumerate(values)}
    groups = {}
    for row in rows:
        groups.setdefault(tuple(row[k] for k in others), []).append(row)
    figure, (lap_axes, solve_axes) = plt.subplots(1, 2, figsize=(11, 4.2))
    for group, members in groups.items():
        label = ", ".join(f"{k}={v}" for k, v in zip(others, group)) or None
        members = sorted(members, key=lambda r: position[r[key]])
        done = [r for r in members if r["status"] == "ok" and number(r["flying_lap_mean_s"])]
        xs = [position[r[key]] for r in done]
        (line,) = lap_axes.plot(xs, [number(r["flying_lap_mean_s"]) for r in done], "o-",
                                label=label)
        timed = [r for r in members if r["status"] == "ok" and number(r["solve_ms_mean"])]
        xt = [position[r[key]] for r in timed]
        solve_axes.plot(xt, [number(r["solve_ms_mean"]) for r in timed], "o-",
                        color=line.get_color(), label=label)
        solve_axes.plot(xt, [number(r["solve_ms_p99"]) for r in timed], "--",
                        color=line.get_color())
        failed = [r for r in members if r["status"] != "ok" or not number(r["flying_lap_mean_s"])]
        for r in failed:
            lap_axes.axvline(position[r[key]], color=line.get_color(), alpha=0.3, linestyle=":")
    for axes, ylabel in ((lap_axes, "flying-lap mean [s]"), (solve_axes, "solve time [ms]")):
        axes.set_xlabel(key)
        axes.set_ylabel(ylabel)
        axes.grid(alpha=0.3)
        if not numeric:
            axes.set_xticks(range(len(values)))
            axes.set_xticklabels(values, rotation=20, fontsize=8)
    solve_axes.set_yscale("log")
    solve_axes.set_title("mean (solid), p99 (dashed)", fontsize=9)
    lap_axes.set_title("dotted: a run without a lap", fontsize=9)
    if len(groups) > 1:
        lap_axes.legend(fontsize=7)
    figure.tight_layout()
    name = re.sub(r"[^A-Za-z0-9_.-]", "_", key)
    save(figure, os.path.join(out_dir, f"{name}.png"))
    return name


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--table", required=True)
    parser.add_argument("--out", required=True)
    parser.add_argument("--keys", nargs="*", default=[], help="every swept key")
    parser.add_argument("--sweep-keys", nargs="*", default=[], help="those of the sweep's product")
    args = parser.parse_args()
    try:
        with open(args.table, newline="") as file:
            rows = list(csv.DictReader(file))
    except OSError as error:
        fail(f"{args.table}: {error.strerror}")
    if not rows:
        fail(f"{args.table}: no runs")
    variables = (["name"] if "name" in rows[0] else []) + args.keys
    for column in variables + ["status", "flying_lap_mean_s", "solve_ms_mean", "solve_ms_p99"]:
        if column not in rows[0]:
            fail(f"{args.table}: {column}: no such column")
    os.makedirs(args.out, exist_ok=True)
    varying = [k for k in variables if len({row[k] for row in rows}) > 1]
    # Lines are split by the sweep's keys (and by the case, when a sweep key is on the x
    # axis): a case's own settings name points, not lines.
    splitters = [k for k in varying if k in args.sweep_keys]
    drawn, drawn_keys = [], []
    for key in varying:
        # A setting that moves in step with one already drawn (a case's name and the values
        # it sets) gets no figure of its own.
        if any(together(rows, key, k) for k in drawn_keys):
            continue
        candidates = splitters + (["name"] if key in args.sweep_keys and "name" in varying else [])
        others = []
        for k in candidates:
            if k != key and not together(rows, key, k) and not any(together(rows, k, o) for o in others):
                others.append(k)
        drawn.append(figure_of(rows, key, others, args.out))
        drawn_keys.append(key)
    print(f"campaign figures: {len(drawn)} -> {args.out}/" +
          (" (" + ", ".join(f"{d}.png" for d in drawn) + ")" if drawn else
           " (no setting takes two values)"))


if __name__ == "__main__":
    main()

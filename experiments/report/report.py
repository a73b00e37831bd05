#!/usr/bin/env python3
"""The figures and tables of race runs (and of a GP training), run by `kart report`.

Usage: report.py --out DIR --runs RUN... [--labels L...] [--corner S0 S1]
                 [--model MODEL.json --data DATA.csv --kart-exe KART]

Reads each run directory `kart race --out` wrote (log.csv, sim_log.csv, summary.json,
track.csv, race_config.yaml, kart.yaml) and writes into DIR:
  xy.png         the driven lines over the track (the last completed lap of each run)
  vx.png         vx over s; sideslip.png: atan2(vy, vx) over s; controls.png: the commands
  gg.png         the gg-diagram (lateral against longitudinal acceleration)
  corner.png     e_y with its shrunk bounds, and the plan's slack eta, through a corner
  gp_fit.png     (with --model and --data) both accelerations against the data, SoD and NN
  runs.md/.csv   laps, lap times, violation, one-step RMSE and solve times per run
  laps.png/.md   lap time and one-step RMSE lap by lap (runs whose summary has `laps`);
                 where the plant changed, laps.md adds what learning removed of its error
Exit status 2 on bad input, with one line naming the file and what is wrong.
"""
import argparse
import csv
import json
import math
import os
import subprocess
import sys
import tempfile

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np
    import yaml
except ImportError as missing:
    print(f"kart: error: {sys.executable}: {missing.name} is missing "
          "(apt-get install python3-matplotlib python3-numpy python3-yaml)", file=sys.stderr)
    sys.exit(2)


class BadInput(Exception):
    """A file or argument the report cannot use."""


def read_csv(path, columns):
    """The named numeric columns of a CSV file as arrays."""
    if not os.path.exists(path):
        raise BadInput(f"{path}: missing (not a race run?)")
    with open(path, newline="") as f:
        lines = [line for line in f if line.strip()]
    header_line = lines[0].lstrip("#").strip()
    header = [h.strip() for h in header_line.split(",")]
    index = {}
    for name in columns:
        if name not in header:
            raise BadInput(f"{path}: {name}: no such column")
        index[name] = header.index(name)
    values = {name: [] for name in columns}
    for number, line in enumerate(lines[1:], start=2):
        fields = line.rstrip("\n").split(",")
        for name in columns:
            text = fields[index[name]].strip()
            try:
                values[name].append(float(text) if text else math.nan)
            except ValueError:
                raise BadInput(f"{path}:{number}: {name}: '{text}' is not a number") from None
    return {name: np.array(v) for name, v in values.items()}


def read_json(path):
    if not os.path.exists(path):
        raise BadInput(f"{path}: missing (not a race run?)")
    try:
        with open(path) as f:
            return json.load(f)
    except json.JSONDecodeError as e:
        raise BadInput(f"{path}:{e.lineno}: not JSON ({e.msg})") from None


class Track:
    """Centre line, widths and arc length from a track file."""

    def __init__(self, path):
        t = read_csv(path, ["x_m", "y_m", "w_tr_right_m", "w_tr_left_m"])
        self.x, self.y = t["x_m"], t["y_m"]
        self.right, self.left = t["w_tr_right_m"], t["w_tr_left_m"]
        dx = np.diff(np.append(self.x, self.x[0]))
        dy = np.diff(np.append(self.y, self.y[0]))
        self.s = np.concatenate([[0.0], np.cumsum(np.hypot(dx, dy))[:-1]])
        self.length = float(np.sum(np.hypot(dx, dy)))
        heading = np.arctan2(dy, dx)
        self.nx, self.ny = -np.sin(heading), np.cos(heading)

    def edges(self):
        closed = lambda a: np.append(a, a[0])  # noqa: E731
        left = (closed(self.x + self.left * self.nx), closed(self.y + self.left * self.ny))
        right = (closed(self.x - self.right * self.nx), closed(self.y - self.right * self.ny))
        return left, right

    def widths_at(self, s):
        s = np.mod(s, self.length)
        xs = np.append(self.s, self.length)
        return (np.interp(s, xs, np.append(self.left, self.left[0])),
                np.interp(s, xs, np.append(self.right, self.right[0])))


class Run:
    """One race run directory."""

    def __init__(self, directory, label):
        self.dir = directory
        self.summary = read_json(os.path.join(directory, "summary.json"))
        for key in ("track", "controller", "laps_completed", "lap_times_s"):
            if key not in self.summary:
                raise BadInput(f"{os.path.join(directory, 'summary.json')}: {key}: missing")
        solver = self.summary.get("solver", "")
        mode = self.summary.get("gp_mode", "")
        if mode and self.summary.get("gp_prior") == "nominal":
            mode += ", grey box"
        default = self.summary["controller"] + (f" ({mode})" if mode else "") + (
            f", {solver}" if solver else "")
        self.label = label or default
        self.track = Track(os.path.join(directory, "track.csv"))
        self.log = read_csv(os.path.join(directory, "log.csv"),
                            ["t", "s", "e_y", "vx", "vy", "ax", "ay", "progress_m", "acc_cmd",
                             "beta_cmd", "tv_cmd", "max_slack_m", "solve_ms"])
        self.sim = read_csv(os.path.join(directory, "sim_log.csv"),
                            ["t", "true_x", "true_y"])
        config_path = os.path.join(directory, "race_config.yaml")
        kart_path = os.path.join(directory, "kart.yaml")
        for path in (config_path, kart_path):
            if not os.path.exists(path):
                raise BadInput(f"{path}: missing (not a race run?)")
        with open(config_path) as f:
            config = yaml.safe_load(f) or {}
        with open(kart_path) as f:
            kart = yaml.safe_load(f) or {}
        self.margin = float(config.get("ocp", {}).get("bounds", {}).get("track_margin_m", 0.5))
        self.half_width = float(kart.get("chassis", {}).get("half_width_m", 0.65))

    def lap_window(self):
        """(t0, t1) of the last completed lap, or the whole run if none completed."""
        p, t = self.log["progress_m"], self.log["t"]
        laps = int(self.summary["laps_completed"])
        if laps < 1:
            return t[0], t[-1]
        length = self.track.length
        start = np.searchsorted(p, (laps - 1) * length)
        end = np.searchsorted(p, laps * length)
        return t[min(start, len(t) - 1)], t[min(end, len(t) - 1)]

    def lap_mask(self, times):
        t0, t1 = self.lap_window()
        return (times >= t0) & (times <= t1)


def figure(path, draw, size=(8, 4.5)):
    fig, ax = plt.subplots(figsize=size)
    draw(fig, ax)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


def over_s(runs, out, name, quantity, ylabel, title):
    def draw(fig, ax):
        for r in runs:
            m = r.lap_mask(r.log["t"])
            ax.plot(r.log["s"][m], quantity(r)[m], label=r.label, lw=1.2)
        ax.set_xlabel("s (centre-line arc length) [m]")
        ax.set_ylabel(ylabel)
        ax.set_title(title)
        ax.grid(alpha=0.3)
        ax.legend()
    figure(os.path.join(out, name), draw)


def report_runs(runs, out, corner):
    track = runs[0].track

    def xy(fig, ax):
        (lx, ly), (rx, ry) = track.edges()
        ax.plot(lx, ly, color="0.3", lw=1)
        ax.plot(rx, ry, color="0.3", lw=1)
        for r in runs:
            m = r.lap_mask(r.sim["t"])
            ax.plot(r.sim["true_x"][m], r.sim["true_y"][m], label=r.label, lw=1.2)
        ax.set_aspect("equal")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_title(f"Driven lines on {runs[0].summary['track']} (last completed lap)")
        ax.legend(loc="best")
    figure(os.path.join(out, "xy.png"), xy, size=(8, 6))

    over_s(runs, out, "vx.png", lambda r: r.log["vx"], "vx [m/s]", "Forward speed")
    over_s(runs, out, "sideslip.png",
           lambda r: np.degrees(np.arctan2(r.log["vy"], np.maximum(r.log["vx"], 0.1))),
           "sideslip atan2(vy, vx) [deg]", "Sideslip")

    fig, axes = plt.subplots(3, 1, figsize=(8, 7), sharex=True)
    for r in runs:
        m = r.lap_mask(r.log["t"])
        for ax, key in zip(axes, ("acc_cmd", "beta_cmd", "tv_cmd")):
            ax.plot(r.log["s"][m], r.log[key][m], label=r.label, lw=1.0)
    for ax, ylabel in zip(axes, ("acc_cmd [m/s^2]", "steering beta [rad]", "tv [m/s^2]")):
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
    axes[0].set_title("Commands")
    axes[0].legend()
    axes[-1].set_xlabel("s [m]")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "controls.png"), dpi=130)
    plt.close(fig)

    def gg(fig, ax):
        for r in runs:
            m = r.lap_mask(r.log["t"])
            ax.scatter(r.log["ay"][m] / 9.81, r.log["ax"][m] / 9.81, s=4, label=r.label, alpha=0.6)
        a = np.linspace(0, 2 * np.pi, 200)
        ax.plot(np.cos(a), np.sin(a), color="0.5", lw=0.8, ls="--", label="1 g")
        ax.set_aspect("equal")
        ax.set_xlabel("lateral acceleration ay [g]")
        ax.set_ylabel("longitudinal acceleration ax [g]")
        ax.set_title("gg-diagram")
        ax.grid(alpha=0.3)
        ax.legend(loc="lower right")
    figure(os.path.join(out, "gg.png"), gg, size=(6, 6))

    s0, s1 = corner if corner else corner_of(track)
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    first = True
    for r in runs:
        m = r.lap_mask(r.log["t"]) & (r.log["s"] >= s0) & (r.log["s"] <= s1)
        s = r.log["s"][m]
        if first and len(s):
            left, right = track.widths_at(s)
            shrink = r.half_width + r.margin
            a1.plot(s, left - shrink, color="k", ls="--", lw=1, label="shrunk bounds")
            a1.plot(s, -(right - shrink), color="k", ls="--", lw=1)
            a1.plot(s, left, color="0.5", lw=1, label="track edges")
            a1.plot(s, -right, color="0.5", lw=1)
            first = False
        a1.plot(s, r.log["e_y"][m], label=r.label, lw=1.2)
        a2.plot(s, r.log["max_slack_m"][m], label=r.label, lw=1.2)
    a1.set_ylabel("e_y (left positive) [m]")
    a1.set_title(f"Through the corner at s = {s0:.0f}-{s1:.0f} m")
    a1.grid(alpha=0.3)
    a1.legend(fontsize=8)
    a2.set_ylabel("plan's largest slack |eta| [m]")
    a2.set_xlabel("s [m]")
    a2.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "corner.png"), dpi=130)
    plt.close(fig)


def per_lap(runs, out):
    """laps.png: each run's lap times and one-step RMSE lap by lap (the summary's `laps`),
    with the laps where the plant changed marked; laps.md the same as a table."""
    runs = [r for r in runs if r.summary.get("laps")]
    if not runs:
        return
    fig, (a1, a2, a3) = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
    for r in runs:
        laps = r.summary["laps"]
        done = [l for l in laps if l["time_s"] > 0]
        a1.plot([l["lap"] for l in done], [l["time_s"] for l in done], marker="o", label=r.label)
        n = [l["lap"] for l in laps]
        a2.plot(n, [l["one_step_rmse"]["vy"] for l in laps], marker="o", label=r.label)
        a3.plot(n, [l["one_step_rmse"]["yaw_rate"] for l in laps], marker="o", label=r.label)
    switches = runs[0].summary.get("plant_switches", [])
    for l in runs[0].summary["laps"]:
        if any(w["phase"] == l["plant_phase"] for w in switches) and l["plant_phase"] > 0:
            for ax in (a1, a2, a3):
                ax.axvline(l["lap"] - 0.5, color="0.5", ls="--", lw=0.8)
            break
    a1.set_ylabel("lap time [s]")
    a1.set_title("Lap by lap (dashed: the plant changes)")
    a2.set_ylabel("one-step RMSE vy [m/s]")
    a3.set_ylabel("one-step RMSE yaw rate [rad/s]")
    a3.set_xlabel("lap")
    for ax in (a1, a2, a3):
        ax.grid(alpha=0.3)
    a1.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "laps.png"), dpi=130)
    plt.close(fig)
    count = max(len(r.summary["laps"]) for r in runs)
    header = ["run"] + [f"lap {i + 1}: time [s], RMSE vy, yaw rate" for i in range(count)]
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for r in runs:
        cells = [r.label]
        for l in r.summary["laps"]:
            rmse = l["one_step_rmse"]
            time = f"{l['time_s']:.2f}" if l["time_s"] > 0 else "-"
            cells.append(f"{time}, {rmse['vy']:.4f}, {rmse['yaw_rate']:.4f}")
        cells += [""] * (count + 1 - len(cells))
        lines.append("| " + " | ".join(cells) + " |")
    lines += learning_table(runs)
    with open(os.path.join(out, "laps.md.tmp"), "w") as f:
        f.write("\n".join(lines) + "\n")
    os.replace(os.path.join(out, "laps.md.tmp"), os.path.join(out, "laps.md"))


def pooled_rmse(laps, output):
    """The one-step RMSE of `output` over several laps, each weighted by its predictions."""
    count = sum(l["one_step_rmse"]["predictions"] for l in laps)
    if count == 0:
        return math.nan
    return math.sqrt(sum(l["one_step_rmse"][output] ** 2 * l["one_step_rmse"]["predictions"]
                         for l in laps) / count)


def learning_table(runs):
    """What learning removed of a plant change's error: for each run whose plant changed,
    the one-step RMSE of its first lap on the last plant (the first lap that ends on it) and
    of its laps from two after that one on, that over the first lap's, and that over the
    first lap's of the fixed GP beside it (the first run of the GP controller that does not
    learn and has the same prior): the error the change caused before any learning. Empty
    when no run's plant changed or none drove three laps past the change."""
    def split(run):
        laps = run.summary["laps"]
        last = laps[-1]["plant_phase"] if laps else 0
        first = next((i for i, l in enumerate(laps) if l["plant_phase"] == last), None)
        if last == 0 or first is None or len(laps) < first + 3:
            return None
        return laps[first], laps[first + 2:]

    fixed = [r for r in runs if r.summary["controller"] == "gp" and not r.summary.get("online")]
    rows = []
    for r in runs:
        parts = split(r)
        if parts is None:
            continue
        first, late = parts
        base = next((f for f in fixed if f.summary.get("gp_prior") == r.summary.get("gp_prior")
                     and split(f) is not None), None)
        cells = [r.label]
        for output in ("vy", "yaw_rate"):
            before, after = first["one_step_rmse"][output], pooled_rmse(late, output)
            against = "-"
            if base is not None:
                against = f"{after / split(base)[0]['one_step_rmse'][output]:.2f}"
            cells += [f"{before:.4f}", f"{after:.4f}", f"{after / before:.2f}", against]
        rows.append((first["lap"], late[0]["lap"], late[-1]["lap"], cells))
    if not rows:
        return []
    header = ["run"]
    for output in ("vy", "yaw rate"):
        header += [f"{output}: first lap on the new plant", "the laps from two after it",
                   "their ratio", "ratio to the fixed GP's first lap"]
    laps = "; ".join(f"{r[3][0]}: lap {r[0]}, then laps {r[1]}-{r[2]}" for r in rows)
    table = ["", f"One-step RMSE after the plant's last change ({laps}):", "",
             "| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    table += ["| " + " | ".join(r[3]) + " |" for r in rows]
    return table


def corner_of(track):
    """The tightest corner: 15 m either side of the largest curvature."""
    x, y = np.append(track.x, track.x[:2]), np.append(track.y, track.y[:2])
    heading = np.unwrap(np.arctan2(np.diff(y), np.diff(x)))
    ds = np.hypot(np.diff(x), np.diff(y))
    curvature = np.abs(np.diff(heading)) / np.maximum(ds[1:], 1e-9)
    s = track.s[int(np.argmax(curvature[: len(track.s)]))]
    return max(0.0, s - 15.0), min(track.length, s + 15.0)


def tables(runs, out):
    rows = []
    for r in runs:
        s = r.summary
        laps = s["lap_times_s"]
        flying = laps[1:] if len(laps) > 1 else laps
        rmse = s.get("one_step_rmse", {})
        solve = s.get("solve_ms", {})
        rows.append({
            "run": r.dir, "label": r.label,
            "laps": f"{s['laps_completed']}/{s.get('laps_requested', '?')}",
            "lap_times_s": " ".join(f"{t:.2f}" for t in laps),
            "flying_mean_s": f"{np.mean(flying):.2f}" if flying else "-",
            "max_violation_m": f"{s.get('max_track_violation_m', math.nan):.3f}",
            "rmse_vy": f"{rmse.get('vy', math.nan):.4f}",
            "rmse_yaw_rate": f"{rmse.get('yaw_rate', math.nan):.4f}",
            "solve_mean_ms": f"{solve.get('mean', math.nan):.2f}",
            "solve_p99_ms": f"{solve.get('p99', math.nan):.2f}",
            "solve_max_ms": f"{solve.get('max', math.nan):.2f}",
        })
    keys = list(rows[0].keys())
    with open(os.path.join(out, "runs.csv.tmp"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys)
        w.writeheader()
        w.writerows(rows)
    os.replace(os.path.join(out, "runs.csv.tmp"), os.path.join(out, "runs.csv"))
    header = ["run", "laps", "lap times [s]", "flying mean [s]", "max violation [m]",
              "one-step RMSE vy [m/s]", "yaw rate [rad/s]", "solve mean / p99 / max [ms]"]
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for r in rows:
        lines.append(f"| {r['label']} | {r['laps']} | {r['lap_times_s']} | {r['flying_mean_s']} | "
                     f"{r['max_violation_m']} | {r['rmse_vy']} | {r['rmse_yaw_rate']} | "
                     f"{r['solve_mean_ms']} / {r['solve_p99_ms']} / {r['solve_max_ms']} |")
    with open(os.path.join(out, "runs.md.tmp"), "w") as f:
        f.write("\n".join(lines) + "\n")
    os.replace(os.path.join(out, "runs.md.tmp"), os.path.join(out, "runs.md"))


def gp_fit(model, data, kart, out):
    """Both accelerations of a data set against the model's SoD and NN predictions (mean
    and two standard deviations), over the first 30 s of the set, as the paper's figure."""
    d = read_csv(data, ["t", "dvy", "dyaw_rate"])
    predictions = {}
    with tempfile.TemporaryDirectory() as tmp:
        for mode in ("sod", "nn"):
            path = os.path.join(tmp, f"{mode}.csv")
            done = subprocess.run([kart, "gp", "predict", "--model", model, "--inputs", data,
                                   "--out", path, "--mode", mode], capture_output=True, text=True)
            if done.returncode != 0:
                raise BadInput(done.stderr.strip() or f"gp predict failed ({mode})")
            predictions[mode] = read_csv(path, ["dvy_mean", "dvy_std", "dyaw_rate_mean",
                                               "dyaw_rate_std"])
    t = d["t"] - d["t"][0]
    m = t <= 30.0
    fig, axes = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    for ax, key, unit in zip(axes, ("dvy", "dyaw_rate"), ("m/s^2", "rad/s^2")):
        ax.plot(t[m], d[key][m], color="k", lw=0.8, label="data (smoothed)")
        for mode, colour in (("sod", "C0"), ("nn", "C1")):
            mean = predictions[mode][f"{key}_mean"][m]
            std = predictions[mode][f"{key}_std"][m]
            ax.plot(t[m], mean, color=colour, lw=1.0, label=f"GP {mode.upper()}")
            ax.fill_between(t[m], mean - 2 * std, mean + 2 * std, color=colour, alpha=0.15)
        ax.set_ylabel(f"{key} [{unit}]")
        ax.grid(alpha=0.3)
    axes[0].set_title(f"GP fit on {os.path.basename(data)} (mean +- 2 std)")
    axes[0].legend(fontsize=8, ncol=3)
    axes[-1].set_xlabel("time from the set's start [s]")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "gp_fit.png"), dpi=130)
    plt.close(fig)


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", required=True)
    parser.add_argument("--runs", nargs="+", required=True)
    parser.add_argument("--labels", nargs="*", default=[])
    parser.add_argument("--corner", nargs=2, type=float, metavar=("S0", "S1"))
    parser.add_argument("--model")
    parser.add_argument("--data")
    parser.add_argument("--kart-exe")
    parser.add_argument("--shown-out", help="the directory named in messages (default --out)")
    args = parser.parse_args(argv)
    if args.labels and len(args.labels) != len(args.runs):
        raise BadInput("--labels: give one label per run")
    if bool(args.model) != bool(args.data):
        raise BadInput("--model and --data go together")
    os.makedirs(args.out, exist_ok=True)
    runs = [Run(d, args.labels[i] if args.labels else "") for i, d in enumerate(args.runs)]
    report_runs(runs, args.out, args.corner)
    tables(runs, args.out)
    per_lap(runs, args.out)
    written = ["xy.png", "vx.png", "sideslip.png", "controls.png", "gg.png", "corner.png",
               "runs.md", "runs.csv"]
    if any(r.summary.get("laps") for r in runs):
        written += ["laps.png", "laps.md"]
    if args.model:
        gp_fit(args.model, args.data, args.kart_exe or "kart", args.out)
        written.append("gp_fit.png")
    print(f"report: {len(runs)} runs -> {args.shown_out or args.out}/ ({', '.join(written)})")
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main(sys.argv[1:]))
    except BadInput as e:
        print(f"kart: error: {e}", file=sys.stderr)
        sys.exit(2)
    except OSError as e:  # a full disk, an unreadable file: one line, not a traceback
        where = f"{e.filename}: " if e.filename else ""
        print(f"kart: error: {where}{e.strerror or e}", file=sys.stderr)
        sys.exit(2)

#!/usr/bin/env python3
"""Writes the project's own track files (tracks/*.csv) from a turtle description.

Each track is a list of segments driven counter-clockwise overall: straights of a given
length and circular arcs (radius, turn angle; positive angles turn left). The lengths of
up to three straights are left open and solved for, so that the loop closes (and, with a
third unknown, has the requested length). Points are written every STEP metres in the
racetrack-database format `# x_m,y_m,w_tr_right_m,w_tr_left_m`.

Run from the project root: python3 tracks/design/design_tracks.py
Pure Python (no numpy), so it runs anywhere; the CSV files it writes are committed.
"""

import math
import os

STEP = 1.0  # point spacing [m]

# indoor180: after the paper's description of its 180 m indoor track (Sec. exp): a bottom
# straight, two U-turns (a serpentine), a top-right corner, a top straight, a top-left
# corner, a left side and a fast bottom-left bend back onto the bottom straight.
INDOOR180 = dict(
    name="indoor180", width=5.0, length=180.0,
    segments=[
        ("S", "a"),          # bottom straight (start line at its beginning)
        ("A", 4.6, 180),     # first U-turn (left)
        ("S", 5.0),
        ("A", 4.6, -180),    # second U-turn (right)
        ("S", 4.0),
        ("A", 6.5, 90),      # top-right corner, in two parts
        ("S", 3.0),
        ("A", 6.5, 90),
        ("S", "b"),          # top straight
        ("A", 7.5, 45),      # top-left corner, double apex
        ("S", 4.0),
        ("A", 6.0, 45),
        ("S", "d"),          # left side
        ("A", 12.0, 90),     # fast bottom-left bend
    ])

# technical: tight and technical, 4 m wide: hairpins, a chicane, short straights.
TECHNICAL = dict(
    name="technical", width=4.0, length=200.0,
    segments=[
        ("S", "a"),          # start straight
        ("A", 5.0, 90),
        ("S", 5.0),
        ("A", 4.5, -60),     # chicane
        ("A", 4.5, 60),
        ("S", 4.0),
        ("A", 4.5, 180),     # hairpin
        ("S", 6.0),
        ("A", 5.0, -90),
        ("S", "b"),
        ("A", 4.0, -90),     # tight right
        ("S", 6.0),
        ("A", 4.5, 180),     # hairpin
        ("S", "d"),
        ("A", 4.5, -45),     # chicane
        ("A", 4.5, 45),
        ("S", 4.0),
        ("A", 4.5, 90),      # onto the start straight
    ])

# flowing: fast and flowing, 6 m wide: long sweepers, a kink, esses, a back straight.
FLOWING = dict(
    name="flowing", width=6.0, length=None,
    segments=[
        ("S", "a"),          # main straight
        ("A", 30.0, 100),    # long sweeper
        ("S", 20.0),
        ("A", 40.0, -30),    # kink
        ("A", 25.0, 110),
        ("S", 50.0),         # back straight
        ("A", 35.0, 60),     # esses
        ("S", "d"),
        ("A", 30.0, -30),
        ("A", 20.0, 150),    # long final corner onto the main straight
    ])


def drive(segments, lengths):
    """Points every STEP m along the segments; returns the points and the end pose."""
    x = y = heading = 0.0
    points = [(x, y)]
    total = 0.0
    for segment in segments:
        if segment[0] == "S":
            length = lengths.get(segment[1], segment[1])
            n = max(1, round(length / STEP))
            for i in range(1, n + 1):
                points.append((x + math.cos(heading) * length * i / n,
                               y + math.sin(heading) * length * i / n))
            x += math.cos(heading) * length
            y += math.sin(heading) * length
        else:
            _, radius, angle = segment
            turn = math.radians(angle)
            length = radius * abs(turn)
            side = 1.0 if turn > 0 else -1.0
            cx = x - side * radius * math.sin(heading)
            cy = y + side * radius * math.cos(heading)
            n = max(1, round(length / STEP))
            for i in range(1, n + 1):
                h = heading + turn * i / n
                points.append((cx + side * radius * math.sin(h), cy - side * radius * math.cos(h)))
            heading += turn
            x, y = points[-1]
        total += length
    return points, (x, y, heading), total


def solve(track):
    """Lengths of the open straights that close the loop (and set the length)."""
    unknowns = [s[1] for s in track["segments"] if s[0] == "S" and isinstance(s[1], str)]
    base = {u: 0.0 for u in unknowns}
    _, (x0, y0, _), l0 = drive(track["segments"], base)
    columns = []
    for u in unknowns:
        trial = dict(base)
        trial[u] = 1.0
        _, (x1, y1, _), l1 = drive(track["segments"], trial)
        columns.append((x1 - x0, y1 - y0, l1 - l0))
    rows = [[c[0] for c in columns], [c[1] for c in columns]]
    rhs = [-x0, -y0]
    if track["length"] is not None:
        rows.append([c[2] for c in columns])
        rhs.append(track["length"] - l0)
    if len(rows) != len(unknowns):
        raise SystemExit(f"{track['name']}: {len(unknowns)} open straights for {len(rows)} equations")
    values = gauss(rows, rhs)
    lengths = dict(zip(unknowns, values))
    for u, v in lengths.items():
        if v <= 0.5:
            raise SystemExit(f"{track['name']}: straight {u} would be {v:.2f} m")
    return lengths


def gauss(a, b):
    n = len(b)
    m = [row[:] + [b[i]] for i, row in enumerate(a)]
    for c in range(n):
        p = max(range(c, n), key=lambda r: abs(m[r][c]))
        m[c], m[p] = m[p], m[c]
        for r in range(n):
            if r != c:
                f = m[r][c] / m[c][c]
                m[r] = [m[r][k] - f * m[c][k] for k in range(n + 1)]
    return [m[i][n] / m[i][i] for i in range(n)]


def write(track, folder):
    heading_sum = sum(s[2] for s in track["segments"] if s[0] == "A")
    assert abs(heading_sum - 360) < 1e-9, f"{track['name']}: turns sum to {heading_sum}"
    lengths = solve(track)
    points, (x, y, _), total = drive(track["segments"], lengths)
    assert math.hypot(x, y) < 1e-6, f"{track['name']}: loop does not close"
    points = points[:-1]  # the last point is the first again
    half = track["width"] / 2
    path = os.path.join(folder, track["name"] + ".csv")
    with open(path, "w") as out:
        out.write("# x_m,y_m,w_tr_right_m,w_tr_left_m\n")
        for px, py in points:
            out.write(f"{px:.4f},{py:.4f},{half:.3f},{half:.3f}\n")
    solved = ", ".join(f"{k}={v:.2f} m" for k, v in lengths.items())
    print(f"{path}: {len(points)} points, {total:.2f} m ({solved})")


if __name__ == "__main__":
    here = os.path.dirname(os.path.abspath(__file__))
    for t in (INDOOR180, TECHNICAL, FLOWING):
        write(t, os.path.dirname(here))

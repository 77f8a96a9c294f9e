#!/usr/bin/env python3
"""Writes OptiTrack Motive CSV exports (format 1.23) for Duet's examples and tests.

Plain Python 3.11, no extra packages, deterministic (fixed seeds). Run from anywhere:

    python3 examples/tools/make_motive.py

It writes
  examples/motive/pour_into_glass.csv   a realistic 5 s take at 120 Hz: two hands, a bottle,
                                         a glass and a tray, rigid-body markers and unlabeled
                                         markers to ignore, a 0.2 s occlusion of the left hand;
  tests/data/motive/*.csv               tiny exports with exactly known values, and bad ones;
  tests/fuzz/seeds/motive/*.csv         seeds for the fuzz target.

Motive's frame is Y up, millimetres here; quaternions are written X, Y, Z, W.
"""

from __future__ import annotations

import csv
import io
import math
import random
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
RATE = 120.0


# ---------------------------------------------------------------- quaternions (x, y, z, w)

def quat_axis_angle(axis, angle):
    n = math.sqrt(sum(a * a for a in axis))
    s = math.sin(angle / 2.0) / n
    return (axis[0] * s, axis[1] * s, axis[2] * s, math.cos(angle / 2.0))


def quat_mul(a, b):
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
        aw * bw - ax * bx - ay * by - az * bz,
    )


def quat_rotate(q, v):
    x, y, z, w = q
    p = (v[0], v[1], v[2], 0.0)
    r = quat_mul(quat_mul(q, p), (-x, -y, -z, w))
    return (r[0], r[1], r[2])


IDENTITY = (0.0, 0.0, 0.0, 1.0)


def smooth(t, t0, t1):
    """Minimum-jerk blend from 0 at t0 to 1 at t1."""
    if t <= t0:
        return 0.0
    if t >= t1:
        return 1.0
    s = (t - t0) / (t1 - t0)
    return 10 * s**3 - 15 * s**4 + 6 * s**5


def lerp(a, b, s):
    return tuple(x + (y - x) * s for x, y in zip(a, b))


# ---------------------------------------------------------------- writing an export

def fmt(value):
    return f"{value:.6f}"


def metadata_line(take, frames, rate=RATE, rotation_type="Quaternion", units="Millimeters"):
    return [
        "Format Version", "1.23", "Take Name", take, "Take Notes", "",
        "Capture Frame Rate", fmt(rate), "Export Frame Rate", fmt(rate),
        "Capture Start Time", "2024-03-14 10.21.07.512 AM", "Capture Start Frame", "48211",
        "Total Frames in Take", str(frames), "Total Exported Frames", str(frames),
        "Rotation Type", rotation_type, "Length Units", units, "Coordinate Space", "Global",
    ]


class Column:
    """One column of the export: its Type, Name, ID, property and axis."""

    def __init__(self, kind, name, ident, prop, axis):
        self.kind, self.name, self.ident, self.prop, self.axis = kind, name, ident, prop, axis


def rigid_body_columns(name, ident, euler=False):
    rotation_axes = ["X", "Y", "Z"] if euler else ["X", "Y", "Z", "W"]
    cols = [Column("Rigid Body", name, ident, "Rotation", a) for a in rotation_axes]
    cols += [Column("Rigid Body", name, ident, "Position", a) for a in "XYZ"]
    cols.append(Column("Rigid Body", name, ident, "Mean Marker Error", ""))
    return cols


def rigid_body_marker_columns(body, ident, number):
    name = f"{body}:Marker{number}"
    cols = [Column("Rigid Body Marker", name, f"{ident}:{number}", "Position", a) for a in "XYZ"]
    cols.append(Column("Rigid Body Marker", name, f"{ident}:{number}", "Marker Quality", ""))
    return cols


def marker_columns(name, ident):
    return [Column("Marker", name, ident, "Position", a) for a in "XYZ"]


def write_export(path, meta, columns, rows, header_rows=True):
    """rows: lists of cells after Frame and Time, parallel to columns (strings, '' = empty)."""
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\r\n")
    if meta is not None:
        writer.writerow(meta)
        out.write("\r\n")
    if header_rows:
        writer.writerow(["", "Type"] + [c.kind for c in columns])
        writer.writerow(["", "Name"] + [c.name for c in columns])
        writer.writerow(["", "ID"] + [c.ident for c in columns])
        writer.writerow(["", ""] + [c.prop for c in columns])
    writer.writerow(["Frame", "Time (Seconds)"] + [c.axis for c in columns])
    for row in rows:
        writer.writerow(row)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(out.getvalue().encode("utf-8"))
    return out.getvalue()


# ---------------------------------------------------------------- the example take

def pour_take():
    """A pour: the right hand lifts a bottle and pours into a glass the left hand holds."""
    rng = random.Random(20240314)
    frames = 600
    table = 760.0
    glass_home = (150.0, table + 60.0, -400.0)
    bottle_home = (-200.0, table + 120.0, -420.0)
    tray = (0.0, table + 10.0, -300.0)
    right_rest = (-350.0, 850.0, -150.0)
    left_rest = (350.0, 850.0, -150.0)
    right_grip = (-60.0, 20.0, 0.0)  # hand relative to the bottle while holding it
    left_grip = (70.0, 0.0, 0.0)
    tilt_axis = (0.0, 0.0, 1.0)  # pouring tilts the bottle about Motive's Z (horizontal)

    bodies = [("RightHand", 1), ("LeftHand", 2), ("Bottle", 3), ("Glass", 4), ("Tray", 5)]
    marker_offsets = {
        "RightHand": [(20, 15, 0), (-25, 10, 30), (0, 30, -35)],
        "LeftHand": [(-20, 15, 0), (25, 10, 30), (0, 30, -35)],
        "Bottle": [(0, 110, 0), (35, 0, 0), (0, -90, 35)],
        "Glass": [(40, 40, 0), (-40, 40, 0), (0, 40, 40)],
        "Tray": [(200, 10, 150), (-200, 10, 150), (-200, 10, -150)],
    }
    columns = []
    for name, ident in bodies:
        columns += rigid_body_columns(name, ident)
        for number in range(1, 4):
            columns += rigid_body_marker_columns(name, ident, number)
    columns += marker_columns("Unlabeled 1001", "1001")
    columns += marker_columns("Unlabeled 1002", "1002")

    rows = []
    for frame in range(frames):
        t = frame / RATE
        # Bottle: lift 1.2-1.8 s, over the glass 1.8-2.5, pour 2.5-3.5, back 3.5-4.0, down 4.0-4.8.
        above_home = (bottle_home[0], 1000.0, bottle_home[2])
        over_glass = (glass_home[0] - 130.0, 1050.0, glass_home[2])
        bottle = lerp(bottle_home, above_home, smooth(t, 1.2, 1.8))
        bottle = lerp(bottle, over_glass, smooth(t, 1.8, 2.5))
        bottle = lerp(bottle, above_home, smooth(t, 3.6, 4.1))
        bottle = lerp(bottle, bottle_home, smooth(t, 4.1, 4.8))
        tilt = math.radians(-100.0) * (smooth(t, 2.5, 3.0) - smooth(t, 3.2, 3.6))
        bottle_q = quat_axis_angle(tilt_axis, tilt)
        # Glass: lifted 1.5-2.0 s, held, put down 4.2-4.7.
        glass = lerp(glass_home, (glass_home[0], 900.0, glass_home[2] + 50.0), smooth(t, 1.5, 2.0))
        glass = lerp(glass, glass_home, smooth(t, 4.2, 4.7))
        # Hands: reach, hold (follow the object), return.
        right_on = tuple(b + g for b, g in zip(bottle, quat_rotate(bottle_q, right_grip)))
        right = lerp(right_rest, right_on, smooth(t, 0.3, 1.1))
        right = lerp(right, right_rest, smooth(t, 4.8, 5.0))
        right_q = quat_mul(bottle_q, quat_axis_angle((0, 1, 0), math.radians(90))) if 1.1 <= t < 4.8 else quat_axis_angle((0, 1, 0), math.radians(90))
        left_on = tuple(g + o for g, o in zip(glass, left_grip))
        left = lerp(left_rest, left_on, smooth(t, 0.5, 1.4))
        left = lerp(left, left_rest, smooth(t, 4.7, 5.0))
        left_q = quat_axis_angle((0, 1, 0), math.radians(-90))
        poses = {
            "RightHand": (right, right_q),
            "LeftHand": (left, left_q),
            "Bottle": (bottle, bottle_q),
            "Glass": (glass, IDENTITY),
            "Tray": (tray, IDENTITY),
        }
        cells = []
        for name, _ in bodies:
            position, q = poses[name]
            occluded = name == "LeftHand" and 300 <= frame < 324
            noisy = [p + rng.gauss(0.0, 0.1) for p in position]
            qn = [c + rng.gauss(0.0, 0.0002) for c in q]
            norm = math.sqrt(sum(c * c for c in qn))
            qn = [c / norm for c in qn]
            if occluded:
                cells += [""] * 8
            else:
                cells += [fmt(c) for c in qn] + [fmt(p) for p in noisy] + [fmt(abs(rng.gauss(0.00025, 0.00005)))]
            for number, offset in enumerate(marker_offsets[name], start=1):
                marker_hidden = occluded or (name == "Bottle" and number == 2 and 100 <= frame < 112)
                if marker_hidden:
                    cells += [""] * 4
                else:
                    world = [p + r + rng.gauss(0.0, 0.1) for p, r in zip(position, quat_rotate(q, offset))]
                    cells += [fmt(c) for c in world] + [fmt(min(1.0, rng.gauss(0.98, 0.01)))]
        # Two unlabeled markers that flicker in and out (reflections).
        for base in ((420.0, 770.0, -520.0), (-480.0, 1210.0, 60.0)):
            if rng.random() < 0.3:
                cells += [fmt(c + rng.gauss(0.0, 0.5)) for c in base]
            else:
                cells += ["", "", ""]
        rows.append([str(frame), fmt(t)] + cells)
    meta = metadata_line("Pour_Into_Glass_003", frames)
    return meta, columns, rows


# ---------------------------------------------------------------- tiny exports for tests

TINY_BODIES = [("RightHand", 1), ("Box, large", 2)]


def tiny_rows(frames=5):
    """Exactly known values. RightHand at (100, 200 + 10 k, 300) mm, identity rotation except
    frame 2 (90 degrees about Motive's Y). 'Box, large' at (-50, 750, -400) mm, occluded at
    frames 2 and 3."""
    rows = []
    half = math.sqrt(0.5)
    for k in range(frames):
        t = k / RATE
        q = (0.0, half, 0.0, half) if k == 2 else IDENTITY
        right = [fmt(c) for c in q] + [fmt(100.0), fmt(200.0 + 10.0 * k), fmt(300.0), fmt(0.0002)]
        if k in (2, 3):
            box = [""] * 8
        else:
            box = [fmt(c) for c in IDENTITY] + [fmt(-50.0), fmt(750.0), fmt(-400.0), fmt(0.0003)]
        marker = [fmt(1.0), fmt(2.0), fmt(3.0)] if k % 2 == 0 else ["", "", ""]
        rows.append([str(k), fmt(t)] + right + box + marker)
    return rows


def tiny_columns(euler=False):
    columns = []
    for name, ident in TINY_BODIES:
        columns += rigid_body_columns(name, ident, euler=euler)
    columns += marker_columns("Unlabeled 1001", "1001")
    return columns


def write_test_data():
    data = ROOT / "tests" / "data" / "motive"
    # Lines: 1 metadata, 2 empty, 3 Type, 4 Name, 5 ID, 6 property, 7 header, 8.. frames 0..
    write_export(data / "tiny.csv", metadata_line("Tiny", 5), tiny_columns(), tiny_rows())
    write_export(data / "centimeters.csv", metadata_line("Tiny", 5, units="Centimeters"), tiny_columns(), tiny_rows())
    write_export(data / "bad_no_metadata.csv", None, tiny_columns(), tiny_rows())
    write_export(data / "bad_unknown_units.csv", metadata_line("Tiny", 5, units="Furlongs"), tiny_columns(), tiny_rows())

    euler_rows = []
    for row in tiny_rows():
        # Drop W from each rigid body's rotation: X,Y,Z angles in degrees.
        cells = row[2:]
        right, box, marker = cells[0:8], cells[8:16], cells[16:]
        euler_rows.append(row[:2] + right[0:3] + right[4:] + box[0:3] + box[4:] + marker)
    write_export(data / "bad_euler_rotation.csv", metadata_line("Tiny", 5, rotation_type="XYZ"), tiny_columns(euler=True), euler_rows)

    def mutated(name, change):
        rows = tiny_rows()
        change(rows)
        write_export(data / name, metadata_line("Tiny", 5), tiny_columns(), rows)

    # Frame 1 is line 9: RightHand Position Y is cell 2 + 5.
    mutated("bad_number.csv", lambda rows: rows[1].__setitem__(2 + 5, "12.3.4"))
    # Frame 2 is line 10: RightHand Rotation W is cell 2 + 3.
    mutated("bad_nan_cell.csv", lambda rows: rows[2].__setitem__(2 + 3, "NaN"))
    # Frame 3 (line 11) goes back before frame 2 (line 10).
    mutated("bad_time_backwards.csv", lambda rows: rows[3].__setitem__(1, fmt(0.01)))
    # Frame 1 (line 9): RightHand quaternion all zero.
    mutated("bad_zero_quaternion.csv", lambda rows: rows[1].__setitem__(slice(2, 6), [fmt(0.0)] * 4))
    # Frame 2 (line 10) stops after five fields (Frame, Time, Rotation X, Y, Z).
    mutated("bad_short_row.csv", lambda rows: rows.__setitem__(2, rows[2][:5]))

    markers = marker_columns("Unlabeled 1001", "1001") + marker_columns("Unlabeled 1002", "1002")
    marker_rows = [[str(k), fmt(k / RATE)] + [fmt(float(k))] * 6 for k in range(3)]
    write_export(data / "bad_markers_only.csv", metadata_line("Markers", 3), markers, marker_rows)

    (data / "bad_no_header.csv").write_bytes(b"time,entity,x,y,z\r\n0.0,hand,1,2,3\r\n")


def write_example_and_seeds():
    meta, columns, rows = pour_take()
    text = write_export(ROOT / "examples" / "motive" / "pour_into_glass.csv", meta, columns, rows)
    seeds = ROOT / "tests" / "fuzz" / "seeds" / "motive"
    seeds.mkdir(parents=True, exist_ok=True)
    lines = text.split("\r\n")
    (seeds / "pour_head.csv").write_bytes("\r\n".join(lines[:14]).encode("utf-8") + b"\r\n")
    for name in ("tiny.csv", "bad_euler_rotation.csv", "bad_number.csv", "bad_short_row.csv"):
        (seeds / name).write_bytes((ROOT / "tests" / "data" / "motive" / name).read_bytes())


if __name__ == "__main__":
    write_test_data()
    write_example_and_seeds()
    size = (ROOT / "examples" / "motive" / "pour_into_glass.csv").stat().st_size
    print(f"wrote examples/motive/pour_into_glass.csv ({size} bytes), tests/data/motive, tests/fuzz/seeds/motive")

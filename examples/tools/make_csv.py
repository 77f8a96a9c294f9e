#!/usr/bin/env python3
"""Writes examples/csv/pan_cover.csv: a small canonical-CSV demonstration.

The left hand puts the pan on the cooker and holds it; the right hand puts the glass cover on
the pan. Hands move with minimum-jerk profiles between waypoints; a held object follows its
hand with a fixed grasp offset. Deterministic (fixed seed), plain Python 3, no packages.
The realistic generator is `duet synth`; this script only feeds the reader examples.
"""
import math
import os
import random

RATE = 60.0
DURATION = 8.0
random.seed(7)


def min_jerk(a, b, s):
    s = min(max(s, 0.0), 1.0)
    k = 10 * s**3 - 15 * s**4 + 6 * s**5
    return [x + (y - x) * k for x, y in zip(a, b)]


def path(waypoints, t):
    """waypoints: list of (time, position); minimum-jerk between consecutive ones."""
    if t <= waypoints[0][0]:
        return list(waypoints[0][1])
    for (t0, p0), (t1, p1) in zip(waypoints, waypoints[1:]):
        if t <= t1:
            return min_jerk(p0, p1, (t - t0) / (t1 - t0)) if t1 > t0 else list(p1)
    return list(waypoints[-1][1])


def add(a, b):
    return [x + y for x, y in zip(a, b)]


pan0, cooker, cover0 = [0.45, 0.25, 0.80], [0.60, -0.05, 0.80], [0.35, -0.35, 0.80]
pan_on_cooker = add(cooker, [0, 0, 0.02])
cover_on_pan = add(pan_on_cooker, [0, 0, 0.09])
grip_pan = [0.0, 0.14, 0.04]  # the left hand holds the pan's handle
grip_cover = [0.0, 0.0, 0.05]
left_home, right_home = [0.30, 0.40, 0.95], [0.30, -0.45, 0.95]

left = [(0.0, left_home), (1.0, left_home), (2.0, add(pan0, grip_pan)), (2.3, add(pan0, grip_pan)),
        (3.5, add(pan_on_cooker, grip_pan)), (7.2, add(pan_on_cooker, grip_pan)), (8.0, left_home)]
right = [(0.0, right_home), (3.8, right_home), (4.8, add(cover0, grip_cover)), (5.1, add(cover0, grip_cover)),
         (6.4, add(cover_on_pan, grip_cover)), (6.7, add(cover_on_pan, grip_cover)), (7.5, right_home)]


def tremor(t, phase):
    return [0.0008 * math.sin(2 * math.pi * 1.3 * t + phase + i) for i in range(3)]


def noise():
    return [random.gauss(0, 0.0005) for _ in range(3)]


rows = []
frames = int(DURATION * RATE) + 1
for k in range(frames):
    t = k / RATE
    lh = add(path(left, t), tremor(t, 0.0))
    rh = add(path(right, t), tremor(t, 1.0))
    pan = add(lh, [-g for g in grip_pan]) if 2.3 <= t <= 7.2 else (pan0 if t < 2.3 else pan_on_cooker)
    cover = add(rh, [-g for g in grip_cover]) if 5.1 <= t <= 6.7 else (cover0 if t < 5.1 else cover_on_pan)
    yaw = 0.3 * min(max((t - 2.3) / 1.2, 0.0), 1.0)  # the pan turns a little as it is carried
    q_pan = [0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)]
    for name, p, q in [("right_hand", rh, [0, 0, 0, 1]), ("left_hand", lh, [0, 0, 0, 1]),
                       ("pan", pan, q_pan), ("cover, glass", cover, [0, 0, 0, 1]), ("cooker", cooker, [0, 0, 0, 1])]:
        if name == "cover, glass" and 4.0 <= t < 4.2:
            continue  # a short occlusion: no rows for the cover
        p = add(p, noise())
        rows.append((t, name, p, q))

out = os.path.join(os.path.dirname(__file__), "..", "csv", "pan_cover.csv")
with open(out, "w", newline="\n") as f:
    f.write("# Duet canonical CSV: seconds, metres, quaternion x,y,z,w\n")
    f.write("time,entity,x,y,z,qx,qy,qz,qw\n")
    for t, name, p, q in rows:
        quoted = '"' + name.replace('"', '""') + '"' if ("," in name or '"' in name) else name
        f.write(f"{t:.6f},{quoted},{p[0]:.6f},{p[1]:.6f},{p[2]:.6f},{q[0]:.6f},{q[1]:.6f},{q[2]:.6f},{q[3]:.6f}\n")
print(f"wrote {out}: {len(rows)} rows")

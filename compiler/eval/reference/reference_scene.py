#!/usr/bin/env python3
"""Reference implementation of Duet's interaction estimator, plainly in Python + NumPy.

What it is
----------
The same analysis as the Rust pass ``compiler/passes/src/interactions/`` (mod.rs, signals.rs,
window.rs, unity.rs, params.rs), written the way a researcher would write it from the
description: per frame and per pair, the window statistics are computed with NumPy on the
window's slice (explicit means / np.cov, a plain median of the window's present samples), with
ordinary Python loops, and no prefix sums or sorted sliding windows. It exists to check the Rust
pass against an independent, readable implementation, and to measure what the Rust pass gains.

It implements: the running median (per axis, over the present samples of a centred window,
upper median as in Rust), the noise estimate (MAD of second differences), the additive-model
mutual information per hand-object pair and frame (H(X_o) - H(X_o - X_h), Gaussian entropies
with the noise floor, the object's position in the hand's frame from the hand's quaternion),
the seeds (MI above the threshold for confirm_s; dwell seeds after a reach), the grasp extent
by relative-pose consistency (grown from the seed's most typical frame, bridging occlusions),
the object-object attachments (unities), the rest-on test (steady distance: drift, scatter,
support still, geometry) and the per-frame assignment. Parameters: same names and defaults as
``AnalysisParams::default()``; a manifest's ``[analysis]`` table overrides them.

Input is a canonical CSV (``time,entity,x,y,z,qx,qy,qz,qw``) on a uniform clock, e.g. the
output of ``duet synth``. By default a missing row is an unobserved frame (no conditioning).
``--condition`` additionally reproduces Duet's conditioning for such files (drop samples
implying > max_speed m/s, interpolate gaps <= max_gap s), which is what ``duet compile`` does
before the pass; use it for a like-for-like comparison on recordings with dropouts.

Run
---
    .venv/bin/python compiler/eval/reference/reference_scene.py REC.csv -o out.json
        [--scene REC.scene.toml] [--seconds N] [--condition] [--right-hand NAME --left-hand NAME]
        [--compare-scene duet_scene.json]

Output: a JSON list of interactions ``{"kind": "ho"|"oo", "hand": "right"|"left", "object":
name (a unity: its members joined by '+', sorted), "background": name or null,
"start_frame", "end_frame"}`` sorted like the Rust pass's ``interactions`` (by start, then
kind). The analysis time (after reading, and after ``--condition``'s conditioning) is printed
to stderr as ``analysis: N.NNN s``. ``--compare-scene`` reads a ``duet compile --emit scene``
file of the same recording and prints the per-frame agreement of the hand -> object assignment.

Measured (2-core machine, NumPy 2.4.6, Python 3.11; Rust = target/release, same tree)
-------------------------------------------------------------------------------------
Agreement of the per-frame hand -> object assignment with ``duet compile X --emit scene``
(hand-frames whose HO target agrees / all hand-frames), and how many interactions
(kind, hand, object, background, start, end) are identical. Demos as in examples/demos on
the day (cups.csv then had 481 frames):

    demo            default (missing rows unobserved)     --condition
    cups.csv        962/962   = 1.0000, 4/4 identical      1.0000, 4/4 identical
    handover.csv    1082/1082 = 1.0000, 3/3 identical      1.0000, 3/3 identical
    pan_cover.csv   599/602   = 0.9950, 0/4 identical      1.0000, 4/4 identical
    wipe.csv        1321/1322 = 0.9992, 0/1 identical      1.0000, 1/1 identical

    for d in cups handover pan_cover wipe; do
      duet compile examples/demos/$d.csv -o /tmp/$d.duet.json
      .venv/bin/python compiler/eval/reference/reference_scene.py examples/demos/$d.csv [--condition] -o /tmp/$d.py.json \
          --compare-scene /tmp/$d.duet.json
    done

The default differs on pan_cover and wipe only because Duet's conditioning fills short gaps
(<= 0.25 s) by interpolation and drops samples faster than 5 m/s, so grasps end 1-2 frames
apart; with --condition the results are identical. Also identical (--condition): all 11
scenarios of ``duet synth`` x noise none/mocap/markerless at seed 3 (33 recordings, incl. the
tray unity and the rests); and, in the default mode (they have no gaps), the benchmark
recordings below: 17/17, 37/37 and 457/457 interactions identical at 30, 60 and 600 s.

Speed, ``duet synth bench --objects 20 --rate 120 --duration N -o /tmp/bench/bench_N.csv``
(22 entities at 120 Hz; the machine's other core was partly busy):

    N       Python analysis (measured)     Rust `duet compile` wall (measured)
    30 s      5.35 s                         0.10 s  (reading+conditioning ~0.04 s)
    60 s     10.37 s                         0.18 s  (~0.08 s)
    600 s   114.4 s                          2.3 s   (~0.9 s: `duet inspect` reads and conditions)

    Rust analysis alone at 600 s: ~1.34 s (``cargo bench -p duet-eval --bench analysis``,
    reported figure, not rerun); compile - inspect gives ~1.4 s. Python / Rust ~ 85x.
    Python cost is linear: 5.35 s -> 10.37 s for 2x the frames; 30 s x 20 predicts 107 s for
    600 s against 114 s measured. (Reruns while a cargo build ran: 6.7 s and 12.8 s.)
"""

import argparse
import csv
import json
import math
import sys
import time
import tomllib
from pathlib import Path

import numpy as np

# ---------------------------------------------------------------------------------------------
# Parameters (params.rs)
# ---------------------------------------------------------------------------------------------

DEFAULTS = dict(
    window_s=0.5,
    median_s=0.1,
    noise_floor_m=0.005,
    mi_threshold_bits=1.0,
    confirm_s=0.1,
    hand_object_distance_m=0.45,
    hold_tolerance_m=0.02,
    max_occlusion_s=0.5,
    leave_s=0.15,
    rest_speed_m_per_s=0.05,
    dwell_s=0.5,
    contact_distance_m=0.15,
    reach_m=0.10,
    object_object_distance_m=0.35,
    rest_horizontal_m=0.15,
    rest_below_m=0.03,
    rest_window_s=0.8,
    rest_distance_std_m=0.006,
    min_interaction_s=0.15,
)

COMMON_RATES_HZ = [10.0, 15.0, 20.0, 24.0, 25.0, 29.97, 30.0, 50.0, 59.94, 60.0, 90.0, 100.0,
                   120.0, 144.0, 180.0, 200.0, 240.0, 250.0, 360.0, 500.0, 1000.0]
TIME_EPSILON = 1e-6
RELOCATION_CONFIRM_S = 0.1
F64_MIN_POSITIVE = sys.float_info.min
HAND_NAMES = {"right": ["right_hand", "righthand", "hand_r", "right"],
              "left": ["left_hand", "lefthand", "hand_l", "left"]}


def rust_round(x):
    """f64::round: halves away from zero (Python's round() is banker's)."""
    return int(math.floor(x + 0.5)) if x >= 0 else -int(math.floor(-x + 0.5))


def frames_of(seconds, rate):
    """AnalysisParams::frames: whole frames covering `seconds`, at least one."""
    return max(rust_round(seconds * rate), 1)


class Timing:
    """The parameters converted to frames at this rate (mod.rs, Timing)."""

    def __init__(self, p, rate):
        self.half_window = max(frames_of(p["window_s"], rate) // 2, 1)
        self.median = frames_of(p["median_s"], rate)
        self.confirm = frames_of(p["confirm_s"], rate)
        self.max_occlusion = frames_of(p["max_occlusion_s"], rate)
        self.leave = max(2, frames_of(p["leave_s"], rate))
        self.dwell = frames_of(p["dwell_s"], rate)
        self.reach = frames_of(1.0, rate)
        self.rest_window = frames_of(p["rest_window_s"], rate)
        self.min_interaction = frames_of(p["min_interaction_s"], rate)
        self.speed_half = max(frames_of(p["window_s"], rate) // 4, 1)

    def filtered_noise(self, raw_noise):
        # The median of m samples has about 1.25 sigma / sqrt(m) spread for Gaussian noise.
        return 1.25 * raw_noise / math.sqrt(self.median | 1)

    def rest_speed(self, p, raw_noise, rate):
        span_s = (2 * self.speed_half) / rate
        return p["rest_speed_m_per_s"] + 2.0 * math.sqrt(6.0) * self.filtered_noise(raw_noise) / span_s


# ---------------------------------------------------------------------------------------------
# Reading a canonical CSV
# ---------------------------------------------------------------------------------------------

def read_csv(path, scale=1.0, seconds=None):
    """Samples per entity, in order of first appearance: name -> (times, positions, quats)."""
    samples = {}
    with open(path, newline="") as handle:
        rows = csv.reader(line for line in handle if not line.startswith("#"))
        header = next(rows)
        col = {name: header.index(name) for name in
               ["time", "entity", "x", "y", "z", "qx", "qy", "qz", "qw"]}
        for row in rows:
            if not row:
                continue
            t = float(row[col["time"]])
            samples.setdefault(row[col["entity"]], []).append(
                (t, [float(row[col[c]]) * scale for c in "xyz"],
                 [float(row[col[c]]) for c in ("qx", "qy", "qz", "qw")]))
    origin = min(s[0][0] for s in samples.values())
    tracks = {}
    for name, rows in samples.items():
        rows.sort(key=lambda r: r[0])  # stable, as Rust's
        times = np.array([r[0] for r in rows]) - origin
        pos = np.array([r[1] for r in rows], dtype=float)
        quat = np.array([r[2] for r in rows], dtype=float)
        quat /= np.linalg.norm(quat, axis=1, keepdims=True)
        # Duplicate instants: keep the first (the files here have none).
        keep = np.concatenate([[True], np.diff(times) != 0.0])
        times, pos, quat = times[keep], pos[keep], quat[keep]
        if seconds is not None:
            keep = times < seconds
            times, pos, quat = times[keep], pos[keep], quat[keep]
        tracks[name] = (times, pos, quat)
    return tracks


def estimate_rate(tracks):
    """Median sample interval over all entities (first 4096 per entity), snapped (condition.rs)."""
    intervals = []
    for times, _, _ in tracks.values():
        dt = np.diff(times)[:4096]
        intervals.extend(dt[dt > TIME_EPSILON])
    if not intervals:
        return 30.0
    intervals.sort()
    rate = 1.0 / intervals[len(intervals) // 2]
    near = [c for c in COMMON_RATES_HZ if abs(rate - c) <= 0.01 * c]
    if near:
        return min(near, key=lambda c: abs(rate - c))
    return round(rate * 1000.0) / 1000.0


def on_clock_unconditioned(tracks, rate):
    """Each sample on its frame; frames without a row stay unobserved (NaN)."""
    duration = max(times[-1] for times, _, _ in tracks.values() if len(times))
    frames = int(math.floor(duration * rate + TIME_EPSILON)) + 1
    out = {}
    for name, (times, pos, quat) in tracks.items():
        P = np.full((frames, 3), np.nan)
        Q = np.full((frames, 4), np.nan)
        k = np.rint(times * rate).astype(int)
        ok = (k >= 0) & (k < frames)
        P[k[ok]] = pos[ok]
        Q[k[ok]] = quat[ok]
        out[name] = (P, Q)
    return frames, out


def drop_jumps(times, pos, max_speed):
    """Indices of the samples kept after dropping impossible jumps (condition.rs drop_jumps)."""
    n = len(times)

    def speed(i, j):
        dt = max(abs(times[i] - times[j]), TIME_EPSILON)
        return float(np.linalg.norm(pos[i] - pos[j])) / dt

    kept, pending = [], []
    for i in range(n):
        if not kept:
            if i + 1 >= n or speed(i + 1, i) <= max_speed:
                kept.append(i)
            continue
        if speed(i, kept[-1]) <= max_speed:
            kept.append(i)
            pending = []
            continue
        if pending and speed(i, pending[-1]) > max_speed:
            pending = []
        pending.append(i)
        if times[i] - times[pending[0]] >= RELOCATION_CONFIRM_S:
            kept.extend(pending)
            pending = []
    return np.array(kept, dtype=int)


def slerp(a, b, f):
    """Shortest-path slerp of unit quaternions (x, y, z, w)."""
    d = float(np.dot(a, b))
    if d < 0.0:
        b, d = -b, -d
    if d > 1.0 - 1e-12:
        q = a + f * (b - a)
        return q / np.linalg.norm(q)
    theta = math.acos(min(d, 1.0))
    s = math.sin(theta)
    return (math.sin((1 - f) * theta) * a + math.sin(f * theta) * b) / s


def on_clock_conditioned(tracks, rate, max_gap_s, max_speed):
    """Duet's conditioning: drop jumps, interpolate gaps up to max_gap_s onto the clock."""
    kept = {name: drop_jumps(t, p, max_speed) for name, (t, p, _) in tracks.items()}
    duration = max(tracks[name][0][k[-1]] for name, k in kept.items() if len(k))
    frames = int(math.floor(duration * rate + TIME_EPSILON)) + 1
    out = {}
    for name, (times, pos, quat) in tracks.items():
        times, pos, quat = times[kept[name]], pos[kept[name]], quat[kept[name]]
        P = np.full((frames, 3), np.nan)
        Q = np.full((frames, 4), np.nan)
        nxt = 0
        for k in range(frames):
            t = k / rate
            while nxt < len(times) and times[nxt] <= t + TIME_EPSILON:
                nxt += 1
            before = nxt - 1
            if before < 0:
                continue
            if abs(times[before] - t) <= TIME_EPSILON:
                P[k], Q[k] = pos[before], quat[before]
            elif nxt < len(times) and times[nxt] - times[before] <= max_gap_s + TIME_EPSILON:
                f = (t - times[before]) / (times[nxt] - times[before])
                P[k] = pos[before] + f * (pos[nxt] - pos[before])
                Q[k] = slerp(quat[before], quat[nxt], f)
        out[name] = (P, Q)
    return frames, out


# ---------------------------------------------------------------------------------------------
# Signals (signals.rs)
# ---------------------------------------------------------------------------------------------

def present(values):
    return ~np.isnan(values[:, 0])


def running_median(values, length):
    """Per-axis median of the present samples in the window centred on each present frame.

    An even count takes the upper middle element, as Rust's sorted window does (np.median
    would average the two middle ones)."""
    half = length // 2
    if half == 0:
        return values.copy()
    ok = present(values)
    out = np.full_like(values, np.nan)
    for k in range(len(values)):
        if not ok[k]:
            continue
        lo, hi = max(k - half, 0), k + half + 1
        window = values[lo:hi][ok[lo:hi]]
        out[k] = np.sort(window, axis=0)[len(window) // 2]
    return out


def noise_estimate(raw):
    """Robust sigma of white noise: median |x[k] - (x[k-1] + x[k+1]) / 2| over all axes, which
    is sqrt(1.5) sigma, times 1.4826 / sqrt(1.5)."""
    second = raw[1:-1] - (raw[:-2] + raw[2:]) / 2.0
    residuals = np.abs(second[~np.isnan(second).any(axis=1)]).ravel()
    if residuals.size == 0:
        return 0.0
    return 1.4826 * float(np.sort(residuals)[residuals.size // 2]) / math.sqrt(1.5)


def median_of(values):
    """Per-axis (upper) median of the present values, or None."""
    window = values[present(values)]
    if len(window) == 0:
        return None
    return np.sort(window, axis=0)[len(window) // 2]


def rotation_matrices(quat):
    """Rotation matrices of unit quaternions (x, y, z, w); NaN rows stay NaN."""
    x, y, z, w = quat[:, 0], quat[:, 1], quat[:, 2], quat[:, 3]
    R = np.empty((len(quat), 3, 3))
    R[:, 0, 0] = 1 - 2 * (y * y + z * z)
    R[:, 0, 1] = 2 * (x * y - z * w)
    R[:, 0, 2] = 2 * (x * z + y * w)
    R[:, 1, 0] = 2 * (x * y + z * w)
    R[:, 1, 1] = 1 - 2 * (x * x + z * z)
    R[:, 1, 2] = 2 * (y * z - x * w)
    R[:, 2, 0] = 2 * (x * z - y * w)
    R[:, 2, 1] = 2 * (y * z + x * w)
    R[:, 2, 2] = 1 - 2 * (x * x + y * y)
    return R


class Signals:
    """One entity on the clock: filtered position, rotation, noise (EntitySignals)."""

    def __init__(self, raw_position, quat, median_frames):
        self.raw = raw_position
        self.position = running_median(raw_position, median_frames)
        self.ok = present(self.position)
        self.rotation = rotation_matrices(quat)  # NaN where unobserved
        self.noise = noise_estimate(raw_position)

    def __len__(self):
        return len(self.position)

    def speed(self, k, half, rate):
        """Speed at k from the observed positions nearest to `half` frames either side."""
        last = len(self) - 1
        lo = max(k - half, 0)
        first = next((i for i in range(lo, k + 1) if self.ok[i]), None)
        if first is None:
            return None
        hi = min(k + half, last)
        to = next((i for i in range(hi, k - 1, -1) if self.ok[i]), None)
        if to is None or to <= first or to - first < max(half, 1):
            return None
        return float(np.linalg.norm(self.position[to] - self.position[first])) * rate / (to - first)


def relative_positions(hand, obj):
    """The object's position in the hand's frame (R_h^T (p_o - p_h)) where both are known."""
    offset = obj.position - hand.position
    return np.einsum("kji,kj->ki", hand.rotation, offset)


# ---------------------------------------------------------------------------------------------
# Window statistics (window.rs), computed on each window's slice
# ---------------------------------------------------------------------------------------------

def covariance(window):
    """Population covariance of the rows of `window` (n x 3)."""
    centred = window - window.mean(axis=0)
    return centred.T @ centred / len(window)


def entropy_bits(cov, floor):
    """Gaussian entropy (bits) with an isotropic noise floor, relative to a floor^3 cell."""
    det = max(float(np.linalg.det(cov + np.eye(3) * floor * floor)), F64_MIN_POSITIVE)
    return 0.5 * math.log2(det / floor ** 6)


def additive_mi(cov_object, cov_relative, floor):
    """I = H(X_o) - H(X_o - X_h) under X_o = X_h + N, clamped at 0."""
    return max(entropy_bits(cov_object, floor) - entropy_bits(cov_relative, floor), 0.0)


# ---------------------------------------------------------------------------------------------
# Runs and growth (mod.rs)
# ---------------------------------------------------------------------------------------------

def runs_where(frames, test, min_len):
    runs, start = [], None
    for k in range(frames + 1):
        inside = k < frames and test(k)
        if inside and start is None:
            start = k
        elif not inside and start is not None:
            if k - start >= min_len:
                runs.append((start, k))
            start = None
    return runs


def runs_bridging(frames, test, min_len, max_gap):
    """Runs where test is True; None (unknown) continues a run for up to max_gap frames."""
    runs, start, last_true = [], None, 0
    for k in range(frames + 1):
        verdict = test(k) if k < frames else False
        if verdict is True:
            if start is None:
                start = k
            last_true = k
        elif verdict is None and start is not None and k - last_true <= max_gap:
            pass
        else:
            if start is not None and last_true + 1 - start >= min_len:
                runs.append((start, last_true + 1))
            start = None
    return runs


def grow(relative, reference, start, end, tolerance, max_gap, patience):
    """Grow start..end while the relative position stays within tolerance of reference; stop
    after `patience` inconsistent frames in a row (or a gap longer than max_gap), ending at the
    last consistent frame."""
    ok = present(relative)

    def consistent(k):
        if not ok[k]:
            return None
        return float(np.linalg.norm(relative[k] - reference)) <= tolerance

    def walk(frames, boundary):
        gap = misses = 0
        for k in frames:
            c = consistent(k)
            if c is True:
                boundary, gap, misses = k, 0, 0
            elif c is False:
                misses += 1
                if misses >= patience:
                    break
            else:
                gap += 1
                if gap > max_gap:
                    break
        return boundary

    lo = walk(range(start - 1, -1, -1), start)
    last = walk(range(end, len(relative)), max(end - 1, 0))
    return lo, max(last + 1, end)


def extents(seeds, relative, tolerance, max_gap, patience):
    """Seeds grown into intervals from their most typical frame, overlapping ones merged."""
    intervals = []
    for start, end in seeds:
        if intervals and start < intervals[-1][1]:
            continue
        reference = median_of(relative[start:end])
        if reference is None:
            continue
        ks = [k for k in range(start, end) if not np.isnan(relative[k, 0])]
        deviations = [float(np.linalg.norm(relative[k] - reference)) for k in ks]
        core = ks[int(np.argmin(deviations))]  # first minimum, like min_by
        lo, hi = grow(relative, reference, core, core + 1, tolerance, max_gap, patience)
        if intervals and lo <= intervals[-1][1]:
            intervals[-1] = (intervals[-1][0], max(intervals[-1][1], hi))
        else:
            intervals.append((lo, hi))
    return intervals


# ---------------------------------------------------------------------------------------------
# One hand-object pair
# ---------------------------------------------------------------------------------------------

def analyse_pair(hand, obj, p, timing, rate):
    frames = len(hand)
    both_ok = hand.ok & obj.ok
    # Distances are single precision in the Rust pass; so they are here, for identical ties.
    distance = np.full(frames, np.nan, dtype=np.float32)
    distance[both_ok] = np.linalg.norm(obj.position[both_ok] - hand.position[both_ok], axis=1)
    near = np.zeros(frames, dtype=bool)
    near[both_ok] = distance[both_ok].astype(np.float64) <= p["hand_object_distance_m"]
    if not near.any():
        return None
    raw_relative = relative_positions(hand, obj)
    raw_relative[~near] = np.nan
    relative = running_median(raw_relative, timing.median | 1)
    noise = timing.filtered_noise(max(noise_estimate(raw_relative), math.hypot(hand.noise, obj.noise)))
    floor = max(p["noise_floor_m"], noise)
    tolerance = p["hold_tolerance_m"] + 3.0 * noise
    rel_ok = present(relative)
    minimum = max(timing.half_window, 3)

    mi = np.full(frames, np.nan, dtype=np.float32)
    hw = timing.half_window
    for k in range(frames):
        if not near[k]:
            continue
        lo, hi = max(k - hw, 0), min(k + hw + 1, frames)
        mask = rel_ok[lo:hi]
        if mask.sum() < minimum:
            continue
        o = obj.position[lo:hi][mask]
        r = relative[lo:hi][mask]
        mi[k] = additive_mi(covariance(o), covariance(r), floor)

    seeds = runs_where(frames, lambda k: bool(np.isfinite(mi[k]) and float(mi[k]) >= p["mi_threshold_bits"]),
                       timing.confirm)
    seeds += dwell_seeds(hand, obj, distance, p, timing, rate)
    seeds.sort()
    intervals = extents(seeds, relative, tolerance, timing.max_occlusion, timing.leave)
    return mi, intervals


def dwell_seeds(hand, obj, distance, p, timing, rate):
    """A reach that ends with hand and object at rest, in contact, for dwell_s."""
    hand_rest = timing.rest_speed(p, hand.noise, rate)
    obj_rest = timing.rest_speed(p, obj.noise, rate)

    def resting(k):
        if not np.isfinite(distance[k]):
            return None
        close = float(distance[k]) <= p["contact_distance_m"]
        hs = hand.speed(k, timing.speed_half, rate)
        if hs is None:
            return None
        os_ = obj.speed(k, timing.speed_half, rate)
        if os_ is None:
            return None
        return close and hs <= hand_rest and os_ <= obj_rest

    out = []
    for start, end in runs_bridging(len(hand), resting, timing.dwell, timing.max_occlusion):
        before = max(start - timing.reach, 0)
        if hand.ok[before] and hand.ok[start]:
            travelled = float(np.linalg.norm(hand.position[start] - hand.position[before]))
        else:
            travelled = 0.0
        came_closer = float(distance[before]) - float(distance[start])  # NaN compares false
        if travelled >= p["reach_m"] and came_closer >= p["reach_m"]:
            out.append((start, end))
    return out


# ---------------------------------------------------------------------------------------------
# Object-object attachments (unity.rs)
# ---------------------------------------------------------------------------------------------

def attached(first, second, a, b, relevant, p, timing):
    frames = len(first)
    ok = first.ok & second.ok
    near = np.zeros(frames, dtype=bool)
    dist = np.linalg.norm(second.position - first.position, axis=1)
    near[ok] = relevant[ok] & (dist[ok] <= p["object_object_distance_m"])
    if not near.any():
        return []
    # b's position in a's frame.
    raw = np.einsum("kji,kj->ki", first.rotation, second.position - first.position)
    raw[~near] = np.nan
    offset = running_median(raw, timing.median | 1)
    noise = timing.filtered_noise(max(noise_estimate(raw), math.hypot(first.noise, second.noise)))
    floor = max(p["noise_floor_m"], noise)
    tolerance = p["hold_tolerance_m"] + 3.0 * noise
    off_ok = present(offset)
    minimum = max(timing.half_window, 3)
    hw = timing.half_window
    mi = np.zeros(frames)
    for k in range(frames):
        if not near[k]:
            continue
        lo, hi = max(k - hw, 0), min(k + hw + 1, frames)
        mask = off_ok[lo:hi]
        if mask.sum() < minimum:
            continue
        mi[k] = additive_mi(covariance(second.position[lo:hi][mask]), covariance(offset[lo:hi][mask]), floor)
    out = []
    # Twice the grasp threshold: an attachment needs the stronger evidence.
    for start, end in runs_where(frames, lambda k: mi[k] >= 2.0 * p["mi_threshold_bits"], timing.confirm):
        if out and start < out[-1]["end"]:
            continue
        reference = median_of(offset[start:end])
        if reference is None:
            continue
        ks = [k for k in range(start, end) if off_ok[k]]
        core = ks[int(np.argmin([float(np.linalg.norm(offset[k] - reference)) for k in ks]))]
        lo, hi = grow(offset, reference, core, core + 1, tolerance, timing.max_occlusion, timing.leave)
        peak = max(0.0, float(mi[lo:hi].max())) if hi > lo else 0.0
        if out and lo <= out[-1]["end"]:
            out[-1]["end"] = max(out[-1]["end"], hi)
            out[-1]["peak_mi"] = max(out[-1]["peak_mi"], peak)
        else:
            out.append(dict(a=a, b=b, start=lo, end=hi, peak_mi=peak))
    return out


def component(obj, start, end, attachments):
    """Objects attached to obj throughout start..end, transitively, sorted by id."""
    active = [x for x in attachments if x["start"] <= start and x["end"] >= end]
    members, grew = [obj], True
    while grew:
        grew = False
        for x in active:
            has_a, has_b = x["a"] in members, x["b"] in members
            if has_a != has_b:
                members.append(x["b"] if has_a else x["a"])
                grew = True
    return sorted(members)


# ---------------------------------------------------------------------------------------------
# Rest on a background object
# ---------------------------------------------------------------------------------------------

def steady_distance(a, b, k, length, noise, p):
    """The distance between a and b over k..k+length is within reach and steady, b is still,
    and a is on or in b (not beside or below it)."""
    steady_std = p["rest_distance_std_m"] + 2.0 * noise
    to = min(k + length, len(a))
    pb = b.position[k:to][b.ok[k:to]]
    if len(pb) == 0:
        return False
    if (np.linalg.norm(pb - pb[0], axis=1) > 2.0 * steady_std).any():
        return False
    both = a.ok[k:to] & b.ok[k:to]
    count = int(both.sum())
    if count * 2 < max(min(length, to - k), 1) or count < 3:
        return False
    diff = a.position[k:to][both] - b.position[k:to][both]
    d = np.linalg.norm(diff, axis=1)
    t = np.arange(to - k, dtype=float)[both]
    offset = diff.mean(axis=0)
    if math.hypot(offset[0], offset[1]) > p["rest_horizontal_m"] or offset[2] < -p["rest_below_m"]:
        return False
    # Least-squares line through the distance: its drift over the window and the scatter about it.
    tm, dm = t.mean(), d.mean()
    var_t = float(np.mean((t - tm) ** 2))
    var_d = float(np.mean((d - dm) ** 2))
    cov_td = float(np.mean((t - tm) * (d - dm)))
    slope = cov_td / var_t if var_t > 0 else 0.0
    drift = abs(slope) * max(to - k - 1, 1)
    scatter = math.sqrt(max(var_d - slope * slope * var_t, 0.0))
    drift_allowed = 2.0 * p["rest_distance_std_m"] + 2.0 * noise * math.sqrt(12.0 / count)
    return dm <= p["object_object_distance_m"] and drift <= drift_allowed and scatter <= steady_std


def rests_on(members, start, end, signals, objects, p, timing):
    """Stretches of start..end where the manipulated node rests on its nearest other object."""
    support = [None] * (end - start)
    for i, k in enumerate(range(start, end)):
        base = [m for m in members if signals[m].ok[k]]
        if not base:
            continue
        member = min(base, key=lambda m: signals[m].position[k, 2])  # lowest member, first on ties
        position = signals[member].position[k]
        nearest = None
        for background in objects:
            if background in members or not signals[background].ok[k]:
                continue
            dist = float(np.linalg.norm(signals[background].position[k] - position))
            if nearest is None or dist < nearest[0]:
                nearest = (dist, background)
        if nearest is None:
            continue
        background = nearest[1]
        noise = timing.filtered_noise(math.hypot(signals[member].noise, signals[background].noise))
        if steady_distance(signals[member], signals[background], k, timing.rest_window, noise, p):
            support[i] = background
    # A short lapse inside a rest does not split it.
    lapse = None
    for i in range(len(support)):
        if support[i] is None:
            if lapse is None:
                lapse = i
        else:
            if lapse is not None and lapse > 0 and support[lapse - 1] == support[i] \
                    and i - lapse <= timing.max_occlusion:
                for j in range(lapse, i):
                    support[j] = support[i]
            lapse = None
    out, i = [], 0
    while i < len(support):
        if support[i] is None:
            i += 1
            continue
        lo, background = i, support[i]
        while i < len(support) and support[i] == background:
            i += 1
        if i - lo < timing.min_interaction and i != len(support):
            continue
        out.append((background, start + lo, start + i))
    return out


# ---------------------------------------------------------------------------------------------
# The whole analysis
# ---------------------------------------------------------------------------------------------

def analyse(names, roles, raw, rate, p):
    """names: entity names in file order; roles: name -> 'right'|'left'|'object'|'ignored';
    raw: name -> (positions F x 3, quaternions F x 4) with NaN where unobserved."""
    timing = Timing(p, rate)
    ids = [n for n in names if roles[n] != "ignored"]
    index = {n: i for i, n in enumerate(ids)}
    signals = [Signals(raw[n][0], raw[n][1], timing.median | 1) for n in ids]
    frames = len(signals[0])
    hands = {side: next((index[n] for n in ids if roles[n] == side), None) for side in ("right", "left")}
    objects = [index[n] for n in ids if roles[n] == "object"]

    candidates = []  # (side, object, start, end, peak_mi)
    for side in ("right", "left"):
        if hands[side] is None:
            continue
        for obj in objects:
            result = analyse_pair(signals[hands[side]], signals[obj], p, timing, rate)
            if result is None:
                continue
            mi, intervals = result
            for start, end in intervals:
                window = mi[start:end]
                window = window[np.isfinite(window)]
                peak = float(max(np.float32(0.0), window.max())) if window.size else 0.0
                candidates.append(dict(side=side, object=obj, start=start, end=end, peak_mi=peak))

    held = {obj: np.zeros(frames, dtype=bool) for obj in objects}
    for c in candidates:
        held[c["object"]][c["start"]:min(c["end"], frames)] = True
    attachments = []
    for i, a in enumerate(objects):
        for b in objects[i + 1:]:
            attachments += attached(signals[a], signals[b], a, b, held[a] | held[b], p, timing)

    unities = []  # member lists, interned in order of first use
    interactions = []
    thr = p["mi_threshold_bits"]
    for side in ("right", "left"):
        if hands[side] is None:
            continue
        # A dwell-only hold right after the hand let go of something it moved is the hand resting
        # where it put that thing down.
        mine = [c for c in candidates if c["side"] == side and (
            c["peak_mi"] >= thr or not any(
                o["side"] == side and o["object"] != c["object"] and o["peak_mi"] >= thr
                and o["start"] < c["start"] and o["end"] + timing.reach >= c["start"]
                for o in candidates))]
        assigned = assign_per_frame(mine, attachments, frames, unities)
        k = 0
        while k < frames:
            node = assigned[k]
            if node is None:
                k += 1
                continue
            start = k
            while k < frames and assigned[k] == node:
                k += 1
            if k - start < timing.min_interaction:
                continue
            members = [node[1]] if node[0] == "object" else unities[node[1]]
            interactions.append(dict(kind=0, side=side, node=node, background=None, start=start, end=k))
            for background, lo, hi in rests_on(members, start, k, signals, objects, p, timing):
                interactions.append(dict(kind=1, side=side, node=node, background=background, start=lo, end=hi))

    # InteractionKind's derived order: variant, hand (right first), node (object < unity, id), background.
    kinds = {"object": 1, "unity": 2}
    interactions.sort(key=lambda x: (x["start"], x["kind"], x["side"] != "right",
                                     kinds[x["node"][0]], x["node"][1], -1 if x["background"] is None else x["background"]))

    def node_name(node):
        if node[0] == "object":
            return ids[node[1]]
        return "+".join(sorted(ids[m] for m in unities[node[1]]))

    return [dict(kind="ho" if x["kind"] == 0 else "oo", hand=x["side"], object=node_name(x["node"]),
                 background=None if x["background"] is None else ids[x["background"]],
                 start_frame=x["start"], end_frame=x["end"]) for x in interactions]


def assign_per_frame(candidates, attachments, frames, unities):
    """Per frame, the covering candidate with the highest peak MI (lower id on ties), or the
    unity of the objects attached to it."""
    assigned = [None] * frames
    cuts = sorted({c for x in candidates for c in (x["start"], x["end"])} |
                  {c for x in attachments for c in (x["start"], x["end"])})
    cuts = [c for c in cuts if c <= frames]
    for start, end in zip(cuts, cuts[1:]):
        covering = [c for c in candidates if c["start"] <= start and c["end"] >= end]
        if not covering:
            continue
        best = max(covering, key=lambda c: (c["peak_mi"], -c["object"]))
        members = component(best["object"], start, end, attachments)
        if len(members) == 1:
            node = ("object", best["object"])
        else:
            if members not in unities:
                unities.append(members)
            node = ("unity", unities.index(members))
        for k in range(start, end):
            assigned[k] = node
    return assigned


# ---------------------------------------------------------------------------------------------
# Comparison with a `duet compile --emit scene` file
# ---------------------------------------------------------------------------------------------

def per_frame_hand_targets(frames, interactions):
    out = {side: [None] * frames for side in ("right", "left")}
    for x in interactions:
        if x["kind"] == "ho":
            for k in range(x["start_frame"], min(x["end_frame"], frames)):
                out[x["hand"]][k] = x["object"]
    return out


def interactions_from_scene(scene):
    """Duet's interactions, recovered from the runs (consecutive runs with the same edge)."""
    open_, done = {}, []
    for run in scene["runs"]:
        here = set()
        for side in ("right", "left"):
            hand_name = scene["hands"][side]
            for e in run[side]["edges"]:
                if e["from"] == hand_name:
                    here.add(("ho", side, e["to"], None))
                else:
                    here.add(("oo", side, e["from"], e["to"]))
        for key in list(open_):
            if key not in here:
                done.append((key, open_.pop(key), run["start_frame"]))
        for key in here:
            open_.setdefault(key, run["start_frame"])
    end = scene["frames"]
    done += [(key, start, end) for key, start in open_.items()]
    return sorted([dict(kind=k[0], hand=k[1], object=k[2], background=k[3], start_frame=s, end_frame=e)
                   for k, s, e in done], key=lambda x: (x["start_frame"], x["kind"], x["hand"] != "right",
                                                        x["object"], x["background"] or ""))


def compare(scene_path, ours):
    scene = json.load(open(scene_path))
    frames = scene["frames"]
    theirs = interactions_from_scene(scene)
    a, b = per_frame_hand_targets(frames, ours), per_frame_hand_targets(frames, theirs)
    agree = sum(a[s][k] == b[s][k] for s in a for k in range(frames))
    print(f"agreement: {agree}/{2 * frames} hand-frames = {agree / (2 * frames):.4f}", file=sys.stderr)
    key = lambda x: (x["kind"], x["hand"], x["object"], x["background"], x["start_frame"], x["end_frame"])
    mine, rust = {key(x) for x in ours}, {key(x) for x in theirs}
    print(f"interactions: {len(ours)} here, {len(theirs)} in Duet's scene, {len(mine & rust)} identical",
          file=sys.stderr)
    for x in sorted(mine - rust):
        print(f"  only here: {x}", file=sys.stderr)
    for x in sorted(rust - mine):
        print(f"  only Duet: {x}", file=sys.stderr)


# ---------------------------------------------------------------------------------------------

def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("recording")
    ap.add_argument("-o", "--output", required=True)
    ap.add_argument("--scene", help="scene manifest (default: <stem>.scene.toml beside the recording)")
    ap.add_argument("--seconds", type=float, help="keep only samples with t < N")
    ap.add_argument("--condition", action="store_true",
                    help="reproduce Duet's conditioning (drop jumps, interpolate short gaps)")
    ap.add_argument("--max-gap", type=float, default=0.25)
    ap.add_argument("--max-speed", type=float, default=5.0)
    ap.add_argument("--right-hand")
    ap.add_argument("--left-hand")
    ap.add_argument("--compare-scene", help="a `duet compile --emit scene` file to compare with")
    args = ap.parse_args()

    params = dict(DEFAULTS)
    rec = Path(args.recording)
    manifest_path = Path(args.scene) if args.scene else rec.with_name(rec.name.split(".")[0] + ".scene.toml")
    manifest = tomllib.loads(manifest_path.read_text()) if manifest_path.exists() else {}
    for name, value in manifest.get("analysis", {}).items():
        if name in params:
            params[name] = float(value)
    scale = {"m": 1.0, "cm": 0.01, "mm": 0.001}[manifest.get("units", {}).get("length", "m")]
    max_gap = manifest.get("analysis", {}).get("max_gap_s", args.max_gap)
    max_speed = manifest.get("analysis", {}).get("max_speed_m_per_s", args.max_speed)

    tracks = read_csv(rec, scale, args.seconds)
    names = list(tracks)
    hands = manifest.get("hands", {})
    chosen = {"right": args.right_hand or hands.get("right"), "left": args.left_hand or hands.get("left")}
    for side in chosen:
        if chosen[side] is None:
            chosen[side] = next((n for n in names if n.lower() in HAND_NAMES[side]), None)
    ignored = set(manifest.get("objects", {}).get("ignore", []))
    roles = {n: ("ignored" if n in ignored else "object") for n in names}
    for side, name in chosen.items():
        if name is not None:
            roles[name] = side
    rate = manifest.get("analysis", {}).get("rate_hz") or estimate_rate(tracks)

    if args.condition:
        t0 = time.perf_counter()
        frames, raw = on_clock_conditioned(tracks, rate, max_gap, max_speed)
        print(f"conditioning: {time.perf_counter() - t0:.3f} s", file=sys.stderr)
    else:
        frames, raw = on_clock_unconditioned(tracks, rate)

    t0 = time.perf_counter()
    interactions = analyse(names, roles, raw, rate, params)
    elapsed = time.perf_counter() - t0
    print(f"analysis: {elapsed:.3f} s", file=sys.stderr)
    Path(args.output).write_text(json.dumps(interactions, indent=1) + "\n")
    print(f"{rec}: {frames} frames at {rate:g} Hz, {len(interactions)} interactions, written to {args.output}",
          file=sys.stderr)
    if args.compare_scene:
        compare(args.compare_scene, interactions)


if __name__ == "__main__":
    main()

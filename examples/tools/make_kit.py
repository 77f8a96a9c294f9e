#!/usr/bin/env python3
"""Writes KIT Bimanual Actions derived-data takes (3d_objects/frame_<i>.json) for Duet.

Plain Python 3.11, no extra packages, deterministic (fixed seed). Run from anywhere:

    python3 examples/tools/make_kit.py

It writes
  examples/kit/pouring_take_0/3d_objects/frame_<i>.json   a pouring-like take: 150 frames at
        30 fps, RightHand, LeftHand, cup, bottle; markerless noise (about 6 mm), two boxes with
        NaN coordinates and one spurious double detection of the right hand (known noise of
        the real data);
  tests/data/kit/<case>/...                                small bad takes for tests;
  tests/fuzz/seeds/kit/*.bin                               seeds for the fuzz target: a flags
        byte, then frame files joined by the byte 0xFF, which the target splits on (see
        tests/fuzz/fuzz_targets/kit.rs).

The data's frame is the de-tilted camera frame: millimetres, y up, z towards the camera (so
objects in front of the camera have negative z). Boxes are axis-aligned: x0 < x1 etc.
Python's json writes NaN as the bare token NaN, as the real exporter's noise may appear.
"""

from __future__ import annotations

import json
import math
import random
import shutil
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

CLASSES = {  # class_name: (class_index, colour)
    "bowl": (0, [255, 127, 0]),
    "cup": (5, [0, 200, 0]),
    "bottle": (6, [0, 90, 255]),
    "LeftHand": (15, [255, 0, 255]),
    "RightHand": (16, [255, 255, 0]),
}


def box(centre, size):
    cx, cy, cz = centre
    sx, sy, sz = size
    return {
        "x0": cx - sx / 2, "x1": cx + sx / 2,
        "y0": cy - sy / 2, "y1": cy + sy / 2,
        "z0": cz - sz / 2, "z1": cz + sz / 2,
    }


def rounded(b):
    return {k: (round(v, 3) if isinstance(v, float) and math.isfinite(v) else v) for k, v in b.items()}


def detection(class_name, bounding_box, past, certainty, instance_name=""):
    index, colour = CLASSES[class_name]
    return {
        "bounding_box": rounded(bounding_box),
        "past_bounding_box": rounded(past),
        "certainty": round(certainty, 4),
        "class_index": index,
        "class_name": class_name,
        "colour": colour,
        "instance_name": instance_name,
    }


def frame_text(detections):
    """One detection per line, as a JSON array."""
    if not detections:
        return "[]\n"
    return "[\n" + ",\n".join("  " + json.dumps(d) for d in detections) + "\n]\n"


def smooth(t, t0, t1):
    if t <= t0:
        return 0.0
    if t >= t1:
        return 1.0
    s = (t - t0) / (t1 - t0)
    return 10 * s**3 - 15 * s**4 + 6 * s**5


def lerp(a, b, s):
    return tuple(x + (y - x) * s for x, y in zip(a, b))


def write_take(folder, frames):
    objects = folder / "3d_objects"
    if folder.exists():
        shutil.rmtree(folder)
    objects.mkdir(parents=True)
    for index, detections in enumerate(frames):
        (objects / f"frame_{index}.json").write_text(frame_text(detections))


def pouring_take():
    rng = random.Random(2020)
    rate = 30.0
    table = -400.0
    cup_home = (150.0, table + 50.0, -1000.0)
    bottle_home = (-160.0, table + 120.0, -1050.0)
    right_rest = (-330.0, table + 80.0, -850.0)
    left_rest = (330.0, table + 80.0, -850.0)
    frames = []
    past = {}
    for index in range(150):
        t = index / rate
        over_cup = (cup_home[0] - 110.0, table + 330.0, cup_home[2])
        lifted = (bottle_home[0], table + 260.0, bottle_home[2])
        bottle = lerp(bottle_home, lifted, smooth(t, 1.0, 1.6))
        bottle = lerp(bottle, over_cup, smooth(t, 1.6, 2.2))
        bottle = lerp(bottle, lifted, smooth(t, 3.5, 4.0))
        bottle = lerp(bottle, bottle_home, smooth(t, 4.0, 4.6))
        tilt = smooth(t, 2.3, 2.7) - smooth(t, 3.1, 3.5)  # 0 upright .. 1 poured
        bottle_size = (80.0 + 150.0 * tilt, 240.0 - 150.0 * tilt, 80.0)
        right = lerp(right_rest, (bottle[0] - 70.0, bottle[1] + 20.0, bottle[2] + 30.0), smooth(t, 0.2, 0.9))
        right = lerp(right, right_rest, smooth(t, 4.6, 5.0))
        cup = cup_home
        left = lerp(left_rest, (cup[0] + 75.0, cup[1] + 10.0, cup[2] + 20.0), smooth(t, 0.5, 1.3))
        truth = {
            "RightHand": (right, (90.0, 110.0, 100.0)),
            "LeftHand": (left, (90.0, 110.0, 100.0)),
            "cup": (cup, (85.0, 100.0, 85.0)),
            "bottle": (bottle, bottle_size),
        }
        detections = []
        for name in ("RightHand", "LeftHand", "cup", "bottle"):
            centre, size = truth[name]
            noisy = tuple(c + rng.gauss(0.0, 6.0) for c in centre)
            sized = tuple(s + rng.gauss(0.0, 4.0) for s in size)
            current = box(noisy, sized)
            if (name, index) == ("LeftHand", 40):
                current = {k: float("nan") for k in current}
            if (name, index) == ("bottle", 97):
                current["x0"] = float("nan")
            previous = past.get(name, current)
            detections.append(detection(name, current, previous, rng.uniform(0.85, 0.99)))
            past[name] = current
        if index == 120:
            # A spurious second RightHand far from the real one (the builder keeps the near one).
            ghost = box((right[0] + 400.0, right[1] + 150.0, right[2] - 200.0), (90.0, 110.0, 100.0))
            detections.append(detection("RightHand", ghost, ghost, 0.41))
        rng.shuffle(detections)
        frames.append(detections)
    return frames


def simple_frame(index):
    """One cup and one left hand, exactly known: cup at (10 i, 20, -1000) mm."""
    return [
        detection("cup", box((10.0 * index, 20.0, -1000.0), (80.0, 100.0, 80.0)), box((10.0 * index, 20.0, -1000.0), (80.0, 100.0, 80.0)), 0.9),
        detection("LeftHand", box((300.0, 0.0, -900.0), (90.0, 110.0, 100.0)), box((300.0, 0.0, -900.0), (90.0, 110.0, 100.0)), 0.95),
    ]


def write_test_data():
    data = ROOT / "tests" / "data" / "kit"
    if data.exists():
        shutil.rmtree(data)
    # A gap: frame_17.json is missing among 0..=24.
    frames = [simple_frame(i) for i in range(25)]
    write_take(data / "bad_missing_frame", frames)
    (data / "bad_missing_frame" / "3d_objects" / "frame_17.json").unlink()
    # Broken JSON in frame_1.json: line 3 lacks the comma between two keys.
    write_take(data / "bad_broken_json", [simple_frame(i) for i in range(3)])
    broken = data / "bad_broken_json" / "3d_objects" / "frame_1.json"
    lines = broken.read_text().split("\n")
    lines[2] = lines[2].replace('"certainty": 0.95, "class_index"', '"certainty": 0.95 "class_index"')
    broken.write_text("\n".join(lines))
    # A coordinate that is a string.
    write_take(data / "bad_wrong_type", [simple_frame(0)])
    wrong = data / "bad_wrong_type" / "3d_objects" / "frame_0.json"
    wrong.write_text(wrong.read_text().replace('"x0": -40.0', '"x0": "left"', 1))
    # A take without a 3d_objects folder.
    other = data / "bad_no_objects" / "2d_objects"
    other.mkdir(parents=True)
    (other / "frame_0.json").write_text("[]\n")
    # A 3d_objects folder without frame files.
    empty = data / "bad_empty_objects" / "3d_objects"
    empty.mkdir(parents=True)
    (empty / "README.txt").write_text("frames were not exported\n")


def write_seeds(example):
    seeds = ROOT / "tests" / "fuzz" / "seeds" / "kit"
    seeds.mkdir(parents=True, exist_ok=True)
    objects = example / "3d_objects"
    parts = [(objects / f"frame_{i}.json").read_bytes() for i in (38, 39, 40, 41)]
    (seeds / "example_frames.bin").write_bytes(b"\x00" + b"\xff".join(parts))
    (seeds / "simple.bin").write_bytes(b"\x00" + b"\xff".join(frame_text(simple_frame(i)).encode() for i in range(3)))
    (seeds / "empty_frames.bin").write_bytes(b"\x01[]\xff[]\xff[]")
    (seeds / "gap_rate_notes.bin").write_bytes(b"\x0e" + b"\xff".join(frame_text(simple_frame(i)).encode() for i in range(4)))


if __name__ == "__main__":
    example = ROOT / "examples" / "kit" / "pouring_take_0"
    write_take(example, pouring_take())
    write_test_data()
    write_seeds(example)
    total = sum(p.stat().st_size for p in (example / "3d_objects").iterdir())
    print(f"wrote {example.relative_to(ROOT)} ({total} bytes), tests/data/kit, tests/fuzz/seeds/kit")

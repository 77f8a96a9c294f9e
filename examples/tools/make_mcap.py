#!/usr/bin/env python3
"""Writes Duet's MCAP examples and test fixtures with the official PyPI packages.

    python3 -m venv .venv
    .venv/bin/pip install mcap mcap-ros2-support foxglove-sdk
    .venv/bin/python examples/tools/make_mcap.py

Outputs (paths relative to the repository root):

examples/mcap/
    ros2_tf_demo.mcap         ROS 2 tf: /tf_static (world -> camera -> camera_optical, world -> table)
                              and /tf (hands from mocap at 60 Hz in world, cup and box from a camera
                              tracker at 30 Hz in camera_optical); header stamps lag the log times.
    foxglove_json_demo.mcap   foxglove.FrameTransforms in json on /tf, 30 Hz.
    foxglove_protobuf_demo.mcap
                              foxglove-sdk (protobuf): PoseInFrame per hand, PosesInFrame for the
                              objects, all in frame 'mocap'; one FrameTransform world -> mocap.
    ros2_pose_stamped_demo.mcap
                              geometry_msgs/msg/PoseStamped per body, as a NatNet/VRPN client
                              publishes them (/natnet/<body>/pose), 120 Hz.
tests/data/mcap/
    <demo>.expected.txt       the world pose of every entity at every sample, as the reader must
                              return it, in canonical CSV (time from the first header stamp).
    unindexed.mcap, truncated.mcap (and truncated.complete.mcap), lz4.mcap, big_endian.mcap
                              edge inputs that must read;
    bad_no_pose_channels.mcap, bad_ros1_tf.mcap, bad_xcdr2.mcap, bad_nan_pose.mcap,
    bad_zero_quaternion.mcap  inputs that must be rejected.
    (bad_damaged_string_length.mcap is a fuzzer find, not written by this script.)
tests/fuzz/seeds/mcap/        copies of the small fixtures.

The scripted motion (6 s): the right hand reaches the cup, grasps it at 2 s, carries it 0.3 m to
the left over a 15 cm arc and puts it down at 4 s, then retreats; the left hand reaches the box,
lifts it 20 cm between 2.5 s and 4.5 s and holds it. Grasped objects move rigidly with the hand.
Everything is deterministic: running the script twice writes the same bytes (except for the
foxglove-sdk file, whose header names the library version).
"""

import io
import json
import math
import os
import shutil
import struct
import sys

from mcap.writer import CompressionType, IndexType, Writer
from mcap_ros2._dynamic import serialize_dynamic

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
EXAMPLES = os.path.join(ROOT, "examples", "mcap")
TESTS = os.path.join(ROOT, "tests", "data", "mcap")
SEEDS = os.path.join(ROOT, "tests", "fuzz", "seeds", "mcap")

BASE_NS = 1_700_000_000 * 1_000_000_000  # header clock at t = 0
DURATION = 6.0

# ---------------------------------------------------------------- geometry (x, y, z, w quaternions)


def normalize(v):
    n = math.sqrt(sum(c * c for c in v))
    return tuple(c / n for c in v)


def axis_angle(axis, angle):
    x, y, z = normalize(axis)
    s = math.sin(angle / 2)
    return (x * s, y * s, z * s, math.cos(angle / 2))


def qmul(a, b):
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
        aw * bw - ax * bx - ay * by - az * bz,
    )


def qconj(q):
    return (-q[0], -q[1], -q[2], q[3])


def rotate(q, v):
    x, y, z, _ = qmul(qmul(q, (v[0], v[1], v[2], 0.0)), qconj(q))
    return (x, y, z)


def compose(a, b):
    """Pose a * b, poses as (translation, quaternion)."""
    ta, qa = a
    tb, qb = b
    r = rotate(qa, tb)
    return ((ta[0] + r[0], ta[1] + r[1], ta[2] + r[2]), normalize(qmul(qa, qb)))


def inverse(a):
    t, q = a
    qi = qconj(q)
    r = rotate(qi, t)
    return ((-r[0], -r[1], -r[2]), qi)


def slerp(a, b, s):
    dot = sum(x * y for x, y in zip(a, b))
    if dot < 0:
        b = tuple(-c for c in b)
        dot = -dot
    if dot > 0.9995:
        return normalize(tuple(x + (y - x) * s for x, y in zip(a, b)))
    theta = math.acos(dot)
    wa = math.sin((1 - s) * theta) / math.sin(theta)
    wb = math.sin(s * theta) / math.sin(theta)
    return normalize(tuple(wa * x + wb * y for x, y in zip(a, b)))


def interp(a, b, s):
    ta, qa = a
    tb, qb = b
    return (tuple(x + (y - x) * s for x, y in zip(ta, tb)), slerp(qa, qb, s))


def min_jerk(t, start, end):
    if t <= start:
        return 0.0
    if t >= end:
        return 1.0
    s = (t - start) / (end - start)
    return s * s * s * (10 - 15 * s + 6 * s * s)


# ---------------------------------------------------------------- the scene, in the world frame

CUP_START = ((0.55, -0.15, 0.80), axis_angle((0, 0, 1), 0.4))
CUP_END = ((0.55, 0.15, 0.80), axis_angle((0, 0, 1), 1.0))
CUP_IN_HAND = ((0.0, 0.07, -0.03), axis_angle((1, 0, 0), 0.5))
RIGHT_REST = ((0.35, -0.35, 0.95), axis_angle((0.2, 1.0, 0.1), 1.2))
RIGHT_AWAY = ((0.35, 0.05, 1.00), axis_angle((0.2, 1.0, 0.3), 1.0))

BOX_START = ((0.45, 0.35, 0.78), axis_angle((0, 0, 1), -0.2))
BOX_IN_HAND = ((0.0, -0.08, -0.02), axis_angle((1, 0, 0), -0.4))
LEFT_REST = ((0.35, 0.55, 0.95), axis_angle((0.1, 1.0, -0.2), 1.1))

TABLE = ((0.6, 0.0, 0.72), axis_angle((0, 0, 1), 0.05))
CAMERA = ((0.6, -0.9, 1.45), axis_angle((1.0, 0.1, 0.3), -2.0))
CAMERA_OPTICAL = ((0.01, 0.02, 0.0), (-0.5, 0.5, -0.5, 0.5))


def cup(t):
    s = min_jerk(t, 2.0, 4.0)
    (x, y, z), q = interp(CUP_START, CUP_END, s)
    return ((x, y, z + 0.15 * math.sin(math.pi * s)), q)


def right_hand(t):
    if t < 2.0:
        return interp(RIGHT_REST, compose(CUP_START, inverse(CUP_IN_HAND)), min_jerk(t, 0.5, 2.0))
    if t <= 4.0:
        return compose(cup(t), inverse(CUP_IN_HAND))
    return interp(compose(CUP_END, inverse(CUP_IN_HAND)), RIGHT_AWAY, min_jerk(t, 4.0, 5.5))


def box(t):
    s = min_jerk(t, 2.5, 4.5)
    (x, y, z), q = BOX_START
    return ((x, y, z + 0.2 * s), slerp(q, axis_angle((0, 0, 1), 0.3), s))


def left_hand(t):
    if t < 2.5:
        return interp(LEFT_REST, compose(BOX_START, inverse(BOX_IN_HAND)), min_jerk(t, 1.0, 2.5))
    return compose(box(t), inverse(BOX_IN_HAND))


WORLD_MOTION = {"right_hand": right_hand, "left_hand": left_hand, "cup": cup, "box": box}


def stamps(rate, duration=DURATION):
    """Integer nanoseconds from t = 0, inclusive of the end."""
    count = int(round(duration * rate))
    return [int(round(i * 1e9 / rate)) for i in range(count + 1)]


# ---------------------------------------------------------------- ROS 2 message definitions

SEP = "=" * 80 + "\n"
TIME_DEF = "MSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec\n"
HEADER_DEF = "MSG: std_msgs/Header\nbuiltin_interfaces/Time stamp\nstring frame_id\n"
VECTOR3_DEF = "MSG: geometry_msgs/Vector3\nfloat64 x\nfloat64 y\nfloat64 z\n"
POINT_DEF = "MSG: geometry_msgs/Point\nfloat64 x\nfloat64 y\nfloat64 z\n"
QUATERNION_DEF = "MSG: geometry_msgs/Quaternion\nfloat64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n"
TRANSFORM_DEF = "MSG: geometry_msgs/Transform\nVector3 translation\nQuaternion rotation\n"
TRANSFORM_STAMPED_BODY = "std_msgs/Header header\nstring child_frame_id\nTransform transform\n"
TF_MESSAGE_DEF = (
    "geometry_msgs/TransformStamped[] transforms\n"
    + SEP + "MSG: geometry_msgs/TransformStamped\n" + TRANSFORM_STAMPED_BODY
    + SEP + HEADER_DEF + SEP + TIME_DEF + SEP + TRANSFORM_DEF + SEP + VECTOR3_DEF + SEP + QUATERNION_DEF
)
TRANSFORM_STAMPED_DEF = (
    TRANSFORM_STAMPED_BODY + SEP + HEADER_DEF + SEP + TIME_DEF + SEP + TRANSFORM_DEF + SEP + VECTOR3_DEF
    + SEP + QUATERNION_DEF
)
POSE_STAMPED_DEF = (
    "std_msgs/Header header\nPose pose\n" + SEP + HEADER_DEF + SEP + TIME_DEF + SEP
    + "MSG: geometry_msgs/Pose\nPoint position\nQuaternion orientation\n" + SEP + POINT_DEF + SEP + QUATERNION_DEF
)


def encoder(name, definition):
    return serialize_dynamic(name, definition)[name]


ENCODE_TF = encoder("tf2_msgs/msg/TFMessage", TF_MESSAGE_DEF)
ENCODE_POSE_STAMPED = encoder("geometry_msgs/msg/PoseStamped", POSE_STAMPED_DEF)


def ros_time(ns):
    return {"sec": ns // 1_000_000_000, "nanosec": ns % 1_000_000_000}


def ros_transform(stamp_ns, parent, child, pose):
    (x, y, z), (qx, qy, qz, qw) = pose
    return {
        "header": {"stamp": ros_time(stamp_ns), "frame_id": parent},
        "child_frame_id": child,
        "transform": {
            "translation": {"x": x, "y": y, "z": z},
            "rotation": {"x": qx, "y": qy, "z": qz, "w": qw},
        },
    }


def ros_pose_stamped(stamp_ns, frame, pose):
    (x, y, z), (qx, qy, qz, qw) = pose
    return {
        "header": {"stamp": ros_time(stamp_ns), "frame_id": frame},
        "pose": {"position": {"x": x, "y": y, "z": z}, "orientation": {"x": qx, "y": qy, "z": qz, "w": qw}},
    }


# ---------------------------------------------------------------- writing


class Mcap:
    """A thin wrapper over mcap.writer.Writer that registers schemas and channels by topic."""

    def __init__(self, profile="", **options):
        self.buffer = io.BytesIO()
        self.writer = Writer(self.buffer, **options)
        self.writer.start(profile=profile, library="duet make_mcap.py")
        self.channels = {}
        self.schemas = {}

    def channel(self, topic, schema_name, schema_encoding, schema_data, message_encoding):
        if topic not in self.channels:
            key = (schema_name, schema_encoding)
            if key not in self.schemas:
                self.schemas[key] = self.writer.register_schema(schema_name, schema_encoding, schema_data)
            self.channels[topic] = self.writer.register_channel(topic, message_encoding, self.schemas[key])
        return self.channels[topic]

    def add(self, channel, log_time, data, sequence=0):
        self.writer.add_message(channel, log_time=log_time, data=data, publish_time=log_time, sequence=sequence)

    def bytes(self):
        self.writer.finish()
        return self.buffer.getvalue()


def ros2_channel(mcap, topic, kind):
    if kind == "tf":
        return mcap.channel(topic, "tf2_msgs/msg/TFMessage", "ros2msg", TF_MESSAGE_DEF.encode(), "cdr")
    return mcap.channel(topic, "geometry_msgs/msg/PoseStamped", "ros2msg", POSE_STAMPED_DEF.encode(), "cdr")


def save(path, data):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "wb") as out:
        out.write(data)
    print(f"{os.path.relpath(path, ROOT)}: {len(data)} bytes")


def save_expected(name, rows):
    """rows: (time_s, entity, pose) in world; written sorted by entity then time."""
    rows = sorted(rows, key=lambda row: (row[1], row[0]))
    lines = ["time,entity,x,y,z,qx,qy,qz,qw"]
    for time_s, entity, ((x, y, z), (qx, qy, qz, qw)) in rows:
        lines.append(",".join([repr(time_s), entity] + [repr(v) for v in (x, y, z, qx, qy, qz, qw)]))
    save(os.path.join(TESTS, name + ".expected.txt"), ("\n".join(lines) + "\n").encode())


def jitter(i, scale_ns):
    """Deterministic pseudo-random latency jitter in [0, scale_ns)."""
    return (i * 2654435761) % 1000 * scale_ns // 1000


# ---------------------------------------------------------------- ROS 2 tf demo


def ros2_tf_messages(duration=DURATION):
    """(log_time, topic, message dict) in file order, and the expected world poses."""
    camera_optical = compose(CAMERA, CAMERA_OPTICAL)
    to_optical = inverse(camera_optical)
    events = []
    # The static transforms, published once at the start with an old stamp (it must not matter).
    static_stamp = BASE_NS - 100 * 1_000_000_000
    events.append((BASE_NS - 5_000_000, 0, "/tf_static", {"transforms": [
        ros_transform(static_stamp, "world", "camera", CAMERA),
        ros_transform(static_stamp, "camera", "camera_optical", CAMERA_OPTICAL),
        ros_transform(static_stamp, "world", "table", TABLE),
    ]}))
    expected = []
    hand_stamps = stamps(60, duration)
    for i, ns in enumerate(hand_stamps):
        t = ns / 1e9
        latency = 8_000_000 + jitter(i, 4_000_000)
        if i % 50 == 7:
            latency += 40_000_000  # a late message: logged after the next one
        message = {"transforms": [
            ros_transform(BASE_NS + ns, "/world", "right_hand", right_hand(t)),  # a legacy leading '/'
            ros_transform(BASE_NS + ns, "world", "left_hand", left_hand(t)),
        ]}
        events.append((BASE_NS + ns + latency, 1, "/tf", message))
        expected += [(t, "right_hand", right_hand(t)), (t, "left_hand", left_hand(t))]
    for j, ns in enumerate(stamps(30, duration)):
        t = ns / 1e9
        latency = 35_000_000 + jitter(j + 7, 6_000_000)
        message = {"transforms": [
            ros_transform(BASE_NS + ns, "camera_optical", "cup", compose(to_optical, cup(t))),
            ros_transform(BASE_NS + ns, "camera_optical", "box", compose(to_optical, box(t))),
        ]}
        events.append((BASE_NS + ns + latency, 2, "/tf", message))
        expected += [(t, "cup", cup(t)), (t, "box", box(t))]
    # The table is static and hangs from no moving frame: sampled at the stamps of the densest
    # track (the hands).
    expected += [(ns / 1e9, "table", TABLE) for ns in hand_stamps]
    events.sort(key=lambda event: (event[0], event[1]))
    return [(log, topic, message) for log, _, topic, message in events], expected


def write_ros2_tf(duration=DURATION, **options):
    events, expected = ros2_tf_messages(duration)
    mcap = Mcap(profile="ros2", **options)
    for sequence, (log_time, topic, message) in enumerate(events):
        mcap.add(ros2_channel(mcap, topic, "tf"), log_time, ENCODE_TF(message), sequence)
    return mcap.bytes(), expected


# ---------------------------------------------------------------- Foxglove json demo

FRAME_TRANSFORMS_JSONSCHEMA = json.dumps({
    "title": "foxglove.FrameTransforms",
    "description": "An array of FrameTransform messages",
    "type": "object",
    "properties": {"transforms": {"type": "array", "items": {
        "title": "foxglove.FrameTransform",
        "type": "object",
        "properties": {
            "timestamp": {"type": "object", "properties": {"sec": {"type": "integer"}, "nsec": {"type": "integer"}}},
            "parent_frame_id": {"type": "string"},
            "child_frame_id": {"type": "string"},
            "translation": {"type": "object", "properties": {k: {"type": "number"} for k in "xyz"}},
            "rotation": {"type": "object", "properties": {k: {"type": "number"} for k in "xyzw"}},
        },
    }}},
}).encode()

FOXGLOVE_NAMES = {"right_hand": "RightHand", "left_hand": "LeftHand", "cup": "cup", "box": "box"}


def json_transform(ns, parent, child, pose):
    (x, y, z), (qx, qy, qz, qw) = pose
    return {
        "timestamp": {"sec": ns // 1_000_000_000, "nsec": ns % 1_000_000_000},
        "parent_frame_id": parent,
        "child_frame_id": child,
        "translation": {"x": x, "y": y, "z": z},
        "rotation": {"x": qx, "y": qy, "z": qz, "w": qw},
    }


def write_foxglove_json(duration=DURATION, **options):
    mcap = Mcap(**options)
    channel = mcap.channel("/tf", "foxglove.FrameTransforms", "jsonschema", FRAME_TRANSFORMS_JSONSCHEMA, "json")
    expected = []
    for i, ns in enumerate(stamps(30, duration)):
        t = ns / 1e9
        transforms = []
        for key, motion in WORLD_MOTION.items():
            transforms.append(json_transform(BASE_NS + ns, "world", FOXGLOVE_NAMES[key], motion(t)))
            expected.append((t, FOXGLOVE_NAMES[key], motion(t)))
        data = json.dumps({"transforms": transforms}, separators=(",", ":")).encode()
        mcap.add(channel, BASE_NS + ns + 2_000_000, data, i)
    return mcap.bytes(), expected


# ---------------------------------------------------------------- Foxglove protobuf demo (foxglove-sdk)

MOCAP = ((0.0, 0.0, 0.02), axis_angle((0, 0, 1), 0.1))  # world -> mocap, published once


def write_foxglove_protobuf(path, duration=DURATION, zero_rotation_at=None):
    import foxglove
    from foxglove.channels import FrameTransformChannel, PoseInFrameChannel, PosesInFrameChannel
    from foxglove.messages import FrameTransform, Pose, PoseInFrame, PosesInFrame, Quaternion, Timestamp, Vector3

    def fox_pose(pose):
        (x, y, z), (qx, qy, qz, qw) = pose
        return Pose(position=Vector3(x=x, y=y, z=z), orientation=Quaternion(x=qx, y=qy, z=qz, w=qw))

    def fox_time(ns):
        return Timestamp(ns // 1_000_000_000, ns % 1_000_000_000)

    context = foxglove.Context()
    to_mocap = inverse(MOCAP)
    expected = []
    options = foxglove.mcap.MCAPWriteOptions(compression=foxglove.mcap.MCAPCompression.Zstd, chunk_size=64 * 1024)
    with foxglove.open_mcap(path, allow_overwrite=True, context=context, writer_options=options):
        tf = FrameTransformChannel("/tf", context=context)
        right = PoseInFrameChannel("/right_hand/pose", context=context)
        left = PoseInFrameChannel("/left_hand/pose", context=context)
        objects = PosesInFrameChannel("/objects", context=context)
        (x, y, z), (qx, qy, qz, qw) = MOCAP
        tf.log(FrameTransform(timestamp=fox_time(BASE_NS), parent_frame_id="world", child_frame_id="mocap",
                              translation=Vector3(x=x, y=y, z=z), rotation=Quaternion(x=qx, y=qy, z=qz, w=qw)),
               log_time=BASE_NS)
        for i, ns in enumerate(stamps(30, duration)):
            t = ns / 1e9
            log = BASE_NS + ns + 3_000_000
            if zero_rotation_at is not None and i == zero_rotation_at:
                # proto3 leaves an all-zero quaternion out: the rotation is absent on the wire.
                tf.log(FrameTransform(timestamp=fox_time(BASE_NS + ns), parent_frame_id="mocap",
                                      child_frame_id="cup", translation=Vector3(x=0.5, y=0.0, z=0.8)),
                       log_time=log)
                continue
            right.log(PoseInFrame(timestamp=fox_time(BASE_NS + ns), frame_id="mocap",
                                  pose=fox_pose(compose(to_mocap, right_hand(t)))), log_time=log)
            left.log(PoseInFrame(timestamp=fox_time(BASE_NS + ns), frame_id="mocap",
                                 pose=fox_pose(compose(to_mocap, left_hand(t)))), log_time=log)
            objects.log(PosesInFrame(timestamp=fox_time(BASE_NS + ns), frame_id="mocap",
                                     poses=[fox_pose(compose(to_mocap, cup(t))), fox_pose(compose(to_mocap, box(t)))]),
                        log_time=log)
            expected += [(t, "right_hand", right_hand(t)), (t, "left_hand", left_hand(t)),
                         (t, "objects/0", cup(t)), (t, "objects/1", box(t))]
    with open(path, "rb") as f:
        data = f.read()
    print(f"{os.path.relpath(path, ROOT)}: {len(data)} bytes")
    return expected


# ---------------------------------------------------------------- ROS 2 PoseStamped demo

NATNET_NAMES = {"right_hand": "RightHand", "left_hand": "LeftHand", "cup": "cup", "box": "box"}


def write_pose_stamped(duration=5.0, **options):
    mcap = Mcap(profile="ros2", **options)
    expected = []
    for i, ns in enumerate(stamps(120, duration)):
        t = ns / 1e9
        for key, motion in WORLD_MOTION.items():
            topic = f"/natnet/{NATNET_NAMES[key]}/pose"
            data = ENCODE_POSE_STAMPED(ros_pose_stamped(BASE_NS + ns, "world", motion(t)))
            mcap.add(ros2_channel(mcap, topic, "pose"), BASE_NS + ns + 1_000_000 + jitter(i, 2_000_000), data, i)
            expected.append((t, NATNET_NAMES[key], motion(t)))
    return mcap.bytes(), expected


# ---------------------------------------------------------------- bad and edge inputs


def cdr_be_transform_stamped(stamp_ns, parent, child, pose):
    """A geometry_msgs/TransformStamped in big-endian plain CDR (encapsulation 00 00), by hand."""
    body = bytearray()

    def align(n):
        while len(body) % n:
            body.append(0)

    def string(text):
        align(4)
        raw = text.encode() + b"\0"
        body.extend(struct.pack(">I", len(raw)))
        body.extend(raw)

    body.extend(struct.pack(">iI", stamp_ns // 1_000_000_000, stamp_ns % 1_000_000_000))
    string(parent)
    string(child)
    align(8)
    (x, y, z), (qx, qy, qz, qw) = pose
    body.extend(struct.pack(">7d", x, y, z, qx, qy, qz, qw))
    return b"\x00\x00\x00\x00" + bytes(body)


def write_edge_cases():
    # Unchunked and without any index or summary: only a linear read finds the messages.
    data, _ = write_ros2_tf(duration=1.0, use_chunking=False, index_types=IndexType.NONE, repeat_channels=False,
                            repeat_schemas=False, use_statistics=False, use_summary_offsets=False)
    save(os.path.join(TESTS, "unindexed.mcap"), data)

    # A recorder killed mid-write: small zstd chunks, cut at 60 % of the file (inside a chunk).
    data, _ = write_ros2_tf(duration=3.0, chunk_size=4096)
    save(os.path.join(TESTS, "truncated.mcap"), data[: len(data) * 6 // 10])
    save(os.path.join(TESTS, "truncated.complete.mcap"), data)

    data, _ = write_foxglove_json(duration=2.0, compression=CompressionType.LZ4, chunk_size=8192)
    save(os.path.join(TESTS, "lz4.mcap"), data)

    mcap = Mcap()
    image = mcap.channel("/camera/image_raw", "sensor_msgs/msg/Image", "ros2msg", b"# not needed", "cdr")
    log = mcap.channel("/rosout", "rcl_interfaces/msg/Log", "ros2msg", b"# not needed", "cdr")
    diag = mcap.channel("/diagnostics", "diagnostics", "jsonschema", b"{}", "json")
    for i in range(5):
        mcap.add(image, BASE_NS + i * 33_000_000, b"\x00\x01\x00\x00" + bytes(64))
        mcap.add(log, BASE_NS + i * 33_000_000, b"\x00\x01\x00\x00" + bytes(16))
        mcap.add(diag, BASE_NS + i * 33_000_000, b'{"ok":true}')
    save(os.path.join(TESTS, "bad_no_pose_channels.mcap"), mcap.bytes())

    # A ROS 1 bag converted to MCAP: tf in the ros1 encoding, which the reader does not decode.
    mcap = Mcap(profile="ros1")
    tf = mcap.channel("/tf", "tf2_msgs/TFMessage", "ros1msg", b"geometry_msgs/TransformStamped[] transforms", "ros1")
    mcap.add(tf, BASE_NS, bytes(4))
    save(os.path.join(TESTS, "bad_ros1_tf.mcap"), mcap.bytes())

    # XCDR2 (encapsulation 00 07) in the third message.
    mcap = Mcap(profile="ros2")
    channel = ros2_channel(mcap, "/natnet/RightHand/pose", "pose")
    for i in range(5):
        data = bytearray(ENCODE_POSE_STAMPED(ros_pose_stamped(BASE_NS + i * 10_000_000, "world", right_hand(0.0))))
        if i == 2:
            data[1] = 0x07
        mcap.add(channel, BASE_NS + i * 10_000_000, bytes(data), i)
    save(os.path.join(TESTS, "bad_xcdr2.mcap"), mcap.bytes())

    # NaN in the y translation of the second transform of the fifth /tf message.
    mcap = Mcap(profile="ros2")
    channel = ros2_channel(mcap, "/tf", "tf")
    for i in range(8):
        ns = i * 10_000_000
        cup_pose = cup(0.0)
        if i == 4:
            cup_pose = ((cup_pose[0][0], float("nan"), cup_pose[0][2]), cup_pose[1])
        message = {"transforms": [ros_transform(BASE_NS + ns, "world", "right_hand", right_hand(0.0)),
                                  ros_transform(BASE_NS + ns, "world", "cup", cup_pose)]}
        mcap.add(channel, BASE_NS + ns, ENCODE_TF(message), i)
    save(os.path.join(TESTS, "bad_nan_pose.mcap"), mcap.bytes())

    # A protobuf FrameTransform without a rotation (all-zero, so proto3 leaves it out).
    write_foxglove_protobuf(os.path.join(TESTS, "bad_zero_quaternion.mcap"), duration=0.2, zero_rotation_at=3)

    # Big-endian CDR TransformStamped, unchunked.
    mcap = Mcap(profile="ros2", use_chunking=False)
    channel = mcap.channel("/hand_tf", "geometry_msgs/msg/TransformStamped", "ros2msg",
                           TRANSFORM_STAMPED_DEF.encode(), "cdr")
    for i in range(3):
        ns = i * 100_000_000
        pose = ((0.1 * i, 0.2, 0.3), axis_angle((0, 0, 1), 0.1 * i))
        mcap.add(channel, BASE_NS + ns, cdr_be_transform_stamped(BASE_NS + ns, "world", "right_hand", pose), i)
    save(os.path.join(TESTS, "big_endian.mcap"), mcap.bytes())


def main():
    if len(sys.argv) > 1:
        sys.exit(__doc__)
    data, expected = write_ros2_tf(chunk_size=64 * 1024)
    save(os.path.join(EXAMPLES, "ros2_tf_demo.mcap"), data)
    save_expected("ros2_tf_demo", expected)

    data, expected = write_foxglove_json(chunk_size=64 * 1024)
    save(os.path.join(EXAMPLES, "foxglove_json_demo.mcap"), data)
    save_expected("foxglove_json_demo", expected)

    os.makedirs(EXAMPLES, exist_ok=True)
    expected = write_foxglove_protobuf(os.path.join(EXAMPLES, "foxglove_protobuf_demo.mcap"))
    save_expected("foxglove_protobuf_demo", expected)

    data, expected = write_pose_stamped(chunk_size=64 * 1024)
    save(os.path.join(EXAMPLES, "ros2_pose_stamped_demo.mcap"), data)
    save_expected("ros2_pose_stamped_demo", expected)

    write_edge_cases()

    os.makedirs(SEEDS, exist_ok=True)
    for name in ["unindexed.mcap", "truncated.mcap", "lz4.mcap", "big_endian.mcap", "bad_xcdr2.mcap",
                 "bad_nan_pose.mcap", "bad_zero_quaternion.mcap", "bad_no_pose_channels.mcap"]:
        shutil.copyfile(os.path.join(TESTS, name), os.path.join(SEEDS, name))
    print(f"{os.path.relpath(SEEDS, ROOT)}: seeds copied")


if __name__ == "__main__":
    main()

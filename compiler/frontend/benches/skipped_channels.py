# Measures that channels the MCAP reader skips cost it no memory.
#
# Writes two MCAPs with the same ROS 2 tf poses (3 frames at 30 Hz for 60 s); the second also
# carries 20 non-pose channels of 4 kB random messages at 30 Hz (like camera blobs, 147 MB).
# Then compare the heap peaks of `duet inspect` on both (book/src/speed.md):
#
#   .venv/bin/pip install mcap mcap-ros2-support
#   .venv/bin/python compiler/frontend/benches/skipped_channels.py TFMESSAGE_DEFINITION.txt
#   valgrind --tool=massif --massif-out-file=m.out duet inspect /tmp/bench/poses_and_blobs.mcap
#   grep mem_heap_B m.out | sort -t= -k2 -n | tail -1
#
# TFMESSAGE_DEFINITION.txt is the concatenated ros2msg definition of tf2_msgs/msg/TFMessage
# (as `ros2 interface show` prints it with its dependencies).
import sys, struct, os
from mcap_ros2.writer import Writer as Ros2Writer
def write(path, extra):
    with open(path, "wb") as f:
        w = Ros2Writer(f)
        tf = w.register_msgdef("tf2_msgs/msg/TFMessage", open(sys.argv[1]).read())
        blob = w.register_msgdef("std_msgs/msg/UInt8MultiArray", "std_msgs/MultiArrayLayout layout\nuint8[] data\n================================================================================\nMSG: std_msgs/MultiArrayLayout\nMultiArrayDimension[] dim\nuint32 data_offset\n================================================================================\nMSG: std_msgs/MultiArrayDimension\nstring label\nuint32 size\nuint32 stride\n")
        for k in range(60 * 30):
            t = k / 30.0
            ns = int(t * 1e9)
            msg = {"transforms": [{"header": {"stamp": {"sec": int(t), "nanosec": ns % 1_000_000_000}, "frame_id": "world"}, "child_frame_id": name, "transform": {"translation": {"x": 0.3 + 0.1 * t % 0.5, "y": 0.0, "z": 0.8}, "rotation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}}} for name in ["right_hand", "left_hand", "cup"]]}
            w.write_message(topic="/tf", schema=tf, message=msg, log_time=ns, publish_time=ns)
            if extra:
                for c in range(20):
                    w.write_message(topic=f"/camera_{c}/blob", schema=blob, message={"layout": {"dim": [], "data_offset": 0}, "data": os.urandom(4096)}, log_time=ns, publish_time=ns)
        w.finish()
os.makedirs("/tmp/bench", exist_ok=True)
write("/tmp/bench/poses_only.mcap", False)
write("/tmp/bench/poses_and_blobs.mcap", True)

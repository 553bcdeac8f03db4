#!/usr/bin/env python3
"""The official MCAP Python reader and writer (mcap, mcap-ros2-support) against calibd's tapes.

decode TAPE OUT.json [TOPIC...]   decode every message (of TOPICs) with mcap_ros2's reader;
                                  write [{topic, log_time, type, msg}] with bytes as hex.
write SCHEMAS.json TAPE OUT.json  write a tape with mcap_ros2's writer from the ros2msg schema
                                  texts given, and the messages it wrote as JSON.
"""
import json
import sys


def plain(v):
    """A decoded ROS 2 message as JSON-able data; byte arrays as hex strings."""
    if hasattr(v, "__slots__"):
        return {k: plain(getattr(v, k)) for k in v.__slots__ if not k.startswith("_")}
    if isinstance(v, (bytes, bytearray, memoryview)):
        return bytes(v).hex()
    if isinstance(v, (list, tuple)):
        return [plain(x) for x in v]
    return v


def decode(tape, out, topics):
    from mcap_ros2.reader import read_ros2_messages

    rows = []
    for m in read_ros2_messages(tape, topics=topics or None):
        rows.append({
            "topic": m.channel.topic,
            "log_time": m.log_time_ns,
            "type": m.schema.name,
            "msg": plain(m.ros_msg),
        })
    with open(out, "w") as f:
        json.dump(rows, f)
    print(f"decoded {len(rows)} messages")


def header(t, frame):
    return {"stamp": {"sec": int(t), "nanosec": int(round((t - int(t)) * 1e9))}, "frame_id": frame}


def write(schemas_json, tape, out):
    from mcap_ros2.writer import Writer

    schemas = json.load(open(schemas_json))
    rows = []
    with open(tape, "wb") as f:
        w = Writer(f)
        ids = {name: w.register_msgdef(name, text) for name, text in schemas.items()}
        for k in range(50):
            t = 100.0 + 0.1 * k
            scan = {
                "header": header(t, "laser"), "angle_min": -1.5, "angle_max": 1.5, "angle_increment": 0.5,
                "time_increment": 0.0, "scan_time": 0.1, "range_min": 0.1, "range_max": 30.0,
                "ranges": [1.0 + 0.25 * i + k for i in range(7)], "intensities": [],
            }
            odom = {
                "header": header(t, "odom"), "child_frame_id": "base_link",
                "pose": {"pose": {"position": {"x": 0.5 * k, "y": -0.25 * k, "z": 0.0},
                                  "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}},
                         "covariance": [0.01 * i for i in range(36)]},
                "twist": {"twist": {"linear": {"x": 0.5, "y": 0.0, "z": 0.0}, "angular": {"x": 0.0, "y": 0.0, "z": 0.1}},
                          "covariance": [0.0] * 36},
            }
            image = {
                "header": header(t, "cam_color_optical_frame"), "height": 2, "width": 3, "encoding": "rgb8",
                "is_bigendian": 0, "step": 9, "data": bytes((i * 7 + k) % 256 for i in range(18)),
            }
            event = {"header": header(t, "map"), "kind": 2, "name": f"mark{k}", "x": 0.5 * k, "y": 1.25}
            log = int(t * 1e9) + 1000
            for topic, name, msg in [("/scan", "sensor_msgs/msg/LaserScan", scan), ("/odom", "nav_msgs/msg/Odometry", odom),
                                     ("/cam/color/image_raw", "sensor_msgs/msg/Image", image),
                                     ("/drive/events", "calibd_msgs/msg/DriveEvent", event)]:
                w.write_message(topic=topic, schema=ids[name], message=msg, log_time=log, publish_time=log)
                rows.append({"topic": topic, "log_time": log, "type": name, "msg": msg})
        w.finish()
    for r in rows:
        if r["type"] == "sensor_msgs/msg/Image":
            r["msg"]["data"] = r["msg"]["data"].hex()
    with open(out, "w") as f:
        json.dump(rows, f)
    print(f"wrote {len(rows)} messages")


if __name__ == "__main__":
    if sys.argv[1] == "decode":
        decode(sys.argv[2], sys.argv[3], sys.argv[4:])
    elif sys.argv[1] == "write":
        write(sys.argv[2], sys.argv[3], sys.argv[4])
    else:
        sys.exit(__doc__)

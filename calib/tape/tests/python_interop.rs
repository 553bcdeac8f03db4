//! The official Python MCAP reader and writer (`mcap`, `mcap-ros2-support`; `.ci/run` installs
//! them) against our tapes: they decode every message we write with the same field values, and
//! we read what they write and what ROS 2 (rosbag2) wrote.

mod common;
use calib_tape::msg::*;
use calib_tape::{RawMessage, Tape, TapeOptions};
use serde_json::Value;
use std::path::Path;
use std::process::Command;

fn python(args: &[&str]) {
    let script = calib_testdata::workspace_root().join("tests/python/mcap_interop.py");
    let out = Command::new("python3").arg(&script).args(args).output().expect(
        "python3 is needed for the interop tests (install python3, then `pip install mcap mcap-ros2-support`)",
    );
    assert!(
        out.status.success(),
        "{} failed (are `mcap` and `mcap-ros2-support` installed? pip install mcap mcap-ros2-support):\n{}",
        script.display(),
        String::from_utf8_lossy(&out.stderr)
    );
}

/// Our decoding of a message as JSON, byte arrays as hex like the Python side.
fn ours(m: &RawMessage) -> Value {
    let v = match m.type_name.as_str() {
        "sensor_msgs/msg/Image" => serde_json::to_value(m.decode::<Image>().unwrap()),
        "sensor_msgs/msg/CompressedImage" => {
            serde_json::to_value(m.decode::<CompressedImage>().unwrap())
        }
        "sensor_msgs/msg/CameraInfo" => serde_json::to_value(m.decode::<CameraInfo>().unwrap()),
        "sensor_msgs/msg/LaserScan" => serde_json::to_value(m.decode::<LaserScan>().unwrap()),
        "nav_msgs/msg/Odometry" => serde_json::to_value(m.decode::<Odometry>().unwrap()),
        "tf2_msgs/msg/TFMessage" => serde_json::to_value(m.decode::<TFMessage>().unwrap()),
        "geometry_msgs/msg/PoseStamped" => serde_json::to_value(m.decode::<PoseStamped>().unwrap()),
        "calibd_msgs/msg/DriveEvent" => serde_json::to_value(m.decode::<DriveEvent>().unwrap()),
        other => panic!("no decoder for {other}"),
    };
    bytes_as_hex(v.unwrap())
}

fn bytes_as_hex(v: Value) -> Value {
    match v {
        Value::Object(map) => Value::Object(
            map.into_iter()
                .map(|(k, v)| match (&k[..], &v) {
                    ("data", Value::Array(a)) => {
                        let hex: String = a
                            .iter()
                            .map(|b| format!("{:02x}", b.as_u64().unwrap()))
                            .collect();
                        (k, Value::String(hex))
                    }
                    _ => (k, bytes_as_hex(v)),
                })
                .collect(),
        ),
        other => other,
    }
}

/// Equal field for field; numbers to float32 precision (the JSON of a float32 differs in the last digits).
fn same(a: &Value, b: &Value, path: &str) {
    match (a, b) {
        (Value::Number(x), Value::Number(y)) => {
            let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
            assert!(
                (x - y).abs() <= 1e-6 * x.abs().max(1.0),
                "{path}: {x} != {y}"
            );
        }
        (Value::Object(x), Value::Object(y)) => {
            assert_eq!(
                x.keys().collect::<Vec<_>>(),
                y.keys().collect::<Vec<_>>(),
                "{path}: fields"
            );
            for (k, v) in x {
                same(v, &y[k], &format!("{path}.{k}"));
            }
        }
        (Value::Array(x), Value::Array(y)) => {
            assert_eq!(x.len(), y.len(), "{path}: length");
            for (i, (p, q)) in x.iter().zip(y).enumerate() {
                same(p, q, &format!("{path}[{i}]"));
            }
        }
        _ => assert_eq!(a, b, "{path}"),
    }
}

fn decoded_by_python(tape: &Path, topics: &[&str]) -> Vec<Value> {
    let out = tape.with_extension("py.json");
    let mut args = vec!["decode", tape.to_str().unwrap(), out.to_str().unwrap()];
    args.extend_from_slice(topics);
    python(&args);
    serde_json::from_str(&std::fs::read_to_string(out).unwrap()).unwrap()
}

#[test]
fn the_official_reader_decodes_every_message_we_write() {
    let dir = calib_testdata::scratch("py_decode");
    let path = dir.join("drive.mcap");
    common::write_drive(&path, 0.6, TapeOptions::default());
    let theirs = decoded_by_python(&path, &[]);
    let tape = Tape::open(&path).unwrap();
    let mine: Vec<RawMessage> = tape.messages(&[]).unwrap().map(Result::unwrap).collect();
    assert_eq!(theirs.len(), mine.len());
    let mut types = std::collections::BTreeSet::new();
    for (t, m) in theirs.iter().zip(&mine) {
        assert_eq!(t["topic"], m.topic.as_str());
        assert_eq!(t["log_time"].as_u64().unwrap(), m.log_time);
        assert_eq!(t["type"], m.type_name.as_str());
        same(&ours(m), &t["msg"], &m.topic);
        types.insert(m.type_name.clone());
    }
    assert_eq!(
        types.len(),
        ALL_TYPES.len(),
        "every message type checked: {types:?}"
    );
}

#[test]
fn we_read_what_the_official_writer_writes() {
    let dir = calib_testdata::scratch("py_write");
    let schemas: serde_json::Map<String, Value> = [
        LaserScan::TYPE,
        Odometry::TYPE,
        Image::TYPE,
        DriveEvent::TYPE,
    ]
    .iter()
    .map(|t| (t.to_string(), Value::String(schema_text(t))))
    .collect();
    let (sj, tape_path, out) = (
        dir.join("schemas.json"),
        dir.join("py.mcap"),
        dir.join("written.json"),
    );
    std::fs::write(&sj, Value::Object(schemas).to_string()).unwrap();
    python(&[
        "write",
        sj.to_str().unwrap(),
        tape_path.to_str().unwrap(),
        out.to_str().unwrap(),
    ]);
    let written: Vec<Value> = serde_json::from_str(&std::fs::read_to_string(out).unwrap()).unwrap();
    let tape = Tape::open(&tape_path).unwrap();
    assert_eq!(tape.profile(), "ros2");
    let mine: Vec<RawMessage> = tape.messages(&[]).unwrap().map(Result::unwrap).collect();
    assert_eq!(mine.len(), written.len());
    for (m, w) in mine.iter().zip(&written) {
        assert_eq!(w["topic"], m.topic.as_str());
        assert_eq!(w["log_time"].as_u64().unwrap(), m.log_time);
        same(&ours(m), &w["msg"], &m.topic);
    }
}

#[test]
fn we_read_the_ros2_bag_as_the_official_reader_does() {
    let Some(bag) = calib_testdata::shared("mcap/nav2_turtlebot.mcap", "ros2_bag_interop") else {
        return;
    };
    let tape = Tape::open(&bag).unwrap();
    assert_eq!(tape.profile(), "ros2");
    assert!(tape.indexed());
    let topics = ["/odom", "/tf_static"];
    // A link to the shared bag in a scratch folder, so the Python side writes its JSON there.
    let link = calib_testdata::scratch("ros2_bag").join("bag.mcap");
    std::os::unix::fs::symlink(bag.canonicalize().unwrap(), &link).unwrap();
    let theirs = decoded_by_python(&link, &topics);
    let mine: Vec<RawMessage> = tape
        .messages(&topics)
        .unwrap()
        .map(Result::unwrap)
        .collect();
    assert_eq!(mine.iter().filter(|m| m.topic == "/odom").count(), 2639);
    assert_eq!(theirs.len(), mine.len());
    for (t, m) in theirs.iter().zip(&mine) {
        assert_eq!(
            (
                t["topic"].as_str().unwrap(),
                t["log_time"].as_u64().unwrap()
            ),
            (m.topic.as_str(), m.log_time)
        );
        same(&ours(m), &t["msg"], &m.topic);
    }
}

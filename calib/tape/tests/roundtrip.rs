//! Every message type written to a tape reads back field for field; metadata and QoS survive.

mod common;
use calib_tape::msg::*;
use calib_tape::{topics, Compression, Tape, TapeInfo, TapeOptions, TAPE_METADATA};

fn roundtrip<M: RosMessage + PartialEq + std::fmt::Debug>(m: M) {
    let bytes = calib_tape::encode(&m).unwrap();
    assert_eq!(
        &bytes[..4],
        &[0, 1, 0, 0],
        "little-endian CDR encapsulation"
    );
    let back: M = calib_tape::decode(&bytes).unwrap();
    assert_eq!(back, m);
}

#[test]
fn every_message_type_round_trips_through_cdr() {
    roundtrip(common::scan(1.5, 3));
    roundtrip(common::odom(2.25));
    roundtrip(common::depth(0.1, 1));
    roundtrip(common::color(0.1, 1));
    roundtrip(common::jpeg(0.1, 1));
    roundtrip(common::info(0.1));
    roundtrip(common::tf_static());
    roundtrip(common::gt(7.0));
    roundtrip(common::event(1.0, DriveEvent::REFERENCE_POINT, "door"));
}

#[test]
fn known_cdr_bytes_of_a_header() {
    // Header { stamp: 1.5 s, frame_id: "ab" } as ROS 2 writes it.
    let h = PoseStamped {
        header: Header::new(1.5, "ab"),
        pose: Pose::default(),
    };
    let b = calib_tape::encode(&h).unwrap();
    let expected_head = [
        0, 1, 0, 0, 1, 0, 0, 0, 0x00, 0x65, 0xcd, 0x1d, 3, 0, 0, 0, b'a', b'b', 0,
    ];
    assert_eq!(&b[..expected_head.len()], &expected_head);
    // Padding to 8 before the first float64, then position 0,0,0 and quaternion 0,0,0,1.
    assert_eq!(b.len(), 4 + 16 + 56);
    assert_eq!(&b[b.len() - 8..], &1.0f64.to_le_bytes());
}

#[test]
fn tape_reads_back_every_message_in_log_time_order() {
    for compression in [Compression::Lz4, Compression::Zstd, Compression::None] {
        let dir = calib_testdata::scratch(&format!("roundtrip_{compression:?}"));
        let path = dir.join("drive.mcap");
        let written = common::write_drive(
            &path,
            2.0,
            TapeOptions {
                compression,
                chunk_size: 256 << 10,
                ..TapeOptions::default()
            },
        );
        let tape = Tape::open(&path).unwrap();
        assert_eq!(tape.profile(), "ros2");
        assert!(tape.truncated().is_none());
        let read: Vec<_> = tape.messages(&[]).unwrap().map(|m| m.unwrap()).collect();
        assert_eq!(read.len(), written.len());
        for (r, w) in read.iter().zip(&written) {
            assert_eq!((&r.topic, r.log_time, &r.data), (&w.0, w.1, &w.2));
        }
        let scans = tape.read::<LaserScan>(topics::SCAN).unwrap();
        assert_eq!(scans.len(), 80);
        assert_eq!(scans[3].1, common::scan(15.0 / 200.0, 15));
        let info = TapeInfo::from_metadata(tape.metadata(TAPE_METADATA).unwrap()).unwrap();
        assert_eq!(info.robot, "testbot");
        assert_eq!(info.devices[0].serial, "1234");
        let tf = tape
            .topics()
            .into_iter()
            .find(|t| t.topic == topics::TF_STATIC)
            .unwrap();
        assert_eq!(tf.type_name, "tf2_msgs/msg/TFMessage");
        assert_eq!(tf.count, 1);
        assert!(tf.metadata["offered_qos_profiles"].contains("transient_local"));
    }
}

#[test]
fn chosen_topics_only_and_wrong_type_refused() {
    let dir = calib_testdata::scratch("chosen_topics");
    let path = dir.join("drive.mcap");
    let written = common::write_drive(&path, 1.0, TapeOptions::default());
    let tape = Tape::open(&path).unwrap();
    let odom: Vec<_> = tape
        .messages(&[topics::ODOM, topics::EVENTS])
        .unwrap()
        .map(|m| m.unwrap())
        .collect();
    let expected = written
        .iter()
        .filter(|w| w.0 == topics::ODOM || w.0 == topics::EVENTS)
        .count();
    assert_eq!(odom.len(), expected);
    assert!(odom.windows(2).all(|w| w[0].log_time <= w[1].log_time));
    assert_eq!(tape.messages(&["/nonexistent"]).unwrap().count(), 0);
    let err = tape.read::<Image>(topics::SCAN).unwrap_err().to_string();
    assert!(
        err.contains("/scan holds sensor_msgs/msg/LaserScan, not sensor_msgs/msg/Image"),
        "{err}"
    );
}

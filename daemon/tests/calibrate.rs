//! `calibctl calibrate` end to end on a simulated straight drive: the files, the JSON schema of
//! issue 7 (printed and written), and the refusal with its reason.

mod common;

use common::calibctl;

#[test]
fn calibrate_writes_and_prints_the_extrinsics_schema() {
    let dir = calib_testdata::scratch("cli_calibrate");
    let s = |p: &std::path::Path| p.to_str().unwrap().to_string();
    let (tape, out) = (dir.join("straight.mcap"), dir.join("cal"));
    calibctl(&[
        "simulate",
        "--scenario",
        "straight",
        "--seed",
        "1",
        "--color-scale",
        "0.25",
        "-o",
        &s(&tape),
    ]);
    let printed = calibctl(&[
        "calibrate",
        &s(&tape),
        "-o",
        &s(&out),
        "--camera",
        "kinect2",
        "--json",
    ]);
    let v: serde_json::Value = serde_json::from_str(&printed).expect("--json prints JSON");
    let written: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("extrinsics.json")).unwrap())
            .unwrap();
    assert_eq!(v, written);
    let c = &v["cameras"]["kinect2"];
    let mut keys: Vec<&str> = c.as_object().unwrap().keys().map(String::as_str).collect();
    keys.sort();
    assert_eq!(
        keys,
        [
            "child",
            "height_source",
            "parent",
            "quaternion_xyzw",
            "reason",
            "rpy_deg",
            "scale",
            "stddev",
            "time_offset_s",
            "verdict",
            "xyz_m"
        ]
    );
    assert_eq!(
        (c["parent"].as_str(), c["child"].as_str()),
        (Some("base_link"), Some("kinect2_link"))
    );
    assert_eq!(c["xyz_m"].as_array().unwrap().len(), 3);
    assert!(c["stddev"]["xyz_m"].is_array() && c["stddev"]["rpy_deg"].is_array());
    // A straight line determines no mount: refused, with the reason, the numbers null.
    assert_eq!(c["verdict"], "refused");
    assert!(
        c["reason"].as_str().unwrap().contains("straight"),
        "{}",
        c["reason"]
    );
    assert!(c["xyz_m"][0].is_null() && c["quaternion_xyzw"].is_null());
    // The tape is simulated: the truth error is there, with the same shape.
    let e = &v["ground_truth_error"]["kinect2"];
    assert!(e["xyz_m"].is_array() && e["rpy_deg"].is_array() && e.get("time_offset_s").is_some());
    for f in [
        "extrinsics.yaml",
        "extrinsics.urdf.xacro",
        "report.json",
        "slam2d/trajectory.tum",
        "vslam/kinect2/frames.tum",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let urdf = std::fs::read_to_string(out.join("extrinsics.urdf.xacro")).unwrap();
    assert!(urdf.contains("<!-- kinect2: not determined"), "{urdf}");
}

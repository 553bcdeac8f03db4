//! The `offered_qos_profiles` channel metadata that ROS 2 tools read to re-publish a topic.

fn profile(reliability: &str, durability: &str, depth: u32) -> String {
    let never = "\n    sec: 2147483647\n    nsec: 4294967295";
    format!(
        "- history: keep_last\n  depth: {depth}\n  reliability: {reliability}\n  durability: {durability}\n  \
         deadline:{never}\n  lifespan:{never}\n  liveliness: automatic\n  liveliness_lease_duration:{never}\n  \
         avoid_ros_namespace_conventions: false"
    )
}

/// The QoS a topic is offered with: `/tf_static` is latched (transient local), sensor streams
/// best effort as ROS 2 drivers publish them, everything else reliable.
pub fn offered_qos_profiles(topic: &str, type_name: &str) -> String {
    if topic == crate::topics::TF_STATIC {
        profile("reliable", "transient_local", 1)
    } else if matches!(
        type_name,
        "sensor_msgs/msg/Image" | "sensor_msgs/msg/CompressedImage" | "sensor_msgs/msg/LaserScan"
    ) {
        profile("best_effort", "volatile", 5)
    } else {
        profile("reliable", "volatile", 10)
    }
}

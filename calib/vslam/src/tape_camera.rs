//! One camera of a tape: its color and depth topics, the imagers' intrinsics from their
//! `CameraInfo` topics and the depth → color transform from `/tf_static`.

use crate::{Result, VslamError};
use calib_geom::Pose3;
use calib_register::{DepthKind, Distortion, Intrinsics};
use calib_tape::msg::{CameraInfo, TFMessage};
use calib_tape::{topics, Tape};

/// The topics one camera's pass reads.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CameraTopics {
    /// The color topic (`image_raw`, else `image_raw/compressed`).
    pub color: String,
    /// Whether the color topic holds `CompressedImage` (JPEG or PNG).
    pub compressed: bool,
    /// The depth topic: `depth_registered/image_raw` when present, else `depth/image_raw`.
    pub depth: String,
    /// Which depth that topic holds.
    pub kind: DepthKind,
}

fn topic_err(topic: &str, msg: impl Into<String>) -> VslamError {
    VslamError::Topic {
        topic: topic.into(),
        msg: msg.into(),
    }
}

impl CameraTopics {
    /// The topics of camera `cam`, or `None` when it lacks color or depth.
    pub fn find(tape: &Tape, cam: &str) -> Option<CameraTopics> {
        let has = |t: &str| tape.topic_type(t).is_some();
        let (color, compressed) = if has(&topics::color_image(cam)) {
            (topics::color_image(cam), false)
        } else if has(&topics::color_compressed(cam)) {
            (topics::color_compressed(cam), true)
        } else {
            return None;
        };
        let kind = [DepthKind::Registered, DepthKind::Raw]
            .into_iter()
            .find(|k| has(&k.topic(cam)))?;
        Some(CameraTopics {
            color,
            compressed,
            depth: kind.topic(cam),
            kind,
        })
    }
}

/// The first `CameraInfo` on `topic`; an error naming the topic when there is none.
pub fn first_info(tape: &Tape, topic: &str) -> Result<CameraInfo> {
    if tape.topic_type(topic).is_none() {
        return Err(topic_err(
            topic,
            "missing: the camera's intrinsics are needed",
        ));
    }
    let first = tape.messages(&[topic])?.next();
    match first {
        Some(m) => Ok(m?.decode::<CameraInfo>()?),
        None => Err(topic_err(
            topic,
            "has no message: the camera's intrinsics are needed",
        )),
    }
}

/// Intrinsics of a `CameraInfo` (plumb_bob or no distortion); errors name the field.
pub fn intrinsics_of(info: &CameraInfo, topic: &str) -> Result<Intrinsics> {
    let [fx, _, cx, _, fy, cy, ..] = info.k;
    if info.width == 0 || info.height == 0 {
        return Err(topic_err(
            topic,
            format!("width/height: {}x{} is empty", info.width, info.height),
        ));
    }
    if !(fx > 0.0
        && fy > 0.0
        && fx.is_finite()
        && fy.is_finite()
        && cx.is_finite()
        && cy.is_finite())
    {
        return Err(topic_err(
            topic,
            format!("k: focal lengths must be finite and positive, got fx {fx} fy {fy} (an all-zero CameraInfo?)"),
        ));
    }
    let dist = match (info.distortion_model.as_str(), info.d.len()) {
        (_, 0) => Distortion::default(),
        ("plumb_bob" | "rational_polynomial", n) if n >= 5 => {
            if info.distortion_model == "rational_polynomial" && info.d[5..].iter().any(|&v| v != 0.0) {
                return Err(topic_err(topic, "d: rational_polynomial terms k4..k6 are not supported"));
            }
            Distortion::from_opencv(&info.d[..5])
                .ok_or_else(|| topic_err(topic, format!("d: {:?} is not finite", info.d)))?
        }
        (model, n) => {
            return Err(topic_err(
                topic,
                format!("distortion_model {model:?} with {n} coefficients is not supported (need plumb_bob, 5)"),
            ))
        }
    };
    Ok(Intrinsics {
        dist,
        ..Intrinsics::pinhole(info.width, info.height, fx, fy, cx, cy)
    })
}

/// The frame of a `CameraInfo`, or `fallback` when its header has none.
pub fn frame_of(info: &CameraInfo, fallback: String) -> String {
    if info.header.frame_id.is_empty() {
        fallback
    } else {
        info.header.frame_id.clone()
    }
}

/// `p_color = T · p_depth`, from the two frames' chains through `/tf_static` to a common root.
pub fn depth_to_color(tape: &Tape, depth_frame: &str, color_frame: &str) -> Result<Pose3> {
    let tf: Vec<TFMessage> = if tape.topic_type(topics::TF_STATIC).is_some() {
        tape.read::<TFMessage>(topics::TF_STATIC)?
            .into_iter()
            .map(|(_, m)| m)
            .collect()
    } else {
        Vec::new()
    };
    let (root_d, t_rd) = chain(&tf, depth_frame);
    let (root_c, t_rc) = chain(&tf, color_frame);
    if root_d != root_c {
        return Err(topic_err(
            topics::TF_STATIC,
            format!("no transform joins {depth_frame} (root {root_d}) and {color_frame} (root {root_c})"),
        ));
    }
    Ok(t_rc.inverse() * t_rd)
}

/// Follows `frame`'s parents (newest transform first): its root frame and the pose in the root.
fn chain(tf: &[TFMessage], frame: &str) -> (String, Pose3) {
    let mut pose = Pose3::identity();
    let mut child = frame.to_string();
    for _ in 0..32 {
        let Some(t) = tf.iter().rev().find_map(|m| m.find(&child)) else {
            break;
        };
        pose = t.transform.to_iso() * pose;
        child = t.header.frame_id.clone();
    }
    (child, pose)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn camera_info_errors_name_the_field() {
        let mut info = CameraInfo::pinhole(0.0, "x", 640, 480, 570.0, 570.0, 319.5, 239.5, &[]);
        assert!(intrinsics_of(&info, "/x/color/camera_info").is_ok());
        info.k = [0.0; 9];
        let e = intrinsics_of(&info, "/x/color/camera_info")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("/x/color/camera_info") && e.contains("k:"),
            "{e}"
        );
        let mut info = CameraInfo::pinhole(0.0, "x", 640, 480, 570.0, 570.0, 319.5, 239.5, &[]);
        info.distortion_model = "equidistant".into();
        info.d = vec![0.1; 4];
        let e = intrinsics_of(&info, "/x/color/camera_info")
            .unwrap_err()
            .to_string();
        assert!(e.contains("distortion_model"), "{e}");
    }
}

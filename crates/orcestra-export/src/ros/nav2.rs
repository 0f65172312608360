//! Nav2 goals and messages for the Scout, as YAML: `nav2_msgs/action/NavigateThroughPoses`
//! (goal), `nav2_msgs/msg/SpeedLimit`, `nav_msgs/msg/Path`.
//!
//! The poses are robot-relative (the episode's record-time base frame). Jazzy's and later
//! bt_navigators transform every pose of a NavigateThroughPoses goal into the global frame
//! when they accept it, so the poses go in `base_link` with stamp 0; Humble's puts the poses
//! on the blackboard as they are (the planner would re-anchor them to the moving robot at
//! every replan), so for Humble the caller transforms them into `map` with the start pose
//! the operator gives ([`navigate_through_poses_yaml_in`]).

use std::f64::consts::{PI, TAU};
use std::fmt::Write as _;
use std::str::FromStr;

use super::RosError;
use super::num::{comment_lines, format_float};
use super::yaml::HEADER_STAMP_ZERO;

/// The ROS 2 distribution a goal is for (the NavigateThroughPoses goal differs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum RosDistro {
    /// Humble: `geometry_msgs/PoseStamped[] poses`, kept in their frame (give `map` poses).
    Humble,
    /// Jazzy: `geometry_msgs/PoseStamped[] poses`, transformed into the global frame on
    /// acceptance.
    #[default]
    Jazzy,
    /// Rolling: `nav2_msgs/PoseStampedArray poses`.
    Rolling,
}

impl FromStr for RosDistro {
    type Err = RosError;

    /// `humble`, `jazzy` or `rolling` (ASCII case-insensitive).
    fn from_str(text: &str) -> Result<Self, Self::Err> {
        match text.to_ascii_lowercase().as_str() {
            "humble" => Ok(Self::Humble),
            "jazzy" => Ok(Self::Jazzy),
            "rolling" => Ok(Self::Rolling),
            _ => Err(RosError::UnknownDistro(text.to_string())),
        }
    }
}

/// The header of a Scout pose: stamp 0, frame `frame`.
fn header(frame: &str) -> String {
    format!("{{stamp: {{sec: 0, nanosec: 0}}, frame_id: {frame}}}")
}

/// A `nav2_msgs/action/NavigateThroughPoses` goal: `base_from_poses` (`[x, y, yaw]`, m and
/// rad, in `base_link`) as PoseStamped in `base_link`, stamp 0, orientation the unit
/// quaternion about z (yaw wrapped to (-pi, pi], so w >= 0), and `behavior_tree: ''`.
/// Humble and Jazzy: `poses:` is a list of PoseStamped; Rolling: `poses:` is a
/// `nav2_msgs/PoseStampedArray` `{header, poses}`.
///
/// Refused: no poses, a non-finite coordinate (naming the pose).
pub fn navigate_through_poses_yaml(
    comments: &[String],
    base_from_poses: &[[f64; 3]],
    distro: RosDistro,
) -> Result<String, RosError> {
    navigate_through_poses_yaml_in(comments, base_from_poses, distro, "base_link")
}

/// [`navigate_through_poses_yaml`] with the poses in `frame` (`map` for Humble, whose
/// bt_navigator does not transform them on acceptance).
pub fn navigate_through_poses_yaml_in(
    comments: &[String],
    base_from_poses: &[[f64; 3]],
    distro: RosDistro,
    frame: &str,
) -> Result<String, RosError> {
    if base_from_poses.is_empty() {
        return Err(RosError::NoPoses);
    }
    let mut out = String::new();
    comment_lines(&mut out, comments);
    match distro {
        RosDistro::Humble | RosDistro::Jazzy => {
            out.push_str("poses:\n");
            push_pose_list(&mut out, "", base_from_poses, frame)?;
        }
        RosDistro::Rolling => {
            let _ = writeln!(out, "poses:\n  header: {}\n  poses:", header(frame));
            push_pose_list(&mut out, "  ", base_from_poses, frame)?;
        }
    }
    out.push_str("behavior_tree: ''\n");
    Ok(out)
}

/// A `nav2_msgs/msg/SpeedLimit` for `/speed_limit`: header stamp 0 (no frame),
/// `percentage: true`, `speed_limit` = `percentage` (% of the controller's maximum speed).
///
/// Refused: a percentage that is not finite or not in (0, 100] (Nav2 reads 0 as "no limit").
pub fn speed_limit_yaml(comments: &[String], percentage: f64) -> Result<String, RosError> {
    if !(percentage > 0.0 && percentage <= 100.0) {
        return Err(RosError::SpeedLimitOutOfRange { percentage });
    }
    let mut out = String::new();
    comment_lines(&mut out, comments);
    let _ = writeln!(
        out,
        "header: {{stamp: {HEADER_STAMP_ZERO}, frame_id: ''}}\npercentage: true\nspeed_limit: {}",
        format_float(percentage)
    );
    Ok(out)
}

/// A `nav_msgs/msg/Path` in `base_link` (stamp 0) through `poses` (`[x, y, yaw]`), for RViz.
/// An empty path is written as `poses: []`.
///
/// Refused: a non-finite coordinate (naming the pose).
pub fn path_yaml(comments: &[String], poses: &[[f64; 3]]) -> Result<String, RosError> {
    path_yaml_in(comments, poses, "base_link")
}

/// [`path_yaml`] with the poses in `frame`.
pub fn path_yaml_in(
    comments: &[String],
    poses: &[[f64; 3]],
    frame: &str,
) -> Result<String, RosError> {
    let mut out = String::new();
    comment_lines(&mut out, comments);
    let _ = writeln!(out, "header: {}", header(frame));
    if poses.is_empty() {
        out.push_str("poses: []\n");
    } else {
        out.push_str("poses:\n");
        push_pose_list(&mut out, "", poses, frame)?;
    }
    Ok(out)
}

/// The unit quaternion `[x, y, z, w]` of a rotation by `yaw` about z, with yaw wrapped to
/// (-pi, pi] so that w >= 0.
pub fn yaw_quaternion(yaw: f64) -> [f64; 4] {
    let mut wrapped = yaw.rem_euclid(TAU);
    if wrapped > PI {
        wrapped -= TAU;
    }
    let half = wrapped / 2.0;
    [0.0, 0.0, half.sin(), half.cos()]
}

/// `- header: … / pose: …` items at `indent`.
fn push_pose_list(
    out: &mut String,
    indent: &str,
    poses: &[[f64; 3]],
    frame: &str,
) -> Result<(), RosError> {
    for (index, pose) in poses.iter().enumerate() {
        for (field, value) in ["x", "y", "yaw"].into_iter().zip(pose) {
            if !value.is_finite() {
                return Err(RosError::NonFinitePose {
                    pose: index,
                    field,
                    value: *value,
                });
            }
        }
        let [x, y, yaw] = *pose;
        let [qx, qy, qz, qw] = yaw_quaternion(yaw);
        let f = format_float;
        let _ = writeln!(out, "{indent}- header: {}", header(frame));
        let _ = writeln!(
            out,
            "{indent}  pose: {{position: {{x: {}, y: {}, z: 0.0}}, orientation: {{x: {}, y: {}, z: {}, w: {}}}}}",
            f(x),
            f(y),
            f(qx),
            f(qy),
            f(qz),
            f(qw)
        );
    }
    Ok(())
}

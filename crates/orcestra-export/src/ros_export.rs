//! ROS 2 exports: an arm's `JointTrajectory` for `joint_trajectory_controller` (the move to
//! `q0` as its own goal; a rosbag2 beside the YAML when it is too large for `ros2 topic
//! pub`), the Scout's Nav2 `NavigateThroughPoses` goal in `base_link`, the G1's `arm_sdk`
//! stream.

use orcestra_plan::{JointTrajectory, JointTrajectoryPoint, RobotModel};

use crate::number::fixed;
use crate::ros::RosDistro;
use crate::{
    ArmProgram, BaseProgram, Export, ExportError, ExportFile, ExportFormat, ExportJob,
    ExportOptions, ExportSummary, HumanoidProgram, KukaNames, header, peak_joint, ros,
};

/// `ros2 topic pub` takes one argument of at most 128 KiB: above this the YAML also goes
/// into a bag.
pub const YAML_ARGUMENT_LIMIT_BYTES: usize = 120_000;
/// The move to `q0` runs at this fraction of ρ·v_max.
const Q0_SPEED_FRACTION: f64 = 0.25;
/// The G1 `arm_sdk` stream period, s (50 Hz).
const ARM_SDK_PERIOD_S: f64 = 0.02;
/// The `arm_sdk` weight ramps over this long at each end, s (0.2 per second, as Unitree's
/// own arm_sdk example): the arms blend from wherever the locomotion controller holds them
/// to the start of the motion, and back.
const ARM_SDK_RAMP_S: f64 = 5.0;

/// The controller topic and joint names of an arm.
fn controller(arm: &ArmProgram, options: &ExportOptions) -> (&'static str, Vec<String>) {
    match (&arm.model, options.kuka_names) {
        (RobotModel::Kr600Fortec, KukaNames::Experimental) => (
            "/joint_trajectory_controller/joint_trajectory",
            (1..=6).map(|i| format!("joint_a{i}")).collect(),
        ),
        (RobotModel::Kr600Fortec, KukaNames::Kroshu) => (
            "/joint_trajectory_controller/joint_trajectory",
            arm.joint_names.clone(),
        ),
        _ => (
            "/scaled_joint_trajectory_controller/joint_trajectory",
            arm.joint_names.clone(),
        ),
    }
}

pub(crate) fn arm(
    job: &ExportJob,
    arm: &ArmProgram,
    options: &ExportOptions,
    stem: &str,
) -> Result<Export, ExportError> {
    let rate = job.provenance.playback_rate;
    let (topic, names) = controller(arm, options);
    let approach_s = approach_time(arm, options, rate)?;
    let summary = format!(
        "{} points, {} s from q0; send {stem}.approach.yaml first ({} s to q0)",
        arm.trajectory.points.len(),
        fixed(arm.trajectory.duration(), 3),
        fixed(approach_s, 1)
    );
    let points = at_rest_at_the_end(&arm.trajectory.points);
    let marks = marks(arm);
    let comments = header::provenance_lines(job, options, &summary);
    // Too long for one `ros2 topic pub` argument: the bag carries it.
    let unsent = ros::joint_trajectory_yaml(&comments, &names, &points, &marks)?;
    let bag = unsent.len() > YAML_ARGUMENT_LIMIT_BYTES;
    let send = if bag {
        format!(
            "send: ros2 bag play {stem}_bag (this file is too long for one ros2 topic pub argument; ros2 topic pub --yaml-file {stem}.yaml on Kilted and later)"
        )
    } else {
        format!(
            "send: ros2 topic pub --once -w 1 {topic} {} \"$(cat {stem}.yaml)\"",
            ros::JOINT_TRAJECTORY_TYPE
        )
    };
    let with_send = |mut c: Vec<String>, line: String| {
        c.push(line);
        c
    };
    let yaml = ros::joint_trajectory_yaml(&with_send(comments, send), &names, &points, &marks)?;
    let approach = approach_yaml(job, options, stem, topic, &names, arm.q0(), approach_s)?;
    let mut files = vec![
        ExportFile::Text {
            name: format!("{stem}.yaml"),
            text: yaml,
        },
        ExportFile::Text {
            name: format!("{stem}.approach.yaml"),
            text: approach,
        },
    ];
    if bag {
        files.push(ExportFile::Bag {
            name: format!("{stem}_bag"),
            topic: topic.to_owned(),
            type_name: ros::JOINT_TRAJECTORY_TYPE.to_owned(),
            definition: ros::JOINT_TRAJECTORY_MSG.to_owned(),
            messages: vec![(0, ros::joint_trajectory_cdr(&names, &points)?)],
        });
    }
    Ok(Export {
        summary: ExportSummary {
            format: ExportFormat::Ros2,
            files: files.iter().map(|f| f.name().to_owned()).collect(),
            points: arm.trajectory.points.len(),
            duration_s: arm.trajectory.duration(),
            peak_joint: peak_joint(&arm.trajectory, &arm.limits, rate),
        },
        files,
    })
}

/// The points with the last one exactly at rest: joint_trajectory_controller holds the last
/// point, and refuses one that still moves (`allow_nonzero_velocity_at_trajectory_end`). The
/// motion check has refused a last sample faster than rest already; the pre-solve's last
/// sample carries the one-sided braking acceleration of its final interval.
fn at_rest_at_the_end(points: &[JointTrajectoryPoint]) -> Vec<JointTrajectoryPoint> {
    let mut points = points.to_vec();
    if let Some(last) = points.last_mut() {
        last.velocities.iter_mut().for_each(|v| *v = 0.0);
        last.accelerations.iter_mut().for_each(|a| *a = 0.0);
    }
    points
}

/// The comment marks: a gripper action's note, then `waypoint K` right before its point.
fn marks(arm: &ArmProgram) -> Vec<(usize, String)> {
    let grips = arm
        .gripper_actions
        .iter()
        .map(|(k, e)| (*k, crate::job::gripper_note(e)));
    let waypoints = arm
        .waypoint_samples
        .iter()
        .enumerate()
        .map(|(n, &k)| (k, format!("waypoint {}", n + 1)));
    grips.chain(waypoints).collect()
}

/// The move to `q0` as its own goal: one point, at rest, at `approach_s`.
fn approach_yaml(
    job: &ExportJob,
    options: &ExportOptions,
    stem: &str,
    topic: &str,
    names: &[String],
    q0: &[f64],
    approach_s: f64,
) -> Result<String, ExportError> {
    let zero = vec![0.0; q0.len()];
    let point = JointTrajectoryPoint {
        time_from_start: approach_s,
        positions: q0.to_vec(),
        velocities: zero.clone(),
        accelerations: zero,
    };
    let mut comments = header::provenance_lines(
        job,
        options,
        "the move to q0: send and wait before the path",
    );
    comments.push(format!(
        "send: ros2 topic pub --once -w 1 {topic} {} \"$(cat {stem}.approach.yaml)\"",
        ros::JOINT_TRAJECTORY_TYPE
    ));
    Ok(ros::joint_trajectory_yaml(&comments, names, &[point], &[])?)
}

/// How long the approach to `q0` takes: timed from `--from-joints` when given, else for the
/// worst start (every joint across its range, at most a turn), at a quarter of ρ·v_max.
fn approach_time(arm: &ArmProgram, options: &ExportOptions, rate: f64) -> Result<f64, ExportError> {
    let q0 = arm.q0();
    let travel: Vec<f64> = match &options.from_joints {
        Some(from) if from.len() != q0.len() => {
            return Err(ExportError::InvalidOption(format!(
                "--from-joints has {} values, the arm {} joints",
                from.len(),
                q0.len()
            )));
        }
        Some(from) => from.iter().zip(q0).map(|(a, b)| (a - b).abs()).collect(),
        None => arm
            .limits
            .iter()
            .map(|l| (l.upper - l.lower).min(std::f64::consts::TAU))
            .collect(),
    };
    let time = travel
        .iter()
        .zip(&arm.limits)
        .map(|(d, l)| 2.0 * d / (Q0_SPEED_FRACTION * rate * l.velocity))
        .fold(1.0, f64::max);
    Ok(time.ceil())
}

pub(crate) fn base(
    job: &ExportJob,
    base: &BaseProgram,
    options: &ExportOptions,
    stem: &str,
) -> Result<Export, ExportError> {
    let rate = job.provenance.playback_rate;
    let (frame, map_from_base) = match (options.start_pose, options.ros_distro) {
        (Some(p), _) => ("map", p),
        (None, RosDistro::Humble) => {
            return Err(ExportError::InvalidOption(
                "Humble's bt_navigator keeps NavigateThroughPoses poses in their frame (base_link poses would move with the robot): give --start-pose x,y,yaw (the Scout's pose in map) or --ros-distro jazzy".into(),
            ));
        }
        (None, _) => ("base_link", [0.0, 0.0, 0.0]),
    };
    let to_frame = |p: [f64; 3]| {
        let [x0, y0, yaw0] = map_from_base;
        let (s, c) = yaw0.sin_cos();
        [
            x0 + c * p[0] - s * p[1],
            y0 + s * p[0] + c * p[1],
            orcestra_kinematics::mobile::wrap_angle(yaw0 + p[2]),
        ]
    };
    let mut previous = [0.0, 0.0];
    let poses: Vec<[f64; 3]> = base
        .base_from_route
        .iter()
        .map(|p| {
            // Facing the way it arrives, so a skid-steer base does not turn on the spot.
            let yaw = (p[1] - previous[1]).atan2(p[0] - previous[0]);
            previous = *p;
            to_frame([p[0], p[1], yaw])
        })
        .collect();
    let predicted: Vec<[f64; 3]> = base
        .base_from_predicted
        .iter()
        .map(|p| to_frame(*p))
        .collect();
    let summary = format!(
        "{} route poses in {frame} ({}), speed limit {} %",
        poses.len(),
        if frame == "map" {
            "through the start pose given"
        } else {
            "robot-relative: bt_navigator anchors them where the robot stands when it accepts the goal"
        },
        fixed(100.0 * rate, 1)
    );
    let mut comments = header::provenance_lines(job, options, &summary);
    comments.push(format!(
        "send: ros2 action send_goal /navigate_through_poses nav2_msgs/action/NavigateThroughPoses \"$(cat {stem}.yaml)\""
    ));
    let goal = ros::navigate_through_poses_yaml_in(&comments, &poses, options.ros_distro, frame)?;
    let speed_comments =
        header::provenance_lines(job, options, "publish on /speed_limit before the goal");
    let speed = ros::speed_limit_yaml(&speed_comments, 100.0 * rate)?;
    let path_comments =
        header::provenance_lines(job, options, "the predicted tracked path, for RViz");
    let path = ros::path_yaml_in(&path_comments, &predicted, frame)?;
    let files = vec![
        ExportFile::Text {
            name: format!("{stem}.yaml"),
            text: goal,
        },
        ExportFile::Text {
            name: format!("{stem}.speed_limit.yaml"),
            text: speed,
        },
        ExportFile::Text {
            name: format!("{stem}.path.yaml"),
            text: path,
        },
    ];
    Ok(Export {
        summary: ExportSummary {
            format: ExportFormat::Ros2,
            files: files.iter().map(|f| f.name().to_owned()).collect(),
            points: poses.len(),
            duration_s: base.duration_s,
            peak_joint: None,
        },
        files,
    })
}

pub(crate) fn humanoid(
    job: &ExportJob,
    h: &HumanoidProgram,
    _options: &ExportOptions,
    stem: &str,
) -> Result<Export, ExportError> {
    let rate = job.provenance.playback_rate;
    let stream = ros::arm_sdk_stream(&h.trajectory, ARM_SDK_PERIOD_S, ARM_SDK_RAMP_S)?;
    let messages: Vec<(u64, Vec<u8>)> = stream
        .iter()
        .map(|(t, cmd)| (*t, ros::low_cmd_cdr(cmd)))
        .collect();
    let trajectory: &JointTrajectory = &h.trajectory;
    Ok(Export {
        summary: ExportSummary {
            format: ExportFormat::Unitree,
            files: vec![stem.to_owned()],
            points: messages.len(),
            duration_s: trajectory.duration(),
            peak_joint: peak_joint(trajectory, &h.limits, rate),
        },
        files: vec![ExportFile::Bag {
            name: stem.to_owned(),
            topic: "/arm_sdk".to_owned(),
            type_name: ros::LOW_CMD_TYPE.to_owned(),
            definition: ros::LOW_CMD_MSG.to_owned(),
            messages,
        }],
    })
}

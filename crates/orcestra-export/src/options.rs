//! How to export: the format and its options.

use crate::ExportError;
use crate::ros::RosDistro;

/// The controller format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ExportFormat {
    /// URScript for the UR3 (CB3 and e-Series).
    UrScript,
    /// KUKA KRL `.src` + `.dat` for the KR 600 on a KR C4.
    Krl,
    /// ROS 2: `JointTrajectory` YAML (and a bag when large) for arms, a Nav2 goal for the Scout.
    Ros2,
    /// The G1's `unitree_hg/LowCmd` stream on `/arm_sdk` as a rosbag2 (mcap).
    Unitree,
    /// Time, joint positions, velocities and accelerations.
    Csv,
}

impl ExportFormat {
    /// Every format, in `--format` order.
    pub const ALL: [ExportFormat; 5] = [
        ExportFormat::UrScript,
        ExportFormat::Krl,
        ExportFormat::Ros2,
        ExportFormat::Unitree,
        ExportFormat::Csv,
    ];

    /// The `--format` name.
    pub fn name(self) -> &'static str {
        match self {
            ExportFormat::UrScript => "urscript",
            ExportFormat::Krl => "krl",
            ExportFormat::Ros2 => "ros2",
            ExportFormat::Unitree => "unitree",
            ExportFormat::Csv => "csv",
        }
    }

    /// The format of a `--format` name.
    pub fn from_name(name: &str) -> Option<ExportFormat> {
        Self::ALL.into_iter().find(|f| f.name() == name)
    }

    /// The main file's extension (`None`: a rosbag2 folder).
    pub fn extension(self) -> Option<&'static str> {
        match self {
            ExportFormat::UrScript => Some("script"),
            ExportFormat::Krl => Some("src"),
            ExportFormat::Ros2 => Some("yaml"),
            ExportFormat::Unitree => None,
            ExportFormat::Csv => Some("csv"),
        }
    }
}

/// Every point of the pre-solve, or the taught waypoints only.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Style {
    /// The orcestra path: a setpoint stream (URScript), decimated points (KRL).
    #[default]
    Dense,
    /// `q0` and the taught waypoints: readable and editable on the pendant, not the
    /// orcestra path between them.
    Waypoints,
}

/// The UR controller generation: its servo period.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum UrSeries {
    /// CB3: 125 Hz.
    #[default]
    Cb3,
    /// e-Series: 500 Hz.
    ESeries,
}

impl UrSeries {
    /// The controller period, s.
    pub fn period_s(self) -> f64 {
        match self {
            UrSeries::Cb3 => 0.008,
            UrSeries::ESeries => 0.002,
        }
    }
}

/// KUKA joint names for ROS 2.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum KukaNames {
    /// kroshu `kuka_drivers`: `joint_1` … `joint_6`.
    #[default]
    Kroshu,
    /// ROS-Industrial `kuka_experimental`: `joint_a1` … `joint_a6`.
    Experimental,
}

/// How to export.
#[derive(Debug, Clone, PartialEq)]
pub struct ExportOptions {
    /// The format.
    pub format: ExportFormat,
    /// Dense path or taught waypoints only (URScript, KRL).
    pub style: Style,
    /// UR generation (URScript).
    pub ur_series: UrSeries,
    /// Largest blend radius at taught waypoints, m (URScript waypoints style; 0: exact stops).
    pub blend_radius_m: f64,
    /// `$APO.CPTP`, % (KRL dense style).
    pub krl_approximation_percent: u32,
    /// Nav2 goal form (Scout).
    pub ros_distro: RosDistro,
    /// KUKA joint names (ROS 2).
    pub kuka_names: KukaNames,
    /// The robot's current joints, when known: times the ROS approach to `q0`.
    pub from_joints: Option<Vec<f64>>,
    /// The base's pose in `map` at the start (`x`, `y` m, yaw rad): the Nav2 goal is then
    /// written in `map` (needed for Humble, whose bt_navigator keeps `base_link` poses as
    /// they are and re-anchors them to the moving robot).
    pub start_pose: Option<[f64; 3]>,
}

impl ExportOptions {
    /// The defaults for `format`.
    pub fn new(format: ExportFormat) -> ExportOptions {
        ExportOptions {
            format,
            style: Style::Dense,
            ur_series: UrSeries::Cb3,
            blend_radius_m: 0.0,
            krl_approximation_percent: 50,
            ros_distro: RosDistro::Jazzy,
            kuka_names: KukaNames::Kroshu,
            from_joints: None,
            start_pose: None,
        }
    }

    /// Refuses options out of range.
    pub fn check(&self) -> Result<(), ExportError> {
        if !self.blend_radius_m.is_finite() || !(0.0..=0.5).contains(&self.blend_radius_m) {
            return Err(ExportError::InvalidOption(format!(
                "blend radius {} m must lie in [0, 0.5]",
                self.blend_radius_m
            )));
        }
        if !(1..=100).contains(&self.krl_approximation_percent) {
            return Err(ExportError::InvalidOption(format!(
                "$APO.CPTP {} % must lie in 1..100",
                self.krl_approximation_percent
            )));
        }
        if let Some(q) = &self.from_joints
            && q.iter().any(|v| !v.is_finite())
        {
            return Err(ExportError::InvalidOption(
                "--from-joints must be finite".into(),
            ));
        }
        Ok(())
    }

    /// The options as one header line.
    pub fn describe(&self) -> String {
        let style = match self.style {
            Style::Dense => "dense",
            Style::Waypoints => "waypoints",
        };
        match self.format {
            ExportFormat::UrScript => format!(
                "urscript, style {style}, {} (servo period {} s), blend radius {} m",
                match self.ur_series {
                    UrSeries::Cb3 => "CB3",
                    UrSeries::ESeries => "e-Series",
                },
                self.ur_series.period_s(),
                crate::number::fixed(self.blend_radius_m, 4)
            ),
            ExportFormat::Krl => format!(
                "krl, style {style}, $APO.CPTP {} %",
                self.krl_approximation_percent
            ),
            ExportFormat::Ros2 => format!(
                "ros2, distro {:?}, KUKA names {:?}",
                self.ros_distro, self.kuka_names
            ),
            ExportFormat::Unitree => "unitree arm_sdk LowCmd stream, 50 Hz".to_owned(),
            ExportFormat::Csv => "csv".to_owned(),
        }
    }
}

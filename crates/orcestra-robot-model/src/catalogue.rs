//! The built-in robots: their URDFs (embedded at compile time) and the facts orcestra needs
//! about each beyond its URDF — base and tool links, payload, the UR controller's π-yawed
//! base, nominal reach and footprint, home joints. Every crate reads these facts here.

use nalgebra::{Isometry3, UnitQuaternion, Vector3};
use orcestra_plan::{Embodiment, RobotModel};

use crate::{ModelError, PackagePath, RobotDescription, parse_urdf_str};

/// The G1's arm chains start here (above the three waist joints).
pub const G1_TORSO_LINK: &str = "torso_link";
/// The G1's hand end-effector links, left then right: orcestra's palm points, 8 cm into
/// the rubber hands.
pub const G1_PALM_LINKS: [&str; 2] = ["left_palm", "right_palm"];

/// What orcestra knows about a built-in model beyond its URDF.
#[derive(Debug, Clone, Copy)]
pub struct ModelInfo {
    /// Catalogue key (`ur3`, ...).
    pub key: &'static str,
    /// The embedded URDF text (`assets/robots/KEY.urdf`).
    pub urdf: &'static str,
    /// Kind of body.
    pub embodiment: Embodiment,
    /// Link that FK and IK poses are expressed in.
    pub base_link: &'static str,
    /// End-effector link for arms.
    pub tool_link: Option<&'static str>,
    /// Rated payload, kg (data sheet; a humanoid's per hand).
    pub payload_kg: f64,
    /// Yaw of the vendor controller's base frame about `base_link`'s z, rad: the UR
    /// controller's `base` is `base_link` yawed by π; 0 where the two agree.
    pub controller_base_yaw: f64,
    /// Nominal body facts (reach, footprint) for ranking and placement.
    pub body: NominalBody,
}

impl ModelInfo {
    /// `base_link_from_controller_base`: the vendor controller's base frame in `base_link`.
    pub fn base_link_from_controller_base(&self) -> Isometry3<f64> {
        Isometry3::from_parts(
            Default::default(),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), self.controller_base_yaw),
        )
    }
}

/// Rough body facts of a model (vendor data sheets), used where only an estimate is needed —
/// which robot a command means, where to put things — never for feasibility, which the
/// kinematics decide.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NominalBody {
    /// Height of the reach sphere's centre (the shoulder, or above the pelvis for a
    /// humanoid's hands) above the base, m.
    pub reach_centre_height_m: f64,
    /// Nominal reach radius, m (0 for a mobile base).
    pub reach_m: f64,
    /// Radius of the base footprint, m.
    pub footprint_radius_m: f64,
    /// Half the body length along its heading, m.
    pub half_length_m: f64,
}

const fn body(centre: f64, reach: f64, footprint: f64, half_length: f64) -> NominalBody {
    NominalBody {
        reach_centre_height_m: centre,
        reach_m: reach,
        footprint_radius_m: footprint,
        half_length_m: half_length,
    }
}

/// Nominal body facts of any model: the built-ins' from the catalogue, a custom URDF's a
/// default per embodiment.
pub fn nominal_body(model: &RobotModel) -> NominalBody {
    if let Some(info) = model_info(model) {
        return info.body;
    }
    match model.embodiment() {
        Embodiment::Manipulator => body(0.20, 1.00, 0.20, 0.20),
        Embodiment::MobileBase => body(0.0, 0.0, 0.60, 0.50),
        Embodiment::Humanoid => body(0.30, 0.60, 0.30, 0.15),
    }
}

/// Facts about a built-in model; `None` for custom URDFs.
pub fn model_info(model: &RobotModel) -> Option<ModelInfo> {
    let info = match model {
        RobotModel::Ur3 => ModelInfo {
            key: "ur3",
            urdf: include_str!("../../../assets/robots/ur3.urdf"),
            embodiment: Embodiment::Manipulator,
            base_link: "base_link",
            tool_link: Some("tool0"),
            payload_kg: 3.0,
            controller_base_yaw: std::f64::consts::PI,
            body: body(0.152, 0.50, 0.08, 0.08),
        },
        RobotModel::Kr600Fortec => ModelInfo {
            key: "kr600_fortec",
            urdf: include_str!("../../../assets/robots/kr600_fortec.urdf"),
            embodiment: Embodiment::Manipulator,
            base_link: "base_link",
            tool_link: Some("tool0"),
            payload_kg: 600.0,
            controller_base_yaw: 0.0,
            body: body(1.045, 2.83, 0.60, 0.60),
        },
        RobotModel::ScoutV2 => ModelInfo {
            key: "scout_v2",
            urdf: include_str!("../../../assets/robots/scout_v2.urdf"),
            embodiment: Embodiment::MobileBase,
            base_link: "base_link",
            tool_link: None,
            payload_kg: 50.0,
            controller_base_yaw: 0.0,
            body: body(0.0, 0.0, 0.58, 0.465),
        },
        RobotModel::G1 => ModelInfo {
            key: "g1",
            urdf: include_str!("../../../assets/robots/g1.urdf"),
            embodiment: Embodiment::Humanoid,
            base_link: "pelvis",
            tool_link: None,
            payload_kg: 2.0,
            controller_base_yaw: 0.0,
            body: body(0.30, 0.60, 0.30, 0.15),
        },
        RobotModel::Custom { .. } => return None,
    };
    Some(info)
}

/// Loads the embedded description of a built-in model (`None` for custom URDFs).
pub fn builtin_description(model: &RobotModel) -> Option<Result<RobotDescription, ModelError>> {
    let info = model_info(model)?;
    Some(parse_urdf_str(info.urdf, None, &PackagePath::new()))
}

/// A safe, non-singular start configuration of a built-in model (empty for the mobile base
/// and custom URDFs): arms with the tool pointing down in front of the base, the G1 standing
/// with its arms at its sides.
pub fn home_configuration(model: &RobotModel) -> &'static [f64] {
    use std::f64::consts::FRAC_PI_2 as HALF_PI;
    const UR3_HOME: [f64; 6] = [0.0, -HALF_PI, HALF_PI, -HALF_PI, -HALF_PI, 0.0];
    const KR600_HOME: [f64; 6] = [0.0, -HALF_PI, HALF_PI, 0.0, HALF_PI, 0.0];
    // Standing straight, upper arms slightly out, forearms hanging (elbows at 1.5 rad).
    const G1_HOME: [f64; 29] = {
        let mut q = [0.0; 29];
        q[16] = 0.2; // left_shoulder_roll_joint
        q[18] = 1.5; // left_elbow_joint
        q[23] = -0.2; // right_shoulder_roll_joint
        q[25] = 1.5; // right_elbow_joint
        q
    };
    match model {
        RobotModel::Ur3 => &UR3_HOME,
        RobotModel::Kr600Fortec => &KR600_HOME,
        RobotModel::G1 => &G1_HOME,
        RobotModel::ScoutV2 | RobotModel::Custom { .. } => &[],
    }
}

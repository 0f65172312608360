//! The built-in robots: their URDFs (embedded at compile time) and the facts orcestra needs
//! about each (base and tool links, hand links, wheel geometry).

use orcestra_plan::{Embodiment, RobotModel};

use crate::{ModelError, PackagePath, RobotDescription, parse_urdf_str};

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
        },
        RobotModel::Kr600Fortec => ModelInfo {
            key: "kr600_fortec",
            urdf: include_str!("../../../assets/robots/kr600_fortec.urdf"),
            embodiment: Embodiment::Manipulator,
            base_link: "base_link",
            tool_link: Some("tool0"),
        },
        RobotModel::ScoutV2 => ModelInfo {
            key: "scout_v2",
            urdf: include_str!("../../../assets/robots/scout_v2.urdf"),
            embodiment: Embodiment::MobileBase,
            base_link: "base_link",
            tool_link: None,
        },
        RobotModel::G1 => ModelInfo {
            key: "g1",
            urdf: include_str!("../../../assets/robots/g1.urdf"),
            embodiment: Embodiment::Humanoid,
            base_link: "pelvis",
            tool_link: None,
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

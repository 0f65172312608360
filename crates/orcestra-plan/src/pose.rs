//! Poses on the wire: nalgebra `Isometry3<f64>` as `{"position":[x,y,z],"orientation":[x,y,z,w]}`.
//!
//! Use on a field with `#[serde(with = "crate::pose::serde_pose")]` and
//! `#[schemars(with = "crate::pose::PoseJson")]`. Reading rejects non-finite numbers and
//! quaternions far from unit length (a typo, not rounding), and normalises the rest.

use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// The JSON shape of a pose.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PoseJson {
    /// Translation `[x, y, z]`, m.
    pub position: [f64; 3],
    /// Rotation as a unit quaternion `[x, y, z, w]`.
    pub orientation: [f64; 4],
}

/// Why a JSON pose is not a pose.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PoseError {
    /// A NaN or infinite number.
    #[error("pose has a non-finite number")]
    NonFinite,
    /// The quaternion is not close to unit length.
    #[error("pose orientation quaternion has norm {0}, expected 1")]
    NotUnit(f64),
}

impl PoseJson {
    /// Converts to an isometry, checking finiteness and quaternion norm (within 1e-3 of 1,
    /// then normalised).
    pub fn to_isometry(&self) -> Result<Isometry3<f64>, PoseError> {
        let [x, y, z] = self.position;
        let [qx, qy, qz, qw] = self.orientation;
        if !self
            .position
            .iter()
            .chain(self.orientation.iter())
            .all(|v| v.is_finite())
        {
            return Err(PoseError::NonFinite);
        }
        let q = Quaternion::new(qw, qx, qy, qz);
        let norm = q.norm();
        if (norm - 1.0).abs() > 1e-3 {
            return Err(PoseError::NotUnit(norm));
        }
        // A quaternion that is unit to rounding is kept bit for bit, so a saved pose
        // reloads exactly; anything further off is normalised.
        let rotation = if (norm - 1.0).abs() <= 8.0 * f64::EPSILON {
            UnitQuaternion::new_unchecked(q)
        } else {
            UnitQuaternion::new_normalize(q)
        };
        Ok(Isometry3::from_parts(Translation3::new(x, y, z), rotation))
    }

    /// The JSON shape of an isometry.
    pub fn from_isometry(pose: &Isometry3<f64>) -> Self {
        let t = pose.translation.vector;
        let q = pose.rotation.quaternion();
        PoseJson {
            position: [t.x, t.y, t.z],
            orientation: [q.i, q.j, q.k, q.w],
        }
    }
}

/// Serde adapter for `Isometry3<f64>` fields.
pub mod serde_pose {
    use super::*;

    /// Writes a pose.
    pub fn serialize<S: serde::Serializer>(pose: &Isometry3<f64>, s: S) -> Result<S::Ok, S::Error> {
        PoseJson::from_isometry(pose).serialize(s)
    }

    /// Reads and checks a pose.
    pub fn deserialize<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Isometry3<f64>, D::Error> {
        PoseJson::deserialize(d)?
            .to_isometry()
            .map_err(serde::de::Error::custom)
    }
}

/// Planar pose of a base on the floor: `x, y` in m, `yaw` about world z in rad.
pub fn planar_pose(x: f64, y: f64, z: f64, yaw: f64) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_axis_angle(&nalgebra::Vector3::z_axis(), yaw),
    )
}

/// Yaw (rotation about world z) of a pose, rad.
pub fn yaw_of(pose: &Isometry3<f64>) -> f64 {
    let x_axis = pose.rotation * nalgebra::Vector3::x();
    x_axis.y.atan2(x_axis.x)
}

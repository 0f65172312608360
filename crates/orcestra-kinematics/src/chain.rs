//! Serial chains cut out of a robot description: forward kinematics and geometric Jacobians.
//!
//! A [`Chain`] runs from a base link down to a tip link. Fixed joints on the way are folded
//! into the constant transforms between movable joints, so the chain's joint vector holds the
//! movable joints only, base first. Every pose is `base_from_*`: expressed in the base link.

use nalgebra::{Isometry3, Matrix6xX, Point3, Translation3, Unit, UnitQuaternion, Vector3};
use orcestra_robot_model::{JointKind, JointLimits, RobotDescription};

use crate::error::KinematicsError;

/// How a movable joint moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Motion {
    /// Rotation about the axis (revolute and continuous joints).
    Revolute,
    /// Translation along the axis.
    Prismatic,
}

/// A serial chain `base_link -> tip_link` from a [`RobotDescription`]; only movable joints are
/// degrees of freedom, fixed joints are folded into constant transforms.
#[derive(Debug, Clone)]
pub struct Chain {
    base_link: String,
    tip_link: String,
    joint_names: Vec<String>,
    limits: Vec<JointLimits>,
    motions: Vec<Motion>,
    /// Unit axis of each movable joint, in its joint frame.
    axes: Vec<Unit<Vector3<f64>>>,
    /// Joint `i`'s frame (before its own motion) in the child frame of movable joint `i - 1`
    /// (the base link for `i = 0`), fixed joints folded in.
    prev_from_joint: Vec<Isometry3<f64>>,
    /// The tip link in the child frame of the last movable joint (the base link when the
    /// chain has no movable joint).
    last_from_tip: Isometry3<f64>,
}

impl Chain {
    /// Extracts the chain from `base_link` down to `tip_link`. Fails when a link is unknown or
    /// `base_link` is not an ancestor of `tip_link`.
    pub fn from_description(
        desc: &RobotDescription,
        base_link: &str,
        tip_link: &str,
    ) -> Result<Chain, KinematicsError> {
        let path = desc.chain_joints(base_link, tip_link)?;
        let mut chain = Chain {
            base_link: base_link.to_owned(),
            tip_link: tip_link.to_owned(),
            joint_names: Vec::new(),
            limits: Vec::new(),
            motions: Vec::new(),
            axes: Vec::new(),
            prev_from_joint: Vec::new(),
            last_from_tip: Isometry3::identity(),
        };
        // Constant transform accumulated since the last movable joint's child frame.
        let mut pending = Isometry3::identity();
        for &j in &path {
            let joint = &desc.joints[j];
            let motion = match joint.kind {
                JointKind::Fixed => {
                    pending *= joint.parent_from_joint;
                    continue;
                }
                JointKind::Revolute | JointKind::Continuous => Motion::Revolute,
                JointKind::Prismatic => Motion::Prismatic,
            };
            chain.joint_names.push(joint.name.clone());
            chain.limits.push(joint.limits);
            chain.motions.push(motion);
            chain.axes.push(joint.axis);
            chain
                .prev_from_joint
                .push(pending * joint.parent_from_joint);
            pending = Isometry3::identity();
        }
        chain.last_from_tip = pending;
        Ok(chain)
    }

    /// Number of movable joints.
    pub fn dof(&self) -> usize {
        self.joint_names.len()
    }

    /// Names of the movable joints, base first: the order of every joint vector of this chain.
    pub fn joint_names(&self) -> &[String] {
        &self.joint_names
    }

    /// Limits of the movable joints (infinite position limits for continuous joints).
    pub fn limits(&self) -> &[JointLimits] {
        &self.limits
    }

    /// The link all poses are expressed in.
    pub fn base_link(&self) -> &str {
        &self.base_link
    }

    /// The end link of the chain (the tool frame for arms).
    pub fn tip_link(&self) -> &str {
        &self.tip_link
    }

    /// The chain extended by a fixed frame past its tip: `tip_from_new_tip` (a tool centre
    /// point on the flange), named `new_tip`. FK, the Jacobian and every solver then work on
    /// the new tip.
    pub fn with_tip_offset(mut self, tip_from_new_tip: &Isometry3<f64>, new_tip: &str) -> Chain {
        self.last_from_tip *= tip_from_new_tip;
        self.tip_link = new_tip.to_owned();
        self
    }

    /// Whether movable joint `i` rotates (revolute or continuous) rather than slides.
    pub(crate) fn is_revolute(&self, i: usize) -> bool {
        self.motions[i] == Motion::Revolute
    }

    /// `joint_from_child` of movable joint `i` at value `value`.
    fn motion(&self, i: usize, value: f64) -> Isometry3<f64> {
        match self.motions[i] {
            Motion::Revolute => Isometry3::from_parts(
                Translation3::identity(),
                UnitQuaternion::from_axis_angle(&self.axes[i], value),
            ),
            Motion::Prismatic => Isometry3::from_parts(
                Translation3::from(self.axes[i].into_inner() * value),
                UnitQuaternion::identity(),
            ),
        }
    }

    /// Forward kinematics: `base_from_tip` at joint vector `q`.
    ///
    /// # Panics
    /// When `q.len() != self.dof()`; call [`Chain::check`] first on outside input.
    pub fn fk(&self, q: &[f64]) -> Isometry3<f64> {
        assert_eq!(q.len(), self.dof(), "joint vector length");
        let mut base_from_link = Isometry3::identity();
        for (i, &value) in q.iter().enumerate() {
            base_from_link = base_from_link * self.prev_from_joint[i] * self.motion(i, value);
        }
        base_from_link * self.last_from_tip
    }

    /// Checks a joint vector: right length, every value finite.
    pub fn check(&self, q: &[f64]) -> Result<(), KinematicsError> {
        if q.len() != self.dof() {
            return Err(KinematicsError::JointCount {
                expected: self.dof(),
                got: q.len(),
            });
        }
        match q.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            Some((index, &value)) => Err(KinematicsError::NonFiniteJoint { index, value }),
            None => Ok(()),
        }
    }

    /// Whether `q` has the right length and every value lies within its joint's limits.
    pub fn within_limits(&self, q: &[f64]) -> bool {
        q.len() == self.dof() && self.limits.iter().zip(q).all(|(l, &v)| l.contains(v))
    }

    /// `base_from_link` of each movable joint's child link (the joint frame after its own
    /// motion: for revolute joints its origin and axis are those of the joint), followed by
    /// `base_from_tip`: `dof() + 1` frames. For CCD, Jacobians and rendering.
    ///
    /// # Panics
    /// When `q.len() != self.dof()`.
    pub fn link_frames(&self, q: &[f64]) -> Vec<Isometry3<f64>> {
        let mut frames = Vec::with_capacity(self.dof() + 1);
        self.link_frames_into(q, &mut frames);
        frames
    }

    /// [`Chain::link_frames`] into a reused buffer.
    pub(crate) fn link_frames_into(&self, q: &[f64], frames: &mut Vec<Isometry3<f64>>) {
        assert_eq!(q.len(), self.dof(), "joint vector length");
        frames.clear();
        let mut base_from_link = Isometry3::identity();
        for (i, &value) in q.iter().enumerate() {
            base_from_link = base_from_link * self.prev_from_joint[i] * self.motion(i, value);
            frames.push(base_from_link);
        }
        frames.push(base_from_link * self.last_from_tip);
    }

    /// Axis of movable joint `i` in the base frame, given the frames of
    /// [`Chain::link_frames`].
    pub(crate) fn base_axis(&self, frames: &[Isometry3<f64>], i: usize) -> Vector3<f64> {
        frames[i].rotation * self.axes[i].into_inner()
    }

    /// Geometric Jacobian columns `[linear; angular]` (base frame, at the tip origin) from the
    /// frames of [`Chain::link_frames`], into `columns` (`dof()` long).
    pub(crate) fn jacobian_columns(&self, frames: &[Isometry3<f64>], columns: &mut [[f64; 6]]) {
        let tip = frames[self.dof()].translation.vector;
        for (i, column) in columns.iter_mut().enumerate().take(self.dof()) {
            let axis = self.base_axis(frames, i);
            *column = match self.motions[i] {
                Motion::Revolute => {
                    let linear = axis.cross(&(tip - frames[i].translation.vector));
                    [linear.x, linear.y, linear.z, axis.x, axis.y, axis.z]
                }
                Motion::Prismatic => [axis.x, axis.y, axis.z, 0.0, 0.0, 0.0],
            };
        }
    }

    /// Geometric Jacobian at `q`: 6 × dof, rows `[linear; angular]` in the base frame, the
    /// linear part at the tip origin (`d(base_p_tip)/dq`, `base_omega = J_angular * dq`).
    ///
    /// # Panics
    /// When `q.len() != self.dof()`.
    pub fn jacobian(&self, q: &[f64]) -> Matrix6xX<f64> {
        let frames = self.link_frames(q);
        let mut columns = vec![[0.0; 6]; self.dof()];
        self.jacobian_columns(&frames, &mut columns);
        Matrix6xX::from_fn(self.dof(), |r, c| columns[c][r])
    }

    /// Mid-range joint vector (0 for continuous joints): the default IK seed.
    pub fn mid_configuration(&self) -> Vec<f64> {
        self.limits.iter().map(|l| l.mid()).collect()
    }

    /// A point on the first joint's axis (its origin, which its own motion does not move
    /// for a revolute joint) and an upper bound on the tip's distance from it: the sum of the
    /// constant offsets between consecutive joints plus prismatic travel.
    pub fn reach_bound(&self) -> (Point3<f64>, f64) {
        let Some(first) = self.prev_from_joint.first() else {
            return (Point3::from(self.last_from_tip.translation.vector), 0.0);
        };
        let shoulder = Point3::from(first.translation.vector);
        let offsets: f64 = self.prev_from_joint[1..]
            .iter()
            .map(|t| t.translation.vector.norm())
            .sum::<f64>()
            + self.last_from_tip.translation.vector.norm();
        let travel: f64 = self
            .motions
            .iter()
            .zip(&self.limits)
            .filter(|(m, _)| **m == Motion::Prismatic)
            .map(|(_, l)| l.lower.abs().max(l.upper.abs()))
            .sum();
        (shoulder, offsets + travel)
    }
}

//! Time-parameterised joint trajectories and mobile-base routes: what a preview shows and
//! what the twin then executes, sample for sample.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// One sample of a joint trajectory.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct JointTrajectoryPoint {
    /// Time from the start of the trajectory, s.
    pub time_from_start: f64,
    /// Joint positions, rad (m for prismatic joints), in `joint_names` order.
    pub positions: Vec<f64>,
    /// Joint velocities, rad/s.
    pub velocities: Vec<f64>,
    /// Joint accelerations, rad/s².
    pub accelerations: Vec<f64>,
}

/// A joint-space trajectory, sampled densely enough to write joint drive targets directly
/// (no per-frame IK during playback).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize, JsonSchema)]
pub struct JointTrajectory {
    /// Names of the joints, in the order of every point's vectors.
    pub joint_names: Vec<String>,
    /// Samples in increasing `time_from_start`.
    pub points: Vec<JointTrajectoryPoint>,
    /// Gripper actions at their times (the arm holds still through each one's dwell).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub gripper_events: Vec<crate::GripperEvent>,
}

impl JointTrajectory {
    /// Duration of the trajectory, s (0 when empty).
    pub fn duration(&self) -> f64 {
        self.points.last().map_or(0.0, |p| p.time_from_start)
    }

    /// Joint positions at time `t`, linearly interpolated between samples and clamped to
    /// the first/last sample. `None` for an empty trajectory.
    pub fn positions_at(&self, t: f64) -> Option<Vec<f64>> {
        let first = self.points.first()?;
        if t <= first.time_from_start {
            return Some(first.positions.clone());
        }
        let last = self.points.last()?;
        if t >= last.time_from_start {
            return Some(last.positions.clone());
        }
        let i = self
            .points
            .partition_point(|p| p.time_from_start <= t)
            .clamp(1, self.points.len() - 1);
        let (a, b) = (&self.points[i - 1], &self.points[i]);
        let span = b.time_from_start - a.time_from_start;
        let s = if span > 0.0 {
            (t - a.time_from_start) / span
        } else {
            1.0
        };
        Some(
            a.positions
                .iter()
                .zip(&b.positions)
                .map(|(qa, qb)| qa + s * (qb - qa))
                .collect(),
        )
    }
}

/// A floor route for a mobile base, in the world frame: the go-to-goal controller drives
/// through the points in order.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize, JsonSchema)]
pub struct BaseRoute {
    /// Route points on the floor, world frame `[x, y]`, m.
    pub world_points: Vec<[f64; 2]>,
    /// Cruise speed limit, m/s.
    pub max_linear_speed: f64,
    /// Turn rate limit, rad/s.
    pub max_angular_speed: f64,
    /// Distance at which a route point counts as reached, m.
    pub goal_tolerance: f64,
}

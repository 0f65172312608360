//! No-code teaching without a window (the CLI's `teach`, the demo): taught world-frame
//! waypoints become a manual plan that is validated against the scene exactly like the
//! desktop's teaching — reach, IK pre-solve, collisions with the scene, the floor, other
//! robots and itself, limits — and only a valid plan is recorded as a robot-relative episode
//! `E = (r, e, T0, q0, {p_i}, ρ)`.

use orcestra_plan::{
    Episode, MetricPlan, PlacedRobot, PlanMotion, PlanSource, Scene, ValidationReport,
};

use crate::preview::Preview;
use crate::replay::{Placement, place_robot};
use crate::{Pipeline, PipelineError, PipelineOptions, Validation};

/// What an operator taught on one robot.
#[derive(Debug, Clone)]
pub struct TeachRequest {
    /// Episode name.
    pub name: String,
    /// The scene's robot it is taught on.
    pub robot_id: String,
    /// Where to put the robot first (it stands on the support under that point).
    pub placement: Option<Placement>,
    /// Arm joints to start from (`q0`); `None`: as the robot stands in the scene.
    pub q0: Option<Vec<f64>>,
    /// The taught motion in the world frame: TCP waypoints or floor route points.
    pub motion: PlanMotion,
    /// Playback rate ρ in (0, 1].
    pub playback_rate: f64,
}

/// A taught episode with the validation that admitted it and the motion it records.
#[derive(Debug, Clone)]
pub struct TaughtEpisode {
    /// The robot-relative episode.
    pub episode: Episode,
    /// Every condition of eq. (4), all passed.
    pub report: ValidationReport,
    /// What a replay from `q0` where the robot stood runs.
    pub preview: Preview,
}

/// Teaches `request` in `scene`: the robot is moved to the placement and put at `q0`, the
/// taught motion is validated there, and a valid plan is recorded as an episode. A rejected
/// plan is [`PipelineError::Rejected`] with every reason; nothing is recorded.
pub fn teach_in_scene(
    mut scene: Scene,
    request: &TeachRequest,
) -> Result<TaughtEpisode, PipelineError> {
    if let Some(placement) = request.placement {
        place_robot(&mut scene, &request.robot_id, placement)?;
    }
    if let Some(q0) = &request.q0 {
        // Checked against the robot's description before the scene is modelled at q0.
        let model = crate::SceneModel::new(scene.clone())?;
        let description = model
            .description(&request.robot_id)
            .ok_or_else(|| PipelineError::NotInScene(request.robot_id.clone()))?;
        description
            .check_joint_limits(q0)
            .map_err(|source| PipelineError::InvalidStart {
                robot: request.robot_id.clone(),
                source,
            })?;
    }
    let robot: &mut PlacedRobot = scene
        .robot_mut(&request.robot_id)
        .ok_or_else(|| PipelineError::NotInScene(request.robot_id.clone()))?;
    if let Some(q0) = &request.q0 {
        robot.joint_positions = q0.clone();
    }
    let mut pipeline = Pipeline::new(scene, PipelineOptions::default())?;
    let plan = MetricPlan {
        schema_version: MetricPlan::SCHEMA_VERSION,
        robot_id: request.robot_id.clone(),
        source: PlanSource::Manual,
        motion: request.motion.clone(),
        contact_allowed: false,
        playback_rate: request.playback_rate,
        arm_path: orcestra_plan::ArmPath::Cartesian,
    };
    let proposal = pipeline.propose(plan.clone());
    let validated = match pipeline.validate(proposal) {
        Validation::Valid(validated) => validated,
        Validation::Invalid(rejected) => {
            return Err(PipelineError::Rejected(Box::new(rejected.report().clone())));
        }
    };
    let episode = pipeline
        .episode_of(&request.name, &validated)
        .ok_or_else(|| PipelineError::NotInScene(request.robot_id.clone()))?;
    tracing::info!(episode = %episode.name, robot = %request.robot_id, "episode taught");
    Ok(TaughtEpisode {
        episode,
        report: validated.report().clone(),
        preview: validated.preview().clone(),
    })
}

//! Episode replay for front ends: put the robot where the operator wants it, build the twin,
//! replay the episode relative to that base pose. Front ends call this, not the physics
//! crate.

use orcestra_physics::{ReplayOptions, ReplayReport, TwinWorld, replay_episode};
use orcestra_plan::{Episode, Scene, planar_pose};

use crate::PipelineError;

/// Where to put the robot before the replay: world `x`, `y` (m) and `yaw` (rad); it stands
/// on the support surface under that point, or on the floor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Placement {
    /// World x, m.
    pub x: f64,
    /// World y, m.
    pub y: f64,
    /// Yaw about world z, rad.
    pub yaw: f64,
}

/// Moves the scene's robot `robot_id` to `placement`: it stands on the support surface under
/// that point, or on the floor (bases and humanoids are lifted onto their wheels and feet
/// when the scene is modelled). The one way front ends reposition a robot before a replay.
pub fn place_robot(
    scene: &mut Scene,
    robot_id: &str,
    Placement { x, y, yaw }: Placement,
) -> Result<(), PipelineError> {
    if ![x, y, yaw].iter().all(|v| v.is_finite()) {
        return Err(PipelineError::InvalidOption(
            "placement must be finite".into(),
        ));
    }
    let (z, _) = scene.support_at(x, y);
    let robot = scene
        .robot_mut(robot_id)
        .ok_or_else(|| PipelineError::NotInScene(robot_id.to_owned()))?;
    robot.world_from_base = planar_pose(x, y, z, yaw);
    Ok(())
}

/// Replays `episode` on the scene's robot with the episode's id (or `robot_id`), moved to
/// `placement` first when given, after validating it there like any plan. Fails with a typed
/// error when the robot is not in the scene, is another model, the replay is rejected
/// ([`PipelineError::Rejected`], with the report), or the twin cannot be built (a base pose
/// off every surface).
pub fn replay_in_scene(
    mut scene: Scene,
    episode: &Episode,
    robot_id: Option<&str>,
    placement: Option<Placement>,
) -> Result<ReplayReport, PipelineError> {
    let robot_id = robot_id.unwrap_or(&episode.robot_id).to_owned();
    if let Some(placement) = placement {
        place_robot(&mut scene, &robot_id, placement)?;
    }
    if scene.robot(&robot_id).is_none() {
        return Err(PipelineError::NotInScene(robot_id));
    }
    // The replay is a plan like any other: validated (eq. 4) where the robot stands now
    // before the twin moves — a replay into a table is refused with the reason, not run
    // until the twin aborts on contact.
    let mut pipeline = crate::Pipeline::new(scene.clone(), crate::PipelineOptions::default())?;
    let proposal = pipeline.propose_episode(episode, Some(&robot_id))?;
    if let crate::Validation::Invalid(rejected) = pipeline.validate(proposal) {
        return Err(PipelineError::Rejected(Box::new(rejected.report().clone())));
    }
    let mut twin = TwinWorld::from_scene(&scene)?;
    tracing::info!(episode = %episode.name, robot = %robot_id, "replaying episode on the twin");
    Ok(replay_episode(
        &mut twin,
        episode,
        &robot_id,
        &ReplayOptions::default(),
    )?)
}

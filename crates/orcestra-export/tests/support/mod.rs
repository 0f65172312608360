//! Shared test helpers: the example episodes validated and confirmed in the default scene.

#![allow(dead_code)]

use std::path::PathBuf;

use orcestra_export::ExportJob;
use orcestra_pipeline::{Pipeline, PipelineOptions, Validation};
use orcestra_plan::{Episode, Scene};

/// The repository's example episodes folder.
pub fn episodes_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../episodes")
}

/// An example episode and its bytes.
pub fn example(name: &str) -> (Episode, Vec<u8>) {
    let path = episodes_dir().join(format!("{name}.json"));
    let bytes = std::fs::read(&path).expect("example episode");
    let episode: Episode =
        orcestra_plan::io::from_json_str(std::str::from_utf8(&bytes).unwrap(), name).unwrap();
    (episode, bytes)
}

/// The export job of `episode` validated and confirmed where its robot stands in `scene`.
pub fn job_in(scene: Scene, episode: &Episode, bytes: &[u8]) -> ExportJob {
    orcestra_export::confirm_episode(scene, episode, bytes, None)
        .unwrap()
        .unwrap_or_else(|report| panic!("{} rejected: {report:?}", episode.name))
}

/// The export job of an example episode in the default scene.
pub fn example_job(name: &str) -> (Episode, ExportJob) {
    let (episode, bytes) = example(name);
    let job = job_in(orcestra_plan::default_scene(), &episode, &bytes);
    (episode, job)
}

/// The text of the export file called `name`.
pub fn text<'a>(export: &'a orcestra_export::Export, name: &str) -> &'a str {
    export
        .files
        .iter()
        .find_map(|f| match f {
            orcestra_export::ExportFile::Text { name: n, text } if n == name => Some(text.as_str()),
            _ => None,
        })
        .unwrap_or_else(|| panic!("no file {name}"))
}

/// Numbers in `a, b, c` form.
pub fn numbers(list: &str) -> Vec<f64> {
    list.split(',')
        .map(|v| v.trim().parse::<f64>().unwrap())
        .collect()
}

/// A G1 reach episode taught through the language path ("raise the g1's left hand to the
/// bottle") in the default scene, and its file bytes.
pub fn g1_episode() -> (Episode, Vec<u8>) {
    let scene = orcestra_plan::default_scene();
    let mut pipeline = Pipeline::new(scene.clone(), PipelineOptions::default()).unwrap();
    let (_, proposal) = pipeline
        .propose_command("raise the g1's left hand to the bottle")
        .unwrap();
    let validated = match pipeline.validate(proposal) {
        Validation::Valid(v) => v,
        Validation::Invalid(r) => panic!("{:?}", r.report()),
    };
    let robot = scene.robot("g1").unwrap();
    let q0 = orcestra_robot_model::ModelRegistry::shared()
        .get(&robot.model, None)
        .unwrap()
        .joints_of(robot);
    let episode =
        orcestra_pipeline::episode_from_plan("g1_left_hand_reach", validated.plan(), robot, q0);
    let bytes = orcestra_plan::io::to_json_string(&episode)
        .unwrap()
        .into_bytes();
    (episode, bytes)
}

/// The export job of a relocation on the pick-and-place scene ("move the orange cube to
/// table b"), recorded as an episode of the robot that does it.
pub fn relocation_job(command: &str) -> ExportJob {
    let scene = orcestra_plan::pick_place_scene();
    let mut pipeline = Pipeline::new(scene.clone(), PipelineOptions::default()).unwrap();
    let (_, proposal) = pipeline.propose_command(command).unwrap();
    let validated = match pipeline.validate(proposal) {
        Validation::Valid(v) => v,
        Validation::Invalid(r) => panic!("{:?}", r.report()),
    };
    let robot = scene.robot(&validated.plan().robot_id).unwrap().clone();
    let q0 = orcestra_robot_model::ModelRegistry::shared()
        .get(&robot.model, None)
        .unwrap()
        .joints_of(&robot);
    let episode = orcestra_pipeline::episode_from_plan("relocation", validated.plan(), &robot, q0);
    let bytes = orcestra_plan::io::to_json_string(&episode)
        .unwrap()
        .into_bytes();
    let confirmed = pipeline.confirm(validated);
    ExportJob::from_confirmed(&confirmed, &episode, &bytes, &robot.world_from_base).unwrap()
}

/// Owned strings.
pub fn names(list: &[&str]) -> Vec<String> {
    list.iter().map(|s| (*s).to_owned()).collect()
}

/// A trajectory point.
pub fn point(
    t: f64,
    positions: &[f64],
    velocities: &[f64],
    accelerations: &[f64],
) -> orcestra_plan::JointTrajectoryPoint {
    orcestra_plan::JointTrajectoryPoint {
        time_from_start: t,
        positions: positions.to_vec(),
        velocities: velocities.to_vec(),
        accelerations: accelerations.to_vec(),
    }
}

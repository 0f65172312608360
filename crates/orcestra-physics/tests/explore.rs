mod common;
use common::*;
use orcestra_physics::*;

#[test]
fn explore_awake() {
    for sleep in [false, true] {
        let opts = WorldOptions {
            allow_sleep: sleep,
            ..Default::default()
        };
        let mut world = TwinWorld::from_scene_with(&default_scene(), &opts).unwrap();
        let t = std::time::Instant::now();
        world.step_for(5.0);
        println!(
            "sleep {sleep}: rt {:.1}; scout {:?}",
            5.0 / t.elapsed().as_secs_f64(),
            world.base_pose("scout").unwrap().translation.vector
        );
    }
}

#[test]
fn explore_warnings() {
    let mut scene = default_scene();
    scene.robots[3].world_from_base.translation.x += 0.15; // G1 closer to the side table
    scene.robots[3].world_from_base.translation.y += 0.15;
    let world = TwinWorld::from_scene(&scene).unwrap();
    println!("{:#?}", world.warnings());
}

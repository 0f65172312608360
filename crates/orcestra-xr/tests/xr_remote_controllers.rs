//! (b) The operator workflow driven by scripted controllers on the real runtime: Monado's
//! remote driver moves the head and the Touch-profile controllers over loopback; the test
//! points the right controller's ray at the panels and the table and pulls the trigger,
//! pushes the teach marker with the thumbstick, and presses A/X — place a UR3 on the table,
//! teach three waypoints, preview, confirm, wait for the execution, save the episode. The
//! episode is then compared with the desktop script of the same steps (the same `Operator`
//! steps performed directly).

mod common;

use std::path::Path;

use common::remote::{Remote, Side};
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use orcestra_operator::{Operator, OperatorStep};
use orcestra_panels::PanelKind;
use orcestra_plan::{Episode, EpisodeWaypoints};
use orcestra_xr::{FrameEvent, XrApp, surfaces::VirtualFloor};

const PORT: u16 = 4311;
/// The desktop test's UR3 base and waypoints (tests/desktop_xvfb.rs).
const BASE: [f64; 2] = [0.45, -0.25];
const WAYPOINTS: [[f64; 3]; 3] = [[0.72, -0.20, 1.0], [0.70, -0.05, 0.95], [0.62, -0.25, 0.92]];

struct Rig {
    app: XrApp,
    remote: Remote,
    /// aim = sent · offset (the driver's aim pose relative to the pose we send).
    aim_offset: Isometry3<f64>,
}

impl Rig {
    fn frames(&mut self, n: usize) {
        for _ in 0..n {
            let event = self.app.frame().expect("a frame");
            assert_ne!(event, FrameEvent::Exited, "the session ended");
        }
    }

    /// Sends the state and lets the runtime deliver it.
    fn settle(&mut self) {
        self.remote.send();
        self.frames(6);
    }

    /// Stage pose of the right controller so that its aim ray starts at `from` (world) and
    /// points at `to` (world).
    fn aim(&mut self, from: Point3<f64>, to: Point3<f64>) {
        let stage_from_world = self.app.anchor().inverse();
        let (a, b) = (stage_from_world * from, stage_from_world * to);
        let d = (b - a).normalize();
        let up = if d.y.abs() > 0.99 {
            -Vector3::z()
        } else {
            Vector3::y()
        };
        // The aim looks down its −z.
        let rotation = UnitQuaternion::face_towards(&-d, &up);
        let aim = Isometry3::from_parts(Translation3::from(a.coords), rotation);
        let sent = aim * self.aim_offset.inverse();
        self.remote.pose(Side::Right, &sent);
        self.settle();
        let ray = self
            .app
            .right_ray()
            .expect("the right controller is tracked");
        let miss = (ray.0 - from).norm() + (ray.1.into_inner() - (to - from).normalize()).norm();
        assert!(miss < 1e-3, "the aim ray is off by {miss}: {ray:?}");
    }

    fn click(&mut self) {
        self.remote.trigger(Side::Right, true);
        self.settle();
        self.remote.trigger(Side::Right, false);
        self.settle();
    }

    fn press_a(&mut self, side: Side) {
        self.remote.a(side, true);
        self.settle();
        self.remote.a(side, false);
        self.settle();
    }

    /// Points at a labelled widget of a panel (from a spot 0.4 m in front of it) and clicks.
    fn click_widget(&mut self, kind: PanelKind, label: &str) {
        let target = self
            .app
            .panels()
            .widget_world(kind, label)
            .unwrap_or_else(|| panic!("no widget `{label}` on the {kind:?} panel"));
        let quad = self
            .app
            .panels()
            .quads()
            .iter()
            .find(|(k, _)| *k == kind)
            .unwrap()
            .1;
        let normal = quad.world_from_panel * Vector3::z();
        self.aim(target + normal * 0.4, target);
        self.click();
    }
}

fn desktop_episode(dir: &Path) -> Episode {
    let mut op = Operator::new(orcestra_plan::default_scene(), None).unwrap();
    op.set_fast_playback(true);
    let mut steps = vec![OperatorStep::Place {
        model: "ur3".into(),
        x: BASE[0],
        y: BASE[1],
        yaw: 0.0,
    }];
    steps.extend(WAYPOINTS.iter().map(|w| OperatorStep::AddWaypoint(*w)));
    steps.extend([OperatorStep::Preview, OperatorStep::Confirm]);
    for s in steps {
        op.apply(s.clone())
            .unwrap_or_else(|e| panic!("desktop {s:?}: {}", e.chain()));
    }
    let start = std::time::Instant::now();
    while op.poll().is_none() {
        assert!(
            start.elapsed().as_secs() < 300,
            "the desktop execution did not end"
        );
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    let path = dir.join("desktop.json");
    op.apply(OperatorStep::SaveEpisode(
        path.to_string_lossy().into_owned(),
    ))
    .unwrap();
    orcestra_plan::io::load::<Episode>(&path).unwrap()
}

fn tcp_targets(e: &Episode) -> Vec<[f64; 3]> {
    match &e.waypoints {
        EpisodeWaypoints::Tcp(w) => w.iter().map(|p| p.position).collect(),
        other => panic!("not an arm episode: {other:?}"),
    }
}

#[test]
fn scripted_controllers_place_teach_preview_confirm_execute_and_save() {
    if common::setup_runtime_remote(PORT).is_none() {
        return;
    }
    let dir = std::env::temp_dir().join(format!("orcestra-xr-remote-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let app = XrApp::new(common::options(Box::new(VirtualFloor), Some(dir.clone())))
        .expect("an XR app on Monado's remote driver");
    let remote = Remote::connect(PORT);
    let mut rig = Rig {
        app,
        remote,
        aim_offset: Isometry3::identity(),
    };
    let head = Isometry3::translation(0.0, 1.6, 0.0);
    rig.remote.head(&head);
    let probe = Isometry3::translation(0.2, 1.2, -0.3);
    rig.remote
        .pose(Side::Right, &probe)
        .pose(Side::Left, &Isometry3::translation(-0.2, 1.2, -0.3));
    rig.settle();
    rig.frames(30);
    assert!(rig.app.was_focused(), "the session never reached FOCUSED");
    let aim = rig
        .app
        .input()
        .right
        .aim_stage
        .expect("the right aim pose is tracked");
    rig.aim_offset = probe.inverse() * aim;
    eprintln!("step 0: focused; aim offset {:?}", rig.aim_offset);

    // 1. Place: the catalogue button on the main panel, then the ray on the table, trigger.
    let robots_before = rig.app.view().scene.robots.len();
    rig.click_widget(PanelKind::Main, "Place Universal Robots UR3");
    assert!(
        rig.app.view().placement.is_some(),
        "no placement ghost after the catalogue click"
    );
    let spot = Point3::new(
        BASE[0],
        BASE[1],
        rig.app.view().scene.support_at(BASE[0], BASE[1]).0,
    );
    rig.aim(spot + Vector3::new(-0.5, -0.3, 0.6), spot);
    let ghost = rig.app.view().placement.clone().expect("the ghost");
    assert!(
        (ghost.position[0] - BASE[0]).abs() < 1e-3 && (ghost.position[1] - BASE[1]).abs() < 1e-3,
        "the ghost does not follow the ray: {:?}",
        ghost.position
    );
    rig.click();
    let scene = rig.app.view().scene.clone();
    assert_eq!(
        scene.robots.len(),
        robots_before + 1,
        "the UR3 was not placed"
    );
    let placed = scene.robots.last().unwrap().clone();
    eprintln!(
        "step 1: placed {} at {:?}",
        placed.id, placed.world_from_base.translation.vector
    );

    // 2. Teach: X turns the teach tool on; the thumbstick pushes the marker out along the
    // ray; the trigger teaches where the marker is.
    rig.press_a(Side::Left);
    rig.remote.thumbstick(Side::Right, 0.0, 1.0);
    rig.settle();
    rig.remote.thumbstick(Side::Right, 0.0, 0.0);
    rig.settle();
    let depth = rig.app.interaction.teach_depth;
    assert!(
        depth > orcestra_xr::interaction::TEACH_DEPTH_M.0,
        "the thumbstick did not push the marker"
    );
    for w in WAYPOINTS {
        let w = Point3::from(w);
        // From above and behind, the marker `depth` along the ray lands on the waypoint.
        let dir = Vector3::new(0.3, 0.2, -1.0).normalize();
        rig.aim(w - dir * depth, w);
        rig.click();
    }
    let taught: Vec<_> = rig.app.view().waypoints.iter().map(|w| w.world).collect();
    assert_eq!(taught.len(), 3, "three waypoints taught: {taught:?}");
    eprintln!("step 2: taught {taught:?} (marker depth {depth:.3} m)");

    // 3. A previews, A again confirms; the twin executes.
    rig.press_a(Side::Right);
    assert!(
        matches!(
            rig.app.view().plan,
            orcestra_operator::PlanStatus::Validated { .. }
        ),
        "A did not preview a valid plan: {:?} {:?}",
        rig.app.view().plan,
        rig.app.view().reasons
    );
    rig.press_a(Side::Right);
    let start = std::time::Instant::now();
    while rig.app.view().executions_done == 0 {
        assert!(start.elapsed().as_secs() < 300, "the execution did not end");
        rig.frames(1);
    }
    eprintln!(
        "step 3: previewed, confirmed, executed ({:?})",
        rig.app.view().last_execution
    );

    // 4. Save from the episodes tab.
    rig.click_widget(PanelKind::Main, "Episodes");
    rig.frames(3);
    rig.click_widget(PanelKind::Main, "Save");
    let saved = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok().map(|e| e.path()))
        .find(|p| p.extension().is_some_and(|x| x == "json"))
        .expect("the episode was saved");
    let xr = orcestra_plan::io::load::<Episode>(&saved).expect("a valid episode");
    eprintln!("step 4: saved {}", saved.display());

    // The same steps on the desktop give the same episode.
    let desktop = desktop_episode(&dir);
    assert_eq!(xr.model, desktop.model);
    let d = (xr.world_from_base_at_record.translation.vector
        - desktop.world_from_base_at_record.translation.vector)
        .norm();
    assert!(d < 2e-3, "bases differ by {d} m");
    for (a, b) in tcp_targets(&xr).iter().zip(tcp_targets(&desktop)) {
        let e = (Vector3::from(*a) - Vector3::from(b)).norm();
        assert!(e < 2e-3, "waypoints differ by {e} m: {a:?} vs {b:?}");
    }
    assert_eq!(tcp_targets(&xr).len(), 3);
    for (a, b) in xr.q0.iter().zip(&desktop.q0) {
        assert!(
            (a - b).abs() < 1e-6,
            "q0 differs: {:?} vs {:?}",
            xr.q0,
            desktop.q0
        );
    }
    eprintln!("same episode as the desktop script");
}

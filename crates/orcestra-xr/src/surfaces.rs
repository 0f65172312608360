//! Real surfaces: where support surfaces (tables) and the floor come from on the headset.
//! A [`SurfaceSource`] is polled once per frame; what it finds goes into the operator's scene
//! snapshot (`Operator::set_detected_surfaces`), so the placement ghost lands on a detected
//! table exactly as on a scene table on the desktop. Sources: Quest's scene model
//! (`XR_FB_scene`, [`crate::fb_scene::FbSceneSource`], chosen by the app when the runtime
//! offers it), a scripted list (tests, a saved room), and the
//! virtual floor (nothing detected: the scene's own floor and tables).

use orcestra_plan::SupportSurface;

/// Surfaces found in the room.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct DetectedSurfaces {
    /// Tables (world frame, z up).
    pub tables: Vec<SupportSurface>,
    /// The floor's height, when detected, m.
    pub floor_height: Option<f64>,
}

/// What a source may use in one frame (the session exists only on the headset path).
pub struct SurfaceFrame<'a> {
    /// The session, when one runs.
    pub session: Option<&'a openxr::Session<openxr::Vulkan>>,
    /// The world's reference space.
    pub space: Option<&'a openxr::Space>,
    /// The frame's predicted display time.
    pub time: openxr::Time,
    /// Where the world stands in the reference space.
    pub world_from_stage: nalgebra::Isometry3<f64>,
    /// Asynchronous requests the runtime finished since the last frame (raw ids).
    pub completed_requests: &'a [u64],
}

/// A source of real surfaces.
pub trait SurfaceSource {
    /// A short name for logs and panels.
    fn name(&self) -> &'static str;
    /// New surfaces since the last poll, if any.
    fn poll(&mut self, frame: &SurfaceFrame<'_>) -> Option<DetectedSurfaces>;
    /// Whether it is the fallback that detects nothing (the headset then uses the runtime's
    /// scene model where it has one).
    fn is_fallback(&self) -> bool {
        false
    }
}

/// No detection: the scene's own floor and tables stay.
#[derive(Debug, Default, Clone, Copy)]
pub struct VirtualFloor;

impl SurfaceSource for VirtualFloor {
    fn name(&self) -> &'static str {
        "virtual floor"
    }
    fn is_fallback(&self) -> bool {
        true
    }
    fn poll(&mut self, _frame: &SurfaceFrame<'_>) -> Option<DetectedSurfaces> {
        None
    }
}

/// Surfaces handed over once (tests; a room measured before).
#[derive(Debug, Clone)]
pub struct ScriptedSurfaces {
    pending: Option<DetectedSurfaces>,
}

impl ScriptedSurfaces {
    /// Delivers `surfaces` at the first poll.
    pub fn new(surfaces: DetectedSurfaces) -> Self {
        ScriptedSurfaces {
            pending: Some(surfaces),
        }
    }
}

impl SurfaceSource for ScriptedSurfaces {
    fn name(&self) -> &'static str {
        "scripted"
    }
    fn poll(&mut self, _frame: &SurfaceFrame<'_>) -> Option<DetectedSurfaces> {
        self.pending.take()
    }
}

/// A detected plane (pose and 2-D bounds in the world) as a support surface: `centre` and
/// `yaw` from the plane's pose, its extent as half extents, its height as the top face.
pub fn plane_to_surface(
    id: &str,
    world_from_plane: &nalgebra::Isometry3<f64>,
    width: f64,
    depth: f64,
) -> SupportSurface {
    let c = world_from_plane.translation.vector;
    let x_axis = world_from_plane.rotation * nalgebra::Vector3::x();
    SupportSurface {
        id: id.to_owned(),
        centre: [c.x, c.y],
        height: c.z,
        half_extents: [width.abs() / 2.0, depth.abs() / 2.0],
        yaw: x_axis.y.atan2(x_axis.x),
        thickness: 0.04,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_scripted_source_delivers_once_and_the_virtual_floor_never() {
        let table = plane_to_surface(
            "desk",
            &nalgebra::Isometry3::new(
                nalgebra::Vector3::new(1.0, 2.0, 0.74),
                nalgebra::Vector3::z() * 0.5,
            ),
            1.2,
            0.6,
        );
        assert_eq!(table.centre, [1.0, 2.0]);
        assert!((table.height - 0.74).abs() < 1e-12 && (table.yaw - 0.5).abs() < 1e-12);
        assert_eq!(table.half_extents, [0.6, 0.3]);
        let mut s = ScriptedSurfaces::new(DetectedSurfaces {
            tables: vec![table],
            floor_height: Some(0.0),
        });
        let frame = SurfaceFrame {
            session: None,
            space: None,
            time: openxr::Time::from_nanos(0),
            world_from_stage: nalgebra::Isometry3::identity(),
            completed_requests: &[],
        };
        assert_eq!(s.poll(&frame).map(|d| d.tables.len()), Some(1));
        assert!(s.poll(&frame).is_none());
        assert!(VirtualFloor.poll(&frame).is_none());
    }
}

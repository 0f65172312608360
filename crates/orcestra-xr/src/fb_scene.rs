//! Quest's scene model as a [`SurfaceSource`]: the room the operator captured in Space Setup
//! (`XR_FB_scene`, `XR_FB_spatial_entity`, `XR_FB_spatial_entity_query`), through the raw
//! function tables openxr 0.22 offers (it has no safe wrappers for them). TABLE planes (pose
//! and 2-D bounds) become support surfaces, the FLOOR plane the floor height. Monado has none
//! of these extensions: this path runs on the headset only; tests use
//! [`crate::surfaces::ScriptedSurfaces`] with the same mapping ([`plane_to_surface`]).

use nalgebra::{Isometry3, Translation3};
use openxr as xr;
use xr::sys;
use xr::sys::Handle as _;

use crate::frames::isometry_of_pose;
use crate::surfaces::{DetectedSurfaces, SurfaceFrame, SurfaceSource, plane_to_surface};

/// Most scene entities read.
const MAX_RESULTS: u32 = 256;

/// Where the query is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Query {
    NotSent,
    Sent(u64),
    Done,
}

/// The scene-model source (created when the runtime offers the extensions).
pub struct FbSceneSource {
    query: Query,
}

impl Default for FbSceneSource {
    fn default() -> Self {
        FbSceneSource {
            query: Query::NotSent,
        }
    }
}

impl SurfaceSource for FbSceneSource {
    fn name(&self) -> &'static str {
        "Quest scene model"
    }

    fn poll(&mut self, frame: &SurfaceFrame<'_>) -> Option<DetectedSurfaces> {
        let (Some(session), Some(space)) = (frame.session, frame.space) else {
            return None;
        };
        match self.query {
            Query::NotSent => {
                self.query = match send_query(session) {
                    Ok(id) => Query::Sent(id),
                    Err(result) => {
                        tracing::warn!(%result, "xrQuerySpacesFB: no scene model");
                        Query::Done
                    }
                };
                None
            }
            Query::Sent(id) if frame.completed_requests.contains(&id) => {
                self.query = Query::Done;
                match read_results(session, space, frame, id) {
                    Ok(found) => Some(found),
                    Err(result) => {
                        tracing::warn!(%result, "reading the scene model");
                        None
                    }
                }
            }
            _ => None,
        }
    }
}

fn check(r: sys::Result) -> Result<(), sys::Result> {
    if r.into_raw() >= 0 { Ok(()) } else { Err(r) }
}

/// Asks for every entity with a 2-D bounded plane.
fn send_query(session: &xr::Session<xr::Vulkan>) -> Result<u64, sys::Result> {
    let exts = session.instance().exts();
    let query = exts
        .fb_spatial_entity_query
        .ok_or(sys::Result::ERROR_EXTENSION_NOT_PRESENT)?;
    let filter = sys::SpaceComponentFilterInfoFB {
        ty: sys::SpaceComponentFilterInfoFB::TYPE,
        next: std::ptr::null(),
        component_type: sys::SpaceComponentTypeFB::BOUNDED_2D,
    };
    let info = sys::SpaceQueryInfoFB {
        ty: sys::SpaceQueryInfoFB::TYPE,
        next: std::ptr::null(),
        query_action: sys::SpaceQueryActionFB::LOAD,
        max_result_count: MAX_RESULTS,
        timeout: sys::Duration::NONE,
        filter: &filter as *const _ as *const _,
        exclude_filter: std::ptr::null(),
    };
    let mut request = sys::AsyncRequestIdFB::from_raw(0);
    // SAFETY: `info` and `filter` live until the call returns; the session is valid.
    check(unsafe {
        (query.query_spaces)(
            session.as_raw(),
            &info as *const _ as *const _,
            &mut request,
        )
    })?;
    Ok(request.into_raw())
}

/// The semantic labels of a space ("TABLE", "FLOOR", ... comma separated).
fn labels(
    session: &xr::Session<xr::Vulkan>,
    scene: &xr::raw::SceneFB,
    space: sys::Space,
) -> String {
    let mut buf = vec![0 as std::os::raw::c_char; 512];
    let mut out = sys::SemanticLabelsFB {
        ty: sys::SemanticLabelsFB::TYPE,
        next: std::ptr::null(),
        buffer_capacity_input: buf.len() as u32,
        buffer_count_output: 0,
        buffer: buf.as_mut_ptr(),
    };
    // SAFETY: `buf` outlives the call and its capacity is passed.
    let r = unsafe { (scene.get_space_semantic_labels)(session.as_raw(), space, &mut out) };
    if check(r).is_err() {
        return String::new();
    }
    let n = (out.buffer_count_output as usize).min(buf.len());
    let bytes: Vec<u8> = buf[..n]
        .iter()
        .map(|&c| c as u8)
        .take_while(|&b| b != 0)
        .collect();
    String::from_utf8_lossy(&bytes).into_owned()
}

fn read_results(
    session: &xr::Session<xr::Vulkan>,
    space: &xr::Space,
    frame: &SurfaceFrame<'_>,
    id: u64,
) -> Result<DetectedSurfaces, sys::Result> {
    let exts = session.instance().exts();
    let query = exts
        .fb_spatial_entity_query
        .ok_or(sys::Result::ERROR_EXTENSION_NOT_PRESENT)?;
    let scene = exts
        .fb_scene
        .ok_or(sys::Result::ERROR_EXTENSION_NOT_PRESENT)?;
    let mut results = vec![
        sys::SpaceQueryResultFB {
            space: sys::Space::from_raw(0),
            uuid: sys::UuidEXT { data: [0; 16] },
        };
        MAX_RESULTS as usize
    ];
    let mut out = sys::SpaceQueryResultsFB {
        ty: sys::SpaceQueryResultsFB::TYPE,
        next: std::ptr::null_mut(),
        result_capacity_input: results.len() as u32,
        result_count_output: 0,
        results: results.as_mut_ptr(),
    };
    let request = sys::AsyncRequestIdFB::from_raw(id);
    // SAFETY: `results` outlives the call; its capacity is passed.
    check(unsafe { (query.retrieve_space_query_results)(session.as_raw(), request, &mut out) })?;
    results.truncate(out.result_count_output as usize);
    let mut found = DetectedSurfaces::default();
    for (i, r) in results.iter().enumerate() {
        let label = labels(session, &scene, r.space);
        let is_table = label.split(',').any(|l| l == "TABLE");
        let is_floor = label.split(',').any(|l| l == "FLOOR");
        if !is_table && !is_floor {
            continue;
        }
        // SAFETY: the runtime returned this space for this session; dropping the wrapper
        // destroys it once read.
        let entity = unsafe { xr::Space::reference_from_raw(session.clone(), r.space) };
        let Ok(location) = entity.locate(space, frame.time) else {
            continue;
        };
        if !location.location_flags.contains(
            xr::SpaceLocationFlags::POSITION_VALID | xr::SpaceLocationFlags::ORIENTATION_VALID,
        ) {
            continue;
        }
        let world_from_plane = frame.world_from_stage * isometry_of_pose(&location.pose);
        if is_floor {
            found.floor_height = Some(world_from_plane.translation.vector.z);
            continue;
        }
        let mut rect = sys::Rect2Df {
            offset: sys::Offset2Df { x: 0.0, y: 0.0 },
            extent: sys::Extent2Df {
                width: 0.0,
                height: 0.0,
            },
        };
        // SAFETY: a plain output struct.
        if check(unsafe { (scene.get_space_bounding_box2_d)(session.as_raw(), r.space, &mut rect) })
            .is_err()
        {
            continue;
        }
        let (w, h) = (rect.extent.width as f64, rect.extent.height as f64);
        let centre = Translation3::new(
            rect.offset.x as f64 + w / 2.0,
            rect.offset.y as f64 + h / 2.0,
            0.0,
        );
        let world_from_centre: Isometry3<f64> = world_from_plane * centre;
        found.tables.push(plane_to_surface(
            &format!("table_{i}"),
            &world_from_centre,
            w,
            h,
        ));
    }
    tracing::info!(tables = found.tables.len(), floor = ?found.floor_height, "scene model read");
    Ok(found)
}

//! The language path in the operator workflow: a command (typed or spoken) becomes the
//! response `R`, from the embedded interpreter or from a gateway the front end asks; the
//! pipeline grounds and validates it, and the groundings, the image-space boxes and the plan
//! are shown as an editable preview before Confirm.

use nalgebra::Point3;
use orcestra_pipeline::Proposal;
use orcestra_plan::{Camera, ImageCoordinates, ImageRef, VlmResponse};
use orcestra_render::overlays::palette;
use orcestra_render::{GroundingMarker, OverlayBox, srgb};

use crate::state::{AppState, Level};

/// The response's groundings as boxes over the image they were found in (fractions of the
/// image; a point becomes a small square), for the 2-D overlay.
pub fn image_boxes(response: &VlmResponse, camera: &Camera) -> Vec<OverlayBox> {
    let (w, h) = (
        f64::from(camera.image_size.width.max(1)),
        f64::from(camera.image_size.height.max(1)),
    );
    let colour = srgb(palette::GROUNDING, 1.0);
    response
        .groundings
        .iter()
        .filter_map(|g| {
            let (sx, sy) = match g.coordinates {
                ImageCoordinates::Normalized1000 => (1000.0, 1000.0),
                ImageCoordinates::Pixels => (w, h),
            };
            let [x1, y1, x2, y2] = match g.image_ref {
                ImageRef::Bbox(b) => b,
                ImageRef::Point([x, y]) => {
                    [x - 0.01 * sx, y - 0.01 * sy, x + 0.01 * sx, y + 0.01 * sy]
                }
            };
            let f = |v: f64, s: f64| (v / s).clamp(0.0, 1.0) as f32;
            let (min, max) = (
                [f(x1.min(x2), sx), f(y1.min(y2), sy)],
                [f(x1.max(x2), sx), f(y1.max(y2), sy)],
            );
            (min.iter().chain(&max).all(|v| v.is_finite()) && max[0] > min[0] && max[1] > min[1])
                .then_some(OverlayBox {
                    min,
                    max,
                    color: colour,
                    thickness_px: 2.0,
                })
        })
        .collect()
}

impl AppState {
    /// The language path: the embedded interpreter turns `text` into a response, the pipeline
    /// grounds and validates it; the groundings and the plan are shown for editing before
    /// Confirm.
    pub fn run_command(&mut self, text: &str) -> Result<(), String> {
        self.ensure_idle()?;
        self.cancel();
        let pipeline = self.pipeline.as_mut().ok_or("no pipeline session")?;
        let (_, proposal) = pipeline
            .propose_command(text)
            .map_err(|e| format!("command not understood: {e}"))?;
        self.show_language_proposal(text, proposal);
        Ok(())
    }

    /// The language path as the command box uses it: with a gateway URL set, the command
    /// becomes [`Self::pending_command`] (the front end sends the view, the scene and the
    /// command and answers with [`Self::accept_response`] or [`Self::command_failed`]);
    /// without one the embedded interpreter answers at once ([`Self::run_command`]).
    pub fn request_command(&mut self, text: &str) -> Result<(), String> {
        let Some(url) = self.gateway_url.clone() else {
            return self.run_command(text);
        };
        self.ensure_idle()?;
        if let Some(p) = &self.pending_command {
            return Err(format!("still waiting for the gateway on \"{p}\""));
        }
        self.cancel();
        self.pending_command = Some(text.to_owned());
        self.say(
            Level::Info,
            format!("\"{text}\": asking the gateway at {url}"),
        );
        Ok(())
    }

    /// The language path with a response `R` from elsewhere (a gateway's VLM, fetched by the
    /// front end off the UI thread): grounded, validated and shown like [`Self::run_command`].
    /// `camera` is the camera of the image that was sent: it replaces the scene's camera so
    /// that R's pixel coordinates ground along that camera's rays.
    pub fn accept_response(
        &mut self,
        text: &str,
        response: &orcestra_plan::VlmResponse,
        camera: Option<orcestra_plan::Camera>,
    ) -> Result<(), String> {
        self.pending_command = None;
        self.ensure_idle()?;
        self.cancel();
        if let Some(camera) = camera {
            self.image_boxes = image_boxes(response, &camera);
            self.scene.camera = Some(camera);
            self.rebuild_pipeline()?;
        }
        self.say(
            Level::Info,
            format!(
                "\"{text}\": response from {:?} ({})",
                response.diagnostics.source, response.diagnostics.model
            ),
        );
        let pipeline = self.pipeline.as_mut().ok_or("no pipeline session")?;
        let proposal = pipeline.propose_response(text, response);
        let boxes = std::mem::take(&mut self.image_boxes);
        self.show_language_proposal(text, proposal);
        self.image_boxes = boxes;
        Ok(())
    }

    /// The gateway could not answer the pending command: nothing is proposed, the reason is
    /// shown.
    pub fn command_failed(&mut self, error: &str) {
        let text = self.pending_command.take().unwrap_or_default();
        self.say(
            Level::Error,
            format!("\"{text}\": the gateway failed: {error}"),
        );
    }

    fn show_language_proposal(&mut self, text: &str, proposal: Proposal) {
        self.image_boxes.clear();
        self.groundings = proposal
            .language()
            .map(|l| {
                l.waypoint_grounding
                    .iter()
                    .filter_map(|g| {
                        g.world_point.map(|p| GroundingMarker {
                            world: Point3::from(p),
                            label: g.label.clone().or_else(|| Some(g.hit.clone())),
                        })
                    })
                    .collect()
            })
            .unwrap_or_default();
        let robot_id = proposal.plan().robot_id.clone();
        if self.scene.robot(&robot_id).is_some() {
            self.selected = Some(robot_id);
        }
        self.waypoints = self.taught_points_of(proposal.plan());
        self.waypoints_executed = false;
        self.say(
            Level::Info,
            format!(
                "\"{text}\": {} grounding(s), {} waypoint(s)",
                self.groundings.len(),
                self.waypoints.len()
            ),
        );
        self.validate(proposal);
    }
}

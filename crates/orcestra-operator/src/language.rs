//! The language path in the operator workflow: a command (typed or spoken) becomes the
//! response `R`, from the embedded interpreter or from a gateway; the pipeline grounds and
//! validates it, and the groundings, the image-space boxes and the plan are shown as an
//! editable preview before Confirm.
//!
//! The gateway protocol, for any front end: with a gateway set, a command becomes *pending*
//! ([`crate::StepOutcome::CommandPending`]). The front end takes it once with
//! [`Operator::take_gateway_request`] — the command, the gateway URL and the scene with the
//! camera of the view it renders —, sends that view, the scene and the command (the HTTP
//! call is the front end's), and answers with [`orcestra_plan::OperatorStep::AcceptResponse`]
//! or [`orcestra_plan::OperatorStep::GatewayFailed`]. One command is pending at a time.

use nalgebra::Point3;
use orcestra_pipeline::Proposal;
use orcestra_plan::{Camera, ImageRef, Scene, VlmResponse};
use orcestra_render::overlays::palette;
use orcestra_render::{GroundingMarker, OverlayBox, srgb};

use crate::apply::StepOutcome;
use crate::error::OperatorError;
use crate::state::{Level, Operator};

/// A command waiting for the gateway's answer.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct PendingCommand {
    pub(crate) command: String,
    /// The front end took the request and is sending it.
    pub(crate) sent: bool,
}

/// What a front end sends to the gateway for the pending command.
#[derive(Debug, Clone, PartialEq)]
pub struct GatewayRequest {
    /// The gateway's URL.
    pub url: String,
    /// The command.
    pub command: String,
    /// The scene as drawn, its camera the view's (R's pixels ground along that camera's rays).
    pub scene: Scene,
    /// The camera of the view the front end renders and sends.
    pub camera: Camera,
}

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
            let [sx, sy] = orcestra_plan::image::sides(g.coordinates, Some(camera.image_size))
                .unwrap_or([w, h]);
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

impl Operator {
    /// A command: with a gateway set it becomes pending (see the module doc); without one
    /// the embedded interpreter answers at once and the plan is validated.
    pub(crate) fn command(&mut self, text: &str) -> Result<StepOutcome, OperatorError> {
        self.ensure_idle()?;
        if let Some(p) = &self.pending {
            return Err(OperatorError::GatewayPending(p.command.clone()));
        }
        self.drop_plan();
        if let Some(url) = self.gateway_url.clone() {
            self.pending = Some(PendingCommand {
                command: text.to_owned(),
                sent: false,
            });
            self.say(
                Level::Info,
                format!("\"{text}\": asking the gateway at {url}"),
            );
            return Ok(StepOutcome::CommandPending {
                command: text.to_owned(),
            });
        }
        let (_, proposal) = self
            .pipeline_mut()?
            .propose_command(text)
            .map_err(OperatorError::NotUnderstood)?;
        self.show_language_proposal(text, proposal)
    }

    /// The pending command's request, once: the front end renders the view of `camera`,
    /// sends it with the returned scene and command, and answers with the gateway's
    /// response. `None` when nothing is pending, the request was taken already, or no
    /// gateway is set.
    pub fn take_gateway_request(&mut self, camera: Camera) -> Option<GatewayRequest> {
        let url = self.gateway_url.clone()?;
        let pending = self.pending.as_mut().filter(|p| !p.sent)?;
        pending.sent = true;
        let command = pending.command.clone();
        let mut scene = self.drawn_scene().into_owned();
        scene.camera = Some(camera.clone());
        Some(GatewayRequest {
            url,
            command,
            scene,
            camera,
        })
    }

    /// The language path with a response `R` from elsewhere (a gateway's VLM): grounded,
    /// validated and shown like an interpreted command. `camera` is the camera of the image
    /// that was sent: it replaces the scene's camera so that R's pixel coordinates ground
    /// along that camera's rays, and the groundings are boxed over that image.
    pub(crate) fn accept_response(
        &mut self,
        text: &str,
        response: &VlmResponse,
        camera: Option<Camera>,
    ) -> Result<StepOutcome, OperatorError> {
        self.pending = None;
        self.ensure_idle()?;
        self.drop_plan();
        let mut boxes = Vec::new();
        if let Some(camera) = camera {
            boxes = image_boxes(response, &camera);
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
        let proposal = self.pipeline_mut()?.propose_response(text, response);
        let outcome = self.show_language_proposal(text, proposal)?;
        self.image_boxes = boxes;
        Ok(outcome)
    }

    /// The gateway could not answer the pending command: nothing is proposed, the reason is
    /// shown as an error.
    pub(crate) fn gateway_failed(&mut self, why: &str) -> StepOutcome {
        let command = self.pending.take().map(|p| p.command).unwrap_or_default();
        self.say(
            Level::Error,
            format!("\"{command}\": the gateway failed: {why}"),
        );
        StepOutcome::CommandFailed { command }
    }

    fn show_language_proposal(
        &mut self,
        text: &str,
        proposal: Proposal,
    ) -> Result<StepOutcome, OperatorError> {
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
        self.validate(proposal)
    }
}

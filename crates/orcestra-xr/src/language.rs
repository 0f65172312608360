//! The language path on the headset: a pending command goes to the gateway with the head's
//! view (rendered at the size the VLM takes, with its pinhole camera) and the scene snapshot
//! (detected surfaces included); the answer is grounded, validated and previewed in the
//! world before Confirm, as on the desktop.

use nalgebra::{Point3, Vector3};
use orcestra_operator::OperatorStep;
use orcestra_render::ViewCamera;

use crate::app::XrApp;

/// Vertical field of view of the view sent to the VLM, rad (about a Quest 3 eye's).
pub const VLM_FOV_Y: f64 = 1.6;

/// The head's view as a look-at camera, its pinhole camera for the gateway, and the image
/// size the VLM takes.
fn head_camera(
    head: &nalgebra::Isometry3<f64>,
) -> Result<(ViewCamera, orcestra_plan::Camera, (u32, u32)), orcestra_render::RenderError> {
    let eye: Point3<f64> = head * Point3::origin();
    let forward = head * -Vector3::z();
    let mut camera = ViewCamera::look_at(eye, eye + forward);
    camera.fov_y = VLM_FOV_Y;
    let size = orcestra_gateway_client::target_size(
        1280,
        960,
        orcestra_gateway_client::DEFAULT_MAX_IMAGE_PIXELS,
    );
    let scene_camera = camera.to_scene_camera(size)?;
    Ok((camera, scene_camera, size))
}

/// Push-to-talk was released: the recording (on Linux the WAV file given at start; on the
/// Quest the microphone, not wired yet) goes to the gateway for transcription with the
/// head's view and the scene; the answer comes back like a typed command's.
pub fn push_to_talk_released(app: &mut XrApp) {
    let audio = app.audio_input();
    let crate::app::GatewayParts {
        operator,
        job,
        head,
        ..
    } = app.gateway_parts();
    let Some(url) = operator.view().gateway_url.clone() else {
        operator.say(
            orcestra_operator::Level::Warn,
            "push-to-talk needs a gateway (--gateway URL) to transcribe; type the command instead",
        );
        return;
    };
    let Some(audio) = audio else {
        operator.say(
            orcestra_operator::Level::Warn,
            "no microphone input: on Linux start with ORCESTRA_XR_AUDIO=FILE.wav",
        );
        return;
    };
    if job.is_some() {
        return;
    }
    let Some(head) = head else { return };
    let Ok((_, scene_camera, _)) = head_camera(&head) else {
        return;
    };
    let mut scene = operator.view().scene;
    scene.camera = Some(scene_camera.clone());
    let plan = orcestra_gateway_client::PlanRequest::new(scene, "").with_audio(audio, "audio/wav");
    operator.say(
        orcestra_operator::Level::Info,
        "spoken command sent to the gateway",
    );
    *job = Some(orcestra_gateway_client::GatewayJob::spawn(
        &url,
        plan,
        scene_camera,
    ));
}

/// One frame's part of the language path.
pub fn drive(app: &mut XrApp) {
    let crate::app::GatewayParts {
        operator,
        job,
        offscreen,
        gpu,
        drawer,
        head,
    } = app.gateway_parts();
    if let Some(j) = job {
        let Some(result) = j.poll() else { return };
        let Some(j) = job.take() else { return };
        let step = match result {
            Ok(response) => OperatorStep::AcceptResponse {
                command: j.command,
                response: Box::new(response),
                camera: Some(Box::new(j.camera)),
            },
            Err(e) => OperatorStep::GatewayFailed(e.to_string()),
        };
        if let Err(e) = operator.apply(step) {
            operator.say(orcestra_operator::Level::Warn, e.chain());
        }
        return;
    }
    if operator.view().pending_command.is_none() {
        return;
    }
    let Some(head) = head else { return };
    let (camera, scene_camera, size) = match head_camera(&head) {
        Ok(c) => c,
        Err(e) => {
            let _ = operator.apply(OperatorStep::GatewayFailed(format!("camera: {e}")));
            return;
        }
    };
    let Some(request) = operator.take_gateway_request(scene_camera) else {
        return;
    };
    let png = camera
        .frame(size)
        .map_err(|e| e.to_string())
        .and_then(|frame| {
            let draw = drawer
                .draw_list(&request.scene, &Default::default(), &Default::default())
                .map_err(|e| e.to_string())?;
            let renderer = match offscreen {
                Some(r) => r,
                None => offscreen.insert(
                    orcestra_render::OffscreenRenderer::with_gpu(
                        orcestra_render::Gpu {
                            instance: gpu.instance.clone(),
                            adapter: gpu.adapter.clone(),
                            device: gpu.device.clone(),
                            queue: gpu.queue.clone(),
                        },
                        1,
                    )
                    .map_err(|e| e.to_string())?,
                ),
            };
            renderer
                .render_view(&draw, &frame, size)
                .map(|(img, _)| img)
                .map_err(|e| e.to_string())
        })
        .and_then(|img| img.encode_png());
    match png {
        Ok(png) => {
            tracing::info!(url = %request.url, command = %request.command, bytes = png.len(), "headset command sent to the gateway");
            let plan = orcestra_gateway_client::PlanRequest::new(request.scene, &request.command)
                .with_image(png, "image/png");
            *job = Some(orcestra_gateway_client::GatewayJob::spawn(
                &request.url,
                plan,
                request.camera,
            ));
        }
        Err(e) => {
            let _ = operator.apply(OperatorStep::GatewayFailed(format!(
                "rendering the view: {e}"
            )));
        }
    }
}

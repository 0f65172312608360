//! The desktop's side of the language path through a gateway: the current view (rendered
//! without overlays), the scene snapshot with that view's camera and the command go to
//! `POST /v1/plan` on a background thread; the window polls for the response `R` and hands
//! it to the operator state, which grounds, validates and previews it.

use std::sync::mpsc::{Receiver, TryRecvError, channel};

use orcestra_gateway_client::PlanRequest;
use orcestra_plan::{Camera, Scene, VlmResponse};

/// How long one gateway request may take (the gateway's own VLM deadline is shorter).
pub const GATEWAY_TIMEOUT: std::time::Duration = std::time::Duration::from_secs(120);

/// Checks a gateway URL before the window opens (scheme and shape).
pub fn check_gateway_url(url: &str) -> Result<(), String> {
    orcestra_gateway_client::GatewayClient::new(url, None)
        .map(|_| ())
        .map_err(|e| e.to_string())
}

/// A plan request in flight.
pub struct GatewayJob {
    /// The command asked.
    pub command: String,
    /// The camera of the image sent (grounds R's pixel coordinates).
    pub camera: Camera,
    rx: Receiver<Result<VlmResponse, String>>,
}

impl GatewayJob {
    /// Sends `command` with `scene` (whose camera is set to `camera`) and the PNG `image`
    /// to the gateway at `url` on a thread of its own.
    pub fn spawn(
        url: &str,
        command: &str,
        mut scene: Scene,
        camera: Camera,
        image_png: Vec<u8>,
    ) -> GatewayJob {
        scene.camera = Some(camera.clone());
        let request = PlanRequest::new(scene, command).with_image(image_png, "image/png");
        let (tx, rx) = channel();
        let url = url.to_owned();
        let spawned = std::thread::Builder::new()
            .name("orcestra gateway request".into())
            .spawn(move || {
                let result = (|| {
                    let runtime = tokio::runtime::Builder::new_current_thread()
                        .enable_all()
                        .build()
                        .map_err(|e| format!("no async runtime: {e}"))?;
                    runtime.block_on(async {
                        let client = orcestra_gateway_client::GatewayClient::with_timeout(
                            &url,
                            None,
                            GATEWAY_TIMEOUT,
                        )
                        .map_err(|e| e.to_string())?;
                        client
                            .plan(&request)
                            .await
                            .map(|answer| answer.response)
                            .map_err(|e| e.to_string())
                    })
                })();
                let _ = tx.send(result);
            });
        if let Err(e) = spawned {
            let (tx, rx2) = channel();
            let _ = tx.send(Err(format!("the request thread could not start: {e}")));
            return GatewayJob {
                command: command.to_owned(),
                camera,
                rx: rx2,
            };
        }
        GatewayJob {
            command: command.to_owned(),
            camera,
            rx,
        }
    }

    /// The answer, once it is there.
    pub fn poll(&self) -> Option<Result<VlmResponse, String>> {
        match self.rx.try_recv() {
            Ok(r) => Some(r),
            Err(TryRecvError::Empty) => None,
            Err(TryRecvError::Disconnected) => Some(Err("the request thread died".into())),
        }
    }
}

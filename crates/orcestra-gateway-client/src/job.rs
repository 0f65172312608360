//! A plan request in flight on its own thread, polled from a frame loop: how the desktop
//! window and the headset ask the gateway without blocking a frame.

use std::sync::mpsc::{Receiver, TryRecvError, channel};
use std::time::Duration;

use orcestra_plan::{Camera, VlmResponse};

use crate::blocking::BlockingGatewayClient;
use crate::error::ClientError;
use crate::request::PlanRequest;

/// How long a front end waits for the gateway's answer.
pub const FRONT_END_TIMEOUT: Duration = Duration::from_secs(120);

/// Why a job produced no response.
#[derive(Debug, thiserror::Error)]
pub enum JobError {
    /// The client or the gateway failed.
    #[error(transparent)]
    Client(#[from] ClientError),
    /// The request thread could not start.
    #[error("the request thread could not start: {0}")]
    Spawn(std::io::Error),
    /// The request thread ended without an answer.
    #[error("the request thread died")]
    Died,
}

/// One request: the command it carries, the camera of the image sent, the answer to come.
#[derive(Debug)]
pub struct GatewayJob {
    /// The command.
    pub command: String,
    /// The camera of the view sent (groundings of the answer are made through it).
    pub camera: Camera,
    rx: Receiver<Result<VlmResponse, JobError>>,
}

impl GatewayJob {
    /// Sends `request` to the gateway at `url` from a new thread.
    pub fn spawn(url: &str, request: PlanRequest, camera: Camera) -> GatewayJob {
        let command = request.command.clone().unwrap_or_default();
        let (tx, rx) = channel();
        let url = url.to_owned();
        let spawned = std::thread::Builder::new()
            .name("orcestra gateway request".into())
            .spawn({
                let tx = tx.clone();
                move || {
                    let result = BlockingGatewayClient::with_timeout(&url, None, FRONT_END_TIMEOUT)
                        .and_then(|client| client.plan(&request))
                        .map(|answer| answer.response)
                        .map_err(JobError::from);
                    let _ = tx.send(result);
                }
            });
        if let Err(e) = spawned {
            let _ = tx.send(Err(JobError::Spawn(e)));
        }
        GatewayJob {
            command,
            camera,
            rx,
        }
    }

    /// The answer, once it came.
    pub fn poll(&self) -> Option<Result<VlmResponse, JobError>> {
        match self.rx.try_recv() {
            Ok(r) => Some(r),
            Err(TryRecvError::Empty) => None,
            Err(TryRecvError::Disconnected) => Some(Err(JobError::Died)),
        }
    }
}

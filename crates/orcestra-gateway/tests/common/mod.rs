//! Shared test fixtures: a scripted OpenAI-compatible VLM server and transcription server
//! (axum on 127.0.0.1:0), the default scene, generated images, request helpers.
#![allow(dead_code)]

use std::collections::VecDeque;
use std::io::Cursor;
use std::net::SocketAddr;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;

use axum::Router;
use axum::body::Bytes;
use axum::extract::{DefaultBodyLimit, Multipart, State};
use axum::http::{HeaderMap, StatusCode};
use axum::response::{IntoResponse, Response};
use axum::routing::post;
use base64::Engine;
use orcestra_gateway::{GatewayConfig, GatewayHandle, TranscriptionConfig, VlmConfig};
use orcestra_plan::{Scene, VlmResponse};
use serde_json::{Value, json};

/// The command of the offline example.
pub const COMMAND: &str = "move the gripper to the orange cube, then to the black box";

/// The default scene.
pub fn scene() -> Scene {
    let text = include_str!("../../../../assets/scenes/default.json");
    orcestra_plan::io::from_json_str(text, "default.json").expect("default scene loads")
}

/// The default scene's JSON text.
pub fn scene_text() -> &'static str {
    include_str!("../../../../assets/scenes/default.json")
}

/// A JPEG test image (gradient + noise-free pattern).
pub fn jpeg(width: u32, height: u32) -> Vec<u8> {
    let img = image::RgbImage::from_fn(width, height, |x, y| {
        image::Rgb([(x % 251) as u8, (y % 241) as u8, ((x + y) % 256) as u8])
    });
    let mut out = Vec::new();
    img.write_to(&mut Cursor::new(&mut out), image::ImageFormat::Jpeg)
        .expect("jpeg encodes");
    out
}

/// A PNG test image.
pub fn png(width: u32, height: u32) -> Vec<u8> {
    let img = image::RgbImage::from_fn(width, height, |x, y| {
        image::Rgb([(x % 256) as u8, (y % 256) as u8, 77])
    });
    let mut out = Vec::new();
    img.write_to(&mut Cursor::new(&mut out), image::ImageFormat::Png)
        .expect("png encodes");
    out
}

/// A good `R` for [`COMMAND`] on the default scene (the interpreter's answer).
pub fn good_response() -> VlmResponse {
    orcestra_interpreter::interpret(COMMAND, &scene()).expect("the interpreter understands")
}

/// [`good_response`] as JSON text, as a model would write it.
pub fn good_json() -> String {
    serde_json::to_string_pretty(&good_response()).unwrap()
}

/// [`good_response`] as a JSON value, for editing into nonsense.
pub fn good_value() -> Value {
    serde_json::to_value(good_response()).unwrap()
}

/// One scripted reply of the fake VLM.
#[derive(Debug, Clone)]
pub enum Reply {
    /// `finish_reason: "stop"` with this content.
    Content(String),
    /// `finish_reason: "length"` with this content.
    Truncated(String),
    /// An HTTP error status with a body.
    Status(u16, String),
    /// The reply after a delay.
    Slow(Duration, Box<Reply>),
}

/// What the fake VLM received.
#[derive(Debug, Clone)]
pub struct Recorded {
    /// The request JSON.
    pub body: Value,
    /// The `Authorization` header.
    pub authorization: Option<String>,
    /// Size of the decoded data-URL image.
    pub image_size: Option<(u32, u32)>,
    /// MIME type in the data URL.
    pub image_mime: Option<String>,
    /// The decoded data-URL bytes.
    pub image: Vec<u8>,
}

struct VlmState {
    script: Mutex<VecDeque<Reply>>,
    last: Mutex<Reply>,
    count: AtomicUsize,
    log: Mutex<Vec<Recorded>>,
}

/// A running scripted VLM.
pub struct ScriptedVlm {
    /// Its address.
    pub addr: SocketAddr,
    state: Arc<VlmState>,
}

impl ScriptedVlm {
    /// Requests received so far.
    pub fn requests(&self) -> usize {
        self.state.count.load(Ordering::SeqCst)
    }

    /// Everything received so far.
    pub fn recorded(&self) -> Vec<Recorded> {
        self.state.log.lock().unwrap().clone()
    }

    /// `http://ADDR/v1` (an OpenAI base URL).
    pub fn base_url(&self) -> String {
        format!("http://{}/v1", self.addr)
    }

    /// A VLM config pointing here.
    pub fn config(&self) -> VlmConfig {
        VlmConfig::new(self.base_url()).with_model("Qwen/Qwen3-VL-8B-Instruct")
    }
}

/// Starts a scripted VLM answering `replies` in order (the last one repeats).
pub async fn start_vlm(replies: Vec<Reply>) -> ScriptedVlm {
    let last = replies
        .last()
        .cloned()
        .unwrap_or(Reply::Status(500, "empty script".into()));
    let state = Arc::new(VlmState {
        script: Mutex::new(replies.into()),
        last: Mutex::new(last),
        count: AtomicUsize::new(0),
        log: Mutex::new(Vec::new()),
    });
    let app = Router::new()
        .route("/v1/chat/completions", post(chat))
        .layer(DefaultBodyLimit::max(64 * 1024 * 1024))
        .with_state(state.clone());
    let addr = serve_app(app).await;
    ScriptedVlm { addr, state }
}

async fn serve_app(app: Router) -> SocketAddr {
    let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
    let addr = listener.local_addr().unwrap();
    tokio::spawn(async move {
        let _ = axum::serve(listener, app).await;
    });
    addr
}

fn decode_data_url(body: &Value) -> (Option<(u32, u32)>, Option<String>, Vec<u8>) {
    let url = body["messages"]
        .as_array()
        .and_then(|messages| {
            messages.iter().find_map(|m| {
                m["content"].as_array().and_then(|parts| {
                    parts
                        .iter()
                        .find_map(|p| p["image_url"]["url"].as_str().map(str::to_owned))
                })
            })
        })
        .unwrap_or_default();
    let Some(rest) = url.strip_prefix("data:") else {
        return (None, None, Vec::new());
    };
    let Some((meta, data)) = rest.split_once(";base64,") else {
        return (None, None, Vec::new());
    };
    let bytes = base64::engine::general_purpose::STANDARD
        .decode(data)
        .expect("the data URL is base64");
    // The header only: a full decode is slow in debug builds (see `decode_fully`).
    let size = image::ImageReader::new(Cursor::new(&bytes))
        .with_guessed_format()
        .expect("readable")
        .into_dimensions()
        .expect("the data URL holds an image");
    (Some(size), Some(meta.to_owned()), bytes)
}

/// Decodes a recorded image completely; its size.
pub fn decode_fully(bytes: &[u8]) -> (u32, u32) {
    let img = image::load_from_memory(bytes).expect("the image sent decodes");
    (img.width(), img.height())
}

async fn chat(State(state): State<Arc<VlmState>>, headers: HeaderMap, body: Bytes) -> Response {
    state.count.fetch_add(1, Ordering::SeqCst);
    let json: Value = serde_json::from_slice(&body).expect("the gateway sends JSON");
    let (image_size, image_mime, image) = decode_data_url(&json);
    state.log.lock().unwrap().push(Recorded {
        body: json,
        authorization: headers
            .get("authorization")
            .and_then(|v| v.to_str().ok())
            .map(str::to_owned),
        image_size,
        image_mime,
        image,
    });
    let reply = {
        let mut script = state.script.lock().unwrap();
        script
            .pop_front()
            .unwrap_or_else(|| state.last.lock().unwrap().clone())
    };
    answer(reply).await
}

async fn answer(reply: Reply) -> Response {
    let mut reply = reply;
    loop {
        match reply {
            Reply::Slow(delay, inner) => {
                tokio::time::sleep(delay).await;
                reply = *inner;
            }
            Reply::Content(text) => return completion(&text, "stop"),
            Reply::Truncated(text) => return completion(&text, "length"),
            Reply::Status(code, body) => {
                return (StatusCode::from_u16(code).unwrap(), body).into_response();
            }
        }
    }
}

fn completion(text: &str, finish: &str) -> Response {
    axum::Json(json!({
        "id": "chatcmpl-test",
        "object": "chat.completion",
        "created": 1,
        "model": "Qwen/Qwen3-VL-8B-Instruct",
        "choices": [{"index": 0, "message": {"role": "assistant", "content": text}, "finish_reason": finish}],
        "usage": {"prompt_tokens": 10, "completion_tokens": 10, "total_tokens": 20}
    }))
    .into_response()
}

/// What the fake transcription server received.
#[derive(Debug, Clone, Default)]
pub struct AsrRecord {
    /// Text fields by name.
    pub fields: Vec<(String, String)>,
    /// The `file` part's bytes length and file name.
    pub file: Option<(usize, String)>,
}

/// A running scripted transcription server.
pub struct ScriptedAsr {
    /// Address.
    pub addr: SocketAddr,
    log: Arc<Mutex<Vec<AsrRecord>>>,
}

impl ScriptedAsr {
    /// Everything received.
    pub fn recorded(&self) -> Vec<AsrRecord> {
        self.log.lock().unwrap().clone()
    }

    /// A transcription config pointing here.
    pub fn config(&self) -> TranscriptionConfig {
        TranscriptionConfig::new(format!("http://{}", self.addr))
            .with_model("openai/whisper-large-v3")
    }
}

/// Starts a transcription server that answers every file with `{"text": transcript}`.
pub async fn start_asr(transcript: &str) -> ScriptedAsr {
    let log = Arc::new(Mutex::new(Vec::new()));
    let text = transcript.to_owned();
    let state = (log.clone(), text);
    let app = Router::new()
        .route("/v1/audio/transcriptions", post(transcribe))
        .with_state(state);
    let addr = serve_app(app).await;
    ScriptedAsr { addr, log }
}

async fn transcribe(
    State((log, text)): State<(Arc<Mutex<Vec<AsrRecord>>>, String)>,
    mut multipart: Multipart,
) -> Response {
    let mut record = AsrRecord::default();
    while let Ok(Some(field)) = multipart.next_field().await {
        let name = field.name().unwrap_or("").to_owned();
        let file_name = field.file_name().map(str::to_owned);
        let bytes = field.bytes().await.unwrap_or_default();
        if name == "file" {
            record.file = Some((bytes.len(), file_name.unwrap_or_default()));
        } else {
            record
                .fields
                .push((name, String::from_utf8_lossy(&bytes).into_owned()));
        }
    }
    log.lock().unwrap().push(record);
    axum::Json(json!({"text": text})).into_response()
}

/// Starts a gateway on a free loopback port.
pub async fn gateway(config: GatewayConfig) -> GatewayHandle {
    orcestra_gateway::spawn_ephemeral(config)
        .await
        .expect("the gateway starts")
}

/// A multipart form with scene, command and (optionally) an image.
pub fn form(command: Option<&str>, image: Option<(Vec<u8>, &str)>) -> reqwest::multipart::Form {
    let mut form = reqwest::multipart::Form::new().part(
        "scene",
        reqwest::multipart::Part::text(scene_text())
            .mime_str("application/json")
            .unwrap(),
    );
    if let Some(c) = command {
        form = form.text("command", c.to_owned());
    }
    if let Some((bytes, mime)) = image {
        form = form.part(
            "image",
            reqwest::multipart::Part::bytes(bytes)
                .file_name("view")
                .mime_str(mime)
                .unwrap(),
        );
    }
    form
}

/// Posts a multipart form to the gateway's `/v1/plan`.
pub async fn post_form(
    gateway: &GatewayHandle,
    form: reqwest::multipart::Form,
) -> reqwest::Response {
    reqwest::Client::new()
        .post(format!("{}/v1/plan", gateway.url()))
        .multipart(form)
        .send()
        .await
        .expect("the gateway answers")
}

/// Posts a JSON body to the gateway's `/v1/plan`.
pub async fn post_json(gateway: &GatewayHandle, body: &Value) -> reqwest::Response {
    reqwest::Client::new()
        .post(format!("{}/v1/plan", gateway.url()))
        .json(body)
        .send()
        .await
        .expect("the gateway answers")
}

/// Status and parsed JSON body of a response.
pub async fn status_json(response: reqwest::Response) -> (u16, Value) {
    let status = response.status().as_u16();
    let text = response.text().await.unwrap();
    let value = serde_json::from_str(&text).unwrap_or_else(|e| panic!("not JSON ({e}): {text}"));
    (status, value)
}

/// Asserts an error answer: status and code; returns the error object.
pub async fn expect_error(response: reqwest::Response, status: u16, code: &str) -> Value {
    let (got, body) = status_json(response).await;
    assert_eq!(got, status, "status for {code}: {body}");
    assert_eq!(body["error"]["code"], code, "{body}");
    assert!(
        body["error"]["message"]
            .as_str()
            .is_some_and(|m| !m.is_empty()),
        "{body}"
    );
    body["error"].clone()
}

/// A config with the scripted VLM and a short deadline.
pub fn vlm_gateway_config(vlm: &ScriptedVlm) -> GatewayConfig {
    GatewayConfig::default()
        .with_vlm(Some(vlm.config()))
        .with_request_deadline(Duration::from_secs(10))
}

//! Speech over real loopback HTTP: audio is transcribed by a scripted
//! `/v1/audio/transcriptions` server and the transcript becomes the command.

mod common;

use std::time::Duration;

use base64::Engine;
use common::*;
use orcestra_gateway::{GatewayConfig, TranscriptionConfig};
use serde_json::json;

fn wav() -> Vec<u8> {
    // A tiny RIFF/WAVE header and silence: the scripted server does not listen to it.
    let mut bytes = b"RIFF\x24\x00\x00\x00WAVEfmt ".to_vec();
    bytes.extend_from_slice(&[
        16, 0, 0, 0, 1, 0, 1, 0, 0x80, 0x3e, 0, 0, 0, 0x7d, 0, 0, 2, 0, 16, 0,
    ]);
    bytes.extend_from_slice(b"data\x00\x00\x00\x00");
    bytes
}

fn audio_form(command: Option<&str>) -> reqwest::multipart::Form {
    form(command, None).part(
        "audio",
        reqwest::multipart::Part::bytes(wav())
            .file_name("command.wav")
            .mime_str("audio/wav")
            .unwrap(),
    )
}

#[tokio::test]
async fn audio_is_transcribed_and_the_transcript_wins_over_the_text() {
    let asr = start_asr(COMMAND).await;
    let gw = gateway(GatewayConfig::default().with_transcription(Some(asr.config()))).await;
    let typed = "drive the scout to the box";
    let (status, body) = status_json(post_form(&gw, audio_form(Some(typed))).await).await;
    assert_eq!(status, 200, "{body}");
    assert_eq!(body["command"], COMMAND);
    let d = &body["response"]["diagnostics"];
    assert_eq!(d["transcript"], COMMAND);
    assert_eq!(d["source"], "embedded_interpreter");
    assert!(d["text"].as_str().unwrap().contains(typed), "{d}");
    assert!(d["timings_ms"]["transcription"].as_f64().is_some());
    assert_eq!(
        body["response"]["plan"]["target_robot"], "ur3",
        "planned from the transcript"
    );

    let seen = asr.recorded();
    assert_eq!(seen.len(), 1);
    let field = |name: &str| {
        seen[0]
            .fields
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.clone())
    };
    assert_eq!(field("model").as_deref(), Some("openai/whisper-large-v3"));
    assert_eq!(field("response_format").as_deref(), Some("json"));
    assert_eq!(field("language").as_deref(), Some("en"));
    let (len, name) = seen[0].file.clone().unwrap();
    assert_eq!(len, wav().len());
    assert_eq!(name, "command.wav");
}

#[tokio::test]
async fn audio_alone_in_json_with_base64_works() {
    let asr = start_asr(COMMAND).await;
    let gw = gateway(GatewayConfig::default().with_transcription(Some(asr.config()))).await;
    let body = json!({
        "scene": serde_json::from_str::<serde_json::Value>(scene_text()).unwrap(),
        "audio_base64": base64::engine::general_purpose::STANDARD.encode(wav()),
        "audio_mime": "audio/wav",
    });
    let (status, answer) = status_json(post_json(&gw, &body).await).await;
    assert_eq!(status, 200, "{answer}");
    assert_eq!(answer["response"]["diagnostics"]["transcript"], COMMAND);
}

#[tokio::test]
async fn audio_without_a_transcription_backend_is_422() {
    let gw = gateway(GatewayConfig::default()).await;
    let error = expect_error(
        post_form(&gw, audio_form(Some(COMMAND))).await,
        422,
        "no_transcription_backend",
    )
    .await;
    assert!(
        error["message"]
            .as_str()
            .unwrap()
            .contains("ORCESTRA_ASR_URL")
    );
}

#[tokio::test]
async fn an_empty_transcript_is_422() {
    let asr = start_asr("   ").await;
    let gw = gateway(GatewayConfig::default().with_transcription(Some(asr.config()))).await;
    expect_error(
        post_form(&gw, audio_form(None)).await,
        422,
        "empty_transcript",
    )
    .await;
}

#[tokio::test]
async fn an_unreachable_transcription_server_is_502() {
    let closed = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let url = format!("http://{}", closed.local_addr().unwrap());
    drop(closed);
    let config = GatewayConfig::default().with_transcription(Some(
        TranscriptionConfig::new(url).with_timeout(Duration::from_secs(2)),
    ));
    let gw = gateway(config).await;
    expect_error(
        post_form(&gw, audio_form(None)).await,
        502,
        "transcription_unreachable",
    )
    .await;
}

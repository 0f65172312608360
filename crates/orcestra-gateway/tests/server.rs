//! The server over real loopback HTTP: the offline interpreter path, request formats and
//! their errors, auth, limits, request ids, health and the OpenAPI document.

mod common;

use std::net::SocketAddr;
use std::time::Duration;

use base64::Engine;
use common::*;
use orcestra_gateway::{GatewayConfig, GatewayError};
use orcestra_gateway_client::{PlanRequest, request_plan};
use serde_json::{Value, json};

fn b64(bytes: &[u8]) -> String {
    base64::engine::general_purpose::STANDARD.encode(bytes)
}

fn scene_value() -> Value {
    serde_json::from_str(scene_text()).unwrap()
}

#[tokio::test]
async fn offline_the_interpreter_answers_the_default_command() {
    let gw = gateway(GatewayConfig::default()).await;
    let response = post_form(
        &gw,
        form(Some(COMMAND), Some((jpeg(1280, 960), "image/jpeg"))),
    )
    .await;
    assert!(response.headers().get("x-request-id").is_some());
    let (status, body) = status_json(response).await;
    assert_eq!(status, 200, "{body}");
    let r = &body["response"];
    assert_eq!(r["diagnostics"]["source"], "embedded_interpreter");
    assert_eq!(r["diagnostics"]["model"], "orcestra-interpreter");
    assert_eq!(r["intent"]["action"], "move_to");
    assert_eq!(r["plan"]["target_robot"], "ur3");
    assert_eq!(r["plan"]["waypoints"].as_array().unwrap().len(), 2);
    assert!(body["timings_ms"]["interpreter"].as_f64().is_some());
    assert!(r["diagnostics"]["timings_ms"]["total"].as_f64().is_some());
    assert_eq!(body["request_id"].as_str().unwrap().len(), 36);
}

#[tokio::test]
async fn offline_json_with_base64_works_and_the_image_is_optional() {
    let gw = gateway(GatewayConfig::default()).await;
    let body = json!({
        "image_base64": b64(&png(64, 48)),
        "image_mime": "image/png",
        "scene": scene_value(),
        "command": COMMAND,
    });
    let (status, answer) = status_json(post_json(&gw, &body).await).await;
    assert_eq!(status, 200, "{answer}");
    assert_eq!(
        answer["response"]["diagnostics"]["source"],
        "embedded_interpreter"
    );

    let no_image = json!({"scene": scene_value(), "command": COMMAND});
    let (status, _) = status_json(post_json(&gw, &no_image).await).await;
    assert_eq!(status, 200);
}

#[tokio::test]
async fn offline_not_understood_is_422_with_the_reason() {
    let gw = gateway(GatewayConfig::default()).await;
    let response = post_form(&gw, form(Some("fly to the moon and back"), None)).await;
    let error = expect_error(response, 422, "not_understood").await;
    assert_eq!(error["details"]["source"], "embedded_interpreter");
    assert!(
        error["details"]["reason"]
            .as_str()
            .is_some_and(|r| !r.is_empty())
    );
}

#[tokio::test]
async fn a_configured_token_is_required_on_every_route() {
    let gw = gateway(GatewayConfig::default().with_token(Some("s3cret-token".into()))).await;
    let client = reqwest::Client::new();
    for path in ["/healthz", "/openapi.json"] {
        let r = client
            .get(format!("{}{path}", gw.url()))
            .send()
            .await
            .unwrap();
        assert_eq!(r.headers()["www-authenticate"], "Bearer");
        expect_error(r, 401, "unauthorized").await;
    }
    let wrong = client
        .post(format!("{}/v1/plan", gw.url()))
        .bearer_auth("guess")
        .multipart(form(Some(COMMAND), None))
        .send()
        .await
        .unwrap();
    expect_error(wrong, 401, "unauthorized").await;
    let none = post_form(&gw, form(Some(COMMAND), None)).await;
    expect_error(none, 401, "unauthorized").await;

    let right = client
        .post(format!("{}/v1/plan", gw.url()))
        .bearer_auth("s3cret-token")
        .multipart(form(Some(COMMAND), None))
        .send()
        .await
        .unwrap();
    assert_eq!(right.status(), 200);
    let via_client = request_plan(
        &gw.url(),
        Some("s3cret-token"),
        &PlanRequest::new(scene(), COMMAND),
    )
    .await;
    assert!(via_client.is_ok());
}

#[tokio::test]
async fn a_non_loopback_bind_needs_the_flag_and_a_token() {
    let any: SocketAddr = "0.0.0.0:0".parse().unwrap();
    let err = orcestra_gateway::spawn(GatewayConfig::default().with_bind(any))
        .await
        .unwrap_err();
    assert!(
        matches!(err, GatewayError::NonLoopbackNotAllowed { .. }),
        "{err}"
    );
    let err = orcestra_gateway::spawn(
        GatewayConfig::default()
            .with_bind(any)
            .with_allow_non_loopback(true),
    )
    .await
    .unwrap_err();
    assert!(
        matches!(err, GatewayError::NonLoopbackWithoutToken { .. }),
        "{err}"
    );
}

#[tokio::test]
async fn a_body_over_the_limit_is_413_with_a_json_error() {
    let gw = gateway(GatewayConfig::default()).await;
    let big = vec![0xAB_u8; 9 * 1024 * 1024];
    let response = post_form(&gw, form(Some(COMMAND), Some((big.clone(), "image/jpeg")))).await;
    expect_error(response, 413, "payload_too_large").await;

    // Without a Content-Length (chunked), the limit holds while reading.
    let (status, body) = chunked_post(gw.addr(), 9 * 1024 * 1024).await;
    assert!(status.contains(" 413 "), "{status}");
    assert!(body.contains("payload_too_large"), "{body}");
}

/// Posts `total` bytes with `Transfer-Encoding: chunked` over a raw socket; the status line
/// and the body text of the answer.
async fn chunked_post(addr: SocketAddr, total: usize) -> (String, String) {
    use tokio::io::{AsyncReadExt, AsyncWriteExt};
    let mut socket = tokio::net::TcpStream::connect(addr).await.unwrap();
    let head = format!(
        "POST /v1/plan HTTP/1.1\r\nHost: {addr}\r\nContent-Type: application/json\r\nTransfer-Encoding: chunked\r\nConnection: close\r\n\r\n"
    );
    socket.write_all(head.as_bytes()).await.unwrap();
    let chunk = vec![b' '; 64 * 1024];
    let mut sent = 0;
    while sent < total {
        let frame = [format!("{:x}\r\n", chunk.len()).as_bytes(), &chunk, b"\r\n"].concat();
        if socket.write_all(&frame).await.is_err() {
            break; // the gateway answered and closed early
        }
        sent += chunk.len();
    }
    let _ = socket.write_all(b"0\r\n\r\n").await;
    let mut answer = Vec::new();
    let _ = tokio::time::timeout(Duration::from_secs(10), socket.read_to_end(&mut answer)).await;
    let text = String::from_utf8_lossy(&answer).into_owned();
    let status = text.lines().next().unwrap_or("").to_owned();
    (status, text)
}

#[tokio::test]
async fn bad_base64_is_400() {
    let gw = gateway(GatewayConfig::default()).await;
    let body = json!({"image_base64": "not*base64!", "scene": scene_value(), "command": COMMAND});
    let error = expect_error(post_json(&gw, &body).await, 400, "invalid_base64").await;
    assert_eq!(error["field"], "image_base64");
    let body = json!({"audio_base64": "@@@", "scene": scene_value(), "command": COMMAND});
    expect_error(post_json(&gw, &body).await, 400, "invalid_base64").await;
}

#[tokio::test]
async fn a_wrong_content_type_is_415() {
    let gw = gateway(GatewayConfig::default()).await;
    let response = reqwest::Client::new()
        .post(format!("{}/v1/plan", gw.url()))
        .header("content-type", "text/plain")
        .body(COMMAND)
        .send()
        .await
        .unwrap();
    expect_error(response, 415, "unsupported_media_type").await;

    let gif = form(Some(COMMAND), Some((b"GIF89a....".to_vec(), "image/gif")));
    expect_error(post_form(&gw, gif).await, 415, "unsupported_image_type").await;
}

#[tokio::test]
async fn missing_unknown_and_duplicate_parts_are_400() {
    let gw = gateway(GatewayConfig::default()).await;
    let no_scene = reqwest::multipart::Form::new().text("command", COMMAND);
    let error = expect_error(post_form(&gw, no_scene).await, 400, "missing_part").await;
    assert_eq!(error["field"], "scene");

    let error = expect_error(post_form(&gw, form(None, None)).await, 400, "missing_part").await;
    assert_eq!(error["field"], "command");

    let error = expect_error(
        post_json(&gw, &json!({"command": COMMAND})).await,
        400,
        "missing_part",
    )
    .await;
    assert_eq!(error["field"], "scene");

    let extra = form(Some(COMMAND), None).text("colour", "red");
    expect_error(post_form(&gw, extra).await, 400, "unknown_part").await;
    let twice = form(Some(COMMAND), None).text("command", "again");
    expect_error(post_form(&gw, twice).await, 400, "duplicate_part").await;

    let garbage =
        json!({"scene": scene_value(), "command": COMMAND, "image_base64": b64(b"hello")});
    expect_error(
        post_json(&gw, &garbage).await,
        415,
        "unsupported_image_type",
    )
    .await;
}

#[tokio::test]
async fn a_malformed_scene_is_400_with_line_and_column() {
    let gw = gateway(GatewayConfig::default()).await;
    let broken = "{\n  \"schema_version\": 1,\n  \"name\": \"x\",\n  \"floor\": {\"height\": 0.0, \"half_extents\": [1.0]}\n}";
    let form = reqwest::multipart::Form::new()
        .text("scene", broken)
        .text("command", COMMAND);
    let error = expect_error(post_form(&gw, form).await, 400, "invalid_scene").await;
    assert_eq!(error["line"], 4, "{error}");
    assert!(error["column"].as_u64().unwrap() > 1);
    assert!(
        error["field"].as_str().unwrap().starts_with("scene.floor"),
        "{error}"
    );

    let syntax = reqwest::multipart::Form::new()
        .text("scene", "{\"schema_version\": 1,\n \"name\": }")
        .text("command", COMMAND);
    let error = expect_error(post_form(&gw, syntax).await, 400, "invalid_scene").await;
    assert_eq!(error["line"], 2);

    let bad_json = reqwest::Client::new()
        .post(format!("{}/v1/plan", gw.url()))
        .header("content-type", "application/json")
        .body("{\"scene\": {,}")
        .send()
        .await
        .unwrap();
    let error = expect_error(bad_json, 400, "invalid_json").await;
    assert_eq!(error["line"], 1);
}

#[tokio::test]
async fn the_concurrency_limit_answers_503_with_retry_after() {
    let vlm = start_vlm(vec![Reply::Slow(
        Duration::from_millis(1500),
        Box::new(Reply::Content(good_json())),
    )])
    .await;
    let gw = gateway(vlm_gateway_config(&vlm).with_max_concurrency(1)).await;
    let url = gw.url();
    let first = tokio::spawn(async move {
        reqwest::Client::new()
            .post(format!("{url}/v1/plan"))
            .multipart(form(Some(COMMAND), Some((jpeg(320, 240), "image/jpeg"))))
            .send()
            .await
            .unwrap()
            .status()
            .as_u16()
    });
    for _ in 0..200 {
        if vlm.requests() == 1 {
            break;
        }
        tokio::time::sleep(Duration::from_millis(10)).await;
    }
    assert_eq!(vlm.requests(), 1, "the first request reached the VLM");
    let second = post_form(
        &gw,
        form(Some(COMMAND), Some((jpeg(320, 240), "image/jpeg"))),
    )
    .await;
    assert_eq!(second.headers()["retry-after"], "1");
    expect_error(second, 503, "overloaded").await;
    assert_eq!(first.await.unwrap(), 200);
    // The slot is free again.
    let third = post_form(
        &gw,
        form(Some(COMMAND), Some((jpeg(320, 240), "image/jpeg"))),
    )
    .await;
    assert_eq!(third.status(), 200);
}

#[tokio::test]
async fn request_ids_are_echoed_or_made() {
    let gw = gateway(GatewayConfig::default()).await;
    let client = reqwest::Client::new();
    let r = client
        .post(format!("{}/v1/plan", gw.url()))
        .header("x-request-id", "headset-42")
        .multipart(form(Some(COMMAND), None))
        .send()
        .await
        .unwrap();
    assert_eq!(r.headers()["x-request-id"], "headset-42");
    let (_, body) = status_json(r).await;
    assert_eq!(body["request_id"], "headset-42");

    let r = client
        .get(format!("{}/healthz", gw.url()))
        .header("x-request-id", "../../etc/passwd")
        .send()
        .await
        .unwrap();
    let id = r.headers()["x-request-id"].to_str().unwrap().to_owned();
    assert_ne!(id, "../../etc/passwd");
    assert_eq!(id.len(), 36, "a fresh uuid");

    let r = client
        .get(format!("{}/nope", gw.url()))
        .send()
        .await
        .unwrap();
    assert!(r.headers().get("x-request-id").is_some());
    expect_error(r, 404, "not_found").await;
    let r = client
        .get(format!("{}/v1/plan", gw.url()))
        .send()
        .await
        .unwrap();
    expect_error(r, 405, "method_not_allowed").await;
}

#[tokio::test]
async fn healthz_says_which_backends_are_configured() {
    let gw = gateway(GatewayConfig::default()).await;
    let (status, body) =
        status_json(reqwest::get(format!("{}/healthz", gw.url())).await.unwrap()).await;
    assert_eq!(status, 200);
    assert_eq!(body["status"], "ok");
    assert_eq!(body["vlm"]["configured"], false);
    assert_eq!(body["transcription"]["configured"], false);
    assert_eq!(body["plan_source"], "embedded_interpreter");

    let vlm = start_vlm(vec![]).await;
    let asr = start_asr("hello").await;
    let gw = gateway(
        GatewayConfig::default()
            .with_vlm(Some(vlm.config()))
            .with_transcription(Some(asr.config())),
    )
    .await;
    let (_, body) = status_json(reqwest::get(format!("{}/healthz", gw.url())).await.unwrap()).await;
    assert_eq!(body["vlm"]["configured"], true);
    assert_eq!(body["vlm"]["model"], "Qwen/Qwen3-VL-8B-Instruct");
    assert_eq!(body["transcription"]["configured"], true);
    assert_eq!(body["plan_source"], "vlm");
}

#[tokio::test]
async fn openapi_json_is_an_openapi_3_document_of_the_plan_route() {
    let gw = gateway(GatewayConfig::default()).await;
    let r = reqwest::get(format!("{}/openapi.json", gw.url()))
        .await
        .unwrap();
    assert_eq!(r.headers()["content-type"], "application/json");
    let (status, doc) = status_json(r).await;
    assert_eq!(status, 200);
    assert!(doc["openapi"].as_str().unwrap().starts_with("3."));
    let plan = &doc["paths"]["/v1/plan"]["post"];
    let content = &plan["requestBody"]["content"];
    assert!(content["multipart/form-data"].is_object());
    assert!(content["application/json"].is_object());
    for status in [
        "200", "400", "401", "413", "415", "422", "502", "503", "504",
    ] {
        assert!(plan["responses"][status].is_object(), "{status}");
    }
    let schemas = &doc["components"]["schemas"];
    assert!(schemas["VlmResponse"]["properties"]["groundings"].is_object());
    assert!(schemas["Scene"].is_object());
    assert!(doc["paths"]["/healthz"]["get"].is_object());
}

#[tokio::test]
async fn nothing_is_saved_unless_asked_and_save_dir_keeps_request_and_answer() {
    let dir = std::env::temp_dir().join(format!("orcestra-gateway-save-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let gw = gateway(GatewayConfig::default().with_save_dir(Some(dir.clone()))).await;
    let r = reqwest::Client::new()
        .post(format!("{}/v1/plan", gw.url()))
        .header("x-request-id", "saved-1")
        .multipart(form(Some(COMMAND), Some((png(64, 64), "image/png"))))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 200);
    let folder = dir.join("saved-1");
    for file in ["scene.json", "command.txt", "image.png", "response.json"] {
        assert!(folder.join(file).is_file(), "{file}");
    }
    let saved: Value =
        serde_json::from_str(&std::fs::read_to_string(folder.join("response.json")).unwrap())
            .unwrap();
    assert_eq!(saved["request_id"], "saved-1");
    std::fs::remove_dir_all(&dir).unwrap();
}

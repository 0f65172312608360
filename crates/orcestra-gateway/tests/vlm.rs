//! The VLM path over real loopback HTTP against a scripted OpenAI-compatible server that
//! answers like Qwen3-VL: good, fenced, prose-wrapped, truncated, wrong-schema and nonsense
//! replies, HTTP 500, slow replies and a closed port.

mod common;

use std::time::{Duration, Instant};

use common::*;
use orcestra_gateway::{GatewayConfig, VlmConfig};
use serde_json::json;

async fn plan_with(replies: Vec<Reply>) -> (ScriptedVlm, reqwest::Response) {
    let vlm = start_vlm(replies).await;
    let gw = gateway(vlm_gateway_config(&vlm)).await;
    let response = post_form(
        &gw,
        form(Some(COMMAND), Some((jpeg(1280, 960), "image/jpeg"))),
    )
    .await;
    (vlm, response)
}

#[tokio::test]
async fn a_good_reply_is_answered_with_r_from_the_vlm() {
    let vlm = start_vlm(vec![Reply::Content(good_json())]).await;
    let gw = gateway(
        vlm_gateway_config(&vlm).with_vlm(Some(vlm.config().with_api_key(Some("vlm-key".into())))),
    )
    .await;
    let response = post_form(
        &gw,
        form(Some(COMMAND), Some((jpeg(640, 480), "image/jpeg"))),
    )
    .await;
    let (status, body) = status_json(response).await;
    assert_eq!(status, 200, "{body}");
    let d = &body["response"]["diagnostics"];
    assert_eq!(d["source"], "vlm");
    assert_eq!(d["model"], "Qwen/Qwen3-VL-8B-Instruct");
    for key in ["vlm", "image_prep", "total"] {
        assert!(d["timings_ms"][key].as_f64().is_some(), "{key} in {d}");
        assert!(
            body["timings_ms"][key].as_f64().is_some(),
            "{key} in {body}"
        );
    }
    assert_eq!(
        body["response"]["plan"],
        serde_json::to_value(good_response().plan).unwrap()
    );
    assert_eq!(body["command"], COMMAND);
    assert_eq!(vlm.requests(), 1);

    let sent = &vlm.recorded()[0];
    assert_eq!(sent.authorization.as_deref(), Some("Bearer vlm-key"));
    assert_eq!(sent.body["model"], "Qwen/Qwen3-VL-8B-Instruct");
    let format = &sent.body["response_format"];
    assert_eq!(format["type"], "json_schema");
    assert_eq!(format["json_schema"]["name"], "orcestra_vlm_response");
    assert!(format["json_schema"]["schema"]["properties"]["groundings"].is_object());
    let system = sent.body["messages"][0]["content"].as_str().unwrap();
    for name in [
        "\"ur3\"",
        "\"kr600\"",
        "\"scout\"",
        "\"g1\"",
        "\"orange cube\"",
        "\"black box\"",
        "arm_tcp_path",
        "0..1000",
    ] {
        assert!(system.contains(name), "{name} not in the system prompt");
    }
    let user = &sent.body["messages"][1]["content"];
    assert_eq!(user[0]["type"], "image_url");
    assert!(user[1]["text"].as_str().unwrap().contains(COMMAND));
    assert_eq!(sent.image_mime.as_deref(), Some("image/jpeg"));
}

#[tokio::test]
async fn the_image_sent_has_sides_that_are_multiples_of_32_within_the_budget() {
    for (w, h, png_input) in [
        (1920, 1080, false),
        (1000, 750, true),
        (100, 70, false),
        (1280, 960, false),
    ] {
        let vlm = start_vlm(vec![Reply::Content(good_json())]).await;
        let budget = 1280 * 1280;
        // Debug builds resample slowly: a generous deadline.
        let slow_ok = vlm_gateway_config(&vlm).with_request_deadline(Duration::from_secs(120));
        let gw = gateway(slow_ok).await;
        let image = if png_input {
            (png(w, h), "image/png")
        } else {
            (jpeg(w, h), "image/jpeg")
        };
        let (status, body) =
            status_json(post_form(&gw, form(Some(COMMAND), Some(image))).await).await;
        assert_eq!(status, 200, "{body}");
        let sent = &vlm.recorded()[0];
        let (sw, sh) = sent.image_size.unwrap();
        assert_eq!(decode_fully(&sent.image), (sw, sh));
        assert_eq!((sw % 32, sh % 32), (0, 0), "{w}x{h} sent as {sw}x{sh}");
        assert!(
            u64::from(sw) * u64::from(sh) <= budget,
            "{w}x{h} sent as {sw}x{sh}"
        );
        // The aspect ratio survives up to the rounding to whole patches.
        let aspect = |a: u32, b: u32| f64::from(a) / f64::from(b);
        assert!(
            (aspect(sw, sh) / aspect(w, h) - 1.0).abs() < 0.06,
            "{w}x{h} sent as {sw}x{sh}"
        );
    }
}

#[tokio::test]
async fn fenced_json_is_extracted() {
    let (vlm, response) = plan_with(vec![Reply::Content(format!(
        "```json\n{}\n```",
        good_json()
    ))])
    .await;
    let (status, body) = status_json(response).await;
    assert_eq!(status, 200, "{body}");
    assert_eq!(body["response"]["diagnostics"]["source"], "vlm");
    assert_eq!(vlm.requests(), 1);
}

#[tokio::test]
async fn prose_around_the_json_is_ignored() {
    let text = format!(
        "Sure! The gripper should go to the cube {{first}} and then the box.\n{}\nLet me know if you need more.",
        good_json()
    );
    let (vlm, response) = plan_with(vec![Reply::Content(text)]).await;
    let (status, body) = status_json(response).await;
    assert_eq!(status, 200, "{body}");
    assert_eq!(vlm.requests(), 1);
}

#[tokio::test]
async fn a_truncated_reply_is_a_typed_502() {
    let json = good_json();
    let cut = json[..json.len() / 2].to_owned();
    let (vlm, response) = plan_with(vec![Reply::Truncated(cut)]).await;
    expect_error(response, 502, "vlm_truncated").await;
    assert_eq!(vlm.requests(), 1, "a truncated reply is not retried");
}

#[tokio::test]
async fn a_wrong_schema_is_retried_once_and_only_once() {
    let wrong = json!({"schema_version": 1, "intent": "move", "plan": []}).to_string();
    let (vlm, response) = plan_with(vec![Reply::Content(wrong)]).await;
    let error = expect_error(response, 502, "vlm_schema_mismatch").await;
    assert_eq!(error["details"]["attempts"], 2);
    assert_eq!(vlm.requests(), 2, "exactly one retry");
    let retry = &vlm.recorded()[1].body["messages"];
    let messages = retry.as_array().unwrap();
    assert_eq!(messages.len(), 4);
    assert_eq!(messages[2]["role"], "assistant");
    assert!(
        messages[3]["content"]
            .as_str()
            .unwrap()
            .contains("only that JSON object")
    );
}

#[tokio::test]
async fn babble_then_good_json_succeeds_on_the_retry() {
    let (vlm, response) = plan_with(vec![
        Reply::Content("I think the robot should move to the cube.".into()),
        Reply::Content(good_json()),
    ])
    .await;
    let (status, body) = status_json(response).await;
    assert_eq!(status, 200, "{body}");
    assert_eq!(vlm.requests(), 2);
}

#[tokio::test]
async fn babble_twice_is_unparseable() {
    let (vlm, response) = plan_with(vec![Reply::Content("No JSON here, sorry.".into())]).await;
    expect_error(response, 502, "vlm_unparseable").await;
    assert_eq!(vlm.requests(), 2);
}

#[tokio::test]
async fn a_confidence_of_7_is_implausible_and_named() {
    let mut r = good_value();
    assert!(
        !r["groundings"].as_array().unwrap().is_empty(),
        "the default view grounds objects"
    );
    r["groundings"][0]["confidence"] = json!(7.0);
    let (vlm, response) = plan_with(vec![Reply::Content(r.to_string())]).await;
    let error = expect_error(response, 502, "vlm_implausible").await;
    assert_eq!(error["field"], "groundings[0].confidence");
    assert_eq!(vlm.requests(), 1, "nonsense is not retried");
}

#[tokio::test]
async fn a_bbox_out_of_range_is_implausible() {
    let mut r = good_value();
    r["groundings"][0]["image_ref"] = json!({"bbox": [100.0, 100.0, 1500.0, 200.0]});
    r["groundings"][0]["coordinates"] = json!("normalized1000");
    let (_, response) = plan_with(vec![Reply::Content(r.to_string())]).await;
    let error = expect_error(response, 502, "vlm_implausible").await;
    assert_eq!(error["field"], "groundings[0].image_ref");

    let mut r = good_value();
    r["groundings"][0]["image_ref"] = json!({"bbox": [600.0, 100.0, 500.0, 200.0]});
    r["groundings"][0]["coordinates"] = json!("normalized1000");
    let (_, response) = plan_with(vec![Reply::Content(r.to_string())]).await;
    expect_error(response, 502, "vlm_implausible").await;
}

#[tokio::test]
async fn waypoints_must_reference_existing_groundings_robots_and_objects() {
    let mut r = good_value();
    r["plan"]["waypoints"][0]["target"] = json!({"grounding": "g99"});
    let (_, response) = plan_with(vec![Reply::Content(r.to_string())]).await;
    let error = expect_error(response, 502, "vlm_implausible").await;
    assert_eq!(error["field"], "plan.waypoints[0].target.grounding");

    let mut r = good_value();
    r["plan"]["target_robot"] = json!("r2d2");
    let (_, response) = plan_with(vec![Reply::Content(r.to_string())]).await;
    let error = expect_error(response, 502, "vlm_implausible").await;
    assert_eq!(error["field"], "plan.target_robot");

    let mut r = good_value();
    r["plan"]["kind"] = json!("base_route");
    let (_, response) = plan_with(vec![Reply::Content(r.to_string())]).await;
    let error = expect_error(response, 502, "vlm_implausible").await;
    assert_eq!(error["field"], "plan.kind");
}

#[tokio::test]
async fn pixel_coordinates_are_rescaled_to_the_original_image() {
    let mut r = good_value();
    // The 1920×1440 view is sent as 1440×1120 (budget 1280²): a box in sent pixels...
    r["groundings"][0]["image_ref"] = json!({"bbox": [360.0, 280.0, 720.0, 560.0]});
    r["groundings"][0]["coordinates"] = json!("pixels");
    let vlm = start_vlm(vec![Reply::Content(r.to_string())]).await;
    let slow_ok = vlm_gateway_config(&vlm).with_request_deadline(Duration::from_secs(120));
    let gw = gateway(slow_ok).await;
    let view = jpeg(1920, 1440);
    let response = post_form(&gw, form(Some(COMMAND), Some((view, "image/jpeg")))).await;
    let (status, body) = status_json(response).await;
    assert_eq!(status, 200, "{body}");
    let (sw, sh) = vlm.recorded()[0].image_size.unwrap();
    assert_eq!((sw, sh), (1440, 1120));
    // ...comes back in pixels of the original.
    let bbox = body["response"]["groundings"][0]["image_ref"]["bbox"]
        .as_array()
        .unwrap()
        .clone();
    let got: Vec<f64> = bbox.iter().map(|v| v.as_f64().unwrap()).collect();
    let expect = [
        360.0 * 1920.0 / 1440.0,
        280.0 * 1440.0 / 1120.0,
        720.0 * 1920.0 / 1440.0,
        560.0 * 1440.0 / 1120.0,
    ];
    for (g, e) in got.iter().zip(expect) {
        assert!((g - e).abs() < 1e-9, "{got:?} vs {expect:?}");
    }
    assert_eq!(body["response"]["groundings"][0]["coordinates"], "pixels");
}

#[tokio::test]
async fn an_unknown_intent_is_not_understood() {
    let r = json!({
        "schema_version": 1,
        "intent": {"action": "unknown", "summary": "fly"},
        "groundings": [],
        "plan": {"kind": "arm_tcp_path", "target_robot": "", "waypoints": []},
        "diagnostics": {"text": "no robot here can fly"}
    });
    let (_, response) = plan_with(vec![Reply::Content(r.to_string())]).await;
    let error = expect_error(response, 422, "not_understood").await;
    assert!(error["message"].as_str().unwrap().contains("fly"));
}

#[tokio::test]
async fn http_500_is_a_bad_gateway() {
    let (vlm, response) = plan_with(vec![Reply::Status(500, "CUDA out of memory".into())]).await;
    let error = expect_error(response, 502, "vlm_http_error").await;
    assert_eq!(error["details"]["status"], 500);
    assert_eq!(vlm.requests(), 1);
}

#[tokio::test]
async fn a_reply_slower_than_the_deadline_is_504() {
    let vlm = start_vlm(vec![Reply::Slow(
        Duration::from_secs(5),
        Box::new(Reply::Content(good_json())),
    )])
    .await;
    let config = vlm_gateway_config(&vlm).with_request_deadline(Duration::from_millis(400));
    let gw = gateway(config).await;
    let started = Instant::now();
    let response = post_form(
        &gw,
        form(Some(COMMAND), Some((jpeg(640, 480), "image/jpeg"))),
    )
    .await;
    expect_error(response, 504, "deadline_exceeded").await;
    assert!(
        started.elapsed() < Duration::from_secs(3),
        "{:?}",
        started.elapsed()
    );
}

#[tokio::test]
async fn a_reply_slower_than_the_read_timeout_is_504() {
    let vlm = start_vlm(vec![Reply::Slow(
        Duration::from_secs(5),
        Box::new(Reply::Content(good_json())),
    )])
    .await;
    let config = GatewayConfig::default()
        .with_vlm(Some(
            vlm.config().with_read_timeout(Duration::from_millis(300)),
        ))
        .with_request_deadline(Duration::from_secs(10));
    let gw = gateway(config).await;
    let response = post_form(
        &gw,
        form(Some(COMMAND), Some((jpeg(640, 480), "image/jpeg"))),
    )
    .await;
    expect_error(response, 504, "vlm_timeout").await;
}

#[tokio::test]
async fn a_refused_connection_is_a_bad_gateway() {
    let closed = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let port = closed.local_addr().unwrap().port();
    drop(closed);
    let config =
        GatewayConfig::default().with_vlm(Some(VlmConfig::new(format!("http://127.0.0.1:{port}"))));
    let gw = gateway(config).await;
    let response = post_form(
        &gw,
        form(Some(COMMAND), Some((jpeg(640, 480), "image/jpeg"))),
    )
    .await;
    let error = expect_error(response, 502, "vlm_unreachable").await;
    assert!(
        error["message"]
            .as_str()
            .unwrap()
            .contains(&port.to_string())
    );
}

#[tokio::test]
async fn the_vlm_needs_the_image() {
    let vlm = start_vlm(vec![Reply::Content(good_json())]).await;
    let gw = gateway(vlm_gateway_config(&vlm)).await;
    let error = expect_error(
        post_form(&gw, form(Some(COMMAND), None)).await,
        400,
        "missing_part",
    )
    .await;
    assert_eq!(error["field"], "image");
    assert_eq!(vlm.requests(), 0);
}

//! The client against the real gateway server on loopback: the async and the blocking API,
//! typed refusals, an unreachable gateway, bad URLs, and the blocking API inside a runtime.

use std::io::Cursor;
use std::time::Duration;

use orcestra_gateway::{GatewayConfig, GatewayHandle};
use orcestra_gateway_client::{
    BlockingGatewayClient, ClientError, ErrorCode, GatewayClient, PlanRequest, request_plan,
};
use orcestra_plan::Scene;

const COMMAND: &str = "move the gripper to the orange cube, then to the black box";

fn scene() -> Scene {
    let text = include_str!("../../../assets/scenes/default.json");
    orcestra_plan::io::from_json_str(text, "default.json").expect("default scene loads")
}

fn jpeg(width: u32, height: u32) -> Vec<u8> {
    let img = image::RgbImage::from_fn(width, height, |x, y| {
        image::Rgb([(x % 251) as u8, (y % 241) as u8, ((x + y) % 256) as u8])
    });
    let mut out = Vec::new();
    img.write_to(&mut Cursor::new(&mut out), image::ImageFormat::Jpeg)
        .expect("jpeg encodes");
    out
}

/// A loopback URL nothing listens on.
fn closed_url() -> String {
    let closed = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let url = format!("http://{}", closed.local_addr().unwrap());
    drop(closed);
    url
}

#[tokio::test]
async fn the_async_client_round_trips_and_reports_typed_errors() {
    let gw = orcestra_gateway::spawn_ephemeral(GatewayConfig::default())
        .await
        .unwrap();
    let request = PlanRequest::new(scene(), COMMAND).with_image(jpeg(320, 240), "image/jpeg");
    let answer = request_plan(&gw.url(), None, &request).await.unwrap();
    assert_eq!(answer.response.plan.target_robot, "ur3");
    assert_eq!(answer.command, COMMAND);

    let client = GatewayClient::new(&gw.url(), None).unwrap();
    let health = client.health().await.unwrap();
    assert_eq!(health.plan_source, "embedded_interpreter");
    let err = client
        .plan(&PlanRequest::new(scene(), "fly away"))
        .await
        .unwrap_err();
    assert_eq!(err.code(), Some(ErrorCode::NotUnderstood));
    assert!(matches!(err, ClientError::Api { status: 422, .. }));

    let err = request_plan(&closed_url(), None, &request)
        .await
        .unwrap_err();
    assert!(matches!(err, ClientError::Unreachable { .. }), "{err}");
    for bad in ["localhost:1", "http://", "ftp://host", "http://a b"] {
        assert!(
            matches!(
                GatewayClient::new(bad, None),
                Err(ClientError::InvalidUrl(_))
            ),
            "{bad}"
        );
    }
    gw.shutdown().await.unwrap();
}

/// The server on a runtime of the test's own; the test thread itself stays outside it.
fn server(config: GatewayConfig) -> (tokio::runtime::Runtime, GatewayHandle) {
    let runtime = tokio::runtime::Runtime::new().unwrap();
    let gw = runtime
        .block_on(orcestra_gateway::spawn_ephemeral(config))
        .unwrap();
    (runtime, gw)
}

#[test]
fn the_blocking_client_plans_from_a_plain_thread_with_the_token() {
    let (runtime, gw) = server(GatewayConfig::default().with_token(Some("s3cret".into())));
    let request = PlanRequest::new(scene(), COMMAND).with_image(jpeg(320, 240), "image/jpeg");

    let client =
        BlockingGatewayClient::new(&format!("{}/v1/plan", gw.url()), Some("s3cret")).unwrap();
    let answer = client.plan(&request).unwrap();
    assert_eq!(answer.response.plan.target_robot, "ur3");
    assert_eq!(answer.command, COMMAND);
    assert!(answer.timings_ms.contains_key("total"));
    // The same client again: one connection pool and one runtime for many requests.
    let health = client.health().unwrap();
    assert_eq!(health.plan_source, "embedded_interpreter");
    let err = client
        .plan(&PlanRequest::new(scene(), "fly away"))
        .unwrap_err();
    assert_eq!(err.code(), Some(ErrorCode::NotUnderstood));

    let without_token = BlockingGatewayClient::new(&gw.url(), None).unwrap();
    let err = without_token.plan(&request).unwrap_err();
    assert!(matches!(err, ClientError::Api { status: 401, .. }), "{err}");
    assert_eq!(err.code(), Some(ErrorCode::Unauthorized));

    // From another plain thread too (the desktop's request thread, the headset's worker).
    let url = gw.url();
    let from_thread = std::thread::spawn(move || {
        let client = BlockingGatewayClient::new(&url, Some("s3cret")).unwrap();
        client.plan(&request).unwrap().response.plan.target_robot
    })
    .join()
    .unwrap();
    assert_eq!(from_thread, "ur3");
    runtime.block_on(gw.shutdown()).unwrap();
}

#[test]
fn the_blocking_client_reports_an_unreachable_gateway_and_a_timeout() {
    let client = BlockingGatewayClient::new(&closed_url(), None).unwrap();
    let err = client
        .plan(&PlanRequest::new(scene(), COMMAND))
        .unwrap_err();
    assert!(matches!(err, ClientError::Unreachable { .. }), "{err}");

    // A listener that accepts and never answers: the client's own timeout ends the wait.
    let silent = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let url = format!("http://{}", silent.local_addr().unwrap());
    let client =
        BlockingGatewayClient::with_timeout(&url, None, Duration::from_millis(300)).unwrap();
    let err = client.health().unwrap_err();
    assert!(
        matches!(
            err,
            ClientError::Timeout {
                timeout_ms: 300,
                ..
            }
        ),
        "{err}"
    );
    drop(silent);
}

#[tokio::test]
async fn the_blocking_client_refuses_to_block_inside_an_async_task() {
    let err = BlockingGatewayClient::new("http://127.0.0.1:1", None).unwrap_err();
    assert!(matches!(err, ClientError::InsideAsyncRuntime(_)), "{err}");
}

#[cfg(not(feature = "tls"))]
#[test]
fn without_tls_an_https_gateway_is_refused_up_front() {
    let err = GatewayClient::new("https://gateway.example:8787", None).unwrap_err();
    assert!(matches!(err, ClientError::TlsNotBuilt(_)), "{err}");
}

#[cfg(feature = "tls")]
#[test]
fn with_tls_an_https_gateway_is_accepted() {
    let client = BlockingGatewayClient::new("https://127.0.0.1:1", None).unwrap();
    let err = client.health().unwrap_err();
    assert!(matches!(err, ClientError::Unreachable { .. }), "{err}");
}

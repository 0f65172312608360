//! `gateway`: load and overhead of the VLM gateway on loopback.
//!
//! A scripted OpenAI-compatible VLM (axum, in this process) answers every chat completion
//! with a good response `R` after reading and JSON-checking the whole request. Two phases
//! per scenario, in the same run and the same process, each with `--clients` concurrent
//! clients sending `--requests` requests **in total** (64 × 2,000 each would be 128,000
//! megabyte uploads, far past a reasonable run on two cores):
//!
//! * **direct**: each request is the chat completion a client would send to the VLM itself:
//!   the view base64-encoded into a `data:` URL, the system prompt, the schema;
//! * **gateway**: each request is `POST /v1/plan` (multipart: view, scene, command) to the
//!   gateway, which parses it, prepares the image (decode, resample to ≤ 1280² with sides
//!   that are multiples of 32, JPEG encode — nothing cached between requests), calls the
//!   same scripted VLM, extracts and range-checks the reply, and answers.
//!
//! Added latency = gateway percentile − direct percentile, under load (`p50_added_ms`,
//! `p99_added_ms`: at 64-way concurrency on two cores this is mostly queueing behind the
//! image work) and unloaded (`unloaded_*`: one client, one request at a time). The image
//! work alone is timed too (`image_prep_alone_*`, sequential, before the load). Scenario `resize`: a ~1 MB JPEG
//! of 1920×1440 (the gateway must resample it). Scenario `passthrough`: a ~1 MB JPEG of
//! 1280×960, already at a size the model keeps (sent byte for byte: the gateway's overhead
//! without image work). `lost` counts requests with no answer, `failed` answers that are not
//! 200; both must be 0.

use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use anyhow::{Context, Result, ensure};
use axum::body::Bytes;
use base64::Engine;
use orcestra_gateway::{GatewayConfig, VlmConfig};
use orcestra_gateway_client::{ClientError, GatewayClient, PlanRequest};
use orcestra_plan::Scene;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;
use serde_json::json;

const COMMAND: &str = "move the gripper to the orange cube, then to the black box";
const SCENE: &str = include_str!("../../../assets/scenes/default.json");

/// Options of the `gateway` benchmark.
#[derive(clap::Args)]
pub struct Args {
    /// Print JSON instead of a summary.
    #[arg(long)]
    pub json: bool,
    /// Requests per phase, in total over all clients.
    #[arg(long, default_value_t = 2000)]
    pub requests: usize,
    /// Concurrent clients.
    #[arg(long, default_value_t = 64)]
    pub clients: usize,
    /// Size of the JPEG view, bytes (approximate, ±5 %).
    #[arg(long, default_value_t = 1_000_000)]
    pub image_bytes: usize,
    /// Only the `resize` scenario (skip `passthrough`).
    #[arg(long)]
    pub resize_only: bool,
}

/// One scenario's numbers.
#[derive(Debug, Serialize)]
struct Scenario {
    name: &'static str,
    image_size: [u32; 2],
    image_bytes: usize,
    requests: usize,
    clients: usize,
    lost: usize,
    failed: usize,
    direct_p50_ms: f64,
    direct_p99_ms: f64,
    gateway_p50_ms: f64,
    gateway_p99_ms: f64,
    p50_added_ms: f64,
    p99_added_ms: f64,
    throughput_rps: f64,
    direct_throughput_rps: f64,
    /// One image preparation alone (decode + resample + encode, or the header read when
    /// the view passes through), sequentially, before the load: the work itself.
    image_prep_alone_p50_ms: f64,
    image_prep_alone_p99_ms: f64,
    /// One client, one request at a time: the gateway's added latency without queueing.
    unloaded_requests: usize,
    unloaded_direct_p50_ms: f64,
    unloaded_gateway_p50_ms: f64,
    unloaded_p50_added_ms: f64,
    unloaded_p99_added_ms: f64,
    /// `timings_ms.image_prep` the gateway reports under load (waiting for a CPU slot
    /// included).
    image_prep_p50_ms: f64,
    image_prep_p99_ms: f64,
    /// `timings_ms.total − timings_ms.vlm`: the gateway's own time per request, queueing
    /// for a CPU slot included.
    gateway_own_p50_ms: f64,
    gateway_own_p99_ms: f64,
}

/// The benchmark's result: the `resize` scenario's fields at top level, `passthrough` nested.
#[derive(Debug, Serialize)]
struct Report {
    #[serde(flatten)]
    resize: Scenario,
    requests_note: String,
    passthrough: Option<Scenario>,
    cores: usize,
    target_lost: usize,
    target_p99_added_ms: f64,
    lost_target_met: bool,
    p99_added_target_met: bool,
    p99_added_target_met_passthrough: Option<bool>,
}

pub fn run(args: &Args) -> Result<()> {
    ensure!(
        args.requests > 0 && args.clients > 0,
        "--requests and --clients must be positive"
    );
    let cores = std::thread::available_parallelism().map_or(2, |n| n.get());
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(cores)
        .enable_all()
        .build()
        .context("tokio runtime")?;
    let report = runtime.block_on(async {
        let vlm = start_scripted_vlm().await?;
        let resize = scenario(args, "resize", (1920, 1440), &vlm).await?;
        let passthrough = if args.resize_only {
            None
        } else {
            Some(scenario(args, "passthrough", (1280, 960), &vlm).await?)
        };
        anyhow::Ok(Report {
            requests_note: format!(
                "{} requests in total per phase, spread over {} concurrent clients (not {} each)",
                args.requests, args.clients, args.requests
            ),
            lost_target_met: resize.lost == 0
                && resize.failed == 0
                && passthrough
                    .as_ref()
                    .is_none_or(|p| p.lost == 0 && p.failed == 0),
            p99_added_target_met: resize.p99_added_ms <= 2.0,
            p99_added_target_met_passthrough: passthrough.as_ref().map(|p| p.p99_added_ms <= 2.0),
            resize,
            passthrough,
            cores,
            target_lost: 0,
            target_p99_added_ms: 2.0,
        })
    })?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        for s in std::iter::once(&report.resize).chain(report.passthrough.as_ref()) {
            println!(
                "{:<12} {}x{} {} B: {} req × {} clients, lost {}, failed {}; direct p50 {:.2} p99 {:.2} ms; gateway p50 {:.2} p99 {:.2} ms; added p50 {:.2} p99 {:.2} ms; {:.0} req/s; image prep p50 {:.2} ms",
                s.name,
                s.image_size[0],
                s.image_size[1],
                s.image_bytes,
                s.requests,
                s.clients,
                s.lost,
                s.failed,
                s.direct_p50_ms,
                s.direct_p99_ms,
                s.gateway_p50_ms,
                s.gateway_p99_ms,
                s.p50_added_ms,
                s.p99_added_ms,
                s.throughput_rps,
                s.image_prep_p50_ms
            );
        }
    }
    Ok(())
}

/// The scripted VLM's address.
struct ScriptedVlm {
    base_url: String,
}

async fn start_scripted_vlm() -> Result<ScriptedVlm> {
    let scene: Scene = orcestra_plan::io::from_json_str(SCENE, "default.json")?;
    let r = orcestra_interpreter::interpret(COMMAND, &scene)
        .map_err(|e| anyhow::anyhow!("the interpreter's reference answer: {e}"))?;
    let reply = json!({
        "id": "chatcmpl-bench", "object": "chat.completion", "created": 1,
        "model": "Qwen/Qwen3-VL-8B-Instruct",
        "choices": [{"index": 0, "finish_reason": "stop",
            "message": {"role": "assistant", "content": serde_json::to_string(&r)?}}],
    });
    let reply = Bytes::from(serde_json::to_vec(&reply)?);
    let app = axum::Router::new()
        .route(
            "/v1/chat/completions",
            axum::routing::post(move |body: Bytes| {
                let reply = reply.clone();
                async move {
                    // Read and check the whole request, as a server would.
                    let ok = serde_json::from_slice::<serde::de::IgnoredAny>(&body).is_ok();
                    let status = if ok { 200 } else { 400 };
                    axum::http::Response::builder()
                        .status(status)
                        .header("content-type", "application/json")
                        .body(axum::body::Body::from(reply))
                        .unwrap_or_default()
                }
            }),
        )
        .layer(axum::extract::DefaultBodyLimit::max(64 * 1024 * 1024));
    let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await?;
    let addr = listener.local_addr()?;
    tokio::spawn(async move {
        let _ = axum::serve(listener, app).await;
    });
    Ok(ScriptedVlm {
        base_url: format!("http://{addr}/v1"),
    })
}

/// A JPEG of `size` whose encoded length is within 5 % of `target` bytes (noise amplitude
/// found by bisection over a smooth gradient).
fn jpeg_of_about(size: (u32, u32), target: usize) -> Result<Vec<u8>> {
    let encode = |amplitude: f64| -> Result<Vec<u8>> {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let img = image::RgbImage::from_fn(size.0, size.1, |x, y| {
            let base = [(x * 255 / size.0) as f64, (y * 255 / size.1) as f64, 128.0];
            image::Rgb(
                base.map(|b| (b + amplitude * rng.random_range(-1.0..1.0)).clamp(0.0, 255.0) as u8),
            )
        });
        let mut out = Vec::new();
        image::codecs::jpeg::JpegEncoder::new_with_quality(&mut out, 90).encode_image(&img)?;
        Ok(out)
    };
    let (mut lo, mut hi) = (0.0_f64, 255.0_f64);
    let mut best = encode(hi)?;
    for _ in 0..14 {
        let mid = 0.5 * (lo + hi);
        let bytes = encode(mid)?;
        let len = bytes.len();
        if (len as f64 - target as f64).abs() < (best.len() as f64 - target as f64).abs() {
            best = bytes;
        }
        if (len as f64 - target as f64).abs() <= 0.05 * target as f64 {
            break;
        }
        if len < target { lo = mid } else { hi = mid }
    }
    Ok(best)
}

/// Percentile (nearest rank) of sorted values.
fn percentile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let rank = ((p / 100.0) * sorted.len() as f64).ceil() as usize;
    sorted[rank.clamp(1, sorted.len()) - 1]
}

/// What one phase measured.
#[derive(Default)]
struct Phase {
    latencies_ms: Vec<f64>,
    image_prep_ms: Vec<f64>,
    own_ms: Vec<f64>,
    lost: usize,
    failed: usize,
    wall_s: f64,
}

/// Runs `requests` calls of `call` over `clients` concurrent tasks.
async fn phase<F, Fut>(requests: usize, clients: usize, call: F) -> Phase
where
    F: Fn() -> Fut + Send + Sync + 'static,
    Fut: std::future::Future<Output = Outcome> + Send,
{
    let call = Arc::new(call);
    let issued = Arc::new(AtomicUsize::new(0));
    let started = Instant::now();
    let mut tasks = Vec::with_capacity(clients);
    for _ in 0..clients {
        let (call, issued) = (call.clone(), issued.clone());
        tasks.push(tokio::spawn(async move {
            let mut local = Phase::default();
            while issued.fetch_add(1, Ordering::Relaxed) < requests {
                let t = Instant::now();
                let outcome = call().await;
                let ms = t.elapsed().as_secs_f64() * 1e3;
                match outcome {
                    Outcome::Ok {
                        image_prep_ms,
                        own_ms,
                    } => {
                        local.latencies_ms.push(ms);
                        local.image_prep_ms.extend(image_prep_ms);
                        local.own_ms.extend(own_ms);
                    }
                    Outcome::Failed => local.failed += 1,
                    Outcome::Lost => local.lost += 1,
                }
            }
            local
        }));
    }
    let mut all = Phase::default();
    for task in tasks {
        match task.await {
            Ok(p) => {
                all.latencies_ms.extend(p.latencies_ms);
                all.image_prep_ms.extend(p.image_prep_ms);
                all.own_ms.extend(p.own_ms);
                all.lost += p.lost;
                all.failed += p.failed;
            }
            Err(_) => all.lost += 1,
        }
    }
    all.wall_s = started.elapsed().as_secs_f64();
    for v in [
        &mut all.latencies_ms,
        &mut all.image_prep_ms,
        &mut all.own_ms,
    ] {
        v.sort_by(f64::total_cmp);
    }
    all
}

enum Outcome {
    Ok {
        image_prep_ms: Option<f64>,
        own_ms: Option<f64>,
    },
    Failed,
    Lost,
}

async fn scenario(
    args: &Args,
    name: &'static str,
    size: (u32, u32),
    vlm: &ScriptedVlm,
) -> Result<Scenario> {
    let image = Bytes::from(jpeg_of_about(size, args.image_bytes)?);
    let scene: Scene = orcestra_plan::io::from_json_str(SCENE, "default.json")?;

    let config = GatewayConfig::default()
        .with_vlm(Some(
            VlmConfig::new(&vlm.base_url).with_read_timeout(Duration::from_secs(120)),
        ))
        .with_max_concurrency(args.clients.max(1))
        .with_request_deadline(Duration::from_secs(300));
    let gateway = orcestra_gateway::spawn_ephemeral(config).await?;

    // Direct: what a client calling the VLM itself sends, built per request.
    let http = reqwest::Client::new();
    let url = format!("{}/chat/completions", vlm.base_url);
    let prompt = orcestra_gateway::prompt::system_prompt(&scene);
    let schema = orcestra_gateway::response_schema();
    let direct = {
        let (http, url, image) = (http.clone(), url.clone(), image.clone());
        let (prompt, schema) = (Arc::new(prompt), Arc::new(schema));
        move || {
            let (http, url, image, prompt, schema) = (
                http.clone(),
                url.clone(),
                image.clone(),
                prompt.clone(),
                schema.clone(),
            );
            async move {
                let mut data_url = String::from("data:image/jpeg;base64,");
                base64::engine::general_purpose::STANDARD.encode_string(&image, &mut data_url);
                let body = json!({
                    "model": "Qwen/Qwen3-VL-8B-Instruct",
                    "messages": [
                        {"role": "system", "content": &*prompt},
                        {"role": "user", "content": [
                            {"type": "image_url", "image_url": {"url": data_url}},
                            {"type": "text", "text": COMMAND},
                        ]},
                    ],
                    "temperature": 0.0,
                    "response_format": {"type": "json_schema", "json_schema": {"name": "orcestra_vlm_response", "schema": &*schema}},
                });
                let Ok(bytes) = serde_json::to_vec(&body) else {
                    return Outcome::Failed;
                };
                match http
                    .post(&url)
                    .header("content-type", "application/json")
                    .body(bytes)
                    .send()
                    .await
                {
                    Ok(r) if r.status().is_success() => match r.bytes().await {
                        Ok(_) => Outcome::Ok {
                            image_prep_ms: None,
                            own_ms: None,
                        },
                        Err(_) => Outcome::Lost,
                    },
                    Ok(_) => Outcome::Failed,
                    Err(_) => Outcome::Lost,
                }
            }
        }
    };
    let client = GatewayClient::with_timeout(&gateway.url(), None, Duration::from_secs(300))?;
    let request =
        Arc::new(PlanRequest::new(scene, COMMAND).with_image(image.clone(), "image/jpeg"));
    let through = move || {
        let (client, request) = (client.clone(), request.clone());
        async move {
            match client.plan(&request).await {
                Ok(answer) => {
                    let t = &answer.timings_ms;
                    let own = match (t.get("total"), t.get("vlm")) {
                        (Some(total), Some(vlm)) => Some(total - vlm),
                        _ => None,
                    };
                    Outcome::Ok {
                        image_prep_ms: t.get("image_prep").copied(),
                        own_ms: own,
                    }
                }
                Err(ClientError::Api { .. }) | Err(ClientError::Decode { .. }) => Outcome::Failed,
                Err(_) => Outcome::Lost,
            }
        }
    };
    let through = Arc::new(through);
    let direct = Arc::new(direct);

    // The image work alone, sequentially.
    let mut alone = Vec::new();
    for _ in 0..20 {
        let t = Instant::now();
        let prepared = orcestra_gateway::image_prep::prepare(
            image.clone(),
            orcestra_gateway::image_prep::ImageFormat::Jpeg,
            orcestra_gateway::config::DEFAULT_MAX_IMAGE_PIXELS,
        )?;
        alone.push(t.elapsed().as_secs_f64() * 1e3);
        std::hint::black_box(prepared);
    }
    alone.sort_by(f64::total_cmp);

    // Warm-up: connections, allocator, caches.
    let warm = (args.clients * 2).min(args.requests);
    let d = direct.clone();
    phase(warm, args.clients, move || d()).await;
    let g = through.clone();
    phase(warm, args.clients, move || g()).await;

    // Unloaded: one client, one request at a time.
    let unloaded = args.requests.min(200);
    let d = direct.clone();
    let direct_one = phase(unloaded, 1, move || d()).await;
    let g = through.clone();
    let gateway_one = phase(unloaded, 1, move || g()).await;

    let d = direct.clone();
    let direct_phase = phase(args.requests, args.clients, move || d()).await;
    let g = through.clone();
    let gateway_phase = phase(args.requests, args.clients, move || g()).await;
    gateway.shutdown().await?;

    let p = |v: &[f64], q: f64| percentile(v, q);
    let (d, g) = (&direct_phase.latencies_ms, &gateway_phase.latencies_ms);
    Ok(Scenario {
        name,
        image_size: [size.0, size.1],
        image_bytes: image.len(),
        requests: args.requests,
        clients: args.clients,
        lost: direct_phase.lost + gateway_phase.lost + direct_one.lost + gateway_one.lost,
        failed: direct_phase.failed + gateway_phase.failed + direct_one.failed + gateway_one.failed,
        direct_p50_ms: p(d, 50.0),
        direct_p99_ms: p(d, 99.0),
        gateway_p50_ms: p(g, 50.0),
        gateway_p99_ms: p(g, 99.0),
        p50_added_ms: p(g, 50.0) - p(d, 50.0),
        p99_added_ms: p(g, 99.0) - p(d, 99.0),
        throughput_rps: g.len() as f64 / gateway_phase.wall_s,
        direct_throughput_rps: d.len() as f64 / direct_phase.wall_s,
        image_prep_alone_p50_ms: p(&alone, 50.0),
        image_prep_alone_p99_ms: p(&alone, 99.0),
        unloaded_requests: unloaded,
        unloaded_direct_p50_ms: p(&direct_one.latencies_ms, 50.0),
        unloaded_gateway_p50_ms: p(&gateway_one.latencies_ms, 50.0),
        unloaded_p50_added_ms: p(&gateway_one.latencies_ms, 50.0)
            - p(&direct_one.latencies_ms, 50.0),
        unloaded_p99_added_ms: p(&gateway_one.latencies_ms, 99.0)
            - p(&direct_one.latencies_ms, 99.0),
        image_prep_p50_ms: p(&gateway_phase.image_prep_ms, 50.0),
        image_prep_p99_ms: p(&gateway_phase.image_prep_ms, 99.0),
        gateway_own_p50_ms: p(&gateway_phase.own_ms, 50.0),
        gateway_own_p99_ms: p(&gateway_phase.own_ms, 99.0),
    })
}

//! `orcestra plan` and `orcestra validate`: the language path from a command (or a saved
//! response) to a validated, previewed plan — executed on the twin only with `--confirm`.

use std::path::PathBuf;

use orcestra_gateway_client::{BlockingGatewayClient, PlanRequest};
use orcestra_pipeline::{
    Execution, ExecutionReport, Pipeline, PipelineOptions, Preview, Validation, WaypointGrounding,
};
use orcestra_plan::{MetricPlan, ValidationReport, VlmResponse};
use serde::Serialize;

use super::print_json;
use super::teach::load_scene;
use crate::{Failure, Outcome, ResultExt, bad_input};

/// Arguments of `orcestra plan`.
#[derive(clap::Args, Debug)]
pub struct PlanArgs {
    /// Scene snapshot (default: assets/scenes/default.json).
    #[arg(long)]
    pub scene: Option<PathBuf>,
    /// The operator's command, e.g. "move the gripper to the orange cube, then to the black box".
    #[arg(long)]
    pub command: String,
    /// The headset/desktop view (JPEG or PNG) for a VLM; the embedded interpreter grounds
    /// from the scene snapshot instead and says so in the diagnostics.
    #[arg(long)]
    pub image: Option<PathBuf>,
    /// Execute the validated plan on the physics twin. Without it nothing moves.
    #[arg(long)]
    pub confirm: bool,
    /// τ: the smallest grounding confidence accepted.
    #[arg(long, default_value_t = 0.5)]
    pub tau: f64,
    /// Ask an orcestra gateway (`orcestra gateway`) for the response R instead of the embedded
    /// interpreter: it sends the image, the scene and the command to its VLM (or its own
    /// interpreter when it has no VLM). Grounding, validation and execution stay here.
    #[arg(long, value_name = "URL")]
    pub gateway: Option<String>,
    /// Bearer token for the gateway.
    #[arg(long, requires = "gateway")]
    pub token: Option<String>,
    /// Print everything as JSON.
    #[arg(long)]
    pub json: bool,
}

/// Asks the gateway for `R` (a bad URL or image file is unusable input, a refusal or an
/// unreachable gateway a failed task).
fn response_from_gateway(
    args: &PlanArgs,
    url: &str,
    scene: &orcestra_plan::Scene,
) -> Result<VlmResponse, Failure> {
    let mut request = PlanRequest::new(scene.clone(), args.command.clone());
    if let Some(image) = &args.image {
        request = request.with_image_file(image).input()?;
    }
    let client = BlockingGatewayClient::new(url, args.token.as_deref()).input()?;
    Ok(client.plan(&request).task()?.response)
}

/// Arguments of `orcestra validate`.
#[derive(clap::Args, Debug)]
pub struct ValidateArgs {
    /// Scene snapshot.
    #[arg(long)]
    pub scene: PathBuf,
    /// A VLM response R (JSON, the vlm_response schema).
    #[arg(long)]
    pub response: PathBuf,
    /// τ: the smallest grounding confidence accepted.
    #[arg(long, default_value_t = 0.5)]
    pub tau: f64,
    /// Print the report as JSON.
    #[arg(long)]
    pub json: bool,
}

/// What `plan --json` prints.
#[derive(Serialize)]
struct PlanOutput<'a> {
    command: &'a str,
    response: &'a VlmResponse,
    plan: &'a MetricPlan,
    grounding: &'a [WaypointGrounding],
    report: &'a ValidationReport,
    preview: Option<&'a Preview>,
    executed: bool,
    execution: Option<&'a ExecutionReport>,
    /// Every object the execution moved, with where the preview planned it to rest.
    objects_moved: Vec<orcestra_pipeline::MovedObject>,
}

fn pipeline_for(scene: orcestra_plan::Scene, tau: f64) -> Result<Pipeline, Failure> {
    Pipeline::new(
        scene,
        PipelineOptions {
            tau,
            ..PipelineOptions::default()
        },
    )
    .input()
}

/// Runs `orcestra plan`.
pub fn run_plan(args: &PlanArgs) -> Result<Outcome, Failure> {
    let scene = load_scene(args.scene.as_ref())?;
    if let Some(image) = &args.image {
        std::fs::metadata(image)
            .map_err(|e| bad_input(format!("--image {}: {e}", image.display())))?;
    }
    let gateway_response = match &args.gateway {
        Some(url) => Some(response_from_gateway(args, url, &scene)?),
        None => None,
    };
    let mut pipeline = pipeline_for(scene, args.tau)?;
    let proposed = match gateway_response {
        Some(response) => {
            let proposal = pipeline.propose_response(&args.command, &response);
            Ok((response, proposal))
        }
        None => pipeline.propose_command(&args.command),
    };
    let (mut response, proposal) = match proposed {
        Ok(r) => r,
        Err(e) => {
            if args.json {
                print_json(
                    &serde_json::json!({ "command": args.command, "understood": false, "diagnostic": e.to_string(), "executed": false }),
                );
            }
            return Err(Failure {
                code: 1,
                error: e.into(),
            });
        }
    };
    if args.image.is_some() && args.gateway.is_none() {
        response.diagnostics.text.push_str(
            " (the embedded interpreter grounds from the scene snapshot; the image is used by a VLM through the gateway)",
        );
    }
    let grounding = proposal
        .language()
        .map(|l| l.waypoint_grounding.clone())
        .unwrap_or_default();
    let plan = proposal.plan().clone();
    let validation = pipeline.validate(proposal);
    let report = validation.report().clone();
    let (preview, execution) = match validation {
        Validation::Valid(validated) => {
            let preview = validated.preview().clone();
            if args.confirm {
                let mut twin = pipeline.build_twin().task()?;
                let confirmed = pipeline.confirm(validated);
                let execution = pipeline.execute(confirmed, &mut twin).task()?;
                (Some(preview), Some(execution))
            } else {
                pipeline.cancel(validated);
                (Some(preview), None)
            }
        }
        Validation::Invalid(rejected) => {
            pipeline.cancel(rejected);
            (None, None)
        }
    };
    let completed = execution
        .as_ref()
        .is_none_or(|e| matches!(e, Execution::Done(_)));
    let objects_moved = match (&preview, &execution) {
        (Some(p), Some(e)) => p.moved_objects(e.report()),
        _ => Vec::new(),
    };
    if args.json {
        print_json(&PlanOutput {
            command: &args.command,
            response: &response,
            plan: &plan,
            grounding: &grounding,
            report: &report,
            preview: preview.as_ref(),
            executed: execution.is_some(),
            execution: execution.as_ref().map(|e| e.report()),
            objects_moved,
        });
    } else {
        println!("command   {}", args.command);
        println!(
            "intent    {:?}: {}",
            response.intent.action, response.intent.summary
        );
        for g in &response.groundings {
            println!("grounding {} `{}` κ={:.2}", g.id, g.label, g.confidence);
        }
        for w in &grounding {
            match (w.world_point, &w.problem) {
                (Some(p), _) => println!(
                    "waypoint  {} → [{:.3}, {:.3}, {:.3}] ({})",
                    w.index, p[0], p[1], p[2], w.hit
                ),
                (None, Some(problem)) => {
                    println!("waypoint  {} not grounded: {problem:?}", w.index)
                }
                (None, None) => println!("waypoint  {} not grounded", w.index),
            }
        }
        print_report(&report);
        if let Some(p) = &preview {
            println!("preview   {} for {:.2} s", kind_of(p), p.duration_s());
        }
        if let Some(Preview::Arm { grasps, .. }) = &preview {
            for g in grasps {
                println!(
                    "grasp     {} ({}, {:.0} mm) → {}",
                    g.object,
                    g.style,
                    g.object_width_m * 1000.0,
                    g.support.as_deref().unwrap_or("held")
                );
            }
        }
        for m in &objects_moved {
            let p = m.final_position;
            print!(
                "moved     {} to [{:.3}, {:.3}, {:.3}]",
                m.label, p[0], p[1], p[2]
            );
            match m.planned_position {
                Some(q) => println!(
                    " ({:.1} mm from the planned [{:.3}, {:.3}, {:.3}])",
                    1000.0
                        * ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2))
                            .sqrt(),
                    q[0],
                    q[1],
                    q[2]
                ),
                None => println!(" (not planned)"),
            }
        }
        match &execution {
            Some(e) => println!("executed  {:?}", e.report().outcome),
            None if report.valid => println!("executed  no (pass --confirm to run it on the twin)"),
            None => println!("executed  no (rejected)"),
        }
    }
    Ok(if report.valid && completed {
        Outcome::Ok
    } else {
        Outcome::Rejected
    })
}

fn kind_of(preview: &Preview) -> &'static str {
    match preview {
        Preview::Arm { .. } => "arm joint trajectory",
        Preview::Base { .. } => "base route",
        Preview::Humanoid { .. } => "humanoid reach",
    }
}

/// Prints a validation report condition by condition.
pub fn print_report(report: &ValidationReport) {
    println!("valid     {}", if report.valid { "yes" } else { "NO" });
    for c in &report.conditions {
        let mark = if c.passed { "ok " } else { "FAIL" };
        println!("  {mark} {:?}", c.condition);
        for r in &c.reasons {
            println!("        {r}");
        }
    }
}

/// Runs `orcestra validate`.
pub fn run_validate(args: &ValidateArgs) -> Result<Outcome, Failure> {
    let scene = orcestra_plan::io::load_scene(&args.scene).input()?;
    let response: VlmResponse = orcestra_plan::io::load(&args.response).input()?;
    let mut pipeline = pipeline_for(scene, args.tau)?;
    let proposal = pipeline.propose_response(&response.intent.summary, &response);
    let validation = pipeline.validate(proposal);
    let report = validation.report().clone();
    if args.json {
        print_json(&report);
    } else {
        print_report(&report);
    }
    Ok(if report.valid {
        Outcome::Ok
    } else {
        Outcome::Rejected
    })
}

//! `export`: the controller exports of the example episodes: per episode and fitting format,
//! the median wall time of the validate-and-confirm step (`confirm_episode`, shared by every
//! format) and of each format's export (text and bags built, limits checked, nothing
//! written), the size of what would be written and the motion lines or messages.
//!
//! `--json` prints one object (see [`Report`]); without it, a readable table.

use std::time::Instant;

use anyhow::{Context, Result};
use orcestra_export::{ExportFile, ExportOptions, confirm_episode, export, formats_for};
use orcestra_plan::Episode;
use serde::Serialize;

/// Options of the `export` benchmark.
#[derive(clap::Args)]
pub struct Args {
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Timed repetitions of each step.
    #[arg(long, default_value_t = 9)]
    pub repetitions: usize,
}

/// One episode in one format.
#[derive(Debug, Serialize)]
struct Row {
    episode: String,
    format: &'static str,
    export_median_ms: f64,
    bytes: usize,
    points: usize,
    files: Vec<String>,
}

/// The benchmark's result.
#[derive(Debug, Serialize)]
struct Report {
    repetitions: usize,
    /// Median wall time of validating and confirming each episode's replay, ms.
    confirm_median_ms: Vec<(String, f64)>,
    exports: Vec<Row>,
}

const EPISODES: [&str; 3] = [
    "ur3_pick_and_place",
    "kr600_crate_inspection",
    "scout_patrol",
];

fn median_ms(repetitions: usize, mut f: impl FnMut() -> Result<()>) -> Result<f64> {
    let mut times = Vec::with_capacity(repetitions);
    for _ in 0..repetitions.max(1) {
        let t = Instant::now();
        f()?;
        times.push(t.elapsed().as_secs_f64() * 1e3);
    }
    times.sort_by(f64::total_cmp);
    Ok(times[times.len() / 2])
}

/// Runs `orcestra-bench export`.
pub fn run(args: &Args) -> Result<()> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../episodes");
    let mut report = Report {
        repetitions: args.repetitions,
        confirm_median_ms: Vec::new(),
        exports: Vec::new(),
    };
    for name in EPISODES {
        let path = dir.join(format!("{name}.json"));
        let bytes = std::fs::read(&path).with_context(|| path.display().to_string())?;
        let episode: Episode =
            orcestra_plan::io::from_json_str(std::str::from_utf8(&bytes).context("UTF-8")?, name)?;
        let confirm = || {
            confirm_episode(orcestra_plan::default_scene(), &episode, &bytes, None)?.map_err(|r| {
                anyhow::anyhow!("{name} rejected: {:?}", r.reasons().collect::<Vec<_>>())
            })
        };
        let job = confirm()?;
        let ms = median_ms(args.repetitions, || confirm().map(drop))?;
        report.confirm_median_ms.push((name.to_owned(), ms));
        for format in formats_for(&job.program) {
            let options = ExportOptions::new(format);
            let out = export(&job, &options, name)?;
            let export_median_ms = median_ms(args.repetitions, || {
                export(&job, &options, name).map(drop).map_err(Into::into)
            })?;
            let bytes = out
                .files
                .iter()
                .map(|f| match f {
                    ExportFile::Text { text, .. } => text.len(),
                    ExportFile::Bag { messages, .. } => messages.iter().map(|(_, m)| m.len()).sum(),
                })
                .sum();
            report.exports.push(Row {
                episode: name.to_owned(),
                format: format.name(),
                export_median_ms,
                bytes,
                points: out.summary.points,
                files: out.summary.files,
            });
        }
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        for (name, ms) in &report.confirm_median_ms {
            println!("{name:<24} validate + confirm {ms:8.2} ms");
        }
        for r in &report.exports {
            println!(
                "{:<24} {:<8} {:8.2} ms  {:>8} B  {:>5} points  {}",
                r.episode,
                r.format,
                r.export_median_ms,
                r.bytes,
                r.points,
                r.files.join(" + ")
            );
        }
    }
    Ok(())
}

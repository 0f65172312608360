//! `orcestra schema`: the JSON Schemas of the file formats.

use orcestra_plan::schema::{all_schemas, schema_named};

use super::print_json;
use crate::{Failure, Outcome, bad_input};

/// Arguments of `orcestra schema`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Schema name (scene, episode, vlm_response, metric_plan, validation_report); all of them,
    /// keyed by name, when omitted.
    pub name: Option<String>,
}

/// Runs `orcestra schema`.
pub fn run(args: &Args) -> Result<Outcome, Failure> {
    match &args.name {
        Some(name) => {
            let schema = schema_named(name).ok_or_else(|| {
                let names: Vec<_> = all_schemas().into_iter().map(|(n, _)| n).collect();
                bad_input(format!(
                    "unknown schema `{name}`; known: {}",
                    names.join(", ")
                ))
            })?;
            print_json(&schema);
        }
        None => {
            let map: serde_json::Map<String, serde_json::Value> = all_schemas()
                .into_iter()
                .map(|(n, s)| (n.to_owned(), s))
                .collect();
            print_json(&map);
        }
    }
    Ok(Outcome::Ok)
}

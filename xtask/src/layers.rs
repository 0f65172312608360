//! The layering check: every dependency edge between workspace crates (normal and build
//! dependencies, from `cargo metadata`) must be one that ARCHITECTURE.md allows, and the
//! crates that go into the APK must not depend on desktop- or server-only crates.
//!
//! ARCHITECTURE.md lists the allowed edges between the markers `<!-- layers:begin -->` and
//! `<!-- layers:end -->`, one crate per line: `crate: dep, dep, ...` (an empty list: no
//! workspace dependency). A workspace crate missing from the list is an error too, so a new
//! crate cannot slip in without its line.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;
use std::process::Command;

use anyhow::{Context, Result, bail};

/// External crates no APK crate may depend on directly: windowing, CLI parsing, HTTP
/// servers, and `anyhow` (libraries use typed `thiserror` errors).
const NOT_IN_THE_APK: &[&str] = &[
    "winit",
    "egui-winit",
    "clap",
    "axum",
    "tower-http",
    "hyper-util",
    "anyhow",
    "tracing-subscriber",
];

/// The allowed edges from ARCHITECTURE.md.
pub fn allowed_edges(architecture: &str) -> Result<BTreeMap<String, BTreeSet<String>>> {
    let begin = architecture
        .find("<!-- layers:begin -->")
        .context("ARCHITECTURE.md has no `<!-- layers:begin -->` marker")?;
    let end = architecture
        .find("<!-- layers:end -->")
        .context("ARCHITECTURE.md has no `<!-- layers:end -->` marker")?;
    if end < begin {
        bail!("ARCHITECTURE.md: `layers:end` comes before `layers:begin`");
    }
    let mut edges = BTreeMap::new();
    for (n, line) in architecture[begin..end].lines().enumerate().skip(1) {
        let line = line.trim();
        if line.is_empty() || line.starts_with("```") {
            continue;
        }
        let (krate, deps) = line.split_once(':').with_context(|| {
            format!("ARCHITECTURE.md layers line {n}: `{line}` needs `crate: deps`")
        })?;
        let deps: BTreeSet<String> = deps
            .split(',')
            .map(str::trim)
            .filter(|d| !d.is_empty())
            .map(str::to_owned)
            .collect();
        if edges.insert(krate.trim().to_owned(), deps).is_some() {
            bail!("ARCHITECTURE.md layers: `{}` is listed twice", krate.trim());
        }
    }
    Ok(edges)
}

/// A workspace crate and its normal/build dependencies (all, and the workspace ones).
struct Package {
    name: String,
    deps: BTreeSet<String>,
}

fn workspace_packages(root: &Path) -> Result<Vec<Package>> {
    let output = Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()))
        .current_dir(root)
        .args([
            "metadata",
            "--format-version",
            "1",
            "--no-deps",
            "--offline",
        ])
        .output()
        .context("running cargo metadata")?;
    if !output.status.success() {
        bail!(
            "cargo metadata failed: {}",
            String::from_utf8_lossy(&output.stderr)
        );
    }
    let metadata: serde_json::Value =
        serde_json::from_slice(&output.stdout).context("reading cargo metadata")?;
    let packages = metadata["packages"]
        .as_array()
        .context("cargo metadata has no packages")?;
    Ok(packages
        .iter()
        .map(|p| Package {
            name: p["name"].as_str().unwrap_or_default().to_owned(),
            deps: p["dependencies"]
                .as_array()
                .into_iter()
                .flatten()
                // `kind` is null for normal dependencies, "build" or "dev" otherwise.
                .filter(|d| d["kind"].as_str() != Some("dev"))
                .filter_map(|d| d["name"].as_str().map(str::to_owned))
                .collect(),
        })
        .collect())
}

/// Checks the workspace's dependency edges against ARCHITECTURE.md; `apk_crates` must also
/// stay clear of [`NOT_IN_THE_APK`]. Returns the number of edges checked.
pub fn check(root: &Path, apk_crates: &[&str]) -> Result<usize> {
    let architecture =
        std::fs::read_to_string(root.join("ARCHITECTURE.md")).context("reading ARCHITECTURE.md")?;
    let allowed = allowed_edges(&architecture)?;
    let packages = workspace_packages(root)?;
    let ours: BTreeSet<&str> = packages.iter().map(|p| p.name.as_str()).collect();
    let mut problems = Vec::new();
    let mut edges = 0;
    for package in &packages {
        let Some(allowed_deps) = allowed.get(&package.name) else {
            problems.push(format!(
                "`{}` has no line in ARCHITECTURE.md's layers list",
                package.name
            ));
            continue;
        };
        for dep in package.deps.iter().filter(|d| ours.contains(d.as_str())) {
            edges += 1;
            if !allowed_deps.contains(dep) {
                problems.push(format!(
                    "`{}` depends on `{dep}`, which ARCHITECTURE.md does not allow",
                    package.name
                ));
            }
        }
        if apk_crates.contains(&package.name.as_str()) {
            for dep in package
                .deps
                .iter()
                .filter(|d| NOT_IN_THE_APK.contains(&d.as_str()))
            {
                problems.push(format!(
                    "`{}` goes into the APK but depends on `{dep}`",
                    package.name
                ));
            }
        }
    }
    for krate in allowed.keys() {
        if !ours.contains(krate.as_str()) {
            problems.push(format!(
                "ARCHITECTURE.md's layers list names `{krate}`, which is not in the workspace"
            ));
        }
    }
    if !problems.is_empty() {
        bail!("layering check failed:\n  {}", problems.join("\n  "));
    }
    Ok(edges)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_list_is_read_between_the_markers() {
        let doc =
            "intro\n<!-- layers:begin -->\n```text\na:\nb: a\nc: a, b\n```\n<!-- layers:end -->\n";
        let edges = allowed_edges(doc).unwrap();
        assert_eq!(edges.len(), 3);
        assert!(edges["a"].is_empty());
        assert_eq!(edges["c"].len(), 2);
        assert!(allowed_edges("no markers").is_err());
        assert!(allowed_edges("<!-- layers:begin -->\nnonsense\n<!-- layers:end -->").is_err());
        assert!(
            allowed_edges("<!-- layers:begin -->\na:\na: b\n<!-- layers:end -->").is_err(),
            "a crate listed twice"
        );
    }
}

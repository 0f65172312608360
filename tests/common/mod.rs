//! Helpers shared by the root test binaries: running the `orcestra` binary, temporary
//! folders, and colour matching on rendered pictures.

#![allow(dead_code, unused_imports)]

pub use orcestra_test_support::{looks_like, temp_dir};
use std::path::PathBuf;
use std::process::{Command, Output};

/// Runs `orcestra ARGS` in the workspace root.
pub fn orcestra(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_orcestra"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("run orcestra")
}

/// Stdout parsed as JSON (panics with both streams when it is not).
pub fn stdout_json(out: &Output) -> serde_json::Value {
    serde_json::from_slice(&out.stdout).unwrap_or_else(|e| {
        panic!(
            "stdout is not JSON ({e}): {}\nstderr: {}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        )
    })
}

/// Stdout and stderr together, for failure messages.
pub fn log(out: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    )
}

/// The exit code.
pub fn code(out: &Output) -> i32 {
    out.status.code().expect("exit code")
}

/// Distance between two JSON `[x, y, z]` points.
pub fn distance(a: &serde_json::Value, b: &serde_json::Value) -> f64 {
    (0..3)
        .map(|i| (a[i].as_f64().unwrap() - b[i].as_f64().unwrap()).powi(2))
        .sum::<f64>()
        .sqrt()
}

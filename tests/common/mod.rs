//! Helpers shared by the root test binaries: running the `orcestra` binary, temporary
//! folders, and colour matching on rendered pictures.

#![allow(dead_code)]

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

/// A fresh folder for one test, unique per process.
pub fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("orcestra-cli-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Whether a pixel has the hue of `c` (sRGB 0..1) at any shade between 45 % and 125 %
/// (lighting scales it), each channel within `tol`.
pub fn looks_like(p: [u8; 4], c: [f32; 3], tol: f32) -> bool {
    let v = [p[0], p[1], p[2]].map(|x| f32::from(x) / 255.0);
    let dot: f32 = v.iter().zip(&c).map(|(a, b)| a * b).sum();
    let norm: f32 = c.iter().map(|x| x * x).sum();
    let k = (dot / norm.max(1e-6)).clamp(0.45, 1.25);
    v.iter().zip(&c).all(|(a, b)| (a - k * b).abs() <= tol)
}

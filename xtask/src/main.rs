//! Project tasks (the cargo-xtask pattern; `cargo xtask ...` is an alias in
//! `.cargo/config.toml`).
//!
//! - `cargo xtask test`: the whole test suite, exactly what `.ci/run` runs. First the
//!   conventions ([`lint`]: `cargo fmt --check`, the layering check against ARCHITECTURE.md,
//!   `cargo clippy --workspace --all-targets -- -D warnings`, `cargo doc --no-deps` with
//!   warnings denied, and `check-android`), then the manifest check, then installs missing Debian packages when run
//!   as root (Mesa's software Vulkan, Xvfb, X client libraries), points the tests at the
//!   vendor robot descriptions in `../shared/robots`, makes the export-check venv
//!   ([`pyenv`], its Python passed as `ORCESTRA_EXPORT_PYTHON`), and runs
//!   `cargo test --workspace --release` once. `cargo xtask test --no-lint [cargo test
//!   args..]` runs the tests alone (for iterating).
//! - `cargo xtask lint`: the conventions alone; `cargo xtask layers`: the layering check.
//! - `cargo xtask export-venv`: makes (or reuses) the export-check venv `target/export-venv`
//!   alone and prints its Python.
//! - `cargo xtask schemas`: regenerates `assets/schemas/*.schema.json` from the plan types.
//! - `cargo xtask check-android`: type-checks the crates that go into the Quest APK for
//!   `aarch64-linux-android` (adds the target with rustup when missing), so a desktop-only
//!   dependency below the front ends is caught before anyone packages an APK.
//! - `cargo xtask manifest-check`: compiles `assets/android/AndroidManifest.xml` with aapt2
//!   and checks what aapt reads from it (part of `cargo xtask test`, after `check-android`).
//! - `cargo xtask apk [--release] [--keystore FILE] [--features LIST]`: the Quest APK,
//!   `target/apk/orcestra.apk` (see [`apk`]). Exit code 2 names a missing piece (NDK or
//!   kit, packaging tool, OpenXR loader, keystore) in one sentence.

use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};

use anyhow::{Context, Result, bail};

mod apk;
mod layers;
mod pyenv;

/// Debian packages the test suite needs, with the command that proves each is present:
/// Mesa's software Vulkan driver (lavapipe) and the Vulkan loader for the offscreen render
/// tests, Xvfb and the X client libraries winit loads for the desktop window test.
const DEBIAN_PACKAGES: &[(&str, &str)] = &[
    (
        "mesa-vulkan-drivers",
        "dpkg -s mesa-vulkan-drivers >/dev/null 2>&1",
    ),
    ("libvulkan1", "dpkg -s libvulkan1 >/dev/null 2>&1"),
    ("xvfb", "command -v Xvfb >/dev/null 2>&1"),
    ("libx11-xcb1", "dpkg -s libx11-xcb1 >/dev/null 2>&1"),
    ("libxcursor1", "dpkg -s libxcursor1 >/dev/null 2>&1"),
    ("libxrandr2", "dpkg -s libxrandr2 >/dev/null 2>&1"),
    ("libxi6", "dpkg -s libxi6 >/dev/null 2>&1"),
    (
        "libxkbcommon-x11-0",
        "dpkg -s libxkbcommon-x11-0 >/dev/null 2>&1",
    ),
    // The OpenXR loader the headset front end opens, and the Khronos API validation layer
    // one XR test runs under.
    (
        "libopenxr-loader1",
        "dpkg -s libopenxr-loader1 >/dev/null 2>&1",
    ),
    (
        "openxr-layer-corevalidation",
        "dpkg -s openxr-layer-corevalidation >/dev/null 2>&1",
    ),
];

/// Exit codes: 0 done, 2 a missing piece ([`apk::Missing`], one sentence) or bad usage,
/// 1 any other failure.
fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let result = match args.first().map(String::as_str) {
        Some("test") => match args.get(1).map(String::as_str) {
            Some("--no-lint") => test(&args[2..]),
            _ => lint()
                .and_then(|()| apk::manifest_check())
                .and_then(|()| test(&args[1..])),
        },
        Some("lint") => lint(),
        Some("layers") => check_layers(),
        Some("schemas") => schemas(),
        Some("export-venv") => export_venv(),
        Some("check-android") => check_android(),
        Some("manifest-check") => apk::manifest_check(),
        Some("apk") => apk::apk(&args[1..]),
        _ => {
            eprintln!(
                "usage: cargo xtask <test [--no-lint] [cargo test args..] | lint | layers | \
                 schemas | export-venv | check-android | manifest-check | \
                 apk [--release] [--keystore FILE] [--features LIST]>"
            );
            return ExitCode::from(2);
        }
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => match e.downcast_ref::<apk::Missing>() {
            Some(missing) => {
                eprintln!("xtask: {missing}");
                ExitCode::from(2)
            }
            None => {
                eprintln!("xtask: error: {e:#}");
                ExitCode::FAILURE
            }
        },
    }
}

fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("xtask lives in the workspace root")
        .to_path_buf()
}

fn cargo(root: &Path) -> Command {
    let mut cmd = Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()));
    cmd.current_dir(root);
    cmd
}

fn run(what: &str, mut cmd: Command) -> Result<()> {
    eprintln!("xtask: {what}");
    let status = cmd.status().with_context(|| format!("running {what}"))?;
    if !status.success() {
        bail!("{what} failed ({status})");
    }
    Ok(())
}

/// The conventions CI enforces: formatting, the layering of ARCHITECTURE.md, clippy and
/// rustdoc without warnings, and the APK crates building for Android.
fn lint() -> Result<()> {
    let root = workspace_root();
    let mut fmt = cargo(&root);
    fmt.args(["fmt", "--all", "--check"]);
    run("cargo fmt --all --check", fmt)?;
    check_layers()?;
    let mut clippy = cargo(&root);
    clippy.args([
        "clippy",
        "--workspace",
        "--all-targets",
        "--",
        "-D",
        "warnings",
    ]);
    run(
        "cargo clippy --workspace --all-targets -- -D warnings",
        clippy,
    )?;
    let mut doc = cargo(&root);
    doc.args(["doc", "--workspace", "--no-deps"])
        .env("RUSTDOCFLAGS", "-D warnings");
    run(
        "cargo doc --workspace --no-deps (RUSTDOCFLAGS=-D warnings)",
        doc,
    )?;
    check_android()
}

fn check_layers() -> Result<()> {
    let edges = layers::check(&workspace_root(), APK_CRATES)?;
    eprintln!("xtask: layering check: {edges} workspace dependency edges, all allowed");
    Ok(())
}

fn test(extra: &[String]) -> Result<()> {
    let root = workspace_root();
    install_debian_packages()?;
    let mut cmd = Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()));
    cmd.current_dir(&root)
        .args(["test", "--workspace", "--release"])
        .args(extra);
    if std::env::var_os("ORCESTRA_VENDOR_ROBOTS").is_none() {
        let vendor = root.join("../shared/robots");
        if vendor.is_dir() {
            let vendor = vendor.canonicalize()?;
            eprintln!("xtask: ORCESTRA_VENDOR_ROBOTS={}", vendor.display());
            cmd.env("ORCESTRA_VENDOR_ROBOTS", vendor);
        } else {
            eprintln!(
                "xtask: warning: no vendor robot descriptions at {} — tests that compare \
                 against them fail under CI",
                vendor.display()
            );
        }
    }
    if std::env::var_os("XDG_RUNTIME_DIR").is_none() {
        // Mesa and winit look for a runtime folder; without one they print warnings.
        let xdg = root.join("target/xdg-runtime");
        std::fs::create_dir_all(&xdg)?;
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            std::fs::set_permissions(&xdg, std::fs::Permissions::from_mode(0o700))?;
        }
        cmd.env("XDG_RUNTIME_DIR", xdg);
    }
    if let Some(python) = pyenv::export_python(&root)? {
        eprintln!("xtask: {}={}", pyenv::PYTHON_ENV, python.display());
        cmd.env(pyenv::PYTHON_ENV, python);
    }
    build_xr_runtime(&root)?;
    let status = cmd.status().context("running cargo test")?;
    if !status.success() {
        bail!("cargo test failed ({status})");
    }
    Ok(())
}

/// `cargo xtask export-venv`: the export-check venv alone; prints its Python on stdout.
fn export_venv() -> Result<()> {
    let python = pyenv::ensure_export_venv(&workspace_root())?;
    println!("{}", python.display());
    Ok(())
}

/// Builds the OpenXR runtime the XR tests run against (Monado, `../shared/xr/runtime`,
/// cached outside the repository) once, before the tests, so no test pays for it. Missing
/// `../shared` is said loudly; under CI it is an error (the XR tests must run there).
fn build_xr_runtime(root: &Path) -> Result<()> {
    let script = root.join("../shared/xr/runtime/build.sh");
    if !script.exists() {
        if std::env::var_os("CI").is_some() {
            bail!("no OpenXR runtime source at {} under CI", script.display());
        }
        eprintln!(
            "xtask: warning: no OpenXR runtime source at {}: the XR tests will say they are skipped",
            script.display()
        );
        return Ok(());
    }
    let status = Command::new("sh")
        .arg(&script)
        .status()
        .context("running the OpenXR runtime's build.sh")?;
    if !status.success() {
        bail!("building the OpenXR runtime failed ({status})");
    }
    Ok(())
}

/// Installs the Debian packages the tests need when some are missing and we are root.
fn install_debian_packages() -> Result<()> {
    let missing = install_missing(DEBIAN_PACKAGES)?;
    if !missing.is_empty() {
        eprintln!(
            "xtask: missing Debian packages {missing:?} (not root, so not installed; tests \
             that need them will fail)"
        );
    }
    Ok(())
}

/// The packages of `packages` (name, shell probe) whose probe fails.
fn missing_packages(packages: &[(&'static str, &str)]) -> Vec<&'static str> {
    let mut missing: Vec<&'static str> = packages
        .iter()
        .filter(|(_, probe)| {
            !Command::new("sh")
                .args(["-c", probe])
                .status()
                .is_ok_and(|s| s.success())
        })
        .map(|(package, _)| *package)
        .collect();
    missing.dedup();
    missing
}

/// Installs the missing packages of `packages` with apt-get when we are root; returns
/// those still missing (all of them when not root).
fn install_missing(packages: &[(&'static str, &str)]) -> Result<Vec<&'static str>> {
    let missing = missing_packages(packages);
    if missing.is_empty() {
        return Ok(missing);
    }
    let is_root = Command::new("id")
        .arg("-u")
        .output()
        .is_ok_and(|o| String::from_utf8_lossy(&o.stdout).trim() == "0");
    if !is_root {
        return Ok(missing);
    }
    eprintln!("xtask: installing {missing:?}");
    let apt = |args: &[&str]| -> Result<()> {
        let status = Command::new("apt-get")
            .args(args)
            .env("DEBIAN_FRONTEND", "noninteractive")
            .status()
            .context("running apt-get")?;
        if !status.success() {
            bail!("apt-get {args:?} failed ({status})");
        }
        Ok(())
    };
    apt(&["update", "-q"])?;
    let mut install = vec!["install", "-y", "-q"];
    install.extend(&missing);
    apt(&install)?;
    Ok(missing_packages(packages))
}

/// The library crates that end up in the Quest APK (everything but the gateway, the bench,
/// xtask and the desktop front ends).
const APK_CRATES: &[&str] = &[
    "orcestra-plan",
    "orcestra-robot-model",
    "orcestra-kinematics",
    "orcestra-physics",
    "orcestra-grounding",
    "orcestra-grasp",
    "orcestra-interpreter",
    "orcestra-pipeline",
    "orcestra-render",
    "orcestra-operator",
    "orcestra-gateway-api",
    "orcestra-gateway-client",
    "orcestra-panels",
    "orcestra-xr",
    "orcestra-export",
    "orcestra-plot",
];

const ANDROID_TARGET: &str = "aarch64-linux-android";

fn check_android() -> Result<()> {
    let root = workspace_root();
    ensure_android_target(&root)?;
    let mut cmd = Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()));
    cmd.current_dir(&root)
        .args(["check", "--target", ANDROID_TARGET]);
    for krate in APK_CRATES {
        cmd.args(["-p", krate]);
    }
    let status = cmd.status().context("running cargo check")?;
    if !status.success() {
        bail!("the APK crates do not build for {ANDROID_TARGET} ({status})");
    }
    eprintln!(
        "xtask: {} crates check for {ANDROID_TARGET}",
        APK_CRATES.len()
    );
    Ok(())
}

/// Adds the Android target's std with rustup (for the toolchain `root` pins) when missing.
fn ensure_android_target(root: &Path) -> Result<()> {
    let installed = Command::new("rustup")
        .args(["target", "list", "--installed"])
        .current_dir(root)
        .output()
        .context("running rustup")?;
    if !String::from_utf8_lossy(&installed.stdout)
        .lines()
        .any(|l| l.trim() == ANDROID_TARGET)
    {
        let status = Command::new("rustup")
            .args(["target", "add", ANDROID_TARGET])
            .current_dir(root)
            .status()
            .context("running rustup target add")?;
        if !status.success() {
            bail!("rustup target add {ANDROID_TARGET} failed ({status})");
        }
    }
    Ok(())
}

fn schemas() -> Result<()> {
    let dir = workspace_root().join("assets/schemas");
    std::fs::create_dir_all(&dir)?;
    for (name, schema) in orcestra_plan::schema::all_schemas() {
        let path = dir.join(format!("{name}.schema.json"));
        std::fs::write(&path, orcestra_plan::schema::schema_text(&schema))
            .with_context(|| format!("writing {}", path.display()))?;
        println!("wrote {}", path.display());
    }
    Ok(())
}

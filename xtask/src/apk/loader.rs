//! The OpenXR loader the APK carries: a file from `ORCESTRA_OPENXR_LOADER`, or openxr's
//! loader linked into the library.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};

use super::*;

/// `Some(loader)` to ship, or `None` when openxr's loader is linked into the library.
pub(super) fn openxr_loader(root: &Path, features: Option<&str>) -> Result<Option<PathBuf>> {
    if let Some(path) = std::env::var_os("ORCESTRA_OPENXR_LOADER") {
        let path = PathBuf::from(path);
        if !path.is_file() {
            return missing(format!(
                "ORCESTRA_OPENXR_LOADER={} is not a file",
                path.display()
            ));
        }
        if !is_aarch64_elf(&path) {
            bail!(
                "ORCESTRA_OPENXR_LOADER={} is not an AArch64 ELF library",
                path.display()
            );
        }
        eprintln!(
            "xtask: shipping {} as lib/arm64-v8a/libopenxr_loader.so",
            path.display()
        );
        return Ok(Some(path));
    }
    let mut tree = cargo(root);
    tree.args([
        "tree",
        "-p",
        XR_CRATE,
        "--target",
        ANDROID_TARGET,
        "-e",
        "features",
        "-i",
        "openxr-sys",
        "--prefix",
        "none",
    ]);
    if let Some(features) = features {
        tree.args(["--features", features]);
    }
    let output = tree.output().context("running cargo tree")?;
    let stderr = String::from_utf8_lossy(&output.stderr);
    // `-i openxr-sys` fails with "did not match any packages" when openxr is not used at all.
    if !output.status.success() && !stderr.contains("did not match any packages") {
        bail!("cargo tree -p {XR_CRATE} failed: {}", stderr.trim());
    }
    let statically = output.status.success()
        && String::from_utf8_lossy(&output.stdout)
            .lines()
            .any(|l| l.trim_start().starts_with("openxr-sys feature \"static\""));
    if statically {
        eprintln!(
            "xtask: no ORCESTRA_OPENXR_LOADER: the APK relies on the OpenXR loader that \
             openxr's `static` feature links into lib{LIB_NAME}.so"
        );
        return Ok(None);
    }
    missing(format!(
        "no OpenXR loader: {XR_CRATE} does not build openxr with its `static` feature, so set \
         ORCESTRA_OPENXR_LOADER to an arm64-v8a libopenxr_loader.so to ship in the APK"
    ))
}

/// Whether `path` starts like a 64-bit little-endian AArch64 ELF file.
pub(super) fn is_aarch64_elf(path: &Path) -> bool {
    use std::io::Read;
    let mut head = [0u8; 20];
    std::fs::File::open(path)
        .and_then(|mut f| f.read_exact(&mut head))
        .is_ok()
        && head[..4] == *b"\x7fELF"
        && head[4] == 2
        && head[5] == 1
        && u16::from_le_bytes([head[18], head[19]]) == 183
}

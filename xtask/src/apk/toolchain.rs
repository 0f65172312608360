//! How the Android library is linked: a real NDK (`ANDROID_NDK_HOME`) or the NDK-free kit
//! in `../shared/android`.

use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{Context, Result, bail};

use super::*;

/// How the Android library is linked.
pub(super) enum Toolchain {
    /// A real NDK (`ANDROID_NDK_HOME`).
    Ndk { bin: PathBuf, home: PathBuf },
    /// The NDK-free kit in `../shared/android`: its `--env` variables and folder.
    Kit {
        env: Vec<(String, String)>,
        kit: PathBuf,
        dest: Option<PathBuf>,
    },
}

impl Toolchain {
    pub(super) fn find(root: &Path) -> Result<Self> {
        if let Some(home) = std::env::var_os("ANDROID_NDK_HOME").filter(|h| !h.is_empty()) {
            let home = PathBuf::from(home);
            let bin = home.join(NDK_BIN);
            let linker = bin.join("aarch64-linux-android29-clang");
            if !linker.is_file() {
                return missing(format!(
                    "ANDROID_NDK_HOME={} has no {}",
                    home.display(),
                    Path::new(NDK_BIN)
                        .join("aarch64-linux-android29-clang")
                        .display()
                ));
            }
            eprintln!("xtask: Android NDK at {}", home.display());
            return Ok(Self::Ndk { bin, home });
        }
        let kit = root.join("../shared/android");
        let setup = kit.join("setup.sh");
        if !setup.is_file() {
            return missing(format!(
                "no Android NDK: set ANDROID_NDK_HOME, or provide {} (the NDK-free kit with \
                 setup.sh)",
                kit.display()
            ));
        }
        let kit = kit.canonicalize()?;
        let setup = kit.join("setup.sh");
        let env_output = |setup: &Path| {
            Command::new(setup)
                .arg("--env")
                .current_dir(root)
                .env("ORCESTRA_ANDROID_SONAME", format!("lib{LIB_NAME}.so"))
                .output()
        };
        let mut output = env_output(&setup).context("running setup.sh --env")?;
        if !output.status.success() {
            let mut cmd = Command::new(&setup);
            cmd.current_dir(root);
            run(&format!("{} (first use)", setup.display()), cmd)?;
            output = env_output(&setup).context("running setup.sh --env")?;
            if !output.status.success() {
                bail!(
                    "setup.sh --env failed after setup.sh: {}",
                    String::from_utf8_lossy(&output.stderr).trim()
                );
            }
        }
        let env = parse_env(&String::from_utf8_lossy(&output.stdout));
        if !env
            .iter()
            .any(|(k, _)| k == "CARGO_TARGET_AARCH64_LINUX_ANDROID_LINKER")
        {
            bail!("setup.sh --env printed no CARGO_TARGET_AARCH64_LINUX_ANDROID_LINKER");
        }
        let dest = env
            .iter()
            .find(|(k, _)| k == "ORCESTRA_ANDROID_SYSROOT")
            .map(|(_, v)| PathBuf::from(v));
        eprintln!("xtask: NDK-free toolchain from {}", kit.display());
        Ok(Self::Kit { env, kit, dest })
    }

    /// Sets the linker, C/C++ compilers, CMake toolchain and SONAME on a cargo command.
    /// With the NDK, CMake gets a toolchain file for its own Android platform
    /// (`CMAKE_ANDROID_NDK`, API 29, arm64-v8a), written to `out_dir/android-ndk.cmake`: the
    /// NDK's `android.toolchain.cmake` would need `-DANDROID_ABI`, which the cmake crate
    /// cannot be given from outside.
    pub(super) fn apply(&self, cmd: &mut Command, out_dir: &Path) -> Result<()> {
        let soname = format!("-C link-arg=-Wl,-soname,lib{LIB_NAME}.so");
        match self {
            Self::Ndk { bin, home } => {
                let clang = bin.join("aarch64-linux-android29-clang");
                cmd.env("CARGO_TARGET_AARCH64_LINUX_ANDROID_LINKER", &clang)
                    .env("CC_aarch64_linux_android", &clang)
                    .env(
                        "CXX_aarch64_linux_android",
                        bin.join("aarch64-linux-android29-clang++"),
                    )
                    .env("AR_aarch64_linux_android", bin.join("llvm-ar"))
                    .env("CARGO_TARGET_AARCH64_LINUX_ANDROID_RUSTFLAGS", &soname);
                std::fs::create_dir_all(out_dir)?;
                let cmake = out_dir.join("android-ndk.cmake");
                let ndk = home
                    .to_string_lossy()
                    .replace('\\', "/")
                    .replace('"', "\\\"");
                std::fs::write(
                    &cmake,
                    format!(
                        "# written by cargo xtask apk: CMake's Android platform on the NDK\n\
                         set(CMAKE_SYSTEM_NAME Android)\n\
                         set(CMAKE_SYSTEM_VERSION 29)\n\
                         set(CMAKE_ANDROID_ARCH_ABI arm64-v8a)\n\
                         set(CMAKE_ANDROID_NDK \"{ndk}\")\n"
                    ),
                )
                .with_context(|| format!("writing {}", cmake.display()))?;
                cmd.env("CMAKE_TOOLCHAIN_FILE_aarch64_linux_android", cmake);
            }
            Self::Kit { env, .. } => {
                for (k, v) in env {
                    cmd.env(k, v);
                }
            }
        }
        // Cargo ignores CARGO_TARGET_<triple>_RUSTFLAGS when RUSTFLAGS is set.
        if let Ok(flags) = std::env::var("RUSTFLAGS") {
            cmd.env("RUSTFLAGS", format!("{flags} {soname}"));
        }
        Ok(())
    }

    /// llvm-strip: the NDK's, else Debian's (package `llvm`, installed when root).
    pub(super) fn strip(&self) -> Result<PathBuf> {
        if let Self::Ndk { bin, .. } = self {
            let strip = bin.join("llvm-strip");
            if strip.is_file() {
                return Ok(strip);
            }
        }
        let probe = "command -v llvm-strip >/dev/null";
        install_missing(&[("llvm", probe)])?;
        match Command::new("sh")
            .args(["-c", "command -v llvm-strip"])
            .output()
        {
            Ok(o) if o.status.success() => Ok(PathBuf::from(
                String::from_utf8_lossy(&o.stdout).trim().to_string(),
            )),
            _ => missing("llvm-strip is missing (Debian package llvm; run as root to install it)"),
        }
    }

    /// The kit's `check_so.sh` (ELF rules of bionic at API 29); nothing for the NDK.
    pub(super) fn check_so(&self, so: &Path, with_loader: bool) -> Result<()> {
        let Self::Kit { kit, dest, .. } = self else {
            return Ok(());
        };
        let mut cmd = Command::new(kit.join("check_so.sh"));
        cmd.arg(so);
        if let Some(dest) = dest {
            cmd.arg(dest);
        }
        if with_loader {
            cmd.env("ALLOW_NEEDED", "libopenxr_loader.so");
        }
        run(&format!("check_so.sh lib{LIB_NAME}.so"), cmd)
    }
}

/// `export KEY='VALUE'` lines (as `setup.sh --env` prints them).
pub(super) fn parse_env(text: &str) -> Vec<(String, String)> {
    text.lines()
        .filter_map(|line| {
            let (key, value) = line.trim().strip_prefix("export ")?.split_once('=')?;
            let value = value
                .strip_prefix('\'')
                .and_then(|v| v.strip_suffix('\''))
                .unwrap_or(value);
            Some((key.to_string(), value.to_string()))
        })
        .collect()
}

//! The Python virtual environment the export checks run in (`tests/export_checks/`):
//! `target/export-venv`, made with `python3 -m venv` and the pins of
//! `tests/export_checks/requirements.txt`.
//!
//! Idempotent: a stamp file inside the venv holds a hash of the requirements text, and a venv
//! whose stamp matches is used as it is. A changed requirements file rebuilds the venv from
//! scratch. When `python3 -m venv` fails and we are root, the Debian packages `python3-venv`
//! and `python3-pip` are installed and the venv is tried once more.

use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{Context, Result, bail};

/// The pinned requirements, relative to the workspace root.
pub const REQUIREMENTS: &str = "tests/export_checks/requirements.txt";

/// Where the venv lives, relative to the workspace root.
pub const VENV_DIR: &str = "target/export-venv";

/// The environment variable that tells the tests which Python runs the export checks.
pub const PYTHON_ENV: &str = "ORCESTRA_EXPORT_PYTHON";

/// The stamp file inside the venv: the hash of the requirements it was made from.
const STAMP: &str = "orcestra-requirements.stamp";

/// Modules the checks import: a venv that cannot import them is not finished.
const IMPORT_PROBE: &str = "import lark, numpy, robodk.robomath, rosbags.typesys, yaml";

/// Debian packages that give `python3 -m venv` (with pip inside the venv), with their probes.
const VENV_PACKAGES: &[(&str, &str)] = &[
    (
        "python3-venv",
        "python3 -c 'import ensurepip, venv' >/dev/null 2>&1",
    ),
    ("python3-pip", "python3 -m pip --version >/dev/null 2>&1"),
];

/// Makes (or reuses) the export-check venv under `root` and returns the absolute path of its
/// Python interpreter (not canonicalised: the venv's `bin/python` is a link that must stay one).
pub fn ensure_export_venv(root: &Path) -> Result<PathBuf> {
    let requirements_path = root.join(REQUIREMENTS);
    let requirements = std::fs::read_to_string(&requirements_path)
        .with_context(|| format!("reading {}", requirements_path.display()))?;
    let stamp = requirements_stamp(&requirements);
    let venv = root.join(VENV_DIR);
    let python = venv_python(&venv);
    if is_fresh(&venv, &stamp) {
        eprintln!("xtask: export-check venv {} is up to date", venv.display());
        return Ok(python);
    }
    if venv.exists() {
        std::fs::remove_dir_all(&venv)
            .with_context(|| format!("removing the stale venv {}", venv.display()))?;
    }
    make_venv(&venv)?;
    let mut pip = Command::new(&python);
    pip.args([
        "-m",
        "pip",
        "install",
        "--disable-pip-version-check",
        "--quiet",
        "-r",
    ])
    .arg(&requirements_path);
    crate::run(&format!("pip install -r {REQUIREMENTS}"), pip)?;
    let mut probe = Command::new(&python);
    probe.args(["-c", IMPORT_PROBE]);
    crate::run("the export-check venv imports its packages", probe)?;
    std::fs::write(venv.join(STAMP), &stamp)
        .with_context(|| format!("writing the stamp in {}", venv.display()))?;
    Ok(python)
}

/// The Python that runs the export checks, for `cargo test`: `$ORCESTRA_EXPORT_PYTHON` when
/// the caller set it, else the venv made by [`ensure_export_venv`]. A venv that cannot be
/// made is an error under CI (the checks must run there) and a loud warning elsewhere
/// (`Ok(None)`: the tests then say that they skip the checks).
pub fn export_python(root: &Path) -> Result<Option<PathBuf>> {
    if let Some(python) = std::env::var_os(PYTHON_ENV) {
        return Ok(Some(PathBuf::from(python)));
    }
    match ensure_export_venv(root) {
        Ok(python) => Ok(Some(python)),
        Err(e) if std::env::var_os("CI").is_some() => {
            Err(e.context("the export-check venv is required under CI"))
        }
        Err(e) => {
            eprintln!("xtask: warning: no export-check venv ({e:#}): the export checks skip");
            Ok(None)
        }
    }
}

/// The stamp text for a requirements file: an FNV-1a 64-bit hash of its bytes, in hex.
fn requirements_stamp(requirements: &str) -> String {
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    for byte in requirements.bytes() {
        hash ^= u64::from(byte);
        hash = hash.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("fnv1a64 {hash:016x}\n")
}

/// Whether `venv` has its interpreter and a stamp equal to `stamp`.
fn is_fresh(venv: &Path, stamp: &str) -> bool {
    venv_python(venv).exists()
        && std::fs::read_to_string(venv.join(STAMP)).is_ok_and(|s| s == stamp)
}

/// The venv's interpreter.
fn venv_python(venv: &Path) -> PathBuf {
    if cfg!(windows) {
        venv.join("Scripts").join("python.exe")
    } else {
        venv.join("bin").join("python")
    }
}

/// `python3 -m venv VENV`; when it fails and we are root, installs the Debian venv packages
/// and tries once more.
fn make_venv(venv: &Path) -> Result<()> {
    let attempt = || {
        eprintln!("xtask: python3 -m venv {}", venv.display());
        Command::new("python3")
            .args(["-m", "venv"])
            .arg(venv)
            .status()
            .is_ok_and(|s| s.success())
    };
    if attempt() {
        return Ok(());
    }
    let still_missing = crate::install_missing(VENV_PACKAGES)?;
    if !still_missing.is_empty() {
        bail!(
            "python3 -m venv failed and {still_missing:?} could not be installed (not root, or \
             apt-get did not provide them)"
        );
    }
    // A half-made venv from the failed attempt would confuse the second one.
    if venv.exists() {
        std::fs::remove_dir_all(venv)?;
    }
    if !attempt() {
        bail!("python3 -m venv {} failed", venv.display());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_stamp_follows_the_requirements_text() {
        let a = requirements_stamp("rosbags==0.11.9\nlark==1.3.1\n");
        assert_eq!(a, requirements_stamp("rosbags==0.11.9\nlark==1.3.1\n"));
        assert_ne!(a, requirements_stamp("rosbags==0.11.9\nlark==1.3.0\n"));
        // The FNV-1a offset basis is the hash of nothing (a published test vector).
        assert_eq!(requirements_stamp(""), "fnv1a64 cbf29ce484222325\n");
        assert_eq!(requirements_stamp("a"), "fnv1a64 af63dc4c8601ec8c\n");
    }

    #[test]
    fn a_venv_is_fresh_only_with_its_interpreter_and_a_matching_stamp() {
        let venv = std::env::temp_dir().join(format!("xtask-pyenv-test-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&venv);
        let python = venv_python(&venv);
        std::fs::create_dir_all(python.parent().unwrap()).unwrap();
        let stamp = requirements_stamp("lark==1.3.1\n");
        assert!(!is_fresh(&venv, &stamp), "no interpreter, no stamp");
        std::fs::write(&python, "").unwrap();
        assert!(!is_fresh(&venv, &stamp), "no stamp");
        std::fs::write(venv.join(STAMP), requirements_stamp("lark==1.3.0\n")).unwrap();
        assert!(!is_fresh(&venv, &stamp), "a stamp of other requirements");
        std::fs::write(venv.join(STAMP), &stamp).unwrap();
        assert!(is_fresh(&venv, &stamp));
        std::fs::remove_dir_all(&venv).unwrap();
    }

    #[test]
    fn the_requirements_pin_every_package_the_checks_import() {
        let text = std::fs::read_to_string(crate::workspace_root().join(REQUIREMENTS)).unwrap();
        for package in ["rosbags", "PyYAML", "robodk", "lark", "numpy"] {
            assert!(
                text.lines()
                    .any(|l| l.starts_with(&format!("{package}==")) && l.len() > package.len() + 2),
                "{REQUIREMENTS} pins no {package}"
            );
        }
    }
}

//! The Quest APK: `cargo xtask apk [--release] [--keystore FILE] [--features LIST]` and
//! `cargo xtask manifest-check`.
//!
//! `apk` builds `orcestra-xr` (a cdylib) for `aarch64-linux-android` at API 29, strips
//! `liborcestra_xr.so`, and packages it with Debian's Android 10 tools into
//! `target/apk/orcestra.apk`:
//!
//! 1. **Toolchain.** With `ANDROID_NDK_HOME` set, the NDK's
//!    `toolchains/llvm/prebuilt/linux-x86_64/bin/aarch64-linux-android29-clang` links (and
//!    compiles C/C++ for build scripts; CMake gets its own Android platform on the NDK).
//!    Otherwise the NDK-free kit `../shared/android` (next to the workspace root): its
//!    `setup.sh --env` gives cargo the environment, and `setup.sh` runs first only when that
//!    fails (the kit is cached in `~/.cache/orcestra/`). Either way the library gets the
//!    SONAME `liborcestra_xr.so`; with the kit, its `check_so.sh` checks the stripped library
//!    against the API-29 stubs before it is packaged.
//! 2. **OpenXR loader.** `ORCESTRA_OPENXR_LOADER=/path/libopenxr_loader.so` (e.g. from the
//!    Khronos `openxr_loader_for_android` AAR) is shipped as `lib/arm64-v8a/libopenxr_loader.so`.
//!    Without it `orcestra-xr` is built with its `static-loader` feature (unless `--features`
//!    says otherwise), which links openxr's bundled loader statically (openxr feature
//!    `static`, verified with the kit in
//!    `../shared/android/README.md`): `cargo tree` decides this before the build, and the
//!    command says in one line that it relies on the static loader. Neither: exit 2, naming
//!    `ORCESTRA_OPENXR_LOADER`, since openxr's default `loaded` feature `dlopen`s a loader
//!    the APK would not contain.
//! 3. **Packaging.** The manifest is rendered from `assets/android/AndroidManifest.xml`
//!    (version from the workspace), compiled by `aapt2 link` against the API-29
//!    `framework-res.apk` of Debian's `android-framework-res` (`ORCESTRA_FRAMEWORK_RES`
//!    overrides it; debug builds add `--debug-mode`), the libraries are stored uncompressed
//!    under `lib/arm64-v8a/`, then `zipalign -p -f 4` and `apksigner sign` (v2 + v3) with
//!    `--keystore FILE` (passwords from `ORCESTRA_KEYSTORE_PASS` / `ORCESTRA_KEY_PASS`, alias
//!    from `ORCESTRA_KEY_ALIAS`, else apksigner asks) or a debug key generated once into
//!    `target/apk/debug.keystore` (password `android`, alias `androiddebugkey`). The signed
//!    APK is verified (`zipalign -c`, `apksigner verify`, the manifest checks below,
//!    `native-code: 'arm64-v8a'`) before it replaces `target/apk/orcestra.apk`.
//!
//! `manifest-check` (part of `cargo xtask test`) compiles the template alone with `aapt2
//! link` and checks what `aapt2 dump xmltree` and `aapt dump badging` read from it:
//! NativeActivity without code, lib name `orcestra_xr`, the launcher and both Quest intent
//! categories, optional passthrough and hand tracking, required head tracking, every
//! permission, the `<queries>` block of the Khronos loader, SDK 29/32.
//!
//! Missing tools are installed from Debian when running as root (`aapt` gives aapt and
//! aapt2; `zipalign`, `apksigner`, `default-jre-headless` for keytool, `zip`, `llvm` for
//! llvm-strip, `android-framework-res`). A missing piece that cannot be installed is a
//! [`Missing`] error: one sentence on stderr and exit code 2; other failures exit 1.

use std::fmt;
use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{Context, Result, bail};

use crate::{ANDROID_TARGET, cargo, ensure_android_target, install_missing, run, workspace_root};

mod loader;
mod manifest;
mod toolchain;

use loader::*;
pub use manifest::manifest_check;
use manifest::*;
use toolchain::*;

/// A piece the command cannot do without (a tool, the NDK or kit, the loader, a keystore);
/// `main` prints it as one sentence and exits with code 2.
#[derive(Debug)]
pub struct Missing(pub String);

impl fmt::Display for Missing {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for Missing {}

fn missing<T>(sentence: impl Into<String>) -> Result<T> {
    Err(Missing(sentence.into()).into())
}

/// The native library's base name: `android.app.lib_name` in the manifest.
const LIB_NAME: &str = "orcestra_xr";
const XR_CRATE: &str = "orcestra-xr";
const TEMPLATE: &str = "assets/android/AndroidManifest.xml";
const FRAMEWORK_RES: &str = "/usr/share/android-framework-res/framework-res.apk";
const NDK_BIN: &str = "toolchains/llvm/prebuilt/linux-x86_64/bin";

/// Debian packages for packaging, with the probe that proves each is present.
const PACKAGING_TOOLS: &[(&str, &str)] = &[
    (
        "aapt",
        "command -v aapt2 >/dev/null && command -v aapt >/dev/null",
    ),
    ("zipalign", "command -v zipalign >/dev/null"),
    ("apksigner", "command -v apksigner >/dev/null"),
    ("default-jre-headless", "command -v keytool >/dev/null"),
    ("zip", "command -v zip >/dev/null"),
];
/// What `manifest-check` needs.
const MANIFEST_TOOLS: &[(&str, &str)] = &[(
    "aapt",
    "command -v aapt2 >/dev/null && command -v aapt >/dev/null",
)];

/// Options of `cargo xtask apk`.
#[derive(Debug, Default)]
struct ApkArgs {
    release: bool,
    keystore: Option<PathBuf>,
    features: Option<String>,
}

fn parse_args(args: &[String]) -> Result<ApkArgs> {
    let mut out = ApkArgs::default();
    let mut it = args.iter();
    while let Some(arg) = it.next() {
        match arg.as_str() {
            "--release" => out.release = true,
            "--keystore" => {
                let Some(file) = it.next() else {
                    bail!("--keystore needs a FILE");
                };
                out.keystore = Some(PathBuf::from(file));
            }
            "--features" => {
                let Some(list) = it.next() else {
                    bail!("--features needs a LIST");
                };
                out.features = Some(list.clone());
            }
            other => bail!(
                "unknown argument {other:?} (usage: cargo xtask apk [--release] \
                 [--keystore FILE] [--features LIST])"
            ),
        }
    }
    Ok(out)
}

/// `cargo xtask apk ...`: builds, packages, signs and verifies `target/apk/orcestra.apk`.
pub fn apk(args: &[String]) -> Result<()> {
    let args = parse_args(args)?;
    let root = workspace_root();
    let keystore = match &args.keystore {
        Some(ks) => {
            let ks = std::env::current_dir()?.join(ks);
            if !ks.is_file() {
                return missing(format!("the keystore {} does not exist", ks.display()));
            }
            Some(ks)
        }
        None => None,
    };
    require_tools(PACKAGING_TOOLS, "the Android packaging tools")?;
    let framework_res = framework_res()?;
    let toolchain = Toolchain::find(&root)?;
    let strip = toolchain.strip()?;
    ensure_android_target(&root)?;
    // Without a loader file to ship, link the Khronos loader into the library
    // (orcestra-xr's `static-loader` feature = openxr's `static`).
    let features = args.features.clone().or_else(|| {
        std::env::var_os("ORCESTRA_OPENXR_LOADER")
            .is_none()
            .then(|| "static-loader".to_owned())
    });
    let loader = openxr_loader(&root, features.as_deref())?;

    // Build.
    let profile = if args.release { "release" } else { "debug" };
    let mut build = cargo(&root);
    build.args(["build", "-p", XR_CRATE, "--target", ANDROID_TARGET]);
    if args.release {
        build.arg("--release");
    }
    if let Some(features) = &features {
        build.args(["--features", features]);
    }
    let target_dir = target_dir(&root)?;
    let out_dir = target_dir.join("apk");
    toolchain.apply(&mut build, &out_dir)?;
    run(
        &format!("cargo build -p {XR_CRATE} --target {ANDROID_TARGET} ({profile})"),
        build,
    )?;
    let built = target_dir
        .join(ANDROID_TARGET)
        .join(profile)
        .join(format!("lib{LIB_NAME}.so"));
    if !built.is_file() {
        bail!(
            "the build produced no {} (is {XR_CRATE} still a cdylib?)",
            built.display()
        );
    }

    // Stage: strip, check, copy the loader.
    let work = out_dir.join("work");
    if work.exists() {
        std::fs::remove_dir_all(&work).with_context(|| format!("clearing {}", work.display()))?;
    }
    let libs = work.join("lib/arm64-v8a");
    std::fs::create_dir_all(&libs).with_context(|| format!("creating {}", libs.display()))?;
    let so = libs.join(format!("lib{LIB_NAME}.so"));
    let mut strip_cmd = Command::new(&strip);
    strip_cmd
        .arg("--strip-unneeded")
        .arg("-o")
        .arg(&so)
        .arg(&built);
    run(&format!("{} --strip-unneeded", strip.display()), strip_cmd)?;
    report_entry_points(&so, &strip);
    if let Some(loader) = &loader {
        std::fs::copy(loader, libs.join("libopenxr_loader.so"))
            .with_context(|| format!("copying {}", loader.display()))?;
    }
    toolchain.check_so(&so, loader.is_some())?;

    // Package.
    let manifest = work.join("AndroidManifest.xml");
    std::fs::write(&manifest, render_manifest(&root)?)
        .with_context(|| format!("writing {}", manifest.display()))?;
    let unsigned = work.join("unsigned.apk");
    let mut link = Command::new("aapt2");
    link.args(["link", "--warn-manifest-validation"]);
    if !args.release {
        link.arg("--debug-mode");
    }
    link.arg("--manifest")
        .arg(&manifest)
        .arg("-I")
        .arg(&framework_res)
        .arg("-o")
        .arg(&unsigned);
    run("aapt2 link (manifest)", link)?;
    let mut zip = Command::new("zip");
    zip.current_dir(&work)
        .args(["-q", "-0", "-r", "unsigned.apk", "lib"]);
    run("zip -0 lib/arm64-v8a/*.so", zip)?;
    let aligned = work.join("aligned.apk");
    let mut align = Command::new("zipalign");
    align.args(["-p", "-f", "4"]).arg(&unsigned).arg(&aligned);
    run("zipalign -p -f 4", align)?;

    let signed = work.join("signed.apk");
    let mut sign = Command::new("apksigner");
    sign.args([
        "sign",
        "--v2-signing-enabled",
        "true",
        "--v3-signing-enabled",
        "true",
    ]);
    match &keystore {
        Some(ks) => {
            sign.arg("--ks").arg(ks);
            for (var, flag) in [
                ("ORCESTRA_KEYSTORE_PASS", "--ks-pass"),
                ("ORCESTRA_KEY_PASS", "--key-pass"),
            ] {
                if std::env::var_os(var).is_some() {
                    sign.args([flag, &format!("env:{var}")]);
                }
            }
            if let Ok(alias) = std::env::var("ORCESTRA_KEY_ALIAS") {
                sign.args(["--ks-key-alias", &alias]);
            }
        }
        None => {
            let ks = debug_keystore(&out_dir)?;
            sign.arg("--ks").arg(ks).args([
                "--ks-pass",
                "pass:android",
                "--key-pass",
                "pass:android",
                "--ks-key-alias",
                "androiddebugkey",
            ]);
        }
    }
    sign.arg("--out").arg(&signed).arg(&aligned);
    run("apksigner sign (v2 + v3)", sign)?;

    // Verify, then publish.
    let mut check_align = Command::new("zipalign");
    check_align.args(["-c", "-p", "4"]).arg(&signed);
    run("zipalign -c -p 4", check_align)?;
    let mut verify = Command::new("apksigner");
    verify
        // 24 rather than the manifest's 29, so the v2 signature is verified besides v3.
        .args(["verify", "--verbose", "--min-sdk-version", "24"])
        .arg(&signed);
    run("apksigner verify", verify)?;
    let badging = check_apk_manifest(&signed)?;
    if !badging
        .lines()
        .any(|l| l.trim() == "native-code: 'arm64-v8a'")
    {
        bail!("aapt dump badging does not list native-code 'arm64-v8a'");
    }
    let apk = out_dir.join("orcestra.apk");
    std::fs::rename(&signed, &apk).with_context(|| format!("writing {}", apk.display()))?;
    let _ = std::fs::remove_file(work.join("signed.apk.idsig"));
    let size = std::fs::metadata(&apk).map(|m| m.len()).unwrap_or(0);
    eprintln!(
        "xtask: wrote {} ({:.1} MB, {profile}, lib/arm64-v8a: lib{LIB_NAME}.so{})",
        apk.display(),
        size as f64 / 1e6,
        if loader.is_some() {
            " + libopenxr_loader.so"
        } else {
            ""
        }
    );
    Ok(())
}

/// Installs `tools` from Debian when missing (as root); a [`Missing`] error otherwise.
fn require_tools(tools: &[(&'static str, &str)], what: &str) -> Result<()> {
    let still = install_missing(tools)?;
    if !still.is_empty() {
        return missing(format!(
            "{what} are missing (Debian packages {}; run as root to install them)",
            still.join(" ")
        ));
    }
    Ok(())
}

/// The API-29 framework resources `aapt2 link -I` needs.
fn framework_res() -> Result<PathBuf> {
    if let Some(path) = std::env::var_os("ORCESTRA_FRAMEWORK_RES") {
        let path = PathBuf::from(path);
        if !path.is_file() {
            return missing(format!(
                "ORCESTRA_FRAMEWORK_RES={} is not a file",
                path.display()
            ));
        }
        return Ok(path);
    }
    install_missing(&[("android-framework-res", &format!("test -f {FRAMEWORK_RES}"))])?;
    let path = PathBuf::from(FRAMEWORK_RES);
    if !path.is_file() {
        return missing(format!(
            "{FRAMEWORK_RES} is missing (Debian package android-framework-res, or set \
             ORCESTRA_FRAMEWORK_RES)"
        ));
    }
    Ok(path)
}

/// The target folder cargo builds into (`cargo metadata`, so `CARGO_TARGET_DIR` counts).
fn target_dir(root: &Path) -> Result<PathBuf> {
    let output = cargo(root)
        .args(["metadata", "--format-version", "1", "--no-deps"])
        .output()
        .context("running cargo metadata")?;
    if !output.status.success() {
        bail!("cargo metadata failed ({})", output.status);
    }
    let meta: serde_json::Value =
        serde_json::from_slice(&output.stdout).context("reading cargo metadata")?;
    match meta.get("target_directory").and_then(|v| v.as_str()) {
        Some(dir) => Ok(PathBuf::from(dir)),
        None => bail!("cargo metadata names no target_directory"),
    }
}

/// Warns when the library exports neither NativeActivity entry point (packaging goes on).
fn report_entry_points(so: &Path, strip: &Path) {
    let nm = strip.with_file_name("llvm-nm");
    let nm = if nm.is_file() {
        nm
    } else {
        PathBuf::from("llvm-nm")
    };
    let Ok(output) = Command::new(&nm)
        .args(["-D", "--defined-only"])
        .arg(so)
        .output()
    else {
        return;
    };
    let symbols = String::from_utf8_lossy(&output.stdout);
    let exported: Vec<&str> = ["ANativeActivity_onCreate", "android_main"]
        .into_iter()
        .filter(|s| symbols.split_whitespace().any(|w| w == *s))
        .collect();
    if exported.contains(&"ANativeActivity_onCreate") {
        eprintln!("xtask: lib{LIB_NAME}.so exports {}", exported.join(", "));
    } else {
        eprintln!(
            "xtask: warning: lib{LIB_NAME}.so exports no ANativeActivity_onCreate (no \
             android-activity entry yet): the APK installs but NativeActivity cannot start it"
        );
    }
}

/// `target/apk/debug.keystore`, generated with keytool on first use.
fn debug_keystore(out_dir: &Path) -> Result<PathBuf> {
    let ks = out_dir.join("debug.keystore");
    if ks.is_file() {
        return Ok(ks);
    }
    std::fs::create_dir_all(out_dir)?;
    let output = Command::new("keytool")
        .args(["-genkeypair", "-keystore"])
        .arg(&ks)
        .args([
            "-storepass",
            "android",
            "-keypass",
            "android",
            "-alias",
            "androiddebugkey",
            "-keyalg",
            "RSA",
            "-keysize",
            "2048",
            "-validity",
            "10000",
            "-dname",
            "CN=Android Debug,O=Android,C=US",
        ])
        .output()
        .context("running keytool")?;
    if !output.status.success() {
        let _ = std::fs::remove_file(&ks);
        bail!(
            "keytool -genkeypair failed ({}): {}",
            output.status,
            String::from_utf8_lossy(&output.stderr).trim()
        );
    }
    eprintln!("xtask: generated the debug key {}", ks.display());
    Ok(ks)
}

/// Runs `cmd` and returns its stdout; fails with its stderr.
fn capture(cmd: &mut Command, what: &str) -> Result<String> {
    let output = cmd.output().with_context(|| format!("running {what}"))?;
    if !output.status.success() {
        bail!(
            "{what} failed ({}): {}",
            output.status,
            String::from_utf8_lossy(&output.stderr).trim()
        );
    }
    Ok(String::from_utf8_lossy(&output.stdout).into_owned())
}

#[cfg(test)]
mod tests {
    use std::collections::BTreeSet;

    use super::*;

    fn paths(tree: &XmlTree) -> BTreeSet<&str> {
        tree.nodes.iter().map(|n| n.path.as_str()).collect()
    }

    const SAMPLE: &str = r#"N: android=http://schemas.android.com/apk/res/android (line=11)
  E: manifest (line=11)
    A: package="org.orcestra.twin" (Raw: "org.orcestra.twin")
      E: uses-feature (line=20)
        A: http://schemas.android.com/apk/res/android:name(0x01010003)="com.oculus.feature.PASSTHROUGH" (Raw: "com.oculus.feature.PASSTHROUGH")
        A: http://schemas.android.com/apk/res/android:required(0x0101028e)=false
      E: queries (line=33)
          E: provider (line=34)
            A: http://schemas.android.com/apk/res/android:authorities(0x01010018)="a;b" (Raw: "a;b")
      E: application (line=43)
        A: http://schemas.android.com/apk/res/android:hasCode(0x0101000c)=false
          E: activity (line=52)
            A: http://schemas.android.com/apk/res/android:name(0x01010003)="android.app.NativeActivity" (Raw: "android.app.NativeActivity")
"#;

    #[test]
    fn xmltree_is_parsed_into_paths_and_attributes() {
        let tree = XmlTree::parse(SAMPLE);
        assert_eq!(
            paths(&tree),
            BTreeSet::from([
                "manifest",
                "manifest/uses-feature",
                "manifest/queries",
                "manifest/queries/provider",
                "manifest/application",
                "manifest/application/activity",
            ])
        );
        assert!(tree.has("manifest", &[("package", "org.orcestra.twin")]));
        assert!(tree.has(
            "manifest/uses-feature",
            &[
                ("name", "com.oculus.feature.PASSTHROUGH"),
                ("required", "false")
            ]
        ));
        assert!(tree.has("manifest/queries/provider", &[("authorities", "a;b")]));
        assert!(tree.has("manifest/application", &[("hasCode", "false")]));
        assert!(!tree.has("manifest/application", &[("hasCode", "true")]));
        assert!(tree.has(
            "manifest/application/activity",
            &[("name", "android.app.NativeActivity")]
        ));
    }

    #[test]
    fn an_incomplete_manifest_fails_the_checks() {
        let failures = manifest_failures(&XmlTree::parse(SAMPLE), "", false);
        assert!(failures.iter().any(|f| f.contains("lib_name")));
        assert!(failures.iter().any(|f| f.contains("USE_SCENE")));
        assert!(!failures.iter().any(|f| f.contains("package")));
    }

    #[test]
    fn the_template_renders_without_placeholders() {
        let text = render_manifest(&workspace_root()).unwrap();
        assert!(!text.contains("@VERSION"));
        assert!(text.contains(r#"android:value="orcestra_xr""#));
    }

    #[test]
    fn version_codes_and_env_lines() {
        assert_eq!(version_code("0.1.0").unwrap(), 1_000);
        assert_eq!(version_code("1.2.3-rc.1").unwrap(), 1_002_003);
        assert!(version_code("1.2").is_err());
        assert_eq!(
            parse_env("export A='x y'\nnoise\nexport B=z\n"),
            vec![("A".into(), "x y".into()), ("B".into(), "z".into())]
        );
    }

    #[test]
    fn arguments_are_checked() {
        let a = parse_args(&["--release".into(), "--keystore".into(), "k.jks".into()]).unwrap();
        assert!(a.release);
        assert_eq!(a.keystore, Some(PathBuf::from("k.jks")));
        assert!(parse_args(&["--keystore".into()]).is_err());
        assert!(parse_args(&["--bogus".into()]).is_err());
    }
}

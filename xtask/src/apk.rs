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

/// `cargo xtask manifest-check`: compiles the manifest template alone and checks it.
pub fn manifest_check() -> Result<()> {
    let root = workspace_root();
    require_tools(MANIFEST_TOOLS, "aapt2 and aapt for the manifest check")?;
    let framework_res = framework_res()?;
    let dir = std::env::temp_dir().join(format!("orcestra-manifest-check-{}", std::process::id()));
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    let result = (|| {
        let manifest = dir.join("AndroidManifest.xml");
        std::fs::write(&manifest, render_manifest(&root)?)?;
        let apk = dir.join("manifest-only.apk");
        let output = Command::new("aapt2")
            .args(["link", "--warn-manifest-validation", "--manifest"])
            .arg(&manifest)
            .arg("-I")
            .arg(&framework_res)
            .arg("-o")
            .arg(&apk)
            .output()
            .context("running aapt2 link")?;
        if !output.status.success() {
            bail!(
                "aapt2 link of {TEMPLATE} failed ({}): {}",
                output.status,
                String::from_utf8_lossy(&output.stderr).trim()
            );
        }
        check_apk_manifest(&apk).map(|_| ())
    })();
    let _ = std::fs::remove_dir_all(&dir);
    result?;
    eprintln!("xtask: manifest-check: {TEMPLATE} OK");
    Ok(())
}

/// Reads the manifest of `apk` with `aapt2 dump xmltree` and `aapt dump badging`, prints one
/// line per check and fails listing every check that did not hold; returns the badging.
fn check_apk_manifest(apk: &Path) -> Result<String> {
    let xmltree = capture(
        Command::new("aapt2")
            .args(["dump", "xmltree", "--file", "AndroidManifest.xml"])
            .arg(apk),
        "aapt2 dump xmltree",
    )?;
    let badging = capture(
        Command::new("aapt").args(["dump", "badging"]).arg(apk),
        "aapt dump badging",
    )?;
    let tree = XmlTree::parse(&xmltree);
    let failures = manifest_failures(&tree, &badging, true);
    if !failures.is_empty() {
        bail!(
            "the manifest of {} fails {} check(s): {}",
            apk.display(),
            failures.len(),
            failures.join("; ")
        );
    }
    Ok(badging)
}

/// The permissions the headset front end needs.
const PERMISSIONS: &[&str] = &[
    "com.oculus.permission.USE_SCENE",
    "com.oculus.permission.USE_ANCHOR_API",
    "com.oculus.permission.HAND_TRACKING",
    "android.permission.INTERNET",
    "android.permission.RECORD_AUDIO",
    "org.khronos.openxr.permission.OPENXR",
    "org.khronos.openxr.permission.OPENXR_SYSTEM",
];

/// Runs every manifest check; prints `ok` lines when `verbose`, returns the failures.
fn manifest_failures(tree: &XmlTree, badging: &str, verbose: bool) -> Vec<String> {
    const ACT: &str = "manifest/application/activity";
    let native_activity = [("name", "android.app.NativeActivity")];
    let mut checks: Vec<(String, bool)> = vec![
        (
            "package org.orcestra.twin".into(),
            tree.has("manifest", &[("package", "org.orcestra.twin")]),
        ),
        (
            "minSdk 29, targetSdk 32".into(),
            tree.has(
                "manifest/uses-sdk",
                &[("minSdkVersion", "29"), ("targetSdkVersion", "32")],
            ) && has_line(badging, "sdkVersion:'29'")
                && has_line(badging, "targetSdkVersion:'32'"),
        ),
        (
            "application hasCode=false extractNativeLibs=true".into(),
            tree.has(
                "manifest/application",
                &[("hasCode", "false"), ("extractNativeLibs", "true")],
            ),
        ),
        (
            "launchable NativeActivity".into(),
            tree.has(ACT, &native_activity)
                && badging.lines().any(|l| {
                    l.starts_with("launchable-activity: name='android.app.NativeActivity'")
                }),
        ),
        (
            format!("android.app.lib_name = {LIB_NAME}"),
            tree.has(
                &format!("{ACT}/meta-data"),
                &[("name", "android.app.lib_name"), ("value", LIB_NAME)],
            ),
        ),
        (
            "com.oculus.supportedDevices lists quest3".into(),
            tree.find(
                "manifest/application/meta-data",
                &[("name", "com.oculus.supportedDevices")],
            )
            .any(|n| {
                n.attr("value")
                    .is_some_and(|v| v.split('|').any(|d| d == "quest3"))
            }),
        ),
        (
            "intent action MAIN".into(),
            tree.has(
                &format!("{ACT}/intent-filter/action"),
                &[("name", "android.intent.action.MAIN")],
            ),
        ),
    ];
    for category in [
        "android.intent.category.LAUNCHER",
        "com.oculus.intent.category.VR",
        "org.khronos.openxr.intent.category.IMMERSIVE_HMD",
    ] {
        checks.push((
            format!("intent category {category}"),
            tree.has(
                &format!("{ACT}/intent-filter/category"),
                &[("name", category)],
            ),
        ));
    }
    checks.extend([
        (
            "uses-feature com.oculus.feature.PASSTHROUGH not required".to_string(),
            tree.has(
                "manifest/uses-feature",
                &[
                    ("name", "com.oculus.feature.PASSTHROUGH"),
                    ("required", "false"),
                ],
            ) && has_line(
                badging,
                "uses-feature-not-required: name='com.oculus.feature.PASSTHROUGH'",
            ),
        ),
        (
            "uses-feature oculus.software.handtracking not required".to_string(),
            tree.has(
                "manifest/uses-feature",
                &[
                    ("name", "oculus.software.handtracking"),
                    ("required", "false"),
                ],
            ),
        ),
        (
            "uses-feature android.hardware.vr.headtracking required, version 1".to_string(),
            tree.has(
                "manifest/uses-feature",
                &[
                    ("name", "android.hardware.vr.headtracking"),
                    ("required", "true"),
                    ("version", "1"),
                ],
            ),
        ),
    ]);
    for permission in PERMISSIONS {
        checks.push((
            format!("uses-permission {permission}"),
            tree.has("manifest/uses-permission", &[("name", permission)])
                && has_line(badging, &format!("uses-permission: name='{permission}'")),
        ));
    }
    checks.extend([
        (
            "<queries> provider org.khronos.openxr.runtime_broker;…system_runtime_broker"
                .to_string(),
            tree.has(
                "manifest/queries/provider",
                &[(
                    "authorities",
                    "org.khronos.openxr.runtime_broker;org.khronos.openxr.system_runtime_broker",
                )],
            ),
        ),
        (
            "<queries> intent org.khronos.openxr.OpenXRRuntimeService".to_string(),
            tree.has(
                "manifest/queries/intent/action",
                &[("name", "org.khronos.openxr.OpenXRRuntimeService")],
            ),
        ),
    ]);
    let mut failures = Vec::new();
    for (what, ok) in checks {
        if ok {
            if verbose {
                eprintln!("xtask: manifest-check: ok   {what}");
            }
        } else {
            eprintln!("xtask: manifest-check: FAIL {what}");
            failures.push(what);
        }
    }
    failures
}

fn has_line(text: &str, line: &str) -> bool {
    text.lines().any(|l| l.trim() == line)
}

/// One element of `aapt2 dump xmltree` output: its path from the root
/// (`manifest/application/activity`) and its attributes without namespace.
#[derive(Debug)]
struct XmlNode {
    path: String,
    attrs: Vec<(String, String)>,
}

impl XmlNode {
    fn attr(&self, name: &str) -> Option<&str> {
        self.attrs
            .iter()
            .find(|(k, _)| k == name)
            .map(|(_, v)| v.as_str())
    }
}

/// The elements of an `aapt2 dump xmltree` listing, in document order.
#[derive(Debug)]
struct XmlTree {
    nodes: Vec<XmlNode>,
}

impl XmlTree {
    /// Parses lines such as `  E: activity (line=52)` and
    /// `    A: http://…/android:name(0x01010003)="android.app.NativeActivity" (Raw: "…")`;
    /// nesting follows the indentation. Lines it does not understand are skipped.
    fn parse(text: &str) -> Self {
        let mut nodes: Vec<XmlNode> = Vec::new();
        // (indent, node index) of the open elements.
        let mut open: Vec<(usize, usize)> = Vec::new();
        for line in text.lines() {
            let indent = line.len() - line.trim_start().len();
            let body = line.trim_start();
            if let Some(rest) = body.strip_prefix("E: ") {
                let name = rest.split_whitespace().next().unwrap_or_default();
                while open.last().is_some_and(|&(i, _)| i >= indent) {
                    open.pop();
                }
                let path = match open.last() {
                    Some(&(_, parent)) => format!("{}/{name}", nodes[parent].path),
                    None => name.to_string(),
                };
                nodes.push(XmlNode {
                    path,
                    attrs: Vec::new(),
                });
                open.push((indent, nodes.len() - 1));
            } else if let Some(rest) = body.strip_prefix("A: ") {
                let Some(&(_, current)) = open.last() else {
                    continue;
                };
                let Some((key, value)) = rest.split_once('=') else {
                    continue;
                };
                let key = key.split('(').next().unwrap_or(key);
                let key = key.rsplit(':').next().unwrap_or(key);
                let value = match value.strip_prefix('"') {
                    Some(quoted) => quoted.split('"').next().unwrap_or_default(),
                    None => value.split_whitespace().next().unwrap_or_default(),
                };
                nodes[current]
                    .attrs
                    .push((key.to_string(), value.to_string()));
            }
        }
        Self { nodes }
    }

    /// The elements at `path` that carry every attribute of `attrs` with that value.
    fn find<'a>(
        &'a self,
        path: &'a str,
        attrs: &'a [(&'a str, &'a str)],
    ) -> impl Iterator<Item = &'a XmlNode> + 'a {
        self.nodes
            .iter()
            .filter(move |n| n.path == path && attrs.iter().all(|(k, v)| n.attr(k) == Some(*v)))
    }

    fn has(&self, path: &str, attrs: &[(&str, &str)]) -> bool {
        self.find(path, attrs).next().is_some()
    }
}

/// The template with `@VERSION_NAME@` and `@VERSION_CODE@` filled in from the workspace
/// version (`major * 1_000_000 + minor * 1_000 + patch`).
fn render_manifest(root: &Path) -> Result<String> {
    let path = root.join(TEMPLATE);
    let template =
        std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?;
    let version = env!("CARGO_PKG_VERSION");
    let rendered = template
        .replace("@VERSION_NAME@", version)
        .replace("@VERSION_CODE@", &version_code(version)?.to_string());
    if let Some(name) = unknown_placeholder(&rendered) {
        bail!("{} has an unknown placeholder @{name}@", path.display());
    }
    Ok(rendered)
}

/// The first `@NAME@` (upper case and `_`) left in `text`.
fn unknown_placeholder(text: &str) -> Option<&str> {
    text.split('@')
        .skip(1)
        .find(|w| !w.is_empty() && w.chars().all(|c| c.is_ascii_uppercase() || c == '_'))
}

fn version_code(version: &str) -> Result<u32> {
    let core = version.split(['-', '+']).next().unwrap_or(version);
    let parts: Vec<u32> = core
        .split('.')
        .map(str::parse)
        .collect::<Result<_, _>>()
        .with_context(|| format!("workspace version {version:?} is not major.minor.patch"))?;
    match parts.as_slice() {
        [major, minor, patch] if *minor < 1000 && *patch < 1000 && *major < 2000 => {
            Ok(major * 1_000_000 + minor * 1_000 + patch)
        }
        _ => bail!("workspace version {version:?} does not fit an Android versionCode"),
    }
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

/// `Some(loader)` to ship, or `None` when openxr's loader is linked into the library.
fn openxr_loader(root: &Path, features: Option<&str>) -> Result<Option<PathBuf>> {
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
fn is_aarch64_elf(path: &Path) -> bool {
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

/// How the Android library is linked.
enum Toolchain {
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
    fn find(root: &Path) -> Result<Self> {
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
    fn apply(&self, cmd: &mut Command, out_dir: &Path) -> Result<()> {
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
    fn strip(&self) -> Result<PathBuf> {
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
    fn check_so(&self, so: &Path, with_loader: bool) -> Result<()> {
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
fn parse_env(text: &str) -> Vec<(String, String)> {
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

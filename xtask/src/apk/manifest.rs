//! The manifest: rendering the template, compiling it alone with aapt2 and checking what
//! the Quest needs (NativeActivity, categories, features, permissions, the loader's queries).

use std::path::Path;

use anyhow::{Context, Result, bail};

use super::*;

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
pub(super) fn check_apk_manifest(apk: &Path) -> Result<String> {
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
pub(super) const PERMISSIONS: &[&str] = &[
    "com.oculus.permission.USE_SCENE",
    "com.oculus.permission.USE_ANCHOR_API",
    "com.oculus.permission.HAND_TRACKING",
    "android.permission.INTERNET",
    "android.permission.RECORD_AUDIO",
    "org.khronos.openxr.permission.OPENXR",
    "org.khronos.openxr.permission.OPENXR_SYSTEM",
];

/// Runs every manifest check; prints `ok` lines when `verbose`, returns the failures.
pub(super) fn manifest_failures(tree: &XmlTree, badging: &str, verbose: bool) -> Vec<String> {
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

pub(super) fn has_line(text: &str, line: &str) -> bool {
    text.lines().any(|l| l.trim() == line)
}

/// One element of `aapt2 dump xmltree` output: its path from the root
/// (`manifest/application/activity`) and its attributes without namespace.
#[derive(Debug)]
pub(super) struct XmlNode {
    pub(super) path: String,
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
pub(super) struct XmlTree {
    pub(super) nodes: Vec<XmlNode>,
}

impl XmlTree {
    /// Parses lines such as `  E: activity (line=52)` and
    /// `    A: http://…/android:name(0x01010003)="android.app.NativeActivity" (Raw: "…")`;
    /// nesting follows the indentation. Lines it does not understand are skipped.
    pub(super) fn parse(text: &str) -> Self {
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

    pub(super) fn has(&self, path: &str, attrs: &[(&str, &str)]) -> bool {
        self.find(path, attrs).next().is_some()
    }
}

/// The template with `@VERSION_NAME@` and `@VERSION_CODE@` filled in from the workspace
/// version (`major * 1_000_000 + minor * 1_000 + patch`).
pub(super) fn render_manifest(root: &Path) -> Result<String> {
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
pub(super) fn unknown_placeholder(text: &str) -> Option<&str> {
    text.split('@')
        .skip(1)
        .find(|w| !w.is_empty() && w.chars().all(|c| c.is_ascii_uppercase() || c == '_'))
}

pub(super) fn version_code(version: &str) -> Result<u32> {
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

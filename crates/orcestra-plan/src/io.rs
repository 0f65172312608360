//! Reading and writing orcestra's JSON documents: versioned, strictly typed, atomic saves.

use std::io::Write;
use std::path::{Path, PathBuf};

use serde::Serialize;
use serde::de::DeserializeOwned;

/// A versioned JSON document type.
pub trait Document: Serialize + DeserializeOwned {
    /// Document kind for messages (`scene`, `episode`, ...).
    const KIND: &'static str;
    /// The version this build reads and writes.
    const VERSION: u32;
    /// The oldest version this build still reads (migrated to [`Document::VERSION`] on load).
    const OLDEST_VERSION: u32 = Self::VERSION;
    /// Brings a document read in an older version up to [`Document::VERSION`].
    fn migrate(self) -> Self {
        self
    }
}

impl Document for crate::Scene {
    const KIND: &'static str = "scene";
    const VERSION: u32 = crate::Scene::SCHEMA_VERSION;
}
impl Document for crate::Episode {
    const KIND: &'static str = "episode";
    const VERSION: u32 = crate::Episode::SCHEMA_VERSION;
    /// Version 1 had no recorded path kind or target configurations: it replays as a
    /// Cartesian path, every orientation and branch chosen anew. Versions 1 and 2 had no
    /// tool and no gripper actions: they load as tool-less episodes.
    const OLDEST_VERSION: u32 = 1;
    fn migrate(mut self) -> Self {
        self.schema_version = Self::VERSION;
        self
    }
}
impl Document for crate::VlmResponse {
    const KIND: &'static str = "vlm_response";
    const VERSION: u32 = crate::VlmResponse::SCHEMA_VERSION;
}
impl Document for crate::MetricPlan {
    const KIND: &'static str = "metric_plan";
    const VERSION: u32 = crate::MetricPlan::SCHEMA_VERSION;
}
impl Document for crate::OperatorScript {
    const KIND: &'static str = "operator_script";
    const VERSION: u32 = crate::OperatorScript::SCHEMA_VERSION;
}
impl Document for crate::ValidationReport {
    const KIND: &'static str = "validation_report";
    const VERSION: u32 = crate::ValidationReport::SCHEMA_VERSION;
}

/// Why a document could not be read or written.
#[derive(Debug, thiserror::Error)]
pub enum DocumentError {
    /// The file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// The text is not valid JSON or not the expected shape.
    #[error("{origin}:{line}:{column}: {kind} {message}{at}", at = if field.is_empty() { String::new() } else { format!(" (at `{field}`)") })]
    Parse {
        /// File path or `<input>`.
        origin: String,
        /// Document kind expected.
        kind: &'static str,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// Path of the offending field (`robots[0].world_from_base`), empty at top level.
        field: String,
        /// What serde expected.
        message: String,
    },
    /// The document has no `schema_version` or one this build does not know.
    #[error(
        "{origin}: {kind} schema_version {found} is not supported (this build reads version {supported})"
    )]
    UnsupportedVersion {
        /// File path or `<input>`.
        origin: String,
        /// Document kind.
        kind: &'static str,
        /// Version in the file (`missing` when absent).
        found: String,
        /// Version this build reads.
        supported: u32,
    },
    /// A scene that parses but fails [`crate::Scene::check`] (the offending field is named).
    #[error("{origin}: {source}")]
    InvalidScene {
        /// File path or `<input>`.
        origin: String,
        /// What is wrong, and where.
        source: crate::SceneError,
    },
    /// A value could not be serialised (a NaN in a document that is being saved).
    #[error("cannot write {kind} to {path}: {message}")]
    Serialize {
        /// The file.
        path: PathBuf,
        /// Document kind.
        kind: &'static str,
        /// What failed.
        message: String,
    },
}

#[derive(serde::Deserialize)]
struct VersionProbe {
    schema_version: Option<serde_json::Value>,
}

/// Parses a document from text. `origin` names it in errors (a path, or `<input>`).
pub fn from_json_str<T: Document>(text: &str, origin: &str) -> Result<T, DocumentError> {
    let parse_error = |e: &serde_json::Error, field: String| DocumentError::Parse {
        origin: origin.to_owned(),
        kind: T::KIND,
        line: e.line(),
        column: e.column(),
        field,
        message: strip_position(&e.to_string()),
    };
    // First the version, so an old or future file is reported as such, not as a shape error.
    let probe: VersionProbe =
        serde_json::from_str(text).map_err(|e| parse_error(&e, String::new()))?;
    let found = probe.schema_version;
    let known = found
        .as_ref()
        .and_then(|v| v.as_u64())
        .is_some_and(|v| (u64::from(T::OLDEST_VERSION)..=u64::from(T::VERSION)).contains(&v));
    if !known {
        return Err(DocumentError::UnsupportedVersion {
            origin: origin.to_owned(),
            kind: T::KIND,
            found: found.map_or_else(|| "missing".to_owned(), |v| v.to_string()),
            supported: T::VERSION,
        });
    }
    let mut de = serde_json::Deserializer::from_str(text);
    let value = serde_path_to_error::deserialize(&mut de).map_err(|e| {
        let field = e.path().to_string();
        parse_error(e.inner(), if field == "." { String::new() } else { field })
    })?;
    de.end().map_err(|e| parse_error(&e, String::new()))?;
    Ok(T::migrate(value))
}

/// serde_json appends " at line L column C"; the error carries them as fields already.
fn strip_position(message: &str) -> String {
    match message.rfind(" at line ") {
        Some(i) => message[..i].to_owned(),
        None => message.to_owned(),
    }
}

/// Largest document file read, bytes: scenes with meshes referenced by path and long
/// episodes stay far below it; `/dev/zero` or a wrong file does not fill the memory.
pub const MAX_DOCUMENT_BYTES: u64 = 64 * 1024 * 1024;

/// Reads a document from a file (at most [`MAX_DOCUMENT_BYTES`]).
pub fn load<T: Document>(path: &Path) -> Result<T, DocumentError> {
    use std::io::Read;
    let io = |source| DocumentError::Io {
        path: path.to_path_buf(),
        source,
    };
    let file = std::fs::File::open(path).map_err(io)?;
    let mut bytes = Vec::new();
    file.take(MAX_DOCUMENT_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(io)?;
    if bytes.len() as u64 > MAX_DOCUMENT_BYTES {
        return Err(io(std::io::Error::other(format!(
            "larger than {MAX_DOCUMENT_BYTES} bytes: not a {} document",
            T::KIND
        ))));
    }
    let text = String::from_utf8(bytes)
        .map_err(|e| io(std::io::Error::new(std::io::ErrorKind::InvalidData, e)))?;
    from_json_str(&text, &path.display().to_string())
}

/// Reads a scene file and resolves its relative paths (custom URDFs, meshes) against the
/// file's folder ([`crate::Scene::resolve_paths_against`]).
pub fn load_scene(path: &Path) -> Result<crate::Scene, DocumentError> {
    let mut scene: crate::Scene = load(path)?;
    scene
        .check()
        .map_err(|source| DocumentError::InvalidScene {
            origin: path.display().to_string(),
            source,
        })?;
    if let Some(dir) = path.parent() {
        let dir = if dir.as_os_str().is_empty() {
            Path::new(".")
        } else {
            dir
        };
        scene
            .resolve_paths_against(&std::path::absolute(dir).unwrap_or_else(|_| dir.to_path_buf()));
    }
    Ok(scene)
}

/// Pretty JSON text of a document.
pub fn to_json_string<T: Document>(value: &T) -> Result<String, serde_json::Error> {
    serde_json::to_string_pretty(value).map(|mut s| {
        s.push('\n');
        s
    })
}

/// Saves a document atomically: write a temporary file beside the target, fsync it, rename
/// it over the target, fsync the folder. A crash leaves either the old or the new file,
/// never a partial one. A document that would not load back (serde_json writes NaN as
/// `null`) is refused before anything is written.
pub fn save<T: Document>(path: &Path, value: &T) -> Result<(), DocumentError> {
    let refuse = |message: String| DocumentError::Serialize {
        path: path.to_path_buf(),
        kind: T::KIND,
        message,
    };
    let text = to_json_string(value).map_err(|e| refuse(e.to_string()))?;
    from_json_str::<T>(&text, &path.display().to_string())
        .map_err(|e| refuse(format!("it would not load back: {e}")))?;
    write_atomic(path, text.as_bytes())
}

/// Writes bytes atomically (temporary file, fsync, rename, fsync of the folder).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), DocumentError> {
    let io = |source| DocumentError::Io {
        path: path.to_path_buf(),
        source,
    };
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let name = path
        .file_name()
        .ok_or_else(|| io(std::io::Error::other("not a file path")))?;
    // Unique per process *and* per call: two threads saving the same file never share (and
    // truncate) one temporary file.
    static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let n = NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let tmp = dir.join(format!(
        ".{}.{}.{n}.tmp",
        name.to_string_lossy(),
        std::process::id()
    ));
    let result = (|| {
        let mut file = std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&tmp)?;
        file.write_all(bytes)?;
        file.sync_all()?;
        drop(file);
        std::fs::rename(&tmp, path)?;
        // Make the rename itself durable. Opening a folder fails on some platforms: best effort.
        if let Ok(d) = std::fs::File::open(&dir) {
            let _ = d.sync_all();
        }
        Ok(())
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.map_err(io)
}

/// The current time as RFC 3339 UTC (`2026-12-12T14:05:00Z`), for `created` fields.
pub fn now_rfc3339() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    rfc3339_from_unix(secs)
}

/// Formats Unix seconds as RFC 3339 UTC.
pub fn rfc3339_from_unix(secs: u64) -> String {
    let days = (secs / 86_400) as i64;
    let rem = secs % 86_400;
    // Civil-from-days (H. Hinnant), proleptic Gregorian.
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!(
        "{year:04}-{month:02}-{day:02}T{:02}:{:02}:{:02}Z",
        rem / 3600,
        rem % 3600 / 60,
        rem % 60
    )
}

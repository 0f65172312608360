use std::path::{Path, PathBuf};

/// Where `package://NAME/...` URIs are looked up: a list of folders, each either holding
/// package folders (`DIR/NAME/...`) or being a package folder itself (`DIR` named `NAME`).
#[derive(Debug, Clone, Default)]
pub struct PackagePath {
    dirs: Vec<PathBuf>,
}

impl PackagePath {
    /// An empty search path.
    pub fn new() -> Self {
        Self::default()
    }

    /// The search path from the environment: `ORCESTRA_PACKAGE_PATH`, then `ROS_PACKAGE_PATH`
    /// (both colon-separated lists of folders).
    pub fn from_env() -> Self {
        let mut path = Self::new();
        for var in ["ORCESTRA_PACKAGE_PATH", "ROS_PACKAGE_PATH"] {
            if let Some(value) = std::env::var_os(var) {
                path.dirs
                    .extend(std::env::split_paths(&value).filter(|p| !p.as_os_str().is_empty()));
            }
        }
        path
    }

    /// Adds a folder in front of the search path (a `--package-path` flag wins over the env).
    pub fn with_front(mut self, dir: impl Into<PathBuf>) -> Self {
        self.dirs.insert(0, dir.into());
        self
    }

    /// Adds a folder at the end of the search path.
    pub fn push(&mut self, dir: impl Into<PathBuf>) {
        self.dirs.push(dir.into());
    }

    /// The folders, in search order.
    pub fn dirs(&self) -> &[PathBuf] {
        &self.dirs
    }

    /// Resolves a mesh URI from a URDF in `urdf_dir`: `package://NAME/rest` through the search
    /// path, and also by walking up from `urdf_dir` to a folder named `NAME`; `file://` and
    /// absolute paths as they are; relative paths against `urdf_dir`. Returns the candidate
    /// that exists, or `None`.
    pub fn resolve(&self, uri: &str, urdf_dir: Option<&Path>) -> Option<PathBuf> {
        if let Some(rest) = uri.strip_prefix("package://") {
            let (package, relative) = rest.split_once('/')?;
            for dir in &self.dirs {
                let nested = dir.join(package).join(relative);
                if nested.is_file() {
                    return Some(nested);
                }
                if dir.file_name().is_some_and(|n| n == package) {
                    let own = dir.join(relative);
                    if own.is_file() {
                        return Some(own);
                    }
                }
            }
            // A URDF inside its own package: walk up to the folder named after the package.
            let mut ancestor = urdf_dir;
            while let Some(dir) = ancestor {
                if dir.file_name().is_some_and(|n| n == package) {
                    let own = dir.join(relative);
                    if own.is_file() {
                        return Some(own);
                    }
                }
                ancestor = dir.parent();
            }
            return None;
        }
        let plain = uri.strip_prefix("file://").unwrap_or(uri);
        let path = Path::new(plain);
        let candidate = if path.is_absolute() {
            path.to_path_buf()
        } else {
            urdf_dir.map_or_else(|| path.to_path_buf(), |d| d.join(path))
        };
        candidate.is_file().then_some(candidate)
    }
}

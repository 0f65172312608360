//! Writing an export so that nothing half-written is left behind: every text file is staged
//! as a temporary sibling (written and fsynced) before any is renamed into place, bags are
//! written atomically folder by folder, and a failure removes what was staged.

use std::io::Write;
use std::path::{Path, PathBuf};

use crate::{Export, ExportError, ExportFile};

/// The stem (the program's file name without extension) and the folder of an output path
/// `out`; `None` when it names no file.
pub fn stem_and_dir(out: &Path) -> Option<(String, PathBuf)> {
    let stem = out
        .file_stem()?
        .to_str()
        .filter(|s| !s.is_empty())?
        .to_owned();
    let dir = match out.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    Some((stem, dir))
}

/// Writes `export`'s files into `dir` (which must exist); their paths.
pub fn write_export(dir: &Path, export: &Export) -> Result<Vec<PathBuf>, ExportError> {
    let mut staged: Vec<(PathBuf, PathBuf)> = Vec::new();
    let unstage = |staged: &[(PathBuf, PathBuf)]| {
        for (tmp, _) in staged {
            let _ = std::fs::remove_file(tmp);
        }
    };
    for file in &export.files {
        if let ExportFile::Text { name, text } = file {
            let path = dir.join(name);
            let tmp = dir.join(format!(".{name}.{}.export-tmp", std::process::id()));
            if let Err(source) = stage(&tmp, text.as_bytes()) {
                let _ = std::fs::remove_file(&tmp);
                unstage(&staged);
                return Err(ExportError::Write { path, source });
            }
            staged.push((tmp, path));
        }
    }
    let mut written = Vec::new();
    for file in &export.files {
        if let ExportFile::Bag {
            name,
            topic,
            type_name,
            definition,
            messages,
        } = file
        {
            let path = dir.join(name);
            if let Err(e) = crate::ros::write_rosbag2(&path, topic, type_name, definition, messages)
            {
                unstage(&staged);
                return Err(e.into());
            }
            written.push(path);
        }
    }
    // The main file (first) last: a controller that picks up the main file finds its
    // companions (a KRL .dat, a pendant variant) already in place.
    staged.reverse();
    for (i, (tmp, path)) in staged.iter().enumerate() {
        if let Err(source) = std::fs::rename(tmp, path) {
            unstage(&staged[i..]);
            return Err(ExportError::Write {
                path: path.clone(),
                source,
            });
        }
        written.push(path.clone());
    }
    if let Ok(d) = std::fs::File::open(dir) {
        let _ = d.sync_all();
    }
    Ok(written)
}

fn stage(tmp: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let mut f = std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(tmp)?;
    f.write_all(bytes)?;
    f.sync_all()
}

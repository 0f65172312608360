//! Mesh files (STL, OBJ, COLLADA) through the `mesh-loader` crate, loaded once per process
//! and shared: the renderer draws them, the collision model takes their convex hulls.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, OnceLock};

/// Why a mesh file could not be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("mesh {path}: {reason}")]
pub struct MeshError {
    /// The file.
    pub path: PathBuf,
    /// What went wrong.
    pub reason: String,
}

/// One part of a mesh file (a COLLADA geometry, an OBJ group), in file units, z up.
#[derive(Debug, Clone, PartialEq)]
pub struct MeshPart {
    /// Vertex positions.
    pub positions: Vec<[f32; 3]>,
    /// Per-vertex normals, when the file gives a complete set of finite ones.
    pub normals: Option<Vec<[f32; 3]>>,
    /// Triangle list (indices into `positions`, all in range).
    pub indices: Vec<u32>,
    /// Diffuse colour from the file, sRGB RGBA, when it names one.
    pub color: Option<[f32; 4]>,
}

/// A loaded mesh file: its parts (at least one, none empty).
#[derive(Debug, Clone, PartialEq)]
pub struct MeshData {
    /// The file.
    pub path: PathBuf,
    /// Its parts.
    pub parts: Vec<MeshPart>,
}

impl MeshData {
    /// Every vertex of every part, in file units.
    pub fn vertices(&self) -> impl Iterator<Item = [f32; 3]> + '_ {
        self.parts.iter().flat_map(|p| p.positions.iter().copied())
    }
}

type Cache = Mutex<HashMap<PathBuf, Result<Arc<MeshData>, MeshError>>>;

/// The mesh at `path` (STL, OBJ or DAE), read on first use and shared afterwards; a failure
/// is remembered too, so a bad file is read (and reported) once.
pub fn load_mesh(path: &Path) -> Result<Arc<MeshData>, MeshError> {
    static CACHE: OnceLock<Cache> = OnceLock::new();
    let cache = CACHE.get_or_init(Cache::default);
    if let Some(hit) = cache.lock().ok().and_then(|c| c.get(path).cloned()) {
        return hit;
    }
    let loaded = read_mesh_file(path).map(Arc::new);
    if let Ok(mut c) = cache.lock() {
        c.insert(path.to_path_buf(), loaded.clone());
    }
    loaded
}

fn read_mesh_file(path: &Path) -> Result<MeshData, MeshError> {
    let fail = |reason: String| MeshError {
        path: path.to_path_buf(),
        reason,
    };
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .unwrap_or_default();
    if !matches!(ext.as_str(), "stl" | "obj" | "dae") {
        return Err(fail(format!(
            "unsupported mesh format `.{ext}` (STL, OBJ and DAE are)"
        )));
    }
    let bytes = std::fs::read(path).map_err(|e| fail(e.to_string()))?;
    // COLLADA's <up_axis> is not applied by mesh-loader; ROS meshes are Z_UP, a Y_UP file
    // is turned so its y becomes z.
    let y_up = ext == "dae" && {
        let head = &bytes[..bytes.len().min(4096)];
        String::from_utf8_lossy(head).contains("<up_axis>Y_UP</up_axis>")
    };
    let scene = mesh_loader::Loader::default()
        .load_from_slice(&bytes, path)
        .map_err(|e| fail(e.to_string()))?;
    let colors: Vec<Option<[f32; 4]>> = scene.materials.iter().map(|m| m.color.diffuse).collect();
    let per_mesh_colors = colors.len() == scene.meshes.len();
    let parts: Vec<MeshPart> = scene
        .meshes
        .iter()
        .enumerate()
        .filter_map(|(i, m)| {
            let color = if per_mesh_colors { colors[i] } else { None };
            part(&m.vertices, &m.normals, &m.faces, y_up, color)
        })
        .collect();
    if parts.is_empty() {
        return Err(fail("the file holds no triangles".into()));
    }
    tracing::debug!(path = %path.display(), parts = parts.len(), "mesh loaded");
    Ok(MeshData {
        path: path.to_path_buf(),
        parts,
    })
}

fn part(
    positions: &[[f32; 3]],
    normals: &[[f32; 3]],
    faces: &[[u32; 3]],
    y_up: bool,
    color: Option<[f32; 4]>,
) -> Option<MeshPart> {
    let n = positions.len();
    let indices: Vec<u32> = faces
        .iter()
        .filter(|f| f.iter().all(|&i| (i as usize) < n))
        .flat_map(|f| f.iter().copied())
        .collect();
    if indices.is_empty() || positions.iter().flatten().any(|v| !v.is_finite()) {
        return None;
    }
    let turn = |p: [f32; 3]| if y_up { [p[0], -p[2], p[1]] } else { p };
    let normals_ok = normals.len() == n && normals.iter().flatten().all(|v| v.is_finite());
    Some(MeshPart {
        positions: positions.iter().copied().map(turn).collect(),
        normals: normals_ok.then(|| normals.iter().copied().map(turn).collect()),
        indices,
        color,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ascii_stl_loads_and_missing_or_bad_files_are_errors() {
        let dir = std::env::temp_dir().join(format!("orcestra-model-mesh-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let stl = dir.join("tri.stl");
        std::fs::write(
            &stl,
            "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n",
        )
        .unwrap();
        let m = load_mesh(&stl).unwrap();
        assert_eq!(m.parts.len(), 1);
        assert_eq!(m.parts[0].indices.len(), 3);
        assert!(Arc::ptr_eq(&m, &load_mesh(&stl).unwrap()), "cached");
        assert!(load_mesh(&dir.join("absent.stl")).is_err());
        let bad = dir.join("bad.ply");
        std::fs::write(&bad, "ply").unwrap();
        let err = load_mesh(&bad).unwrap_err();
        assert!(err.reason.contains("unsupported"), "{err}");
        let _ = std::fs::remove_dir_all(&dir);
    }
}

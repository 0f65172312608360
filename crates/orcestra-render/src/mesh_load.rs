//! Mesh files (STL, OBJ, COLLADA) through the `mesh-loader` crate, cached by path.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use crate::RenderError;
use crate::mesh::{CpuMesh, Vertex, compute_normals};

/// One part of a mesh file, with the colour its file gives it (COLLADA materials).
#[derive(Debug, Clone)]
pub struct MeshPart {
    /// The triangles.
    pub mesh: Arc<CpuMesh>,
    /// Diffuse colour from the file, sRGB RGBA, when it names one.
    pub color: Option<[f32; 4]>,
}

/// A loaded mesh file: its parts.
#[derive(Debug, Clone)]
pub struct LoadedMesh {
    /// The file.
    pub path: PathBuf,
    /// Its parts (at least one, none empty).
    pub parts: Vec<MeshPart>,
}

/// Loads mesh files once and hands out shared copies; failures are remembered too, so a bad
/// file is reported once.
#[derive(Debug, Default)]
pub struct MeshLibrary {
    cache: HashMap<PathBuf, Result<Arc<LoadedMesh>, String>>,
}

impl MeshLibrary {
    /// An empty library.
    pub fn new() -> Self {
        Self::default()
    }

    /// The mesh at `path` (STL, OBJ or DAE), loaded on first use.
    pub fn get(&mut self, path: &Path) -> Result<Arc<LoadedMesh>, RenderError> {
        let entry = self
            .cache
            .entry(path.to_path_buf())
            .or_insert_with(|| load_mesh_file(path).map(Arc::new));
        entry.clone().map_err(|message| RenderError::Mesh {
            path: path.to_path_buf(),
            message,
        })
    }

    /// Number of files tried so far (loaded or failed).
    pub fn len(&self) -> usize {
        self.cache.len()
    }

    /// Whether no file was tried yet.
    pub fn is_empty(&self) -> bool {
        self.cache.is_empty()
    }
}

fn load_mesh_file(path: &Path) -> Result<LoadedMesh, String> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .unwrap_or_default();
    if !matches!(ext.as_str(), "stl" | "obj" | "dae") {
        return Err(format!(
            "unsupported mesh format `.{ext}` (STL, OBJ and DAE are)"
        ));
    }
    let bytes = std::fs::read(path).map_err(|e| e.to_string())?;
    // COLLADA's <up_axis> is not applied by mesh-loader; ROS meshes are Z_UP, a Y_UP file
    // is turned so its y becomes z.
    let y_up = ext == "dae" && {
        let head = &bytes[..bytes.len().min(4096)];
        String::from_utf8_lossy(head).contains("<up_axis>Y_UP</up_axis>")
    };
    let loader = mesh_loader::Loader::default();
    let scene = loader
        .load_from_slice(&bytes, path)
        .map_err(|e| e.to_string())?;
    let colors: Vec<Option<[f32; 4]>> = scene.materials.iter().map(|m| m.color.diffuse).collect();
    let per_mesh_colors = colors.len() == scene.meshes.len();
    let mut parts = Vec::new();
    for (i, m) in scene.meshes.iter().enumerate() {
        let name = format!("{}#{i}", path.display());
        if let Some(mesh) = convert(&name, &m.vertices, &m.normals, &m.faces, y_up) {
            parts.push(MeshPart {
                mesh: Arc::new(mesh),
                color: if per_mesh_colors { colors[i] } else { None },
            });
        }
    }
    if parts.is_empty() {
        return Err("the file holds no triangles".into());
    }
    tracing::debug!(path = %path.display(), parts = parts.len(), "mesh loaded");
    Ok(LoadedMesh {
        path: path.to_path_buf(),
        parts,
    })
}

fn convert(
    name: &str,
    positions: &[[f32; 3]],
    normals: &[[f32; 3]],
    faces: &[[u32; 3]],
    y_up: bool,
) -> Option<CpuMesh> {
    let n = positions.len();
    let indices: Vec<u32> = faces
        .iter()
        .filter(|f| f.iter().all(|&i| (i as usize) < n))
        .flat_map(|f| f.iter().copied())
        .collect();
    if indices.is_empty() || positions.iter().flatten().any(|v| !v.is_finite()) {
        return None;
    }
    let normals_ok = normals.len() == n && normals.iter().flatten().all(|v| v.is_finite());
    let normals = if normals_ok {
        normals.to_vec()
    } else {
        compute_normals(positions, &indices)
    };
    let turn = |p: [f32; 3]| if y_up { [p[0], -p[2], p[1]] } else { p };
    let vertices = positions
        .iter()
        .zip(&normals)
        .map(|(&p, &nn)| Vertex {
            position: turn(p),
            normal: turn(nn),
        })
        .collect();
    Some(CpuMesh::new(name, vertices, indices))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ascii_stl_loads_and_missing_or_bad_files_are_errors() {
        let dir = std::env::temp_dir().join(format!("orcestra-render-mesh-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let stl = dir.join("tri.stl");
        std::fs::write(
            &stl,
            "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n",
        )
        .unwrap();
        let mut lib = MeshLibrary::new();
        let m = lib.get(&stl).unwrap();
        assert_eq!(m.parts.len(), 1);
        assert_eq!(m.parts[0].mesh.triangle_count(), 1);
        assert!(lib.get(&dir.join("absent.stl")).is_err());
        let bad = dir.join("bad.ply");
        std::fs::write(&bad, "ply").unwrap();
        assert!(lib.get(&bad).is_err());
        let _ = std::fs::remove_dir_all(&dir);
    }
}

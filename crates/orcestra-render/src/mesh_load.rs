//! Mesh files (STL, OBJ, COLLADA) as drawable meshes: read by the robot model's mesh loader
//! (`orcestra_robot_model::load_mesh`, the same geometry the collision model hulls),
//! turned into GPU-ready meshes once per path.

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
    cache: HashMap<PathBuf, Result<Arc<LoadedMesh>, orcestra_robot_model::MeshError>>,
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
        entry.clone().map_err(|e| RenderError::Mesh {
            path: path.to_path_buf(),
            message: e.reason,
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

fn load_mesh_file(path: &Path) -> Result<LoadedMesh, orcestra_robot_model::MeshError> {
    let data = orcestra_robot_model::load_mesh(path)?;
    let parts = data
        .parts
        .iter()
        .enumerate()
        .map(|(i, part)| {
            let normals = part
                .normals
                .clone()
                .unwrap_or_else(|| compute_normals(&part.positions, &part.indices));
            let vertices = part
                .positions
                .iter()
                .zip(&normals)
                .map(|(&position, &normal)| Vertex { position, normal })
                .collect();
            let name = format!("{}#{i}", path.display());
            MeshPart {
                mesh: Arc::new(CpuMesh::new(name, vertices, part.indices.clone())),
                color: part.color,
            }
        })
        .collect();
    Ok(LoadedMesh {
        path: path.to_path_buf(),
        parts,
    })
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

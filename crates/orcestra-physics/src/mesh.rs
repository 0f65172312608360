//! Vertices of collision meshes (STL binary/ASCII, OBJ) for convex-hull colliders of custom
//! URDFs. COLLADA and other formats are not read: such a shape is left out with a warning.

use std::path::Path;

use nalgebra::Vector3;

/// Why a mesh could not be read.
#[derive(Debug, thiserror::Error)]
pub enum MeshError {
    /// The file could not be read.
    #[error("cannot read mesh {0}: {1}")]
    Io(String, std::io::Error),
    /// The format is not STL or OBJ, or the file is malformed.
    #[error("mesh {0}: {1}")]
    Format(String, &'static str),
}

/// All vertices of an STL or OBJ file, in file units.
pub fn load_vertices(path: &Path) -> Result<Vec<Vector3<f64>>, MeshError> {
    let name = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|e| MeshError::Io(name.clone(), e))?;
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    let points = match ext.as_deref() {
        Some("stl") => stl_vertices(&bytes).ok_or(MeshError::Format(name.clone(), "bad STL"))?,
        Some("obj") => obj_vertices(&String::from_utf8_lossy(&bytes)),
        _ => return Err(MeshError::Format(name, "only STL and OBJ meshes are read")),
    };
    let points: Vec<_> = points
        .into_iter()
        .filter(|p| p.iter().all(|v| v.is_finite()))
        .collect();
    if points.len() < 4 {
        return Err(MeshError::Format(name, "fewer than 4 finite vertices"));
    }
    Ok(points)
}

fn stl_vertices(bytes: &[u8]) -> Option<Vec<Vector3<f64>>> {
    if bytes.len() >= 84 {
        let n = u32::from_le_bytes(bytes[80..84].try_into().ok()?) as usize;
        if bytes.len() == 84 + 50 * n {
            let mut out = Vec::with_capacity(3 * n);
            for t in 0..n {
                let base = 84 + 50 * t + 12;
                for v in 0..3 {
                    let at = |k: usize| {
                        let o = base + 12 * v + 4 * k;
                        f32::from_le_bytes([bytes[o], bytes[o + 1], bytes[o + 2], bytes[o + 3]])
                            as f64
                    };
                    out.push(Vector3::new(at(0), at(1), at(2)));
                }
            }
            return Some(out);
        }
    }
    let text = std::str::from_utf8(bytes).ok()?;
    Some(
        text.lines()
            .filter_map(|l| l.trim().strip_prefix("vertex"))
            .filter_map(parse3)
            .collect(),
    )
}

fn obj_vertices(text: &str) -> Vec<Vector3<f64>> {
    text.lines()
        .filter_map(|l| l.trim().strip_prefix("v "))
        .filter_map(parse3)
        .collect()
}

fn parse3(s: &str) -> Option<Vector3<f64>> {
    let mut it = s.split_whitespace().map(|t| t.parse::<f64>());
    Some(Vector3::new(
        it.next()?.ok()?,
        it.next()?.ok()?,
        it.next()?.ok()?,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ascii_stl_and_obj_vertices() {
        let stl = b"solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n";
        assert_eq!(stl_vertices(stl).map(|v| v.len()), Some(3));
        assert_eq!(obj_vertices("v 0 0 0\nv 1 2 3\nf 1 2 3\n").len(), 2);
    }
}

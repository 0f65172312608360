//! CPU-side triangle meshes: the built-in unit primitives and meshes loaded from files.

use std::sync::atomic::{AtomicU64, Ordering};

use bytemuck::{Pod, Zeroable};

/// One mesh vertex: position and normal in the mesh frame.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct Vertex {
    /// Position, m (mesh frame).
    pub position: [f32; 3],
    /// Unit normal (mesh frame).
    pub normal: [f32; 3],
}

/// Unique id of a [`CpuMesh`], the renderer's key for its GPU buffers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct MeshId(pub u64);

static NEXT_MESH_ID: AtomicU64 = AtomicU64::new(1);

/// An indexed triangle mesh in CPU memory.
#[derive(Debug, Clone, PartialEq)]
pub struct CpuMesh {
    /// Unique id (fresh for every mesh built).
    pub id: MeshId,
    /// Where it came from (file name or primitive name).
    pub name: String,
    /// Vertices.
    pub vertices: Vec<Vertex>,
    /// Triangle list, counter-clockwise seen from outside.
    pub indices: Vec<u32>,
}

impl CpuMesh {
    /// A mesh with a fresh id.
    pub fn new(name: impl Into<String>, vertices: Vec<Vertex>, indices: Vec<u32>) -> Self {
        CpuMesh {
            id: MeshId(NEXT_MESH_ID.fetch_add(1, Ordering::Relaxed)),
            name: name.into(),
            vertices,
            indices,
        }
    }

    /// Number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }
}

/// The built-in unit primitives every renderer has on the GPU from the start.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Primitive {
    /// Cube spanning −1..1 on every axis (scale by the half extents).
    Cube,
    /// Cylinder of radius 1 along z from −1 to 1 (scale by radius, radius, half length).
    Cylinder,
    /// Sphere of radius 1, smooth.
    Sphere,
    /// Sphere of radius 1, few triangles (for clouds of many small markers).
    CoarseSphere,
    /// Cone of radius 1 at z = 0 with its apex at z = 1.
    Cone,
}

impl Primitive {
    /// All primitives, in upload order.
    pub const ALL: [Primitive; 5] = [
        Primitive::Cube,
        Primitive::Cylinder,
        Primitive::Sphere,
        Primitive::CoarseSphere,
        Primitive::Cone,
    ];

    /// Builds the primitive's mesh.
    pub fn mesh(self) -> CpuMesh {
        match self {
            Primitive::Cube => cube(),
            Primitive::Cylinder => cylinder(32),
            Primitive::Sphere => uv_sphere(32, 16),
            Primitive::CoarseSphere => uv_sphere(10, 6),
            Primitive::Cone => cone(24),
        }
    }
}

fn cube() -> CpuMesh {
    let mut vertices = Vec::with_capacity(24);
    let mut indices = Vec::with_capacity(36);
    // (normal axis, sign): each face as 4 vertices, CCW seen from outside.
    for axis in 0..3 {
        for sign in [1.0f32, -1.0] {
            let mut n = [0.0; 3];
            n[axis] = sign;
            let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
            let base = vertices.len() as u32;
            for (a, b) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
                let mut p = [0.0; 3];
                p[axis] = sign;
                p[u] = a;
                p[v] = b * sign;
                vertices.push(Vertex {
                    position: p,
                    normal: n,
                });
            }
            indices.extend_from_slice(&[base, base + 1, base + 2, base, base + 2, base + 3]);
        }
    }
    CpuMesh::new("cube", vertices, indices)
}

fn cylinder(segments: u32) -> CpuMesh {
    let mut vertices = Vec::new();
    let mut indices = Vec::new();
    let ring = |i: u32| {
        let a = i as f32 / segments as f32 * std::f32::consts::TAU;
        (a.cos(), a.sin())
    };
    // Side.
    for i in 0..=segments {
        let (c, s) = ring(i);
        vertices.push(Vertex {
            position: [c, s, -1.0],
            normal: [c, s, 0.0],
        });
        vertices.push(Vertex {
            position: [c, s, 1.0],
            normal: [c, s, 0.0],
        });
    }
    for i in 0..segments {
        let (a, b, c, d) = (2 * i, 2 * i + 1, 2 * i + 2, 2 * i + 3);
        indices.extend_from_slice(&[a, c, d, a, d, b]);
    }
    // Caps.
    for (z, nz) in [(1.0f32, 1.0f32), (-1.0, -1.0)] {
        let centre = vertices.len() as u32;
        vertices.push(Vertex {
            position: [0.0, 0.0, z],
            normal: [0.0, 0.0, nz],
        });
        for i in 0..=segments {
            let (c, s) = ring(i);
            vertices.push(Vertex {
                position: [c, s, z],
                normal: [0.0, 0.0, nz],
            });
        }
        for i in 0..segments {
            let (a, b) = (centre + 1 + i, centre + 2 + i);
            if nz > 0.0 {
                indices.extend_from_slice(&[centre, a, b]);
            } else {
                indices.extend_from_slice(&[centre, b, a]);
            }
        }
    }
    CpuMesh::new("cylinder", vertices, indices)
}

fn uv_sphere(segments: u32, rings: u32) -> CpuMesh {
    let mut vertices = Vec::new();
    let mut indices = Vec::new();
    for r in 0..=rings {
        let theta = r as f32 / rings as f32 * std::f32::consts::PI;
        // Exact poles (sin π is not 0 in f32).
        let (st, ct) = match r {
            0 => (0.0, 1.0),
            r if r == rings => (0.0, -1.0),
            _ => theta.sin_cos(),
        };
        for s in 0..=segments {
            let phi = s as f32 / segments as f32 * std::f32::consts::TAU;
            let (sp, cp) = phi.sin_cos();
            let n = [st * cp, st * sp, ct];
            vertices.push(Vertex {
                position: n,
                normal: n,
            });
        }
    }
    let row = segments + 1;
    for r in 0..rings {
        for s in 0..segments {
            let a = r * row + s;
            let b = a + row;
            indices.extend_from_slice(&[a, b, a + 1, a + 1, b, b + 1]);
        }
    }
    CpuMesh::new("sphere", vertices, indices)
}

fn cone(segments: u32) -> CpuMesh {
    let mut vertices = Vec::new();
    let mut indices = Vec::new();
    let slope = std::f32::consts::FRAC_1_SQRT_2;
    for i in 0..segments {
        let a0 = i as f32 / segments as f32 * std::f32::consts::TAU;
        let a1 = (i + 1) as f32 / segments as f32 * std::f32::consts::TAU;
        let am = 0.5 * (a0 + a1);
        let base = vertices.len() as u32;
        for (p, a) in [
            ([a0.cos(), a0.sin(), 0.0], a0),
            ([a1.cos(), a1.sin(), 0.0], a1),
            ([0.0, 0.0, 1.0], am),
        ] {
            vertices.push(Vertex {
                position: p,
                normal: [a.cos() * slope, a.sin() * slope, slope],
            });
        }
        indices.extend_from_slice(&[base, base + 1, base + 2]);
    }
    let centre = vertices.len() as u32;
    vertices.push(Vertex {
        position: [0.0, 0.0, 0.0],
        normal: [0.0, 0.0, -1.0],
    });
    for i in 0..=segments {
        let a = i as f32 / segments as f32 * std::f32::consts::TAU;
        vertices.push(Vertex {
            position: [a.cos(), a.sin(), 0.0],
            normal: [0.0, 0.0, -1.0],
        });
    }
    for i in 0..segments {
        indices.extend_from_slice(&[centre, centre + 2 + i, centre + 1 + i]);
    }
    CpuMesh::new("cone", vertices, indices)
}

/// Per-vertex normals from triangle faces (area-weighted), for meshes that carry none.
pub fn compute_normals(positions: &[[f32; 3]], indices: &[u32]) -> Vec<[f32; 3]> {
    let mut normals = vec![[0.0f32; 3]; positions.len()];
    for tri in indices.chunks_exact(3) {
        let [a, b, c] = [tri[0] as usize, tri[1] as usize, tri[2] as usize];
        if a >= positions.len() || b >= positions.len() || c >= positions.len() {
            continue;
        }
        let (pa, pb, pc) = (positions[a], positions[b], positions[c]);
        let u = [pb[0] - pa[0], pb[1] - pa[1], pb[2] - pa[2]];
        let v = [pc[0] - pa[0], pc[1] - pa[1], pc[2] - pa[2]];
        let n = [
            u[1] * v[2] - u[2] * v[1],
            u[2] * v[0] - u[0] * v[2],
            u[0] * v[1] - u[1] * v[0],
        ];
        for i in [a, b, c] {
            for k in 0..3 {
                normals[i][k] += n[k];
            }
        }
    }
    for n in &mut normals {
        let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        *n = if len > 1e-20 {
            [n[0] / len, n[1] / len, n[2] / len]
        } else {
            [0.0, 0.0, 1.0]
        };
    }
    normals
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn primitives_are_closed_and_outward() {
        for p in Primitive::ALL {
            let m = p.mesh();
            assert!(m.indices.len() % 3 == 0 && !m.indices.is_empty(), "{p:?}");
            assert!(m.indices.iter().all(|&i| (i as usize) < m.vertices.len()));
            // Outward winding: the triangle normal points away from the centre.
            let centre = if p == Primitive::Cone {
                [0.0, 0.0, 0.3]
            } else {
                [0.0; 3]
            };
            let mut outward = 0;
            for tri in m.indices.chunks_exact(3) {
                let [a, b, c] = [0, 1, 2].map(|k| m.vertices[tri[k] as usize].position);
                let u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
                let v = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
                let n = [
                    u[1] * v[2] - u[2] * v[1],
                    u[2] * v[0] - u[0] * v[2],
                    u[0] * v[1] - u[1] * v[0],
                ];
                let mid = [0, 1, 2].map(|k| (a[k] + b[k] + c[k]) / 3.0 - centre[k]);
                let dot = n[0] * mid[0] + n[1] * mid[1] + n[2] * mid[2];
                let area = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
                if area < 1e-9 || dot > 0.0 {
                    outward += 1;
                }
            }
            assert_eq!(outward, m.indices.len() / 3, "{p:?} has inward triangles");
        }
    }
}

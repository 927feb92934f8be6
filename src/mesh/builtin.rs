//! Built-in meshes: `sphere`, `plane` and `cube`, for scenes that need no file.
//!
//! Their normals are exact, not computed, but [`NormalSource`] has no variant for that; each
//! says the crease angle whose computed normals they are: 180° for the smooth sphere (the limit
//! of its area-weighted average) and the flat plane, 0° for the cube's split faces. Each is one
//! [`MaterialGroup`] with no material, counter-clockwise seen from outside.

use std::f32::consts::{PI, TAU};

use glam::Vec3;

use super::normals::Vertices;
use super::{MaterialGroup, Mesh, NormalSource};

/// The names [`builtin`] knows.
pub const BUILTIN_NAMES: [&str; 3] = ["sphere", "plane", "cube"];

/// Sphere resolution: vertices around each ring, and bands from pole to pole.
const SPHERE_SEGMENTS: u32 = 64;
const SPHERE_RINGS: u32 = 32;

/// The built-in mesh called `name`, if there is one.
pub fn builtin(name: &str) -> Option<Mesh> {
    let (vertices, crease_angle_degrees) = match name {
        "sphere" => (sphere(), 180.0),
        "plane" => (plane(), 180.0),
        "cube" => (cube(), 0.0),
        _ => return None,
    };
    Some(Mesh {
        name: name.to_string(),
        groups: vec![MaterialGroup { first: 0, count: vertices.indices.len() as u32, material: None }],
        positions: vertices.positions,
        normals: vertices.normals,
        colors: None,
        indices: vertices.indices,
        materials: Vec::new(),
        normal_source: NormalSource::Computed { crease_angle_degrees },
    })
}

/// UV sphere of radius 1 about the origin, poles on ±y, normal = position. One vertex at each
/// pole, joined to the first and last ring by triangles, so no triangle is degenerate.
fn sphere() -> Vertices {
    let (segments, rings) = (SPHERE_SEGMENTS, SPHERE_RINGS);
    let mut positions = vec![Vec3::Y];
    for ring in 1..rings {
        let theta = PI * ring as f32 / rings as f32;
        for s in 0..segments {
            let phi = TAU * s as f32 / segments as f32;
            let p = Vec3::new(theta.sin() * phi.sin(), theta.cos(), theta.sin() * phi.cos());
            positions.push(p.normalize());
        }
    }
    positions.push(Vec3::NEG_Y);
    let (north, south) = (0, positions.len() as u32 - 1);
    // Vertex `s` (wrapping) of ring 1..rings.
    let at = |ring: u32, s: u32| 1 + (ring - 1) * segments + s % segments;
    let mut indices = Vec::with_capacity((6 * segments * (rings - 1)) as usize);
    for s in 0..segments {
        indices.extend([north, at(1, s), at(1, s + 1)]);
        for ring in 1..rings - 1 {
            let (a, b, c, d) = (at(ring, s), at(ring + 1, s), at(ring + 1, s + 1), at(ring, s + 1));
            indices.extend([a, b, c, a, c, d]);
        }
        indices.extend([at(rings - 1, s), south, at(rings - 1, s + 1)]);
    }
    Vertices { normals: positions.clone(), positions, indices }
}

/// The square [-1,1]² in the xy plane, facing +z: two large triangles.
fn plane() -> Vertices {
    Vertices {
        positions: vec![
            Vec3::new(-1.0, -1.0, 0.0),
            Vec3::new(1.0, -1.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(-1.0, 1.0, 0.0),
        ],
        normals: vec![Vec3::Z; 4],
        indices: vec![0, 1, 2, 0, 2, 3],
    }
}

/// The cube [-1,1]³: four vertices per face, with the face's normal.
fn cube() -> Vertices {
    // Each face as (normal n, u, v) with u × v = n, so that n − u − v, n + u − v, n + u + v,
    // n − u + v run counter-clockwise seen from outside.
    let faces = [
        (Vec3::X, Vec3::Y, Vec3::Z),
        (Vec3::NEG_X, Vec3::Z, Vec3::Y),
        (Vec3::Y, Vec3::Z, Vec3::X),
        (Vec3::NEG_Y, Vec3::X, Vec3::Z),
        (Vec3::Z, Vec3::X, Vec3::Y),
        (Vec3::NEG_Z, Vec3::Y, Vec3::X),
    ];
    let mut out = Vertices { positions: Vec::new(), normals: Vec::new(), indices: Vec::new() };
    for (n, u, v) in faces {
        let first = out.positions.len() as u32;
        out.positions.extend([n - u - v, n + u - v, n + u + v, n - u + v]);
        out.normals.extend([n; 4]);
        out.indices.extend([0, 1, 2, 0, 2, 3].map(|i| first + i));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::normals::face_normal;

    fn all() -> impl Iterator<Item = Mesh> {
        BUILTIN_NAMES.iter().map(|name| builtin(name).unwrap())
    }

    #[test]
    fn every_name_builds_a_valid_mesh_and_others_do_not() {
        for mesh in all() {
            mesh.check().unwrap_or_else(|e| panic!("{}: {e}", mesh.name));
            assert!(BUILTIN_NAMES.contains(&mesh.name.as_str()));
            assert!(mesh.materials.is_empty() && mesh.groups.len() == 1 && mesh.groups[0].material.is_none());
        }
        assert!(builtin("teapot").is_none());
    }

    #[test]
    fn triangles_are_counter_clockwise_from_outside() {
        for mesh in all() {
            for t in mesh.indices.chunks(3) {
                let [a, b, c] = [0, 1, 2].map(|k| t[k] as usize);
                let geometric = face_normal(mesh.positions[a], mesh.positions[b], mesh.positions[c]);
                assert!(geometric.length() > 0.0, "{}: degenerate triangle {t:?}", mesh.name);
                for i in [a, b, c] {
                    assert!(
                        geometric.dot(mesh.normals[i]) > 0.0,
                        "{}: triangle {t:?} faces inwards",
                        mesh.name
                    );
                }
            }
        }
    }

    #[test]
    fn sphere_is_unit_with_normals_equal_to_positions() {
        // Rounding of sin/cos and of normalize.
        const UNIT_TOLERANCE: f32 = 1e-6;
        let sphere = builtin("sphere").unwrap();
        assert_eq!(sphere.positions.len() as u32, 2 + (SPHERE_RINGS - 1) * SPHERE_SEGMENTS);
        assert_eq!(sphere.triangle_count() as u32, 2 * SPHERE_SEGMENTS * (SPHERE_RINGS - 1));
        assert_eq!(sphere.normals, sphere.positions);
        assert!(sphere.positions.iter().all(|p| (p.length() - 1.0).abs() < UNIT_TOLERANCE));
        assert!(sphere.bounding_sphere().0.length() < UNIT_TOLERANCE);
    }

    #[test]
    fn plane_is_two_triangles_facing_plus_z() {
        let plane = builtin("plane").unwrap();
        assert_eq!(plane.triangle_count(), 2);
        assert!(plane.normals.iter().all(|&n| n == Vec3::Z));
        assert!(plane.positions.iter().all(|p| p.z == 0.0 && p.abs().max_element() == 1.0));
    }

    #[test]
    fn cube_has_four_vertices_per_face() {
        let cube = builtin("cube").unwrap();
        assert_eq!((cube.positions.len(), cube.triangle_count()), (24, 12));
        assert!(cube.positions.iter().all(|p| p.abs() == Vec3::ONE));
        for (p, n) in cube.positions.iter().zip(&cube.normals) {
            assert_eq!(p.dot(*n), 1.0, "{p} is not on the face with normal {n}");
        }
    }
}

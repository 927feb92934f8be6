//! Merging equal positions ("welding"), for files that store one surface as separate
//! vertices: STL (no shared vertices at all), or an OBJ made of patches that meet at seams
//! (the teapot). Only bit-equal positions merge (`-0.0` counts as `0.0`), never near ones:
//! vkshade does not guess a tolerance, and a mesh whose patches do not meet exactly stays
//! split there.

use std::collections::HashMap;

use glam::Vec3;

/// Positions after merging: each distinct position once, in order of first appearance, and
/// for every input position the index of its merged one.
#[derive(Debug, Clone, PartialEq)]
pub struct Welded {
    /// Each distinct position once (bit-equal, `-0 == +0`), in order of first appearance.
    pub positions: Vec<Vec3>,
    /// `merged[i]` is the index in [`Welded::positions`] of input position `i`.
    pub merged: Vec<u32>,
}

impl Welded {
    /// `triangles` (indexing the input positions) re-indexed to the merged positions.
    pub fn triangles(&self, triangles: &[[u32; 3]]) -> Vec<[u32; 3]> {
        triangles.iter().map(|t| t.map(|i| self.merged[i as usize])).collect()
    }
}

/// The bits of `v`'s components, `-0.0` taken as `0.0`: a hash key under which two vectors
/// without NaN are one exactly where `==` says they are equal.
pub(crate) fn bits(v: Vec3) -> [u32; 3] {
    v.to_array().map(|c| if c == 0.0 { 0 } else { c.to_bits() })
}

/// Merges bit-equal positions (`-0.0` and `0.0` are one).
pub fn weld(positions: &[Vec3]) -> Welded {
    let mut first: HashMap<[u32; 3], u32> = HashMap::with_capacity(positions.len());
    let mut out = Welded { positions: Vec::new(), merged: Vec::with_capacity(positions.len()) };
    for &p in positions {
        let next = out.positions.len() as u32;
        let index = *first.entry(bits(p)).or_insert(next);
        if index == next {
            out.positions.push(p);
        }
        out.merged.push(index);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equal_positions_merge_in_order_of_first_appearance() {
        let p = [Vec3::X, Vec3::Y, Vec3::X, Vec3::new(-0.0, 1.0, 0.0), Vec3::Z];
        let w = weld(&p);
        assert_eq!(w.positions, [Vec3::X, Vec3::Y, Vec3::Z]);
        assert_eq!(w.merged, [0, 1, 0, 1, 2]);
        assert_eq!(w.triangles(&[[0, 3, 4], [2, 1, 4]]), [[0, 1, 2], [0, 1, 2]]);
    }

    #[test]
    fn near_positions_stay_apart() {
        let p = [Vec3::X, Vec3::new(1.0 + f32::EPSILON, 0.0, 0.0)];
        assert_eq!(weld(&p).positions.len(), 2);
    }
}

//! Clipping against the view volume `−w ≤ x, y ≤ w`, `0 ≤ z ≤ w`: a port of the draw
//! module's `draw_pipe_clip.c` `do_clip_tri`, which lavapipe runs for every triangle with a
//! vertex outside (llvmpipe has no guard band when a depth buffer is bound).
//!
//! The polygon is clipped plane by plane (Sutherland–Hodgman, planes in clip-mask bit order)
//! and emitted as a fan around its first vertex, so the provoking vertex stays first and flat
//! varyings keep its values. New vertices interpolate clip position and varyings linearly in
//! clip space and get their window position from C arithmetic (no fused multiply-add), unlike
//! the vertices that come from the vertex stage. The draw module is plain C compiled without
//! contraction, so the port can be exact, and is against lavapipe 22.3.6 (colour and depth
//! bits, scenes with the near plane through the mesh). Older Mesa measured `t` always from
//! the outside vertex; that version differs in the depth of thousands of pixels.

use glam::Vec4;

use super::raster::{PostVertex, Viewport};

/// The six view-volume planes in clip-mask bit order (`draw_context.c`, `clip_halfz`):
/// `x ≤ w`, `−w ≤ x`, `y ≤ w`, `−w ≤ y`, `0 ≤ z`, `z ≤ w`; inside is `plane · clip ≥ 0`.
const PLANES: [[f32; 4]; 6] = [
    [-1.0, 0.0, 0.0, 1.0],
    [1.0, 0.0, 0.0, 1.0],
    [0.0, -1.0, 0.0, 1.0],
    [0.0, 1.0, 0.0, 1.0],
    [0.0, 0.0, 1.0, 0.0],
    [0.0, 0.0, -1.0, 1.0],
];

/// The clip mask the vertex stage's JIT computes (`draw_llvm.c` `generate_clipmask`): one bit
/// per plane the vertex is outside of.
pub fn clip_mask(clip: Vec4) -> u8 {
    let [x, y, z, w] = clip.to_array();
    let outside = [x > w, 0.0 > x + w, y > w, 0.0 > y + w, 0.0 > z, z > w];
    outside.iter().enumerate().fold(0, |mask, (i, &o)| mask | ((o as u8) << i))
}

/// `dot4` of `draw_pipe_clip.c`: `a0·b0 + a1·b1 + a2·b2 + a3·b3`, left to right.
fn dot4(clip: Vec4, plane: &[f32; 4]) -> f32 {
    clip.x * plane[0] + clip.y * plane[1] + clip.z * plane[2] + clip.w * plane[3]
}

/// `LINTERP(t, out, in) = out + t·(in − out)`.
fn lerp(t: f32, out: f32, inside: f32) -> f32 {
    out + t * (inside - out)
}

/// `interp()`: the vertex at `t` from `out` towards `inside`.
fn interp(viewport: &Viewport, t: f32, out: &PostVertex, inside: &PostVertex) -> PostVertex {
    let (o, i) = (out.clip.to_array(), inside.clip.to_array());
    let clip = Vec4::from_array(std::array::from_fn(|k| lerp(t, o[k], i[k])));
    PostVertex {
        clip,
        window: viewport.window_unfused(clip),
        varyings: std::array::from_fn(|k| lerp(t, out.varyings[k], inside.varyings[k])),
    }
}

/// Clips the triangle `v` (clip masks `masks`, not all zero, sharing no bit) and returns the
/// triangles of the clipped polygon's fan, in order. Empty if nothing is left.
pub fn clip_triangle(
    viewport: &Viewport,
    flat: usize,
    v: [&PostVertex; 3],
    masks: [u8; 3],
) -> Vec<[PostVertex; 3]> {
    // Vertices live in `arena`; the lists hold indices, and index 0 is the provoking vertex.
    let mut arena: Vec<PostVertex> = v.iter().map(|p| **p).collect();
    let mut inlist: Vec<usize> = vec![0, 1, 2];
    let mut clipmask = masks[0] | masks[1] | masks[2];
    while clipmask != 0 && inlist.len() >= 3 {
        let plane = &PLANES[clipmask.trailing_zeros() as usize];
        clipmask &= clipmask - 1;
        let mut outlist = Vec::with_capacity(inlist.len() + 1);
        let mut prev = inlist[0];
        let mut dp_prev = dot4(arena[prev].clip, plane);
        if !dp_prev.is_finite() {
            return Vec::new();
        }
        inlist.push(inlist[0]);
        for &vert in &inlist[1..] {
            let dp = dot4(arena[vert].clip, plane);
            if !dp.is_finite() {
                return Vec::new();
            }
            let different_sign = if dp_prev >= 0.0 {
                outlist.push(prev);
                dp < 0.0
            } else {
                // `!(dp < 0)` rather than `dp >= 0`, as in the C: the same for the finite
                // values that get here, and it keeps the port literal.
                #[allow(clippy::neg_cmp_op_on_partial_ord)]
                let back_in = !(dp < 0.0);
                back_in
            };
            if different_sign {
                let denom = dp - dp_prev;
                let (vert_v, prev_v) = (&arena[vert], &arena[prev]);
                // Measure t from the end nearer the plane, for precision.
                let new = if dp < 0.0 {
                    if -dp < dp_prev {
                        interp(viewport, dp / denom, vert_v, prev_v)
                    } else {
                        interp(viewport, -dp_prev / denom, prev_v, vert_v)
                    }
                } else if -dp_prev < dp {
                    interp(viewport, -dp_prev / denom, prev_v, vert_v)
                } else {
                    interp(viewport, dp / denom, vert_v, prev_v)
                };
                arena.push(new);
                outlist.push(arena.len() - 1);
            }
            prev = vert;
            dp_prev = dp;
        }
        inlist = outlist;
    }
    if inlist.len() < 3 {
        return Vec::new();
    }
    let mut first = arena[inlist[0]];
    if flat > 0 && inlist[0] != 0 {
        // copy_flat: the polygon's first vertex takes the provoking vertex's flat values.
        first.varyings[..flat].copy_from_slice(&arena[0].varyings[..flat]);
    }
    (2..inlist.len()).map(|i| [first, arena[inlist[i - 1]], arena[inlist[i]]]).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reference::stages::VARYINGS;

    fn vertex(viewport: &Viewport, clip: Vec4) -> PostVertex {
        PostVertex {
            clip,
            window: viewport.window(clip),
            varyings: [clip.z; crate::reference::stages::VARYINGS],
        }
    }

    #[test]
    fn masks_name_the_planes_outside() {
        assert_eq!(clip_mask(Vec4::new(0.0, 0.0, 0.5, 1.0)), 0);
        assert_eq!(clip_mask(Vec4::new(2.0, 0.0, 0.5, 1.0)), 0b000001);
        assert_eq!(clip_mask(Vec4::new(-2.0, 0.0, 0.5, 1.0)), 0b000010);
        assert_eq!(clip_mask(Vec4::new(0.0, 2.0, -0.5, 1.0)), 0b010100);
        assert_eq!(clip_mask(Vec4::new(0.0, -2.0, 1.5, 1.0)), 0b101000);
    }

    #[test]
    fn a_triangle_through_the_near_plane_becomes_a_quad_fan() {
        let vp = Viewport::full(100, 100);
        let a = vertex(&vp, Vec4::new(0.0, 0.0, -0.5, 1.0));
        let b = vertex(&vp, Vec4::new(0.5, 0.0, 0.5, 1.0));
        let c = vertex(&vp, Vec4::new(0.0, 0.5, 0.5, 1.0));
        let masks = [a, b, c].map(|v| clip_mask(v.clip));
        let tris = clip_triangle(&vp, 0, [&a, &b, &c], masks);
        assert_eq!(tris.len(), 2, "one vertex cut off leaves a quadrilateral");
        for t in &tris {
            for v in t {
                assert!(v.clip.z >= 0.0 && v.clip.z <= v.clip.w);
                // The varying follows the position linearly in clip space.
                assert!((v.varyings[0] - v.clip.z).abs() < 1e-6);
            }
        }
        // The fan's first vertex is a new one on the plane; flat varyings come from `a`.
        let flat = clip_triangle(&vp, VARYINGS, [&a, &b, &c], masks);
        assert!(flat.iter().all(|t| t[0].varyings == a.varyings));
    }
}

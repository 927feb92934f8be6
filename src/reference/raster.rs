//! Fixed-function rasterisation: viewport transform, snapping, triangle setup and coverage,
//! as llvmpipe does them (`draw_llvm.c` `generate_viewport`, `lp_setup_tri.c`,
//! `lp_rast_tri.c`).
//!
//! * Window coordinates are `fmuladd(clip·(1/w), scale, translate)` ([`Viewport::window`]).
//! * Vertices snap to 1/256 pixel with round-half-even, on a lattice shifted by half a pixel
//!   (single-sample) so that pixel centres are integers: `X = rne((x − 0.5)·256)`.
//! * The int64 area of the snapped triangle decides everything about its existence: zero is
//!   dropped, the sign is the facing (positive = counter-clockwise as seen on the y-down
//!   framebuffer = front for `VK_FRONT_FACE_COUNTER_CLOCKWISE`) and back faces are culled.
//! * Clockwise triangles are re-ordered (v0, v2, v1) before anything else is computed from
//!   them; the first vertex stays first, so it is still the provoking vertex.
//! * Coverage: three int64 edge functions with the top-left rule bias, `E > 0` on all three.

use glam::Vec4;

use super::interp::Interpolants;
use super::stages::Varyings;
use crate::shading::Cull;
use crate::shading::fmath::mad;

/// Sub-pixel bits of the snapped grid (`FIXED_ORDER`; `subPixelPrecisionBits = 8`).
pub const FIXED_ORDER: u32 = 8;
/// One pixel in snapped units.
pub const FIXED_ONE: i64 = 1 << FIXED_ORDER;

/// Vulkan's standard 4-sample positions, in llvmpipe's sample order (`lp_sample_pos_4x`).
pub const SAMPLE_POSITIONS_4X: [[f32; 2]; 4] =
    [[0.375, 0.125], [0.875, 0.375], [0.125, 0.625], [0.625, 0.875]];

/// The single sample of a 1-sample target sits at the pixel centre.
pub const SAMPLE_POSITIONS_1X: [[f32; 2]; 1] = [[0.5, 0.5]];

/// The sample positions of a `samples`-sample target.
pub fn sample_positions(samples: u32) -> &'static [[f32; 2]] {
    match samples {
        1 => &SAMPLE_POSITIONS_1X,
        4 => &SAMPLE_POSITIONS_4X,
        n => panic!("{n} samples: scenes are validated to 1 or 4"),
    }
}

/// The viewport: the whole image, depth 0..1. Scale and translate are lavapipe's floats
/// (`get_viewport_xform`: `scale = 0.5·w`, `translate = 0.5·w + x`; depth `f − n`, `n`).
#[derive(Debug, Clone, Copy)]
pub struct Viewport {
    /// Framebuffer width in pixels.
    pub width: u32,
    /// Framebuffer height in pixels.
    pub height: u32,
    scale: [f32; 3],
    translate: [f32; 3],
}

impl Viewport {
    /// The full-image viewport of a `width`×`height` target.
    pub fn full(width: u32, height: u32) -> Viewport {
        let (half_w, half_h) = (0.5 * width as f32, 0.5 * height as f32);
        Viewport { width, height, scale: [half_w, half_h, 1.0], translate: [half_w, half_h, 0.0] }
    }

    /// Window position `(x, y, z, 1/w)` of a vertex that comes straight from the vertex
    /// stage: `generate_viewport`'s `fmuladd(clip·oow, scale, translate)`.
    pub fn window(&self, clip: Vec4) -> [f32; 4] {
        let oow = 1.0 / clip.w;
        let c = clip.to_array();
        let w = |i: usize| mad(c[i] * oow, self.scale[i], self.translate[i]);
        [w(0), w(1), w(2), oow]
    }

    /// Window position of a vertex the clipper made: `draw_pipe_clip.c` `interp()` does the
    /// same arithmetic in C, without fusion: `pos·oow·scale + trans`.
    pub fn window_unfused(&self, clip: Vec4) -> [f32; 4] {
        let oow = 1.0 / clip.w;
        let c = clip.to_array();
        let w = |i: usize| c[i] * oow * self.scale[i] + self.translate[i];
        [w(0), w(1), w(2), oow]
    }
}

/// A vertex after the viewport transform (or made by the clipper).
#[derive(Debug, Clone, Copy)]
pub struct PostVertex {
    /// Clip-space position.
    pub clip: Vec4,
    /// `(x, y, z, 1/w)` in framebuffer pixels.
    pub window: [f32; 4],
    /// The vertex stage's outputs.
    pub varyings: Varyings,
}

/// `cvtps2dq` under the default MXCSR: round half to even; out of range gives `i32::MIN`.
fn cvtps2dq(x: f32) -> i32 {
    let r = x.round_ties_even();
    if (-2147483648.0..2147483648.0).contains(&r) { r as i32 } else { i32::MIN }
}

/// `subpixel_snap((x − pixel_offset)·256)` of `calc_fixed_position` (SSE path).
pub fn snap(x: f32, pixel_offset: f32) -> i32 {
    cvtps2dq((x - pixel_offset) * FIXED_ONE as f32)
}

/// One edge function `E(X, Y) = c − dcdx·X + dcdy·Y` (snapped units); inside is `E > 0`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Edge {
    /// `E` at the snapped origin (0, 0).
    pub c: i64,
    /// `E` decreases by this per snapped unit of x.
    pub dcdx: i64,
    /// `E` increases by this per snapped unit of y.
    pub dcdy: i64,
}

impl Edge {
    /// The edge from `(xi, yi)` to `(xj, yj)` of a counter-clockwise triangle, with the
    /// top-left bias: left edges (`dcdx < 0`) and top edges (`dcdx == 0`, `dcdy > 0`) include
    /// their sample points, right and bottom edges exclude them.
    pub fn new([xi, yi]: [i32; 2], [xj, yj]: [i32; 2]) -> Edge {
        let dcdx = (yi - yj) as i64;
        let dcdy = (xi - xj) as i64;
        let mut c = dcdx * xi as i64 - dcdy * yi as i64;
        if dcdx < 0 || (dcdx == 0 && dcdy > 0) {
            c += 1;
        }
        Edge { c, dcdx, dcdy }
    }

    /// `E` at the snapped point `(x, y)`.
    #[inline(always)]
    pub fn at(&self, x: i64, y: i64) -> i64 {
        self.c - self.dcdx * x + self.dcdy * y
    }
}

/// An inclusive rectangle of pixels.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PixelRect {
    /// First column (inclusive).
    pub x0: i32,
    /// First row (inclusive).
    pub y0: i32,
    /// Last column (inclusive).
    pub x1: i32,
    /// Last row (inclusive).
    pub y1: i32,
}

impl PixelRect {
    /// The overlap of two rectangles, if any.
    pub fn intersect(&self, other: &PixelRect) -> Option<PixelRect> {
        let r = PixelRect {
            x0: self.x0.max(other.x0),
            y0: self.y0.max(other.y0),
            x1: self.x1.min(other.x1),
            y1: self.y1.min(other.y1),
        };
        (r.x0 <= r.x1 && r.y0 <= r.y1).then_some(r)
    }
}

/// What triangle setup needs to know about the pipeline.
#[derive(Debug, Clone, Copy)]
pub struct SetupState {
    /// The viewport transform.
    pub viewport: Viewport,
    /// Samples per pixel, 1 or 4.
    pub samples: u32,
    /// Which faces are culled.
    pub cull: Cull,
    /// How many of the varyings, from the first, are `flat`: the provoking vertex's.
    pub flat: usize,
    /// How many varyings the fragment stage reads.
    pub varyings: usize,
    /// The pass attachments the fragment stage writes.
    pub groups: crate::frame::attachments::PassGroups,
}

impl SetupState {
    /// llvmpipe's `pixel_offset`: the snapped lattice is shifted by half a pixel for
    /// single-sample rendering only (then sample points, i.e. centres, are integers).
    pub fn pixel_offset(&self) -> f32 {
        if self.samples > 1 { 0.0 } else { 0.5 }
    }

    /// The snapped position of sample `s` of pixel `(px, py)`.
    #[inline(always)]
    pub fn sample_point(&self, px: i32, py: i32, s: usize) -> (i64, i64) {
        let base = (px as i64 * FIXED_ONE, py as i64 * FIXED_ONE);
        if self.samples == 1 {
            return base;
        }
        // lp_rast.c: sample offsets util_iround(pos·256); the 4x table is exact in 1/256.
        let [sx, sy] = SAMPLE_POSITIONS_4X[s];
        (base.0 + (sx * FIXED_ONE as f32) as i64, base.1 + (sy * FIXED_ONE as f32) as i64)
    }
}

/// A triangle ready to rasterise, in llvmpipe's vertex order (counter-clockwise).
#[derive(Debug, Clone)]
pub struct Triangle {
    /// Unsnapped window positions (for the edge band).
    pub window_xy: [[f32; 2]; 3],
    /// The three edge functions, in llvmpipe's vertex order.
    pub edges: [Edge; 3],
    /// Pixels that may be covered, already inside the framebuffer.
    pub bbox: PixelRect,
    /// `gl_FrontFacing`.
    pub front_facing: bool,
    /// The plane equations of the varyings and depth.
    pub interpolants: Interpolants,
    /// Index of the draw (push constants, material) it belongs to.
    pub draw: u32,
}

impl Triangle {
    /// Whether the snapped sample point `(x, y)` is inside.
    #[inline(always)]
    pub fn covers(&self, x: i64, y: i64) -> bool {
        self.edges.iter().all(|e| e.at(x, y) > 0)
    }
}

/// `triangle_both` / `triangle_ccw` + `do_triangle_ccw`: snap, compute the area, cull,
/// re-order clockwise triangles, bound, set up edges and interpolants. `None` if nothing
/// of the triangle can be drawn.
pub fn setup_triangle(state: &SetupState, v: [&PostVertex; 3], draw: u32) -> Option<Triangle> {
    let offset = state.pixel_offset();
    let mut fixed = v.map(|p| [snap(p.window[0], offset), snap(p.window[1], offset)]);
    let mut order = v;
    let area = fixed_area(&fixed);
    let front_facing = match area {
        0 => return None,
        a if a > 0 => true,
        _ => {
            if state.cull == Cull::Back {
                return None;
            }
            // rotate_fixed_position_12 (flatshade_first): (v0, v2, v1), now counter-clockwise.
            fixed.swap(1, 2);
            order.swap(1, 2);
            false
        }
    };
    let bbox = bounding_box(&fixed).intersect(&PixelRect {
        x0: 0,
        y0: 0,
        x1: state.viewport.width as i32 - 1,
        y1: state.viewport.height as i32 - 1,
    })?;
    let edges = [0, 1, 2].map(|i| Edge::new(fixed[i], fixed[(i + 1) % 3]));
    Some(Triangle {
        window_xy: order.map(|p| [p.window[0], p.window[1]]),
        edges,
        bbox,
        front_facing,
        interpolants: Interpolants::new(state, order),
        draw,
    })
}

/// `position->area = dx01·dy20 − dx20·dy01` in int64.
pub fn fixed_area(fixed: &[[i32; 2]; 3]) -> i64 {
    let [[x0, y0], [x1, y1], [x2, y2]] = fixed.map(|p| p.map(|c| c as i64));
    (x0 - x1) * (y2 - y0) - (x2 - x0) * (y0 - y1)
}

/// The bounding rectangle of `do_triangle_ccw` (top-left rule: `adj = 0`): inclusive
/// `min >> 8`, and `(max − 1) >> 8`.
fn bounding_box(fixed: &[[i32; 2]; 3]) -> PixelRect {
    let min = |k: usize| fixed.iter().map(|p| p[k]).min().unwrap();
    let max = |k: usize| fixed.iter().map(|p| p[k]).max().unwrap();
    PixelRect {
        x0: min(0) >> FIXED_ORDER,
        y0: min(1) >> FIXED_ORDER,
        x1: (max(0) - 1) >> FIXED_ORDER,
        y1: (max(1) - 1) >> FIXED_ORDER,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn vertex(x: f32, y: f32) -> PostVertex {
        PostVertex {
            clip: Vec4::new(x, y, 0.5, 1.0),
            window: [x, y, 0.5, 1.0],
            varyings: [0.0; crate::reference::stages::VARYINGS],
        }
    }

    fn state(width: u32, height: u32, cull: Cull) -> SetupState {
        SetupState {
            viewport: Viewport::full(width, height),
            samples: 1,
            cull,
            flat: 0,
            varyings: 8,
            groups: crate::frame::attachments::PassGroups::NONE,
        }
    }

    /// Pixels whose centre the triangle covers.
    fn covered(state: &SetupState, tri: &Triangle) -> Vec<(i32, i32)> {
        let mut out = Vec::new();
        for py in tri.bbox.y0..=tri.bbox.y1 {
            for px in tri.bbox.x0..=tri.bbox.x1 {
                let (x, y) = state.sample_point(px, py, 0);
                if tri.covers(x, y) {
                    out.push((px, py));
                }
            }
        }
        out
    }

    fn count_hits(state: &SetupState, tris: &[[(f32, f32); 3]]) -> Vec<u32> {
        let (w, h) = (state.viewport.width, state.viewport.height);
        let mut hits = vec![0u32; (w * h) as usize];
        for t in tris {
            let [a, b, c] = t.map(|(x, y)| vertex(x, y));
            if let Some(tri) = setup_triangle(state, [&a, &b, &c], 0) {
                for (px, py) in covered(state, &tri) {
                    hits[(py as u32 * w + px as u32) as usize] += 1;
                }
            }
        }
        hits
    }

    #[test]
    fn snapping_rounds_half_to_even() {
        // (x − 0.5)·256 = k + 0.5 exactly: ties go to the even neighbour.
        assert_eq!(snap(0.5 + 0.5 / 256.0, 0.5), 0);
        assert_eq!(snap(0.5 + 1.5 / 256.0, 0.5), 2);
        assert_eq!(snap(0.5 + 2.5 / 256.0, 0.5), 2);
        assert_eq!(snap(0.5 - 0.5 / 256.0, 0.5), 0);
        assert_eq!(snap(0.5 - 1.5 / 256.0, 0.5), -2);
        assert_eq!(snap(3.0, 0.0), 768);
    }

    #[test]
    fn full_screen_quad_covers_every_pixel_once() {
        let s = state(37, 23, Cull::None);
        let (w, h) = (37.0, 23.0);
        let hits = count_hits(&s, &[[(0.0, 0.0), (0.0, h), (w, h)], [(0.0, 0.0), (w, h), (w, 0.0)]]);
        assert!(hits.iter().all(|&n| n == 1), "{hits:?}");
    }

    #[test]
    fn shared_edges_through_pixel_centres_are_hit_exactly_once() {
        // A fan of triangles around (8.5, 8.5) whose edges run through pixel centres at
        // every angle the grid allows (horizontal, vertical, diagonal, steep), in both
        // windings, so every tie-break case of the top-left rule comes up.
        let s = state(17, 17, Cull::None);
        let c = (8.5, 8.5);
        let ring = [
            (0.5, 0.5),
            (8.5, 0.5),
            (16.5, 0.5),
            (16.5, 4.5),
            (16.5, 8.5),
            (16.5, 16.5),
            (8.5, 16.5),
            (4.5, 16.5),
            (0.5, 16.5),
            (0.5, 8.5),
        ];
        let mut tris = Vec::new();
        for i in 0..ring.len() {
            let (a, b) = (ring[i], ring[(i + 1) % ring.len()]);
            // Alternate winding: clockwise ones exercise the (v0, v2, v1) re-order.
            tris.push(if i % 2 == 0 { [c, a, b] } else { [c, b, a] });
        }
        let hits = count_hits(&s, &tris);
        // Every pixel centre strictly inside the ring, and the centres on its top and left
        // borders, belong to exactly one triangle.
        for py in 0..17 {
            for px in 0..17 {
                let n = hits[py * 17 + px];
                let inside = px < 16 && py < 16;
                assert_eq!(n, inside as u32, "pixel ({px}, {py}) hit {n} times");
            }
        }
    }

    #[test]
    fn zero_area_after_snapping_is_dropped() {
        let s = state(16, 16, Cull::None);
        // Distinct floats, one snapped point: the triangle collapses.
        let [a, b, c] = [(4.0, 4.0), (4.001, 4.0), (4.0, 4.001)].map(|(x, y)| vertex(x, y));
        assert!(setup_triangle(&s, [&a, &b, &c], 0).is_none());
        // Collinear after snapping.
        let [a, b, c] = [(1.0, 1.0), (5.0, 5.0), (9.0, 9.0)].map(|(x, y)| vertex(x, y));
        assert!(setup_triangle(&s, [&a, &b, &c], 0).is_none());
    }

    #[test]
    fn back_faces_are_the_clockwise_ones_and_culled() {
        // Counter-clockwise as seen on the y-down framebuffer: bottom-left, bottom-right, top.
        let ccw = [(2.0, 12.0), (12.0, 12.0), (7.0, 2.0)].map(|(x, y)| vertex(x, y));
        let cw = [ccw[0], ccw[2], ccw[1]];
        for cull in [Cull::None, Cull::Back] {
            let s = state(16, 16, cull);
            let front = setup_triangle(&s, [&ccw[0], &ccw[1], &ccw[2]], 0).unwrap();
            assert!(front.front_facing);
            let back = setup_triangle(&s, [&cw[0], &cw[1], &cw[2]], 0);
            match cull {
                Cull::None => {
                    let back = back.unwrap();
                    assert!(!back.front_facing);
                    assert_eq!(covered(&s, &back), covered(&s, &front));
                }
                Cull::Back => assert!(back.is_none()),
            }
        }
    }

    #[test]
    fn msaa_samples_use_the_standard_positions() {
        let mut s = state(4, 4, Cull::None);
        s.samples = 4;
        // A thin wedge whose tip is at x = 1.5: near y = 1 it covers x < ~1.485 of pixel 1.
        let [a, b, c] = [(0.0, -100.0), (0.0, 100.0), (1.5, 0.0)].map(|(x, y)| vertex(x, y));
        let tri = setup_triangle(&s, [&a, &b, &c], 0).unwrap();
        let inside: Vec<bool> = (0..4)
            .map(|i| {
                let (x, y) = s.sample_point(1, 1, i);
                tri.covers(x, y)
            })
            .collect();
        // Samples 0 (0.375, 0.125) and 2 (0.125, 0.625) are inside, 1 and 3 (x ≥ 0.625) not.
        assert_eq!(inside, [true, false, true, false]);
    }
}

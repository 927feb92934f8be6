//! Interpolation: llvmpipe's float plane equations (`lp_state_setup.c`) and their evaluation
//! per pixel (`lp_bld_interp.c` `attribs_update_simple`).
//!
//! Setup works on the *unsnapped* window positions, in the triangle's (possibly re-ordered)
//! vertex order, every operation separately rounded:
//!
//! ```text
//! x0c = x0 − c, y0c = y0 − c        (c = 0.5 single-sample: a0 is at pixel (0,0)'s centre; 0 for MSAA)
//! ooa = 1 / (dx01·dy20 − dy01·dx20)
//! dadx = da01·(dy20·ooa) − da20·(dy01·ooa)
//! dady = da20·(dx01·ooa) − da01·(dx20·ooa)
//! a0'  = a0 − (dadx·x0c + dady·y0c)
//! ```
//!
//! A fragment reads `a = fmuladd(dady, y, fmuladd(dadx, x, a0'))` at the integer pixel
//! coordinates (MSAA: plus the pixel-centre or sample offset). Perspective-correct varyings are
//! multiplied by each vertex's `1/w` before setup and by `1 / interpolated(1/w)` after. Flat
//! varyings (which come first) are the provoking (first) vertex's.

use super::raster::{PostVertex, SetupState};
use super::stages::{VARYINGS, Varyings};
use crate::shading::fmath::mad;

/// `a(x, y) = a0 + dadx·x + dady·y`, with `a0` at the origin of llvmpipe's pixel grid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plane {
    /// The value at pixel (0, 0), llvmpipe's plane origin.
    pub a0: f32,
    /// Change per pixel in x.
    pub dadx: f32,
    /// Change per pixel in y.
    pub dady: f32,
}

impl Plane {
    /// The value at `(x, y)`: `fmuladd(dady, y, fmuladd(dadx, x, a0))`.
    #[inline(always)]
    pub fn at(&self, x: f32, y: f32) -> f32 {
        mad(self.dady, y, mad(self.dadx, x, self.a0))
    }
}

/// The per-triangle constants of `init_args` shared by every plane.
struct PlaneSetup {
    x0c: f32,
    y0c: f32,
    dx01_ooa: f32,
    dy01_ooa: f32,
    dx20_ooa: f32,
    dy20_ooa: f32,
}

impl PlaneSetup {
    fn new(v: [&PostVertex; 3], pixel_center: f32) -> PlaneSetup {
        let [p0, p1, p2] = v.map(|p| p.window);
        let (dx01, dy01) = (p0[0] - p1[0], p0[1] - p1[1]);
        let (dx20, dy20) = (p2[0] - p0[0], p2[1] - p0[1]);
        let e = dx01 * dy20;
        let f = dy01 * dx20;
        let ooa = 1.0 / (e - f);
        PlaneSetup {
            x0c: p0[0] - pixel_center,
            y0c: p0[1] - pixel_center,
            dx01_ooa: dx01 * ooa,
            dy01_ooa: dy01 * ooa,
            dx20_ooa: dx20 * ooa,
            dy20_ooa: dy20 * ooa,
        }
    }

    /// `emit_coef4` for the vertex values `a`.
    fn plane(&self, [a0, a1, a2]: [f32; 3]) -> Plane {
        let da01 = a0 - a1;
        let da20 = a2 - a0;
        let dadx = da01 * self.dy20_ooa - da20 * self.dy01_ooa;
        let dady = da20 * self.dx01_ooa - da01 * self.dx20_ooa;
        let a0 = a0 - (dadx * self.x0c + dady * self.y0c);
        Plane { a0, dadx, dady }
    }
}

/// Everything a fragment of the triangle interpolates.
#[derive(Debug, Clone)]
pub struct Interpolants {
    /// Window z, linear.
    pub z: Plane,
    /// `1/w`, linear.
    pub oow: Plane,
    /// The flat varyings (the first [`SetupState::flat`]): the provoking vertex's values.
    pub flat: Box<[f32]>,
    /// The perspective-correct varyings after them, up to [`SetupState::varyings`].
    pub smooth: Box<[Plane]>,
}

impl Interpolants {
    /// The planes of the triangle `v` (llvmpipe's order).
    pub fn new(state: &SetupState, v: [&PostVertex; 3]) -> Interpolants {
        // pixel_center_half and not multisample: 0.5; MSAA puts a0 at the pixel corner.
        let setup = PlaneSetup::new(v, if state.samples > 1 { 0.0 } else { 0.5 });
        let z = setup.plane(v.map(|p| p.window[2]));
        let oow = setup.plane(v.map(|p| p.window[3]));
        let flat = v[0].varyings[..state.flat].into();
        // apply_perspective_corr: each vertex value times that vertex's 1/w.
        let smooth = (state.flat..state.varyings)
            .map(|i| setup.plane(v.map(|p| p.varyings[i] * p.window[3])))
            .collect();
        Interpolants { z, oow, flat, smooth }
    }

    /// Depth at `(x, y)`: the plane, `min(z, 1)` (the FIXME clamp of `attribs_update_simple`,
    /// depth clamp off) and then `restrict_depth_values`' clamp to [0, 1].
    #[inline(always)]
    #[allow(clippy::manual_clamp)] // two separate clamps in llvmpipe
    pub fn depth(&self, x: f32, y: f32) -> f32 {
        self.z.at(x, y).min(1.0).max(0.0)
    }

    /// The varyings at `(x, y)`: the flat ones, then the perspective ones divided by the
    /// interpolated `1/w`.
    pub fn varyings(&self, x: f32, y: f32) -> Varyings {
        let mut out = [0.0; VARYINGS];
        out[..self.flat.len()].copy_from_slice(&self.flat);
        if !self.smooth.is_empty() {
            // lp_build_rcp is a true division (RCPPS is never used).
            let w = 1.0 / self.oow.at(x, y);
            for (o, p) in out[self.flat.len()..].iter_mut().zip(&self.smooth) {
                *o = p.at(x, y) * w;
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reference::raster::Viewport;
    use crate::shading::Cull;
    use glam::Vec4;

    fn vertex(x: f32, y: f32, w: f32, value: f32) -> PostVertex {
        let mut varyings = [0.0; VARYINGS];
        varyings[0] = value;
        PostVertex { clip: Vec4::new(x * w, y * w, 0.0, w), window: [x, y, 0.5, 1.0 / w], varyings }
    }

    fn single_sample_64() -> SetupState {
        SetupState {
            viewport: Viewport::full(64, 64),
            samples: 1,
            cull: Cull::None,
            flat: 0,
            varyings: VARYINGS,
            groups: crate::frame::attachments::PassGroups::NONE,
        }
    }

    #[test]
    fn perspective_correct_interpolation_recovers_a_value_linear_in_clip_space() {
        // A value that is linear in 3D (here: equal to w) interpolates back to the w of the
        // point, not to the screen-space average.
        let state = single_sample_64();
        let (a, b, c) =
            (vertex(0.0, 0.0, 1.0, 1.0), vertex(64.0, 0.0, 4.0, 4.0), vertex(0.0, 64.0, 1.0, 1.0));
        let planes = Interpolants::new(&state, [&a, &b, &c]);
        // Screen-space midpoint of the edge a-b (pixel 31.5 → integer grid x = 31.5 - 0.5).
        let value = planes.varyings(31.5, -0.5)[0];
        // 1/w is linear on screen: at the midpoint 1/w = (1 + 1/4)/2, so w = 1.6.
        assert!((value - 1.6).abs() < 1e-5, "{value}");
        let flat = Interpolants { flat: vec![0.0; VARYINGS].into(), smooth: Box::new([]), ..planes };
        assert_eq!(flat.varyings(3.0, 3.0), [0.0; VARYINGS]);
    }

    #[test]
    fn planes_reproduce_vertex_values_at_vertices() {
        let state = single_sample_64();
        let vs = [vertex(10.5, 10.5, 1.0, 0.25), vertex(40.5, 12.5, 1.0, 0.5), vertex(20.5, 50.5, 1.0, 1.0)];
        let planes = Interpolants::new(&state, [&vs[0], &vs[1], &vs[2]]);
        for v in &vs {
            // Pixel-centre coordinates of llvmpipe's single-sample grid are window − 0.5.
            let value = planes.varyings(v.window[0] - 0.5, v.window[1] - 0.5)[0];
            assert!((value - v.varyings[0]).abs() < 1e-5);
        }
    }
}

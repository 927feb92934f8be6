//! What the programmable stages share: the varyings, the uniforms, the fragment outputs, the
//! matrix products and the lit outputs of the colour shaders. The stages themselves, the CPU
//! twins of `glsl/{faceted,gouraud,phong}.{vert,frag}`, are one program per mode, in
//! `program/` beside this file.
//!
//! Each function mirrors its shader line by line, with the float operations in the order
//! SPIR-V → NIR → gallivm evaluates them on lavapipe:
//!
//! * `M * v` is `c0·x + (c1·y + (c2·z + c3·w))`, innermost first (`vtn_alu.c`'s
//!   `matrix_multiply`, its `ffma`s split by `lower_ffma32`); `c3·1.0` folds to `c3`.
//! * `dot`, `length` and `normalize` come from [`crate::shading`], which already evaluates
//!   them as NIR does (`(x·x' + y·y') + z·z'`, `v / sqrt(dot(v, v))`).
//! * `pow` is llvmpipe's polynomial (`fmath::pow`, called by `Environment::power`, its zero test the profile's).
//!
//! Varyings travel as plain `[f32; VARYINGS]` arrays, the `flat` ones first ([`Layout`]):
//! two `vec4` colours (faceted, Gouraud) or two `vec3` (Phong: `p_world`, `n_world`, and the
//! vertex colour where the scene uses colours), then what the pass variants add
//! (`glsl/passes.glsl`): world position and normal, and the four terms front and back.

use glam::{Mat3, Mat4, Vec3, Vec4};

use crate::draw::gpu_types::ObjectPush;
use crate::shading::material::MaterialSpectra;
use crate::shading::{Environment, MaterialProducts, TermSums, VertexColorUse, normalize, saturate};

/// Room for the float varyings of every pipeline: two colours, position, normal, and the four
/// terms front and back.
pub const VARYINGS: usize = 8 + 6 + 24;

/// Where each output of a pipeline's vertex stage sits in the varyings: the flat ones first.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Layout {
    /// The first `flat` are `flat` (faceted: colours, face normal, terms).
    pub flat: usize,
    /// How many the fragment stage reads.
    pub total: usize,
    /// World position (`vec3`), if the stage passes it on.
    pub position: Option<usize>,
    /// World normal (`vec3`).
    pub normal: Option<usize>,
    /// Front terms then back terms (8 `vec3`), when lit per vertex (faceted, Gouraud).
    pub terms: Option<usize>,
    /// The vertex colour (`vec3`), when lit per fragment (Phong) with `FLAG_VERTEX_COLORS`.
    pub color: Option<usize>,
}

/// The varyings of one vertex or fragment.
pub type Varyings = [f32; VARYINGS];

/// What the vertex stage hands on: `gl_Position` and the outputs.
#[derive(Debug, Clone, Copy)]
pub struct VertexOut {
    /// Clip-space position (`gl_Position`).
    pub clip: Vec4,
    /// The outputs the fragment stage reads, flat ones first.
    pub varyings: Varyings,
}

/// The data every stage reads: the frame block, `lights[]`, `materials[]` with their
/// `light_products[]`, and the flags.
#[derive(Debug, Clone, Copy)]
pub struct Uniforms<'a> {
    /// World → clip, as uploaded.
    pub view_proj: Mat4,
    /// Lights, ambient, viewer and the `TERM_*` / `FLAG_*` bits.
    pub env: Environment<'a>,
    /// `materials[]`, each with its row of `light_products[]`.
    pub materials: &'a [MaterialProducts],
    /// The materials' spectra by row, when the equation is evaluated per wavelength instead of
    /// from the products (`reference::render_per_wavelength`; no shader does this).
    pub per_wavelength: Option<&'a [&'a MaterialSpectra]>,
    /// `FLAG_CLAMP`: `saturate` clamps (every target but unclamped float).
    pub clamp: bool,
    /// Where the vertex stage puts what (the pass attachments the fragment stage writes
    /// among it).
    pub layout: Layout,
}

/// What the fragment stage writes: the colour and, in the pass variants, the pass attachments.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FragmentOut {
    /// The fragment's colour output, unclamped unless the scene clamps.
    pub color: Vec4,
    /// World position (geometry passes).
    pub position: Vec3,
    /// Shading normal as lit, after the two-sided flip (geometry passes).
    pub normal: Vec3,
    /// Emissive, ambient, diffuse, specular (term passes).
    pub terms: [Vec3; 4],
}

/// `M * vec4(p, 1.0)`: `c0·x + (c1·y + (c2·z + c3))`.
pub fn transform_point(m: &Mat4, p: Vec3) -> Vec4 {
    m.x_axis * p.x + (m.y_axis * p.y + (m.z_axis * p.z + m.w_axis))
}

/// `M * v`: `c0·x + (c1·y + (c2·z + c3·w))`.
pub fn transform(m: &Mat4, v: Vec4) -> Vec4 {
    m.x_axis * v.x + (m.y_axis * v.y + (m.z_axis * v.z + m.w_axis * v.w))
}

/// `N * v` for a `mat3`: `c0·x + (c1·y + c2·z)`.
pub fn transform3(m: &Mat3, v: Vec3) -> Vec3 {
    m.x_axis * v.x + (m.y_axis * v.y + m.z_axis * v.z)
}

impl Uniforms<'_> {
    /// `saturate`: the clamp to [0, 1] when `FLAG_CLAMP` is set.
    pub(super) fn saturate(&self, color: Vec3) -> Vec3 {
        if self.clamp { saturate(color) } else { color }
    }

    /// The unclamped colour and terms of the draw `push` at `p`, unit normal `n`, view vector
    /// `v`, with vertex colour `c`: from the products, as the shaders do, or per wavelength.
    pub(super) fn shade_terms(
        &self,
        push: &ObjectPush,
        c: Vec3,
        p: Vec3,
        n: Vec3,
        v: Vec3,
    ) -> (Vec3, TermSums) {
        let (m, vertex_color) = (&self.materials[push.material as usize], push.vertex_color());
        match self.per_wavelength {
            None => self.env.shade_terms(m, vertex_color, c, p, n, v),
            Some(spectra) => {
                assert_eq!(vertex_color, VertexColorUse::None, "a spectral scene uses no vertex colours");
                self.env.shade_terms_per_wavelength(spectra[push.material as usize], m.shininess, p, n, v)
            }
        }
    }

    /// The front colour and (two-sided: flipped-normal) back colour of the draw `push` at
    /// `p_world`, `n_world` with vertex colour `c`, with their terms.
    pub(super) fn front_and_back(
        &self,
        push: &ObjectPush,
        c: Vec3,
        p_world: Vec3,
        n_world: Vec3,
    ) -> [(Vec3, TermSums); 2] {
        let v = self.env.view_vector(p_world);
        let (color, terms) = self.shade_terms(push, c, p_world, n_world, v);
        let front = (self.saturate(color), terms);
        let back = if self.env.two_sided() {
            let (color, terms) = self.shade_terms(push, c, p_world, -n_world, v);
            (self.saturate(color), terms)
        } else {
            front
        };
        [front, back]
    }

    /// The vertex stage's lit outputs: both colours, and the terms if the layout has them.
    pub(super) fn lit_varyings(&self, out: &mut Varyings, lit: [(Vec3, TermSums); 2]) {
        let [(front, front_terms), (back, back_terms)] = lit;
        out[..8].copy_from_slice(&[front.x, front.y, front.z, 1.0, back.x, back.y, back.z, 1.0]);
        if let Some(at) = self.layout.terms {
            for (k, t) in front_terms.to_array().into_iter().chain(back_terms.to_array()).enumerate() {
                put3(out, at + 3 * k, t);
            }
        }
    }
}

/// Writes `v` at `out[at..at + 3]`.
pub(super) fn put3(out: &mut Varyings, at: usize, v: Vec3) {
    out[at..at + 3].copy_from_slice(&v.to_array());
}

/// Reads the `vec3` at `v[at..at + 3]`.
pub(super) fn get3(v: &Varyings, at: usize) -> Vec3 {
    Vec3::new(v[at], v[at + 1], v[at + 2])
}

/// `faceted.frag` and `gouraud.frag`: the front or back colour by `gl_FrontFacing`; the
/// passes from the interpolated position, the normal (Gouraud: renormalised; faceted: the
/// flat face normal as is), flipped for two-sided back faces, and the front or back terms.
/// The alpha written as 1.0 is interpolated like the rest (perspective-correct Gouraud
/// alpha can come out as 0.99999994, which a float target shows).
pub(super) fn color_fragment(
    u: &Uniforms,
    v: &Varyings,
    front_facing: bool,
    renormalise: bool,
) -> FragmentOut {
    let half = if front_facing { 0 } else { 4 };
    let color = Vec4::new(v[half], v[half + 1], v[half + 2], v[half + 3]);
    let mut out = FragmentOut { color, position: Vec3::ZERO, normal: Vec3::ZERO, terms: [Vec3::ZERO; 4] };
    if let (Some(p), Some(n)) = (u.layout.position, u.layout.normal) {
        out.position = get3(v, p);
        let mut n = if renormalise { normalize(get3(v, n)) } else { get3(v, n) };
        if u.env.two_sided() && !front_facing {
            n = -n;
        }
        out.normal = n;
    }
    if let Some(at) = u.layout.terms {
        let side = if front_facing { at } else { at + 12 };
        out.terms = [0, 1, 2, 3].map(|k| get3(v, side + 3 * k));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mat_vec_is_summed_innermost_first() {
        // Chosen so that the order shows: 1e8 + 2 rounds back to 1e8 in f32.
        let m = Mat4::from_cols(Vec4::splat(1.0), Vec4::splat(1.0), Vec4::splat(1e8), Vec4::splat(-1e8));
        // c0·x + (c1·y + (c2·z + c3)) = 1 + (1 + (1e8 − 1e8)) = 2; left to right it is 0.
        assert_eq!(transform_point(&m, Vec3::ONE), Vec4::splat(2.0));
        let naive = ((m.x_axis + m.y_axis) + m.z_axis) + m.w_axis;
        assert_eq!(naive, Vec4::ZERO);
    }
}

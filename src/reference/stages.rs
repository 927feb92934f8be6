//! The programmable stages: the CPU twins of `glsl/{faceted,gouraud,phong}.{vert,frag}`.
//!
//! Each function mirrors its shader line by line, with the float operations in the order
//! SPIR-V → NIR → gallivm evaluates them on lavapipe:
//!
//! * `M * v` is `c0·x + (c1·y + (c2·z + c3·w))`, innermost first (`vtn_alu.c`'s
//!   `matrix_multiply`, its `ffma`s split by `lower_ffma32`); `c3·1.0` folds to `c3`.
//! * `dot`, `length` and `normalize` come from [`crate::shading`], which already evaluates
//!   them as NIR does (`(x·x' + y·y') + z·z'`, `v / sqrt(dot(v, v))`).
//! * `pow` is llvmpipe's polynomial (`fmath::pow`, called by `shading::power`).
//!
//! Varyings travel as plain `[f32; 8]` arrays in the order the shaders declare them: two
//! `vec4` colours (faceted, Gouraud) or two `vec3` (Phong: `p_world`, `n_world`, then unused).

use glam::{Mat3, Mat4, Vec3, Vec4};

use crate::gpu_types::{FacetedVertex, ObjectPush, SmoothVertex};
use crate::shading::{Environment, MaterialProducts, normalize, saturate};

/// Room for the float varyings of every pipeline (at most two `vec4`).
pub const VARYINGS: usize = 8;

/// The varyings of one vertex or fragment.
pub type Varyings = [f32; VARYINGS];

/// What the vertex stage hands on: `gl_Position` and the outputs.
#[derive(Debug, Clone, Copy)]
pub struct VertexOut {
    pub clip: Vec4,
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
    /// `FLAG_CLAMP`: `saturate` clamps (every target but unclamped float).
    pub clamp: bool,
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
    fn saturate(&self, color: Vec3) -> Vec3 {
        if self.clamp { saturate(color) } else { color }
    }

    /// The front colour and (two-sided: flipped-normal) back colour at `p_world`, `n_world`.
    fn front_and_back(&self, m: &MaterialProducts, p_world: Vec3, n_world: Vec3) -> (Vec3, Vec3) {
        let v = self.env.view_vector(p_world);
        let front = self.saturate(self.env.shade(m, p_world, n_world, v));
        let back =
            if self.env.two_sided() { self.saturate(self.env.shade(m, p_world, -n_world, v)) } else { front };
        (front, back)
    }
}

/// Packs two `vec3` outputs (Phong) as the varyings array.
fn pack3(a: Vec3, b: Vec3) -> Varyings {
    [a.x, a.y, a.z, b.x, b.y, b.z, 0.0, 0.0]
}

/// Packs two `vec4` colour outputs `vec4(c, 1.0)` as the varyings array.
fn pack_colors(front: Vec3, back: Vec3) -> Varyings {
    [front.x, front.y, front.z, 1.0, back.x, back.y, back.z, 1.0]
}

/// How many varyings a pipeline's fragment stage reads.
pub fn varying_count(interpolation: crate::shading::Interpolation) -> usize {
    match interpolation {
        crate::shading::Interpolation::Phong => 6,
        _ => 8,
    }
}

/// `faceted.vert`: the triangle lit once at its centroid with its face normal; `flat` out.
pub fn faceted_vertex(u: &Uniforms, push: &ObjectPush, vertex: &FacetedVertex) -> VertexOut {
    VertexOut { clip: faceted_position(u, push, vertex), varyings: faceted_colors(u, push, vertex) }
}

/// The outputs of `faceted.vert` that depend only on the centroid and face normal, which
/// the three vertices of a triangle share: the same for each of them, bit for bit.
pub fn faceted_colors(u: &Uniforms, push: &ObjectPush, vertex: &FacetedVertex) -> Varyings {
    let p_world = transform_point(&push.model(), Vec3::from_array(vertex.centroid)).truncate();
    let n_world = normalize(transform3(&push.normal_matrix(), Vec3::from_array(vertex.face_normal)));
    let m = &u.materials[push.material as usize];
    let (front, back) = u.front_and_back(m, p_world, n_world);
    pack_colors(front, back)
}

/// `gl_Position` of `faceted.vert`.
pub fn faceted_position(u: &Uniforms, push: &ObjectPush, vertex: &FacetedVertex) -> Vec4 {
    transform(&u.view_proj, transform_point(&push.model(), Vec3::from_array(vertex.position)))
}

/// `gouraud.vert`: lit per vertex; the clamped colours are interpolated.
pub fn gouraud_vertex(u: &Uniforms, push: &ObjectPush, vertex: &SmoothVertex) -> VertexOut {
    let p_world = transform_point(&push.model(), Vec3::from_array(vertex.position));
    let n_world = normalize(transform3(&push.normal_matrix(), Vec3::from_array(vertex.normal)));
    let m = &u.materials[push.material as usize];
    let (front, back) = u.front_and_back(m, p_world.truncate(), n_world);
    VertexOut { clip: transform(&u.view_proj, p_world), varyings: pack_colors(front, back) }
}

/// `phong.vert`: world position and unit world normal out, to be interpolated.
pub fn phong_vertex(u: &Uniforms, push: &ObjectPush, vertex: &SmoothVertex) -> VertexOut {
    let p_world = transform_point(&push.model(), Vec3::from_array(vertex.position));
    let n_world = normalize(transform3(&push.normal_matrix(), Vec3::from_array(vertex.normal)));
    VertexOut { clip: transform(&u.view_proj, p_world), varyings: pack3(p_world.truncate(), n_world) }
}

/// `faceted.frag` and `gouraud.frag`: the front or back colour by `gl_FrontFacing`.
/// The alpha written as 1.0 is interpolated like the rest (perspective-correct Gouraud
/// alpha can come out as 0.99999994, which a float target shows).
pub fn color_fragment(v: &Varyings, front_facing: bool) -> Vec4 {
    let half = if front_facing { 0 } else { 4 };
    Vec4::new(v[half], v[half + 1], v[half + 2], v[half + 3])
}

/// `phong.frag`: renormalise, flip for two-sided back faces, evaluate the model.
pub fn phong_fragment(
    u: &Uniforms,
    material: &MaterialProducts,
    varyings: &Varyings,
    front_facing: bool,
) -> Vec4 {
    let p_world = Vec3::new(varyings[0], varyings[1], varyings[2]);
    let n_world = Vec3::new(varyings[3], varyings[4], varyings[5]);
    let mut n = normalize(n_world);
    if u.env.two_sided() && !front_facing {
        n = -n;
    }
    let v = u.env.view_vector(p_world);
    u.saturate(u.env.shade(material, p_world, n, v)).extend(1.0)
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

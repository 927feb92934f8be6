//! The faceted program, twin of `glsl/faceted.vert` and `glsl/faceted.frag`: each triangle
//! lit once, at its centroid with its face normal and the mean vertex colour, its colours
//! (and terms, and face normal) `flat`.

use std::ops::Range;

use glam::{Vec3, Vec4};
use rayon::prelude::*;

use super::Program;
use crate::draw::Geometry;
use crate::draw::gpu_types::{FacetedVertex, ObjectPush};
use crate::frame::attachments::PassGroups;
use crate::reference::ShadedVertex;
use crate::reference::raster::Viewport;
use crate::reference::stages::{
    FragmentOut, Layout, Uniforms, VARYINGS, Varyings, VertexOut, color_fragment, put3, transform,
    transform_point, transform3,
};
use crate::shading::{Interpolation, normalize};

/// Lit per triangle: one colour per triangle.
pub(crate) struct Faceted;

impl Program for Faceted {
    const MODE: Interpolation = Interpolation::Faceted;

    /// Front and back colours, the face normal (geometry passes) and the terms (term passes),
    /// all flat; then the world position (geometry passes), interpolated.
    fn layout(groups: PassGroups, _colors: bool) -> Layout {
        let (g, t) = (groups.geometry, groups.terms);
        let terms = 8 + if g { 3 } else { 0 };
        let flat = terms + if t { 24 } else { 0 };
        Layout {
            flat,
            total: flat + if g { 3 } else { 0 },
            position: g.then_some(flat),
            normal: g.then_some(8),
            terms: t.then_some(terms),
            color: None,
        }
    }

    /// `faceted.vert` ([`flat_outputs`], then [`position`]), unindexed: three vertices per
    /// triangle in the faceted stream, with the mean vertex colour (binding 1). Lit once per
    /// triangle: its three vertices carry the same centroid, normal and colour, so the vertex
    /// stage gives each of them the same colours.
    fn vertex_stage(
        u: &Uniforms,
        geometry: &Geometry,
        push: &ObjectPush,
        corners: Range<usize>,
        viewport: &Viewport,
    ) -> (Vec<ShadedVertex>, Vec<usize>) {
        let first = corners.start;
        let color = |i: usize| Vec3::from_array(geometry.faceted_color(first + i));
        let count = corners.len();
        let vertices = geometry.faceted[corners]
            .par_chunks_exact(3)
            .enumerate()
            .flat_map_iter(|(k, t)| {
                let c = [0, 1, 2].map(|i| color(3 * k + i));
                let shared = (0..3).all(|i| {
                    t[i].centroid == t[0].centroid && t[i].face_normal == t[0].face_normal && c[i] == c[0]
                });
                let _f = crate::shading::fmath::DenormalsFlushed::new();
                let flat = shared.then(|| flat_outputs(u, push, &t[0], c[0]));
                t.iter().zip(c).map(move |(v, c)| {
                    let mut varyings = flat.unwrap_or_else(|| flat_outputs(u, push, v, c));
                    let clip = position(u, push, v, &mut varyings);
                    ShadedVertex::new(VertexOut { clip, varyings }, viewport)
                })
            })
            .collect();
        (vertices, (0..count).collect())
    }

    /// `faceted.frag`: the flat face normal as is.
    fn fragment(u: &Uniforms, _push: &ObjectPush, varyings: &Varyings, front_facing: bool) -> FragmentOut {
        color_fragment(u, varyings, front_facing, false)
    }
}

/// The outputs of `faceted.vert` that depend only on the centroid, face normal and colour,
/// which the three vertices of a triangle share: the same for each of them, bit for bit.
fn flat_outputs(u: &Uniforms, push: &ObjectPush, vertex: &FacetedVertex, color: Vec3) -> Varyings {
    let p_world = transform_point(&push.model(), Vec3::from_array(vertex.centroid)).truncate();
    let n_world = normalize(transform3(&push.normal_matrix(), Vec3::from_array(vertex.face_normal)));
    let mut out = [0.0; VARYINGS];
    u.lit_varyings(&mut out, u.front_and_back(push, color, p_world, n_world));
    if let Some(at) = u.layout.normal {
        put3(&mut out, at, n_world);
    }
    out
}

/// `gl_Position` of `faceted.vert`, and the world position into `varyings` if the layout
/// has it.
fn position(u: &Uniforms, push: &ObjectPush, vertex: &FacetedVertex, varyings: &mut Varyings) -> Vec4 {
    let position = transform_point(&push.model(), Vec3::from_array(vertex.position));
    if let Some(at) = u.layout.position {
        put3(varyings, at, position.truncate());
    }
    transform(&u.view_proj, position)
}

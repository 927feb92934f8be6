//! The Gouraud program, twin of `glsl/gouraud.vert` and `glsl/gouraud.frag`: lit per vertex,
//! the clamped colours (and the terms) interpolated perspective-correctly.

use std::ops::Range;

use glam::Vec3;

use super::{Program, indexed_vertex_stage};
use crate::draw::Geometry;
use crate::draw::gpu_types::{ObjectPush, SmoothVertex};
use crate::frame::attachments::PassGroups;
use crate::reference::ShadedVertex;
use crate::reference::raster::Viewport;
use crate::reference::stages::{
    FragmentOut, Layout, Uniforms, VARYINGS, Varyings, VertexOut, color_fragment, put3, transform,
    transform_point, transform3,
};
use crate::shading::{Interpolation, normalize};

/// Lit per vertex.
pub(crate) struct Gouraud;

impl Program for Gouraud {
    const MODE: Interpolation = Interpolation::Gouraud;

    /// Front and back colours, world position and normal (geometry passes), the terms (term
    /// passes); none flat.
    fn layout(groups: PassGroups, _colors: bool) -> Layout {
        let (g, t) = (groups.geometry, groups.terms);
        let terms = 8 + if g { 6 } else { 0 };
        Layout {
            flat: 0,
            total: terms + if t { 24 } else { 0 },
            position: g.then_some(8),
            normal: g.then_some(11),
            terms: t.then_some(terms),
            color: None,
        }
    }

    fn vertex_stage(
        u: &Uniforms,
        geometry: &Geometry,
        push: &ObjectPush,
        corners: Range<usize>,
        viewport: &Viewport,
    ) -> (Vec<ShadedVertex>, Vec<usize>) {
        indexed_vertex_stage(u, geometry, push, corners, viewport, vertex)
    }

    /// `gouraud.frag`: the interpolated normal renormalised.
    fn fragment(u: &Uniforms, _push: &ObjectPush, varyings: &Varyings, front_facing: bool) -> FragmentOut {
        color_fragment(u, varyings, front_facing, true)
    }
}

/// `gouraud.vert`: lit per vertex with its colour `color` (binding 1); the clamped colours
/// (and the terms) are interpolated.
fn vertex(u: &Uniforms, push: &ObjectPush, vertex: &SmoothVertex, color: Vec3) -> VertexOut {
    let p_world = transform_point(&push.model(), Vec3::from_array(vertex.position));
    let n_world = normalize(transform3(&push.normal_matrix(), Vec3::from_array(vertex.normal)));
    let mut varyings = [0.0; VARYINGS];
    u.lit_varyings(&mut varyings, u.front_and_back(push, color, p_world.truncate(), n_world));
    if let (Some(p), Some(n)) = (u.layout.position, u.layout.normal) {
        put3(&mut varyings, p, p_world.truncate());
        put3(&mut varyings, n, n_world);
    }
    VertexOut { clip: transform(&u.view_proj, p_world), varyings }
}

//! The Phong program, twin of `glsl/phong.vert` and `glsl/phong.frag`: world position, normal
//! (and vertex colour) interpolated, the normal renormalised and the model evaluated per
//! fragment.

use std::ops::Range;

use glam::Vec3;

use super::{Program, indexed_vertex_stage};
use crate::draw::Geometry;
use crate::draw::gpu_types::{ObjectPush, SmoothVertex};
use crate::frame::attachments::PassGroups;
use crate::reference::ShadedVertex;
use crate::reference::raster::Viewport;
use crate::reference::stages::{
    FragmentOut, Layout, Uniforms, VARYINGS, Varyings, VertexOut, get3, put3, transform, transform_point,
    transform3,
};
use crate::shading::{Interpolation, normalize};

/// Lit per fragment.
pub(crate) struct Phong;

impl Program for Phong {
    const MODE: Interpolation = Interpolation::Phong;

    /// World position and normal, then the vertex colour where the scene uses colours; none
    /// flat. The passes need nothing more: the fragment stage has position, normal and terms.
    fn layout(_groups: PassGroups, colors: bool) -> Layout {
        Layout {
            flat: 0,
            total: if colors { 9 } else { 6 },
            position: Some(0),
            normal: Some(3),
            terms: None,
            color: colors.then_some(6),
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

    /// `phong.frag`: renormalise, flip for two-sided back faces, evaluate the model (and its
    /// terms) for the draw `push`, with the interpolated vertex colour.
    fn fragment(u: &Uniforms, push: &ObjectPush, varyings: &Varyings, front_facing: bool) -> FragmentOut {
        let p_world = get3(varyings, 0);
        let n_world = get3(varyings, 3);
        // Without FLAG_VERTEX_COLORS the shader never reads its colour.
        let c = u.layout.color.map_or(Vec3::ONE, |at| get3(varyings, at));
        let mut n = normalize(n_world);
        if u.env.two_sided() && !front_facing {
            n = -n;
        }
        let v = u.env.view_vector(p_world);
        let (color, terms) = u.shade_terms(push, c, p_world, n, v);
        FragmentOut {
            color: u.saturate(color).extend(1.0),
            position: p_world,
            normal: n,
            terms: terms.to_array(),
        }
    }
}

/// `phong.vert`: world position, unit world normal and the vertex colour `color` (binding 1)
/// out, to be interpolated.
fn vertex(u: &Uniforms, push: &ObjectPush, vertex: &SmoothVertex, color: Vec3) -> VertexOut {
    let p_world = transform_point(&push.model(), Vec3::from_array(vertex.position));
    let n_world = normalize(transform3(&push.normal_matrix(), Vec3::from_array(vertex.normal)));
    let mut varyings = [0.0; VARYINGS];
    put3(&mut varyings, 0, p_world.truncate());
    put3(&mut varyings, 3, n_world);
    if let Some(at) = u.layout.color {
        put3(&mut varyings, at, color);
    }
    VertexOut { clip: transform(&u.view_proj, p_world), varyings }
}

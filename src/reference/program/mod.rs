//! One program per interpolation mode, the way euc's `Pipeline` trait holds a pipeline
//! together: the vertex stage, the varyings it hands on (their [`Layout`], the flat ones
//! first) and the fragment stage that reads them, each the CPU twin of one pair of shaders
//! (`glsl/<mode>.vert`, `glsl/<mode>.frag`):
//!
//! * [`Faceted`] (`faceted.rs`): lit once per triangle, its colours `flat`;
//! * [`Gouraud`] (`gouraud.rs`): lit per vertex, the clamped colours interpolated;
//! * [`Phong`] (`phong.rs`): position and normal interpolated, lit per fragment.
//!
//! [`with_program`] is the one place a mode becomes its program; the pipeline is generic over
//! [`Program`] from there on. A new mode is a file here and a line in that `match` (and its
//! shaders in `glsl/` and their line in `vulkan::shader`); a new input of the fragment stage
//! is a field of [`Layout`] and a line of each program that passes it on. (On the device the
//! same pair of shaders is a `vulkan::shader::Program`, and its table there is the twin of
//! [`with_program`].)

mod faceted;
mod gouraud;
mod phong;

use std::ops::Range;

use glam::Vec3;
use rayon::prelude::*;

pub(super) use faceted::Faceted;
pub(super) use gouraud::Gouraud;
pub(super) use phong::Phong;

use super::ShadedVertex;
use super::raster::Viewport;
use super::stages::{FragmentOut, Layout, Uniforms, Varyings, VertexOut};
use crate::draw::Geometry;
use crate::draw::gpu_types::{ObjectPush, SmoothVertex};
use crate::frame::attachments::PassGroups;
use crate::shading::Interpolation;

/// A mode's vertex stage, varyings and fragment stage.
pub(super) trait Program: Sync {
    /// The mode this program renders.
    const MODE: Interpolation;

    /// Where the vertex stage puts its outputs, with those that the pass attachments of
    /// `groups` need, and the vertex colour if the scene uses `colors` and the fragment stage
    /// reads it.
    fn layout(groups: PassGroups, colors: bool) -> Layout;

    /// Input assembly and the vertex stage of the corners `corners` of `geometry` (indices
    /// into its index or triangle stream) for the draw `push`, each vertex shaded once: the
    /// shaded vertices and the corners as indices into them. A vertex's outputs do not depend
    /// on which others are shaded with it, so a draw shaded in parts gives the same bits as
    /// shaded whole.
    fn vertex_stage(
        u: &Uniforms,
        geometry: &Geometry,
        push: &ObjectPush,
        corners: Range<usize>,
        viewport: &Viewport,
    ) -> (Vec<ShadedVertex>, Vec<usize>);

    /// The fragment stage of the draw `push` at a fragment with the interpolated `varyings`.
    fn fragment(u: &Uniforms, push: &ObjectPush, varyings: &Varyings, front_facing: bool) -> FragmentOut;
}

/// Something done with a program, generically: what [`with_program`] runs.
pub(super) trait WithProgram {
    /// What it gives back.
    type Output;

    /// Does it with the program `P`.
    fn run<P: Program>(self) -> Self::Output;
}

/// Runs `job` with the program of `mode`: the one place a mode is mapped to its program.
pub(super) fn with_program<W: WithProgram>(mode: Interpolation, job: W) -> W::Output {
    match mode {
        Interpolation::Faceted => job.run::<Faceted>(),
        Interpolation::Gouraud => job.run::<Gouraud>(),
        Interpolation::Phong => job.run::<Phong>(),
    }
}

/// The layout of `mode`'s program (see [`Program::layout`]).
#[cfg(test)]
pub(super) fn layout(mode: Interpolation, groups: PassGroups, colors: bool) -> Layout {
    struct Of(PassGroups, bool);
    impl WithProgram for Of {
        type Output = Layout;
        fn run<P: Program>(self) -> Layout {
            P::layout(self.0, self.1)
        }
    }
    with_program(mode, Of(groups, colors))
}

/// The vertex stage `vertex` of an indexed draw of smooth vertices (Gouraud, Phong): the
/// corners `corners` of the index stream, once per vertex they read.
fn indexed_vertex_stage(
    u: &Uniforms,
    geometry: &Geometry,
    push: &ObjectPush,
    corners: Range<usize>,
    viewport: &Viewport,
    vertex: fn(&Uniforms, &ObjectPush, &SmoothVertex, Vec3) -> VertexOut,
) -> (Vec<ShadedVertex>, Vec<usize>) {
    let indices = &geometry.indices[corners];
    let shade = |i: usize| {
        let _f = crate::shading::fmath::DenormalsFlushed::new();
        let color = Vec3::from_array(geometry.color(i));
        ShadedVertex::new(vertex(u, push, &geometry.vertices[i], color), viewport)
    };
    let lo = *indices.iter().min().expect("draws are not empty") as usize;
    let hi = *indices.iter().max().expect("draws are not empty") as usize;
    if hi - lo < 2 * indices.len() {
        // The corners read a compact range (as meshes' do): shade all of it.
        let vertices = (lo..=hi).into_par_iter().map(shade).collect();
        return (vertices, indices.iter().map(|&i| i as usize - lo).collect());
    }
    // Scattered: shade the distinct vertices only, so that the work and memory stay those of
    // the batch.
    let mut distinct: Vec<u32> = indices.to_vec();
    distinct.par_sort_unstable();
    distinct.dedup();
    let vertices = distinct.par_iter().map(|&i| shade(i as usize)).collect();
    let slot = |i: &u32| distinct.binary_search(i).expect("every index is among the distinct ones");
    (vertices, indices.iter().map(slot).collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reference::stages::VARYINGS;

    #[test]
    fn every_layout_fits_the_varyings_and_keeps_its_outputs_apart() {
        for mode in Interpolation::ALL {
            for (g, t, colors) in (0..8).map(|i| (i & 1 != 0, i & 2 != 0, i & 4 != 0)) {
                let l = layout(mode, PassGroups { geometry: g, terms: t }, colors);
                let what = format!("{mode} geometry={g} terms={t} colors={colors}");
                assert!(l.flat <= l.total && l.total <= VARYINGS, "{what}: {l:?}");
                // Each output's floats, which must lie inside the total and not overlap.
                let mut used = vec![false; l.total];
                let colours = if mode == Interpolation::Phong { None } else { Some(0) };
                let outputs = [(colours, 8), (l.position, 3), (l.normal, 3), (l.terms, 24), (l.color, 3)];
                for (at, len) in outputs {
                    for i in at.into_iter().flat_map(|at| at..at + len) {
                        assert!(i < l.total && !used[i], "{what}: float {i} of {l:?}");
                        used[i] = true;
                    }
                }
                assert_eq!(l.position.is_some(), g || mode == Interpolation::Phong, "{what}");
                assert_eq!(l.terms.is_some(), t && mode != Interpolation::Phong, "{what}");
                assert_eq!(l.color.is_some(), colors && mode == Interpolation::Phong, "{what}");
            }
        }
    }
}

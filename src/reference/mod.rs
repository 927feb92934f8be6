//! The CPU reference renderer: the same pipeline as the Vulkan path, from the same
//! [`Scene`] to the same [`Frame`], written to be read as a specification of what lavapipe
//! (llvmpipe of Mesa 22.3 and 25.0) computes, and held to its output bit for bit where that is
//! possible. Where the two builds differ, the stage reads its [`Profile`] (`profile`).
//!
//! The stages, one module each, in pipeline order:
//!
//! 1. **vertex** (`program/`, one program per mode, what they share in `stages`):
//!    `faceted.vert`, `gouraud.vert`, `phong.vert`, mirrored line by line, lighting through
//!    [`crate::shading`] (the twin of `shading.glsl`);
//! 2. **clipping** (`clip`) against `−w ≤ x, y ≤ w`, `0 ≤ z ≤ w`, a port of the draw
//!    module's clipper;
//! 3. **viewport transform, triangle setup, rasterisation** (`raster`): window coordinates
//!    snapped to 1/256 pixel (round-half-even), int64 edge functions with the top-left rule in
//!    Vulkan's y-down framebuffer, zero-area triangles dropped after snapping, facing and
//!    culling from the snapped area's sign, pixel centres at +0.5, the standard 4x sample
//!    positions;
//! 4. **interpolation** (`interp`): llvmpipe's float plane equations from the unsnapped
//!    positions, perspective-correct, the first vertex provoking;
//! 5. **fragment** (the same programs): `faceted.frag`, `gouraud.frag`, `phong.frag` (with
//!    `gl_FrontFacing` for two-sided lighting), once per pixel at its centre, also with MSAA;
//! 6. **depth test** D32, LESS, cleared to 1.0, depth clamped to [0, 1];
//! 7. **output** (`output`): UNORM8 or sRGB8 or float, the MSAA resolve.
//!
//! The rules it follows to match lavapipe (`shared/research/lavapipe-conformance.md`):
//! every float operation in the order and rounding llvmpipe uses (vtn-order `M·v`,
//! `v / sqrt(dot)`, `dot` as `(x + y) + z`), FMA exactly at llvmpipe's `llvm.fmuladd` sites
//! and only when the host has FMA (`fmath::mad`), llvmpipe's polynomial `pow`
//! (`fmath::pow`), NIR's rewrites where it makes them (see `shading::attenuation`), and
//! llvmpipe's own output encoders. Measured against lavapipe 22.3.6 on this machine, with and
//! without FMA (`GALLIUM_OVERRIDE_CPU_CAPS=sse4.1`): identical colour and depth bits in every
//! scene tried, unclipped and clipped, UNORM, sRGB and float, 1 and 4 samples
//! (`examples/ref_vs_gpu.rs`). The gates of [`crate::check::compare`] stay tolerant all the same:
//! a Mesa upgrade, a shader edit or another CPU (`rsqrtps` differs between vendors) can move
//! single LSBs. Denormals: llvmpipe runs its shaders and triangle setup with the CPU's FTZ
//! and DAZ bits set (measured: the vertex stage flushes too, whatever the source comments
//! say), and so does the reference (`fmath::DenormalsFlushed`) — visible only in
//! the unclamped term passes, where a specular term of 1e-39 would otherwise survive.
//!
//! Work is split into 64×64-pixel tiles rendered in parallel (rayon), the triangles fed to them
//! in batches of 262,144 (`BATCH`, so that memory is bounded by the image, not the scene); every
//! tile sees the triangles in submission order, so the result does not depend on the thread
//! count. The
//! depth test only records which triangle is visible at each sample; the fragment stage then
//! runs once per visible (pixel, triangle), which gives the same colours as shading every
//! fragment that passes the test, because the shaders have no side effects.

pub(crate) mod clip;
pub(crate) mod interp;
pub(crate) mod output;
pub(crate) mod profile;
mod program;
pub(crate) mod raster;
pub(crate) mod stages;
mod tiles;

pub use profile::{LavapipeVersion, MESA_22_3, MESA_25_0, PROFILES, Profile};
pub use raster::SAMPLE_POSITIONS_4X;

use std::sync::atomic::{AtomicBool, Ordering};

use rayon::prelude::*;

use crate::draw::DrawList;
use crate::draw::view;
use crate::frame::{Frame, Pixels, RenderOptions};
use crate::scene::Scene;
use crate::shading::Environment;
use crate::shading::material::MaterialSpectra;

use crate::frame::attachments::ColorFormat;
use crate::frame::passes::{Attachments, Viewpoint, all_present};
use clip::{clip_mask, clip_triangle};
use program::{Program, WithProgram};
use raster::{PostVertex, SetupState, Triangle, Viewport, setup_triangle};
use stages::{Uniforms, VertexOut};

/// A per-pixel yes/no image, row 0 at the top.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Mask {
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// Row-major.
    pub bits: Vec<bool>,
}

impl Mask {
    /// An all-false mask.
    pub fn new(width: u32, height: u32) -> Mask {
        Mask { width, height, bits: vec![false; (width * height) as usize] }
    }

    /// The bit of pixel `(x, y)`.
    pub fn get(&self, x: u32, y: u32) -> bool {
        self.bits[(y * self.width + x) as usize]
    }

    /// Number of set pixels.
    pub fn count(&self) -> usize {
        self.bits.iter().filter(|&&b| b).count()
    }
}

/// A reference render with what a comparison needs to know about it.
#[derive(Debug, Clone)]
pub struct Rendered {
    /// The rendered image (and depth, when asked for).
    pub frame: Frame,
    /// Pixels where at least one sample was written by a triangle.
    pub coverage: Mask,
    /// Pixels with a sample point (single-sample: the centre) within [`EDGE_BAND_PX`] of an
    /// edge of a drawn triangle.
    pub edge_band: Mask,
    /// Whether any triangle was clipped (its coverage is then only held to the band).
    pub clipped: bool,
}

/// Half-width of the edge band, in pixels: coverage may legitimately differ where a pixel
/// centre is this close to an edge (2 sub-pixel steps of llvmpipe's 1/256 grid).
pub const EDGE_BAND_PX: f64 = 2.0 / 256.0;

/// Renders `scene` as lavapipe would (the [default](Profile::default) profile's).
pub fn render(scene: &Scene, options: &RenderOptions) -> Frame {
    render_pipeline(scene, options, &Profile::default(), false).frame
}

/// Renders a spectral `scene` with the equation evaluated literally per wavelength wherever
/// the mode evaluates it (per triangle, per vertex, per pixel: on every one of the 471 bins,
/// then integrated into linear sRGB, then clamped), instead of from the products that the
/// GPU and [`render`] read (`shading::Environment::spectral_products`). The two differ by
/// the order of float roundings only; this one is the check of that. An RGB scene renders as
/// [`render`] renders it.
///
/// # Panics
/// If a draw of the spectral scene uses vertex colours ([`Scene::check_spectral`]).
pub fn render_per_wavelength(scene: &Scene, options: &RenderOptions) -> Frame {
    render_in_batches(scene, options, &Profile::default(), false, BATCH, true).frame
}

/// Renders `scene` and also returns its coverage mask and edge band.
pub fn render_with_masks(scene: &Scene, options: &RenderOptions) -> Rendered {
    render_pipeline(scene, options, &Profile::default(), true)
}

/// [`render_with_masks`] as the lavapipe of `profile` would render.
pub fn render_with_masks_as(scene: &Scene, options: &RenderOptions, profile: &Profile) -> Rendered {
    render_pipeline(scene, options, profile, true)
}

fn render_pipeline(scene: &Scene, options: &RenderOptions, profile: &Profile, with_band: bool) -> Rendered {
    render_in_batches(scene, options, profile, with_band, BATCH, false)
}

/// [`render_pipeline`] with the back end fed `batch` triangles at a time (tests use small ones),
/// shading `per_wavelength` in a spectral scene ([`render_per_wavelength`]).
fn render_in_batches(
    scene: &Scene,
    options: &RenderOptions,
    profile: &Profile,
    with_band: bool,
    batch: usize,
    per_wavelength: bool,
) -> Rendered {
    let job = Render { scene, options, profile, with_band, batch, per_wavelength };
    program::with_program(scene.shading.interpolation, job)
}

/// One render, to be run with its mode's program.
struct Render<'a> {
    scene: &'a Scene,
    options: &'a RenderOptions,
    profile: &'a Profile,
    with_band: bool,
    batch: usize,
    per_wavelength: bool,
}

impl WithProgram for Render<'_> {
    type Output = Rendered;

    fn run<P: Program>(self) -> Rendered {
        let Render { scene, options, profile, with_band, batch, per_wavelength } = self;
        let image = &scene.image;
        let target = ColorFormat::new(options.format, image.color);
        let list = DrawList::new(scene, P::MODE);
        debug_assert_eq!(list.interpolation, P::MODE, "the draw list of the program's streams");
        let materials = view::material_products(scene);
        let groups = options.passes.groups();
        let spectra = (per_wavelength && scene.ambient_spectrum.is_some()).then(|| material_spectra(scene));
        let uniforms = Uniforms {
            view_proj: glam::Mat4::from_cols_array_2d(&view::frame_uniforms(scene, &[]).view_proj),
            env: Environment { pow_zero_test: profile.pow_zero_test, ..view::environment(scene) },
            materials: &materials,
            per_wavelength: spectra.as_deref(),
            clamp: target.clamps(),
            layout: P::layout(groups, view::uses_vertex_colors(scene)),
        };
        let state = SetupState {
            viewport: Viewport::full(image.width, image.height),
            samples: image.samples,
            cull: scene.shading.cull,
            flat: uniforms.layout.flat,
            varyings: uniforms.layout.total,
            groups,
        };
        let tiles = tiles::Raster::<P> {
            state: &state,
            uniforms: &uniforms,
            list: &list,
            target,
            background: image.clear_color(),
            with_band,
            // The passes' coverage, single-sample (as on the device).
            read_depth: (options.read_depth || groups.coverage_from_depth()) && image.samples == 1,
            program: std::marker::PhantomData,
        };
        let mut visibility = tiles.visibility();
        let clipped = geometry::<P>(&list, &uniforms, &state, batch, &mut |triangles| {
            tiles.add(&mut visibility, triangles)
        });
        let out = tiles.finish(visibility);
        rendered(scene, options, target, out, clipped)
    }
}

/// The materials' spectra by row, for the equation evaluated per wavelength.
fn material_spectra(scene: &Scene) -> Vec<&MaterialSpectra> {
    scene
        .materials
        .iter()
        .map(|m| m.spectra.as_deref().expect("a spectral scene's materials have spectra"))
        .collect()
}

/// The frame of the back end's images `out`: the passes from its attachments, the colour
/// unpremultiplied where the image is transparent, the depth where asked for.
fn rendered(
    scene: &Scene,
    options: &RenderOptions,
    target: ColorFormat,
    out: tiles::Output,
    clipped: bool,
) -> Rendered {
    let image = &scene.image;
    let coverage = std::sync::OnceLock::new();
    let attachments = Attachments {
        coverage: &coverage,
        width: image.width,
        height: image.height,
        samples: image.samples,
        viewpoint: Viewpoint::of(&scene.camera),
        depth: out.depth.as_deref(),
        geometry: all_present(out.geometry.each_ref().map(|g| g.as_deref())),
        terms: all_present(out.terms.each_ref().map(|t| t.as_deref())),
    };
    let passes = attachments.passes(options.passes);
    let mut color = match target {
        ColorFormat::Float32 => Pixels::Rgba32F(out.color_f32.expect("float target")),
        _ => Pixels::Rgba8(out.color_u8.expect("8-bit target")),
    };
    if image.transparent() {
        match &mut color {
            Pixels::Rgba32F(img) => target.unpremultiply(bytemuck::cast_slice_mut(img.as_mut())),
            Pixels::Rgba8(img) => target.unpremultiply(img.as_mut()),
        }
    }
    Rendered {
        frame: Frame { color, depth: out.depth.filter(|_| options.read_depth), passes },
        coverage: out.coverage,
        edge_band: out.edge_band,
        clipped,
    }
}

/// A vertex after the vertex stage, the viewport transform and the clip test.
/// About how many bytes [`render`] needs besides the scene itself, for a frame with
/// `passes` pass images: per sample a depth and a triangle number; per pixel the colour and
/// each pass, as floats; and the triangles held at once (those of one batch, 262,144, and
/// those some sample still shows, at most one per sample), each with its set-up edges and
/// plane equations and its vertices' outputs. Bounded by the image size, whatever the
/// triangle count.
pub fn working_memory(scene: &Scene, passes: usize) -> u64 {
    let image = &scene.image;
    let pixels = u64::from(image.width) * u64::from(image.height);
    let samples = u64::from(image.samples);
    let triangles = scene.triangle_count() as u64;
    let held = triangles.min(BATCH as u64) + triangles.min(pixels * samples);
    let per_triangle = std::mem::size_of::<Triangle>()
        + 3 * std::mem::size_of::<f32>() * stages::VARYINGS
        + 3 * std::mem::size_of::<ShadedVertex>();
    pixels * (samples * 8 + 16 + 16 * passes as u64) + held * per_triangle as u64
}

#[derive(Debug, Clone, Copy)]
struct ShadedVertex {
    post: PostVertex,
    clip_mask: u8,
}

impl ShadedVertex {
    /// The vertex stage's `out` after the viewport transform and the clip test.
    fn new(out: VertexOut, viewport: &Viewport) -> ShadedVertex {
        ShadedVertex {
            post: PostVertex { clip: out.clip, window: viewport.window(out.clip), varyings: out.varyings },
            clip_mask: clip_mask(out.clip),
        }
    }
}

/// Triangles per batch (262,144): the back end gets the set-up triangles in batches of about this many,
/// so that the reference holds one batch's vertex outputs and triangles at a time (plus those
/// still visible from earlier batches, at most one per sample), not the whole scene's.
const BATCH: usize = 1 << 18;

/// The vertex stage, primitive assembly, clipping and triangle setup of every draw, in
/// submission order, handed to `consume` in batches of at least `batch` triangles (the last
/// one smaller) across draws; whether any triangle was clipped.
fn geometry<P: Program>(
    list: &DrawList,
    u: &Uniforms,
    state: &SetupState,
    batch: usize,
    consume: &mut dyn FnMut(&[Triangle]),
) -> bool {
    let mut triangles = Vec::new();
    let any_clipped = AtomicBool::new(false);
    for (draw_index, d) in list.draws.iter().enumerate() {
        for first in (0..d.count as usize).step_by(3 * batch) {
            let corners_here = first..(first + 3 * batch).min(d.count as usize);
            let geometry = &list.geometries[d.geometry];
            let range = d.first as usize + corners_here.start..d.first as usize + corners_here.end;
            let (vertices, corners) = P::vertex_stage(u, geometry, &d.push, range, &state.viewport);
            let assembled = corners.par_chunks_exact(3).flat_map_iter(|t| {
                let _f = crate::shading::fmath::DenormalsFlushed::new();
                assemble(state, [&vertices[t[0]], &vertices[t[1]], &vertices[t[2]]], draw_index as u32)
            });
            triangles.par_extend(assembled.map(|(t, was_clipped)| {
                if was_clipped {
                    any_clipped.store(true, Ordering::Relaxed);
                }
                t
            }));
            if triangles.len() >= batch {
                consume(&triangles);
                // Cleared, not dropped: the next batch reuses the memory.
                triangles.clear();
            }
        }
    }
    if !triangles.is_empty() {
        consume(&triangles);
    }
    any_clipped.load(Ordering::Relaxed)
}

/// The triangles one input triangle becomes, each with whether it is a piece of a clipped
/// one. (An iterator rather than a `Vec`, so that the common case allocates nothing.)
struct Assembled {
    unclipped: Option<Triangle>,
    clipped: std::vec::IntoIter<Triangle>,
}

impl Iterator for Assembled {
    type Item = (Triangle, bool);

    fn next(&mut self) -> Option<(Triangle, bool)> {
        match self.unclipped.take() {
            Some(t) => Some((t, false)),
            None => self.clipped.next().map(|t| (t, true)),
        }
    }
}

/// Trivial accept or reject, else clip; then set up what is left.
fn assemble(state: &SetupState, v: [&ShadedVertex; 3], draw: u32) -> Assembled {
    let masks = v.map(|s| s.clip_mask);
    let mut out = Assembled { unclipped: None, clipped: Vec::new().into_iter() };
    if masks.iter().all(|&m| m == 0) {
        out.unclipped = setup_triangle(state, v.map(|s| &s.post), draw);
    } else if masks[0] & masks[1] & masks[2] == 0 {
        // Not entirely outside one plane: clip.
        let pieces = clip_triangle(&state.viewport, state.flat, v.map(|s| &s.post), masks);
        let setup = pieces.iter().filter_map(|[a, b, c]| setup_triangle(state, [a, b, c], draw));
        out.clipped = setup.collect::<Vec<_>>().into_iter();
    }
    out
}

#[cfg(test)]
mod tests;

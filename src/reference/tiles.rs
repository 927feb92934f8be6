//! The per-pixel back end, tile by tile: coverage and depth test (a visibility buffer per
//! sample), then the fragment stage once per visible (pixel, triangle), output conversion and
//! the MSAA resolve. Tiles run in parallel; inside a tile, triangles go in submission order.
//!
//! Triangles come in batches ([`Raster::add`]); each is depth-tested into the tiles' buffers,
//! which persist across batches, and then only the triangles still visible at some sample are
//! kept (renumbered in order), so that what is held is bounded by the samples plus one batch,
//! whatever the scene's size. The fragment stage runs once all are in ([`Raster::finish`]).

use std::marker::PhantomData;

use glam::Vec4;
use image::{Rgba32FImage, RgbaImage};
use rayon::prelude::*;

use super::output::Texel;
use super::program::Program;
use super::raster::{FIXED_ONE, PixelRect, SAMPLE_POSITIONS_4X, SetupState, Triangle, sample_positions};
use super::stages::{FragmentOut, Uniforms};
use super::{EDGE_BAND_PX, Mask};
use crate::draw::DrawList;
use crate::frame::attachments::{ColorFormat, DEPTH_CLEAR, id_word, term_word};
use crate::shading::fmath::DenormalsFlushed;

/// Tile edge in pixels (llvmpipe bins into 64×64 tiles too; here it only splits the work).
const TILE: i32 = 64;

/// No triangle at this sample.
const NONE: u32 = u32::MAX;

/// Everything the back end reads, for the fragment stage of the program `P`.
pub(super) struct Raster<'a, P: Program> {
    pub state: &'a SetupState,
    pub uniforms: &'a Uniforms<'a>,
    pub list: &'a DrawList,
    pub target: ColorFormat,
    pub background: Vec4,
    pub with_band: bool,
    pub read_depth: bool,
    pub program: PhantomData<P>,
}

/// The assembled images.
pub(super) struct Output {
    pub color_u8: Option<RgbaImage>,
    pub color_f32: Option<Rgba32FImage>,
    pub depth: Option<Vec<f32>>,
    pub coverage: Mask,
    pub edge_band: Mask,
    /// The geometry attachments' single-sample words, four per pixel, packed as the device
    /// packs them (position bits and [`id_word`], normal bits and material ID).
    pub geometry: [Option<Vec<u32>>; 2],
    /// The term attachments, packed as the device packs them ([`term_word`]).
    pub terms: [Option<Vec<f32>>; 3],
}

/// One pixel's values of the pass attachments.
#[derive(Debug, Clone, Copy, Default)]
struct PassTexels {
    geometry: [[u32; 4]; 2],
    terms: [[f32; 4]; 3],
}

/// A tile's depth buffer and, per sample, the triangle visible there (`NONE`: none).
struct TileDepth {
    rect: PixelRect,
    /// Pixels per row.
    width: usize,
    depth: Vec<f32>,
    visible: Vec<u32>,
    /// Pixels near an edge of any triangle so far (empty without the band).
    band: Vec<bool>,
}

/// What the depth test has found so far: every tile's buffers, and the triangles visible at
/// one sample or more (numbered as the tiles' `visible` entries number them).
pub(super) struct Visibility {
    tiles_x: i32,
    tiles: Vec<TileDepth>,
    triangles: Vec<Triangle>,
}

/// One tile's results, row-major inside the tile.
struct TileOut {
    rect: PixelRect,
    texels: Vec<Texel>,
    depth: Vec<f32>,
    coverage: Vec<bool>,
    band: Vec<bool>,
    /// Empty without pass attachments.
    passes: Vec<PassTexels>,
}

impl<P: Program> Raster<'_, P> {
    /// Cleared buffers for every tile, no triangles.
    pub fn visibility(&self) -> Visibility {
        let (width, height) = (self.state.viewport.width as i32, self.state.viewport.height as i32);
        let tiles_x = (width + TILE - 1) / TILE;
        let tiles_y = (height + TILE - 1) / TILE;
        let samples = self.state.samples as usize;
        let tiles = (0..tiles_x * tiles_y)
            .map(|i| {
                let (tx, ty) = (i % tiles_x, i / tiles_x);
                let rect = PixelRect {
                    x0: tx * TILE,
                    y0: ty * TILE,
                    x1: ((tx + 1) * TILE).min(width) - 1,
                    y1: ((ty + 1) * TILE).min(height) - 1,
                };
                let tw = (rect.x1 - rect.x0 + 1) as usize;
                let n = tw * (rect.y1 - rect.y0 + 1) as usize;
                TileDepth {
                    rect,
                    width: tw,
                    depth: vec![DEPTH_CLEAR; n * samples],
                    visible: vec![NONE; n * samples],
                    band: vec![false; if self.with_band { n } else { 0 }],
                }
            })
            .collect();
        Visibility { tiles_x, tiles, triangles: Vec::new() }
    }

    /// Depth-tests the next batch of triangles (in submission order) into every tile, then
    /// keeps, of the triangles so far, those some sample shows.
    pub fn add(&self, v: &mut Visibility, batch: &[Triangle]) {
        let base = v.triangles.len();
        let bins = self.bin(batch, base as u32, v.tiles_x, v.tiles.len() as i32 / v.tiles_x);
        v.tiles.par_iter_mut().zip(bins).for_each(|(tile, bin)| self.test(tile, &bin, batch, base));
        v.keep_visible(batch);
    }

    /// The fragment stage of every tile over what the depth test left, and the images.
    pub fn finish(&self, v: Visibility) -> Output {
        let (width, height) = (self.state.viewport.width, self.state.viewport.height);
        let Visibility { tiles, triangles, .. } = v;
        let tiles: Vec<TileOut> = tiles.into_par_iter().map(|tile| self.shade(tile, &triangles)).collect();
        self.assemble(width, height, &tiles)
    }

    /// The pixels a triangle can touch: its bounding box, one pixel wider for the band.
    fn reach(&self, t: &Triangle) -> PixelRect {
        if !self.with_band {
            return t.bbox;
        }
        let (w, h) = (self.state.viewport.width as i32, self.state.viewport.height as i32);
        PixelRect {
            x0: (t.bbox.x0 - 1).max(0),
            y0: (t.bbox.y0 - 1).max(0),
            x1: (t.bbox.x1 + 1).min(w - 1),
            y1: (t.bbox.y1 + 1).min(h - 1),
        }
    }

    /// The batch's triangles per tile, in submission order, numbered from `base`.
    fn bin(&self, batch: &[Triangle], base: u32, tiles_x: i32, tiles_y: i32) -> Vec<Vec<u32>> {
        let mut bins = vec![Vec::new(); (tiles_x * tiles_y) as usize];
        for (i, t) in (base..).zip(batch) {
            let r = self.reach(t);
            for ty in r.y0 / TILE..=r.y1 / TILE {
                for tx in r.x0 / TILE..=r.x1 / TILE {
                    bins[(ty * tiles_x + tx) as usize].push(i);
                }
            }
        }
        bins
    }

    /// Coverage and depth test of the binned triangles (numbered from `base`) of the batch over
    /// one tile, and their edge band.
    fn test(&self, tile: &mut TileDepth, bin: &[u32], batch: &[Triangle], base: usize) {
        // The rasterizer threads' FTZ and DAZ (see `fmath`).
        let _flushed = DenormalsFlushed::new();
        let rect = tile.rect;
        for &ti in bin {
            let t = &batch[ti as usize - base];
            if let Some(r) = t.bbox.intersect(&rect) {
                self.depth_test(t, ti, &r, tile);
            }
        }
        if self.with_band {
            self.band(tile, bin.iter().map(|&ti| &batch[ti as usize - base]));
        }
    }

    /// The fragment stage, output conversion and resolve of one tile.
    fn shade(&self, tile: TileDepth, triangles: &[Triangle]) -> TileOut {
        let _flushed = DenormalsFlushed::new();
        let samples = self.state.samples as usize;
        let rect = tile.rect;
        let tw = (rect.x1 - rect.x0 + 1) as usize;
        let th = (rect.y1 - rect.y0 + 1) as usize;
        let TileDepth { depth, visible, band, .. } = tile;
        let clear = self.target.clear(self.background);
        let groups = self.state.groups;
        let with_passes = groups.geometry || groups.terms;
        let mut texels = Vec::with_capacity(tw * th);
        let mut passes = Vec::with_capacity(if with_passes { tw * th } else { 0 });
        let mut coverage = vec![false; tw * th];
        let mut sample_texels = vec![clear; samples];
        let mut sample_outs: Vec<Option<FragmentOut>> = vec![None; samples];
        for py in rect.y0..=rect.y1 {
            for px in rect.x0..=rect.x1 {
                let p = (py - rect.y0) as usize * tw + (px - rect.x0) as usize;
                let ids = &visible[p * samples..(p + 1) * samples];
                let mut last: Option<(u32, Texel, FragmentOut)> = None;
                for (s, &id) in ids.iter().enumerate() {
                    (sample_texels[s], sample_outs[s]) = match (id, last) {
                        (NONE, _) => (clear, None),
                        (id, Some((prev, texel, out))) if prev == id => (texel, Some(out)),
                        (id, _) => {
                            let out = self.fragment(&triangles[id as usize], px, py);
                            let texel = self.target.store(out.color);
                            last = Some((id, texel, out));
                            (texel, Some(out))
                        }
                    };
                }
                coverage[p] = ids.iter().any(|&id| id != NONE);
                texels.push(if samples == 1 {
                    sample_texels[0]
                } else {
                    self.target.resolve(&sample_texels)
                });
                if with_passes {
                    passes.push(self.pass_texels(ids, &sample_outs, triangles));
                }
            }
        }
        let depth = if self.read_depth { depth } else { Vec::new() };
        TileOut { rect, texels, depth, coverage, band, passes }
    }

    /// The pass attachments of one pixel from its samples' triangles (`ids`) and fragments.
    /// The terms are resolved like a float colour target (zeros where no triangle is); the
    /// geometry comes from the first covered sample in sample order (`glsl/pick.frag`), its
    /// IDs' third channel counting the covered samples.
    fn pass_texels(&self, ids: &[u32], outs: &[Option<FragmentOut>], triangles: &[Triangle]) -> PassTexels {
        let mut texels = PassTexels::default();
        let groups = self.state.groups;
        if groups.terms {
            // Each sample's twelve term channels, packed into the three attachments.
            let packed: Vec<[[f32; 4]; 3]> = outs
                .iter()
                .map(|o| {
                    let mut words = [[0.0; 4]; 3];
                    if let Some(o) = o {
                        for (k, term) in o.terms.iter().enumerate() {
                            for c in 0..3 {
                                let (a, w) = term_word(k, c);
                                words[a][w] = term[c];
                            }
                        }
                    }
                    words
                })
                .collect();
            for (a, texel) in texels.terms.iter_mut().enumerate() {
                let samples: Vec<Texel> = packed.iter().map(|p| Texel::F32(p[a])).collect();
                let resolved =
                    if samples.len() == 1 { samples[0] } else { ColorFormat::Float32.resolve(&samples) };
                let Texel::F32(v) = resolved else { unreachable!("a float texel") };
                *texel = v;
            }
        }
        if groups.geometry {
            let covered = ids.iter().filter(|&&id| id != NONE).count() as u32;
            if let Some(first) = ids.iter().position(|&id| id != NONE) {
                let out = outs[first].expect("a covered sample has its fragment");
                let push = &self.list.draws[triangles[ids[first] as usize].draw as usize].push;
                let [p, n] = [out.position, out.normal].map(|v| v.to_array().map(f32::to_bits));
                texels.geometry = [
                    [p[0], p[1], p[2], id_word::new(push.object_id, covered)],
                    [n[0], n[1], n[2], push.material_id],
                ];
            }
        }
        texels
    }

    /// Coverage and the depth test (LESS, write on) of one triangle over `r` ⊂ the tile.
    #[allow(clippy::needless_range_loop)]
    fn depth_test(&self, t: &Triangle, id: u32, r: &PixelRect, buffer: &mut TileDepth) {
        let samples = self.state.samples as usize;
        if samples == 1 {
            return self.depth_test_1x(t, id, r, buffer);
        }
        let (tile, tw) = (buffer.rect, buffer.width);
        let (depth, visible) = (&mut buffer.depth[..], &mut buffer.visible[..]);
        for py in r.y0..=r.y1 {
            for px in r.x0..=r.x1 {
                let p = (py - tile.y0) as usize * tw + (px - tile.x0) as usize;
                for s in 0..samples {
                    let (x, y) = self.state.sample_point(px, py, s);
                    if !t.covers(x, y) {
                        continue;
                    }
                    // With MSAA the depth plane has a0 at pixel (0,0)'s corner and is evaluated
                    // at the sample's offset.
                    let [sx, sy] = SAMPLE_POSITIONS_4X[s];
                    let z = t.interpolants.depth(px as f32 + sx, py as f32 + sy);
                    let i = p * samples + s;
                    if z < depth[i] {
                        depth[i] = z;
                        visible[i] = id;
                    }
                }
            }
        }
    }

    /// [`Self::depth_test`] for single-sample targets, stepping the edge functions along
    /// each row (`E(x + 1) = E(x) − dcdx·256`) instead of evaluating them afresh.
    fn depth_test_1x(&self, t: &Triangle, id: u32, r: &PixelRect, buffer: &mut TileDepth) {
        let (tile, tw) = (buffer.rect, buffer.width);
        let (depth, visible) = (&mut buffer.depth[..], &mut buffer.visible[..]);
        let step = t.edges.map(|e| e.dcdx * FIXED_ONE);
        for py in r.y0..=r.y1 {
            let (x, y) = self.state.sample_point(r.x0, py, 0);
            let mut e = t.edges.map(|edge| edge.at(x, y));
            let row = (py - tile.y0) as usize * tw;
            for px in r.x0..=r.x1 {
                if e[0] > 0 && e[1] > 0 && e[2] > 0 {
                    let z = t.interpolants.depth(px as f32, py as f32);
                    let i = row + (px - tile.x0) as usize;
                    if z < depth[i] {
                        depth[i] = z;
                        visible[i] = id;
                    }
                }
                for k in 0..3 {
                    e[k] -= step[k];
                }
            }
        }
    }

    /// The fragment stage of triangle `t` at pixel `(px, py)`: interpolated at the pixel
    /// centre (1x: the integer grid point; 4x: a0 is at the corner, so +0.5).
    fn fragment(&self, t: &Triangle, px: i32, py: i32) -> FragmentOut {
        let centre = if self.state.samples == 1 { 0.0 } else { 0.5 };
        let varyings = t.interpolants.varyings(px as f32 + centre, py as f32 + centre);
        let push = &self.list.draws[t.draw as usize].push;
        P::fragment(self.uniforms, push, &varyings, t.front_facing)
    }

    /// Pixels of the tile with a sample point (1x: the centre) within [`EDGE_BAND_PX`] of a
    /// triangle's edge.
    fn band<'t>(&self, tile: &mut TileDepth, triangles: impl Iterator<Item = &'t Triangle>) {
        let (rect, tw) = (tile.rect, tile.width);
        let positions = sample_positions(self.state.samples);
        for t in triangles {
            let Some(r) = self.reach(t).intersect(&rect) else { continue };
            let v = t.window_xy.map(|p| [p[0] as f64, p[1] as f64]);
            for py in r.y0..=r.y1 {
                for px in r.x0..=r.x1 {
                    let near = positions.iter().any(|[sx, sy]| {
                        let c = [px as f64 + *sx as f64, py as f64 + *sy as f64];
                        (0..3).any(|i| segment_distance(c, v[i], v[(i + 1) % 3]) <= EDGE_BAND_PX)
                    });
                    if near {
                        tile.band[(py - rect.y0) as usize * tw + (px - rect.x0) as usize] = true;
                    }
                }
            }
        }
    }

    fn assemble(&self, width: u32, height: u32, tiles: &[TileOut]) -> Output {
        let (w, n) = (width as usize, (width * height) as usize);
        let mut coverage = Mask::new(width, height);
        let mut edge_band = Mask::new(width, height);
        let mut depth = self.read_depth.then(|| vec![DEPTH_CLEAR; n]);
        let groups = self.state.groups;
        let floats = |on: bool| on.then(|| vec![0f32; 4 * n]);
        let mut geometry = [(); 2].map(|_| groups.geometry.then(|| vec![0u32; 4 * n]));
        let mut terms = [(); 3].map(|_| floats(groups.terms));
        let mut u8s = vec![0u8; if self.target == ColorFormat::Float32 { 0 } else { 4 * n }];
        let mut f32s = vec![0f32; if self.target == ColorFormat::Float32 { 4 * n } else { 0 }];
        for t in tiles {
            let (x0, tw) = (t.rect.x0 as usize, (t.rect.x1 - t.rect.x0 + 1) as usize);
            for (row, y) in (t.rect.y0 as usize..=t.rect.y1 as usize).enumerate() {
                let (local, global) = (row * tw..(row + 1) * tw, y * w + x0..y * w + x0 + tw);
                coverage.bits[global.clone()].copy_from_slice(&t.coverage[local.clone()]);
                if self.with_band {
                    edge_band.bits[global.clone()].copy_from_slice(&t.band[local.clone()]);
                }
                if let Some(d) = depth.as_mut() {
                    d[global.clone()].copy_from_slice(&t.depth[local.clone()]);
                }
                if !t.passes.is_empty() {
                    for (i, texels) in global.clone().zip(&t.passes[local.clone()]) {
                        let at = 4 * i..4 * i + 4;
                        for (g, values) in geometry.iter_mut().zip(&texels.geometry) {
                            if let Some(g) = g {
                                g[at.clone()].copy_from_slice(values);
                            }
                        }
                        for (term, values) in terms.iter_mut().zip(&texels.terms) {
                            if let Some(term) = term {
                                term[at.clone()].copy_from_slice(values);
                            }
                        }
                    }
                }
                for (i, texel) in global.zip(&t.texels[local]) {
                    match texel {
                        Texel::U8(b) => u8s[4 * i..4 * i + 4].copy_from_slice(b),
                        Texel::F32(f) => f32s[4 * i..4 * i + 4].copy_from_slice(f),
                    }
                }
            }
        }
        let (color_u8, color_f32) = match self.target {
            ColorFormat::Float32 => (None, Rgba32FImage::from_raw(width, height, f32s)),
            _ => (RgbaImage::from_raw(width, height, u8s), None),
        };
        Output { color_u8, color_f32, depth, coverage, edge_band, geometry, terms }
    }
}

impl Visibility {
    /// Keeps, of the triangles held and those of `batch` (numbered after them), the ones some
    /// sample shows, renumbered in order (so that the tiles' `visible` entries keep naming the
    /// same triangles).
    fn keep_visible(&mut self, batch: &[Triangle]) {
        let held = self.triangles.len();
        let mut used = vec![false; held + batch.len()];
        for tile in &self.tiles {
            for &id in tile.visible.iter().filter(|&&id| id != NONE) {
                used[id as usize] = true;
            }
        }
        let mut renumbered = vec![NONE; used.len()];
        let mut next = 0;
        for (new, &u) in renumbered.iter_mut().zip(&used) {
            if u {
                *new = next;
                next += 1;
            }
        }
        let mut i = 0;
        self.triangles.retain(|_| {
            i += 1;
            used[i - 1]
        });
        self.triangles.extend(batch.iter().zip(&used[held..]).filter(|(_, u)| **u).map(|(t, _)| t.clone()));
        self.tiles.par_iter_mut().for_each(|tile| {
            for id in tile.visible.iter_mut().filter(|id| **id != NONE) {
                *id = renumbered[*id as usize];
            }
        });
    }
}

/// Euclidean distance from point `p` to the segment `a`–`b`.
fn segment_distance(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let len2 = dx * dx + dy * dy;
    let t = if len2 > 0.0 { (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / len2).clamp(0.0, 1.0) } else { 0.0 };
    let (qx, qy) = (a[0] + t * dx - p[0], a[1] + t * dy - p[1]);
    (qx * qx + qy * qy).sqrt()
}

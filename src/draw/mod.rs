//! What gets drawn: the vertex and index data of every mesh a scene places, and one draw per
//! (object, material group). Both renderers — the Vulkan one and the CPU reference — draw
//! exactly this, so they see identical bytes.
//!
//! The geometry lives as long as the scene's meshes ([`Geometries`]: one entry per distinct
//! mesh and winding); the draws are per view ([`draws`]), because an object's transform and
//! material are values a view may change without touching a mesh.
//!
//! Vertex colours travel in a vertex binding of their own, uploaded for every mesh of a scene
//! in which any mesh has colours (white for the others, never read: their draws'
//! [`VertexColorUse`] is `None`). What a draw's colours replace depends on its material, a
//! per-view value, so it is a push constant ([`ObjectPush::vertex_color`]), and the material
//! row of a draw whose colours replace `k_d` and `k_a` is its material's with `k_d = k_a = 1`
//! ([`material_row`]).

pub(crate) mod gpu_types;
pub(crate) mod view;

use std::sync::Arc;

use glam::Vec3;
use rayon::prelude::*;

use crate::draw::gpu_types::{FacetedVertex, ObjectPush, SmoothVertex, VertexColor};
use crate::mesh::Mesh;
use crate::scene::Scene;
use crate::shading::material::{Material, VertexColor as MaterialVertexColor};
use crate::shading::{Interpolation, VertexColorUse};

/// The colour of a vertex of a mesh without colours, in a scene where some mesh has them.
pub const WHITE: VertexColor = [1.0; 3];

/// Which vertex data a geometry is made with: what the modes it is drawn in read. The smooth
/// pipelines (Gouraud, Phong, the unlit baseline) read indexed vertices; faceted reads one
/// vertex per index of its own ([`FacetedVertex`]), and nothing of the smooth ones.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Streams {
    /// Indexed [`SmoothVertex`]es and their indices (and colours per vertex).
    pub smooth: bool,
    /// One [`FacetedVertex`] per index (and colours per faceted vertex).
    pub faceted: bool,
}

impl Streams {
    /// What drawing in any of `modes` reads (the smooth vertices for none at all).
    pub fn for_modes(modes: &[Interpolation]) -> Streams {
        let faceted = modes.contains(&Interpolation::Faceted);
        let smooth = modes.iter().any(|&m| m != Interpolation::Faceted) || !faceted;
        Streams { smooth, faceted }
    }
}

/// The vertex data of one mesh, in `Vec`s (the CPU reference's input; the Vulkan renderer
/// writes the same values straight into its buffers with [`GeometrySource`], or, on lavapipe,
/// draws the smooth ones from the mesh's own arrays).
#[derive(Debug, Clone)]
pub struct Geometry {
    /// Indexed vertices for the Gouraud and Phong pipelines. Empty unless drawing smooth.
    pub vertices: Vec<SmoothVertex>,
    /// Three per triangle. Re-wound (second and third swapped) for mirroring transforms.
    /// Empty unless drawing smooth.
    pub indices: Vec<u32>,
    /// One vertex per index, for the faceted pipeline: `faceted[i]` is the vertex of index
    /// `i` (as [`Self::indices`] has it, re-wound where mirrored) with its triangle's centroid
    /// and face normal. Empty unless drawing faceted.
    pub faceted: Vec<FacetedVertex>,
    /// One per vertex: the mesh's colours ([`WHITE`] if it has none). Empty unless drawing
    /// smooth and some mesh of the scene has colours ([`Geometries::have_colors`]).
    pub colors: Vec<VertexColor>,
    /// One per faceted vertex: the mean of its triangle's three vertex colours, the colour at
    /// the centroid, where faceted lights the triangle. Empty unless drawing faceted and
    /// some mesh of the scene has colours.
    pub faceted_colors: Vec<VertexColor>,
}

/// One draw call: a range of a geometry's indices (or faceted vertices) with push constants.
#[derive(Debug, Clone, Copy)]
pub struct Draw {
    pub geometry: usize,
    /// First index (= first faceted vertex) and count; multiples of 3.
    pub first: u32,
    pub count: u32,
    pub push: ObjectPush,
}

/// The distinct (mesh, mirrored) pairs of a scene's objects, in first-use order: what a
/// [`Geometry`] is made for. Holds the meshes, so that their identity (the `Arc`'s address)
/// cannot be reused by another mesh while these exist.
#[derive(Debug, Clone, Default)]
pub struct Geometries {
    keys: Vec<(Arc<Mesh>, bool)>,
}

impl Geometries {
    /// The geometries `scene`'s objects need.
    pub fn of(scene: &Scene) -> Geometries {
        let mut g = Geometries::default();
        for object in &scene.objects {
            let mirrored = object.transform.mirrors();
            if g.index(&object.mesh, mirrored).is_none() {
                g.keys.push((object.mesh.clone(), mirrored));
            }
        }
        g
    }

    /// The index of `mesh` drawn `mirrored`, if it is one of these.
    pub fn index(&self, mesh: &Arc<Mesh>, mirrored: bool) -> Option<usize> {
        self.keys.iter().position(|(m, r)| Arc::ptr_eq(m, mesh) && *r == mirrored)
    }

    /// Whether every object of `scene` has its geometry here.
    pub fn covers(&self, scene: &Scene) -> bool {
        scene.objects.iter().all(|o| self.index(&o.mesh, o.transform.mirrors()).is_some())
    }

    /// The meshes, in order, as the scene shares them.
    pub fn meshes(&self) -> impl Iterator<Item = &Arc<Mesh>> {
        self.keys.iter().map(|(mesh, _)| mesh)
    }

    /// Whether any of the meshes has vertex colours (then every geometry carries colours).
    pub fn have_colors(&self) -> bool {
        self.keys.iter().any(|(mesh, _)| mesh.colors.is_some())
    }

    /// The vertex data of each, in order, for `streams`.
    pub fn build(&self, streams: Streams) -> Vec<Geometry> {
        self.sources(streams).map(|source| source.build()).collect()
    }

    /// What the vertex data of each is made from, in order, for `streams`.
    pub fn sources(&self, streams: Streams) -> impl Iterator<Item = GeometrySource<'_>> {
        let colors = self.have_colors();
        self.keys.iter().map(move |(mesh, mirrored)| GeometrySource {
            mesh,
            mirrored: *mirrored,
            streams,
            colors,
        })
    }
}

/// What the vertex colours of `mesh` replace where `material` draws it.
pub fn vertex_color_use(material: &Material, mesh: &Mesh) -> VertexColorUse {
    if mesh.colors.is_none() {
        return VertexColorUse::None;
    }
    match material.vertex_color {
        MaterialVertexColor::Diffuse => VertexColorUse::Diffuse,
        MaterialVertexColor::Emissive => VertexColorUse::Emissive,
        MaterialVertexColor::Ignore => VertexColorUse::None,
    }
}

/// The [`VertexColorUse`] of every (object, material group) of `scene`, in scene order.
pub fn vertex_color_uses(scene: &Scene) -> impl Iterator<Item = VertexColorUse> + '_ {
    scene.objects.iter().flat_map(move |object| {
        object.materials.iter().map(move |&m| vertex_color_use(&scene.materials[m], &object.mesh))
    })
}

/// Whether the materials need the rows with `k_d = k_a = 1` (some draw's colours replace them):
/// they follow the scene's materials, in the same order.
pub fn has_vertex_diffuse_rows(scene: &Scene) -> bool {
    vertex_color_uses(scene).any(|u| u == VertexColorUse::Diffuse)
}

/// The row of `materials[]` a draw of `scene`'s material `material` is shaded with: the
/// material's own, or, where the vertex colours replace `k_d` and `k_a`, its row with
/// `k_d = k_a = 1` (after the scene's materials).
pub fn material_row(scene: &Scene, material: usize, vertex_color: VertexColorUse) -> usize {
    match vertex_color {
        VertexColorUse::Diffuse => scene.materials.len() + material,
        VertexColorUse::None | VertexColorUse::Emissive => material,
    }
}

/// The draws of `scene`: one per non-empty (object, material group), in scene order, indexing
/// `geometries`. Panics if an object's mesh is not among them (see [`Geometries::covers`]).
pub fn draws(scene: &Scene, geometries: &Geometries) -> Vec<Draw> {
    let mut draws = Vec::with_capacity(scene.objects.len());
    for (index, object) in scene.objects.iter().enumerate() {
        let geometry = geometries
            .index(&object.mesh, object.transform.mirrors())
            .expect("the scene's meshes are the ones its geometry was made for");
        let model = object.transform.matrix();
        let normal_matrix = object.transform.normal_matrix();
        for (group, &material) in object.mesh.groups.iter().zip(object.materials.iter()) {
            if group.count == 0 {
                continue; // nothing to draw, and an empty range has no vertex bounds
            }
            let vertex_color = vertex_color_use(&scene.materials[material], &object.mesh);
            let row = material_row(scene, material, vertex_color);
            draws.push(Draw {
                geometry,
                first: group.first,
                count: group.count,
                push: ObjectPush::new(model, normal_matrix, material, row, index + 1, vertex_color),
            });
        }
    }
    draws
}

/// The fewest triangles in a part of a frame drawn in parts
/// ([`crate::vulkan::adapter::AdapterInfo::draws_in_parts`]): a frame of fewer than twice
/// this is drawn whole. Not tuned finely: the bunny's four parts of 17 k triangles gain
/// ([`MAX_PARTS`]), and every part in flight holds a scene of lavapipe's bins.
pub const MIN_PART_TRIANGLES: u32 = 16384;
/// The most parts a frame is drawn in (bunny, 69 k triangles at 1920x1080 on 2 cores: one
/// part 134.7 ms median, four 129.6 ms; two and eight as four within noise).
pub const MAX_PARTS: u32 = 4;

/// The fewest pixels of a frame drawn in parts: below, there is too little rasterizing to
/// overlap with the binning, and the parts only cost memory (lavapipe keeps a scene of bins
/// per part in flight: 4 M triangles at 64x64 peaked 15 MB higher in four parts, no faster).
pub const MIN_PART_PIXELS: u64 = 512 * 512;

/// How many parts a frame of `triangles` and `pixels` is drawn in, where a device draws in
/// parts.
pub fn parts_for(triangles: u64, pixels: u64) -> u32 {
    if pixels < MIN_PART_PIXELS {
        return 1;
    }
    (triangles / u64::from(MIN_PART_TRIANGLES)).clamp(1, u64::from(MAX_PARTS)) as u32
}

/// The triangles `draws` draw.
pub fn triangles(draws: &[Draw]) -> u64 {
    draws.iter().map(|d| u64::from(d.count / 3)).sum()
}

/// A range of one draw's indices (or faceted vertices): `count` from `first` of `draws[draw]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Piece {
    pub draw: usize,
    pub first: u32,
    pub count: u32,
    /// A part of the frame ends after this piece (never after the last).
    pub ends_part: bool,
}

/// `draws` in order, cut into `parts` runs of equal triangle counts (the last may be
/// shorter): a draw is cut where a run ends inside it, always between triangles.
pub fn pieces(draws: &[Draw], parts: u32) -> Vec<Piece> {
    let total = triangles(draws);
    // At most `parts` runs of `per`: `total <= per * parts`.
    let per = total.div_ceil(u64::from(parts.max(1))).max(1);
    let (mut pieces, mut in_part) = (Vec::new(), 0);
    for (index, d) in draws.iter().enumerate() {
        let mut at = 0;
        while at < d.count {
            let count = ((per - in_part) * 3).min(u64::from(d.count - at)) as u32;
            in_part += u64::from(count / 3);
            let ends_part = in_part == per;
            if ends_part {
                in_part = 0;
            }
            pieces.push(Piece { draw: index, first: d.first + at, count, ends_part });
            at += count;
        }
    }
    if let Some(last) = pieces.last_mut() {
        last.ends_part = false; // the frame's end hands over the last part
    }
    pieces
}

/// Everything of a scene drawn in one mode: its geometry and draws (the CPU reference's input).
#[derive(Debug, Clone)]
pub struct DrawList {
    pub interpolation: Interpolation,
    pub geometries: Vec<Geometry>,
    pub draws: Vec<Draw>,
}

impl DrawList {
    /// The draw list of `scene` in `interpolation` mode (with only the vertex data that mode
    /// reads).
    pub fn new(scene: &Scene, interpolation: Interpolation) -> DrawList {
        let keys = Geometries::of(scene);
        let geometries = keys.build(Streams::for_modes(&[interpolation]));
        DrawList { interpolation, geometries, draws: draws(scene, &keys) }
    }
}

impl Geometry {
    /// The colour of vertex `i` (smooth pipelines), white where there are none.
    pub fn color(&self, i: usize) -> VertexColor {
        self.colors.get(i).copied().unwrap_or(WHITE)
    }

    /// The colour of faceted vertex `i`, white where there are none.
    pub fn faceted_color(&self, i: usize) -> VertexColor {
        self.faceted_colors.get(i).copied().unwrap_or(WHITE)
    }
}

/// One mesh's vertex data before it is made: how long each array is, and functions that
/// write each into memory the caller provides (a `Vec` for the CPU reference, a mapped or
/// staging buffer for the Vulkan renderer), so that no intermediate copy exists. Each
/// element is written once, in order, and nothing is read back from the output.
#[derive(Debug, Clone, Copy)]
pub struct GeometrySource<'a> {
    pub mesh: &'a Mesh,
    /// Drawn with a mirroring transform: triangles re-wound.
    pub mirrored: bool,
    pub streams: Streams,
    /// Some mesh of the scene has vertex colours: every geometry carries them.
    pub colors: bool,
}

/// Below this many elements an array is written on the calling thread.
const PARALLEL_MIN: usize = 1 << 16;

impl GeometrySource<'_> {
    /// Number of [`SmoothVertex`]es (and of colours per vertex).
    pub fn vertex_count(&self) -> usize {
        self.mesh.positions.len()
    }

    /// Number of indices (and of faceted vertices, and of their colours).
    pub fn index_count(&self) -> usize {
        self.mesh.indices.len()
    }

    /// Everything in `Vec`s.
    pub fn build(&self) -> Geometry {
        fn made<T: bytemuck::Zeroable + Clone>(n: usize, on: bool, write: impl FnOnce(&mut [T])) -> Vec<T> {
            if !on {
                return Vec::new();
            }
            let mut out = vec![T::zeroed(); n];
            write(&mut out);
            out
        }
        let (smooth, faceted) = (self.streams.smooth, self.streams.faceted);
        let (vertices, indices) = (self.vertex_count(), self.index_count());
        Geometry {
            vertices: made(vertices, smooth, |o| self.write_vertices(o)),
            indices: made(indices, smooth, |o| self.write_indices(o)),
            faceted: made(indices, faceted, |o| self.write_faceted(o)),
            colors: made(vertices, smooth && self.colors, |o| self.write_colors(o)),
            faceted_colors: made(indices, faceted && self.colors, |o| self.write_faceted_colors(o)),
        }
    }

    /// The indexed vertices: position and normal of each.
    pub fn write_vertices(&self, out: &mut [SmoothVertex]) {
        let mesh = self.mesh;
        assert_eq!(out.len(), self.vertex_count());
        let write = |(out, (p, n)): (&mut SmoothVertex, (&Vec3, &Vec3))| {
            *out = SmoothVertex { position: p.to_array(), normal: n.to_array() };
        };
        let input = mesh.positions.par_iter().zip(&mesh.normals);
        out.par_iter_mut().with_min_len(PARALLEL_MIN).zip(input).for_each(write);
    }

    /// Three per triangle, second and third swapped where mirrored.
    pub fn write_indices(&self, out: &mut [u32]) {
        assert_eq!(out.len(), self.index_count());
        let mirrored = self.mirrored;
        let input = self.mesh.indices.par_chunks_exact(3);
        out.par_chunks_exact_mut(3).with_min_len(PARALLEL_MIN).zip(input).for_each(|(out, t)| {
            out.copy_from_slice(&if mirrored { [t[0], t[2], t[1]] } else { [t[0], t[1], t[2]] });
        });
    }

    /// One per vertex: the mesh's colours, [`WHITE`] if it has none.
    pub fn write_colors(&self, out: &mut [VertexColor]) {
        assert_eq!(out.len(), self.vertex_count());
        match &self.mesh.colors {
            Some(colors) => out.iter_mut().zip(colors).for_each(|(out, c)| *out = c.to_array()),
            None => out.fill(WHITE),
        }
    }

    /// One vertex per index with the triangle's centroid and geometric normal. The normal is
    /// taken from the mesh's own winding (counter-clockwise = front), before any re-winding, so
    /// that the normal matrix maps it to the outward world normal.
    pub fn write_faceted(&self, out: &mut [FacetedVertex]) {
        let mesh = self.mesh;
        assert_eq!(out.len(), self.index_count());
        let mirrored = self.mirrored;
        let input = mesh.indices.par_chunks_exact(3);
        out.par_chunks_exact_mut(3).with_min_len(PARALLEL_MIN / 3).zip(input).for_each(|(out, original)| {
            let [p0, p1, p2] = [0, 1, 2].map(|k| mesh.positions[original[k] as usize]);
            let centroid = ((p0 + p1 + p2) / 3.0).to_array();
            let mut face_normal = (p1 - p0).cross(p2 - p0);
            if face_normal == Vec3::ZERO || !face_normal.is_finite() {
                face_normal = Vec3::Z; // zero-area triangle: never rasterised, keep the maths finite
            }
            let drawn = if mirrored { [p0, p2, p1] } else { [p0, p1, p2] };
            for (out, p) in out.iter_mut().zip(drawn) {
                *out =
                    FacetedVertex { position: p.to_array(), centroid, face_normal: face_normal.to_array() };
            }
        });
    }

    /// One colour per index: the mean of its triangle's vertex colours (white for a mesh
    /// without), summed in the mesh's own vertex order, as the centroid is.
    pub fn write_faceted_colors(&self, out: &mut [VertexColor]) {
        assert_eq!(out.len(), self.index_count());
        let Some(colors) = &self.mesh.colors else {
            out.fill(WHITE);
            return;
        };
        for (out, original) in out.chunks_exact_mut(3).zip(self.mesh.indices.chunks_exact(3)) {
            let [c0, c1, c2] = [0, 1, 2].map(|k| colors[original[k] as usize]);
            out.fill(((c0 + c1 + c2) / 3.0).to_array());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::MaterialGroup;

    #[test]
    fn each_mode_builds_only_what_it_reads() {
        let scene = Scene::demo();
        let faceted = &DrawList::new(&scene, Interpolation::Faceted).geometries[0];
        assert!(faceted.vertices.is_empty() && faceted.indices.is_empty() && !faceted.faceted.is_empty());
        let phong = &DrawList::new(&scene, Interpolation::Phong).geometries[0];
        assert!(!phong.vertices.is_empty() && !phong.indices.is_empty() && phong.faceted.is_empty());
        assert_eq!(Streams::for_modes(&[]), Streams { smooth: true, faceted: false });
        let both = Streams::for_modes(&[Interpolation::Faceted, Interpolation::Gouraud]);
        assert_eq!(both, Streams { smooth: true, faceted: true });
        // Mirrored: each faceted vertex is the one its re-wound index names, and the face
        // normal is the mesh's own.
        let mesh = &scene.objects[0].mesh;
        let built = GeometrySource { mesh, mirrored: true, streams: both, colors: true }.build();
        let plain = GeometrySource { mesh, mirrored: false, streams: both, colors: true }.build();
        for (k, (v, &i)) in built.faceted.iter().zip(&built.indices).enumerate() {
            assert_eq!(v.position, mesh.positions[i as usize].to_array());
            assert_eq!(v.face_normal, plain.faceted[k].face_normal);
        }
        assert_eq!(built.colors, vec![WHITE; mesh.positions.len()]);
        assert_eq!(built.faceted_colors.len(), mesh.indices.len());
    }

    #[test]
    fn pieces_cut_the_draws_into_equal_parts_between_triangles() {
        let push = ObjectPush::new(glam::Mat4::IDENTITY, glam::Mat3::IDENTITY, 0, 0, 1, VertexColorUse::None);
        let draw = |first: u32, triangles: u32| Draw { geometry: 0, first, count: 3 * triangles, push };
        let draws = [draw(0, 5), draw(30, 2), draw(60, 7)]; // 14 triangles
        for parts in 1..=16 {
            let pieces = pieces(&draws, parts);
            // Every index of every draw once, in order.
            let mut expected =
                draws.iter().enumerate().flat_map(|(i, d)| (d.first..d.first + d.count).map(move |k| (i, k)));
            for p in &pieces {
                assert_eq!(p.count % 3, 0, "{parts} parts: {p:?} cuts a triangle");
                assert!(p.count > 0);
                for k in p.first..p.first + p.count {
                    assert_eq!(expected.next(), Some((p.draw, k)), "{parts} parts");
                }
            }
            assert_eq!(expected.next(), None, "{parts} parts: every index drawn");
            // Runs of ceil(14 / parts) triangles, one fewer hand-over than runs.
            let per = 14u32.div_ceil(parts);
            let mut run = 0;
            let mut ends = 0;
            for p in &pieces {
                run += p.count / 3;
                if p.ends_part {
                    assert_eq!(run, per, "{parts} parts");
                    (run, ends) = (0, ends + 1);
                }
            }
            assert_eq!(ends, 14u32.div_ceil(per) - 1, "{parts} parts");
            assert!(ends < parts.max(1));
            assert!(!pieces.last().unwrap().ends_part);
        }
        assert_eq!(pieces(&draws, 1).len(), 3, "one part: the draws whole");
        assert!(pieces(&[], 4).is_empty());
        let full_hd = 1920 * 1080;
        assert_eq!(parts_for(0, full_hd), 1);
        assert_eq!(parts_for(69_451, full_hd), 4);
        assert_eq!(parts_for(40_000, full_hd), 2);
        assert_eq!(parts_for(4_000_000, 64 * 64), 1, "a small frame has little to rasterize");
    }

    #[test]
    fn empty_material_groups_are_not_drawn() {
        let mut scene = Scene::demo();
        let mut mesh = (*scene.objects[0].mesh).clone();
        let count = mesh.indices.len() as u32;
        mesh.groups = vec![
            MaterialGroup { first: 0, count: 0, material: None },
            MaterialGroup { first: 0, count, material: None },
        ];
        scene.objects = vec![crate::scene::Object {
            mesh: Arc::new(mesh),
            materials: vec![0, 0].into(),
            ..scene.objects[0].clone()
        }];
        let list = DrawList::new(&scene, Interpolation::Phong);
        assert_eq!(list.draws.len(), 1);
        let frame = crate::reference::render(&scene, &Default::default());
        assert_eq!(frame.color.dimensions(), (scene.image.width, scene.image.height));
    }
}

//! Vertex normals computed from the triangles, for meshes whose file has none.
//!
//! The algorithm, [`smooth_normals`]:
//!
//! 1. Face normal `n_f = (p1 − p0) × (p2 − p0)`. Counter-clockwise is front, and `|n_f|` is
//!    twice the face's area, so summing unnormalised face normals weights them by area. A
//!    degenerate (zero-area) face has `n_f = 0` and so contributes nothing.
//! 2. Each corner of face `f`, at position `p`, sums `n_g` over the faces `g` around `p` whose
//!    unit normal is within the crease angle of `f`'s (`u_f · u_g ≥ cos crease`; `f` itself
//!    always counts) and normalises the sum. Faces meeting at more than the crease angle thus
//!    get separate normals: a hard edge.
//! 3. Fallbacks, so that no NaN escapes: a zero or non-finite sum takes `u_f`, and a corner of
//!    a degenerate face takes +Z. A degenerate face has no direction to compare, so its corners
//!    sum every face around `p` (as if the crease were 180°) before falling back.
//! 4. Corners at one position whose normals are equal share one output vertex; the others
//!    become separate vertices at that position. Exact equality suffices because corners that
//!    include the same faces sum them in the same order (`==` also takes −0 for +0, which a
//!    bitwise comparison would split).
//!
//! Smoothing groups (OBJ `s`), where given, come before step 2: a corner sums only faces of
//! its own face's group, and a face in no group (`s off`, `s 0`) only itself, so it is faceted
//! (`smooth_normals_in_groups`).
//!
//! A crease angle of 180° or more is fully smooth (one vertex per position); 0° splits wherever
//! face normals differ by more than rounding (`COS_ROUNDING`); NaN behaves like 0°.
//!
//! **Cost, and positions of high valence.** Step 2 as written tests every pair of faces around
//! a position, valence² tests, and step 4 compares each corner with every vertex made at its
//! position. Both are done so where a position has at most `MAX_EXACT_VALENCE` (128) corners:
//! at most 128 tests per corner, and every mesh under `tests/data` has at most 40. At a
//! position of more corners, step 4 finds equal normals through a hash map (the same vertices,
//! in the same order), and step 2 (`high_valence`) gives each corner, per smoothing group, the
//! exact path's sum where it can prove which faces pass — all of them for a plane (a
//! fan-triangulated polygon, a disc) or a gently curved cap, few faces near the corner's
//! normal, or groups of normals well apart (+Z and −Z) — and otherwise a trilinear
//! interpolation of sums at grid directions around its normal, about a quarter of the
//! crease's chord apart (close where many normals spread, as at a cone's tip; a blend where a
//! dense group of normals lies about the crease angle away). Each face is hashed into a cell
//! of that grid once; past that the work is on cells and grid nodes, bounded per corner and
//! not growing with the corners a position carries, so the whole is linear in the corners at
//! any valence and whatever the structure: a 100,000-corner polygon takes milliseconds, where
//! it took 20 s, and a 4-million-gon on 256 positions 2 s, where it took 25. Step 4 at such
//! positions keeps each corner's rank among its position's vertices in four bytes
//! (`Ranks`) rather than in a map.

use std::collections::HashMap;
use std::hash::Hash;

use glam::Vec3;
use rayon::prelude::*;

mod high_valence;

/// Slack in the crease test `u_f · u_g ≥ cos crease`: the unit normals of two coplanar faces,
/// normalised from different lengths, have a dot product below 1 by a few ulp (1e-6 is ~17 ulp
/// of 1.0, about 0.08°), and a crease of 0° must not split a plane.
const COS_ROUNDING: f32 = 1e-6;

/// Positions with at most this many corners get the exact crease test between every pair of
/// their faces; above it, `high_valence`. The meshes under `tests/data` have at most 40 (the
/// teapot's), the built-in sphere's poles 64 (its normals are not computed, but an exported UV
/// sphere's are): twice that, so that ordinary meshes keep the exact normals, at a cost of at
/// most this many crease tests per corner.
const MAX_EXACT_VALENCE: usize = 128;

/// An indexed triangle list with one normal per vertex.
#[derive(Debug, Clone, PartialEq)]
pub struct Vertices {
    /// One per output vertex; a position split at a crease appears once per side.
    pub positions: Vec<Vec3>,
    /// Unit length, one per position.
    pub normals: Vec<Vec3>,
    /// Three per triangle, counter-clockwise.
    pub indices: Vec<u32>,
}

/// `v` at unit length: glam's `try_normalize` where |v|² is a normal f32 (so the result is
/// bit for bit what it always was), else `v` scaled by its largest component first, so that
/// the area normals of meshes of extent 1e10 and more (|v|² past f32's range) and of tiny
/// meshes (|v|² below its normal numbers) normalise too. `None` for zero and non-finite `v`.
fn try_unit(v: Vec3) -> Option<Vec3> {
    if v.length_squared().is_normal() {
        return v.try_normalize();
    }
    let largest = v.abs().max_element();
    (largest > 0.0 && largest.is_finite()).then(|| v / largest).and_then(Vec3::try_normalize)
}

/// The corner normals of triangles whose normals the file gives: for each triangle, its
/// position indices and its normal indices into `file_normals`. Each normal is made unit; one
/// that cannot be (zero, not finite) is replaced by the unit face normal and counted, and the
/// count is returned beside the normals (see [`bad_normals_warning`]).
pub(crate) fn file_corner_normals(
    positions: &[Vec3],
    file_normals: &[Vec3],
    triangles: impl ExactSizeIterator<Item = ([u32; 3], [u32; 3])>,
) -> (Vec<Vec3>, usize) {
    let mut out = Vec::with_capacity(triangles.len() * 3);
    let mut bad = 0;
    for (t, n) in triangles {
        let [p0, p1, p2] = t.map(|p| positions[p as usize]);
        let face = try_unit(face_normal(p0, p1, p2)).unwrap_or(Vec3::Z);
        out.extend(n.map(|i| {
            file_normals[i as usize].try_normalize().unwrap_or_else(|| {
                bad += 1;
                face
            })
        }));
    }
    (out, bad)
}

/// The warning for `bad` corners whose file normal (`name`: `vn`, PLY's `nx ny nz`) was
/// unusable, if any.
pub(crate) fn bad_normals_warning(path: &std::path::Path, name: &str, bad: usize) -> Option<String> {
    let message =
        format!("face corners with a zero or non-finite normal ({name}): {bad}; they use the face normal");
    (bad > 0).then(|| super::assemble::warning(path, None, message))
}

/// The unnormalised face normal `(p1 − p0) × (p2 − p0)`: front is counter-clockwise, and its
/// length is twice the triangle's area.
pub fn face_normal(p0: Vec3, p1: Vec3, p2: Vec3) -> Vec3 {
    (p1 - p0).cross(p2 - p0)
}

/// Area-weighted vertex normals, split where faces meet at more than `crease_angle_degrees`
/// (see the module documentation). `triangles` index `positions`; out-of-range indices panic.
/// Positions no triangle uses are dropped.
pub fn smooth_normals(positions: &[Vec3], triangles: &[[u32; 3]], crease_angle_degrees: f32) -> Vertices {
    smooth_normals_in_groups(positions, triangles, crease_angle_degrees, None, |_| ())
}

/// The smoothing group of a face that is in none (`s off` or `s 0`): it is faceted.
pub const NO_SMOOTHING_GROUP: u32 = 0;

/// [`smooth_normals`] where faces share normals only within their smoothing group
/// (`groups[t]` for triangle `t`; [`NO_SMOOTHING_GROUP`]: none, faceted), and corners at one
/// position share a vertex only where their `source` (of the corner number) is equal too.
pub(crate) fn smooth_normals_in_groups<K: Eq + Hash + Send>(
    positions: &[Vec3],
    triangles: &[[u32; 3]],
    crease_angle_degrees: f32,
    groups: Option<&[u32]>,
    source: impl Fn(usize) -> K + Sync,
) -> Vertices {
    let crease = Crease::new(crease_angle_degrees);
    smooth_normals_in_runs(positions, triangles, crease, groups, source, Runs::DEFAULT)
}

/// Steps 1 to 4 in parallel. Positions are independent (each sums the faces around it, in
/// triangle order, and makes its own vertices), so they are shared out to rayon's threads: in
/// waves of about [`CORNERS_PER_WAVE`] corners, each cut into tasks of about
/// [`CORNERS_PER_TASK`]; a task writes its corners' normals and which of them share a vertex
/// into buffers the size of a wave, in `by_position`'s order, and then the wave's vertices are
/// made in position order. The same vertices, bit for bit, on any number of threads; and no
/// array of every corner's normal (at 4 M triangles, 144 MB).
fn smooth_normals_in_runs<K: Eq + Hash + Send>(
    positions: &[Vec3],
    triangles: &[[u32; 3]],
    crease: Crease,
    groups: Option<&[u32]>,
    source: impl Fn(usize) -> K + Sync,
    runs: Runs,
) -> Vertices {
    let mut by_position = CornersByPosition::new(positions.len(), triangles);
    let faces = FaceNormals::new(positions, triangles);
    let mut out = VertexBuilder::new(positions.len(), triangles.len() * 3);
    let (mut normals, mut firsts, mut ranks) = (Vec::new(), Vec::new(), Vec::new());
    let mut first = 0;
    while first < by_position.position_count() {
        let end = by_position.run_end(first, runs.wave);
        let slots = by_position.slots(first..end).len();
        normals.resize(slots, Vec3::Z);
        firsts.resize(slots, 0);
        let mut tasks = Vec::new();
        let (mut normals_left, mut firsts_left) = (&mut normals[..], &mut firsts[..]);
        let mut p = first;
        while p < end {
            let q = by_position.run_end(p, runs.task).min(end);
            let n = by_position.slots(p..q).len();
            let (task_normals, rest) = std::mem::take(&mut normals_left).split_at_mut(n);
            normals_left = rest;
            let (task_firsts, rest) = std::mem::take(&mut firsts_left).split_at_mut(n);
            firsts_left = rest;
            tasks.push((p..q, task_normals, task_firsts));
            p = q;
        }
        tasks.into_par_iter().for_each(|(task, normals, firsts)| {
            let mut around = Vec::new();
            let mut at = 0;
            for p in task {
                let corners = by_position.at(p);
                let range = at..at + corners.len();
                faces.corner_normals_at(
                    corners,
                    groups,
                    crease,
                    MAX_EXACT_VALENCE,
                    &mut around,
                    &mut normals[range.clone()],
                );
                first_equal(corners, &normals[range.clone()], &source, MAX_EXACT_VALENCE, &mut firsts[range]);
                at += corners.len();
            }
        });
        let mut at = 0;
        for (p, &position) in positions.iter().enumerate().take(end).skip(first) {
            let corners = by_position.at(p);
            let range = at..at + corners.len();
            let first_vertex =
                out.add(position, corners, &normals[range.clone()], &firsts[range], &mut ranks);
            at += corners.len();
            by_position.made(p, first_vertex);
        }
        first = end;
    }
    drop((normals, firsts));
    let first_vertex = by_position.into_first_vertices();
    out.finish(triangles, &first_vertex)
}

/// About how many corners one task of [`smooth_normals_in_runs`] shades: enough to outweigh
/// rayon's cost per task, few enough to balance two to a few dozen threads.
const CORNERS_PER_TASK: usize = 1 << 14;

/// About how many corners [`smooth_normals_in_runs`] shades before making their vertices: its
/// buffers' size (4 MiB: 16 bytes a corner), small beside the million-corner meshes it pays off on.
const CORNERS_PER_WAVE: usize = 1 << 18;

/// About how many corners make a task and a wave of [`smooth_normals_in_runs`].
#[derive(Debug, Clone, Copy)]
struct Runs {
    task: usize,
    wave: usize,
}

impl Runs {
    const DEFAULT: Runs = Runs { task: CORNERS_PER_TASK, wave: CORNERS_PER_WAVE };
}

/// The crease test as the exact path evaluates it.
#[derive(Debug, Clone, Copy)]
struct Crease {
    /// 180° or more: every face around a position counts.
    smooth_all: bool,
    /// `cos crease − COS_ROUNDING`; NaN for a NaN crease, so that no other face counts.
    cos: f32,
}

impl Crease {
    fn new(degrees: f32) -> Self {
        Crease { smooth_all: degrees >= 180.0, cos: degrees.to_radians().cos() - COS_ROUNDING }
    }
}

/// A face around the current position, as both paths read it.
#[derive(Debug, Clone, Copy)]
struct AroundFace {
    face: usize,
    /// Zero for a degenerate face.
    unit: Vec3,
    area: Vec3,
}

/// Step 1: each face's area normal, and its unit normal (zero for a degenerate face), computed
/// where a position needs them (three times a face, the same bits each time) rather than kept:
/// 24 bytes a face, 96 MB at 4 M triangles, would otherwise be the largest part of the peak.
struct FaceNormals<'a> {
    positions: &'a [Vec3],
    triangles: &'a [[u32; 3]],
}

impl<'a> FaceNormals<'a> {
    fn new(positions: &'a [Vec3], triangles: &'a [[u32; 3]]) -> Self {
        FaceNormals { positions, triangles }
    }

    /// Face `face` as the paths read it. Inlined: it runs once per corner, and as a call it
    /// cost a tenth of a 4 M-triangle load.
    #[inline(always)]
    fn around(&self, face: usize) -> AroundFace {
        let [a, b, c] = self.triangles[face].map(|p| self.positions[p as usize]);
        let area = face_normal(a, b, c);
        AroundFace { face, unit: try_unit(area).unwrap_or(Vec3::ZERO), area }
    }

    /// Steps 2 and 3 at one position: the normal of each of its `corners` into `normals`,
    /// exactly where it has at most `max_exact_valence` corners, through [`high_valence`]
    /// above. `around` is scratch space.
    fn corner_normals_at(
        &self,
        corners: &[u32],
        groups: Option<&[u32]>,
        crease: Crease,
        max_exact_valence: usize,
        around: &mut Vec<AroundFace>,
        normals: &mut [Vec3],
    ) {
        // The faces of the corners: copied once so that the valence² loop reads contiguous
        // memory.
        around.clear();
        around.extend(corners.iter().map(|&c| self.around(c as usize / 3)));
        if corners.len() <= max_exact_valence {
            exact_at(around, groups, crease, normals);
        } else {
            high_valence::corner_normals_at(around, groups, crease, normals);
        }
    }
}

/// The normal of every corner (3 per triangle), steps 1 to 3 one position after another: the
/// plain form of what [`smooth_normals_in_runs`] does in parallel, which the tests hold it to,
/// with the exact path up to `max_exact_valence` corners.
#[cfg(test)]
fn corner_normals(
    positions: &[Vec3],
    triangles: &[[u32; 3]],
    by_position: &CornersByPosition,
    crease_degrees: f32,
    groups: Option<&[u32]>,
    max_exact_valence: usize,
) -> Vec<Vec3> {
    let faces = FaceNormals::new(positions, triangles);
    let crease = Crease::new(crease_degrees);
    let (mut normals, mut here, mut around) = (vec![Vec3::Z; triangles.len() * 3], Vec::new(), Vec::new());
    for p in 0..by_position.position_count() {
        let corners = by_position.at(p);
        here.resize(corners.len(), Vec3::Z);
        faces.corner_normals_at(corners, groups, crease, max_exact_valence, &mut around, &mut here);
        for (&c, &n) in corners.iter().zip(&here) {
            normals[c as usize] = n;
        }
    }
    normals
}

/// Step 2 at one position, for each corner over every face around it: valence² crease tests.
/// One normal per corner into `normals`, in the order of `around` (the face of each corner).
fn exact_at(around: &[AroundFace], groups: Option<&[u32]>, crease: Crease, normals: &mut [Vec3]) {
    let Crease { smooth_all, cos: cos_crease } = crease;
    let sum_all = around.iter().map(|g| g.area).sum::<Vec3>();
    for (normal, &AroundFace { face: f, unit: u_f, area: area_f }) in normals.iter_mut().zip(around) {
        let sum = if let Some(groups) = groups {
            let group = groups[f];
            let shares = |g: usize, u_g: Vec3| {
                g == f
                    || group != NO_SMOOTHING_GROUP
                        && groups[g] == group
                        && (smooth_all || u_f == Vec3::ZERO || u_f.dot(u_g) >= cos_crease)
            };
            if group == NO_SMOOTHING_GROUP {
                area_f
            } else {
                around.iter().filter(|g| shares(g.face, g.unit)).map(|g| g.area).sum()
            }
        } else if smooth_all || u_f == Vec3::ZERO {
            sum_all
        } else {
            around.iter().filter(|g| g.face == f || u_f.dot(g.unit) >= cos_crease).map(|g| g.area).sum()
        };
        *normal = corner_normal(sum, u_f);
    }
}

/// Step 3: the corner's normal from its sum, with the fallbacks (`u_f`, else +Z).
fn corner_normal(sum: Vec3, u_f: Vec3) -> Vec3 {
    try_unit(sum).unwrap_or(if u_f == Vec3::ZERO { Vec3::Z } else { u_f })
}

/// The corners (3 per triangle, numbered `3 * triangle + k`) around each position, as a
/// compressed sparse row table: two allocations however many positions there are.
pub(crate) struct CornersByPosition {
    /// `offsets[p]..offsets[p + 1]` is position `p`'s range of `corners`.
    offsets: Vec<u32>,
    corners: Vec<u32>,
}

impl CornersByPosition {
    /// Panics if a triangle indexes past `position_count`.
    pub(crate) fn new(position_count: usize, triangles: &[[u32; 3]]) -> Self {
        let corner_positions = triangles.as_flattened();
        let mut offsets = vec![0u32; position_count + 1];
        for &p in corner_positions {
            offsets[p as usize + 1] += 1;
        }
        for p in 0..position_count {
            offsets[p + 1] += offsets[p];
        }
        let mut next = offsets[..position_count].to_vec();
        let mut corners = vec![0u32; corner_positions.len()];
        for (c, &p) in corner_positions.iter().enumerate() {
            let slot = &mut next[p as usize];
            corners[*slot as usize] = c as u32;
            *slot += 1;
        }
        CornersByPosition { offsets, corners }
    }

    pub(crate) fn position_count(&self) -> usize {
        self.offsets.len() - 1
    }

    /// The corners at position `p`, in triangle order.
    pub(crate) fn at(&self, p: usize) -> &[u32] {
        &self.corners[self.offsets[p] as usize..self.offsets[p + 1] as usize]
    }

    /// The end of a run of whole positions from `first` of about `corners` corners: the first
    /// position after `first` whose corners begin at least `corners` after its own (a position
    /// of more is a run of its own), else the position count.
    fn run_end(&self, first: usize, corners: usize) -> usize {
        let start = self.offsets[first] as usize;
        let after =
            self.offsets[first + 1..].partition_point(|&o| (o as usize) < start.saturating_add(corners));
        (first + 1 + after).min(self.position_count())
    }

    /// The range of `corners` that positions `positions` hold.
    fn slots(&self, positions: std::ops::Range<usize>) -> std::ops::Range<usize> {
        self.offsets[positions.start] as usize..self.offsets[positions.end] as usize
    }

    /// Records that position `p`'s vertices are made, the first of them `first_vertex`, where
    /// positions are made in order: `p`'s offset is read again by no later position (each
    /// reads its own and the next), so its slot keeps `first_vertex` from here on, for
    /// [`Self::into_first_vertices`] (8 MB at 4 M triangles that no other array then needs).
    fn made(&mut self, p: usize, first_vertex: u32) {
        self.offsets[p] = first_vertex;
    }

    /// The first vertex of each position, once every position is [`Self::made`]; the corners
    /// are freed.
    fn into_first_vertices(self) -> Vec<u32> {
        let mut offsets = self.offsets;
        offsets.pop();
        offsets
    }
}

/// Gives every corner (of `triangles`, which `by_position` was made from) an output vertex
/// (step 4). Corners at one position share a vertex when
/// their normals are equal and so are their `source`s (the OBJ loader's `vn` index keeps
/// different `vn` apart, a welded mesh's colour different colours). Vertices come out in
/// position order, and within a position in the order of their first corner.
pub(crate) fn weld<K: Eq + Hash>(
    positions: &[Vec3],
    triangles: &[[u32; 3]],
    by_position: &CornersByPosition,
    corner_normals: &[Vec3],
    source: impl Fn(usize) -> K,
) -> Vertices {
    weld_with(positions, triangles, by_position, corner_normals, source, MAX_EXACT_VALENCE)
}

/// [`weld`], with [`first_equal`]'s linear search up to `max_linear_valence` corners.
fn weld_with<K: Eq + Hash>(
    positions: &[Vec3],
    triangles: &[[u32; 3]],
    by_position: &CornersByPosition,
    corner_normals: &[Vec3],
    source: impl Fn(usize) -> K,
    max_linear_valence: usize,
) -> Vertices {
    let mut out = VertexBuilder::new(positions.len(), corner_normals.len());
    let (mut normals, mut firsts, mut ranks) = (Vec::new(), Vec::new(), Vec::new());
    let mut first_vertex = vec![0; by_position.position_count()];
    for (p, &position) in positions.iter().enumerate().take(by_position.position_count()) {
        let corners = by_position.at(p);
        normals.clear();
        normals.extend(corners.iter().map(|&c| corner_normals[c as usize]));
        firsts.resize(corners.len(), 0);
        first_equal(corners, &normals, &source, max_linear_valence, &mut firsts);
        first_vertex[p] = out.add(position, corners, &normals, &firsts, &mut ranks);
    }
    out.finish(triangles, &first_vertex)
}

/// Step 4 at one position: for each of its `corners` (whose normals are `normals`), the index
/// among them of the first whose normal and source equal its own (its own index if none before
/// it does) into `firsts`. Each corner is compared with every earlier first where the position
/// has at most `max_linear_valence` corners, else looked up by (normal, source) in a hash map:
/// the same answer, since at most one earlier first can be equal (−0 and +0 are one key, as
/// `==` takes them to be equal; normals are never NaN).
fn first_equal<K: Eq + Hash>(
    corners: &[u32],
    normals: &[Vec3],
    source: &impl Fn(usize) -> K,
    max_linear_valence: usize,
    firsts: &mut [u32],
) {
    let source_of = |j: usize| source(corners[j] as usize);
    if corners.len() > max_linear_valence {
        let mut first_of: HashMap<([u32; 3], K), u32> = HashMap::new();
        for (j, first) in firsts.iter_mut().enumerate() {
            *first = *first_of.entry((super::weld::bits(normals[j]), source_of(j))).or_insert(j as u32);
        }
        return;
    }
    for j in 0..corners.len() {
        let earlier = (0..j)
            .find(|&i| firsts[i] == i as u32 && normals[i] == normals[j] && source_of(i) == source_of(j));
        firsts[j] = earlier.unwrap_or(j) as u32;
    }
}

/// The vertices of a mesh made position by position, and which of them each corner is: its
/// position's first vertex (which the caller keeps) and, per corner, a rank among that
/// position's vertices ([`Ranks`]). The indices, 4 bytes a corner, are made at the end
/// ([`Self::finish`]), once the caller has freed its tables: at 4 M triangles, 48 MB fewer at
/// the peak than indices written as the vertices are made.
struct VertexBuilder {
    positions: Vec<Vec3>,
    normals: Vec<Vec3>,
    ranks: Ranks,
}

/// Per corner, its vertex minus its position's first vertex: one byte a corner, the few
/// corners from [`RANK_ELSEWHERE`] on keeping theirs in a map; four bytes a corner once more
/// than one corner in [`CORNERS_PER_ELSEWHERE`] ranks that far (positions of hundreds of
/// thousands of vertices: there the map would cost more than the words, in bytes and in time).
enum Ranks {
    Bytes { rank: Vec<u8>, elsewhere: HashMap<u32, u32> },
    Words(Vec<u32>),
}

/// The rank of a corner whose rank is kept in [`Ranks::Bytes`]' map: the 256th and later
/// vertices at one position (ranks from 255; a cone's tip split at every face, say).
const RANK_ELSEWHERE: u8 = u8::MAX;

/// [`Ranks`] turns to words where more than one corner in this many has its rank in the map:
/// a map entry takes 10 to 20 bytes, so that at this share the map costs about a byte a corner.
const CORNERS_PER_ELSEWHERE: usize = 16;

impl Ranks {
    fn set(&mut self, corner: u32, rank: u32) {
        match self {
            Ranks::Bytes { rank: bytes, elsewhere } => {
                bytes[corner as usize] = match u8::try_from(rank) {
                    Ok(r) if r < RANK_ELSEWHERE => r,
                    _ => {
                        elsewhere.insert(corner, rank);
                        RANK_ELSEWHERE
                    }
                };
                if elsewhere.len() > bytes.len() / CORNERS_PER_ELSEWHERE {
                    *self = Ranks::Words(self.words());
                }
            }
            Ranks::Words(words) => words[corner as usize] = rank,
        }
    }

    /// Every corner's rank, four bytes each.
    fn words(&self) -> Vec<u32> {
        match self {
            Ranks::Bytes { rank, elsewhere } => rank
                .iter()
                .enumerate()
                .map(|(c, &r)| match r {
                    RANK_ELSEWHERE => elsewhere[&(c as u32)],
                    r => u32::from(r),
                })
                .collect(),
            Ranks::Words(words) => words.clone(),
        }
    }
}

impl VertexBuilder {
    /// Room for the vertices of `positions` positions and the ranks of `corners` corners.
    fn new(positions: usize, corners: usize) -> Self {
        VertexBuilder {
            positions: Vec::with_capacity(positions),
            normals: Vec::with_capacity(positions),
            ranks: Ranks::Bytes { rank: vec![0; corners], elsewhere: HashMap::new() },
        }
    }

    /// The vertices at `position` of its `corners`, whose normals are `normals` and whose
    /// firsts ([`first_equal`]) are `firsts`: one per first (with its normal), which the others
    /// share. Returns the first of them, the position's first vertex. `ranks` is scratch space.
    fn add(
        &mut self,
        position: Vec3,
        corners: &[u32],
        normals: &[Vec3],
        firsts: &[u32],
        ranks: &mut Vec<u32>,
    ) -> u32 {
        let first_vertex = self.positions.len() as u32;
        ranks.clear();
        for (j, &c) in corners.iter().enumerate() {
            let first = firsts[j] as usize;
            let rank = if first == j {
                self.positions.push(position);
                self.normals.push(normals[j]);
                self.positions.len() as u32 - 1 - first_vertex
            } else {
                ranks[first]
            };
            ranks.push(rank);
            self.ranks.set(c, rank);
        }
        first_vertex
    }

    /// The vertices with their indices: corner `c` (at position `p = triangles[c / 3][c % 3]`)
    /// indexes `first_vertex[p]` (what [`Self::add`] returned for `p`) plus its rank.
    fn finish(self, triangles: &[[u32; 3]], first_vertex: &[u32]) -> Vertices {
        let VertexBuilder { positions, normals, ranks } = self;
        let corner_positions = triangles.as_flattened();
        let vertex = |p: u32, rank: u32| first_vertex[p as usize] + rank;
        let indices = match &ranks {
            Ranks::Bytes { rank, elsewhere } => corner_positions
                .par_iter()
                .zip(rank)
                .enumerate()
                .with_min_len(CORNERS_PER_TASK)
                .map(|(c, (&p, &r))| match r {
                    RANK_ELSEWHERE => vertex(p, elsewhere[&(c as u32)]),
                    r => vertex(p, u32::from(r)),
                })
                .collect(),
            Ranks::Words(words) => corner_positions
                .par_iter()
                .zip(words)
                .with_min_len(CORNERS_PER_TASK)
                .map(|(&p, &r)| vertex(p, r))
                .collect(),
        };
        Vertices { positions, normals, indices }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The cube [-1,1]³ on 8 shared positions (bit i of the index is the sign of axis i). Each
    /// face is split along the diagonal joining its two even-parity corners, so every cube corner
    /// gets the same number of triangles (and area) from each of its three faces and the
    /// area-weighted smooth normal is exactly diagonal.
    fn shared_cube() -> (Vec<Vec3>, Vec<[u32; 3]>) {
        let positions = (0..8).map(|i| Vec3::new(sign(i, 0), sign(i, 1), sign(i, 2))).collect();
        // Each face as a counter-clockwise quad (seen from outside) starting at an even corner.
        let quads = [[0, 4, 6, 2], [5, 1, 3, 7], [0, 1, 5, 4], [3, 2, 6, 7], [0, 2, 3, 1], [5, 7, 6, 4]];
        let triangles = quads.iter().flat_map(|&[a, b, c, d]| [[a, b, c], [a, c, d]]).collect();
        (positions, triangles)
    }

    fn sign(i: u32, axis: u32) -> f32 {
        if i >> axis & 1 == 1 { 1.0 } else { -1.0 }
    }

    fn assert_faces_agree_with_normals(v: &Vertices) {
        for t in v.indices.chunks(3) {
            let [a, b, c] = [0, 1, 2].map(|k| t[k] as usize);
            let geometric = face_normal(v.positions[a], v.positions[b], v.positions[c]);
            for i in [a, b, c] {
                assert!(geometric.dot(v.normals[i]) > 0.0, "triangle {t:?} faces away from its normals");
            }
        }
    }

    #[test]
    fn cube_below_its_90_degree_edges_splits_into_24_axis_vertices() {
        let (positions, triangles) = shared_cube();
        let v = smooth_normals(&positions, &triangles, 60.0);
        assert_eq!(v.positions.len(), 24);
        for n in &v.normals {
            assert_eq!(n.abs().max_element(), 1.0, "{n} is not an axis");
            assert_eq!(n.abs().element_sum(), 1.0, "{n} is not an axis");
        }
        assert_faces_agree_with_normals(&v);
    }

    #[test]
    fn cube_at_180_degrees_is_8_vertices_with_diagonal_normals() {
        // Normalising a sum with three equal components may be off by an ulp or two.
        const TOLERANCE: f32 = 1e-6;
        let (positions, triangles) = shared_cube();
        let v = smooth_normals(&positions, &triangles, 180.0);
        assert_eq!(v.positions.len(), 8);
        for (p, n) in v.positions.iter().zip(&v.normals) {
            assert!(n.abs_diff_eq(*p / 3f32.sqrt(), TOLERANCE), "{n} at {p}");
        }
    }

    #[test]
    fn flat_grid_is_plus_z_everywhere() {
        // `n * (1 / |n|)` is 1 only to within an ulp or so.
        const NORMALIZE_ROUNDING: f32 = 1e-6;
        let (w, h) = (5u32, 4u32);
        let positions: Vec<Vec3> = (0..h)
            .flat_map(|y| (0..w).map(move |x| Vec3::new(x as f32 * 0.3, y as f32 * 0.7, 2.0)))
            .collect();
        let at = |x: u32, y: u32| y * w + x;
        let triangles: Vec<[u32; 3]> = (0..h - 1)
            .flat_map(|y| (0..w - 1).map(move |x| (x, y)))
            .flat_map(|(x, y)| {
                [[at(x, y), at(x + 1, y), at(x + 1, y + 1)], [at(x, y), at(x + 1, y + 1), at(x, y + 1)]]
            })
            .collect();
        for crease in [0.0, 30.0, 180.0] {
            let v = smooth_normals(&positions, &triangles, crease);
            assert_eq!(v.positions.len(), positions.len(), "crease {crease}");
            assert!(v.normals.iter().all(|n| n.abs_diff_eq(Vec3::Z, NORMALIZE_ROUNDING)), "{:?}", v.normals);
        }
    }

    #[test]
    fn degenerate_triangles_give_unit_normals_not_nan() {
        let positions = [Vec3::ZERO, Vec3::X, 2.0 * Vec3::X, Vec3::Y];
        // A lone zero-area triangle, then one beside a proper triangle.
        for triangles in [vec![[0, 1, 2]], vec![[0, 1, 2], [0, 1, 3]]] {
            for crease in [0.0, 45.0, 180.0, f32::NAN] {
                let v = smooth_normals(&positions, &triangles, crease);
                for n in &v.normals {
                    assert!((n.length() - 1.0).abs() < 1e-6, "{n} for {triangles:?}, crease {crease}");
                }
            }
        }
    }

    #[test]
    fn unused_positions_are_dropped() {
        let positions = [Vec3::ZERO, Vec3::splat(9.0), Vec3::X, Vec3::Y];
        let v = smooth_normals(&positions, &[[0, 2, 3]], 180.0);
        assert_eq!(v.positions, [Vec3::ZERO, Vec3::X, Vec3::Y]);
        assert_eq!(v.indices, [0, 1, 2]);
    }

    #[test]
    fn fandisk_at_30_degrees_splits_its_sharp_edges() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/meshes/fandisk.obj");
        let mesh = super::super::obj::load_obj(path.as_ref(), 30.0).unwrap().mesh;
        let file_positions = 6475;
        assert!(mesh.positions.len() > file_positions, "{} vertices", mesh.positions.len());
        assert_eq!(mesh.triangle_count(), 12946);
        let smooth = super::super::obj::load_obj(path.as_ref(), 180.0).unwrap().mesh;
        assert_eq!(smooth.positions.len(), file_positions);
    }

    #[test]
    fn a_fan_and_a_mesh_on_few_positions_get_their_faces_normals() {
        // Normalising sums of thousands of equal area normals is within a few ulp.
        const TOLERANCE: f32 = 1e-5;
        // A flat fan of 10,000 triangles about one centre: +Z everywhere, a vertex a position.
        let rim = (0..=10_000).map(|i| {
            let phi = std::f32::consts::TAU * i as f32 / 10_000.0;
            Vec3::new(phi.cos(), phi.sin(), 1.0)
        });
        let positions: Vec<Vec3> = std::iter::once(Vec3::Z).chain(rim).collect();
        let fan: Vec<[u32; 3]> = (1..=10_000).map(|i| [0, i, i + 1]).collect();
        let v = smooth_normals(&positions, &fan, 30.0);
        assert_eq!(v.positions.len(), positions.len());
        assert!(v.normals.iter().all(|n| n.abs_diff_eq(Vec3::Z, TOLERANCE)), "not +Z");
        // A regular tetrahedron's four faces, 2,500 times each in a shuffled order and starting
        // at any corner, on its 4 positions. Below the 109° between faces each corner takes its
        // face's normal, −(the opposite position) / √3; at 180° the mean of three, along its
        // position.
        let positions =
            [Vec3::ONE, Vec3::new(1.0, -1.0, -1.0), Vec3::new(-1.0, 1.0, -1.0), Vec3::new(-1.0, -1.0, 1.0)];
        let faces = [[1, 3, 2], [0, 2, 3], [0, 3, 1], [0, 1, 2]];
        let triangles: Vec<[u32; 3]> = (0..10_000u32)
            .map(|i| {
                let t = i * 7919 % 10_000; // a permutation: 7919 is prime
                let [a, b, c] = faces[(t % 4) as usize];
                [[a, b, c], [b, c, a], [c, a, b]][(t / 4 % 3) as usize]
            })
            .collect();
        for (k, [a, b, c]) in faces.iter().map(|f| f.map(|p| positions[p as usize])).enumerate() {
            assert_eq!(face_normal(a, b, c), -4.0 * positions[k], "face {k} faces inwards");
        }
        let sharp = smooth_normals(&positions, &triangles, 60.0);
        assert_eq!(sharp.positions.len(), 12, "a vertex per face and position");
        let smooth = smooth_normals(&positions, &triangles, 180.0);
        assert_eq!(smooth.positions.len(), 4);
        for (t, corners) in triangles.iter().zip(sharp.indices.chunks(3).zip(smooth.indices.chunks(3))) {
            let opposite = (0..4).find(|p| !t.contains(p)).unwrap();
            for k in 0..3 {
                let own = -positions[opposite as usize] / 3f32.sqrt();
                let (n_sharp, n_smooth) =
                    (sharp.normals[corners.0[k] as usize], smooth.normals[corners.1[k] as usize]);
                assert!(n_sharp.abs_diff_eq(own, TOLERANCE), "{n_sharp} is not {own}");
                let along = positions[t[k] as usize] / 3f32.sqrt();
                assert!(n_smooth.abs_diff_eq(along, TOLERANCE), "{n_smooth} is not {along}");
            }
        }
    }

    #[test]
    fn positions_shared_out_in_any_runs_give_the_plain_paths_vertices() {
        // A noisy 40x40 grid, a fan of 300 triangles about one position (the high-valence path)
        // and an unused position between them; smoothing groups 1, 2 and none in turn.
        let mut seed = 1u32;
        let mut noise = || {
            seed = seed.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            (seed >> 8) as f32 / (1u32 << 24) as f32 - 0.5
        };
        let w = 40u32;
        let mut positions: Vec<Vec3> =
            (0..w * w).map(|i| Vec3::new((i % w) as f32, (i / w) as f32, noise())).collect();
        let mut triangles: Vec<[u32; 3]> = (0..w - 1)
            .flat_map(|y| (0..w - 1).map(move |x| y * w + x))
            .flat_map(|a| [[a, a + 1, a + w + 1], [a, a + w + 1, a + w]])
            .collect();
        positions.push(Vec3::splat(9.0));
        let centre = positions.len() as u32;
        positions.push(Vec3::new(0.0, 0.0, 5.0));
        let rim = positions.len() as u32;
        for k in 0..301 {
            let phi = k as f32 * 0.02;
            positions.push(Vec3::new(phi.cos(), phi.sin(), 5.0 + noise()));
        }
        triangles.extend((0..300).map(|k| [centre, rim + k, rim + k + 1]));
        let groups: Vec<u32> = (0..triangles.len() as u32).map(|t| t % 3).collect();
        let by_position = CornersByPosition::new(positions.len(), &triangles);
        let bits =
            |v: &Vertices| v.normals.iter().map(|n| n.to_array().map(f32::to_bits)).collect::<Vec<_>>();
        // Sources split some vertices: the corners of every seventh triangle are apart.
        let source = |c: usize| (c / 3 % 7 == 0).then_some(c / 3);
        for groups in [None, Some(&groups[..])] {
            for crease in [30.0, 180.0] {
                let corners =
                    corner_normals(&positions, &triangles, &by_position, crease, groups, MAX_EXACT_VALENCE);
                let plain =
                    weld_with(&positions, &triangles, &by_position, &corners, source, MAX_EXACT_VALENCE);
                assert!(plain.positions.len() > positions.len(), "sources and creases split vertices");
                let sizes = [
                    (1, 1),
                    (1, 7),
                    (5, 64),
                    (100, 1000),
                    (usize::MAX, usize::MAX),
                    (CORNERS_PER_TASK, CORNERS_PER_WAVE),
                ];
                for (task, wave) in sizes {
                    let runs = Runs { task, wave };
                    let v = smooth_normals_in_runs(
                        &positions,
                        &triangles,
                        Crease::new(crease),
                        groups,
                        source,
                        runs,
                    );
                    let what = format!(
                        "tasks of {task}, waves of {wave}, crease {crease}, groups {}",
                        groups.is_some()
                    );
                    assert!(v == plain && bits(&v) == bits(&plain), "{what}");
                }
            }
        }
    }

    #[test]
    fn a_position_of_more_than_255_vertices_indexes_each_of_them() {
        // A fan of 600 triangles about position 0 whose corners all have sources of their own:
        // every corner is a vertex of its own, 600 of them at position 0 (ranks past a byte).
        let positions: Vec<Vec3> = (0..602).map(|i| Vec3::new(i as f32, (i * i) as f32, 0.0)).collect();
        let triangles: Vec<[u32; 3]> = (1..601).map(|i| [0, i, i + 1]).collect();
        let by_position = CornersByPosition::new(positions.len(), &triangles);
        let normals = vec![Vec3::Z; 3 * triangles.len()];
        let welded = weld(&positions, &triangles, &by_position, &normals, |c| c);
        let computed = smooth_normals_in_groups(&positions, &triangles, 30.0, None, |c| c);
        for v in [welded, computed] {
            assert_eq!(v.positions.len(), 3 * triangles.len(), "a vertex per corner");
            let mut seen = vec![false; v.positions.len()];
            for (c, &i) in v.indices.iter().enumerate() {
                assert_eq!(v.positions[i as usize], positions[triangles.as_flattened()[c] as usize]);
                assert!(!std::mem::replace(&mut seen[i as usize], true), "vertex {i} indexed twice");
            }
            // Position 0's vertices come first, in triangle order.
            assert!((0..triangles.len()).all(|t| v.indices[3 * t] == t as u32));
        }
    }

    #[test]
    fn a_hashed_weld_makes_the_same_vertices_as_the_linear_one() {
        // A fan of 400 triangles about position 0, with corner normals of three kinds (−0 among
        // them) and sources of five.
        let positions: Vec<Vec3> = (0..402).map(|i| Vec3::new(i as f32, (i * i) as f32, 0.0)).collect();
        let triangles: Vec<[u32; 3]> = (1..401).map(|i| [0, i, i + 1]).collect();
        let by_position = CornersByPosition::new(positions.len(), &triangles);
        let normals: Vec<Vec3> = (0..3 * triangles.len())
            .map(|c| [Vec3::Z, Vec3::new(-0.0, 0.0, 1.0), Vec3::X][c % 7 % 3])
            .collect();
        let source = |c: usize| c % 5;
        let linear = weld_with(&positions, &triangles, &by_position, &normals, source, usize::MAX);
        let hashed = weld_with(&positions, &triangles, &by_position, &normals, source, 0);
        assert_eq!(linear, hashed);
        let bits =
            |v: &Vertices| v.normals.iter().map(|n| n.to_array().map(f32::to_bits)).collect::<Vec<_>>();
        assert_eq!(bits(&linear), bits(&hashed), "the first corner's normal, −0 or +0, is kept");
    }
}

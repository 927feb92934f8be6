//! Step 2 at a position of more than [`MAX_EXACT_VALENCE`] corners, in work linear in its
//! corners; the exact path's crease test between every pair of its faces would be quadratic
//! (a 100,000-corner polygon took tens of seconds).
//!
//! The faces around the position are taken one smoothing group at a time (all of them where
//! the mesh has no groups; a face in no group is faceted, as on the exact path). The exact
//! path's rules that need no pairwise test stay as they are: a degenerate face's corner sums
//! the whole group, a crease of 180° or more sums the whole group for every corner, and a NaN
//! crease only the corner's own face. Otherwise a corner of face `f` needs `S(u_f)`, the sum,
//! in triangle order, of the faces `g` with `u_f · u_g ≥ cos` (f32, as the exact path computes
//! it), and gets it by the first of these that applies:
//!
//! 1. **One ball** (exact): the group's unit normals provably all pass the test with each other
//!    ([`Ball::test`]), so every corner sums them all. A plane (a fan-triangulated polygon, a
//!    disc) or a gently curved cap.
//! 2. **Few near** (exact): the unit normals are put into buckets, cubes whose edge is at least
//!    the distance between two normals that pass, so the 27 buckets about `u_f` hold every `g`
//!    that passes; where they hold at most [`MAX_EXACT_VALENCE`] faces, the corner tests them
//!    as the exact path would, at most that many tests per corner.
//! 3. **Decided cells** (exact set): each bucket is cut into 4³ cells, and each cell's normals
//!    are bounded by a ball; where, for `f`'s cell, every cell of those 27 buckets provably
//!    passes the test with all of it or with none of it, its corners sum the faces of the cells
//!    that pass. Where those cells form a group that passes only itself (each of them decided
//!    with the same cells), in triangle order: the exact path's bits, for normals in tight
//!    groups well apart from each other (+Z and −Z, a polygon that rounding folded; the faces
//!    of a finely triangulated cube's corner). Elsewhere the cells' sums, cell by cell.
//! 4. **Interpolated** (approximate): `S` is estimated at the directions of the eight corners
//!    of `f`'s cell (grid nodes, `h` = a quarter bucket apart) and interpolated trilinearly at
//!    `u_f`, or taken as it is where all eight are equal bit for bit. At a node, a cell that
//!    passes adds its sum; one the test straddles adds its faces that pass if it has at most
//!    [`MAX_STRADDLING_FACES`], else the sums of its 4³ parts that pass, and of a part the test
//!    straddles the share of its ball that passes. The result is thus a weighted mean of sums
//!    for directions within `2√3 h ≈ 0.87` crease chord of `u_f`; where `S` varies smoothly
//!    (many faces, as at a cone's tip: within a degree of the exact normals in the tests) that
//!    is close, and where it jumps (a dense group of normals about the crease angle away) it
//!    blends the two sides.
//!
//! **Work.** Each face is hashed into its cell once and visited in a few passes in triangle
//! order; past that the work is on cells, parts and nodes, never on every face near a node:
//! rule 2 tests at most [`MAX_EXACT_VALENCE`] faces a corner, a cell's decision one ball test
//! per cell of its 27 buckets, a node one per cell near it (and per part, or per face of a
//! cell of at most [`MAX_STRADDLING_FACES`], where it straddles one). A position of millions of
//! corners on a few hundred cells (a polygon on 256 positions, a fan) thus costs a few passes
//! over its faces (`tests::hostile_structures_take_work_linear_in_their_corners` counts the
//! work). Nothing depends on a hash map's iteration order: every sum runs in triangle order,
//! cell by cell in cell order, or over the eight nodes in order.

use std::collections::HashMap;

use glam::{DVec3, IVec3, Vec3};

use super::{AroundFace, Crease, MAX_EXACT_VALENCE, NO_SMOOTHING_GROUP, corner_normal};

/// Cells (and grid node spacings) per bucket edge, along each axis.
const CELLS_PER_BUCKET: i32 = 4;

/// γ₃ = 3u / (1 − 3u), u = 2⁻²⁴: the largest error of an f32 dot product of three terms, in
/// any order and with or without fused multiply-adds, relative to `|a| |b|` (Higham, Accuracy
/// and Stability of Numerical Algorithms, §3.1).
const F32_DOT_ERROR: f64 = 3.0 * F32_UNIT_ROUNDOFF / (1.0 - 3.0 * F32_UNIT_ROUNDOFF);
const F32_UNIT_ROUNDOFF: f64 = 1.0 / (1u64 << 24) as f64;

/// The squared length of an f32 vector normalised by glam (`v * (1 / |v|)`: a few ulp from 1)
/// is at most this.
const NORMALISED_SQUARED_AT_MOST: f64 = 1.0 + 1e-6;

/// What the bounds of [`Ball::test`] allow for their own f64 arithmetic: a few 1e-16 on values
/// of at most 4, with a margin of three orders of magnitude.
const F64_SLACK: f64 = 1e-12;

/// Counts `n` units of work (a crease test, a ball test, a face added to a sum), for the tests
/// that hold the work per corner to a bound; it does nothing outside tests.
#[inline(always)]
fn count_work(n: usize) {
    #[cfg(test)]
    WORK.with(|work| work.set(work.get() + n as u64));
    #[cfg(not(test))]
    let _ = n;
}

#[cfg(test)]
thread_local! {
    /// The work [`count_work`] counted on this thread.
    static WORK: std::cell::Cell<u64> = const { std::cell::Cell::new(0) };
}

/// The normal of each corner at one position into `normals`, one per corner in the order of
/// `around` (the face of each corner).
pub(super) fn corner_normals_at(
    around: &[AroundFace],
    groups: Option<&[u32]>,
    crease: Crease,
    normals: &mut [Vec3],
) {
    // Each smoothing group's faces, as indices into `around`, in triangle order.
    let mut members: Vec<Vec<usize>> = Vec::new();
    match groups {
        None => members.push((0..around.len()).collect()),
        Some(groups) => {
            let mut group_index: HashMap<u32, usize> = HashMap::new();
            for (i, f) in around.iter().enumerate() {
                let group = groups[f.face];
                if group == NO_SMOOTHING_GROUP {
                    normals[i] = corner_normal(f.area, f.unit);
                    continue;
                }
                let k = *group_index.entry(group).or_insert_with(|| {
                    members.push(Vec::new());
                    members.len() - 1
                });
                members[k].push(i);
            }
        }
    }
    for members in &members {
        smooth_group(around, members, crease, normals);
    }
}

/// What a non-degenerate face's corner sums, in one smoothing group at one position.
enum Rule<'a> {
    /// Every face of the group.
    All,
    /// Its own face only (a NaN crease).
    Own,
    /// A sum that is not finite: the corner falls back to its face's normal.
    NotFinite,
    /// Every non-degenerate face of the group: this sum (one ball).
    Ball(Vec3),
    /// The faces near its normal (few near, decided cells, interpolated).
    Spread(Box<Spread<'a>>),
}

/// The normals of the corners `members` (indices into `around`, and into `normals`) of one
/// smoothing group.
fn smooth_group(around: &[AroundFace], members: &[usize], crease: Crease, normals: &mut [Vec3]) {
    let faces = || members.iter().map(|&i| around[i]);
    let degenerate = |f: &AroundFace| f.unit == Vec3::ZERO;
    let sum_all: Vec3 = faces().map(|f| f.area).sum();
    // Where the exact test lets a degenerate face count for every face (`u_f · 0 >= cos`), one
    // whose area normal is not zero (but infinite or NaN) makes every such sum not finite. A
    // degenerate face of zero area changes no sum's bits: a sum from +0 never becomes −0.
    let degenerate_counts = 0.0 >= crease.cos;
    let units = || faces().filter(|f| !degenerate(f)).map(|f| f.unit);
    let lengths = Lengths::of(units());
    let rule = if crease.smooth_all {
        Rule::All
    } else if crease.cos.is_nan() {
        Rule::Own
    } else if degenerate_counts && faces().any(|f| degenerate(&f) && f.area != Vec3::ZERO) {
        Rule::NotFinite
    } else if Ball::of(units()).is_some_and(|b| b.test(&b, lengths, crease.cos) == Some(true)) {
        Rule::Ball(faces().filter(|f| !degenerate(f)).map(|f| f.area).sum())
    } else {
        Rule::Spread(Box::new(Spread::new(around, members, crease.cos, lengths)))
    };
    for &i in members {
        let f = around[i];
        let sum = match &rule {
            _ if degenerate(&f) => sum_all,
            Rule::All => sum_all,
            Rule::Own => Vec3::ZERO + f.area,
            Rule::NotFinite => Vec3::NAN,
            Rule::Ball(sum) => *sum,
            Rule::Spread(_) => continue,
        };
        normals[i] = corner_normal(sum, f.unit);
    }
    if let Rule::Spread(spread) = rule {
        spread.sums(|i, sum| normals[i] = corner_normal(sum, around[i].unit));
    }
}

/// The range of the squared lengths of some f32 unit normals (unit to within a few ulp).
#[derive(Debug, Clone, Copy)]
struct Lengths {
    shortest_squared: f64,
    longest_squared: f64,
}

impl Lengths {
    fn of(units: impl Iterator<Item = Vec3> + Clone) -> Self {
        let squared = units.map(|u| u.as_dvec3().length_squared());
        Lengths {
            shortest_squared: squared.clone().fold(f64::INFINITY, f64::min),
            longest_squared: squared.fold(0.0, f64::max),
        }
    }

    /// The largest distance between two of the normals, or one and a normalised grid node
    /// direction, whose f32 dot product is `>= cos`: `|u − v|² = |u|² + |v|² − 2 u·v`, and the
    /// f32 `u·v` is within [`F32_DOT_ERROR`] `|u| |v|` of the exact one.
    fn passing_distance(self, cos: f32) -> f64 {
        let l = self.longest_squared.max(NORMALISED_SQUARED_AT_MOST);
        (2.0 * l - 2.0 * f64::from(cos) + 2.0 * F32_DOT_ERROR * l + F64_SLACK).max(0.0).sqrt()
    }

    /// The range with `u`'s squared length in it too.
    fn with(self, u: Vec3) -> Self {
        let squared = u.as_dvec3().length_squared();
        Lengths {
            shortest_squared: self.shortest_squared.min(squared),
            longest_squared: self.longest_squared.max(squared),
        }
    }
}

/// A ball in unit-normal space holding some unit normals: their mean, and the largest distance
/// of one from it (f64).
#[derive(Debug, Clone, Copy)]
struct Ball {
    centre: DVec3,
    radius: f64,
}

impl Ball {
    /// `None` for no normals.
    fn of(units: impl Iterator<Item = Vec3> + Clone) -> Option<Ball> {
        let count = units.clone().count();
        if count == 0 {
            return None;
        }
        let centre = units.clone().map(|u| u.as_dvec3()).sum::<DVec3>() / count as f64;
        let radius = units.map(|u| u.as_dvec3().distance(centre)).fold(0.0, f64::max);
        Some(Ball { centre, radius })
    }

    /// Whether `u.dot(v) >= cos`, in f32, holds for every `u` of this ball and `v` of `other`
    /// (`Some(true)`), for none (`Some(false)`), or cannot be told from the balls (`None`).
    /// Their distance `|u − v|` is within `radius + other.radius` of the centres' (the
    /// triangle inequality), so the exact `u · v = (|u|² + |v|² − |u − v|²) / 2` has bounds,
    /// and the f32 one is within [`F32_DOT_ERROR`] `|u| |v|` of it.
    fn test(&self, other: &Ball, lengths: Lengths, cos: f32) -> Option<bool> {
        let apart = self.centre.distance(other.centre);
        let (nearest, farthest) =
            ((apart - self.radius - other.radius).max(0.0), apart + self.radius + other.radius);
        let rounding = F32_DOT_ERROR * lengths.longest_squared + F64_SLACK;
        let lowest = lengths.shortest_squared - farthest * farthest / 2.0 - rounding;
        let highest = lengths.longest_squared - nearest * nearest / 2.0 + rounding;
        let cos = f64::from(cos);
        if lowest >= cos {
            Some(true)
        } else if highest < cos {
            Some(false)
        } else {
            None
        }
    }

    /// About which part of this ball's normals `u` pass `direction · u >= cos`, for a unit
    /// `direction`: `direction · u` lies within `radius` of `direction · centre`, and the part
    /// is taken to grow linearly across that range.
    fn passing_part(&self, direction: Vec3, cos: f32) -> f32 {
        let (along, cos) = (direction.as_dvec3().dot(self.centre), f64::from(cos));
        if self.radius == 0.0 {
            return if along >= cos { 1.0 } else { 0.0 };
        }
        ((along + self.radius - cos) / (2.0 * self.radius)).clamp(0.0, 1.0) as f32
    }
}

/// A smoothing group's faces where their normals spread, and what their corners sum
/// (rules 2 to 4 of the module documentation). Each face is counted into its cell once; past
/// that, the work is on cells (a cell's faces are visited again only where it is few near, or
/// where a node's test straddles a cell of at most [`MAX_STRADDLING_FACES`]), so that the
/// work does not grow with the faces a cell or a bucket holds.
struct Spread<'a> {
    around: &'a [AroundFace],
    members: &'a [usize],
    /// The crease test, as in [`Crease::cos`].
    cos: f32,
    lengths: Lengths,
    /// The edge of a cell, and the spacing of the grid nodes (a cell's corners).
    spacing: f32,
    cells: Vec<Cell>,
    /// Per member, its cell ([`NO_CELL`]: a degenerate face, in none).
    cell_of: Vec<u32>,
    /// The members of every cell, cell after cell, each cell's in triangle order
    /// ([`Cell::faces`]).
    faces: Vec<u32>,
    /// Each bucket's cells and faces, by bucket (a cell key divided by [`CELLS_PER_BUCKET`]).
    buckets: HashMap<IVec3, Bucket>,
    /// The buckets in order of their first face.
    bucket_keys: Vec<IVec3>,
    /// `S` at the grid nodes asked for so far.
    nodes: HashMap<IVec3, Vec3>,
    /// The parts of the cells of many faces, cell after cell ([`Cell::parts`]).
    parts: Vec<Part>,
}

/// A member of no cell.
const NO_CELL: u32 = u32::MAX;

/// A cell that is not decided, in [`Spread::decided`].
const NO_SET: u32 = u32::MAX;

/// A node's test straddles a cell (some of its normals may pass, some not): one of at most
/// this many faces is tested face by face, a larger one weighted by where the crease cuts its
/// ball. A bound, so that a node costs at most this many tests per cell near it.
const MAX_STRADDLING_FACES: usize = 64;

#[derive(Debug, Clone)]
struct Cell {
    key: IVec3,
    /// Its members' range of [`Spread::faces`].
    faces: std::ops::Range<usize>,
    ball: Ball,
    /// The sum of its faces' area normals, in triangle order.
    area: Vec3,
    /// Its range of [`Spread::parts`]: none for a cell of at most [`MAX_STRADDLING_FACES`].
    parts: std::ops::Range<usize>,
}

/// A part of a cell ([`Spread::parts_of`]).
#[derive(Debug, Clone)]
struct Part {
    ball: Ball,
    area: Vec3,
}

/// Parts of a cell along each axis, where a node's test straddles a cell of many faces.
const PARTS_PER_CELL: i32 = 4;

#[derive(Debug, Clone, Default)]
struct Bucket {
    cells: Vec<u32>,
    faces: usize,
}

/// What the corners of a cell sum.
#[derive(Debug, Clone)]
enum CellSum {
    /// Its bucket has few faces near it: each corner's own sum (rule 2).
    FewNear,
    /// One sum for all (rule 3, or rule 4 where the eight nodes are equal).
    Sum(Vec3),
    /// `S` at its eight corners, in [`CUBE_CORNERS`]' order, to interpolate (rule 4).
    Nodes([Vec3; 8]),
}

/// What the corners of a cell whose bucket has many faces near it sum.
#[derive(Debug, Clone, PartialEq)]
enum Passing {
    /// Every cell near it passes the test with all of it or with none: these (sorted).
    Decided(Vec<u32>),
    /// Some cell may pass with part of it.
    Undecided,
}

impl<'a> Spread<'a> {
    fn new(around: &'a [AroundFace], members: &'a [usize], cos: f32, lengths: Lengths) -> Self {
        // A bucket's edge is at least the distance of two normals that pass; the 1% covers the
        // rounding of `u / spacing`, a few 1e-7 of it.
        let bucket = lengths.passing_distance(cos) * 1.01;
        let spacing = (bucket / f64::from(CELLS_PER_BUCKET)) as f32;
        let mut spread = Spread {
            around,
            members,
            cos,
            lengths,
            spacing,
            cells: Vec::new(),
            cell_of: vec![NO_CELL; members.len()],
            faces: Vec::new(),
            buckets: HashMap::new(),
            bucket_keys: Vec::new(),
            nodes: HashMap::new(),
            parts: Vec::new(),
        };
        spread.count_into_cells();
        spread
    }

    /// Each non-degenerate member into its cell: the cell's faces, area sum and ball.
    fn count_into_cells(&mut self) {
        let mut cell_of_key: HashMap<IVec3, u32> = HashMap::new();
        // The cells of keys met lately, in slots by a cheap hash of the key: most faces find
        // theirs here, without the map's hashing (which stays the one that a file cannot
        // steer; a key that it sends to a taken slot only costs the map's lookup).
        let mut recent = vec![(IVec3::MAX, NO_CELL); RECENT_CELLS];
        let mut centres: Vec<DVec3> = Vec::new();
        let mut counts: Vec<usize> = Vec::new();
        for (j, &i) in self.members.iter().enumerate() {
            let AroundFace { unit, area, .. } = self.around[i];
            if unit == Vec3::ZERO {
                continue;
            }
            let key = self.cell_key(unit);
            let slot = &mut recent[recent_slot(key)];
            if slot.0 == key {
                self.cell_of[j] = slot.1;
                let c = slot.1 as usize;
                self.cells[c].area += area;
                centres[c] += unit.as_dvec3();
                counts[c] += 1;
                continue;
            }
            let cell = *cell_of_key.entry(key).or_insert_with(|| {
                let cell = self.cells.len() as u32;
                let bucket = bucket_of(key);
                let entry = self.buckets.entry(bucket).or_insert_with(|| {
                    self.bucket_keys.push(bucket);
                    Bucket::default()
                });
                entry.cells.push(cell);
                let ball = Ball { centre: DVec3::ZERO, radius: 0.0 };
                self.cells.push(Cell { key, faces: 0..0, ball, area: Vec3::ZERO, parts: 0..0 });
                centres.push(DVec3::ZERO);
                counts.push(0);
                cell
            });
            recent[recent_slot(key)] = (key, cell);
            self.cell_of[j] = cell;
            let c = cell as usize;
            self.cells[c].area += area;
            centres[c] += unit.as_dvec3();
            counts[c] += 1;
        }
        let mut next = 0;
        for (c, cell) in self.cells.iter_mut().enumerate() {
            cell.faces = next..next + counts[c];
            cell.ball.centre = centres[c] / counts[c] as f64;
            next += counts[c];
            self.buckets.get_mut(&bucket_of(cell.key)).expect("registered").faces += counts[c];
        }
        let mut slot: Vec<usize> = self.cells.iter().map(|c| c.faces.start).collect();
        self.faces = vec![0; next];
        for (j, &cell) in self.cell_of.iter().enumerate().filter(|&(_, &c)| c != NO_CELL) {
            let c = cell as usize;
            self.faces[slot[c]] = j as u32;
            slot[c] += 1;
            let distance = self.unit(j).as_dvec3().distance(self.cells[c].ball.centre);
            self.cells[c].ball.radius = self.cells[c].ball.radius.max(distance);
        }
        self.divide_into_parts();
    }

    /// The parts of each cell of more than [`MAX_STRADDLING_FACES`] faces: its faces by the
    /// [`PARTS_PER_CELL`]³ cubes of the cell they fall in, each with its sum and a ball about
    /// the cube's centre, for a node whose test straddles the cell. One pass over the faces in
    /// triangle order, with room for every part of these cells (at most one per face).
    fn divide_into_parts(&mut self) {
        const PARTS: usize = (PARTS_PER_CELL * PARTS_PER_CELL * PARTS_PER_CELL) as usize;
        let mut first_slot = vec![NO_CELL; self.cells.len()];
        let mut slots = 0;
        for (c, cell) in self.cells.iter().enumerate() {
            if cell.faces.len() > MAX_STRADDLING_FACES {
                first_slot[c] = slots as u32;
                slots += PARTS;
            }
        }
        if slots == 0 {
            return;
        }
        let part_size = self.spacing / PARTS_PER_CELL as f32;
        let mut parts =
            vec![Part { ball: Ball { centre: DVec3::ZERO, radius: 0.0 }, area: Vec3::ZERO }; slots];
        let mut counts = vec![0u32; slots];
        for (c, &first) in first_slot.iter().enumerate().filter(|&(_, &f)| f != NO_CELL) {
            let corner = self.cells[c].key * PARTS_PER_CELL;
            for (k, part) in parts[first as usize..first as usize + PARTS].iter_mut().enumerate() {
                let at = IVec3::new(k as i32, k as i32 / PARTS_PER_CELL, k as i32 / PARTS_PER_CELL.pow(2))
                    % PARTS_PER_CELL;
                part.ball.centre = ((corner + at).as_dvec3() + 0.5) * f64::from(part_size);
            }
        }
        for (j, &cell) in self.cell_of.iter().enumerate() {
            let Some(&first) = first_slot.get(cell as usize).filter(|&&f| f != NO_CELL) else { continue };
            let AroundFace { unit, area, .. } = self.around[self.members[j]];
            let u = unit / part_size;
            let at = (IVec3::new(floor(u.x), floor(u.y), floor(u.z))
                - self.cells[cell as usize].key * PARTS_PER_CELL)
                .clamp(IVec3::ZERO, IVec3::splat(PARTS_PER_CELL - 1));
            let slot = first as usize + ((at.z * PARTS_PER_CELL + at.y) * PARTS_PER_CELL + at.x) as usize;
            let part = &mut parts[slot];
            part.area += area;
            part.ball.radius = part.ball.radius.max(unit.as_dvec3().distance(part.ball.centre));
            counts[slot] += 1;
        }
        for (c, &first) in first_slot.iter().enumerate().filter(|&(_, &f)| f != NO_CELL) {
            let start = self.parts.len();
            let range = first as usize..first as usize + PARTS;
            self.parts.extend(range.filter(|&k| counts[k] > 0).map(|k| parts[k].clone()));
            self.cells[c].parts = start..self.parts.len();
        }
    }

    fn cell_key(&self, u: Vec3) -> IVec3 {
        let v = u / self.spacing;
        IVec3::new(floor(v.x), floor(v.y), floor(v.z))
    }

    fn unit(&self, j: usize) -> Vec3 {
        self.around[self.members[j]].unit
    }

    fn area(&self, j: usize) -> Vec3 {
        self.around[self.members[j]].area
    }

    fn cell_faces(&self, cell: u32) -> &[u32] {
        &self.faces[self.cells[cell as usize].faces.clone()]
    }

    /// The cells of the 27 buckets about `bucket`, bucket by bucket.
    fn near_cells(&self, bucket: IVec3) -> impl Iterator<Item = u32> + '_ {
        near_buckets(bucket).filter_map(|b| self.buckets.get(&b)).flat_map(|b| b.cells.iter().copied())
    }

    /// The sum of each non-degenerate member's corner, as `put(i, sum)` for `i` its index
    /// into `around`: those of few-near buckets bucket by bucket, then the others in triangle
    /// order (one pass over the faces, from what each cell sums).
    fn sums(mut self, mut put: impl FnMut(usize, Vec3)) {
        let mut cell_sums: Vec<CellSum> = vec![CellSum::FewNear; self.cells.len()];
        let mut passing: Vec<Option<Passing>> = vec![None; self.cells.len()];
        for k in 0..self.bucket_keys.len() {
            let bucket = self.bucket_keys[k];
            let near_count: usize =
                near_buckets(bucket).filter_map(|b| self.buckets.get(&b)).map(|b| b.faces).sum();
            if near_count <= MAX_EXACT_VALENCE {
                self.few_near(bucket, &mut put);
            } else {
                for &cell in &self.buckets[&bucket].cells {
                    passing[cell as usize] = Some(self.passing(cell));
                }
            }
        }
        self.decided(&passing, &mut cell_sums);
        for (cell, passing) in passing.iter().enumerate() {
            if *passing == Some(Passing::Undecided) {
                cell_sums[cell] = self.nodes_of(self.cells[cell].key);
            }
        }
        for (j, &cell) in self.cell_of.iter().enumerate() {
            let sum = match &cell_sums.get(cell as usize) {
                None | Some(CellSum::FewNear) => continue, // degenerate, or done
                Some(CellSum::Sum(sum)) => *sum,
                Some(CellSum::Nodes(nodes)) => {
                    let t = self.unit(j) / self.spacing - self.cells[cell as usize].key.as_vec3();
                    let weight = |offset: IVec3| {
                        let w = Vec3::select(offset.cmpeq(IVec3::ZERO), Vec3::ONE - t, t);
                        w.x * w.y * w.z
                    };
                    CUBE_CORNERS.iter().zip(nodes).map(|(&offset, &sum)| weight(offset) * sum).sum()
                }
            };
            count_work(1);
            put(self.members[j], sum);
        }
    }

    /// Rule 2, few near: the faces of `bucket`'s cells tested against every face of the 27
    /// buckets about it, as the exact path would, in its order.
    fn few_near(&self, bucket: IVec3, put: &mut impl FnMut(usize, Vec3)) {
        let mut near: Vec<u32> =
            self.near_cells(bucket).flat_map(|c| self.cell_faces(c).iter().copied()).collect();
        near.sort_unstable();
        for &cell in &self.buckets[&bucket].cells {
            for &j in self.cell_faces(cell) {
                let u_f = self.unit(j as usize);
                count_work(near.len());
                let sum = near
                    .iter()
                    .filter(|&&g| g == j || u_f.dot(self.unit(g as usize)) >= self.cos)
                    .map(|&g| self.area(g as usize))
                    .sum();
                put(self.members[j as usize], sum);
            }
        }
    }

    /// Whether every cell near `cell` passes the test with all of it or with none, and which.
    fn passing(&self, cell: u32) -> Passing {
        let own = &self.cells[cell as usize];
        let mut passing = Vec::new();
        for other in self.near_cells(bucket_of(own.key)) {
            count_work(1);
            match own.ball.test(&self.cells[other as usize].ball, self.lengths, self.cos) {
                Some(true) => passing.push(other),
                Some(false) => {}
                None => return Passing::Undecided,
            }
        }
        passing.sort_unstable();
        Passing::Decided(passing)
    }

    /// Rule 3, decided cells: each corner sums the faces of the cells that pass. Where those
    /// cells are a group that passes only itself (each of them is decided with the same cells),
    /// the sum is over their faces in triangle order, the exact path's bits, in one pass over
    /// the faces for all such groups; elsewhere it is the cells' sums added cell by cell.
    fn decided(&self, passing: &[Option<Passing>], cell_sums: &mut [CellSum]) {
        // Each decided cell's passing cells, as a number that is the same for the same cells.
        let mut set_of_cells: HashMap<&[u32], u32> = HashMap::new();
        let set: Vec<u32> = passing
            .iter()
            .map(|p| match p {
                Some(Passing::Decided(cells)) => {
                    count_work(cells.len());
                    let next = set_of_cells.len() as u32;
                    *set_of_cells.entry(cells).or_insert(next)
                }
                _ => NO_SET,
            })
            .collect();
        // A cell is in a group where each of its passing cells passes the same cells.
        let in_group: Vec<bool> = passing
            .iter()
            .zip(&set)
            .map(|(p, &own)| match p {
                Some(Passing::Decided(cells)) => cells.iter().all(|&c| set[c as usize] == own),
                _ => false,
            })
            .collect();
        let mut group_sums = vec![Vec3::ZERO; set_of_cells.len()];
        for (j, &cell) in self.cell_of.iter().enumerate() {
            if cell != NO_CELL && in_group[cell as usize] {
                group_sums[set[cell as usize] as usize] += self.area(j);
            }
        }
        for (cell, p) in passing.iter().enumerate() {
            let Some(Passing::Decided(cells)) = p else { continue };
            cell_sums[cell] = CellSum::Sum(if in_group[cell] {
                group_sums[set[cell] as usize]
            } else {
                cells.iter().map(|&c| self.cells[c as usize].area).sum()
            });
        }
    }

    /// Rule 4, interpolated: `S` at the eight corners of cell `key` (grid nodes), to be
    /// interpolated trilinearly at each of its faces' normals, or taken as it is where all eight
    /// are equal bit for bit.
    fn nodes_of(&mut self, key: IVec3) -> CellSum {
        let nodes = CUBE_CORNERS.map(|offset| self.node_sum(key + offset));
        let bits = |s: &Vec3| s.to_array().map(f32::to_bits);
        if nodes.iter().all(|s| bits(s) == bits(&nodes[0])) {
            CellSum::Sum(nodes[0])
        } else {
            CellSum::Nodes(nodes)
        }
    }

    /// `S` at the direction of grid node `key`, a corner of a cell that holds a normal (so
    /// within `√3` spacings of the unit sphere and not near the origin), from the cells near
    /// it: a cell that passes adds its sum, one the test straddles its faces that pass (at most
    /// [`MAX_STRADDLING_FACES`]) or its sum weighted by the part of its ball that passes.
    fn node_sum(&mut self, key: IVec3) -> Vec3 {
        if let Some(&sum) = self.nodes.get(&key) {
            return sum;
        }
        let cos = self.cos;
        let direction = (key.as_vec3() * self.spacing).normalize();
        let point = Ball { centre: direction.as_dvec3(), radius: 0.0 };
        let lengths = self.lengths.with(direction);
        let mut sum = Vec3::ZERO;
        for c in self.near_cells(bucket_of(self.cell_key(direction))) {
            let cell = &self.cells[c as usize];
            count_work(1);
            match point.test(&cell.ball, lengths, cos) {
                Some(true) => sum += cell.area,
                Some(false) => {}
                None if cell.faces.len() <= MAX_STRADDLING_FACES => {
                    let faces = self.cell_faces(c);
                    count_work(faces.len());
                    for &g in faces {
                        if direction.dot(self.unit(g as usize)) >= cos {
                            sum += self.area(g as usize);
                        }
                    }
                }
                None => {
                    let parts = &self.parts[cell.parts.clone()];
                    count_work(parts.len());
                    for part in parts {
                        match point.test(&part.ball, lengths, cos) {
                            Some(true) => sum += part.area,
                            Some(false) => {}
                            None => sum += part.ball.passing_part(direction, cos) * part.area,
                        }
                    }
                }
            }
        }
        self.nodes.insert(key, sum);
        sum
    }
}

/// `x.floor() as i32` for `|x|` below 2³¹ (cell keys are at most a few thousand), without
/// the library call that `floor` is on x86-64's baseline, once per face.
fn floor(x: f32) -> i32 {
    let truncated = x as i32;
    if (truncated as f32) > x { truncated - 1 } else { truncated }
}

/// The slots of [`Spread::count_into_cells`]' recent cells: a power of two, more than the
/// cells of most positions (a few hundred at the default crease), 12 KiB.
const RECENT_CELLS: usize = 1024;

/// A key's slot among the recent cells.
fn recent_slot(key: IVec3) -> usize {
    let mixed = (key.x as u32).wrapping_mul(0x9e37_79b1)
        ^ (key.y as u32).wrapping_mul(0x85eb_ca77)
        ^ (key.z as u32).wrapping_mul(0xc2b2_ae3d);
    (mixed >> 22) as usize % RECENT_CELLS
}

/// The bucket of a cell.
fn bucket_of(cell_key: IVec3) -> IVec3 {
    cell_key.div_euclid(IVec3::splat(CELLS_PER_BUCKET))
}

/// `bucket` and its 26 neighbours.
fn near_buckets(bucket: IVec3) -> impl Iterator<Item = IVec3> {
    (0..27).map(move |k| bucket + IVec3::new(k % 3 - 1, k / 3 % 3 - 1, k / 9 - 1))
}

/// The corners of a grid cube, from its lowest.
const CUBE_CORNERS: [IVec3; 8] = [
    IVec3::new(0, 0, 0),
    IVec3::new(1, 0, 0),
    IVec3::new(0, 1, 0),
    IVec3::new(1, 1, 0),
    IVec3::new(0, 0, 1),
    IVec3::new(1, 0, 1),
    IVec3::new(0, 1, 1),
    IVec3::new(1, 1, 1),
];

#[cfg(test)]
mod tests {
    use super::super::{CornersByPosition, Vertices, corner_normals, face_normal, smooth_normals, weld_with};
    use super::*;

    /// [`smooth_normals`] with groups, the exact path taken at positions of at most
    /// `max_exact` corners (0: never; `usize::MAX`: always).
    fn vertices(
        positions: &[Vec3],
        triangles: &[[u32; 3]],
        crease: f32,
        groups: Option<&[u32]>,
        max_exact: usize,
    ) -> Vertices {
        let by_position = CornersByPosition::new(positions.len(), triangles);
        let normals = corner_normals(positions, triangles, &by_position, crease, groups, max_exact);
        weld_with(positions, triangles, &by_position, &normals, |_| (), max_exact)
    }

    /// Every output bit of both paths: positions, normals (bit for bit, so −0 is not +0) and
    /// indices.
    fn assert_same_bytes(positions: &[Vec3], triangles: &[[u32; 3]], crease: f32, groups: Option<&[u32]>) {
        let bits = |v: &[Vec3]| v.iter().map(|v| v.to_array().map(f32::to_bits)).collect::<Vec<_>>();
        let exact = vertices(positions, triangles, crease, groups, usize::MAX);
        let fast = vertices(positions, triangles, crease, groups, 0);
        assert_eq!(bits(&exact.positions), bits(&fast.positions), "positions, crease {crease}");
        assert_eq!(bits(&exact.normals), bits(&fast.normals), "normals, crease {crease}");
        assert_eq!(exact.indices, fast.indices, "indices, crease {crease}");
    }

    const CREASES: [f32; 9] = [0.0, 1.0, 30.0, 60.0, 89.0, 91.0, 179.0, 180.0, f32::NAN];

    /// `x` as an OBJ with 6 decimals holds it (the audit's reproducers).
    fn six_decimals(x: f32) -> f32 {
        format!("{x:.6}").parse().unwrap()
    }

    /// A disc of `segments` triangles about position 0, `f 1 i i+1`, in the plane through the
    /// origin with normal `normal`.
    fn disc(segments: u32, normal: Vec3) -> (Vec<Vec3>, Vec<[u32; 3]>) {
        let (u, v) = normal.normalize().any_orthonormal_pair();
        let ring = (0..=segments).map(|i| {
            let phi = std::f32::consts::TAU * i as f32 / segments as f32;
            (u * phi.cos() + v * phi.sin()).map(six_decimals)
        });
        let positions = std::iter::once(Vec3::ZERO).chain(ring).collect();
        (positions, (1..=segments).map(|i| [0, i, i + 1]).collect())
    }

    /// One polygon of `corners` points on the unit circle, fan-triangulated from the first (as
    /// OBJ's polygons are): rounding to 6 decimals flips some triangles near the first corner,
    /// so their normals are −Z among +Z, and makes others degenerate.
    fn circle_polygon(corners: u32) -> (Vec<Vec3>, Vec<[u32; 3]>) {
        let positions = (0..corners)
            .map(|i| {
                let phi = std::f32::consts::TAU * i as f32 / corners as f32;
                Vec3::new(six_decimals(phi.cos()), six_decimals(phi.sin()), 0.0)
            })
            .collect();
        (positions, (1..corners - 1).map(|k| [0, k, k + 1]).collect())
    }

    /// A cone of `segments` triangles, apex at position 0, `height` above the unit circle.
    fn cone(segments: u32, height: f32) -> (Vec<Vec3>, Vec<[u32; 3]>) {
        let ring = (0..segments).map(|i| {
            let phi = std::f32::consts::TAU * i as f32 / segments as f32;
            Vec3::new(phi.cos(), phi.sin(), 0.0)
        });
        let positions = std::iter::once(height * Vec3::Z).chain(ring).collect();
        (positions, (0..segments).map(|i| [0, 1 + i, 1 + (i + 1) % segments]).collect())
    }

    #[test]
    fn a_disc_gets_the_exact_paths_bytes() {
        for normal in [Vec3::Z, Vec3::new(0.3, -0.5, 0.8)] {
            let (positions, triangles) = disc(1000, normal);
            for crease in CREASES {
                assert_same_bytes(&positions, &triangles, crease, None);
            }
            let v = vertices(&positions, &triangles, 30.0, None, 0);
            assert_eq!(v.positions.len(), positions.len(), "one vertex per position");
        }
    }

    #[test]
    fn a_polygon_with_flipped_triangles_gets_the_exact_paths_bytes() {
        let (positions, triangles) = circle_polygon(20_000);
        let units: Vec<Vec3> = triangles
            .iter()
            .map(|t| {
                face_normal(positions[t[0] as usize], positions[t[1] as usize], positions[t[2] as usize])
            })
            .collect();
        assert!(units.iter().any(|n| n.z < 0.0), "no triangle is flipped: the test tests nothing");
        for crease in CREASES {
            assert_same_bytes(&positions, &triangles, crease, None);
        }
    }

    #[test]
    fn a_cone_tip_at_180_degrees_gets_the_exact_paths_bytes() {
        let (positions, triangles) = cone(500, 0.5);
        assert_same_bytes(&positions, &triangles, 180.0, None);
        assert_same_bytes(&positions, &triangles, f32::NAN, None);
    }

    /// The largest angle between a corner's normal on the exact path and on this one.
    fn worst_degrees(exact: &Vertices, fast: &Vertices) -> f32 {
        let pairs = exact.indices.iter().zip(&fast.indices);
        let angle =
            |(&e, &f): (&u32, &u32)| exact.normals[e as usize].angle_between(fast.normals[f as usize]);
        pairs.map(angle).fold(0.0, f32::max).to_degrees()
    }

    #[test]
    fn a_cone_tip_below_180_degrees_is_close_to_the_exact_normals() {
        // Measured: at most 0.26° in one group (the tip's sum varies smoothly with the normal,
        // so that the interpolation between grid nodes is close), 0.63° in two (where a group
        // ends, the sum jumps); the bound leaves room for a change of grid, not for another
        // rule.
        const MAX_DEGREES: f32 = 1.0;
        for (height, crease) in [(0.5, 30.0), (0.5, 60.0), (2.0, 10.0), (0.1, 5.0), (1.0, 1.0)] {
            let (positions, triangles) = cone(2000, height);
            let exact = vertices(&positions, &triangles, crease, None, usize::MAX);
            let fast = vertices(&positions, &triangles, crease, None, 0);
            assert!(fast.normals.iter().all(|n| (n.length() - 1.0).abs() < 1e-6), "not unit");
            let worst = worst_degrees(&exact, &fast);
            assert!(worst < MAX_DEGREES, "height {height}, crease {crease}: {worst}°");
            // In two smoothing groups (the halves), with some faces in none.
            let groups: Vec<u32> =
                (0..2000).map(|t| if t % 101 == 0 { NO_SMOOTHING_GROUP } else { 1 + t / 1000 }).collect();
            let exact = vertices(&positions, &triangles, crease, Some(&groups), usize::MAX);
            let fast = vertices(&positions, &triangles, crease, Some(&groups), 0);
            let worst = worst_degrees(&exact, &fast);
            assert!(worst < MAX_DEGREES, "height {height}, crease {crease}, in groups: {worst}°");
        }
    }

    #[test]
    fn spread_normals_below_45_degrees_lean_towards_their_own_face() {
        // The interpolated sum is over faces within the crease of directions within 0.87 crease
        // chord of the corner's own normal: below 45°, all within 90° of it.
        let mut seed = 0x2545_f491_4f6c_dd1d_u64;
        let mut random = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 40) as f32 / (1u64 << 24) as f32 * 2.0 - 1.0
        };
        let positions: Vec<Vec3> = std::iter::once(Vec3::ZERO)
            .chain((0..5000).map(|_| Vec3::new(random(), random(), random())))
            .collect();
        let triangles: Vec<[u32; 3]> = (1..5000).map(|i| [0, i, i + 1]).collect();
        for crease in [1.0, 10.0, 30.0, 44.0] {
            let v = vertices(&positions, &triangles, crease, None, 0);
            for (t, corners) in triangles.iter().zip(v.indices.chunks(3)) {
                let face =
                    face_normal(positions[t[0] as usize], positions[t[1] as usize], positions[t[2] as usize]);
                let n = v.normals[corners[0] as usize];
                assert!((n.length() - 1.0).abs() < 1e-6, "{n} is not unit");
                assert!(
                    face == Vec3::ZERO || n.dot(face) > 0.0,
                    "{n} faces away from {face}, crease {crease}"
                );
            }
        }
    }

    #[test]
    fn smoothing_groups_are_honoured_at_high_valence() {
        // A disc folded along a diameter: the halves at 60° to each other, in two groups, some
        // faces in none, so that crease 180 smooths within each half only.
        let (mut positions, triangles) = disc(600, Vec3::Z);
        for p in positions.iter_mut().filter(|p| p.y < 0.0) {
            *p = Vec3::new(p.x, p.y * 0.5, p.y * -(0.75f32).sqrt());
        }
        let groups: Vec<u32> = (0..triangles.len())
            .map(|t| match t {
                _ if t % 97 == 0 => NO_SMOOTHING_GROUP,
                _ if t < triangles.len() / 2 => 1,
                _ => 2,
            })
            .collect();
        for crease in CREASES {
            assert_same_bytes(&positions, &triangles, crease, Some(&groups));
        }
        // At 180° the centre is one vertex in all without groups, and with them one per group
        // and per faceted face of the folded half (those of the flat half share group 1's +Z).
        let at_centre = |v: Vertices| v.positions.iter().filter(|&&p| p == Vec3::ZERO).count();
        assert_eq!(at_centre(vertices(&positions, &triangles, 180.0, None, 0)), 1);
        assert_eq!(at_centre(vertices(&positions, &triangles, 180.0, Some(&groups), 0)), 2 + 3);
    }

    #[test]
    fn degenerate_and_non_finite_faces_at_high_valence_follow_the_exact_rules() {
        let (mut positions, mut triangles) = disc(300, Vec3::new(0.0, 0.6, 0.8));
        // Zero-area faces at the centre, and one whose area normal overflows to infinity.
        let far = positions.len() as u32;
        positions.extend([Vec3::new(3e19, 0.0, 0.0), Vec3::new(0.0, 3e19, 0.0)]);
        triangles.extend([[0, 0, 5], [0, 7, 7], [0, far, far + 1], [0, 3, 3]]);
        for crease in CREASES {
            assert_same_bytes(&positions, &triangles, crease, None);
        }
        // Only degenerate faces.
        let positions = [Vec3::ZERO, Vec3::X];
        let triangles = vec![[0, 0, 1]; 200];
        for crease in CREASES {
            assert_same_bytes(&positions, &triangles, crease, None);
        }
    }

    #[test]
    fn a_cube_corner_fan_of_three_faces_gets_the_exact_paths_bytes() {
        // Three clusters of normals 90° apart, many triangles each: each corner sums its own
        // cluster below 90°, in triangle order.
        let mut positions = vec![Vec3::ZERO];
        let mut triangles = Vec::new();
        // Turned off the axes, so that no normal lies on a grid line.
        let turn = glam::Quat::from_euler(glam::EulerRot::XYZ, 0.3, -0.7, 1.1);
        for (a, b) in [(Vec3::X, Vec3::Y), (Vec3::Y, Vec3::Z), (Vec3::Z, Vec3::X)] {
            let (a, b) = (turn * a, turn * b);
            let first = positions.len() as u32;
            positions.extend((0..=200).map(|i| {
                let t = i as f32 / 200.0 * std::f32::consts::FRAC_PI_2;
                (a * t.cos() + b * t.sin()).map(six_decimals)
            }));
            triangles.extend((first..first + 200).map(|i| [0, i, i + 1]));
        }
        for crease in CREASES {
            assert_same_bytes(&positions, &triangles, crease, None);
        }
        assert_eq!(
            smooth_normals(&positions, &triangles, 30.0)
                .positions
                .iter()
                .filter(|&&p| p == Vec3::ZERO)
                .count(),
            3
        );
    }

    /// A mesh's name, positions and triangles.
    type NamedMesh = (&'static str, Vec<Vec3>, Vec<[u32; 3]>);

    /// A random number in [0, 1) from `seed` (xorshift).
    fn random(seed: &mut u64) -> f32 {
        *seed ^= *seed << 13;
        *seed ^= *seed >> 7;
        *seed ^= *seed << 17;
        (*seed >> 40) as f32 / (1u64 << 24) as f32
    }

    /// Meshes whose positions carry `triangles` faces each or more, the hostile
    /// structures: a fan about one centre over a bumpy rim; `triangles` triangles on 16
    /// positions, each on three of them in any order; one polygon of `triangles + 2` corners on
    /// 256 positions (a PLY face of `uchar` indices), fan-triangulated from its first corner.
    fn hostile_meshes(triangles: u32) -> [NamedMesh; 3] {
        let mut seed = 0x9e37_79b9_7f4a_7c15_u64;
        let rim = (0..=triangles).map(|i| {
            let phi = std::f32::consts::TAU * i as f32 / triangles as f32;
            Vec3::new(phi.cos(), phi.sin(), 0.2 * random(&mut seed) - 0.1)
        });
        let fan_positions = std::iter::once(0.5 * Vec3::Z).chain(rim).collect();
        let fan = (1..=triangles).map(|i| [0, i, i + 1]).collect();
        let mut anywhere = |count: usize| -> Vec<Vec3> {
            (0..count)
                .map(|_| Vec3::new(random(&mut seed), random(&mut seed), random(&mut seed)) * 2.0 - 1.0)
                .collect()
        };
        let (few_positions, polygon_positions) = (anywhere(16), anywhere(256));
        let mut pick = |n: u32| (random(&mut seed) * n as f32) as u32 % n;
        let few = (0..triangles)
            .map(|_| {
                let a = pick(16);
                let b = (a + 1 + pick(15)) % 16;
                let c = (0..16).cycle().skip(pick(16) as usize).find(|&c| c != a && c != b).unwrap();
                [a, b, c]
            })
            .collect();
        let corners: Vec<u32> = (0..triangles + 2).map(|_| pick(256)).collect();
        let polygon = corners.windows(2).skip(1).map(|w| [corners[0], w[0], w[1]]).collect();
        [
            ("fan", fan_positions, fan),
            ("few positions", few_positions, few),
            ("polygon", polygon_positions, polygon),
        ]
    }

    #[test]
    fn hostile_structures_take_work_linear_in_their_corners() {
        // Counted, not timed: crease, ball and part tests and faces summed, past the counting
        // into cells. Few near, a corner tests up to `MAX_EXACT_VALENCE` faces, as on the exact
        // path; measured, at most 117 a corner (16 positions, 1,000 triangles, 60°) and 27 at
        // 100,000 triangles. The rule this replaced summed every face near a grid node at each
        // node, work that grows with the faces at a position: 434 a corner already for the fan
        // of 1,000 triangles at 60°.
        const MAX_WORK_PER_CORNER: u64 = 2 * MAX_EXACT_VALENCE as u64;
        for triangles in [1_000, 100_000] {
            for (name, positions, triangles) in hostile_meshes(triangles) {
                let by_position = CornersByPosition::new(positions.len(), &triangles);
                for crease in [10.0, 60.0] {
                    WORK.with(|work| work.set(0));
                    corner_normals(&positions, &triangles, &by_position, crease, None, MAX_EXACT_VALENCE);
                    let per_corner = WORK.with(|work| work.get()) / (3 * triangles.len() as u64);
                    assert!(
                        per_corner <= MAX_WORK_PER_CORNER,
                        "{name} of {} triangles, crease {crease}: {per_corner} a corner",
                        triangles.len()
                    );
                }
            }
        }
    }

    #[test]
    fn the_repository_meshes_get_the_exact_paths_bytes_at_any_crease() {
        // Their positions have at most 40 corners, so no corner has more near it than the
        // exact path tests.
        for name in ["cow.obj", "fandisk.obj", "spot.obj", "teapot.obj", "suzanne.obj", "stanford-bunny.obj"]
        {
            let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/meshes").join(name);
            let (positions, triangles) = plain_obj(&path);
            for crease in CREASES {
                assert_same_bytes(&positions, &triangles, crease, None);
            }
        }
    }

    /// The positions and fanned faces of an OBJ, without anything else.
    fn plain_obj(path: &std::path::Path) -> (Vec<Vec3>, Vec<[u32; 3]>) {
        let text = std::fs::read_to_string(path).unwrap();
        let mut positions = Vec::new();
        let mut triangles = Vec::new();
        for line in text.lines() {
            let mut words = line.split_whitespace();
            match words.next() {
                Some("v") => {
                    let xyz: Vec<f32> = words.take(3).map(|w| w.parse().unwrap()).collect();
                    positions.push(Vec3::from_slice(&xyz));
                }
                Some("f") => {
                    let corners: Vec<u32> =
                        words.map(|w| w.split('/').next().unwrap().parse::<u32>().unwrap() - 1).collect();
                    triangles
                        .extend((1..corners.len() - 1).map(|k| [corners[0], corners[k], corners[k + 1]]));
                }
                _ => {}
            }
        }
        (positions, triangles)
    }
}

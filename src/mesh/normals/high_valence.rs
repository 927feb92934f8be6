//! Step 2 at a position of more than [`MAX_EXACT_VALENCE`] corners, in work linear in its
//! corners (up to a sort); the exact path's crease test between every pair of its faces would
//! be quadratic (a 100,000-corner polygon took tens of seconds).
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
//! 3. **Decided cells** (exact): each bucket is cut into 4³ cells, and each cell's normals are
//!    bounded by a ball; where, for `f`'s cell, every cell of those 27 buckets provably passes
//!    the test with all of it or with none of it, its corners sum the faces of the cells that
//!    pass. Normals in tight groups well apart from each other: +Z and −Z (a polygon that
//!    rounding folded), the faces of a finely triangulated cube's corner.
//! 4. **Interpolated** (approximate): `S` is computed at the directions of the eight corners of
//!    `f`'s cell (grid nodes, `h` = a quarter bucket apart) and interpolated trilinearly at
//!    `u_f`, or taken as it is where all eight are equal bit for bit. The result is thus a
//!    weighted mean of exact sums for directions within `2√3 h ≈ 0.87` crease chord of `u_f`;
//!    where `S` varies smoothly (many faces, as at a cone's tip: within a degree of the exact
//!    normals in the tests) that is close, and where it jumps (a dense group of normals about
//!    the crease angle away) it blends the two sides.
//!
//! The work per corner is bounded by constants: 1 costs O(1), 2 at most [`MAX_EXACT_VALENCE`]
//! tests, a cell's decision one test per cell of 27 buckets (at most 27 · 4³), and a face
//! counts in the sums of at most as many cells and nodes; sorts into triangle order add a log
//! factor. Nothing depends on a hash
//! map's iteration order: every sum runs in triangle order, or over the eight nodes in order.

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
    let units: Vec<Vec3> = faces().filter(|f| !degenerate(f)).map(|f| f.unit).collect();
    let lengths = Lengths::of(&units);
    let mut rule = if crease.smooth_all {
        Rule::All
    } else if crease.cos.is_nan() {
        Rule::Own
    } else if degenerate_counts && faces().any(|f| degenerate(&f) && f.area != Vec3::ZERO) {
        Rule::NotFinite
    } else if Ball::of(&units).is_some_and(|b| b.test(&b, lengths, crease.cos) == Some(true)) {
        Rule::Ball(faces().filter(|f| !degenerate(f)).map(|f| f.area).sum())
    } else {
        Rule::Spread(Box::new(Spread::new(around, members, crease.cos, lengths)))
    };
    for &i in members {
        let f = around[i];
        let sum = match &mut rule {
            _ if degenerate(&f) => sum_all,
            Rule::All => sum_all,
            Rule::Own => Vec3::ZERO + f.area,
            Rule::NotFinite => Vec3::NAN,
            Rule::Ball(sum) => *sum,
            Rule::Spread(spread) => spread.sum(i),
        };
        normals[i] = corner_normal(sum, f.unit);
    }
}

/// The range of the squared lengths of some f32 unit normals (unit to within a few ulp).
#[derive(Debug, Clone, Copy)]
struct Lengths {
    shortest_squared: f64,
    longest_squared: f64,
}

impl Lengths {
    fn of(units: &[Vec3]) -> Self {
        let squared = units.iter().map(|u| u.as_dvec3().length_squared());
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
    fn of(units: &[Vec3]) -> Option<Ball> {
        if units.is_empty() {
            return None;
        }
        let centre = units.iter().map(|u| u.as_dvec3()).sum::<DVec3>() / units.len() as f64;
        let radius = units.iter().map(|u| u.as_dvec3().distance(centre)).fold(0.0, f64::max);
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
}

/// A smoothing group's faces where their normals spread, and what their corners sum
/// (rules 2 to 4 of the module documentation).
struct Spread<'a> {
    around: &'a [AroundFace],
    /// The crease test, as in [`Crease::cos`].
    cos: f32,
    lengths: Lengths,
    /// The edge of a cell, and the spacing of the grid nodes (a cell's corners).
    spacing: f32,
    /// Each cell's key, faces (indices into `around`, in triangle order) and ball.
    cells: Vec<Cell>,
    cell_of_key: HashMap<IVec3, usize>,
    /// The cells of each bucket (a bucket is the cell key divided by [`CELLS_PER_BUCKET`]).
    bucket_cells: HashMap<IVec3, Vec<usize>>,
    /// The faces of the 27 buckets about a bucket, in triangle order, as far as asked for.
    near: HashMap<IVec3, Vec<usize>>,
    /// What the corners of a cell sum where it is decided (`Some(None)`: it is not).
    decided: HashMap<usize, Option<Vec3>>,
    /// `S` at the grid nodes asked for so far.
    nodes: HashMap<IVec3, Vec3>,
}

struct Cell {
    key: IVec3,
    faces: Vec<usize>,
    ball: Ball,
}

impl<'a> Spread<'a> {
    fn new(around: &'a [AroundFace], members: &[usize], cos: f32, lengths: Lengths) -> Self {
        // A bucket's edge is at least the distance of two normals that pass; the 1% covers the
        // rounding of `u / spacing`, a few 1e-7 of it.
        let bucket = lengths.passing_distance(cos) * 1.01;
        let spacing = (bucket / f64::from(CELLS_PER_BUCKET)) as f32;
        let mut spread = Spread {
            around,
            cos,
            lengths,
            spacing,
            cells: Vec::new(),
            cell_of_key: HashMap::new(),
            bucket_cells: HashMap::new(),
            near: HashMap::new(),
            decided: HashMap::new(),
            nodes: HashMap::new(),
        };
        for &i in members.iter().filter(|&&i| around[i].unit != Vec3::ZERO) {
            let key = spread.cell_key(around[i].unit);
            let cell = match spread.cell_of_key.get(&key) {
                Some(&cell) => cell,
                None => {
                    let cell = spread.cells.len();
                    spread.cells.push(Cell {
                        key,
                        faces: Vec::new(),
                        ball: Ball { centre: DVec3::ZERO, radius: 0.0 },
                    });
                    spread.cell_of_key.insert(key, cell);
                    spread.bucket_cells.entry(bucket_of(key)).or_default().push(cell);
                    cell
                }
            };
            spread.cells[cell].faces.push(i);
        }
        for cell in &mut spread.cells {
            let units: Vec<Vec3> = cell.faces.iter().map(|&i| around[i].unit).collect();
            cell.ball = Ball::of(&units).expect("a cell holds a face");
        }
        spread
    }

    fn cell_key(&self, u: Vec3) -> IVec3 {
        (u / self.spacing).floor().as_ivec3()
    }

    /// The faces of the 27 buckets about `bucket`, in triangle order.
    fn near(&mut self, bucket: IVec3) -> &[usize] {
        let (cells, bucket_cells) = (&self.cells, &self.bucket_cells);
        self.near.entry(bucket).or_insert_with(|| {
            let mut faces: Vec<usize> = near_buckets(bucket)
                .filter_map(|b| bucket_cells.get(&b))
                .flatten()
                .flat_map(|&c| cells[c].faces.iter().copied())
                .collect();
            faces.sort_unstable();
            faces
        })
    }

    /// The sum of the corner of `around[i]`, a non-degenerate face.
    fn sum(&mut self, i: usize) -> Vec3 {
        let (around, cos) = (self.around, self.cos);
        let u_f = around[i].unit;
        let key = self.cell_key(u_f);
        let near = self.near(bucket_of(key));
        if near.len() <= MAX_EXACT_VALENCE {
            // Few near: the exact path's test, in its order.
            return near
                .iter()
                .filter(|&&g| g == i || u_f.dot(around[g].unit) >= cos)
                .map(|&g| around[g].area)
                .sum();
        }
        if let Some(sum) = self.decided_sum(self.cell_of_key[&key]) {
            return sum;
        }
        self.interpolated(u_f, key)
    }

    /// What the corners of `cell` sum, where every cell near it passes the test with all of it
    /// or with none.
    fn decided_sum(&mut self, cell: usize) -> Option<Vec3> {
        if let Some(&sum) = self.decided.get(&cell) {
            return sum;
        }
        let own = &self.cells[cell];
        let mut passing: Vec<usize> = Vec::new();
        let mut decided = true;
        let near_cells = near_buckets(bucket_of(own.key)).filter_map(|b| self.bucket_cells.get(&b)).flatten();
        for &other in near_cells {
            match own.ball.test(&self.cells[other].ball, self.lengths, self.cos) {
                Some(true) => passing.extend(&self.cells[other].faces),
                Some(false) => {}
                None => {
                    decided = false;
                    break;
                }
            }
        }
        let sum = decided.then(|| {
            passing.sort_unstable();
            passing.iter().map(|&g| self.around[g].area).sum()
        });
        self.decided.insert(cell, sum);
        sum
    }

    /// `S` interpolated trilinearly at `u` between the eight corners of its cell `key`, or their
    /// common value where all eight are equal bit for bit.
    fn interpolated(&mut self, u: Vec3, key: IVec3) -> Vec3 {
        let t = u / self.spacing - key.as_vec3();
        let sums = CUBE_CORNERS.map(|offset| self.node_sum(key + offset));
        let bits = |s: &Vec3| s.to_array().map(f32::to_bits);
        if sums.iter().all(|s| bits(s) == bits(&sums[0])) {
            return sums[0];
        }
        let weight = |offset: IVec3| {
            let w = Vec3::select(offset.cmpeq(IVec3::ZERO), Vec3::ONE - t, t);
            w.x * w.y * w.z
        };
        CUBE_CORNERS.iter().zip(sums).map(|(&offset, sum)| weight(offset) * sum).sum()
    }

    /// `S` at the direction of grid node `key`, a corner of a cell that holds a normal (so
    /// within `√3` spacings of the unit sphere and not near the origin).
    fn node_sum(&mut self, key: IVec3) -> Vec3 {
        if let Some(&sum) = self.nodes.get(&key) {
            return sum;
        }
        let (around, cos) = (self.around, self.cos);
        let direction = (key.as_vec3() * self.spacing).normalize();
        let near = self.near(bucket_of(self.cell_key(direction)));
        let sum =
            near.iter().filter(|&&g| direction.dot(around[g].unit) >= cos).map(|&g| around[g].area).sum();
        self.nodes.insert(key, sum);
        sum
    }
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

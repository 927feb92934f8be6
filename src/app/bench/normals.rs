//! The computed-normals section of `vkshade bench`: the two worst cases of the hardening audit
//! (issue 10), made in memory the way their OBJ files hold them (6 decimals), and a cone, so
//! that the cost of one position of very high valence is known apart from parsing. Each takes
//! another route of `mesh::normals` (its module documentation):
//!
//! - **a polygon** of 100,000 corners on the unit circle, fan-triangulated from its first
//!   corner as an OBJ `f 1 2 … 100000` is: rounding flips some triangles near that corner,
//!   so the normals there are +Z and −Z (decided cells, exact);
//! - **a disc** of 100,000 segments about a centre (`f 1 i i+1`): one plane (one ball, exact);
//! - **a cone** of 100,000 segments, its tip half a radius high: normals spread all round
//!   (interpolated);
//!
//! and, for issue 21's hostile structures, each beside **a grid** of as many triangles (an
//! ordinary mesh: the exact path), so that their ratio is its cost:
//!
//! - **a bumpy fan** of 100,000 segments, its rim's heights random within ±0.1;
//! - **few positions**: 100,000 triangles, each on three of 16 random positions in any order;
//! - **a polygon on 256 positions**: 100,002 corners of random `uchar` indices (one PLY face),
//!   fan-triangulated from its first: every position carries hundreds to 100,000 corners.

use std::f64::consts::TAU;
use std::time::Duration;

use glam::Vec3;
use vkshade::error::Result;
use vkshade::mesh::smooth_normals;

use super::median;

/// Corners of the polygon, segments of the disc and the cone.
const CORNERS: u32 = 100_000;

/// The default `crease_angle`.
const CREASE_DEGREES: f32 = 60.0;

/// Median time (over `runs`) of computing each case's normals, labelled.
pub fn normals_times(runs: usize) -> Result<Vec<(String, Duration)>> {
    let ring: Vec<Vec3> = (0..CORNERS).map(|i| on_circle(i, CORNERS)).collect();
    let polygon: Vec<[u32; 3]> = (1..CORNERS - 1).map(|k| [0, k, k + 1]).collect();
    let disc_positions: Vec<Vec3> = std::iter::once(Vec3::ZERO).chain(ring.iter().copied()).collect();
    let disc: Vec<[u32; 3]> = (1..CORNERS).map(|i| [0, i, i + 1]).collect();
    let cone_positions: Vec<Vec3> = std::iter::once(0.5 * Vec3::Z).chain(ring.iter().copied()).collect();
    let time = |positions: &[Vec3], triangles: &[[u32; 3]]| {
        median(runs, || {
            std::hint::black_box(smooth_normals(positions, triangles, CREASE_DEGREES));
            Ok::<(), vkshade::Error>(())
        })
    };
    let hostile = Hostile::new(CORNERS);
    Ok(vec![
        (format!("polygon of {CORNERS} corners, fanned"), time(&ring, &polygon)?),
        (format!("disc of {CORNERS} segments"), time(&disc_positions, &disc)?),
        (format!("cone of {CORNERS} segments"), time(&cone_positions, &disc)?),
        (
            format!("grid of {} triangles (ordinary)", hostile.grid.1.len()),
            time(&hostile.grid.0, &hostile.grid.1)?,
        ),
        (format!("bumpy fan of {CORNERS} segments"), time(&hostile.fan.0, &hostile.fan.1)?),
        (format!("{CORNERS} triangles on 16 positions"), time(&hostile.few.0, &hostile.few.1)?),
        (
            format!("polygon of {} corners on 256 positions", CORNERS + 2),
            time(&hostile.polygon.0, &hostile.polygon.1)?,
        ),
    ])
}

/// A mesh's positions and triangles.
type Triangles = (Vec<Vec3>, Vec<[u32; 3]>);

/// Issue 21's hostile structures of `n` triangles, and an ordinary grid of about as many.
struct Hostile {
    grid: Triangles,
    fan: Triangles,
    few: Triangles,
    polygon: Triangles,
}

impl Hostile {
    fn new(n: u32) -> Self {
        let mut seed = 0x9e37_79b9_7f4a_7c15_u64;
        let mut random = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 40) as f32 / (1u64 << 24) as f32
        };
        let side = (f64::from(n) / 2.0).sqrt() as u32;
        let w = side + 1;
        let grid_positions = (0..w * w)
            .map(|i| {
                let (u, v) = ((i % w) as f32 / side as f32, (i / w) as f32 / side as f32);
                Vec3::new(u, v, 0.1 * (6.0 * u).sin() * (5.0 * v).cos())
            })
            .collect();
        let grid = (0..side * side)
            .map(|q| q / side * w + q % side)
            .flat_map(|a| [[a, a + 1, a + w + 1], [a, a + w + 1, a + w]])
            .collect();
        let rim: Vec<Vec3> = (0..=n)
            .map(|i| {
                let phi = std::f32::consts::TAU * i as f32 / n as f32;
                Vec3::new(phi.cos(), phi.sin(), 0.2 * random() - 0.1)
            })
            .collect();
        let fan_positions = std::iter::once(0.5 * Vec3::Z).chain(rim).collect();
        let fan = (1..=n).map(|i| [0, i, i + 1]).collect();
        let mut anywhere = |count: usize| -> Vec<Vec3> {
            (0..count).map(|_| Vec3::new(random(), random(), random()) * 2.0 - 1.0).collect()
        };
        let (few_positions, polygon_positions) = (anywhere(16), anywhere(256));
        let mut pick = |k: u32| (random() * k as f32) as u32 % k;
        let few = (0..n)
            .map(|_| {
                let a = pick(16);
                let b = (a + 1 + pick(15)) % 16;
                let c = (0..16).cycle().skip(pick(16) as usize).find(|&c| c != a && c != b).expect("16 > 2");
                [a, b, c]
            })
            .collect();
        let corners: Vec<u32> = (0..n + 2).map(|_| pick(256)).collect();
        let polygon = corners.windows(2).skip(1).map(|w| [corners[0], w[0], w[1]]).collect();
        Hostile {
            grid: (grid_positions, grid),
            fan: (fan_positions, fan),
            few: (few_positions, few),
            polygon: (polygon_positions, polygon),
        }
    }
}

/// Point `i` of `n` on the unit circle in z = 0, rounded to 6 decimals as an OBJ writes it.
fn on_circle(i: u32, n: u32) -> Vec3 {
    let phi = TAU * f64::from(i) / f64::from(n);
    let six_decimals = |x: f64| format!("{x:.6}").parse::<f32>().expect("a number");
    Vec3::new(six_decimals(phi.cos()), six_decimals(phi.sin()), 0.0)
}

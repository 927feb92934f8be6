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
//!   (interpolated).

use std::f64::consts::TAU;
use std::time::Duration;

use glam::Vec3;
use vkshade::error::Result;
use vkshade::mesh::normals::smooth_normals;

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
            Ok(())
        })
    };
    Ok(vec![
        (format!("polygon of {CORNERS} corners, fanned"), time(&ring, &polygon)?),
        (format!("disc of {CORNERS} segments"), time(&disc_positions, &disc)?),
        (format!("cone of {CORNERS} segments"), time(&cone_positions, &disc)?),
    ])
}

/// Point `i` of `n` on the unit circle in z = 0, rounded to 6 decimals as an OBJ writes it.
fn on_circle(i: u32, n: u32) -> Vec3 {
    let phi = TAU * f64::from(i) / f64::from(n);
    let six_decimals = |x: f64| format!("{x:.6}").parse::<f32>().expect("a number");
    Vec3::new(six_decimals(phi.cos()), six_decimals(phi.sin()), 0.0)
}

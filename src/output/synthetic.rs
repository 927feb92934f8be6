//! Every pass of a made-up frame, without rendering: three ray-traced spheres under one light,
//! so that the encoders can be tested and timed on content like a render's — unit normals,
//! small IDs with 0 background, `+inf` depth background, fractional mask on the edges.
//!
//! The camera sits at the origin looking down −z (y up, 60° vertical field of view); world
//! and view space are the same. Each pixel is sampled at Vulkan's four standard sample
//! positions, and, as a 4-sample render does, the labels and geometry are the first covered
//! sample's while colour, mask and terms are averaged over the four.

use glam::Vec3;

use crate::frame::passes::{Pass, PassData, PassImage};

/// Vulkan's standard sample positions for 4 samples, in the pixel, in sample order.
const SAMPLES: [(f32, f32); 4] = [(0.375, 0.125), (0.875, 0.375), (0.125, 0.625), (0.625, 0.875)];

struct Sphere {
    center: Vec3,
    radius: f32,
    object_id: u32,
    material_id: u32,
    k_d: Vec3,
    k_e: Vec3,
}

const SPHERES: [Sphere; 3] = [
    Sphere {
        center: Vec3::new(-1.4, 0.0, -5.0),
        radius: 1.0,
        object_id: 1,
        material_id: 1,
        k_d: Vec3::new(0.8, 0.2, 0.2),
        k_e: Vec3::ZERO,
    },
    Sphere {
        center: Vec3::new(0.2, 0.3, -6.5),
        radius: 1.3,
        object_id: 2,
        material_id: 2,
        k_d: Vec3::new(0.2, 0.7, 0.3),
        k_e: Vec3::ZERO,
    },
    Sphere {
        center: Vec3::new(1.5, -0.4, -4.2),
        radius: 0.7,
        object_id: 3,
        material_id: 1,
        k_d: Vec3::new(0.8, 0.2, 0.2),
        k_e: Vec3::new(0.3, 0.15, 0.0),
    },
];

/// What one sample sees of the nearest sphere.
struct Hit {
    p_world: Vec3,
    n_world: Vec3,
    sphere: &'static Sphere,
}

/// One [`PassImage`] per pass of [`Pass::ALL`], `width`×`height`, of the three spheres.
pub fn synthetic_passes(width: u32, height: u32) -> Vec<PassImage> {
    let n = width as usize * height as usize;
    let mut floats: Vec<Vec<f32>> = Pass::ALL.iter().map(|p| Vec::with_capacity(n * p.channels())).collect();
    let mut ids: [Vec<u32>; 2] = [Vec::with_capacity(n), Vec::with_capacity(n)];
    let tan_half = (30f32).to_radians().tan();
    let aspect = width as f32 / height as f32;
    let to_light = Vec3::new(-0.5, 0.8, 0.6).normalize();
    for y in 0..height {
        for x in 0..width {
            let ray = |(sx, sy): (f32, f32)| {
                let ndc_x = (x as f32 + sx) / width as f32 * 2.0 - 1.0;
                let ndc_y = (y as f32 + sy) / height as f32 * 2.0 - 1.0; // y down, as Vulkan's
                Vec3::new(ndc_x * tan_half * aspect, -ndc_y * tan_half, -1.0).normalize()
            };
            let hits: Vec<Hit> = SAMPLES.iter().filter_map(|&s| nearest_hit(ray(s))).collect();
            let coverage = hits.len() as f32 / SAMPLES.len() as f32;
            // Averaged terms: the covered samples' sum over all four (background is 0).
            let mut terms = [Vec3::ZERO; 4];
            for hit in &hits {
                let n_dot_l = hit.n_world.dot(to_light).max(0.0);
                let h = (to_light - hit.p_world.normalize()).normalize();
                let n_dot_h = hit.n_world.dot(h).max(0.0);
                let k = hit.sphere.k_d;
                let spec = if n_dot_l > 0.0 { n_dot_h.powi(32) } else { 0.0 };
                let sample_terms = [hit.sphere.k_e, 0.1 * k, k * n_dot_l, Vec3::splat(0.5 * spec)];
                for (sum, t) in terms.iter_mut().zip(sample_terms) {
                    *sum += t / SAMPLES.len() as f32;
                }
            }
            let color = terms.iter().sum::<Vec3>();
            let first = hits.first();
            let p = first.map_or(Vec3::ZERO, |h| h.p_world);
            let values: [&[f32]; 12] = [
                &[color.x, color.y, color.z, coverage],
                &[first.map_or(f32::INFINITY, |_| -p.z)],
                &[first.map_or(f32::INFINITY, |_| p.length())],
                &first.map_or(Vec3::ZERO, |h| h.n_world).to_array(),
                &p.to_array(),
                &[],
                &[],
                &[coverage],
                &terms[0].to_array(),
                &terms[1].to_array(),
                &terms[2].to_array(),
                &terms[3].to_array(),
            ];
            for (out, v) in floats.iter_mut().zip(values) {
                out.extend_from_slice(v);
            }
            ids[0].push(first.map_or(0, |h| h.sphere.object_id));
            ids[1].push(first.map_or(0, |h| h.sphere.material_id));
        }
    }
    let [mut object_ids, mut material_ids] = ids.map(Some);
    Pass::ALL
        .into_iter()
        .zip(floats)
        .map(|(pass, f)| {
            let data = match pass {
                Pass::ObjectId => PassData::U32(object_ids.take().unwrap()),
                Pass::MaterialId => PassData::U32(material_ids.take().unwrap()),
                _ => PassData::F32(f),
            };
            PassImage::new(pass, width, height, data)
        })
        .collect()
}

/// The nearest sphere along the ray from the origin in direction `dir` (unit), if any.
fn nearest_hit(dir: Vec3) -> Option<Hit> {
    SPHERES
        .iter()
        .filter_map(|sphere| {
            // |t·dir − c|² = r², nearer root.
            let b = dir.dot(sphere.center);
            let disc = b * b - sphere.center.length_squared() + sphere.radius * sphere.radius;
            let t = b - disc.sqrt();
            (disc >= 0.0 && t > 0.0).then_some((t, sphere))
        })
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(t, sphere)| {
            let p_world = t * dir;
            Hit { p_world, n_world: (p_world - sphere.center).normalize(), sphere }
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn passes_are_plausible() {
        let passes = synthetic_passes(64, 36);
        assert_eq!(passes.iter().map(|p| p.pass).collect::<Vec<_>>(), Pass::ALL);
        let get = |pass| passes.iter().find(|p| p.pass == pass).unwrap();
        let (ids, depth, normal, mask) =
            (get(Pass::ObjectId), get(Pass::Depth), get(Pass::Normal), get(Pass::Mask));
        let mut seen = [false; 4];
        for i in 0..64 * 36 {
            let id = ids.u32s()[i];
            seen[id as usize] = true;
            let z = depth.f32s()[i];
            let n = Vec3::from_slice(&normal.f32s()[3 * i..3 * i + 3]);
            if id == 0 {
                assert_eq!(z, f32::INFINITY);
                assert_eq!(n, Vec3::ZERO);
            } else {
                assert!(z > 0.0 && z.is_finite());
                assert!((n.length() - 1.0).abs() < 1e-5, "unit normal {n}");
                assert!(mask.f32s()[i] > 0.0);
            }
        }
        assert_eq!(seen, [true; 4], "background and all three spheres");
        assert!(mask.f32s().iter().any(|&m| m > 0.0 && m < 1.0), "fractional edges");
    }
}

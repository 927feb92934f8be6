//! Whole-pipeline properties of the reference, on small scenes (CPU only).

use std::sync::Arc;

use glam::{Vec3, Vec4};

use super::*;
use crate::camera::{Camera, Projection};
use crate::frame::PixelFormat;
use crate::mesh::{MaterialGroup, Mesh, NormalSource};
use crate::scene::{ColorEncoding, ImageSettings, LightRig, Object, Transform};
use crate::shading::material::Material;
use crate::shading::{Cull, Interpolation, Shading, Terms};

/// A mesh of axis-aligned squares at the given depths (z), each `(x0, y0, x1, y1)`.
fn squares(rects: &[(f32, f32, f32, f32, f32)]) -> Mesh {
    let mut positions = Vec::new();
    let mut indices = Vec::new();
    for &(x0, y0, x1, y1, z) in rects {
        let base = positions.len() as u32;
        positions.extend([
            Vec3::new(x0, y0, z),
            Vec3::new(x1, y0, z),
            Vec3::new(x1, y1, z),
            Vec3::new(x0, y1, z),
        ]);
        indices.extend([base, base + 1, base + 2, base, base + 2, base + 3]);
    }
    Mesh {
        name: "squares".into(),
        normals: vec![Vec3::Z; positions.len()],
        colors: None,
        groups: vec![MaterialGroup { first: 0, count: indices.len() as u32, material: None }],
        positions,
        indices,
        materials: Vec::new(),
        normal_source: NormalSource::Computed { crease_angle_degrees: 180.0 },
    }
}

/// An orthographic view of the square [-1, 1]² from +z, one material per object, unlit but for
/// an emissive colour so that each object has its own flat colour.
fn scene(width: u32, height: u32, objects: Vec<(Mesh, Vec3)>, interpolation: Interpolation) -> Scene {
    let mut materials = Vec::new();
    let objects = objects
        .into_iter()
        .map(|(mesh, emissive)| {
            materials.push(Material { emissive, ..Material::default_grey() });
            Object {
                mesh: Arc::new(mesh),
                transform: Transform::default(),
                materials: vec![materials.len() - 1].into(),
            }
        })
        .collect();
    Scene {
        image: ImageSettings {
            width,
            height,
            samples: 1,
            background: Vec4::new(0.0, 0.0, 0.0, 1.0),
            color: ColorEncoding::Linear,
        },
        camera: Camera::look_at(
            Projection::Orthographic { height: 2.0 },
            Vec3::new(0.0, 0.0, 5.0),
            Vec3::ZERO,
            Vec3::Y,
            1.0,
            10.0,
        ),
        shading: Shading {
            interpolation,
            terms: Terms { emissive: true, ..Terms::NONE },
            ..Shading::default()
        },
        ambient: Vec3::ZERO,
        ambient_spectrum: None,
        lights: Vec::new(),
        light_rig: LightRig::Scene,
        materials,
        objects,
        warnings: Vec::new(),
        files: Vec::new(),
    }
}

/// A lit, perspective scene with enough triangles to spread over every tile and thread.
fn lit_scene() -> Scene {
    let text = r#"
        [image]
        width = 150
        height = 110
        [shading]
        interpolation = "phong"
        two_sided = true
        [[lights]]
        kind = "point"
        position = [2.0, 3.0, 4.0]
        intensity = 1.0
        [[objects]]
        mesh = "sphere"
        material = "shiny"
        [materials.shiny]
        preset = "metal"
        color = [0.9, 0.6, 0.3]
    "#;
    crate::scene::parse::parse(text, None).expect("valid test scene")
}

fn rgba8(frame: &Frame) -> &image::RgbaImage {
    frame.color.as_rgba8().expect("8-bit frame")
}

const OPTIONS: RenderOptions = RenderOptions {
    format: PixelFormat::Rgba8,
    read_depth: true,
    passes: crate::frame::passes::Passes::COLOR,
};

#[test]
fn a_quad_beyond_the_view_covers_every_pixel() {
    let s = scene(31, 17, vec![(squares(&[(-2.0, -1.0, 2.0, 1.0, 0.0)]), Vec3::ONE)], Interpolation::Faceted);
    let r = render_with_masks(&s, &OPTIONS);
    assert_eq!(r.coverage.count(), 31 * 17);
    assert!(rgba8(&r.frame).pixels().all(|p| p.0 == [255, 255, 255, 255]));
    assert!(r.clipped, "the quad is wider than the view: its triangles are clipped at x = ±w");
}

#[test]
fn the_nearer_surface_wins_whatever_the_order() {
    // Depth 0 (nearer, z = 1 toward the eye) and depth 1 (z = -1), drawn in both orders.
    let near = (squares(&[(-0.5, -0.5, 0.5, 0.5, 1.0)]), Vec3::new(1.0, 0.0, 0.0));
    let far = (squares(&[(-1.0, -1.0, 1.0, 1.0, -1.0)]), Vec3::new(0.0, 1.0, 0.0));
    for objects in [vec![near.clone(), far.clone()], vec![far.clone(), near.clone()]] {
        let frame = render(&scene(20, 20, objects, Interpolation::Faceted), &OPTIONS);
        assert_eq!(rgba8(&frame).get_pixel(10, 10).0, [255, 0, 0, 255]);
        assert_eq!(rgba8(&frame).get_pixel(1, 1).0, [0, 255, 0, 255]);
        let depth = frame.depth.as_ref().unwrap();
        assert!(depth[10 * 20 + 10] < depth[20 + 1]);
    }
}

#[test]
fn equal_depth_keeps_the_first_drawn_surface() {
    // LESS: a later fragment at exactly the same depth fails the test.
    let a = (squares(&[(-1.0, -1.0, 1.0, 1.0, 0.0)]), Vec3::new(1.0, 0.0, 0.0));
    let b = (squares(&[(-1.0, -1.0, 1.0, 1.0, 0.0)]), Vec3::new(0.0, 0.0, 1.0));
    let frame = render(&scene(8, 8, vec![a, b], Interpolation::Gouraud), &OPTIONS);
    assert!(rgba8(&frame).pixels().all(|p| p.0 == [255, 0, 0, 255]));
}

#[test]
fn back_faces_are_culled_when_asked() {
    // Wound clockwise as seen from the eye: a back face.
    let mut mesh = squares(&[(-1.0, -1.0, 1.0, 1.0, 0.0)]);
    mesh.indices.chunks_exact_mut(3).for_each(|t| t.swap(1, 2));
    let mut s = scene(8, 8, vec![(mesh, Vec3::ONE)], Interpolation::Faceted);
    assert_eq!(render_with_masks(&s, &OPTIONS).coverage.count(), 64);
    s.shading.cull = Cull::Back;
    assert_eq!(render_with_masks(&s, &OPTIONS).coverage.count(), 0);
}

#[test]
fn geometry_outside_the_view_volume_is_clipped_away() {
    // Half the square behind the near plane (z = 4.5 is 0.5 from the eye, near = 1).
    let mut mesh = squares(&[(-1.0, -1.0, 1.0, 1.0, 0.0)]);
    mesh.positions[1].z = 4.5;
    mesh.positions[2].z = 4.5;
    let r = render_with_masks(&scene(16, 16, vec![(mesh, Vec3::ONE)], Interpolation::Faceted), &OPTIONS);
    assert!(r.clipped);
    let n = r.coverage.count();
    assert!(n > 0 && n < 256, "clipped coverage {n}");
}

#[test]
fn the_result_does_not_depend_on_the_thread_count() {
    let s = lit_scene();
    let options =
        RenderOptions { format: PixelFormat::Rgba32Float, read_depth: true, ..RenderOptions::default() };
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| render_with_masks(&s, &options))
    };
    let one = run(1);
    for threads in [2, 3, 7] {
        let other = run(threads);
        assert_eq!(one.frame, other.frame, "{threads} threads");
        assert_eq!(one.coverage, other.coverage);
        assert_eq!(one.edge_band, other.edge_band);
    }
    assert!(one.coverage.count() > 1000);
}

#[test]
fn every_mode_and_format_renders_something_plausible() {
    for interpolation in [Interpolation::Faceted, Interpolation::Gouraud, Interpolation::Phong] {
        for samples in [1, 4] {
            for color in [ColorEncoding::Linear, ColorEncoding::Srgb] {
                let mut s = lit_scene();
                s.shading.interpolation = interpolation;
                s.image.samples = samples;
                s.image.color = color;
                let r = render_with_masks(&s, &OPTIONS);
                let img = rgba8(&r.frame);
                let lit = img.pixels().filter(|p| p.0[0] > 40).count();
                assert!(lit > 500, "{interpolation:?} {samples}x {color:?}: {lit} lit pixels");
                assert!(r.edge_band.count() > 0 && r.edge_band.count() < r.coverage.count());
            }
        }
    }
}

#[test]
fn triangles_fed_in_small_batches_give_the_same_images() {
    // Batches of 7 triangles: the back end drops the triangles no sample shows after every
    // batch and renumbers the rest, the vertex stage shades draws in parts and, for a draw whose
    // indices are scattered, only its distinct vertices. Same bits in every mode, with MSAA,
    // the passes and a clipped view, as the whole scene in one batch.
    let mut scenes = vec![lit_scene()];
    let mut clipped = lit_scene();
    clipped.camera = Camera::look_at(
        Projection::Perspective { fov_y_degrees: 60.0 },
        Vec3::new(0.0, 0.0, 1.05),
        Vec3::ZERO,
        Vec3::Y,
        0.1,
        10.0,
    );
    scenes.push(clipped);
    let mut scattered = lit_scene();
    let mut mesh = (*scattered.objects[0].mesh).clone();
    let n = mesh.positions.len() as u32;
    // The same triangles, their vertices in a scattered order.
    let order: Vec<u32> = (0..n).map(|i| (i * 7919) % n).collect();
    let mut inverse = vec![0; n as usize];
    for (new, &old) in order.iter().enumerate() {
        inverse[old as usize] = new as u32;
    }
    mesh.positions = order.iter().map(|&o| mesh.positions[o as usize]).collect();
    mesh.normals = order.iter().map(|&o| mesh.normals[o as usize]).collect();
    mesh.indices = mesh.indices.iter().map(|&i| inverse[i as usize]).collect();
    scattered.objects[0].mesh = Arc::new(mesh);
    scenes.push(scattered);
    let options = RenderOptions {
        format: PixelFormat::Rgba32Float,
        read_depth: false,
        passes: crate::frame::passes::Passes::all(),
    };
    for (k, base) in scenes.iter().enumerate() {
        for interpolation in [Interpolation::Faceted, Interpolation::Gouraud, Interpolation::Phong] {
            for samples in [1, 4] {
                let mut s = base.clone();
                s.shading.interpolation = interpolation;
                s.image.samples = samples;
                let whole = render_in_batches(&s, &options, &Profile::default(), true, BATCH, false);
                let batched = render_in_batches(&s, &options, &Profile::default(), true, 7, false);
                let what = format!("scene {k}, {interpolation:?}, {samples}x");
                assert_eq!(whole.frame, batched.frame, "{what}");
                assert_eq!(whole.coverage, batched.coverage, "{what}");
                assert_eq!(whole.edge_band, batched.edge_band, "{what}");
                assert_eq!(whole.clipped, batched.clipped, "{what}");
                assert!(whole.coverage.count() > 1000, "{what}");
                assert_eq!(whole.clipped, k == 1, "{what}: only the near view clips");
            }
        }
    }
}

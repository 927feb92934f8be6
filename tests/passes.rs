//! What the render passes mean, on the Vulkan path (validation on): each pass against a value
//! worked out here from the scene's geometry — the distance to a plane, its normal, which
//! object covers which sample — not against the reference (tests/conformance.rs holds the two
//! renderers to each other bit for bit; here the reference is only a second witness of the
//! sample-pick rule).
//!
//! Most scenes are orthographic, 64×64 pixels, 4 world units high, looking down −z from
//! `z = 3`: one pixel is exactly 1/16 unit, so a plane placed on a multiple of 1/256 pixel has
//! its edges exactly where this file says, and which samples it covers can be counted by hand.

mod common;

use glam::Vec3;
use vkshade::camera::{Camera, Projection};
use vkshade::frame::{Frame, PixelFormat, RenderOptions};
use vkshade::frame::{Pass, Passes};
use vkshade::reference::SAMPLE_POSITIONS_4X;
use vkshade::scene::{Object, Scene, Transform};
use vkshade::shading::Interpolation;

use common::{scene, with_renderer};

/// Relative error allowed in `depth` and `distance`: the world position is interpolated in
/// f32 across the triangle (a few ULPs, ~1e-6), far below this; an off-by-a-pixel or a wrong
/// axis is ~1e-2.
const DEPTH_REL: f32 = 1e-4;
/// Absolute error allowed in an interpolated world position or normal of a flat plane: a few
/// f32 ULPs of values of order 1.
const GEOMETRY_ABS: f32 = 1e-5;
/// Relative error allowed between the sum of the four term passes and the float colour: both
/// add the same products, in a different order (colour: per light, bracket first; terms: per
/// term), so they differ by a few roundings of f32 (~1e-7 each).
const TERM_SUM_REL: f32 = 1e-5;
/// The absolute floor under [`TERM_SUM_REL`] for channels near 0, where a relative bound means
/// nothing: 1e-8 is below one 8-bit step by six orders of magnitude.
const TERM_SUM_ABS: f32 = 1e-8;

const MODES: [Interpolation; 3] = [Interpolation::Faceted, Interpolation::Gouraud, Interpolation::Phong];

/// Renders `scene` with `passes` on a fresh validated renderer.
fn render(scene: &Scene, format: PixelFormat, passes: Passes) -> Frame {
    let options = RenderOptions { format, read_depth: false, passes };
    with_renderer(|r| r.render(scene, &options).unwrap_or_else(|e| panic!("render failed: {e}")))
}

fn render_all(scene: &Scene) -> Frame {
    render(scene, PixelFormat::Rgba8, Passes::all())
}

/// Pass `pass` of `frame` at pixel `(x, y)`.
fn at(frame: &Frame, pass: Pass, x: u32, y: u32) -> Vec<f32> {
    frame.pass(pass).unwrap_or_else(|| panic!("{pass} was asked for")).pixel(x, y)
}

/// The object and material IDs at `(x, y)`.
fn ids(frame: &Frame, x: u32, y: u32) -> (u32, u32) {
    (at(frame, Pass::ObjectId, x, y)[0] as u32, at(frame, Pass::MaterialId, x, y)[0] as u32)
}

fn pixels(frame: &Frame) -> impl Iterator<Item = (u32, u32)> {
    let (w, h) = frame.color.dimensions();
    (0..h).flat_map(move |y| (0..w).map(move |x| (x, y)))
}

fn close(a: f32, b: f32, abs: f32) -> bool {
    (a - b).abs() <= abs
}

fn close3(a: &[f32], b: [f32; 3], abs: f32) -> bool {
    (0..3).all(|k| close(a[k], b[k], abs))
}

// ---------------------------------------------------------------------------------------
// A plane facing the camera: depth, distance, normal.

/// The built-in plane ([-1, 1]² at z = 0, facing +z) scaled to [-1.5, 1.5]², three units in
/// front of a camera on the +z axis; 65×65 pixels, so pixel (32, 32) looks at the origin.
const FACING_PLANE: &str = r#"
[image]
width = 65
height = 65
color = "linear"
background = [0, 0, 0, 1]

[camera]
eye = [0, 0, 3]
target = [0, 0, 0]
fov_y = 60
near = 0.5
far = 10

[[lights]]
kind = "point"
position = [0.3, 0.2, 1.5]
intensity = 0.8

[materials.matte]
ambient = 0.2
diffuse = 0.6
specular = 0.3
shininess = 20

[[objects]]
mesh = "plane"
material = "matte"
scale = 1.5
"#;

const PLANE_HALF: f32 = 1.5;
const EYE_Z: f32 = 3.0;
const SIZE_65: u32 = 65;
const FOV_Y: f32 = 60.0;
const ORTHO_HEIGHT: f32 = 4.0;

/// Where the centre of pixel `(x, y)` of a `size`×`size` image meets the plane z = 0, seen
/// from `(0, 0, EYE_Z)` looking down −z (computed here, in f64, from the projection alone).
fn hit(projection: Projection, size: u32, x: u32, y: u32) -> [f64; 3] {
    let ndc = |i: u32| (f64::from(i) + 0.5) / f64::from(size) * 2.0 - 1.0;
    let (nx, ny) = (ndc(x), -ndc(y)); // framebuffer y runs down
    match projection {
        Projection::Perspective { fov_y_degrees } => {
            let t = (f64::from(fov_y_degrees) / 2.0).to_radians().tan() * f64::from(EYE_Z);
            [nx * t, ny * t, 0.0]
        }
        Projection::Orthographic { height } => {
            let half = f64::from(height) / 2.0;
            [nx * half, ny * half, 0.0]
        }
        Projection::Pinhole(_) => unreachable!("not used here"),
    }
}

fn facing_plane(projection: Projection, eye_z: f32) -> Scene {
    let mut s = scene(FACING_PLANE);
    s.set_camera(Camera::look_at(projection, Vec3::new(0.0, 0.0, eye_z), Vec3::ZERO, Vec3::Y, 0.5, 10.0));
    s
}

const PROJECTIONS: [Projection; 2] =
    [Projection::Perspective { fov_y_degrees: FOV_Y }, Projection::Orthographic { height: ORTHO_HEIGHT }];

/// Which pixels the plane surely covers and surely does not (one pixel's footprint from its
/// edge either way), from [`hit`].
fn plane_coverage(projection: Projection, x: u32, y: u32) -> Option<bool> {
    let world_pixel = match projection {
        Projection::Perspective { fov_y_degrees } => {
            2.0 * (fov_y_degrees / 2.0).to_radians().tan() * EYE_Z / SIZE_65 as f32
        }
        _ => ORTHO_HEIGHT / SIZE_65 as f32,
    };
    let p = hit(projection, SIZE_65, x, y);
    let inside = p[0].abs().max(p[1].abs()) as f32;
    if inside < PLANE_HALF - world_pixel {
        Some(true)
    } else if inside > PLANE_HALF + world_pixel {
        Some(false)
    } else {
        None
    }
}

#[test]
fn depth_and_distance_of_a_facing_plane() {
    for projection in PROJECTIONS {
        let frame = render_all(&facing_plane(projection, EYE_Z));
        let (mut covered, mut background) = (0, 0);
        for (x, y) in pixels(&frame) {
            let (depth, distance) = (at(&frame, Pass::Depth, x, y)[0], at(&frame, Pass::Distance, x, y)[0]);
            let mask = at(&frame, Pass::Mask, x, y)[0];
            match plane_coverage(projection, x, y) {
                Some(true) => assert_eq!(mask, 1.0, "{projection:?} ({x}, {y}) is inside the plane"),
                Some(false) => assert_eq!(mask, 0.0, "{projection:?} ({x}, {y}) is outside the plane"),
                None => {}
            }
            if mask == 0.0 {
                background += 1;
                assert!(
                    depth == f32::INFINITY && distance == f32::INFINITY,
                    "{projection:?} ({x}, {y}): background {depth} {distance}"
                );
                continue;
            }
            covered += 1;
            // Depth: the plane is EYE_Z along the view axis at every pixel, in both projections.
            assert!(close(depth, EYE_Z, DEPTH_REL * EYE_Z), "{projection:?} ({x}, {y}): depth {depth}");
            // Distance: to where the pixel's centre ray meets the plane.
            let p = hit(projection, SIZE_65, x, y);
            let expected = (p[0] * p[0] + p[1] * p[1] + f64::from(EYE_Z).powi(2)).sqrt() as f32;
            assert!(
                close(distance, expected, DEPTH_REL * expected),
                "{projection:?} ({x}, {y}): distance {distance}, expected {expected}"
            );
            assert!(distance >= depth, "{projection:?} ({x}, {y}): distance {distance} < depth {depth}");
            let position = at(&frame, Pass::Position, x, y);
            let p32 = p.map(|c| c as f32);
            assert!(
                close3(&position, p32, DEPTH_REL * EYE_Z),
                "{projection:?} ({x}, {y}): position {position:?} vs {p32:?}"
            );
        }
        assert!(
            covered > 1000 && background > 500,
            "{projection:?}: {covered} covered, {background} background"
        );
        // At the centre the ray is the view axis: the two agree to f32 rounding.
        let (depth, distance) = (at(&frame, Pass::Depth, 32, 32)[0], at(&frame, Pass::Distance, 32, 32)[0]);
        assert!(
            close(distance, depth, 1e-6 * depth),
            "{projection:?}: centre depth {depth}, distance {distance}"
        );
    }
}

#[test]
fn normal_of_a_plane_is_its_world_normal_flipped_when_lit_from_behind() {
    for mode in MODES {
        // (eye z, two-sided, the normal the lighting used)
        let cases = [
            (EYE_Z, false, [0.0, 0.0, 1.0]),
            (-EYE_Z, false, [0.0, 0.0, 1.0]),
            (-EYE_Z, true, [0.0, 0.0, -1.0]),
        ];
        for (eye_z, two_sided, normal) in cases {
            let mut s = facing_plane(PROJECTIONS[0], eye_z);
            s.shading.interpolation = mode;
            s.shading.two_sided = two_sided;
            let frame = render_all(&s);
            let mut covered = 0;
            for (x, y) in pixels(&frame) {
                let n = at(&frame, Pass::Normal, x, y);
                if at(&frame, Pass::Mask, x, y)[0] == 0.0 {
                    assert_eq!(n, [0.0; 3], "{mode:?} ({x}, {y}): background normal");
                    continue;
                }
                covered += 1;
                assert!(
                    close3(&n, normal, GEOMETRY_ABS),
                    "{mode:?} eye z {eye_z} two-sided {two_sided} ({x}, {y}): normal {n:?}, expected {normal:?}"
                );
            }
            assert!(covered > 1000, "{mode:?}: {covered} covered");
        }
    }
}

/// The built-in unit sphere at the origin, filling most of the view.
const SPHERE: &str = r#"
[image]
width = 64
height = 64
background = [0, 0, 0, 1]

[camera]
eye = [0.4, 0.7, 3]
target = [0, 0, 0]
fov_y = 50

[shading]
interpolation = "phong"

[[objects]]
mesh = "sphere"
"#;

/// How far inside the unit sphere a point of one of its flat triangles can lie: the built-in
/// sphere has 64 segments and 32 rings, so a triangle's vertices are at most one quad's
/// half-diagonal (√2·sin(π/64) ≈ 0.069) from its circumcentre, whose depth below the sphere is
/// 1 − cos(0.069) ≈ 2.4e-3.
const SPHERE_CHORD_DEPTH: f32 = 2.5e-3;

#[test]
fn normal_of_a_unit_sphere_points_along_the_position() {
    let frame = render_all(&scene(SPHERE));
    let mut covered = 0;
    for (x, y) in pixels(&frame) {
        if at(&frame, Pass::Mask, x, y)[0] == 0.0 {
            continue;
        }
        covered += 1;
        let (n, p) = (
            Vec3::from_slice(&at(&frame, Pass::Normal, x, y)),
            Vec3::from_slice(&at(&frame, Pass::Position, x, y)),
        );
        // Phong interpolates the vertex normals (= vertex positions) with the same weights as
        // the positions and renormalises: the normal is the position's direction.
        assert!(
            (n - p.normalize()).abs().max_element() <= GEOMETRY_ABS,
            "({x}, {y}): normal {n} position {p}"
        );
        assert!(close(n.length(), 1.0, GEOMETRY_ABS), "({x}, {y}): |normal| {}", n.length());
        // The position is on a triangle, so just inside the sphere; the normal is within that of it.
        let r = p.length();
        assert!((1.0 - SPHERE_CHORD_DEPTH..=1.0 + GEOMETRY_ABS).contains(&r), "({x}, {y}): |position| {r}");
        assert!((n - p).abs().max_element() <= SPHERE_CHORD_DEPTH, "({x}, {y}): normal {n} position {p}");
        // The visible hemisphere faces the eye.
        assert!(n.dot(Vec3::new(0.4, 0.7, 3.0) - p) > 0.0, "({x}, {y}): normal {n} faces away");
    }
    assert!(covered > 1500, "{covered} covered");
}

// ---------------------------------------------------------------------------------------
// IDs and coverage.

/// Two squares in an orthographic view (see the file's header), turned so that their edges
/// cross pixels at every angle, with their materials in the other order: object 1 uses
/// material 2 (`red`, second by name) and object 2 material 1 (`blue`).
const TWO_SQUARES: &str = r#"
[image]
width = 64
height = 64
color = "linear"
background = [0, 0, 0, 1]

[camera]
projection = "orthographic"
eye = [0, 0, 3]
target = [0, 0, 0]
height = 4
near = 0.5
far = 10

[materials.blue]
emissive = [0, 0, 0.8]
ambient = 0
diffuse = 0
specular = 0

[materials.red]
emissive = [0.8, 0, 0]
ambient = 0
diffuse = 0
specular = 0

[[objects]]
mesh = "plane"
material = "red"
scale = 0.7
rotate = [0, 0, 20]
translate = [-0.9, 0.3, 0]

[[objects]]
mesh = "plane"
material = "blue"
scale = 0.6
rotate = [0, 0, -35]
translate = [0.9, -0.4, 0]
"#;

const SIZE_64: u32 = 64;
/// One pixel, in world units, in the 64-pixel orthographic scenes.
const PIXEL_WORLD: f32 = ORTHO_HEIGHT / SIZE_64 as f32;

/// The world point (z = 0) of framebuffer point `(fx, fy)` in the 64-pixel orthographic scenes.
fn ortho_world(fx: f32, fy: f32) -> [f32; 2] {
    [-ORTHO_HEIGHT / 2.0 + fx * PIXEL_WORLD, ORTHO_HEIGHT / 2.0 - fy * PIXEL_WORLD]
}

/// How far inside `object` (the built-in plane, scaled uniformly and turned about z) the
/// world point `p` is, in world units (negative: outside).
fn inside_square(object: &Object, p: [f32; 2]) -> f32 {
    let t = object.transform;
    let q = Vec3::new(p[0], p[1], 0.0) - t.translate;
    let local = glam::Mat3::from_rotation_z(-t.rotate_degrees.z.to_radians()) * q;
    t.scale.x - local.x.abs().max(local.y.abs())
}

#[test]
fn ids_are_the_objects_and_materials_and_never_blended() {
    let base = scene(TWO_SQUARES);
    // [[objects]] order, and the material each uses (1-based, by name: blue, red).
    let expected_ids = [(1, 2), (2, 1)];
    assert_eq!(base.objects.iter().map(|o| o.materials[0] + 1).collect::<Vec<_>>(), [2, 1]);
    // A pixel whose centre is this far inside (outside) a square is wholly inside (outside) it.
    let footprint = PIXEL_WORLD * std::f32::consts::SQRT_2 / 2.0;
    for samples in [1, 4] {
        let mut s = base.clone();
        s.image.samples = samples;
        let frame = render_all(&s);
        let mut fractions = std::collections::BTreeMap::new();
        for (x, y) in pixels(&frame) {
            let (object, material) = ids(&frame, x, y);
            let mask = at(&frame, Pass::Mask, x, y)[0];
            assert!(
                [(0, 0), (1, 2), (2, 1)].contains(&(object, material)),
                "{samples}x ({x}, {y}): ids ({object}, {material}) are not one object's"
            );
            assert!([0.0, 0.25, 0.5, 0.75, 1.0].contains(&mask), "{samples}x ({x}, {y}): mask {mask}");
            assert_eq!(object != 0, mask > 0.0, "{samples}x ({x}, {y}): id {object} with mask {mask}");
            let centre = ortho_world(x as f32 + 0.5, y as f32 + 0.5);
            let depths = base.objects.iter().map(|o| inside_square(o, centre)).collect::<Vec<_>>();
            if let Some(k) = depths.iter().position(|&d| d > footprint) {
                assert_eq!(
                    (object, material),
                    expected_ids[k],
                    "{samples}x ({x}, {y}) is inside object {}",
                    k + 1
                );
                assert_eq!(mask, 1.0, "{samples}x ({x}, {y}) is inside object {}", k + 1);
            } else if depths.iter().all(|&d| d < -footprint) {
                assert_eq!((object, mask), (0, 0.0), "{samples}x ({x}, {y}) is outside both");
            }
            if mask > 0.0 && mask < 1.0 {
                assert!(
                    depths.iter().any(|d| d.abs() <= footprint),
                    "{samples}x ({x}, {y}): mask {mask} off every edge"
                );
                *fractions.entry((mask * 4.0) as u32).or_insert(0) += 1;
            }
        }
        if samples == 1 {
            assert!(fractions.is_empty(), "one sample: every pixel is in or out: {fractions:?}");
        } else {
            // Every fraction occurs along edges at these angles.
            assert_eq!(fractions.keys().copied().collect::<Vec<_>>(), [1, 2, 3], "4x: {fractions:?}");
        }
    }
}

/// An axis-aligned rectangle in framebuffer pixels (y down), at world depth `z`, drawn with
/// material `material` (0-based). Edges sit on quarter pixels, so no sample (on odd eighths)
/// is ever on one.
#[derive(Clone, Copy, Debug)]
struct Rect {
    x: [f32; 2],
    y: [f32; 2],
    z: f32,
    material: usize,
}

impl Rect {
    fn covers(&self, fx: f32, fy: f32) -> bool {
        self.x[0] <= fx && fx < self.x[1] && self.y[0] <= fy && fy < self.y[1]
    }

    /// The built-in plane placed over the rectangle (every value a multiple of 1/256: exact).
    fn object(&self, like: &Object) -> Object {
        let [x0, y_top] = ortho_world(self.x[0], self.y[0]);
        let [x1, y_bottom] = ortho_world(self.x[1], self.y[1]);
        let transform = Transform {
            translate: Vec3::new((x0 + x1) / 2.0, (y_top + y_bottom) / 2.0, self.z),
            rotate_degrees: Vec3::ZERO,
            scale: Vec3::new((x1 - x0) / 2.0, (y_top - y_bottom) / 2.0, 1.0),
        };
        Object { mesh: like.mesh.clone(), transform, materials: vec![self.material].into() }
    }
}

/// Three rectangles whose edges cut pixels between samples (4x positions: s0 (.375, .125),
/// s1 (.875, .375), s2 (.125, .625), s3 (.625, .875)):
/// - object 1 above y = 32.25 and object 2 below it share row 32: s0 is object 1's, s1–s3
///   object 2's, and the pixel centre is in object 2 — the pick takes object 1;
/// - object 2's bottom edge at 44.75 leaves row 44 three samples (s0–s2), mask 0.75;
/// - object 3 starts at 50.75: row 50 has only s3 covered — sample 0 uncovered;
/// - left edges at 8.75 (only s1 covered), 8 (all) and 8.5 (s1, s3).
const RECTS: [Rect; 3] = [
    Rect { x: [8.75, 56.0], y: [8.0, 32.25], z: 0.0, material: 0 },
    Rect { x: [8.0, 55.5], y: [32.25, 44.75], z: -0.5, material: 1 },
    Rect { x: [8.5, 56.0], y: [50.75, 58.0], z: 0.25, material: 0 },
];

fn rect_scene(samples: u32) -> Scene {
    let mut s = scene(TWO_SQUARES);
    s.image.samples = samples;
    let like = s.objects[0].clone();
    s.objects = RECTS.iter().map(|r| r.object(&like)).collect();
    s
}

/// What the pick rule gives for pixel `(x, y)`, worked out from [`RECTS`]: the index of the
/// rectangle of the first covered sample, and how many samples are covered.
fn expected_pick(samples: u32, x: u32, y: u32) -> (Option<usize>, u32) {
    let positions: &[[f32; 2]] = if samples == 4 { &SAMPLE_POSITIONS_4X } else { &[[0.5, 0.5]] };
    let mut first = None;
    let mut covered = 0;
    for [sx, sy] in positions {
        let (fx, fy) = (x as f32 + sx, y as f32 + sy);
        if let Some(k) = RECTS.iter().position(|r| r.covers(fx, fy)) {
            covered += 1;
            first = first.or(Some(k));
        }
    }
    (first, covered)
}

#[test]
fn geometry_and_ids_come_from_the_first_covered_sample() {
    for samples in [1, 4] {
        let s = rect_scene(samples);
        let frame = render_all(&s);
        let mut partial = 0;
        for (x, y) in pixels(&frame) {
            let (first, covered) = expected_pick(samples, x, y);
            let (object, material) = ids(&frame, x, y);
            let mask = at(&frame, Pass::Mask, x, y)[0];
            let at_xy = format!("{samples}x ({x}, {y})");
            assert_eq!(mask, covered as f32 / samples as f32, "{at_xy}: mask");
            assert_eq!(object != 0, mask > 0.0, "{at_xy}: id {object} with mask {mask}");
            let Some(k) = first else {
                assert_eq!((object, material), (0, 0), "{at_xy}: background");
                assert_eq!(at(&frame, Pass::Depth, x, y)[0], f32::INFINITY, "{at_xy}: background depth");
                continue;
            };
            partial += usize::from(covered < samples);
            assert_eq!((object, material), (k as u32 + 1, RECTS[k].material as u32 + 1), "{at_xy}: ids");
            // The geometry is that sample's triangle's, evaluated at the pixel centre.
            let [wx, wy] = ortho_world(x as f32 + 0.5, y as f32 + 0.5);
            let position = at(&frame, Pass::Position, x, y);
            assert!(close3(&position, [wx, wy, RECTS[k].z], GEOMETRY_ABS), "{at_xy}: position {position:?}");
            let depth = at(&frame, Pass::Depth, x, y)[0];
            assert!(close(depth, EYE_Z - RECTS[k].z, GEOMETRY_ABS), "{at_xy}: depth {depth}");
            assert!(
                close3(&at(&frame, Pass::Normal, x, y), [0.0, 0.0, 1.0], GEOMETRY_ABS),
                "{at_xy}: normal"
            );
        }
        if samples == 4 {
            assert!(partial > 100, "{partial} partly covered pixels");
            // The cases named at RECTS, spelled out.
            assert_eq!(
                (ids(&frame, 20, 32), at(&frame, Pass::Mask, 20, 32)[0]),
                ((1, 1), 1.0),
                "row 32: s0 is object 1's"
            );
            assert_eq!(at(&frame, Pass::Depth, 20, 32)[0], EYE_Z, "row 32: object 1's depth, not object 2's");
            assert_eq!((ids(&frame, 20, 44), at(&frame, Pass::Mask, 20, 44)[0]), ((2, 2), 0.75), "row 44");
            assert_eq!(
                (ids(&frame, 20, 50), at(&frame, Pass::Mask, 20, 50)[0]),
                ((3, 1), 0.25),
                "row 50: only s3"
            );
            assert_eq!(
                (ids(&frame, 8, 20), at(&frame, Pass::Mask, 8, 20)[0]),
                ((1, 1), 0.25),
                "column 8: only s1"
            );
            assert_eq!(
                (ids(&frame, 8, 52), at(&frame, Pass::Mask, 8, 52)[0]),
                ((3, 1), 0.5),
                "column 8: s1 and s3"
            );
        }
        // The reference implements the same rule: the same passes, bit for bit.
        let options = RenderOptions { format: PixelFormat::Rgba8, read_depth: false, passes: Passes::all() };
        let reference = vkshade::reference::render(&s, &options);
        for pass in [Pass::ObjectId, Pass::MaterialId, Pass::Mask, Pass::Position, Pass::Depth, Pass::Normal]
        {
            assert!(
                frame.pass(pass) == reference.pass(pass),
                "{samples}x: {pass} differs from the reference"
            );
        }
    }
}

// ---------------------------------------------------------------------------------------
// The term passes.

/// A sphere in front of a floor, under dim lights of every kind (no channel reaches 1, so
/// nothing clamps), with every term in play.
const DIM_LIGHTS: &str = r#"
[image]
width = 64
height = 48
color = "linear"
background = [0, 0, 0, 1]

[camera]
eye = [0.5, 1.2, 3.5]
target = [0, 0, 0]
fov_y = 45

[shading]
two_sided = true

[ambient]
intensity = [0.1, 0.12, 0.08]

[[lights]]
kind = "point"
position = [1, 2, 2]
intensity = [0.3, 0.25, 0.2]
attenuation = [1, 0.1, 0.05]

[[lights]]
kind = "directional"
direction = [-1, -0.5, -0.4]
intensity = [0.1, 0.12, 0.2]

[[lights]]
kind = "spot"
position = [-1, 2, 1]
direction = [0.5, -1, -0.3]
intensity = 0.3
cutoff = 40
exponent = 8

[materials.plastic]
emissive = [0.02, 0.01, 0.03]
ambient = [0.5, 0.4, 0.3]
diffuse = [0.5, 0.4, 0.3]
specular = 0.4
shininess = 30

[materials.floor]
ambient = 0.4
diffuse = [0.3, 0.5, 0.4]
specular = 0.1
shininess = 5

[[objects]]
mesh = "sphere"
material = "plastic"
scale = 0.8

[[objects]]
mesh = "plane"
material = "floor"
scale = 3
rotate = [-90, 0, 0]
translate = [0, -0.8, 0]
"#;

#[test]
fn terms_sum_to_the_float_colour() {
    for mode in MODES {
        for samples in [1, 4] {
            let mut s = scene(DIM_LIGHTS);
            s.shading.interpolation = mode;
            s.image.samples = samples;
            let frame = render(&s, PixelFormat::Rgba32Float, Passes::all());
            let vkshade::frame::Pixels::Rgba32F(color) = &frame.color else { panic!("a float frame") };
            let terms = Pass::TERMS.map(|t| frame.pass(t).expect("asked for").f32s());
            let (mut covered, mut brightest) = (0, 0.0f32);
            // Every pixel: background and uncovered samples are 0 in every term and black in
            // the colour, so edges sum too.
            for (x, y) in pixels(&frame) {
                covered += usize::from(at(&frame, Pass::Mask, x, y)[0] > 0.0);
                let (c, i) = (color.get_pixel(x, y), (y * color.width() + x) as usize);
                for k in 0..3 {
                    let sum =
                        terms[0][3 * i + k] + terms[1][3 * i + k] + terms[2][3 * i + k] + terms[3][3 * i + k];
                    brightest = brightest.max(c.0[k]);
                    assert!(
                        close(sum, c.0[k], TERM_SUM_REL * c.0[k].abs() + TERM_SUM_ABS),
                        "{mode:?} {samples}x ({x}, {y}) channel {k}: terms {:?} sum {sum}, colour {}",
                        terms.map(|t| t[3 * i + k]),
                        c.0[k]
                    );
                }
            }
            assert!(brightest < 1.0, "{mode:?}: the scene must not clamp (brightest {brightest})");
            assert!(covered > 1000, "{mode:?} {samples}x: {covered} covered");
            // Every term is in the picture somewhere.
            for (t, values) in Pass::TERMS.iter().zip(terms) {
                assert!(values.iter().any(|&v| v > 1e-3), "{mode:?} {samples}x: {t} is empty");
            }
        }
    }
}

/// A plane that only glows: `k_e` and nothing else summed.
const GLOWING_PLANE: &str = r#"
[image]
width = 32
height = 32
color = "linear"
background = [0, 0, 0, 1]

[camera]
eye = [0.3, -0.2, 3]
target = [0, 0, 0]
fov_y = 50

[shading]
terms = ["emissive"]

[[lights]]
kind = "point"
position = [0, 0, 1]
intensity = 1

[materials.glow]
emissive = [0.2, 0.4, 0.6]
ambient = 0.5
diffuse = 0.5
specular = 0.5

[[objects]]
mesh = "plane"
material = "glow"
scale = 0.8
rotate = [10, 20, 15]
"#;

#[test]
fn an_emissive_only_material_round_trips_exactly() {
    let k_e = [0.2f32, 0.4, 0.6];
    let bytes = k_e.map(|c| (255.0 * c).round() as u8);
    assert_eq!(bytes, [51, 102, 153]);
    // Every case is run before failing, so that a failure says which modes and how far off.
    let mut wrong = Vec::new();
    for mode in MODES {
        for samples in [1, 4] {
            let mut s = scene(GLOWING_PLANE);
            s.shading.interpolation = mode;
            s.image.samples = samples;
            let frame = render_all(&s);
            let (mut interior, mut off, mut worst) = (0, 0, (0.0f32, [0.0f32; 3]));
            for (x, y) in pixels(&frame) {
                if at(&frame, Pass::Mask, x, y)[0] != 1.0 {
                    continue;
                }
                interior += 1;
                let px = common::pixel(&frame, x, y);
                assert_eq!(px, [bytes[0], bytes[1], bytes[2], 255], "{mode:?} {samples}x ({x}, {y}): colour");
                for t in [Pass::Ambient, Pass::Diffuse, Pass::Specular] {
                    assert_eq!(
                        at(&frame, t, x, y),
                        [0.0; 3],
                        "{mode:?} {samples}x ({x}, {y}): {t} is not summed"
                    );
                }
                let emissive = at(&frame, Pass::Emissive, x, y);
                // Gouraud interpolates the per-vertex k_e, and perspective-correct weights in
                // f32 do not sum to exactly 1: a constant comes back within a few ULP (the
                // reference agrees bit for bit: tests/conformance.rs). Per triangle and per
                // pixel it is k_e itself.
                let ulps = if mode == Interpolation::Gouraud { 4.0 } else { 0.0 };
                let near = (0..3).all(|k| (emissive[k] - k_e[k]).abs() <= ulps * f32::EPSILON * k_e[k]);
                if !near {
                    off += 1;
                    let error = (0..3).map(|k| (emissive[k] - k_e[k]).abs()).fold(0.0, f32::max);
                    if error > worst.0 {
                        worst = (error, [emissive[0], emissive[1], emissive[2]]);
                    }
                }
            }
            assert!(interior > 200, "{mode:?} {samples}x: {interior} interior pixels");
            if off > 0 {
                wrong.push(format!(
                    "{mode:?} {samples}x: emissive != k_e in {off} of {interior} interior pixels, worst {:?} (off by {:e})",
                    worst.1, worst.0
                ));
            }
        }
    }
    assert!(wrong.is_empty(), "the emissive pass is not k_e = {k_e:?}:\n{}", wrong.join("\n"));
}

// ---------------------------------------------------------------------------------------
// Asking for passes.

#[test]
fn only_the_passes_asked_for_come_back_and_the_colour_does_not_change() {
    let subset = Passes::named(["specular", "object_id", "color", "normal"]).unwrap();
    for mode in MODES {
        for samples in [1, 4] {
            let mut s = Scene::demo_sized(Some((96, 54)));
            s.shading.interpolation = mode;
            s.image.samples = samples;
            let (color_only, some, all) = with_renderer(|r| {
                let gpu = r.prepare(&s).unwrap();
                let mut draw = |passes| {
                    let options = RenderOptions { format: PixelFormat::Rgba8, read_depth: false, passes };
                    r.draw(&gpu, &s, &options).unwrap()
                };
                (draw(Passes::COLOR), draw(subset), draw(Passes::all()))
            });
            let listed = |f: &Frame| f.passes.iter().map(|p| p.pass).collect::<Vec<_>>();
            assert!(color_only.passes.is_empty(), "{mode:?}: colour only");
            assert_eq!(
                listed(&some),
                [Pass::Normal, Pass::ObjectId, Pass::Specular],
                "{mode:?}: in Pass::ALL order"
            );
            assert!(some.pass(Pass::Depth).is_none() && some.pass(Pass::MaterialId).is_none());
            assert_eq!(listed(&all), Pass::ALL[1..], "{mode:?}: every pass but colour, in order");
            for p in &all.passes {
                assert_eq!((p.width, p.height), (96, 54), "{mode:?}: {}", p.pass);
            }
            // The same draw: the subset's passes are the full set's.
            for p in &some.passes {
                assert!(
                    all.pass(p.pass) == Some(p),
                    "{mode:?} {samples}x: {} differs with more passes",
                    p.pass
                );
            }
            assert!(some.color == color_only.color, "{mode:?} {samples}x: the subset changes the colour");
            assert!(all.color == color_only.color, "{mode:?} {samples}x: all passes change the colour");
        }
    }
}

// ---------------------------------------------------------------------------------------
// Reading back.

#[test]
fn frames_read_in_place_are_the_frames_copied_out() {
    // 37 pixels wide: a row of RGBA8 (148 bytes) or RGBA32 (592) is no multiple of lavapipe's
    // 64-byte row alignment, so its linear images pad their rows and the host packs them; 64
    // wide, they are packed already. The half-transparent background makes the host turn the
    // colour to straight alpha where it lies.
    let copied = vkshade::renderer::RendererDesc { copied_readback: true, ..common::renderer_desc() };
    for (width, height) in [(37, 23), (64, 16)] {
        for samples in [1, 4] {
            let mut s = Scene::demo_sized(Some((width, height)));
            s.image.samples = samples;
            s.image.background = glam::Vec4::new(0.2, 0.1, 0.05, 0.5);
            for format in [PixelFormat::Rgba8, PixelFormat::Rgba32Float] {
                let options = RenderOptions { format, read_depth: samples == 1, passes: Passes::all() };
                let in_place = with_renderer(|r| {
                    if r.adapter().is_lavapipe() {
                        assert!(
                            r.adapter().reads_color_in_place(width, height),
                            "lavapipe draws linear colour"
                        );
                        assert!(r.adapter().reads_passes_in_place(width, height), "and linear passes");
                    }
                    r.render(&s, &options).unwrap()
                });
                let copied = common::with_renderer_from(&copied, |r| r.render(&s, &options).unwrap());
                let what = format!("{width}x{height}, {samples} sample(s), {format:?}");
                assert!(in_place.color == copied.color, "{what}: colour");
                assert_eq!(in_place.depth, copied.depth, "{what}: depth");
                assert_eq!(in_place.passes.len(), Pass::ALL.len() - 1, "{what}");
                for (a, b) in in_place.passes.iter().zip(&copied.passes) {
                    assert!(a == b, "{what}: {}", a.pass);
                }
            }
        }
    }
}

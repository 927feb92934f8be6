//! The camera's unit tests: bit-identity with the formulas of the look-at-only camera, the
//! OpenCV projection against OpenCV's formula, views and orbits that frame the sphere, the
//! TOML round trip, and the spec's rules.

use glam::{Mat4, Vec3, Vec4};

use super::opencv::check_world_to_camera;
use super::views::{Frame, ISO_ELEVATION_DEGREES};
use super::*;

/// The camera before it had poses, copied verbatim: what look-at cameras must still give.
mod old {
    use glam::{Mat4, Vec3, Vec4};

    pub fn view(eye: Vec3, target: Vec3, up: Vec3) -> Mat4 {
        let forward = (target - eye).normalize();
        let right = forward.cross(up).normalize();
        let up = right.cross(forward);
        Mat4::from_cols(
            Vec4::new(right.x, up.x, -forward.x, 0.0),
            Vec4::new(right.y, up.y, -forward.y, 0.0),
            Vec4::new(right.z, up.z, -forward.z, 0.0),
            Vec4::new(-right.dot(eye), -up.dot(eye), forward.dot(eye), 1.0),
        )
    }

    pub fn perspective(fov_y_degrees: f32, n: f32, f: f32, aspect: f32) -> Mat4 {
        let s = 1.0 / (0.5 * fov_y_degrees.to_radians()).tan();
        Mat4::from_cols(
            Vec4::new(s / aspect, 0.0, 0.0, 0.0),
            Vec4::new(0.0, -s, 0.0, 0.0),
            Vec4::new(0.0, 0.0, f / (n - f), -1.0),
            Vec4::new(0.0, 0.0, n * f / (n - f), 0.0),
        )
    }

    pub fn orthographic(height: f32, n: f32, f: f32, aspect: f32) -> Mat4 {
        let width = height * aspect;
        Mat4::from_cols(
            Vec4::new(2.0 / width, 0.0, 0.0, 0.0),
            Vec4::new(0.0, -2.0 / height, 0.0, 0.0),
            Vec4::new(0.0, 0.0, 1.0 / (n - f), 0.0),
            Vec4::new(0.0, 0.0, n / (n - f), 1.0),
        )
    }

    /// `scene::default_lights`' axes: right, up, back.
    pub fn rig(eye: Vec3, target: Vec3, up: Vec3) -> [Vec3; 3] {
        let back = (eye - target).normalize();
        let right = up.cross(back).normalize();
        let up = back.cross(right);
        [right, up, back]
    }

    /// `Camera::framing`: eye, near, far.
    pub fn framing(center: Vec3, radius: f32, aspect: f32) -> (Vec3, f32, f32) {
        let fov_y_degrees: f32 = 30.0;
        let half_y = 0.5 * fov_y_degrees.to_radians();
        let half_x = (half_y.tan() * aspect).atan();
        let half = half_y.min(half_x);
        let radius = if radius > 0.0 { radius } else { 1.0 };
        let distance = 1.1 * radius / half.sin();
        let direction = Vec3::new(0.35, 0.3, 1.0).normalize();
        (
            center + distance * direction,
            (distance - 1.5 * radius).max(distance * 1e-3),
            distance + 1.5 * radius,
        )
    }

    /// The parser's `[camera]` defaults: eye, target, near, far, orthographic height.
    pub fn defaults(
        eye: Option<Vec3>,
        target: Option<Vec3>,
        (center, radius): (Vec3, f32),
        aspect: f32,
    ) -> (Vec3, Vec3, f32, f32, f32) {
        let (framed_eye, _, _) = framing(center, radius, aspect);
        let eye = eye.unwrap_or(framed_eye);
        let target = target.unwrap_or(center);
        let distance = eye.distance(center);
        let near = ((distance - 1.5 * radius).max(1e-3 * distance.max(radius))).max(1e-4);
        let far = (distance + 1.5 * radius).max(near * 2.0);
        (eye, target, near, far, 2.2 * radius.max(1e-3) / aspect.min(1.0))
    }
}

/// A deterministic stream of numbers in [−1, 1).
struct Numbers(u64);

impl Numbers {
    fn next(&mut self) -> f32 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((self.0 >> 40) as f32 / (1u64 << 24) as f32) * 2.0 - 1.0
    }

    fn vec3(&mut self, scale: f32) -> Vec3 {
        Vec3::new(self.next(), self.next(), self.next()) * scale
    }
}

fn bits(m: Mat4) -> [u32; 16] {
    m.to_cols_array().map(f32::to_bits)
}

fn look_at(projection: Projection) -> Camera {
    Camera::look_at(projection, Vec3::new(0.0, 0.0, 5.0), Vec3::ZERO, Vec3::Y, 1.0, 10.0)
}

const PERSPECTIVE: Projection = Projection::Perspective { fov_y_degrees: 60.0 };

#[test]
fn clip_space_is_vulkan() {
    let pinhole = Projection::Pinhole(Intrinsics { fx: 60.0, fy: 60.0, cx: 49.5, cy: 49.5 });
    for p in [PERSPECTIVE, Projection::Orthographic { height: 4.0 }, pinhole] {
        let m = look_at(p).view_proj(100, 100);
        let ndc = |w: Vec3| {
            let c = m * w.extend(1.0);
            c.truncate() / c.w
        };
        assert!(ndc(Vec3::new(0.0, 0.0, 4.0)).z.abs() < 1e-6, "near plane -> z = 0");
        assert!((ndc(Vec3::new(0.0, 0.0, -5.0)).z - 1.0).abs() < 1e-6, "far plane -> z = 1");
        assert!(ndc(Vec3::new(0.0, 1.0, 0.0)).y < 0.0, "world up is towards -y (top row)");
        assert!(ndc(Vec3::new(1.0, 0.0, 0.0)).x > 0.0, "world right is +x");
    }
}

#[test]
fn look_at_is_bit_identical_to_the_old_camera() {
    let mut r = Numbers(7);
    for i in 0..2000 {
        let eye = r.vec3(10.0);
        let target = r.vec3(3.0);
        let up = if i % 3 == 0 { Vec3::Y } else { r.vec3(1.0) };
        if (target - eye).length() < 1e-3 || (target - eye).normalize().cross(up.normalize()).length() < 1e-3
        {
            continue;
        }
        let (n, f) = (0.1 + r.next().abs(), 20.0 + 10.0 * r.next());
        let (width, height) = (1 + (i * 37 % 1900) as u32, 1 + (i * 53 % 1100) as u32);
        let aspect = width as f32 / height as f32;
        let fov = 5.0 + 80.0 * r.next().abs();
        let p = Camera::look_at(Projection::Perspective { fov_y_degrees: fov }, eye, target, up, n, f);
        assert_eq!(bits(p.view()), bits(old::view(eye, target, up)), "view {i}");
        assert_eq!(
            bits(p.projection_matrix(width, height)),
            bits(old::perspective(fov, n, f, aspect)),
            "{i}"
        );
        let o = Camera { projection: Projection::Orthographic { height: fov / 10.0 }, ..p };
        assert_eq!(
            bits(o.projection_matrix(width, height)),
            bits(old::orthographic(fov / 10.0, n, f, aspect))
        );
        assert_eq!(
            p.backward().to_array().map(f32::to_bits),
            (eye - target).normalize().to_array().map(f32::to_bits)
        );
        let rig = p.orientation().to_cols_array().map(f32::to_bits);
        let old_rig: Vec<u32> =
            old::rig(eye, target, up).iter().flat_map(|v| v.to_array()).map(f32::to_bits).collect();
        assert_eq!(rig.as_slice(), old_rig.as_slice(), "the default light rig's axes {i}");
    }
}

#[test]
fn framing_and_the_parsers_defaults_are_bit_identical_to_the_old_ones() {
    let mut r = Numbers(11);
    for i in 0..500 {
        let bounds = (r.vec3(5.0), if i % 50 == 0 { 0.0 } else { 3.0 * r.next().abs() });
        let (width, height) = (1 + (i * 37 % 1900) as u32, 1 + (i * 53 % 1100) as u32);
        let aspect = width as f32 / height as f32;
        let framed = Camera::framing(bounds.0, bounds.1, aspect);
        let (eye, near, far) = old::framing(bounds.0, bounds.1, aspect);
        assert_eq!((framed.eye(), framed.near, framed.far), (eye, near, far));
        let given = (i % 2 == 0).then(|| r.vec3(9.0) + Vec3::splat(10.0));
        let aimed = (i % 3 == 0).then(|| r.vec3(1.0));
        let (eye, target, near, far, ortho_height) = old::defaults(given, aimed, bounds, aspect);
        let spec = CameraSpec {
            eye: given.map(|v| v.to_array()),
            target: aimed.map(|v| v.to_array()),
            ..Default::default()
        };
        let c = spec.resolve(bounds, width, height).unwrap();
        let fov_y_degrees = spec::DEFAULT_FOV_Y;
        assert_eq!(
            c,
            Camera::look_at(Projection::Perspective { fov_y_degrees }, eye, target, Vec3::Y, near, far)
        );
        let spec = CameraSpec { projection: Some(ProjectionKind::Orthographic), ..spec };
        let c = spec.resolve(bounds, width, height).unwrap();
        assert_eq!(c.projection, Projection::Orthographic { height: ortho_height });
        // `up = "+y"` is the default's up, and turns the default eye by nothing.
        let spec = CameraSpec { up: Some(Up::Axis(UpAxis::PlusY)), ..spec };
        assert_eq!(spec.resolve(bounds, width, height).unwrap().eye(), eye);
    }
}

/// Framebuffer coordinates of `p_world` through `camera` on a `w`×`h` viewport.
fn framebuffer(camera: &Camera, p_world: Vec3, w: u32, h: u32) -> (f64, f64, f32) {
    let clip = camera.view_proj(w, h) * p_world.extend(1.0);
    let ndc = clip.truncate() / clip.w;
    (((ndc.x as f64) + 1.0) * 0.5 * w as f64, ((ndc.y as f64) + 1.0) * 0.5 * h as f64, ndc.z)
}

/// OpenCV's pixel of `p_world`, computed in f64: `u = fx·x/z + cx`, `v = fy·y/z + cy`.
fn opencv_pixel(k: &Intrinsics, m: &[[f32; 4]; 3], p: Vec3) -> (f64, f64) {
    let p = [p.x as f64, p.y as f64, p.z as f64, 1.0];
    let [x, y, z] = m.map(|row| (0..4).map(|j| row[j] as f64 * p[j]).sum::<f64>());
    (k.fx as f64 * x / z + k.cx as f64, k.fy as f64 * y / z + k.cy as f64)
}

/// Rows of a rotation about axis `a` by `degrees`, with translation `t`.
fn extrinsics(axis: Vec3, degrees: f32, t: Vec3) -> [[f32; 4]; 3] {
    let r = glam::Mat3::from_axis_angle(axis.normalize(), degrees.to_radians());
    [0, 1, 2].map(|i| {
        let row = r.row(i);
        [row.x, row.y, row.z, t[i]]
    })
}

// Within 0.1 px: f32 rounding of the projection and viewport on images up to 1000 px.
const PIXEL_TOLERANCE: f64 = 0.1;

#[test]
fn a_pinhole_camera_projects_as_opencv_says() {
    let cases = [
        (Intrinsics { fx: 800.0, fy: 800.0, cx: 319.5, cy: 239.5 }, 640, 480),
        (Intrinsics { fx: 900.0, fy: 700.0, cx: 250.25, cy: 300.75 }, 640, 480),
        (Intrinsics { fx: 120.0, fy: 150.0, cx: 10.0, cy: 90.0 }, 160, 120),
    ];
    let mut r = Numbers(3);
    for (k, w, h) in cases {
        let m = extrinsics(Vec3::new(0.3, 1.0, -0.2), 25.0, Vec3::new(0.2, -0.1, 4.0));
        let camera = Camera::from_opencv(k, m, 0.5, 20.0);
        camera.check().unwrap();
        assert_eq!(camera.world_to_camera_opencv(), m, "given extrinsics come back exactly");
        for _ in 0..200 {
            let p = r.vec3(1.5);
            let (u, v) = opencv_pixel(&k, &m, p);
            let (x, y, z) = framebuffer(&camera, p, w, h);
            assert!((x - (u + 0.5)).abs() < PIXEL_TOLERANCE, "{k:?} {p}: x {x} vs u + 0.5 = {}", u + 0.5);
            assert!((y - (v + 0.5)).abs() < PIXEL_TOLERANCE, "{k:?} {p}: y {y} vs v + 0.5 = {}", v + 0.5);
            assert!(z > 0.0 && z < 1.0);
        }
    }
}

#[test]
fn a_perspective_camera_is_the_pinhole_of_its_intrinsics() {
    for (fov, w, h) in [(30.0, 800, 600), (60.0, 160, 120), (45.0, 100, 300), (90.0, 1, 1)] {
        let p = Camera::look_at(
            Projection::Perspective { fov_y_degrees: fov },
            Vec3::new(1.0, 2.0, 5.0),
            Vec3::ZERO,
            Vec3::Y,
            1.0,
            10.0,
        );
        let k = p.intrinsics(w, h).unwrap();
        assert_eq!((k.fx, k.cx, k.cy), (k.fy, 0.5 * w as f32 - 0.5, 0.5 * h as f32 - 0.5));
        let pinhole = Camera { projection: Projection::Pinhole(k), ..p };
        let (a, b) = (p.projection_matrix(w, h), pinhole.projection_matrix(w, h));
        // A few f32 roundings of s = 1/tan(fov/2) and 2·fy/H apart.
        assert!(a.abs_diff_eq(b, 1e-6 * a.x_axis.x.abs().max(1.0)), "{a}\n{b}");
        assert_eq!(pinhole.intrinsics(w, h), Some(k));
    }
    assert_eq!(look_at(Projection::Orthographic { height: 2.0 }).intrinsics(10, 10), None);
}

#[test]
fn extrinsics_and_the_opengl_pose_are_inverses() {
    let flip = Mat4::from_diagonal(Vec4::new(1.0, -1.0, -1.0, 1.0));
    let m = extrinsics(Vec3::new(-0.5, 0.2, 1.0), 130.0, Vec3::new(0.4, 0.3, -2.0));
    let cameras = [
        Camera::look_at(PERSPECTIVE, Vec3::new(3.0, -1.0, 2.0), Vec3::new(0.1, 0.2, 0.3), Vec3::Z, 0.1, 9.0),
        Camera::from_opencv(Intrinsics { fx: 5.0, fy: 6.0, cx: 1.0, cy: 2.0 }, m, 0.1, 9.0),
    ];
    for c in cameras {
        let [r0, r1, r2] = c.world_to_camera_opencv();
        let w2c = Mat4::from_cols_array_2d(&[r0, r1, r2, [0.0, 0.0, 0.0, 1.0]]).transpose();
        let c2w = c.camera_to_world_opengl();
        assert!((w2c * c2w * flip).abs_diff_eq(Mat4::IDENTITY, 1e-5), "{}", w2c * c2w * flip);
        assert!((c.view() * c2w).abs_diff_eq(Mat4::IDENTITY, 1e-5), "the view is the OpenGL pose's inverse");
        assert!((c2w.w_axis.truncate() - c.eye()).length() < 1e-6);
        assert!((c2w.z_axis.truncate() - c.backward()).length() < 1e-6);
    }
}

#[test]
fn rotations_are_checked() {
    let good = extrinsics(Vec3::new(1.0, 2.0, 3.0), 40.0, Vec3::ONE);
    check_world_to_camera(good).unwrap();
    let mut nearly = good;
    nearly[0][0] += 2e-5;
    check_world_to_camera(nearly).unwrap();
    let mut sheared = good;
    sheared[0][1] += 1e-3;
    assert!(check_world_to_camera(sheared).unwrap_err().to_string().contains("not orthonormal"));
    let mut mirrored = good;
    mirrored[2] = mirrored[2].map(|v| -v);
    assert!(check_world_to_camera(mirrored).unwrap_err().to_string().contains("reflection"));
    let mut nan = good;
    nan[1][3] = f32::NAN;
    assert!(check_world_to_camera(nan).unwrap_err().to_string().contains("finite"));
}

#[test]
fn bad_geometry_names_the_key() {
    let mut c = look_at(PERSPECTIVE);
    c.pose = Pose::LookAt { eye: Vec3::ONE, target: Vec3::ONE, up: Vec3::Y };
    assert_eq!(c.check().unwrap_err().key(), "eye");
    c.pose = Pose::LookAt { eye: Vec3::Z, target: Vec3::ZERO, up: Vec3::Z };
    assert_eq!(c.check().unwrap_err().key(), "up");
    c.pose = Pose::LookAt { eye: Vec3::Z, target: Vec3::ZERO, up: Vec3::Y };
    c.far = 0.5;
    assert_eq!(c.check().unwrap_err().key(), "far");
    let k = Intrinsics { fx: 100.0, fy: 0.0, cx: 1.0, cy: 1.0 };
    let c = Camera::from_opencv(k, extrinsics(Vec3::X, 10.0, Vec3::Z), 1.0, 2.0);
    assert_eq!(c.check().unwrap_err().key(), "intrinsics.fy");
}

#[test]
fn framing_sees_the_whole_sphere() {
    for aspect in [0.5, 1.0, 2.0] {
        let c = Camera::framing(Vec3::new(1.0, 2.0, 3.0), 2.0, aspect);
        let (w, h) = ((100.0 * aspect) as u32, 100);
        assert_sees_sphere(&c, (Vec3::new(1.0, 2.0, 3.0), 2.0), w, h, &format!("{aspect}"));
    }
}

/// Asserts that every point of the sphere `bounds` is inside `camera`'s frustum.
fn assert_sees_sphere(camera: &Camera, (center, radius): (Vec3, f32), w: u32, h: u32, what: &str) {
    let m = camera.view_proj(w, h);
    let mut r = Numbers(5);
    let axes = [Vec3::X, Vec3::Y, Vec3::Z, -Vec3::X, -Vec3::Y, -Vec3::Z];
    let directions = axes.into_iter().chain((0..200).map(|_| r.vec3(1.0).normalize_or(Vec3::X)));
    for d in directions {
        let clip = m * (center + radius * d).extend(1.0);
        let ndc = clip.truncate() / clip.w;
        assert!(ndc.x.abs() < 1.0 && ndc.y.abs() < 1.0, "{what}: {d} at {ndc}");
        assert!(ndc.z > 0.0 && ndc.z < 1.0, "{what}: {d} at depth {}", ndc.z);
    }
}

const BOUNDS: (Vec3, f32) = (Vec3::new(1.0, -2.0, 0.5), 1.7);

fn resolve(spec: &CameraSpec, w: u32, h: u32) -> Camera {
    spec.resolve(BOUNDS, w, h).unwrap_or_else(|e| panic!("{spec:?}: {e:?}"))
}

#[test]
fn named_views_and_orbits_see_the_whole_sphere() {
    let k = Intrinsics { fx: 150.0, fy: 190.0, cx: 60.0, cy: 70.0 };
    let projections: [(Option<f32>, Option<Intrinsics>, Option<ProjectionKind>); 4] = [
        (None, None, None),
        (Some(70.0), None, None),
        (None, Some(k), None),
        (None, None, Some(ProjectionKind::Orthographic)),
    ];
    for (fov_y, intrinsics, projection) in projections {
        for (w, h) in [(160, 120), (90, 200)] {
            for axis in UpAxis::ALL {
                let base = CameraSpec {
                    fov_y,
                    intrinsics,
                    projection,
                    up: Some(Up::Axis(axis)),
                    ..Default::default()
                };
                for view in View::ALL {
                    let spec = CameraSpec { view: Some(view), ..base.clone() };
                    assert_sees_sphere(&resolve(&spec, w, h), BOUNDS, w, h, &format!("{spec:?}"));
                }
                for azimuth in [0.0, 30.0, 135.0, -100.0, 400.0] {
                    for elevation in [-90.0, -45.0, 0.0, 20.0, 89.0, 90.0] {
                        let spec =
                            CameraSpec { azimuth: Some(azimuth), elevation: Some(elevation), ..base.clone() };
                        assert_sees_sphere(&resolve(&spec, w, h), BOUNDS, w, h, &format!("{spec:?}"));
                    }
                }
                assert_sees_sphere(&resolve(&base, w, h), BOUNDS, w, h, &format!("the default {axis}"));
            }
        }
    }
}

/// The direction from the sphere's centre to the eye, and the camera's right and up.
fn seen_from(spec: CameraSpec) -> (Vec3, Vec3, Vec3) {
    let c = resolve(&spec, 160, 120);
    let o = c.orientation();
    ((c.eye() - BOUNDS.0).normalize(), o.x_axis, o.y_axis)
}

fn assert_near(a: Vec3, b: Vec3, what: &str) {
    assert!((a - b).length() < 1e-6, "{what}: {a} vs {b}");
}

#[test]
fn views_look_from_where_the_table_says() {
    let view = |view: View, axis: UpAxis| CameraSpec {
        view: Some(view),
        up: Some(Up::Axis(axis)),
        ..Default::default()
    };
    let seen = |v: View, axis: UpAxis, (towards_eye, right, up): (Vec3, Vec3, Vec3)| {
        let (t, r, u) = seen_from(view(v, axis));
        let what = format!("{v} with {axis} up");
        assert_near(t, towards_eye, &what);
        assert_near(r, right, &what);
        assert_near(u, up, &what);
    };
    // +y up: front from +z, right from +x, top from +y with −z up the image.
    let (x, y, z) = (Vec3::X, Vec3::Y, Vec3::Z);
    seen(View::Front, UpAxis::PlusY, (z, x, y));
    seen(View::Right, UpAxis::PlusY, (x, -z, y));
    seen(View::Back, UpAxis::PlusY, (-z, -x, y));
    seen(View::Left, UpAxis::PlusY, (-x, z, y));
    seen(View::Top, UpAxis::PlusY, (y, x, -z));
    seen(View::Bottom, UpAxis::PlusY, (-y, x, z));
    // +z up (CAD): front from −y, top from +z with +y up the image, right stays +x.
    seen(View::Front, UpAxis::PlusZ, (-y, x, z));
    seen(View::Right, UpAxis::PlusZ, (x, y, z));
    seen(View::Top, UpAxis::PlusZ, (z, x, y));
    seen(View::Bottom, UpAxis::PlusZ, (-z, x, -y));
    // −y up (OpenCV-style worlds): front from −z, x still right.
    seen(View::Front, UpAxis::MinusY, (-z, x, -y));
    for axis in UpAxis::ALL {
        let Frame { right, up, front } = axis.frame();
        assert_eq!(right.cross(up), front, "{axis}: right-handed");
        let (towards_eye, image_right, image_up) = seen_from(view(View::Iso, axis));
        assert_near(towards_eye, (right + up + front).normalize(), "iso");
        assert_near(towards_eye, View::Iso.orbit().pose(&axis.frame()).0, "iso is its orbit point");
        assert!(image_up.dot(up) > 0.8 && image_right.dot(right - front) > 1.0, "{axis}: iso is upright");
        for v in View::ALL {
            let (towards_eye, image_right, image_up) = seen_from(view(v, axis));
            let orbit = v.orbit();
            let spec = CameraSpec {
                azimuth: Some(orbit.azimuth_degrees),
                elevation: Some(orbit.elevation_degrees),
                up: Some(Up::Axis(axis)),
                ..Default::default()
            };
            if v != View::Iso {
                assert_eq!(
                    resolve(&view(v, axis), 160, 120),
                    resolve(&spec, 160, 120),
                    "{v} is its orbit point"
                );
            }
            let (o_eye, o_right, o_up) = seen_from(spec);
            assert_near(towards_eye, o_eye, "the view is its orbit point");
            assert_near(image_right, o_right, "same image right");
            assert_near(image_up, o_up, "same image up");
        }
    }
    let q = 45f32.to_radians();
    assert!((ISO_ELEVATION_DEGREES.to_radians().tan() - q.sin()).abs() < 1e-6, "atan(1/√2)");
}

#[test]
fn orbits_turn_counter_clockwise_about_up_and_scale_with_distance() {
    let orbit = |azimuth: f32, elevation: f32, distance: Option<f32>| CameraSpec {
        azimuth: Some(azimuth),
        elevation: Some(elevation),
        distance,
        up: Some(Up::Axis(UpAxis::PlusZ)),
        ..Default::default()
    };
    // z up: azimuth 90 is the right (+x), a further 90 the back (+y): counter-clockwise from +z.
    assert_near(seen_from(orbit(90.0, 0.0, None)).0, Vec3::X, "azimuth 90");
    assert_near(seen_from(orbit(180.0, 0.0, None)).0, Vec3::Y, "azimuth 180");
    let (d, _, up) = seen_from(orbit(30.0, 20.0, None));
    assert!(d.z > 0.0 && (d.z - 20f32.to_radians().sin()).abs() < 1e-6 && up.z > 0.0);
    let eye = |s: CameraSpec| resolve(&s, 160, 120).eye();
    let (near, far) = (eye(orbit(30.0, 20.0, None)), eye(orbit(30.0, 20.0, Some(1.5))));
    assert!(((far - BOUNDS.0).length() / (near - BOUNDS.0).length() - 1.5).abs() < 1e-5);
}

#[test]
fn the_toml_block_gives_the_same_camera_back() {
    #[derive(serde::Deserialize)]
    struct Doc {
        camera: CameraSpec,
    }
    let k = Intrinsics { fx: 812.3, fy: 799.01, cx: 333.3, cy: 201.7 };
    let mut r = Numbers(17);
    let mut cameras = vec![
        Camera::framing(Vec3::new(0.1, 0.2, 0.3), 0.7, 1.3),
        Camera::from_opencv(
            k,
            extrinsics(Vec3::new(1.0, 2.0, -3.0), 77.7, Vec3::new(0.1, -0.3, 5.5)),
            0.01,
            1e5,
        ),
        Camera {
            projection: Projection::Orthographic { height: 3.3 },
            ..Camera::from_opencv(k, extrinsics(Vec3::Y, 1e-3, Vec3::new(-0.0, 1e-8, 7.0)), 1e-7, 3e9)
        },
    ];
    for view in View::ALL {
        let spec = CameraSpec { view: Some(view), up: Some(Up::Axis(UpAxis::MinusX)), ..Default::default() };
        cameras.push(resolve(&spec, 640, 480));
    }
    for i in 0..100 {
        let projection = if i % 2 == 0 {
            Projection::Perspective { fov_y_degrees: 1.0 + 100.0 * r.next().abs() }
        } else {
            Projection::Orthographic { height: 1e-3 + r.next().abs() }
        };
        cameras.push(Camera::look_at(projection, r.vec3(100.0), r.vec3(1e-3), r.vec3(1.0), 1e-3, 1e3));
    }
    for camera in cameras {
        let text = camera.to_toml();
        let doc: Doc = toml::from_str(&text).unwrap_or_else(|e| panic!("{e}\n{text}"));
        let back = doc.camera.resolve((Vec3::splat(9.0), 100.0), 640, 480).unwrap();
        assert_eq!(back, camera, "{text}");
        assert_eq!(bits(back.view_proj(640, 480)), bits(camera.view_proj(640, 480)));
    }
}

#[test]
fn numbers_print_so_that_they_read_back_exactly() {
    let mut r = Numbers(23);
    let specials = [0.0, -0.0, 1.0, 0.35, 1e-7, 3e38, f32::MIN_POSITIVE, 1.0e-45, 16777217.0, 0.1 + 0.2];
    let randoms = (0..20000).map(|i| r.next() * 10f32.powi(i % 40 - 20));
    for x in specials.into_iter().chain(randoms) {
        let text = format!("x = {}", print::number(x));
        let v: toml::Table = toml::from_str(&text).unwrap();
        let read = v["x"].as_float().unwrap() as f32;
        assert_eq!(read.to_bits(), x.to_bits(), "{text}");
    }
    assert_eq!(print::number(0.35), "0.35");
    assert_eq!(print::number(2.0), "2.0");
}

#[test]
fn the_opencv_text_states_k_or_its_absence() {
    let c = look_at(Projection::Perspective { fov_y_degrees: 90.0 });
    let text = c.opencv_text(200, 100);
    assert!(
        text.starts_with("K = [[50.0, 0.0, 99.5], [0.0, 50.0, 49.5], [0.0, 0.0, 1.0]]\n[R|t] = [[1.0, "),
        "{text}"
    );
    let text = look_at(Projection::Orthographic { height: 2.0 }).opencv_text(200, 100);
    assert!(text.contains("no pinhole intrinsics") && text.contains("[R|t]"), "{text}");
}

#[test]
fn an_overlay_that_places_the_camera_drops_the_bases_other_placements() {
    let file = CameraSpec {
        eye: Some([1.0, 2.0, 3.0]),
        target: Some([0.0, 0.5, 0.0]),
        up: Some(Up::Vector([0.0, 0.0, 1.0])),
        fov_y: Some(40.0),
        near: Some(0.5),
        far: Some(9.0),
        ..Default::default()
    };
    let view = CameraSpec { view: Some(View::Iso), up: Some(Up::Axis(UpAxis::PlusZ)), ..Default::default() };
    let merged = view.over(&file);
    assert_eq!(merged, CameraSpec { fov_y: Some(40.0), ..view.clone() }, "look-at keys, near, far dropped");
    let view_only = CameraSpec { view: Some(View::Top), ..Default::default() };
    assert_eq!(view_only.over(&file).up, None, "an up vector does not carry into a view");
    // An orbit angle over an orbit keeps the other angle and the distance.
    let orbit = CameraSpec {
        elevation: Some(20.0),
        distance: Some(2.0),
        up: Some(Up::Axis(UpAxis::PlusZ)),
        ..Default::default()
    };
    let azimuth = CameraSpec { azimuth: Some(30.0), ..Default::default() };
    assert_eq!(azimuth.over(&orbit), CameraSpec { azimuth: Some(30.0), ..orbit.clone() });
    // A view over an orbit drops its angles, keeps its distance and up axis.
    assert_eq!(
        view_only.over(&orbit),
        CameraSpec { view: Some(View::Top), elevation: None, ..orbit.clone() }
    );
    // An eye over a view drops the view and distance, keeps the axis (a look-at up).
    let eye = CameraSpec { eye: Some([0.0, 0.0, 9.0]), ..Default::default() };
    let over_view = eye.over(&merged);
    assert_eq!(
        (over_view.view, over_view.distance, over_view.up),
        (None, None, Some(Up::Axis(UpAxis::PlusZ)))
    );
    // Extrinsics drop every other placement key and up.
    let m = extrinsics(Vec3::X, 5.0, Vec3::Z);
    let w2c = CameraSpec { world_to_camera: Some(m), ..Default::default() };
    assert_eq!(w2c.over(&orbit), CameraSpec { world_to_camera: Some(m), ..Default::default() });
    // Keys that do not place the camera keep the base's placement, near and far.
    let near = CameraSpec { near: Some(0.1), distance: Some(3.0), ..Default::default() };
    assert_eq!(near.over(&orbit).elevation, Some(20.0));
    assert_eq!(CameraSpec { fov_y: Some(10.0), ..Default::default() }.over(&file).near, Some(0.5));
    for spec in [merged, over_view, azimuth.over(&orbit), view_only.over(&file)] {
        spec.resolve(BOUNDS, 100, 100).unwrap();
    }
}

#[test]
fn an_overlay_that_chooses_a_projection_drops_the_bases_others() {
    let k = Intrinsics { fx: 100.0, fy: 110.0, cx: 50.0, cy: 40.0 };
    let ortho = CameraSpec {
        projection: Some(ProjectionKind::Orthographic),
        height: Some(3.0),
        ..Default::default()
    };
    let pinhole = CameraSpec { intrinsics: Some(k), ..Default::default() };
    let fov = CameraSpec { fov_y: Some(50.0), ..Default::default() };
    assert_eq!(pinhole.over(&ortho), pinhole);
    assert_eq!(fov.over(&pinhole), fov);
    assert_eq!(ortho.over(&fov), ortho);
    assert_eq!(pinhole.over(&fov), pinhole);
    let height = CameraSpec { height: Some(5.0), ..Default::default() };
    assert_eq!(height.over(&ortho).height, Some(5.0));
    assert_eq!(height.over(&ortho).projection, Some(ProjectionKind::Orthographic));
    for spec in [pinhole.over(&ortho), fov.over(&pinhole), ortho.over(&fov), height.over(&ortho)] {
        spec.resolve(BOUNDS, 100, 100).unwrap();
    }
}

#[test]
fn bad_specs_name_the_key() {
    let k = Intrinsics { fx: 100.0, fy: 110.0, cx: 50.0, cy: 40.0 };
    let m = extrinsics(Vec3::X, 5.0, Vec3::Z);
    let mut sheared = m;
    sheared[0][1] = 0.3;
    let none = CameraSpec::default;
    let cases = [
        (CameraSpec { intrinsics: Some(Intrinsics { fx: 0.0, ..k }), ..none() }, "intrinsics.fx", "> 0"),
        (
            CameraSpec { intrinsics: Some(Intrinsics { cy: f32::NAN, ..k }), ..none() },
            "intrinsics.cy",
            "finite",
        ),
        (CameraSpec { intrinsics: Some(k), fov_y: Some(30.0), ..none() }, "fov_y", "intrinsics"),
        (
            CameraSpec { intrinsics: Some(k), projection: Some(ProjectionKind::Orthographic), ..none() },
            "intrinsics",
            "orthographic",
        ),
        (CameraSpec { world_to_camera: Some(sheared), ..none() }, "world_to_camera", "orthonormal"),
        (CameraSpec { world_to_camera: Some(m), eye: Some([0.0; 3]), ..none() }, "world_to_camera", "`eye`"),
        (
            CameraSpec { world_to_camera: Some(m), up: Some(Up::Axis(UpAxis::PlusZ)), ..none() },
            "up",
            "orientation",
        ),
        (CameraSpec { view: Some(View::Top), eye: Some([0.0; 3]), ..none() }, "view", "`eye`"),
        (CameraSpec { view: Some(View::Top), azimuth: Some(3.0), ..none() }, "azimuth", "`view`"),
        (CameraSpec { view: Some(View::Top), up: Some(Up::Vector([0.0, 0.0, 1.0])), ..none() }, "up", "axis"),
        (CameraSpec { elevation: Some(90.5), ..none() }, "elevation", "-90..=90"),
        (CameraSpec { azimuth: Some(f32::INFINITY), ..none() }, "azimuth", "finite"),
        (CameraSpec { view: Some(View::Iso), distance: Some(0.0), ..none() }, "distance", "positive"),
        (CameraSpec { eye: Some([5.0; 3]), distance: Some(2.0), ..none() }, "distance", "eye is given"),
        (CameraSpec { view: Some(View::Iso), fov_y: Some(180.0), ..none() }, "fov_y", "(0, 180)"),
        (CameraSpec { view: Some(View::Iso), near: Some(5.0), far: Some(4.0), ..none() }, "far", "beyond"),
    ];
    for (spec, key, needle) in cases {
        let e = spec.resolve(BOUNDS, 100, 100).unwrap_err();
        let (k, message) = (e.key(), e.to_string());
        assert_eq!(k, key, "{spec:?}: {message}");
        assert!(message.contains(needle), "{spec:?}: `{needle}` missing from {message}");
    }
}

#[test]
fn a_spec_deserialises_with_errors_that_name_the_key() {
    let spec: CameraSpec = toml::from_str("up = \"+z\"\nview = \"iso\"\ndistance = 2").unwrap();
    assert_eq!(
        (spec.up, spec.view, spec.distance),
        (Some(Up::Axis(UpAxis::PlusZ)), Some(View::Iso), Some(2.0))
    );
    let spec: CameraSpec = toml::from_str("up = [0, 0, 1]").unwrap();
    assert_eq!(spec.up, Some(Up::Vector([0.0, 0.0, 1.0])));
    #[derive(serde::Deserialize)]
    #[allow(dead_code)]
    struct Views {
        cameras: Vec<CameraSpec>,
    }
    let list = "cameras = [{ eye = [1, 2, 3] }, { intrinsics = { fx = 1, fy = 2, cx = 3, cy = 4 }, \
                world_to_camera = [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 5]] }, { azimuth = 30 }]";
    assert_eq!(toml::from_str::<Views>(list).unwrap().cameras.len(), 3);
    for (text, needle) in [
        ("view = \"sideways\"", "unknown view `sideways`"),
        ("up = \"up\"", "unknown up axis `up`"),
        ("up = [0, 1]", "up as a vector"),
        ("world_to_camera = [[1, 0, 0, 0], [0, 1, 0, 0]]", "world_to_camera as 3 rows of 4"),
        ("world_to_camera = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]", "world_to_camera as 3 rows of 4"),
        ("intrinsics = { fx = 1, fy = 2, cx = 3 }", "cy"),
    ] {
        let e = toml::from_str::<CameraSpec>(text).unwrap_err();
        assert!(e.message().contains(needle), "{text}: `{needle}` missing from {}", e.message());
    }
}

#[test]
fn a_camera_to_world_matrix_gives_back_the_look_at_camera_it_came_from() {
    for spec in [
        CameraSpec { azimuth: Some(37.0), elevation: Some(21.0), ..CameraSpec::default() },
        CameraSpec { view: Some(View::Iso), up: Some(Up::Axis(UpAxis::PlusZ)), ..CameraSpec::default() },
        CameraSpec { eye: Some([1.5, -2.0, 3.25]), target: Some([0.1, 0.2, 0.3]), ..CameraSpec::default() },
    ] {
        let camera = resolve(&spec, 64, 48);
        let rows = camera.camera_to_world_opengl().transpose().to_cols_array_2d();
        let again = CameraSpec { camera_to_world: Some(rows), fov_y: Some(30.0), ..CameraSpec::default() };
        let again = resolve(&again, 64, 48);
        assert_eq!(bits(again.view()), bits(camera.view()), "{spec:?}");
        assert_eq!(again.eye().to_array().map(f32::to_bits), camera.eye().to_array().map(f32::to_bits));
        assert_eq!(
            again.backward().to_array().map(f32::to_bits),
            camera.backward().to_array().map(f32::to_bits)
        );
        assert_eq!(again.orientation(), camera.orientation(), "so the default light rig is the same");
        assert_eq!(bits(again.view_proj(64, 48)), bits(camera.view_proj(64, 48)));
        let printed: CameraSpec = toml::from_str(&again.to_toml().replace("[camera]\n", "")).unwrap();
        assert_eq!(bits(resolve(&printed, 64, 48).view()), bits(again.view()), "printed and read back");
    }
    let mut rows = look_at(Projection::Perspective { fov_y_degrees: 40.0 })
        .camera_to_world_opengl()
        .transpose()
        .to_cols_array_2d();
    let spec = |rows| CameraSpec { camera_to_world: Some(rows), ..CameraSpec::default() };
    rows[3] = [0.0, 0.0, 1.0, 1.0];
    assert!(spec(rows).resolve((Vec3::ZERO, 1.0), 8, 8).unwrap_err().to_string().contains("last row"));
    rows[3] = [0.0, 0.0, 0.0, 1.0];
    rows[0][0] *= 1.5;
    let e = spec(rows).resolve((Vec3::ZERO, 1.0), 8, 8).unwrap_err();
    let (key, message) = (e.key(), e.to_string());
    assert_eq!(key, "camera_to_world");
    assert!(message.contains("orthonormal"), "{message}");
    let conflict = CameraSpec { eye: Some([0.0, 0.0, 5.0]), ..spec(rows) };
    assert!(conflict.resolve((Vec3::ZERO, 1.0), 8, 8).is_err());
}

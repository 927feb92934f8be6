//! Analytic tests: the centre pixel of a camera-facing triangle, computed by hand from the
//! equation (an f64 implementation written here, independent of `src/shading/mod.rs`), against
//! the Vulkan output in every interpolation mode, with `color = "linear"`, within 1/255.
//!
//! The triangle (tests/data/obj/big_triangle.obj) has its centroid at the origin and normal
//! +z, and covers most of the view. The tested pixel looks at a point `p` found by casting
//! its centre's ray onto z = 0. The expected value is: faceted — lit at the centroid; Phong —
//! lit at `p`; Gouraud — the (clamped) vertex colours weighted by `p`'s barycentrics, which is
//! what perspective-correct interpolation reproduces. The camera does not look at the centroid
//! and the pixel is off-centre, so a local and an infinite viewer differ in every mode.

mod common;

type V = [f64; 3];

fn sub(a: V, b: V) -> V {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn add(a: V, b: V) -> V {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
fn scale(a: V, s: f64) -> V {
    [a[0] * s, a[1] * s, a[2] * s]
}
fn mul(a: V, b: V) -> V {
    [a[0] * b[0], a[1] * b[1], a[2] * b[2]]
}
fn dot(a: V, b: V) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn unit(a: V) -> V {
    scale(a, 1.0 / dot(a, a).sqrt())
}

const VERTICES: [V; 3] = [[-3.0, -3.0, 0.0], [3.0, -3.0, 0.0], [0.0, 6.0, 0.0]];
const EYE: V = [0.0, 0.0, 4.0];
const TARGET: V = [0.8, 0.6, 0.0];
const FOV_Y: f64 = 40.0;
const SIZE: u32 = 33;
/// The tested pixel: upper left of centre, well inside the triangle.
const PIXEL: (u32, u32) = (9, 8);
const N: V = [0.0, 0.0, 1.0];

#[derive(Clone, Copy)]
enum Kind {
    Directional { direction: V },
    Point { position: V, attenuation: V },
    Spot { position: V, direction: V, attenuation: V, cutoff_degrees: f64, exponent: f64 },
}

#[derive(Clone, Copy)]
struct Light {
    kind: Kind,
    ambient: V,
    diffuse: V,
    specular: V,
}

#[derive(Clone)]
struct Case {
    name: &'static str,
    terms: &'static [&'static str],
    phong_specular: bool,
    infinite_viewer: bool,
    global_ambient: V,
    lights: Vec<Light>,
    emissive: V,
    k_a: V,
    k_d: V,
    k_s: V,
    n_s: f64,
}

impl Case {
    fn has(&self, term: &str) -> bool {
        self.terms.contains(&term)
    }

    /// The equation, term by term, in f64.
    fn shade(&self, p: V) -> V {
        let v = if self.infinite_viewer { unit(sub(EYE, TARGET)) } else { unit(sub(EYE, p)) };
        let mut color = [0.0; 3];
        if self.has("emissive") {
            color = add(color, self.emissive);
        }
        if self.has("ambient") {
            color = add(color, mul(self.k_a, self.global_ambient));
        }
        for light in &self.lights {
            let (l, f_att, f_spot) = match light.kind {
                Kind::Directional { direction } => (scale(unit(direction), -1.0), 1.0, 1.0),
                Kind::Point { position, attenuation: k } => {
                    let d = dot(sub(position, p), sub(position, p)).sqrt();
                    (unit(sub(position, p)), 1.0 / (k[0] + k[1] * d + k[2] * d * d), 1.0)
                }
                Kind::Spot { position, direction, attenuation: k, cutoff_degrees, exponent } => {
                    let d = dot(sub(position, p), sub(position, p)).sqrt();
                    let l = unit(sub(position, p));
                    let cos = -dot(l, unit(direction));
                    let spot = if cos >= cutoff_degrees.to_radians().cos() {
                        cos.max(0.0).powf(exponent)
                    } else {
                        0.0
                    };
                    (l, 1.0 / (k[0] + k[1] * d + k[2] * d * d), spot)
                }
            };
            let n_dot_l = dot(N, l);
            let b = if n_dot_l > 0.0 { 1.0 } else { 0.0 };
            let s = if self.phong_specular {
                let r = sub(scale(N, 2.0 * n_dot_l), l);
                dot(v, r).max(0.0)
            } else {
                dot(N, unit(add(l, v))).max(0.0)
            };
            let s = if self.n_s == 0.0 { 1.0 } else { s.powf(self.n_s) };
            let mut bracket = [0.0; 3];
            if self.has("ambient") {
                bracket = add(bracket, mul(self.k_a, light.ambient));
            }
            if self.has("diffuse") {
                bracket = add(bracket, scale(mul(self.k_d, light.diffuse), b * n_dot_l));
            }
            if self.has("specular") {
                bracket = add(bracket, scale(mul(self.k_s, light.specular), b * s));
            }
            color = add(color, scale(bracket, f_att * f_spot));
        }
        color.map(|c| c.clamp(0.0, 1.0))
    }

    fn expected(&self, mode: &str) -> V {
        let p = pixel_point();
        match mode {
            "faceted" => self.shade([0.0; 3]), // the centroid
            "gouraud" => {
                let w = barycentrics(p);
                let c: Vec<V> = VERTICES.iter().map(|&v| self.shade(v)).collect();
                add(add(scale(c[0], w[0]), scale(c[1], w[1])), scale(c[2], w[2]))
            }
            _ => self.shade(p),
        }
    }

    fn toml(&self, mode: &str) -> String {
        let v = |a: V| format!("[{}, {}, {}]", a[0], a[1], a[2]);
        let terms: Vec<String> = self.terms.iter().map(|t| format!("\"{t}\"")).collect();
        let mut s = String::new();
        if self.lights.is_empty() {
            s.push_str("lights = []\n");
        }
        s.push_str(&format!(
            "[image]\nwidth = {SIZE}\nheight = {SIZE}\ncolor = \"linear\"\nbackground = [0, 0, 0, 1]\n\
             [camera]\neye = {}\ntarget = {}\nfov_y = {FOV_Y}\nnear = 0.5\nfar = 10\n\
             [shading]\ninterpolation = \"{mode}\"\nspecular = \"{}\"\nviewer = \"{}\"\nterms = [{}]\n\
             [ambient]\nintensity = {}\n",
            v(EYE),
            v(TARGET),
            if self.phong_specular { "phong" } else { "blinn-phong" },
            if self.infinite_viewer { "infinite" } else { "local" },
            terms.join(", "),
            v(self.global_ambient),
        ));
        s.push_str(&format!(
            "[materials.m]\nemissive = {}\nambient = {}\ndiffuse = {}\nspecular = {}\nshininess = {}\n\
             [[objects]]\nmesh = \"big_triangle.obj\"\nmaterial = \"m\"\n",
            v(self.emissive),
            v(self.k_a),
            v(self.k_d),
            v(self.k_s),
            self.n_s
        ));
        for l in &self.lights {
            s.push_str("[[lights]]\n");
            match l.kind {
                Kind::Directional { direction } => s.push_str(&format!("kind = \"directional\"\ndirection = {}\n", v(direction))),
                Kind::Point { position, attenuation } => s.push_str(&format!(
                    "kind = \"point\"\nposition = {}\nattenuation = {}\n",
                    v(position),
                    v(attenuation)
                )),
                Kind::Spot { position, direction, attenuation, cutoff_degrees, exponent } => s.push_str(&format!(
                    "kind = \"spot\"\nposition = {}\ndirection = {}\nattenuation = {}\ncutoff = {cutoff_degrees}\nexponent = {exponent}\n",
                    v(position),
                    v(direction),
                    v(attenuation)
                )),
            }
            s.push_str(&format!(
                "ambient = {}\ndiffuse = {}\nspecular = {}\n",
                v(l.ambient),
                v(l.diffuse),
                v(l.specular)
            ));
        }
        s
    }
}

fn cross(a: V, b: V) -> V {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

/// Where the centre of `PIXEL` looks on the plane z = 0 (y down in the image).
fn pixel_point() -> V {
    let forward = unit(sub(TARGET, EYE));
    let right = unit(cross(forward, [0.0, 1.0, 0.0]));
    let up = cross(right, forward);
    let t = (FOV_Y / 2.0).to_radians().tan();
    let ndc = |i: u32| 2.0 * (f64::from(i) + 0.5) / f64::from(SIZE) - 1.0;
    let dir = add(forward, add(scale(right, ndc(PIXEL.0) * t), scale(up, -ndc(PIXEL.1) * t)));
    add(EYE, scale(dir, -EYE[2] / dir[2]))
}

/// Barycentric coordinates of `p` (on z = 0) in the triangle.
fn barycentrics(p: V) -> V {
    let [a, b, c] = VERTICES;
    let area = |p: V, q: V, r: V| cross(sub(q, p), sub(r, p))[2];
    let total = area(a, b, c);
    [area(p, b, c) / total, area(a, p, c) / total, area(a, b, p) / total]
}

const ALL: &[&str] = &["emissive", "ambient", "diffuse", "specular"];

/// Material and light numbers chosen so every channel differs and the sum stays below 1.
fn base(name: &'static str, terms: &'static [&'static str], lights: Vec<Light>) -> Case {
    Case {
        name,
        terms,
        phong_specular: false,
        infinite_viewer: false,
        global_ambient: [0.5, 0.4, 0.3],
        lights,
        emissive: [0.05, 0.1, 0.02],
        k_a: [0.2, 0.15, 0.1],
        k_d: [0.4, 0.3, 0.5],
        k_s: [0.3, 0.25, 0.2],
        n_s: 8.0,
    }
}

fn directional(direction: V) -> Light {
    Light {
        kind: Kind::Directional { direction },
        ambient: [0.1, 0.2, 0.3],
        diffuse: [0.9, 0.8, 0.7],
        specular: [0.6, 0.7, 0.8],
    }
}

fn cases() -> Vec<Case> {
    let oblique = directional([-1.0, -0.5, -1.0]);
    let point = Light {
        kind: Kind::Point { position: [1.0, 0.5, 2.0], attenuation: [0.5, 0.3, 0.2] },
        ambient: [0.2; 3],
        diffuse: [1.5, 1.2, 1.0],
        specular: [1.0; 3],
    };
    let spot = |direction: V| Light {
        kind: Kind::Spot {
            position: [0.0, 0.0, 2.0],
            direction,
            attenuation: [1.0, 0.0, 0.0],
            cutoff_degrees: 30.0,
            exponent: 4.0,
        },
        ambient: [0.3; 3],
        diffuse: [0.8; 3],
        specular: [0.5; 3],
    };
    // Aimed 20° off the line to the pixel's point: inside a 30° cone; 40° off: outside.
    let aim = unit(sub(pixel_point(), [0.0, 0.0, 2.0]));
    let perpendicular = unit(cross(aim, [0.0, 0.0, 1.0]));
    let tilt = |deg: f64| add(aim, scale(perpendicular, deg.to_radians().tan()));
    let mut cases = vec![
        base("emissive alone", &["emissive"], vec![oblique]),
        base("ambient alone", &["ambient"], vec![oblique]),
        base("diffuse alone", &["diffuse"], vec![oblique]),
        base("specular alone", &["specular"], vec![oblique]),
        base("all terms", ALL, vec![oblique]),
        base("point light at a known distance", ALL, vec![point]),
        base("spot, inside the cone", ALL, vec![spot(tilt(20.0))]),
        base("spot, outside the cone", ALL, vec![spot(tilt(40.0))]),
        base("per-light ambient only", &["ambient"], vec![point, oblique]),
        base("light behind the surface", ALL, vec![directional([0.3, 0.2, 1.0])]),
        base("no lights", ALL, vec![]),
    ];
    let mut phong = base("phong specular", &["specular", "diffuse"], vec![oblique]);
    phong.phong_specular = true;
    let mut n0 = base("n_s = 0", &["specular"], vec![oblique]);
    n0.n_s = 0.0;
    let mut local = base("local viewer, point light", &["specular"], vec![point]);
    local.n_s = 3.0;
    let mut infinite = local.clone();
    infinite.name = "infinite viewer, point light";
    infinite.infinite_viewer = true;
    let mut infinite_phong = infinite.clone();
    infinite_phong.name = "infinite viewer, phong specular";
    infinite_phong.phong_specular = true;
    cases.extend([phong, n0, local, infinite, infinite_phong]);
    cases
}

fn check(mode: &str) {
    let mut failures = Vec::new();
    for case in cases() {
        let scene = common::scene(&case.toml(mode));
        let frame = common::render(&scene);
        let got = common::pixel(&frame, PIXEL.0, PIXEL.1);
        let want = case.expected(mode);
        for c in 0..3 {
            // One LSB: the exact value rounds to the nearest of two codes, and the GPU's f32
            // arithmetic may land on the other one.
            let err = (f64::from(got[c]) - want[c] * 255.0).abs();
            if err > 1.0 {
                failures.push(format!(
                    "{mode} / {}: channel {c}: got {}, expected {:.3}",
                    case.name,
                    got[c],
                    want[c] * 255.0
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn faceted_centre_pixel_matches_the_equation() {
    check("faceted");
}

#[test]
fn gouraud_centre_pixel_matches_the_equation() {
    check("gouraud");
}

#[test]
fn phong_centre_pixel_matches_the_equation() {
    check("phong");
}

#[test]
fn the_expected_values_are_not_trivial() {
    // Guards the test itself: every case lights the pixel differently in some mode, and the
    // spot outside its cone really is darker than inside it.
    let cases = cases();
    let w = barycentrics(pixel_point());
    assert!(w.iter().all(|&x| x > 0.05), "the pixel is well inside the triangle: {w:?}");
    let inside = cases.iter().find(|c| c.name == "spot, inside the cone").unwrap().expected("phong");
    let outside = cases.iter().find(|c| c.name == "spot, outside the cone").unwrap().expected("phong");
    assert!(inside[0] > outside[0] + 0.1);
    let local = cases.iter().find(|c| c.name == "local viewer, point light").unwrap().expected("phong");
    let infinite = cases.iter().find(|c| c.name == "infinite viewer, point light").unwrap().expected("phong");
    assert!((local[0] - infinite[0]).abs() > 2.0 / 255.0, "viewer cases must differ: {local:?} {infinite:?}");
    let mut seen = Vec::new();
    for c in &cases {
        let e = c.expected("phong").map(|x| (x * 255.0).round() as i32);
        assert!(!seen.contains(&e) || c.name.contains("no lights"), "{} duplicates another case", c.name);
        seen.push(e);
    }
}

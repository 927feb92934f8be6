//! Cameras placed around a bounding sphere: the world's up axis, named views and orbits.
//!
//! Each up axis gives a frame (right, up, front), right-handed (`right × up = front`): the
//! +y frame (x, y, z) turned by the smallest rotation that takes +y onto the axis.
//!
//! | up | right | up | front |
//! |---|---|---|---|
//! | `+y` (default) | +x | +y | +z |
//! | `-y` | +x | −y | −z |
//! | `+z` (STL, CAD, Blender) | +x | +z | −y |
//! | `-z` | +x | −z | +y |
//! | `+x` | −y | +x | +z |
//! | `-x` | +y | −x | +z |
//!
//! An orbit point (azimuth a, elevation e, degrees) puts the eye in the direction
//! `cos e·(sin a·right + cos a·front) + sin e·up` from the sphere's centre, looking at the
//! centre: azimuth 0 is the front, increasing counter-clockwise seen from above (right-handed
//! about up); elevation positive above, in −90..=90. The image's up is the orbit's tangent
//! `cos e·up − sin e·(sin a·right + cos a·front)`: the world's up axis for every elevation
//! but ±90°, where it is −front (top) or +front (bottom) turned by the azimuth; so the image's
//! right stays `right` in the top and bottom views.
//!
//! | view | azimuth | elevation | the eye is towards | image up |
//! |---|---|---|---|---|
//! | `front` | 0 | 0 | +front | up |
//! | `right` | 90 | 0 | +right | up |
//! | `back` | 180 | 0 | −front | up |
//! | `left` | −90 | 0 | −right | up |
//! | `top` | 0 | 90 | +up | −front |
//! | `bottom` | 0 | −90 | −up | +front |
//! | `iso` | 45 | 35.26 (atan 1/√2) | normalize(right + up + front) | up |
//!
//! The six axis views are their orbit points (angles that are multiples of 90° have exact
//! sines and cosines here); `iso` is the normalized diagonal, its orbit point to f32 rounding.

use std::fmt;
use std::str::FromStr;

use glam::Vec3;
use serde::{Deserialize, Deserializer, de};

use super::Projection;
use crate::error::UnknownName;

/// The field of view the default framing assumes, degrees.
pub const FRAMING_FOV_Y: f32 = 30.0;
/// Where the default camera looks from, in (right, up, front) coordinates (then normalized):
/// the front, slightly right and above.
pub const FRAMING_DIRECTION: Vec3 = Vec3::new(0.35, 0.3, 1.0);
/// The elevation of the `iso` view, degrees: atan(1/√2).
pub const ISO_ELEVATION_DEGREES: f32 = 35.264_39;

/// The world's up axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum UpAxis {
    /// `"+y"`, the default.
    PlusY,
    /// `"-y"`.
    MinusY,
    /// `"+z"`, usual in STL and CAD files.
    PlusZ,
    /// `"-z"`.
    MinusZ,
    /// `"+x"`.
    PlusX,
    /// `"-x"`.
    MinusX,
}

/// A right-handed frame of world directions: `right × up = front`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    /// Unit world direction that is the image's right in the `front` view.
    pub right: Vec3,
    /// Unit world direction of the up axis.
    pub up: Vec3,
    /// Unit world direction towards the viewer of the `front` view (the eye is on this side).
    pub front: Vec3,
}

impl UpAxis {
    /// Every axis, in the order error messages list them.
    pub const ALL: [UpAxis; 6] =
        [UpAxis::PlusY, UpAxis::MinusY, UpAxis::PlusZ, UpAxis::MinusZ, UpAxis::PlusX, UpAxis::MinusX];

    /// `"+y"`, `"-z"`, …
    pub fn name(self) -> &'static str {
        match self {
            UpAxis::PlusY => "+y",
            UpAxis::MinusY => "-y",
            UpAxis::PlusZ => "+z",
            UpAxis::MinusZ => "-z",
            UpAxis::PlusX => "+x",
            UpAxis::MinusX => "-x",
        }
    }

    /// The axis as a unit vector.
    pub fn vector(self) -> Vec3 {
        self.frame().up
    }

    /// The frame of the table in the module's documentation.
    pub fn frame(self) -> Frame {
        let (right, up, front) = match self {
            UpAxis::PlusY => (Vec3::X, Vec3::Y, Vec3::Z),
            UpAxis::MinusY => (Vec3::X, Vec3::NEG_Y, Vec3::NEG_Z),
            UpAxis::PlusZ => (Vec3::X, Vec3::Z, Vec3::NEG_Y),
            UpAxis::MinusZ => (Vec3::X, Vec3::NEG_Z, Vec3::Y),
            UpAxis::PlusX => (Vec3::NEG_Y, Vec3::X, Vec3::Z),
            UpAxis::MinusX => (Vec3::Y, Vec3::NEG_X, Vec3::Z),
        };
        Frame { right, up, front }
    }

    /// The axis named `s` (`+y`).
    pub fn named(s: &str) -> Result<UpAxis, UnknownName> {
        UnknownName::lookup(s, &UpAxis::ALL, UpAxis::name, "up axis", "axes")
    }
}

impl Frame {
    /// The world direction with coordinates `v` = (right, up, front) in this frame.
    pub fn to_world(self, v: Vec3) -> Vec3 {
        v.x * self.right + v.y * self.up + v.z * self.front
    }
}

impl fmt::Display for UpAxis {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// [`UpAxis::named`].
impl FromStr for UpAxis {
    type Err = UnknownName;

    fn from_str(s: &str) -> Result<Self, UnknownName> {
        UpAxis::named(s)
    }
}

impl<'de> Deserialize<'de> for UpAxis {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        String::deserialize(d)?.parse().map_err(de::Error::custom)
    }
}

/// A named view of the bounding sphere (the table in the module's documentation).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum View {
    /// `"front"`: azimuth 0, elevation 0, from +front.
    Front,
    /// `"back"`: azimuth 180, from −front.
    Back,
    /// `"left"`: azimuth −90, from −right.
    Left,
    /// `"right"`: azimuth 90, from +right.
    Right,
    /// `"top"`: elevation 90, from +up; the image's up is −front.
    Top,
    /// `"bottom"`: elevation −90, from −up; the image's up is +front.
    Bottom,
    /// `"iso"`: from `right + up + front` (azimuth 45, elevation `ISO_ELEVATION_DEGREES`).
    Iso,
}

impl View {
    /// Every view, in the order error messages list them.
    pub const ALL: [View; 7] =
        [View::Front, View::Back, View::Left, View::Right, View::Top, View::Bottom, View::Iso];

    /// The name a scene's `view` key uses (`"front"`).
    pub fn name(self) -> &'static str {
        match self {
            View::Front => "front",
            View::Back => "back",
            View::Left => "left",
            View::Right => "right",
            View::Top => "top",
            View::Bottom => "bottom",
            View::Iso => "iso",
        }
    }

    /// The orbit point this view is (`iso`'s elevation rounded to f32).
    pub fn orbit(self) -> Orbit {
        let (azimuth_degrees, elevation_degrees) = match self {
            View::Front => (0.0, 0.0),
            View::Right => (90.0, 0.0),
            View::Back => (180.0, 0.0),
            View::Left => (-90.0, 0.0),
            View::Top => (0.0, 90.0),
            View::Bottom => (0.0, -90.0),
            View::Iso => (45.0, ISO_ELEVATION_DEGREES),
        };
        Orbit { azimuth_degrees, elevation_degrees }
    }

    /// The unit direction from the centre to the eye, and the image's up, in `frame`.
    pub fn pose(self, frame: &Frame) -> (Vec3, Vec3) {
        match self {
            View::Iso => ((frame.right + frame.up + frame.front).normalize(), frame.up),
            _ => self.orbit().pose(frame),
        }
    }

    /// The view named `s` (`front`).
    pub fn named(s: &str) -> Result<View, UnknownName> {
        UnknownName::lookup(s, &View::ALL, View::name, "view", "views")
    }
}

impl fmt::Display for View {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// [`View::named`].
impl FromStr for View {
    type Err = UnknownName;

    fn from_str(s: &str) -> Result<Self, UnknownName> {
        View::named(s)
    }
}

impl<'de> Deserialize<'de> for View {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        String::deserialize(d)?.parse().map_err(de::Error::custom)
    }
}

/// A point on a sphere around the scene, degrees (see the module's documentation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Orbit {
    /// About the up axis from the front, counter-clockwise seen from above (right-handed).
    pub azimuth_degrees: f32,
    /// −90..=90.
    pub elevation_degrees: f32,
}

impl Orbit {
    /// The unit direction from the centre to the eye, and the image's up, in `frame`.
    pub fn pose(&self, frame: &Frame) -> (Vec3, Vec3) {
        let (sin_a, cos_a) = sin_cos_degrees(self.azimuth_degrees);
        let (sin_e, cos_e) = sin_cos_degrees(self.elevation_degrees);
        let horizontal = sin_a * frame.right + cos_a * frame.front;
        let towards_eye = (cos_e * horizontal + sin_e * frame.up).normalize();
        (towards_eye, cos_e * frame.up - sin_e * horizontal)
    }
}

/// sin and cos of an angle in degrees, exact at multiples of 90°.
fn sin_cos_degrees(degrees: f32) -> (f32, f32) {
    let d = degrees.rem_euclid(360.0);
    if d == 0.0 {
        (0.0, 1.0)
    } else if d == 90.0 {
        (1.0, 0.0)
    } else if d == 180.0 {
        (0.0, -1.0)
    } else if d == 270.0 {
        (-1.0, 0.0)
    } else {
        d.to_radians().sin_cos()
    }
}

/// The smaller of the vertical and horizontal half fields of view (radians) of a centred
/// perspective camera.
pub fn half_angle(fov_y_degrees: f32, aspect: f32) -> f32 {
    let half_y = 0.5 * fov_y_degrees.to_radians();
    let half_x = (half_y.tan() * aspect).atan();
    half_y.min(half_x)
}

/// The radius framed: a point (radius 0) is framed like a unit sphere.
pub fn framing_radius(radius: f32) -> f32 {
    if radius > 0.0 { radius } else { 1.0 }
}

/// The distance at which a sphere of `radius` touches a cone of `half` angle, plus 10%.
pub fn framing_distance(radius: f32, half: f32) -> f32 {
    1.1 * framing_radius(radius) / half.sin()
}

/// The framing distance of named views and orbits: the sphere with a 10% margin fits the
/// narrower side of the image of `projection` (centred on its optical axis, so for a pinhole
/// camera the side nearest the principal point). An orthographic camera, or a field of view
/// that cannot frame anything (checked later), uses the default framing's 30°.
pub fn view_distance(projection: &Projection, radius: f32, width: u32, height: u32) -> f32 {
    let aspect = width as f32 / height as f32;
    let default = half_angle(FRAMING_FOV_Y, aspect);
    let half = match projection {
        Projection::Perspective { fov_y_degrees } => half_angle(*fov_y_degrees, aspect),
        Projection::Pinhole(k) => k.half_angle(width, height),
        Projection::Orthographic { .. } => default,
    };
    let usable = half > 0.0 && half < std::f32::consts::FRAC_PI_2;
    framing_distance(radius, if usable { half } else { default })
}

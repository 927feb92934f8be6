//! [`CameraSpec`]: the camera as a user describes it — the keys of a scene's `[camera]` table,
//! each optional — laid over another ([`CameraSpec::over`]) and resolved against a scene's
//! bounding sphere and image size ([`CameraSpec::resolve`]).
//!
//! A camera is *placed* in one of five ways, and *projects* in one of three:
//!
//! | placed by | keys | also takes |
//! |---|---|---|
//! | look-at (the default) | `eye`, `target` | `up` (vector or axis name), `distance` (only with neither: scales the default framing) |
//! | a named view | `view` | `up` (axis name), `distance` |
//! | an orbit | `azimuth`, `elevation` | `up` (axis name), `distance` |
//! | OpenCV extrinsics | `world_to_camera` | — |
//! | camera → world, OpenGL / Blender axes (nerfstudio's `transform_matrix`) | `camera_to_world` | — |
//!
//! | projects by | keys |
//! |---|---|
//! | perspective (the default) | `fov_y` |
//! | orthographic | `projection = "orthographic"`, `height` |
//! | pinhole (OpenCV intrinsics) | `intrinsics` |
//!
//! Any placement goes with any projection; `near` and `far` go with all. Keys of two
//! placements, or of two projections, are an error naming the second key.

use super::error::CameraError;
use std::fmt;

use glam::Vec3;
use serde::Deserialize;
use serde::de::{self, Deserializer, SeqAccess, Visitor};

use super::views::{self, UpAxis, View};
use super::{Camera, Intrinsics, Orbit, Pose, Projection};

/// Vertical field of view, degrees, when a camera gives none.
pub const DEFAULT_FOV_Y: f32 = 30.0;

/// The farthest a look-at eye may be from its target, in scene units. Squared (1e38), the
/// distance is just inside f32's range (3.4e38): farther, normalising the viewing direction
/// gives zero, and the camera would fail a check that blames another key (`up`).
pub const MAX_EYE_DISTANCE: f32 = 1e19;

/// The keys of a `[camera]` table. `Deserialize` reads one (unknown keys are errors), so a
/// list of them deserialises too.
#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraSpec {
    /// `projection`: `"perspective"` (default) or `"orthographic"`; a pinhole camera is
    /// chosen by `intrinsics` instead.
    pub projection: Option<ProjectionKind>,
    /// `eye`, world space (look-at); default: the auto-framing's, from
    /// `views::FRAMING_DIRECTION` at the framing distance.
    pub eye: Option<[f32; 3]>,
    /// `target`, world space (look-at); default: the bounding sphere's centre.
    pub target: Option<[f32; 3]>,
    /// `up`: a world vector (look-at only) or an axis name (`"+z"`); default +y.
    pub up: Option<Up>,
    /// Degrees, perspective only.
    pub fov_y: Option<f32>,
    /// World units, orthographic only.
    pub height: Option<f32>,
    /// `intrinsics = { fx, fy, cx, cy }`, pixels of the `[image]` size: a pinhole projection.
    pub intrinsics: Option<Intrinsics>,
    /// OpenCV `[R|t]`, rows.
    #[serde(default, deserialize_with = "world_to_camera")]
    pub world_to_camera: Option<[[f32; 4]; 3]>,
    /// Camera → world, OpenGL / Blender axes (x right, y up, looking down −z), 4 rows.
    pub camera_to_world: Option<[[f32; 4]; 4]>,
    /// `view`: a named view of the bounding sphere (`"front"`, `"iso"`, …).
    pub view: Option<View>,
    /// Degrees.
    pub azimuth: Option<f32>,
    /// Degrees, −90..=90.
    pub elevation: Option<f32>,
    /// A factor of the framing distance (> 0).
    pub distance: Option<f32>,
    /// Distance to the near plane along the view axis, world units (> 0); default: fitted to
    /// the bounding sphere as seen from the eye.
    pub near: Option<f32>,
    /// Distance to the far plane, world units (> `near`); default: fitted like `near`.
    pub far: Option<f32>,
}

/// The pose of a camera → world matrix (rows; OpenGL axes), checked: finite, last row
/// `[0, 0, 0, 1]`, the rotation orthonormal with det +1.
fn camera_to_world(m: [[f32; 4]; 4]) -> Result<Pose, CameraError> {
    if m.iter().flatten().any(|v| !v.is_finite()) {
        return Err(CameraError::CameraToWorldNotFinite { matrix: m });
    }
    if m[3] != [0.0, 0.0, 0.0, 1.0] {
        return Err(CameraError::CameraToWorldLastRow { row: m[3] });
    }
    let column = |j: usize| Vec3::new(m[0][j], m[1][j], m[2][j]);
    let orientation = glam::Mat3::from_cols(column(0), column(1), column(2));
    Ok(Pose::CameraToWorld { orientation, eye: column(3) })
}

/// `projection = "perspective" | "orthographic"`; a pinhole camera is perspective.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ProjectionKind {
    /// `"perspective"`: `fov_y` (or `intrinsics`, a pinhole).
    Perspective,
    /// `"orthographic"`: `height`.
    Orthographic,
}

/// `up`: a vector (look-at only) or the name of a world axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Up {
    /// `up = [x, y, z]`: any world direction not along the view; look-at cameras only.
    Vector([f32; 3]),
    /// `up = "+z"`: a world axis, which also fixes the frame named views and orbits use.
    Axis(UpAxis),
}

/// The ways of placing a camera, each with the keys that choose it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Placement {
    LookAt,
    View,
    Orbit,
    WorldToCamera,
    CameraToWorld,
}

impl CameraSpec {
    /// `self` laid over `base`: each key `self` gives wins. Where `self` chooses a placement
    /// (gives `eye`, `target`, `view`, `azimuth`, `elevation` or `world_to_camera`), `base`'s
    /// keys of the other placements are dropped, with `up` and `distance` where the new
    /// placement takes no such value, and `base`'s `near` and `far` (fitted to its own
    /// placement). Where `self` chooses a projection (`fov_y` or `projection = "perspective"`,
    /// `height` or `projection = "orthographic"`, `intrinsics`), `base`'s keys of the others
    /// are dropped.
    pub fn over(&self, base: &CameraSpec) -> CameraSpec {
        let mut base = base.clone();
        if let Some((placement, _)) = self.placements().next() {
            base.keep_placement(placement);
        }
        base.keep_projection(self);
        CameraSpec {
            projection: self.projection.or(base.projection),
            eye: self.eye.or(base.eye),
            target: self.target.or(base.target),
            up: self.up.or(base.up),
            fov_y: self.fov_y.or(base.fov_y),
            height: self.height.or(base.height),
            intrinsics: self.intrinsics.or(base.intrinsics),
            world_to_camera: self.world_to_camera.or(base.world_to_camera),
            camera_to_world: self.camera_to_world.or(base.camera_to_world),
            view: self.view.or(base.view),
            azimuth: self.azimuth.or(base.azimuth),
            elevation: self.elevation.or(base.elevation),
            distance: self.distance.or(base.distance),
            near: self.near.or(base.near),
            far: self.far.or(base.far),
        }
    }

    /// Whether this spec gives `key` (for a nested key such as `intrinsics.fx`, its table).
    pub fn gives(&self, key: &str) -> bool {
        match key.split('.').next().unwrap_or(key) {
            "projection" => self.projection.is_some(),
            "eye" => self.eye.is_some(),
            "target" => self.target.is_some(),
            "up" => self.up.is_some(),
            "fov_y" => self.fov_y.is_some(),
            "height" => self.height.is_some(),
            "intrinsics" => self.intrinsics.is_some(),
            "world_to_camera" => self.world_to_camera.is_some(),
            "camera_to_world" => self.camera_to_world.is_some(),
            "view" => self.view.is_some(),
            "azimuth" => self.azimuth.is_some(),
            "elevation" => self.elevation.is_some(),
            "distance" => self.distance.is_some(),
            "near" => self.near.is_some(),
            "far" => self.far.is_some(),
            _ => false,
        }
    }

    /// The camera this spec describes in a scene whose bounding sphere is `bounds` (centre,
    /// radius), drawn at `width`×`height`. Absent keys are fitted to the sphere: the default
    /// camera frames it from the front, slightly right and above (see [`Camera::framing`]);
    /// `near` and `far` bracket it as seen from the eye; an orthographic `height` covers it.
    pub fn resolve(
        &self,
        (center, radius): (Vec3, f32),
        width: u32,
        height: u32,
    ) -> Result<Camera, CameraError> {
        let aspect = width as f32 / height as f32;
        let projection = self.projection_of(radius, aspect)?;
        let placement = self.placement()?;
        self.check_placement_keys(placement)?;
        let pose = self.pose(placement, (center, radius), &projection, width, height)?;
        self.check_eye_distance(placement, &pose)?;
        // Near and far default to the scene's bounding sphere as seen from the eye.
        let distance = pose.eye().distance(center);
        // Relative to the scene only, so that a scene of any size in
        // `crate::scene::parse::EXTENTS` has one (an absolute floor clipped tiny scenes away).
        let near = self.near.unwrap_or((distance - 1.5 * radius).max(1e-3 * distance.max(radius)));
        let far = self.far.unwrap_or((distance + 1.5 * radius).max(near * 2.0));
        let camera = Camera { projection, pose, near, far };
        for (key, v) in
            [("fov_y", self.fov_y), ("height", self.height), ("near", self.near), ("far", self.far)]
        {
            if v.is_some_and(|v| !v.is_finite()) {
                return Err(CameraError::NotFinite { key });
            }
        }
        camera.check()?;
        Ok(camera)
    }

    /// The pose `placement` gives around the sphere `(center, radius)`, seen through
    /// `projection` at `width`×`height`.
    fn pose(
        &self,
        placement: Option<Placement>,
        (center, radius): (Vec3, f32),
        projection: &Projection,
        width: u32,
        height: u32,
    ) -> Result<Pose, CameraError> {
        let point = |key: &'static str, c: Option<[f32; 3]>| match c {
            Some(c) if !Vec3::from_array(c).is_finite() => {
                Err(CameraError::ComponentsNotFinite { key, value: c })
            }
            _ => Ok(c.map(Vec3::from_array)),
        };
        let eye = point("eye", self.eye)?;
        let target = point("target", self.target)?;
        if let Some(Up::Vector(c)) = self.up {
            point("up", Some(c))?;
        }
        let axis = match self.up {
            Some(Up::Axis(axis)) => Some(axis),
            _ => None,
        };
        Ok(match placement {
            None | Some(Placement::LookAt) => {
                let up = match self.up {
                    Some(Up::Vector(c)) => Vec3::from_array(c),
                    Some(Up::Axis(axis)) => axis.vector(),
                    None => Vec3::Y,
                };
                let aspect = width as f32 / height as f32;
                let eye = eye.unwrap_or_else(|| self.default_eye(center, radius, aspect, axis));
                Pose::LookAt { eye, target: target.unwrap_or(center), up }
            }
            Some(Placement::WorldToCamera) => {
                Pose::WorldToCamera(self.world_to_camera.expect("the placement"))
            }
            Some(Placement::CameraToWorld) => camera_to_world(self.camera_to_world.expect("the placement"))?,
            Some(around) => {
                let frame = axis.unwrap_or(UpAxis::PlusY).frame();
                let (towards_eye, up) = match (around, self.view) {
                    (Placement::View, Some(view)) => view.pose(&frame),
                    _ => Orbit {
                        azimuth_degrees: self.azimuth.unwrap_or(0.0),
                        elevation_degrees: self.elevation.unwrap_or(0.0),
                    }
                    .pose(&frame),
                };
                let distance =
                    self.distance.unwrap_or(1.0) * views::view_distance(projection, radius, width, height);
                Pose::LookAt { eye: center + distance * towards_eye, target: center, up }
            }
        })
    }

    /// That a look-at eye is within [`MAX_EYE_DISTANCE`] of its target, naming the key that put
    /// it there: `eye` (or `target`) as given, or the `distance` that scaled the framing.
    fn check_eye_distance(&self, placement: Option<Placement>, pose: &Pose) -> Result<(), CameraError> {
        let Pose::LookAt { eye, target, .. } = *pose else { return Ok(()) };
        // In f64: squared in f32, a distance past 1.8e19 is already infinite.
        let distance = eye.as_dvec3().distance(target.as_dvec3());
        if distance <= f64::from(MAX_EYE_DISTANCE) {
            return Ok(());
        }
        // Infinite only where the eye itself overflowed f32 (a `distance` of 1e38).
        let given = matches!(placement, None | Some(Placement::LookAt)) && self.eye.is_some();
        let key = match (given, self.target) {
            (true, Some(t)) if Vec3::from_array(t).length() > eye.length() => "target",
            (true, _) => "eye",
            (false, Some(_)) if self.distance.is_none() => "target",
            (false, _) => "distance",
        };
        Err(CameraError::EyeTooFar { key, distance, limit: MAX_EYE_DISTANCE })
    }

    /// The projection, its defaults fitted to a sphere of `radius` on an image of `aspect`.
    fn projection_of(&self, radius: f32, aspect: f32) -> Result<Projection, CameraError> {
        let orthographic = self.projection == Some(ProjectionKind::Orthographic);
        if orthographic && self.fov_y.is_some() {
            return Err(CameraError::WrongProjection { key: "fov_y" });
        }
        if !orthographic && self.height.is_some() {
            return Err(CameraError::WrongProjection { key: "height" });
        }
        Ok(match self.intrinsics {
            Some(_) if orthographic => return Err(CameraError::IntrinsicsOrthographic),
            Some(_) if self.fov_y.is_some() => return Err(CameraError::IntrinsicsAndFovY),
            Some(k) => Projection::Pinhole(k),
            None if orthographic => {
                let height = self.height.unwrap_or(2.2 * radius.max(1e-3) / aspect.min(1.0));
                Projection::Orthographic { height }
            }
            None => Projection::Perspective { fov_y_degrees: self.fov_y.unwrap_or(DEFAULT_FOV_Y) },
        })
    }

    /// The placement keys given, in the order of the table in the module documentation.
    fn placements(&self) -> impl Iterator<Item = (Placement, &'static str)> {
        [
            (Placement::LookAt, "eye", self.eye.is_some()),
            (Placement::LookAt, "target", self.target.is_some()),
            (Placement::View, "view", self.view.is_some()),
            (Placement::Orbit, "azimuth", self.azimuth.is_some()),
            (Placement::Orbit, "elevation", self.elevation.is_some()),
            (Placement::WorldToCamera, "world_to_camera", self.world_to_camera.is_some()),
            (Placement::CameraToWorld, "camera_to_world", self.camera_to_world.is_some()),
        ]
        .into_iter()
        .filter(|(_, _, given)| *given)
        .map(|(placement, key, _)| (placement, key))
    }

    /// The one placement the keys choose (`None`: the default look-at).
    fn placement(&self) -> Result<Option<Placement>, CameraError> {
        let mut keys = self.placements();
        let Some((first, first_key)) = keys.next() else { return Ok(None) };
        match keys.find(|(p, _)| *p != first) {
            Some((_, key)) => Err(CameraError::PlacementConflict { key, first: first_key }),
            None => Ok(Some(first)),
        }
    }

    /// `up`, `distance` and the orbit angles, as far as `placement` takes them.
    fn check_placement_keys(&self, placement: Option<Placement>) -> Result<(), CameraError> {
        let around_sphere = matches!(placement, Some(Placement::View | Placement::Orbit));
        match (placement, self.up) {
            (Some(Placement::WorldToCamera), Some(_)) => {
                return Err(CameraError::UpWithMatrix { matrix: "world_to_camera" });
            }
            (Some(Placement::CameraToWorld), Some(_)) => {
                return Err(CameraError::UpWithMatrix { matrix: "camera_to_world" });
            }
            (_, Some(Up::Vector(_))) if around_sphere => return Err(CameraError::UpVectorAroundSphere),
            _ => {}
        }
        if let Some(d) = self.distance {
            if matches!(
                placement,
                Some(Placement::LookAt | Placement::WorldToCamera | Placement::CameraToWorld)
            ) {
                return Err(CameraError::DistanceWithEye);
            }
            if !(d.is_finite() && d > 0.0) {
                return Err(CameraError::Distance { distance: d });
            }
        }
        if let Some(a) = self.azimuth.filter(|a| !a.is_finite()) {
            return Err(CameraError::Azimuth { azimuth: a });
        }
        if let Some(e) = self.elevation.filter(|e| !(-90.0..=90.0).contains(e)) {
            return Err(CameraError::Elevation { elevation: e });
        }
        Ok(())
    }

    /// The default camera's eye: [`Camera::framing`]'s, its direction turned into the up
    /// axis's frame when one is named, its distance scaled by `distance`.
    fn default_eye(&self, center: Vec3, radius: f32, aspect: f32, axis: Option<UpAxis>) -> Vec3 {
        let framed = Camera::framing(center, radius, aspect).eye();
        if axis.is_none() && self.distance.is_none() {
            return framed;
        }
        let distance = views::framing_distance(radius, views::half_angle(views::FRAMING_FOV_Y, aspect));
        let direction = match axis {
            Some(axis) => axis.frame().to_world(views::FRAMING_DIRECTION),
            None => views::FRAMING_DIRECTION,
        };
        center + (self.distance.unwrap_or(1.0) * distance) * direction.normalize()
    }

    /// Drops the keys of placements other than `placement`, and `near` and `far`.
    fn keep_placement(&mut self, placement: Placement) {
        if placement != Placement::LookAt {
            (self.eye, self.target) = (None, None);
        }
        if placement != Placement::View {
            self.view = None;
        }
        if placement != Placement::Orbit {
            (self.azimuth, self.elevation) = (None, None);
        }
        if placement != Placement::WorldToCamera {
            self.world_to_camera = None;
        }
        if placement != Placement::CameraToWorld {
            self.camera_to_world = None;
        }
        match placement {
            Placement::WorldToCamera | Placement::CameraToWorld => (self.up, self.distance) = (None, None),
            Placement::LookAt => self.distance = None,
            Placement::View | Placement::Orbit => {
                if matches!(self.up, Some(Up::Vector(_))) {
                    self.up = None;
                }
            }
        }
        (self.near, self.far) = (None, None);
    }

    /// Drops the keys of projections other than the one `over` chooses, if it chooses one.
    fn keep_projection(&mut self, over: &CameraSpec) {
        let orthographic = over.projection == Some(ProjectionKind::Orthographic) || over.height.is_some();
        let perspective = over.projection == Some(ProjectionKind::Perspective)
            || over.fov_y.is_some()
            || over.intrinsics.is_some();
        if orthographic {
            (self.fov_y, self.intrinsics) = (None, None);
            if self.projection == Some(ProjectionKind::Perspective) {
                self.projection = None;
            }
        }
        if perspective {
            self.height = None;
            if self.projection == Some(ProjectionKind::Orthographic) {
                self.projection = None;
            }
        }
        if over.fov_y.is_some() {
            self.intrinsics = None;
        }
        if over.intrinsics.is_some() {
            self.fov_y = None;
        }
    }
}

impl<'de> Deserialize<'de> for Up {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(UpVisitor)
    }
}

struct UpVisitor;

impl<'de> Visitor<'de> for UpVisitor {
    type Value = Up;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str(
            "up as a vector [x, y, z] or an axis name (\"+y\", \"-y\", \"+z\", \"-z\", \"+x\", \"-x\")",
        )
    }

    fn visit_str<E: de::Error>(self, s: &str) -> Result<Up, E> {
        s.parse().map(Up::Axis).map_err(E::custom)
    }

    fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<Up, A::Error> {
        numbers::<A, 3>(seq, &self).map(Up::Vector)
    }
}

/// Reads exactly `N` numbers from `seq`, or fails expecting `what`.
fn numbers<'de, A: SeqAccess<'de>, const N: usize>(
    mut seq: A,
    what: &dyn de::Expected,
) -> Result<[f32; N], A::Error> {
    let mut out = [0.0; N];
    for (i, slot) in out.iter_mut().enumerate() {
        *slot = seq.next_element()?.ok_or_else(|| de::Error::invalid_length(i, what))?;
    }
    if seq.next_element::<de::IgnoredAny>()?.is_some() {
        return Err(de::Error::invalid_length(N + 1, what));
    }
    Ok(out)
}

/// `world_to_camera`: 3 rows of 4 numbers, with errors that say so.
fn world_to_camera<'de, D: Deserializer<'de>>(d: D) -> Result<Option<[[f32; 4]; 3]>, D::Error> {
    struct Rows;
    struct Row([f32; 4]);
    const SHAPE: &str = "world_to_camera as 3 rows of 4 numbers, [[r11, r12, r13, t1], [r21, r22, r23, t2], \
                         [r31, r32, r33, t3]]";

    impl<'de> Visitor<'de> for Rows {
        type Value = [[f32; 4]; 3];

        fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
            f.write_str(SHAPE)
        }

        fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
            let mut rows = [[0.0; 4]; 3];
            for (i, row) in rows.iter_mut().enumerate() {
                *row = seq.next_element::<Row>()?.ok_or_else(|| de::Error::invalid_length(i, &self))?.0;
            }
            if seq.next_element::<de::IgnoredAny>()?.is_some() {
                return Err(de::Error::invalid_length(4, &self));
            }
            Ok(rows)
        }
    }

    impl<'de> Deserialize<'de> for Row {
        fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
            d.deserialize_seq(RowVisitor).map(Row)
        }
    }

    struct RowVisitor;

    impl<'de> Visitor<'de> for RowVisitor {
        type Value = [f32; 4];

        fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
            write!(f, "a row of 4 numbers: {SHAPE}")
        }

        fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<Self::Value, A::Error> {
            numbers::<A, 4>(seq, &self)
        }
    }

    d.deserialize_seq(Rows).map(Some)
}

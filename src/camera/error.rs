//! What can be wrong with a camera: a variant per kind of failure, with its values, each
//! naming the `[camera]` key at fault ([`CameraError::key`]); the text (`Display`) says what is
//! wrong, for a caller to put after the file, line and key.

/// Why a camera (as given, or as resolved against a scene) cannot be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CameraError {
    /// `eye` equals `target`: no viewing direction.
    #[error("eye and target are the same point")]
    SamePoint,
    /// `target - eye` overflows f32 when squared.
    #[error("eye and target are too far apart for f32 arithmetic")]
    TooFarApart,
    /// `up` is the zero vector.
    #[error("up must not be a zero vector")]
    ZeroUp,
    /// `up` is parallel to the viewing direction.
    #[error("up is parallel to the viewing direction (target - eye)")]
    UpParallel,
    /// A `world_to_camera` (or `camera_to_world`) that is no camera pose.
    #[error("{source}")]
    Pose {
        /// `world_to_camera` or `camera_to_world`.
        key: &'static str,
        /// What is wrong with it.
        source: PoseError,
    },
    /// A `camera_to_world` entry that is infinite or NaN.
    #[error("entries must be finite numbers (got {matrix:?})")]
    CameraToWorldNotFinite {
        /// The matrix, row by row.
        matrix: [[f32; 4]; 4],
    },
    /// A `camera_to_world` whose last row is not `[0, 0, 0, 1]`.
    #[error("the last row must be [0, 0, 0, 1] (got {row:?})")]
    CameraToWorldLastRow {
        /// The last row as given.
        row: [f32; 4],
    },
    /// `near` is not a positive number.
    #[error("near must be positive (got {near})")]
    Near {
        /// `near` as given or fitted.
        near: f32,
    },
    /// `far` is not beyond `near`.
    #[error("far ({far}) must be beyond near ({near})")]
    Far {
        /// `far` as given or fitted.
        far: f32,
        /// `near` as given or fitted.
        near: f32,
    },
    /// A field of view outside (0, 180) degrees.
    #[error("fov_y must be in (0, 180) degrees (got {fov_y})")]
    FovY {
        /// `fov_y`, degrees.
        fov_y: f32,
    },
    /// An orthographic height that is not positive.
    #[error("height must be positive (got {height})")]
    Height {
        /// `height`, world units.
        height: f32,
    },
    /// A focal length (`intrinsics.fx`, `.fy`) that is not a finite positive number.
    #[error("a focal length in pixels must be a finite number > 0 (got {value})")]
    FocalLength {
        /// `intrinsics.fx` or `intrinsics.fy`.
        key: &'static str,
        /// The value given.
        value: f32,
    },
    /// A principal point coordinate (`intrinsics.cx`, `.cy`) that is infinite or NaN.
    #[error("must be a finite number (got {value})")]
    PrincipalPoint {
        /// `intrinsics.cx` or `intrinsics.cy`.
        key: &'static str,
        /// The value given.
        value: f32,
    },
    /// A number key (`fov_y`, `height`, `near`, `far`) that is infinite or NaN.
    #[error("must be a finite number")]
    NotFinite {
        /// The key.
        key: &'static str,
    },
    /// A point or vector key (`eye`, `target`, `up`) with a component infinite or NaN.
    #[error("components must be finite (got {value:?})")]
    ComponentsNotFinite {
        /// The key.
        key: &'static str,
        /// The value given.
        value: [f32; 3],
    },
    /// The eye ends up further than `limit` from its target.
    #[error("{}", eye_too_far(key, *distance, *limit))]
    EyeTooFar {
        /// The key that put it there: `eye`, `target` or `distance`.
        key: &'static str,
        /// How far, world units (infinite where the eye itself overflowed f32).
        distance: f64,
        /// The farthest allowed ([`crate::camera::MAX_EYE_DISTANCE`]).
        limit: f32,
    },
    /// A key of one projection given for the other (`fov_y` of an orthographic camera,
    /// `height` of a perspective one).
    #[error("{key} is for {} cameras; use {}", if *key == "fov_y" { "perspective" } else { "orthographic" }, if *key == "fov_y" { "height" } else { "fov_y" })]
    WrongProjection {
        /// `fov_y` or `height`.
        key: &'static str,
    },
    /// `intrinsics` of an orthographic camera.
    #[error("intrinsics are for pinhole (perspective) cameras; an orthographic camera takes height")]
    IntrinsicsOrthographic,
    /// Both `intrinsics` and `fov_y`.
    #[error("conflicts with intrinsics, which give the field of view; give one")]
    IntrinsicsAndFovY,
    /// Keys of two placements (`eye` and `view`, say).
    #[error(
        "conflicts with `{first}`: place the camera by one of eye/target, view, azimuth/elevation, \
         world_to_camera or camera_to_world"
    )]
    PlacementConflict {
        /// The second placement's key, at fault.
        key: &'static str,
        /// The first placement's key.
        first: &'static str,
    },
    /// `up` beside a matrix that gives the orientation.
    #[error("{matrix} gives the camera's orientation; remove up")]
    UpWithMatrix {
        /// `world_to_camera` or `camera_to_world`.
        matrix: &'static str,
    },
    /// An `up` vector for a named view or an orbit, which turn about a world axis.
    #[error(
        "a named view or an orbit turns about a world axis: give up as \"+y\", \"-y\", \"+z\", \
         \"-z\", \"+x\" or \"-x\""
    )]
    UpVectorAroundSphere,
    /// `distance` beside a given eye.
    #[error("distance places a named view, an orbit or the default camera; here the eye is given")]
    DistanceWithEye,
    /// `distance` that is not a finite positive factor.
    #[error("must be a positive factor of the framing distance (got {distance})")]
    Distance {
        /// The value given.
        distance: f32,
    },
    /// `azimuth` infinite or NaN.
    #[error("must be a finite number of degrees (got {azimuth})")]
    Azimuth {
        /// The value given, degrees.
        azimuth: f32,
    },
    /// `elevation` outside -90..=90 degrees.
    #[error("must be in -90..=90 degrees (got {elevation})")]
    Elevation {
        /// The value given, degrees.
        elevation: f32,
    },
}

impl CameraError {
    /// The `[camera]` key at fault (`intrinsics.fx` for a focal length).
    pub fn key(&self) -> &'static str {
        match self {
            CameraError::SamePoint | CameraError::TooFarApart => "eye",
            CameraError::ZeroUp
            | CameraError::UpParallel
            | CameraError::UpWithMatrix { .. }
            | CameraError::UpVectorAroundSphere => "up",
            CameraError::Pose { key, .. }
            | CameraError::FocalLength { key, .. }
            | CameraError::PrincipalPoint { key, .. }
            | CameraError::NotFinite { key }
            | CameraError::ComponentsNotFinite { key, .. }
            | CameraError::EyeTooFar { key, .. }
            | CameraError::WrongProjection { key }
            | CameraError::PlacementConflict { key, .. } => key,
            CameraError::CameraToWorldNotFinite { .. } | CameraError::CameraToWorldLastRow { .. } => {
                "camera_to_world"
            }
            CameraError::Near { .. } => "near",
            CameraError::Far { .. } => "far",
            CameraError::FovY { .. } | CameraError::IntrinsicsAndFovY => "fov_y",
            CameraError::Height { .. } => "height",
            CameraError::IntrinsicsOrthographic => "intrinsics",
            CameraError::DistanceWithEye | CameraError::Distance { .. } => "distance",
            CameraError::Azimuth { .. } => "azimuth",
            CameraError::Elevation { .. } => "elevation",
        }
    }
}

/// [`CameraError::EyeTooFar`] in words, by the key at fault.
fn eye_too_far(key: &str, distance: f64, limit: f32) -> String {
    let far = if distance.is_finite() { format!("{distance:.1e}") } else { "more than 3.4e38".into() };
    let limit = format!("too far for f32 arithmetic (at most {limit:.0e})");
    match key {
        "target" => format!("the target is {far} units from the eye: {limit}"),
        "eye" => format!("the eye is {far} units from the target: {limit}"),
        _ => format!("puts the eye {far} units from the target: {limit}"),
    }
}

/// Why a `[R|t]` is no camera pose (`opencv::check_world_to_camera`).
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum PoseError {
    /// An entry is infinite or NaN.
    #[error("entries must be finite numbers (got {m:?})")]
    NotFinite {
        /// The matrix, row by row.
        m: [[f32; 4]; 3],
    },
    /// R is not orthonormal within the tolerance.
    #[error(
        "the rotation (first three columns) is not orthonormal: max |RᵀR − I| = {worst:.1e}, \
         over the {tolerance:e} allowed"
    )]
    NotOrthonormal {
        /// The largest entry of `|RᵀR − I|`.
        worst: f64,
        /// The largest allowed (`opencv::ORTHONORMAL_TOLERANCE`).
        tolerance: f64,
    },
    /// R mirrors.
    #[error("the rotation is a reflection (det R = {det:.4}); a camera rotation has det +1")]
    Reflection {
        /// `det R` (negative).
        det: f64,
    },
}

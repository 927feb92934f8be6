//! nerfstudio / instant-ngp `transforms.json`: read as a list of cameras, written for the
//! frames a job rendered, so that a dataset vkshade makes trains as it is.
//!
//! ## The pixel convention, converted here and nowhere else
//!
//! vkshade's intrinsics are OpenCV's: pixel `(0, 0)` *is* the centre of the top-left pixel,
//! so the centre of a `w`-wide image is at `cx = (w - 1) / 2`. transforms.json measures from
//! the top-left pixel's *corner*: the ray of pixel `(i, j)` passes through
//! `((i + 0.5 - cx) / fl_x, (j + 0.5 - cy) / fl_y)`, and the image centre is `cx = w / 2`.
//! - nerfstudio, `nerfstudio/cameras/cameras.py`: `Cameras.get_image_coords` adds
//!   `pixel_offset = 0.5` to the pixel indices, then `_generate_rays_from_coords` takes
//!   `(x - cx) / fx`; a camera without `w` gets `w = 2 * cx`.
//! - instant-ngp, `include/neural-graphics-primitives/common_device.cuh`: `pixel_to_ray`
//!   takes `uv = (pixel + ld_random_pixel_offset(0)) / resolution`, that offset being 0.5,
//!   then `(uv - cx / w) * w / fl_x` (`src/nerf_loader.cu` stores `cx / w`, defaulting to 0.5).
//!
//! So `cx_opencv = cx_json - 0.5` ([`HALF_PIXEL`]). Resizing an image scales corner-based
//! coordinates by `W' / w` (nerfstudio's `rescale_output_resolution` does exactly that), so a
//! resize scales `cx_opencv + 0.5`, not `cx_opencv`.
//!
//! ## Reading
//!
//! Intrinsics may be at the top level or per frame; per frame wins, key by key (instant-ngp's
//! rule; nerfstudio lets the top level win, so vkshade never writes both). `fl_x` wins over
//! `camera_angle_x` at the same level; `fl_y` defaults to `fl_x` and `cx`, `cy` to the image
//! centre. Keys vkshade has no use for are ignored. The images are pinhole: non-zero
//! distortion, or a non-pinhole `camera_model`, is one warning for the whole file.

use std::path::{Component, Path};

use serde::Serialize;
use serde_json::{Map, Value};

use crate::error::{InputError, Result};

/// From transforms.json's corner-based principal point to OpenCV's centre-based one.
pub const HALF_PIXEL: f64 = 0.5;

/// How far a camera-to-world rotation may be from orthonormal: `max |RᵀR − I|`. Admits the
/// rounding of a matrix printed with 5 or more decimals (NeRF's synthetic scenes print 16
/// digits and are orthonormal to ~1e-7), refuses any scale above 0.005%: a pinhole camera's
/// pose is a rotation and a translation, and neither nerfstudio nor instant-ngp expects a
/// scaled one (both scale the translations only, with keys of their own).
pub const RIGID_TOLERANCE: f64 = 1e-4;

/// One camera of a transforms.json, in vkshade's conventions.
#[derive(Debug, Clone, PartialEq)]
pub struct TransformsView {
    /// As written in the file: relative to the file's directory.
    pub file_path: String,
    /// Focal length along x, pixels (`fl_x`, or from `camera_angle_x`).
    pub fx: f64,
    /// Focal length along y, pixels (`fl_y`, default `fl_x`).
    pub fy: f64,
    /// OpenCV convention: `(0, 0)` is the centre of the top-left pixel.
    pub cx: f64,
    /// Principal point's row, pixels, same convention as `cx`.
    pub cy: f64,
    /// `w`, pixels.
    pub width: u32,
    /// `h`, pixels.
    pub height: u32,
    /// Camera to world, OpenGL axes (x right, y up, looking down −z), `[row][column]`.
    pub camera_to_world: [[f64; 4]; 4],
    /// `vkshade_fov_y`: the vertical field of view (degrees) of the perspective camera vkshade
    /// rendered the frame with. Other tools ignore the key; vkshade reads it back to rebuild
    /// that camera exactly (K alone gives the same image only to a rounding of the matrix).
    pub fov_y_degrees: Option<f64>,
    /// nerfstudio's optional `depth_file_path` (a `.npy` of the depth pass, scene units) and
    /// `mask_path` (a PNG of the mask pass), relative like `file_path`.
    pub depth_file_path: Option<String>,
    /// nerfstudio's optional `mask_path`, relative like `file_path`.
    pub mask_path: Option<String>,
}

/// A transforms.json, read.
#[derive(Debug, Clone, PartialEq)]
pub struct Transforms {
    /// One per `frames` entry, in the file's order.
    pub views: Vec<TransformsView>,
    /// One line each, naming the file: what was read but cannot be honoured.
    pub warnings: Vec<String>,
}

/// Reads `path`; `size` (width, height), when given, replaces the file's image size and
/// scales the intrinsics with it, x and y apart, so each field of view stays as the file has
/// it. Where the file gives no size, `size` is the image size of angle-only intrinsics (NeRF's
/// synthetic scenes give only `camera_angle_x`; their images are 800×800).
pub fn read(path: &Path, size: Option<(u32, u32)>) -> Result<Transforms> {
    let text = crate::input::read_text(path, crate::input::Limit::Scene)
        .map_err(|e| InputError::cannot_read(path, &e))?;
    Ok(parse(&text, path, size)?)
}

/// [`read`] on text already in memory; `file` names it in errors.
pub fn parse(text: &str, file: &Path, size: Option<(u32, u32)>) -> Result<Transforms, InputError> {
    let fail = |key: &str, message: String| {
        let e = InputError::new(message).in_file(file);
        if key.is_empty() { e } else { e.key(key) }
    };
    let root: Value = serde_json::from_str(text).map_err(|e| {
        let message = e.to_string();
        let position = format!(" at line {} column {}", e.line(), e.column());
        let message = message.strip_suffix(&position).unwrap_or(&message).to_string();
        InputError::new(format!("not JSON: {message}")).in_file(file).at(e.line(), Some(e.column()))
    })?;
    let root = root.as_object().ok_or_else(|| fail("", "expected a JSON object".into()))?;
    let top = Lens::read(root, "").map_err(|(key, m)| fail(&key, m))?;
    let frames = match root.get("frames") {
        Some(Value::Array(frames)) if !frames.is_empty() => frames,
        Some(Value::Array(_)) | None | Some(Value::Null) => {
            return Err(fail("frames", "no frames: the file lists no cameras".into()));
        }
        Some(_) => return Err(fail("frames", "expected a list of frames".into())),
    };
    let mut notes = Notes::default();
    notes.note(&top, "the top level");
    let mut views = Vec::with_capacity(frames.len());
    for (i, frame) in frames.iter().enumerate() {
        let prefix = format!("frames[{i}].");
        let view = read_frame(frame, &prefix, &top, size, &mut notes).map_err(|(key, m)| fail(&key, m))?;
        views.push(view);
    }
    let at_file = |w: String| format!("{}: {w}", file.display());
    Ok(Transforms { views, warnings: notes.warnings().into_iter().map(at_file).collect() })
}

/// A failure: the full key and what is wrong.
type Failure = (String, String);

fn read_frame(
    frame: &Value,
    prefix: &str,
    top: &Lens,
    size: Option<(u32, u32)>,
    notes: &mut Notes,
) -> Result<TransformsView, Failure> {
    let key = |k: &str| format!("{prefix}{k}");
    let name = prefix.trim_end_matches('.');
    let frame = frame.as_object().ok_or_else(|| (name.to_string(), "expected an object".into()))?;
    let lens = Lens::read(frame, prefix)?;
    notes.note(&lens, name);
    let file_path = match frame.get("file_path") {
        Some(Value::String(p)) => p.clone(),
        Some(_) => return Err((key("file_path"), "expected a string".into())),
        None => return Err((key("file_path"), "missing: every frame names its image".into())),
    };
    let matrix = frame.get("transform_matrix").ok_or_else(|| (key("transform_matrix"), "missing".into()))?;
    let camera_to_world = rigid_matrix(matrix).map_err(|m| (key("transform_matrix"), m.to_string()))?;
    let (fx, fy, cx, cy, width, height) = intrinsics(&lens, top, size).map_err(|(k, m)| (key(k), m))?;
    let fov_y_degrees = lens.fov_y.or(top.fov_y);
    let path = |key: &str| frame.get(key).and_then(|v| v.as_str()).map(str::to_string);
    let (depth_file_path, mask_path) = (path("depth_file_path"), path("mask_path"));
    Ok(TransformsView {
        file_path,
        fx,
        fy,
        cx,
        cy,
        width,
        height,
        camera_to_world,
        fov_y_degrees,
        depth_file_path,
        mask_path,
    })
}

/// The intrinsics one level (top or frame) gives.
#[derive(Debug, Default)]
struct Lens {
    fl_x: Option<f64>,
    angle_x: Option<f64>,
    fl_y: Option<f64>,
    cx: Option<f64>,
    cy: Option<f64>,
    w: Option<u32>,
    h: Option<u32>,
    /// `vkshade_fov_y`.
    fov_y: Option<f64>,
    /// The first non-zero distortion coefficient, by key.
    distortion: Option<(&'static str, f64)>,
    camera_model: Option<String>,
}

const DISTORTION_KEYS: [&str; 6] = ["k1", "k2", "k3", "k4", "p1", "p2"];
const PINHOLE_MODELS: [&str; 5] = ["SIMPLE_PINHOLE", "PINHOLE", "SIMPLE_RADIAL", "RADIAL", "OPENCV"];

impl Lens {
    fn read(obj: &Map<String, Value>, prefix: &str) -> Result<Lens, Failure> {
        let number = |k: &'static str| -> Result<Option<f64>, Failure> {
            match obj.get(k) {
                None | Some(Value::Null) => Ok(None),
                Some(v) => match v.as_f64() {
                    Some(x) if x.is_finite() => Ok(Some(x)),
                    _ => Err((format!("{prefix}{k}"), format!("expected a finite number, got {v}"))),
                },
            }
        };
        let positive = |k: &'static str| match number(k)? {
            Some(x) if x <= 0.0 => Err((format!("{prefix}{k}"), format!("must be positive (got {x})"))),
            x => Ok(x),
        };
        let pixels = |k: &'static str| match positive(k)? {
            Some(x) if x.fract() != 0.0 || x > f64::from(u32::MAX) => {
                Err((format!("{prefix}{k}"), format!("must be a whole number of pixels (got {x})")))
            }
            x => Ok(x.map(|x| x as u32)),
        };
        let angle_x = match positive("camera_angle_x")? {
            Some(a) if a >= std::f64::consts::PI => {
                return Err((
                    format!("{prefix}camera_angle_x"),
                    format!("must be below π radians (got {a})"),
                ));
            }
            a => a,
        };
        let mut distortion = None;
        for k in DISTORTION_KEYS {
            if let Some(x) = number(k)?.filter(|&x| x != 0.0) {
                distortion = distortion.or(Some((k, x)));
            }
        }
        if let Some(Value::Array(params)) = obj.get("distortion_params") {
            let first = params.iter().find_map(|p| p.as_f64().filter(|&x| x != 0.0));
            distortion = distortion.or(first.map(|x| ("distortion_params", x)));
        }
        Ok(Lens {
            fl_x: positive("fl_x")?,
            angle_x,
            fl_y: positive("fl_y")?,
            cx: number("cx")?,
            cy: number("cy")?,
            w: pixels("w")?,
            h: pixels("h")?,
            fov_y: positive("vkshade_fov_y")?,
            distortion,
            camera_model: obj.get("camera_model").and_then(Value::as_str).map(str::to_string),
        })
    }
}

/// `(fx, fy, cx, cy, width, height)` in vkshade's convention for a frame's lens over the
/// top level's, at the output size; a failure names the key relative to the frame.
#[allow(clippy::type_complexity)]
fn intrinsics(
    frame: &Lens,
    top: &Lens,
    size: Option<(u32, u32)>,
) -> Result<(f64, f64, f64, f64, u32, u32), (&'static str, String)> {
    enum Focal {
        Pixels(f64),
        Angle(f64),
    }
    let level = |l: &Lens| l.fl_x.map(Focal::Pixels).or(l.angle_x.map(Focal::Angle));
    let focal = level(frame)
        .or_else(|| level(top))
        .ok_or(("fl_x", "no focal length: give fl_x or camera_angle_x".into()))?;
    let fl_y = frame.fl_y.or(top.fl_y);
    let (cx, cy) = (frame.cx.or(top.cx), frame.cy.or(top.cy));
    let file_size = frame.w.or(top.w).zip(frame.h.or(top.h));
    let in_pixels = matches!(focal, Focal::Pixels(_)) || fl_y.is_some() || cx.is_some() || cy.is_some();
    let (w, h) = match (file_size, size) {
        (Some(s), _) => s,
        (None, Some(s)) if !in_pixels => s,
        (None, _) => {
            let missing = if frame.w.or(top.w).is_none() { "w" } else { "h" };
            let why = if in_pixels {
                "the intrinsics are in pixels of an image of unknown size"
            } else {
                "no size was given instead"
            };
            return Err((missing, format!("missing: the image size is w and h ({why})")));
        }
    };
    let (w_file, h_file) = (f64::from(w), f64::from(h));
    let fx = match focal {
        Focal::Pixels(fx) => fx,
        Focal::Angle(a) => 0.5 * w_file / (0.5 * a).tan(),
    };
    let fy = fl_y.unwrap_or(fx);
    // Corner-based until the end, where resizing is a plain scale.
    let (mut cx, mut cy) = (cx.unwrap_or(0.5 * w_file), cy.unwrap_or(0.5 * h_file));
    let (mut fx, mut fy) = (fx, fy);
    let (width, height) = size.unwrap_or((w, h));
    if (width, height) != (w, h) {
        let (w_out, h_out) = (f64::from(width), f64::from(height));
        (fx, cx) = (fx * w_out / w_file, cx * w_out / w_file);
        (fy, cy) = (fy * h_out / h_file, cy * h_out / h_file);
    }
    Ok((fx, fy, cx - HALF_PIXEL, cy - HALF_PIXEL, width, height))
}

/// What is wrong with a `transform_matrix`.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
enum MatrixError {
    /// Not 4 rows of 4 numbers: `what` says what it is instead.
    #[error("must be 4 rows of 4 numbers ({what})")]
    Shape { what: String },
    /// An element that is no finite number.
    #[error("[{row}][{column}] is {value}, not a number")]
    NotANumber { row: usize, column: usize, value: Value },
    /// A last row other than `[0, 0, 0, 1]`.
    #[error("the last row must be [0, 0, 0, 1] (got {last:?})")]
    LastRow { last: [f64; 4] },
    /// A 3×3 part that is not orthonormal.
    #[error(
        "not a rotation and a translation: the 3×3 part is {deviation:.1e} from orthonormal \
         (at most {RIGID_TOLERANCE:.0e}; a scale is not allowed)"
    )]
    NotRigid { deviation: f64 },
    /// A 3×3 part that mirrors.
    #[error("the 3×3 part is a reflection (determinant −1), not a rotation")]
    Reflection,
}

/// A 4×4 camera-to-world matrix that is a rotation and a translation, last row exact.
fn rigid_matrix(value: &Value) -> Result<[[f64; 4]; 4], MatrixError> {
    let shape = |what: String| MatrixError::Shape { what };
    let rows = value.as_array().ok_or_else(|| shape(format!("got {value}")))?;
    if rows.len() != 4 {
        return Err(shape(format!("got {} rows", rows.len())));
    }
    let mut m = [[0.0; 4]; 4];
    for (r, row) in rows.iter().enumerate() {
        let row =
            row.as_array().filter(|row| row.len() == 4).ok_or_else(|| shape(format!("row {r} is {row}")))?;
        for (c, v) in row.iter().enumerate() {
            m[r][c] = v.as_f64().filter(|x| x.is_finite()).ok_or_else(|| MatrixError::NotANumber {
                row: r,
                column: c,
                value: v.clone(),
            })?;
        }
    }
    let last = m[3];
    if (0..4).any(|c| (last[c] - f64::from(u8::from(c == 3))).abs() > RIGID_TOLERANCE) {
        return Err(MatrixError::LastRow { last });
    }
    m[3] = [0.0, 0.0, 0.0, 1.0];
    let mut deviation: f64 = 0.0;
    for i in 0..3 {
        for j in 0..3 {
            let dot: f64 = (0..3).map(|k| m[k][i] * m[k][j]).sum();
            deviation = deviation.max((dot - f64::from(u8::from(i == j))).abs());
        }
    }
    if deviation > RIGID_TOLERANCE {
        return Err(MatrixError::NotRigid { deviation });
    }
    let det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
        - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
        + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
    if det < 0.0 {
        return Err(MatrixError::Reflection);
    }
    Ok(m)
}

/// What the file asks for that a pinhole render cannot give: the first of each kind.
#[derive(Default)]
struct Notes {
    distortion: Option<String>,
    camera_model: Option<String>,
}

impl Notes {
    fn note(&mut self, lens: &Lens, place: &str) {
        if let (None, Some((key, x))) = (&self.distortion, lens.distortion) {
            self.distortion = Some(format!("{key} = {x} in {place}"));
        }
        if let (None, Some(model)) = (&self.camera_model, &lens.camera_model) {
            if !PINHOLE_MODELS.contains(&model.as_str()) {
                self.camera_model = Some(format!("{model} in {place}"));
            }
        }
    }

    fn warnings(self) -> Vec<String> {
        let distortion = self
            .distortion
            .map(|d| format!("lens distortion is ignored ({d}): vkshade renders pinhole images"));
        let model = self.camera_model.map(|m| format!("camera_model {m} is read as a pinhole camera"));
        distortion.into_iter().chain(model).collect()
    }
}

#[derive(Serialize, PartialEq)]
struct LensOut {
    fl_x: f64,
    fl_y: f64,
    cx: f64,
    cy: f64,
    w: u32,
    h: u32,
    #[serde(skip_serializing_if = "Option::is_none")]
    vkshade_fov_y: Option<f64>,
}

impl LensOut {
    fn of(v: &TransformsView) -> LensOut {
        LensOut {
            fl_x: v.fx,
            fl_y: v.fy,
            cx: v.cx + HALF_PIXEL,
            cy: v.cy + HALF_PIXEL,
            w: v.width,
            h: v.height,
            vkshade_fov_y: v.fov_y_degrees,
        }
    }
}

#[derive(Serialize)]
struct FileOut<'a> {
    camera_model: &'static str,
    #[serde(flatten, skip_serializing_if = "Option::is_none")]
    lens: Option<LensOut>,
    k1: f64,
    k2: f64,
    p1: f64,
    p2: f64,
    frames: Vec<FrameOut<'a>>,
}

#[derive(Serialize)]
struct FrameOut<'a> {
    file_path: &'a str,
    #[serde(skip_serializing_if = "Option::is_none")]
    depth_file_path: Option<&'a str>,
    #[serde(skip_serializing_if = "Option::is_none")]
    mask_path: Option<&'a str>,
    transform_matrix: [[f64; 4]; 4],
    #[serde(flatten, skip_serializing_if = "Option::is_none")]
    lens: Option<LensOut>,
}

/// The transforms.json of `views`, pretty-printed: the intrinsics at the top level when all
/// views share them, else in every frame (never both, where nerfstudio and instant-ngp would
/// disagree on which wins). `file_path`s are written as given: make them relative to the
/// file's directory with [`relative_path`]. Values must be finite (they come from cameras).
/// f64s print in shortest round-trip form, so [`parse`] gives back the same values; `cx`, `cy`
/// come back bit-identical when they are f32 values (adding 0.5 to them is exact in f64).
pub fn write(views: &[TransformsView]) -> String {
    let shared =
        views.first().map(LensOut::of).filter(|first| views.iter().all(|v| LensOut::of(v) == *first));
    let per_frame = shared.is_none();
    let frames = views
        .iter()
        .map(|v| FrameOut {
            file_path: &v.file_path,
            depth_file_path: v.depth_file_path.as_deref(),
            mask_path: v.mask_path.as_deref(),
            transform_matrix: v.camera_to_world,
            lens: per_frame.then(|| LensOut::of(v)),
        })
        .collect();
    let file = FileOut { camera_model: "OPENCV", lens: shared, k1: 0.0, k2: 0.0, p1: 0.0, p2: 0.0, frames };
    let mut text = serde_json::to_string_pretty(&file).expect("a map of numbers and strings serialises");
    text.push('\n');
    text
}

/// Writes [`write()`]'s text to `path` atomically.
pub fn save(path: &Path, views: &[TransformsView]) -> Result<()> {
    crate::output::write(path, write(views).as_bytes())
}

/// `target` relative to the directory `base`, with `/` separators, worked out from the names
/// alone (no file system, no symlinks). `None` when the names cannot say: one absolute and
/// one relative, a `..` in `base` past the common part, or a name that is not UTF-8.
pub fn relative_path(target: &Path, base: &Path) -> Option<String> {
    if target.is_absolute() != base.is_absolute() {
        return None;
    }
    let (target, base) = (named_parts(target), named_parts(base));
    let common = target.iter().zip(&base).take_while(|(a, b)| a == b).count();
    if base[common..].contains(&Component::ParentDir) {
        return None;
    }
    let mut out: Vec<&str> = vec![".."; base.len() - common];
    for c in &target[common..] {
        out.push(c.as_os_str().to_str()?);
    }
    Some(if out.is_empty() { ".".to_string() } else { out.join("/") })
}

fn named_parts(path: &Path) -> Vec<Component<'_>> {
    path.components().filter(|c| *c != Component::CurDir).collect()
}

#[cfg(test)]
#[path = "transforms_tests.rs"]
mod tests;

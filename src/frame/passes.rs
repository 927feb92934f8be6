//! Render passes: what a frame can hold besides its colour — depth, distance, normals,
//! positions, object and material IDs, coverage, and each term of the shading equation — all
//! from the same draw, aligned pixel for pixel.
//!
//! A [`Passes`] set travels with [`crate::frame::RenderOptions`] into the render pass (which colour
//! attachments exist), the target (their images) and the readback (their buffers); the frame
//! comes back with one [`PassImage`] per pass asked for. How each is made:
//!
//! | pass | attachment ([`crate::frame::attachments::PassAttachment`]) | with 4 samples |
//! |---|---|---|
//! | `color` | the colour target | resolved (averaged) |
//! | `position` | `RGBA32UI` `PositionId`: the position's float bits, xyz | one sample's (see below) |
//! | `depth`, `distance` | from `position` and the camera, on the host | one sample's |
//! | `normal` | `RGBA32UI` `NormalMaterial`: the normal's float bits, xyz | one sample's |
//! | `object_id` | the [`id_word`] in `PositionId`'s w | one sample's |
//! | `material_id` | `NormalMaterial`'s w | one sample's |
//! | `mask` | covered samples / samples, from the ID word | the fraction covered |
//! | `emissive` … `specular` | `RGBA32F` `Terms0..2`, twelve channels packed ([`term_word`]) | resolved (averaged) |
//!
//! **Which sample.** With 4 samples the labels (`object_id`, `material_id`) and the geometry
//! (`position`, `depth`, `distance`, `normal`) are never averaged: a second subpass takes,
//! for each pixel, the first covered sample in Vulkan's sample order 0, 1, 2, 3 (covered: its
//! ID word is not 0), and its values. The fragment shader runs once per pixel, at the pixel
//! centre, so that sample's values are those of the triangle that covers it, evaluated at the
//! centre.

use crate::error::UnknownName;
use std::fmt;

use crate::frame::attachments::{DEPTH_CLEAR, PassGroups, id_word, term_word};

/// One render pass.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Pass {
    /// What is rendered today: RGBA (8-bit for PNG, linear float for EXR and `.npy`).
    Color,
    /// Distance along the camera's view axis, in scene units; `+inf` on background.
    Depth,
    /// Euclidean distance from the eye; `+inf` on background.
    Distance,
    /// World-space shading normal as the lighting used it (after the two-sided flip); 0 on
    /// background.
    Normal,
    /// World-space surface position; 0 on background.
    Position,
    /// 1-based index of the scene's `[[objects]]` entry; 0 on background.
    ObjectId,
    /// 1-based index of the material; 0 on background.
    MaterialId,
    /// Coverage: 1 covered, 0 not, fractional only with 4 samples.
    Mask,
    /// `k_e`, linear, unclamped.
    Emissive,
    /// `k_a·I_La + Σ f_att·f_spot·k_a·I_a,j`, linear, unclamped.
    Ambient,
    /// `Σ f_att·f_spot·B·k_d·I_d,j·(N·L)`, linear, unclamped.
    Diffuse,
    /// `Σ f_att·f_spot·B·k_s·I_s,j·S`, linear, unclamped.
    Specular,
}

/// How a pass's values are stored.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PassType {
    /// 32-bit floats: geometry (position, normal, depth) and the shading terms.
    F32,
    /// 32-bit unsigned integers: the ID passes.
    U32,
}

impl Pass {
    /// Every pass, in the order files list them.
    pub const ALL: [Pass; 12] = [
        Pass::Color,
        Pass::Depth,
        Pass::Distance,
        Pass::Normal,
        Pass::Position,
        Pass::ObjectId,
        Pass::MaterialId,
        Pass::Mask,
        Pass::Emissive,
        Pass::Ambient,
        Pass::Diffuse,
        Pass::Specular,
    ];

    /// The four term passes, in the equation's order.
    pub const TERMS: [Pass; 4] = [Pass::Emissive, Pass::Ambient, Pass::Diffuse, Pass::Specular];

    /// The name on the command line, in `passes = [...]` and in file names.
    pub fn name(self) -> &'static str {
        match self {
            Pass::Color => "color",
            Pass::Depth => "depth",
            Pass::Distance => "distance",
            Pass::Normal => "normal",
            Pass::Position => "position",
            Pass::ObjectId => "object_id",
            Pass::MaterialId => "material_id",
            Pass::Mask => "mask",
            Pass::Emissive => "emissive",
            Pass::Ambient => "ambient",
            Pass::Diffuse => "diffuse",
            Pass::Specular => "specular",
        }
    }

    /// Values per pixel (colour: RGBA).
    pub fn channels(self) -> usize {
        match self {
            Pass::Color => 4,
            Pass::Depth | Pass::Distance | Pass::ObjectId | Pass::MaterialId | Pass::Mask => 1,
            Pass::Normal
            | Pass::Position
            | Pass::Emissive
            | Pass::Ambient
            | Pass::Diffuse
            | Pass::Specular => 3,
        }
    }

    /// Float or integer values.
    pub fn value_type(self) -> PassType {
        match self {
            Pass::ObjectId | Pass::MaterialId => PassType::U32,
            _ => PassType::F32,
        }
    }

    /// Whether it is a label (an ID): never averaged, never filtered, shown in false colour.
    pub fn is_id(self) -> bool {
        self.value_type() == PassType::U32
    }

    /// Whether 4-sample renders average it (else one sample's value is taken).
    pub fn averaged(self) -> bool {
        matches!(
            self,
            Pass::Color | Pass::Mask | Pass::Emissive | Pass::Ambient | Pass::Diffuse | Pass::Specular
        )
    }

    /// Whether it needs the geometry attachments (position, normal and IDs).
    pub fn needs_geometry(self) -> bool {
        matches!(
            self,
            Pass::Depth
                | Pass::Distance
                | Pass::Normal
                | Pass::Position
                | Pass::ObjectId
                | Pass::MaterialId
                | Pass::Mask
        )
    }

    /// Whether it is one of the term passes.
    pub fn is_term(self) -> bool {
        Pass::TERMS.contains(&self)
    }

    /// The value a pixel no triangle covers holds.
    pub fn background(self) -> f32 {
        match self {
            Pass::Depth | Pass::Distance => f32::INFINITY,
            _ => 0.0,
        }
    }

    fn bit(self) -> u16 {
        1 << (self as u16)
    }
}

impl fmt::Display for Pass {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Pass {
    type Err = UnknownName;

    fn from_str(s: &str) -> Result<Pass, UnknownName> {
        UnknownName::lookup(s, &Pass::ALL, Pass::name, "pass", "known")
    }
}

/// A list of passes that names no set.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum PassesError {
    /// A name that is no pass.
    #[error("{0}")]
    Unknown(#[from] UnknownName),
    /// A pass named twice.
    #[error("pass `{name}` is listed twice")]
    Twice {
        /// The pass's name.
        name: String,
    },
    /// No name at all.
    #[error("no pass named")]
    Empty,
}

/// A set of passes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Passes(u16);

impl Passes {
    /// No pass.
    pub const NONE: Passes = Passes(0);
    /// Colour only: what a render is unless more is asked for.
    pub const COLOR: Passes = Passes(1);

    /// Every pass.
    pub fn all() -> Passes {
        Pass::ALL.into_iter().collect()
    }

    /// Whether `pass` is in the set.
    pub fn contains(self, pass: Pass) -> bool {
        self.0 & pass.bit() != 0
    }

    /// The set with `pass` added.
    pub fn with(self, pass: Pass) -> Passes {
        Passes(self.0 | pass.bit())
    }

    /// The set with `pass` removed.
    pub fn without(self, pass: Pass) -> Passes {
        Passes(self.0 & !pass.bit())
    }

    /// Whether the set is empty.
    pub fn is_empty(self) -> bool {
        self.0 == 0
    }

    /// Number of passes.
    pub fn len(self) -> usize {
        self.0.count_ones() as usize
    }

    /// The passes, in [`Pass::ALL`] order.
    pub fn iter(self) -> impl Iterator<Item = Pass> {
        Pass::ALL.into_iter().filter(move |&p| self.contains(p))
    }

    /// Whether any pass needs the geometry attachments (position, normal, IDs).
    pub fn needs_geometry(self) -> bool {
        self.iter().any(Pass::needs_geometry)
    }

    /// Whether any term pass is in the set.
    pub fn needs_terms(self) -> bool {
        self.iter().any(Pass::is_term)
    }

    /// The groups of attachments these passes need.
    pub(crate) fn groups(self) -> PassGroups {
        PassGroups { geometry: self.needs_geometry(), terms: self.needs_terms() }
    }

    /// Parses a comma-separated list (`color,depth,normal`; `all`: every pass); an empty list
    /// is an error.
    ///
    /// ```
    /// use vkshade::frame::{Pass, Passes};
    ///
    /// let passes = Passes::parse_list("color, depth, object_id").unwrap();
    /// assert!(passes.contains(Pass::Depth) && !passes.contains(Pass::Normal));
    /// assert_eq!(passes, [Pass::Color, Pass::Depth, Pass::ObjectId].into_iter().collect());
    /// assert!(Passes::parse_list("colour").is_err()); // the error lists the names there are
    /// ```
    pub fn parse_list(list: &str) -> Result<Passes, PassesError> {
        Self::named(list.split(',').map(str::trim))
    }

    /// The set of the passes named; unknown and repeated names are errors.
    pub fn named<'a>(names: impl IntoIterator<Item = &'a str>) -> Result<Passes, PassesError> {
        let mut set = Passes::NONE;
        for name in names {
            if name == "all" {
                set = Passes::all();
                continue;
            }
            let pass: Pass = name.parse()?;
            if set.contains(pass) {
                return Err(PassesError::Twice { name: name.to_string() });
            }
            set = set.with(pass);
        }
        if set.is_empty() {
            return Err(PassesError::Empty);
        }
        Ok(set)
    }

    /// The names, comma-separated.
    pub fn names(self) -> String {
        self.iter().map(Pass::name).collect::<Vec<_>>().join(",")
    }
}

impl Default for Passes {
    fn default() -> Self {
        Passes::COLOR
    }
}

impl FromIterator<Pass> for Passes {
    fn from_iter<I: IntoIterator<Item = Pass>>(iter: I) -> Passes {
        iter.into_iter().fold(Passes::NONE, Passes::with)
    }
}

/// The values of one pass, row-major, row 0 at the top, [`Pass::channels`] per pixel.
#[derive(Debug, Clone, PartialEq)]
pub enum PassData {
    /// The values of a [`PassType::F32`] pass.
    F32(Vec<f32>),
    /// The values of a [`PassType::U32`] pass.
    U32(Vec<u32>),
}

/// One pass of a frame.
#[derive(Debug, Clone, PartialEq)]
pub struct PassImage {
    /// Which pass this is.
    pub pass: Pass,
    /// Pixels per row, the frame's.
    pub width: u32,
    /// Rows, the frame's.
    pub height: u32,
    /// `width × height × pass.channels()` values of the pass's [`PassType`].
    pub data: PassData,
}

impl PassImage {
    /// A pass image of `data`, which must hold `width`×`height`×channels values of the pass's type.
    pub fn new(pass: Pass, width: u32, height: u32, data: PassData) -> PassImage {
        let n = width as usize * height as usize * pass.channels();
        let (len, ty) = match &data {
            PassData::F32(v) => (v.len(), PassType::F32),
            PassData::U32(v) => (v.len(), PassType::U32),
        };
        assert_eq!(len, n, "{pass}: {width}x{height}x{} values", pass.channels());
        assert_eq!(ty, pass.value_type(), "{pass}: value type");
        PassImage { pass, width, height, data }
    }

    /// The colour pass of float pixels (linear RGBA); `None` for 8-bit pixels.
    pub fn color(view: crate::frame::pixels::PixelView) -> Option<PassImage> {
        (view.format == crate::frame::pixels::PixelFormat::Rgba32Float).then(|| {
            let floats: Vec<f32> = bytemuck::pod_collect_to_vec(view.bytes);
            PassImage::new(Pass::Color, view.width, view.height, PassData::F32(floats))
        })
    }

    /// Values per pixel.
    pub fn channels(&self) -> usize {
        self.pass.channels()
    }

    /// The float values (panics for an ID pass).
    pub fn f32s(&self) -> &[f32] {
        match &self.data {
            PassData::F32(v) => v,
            PassData::U32(_) => panic!("{} holds integers", self.pass),
        }
    }

    /// The integer values (panics for a float pass).
    pub fn u32s(&self) -> &[u32] {
        match &self.data {
            PassData::U32(v) => v,
            PassData::F32(_) => panic!("{} holds floats", self.pass),
        }
    }

    /// The values of pixel `(x, y)`, as f32 (IDs converted).
    pub fn pixel(&self, x: u32, y: u32) -> Vec<f32> {
        let c = self.channels();
        let i = (y as usize * self.width as usize + x as usize) * c;
        match &self.data {
            PassData::F32(v) => v[i..i + c].to_vec(),
            PassData::U32(v) => v[i..i + c].iter().map(|&u| u as f32).collect(),
        }
    }
}

/// Where the camera is, for the `depth` and `distance` passes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Viewpoint {
    /// The eye, in world space.
    pub eye: [f64; 3],
    /// The unit view axis (the way the camera looks), in world space.
    pub forward: [f64; 3],
}

impl Viewpoint {
    /// The viewpoint of `camera`.
    pub fn of(camera: &crate::camera::Camera) -> Viewpoint {
        let forward = -camera.orientation().z_axis;
        Viewpoint {
            eye: camera.eye().as_dvec3().to_array(),
            forward: forward.as_dvec3().normalize().to_array(),
        }
    }

    /// Distance of `p` along the view axis, and from the eye, in f64 rounded once to f32.
    fn depth_and_distance(&self, p: &[f32]) -> (f32, f32) {
        let d = [0, 1, 2].map(|k| p[k] as f64 - self.eye[k]);
        let along = d[0] * self.forward[0] + d[1] * self.forward[1] + d[2] * self.forward[2];
        let distance = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        (along as f32, distance as f32)
    }
}

/// The pass attachments' final single-sample values (four 32-bit channels per pixel, as
/// read back; `crate::frame::attachments::PassAttachment`), from which both renderers make their
/// passes — so the derived ones (depth, distance, mask) are computed by the same code.
pub(crate) struct Attachments<'a> {
    pub width: u32,
    pub height: u32,
    pub samples: u32,
    pub viewpoint: Viewpoint,
    /// The D32 depth buffer (single-sample, read back for the terms without the geometry
    /// attachments): where it is still the clear value, no triangle is.
    pub depth: Option<&'a [f32]>,
    /// Which pixels a triangle covers, found from the attachments by the first pass made.
    pub coverage: &'a std::sync::OnceLock<Vec<bool>>,
    /// The geometry attachments ([`crate::frame::attachments::PassAttachment::GEOMETRY`]): the
    /// position's bits and the [`id_word`], then the normal's bits and the material ID.
    pub geometry: Option<[&'a [u32]; 2]>,
    /// The term attachments ([`crate::frame::attachments::PassAttachment::TERMS`]): emissive, ambient,
    /// diffuse and specular packed, four channels per pixel in each ([`term_word`]).
    pub terms: Option<[&'a [f32]; 3]>,
}

/// Every part of a group of attachments, or `None` if one is missing (a group is made whole).
pub(crate) fn all_present<T, const N: usize>(parts: [Option<T>; N]) -> Option<[T; N]> {
    if parts.iter().any(Option::is_none) {
        return None;
    }
    Some(parts.map(|p| p.expect("checked above")))
}

impl Attachments<'_> {
    /// The image of `pass` (not colour), or `None` if its attachment was not rendered.
    pub fn pass(&self, pass: Pass) -> Option<PassImage> {
        let n = self.width as usize * self.height as usize;
        let rendered = match pass {
            Pass::Color => false,
            Pass::Emissive | Pass::Ambient | Pass::Diffuse | Pass::Specular => self.terms.is_some(),
            _ => self.geometry.is_some(),
        };
        if !rendered {
            return None;
        }
        let ids = || self.ids();
        let covered = self.covered();
        let covered = |i: usize| covered[i];
        // The xyz of the covered pixels' float bits, 0 elsewhere; `+ 0.0` turns −0 into +0.
        let xyz = |words: &[u32]| -> Vec<f32> {
            let mut out = vec![0.0; 3 * n];
            for (i, (o, c)) in out.chunks_exact_mut(3).zip(words.chunks_exact(4)).enumerate() {
                if covered(i) {
                    o.copy_from_slice(&[0, 1, 2].map(|k| f32::from_bits(c[k]) + 0.0));
                }
            }
            out
        };
        let data = match pass {
            Pass::Color => return None,
            Pass::Depth | Pass::Distance => {
                let [g, _] = self.geometry?;
                let values = g.chunks_exact(4).enumerate().map(|(i, p)| {
                    if !covered(i) {
                        return f32::INFINITY;
                    }
                    let p = [0, 1, 2, 3].map(|k| f32::from_bits(p[k]));
                    let (along, distance) = self.viewpoint.depth_and_distance(&p);
                    if pass == Pass::Depth { along } else { distance }
                });
                PassData::F32(values.collect())
            }
            Pass::Normal => PassData::F32(xyz(self.geometry?[1])),
            Pass::Position => PassData::F32(xyz(self.geometry?[0])),
            Pass::ObjectId => PassData::U32(ids()?.map(|id| id.map_or(0, |(object, _)| object)).collect()),
            Pass::MaterialId => {
                let [_, g] = self.geometry?;
                PassData::U32(
                    g.chunks_exact(4).enumerate().map(|(i, p)| if covered(i) { p[3] } else { 0 }).collect(),
                )
            }
            Pass::Mask => {
                let fraction =
                    |id: Option<(u32, u32)>| id.map_or(0.0, |(_, k)| k as f32 / self.samples as f32);
                PassData::F32(ids()?.map(fraction).collect())
            }
            Pass::Emissive | Pass::Ambient | Pass::Diffuse | Pass::Specular => {
                PassData::F32(self.term(pass)?)
            }
        };
        debug_assert!(match &data {
            PassData::F32(v) => v.len() == n * pass.channels(),
            PassData::U32(v) => v.len() == n,
        });
        Some(PassImage::new(pass, self.width, self.height, data))
    }

    /// The object and sample-coverage IDs of each pixel (`id_word`), if the geometry was
    /// rendered.
    fn ids(&self) -> Option<impl Iterator<Item = Option<(u32, u32)>> + '_> {
        self.geometry.map(|[g, _]| g.iter().skip(3).step_by(4).map(|&w| id_word::decode(w)))
    }

    /// Whether a triangle covers each pixel, found once. Where no triangle is — an ID word
    /// that says so (`id_word`: cleared with the colour's clear value with 1 sample, zeros with
    /// 4), else the depth buffer's clear value (terms alone, 1 sample) — a value is the
    /// background's: the device clears no pass attachment but these and the 4-sample terms.
    fn covered(&self) -> &[bool] {
        let n = self.width as usize * self.height as usize;
        self.coverage.get_or_init(|| match (self.ids(), self.samples, self.depth) {
            (Some(ids), _, _) => ids.map(|id| id.is_some()).collect(),
            (None, 1, Some(depth)) => depth.iter().map(|&z| z < DEPTH_CLEAR).collect(),
            (None, 1, None) => panic!("single-sample terms need the depth buffer for their coverage"),
            (None, _, _) => vec![true; n], // 4-sample terms alone: cleared and resolved
        })
    }

    /// The RGB of term pass `pass` at the covered pixels, 0 elsewhere, if the terms were
    /// rendered.
    fn term(&self, pass: Pass) -> Option<Vec<f32>> {
        let n = self.width as usize * self.height as usize;
        let k = Pass::TERMS.iter().position(|&t| t == pass)?;
        let (terms, covered) = (self.terms?, self.covered());
        let words = [0, 1, 2].map(|c| term_word(k, c));
        // `+ 0.0` makes −0 +0: a sum's sign of zero depends on an order of operations that the
        // shader compiler may change, and a contribution of −0 means nothing.
        let mut out = vec![0.0; 3 * n];
        for (i, o) in out.chunks_exact_mut(3).enumerate().filter(|&(i, _)| covered[i]) {
            for (o, &(a, c)) in o.iter_mut().zip(&words) {
                *o = terms[a][4 * i + c] + 0.0;
            }
        }
        Some(out)
    }

    /// The images of every pass of `passes` but colour.
    pub fn passes(&self, passes: Passes) -> Vec<PassImage> {
        passes.iter().filter_map(|p| self.pass(p)).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_lists_parse() {
        for p in Pass::ALL {
            assert_eq!(p.name().parse::<Pass>(), Ok(p));
        }
        let set = Passes::parse_list("color, depth,object_id").unwrap();
        assert_eq!(set.iter().collect::<Vec<_>>(), [Pass::Color, Pass::Depth, Pass::ObjectId]);
        assert_eq!(set.names(), "color,depth,object_id");
        assert!(set.needs_geometry() && !set.needs_terms());
        assert!(
            Passes::parse_list("color,colour").unwrap_err().to_string().contains("unknown pass `colour`")
        );
        assert_eq!(Passes::parse_list("depth,depth"), Err(PassesError::Twice { name: "depth".into() }));
        assert!(Passes::parse_list("").is_err());
        assert_eq!(Passes::parse_list("all"), Ok(Passes::all()));
        assert_eq!(Passes::all().len(), 12);
        assert!(!Passes::COLOR.needs_geometry() && !Passes::COLOR.needs_terms());
    }

    #[test]
    fn ids_are_integers_and_never_averaged() {
        for p in Pass::ALL {
            if p.is_id() {
                assert!(!p.averaged());
            }
        }
        assert_eq!(Pass::Depth.background(), f32::INFINITY);
        let img = PassImage::new(Pass::ObjectId, 2, 1, PassData::U32(vec![0, 3]));
        assert_eq!(img.pixel(1, 0), [3.0]);
    }
}

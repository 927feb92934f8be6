//! Holding the Vulkan output to the CPU reference: one scene rendered both ways, compared, and
//! judged — the core of `vkshade check` and of the conformance suite in `tests/`.
//!
//! Two tiers. **Tolerant** (every device): the gates of [`crate::check::compare`] per interpolation
//! mode, coverage mismatches only inside the edge band, depth within [`DEPTH_TOLERANCE`].
//! **Exact** (a lavapipe the reference has a [`Profile`] of): additionally every colour
//! byte or float bit and every depth bit identical, band included — this is what catches a
//! tie-breaking (fill-rule) error, which lives entirely inside the band. [`select`] decides,
//! from the device's driver properties, which tier a device gets and which profile the
//! reference renders with.

use std::fmt;
use std::path::Path;

use crate::check::compare::{self, DEPTH_TOLERANCE, ExactDiff, Masks, Metrics, PassDiff};
use crate::error::Result;
use crate::frame::{Frame, Pixels, RenderOptions};
use crate::reference::profile::{LavapipeVersion, PROFILES, Profile};
use crate::reference::{self, Rendered};
use crate::renderer::Renderer;
use crate::scene::Scene;
use crate::vulkan::adapter::AdapterInfo;

/// How strictly a device is held to the reference.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Tier {
    /// Bit for bit, as well as the tolerant gates.
    Exact,
    /// The tolerant gates only.
    Tolerant,
}

impl Tier {
    /// Exact where the reference has a profile of the device, else tolerant ([`select`]).
    pub fn for_device(adapter: &AdapterInfo) -> Tier {
        select(adapter).tier
    }
}

/// How a device is held to the reference: the tier, the profile the reference renders with,
/// and why.
#[derive(Debug, Clone)]
pub struct Selection {
    /// How strictly the device is held.
    pub tier: Tier,
    /// The driver behaviour the reference emulates for this device.
    pub profile: &'static Profile,
    /// In words, for the line that says which tier ran.
    pub reason: String,
}

impl fmt::Display for Selection {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let tier = match self.tier {
            Tier::Exact => "exact",
            Tier::Tolerant => "tolerant",
        };
        write!(f, "{tier} tier ({})", self.reason)
    }
}

/// The one place a device's driver decides its tier: exact for a lavapipe
/// (`driverID = MESA_LLVMPIPE`) whose `driverInfo` names a Mesa release and LLVM the reference
/// has a [`Profile`] of; tolerant for everything else, rendered with the nearest profile.
pub fn select(adapter: &AdapterInfo) -> Selection {
    let newest = PROFILES.last().expect("at least one profile");
    let driver = if adapter.driver_info.is_empty() { "no driverInfo" } else { adapter.driver_info.as_str() };
    if !adapter.is_lavapipe() {
        let reason = format!("{} ({driver}) is not lavapipe, which the reference follows", adapter.name);
        return Selection { tier: Tier::Tolerant, profile: newest, reason };
    }
    let Some(version) = LavapipeVersion::parse(&adapter.driver_info) else {
        let reason = format!("lavapipe with an unknown version ({driver})");
        return Selection { tier: Tier::Tolerant, profile: newest, reason };
    };
    match version.exact_profile() {
        Some(profile) => Selection {
            tier: Tier::Exact,
            profile,
            reason: format!("lavapipe {driver} has the reference's exact profile {profile}"),
        },
        None => Selection {
            tier: Tier::Tolerant,
            profile: version.nearest_profile(),
            reason: format!("lavapipe {driver} has no exact profile"),
        },
    }
}

/// One scene rendered both ways, and how far apart the results are.
pub struct Check {
    /// The CPU reference's rendering.
    pub expected: Rendered,
    /// The device's rendering.
    pub actual: Frame,
    /// Coverage and colour metrics of the difference.
    pub metrics: Metrics,
    /// Bit-level differences (the exact tier's gate).
    pub exact: ExactDiff,
    /// Largest depth difference outside the band (single-sample renders).
    pub max_depth_difference: Option<f32>,
    /// How each pass asked for (besides colour) differs.
    pub passes: Vec<PassDiff>,
    /// The tier the check was judged by.
    pub tier: Tier,
    /// Every bound that failed, in words; empty when the check passed.
    pub failures: Vec<String>,
}

impl Check {
    /// Whether every gate of the tier held.
    pub fn passed(&self) -> bool {
        self.failures.is_empty()
    }

    /// The heat map of the differences.
    pub fn heat_map(&self) -> image::RgbaImage {
        compare::heat_map(&self.expected.frame, &self.actual, &Masks::of(&self.expected))
    }

    /// Writes `<name>-expected.png`, `-actual.png` and `-diff.png` into `dir`.
    pub fn write_images(&self, dir: &Path, name: &str) -> Result<()> {
        std::fs::create_dir_all(dir).map_err(|e| crate::Error::io(dir, e))?;
        let file = |what: &str| dir.join(format!("{name}-{what}.png"));
        crate::output::save(&to_rgba8(&self.expected.frame.color), &file("expected"))?;
        crate::output::save(&to_rgba8(&self.actual.color), &file("actual"))?;
        crate::output::save(&Pixels::Rgba8(self.heat_map()), &file("diff"))
    }
}

impl std::fmt::Display for Check {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{}; bit-exact: {} pixels and {} depth values differ",
            self.metrics, self.exact.pixels, self.exact.depth_values
        )?;
        if let Some(dz) = self.max_depth_difference {
            write!(f, "; max |Δdepth| {dz:.2e}")?;
        }
        for p in &self.passes {
            write!(f, "; {p}")?;
        }
        if self.expected.clipped {
            f.write_str("; clipped")?;
        }
        Ok(())
    }
}

/// Renders `scene` on `renderer` and with the reference (as `selection.profile`), and judges
/// the difference at `selection.tier`. Depth is compared too for single-sample scenes, and
/// every pass of `options.passes`.
///
/// ```no_run
/// use vkshade::frame::RenderOptions;
/// use vkshade::renderer::{Renderer, RendererDesc};
/// use vkshade::scene::Scene;
///
/// # fn main() -> vkshade::Result<()> {
/// let mut renderer = Renderer::new(&RendererDesc::default())?;
/// let selection = vkshade::check::select(renderer.adapter()); // exact on a known lavapipe
/// let scene = Scene::demo();
/// let check = vkshade::check::check(&mut renderer, &scene, &RenderOptions::default(), &selection)?;
/// println!("{:?} tier: max {} LSB", selection.tier, check.metrics.max_lsb);
/// assert!(check.passed(), "{:?}", check.failures);
/// # Ok(())
/// # }
/// ```
pub fn check(
    renderer: &mut Renderer,
    scene: &Scene,
    options: &RenderOptions,
    selection: &Selection,
) -> Result<Check> {
    let tier = selection.tier;
    let options = RenderOptions { read_depth: scene.image.samples == 1, ..*options };
    let actual = renderer.render(scene, &options)?;
    let expected = reference::render_with_masks_as(scene, &options, selection.profile);
    let masks = Masks::of(&expected);
    let metrics = compare::compare(&expected.frame, &actual, &masks);
    let exact = compare::exact_diff(&expected.frame, &actual);
    let max_depth_difference = compare::max_depth_difference(&expected.frame, &actual, &masks);
    let mut failures = Vec::new();
    if let Err(e) = metrics.check(&compare::gate(scene.shading.interpolation)) {
        failures.push(e.to_string());
    }
    if let Some(dz) = max_depth_difference.filter(|&dz| dz > DEPTH_TOLERANCE) {
        failures.push(format!("max |Δdepth| {dz:.2e} (allowed {DEPTH_TOLERANCE:.0e})"));
    }
    if tier == Tier::Exact && exact != ExactDiff::default() {
        failures.push(format!(
            "not bit-exact: {} pixels and {} depth values differ",
            exact.pixels, exact.depth_values
        ));
    }
    let passes = compare::pass_diffs(&expected.frame, &actual, &masks);
    for p in &passes {
        if !p.within_tolerance() {
            failures.push(format!("{p} (allowed: {:.1}%)", 100.0 * compare::PASS_OUTLIERS));
        } else if tier == Tier::Exact && p.values > 0 {
            failures.push(format!("not bit-exact: {p}"));
        }
    }
    Ok(Check { expected, actual, metrics, exact, max_depth_difference, passes, tier, failures })
}

/// 8-bit pixels for a PNG: float frames are clamped and quantised (for looking, not judging).
fn to_rgba8(p: &Pixels) -> Pixels {
    match p {
        Pixels::Rgba8(_) => p.clone(),
        Pixels::Rgba32F(img) => Pixels::Rgba8(image::DynamicImage::ImageRgba32F(img.clone()).to_rgba8()),
    }
}

#[cfg(test)]
mod tests {
    use ash::vk;

    use super::*;
    use crate::reference::profile::{MESA_22_3, MESA_25_0};

    fn adapter(name: &str, driver_id: vk::DriverId, driver_info: &str) -> AdapterInfo {
        AdapterInfo {
            index: 0,
            name: name.into(),
            device_type: vk::PhysicalDeviceType::CPU,
            api_version: vk::API_VERSION_1_3,
            driver_version: 0,
            driver_info: driver_info.into(),
            driver_id,
            conformance_version: [1, 3, 1, 1],
            vendor_id: 0x10005,
            device_id: 0,
            pipeline_cache_uuid: [0; 16],
            max_image_dimension_2d: 16384,
            max_framebuffer: (16384, 16384),
            color_sample_counts: vk::SampleCountFlags::TYPE_1,
            depth_sample_counts: vk::SampleCountFlags::TYPE_1,
            sub_pixel_precision_bits: 8,
            max_storage_buffer_range: 1 << 27,
            device_local_bytes: 0,
            graphics_queue_family: Some(0),
            linear_pass_extent: None,
            linear_color_extent: None,
            host_import_alignment: Some(4096),
            timestamp_valid_bits: 64,
            raw: vk::PhysicalDevice::null(),
        }
    }

    fn lavapipe(driver_info: &str) -> AdapterInfo {
        adapter("llvmpipe (LLVM 15.0.6, 256 bits)", vk::DriverId::MESA_LLVMPIPE, driver_info)
    }

    #[test]
    fn a_lavapipe_with_a_profile_gets_the_exact_tier_and_that_profile() {
        let s = select(&lavapipe("Mesa 22.3.6 (LLVM 15.0.6)"));
        assert_eq!((s.tier, s.profile), (Tier::Exact, &MESA_22_3));
        let s = select(&lavapipe("Mesa 25.0.7-2+deb13u1 (LLVM 19.1.7)"));
        assert_eq!((s.tier, s.profile), (Tier::Exact, &MESA_25_0));
        assert!(s.to_string().starts_with("exact tier (lavapipe Mesa 25.0.7"), "{s}");
    }

    #[test]
    fn every_other_device_gets_the_tolerant_tier_and_says_why() {
        let s = select(&lavapipe("Mesa 24.2.8-1ubuntu1 (LLVM 19.1.1)"));
        assert_eq!((s.tier, s.profile), (Tier::Tolerant, &MESA_22_3));
        assert_eq!(
            s.to_string(),
            "tolerant tier (lavapipe Mesa 24.2.8-1ubuntu1 (LLVM 19.1.1) has no exact profile)"
        );
        let s = select(&lavapipe("Mesa 25.0.7 (LLVM 18.1.8)"));
        assert_eq!(s.tier, Tier::Tolerant, "the profile's release with another LLVM");
        let s = select(&lavapipe("unexpected"));
        assert_eq!(s.tier, Tier::Tolerant);
        let gpu = adapter("NVIDIA GeForce RTX 4090", vk::DriverId::NVIDIA_PROPRIETARY, "550.54.14");
        let s = select(&gpu);
        assert_eq!(s.tier, Tier::Tolerant);
        assert!(s.reason.contains("is not lavapipe"), "{s}");
        // A Mesa GPU driver with a profile's version is still not lavapipe.
        let radv =
            adapter("AMD Radeon RX 6600 (RADV NAVI23)", vk::DriverId::MESA_RADV, "Mesa 25.0.7 (LLVM 19.1.7)");
        assert_eq!(select(&radv).tier, Tier::Tolerant);
    }
}

//! Physical devices ("adapters"): what each one is and can do, and which one to use.

use std::fmt;

use ash::vk;

use super::instance::Instance;
use crate::error::{Error, Result};

/// What vkshade needs to know about a physical device.
#[derive(Debug, Clone)]
pub struct AdapterInfo {
    /// Position in the loader's list; what a numeric device selector selects.
    pub index: usize,
    /// `deviceName`.
    pub name: String,
    /// GPU (discrete, integrated, virtual) or CPU.
    pub device_type: vk::PhysicalDeviceType,
    /// The Vulkan version the device supports (`VK_MAKE_API_VERSION`).
    pub api_version: u32,
    /// The driver's own version number (vendor-encoded).
    pub driver_version: u32,
    /// `VkPhysicalDeviceDriverProperties::driverInfo` (e.g. "Mesa 22.3.6 (LLVM 15.0.6)"),
    /// empty on devices older than Vulkan 1.2.
    pub driver_info: String,
    /// `VkPhysicalDeviceDriverProperties::driverID` (`MESA_LLVMPIPE` for lavapipe), the zero
    /// value on devices older than Vulkan 1.2.
    pub driver_id: vk::DriverId,
    /// `VkPhysicalDeviceDriverProperties::conformanceVersion`: the CTS version the driver
    /// passed, `[major, minor, subminor, patch]` (zeros where unknown).
    pub conformance_version: [u8; 4],
    /// PCI vendor ID.
    pub vendor_id: u32,
    /// The vendor's device ID.
    pub device_id: u32,
    /// `pipelineCacheUUID`: a pipeline cache is valid only with the same one.
    pub pipeline_cache_uuid: [u8; 16],
    /// `maxImageDimension2D`: the largest image side in pixels.
    pub max_image_dimension_2d: u32,
    /// `maxFramebufferWidth`, `maxFramebufferHeight`.
    pub max_framebuffer: (u32, u32),
    /// `framebufferColorSampleCounts`.
    pub color_sample_counts: vk::SampleCountFlags,
    /// `framebufferDepthSampleCounts`.
    pub depth_sample_counts: vk::SampleCountFlags,
    /// `subPixelPrecisionBits`: the rasteriser's snapping grid is 1/2^bits pixel.
    pub sub_pixel_precision_bits: u32,
    /// `maxStorageBufferRange`: the most bytes one storage buffer binding (the lights, the
    /// materials, the light products) can show a shader.
    pub max_storage_buffer_range: u32,
    /// Size of the largest device-local heap, bytes.
    pub device_local_bytes: u64,
    /// A queue family with graphics support, if any.
    pub graphics_queue_family: Option<u32>,
    /// The largest linear, single-sample colour attachment of both pass formats
    /// (`R32G32B32A32_SFLOAT` and `_UINT`), or `None` where linear images of them cannot be
    /// drawn into: the bound on reading pass images in place ([`Self::reads_passes_in_place`]).
    pub linear_pass_extent: Option<(u32, u32)>,
    /// The same for every colour format (`R8G8B8A8_SRGB`, `_UNORM`, `R32G32B32A32_SFLOAT`):
    /// the bound on reading the colour image in place ([`Self::reads_color_in_place`]).
    pub linear_color_extent: Option<(u32, u32)>,
    /// Where vkshade draws meshes from their own memory (`VK_EXT_external_memory_host`): a
    /// CPU device, whose device memory is host memory, with the extension; the value is its
    /// `minImportedHostPointerAlignment`. `None` elsewhere: a GPU reads imported host memory
    /// across the bus on every draw, so meshes are uploaded there.
    pub host_import_alignment: Option<u64>,
    /// `timestampValidBits` of the graphics queue family: 0 where it writes no timestamps.
    pub timestamp_valid_bits: u32,
    pub(crate) raw: vk::PhysicalDevice,
}

impl AdapterInfo {
    /// Reads everything about `raw`, number `index` in the loader's list.
    pub(crate) fn query(instance: &Instance, raw: vk::PhysicalDevice, index: usize) -> AdapterInfo {
        // SAFETY: `raw` comes from this instance's enumeration.
        let (props, memory, families) = unsafe {
            (
                instance.raw.get_physical_device_properties(raw),
                instance.raw.get_physical_device_memory_properties(raw),
                instance.raw.get_physical_device_queue_family_properties(raw),
            )
        };
        let limits = props.limits;
        let (driver_id, driver_info, conformance_version) = if props.api_version >= ash::vk::API_VERSION_1_2 {
            let mut driver = vk::PhysicalDeviceDriverProperties::default();
            let mut props2 = vk::PhysicalDeviceProperties2::default().push_next(&mut driver);
            // SAFETY: the device supports Vulkan 1.2, where the driver properties are core.
            unsafe { instance.raw.get_physical_device_properties2(raw, &mut props2) };
            let info =
                driver.driver_info_as_c_str().map_or(String::new(), |s| s.to_string_lossy().into_owned());
            let c = driver.conformance_version;
            (driver.driver_id, info, [c.major, c.minor, c.subminor, c.patch])
        } else {
            (vk::DriverId::default(), String::new(), [0; 4])
        };
        let heaps = &memory.memory_heaps[..memory.memory_heap_count as usize];
        let device_local_bytes = heaps
            .iter()
            .filter(|h| h.flags.contains(vk::MemoryHeapFlags::DEVICE_LOCAL))
            .map(|h| h.size)
            .max()
            .unwrap_or(0);
        let graphics_queue_family =
            families.iter().position(|f| f.queue_flags.contains(vk::QueueFlags::GRAPHICS)).map(|i| i as u32);
        let timestamp_valid_bits =
            graphics_queue_family.map_or(0, |i| families[i as usize].timestamp_valid_bits);
        AdapterInfo {
            index,
            name: props.device_name_as_c_str().map_or("?".into(), |n| n.to_string_lossy().into_owned()),
            device_type: props.device_type,
            api_version: props.api_version,
            driver_version: props.driver_version,
            driver_info,
            driver_id,
            conformance_version,
            vendor_id: props.vendor_id,
            device_id: props.device_id,
            pipeline_cache_uuid: props.pipeline_cache_uuid,
            max_image_dimension_2d: limits.max_image_dimension2_d,
            max_framebuffer: (limits.max_framebuffer_width, limits.max_framebuffer_height),
            color_sample_counts: limits.framebuffer_color_sample_counts,
            depth_sample_counts: limits.framebuffer_depth_sample_counts,
            sub_pixel_precision_bits: limits.sub_pixel_precision_bits,
            max_storage_buffer_range: limits.max_storage_buffer_range,
            device_local_bytes,
            graphics_queue_family,
            linear_pass_extent: linear_extent(instance, raw, &PASS_FORMATS),
            linear_color_extent: linear_extent(instance, raw, &COLOR_FORMATS),
            host_import_alignment: host_import_alignment(instance, raw, props.device_type),
            timestamp_valid_bits,
            raw,
        }
    }

    /// The devices of `instance`. No device at all is [`Error::NoVulkanDevice`].
    pub fn enumerate(instance: &Instance) -> Result<Vec<AdapterInfo>> {
        let devices = instance.physical_devices()?;
        if devices.is_empty() {
            return Err(Error::NoVulkanDevice { detail: "the loader lists no physical device".into() });
        }
        Ok(devices.into_iter().enumerate().map(|(i, d)| AdapterInfo::query(instance, d, i)).collect())
    }

    /// Whether this is Mesa's CPU driver (lavapipe, which reports itself as llvmpipe): by
    /// its driver ID where the device has one (Vulkan 1.2), else by its name.
    pub fn is_lavapipe(&self) -> bool {
        self.driver_id == vk::DriverId::MESA_LLVMPIPE
            || (self.driver_id == vk::DriverId::default() && self.name.starts_with("llvmpipe"))
    }

    /// Whether a frame's draws are recorded in parts with a timestamp written between them
    /// (`crate::vulkan::query::TimestampQueries`): on lavapipe, where writing a timestamp at
    /// any stage but the top of the pipe flushes what was binned so far to the rasterizer
    /// threads (`handle_write_timestamp2` in `lvp_execute.c`, 22.3 and later), which then
    /// rasterize it while the queue thread shades and bins the next part. Elsewhere a frame
    /// is drawn in one part.
    pub fn draws_in_parts(&self) -> bool {
        self.is_lavapipe() && self.timestamp_valid_bits > 0
    }

    /// Whether `samples` per pixel work for both colour and depth.
    pub fn supports_samples(&self, samples: u32) -> bool {
        let flag = vk::SampleCountFlags::from_raw(samples);
        self.color_sample_counts.contains(flag) && self.depth_sample_counts.contains(flag)
    }

    /// Whether the single-sample pass images of a `width` x `height` frame are linear,
    /// host-visible images read in place, rather than copied into readback buffers: on CPU
    /// and integrated devices that can draw into such images (one memory for both, so drawing
    /// there costs nothing and the copy is saved; a discrete GPU would draw over its bus).
    pub fn reads_passes_in_place(&self, width: u32, height: u32) -> bool {
        self.draws_linear_images(self.linear_pass_extent, width, height)
    }

    /// Whether the single-sample colour image of a `width` x `height` frame is read in place,
    /// as [`Self::reads_passes_in_place`] says of the pass images.
    pub fn reads_color_in_place(&self, width: u32, height: u32) -> bool {
        self.draws_linear_images(self.linear_color_extent, width, height)
    }

    /// Whether this is a CPU or integrated device that draws linear images of `extent` or
    /// smaller, and `width` x `height` is.
    fn draws_linear_images(&self, extent: Option<(u32, u32)>, width: u32, height: u32) -> bool {
        let unified =
            matches!(self.device_type, vk::PhysicalDeviceType::CPU | vk::PhysicalDeviceType::INTEGRATED_GPU);
        unified && extent.is_some_and(|(w, h)| width <= w && height <= h)
    }

    /// The largest image side this device renders.
    pub fn max_image_side(&self) -> u32 {
        self.max_image_dimension_2d.min(self.max_framebuffer.0).min(self.max_framebuffer.1)
    }

    fn preference(&self) -> u32 {
        match self.device_type {
            vk::PhysicalDeviceType::DISCRETE_GPU => 0,
            vk::PhysicalDeviceType::INTEGRATED_GPU => 1,
            vk::PhysicalDeviceType::VIRTUAL_GPU => 2,
            vk::PhysicalDeviceType::CPU => 3,
            _ => 4,
        }
    }
}

impl fmt::Display for AdapterInfo {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let kind = match self.device_type {
            vk::PhysicalDeviceType::DISCRETE_GPU => "discrete GPU",
            vk::PhysicalDeviceType::INTEGRATED_GPU => "integrated GPU",
            vk::PhysicalDeviceType::VIRTUAL_GPU => "virtual GPU",
            vk::PhysicalDeviceType::CPU => "CPU",
            _ => "other",
        };
        let v = self.api_version;
        write!(
            f,
            "{}: {} ({kind}, Vulkan {}.{}.{}, max image {}, samples {:?})",
            self.index,
            self.name,
            vk::api_version_major(v),
            vk::api_version_minor(v),
            vk::api_version_patch(v),
            self.max_image_side(),
            sample_counts(self.color_sample_counts & self.depth_sample_counts),
        )
    }
}

/// [`AdapterInfo::host_import_alignment`]: a CPU device's `minImportedHostPointerAlignment`
/// where it has `VK_EXT_external_memory_host` (a power of two, as the extension promises).
fn host_import_alignment(
    instance: &Instance,
    raw: vk::PhysicalDevice,
    device_type: vk::PhysicalDeviceType,
) -> Option<u64> {
    if device_type != vk::PhysicalDeviceType::CPU {
        return None;
    }
    // SAFETY: `raw` comes from this instance's enumeration.
    let extensions = unsafe { instance.raw.enumerate_device_extension_properties(raw) }.ok()?;
    let name = ash::ext::external_memory_host::NAME;
    extensions.iter().find(|e| e.extension_name_as_c_str() == Ok(name))?;
    let mut host = vk::PhysicalDeviceExternalMemoryHostPropertiesEXT::default();
    let mut props2 = vk::PhysicalDeviceProperties2::default().push_next(&mut host);
    // SAFETY: the instance is Vulkan 1.3, where `vkGetPhysicalDeviceProperties2` is core, and
    // the device has the extension whose properties are chained.
    unsafe { instance.raw.get_physical_device_properties2(raw, &mut props2) };
    let alignment = host.min_imported_host_pointer_alignment;
    alignment.is_power_of_two().then_some(alignment)
}

/// The pass attachments' formats ([`super::conv::map_pass_format`]).
const PASS_FORMATS: [vk::Format; 2] = [vk::Format::R32G32B32A32_SFLOAT, vk::Format::R32G32B32A32_UINT];

/// The colour attachment's formats ([`super::conv::map_color_format`]).
const COLOR_FORMATS: [vk::Format; 3] =
    [vk::Format::R8G8B8A8_SRGB, vk::Format::R8G8B8A8_UNORM, vk::Format::R32G32B32A32_SFLOAT];

/// The largest linear, single-sample colour attachment every one of `formats` allows (the
/// bound of [`AdapterInfo::linear_pass_extent`] and `linear_color_extent`): each format's
/// linear tiling must offer `COLOR_ATTACHMENT`, and a linear 2D image with only that usage
/// must be allowed.
fn linear_extent(instance: &Instance, raw: vk::PhysicalDevice, formats: &[vk::Format]) -> Option<(u32, u32)> {
    let mut extent = (u32::MAX, u32::MAX);
    for &format in formats {
        // SAFETY: `raw` comes from this instance's enumeration.
        let features = unsafe { instance.raw.get_physical_device_format_properties(raw, format) };
        if !features.linear_tiling_features.contains(vk::FormatFeatureFlags::COLOR_ATTACHMENT) {
            return None;
        }
        // SAFETY: as above; an unsupported combination is an error result, not a fault.
        let properties = unsafe {
            instance.raw.get_physical_device_image_format_properties(
                raw,
                format,
                vk::ImageType::TYPE_2D,
                vk::ImageTiling::LINEAR,
                vk::ImageUsageFlags::COLOR_ATTACHMENT,
                vk::ImageCreateFlags::empty(),
            )
        }
        .ok()?;
        if !properties.sample_counts.contains(vk::SampleCountFlags::TYPE_1) {
            return None;
        }
        let max = properties.max_extent;
        extent = (extent.0.min(max.width), extent.1.min(max.height));
    }
    Some(extent)
}

fn sample_counts(flags: vk::SampleCountFlags) -> Vec<u32> {
    (0..7).map(|b| 1u32 << b).filter(|&n| flags.contains(vk::SampleCountFlags::from_raw(n))).collect()
}

/// Picks a device: by index (`"1"`), by case-insensitive name substring (`"nvidia"`;
/// `"lavapipe"` also matches llvmpipe), or — with no selector — the first discrete GPU, else
/// integrated, virtual, then CPU device. Devices without a graphics queue never match.
pub fn select<'a>(adapters: &'a [AdapterInfo], selector: Option<&str>) -> Result<&'a AdapterInfo> {
    let usable = || adapters.iter().filter(|a| a.graphics_queue_family.is_some());
    let found = match selector {
        None => usable().min_by_key(|a| (a.preference(), a.index)),
        Some(s) => match s.trim().parse::<usize>() {
            Ok(index) => usable().find(|a| a.index == index),
            Err(_) => {
                let needle = s.to_lowercase();
                let needle = if needle == "lavapipe" { "llvmpipe".to_string() } else { needle };
                usable().find(|a| a.name.to_lowercase().contains(&needle))
            }
        },
    };
    found.ok_or_else(|| {
        let available: Vec<String> = adapters.iter().map(|a| format!("{} = {}", a.index, a.name)).collect();
        match selector {
            Some(s) => Error::DeviceNotFound { selector: s.to_string(), available: available.join(", ") },
            None => Error::NoVulkanDevice { detail: "no device has a graphics queue".into() },
        }
    })
}

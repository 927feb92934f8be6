//! What a device can render: image size, sample count and memory, checked before any object is
//! made, so that a too-large image is a clear error rather than a failed allocation.

use crate::error::{Error, Result};
use crate::frame::attachments::{ColorFormat, DEPTH_BYTES};
use crate::scene::ImageSettings;
use crate::vulkan::adapter::AdapterInfo;

/// The sample counts Vulkan names (`VkSampleCountFlagBits`).
const SAMPLE_COUNTS: [u32; 7] = [1, 2, 4, 8, 16, 32, 64];

/// Checks that `device` can render `image` into `format`.
pub fn check_image(device: &AdapterInfo, image: &ImageSettings, format: ColorFormat) -> Result<()> {
    let max = device.max_image_side();
    if image.width > max || image.height > max {
        return Err(Error::ImageTooLarge {
            width: image.width,
            height: image.height,
            max,
            device: device.name.clone(),
        });
    }
    if !device.supports_samples(image.samples) {
        return Err(Error::SampleCountUnsupported {
            samples: image.samples,
            device: device.name.clone(),
            supported: SAMPLE_COUNTS.into_iter().filter(|&n| device.supports_samples(n)).collect(),
        });
    }
    let bytes = frame_bytes(image, format);
    if device.device_local_bytes > 0 && bytes > device.device_local_bytes {
        return Err(Error::OutOfDeviceMemory {
            what: format!("a {}x{} render target with {} samples", image.width, image.height, image.samples),
            bytes,
            device: device.name.clone(),
        });
    }
    Ok(())
}

/// Bytes of one frame slot's colour (multisampled and resolved), depth and readback memory.
pub fn frame_bytes(image: &ImageSettings, format: ColorFormat) -> u64 {
    let pixels = u64::from(image.width) * u64::from(image.height);
    let color = format.bytes_per_pixel();
    let samples = u64::from(image.samples);
    pixels * (samples * (color + DEPTH_BYTES) + if samples > 1 { color } else { 0 } + color)
}

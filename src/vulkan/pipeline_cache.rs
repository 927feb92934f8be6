//! A `VkPipelineCache` persisted on disk, one file per device (by pipeline-cache UUID), so
//! that a second run skips shader compilation where the driver supports it.

use std::path::PathBuf;
use std::sync::Arc;

use ash::vk;

use super::device::Device;
use crate::error::{Result, vk_err};

/// Where the pipeline cache lives.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub enum CacheLocation {
    /// `$VKSHADE_CACHE_DIR`, else `$XDG_CACHE_HOME/vkshade`, else `~/.cache/vkshade`.
    #[default]
    UserCache,
    /// This directory.
    Dir(PathBuf),
    /// In memory only.
    Off,
}

impl CacheLocation {
    /// The directory, if any.
    pub fn dir(&self) -> Option<PathBuf> {
        match self {
            CacheLocation::Off => None,
            CacheLocation::Dir(d) => Some(d.clone()),
            CacheLocation::UserCache => {
                let env = |k| std::env::var_os(k).filter(|v| !v.is_empty()).map(PathBuf::from);
                env("VKSHADE_CACHE_DIR")
                    .or_else(|| env("XDG_CACHE_HOME").map(|d| d.join("vkshade")))
                    .or_else(|| env("HOME").map(|h| h.join(".cache").join("vkshade")))
            }
        }
    }
}

/// The pipeline cache and the file it came from.
pub struct PipelineCache {
    pub(crate) raw: vk::PipelineCache,
    file: Option<PathBuf>,
    saved_len: usize,
    device: Arc<Device>,
}

impl PipelineCache {
    /// Creates the cache, seeded from its file when that holds data for this device.
    pub fn new(device: &Arc<Device>, location: &CacheLocation) -> Result<PipelineCache> {
        let info = &device.info;
        let uuid: String = info.pipeline_cache_uuid.iter().map(|b| format!("{b:02x}")).collect();
        let file = location
            .dir()
            .map(|d| d.join(format!("pipelines-{:04x}-{:04x}-{uuid}.bin", info.vendor_id, info.device_id)));
        let initial = file
            .as_ref()
            .and_then(|f| std::fs::read(f).ok())
            .filter(|data| header_matches(data, device))
            .unwrap_or_default();
        let create = vk::PipelineCacheCreateInfo::default().initial_data(&initial);
        // SAFETY: the device is alive; `initial` is empty or carries this device's header.
        let raw = unsafe { device.raw.create_pipeline_cache(&create, None) }
            .map_err(vk_err("vkCreatePipelineCache"))?;
        device.set_name(raw, "pipeline cache");
        Ok(PipelineCache { raw, file, saved_len: initial.len(), device: device.clone() })
    }

    /// Bytes of cache data loaded from disk (0 for a cold cache).
    pub fn loaded_bytes(&self) -> usize {
        self.saved_len
    }

    /// Writes the cache to its file (atomically) if it grew. A failure to write is only
    /// reported: the cache is an optimisation.
    pub fn save(&mut self) -> std::result::Result<(), String> {
        let Some(file) = &self.file else { return Ok(()) };
        // SAFETY: the cache is alive.
        let data = unsafe { self.device.raw.get_pipeline_cache_data(self.raw) }
            .map_err(|e| format!("vkGetPipelineCacheData failed: {e}"))?;
        if data.len() <= self.saved_len {
            return Ok(());
        }
        if let Some(dir) = file.parent() {
            std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        }
        crate::output::write_atomic(file, &data).map_err(|e| e.to_string())?;
        self.saved_len = data.len();
        Ok(())
    }
}

/// Whether `data` starts with a version-one header for this device (vendor, device, UUID).
fn header_matches(data: &[u8], device: &Device) -> bool {
    let word = |i: usize| data.get(i..i + 4).map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]));
    data.len() >= 32
        && word(4) == Some(vk::PipelineCacheHeaderVersion::ONE.as_raw() as u32)
        && word(8) == Some(device.info.vendor_id)
        && word(12) == Some(device.info.device_id)
        && data[16..32] == device.info.pipeline_cache_uuid
}

impl Drop for PipelineCache {
    fn drop(&mut self) {
        // SAFETY: pipeline creation through it has finished.
        unsafe { self.device.raw.destroy_pipeline_cache(self.raw, None) };
    }
}

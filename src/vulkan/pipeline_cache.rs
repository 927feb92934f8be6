//! A `VkPipelineCache` persisted on disk, one file per device (by pipeline-cache UUID), so
//! that a second run skips shader compilation where the driver supports it.
//!
//! The file is vkshade's own header, then the driver's data. The header holds a magic number,
//! a key of vkshade's version and the driver's (name, info, version), the data's length and
//! its FNV-1a checksum: a file that does not match in every field (another version, a
//! truncated or padded file, garbage) is never handed to the driver, and the next save
//! replaces it. The file is read with `crate::input`'s size cap and only if it is a regular
//! file.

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
    /// [`cache_key`] of this device and build.
    key: u64,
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
        let key = cache_key(device);
        let initial = file
            .as_ref()
            .and_then(|f| crate::input::read(f, crate::input::Limit::Cache).ok())
            .and_then(|bytes| unwrap_file(&bytes, key).map(<[u8]>::to_vec))
            .filter(|data| header_matches(data, device))
            .unwrap_or_default();
        let create = vk::PipelineCacheCreateInfo::default().initial_data(&initial);
        // SAFETY: the device is alive; `initial` is empty or carries this device's header.
        let raw = unsafe { device.raw.create_pipeline_cache(&create, None) }
            .map_err(vk_err("vkCreatePipelineCache"))?;
        device.set_name(raw, "pipeline cache");
        Ok(PipelineCache { raw, file, saved_len: initial.len(), key, device: device.clone() })
    }

    /// Bytes of cache data loaded from disk (0 for a cold cache).
    pub fn loaded_bytes(&self) -> usize {
        self.saved_len
    }

    /// Writes the cache to its file (atomically) if it grew. A failure to write is only
    /// reported: the cache is an optimisation.
    pub fn save(&mut self) -> Result<()> {
        let Some(file) = &self.file else { return Ok(()) };
        // SAFETY: the cache is alive.
        let data = unsafe { self.device.raw.get_pipeline_cache_data(self.raw) }
            .map_err(vk_err("vkGetPipelineCacheData"))?;
        if data.len() <= self.saved_len {
            return Ok(());
        }
        if let Some(dir) = file.parent() {
            std::fs::create_dir_all(dir).map_err(|e| crate::error::Error::io(dir, e))?;
        }
        crate::output::write_atomic(file, &wrap_file(&data, self.key))?;
        self.saved_len = data.len();
        Ok(())
    }
}

/// The first bytes of every cache file.
const MAGIC: [u8; 8] = *b"vkshpc01";
/// Magic, key, length, checksum: four 8-byte fields.
const HEADER_BYTES: usize = 32;

/// What a cache file must have been written by: this vkshade (version and shader compiler)
/// and this driver (name, info string, version), hashed.
fn cache_key(device: &Device) -> u64 {
    let info = &device.info;
    let text = format!(
        "{}\n{}\n{}\n{}\n{}",
        env!("CARGO_PKG_VERSION"),
        env!("VKSHADE_SHADER_COMPILER"),
        info.name,
        info.driver_info,
        info.driver_version
    );
    fnv1a(text.as_bytes())
}

/// 64-bit FNV-1a: a checksum with no dependency, fixed forever (unlike std's hashers).
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3))
}

/// The file's bytes for the driver's `data`.
fn wrap_file(data: &[u8], key: u64) -> Vec<u8> {
    let mut out = Vec::with_capacity(HEADER_BYTES + data.len());
    out.extend_from_slice(&MAGIC);
    out.extend_from_slice(&key.to_le_bytes());
    out.extend_from_slice(&(data.len() as u64).to_le_bytes());
    out.extend_from_slice(&fnv1a(data).to_le_bytes());
    out.extend_from_slice(data);
    out
}

/// The driver's data in a cache file, if every header field matches.
fn unwrap_file(bytes: &[u8], key: u64) -> Option<&[u8]> {
    let field =
        |i: usize| bytes.get(8 * i..8 * i + 8).map(|b| u64::from_le_bytes(b.try_into().expect("8 bytes")));
    let data = bytes.get(HEADER_BYTES..)?;
    let matches = bytes.starts_with(&MAGIC)
        && field(1) == Some(key)
        && field(2) == Some(data.len() as u64)
        && field(3) == Some(fnv1a(data));
    matches.then_some(data)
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_an_intact_file_of_this_build_and_driver_is_trusted() {
        let data = b"driver data".to_vec();
        let file = wrap_file(&data, 7);
        assert_eq!(unwrap_file(&file, 7), Some(&data[..]));
        assert_eq!(unwrap_file(&file, 8), None, "another vkshade or driver");
        let mut padded = file.clone();
        padded.extend_from_slice(&[0; 1024]);
        assert_eq!(unwrap_file(&padded, 7), None, "trailing bytes");
        assert_eq!(unwrap_file(&file[..file.len() - 1], 7), None, "truncated");
        let mut flipped = file.clone();
        *flipped.last_mut().unwrap() ^= 1;
        assert_eq!(unwrap_file(&flipped, 7), None, "corrupted");
        assert_eq!(unwrap_file(&data, 7), None, "a bare driver blob (an older vkshade's file)");
        assert_eq!(unwrap_file(&[], 7), None);
    }
}

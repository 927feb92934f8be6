//! The Vulkan instance: the loader, the instance itself and, when validation is asked for,
//! `VK_LAYER_KHRONOS_validation` with a debug-utils messenger.

use std::ffi::CStr;
use std::path::PathBuf;
use std::sync::Arc;

use ash::vk;

use super::debug::{ValidationLog, messenger_info};
use crate::error::{Error, Result, vk_err};

const VALIDATION_LAYER: &CStr = c"VK_LAYER_KHRONOS_validation";

/// How to create the instance.
#[derive(Debug, Clone, Default)]
pub struct InstanceDesc {
    /// Enable `VK_LAYER_KHRONOS_validation` and record its messages.
    pub validation: bool,
    /// Print validation messages to stderr as they arrive.
    pub echo_validation: bool,
    /// Load this Vulkan loader instead of the system's `libvulkan.so.1`.
    pub loader: Option<PathBuf>,
}

/// An instance; destroyed (messenger first) when the last `Arc` to it goes.
pub struct Instance {
    messenger: Option<(ash::ext::debug_utils::Instance, vk::DebugUtilsMessengerEXT)>,
    pub(crate) raw: ash::Instance,
    pub(crate) entry: ash::Entry,
    /// Kept alive past `vkDestroyInstance`: the messenger's callback points at it.
    log: Option<Arc<ValidationLog>>,
}

/// The Vulkan loader's switch that keeps driver libraries loaded.
const KEEP_DRIVERS_LOADED: &str = "VK_LOADER_DISABLE_DYNAMIC_LIBRARY_UNLOADING";

/// Vulkan-Loader 1.4 (Debian 13's 1.4.309) unloads, during `vkEnumeratePhysicalDevices`, the
/// drivers that report no device, while a thread of another instance may still call into
/// them: renderers made on several threads at once crashed in `vkSetDebugUtilsObjectNameEXT`
/// (gdb; 4 runs of 8 of `tests/passes.rs` in a Debian 13 root, none with the switch set). The
/// loader's own switch turns the unloading off; it is set once, before vkshade first loads
/// Vulkan, unless the user has set it. [`Instance::new`] calls it; a program that makes its
/// first renderer on another thread while its main thread reads the environment calls it
/// first, before it starts that thread (`vkshade render` does).
pub fn keep_drivers_loaded() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        if std::env::var_os(KEEP_DRIVERS_LOADED).is_none() {
            // SAFETY: `set_var` races with environment reads on other threads. This runs once,
            // before vkshade's first loader call; vkshade reads no environment on other threads
            // here, and a host program reading its environment concurrently with making its
            // first renderer is the remaining, documented, risk.
            unsafe { std::env::set_var(KEEP_DRIVERS_LOADED, "1") };
        }
    });
}

impl Instance {
    /// Loads Vulkan and creates an instance.
    pub fn new(desc: &InstanceDesc) -> Result<Arc<Instance>> {
        keep_drivers_loaded();
        // SAFETY: loading the loader library runs its initialisers; that is what it is for.
        let entry = unsafe {
            match &desc.loader {
                Some(path) => ash::Entry::load_from(path),
                None => ash::Entry::load(),
            }
        }
        .map_err(|e| Error::NoVulkanLoader { detail: e.to_string() })?;

        let log = desc.validation.then(|| Arc::new(ValidationLog::new(desc.echo_validation)));
        if desc.validation && !has_layer(&entry, VALIDATION_LAYER)? {
            return Err(Error::NoValidationLayer);
        }
        let available = instance_extensions(&entry)?;
        let mut extensions = Vec::new();
        let mut flags = vk::InstanceCreateFlags::empty();
        if available.iter().any(|e| e.as_c_str() == ash::khr::portability_enumeration::NAME) {
            extensions.push(ash::khr::portability_enumeration::NAME.as_ptr());
            flags |= vk::InstanceCreateFlags::ENUMERATE_PORTABILITY_KHR;
        }
        let layers = if desc.validation { vec![VALIDATION_LAYER.as_ptr()] } else { Vec::new() };
        if desc.validation {
            extensions.push(ash::ext::debug_utils::NAME.as_ptr());
        }
        let app = vk::ApplicationInfo::default()
            .application_name(c"vkshade")
            .engine_name(c"vkshade")
            .api_version(vk::API_VERSION_1_3);
        let mut create_messenger = log.as_deref().map(messenger_info);
        let mut info = vk::InstanceCreateInfo::default()
            .flags(flags)
            .application_info(&app)
            .enabled_layer_names(&layers)
            .enabled_extension_names(&extensions);
        if let Some(m) = create_messenger.as_mut() {
            // Catches messages from vkCreateInstance and vkDestroyInstance themselves.
            info = info.push_next(m);
        }
        // SAFETY: every pointer in `info` refers to locals that outlive the call.
        let raw = unsafe { entry.create_instance(&info, None) }.map_err(|result| match result {
            vk::Result::ERROR_INCOMPATIBLE_DRIVER => {
                Error::NoVulkanDevice { detail: "vkCreateInstance: no compatible driver".into() }
            }
            result => Error::Vulkan { call: "vkCreateInstance", result },
        })?;
        let mut instance = Instance { messenger: None, raw, entry, log };
        if let Some(log) = &instance.log {
            let utils = ash::ext::debug_utils::Instance::new(&instance.entry, &instance.raw);
            // SAFETY: the instance is alive; `log` outlives the messenger (dropped after it).
            let messenger = unsafe { utils.create_debug_utils_messenger(&messenger_info(log), None) }
                .map_err(vk_err("vkCreateDebugUtilsMessengerEXT"))?;
            instance.messenger = Some((utils, messenger));
        }
        Ok(Arc::new(instance))
    }

    /// The validation messages so far, when validation is on.
    pub fn validation_log(&self) -> Option<Arc<ValidationLog>> {
        self.log.clone()
    }

    /// Whether `VK_EXT_debug_utils` is enabled (object names are set only then).
    pub fn debug_utils(&self) -> bool {
        self.messenger.is_some()
    }

    /// The physical devices, in the order the loader lists them.
    pub(crate) fn physical_devices(&self) -> Result<Vec<vk::PhysicalDevice>> {
        // SAFETY: the instance is alive.
        unsafe { self.raw.enumerate_physical_devices() }.map_err(vk_err("vkEnumeratePhysicalDevices"))
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        // SAFETY: every child object holds an `Arc<Instance>`, so none is left.
        unsafe {
            if let Some((utils, messenger)) = self.messenger.take() {
                utils.destroy_debug_utils_messenger(messenger, None);
            }
            self.raw.destroy_instance(None);
        }
    }
}

fn has_layer(entry: &ash::Entry, name: &CStr) -> Result<bool> {
    // SAFETY: plain query of the loader.
    let layers = unsafe { entry.enumerate_instance_layer_properties() }
        .map_err(vk_err("vkEnumerateInstanceLayerProperties"))?;
    Ok(layers.iter().any(|l| l.layer_name_as_c_str() == Ok(name)))
}

fn instance_extensions(entry: &ash::Entry) -> Result<Vec<std::ffi::CString>> {
    // SAFETY: plain query of the loader.
    let props = unsafe { entry.enumerate_instance_extension_properties(None) }
        .map_err(vk_err("vkEnumerateInstanceExtensionProperties"))?;
    Ok(props.iter().filter_map(|p| p.extension_name_as_c_str().ok().map(CStr::to_owned)).collect())
}

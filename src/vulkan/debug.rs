//! The validation layer's voice: a `VK_EXT_debug_utils` messenger that records every warning
//! and error into a [`ValidationLog`], which tests assert is empty.

use std::ffi::{CStr, c_void};
use std::sync::Mutex;

use ash::vk;

/// Messages received from the validation layer (warnings and errors only).
#[derive(Debug, Default)]
pub struct ValidationLog {
    messages: Mutex<Vec<String>>,
    /// Also print each message to stderr as it arrives.
    echo: bool,
}

impl ValidationLog {
    /// A log that also prints each message to stderr when `echo`.
    pub fn new(echo: bool) -> Self {
        ValidationLog { messages: Mutex::new(Vec::new()), echo }
    }

    /// Every message so far.
    pub fn messages(&self) -> Vec<String> {
        self.messages.lock().unwrap_or_else(|e| e.into_inner()).clone()
    }

    fn push(&self, message: String) {
        if self.echo {
            eprintln!("vulkan: {}", crate::terminal::escape_controls(&message));
        }
        self.messages.lock().unwrap_or_else(|e| e.into_inner()).push(message);
    }
}

/// The messenger's create info: warnings and errors of every type, into `log`.
///
/// `log` must outlive every object created with this info (the instance keeps it alive).
pub fn messenger_info(log: &ValidationLog) -> vk::DebugUtilsMessengerCreateInfoEXT<'static> {
    vk::DebugUtilsMessengerCreateInfoEXT::default()
        .message_severity(
            vk::DebugUtilsMessageSeverityFlagsEXT::WARNING | vk::DebugUtilsMessageSeverityFlagsEXT::ERROR,
        )
        .message_type(
            vk::DebugUtilsMessageTypeFlagsEXT::GENERAL
                | vk::DebugUtilsMessageTypeFlagsEXT::VALIDATION
                | vk::DebugUtilsMessageTypeFlagsEXT::PERFORMANCE,
        )
        .pfn_user_callback(Some(callback))
        .user_data(log as *const ValidationLog as *mut c_void)
}

unsafe extern "system" fn callback(
    severity: vk::DebugUtilsMessageSeverityFlagsEXT,
    _types: vk::DebugUtilsMessageTypeFlagsEXT,
    data: *const vk::DebugUtilsMessengerCallbackDataEXT<'_>,
    user_data: *mut c_void,
) -> vk::Bool32 {
    // SAFETY: the layer passes valid callback data for the duration of the call, and
    // `user_data` is the `ValidationLog` that `messenger_info` was given, kept alive by the
    // instance until after the messenger and the instance are destroyed.
    let (log, message) = unsafe {
        let log = &*(user_data as *const ValidationLog);
        let data = &*data;
        let message = if data.p_message.is_null() {
            "(no message)".to_string()
        } else {
            CStr::from_ptr(data.p_message).to_string_lossy().into_owned()
        };
        (log, message)
    };
    let level =
        if severity.contains(vk::DebugUtilsMessageSeverityFlagsEXT::ERROR) { "error" } else { "warning" };
    log.push(format!("{level}: {message}"));
    vk::FALSE
}

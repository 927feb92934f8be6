//! The one error type of the library, and the one-line messages a user acts on.
//!
//! Bad input (a scene key, an OBJ line, a CLI flag) is an [`InputError`] naming where it came
//! from. A Vulkan failure names the call that failed. Bugs panic; inputs never do.

use std::fmt;
use std::path::PathBuf;

use ash::vk;

/// `Result` with [`Error`] as the default error.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Everything that can go wrong in vkshade.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A scene, mesh, material file or command-line value is wrong.
    #[error("{0}")]
    Input(#[from] InputError),
    /// A file could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file, as the caller named it.
        path: PathBuf,
        /// What the operating system said.
        #[source]
        source: std::io::Error,
    },
    /// The directory an output goes in could not be made.
    #[error("cannot create the output directory `{}`: {}", dir.display(), why_no_directory(source))]
    OutputDirectory {
        /// The directory that does not exist and could not be created.
        dir: PathBuf,
        /// Why: a file in the way, permission, a read-only file system.
        #[source]
        source: std::io::Error,
    },
    /// An image could not be encoded.
    #[error("{}: cannot encode image: {message}", path.display())]
    Encode {
        /// The output file the image was meant for.
        path: PathBuf,
        /// The encoder's reason (or vkshade's: a pass the format cannot hold).
        message: String,
    },
    /// No Vulkan loader (`libvulkan.so.1`) could be loaded.
    #[error(
        "no Vulkan loader found ({detail}); install one with \
         `apt-get install mesa-vulkan-drivers libvulkan1`"
    )]
    NoVulkanLoader {
        /// Why loading failed, as the dynamic loader said it.
        detail: String,
    },
    /// The loader works but no device (driver) is installed.
    #[error(
        "no Vulkan device found ({detail}); install a driver with \
         `apt-get install mesa-vulkan-drivers libvulkan1`"
    )]
    NoVulkanDevice {
        /// What was missing: no physical device at all, none with a graphics queue, no
        /// compatible driver.
        detail: String,
    },
    /// `--device` matched nothing.
    #[error("no Vulkan device matches `{selector}`; available: {available}")]
    DeviceNotFound {
        /// The `--device` value as given (an index or part of a name).
        selector: String,
        /// The devices there are, comma-separated, for the user to choose from.
        available: String,
    },
    /// Validation was asked for but `VK_LAYER_KHRONOS_validation` is not installed.
    #[error(
        "the validation layer VK_LAYER_KHRONOS_validation is not installed; install it with \
         `apt-get install vulkan-validationlayers`"
    )]
    NoValidationLayer,
    /// A job failed as a whole (its frames, a cancel, a resume without a manifest).
    #[error("{0}")]
    Job(#[from] crate::job::JobError),
    /// The device cannot do what the scene asks (a sample count, a buffer's size).
    #[error("{0}")]
    Unsupported(String),
    /// The image is wider or taller than the device's largest 2D image.
    #[error(
        "image {width}x{height} is larger than {device}'s limit of {max} pixels per side (maxImageDimension2D)"
    )]
    ImageTooLarge {
        /// The image's width, pixels.
        width: u32,
        /// The image's height, pixels.
        height: u32,
        /// The device's `maxImageDimension2D`.
        max: u32,
        /// The device's name.
        device: String,
    },
    /// The device ran out of memory.
    #[error(
        "out of device memory allocating {what} ({} MiB) on {device}: a smaller --size or \
         --samples 1 needs less; --cpu renders with the CPU reference, in host memory",
        bytes / (1 << 20)
    )]
    OutOfDeviceMemory {
        /// The allocation that failed, in words (its debug name, or "an 8000x8000 render
        /// target with 4 samples").
        what: String,
        /// Its size in bytes (the message shows MiB).
        bytes: u64,
        /// The device's name.
        device: String,
    },
    /// A Vulkan call failed.
    #[error("{call} failed: {result}")]
    Vulkan {
        /// The Vulkan function that failed (`"vkCreateImage"`).
        call: &'static str,
        /// The `VkResult` it returned.
        result: vk::Result,
    },
}

impl Error {
    /// An [`Error::Io`] for `path`.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io { path: path.into(), source }
    }
}

/// Why a directory could not be made, in words: "File exists" means a file is in the way.
fn why_no_directory(e: &std::io::Error) -> String {
    match e.kind() {
        std::io::ErrorKind::AlreadyExists | std::io::ErrorKind::NotADirectory => {
            "a file of that name (or above it) is in the way".into()
        }
        _ => e.to_string(),
    }
}

/// Maps a failed Vulkan call to [`Error::Vulkan`]: `.map_err(vk_err("vkCreateImage"))`.
pub fn vk_err(call: &'static str) -> impl Fn(vk::Result) -> Error {
    move |result| Error::Vulkan { call, result }
}

/// Bad input, with where it came from: `file:line:column: key: message`.
#[derive(Debug, Clone, PartialEq)]
pub struct InputError {
    /// The file the input came from; `None` for command-line values and built-in data.
    pub file: Option<PathBuf>,
    /// 1-based line, where known.
    pub line: Option<usize>,
    /// 1-based column, where known.
    pub column: Option<usize>,
    /// The key or flag (`lights[2].cutoff`, `--size`), where there is one.
    pub key: Option<String>,
    /// What is wrong, in words.
    pub message: String,
}

impl InputError {
    /// An error with only a message.
    pub fn new(message: impl Into<String>) -> Self {
        InputError { file: None, line: None, column: None, key: None, message: message.into() }
    }

    /// Sets the file.
    pub fn in_file(mut self, file: impl Into<PathBuf>) -> Self {
        self.file = Some(file.into());
        self
    }

    /// Sets the 1-based line (and column, if known).
    pub fn at(mut self, line: usize, column: Option<usize>) -> Self {
        self.line = Some(line);
        self.column = column;
        self
    }

    /// Sets the key or flag.
    pub fn key(mut self, key: impl Into<String>) -> Self {
        self.key = Some(key.into());
        self
    }

    /// `FILE: cannot read: no such file` and the like: the one wording of an input file that
    /// cannot be read, whatever kind of input it is.
    pub fn cannot_read(file: impl Into<PathBuf>, e: &std::io::Error) -> Self {
        let why = match e.kind() {
            std::io::ErrorKind::NotFound => "no such file".to_string(),
            std::io::ErrorKind::PermissionDenied => "permission denied".to_string(),
            std::io::ErrorKind::IsADirectory => "it is a directory".to_string(),
            // `crate::input::read`'s own refusals, already in words.
            std::io::ErrorKind::InvalidInput | std::io::ErrorKind::InvalidData => {
                e.get_ref().map_or_else(|| e.to_string(), |inner| inner.to_string())
            }
            _ => e.to_string(),
        };
        InputError::new(format!("cannot read: {why}")).in_file(file)
    }
}

impl fmt::Display for InputError {
    /// `file:line:column: key: message` on one line, made safe for a terminal
    /// ([`crate::terminal::line`]): the file, key and message may all echo user text.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        use std::fmt::Write;
        let mut text = String::new();
        if let Some(file) = &self.file {
            write!(text, "{}", file.display())?;
            if let Some(line) = self.line {
                write!(text, ":{line}")?;
                if let Some(column) = self.column {
                    write!(text, ":{column}")?;
                }
            }
            text.push_str(": ");
        }
        if let Some(key) = &self.key {
            write!(text, "{key}: ")?;
        }
        // One line, whatever the source said.
        text.push_str(self.message.replace('\n', " ").trim());
        f.write_str(&crate::terminal::line(&text))
    }
}

impl std::error::Error for InputError {}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn input_error_is_one_line_with_location() {
        let e = InputError::new("must be in 0..=90\n(got 120)")
            .in_file("scene.toml")
            .at(12, Some(5))
            .key("lights[1].cutoff");
        assert_eq!(e.to_string(), "scene.toml:12:5: lights[1].cutoff: must be in 0..=90 (got 120)");
    }
}

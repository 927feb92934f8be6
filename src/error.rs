//! The one error type of the library, and the one-line messages a user acts on.
//!
//! Bad input (a scene key, an OBJ line, a value the caller passed) is an [`InputError`] naming
//! where it came from. What the device cannot do is a variant carrying the numbers (the size
//! asked for, the device's limit), so that a caller can say which of its own settings to change:
//! the library names no command-line flag, the binary adds them (`src/app/errors.rs`). A Vulkan
//! failure names the call that failed. Bugs panic; inputs never do.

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
    /// The device selector (an index or part of a name) matched no device.
    #[error("no Vulkan device matches `{selector}`; available: {available}")]
    DeviceNotFound {
        /// The selector as given (an index or part of a name).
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
    Job(#[from] JobError),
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
    #[error("out of device memory allocating {what} ({} MiB) on {device}", bytes / (1 << 20))]
    OutOfDeviceMemory {
        /// The allocation that failed, in words (its debug name, or "an 8000x8000 render
        /// target with 4 samples").
        what: String,
        /// Its size in bytes (the message shows MiB).
        bytes: u64,
        /// The device's name.
        device: String,
    },
    /// The device cannot render this many samples per pixel.
    #[error("{device} cannot render {samples} samples per pixel (it renders {})", list(supported))]
    SampleCountUnsupported {
        /// The samples per pixel asked for.
        samples: u32,
        /// The device's name.
        device: String,
        /// The sample counts the device can render (colour and depth both), ascending.
        supported: Vec<u32>,
    },
    /// A storage buffer of the scene is larger than the device's `maxStorageBufferRange`: the
    /// light products grow as material rows × lights.
    #[error(
        "the scene's {rows} material row(s) × {lights} light(s) need {} MiB of light products \
         ({product_bytes} bytes each), more than {device}'s maxStorageBufferRange of {} MiB: use \
         fewer lights or materials",
        bytes >> 20,
        limit >> 20
    )]
    LightProductsTooLarge {
        /// Material rows: each material, and again each where vertex colours replace `k_d`.
        rows: usize,
        /// Lights per row.
        lights: usize,
        /// Bytes of the largest storage binding (the light products, or the lights).
        bytes: u64,
        /// Bytes of one light product.
        product_bytes: usize,
        /// The device's `maxStorageBufferRange`, bytes.
        limit: u64,
        /// The device's name.
        device: String,
    },
    /// Depth read back from a multisampled frame: the depth buffer is not resolved.
    #[error(
        "read_depth reads the D32 depth buffer, which is not resolved with {samples} samples: \
         render with samples = 1, or ask for the `depth` pass (RenderOptions::passes)"
    )]
    DepthNotResolved {
        /// The frame's samples per pixel (more than 1).
        samples: u32,
    },
    /// The physical device has no queue family that can draw.
    #[error("{device} has no graphics queue")]
    NoGraphicsQueue {
        /// The device's name.
        device: String,
    },
    /// gpu-allocator could not be set up on the device.
    #[error("memory allocator: {source}")]
    AllocatorCreation {
        /// What gpu-allocator said.
        #[source]
        source: gpu_allocator::AllocationError,
    },
    /// An allocation failed for a reason other than running out of memory (that is
    /// [`Error::OutOfDeviceMemory`]).
    #[error("allocating {what}: {source}")]
    Allocation {
        /// The allocation's debug name.
        what: String,
        /// What gpu-allocator said.
        #[source]
        source: gpu_allocator::AllocationError,
    },
    /// Validation was on and the layer reported messages (each printed as it came).
    #[error("the validation layer reported {messages} message(s) (printed above)")]
    ValidationMessages {
        /// How many messages the layer reported.
        messages: usize,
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

/// `1, 4`: a list of numbers in words.
fn list(values: &[u32]) -> String {
    values.iter().map(u32::to_string).collect::<Vec<_>>().join(", ")
}

/// Maps a failed Vulkan call to [`Error::Vulkan`]: `.map_err(vk_err("vkCreateImage"))`.
pub(crate) fn vk_err(call: &'static str) -> impl Fn(vk::Result) -> Error {
    move |result| Error::Vulkan { call, result }
}

/// A name that is none of the known ones (a pass, a view, an up axis):
/// ``unknown pass `x` (known: a, b)``.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct UnknownName {
    /// What kind of name (`pass`, `view`).
    pub what: &'static str,
    /// The name as given.
    pub name: String,
    /// The word introducing the list (`known`, `views`).
    pub known_as: &'static str,
    /// The names there are.
    pub known: Vec<&'static str>,
}

impl fmt::Display for UnknownName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let UnknownName { what, name, known_as, known } = self;
        write!(f, "unknown {what} `{name}` ({known_as}: {})", known.join(", "))
    }
}

impl std::error::Error for UnknownName {}

impl UnknownName {
    /// The one of `all` whose `name` is `s`, or the error listing every name there is:
    /// ``unknown {what} `s` ({known_as}: ...)``.
    pub(crate) fn lookup<T: Copy>(
        s: &str,
        all: &[T],
        name: impl Fn(T) -> &'static str,
        what: &'static str,
        known_as: &'static str,
    ) -> Result<T, UnknownName> {
        all.iter().copied().find(|&t| name(t) == s).ok_or_else(|| UnknownName {
            what,
            name: s.to_string(),
            known_as,
            known: all.iter().map(|&t| name(t)).collect(),
        })
    }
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
    /// The key (`lights[2].cutoff`), or the flag where the binary names one (`--size`).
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

/// A job that failed as a whole.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum JobError {
    /// Frames failed: the first, with why, and how many more.
    #[error("frame {frame} failed: {why}{}", more_text(*more))]
    FramesFailed {
        /// The first failed frame's index.
        frame: usize,
        /// Why it failed.
        why: String,
        /// How many other frames failed.
        more: usize,
    },
    /// A job of one image failed: its error is the job's.
    #[error("{why}")]
    ImageFailed {
        /// Why.
        why: String,
    },
    /// The run was cancelled before every frame was started.
    #[error("cancelled after {written} frame(s); a resumed run goes on")]
    Cancelled {
        /// Frames written before it stopped.
        written: usize,
    },
    /// The encoder threads stopped taking frames.
    #[error("the encoders stopped")]
    EncodersStopped,
    /// A resumed run of a job without a manifest.
    #[error("resuming needs a manifest: set [output] manifest or give the job one")]
    ResumeWithoutManifest,
}

fn more_text(more: usize) -> String {
    if more > 0 { format!(" (and {more} more)") } else { String::new() }
}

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

//! The binary's errors, and the one line a user reads for each.
//!
//! The library says what is wrong in its own terms (an image larger than the device allows,
//! a device out of memory) and names no command-line flag; [`line`] adds the flag that sets
//! what the library refused, since only the binary knows its flags. What only the binary can
//! fail at (two images that differ, a conformance check, a benchmark) is an [`AppError`]
//! variant of its own.

use std::path::PathBuf;

use super::Command;
use vkshade::check::GateFailures;
use vkshade::error::{Error, InputError};

/// `Result` with [`AppError`] as the error.
pub type Result<T, E = AppError> = std::result::Result<T, E>;

/// Everything a command can fail at.
#[derive(Debug, thiserror::Error)]
pub enum AppError {
    /// The library's error.
    #[error("{0}")]
    Library(#[from] Error),
    /// `vkshade compare`: the images are not within the gate.
    #[error("images differ beyond the {gate} gate: {why}")]
    ImagesDiffer {
        /// The gate, lower case (`phong`).
        gate: String,
        /// Which bounds failed, or how many pixels differ under `exact`.
        why: Difference,
    },
    /// `vkshade check`: modes that failed the conformance gates.
    #[error("{} failed the conformance gates (see {})", modes.join(", "), out.display())]
    ConformanceFailed {
        /// The modes that failed (`Phong`).
        modes: Vec<String>,
        /// Where the expected / actual / diff images are.
        out: PathBuf,
    },
    /// `vkshade bench`: a benchmarked way of rendering did not do its work.
    #[error("{0}")]
    Bench(#[from] BenchError),
}

impl From<InputError> for AppError {
    fn from(e: InputError) -> Self {
        AppError::Library(e.into())
    }
}

/// A flag's value that does not parse (clap prints it after the flag and the value).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ArgError {
    /// Not `WIDTHxHEIGHT`.
    #[error("`{text}` is not WIDTHxHEIGHT (e.g. 1920x1080)")]
    NotSize {
        /// The value as given.
        text: String,
    },
    /// A width or height of 0.
    #[error("{side} must be at least 1")]
    ZeroSide {
        /// `width` or `height`.
        side: &'static str,
    },
    /// A width or height that is not a whole number.
    #[error("{side} `{text}` is not a whole number")]
    SideNotWhole {
        /// `width` or `height`.
        side: &'static str,
        /// The side as given.
        text: String,
    },
    /// Not four numbers in 0..255.
    #[error("`{text}` is not R,G,B,A with each in 0..255")]
    NotRgba {
        /// The value as given.
        text: String,
    },
}

/// How two images differ beyond a gate.
#[derive(Debug, thiserror::Error)]
pub enum Difference {
    /// The gate's bounds that failed.
    #[error("{0}")]
    Gate(GateFailures),
    /// `exact`: within the faceted gate, but not bit-equal.
    #[error("{pixels} pixels differ")]
    NotExact {
        /// Pixels that differ.
        pixels: usize,
    },
}

/// A benchmark that could not measure what it meant to.
#[derive(Debug, thiserror::Error)]
pub enum BenchError {
    /// A `vkshade render` child process failed.
    #[error("`{} render{args}` failed during the benchmark", exe.display())]
    RenderFailed {
        /// The binary run.
        exe: PathBuf,
        /// The arguments worth naming (` ... --orbit 8`), or none.
        args: String,
    },
    /// The library's job wrote fewer frames than the orbit has views.
    #[error("the benchmark's job wrote {written} of {views} frames")]
    JobFramesMissing {
        /// Frames written.
        written: usize,
        /// Views of the orbit.
        views: usize,
    },
    /// A batch wrote another number of PNG files than the orbit has views.
    #[error("the benchmark's batch wrote {pngs} PNG files into {}, not {views}", dir.display())]
    BatchFilesMissing {
        /// PNG files found.
        pngs: usize,
        /// Where.
        dir: PathBuf,
        /// Views of the orbit.
        views: usize,
    },
    /// The soak's renderer drew a frame unlike its first.
    #[error("soak: a frame differs from the first")]
    SoakFrameDiffers,
    /// The soak's resident set grew past the bound.
    #[error(
        "soak: the resident set (less JIT code) grew past {max_kib} KiB after the warm-up ({})",
        grew.iter().map(|(phase, kib)| format!("{phase}: {kib} KiB")).collect::<Vec<_>>().join(", ")
    )]
    SoakGrew {
        /// The allowed growth, KiB.
        max_kib: u64,
        /// The phases that grew past it, with their growth in KiB.
        grew: Vec<(&'static str, i64)>,
    },
    /// `/proc/self/smaps` had no resident-set lines to sum.
    #[error("/proc/self/smaps: no Rss lines")]
    NoResidentSet,
}

/// The flags of the command being run that change what the device is asked for, so that
/// [`line`] names only flags the user can pass to it.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Flags {
    /// `--size`.
    pub size: bool,
    /// `--samples`.
    pub samples: bool,
    /// `--cpu`.
    pub cpu: bool,
    /// `--device`.
    pub device: bool,
}

impl Flags {
    /// The flags of `vkshade render`: every one.
    pub const RENDER: Flags = Flags { size: true, samples: true, cpu: true, device: true };

    /// The flags of `command`.
    pub fn of(command: &Command) -> Flags {
        let all = Flags::RENDER;
        match command {
            Command::Render(_) => all,
            Command::Explain(_) => Flags { samples: false, ..all },
            Command::Check(_) | Command::Bench(_) => Flags { size: true, device: true, ..Flags::default() },
            Command::Devices(_) => Flags { device: true, ..Flags::default() },
            Command::Compare(_) | Command::DemoScene => Flags::default(),
        }
    }
}

/// The user's one line for `e` (without `error: `): the library's words, and the flags of
/// the command that change what it refused, where the library's text names only the setting.
pub fn line(e: &AppError, flags: Flags) -> String {
    match e {
        AppError::Library(e) => library_line(e, flags),
        e => e.to_string(),
    }
}

/// [`line`] of a library error (a frame's, reported as it happens).
pub fn library_line(e: &Error, flags: Flags) -> String {
    match e {
        Error::OutOfDeviceMemory { .. } => {
            let smaller = [(flags.size, "a smaller --size"), (flags.samples, "--samples 1")];
            let smaller: Vec<&str> = smaller.iter().filter(|(given, _)| *given).map(|(_, f)| *f).collect();
            let mut hints = Vec::new();
            if !smaller.is_empty() {
                hints.push(format!("{} needs less", smaller.join(" or ")));
            }
            if flags.cpu {
                hints.push("--cpu renders with the CPU reference, in host memory".to_string());
            }
            if hints.is_empty() { e.to_string() } else { format!("{e}: {}", hints.join("; ")) }
        }
        Error::ImageTooLarge { .. } if flags.size => format!("{e}: a smaller --size fits"),
        Error::SampleCountUnsupported { .. } if flags.samples => {
            format!("{e}: --samples 1 renders on every device")
        }
        Error::DeviceNotFound { .. } if flags.device => format!("{e} (--device, or VKSHADE_DEVICE)"),
        Error::DeviceNotFound { .. } => format!("{e} (VKSHADE_DEVICE)"),
        e => e.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const RENDER: Flags = Flags { size: true, samples: true, cpu: true, device: true };

    fn oom() -> Error {
        Error::OutOfDeviceMemory { what: "a target".into(), bytes: 3 << 20, device: "gpu".into() }
    }

    #[test]
    fn the_binary_names_the_flag_the_library_does_not() {
        assert!(!oom().to_string().contains("--"), "{}", oom());
        assert_eq!(
            line(&oom().into(), RENDER),
            "out of device memory allocating a target (3 MiB) on gpu: a smaller --size or --samples 1 \
             needs less; --cpu renders with the CPU reference, in host memory"
        );
        let samples =
            Error::SampleCountUnsupported { samples: 8, device: "gpu".into(), supported: vec![1, 4] };
        assert_eq!(
            line(&samples.into(), RENDER),
            "gpu cannot render 8 samples per pixel (it renders 1, 4): --samples 1 renders on every device"
        );
    }

    #[test]
    fn only_the_flags_the_command_has_are_named() {
        let check = Flags { size: true, device: true, ..Flags::default() };
        assert_eq!(
            line(&oom().into(), check),
            "out of device memory allocating a target (3 MiB) on gpu: a smaller --size needs less"
        );
        let missing = || Error::DeviceNotFound { selector: "x".into(), available: "0 = gpu".into() };
        assert!(line(&missing().into(), check).ends_with("(--device, or VKSHADE_DEVICE)"));
        assert!(line(&missing().into(), Flags::default()).ends_with("; available: 0 = gpu (VKSHADE_DEVICE)"));
    }
}

//! What can go wrong with a job beyond one bad input value: a variant per kind of failure,
//! with the values as fields. The library's words name no flag of the binary; the binary
//! turns a variant into the flag that caused it (`src/app/render.rs`).

use crate::error::InputError;
use crate::scene::error::KeyError;

/// A swept value that cannot be set: where the sweep came from, which value, and why.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{origin}: values[{index}] = {value}: {key}: {source}")]
pub struct SweepError {
    /// Where the sweep was given: `scene.toml:14: sweep[0]`, or the caller's name for its
    /// sweeps.
    pub origin: String,
    /// The value's index in the sweep.
    pub index: usize,
    /// The value.
    pub value: toml::Value,
    /// The key path swept.
    pub key: String,
    /// Why it cannot be set.
    pub source: Box<KeyError>,
}

impl From<SweepError> for InputError {
    fn from(e: SweepError) -> InputError {
        InputError::new(e.to_string())
    }
}

impl From<SweepError> for crate::error::Error {
    fn from(e: SweepError) -> crate::error::Error {
        InputError::from(e).into()
    }
}

/// What is wrong with a sweep given as text, `KEY=V1,V2,...` ([`super::parse_sweep_arg`]).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum SweepArgError {
    /// No `=`.
    #[error("`{text}` is not KEY=VALUE,VALUE,...")]
    NotKeyValues {
        /// The text as given.
        text: String,
    },
    /// Brackets or braces that do not pair.
    #[error("`{text}`: unbalanced brackets")]
    Unbalanced {
        /// The text as given.
        text: String,
    },
    /// Two commas in a row, or one at an end.
    #[error("`{text}`: an empty value")]
    EmptyValue {
        /// The text as given.
        text: String,
    },
    /// An item that is more TOML than one value (`5\nbogus = 1`).
    #[error(
        "`{item}` is more than one value: a swept value is one TOML value (10, [1, 0, 0], \
         \"x\", {{ illuminant = \"A\" }}) or a bare word"
    )]
    MoreThanOneValue {
        /// The item.
        item: String,
    },
}

/// What is wrong with a job's views (`[views]`, or the caller's).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ViewsError {
    /// None or several of the four kinds.
    #[error("give exactly one of orbit, named, file, cameras")]
    NotOneKind,
    /// An orbit of no views, or of more than a job renders.
    #[error("orbit.count must be in 1..={} (got {count})", super::load::MAX_FRAMES)]
    OrbitCount {
        /// The count given.
        count: usize,
    },
    /// An empty list of views.
    #[error("{list} is empty")]
    Empty {
        /// `named` or `cameras`.
        list: &'static str,
    },
    /// A named view that does not exist.
    #[error("named: {0}")]
    UnknownName(crate::error::UnknownName),
    /// A view's camera that cannot be resolved.
    #[error("{view}: {}: {source}", source.key())]
    Camera {
        /// The view's name.
        view: String,
        /// What is wrong, and with which key.
        source: crate::camera::CameraError,
    },
    /// A views file that cannot be read.
    #[error("{message}")]
    File {
        /// The reader's error, in words.
        message: String,
    },
}

/// What is wrong with a sweep's `range = { from, to, count }`.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RangeError {
    /// No values, or more than a job renders.
    #[error("count must be in 1..={} (got {count})", super::load::MAX_FRAMES)]
    Count {
        /// The count given.
        count: usize,
    },
    /// An end that is not finite.
    #[error("from and to must be finite")]
    NotFinite,
}

/// An output path that is no template.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("`{text}`: {source}")]
pub struct OutputPathError {
    /// The path as given.
    pub text: String,
    /// What is wrong with it.
    pub source: super::template::TemplateError,
}

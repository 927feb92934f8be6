//! Checking one renderer against another: the image comparison ([`compare`]: coverage, colour
//! error in LSB, the gates of each mode, heat maps) and the conformance verdict built on it
//! (`conformance`: tolerant on every device, exact on a lavapipe the reference has a profile
//! of).

pub(crate) mod compare;
pub(crate) mod conformance;

pub use compare::{
    DEPTH_TOLERANCE, ExactDiff, FACETED, GOURAUD, Gate, GateFailures, Masks, Metrics, PHONG, PassDiff,
    compare, exact_diff, gate, heat_map, max_depth_difference, pass_diffs,
};
pub use conformance::{Check, Selection, Tier, check, select};

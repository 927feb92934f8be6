//! Checking one renderer against another: the image comparison ([`compare`]: coverage, colour
//! error in LSB, the gates of each mode, heat maps) and the conformance verdict built on it
//! ([`conformance`]: tolerant on every device, exact on a lavapipe the reference has a profile
//! of).

pub mod compare;
pub mod conformance;

//! The lecture's figures, each one labelled sheet rendered by the library: the build-up of
//! the shading model term by term and mode by mode ([`explain`]), and why spectral shading
//! matters ([`metamers`]).

pub mod explain;
pub mod metamers;

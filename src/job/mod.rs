//! Pieces of a batch job, one run rendering many frames: where each frame's image goes
//! ([`template`]) and the frames' cameras as a nerfstudio / instant-ngp dataset
//! ([`transforms`]).

pub mod template;
pub mod transforms;

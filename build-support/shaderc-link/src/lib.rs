//! The native link flags the `shaderc` crate needs on this system, for vkshade's `build.rs`.
//!
//! The `shaderc` crate links the system's `libshaderc.so` when it finds one. Debian 12's
//! (`libshaderc-dev` 2023.2) is under-linked: it leaves glslang's and SPIRV-Tools' symbols
//! undefined, expecting the program to link Debian's static `libglslang.a`,
//! `libSPIRV-Tools.a`, ... itself. A build script cannot add link flags to its own link, so
//! this crate's build script probes the system (it links and runs a small C program against
//! libshaderc with each candidate set of libraries, the first that compiles a shader wins) and
//! emits the set that works; `build.rs` depends on this crate and so gets them.
//!
//! Using it: `use shaderc_link as _;` in the build script, and [`LINKED`] to say which set
//! it got.

/// What the probe found, in words: e.g. "libshaderc.so + static glslang, SPIRV-Tools (...)",
/// or "libshaderc.so (complete)".
pub const LINKED: &str = env!("SHADERC_LINK_FOUND");

//! The book's Rust examples — the README and every page of docs/ — compiled as doc tests so
//! they cannot drift: one item per page, pages without Rust examples included, so that an
//! example added to any page is compiled.

#[doc = include_str!("../README.md")]
pub struct Readme;

#[doc = include_str!("../docs/building.md")]
pub struct Building;

#[doc = include_str!("../docs/command-line.md")]
pub struct CommandLine;

#[doc = include_str!("../docs/jobs.md")]
pub struct Jobs;

#[doc = include_str!("../docs/library.md")]
pub struct Library;

#[doc = include_str!("../docs/limits.md")]
pub struct Limits;

#[doc = include_str!("../docs/meshes.md")]
pub struct Meshes;

#[doc = include_str!("../docs/passes.md")]
pub struct Passes;

#[doc = include_str!("../docs/performance.md")]
pub struct Performance;

#[doc = include_str!("../docs/reference.md")]
pub struct Reference;

#[doc = include_str!("../docs/scene-files.md")]
pub struct SceneFiles;

#[doc = include_str!("../docs/shaders.md")]
pub struct Shaders;

#[doc = include_str!("../docs/shading.md")]
pub struct Shading;

#[doc = include_str!("../docs/spectral.md")]
pub struct Spectral;

#[doc = include_str!("../docs/testing.md")]
pub struct Testing;

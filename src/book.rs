//! The book's Rust examples (README.md and docs/*.md), compiled as doc tests so they cannot drift.
//!
//! One item per page that has Rust examples: a page that gains one gets an item here.

#[doc = include_str!("../README.md")]
pub struct Readme;

#[doc = include_str!("../docs/library.md")]
pub struct Library;

#[doc = include_str!("../docs/jobs.md")]
pub struct Jobs;

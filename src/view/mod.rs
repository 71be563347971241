//! What a person looks at.
//!
//! - [`summary`]: descriptive numbers about a motion.
//! - [`picture`]: filmstrips and bar charts as PNG.
//! - [`preview`]: the HTML preview of an input and its styled output.

pub mod escape;
pub mod picture;
pub mod preview;
pub mod sheet;
pub mod summary;

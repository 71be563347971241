//! What a person looks at.
//!
//! - [`summary`]: descriptive numbers about a motion.
//! - [`picture`]: filmstrips and bar charts as PNG.
//! - [`preview`]: the HTML preview of an input and its styled output.
//! - [`sheet`]: the HTML library sheet, every style applied to one input.
//! - [`escape`]: the one place where text is escaped for HTML and JavaScript; both pages
//!   are built only through it.

pub mod escape;
pub mod picture;
pub mod preview;
pub mod sheet;
pub mod summary;

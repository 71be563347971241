//! The style library: the SQLite store, motion descriptors and the nearest-match choice.
//! Depends on [`crate::style`] and what it depends on.

pub mod choice;
pub mod descriptors;
pub mod store;
pub mod validate;

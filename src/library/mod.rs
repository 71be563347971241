//! The style library: the SQLite store, motion descriptors and the nearest-match choice.
//! Depends on [`crate::style`] and what it depends on.

pub mod choice;
/// The motion descriptors a query compares live with the body model
/// ([`crate::body::descriptors`]), so that feature sets can carry their base's.
pub use crate::body::descriptors;
pub mod store;
pub mod validate;

//! Style features: time warps, extraction, application to a new motion and their bytes.
//! Depends on [`crate::body`] and [`crate::motion`].

pub mod apply;
pub mod codec;
pub mod features;

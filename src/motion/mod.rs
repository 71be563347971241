//! Skeletons and clips with no humanoid knowledge. Depends only on [`crate::bvh`].
//!
//! - [`skeleton`]: the flat working types, a skeleton and a clip.
//! - [`kinematics`]: forward kinematics.
//! - [`euler`]: BVH rotation channels ↔ quaternions.
//! - [`edit`]: trimming, resampling, rotation-order changes.
//! - [`ik`]: inverse kinematics, joint rotations back from positions.
//! - [`mirror`]: clips mirrored across the skeleton's sagittal plane.
//! - [`signal`]: smoothing of sampled signals.

pub mod edit;
pub mod euler;
pub mod ik;
pub mod kinematics;
pub mod mirror;
pub mod signal;
pub mod skeleton;

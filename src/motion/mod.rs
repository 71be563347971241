//! Skeletons and clips with no humanoid knowledge: the flat working types, forward
//! kinematics, Euler angles, editing (trim, resample, reorder) and inverse kinematics.
//! Depends only on [`crate::bvh`].

pub mod edit;
pub mod euler;
pub mod ik;
pub mod kinematics;
pub mod skeleton;

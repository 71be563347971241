//! The body model: which joint plays which role, body measurements, foot contacts, keytimes
//! and the abstract posture. Depends on [`crate::motion`].
//!
//! In the order the pipeline uses them:
//!
//! - [`roles`]: which joint is the pelvis, a hand, a knee…; [`rig`]: the rig files that
//!   override them.
//! - [`measure`]: limb lengths, by which the body model normalises; [`rest`]: which way
//!   the rig's bones lie at rest, which says whether two rigs' joint rotations compare.
//! - [`contacts`]: when each foot is planted.
//! - [`keytimes`]: the frames that divide a motion into segments (gait cycles and actions,
//!   and which source wins); [`sidecar`]: keytime files beside a BVH file; [`loops`]: clips
//!   that are one repetition of a loop.
//! - [`posture`]: the abstract posture per frame, in body frames.
//! - [`analysis`]: a motion with all of the above computed once; [`descriptors`]: what
//!   kind of motion it is (cyclic, what moves, where to and how fast), which says how near
//!   two motions are.

pub mod analysis;
pub mod contacts;
pub mod descriptors;
pub mod keytimes;
pub mod loops;
pub mod measure;
pub mod posture;
pub mod rest;
pub mod rig;
pub mod roles;
pub mod sidecar;

//! The body model: which joint plays which role, body measurements, foot contacts, keytimes
//! and the abstract posture. Depends on [`crate::motion`].

pub mod analysis;
pub mod contacts;
pub mod keytimes;
pub mod posture;
pub mod roles;

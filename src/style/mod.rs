//! Style features: time warps, extraction, application to a new motion, blending several
//! sets into one ([`blend`]), their use on another effector ([`remap`]) and their bytes.
//! Depends on [`crate::body`] and [`crate::motion`].

pub mod apply;
pub mod blend;
pub mod codec;
pub mod features;
pub mod remap;
pub mod statistics;
pub mod validate;

use crate::body::analysis::AnalysedMotion;

impl AnalysedMotion {
    /// How this motion loops, when it is one repetition of a loop.
    pub fn looping(&self) -> Option<apply::Looping> {
        self.period.map(|period| apply::Looping {
            period,
            source_frames: self.source_clip.frame_count(),
        })
    }

    /// The style features that turn this (base) motion into `reference`.
    ///
    /// # Errors
    /// As [`features::extract`].
    pub fn features_to(
        &self,
        reference: &AnalysedMotion,
    ) -> Result<features::StyleFeatures, features::FeatureError> {
        features::extract(
            &self.analysis,
            &self.name,
            &reference.analysis,
            &reference.name,
        )
    }

    /// This motion styled by `features`.
    ///
    /// # Errors
    /// As [`apply::apply_clip`].
    pub fn styled(
        &self,
        features: &features::StyleFeatures,
        options: apply::ApplyOptions,
    ) -> Result<apply::Styled, apply::ApplyError> {
        apply::apply_clip(
            features,
            &self.skeleton,
            &self.roles,
            &self.analysis,
            self.looping(),
            options,
        )
    }
}

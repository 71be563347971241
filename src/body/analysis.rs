//! One analysed motion: everything the body model finds in a motion, computed once and passed
//! on to extraction, application, the library and the evaluation.
//!
//! Forward kinematics runs once for the clip as read; role finding, loop detection, keytime
//! placement, contacts and the posture track all read those poses, and a loop repeated to
//! cover its keytimes gets its poses by tiling them ([`ClipPoses::tiled`]), not by running
//! forward kinematics again.

use serde::Serialize;

use crate::body::contacts::{self, ContactParams, Contacts};
use crate::body::keytimes::{self, KeyError, KeySource};
use crate::body::posture::{self, Mover, PostureTrack};
use crate::body::roles::{RigFile, RoleError, Roles};
use crate::motion::kinematics::{ClipPoses, forward_clip};
use crate::motion::skeleton::{Clip, Skeleton};

/// A motion with everything the method computes from it: the clip covering its keytimes (a
/// loop repeated as needed), forward kinematics, contacts, postures.
#[derive(Clone, Debug)]
pub struct Analysis {
    pub clip: Clip,
    pub poses: ClipPoses,
    pub contacts: Contacts,
    pub track: PostureTrack,
    pub keys: Vec<usize>,
    pub cyclic: bool,
}

/// Analyses `clip` with `keys` (see [`keytimes`]); `period` is its loop period, if it loops.
/// Runs forward kinematics; [`analyse_with_poses`] takes poses already computed.
pub fn analyse(
    skeleton: &Skeleton,
    roles: &Roles,
    clip: &Clip,
    keys: &[usize],
    period: Option<usize>,
    cyclic: bool,
) -> Analysis {
    analyse_with_poses(
        skeleton,
        roles,
        clip,
        &forward_clip(skeleton, clip),
        keys,
        period,
        cyclic,
    )
}

/// As [`analyse`], given `poses`, the forward kinematics of `clip`.
pub fn analyse_with_poses(
    skeleton: &Skeleton,
    roles: &Roles,
    clip: &Clip,
    poses: &ClipPoses,
    keys: &[usize],
    period: Option<usize>,
    cyclic: bool,
) -> Analysis {
    let (clip, poses) =
        keytimes::covering_clip_with_poses(skeleton, roles, clip, poses, keys, period);
    let contacts = contacts::detect(
        skeleton,
        roles,
        &poses,
        clip.frame_time(),
        &ContactParams::default(),
    );
    let track = posture::track(
        skeleton,
        roles,
        &poses,
        &contacts,
        keys,
        clip.frame_time(),
        cyclic,
    );
    Analysis {
        clip,
        poses,
        contacts,
        track,
        keys: keys.to_vec(),
        cyclic,
    }
}

/// Keytimes a caller already has (from a flag or a sidecar), with where they came from;
/// without them [`AnalysedMotion::new`] places them automatically.
#[derive(Clone, Debug, PartialEq)]
pub struct GivenKeys {
    pub keys: Vec<usize>,
    pub source: KeySource,
}

/// Why a motion could not be analysed.
#[derive(Debug, thiserror::Error)]
pub enum AnalysisError {
    #[error("{name}: joint roles: {cause}")]
    Roles { name: String, cause: RoleError },
    #[error("{name}: keytimes: {cause}")]
    Keys { name: String, cause: KeyError },
}

/// A motion read, mapped and analysed once (see the module documentation).
#[derive(Clone, Debug)]
pub struct AnalysedMotion {
    /// The motion's name in reports and errors (usually its path).
    pub name: String,
    pub skeleton: Skeleton,
    /// The clip as read; [`Analysis::clip`] is it repeated to cover a loop's keytimes.
    pub source_clip: Clip,
    pub roles: Roles,
    /// The keytimes' origin.
    pub key_source: KeySource,
    /// The loop period, when the clip is one repetition of a loop.
    pub period: Option<usize>,
    /// For a non-cyclic action, what moves most.
    pub primary_mover: Option<Mover>,
    pub analysis: Analysis,
}

impl AnalysedMotion {
    /// Finds roles (with `rig`'s overrides), keytimes (`given`, else automatic), whether it
    /// is cyclic and its loop period, and analyses `clip`, running forward kinematics once.
    ///
    /// # Errors
    /// [`AnalysisError::Roles`] if a role cannot be found, [`AnalysisError::Keys`] if the
    /// given keytimes do not fit the clip.
    pub fn new(
        name: &str,
        skeleton: Skeleton,
        clip: Clip,
        rig: &RigFile,
        given: Option<GivenKeys>,
    ) -> Result<AnalysedMotion, AnalysisError> {
        let poses = forward_clip(&skeleton, &clip);
        let roles = Roles::find_with(&skeleton, Some(&poses), rig).map_err(|cause| {
            AnalysisError::Roles {
                name: name.to_string(),
                cause,
            }
        })?;
        let detection = keytimes::detect_with_poses(&skeleton, &roles, &clip, &poses);
        let period = keytimes::loop_period(&roles, &poses);
        let (keys, key_source) = match given {
            Some(g) => (g.keys, g.source),
            None => (
                detection.keys.clone(),
                KeySource::Automatic(detection.method.clone()),
            ),
        };
        keytimes::validate(&keys, clip.frame_count(), period).map_err(|cause| {
            AnalysisError::Keys {
                name: name.to_string(),
                cause,
            }
        })?;
        let analysis = analyse_with_poses(
            &skeleton,
            &roles,
            &clip,
            &poses,
            &keys,
            period,
            detection.cyclic,
        );
        Ok(AnalysedMotion {
            name: name.to_string(),
            skeleton,
            source_clip: clip,
            roles,
            key_source,
            period,
            primary_mover: detection.primary_effector.and_then(Mover::from_index),
            analysis,
        })
    }

    /// As [`AnalysedMotion::new`] with automatic keytimes and roles found without a rig file.
    ///
    /// # Errors
    /// [`AnalysisError::Roles`] if a role cannot be found.
    pub fn automatic(
        name: &str,
        skeleton: Skeleton,
        clip: &Clip,
    ) -> Result<AnalysedMotion, AnalysisError> {
        AnalysedMotion::new(name, skeleton, clip.clone(), &RigFile::default(), None)
    }

    /// The keytimes the analysis uses.
    pub fn keys(&self) -> &[usize] {
        &self.analysis.keys
    }

    pub fn is_cyclic(&self) -> bool {
        self.analysis.cyclic
    }

    /// Seconds from the first keytime to the last.
    pub fn keyed_seconds(&self) -> f64 {
        let k = &self.analysis.keys;
        (k[k.len() - 1] - k[0]) as f64 * self.analysis.clip.frame_time()
    }

    /// A short account of the analysis for reports (`--json`).
    pub fn summary(&self) -> AnalysisSummary {
        AnalysisSummary {
            name: self.name.clone(),
            keys: self.analysis.keys.clone(),
            key_source: self.key_source.to_string(),
            cyclic: self.analysis.cyclic,
            period: self.period,
            primary_mover: self.primary_mover.map(Mover::name),
        }
    }
}

/// What [`AnalysedMotion::summary`] reports.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct AnalysisSummary {
    pub name: String,
    pub keys: Vec<usize>,
    pub key_source: String,
    pub cyclic: bool,
    pub period: Option<usize>,
    pub primary_mover: Option<&'static str>,
}

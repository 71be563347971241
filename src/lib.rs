//! styledb: extract motion style features from example motion capture, store them, and apply
//! them to new motions, after Terasaki & Oshita, "Motion Style Transformation by Extracting and
//! Applying Motion Features".
//!
//! # Conventions
//!
//! These hold everywhere in the crate; nothing below restates them.
//!
//! - **Up axis**: +Y, as the BVH format assumes. The Bandai-Namco and CMU/Xia data are Y-up.
//!   [`summary::Summary`] *detects* the up axis from the motion itself and reports it, so a
//!   Z-up file is flagged rather than silently misread; the pipeline itself assumes Y up.
//! - **Units**: kept exactly as in the file (centimetres for Bandai, CMU units for Xia). Nothing
//!   is rescaled on reading or writing; quantities that must compare across bodies are normalised
//!   by limb lengths later in the pipeline, never by a guessed unit.
//! - **Angles**: radians inside the crate. Degrees exist only in the BVH text and in
//!   [`bvh::Bvh`], the file-format type.
//! - **Rotation channels** compose in file order: `Zrotation Xrotation Yrotation` means
//!   `R = Rz · Rx · Ry`, so the last channel acts first on a vector.
//! - **Column vectors**: a joint's global transform is `G_parent · T(local_translation) ·
//!   R(local_rotation)`; quaternions multiply the same way (`q_global = q_parent * q_local`).
//! - **Time**: a clip has a fixed `frame_time` in seconds; frame `i` is at `i * frame_time`.
//! - **Precision**: `f64` throughout (`DVec3`, `DQuat`), so that read → write → read of a BVH
//!   file keeps its values to far better than 1e-6 relative.
//! - **Names**: arrays of per-joint values are plural nouns (`local_rotations`,
//!   `global_positions`).
//! - **Words**: a "frame" is an animation frame; a body basis is a "body frame" or "basis"
//!   (its type is `BodyFrames`); the span between two keytimes is a "segment".
//!
//! # Example
//!
//! ```
//! let text = "HIERARCHY\nROOT hips\n{\n OFFSET 0 0 0\n \
//!             CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n \
//!             JOINT spine\n {\n  OFFSET 0 10 0\n  CHANNELS 3 Zrotation Xrotation Yrotation\n \
//!             }\n}\nMOTION\nFrames: 1\nFrame Time: 0.0333333\n0 90 0 90 0 0 0 0 0\n";
//! let motion = styledb::Motion::from_bvh(styledb::bvh::from_str(text, "tiny.bvh")?, "tiny.bvh")?;
//! let poses = styledb::kinematics::forward_clip(&motion.skeleton, &motion.clip);
//! // The root stands at 90 up and turns 90° about Z, which swings the spine's +Y to -X.
//! let spine = poses.global_positions(0)[1];
//! assert!((spine - glam::DVec3::new(-10.0, 90.0, 0.0)).length() < 1e-9);
//! # Ok::<(), styledb::Error>(())
//! ```
//!
//! # Pipeline
//!
//! One folder per stage, in data-flow order; each stage depends only on those before it.
//!
//! - [`bvh`]: BVH text ↔ [`Bvh`], the file-format type (a reader and a writer).
//! - [`motion`]: the working types, with no humanoid knowledge: [`skeleton`] (flat skeleton
//!   and clip), [`kinematics`] (forward kinematics), [`euler`] (BVH angles ↔ quaternions),
//!   [`edit`] (trimming, resampling, rotation-order changes), [`ik`] (joint rotations back
//!   from positions) and [`motion::signal`] (smoothing, widths in seconds at the caller).
//! - [`body`]: the body model: [`roles`] (which joint is the pelvis, a hand, a knee…) with
//!   [`body::rig`] (rig files that override them), [`body::measure`] (limb lengths),
//!   [`contacts`] (foot contacts), [`keytimes`] (segment boundaries) with [`body::sidecar`]
//!   (keytime files) and [`body::loops`] (looping clips), [`posture`] (the 54-number abstract
//!   posture), [`body::analysis`] (all of it computed once for a motion) and [`descriptors`]
//!   (what kind of motion it is, which a query compares).
//! - [`style`]: [`features`] (time warps and style features), [`style::statistics`] (the
//!   posture statistics and their change), [`style::blend`] (several feature sets as one),
//!   [`apply`] (features onto a new motion, back through [`ik`] to a BVH file) and [`codec`]
//!   (their bytes).
//! - [`library`]: [`store`] (the SQLite style library) and [`library::choice`] (the nearest
//!   matches, blended, or a mix of styles).
//!
//! - [`gltf`]: a writer stage beside [`bvh`]: a clip → a skinned, animated glTF document
//!   (`.glb` or `.gltf`).
//!
//! Beside the stages: [`evaluate`] (a style transfer measured against ground truth),
//! [`view`] ([`summary`]: descriptive numbers, [`picture`]: pictures, [`preview`]: the HTML
//! preview, [`sheet`]: the library sheet, [`view::escape`]: the one place text is escaped
//! for HTML and JavaScript) and [`synth`] (the sample motions in `data/`). The `styledb` binary
//! (`src/bin/styledb/`, one file per subcommand) sits on top of them all.

pub mod body;
pub mod bvh;
pub mod evaluate;
pub mod gltf;
pub mod library;
pub mod motion;
pub mod style;
pub mod synth;
pub mod view;

// The stage modules by their short names, so that `styledb::kinematics` and the like keep
// working for tests, benches and users.
pub use body::{contacts, descriptors, keytimes, posture, roles};
pub use library::store;
pub use motion::{edit, euler, ik, kinematics, skeleton};
pub use style::{apply, codec, features};
pub use view::{picture, preview, sheet, summary};

pub use bvh::{Bvh, BvhError};
pub use skeleton::{Clip, Skeleton, SkeletonError};

/// A motion read from a file: the text's own form and the working types built from it.
#[derive(Clone, Debug)]
pub struct Motion {
    /// The file as read; kept so that unedited values can be written back exactly.
    pub source: Bvh,
    pub skeleton: Skeleton,
    pub clip: Clip,
}

/// Any failure of a crate-level operation, with the file it concerns.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    #[error(transparent)]
    Bvh(#[from] BvhError),
    #[error("{path}: {cause}")]
    Skeleton { path: String, cause: SkeletonError },
}

/// Reads a BVH file and builds its skeleton and clip.
///
/// # Errors
/// [`Error::Bvh`] if the file cannot be read or parsed, [`Error::Skeleton`] if its hierarchy
/// is not a valid skeleton (for example two joints with one name).
pub fn read_motion(path: impl AsRef<std::path::Path>) -> Result<Motion, Error> {
    let path = path.as_ref();
    let source = bvh::read_file(path)?;
    Motion::from_bvh(source, &path.display().to_string())
}

impl Motion {
    /// Builds the working types of `source`; `name` names it in errors.
    ///
    /// # Errors
    /// [`Error::Skeleton`] if the hierarchy is not a valid skeleton.
    pub fn from_bvh(source: Bvh, name: &str) -> Result<Motion, Error> {
        let with_path = |cause| Error::Skeleton {
            path: name.to_string(),
            cause,
        };
        let skeleton = Skeleton::from_bvh(&source).map_err(with_path)?;
        let clip = Clip::from_bvh(&skeleton, &source).map_err(with_path)?;
        Ok(Motion {
            source,
            skeleton,
            clip,
        })
    }
}

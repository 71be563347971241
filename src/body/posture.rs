//! The abstract posture P(t): 54 numbers per frame that describe a pose independently of the
//! skeleton it was recorded on (§5.1, 5.3, 5.4 of the paper, the elbows, the head and the
//! shoulders).
//!
//! # Layout
//!
//! | range | field | frame | unit |
//! | --- | --- | --- | --- |
//! | 0..3 | `left_hand_position` | shoulder frame, from the left shoulder | arm lengths |
//! | 3..6 | `left_hand_orientation` | shoulder frame | rotation vector (rad) |
//! | 6..9 | `right_hand_position` | shoulder frame, from the right shoulder | arm lengths |
//! | 9..12 | `right_hand_orientation` | shoulder frame | rotation vector |
//! | 12..15 | `left_foot_position` | pelvis frame, from the left hip | leg lengths |
//! | 15..18 | `left_foot_orientation` | pelvis frame | rotation vector |
//! | 18..21 | `right_foot_position` | pelvis frame, from the right hip | leg lengths |
//! | 21..24 | `right_foot_orientation` | pelvis frame | rotation vector |
//! | 24..27 | `pelvis_absolute_velocity` | heading frame | leg lengths per second |
//! | 27..30 | `pelvis_relative_position` | heading frame, from the absolute position | leg lengths |
//! | 30..33 | `pelvis_relative_orientation` | heading frame | rotation vector |
//! | 33..36 | `back_rotation` | shoulder frame in the pelvis frame | rotation vector |
//! | 36..39 | `neck_rotation` | head in the shoulder frame | rotation vector |
//! | 39..42 | `left_elbow_position` | shoulder frame, from the left shoulder | arm lengths |
//! | 42..45 | `right_elbow_position` | shoulder frame, from the right shoulder | arm lengths |
//! | 45..48 | `head_position` | shoulder frame, from the middle of the shoulders | arm lengths |
//! | 48..51 | `left_shoulder_position` | shoulder frame, from the left clavicle's base | arm lengths |
//! | 51..54 | `right_shoulder_position` | shoulder frame, from the right clavicle's base | arm lengths |
//!
//! The elbows are not in the paper's posture: a hand's place and turn leave open where its
//! elbow points (the arm can swing about the line from shoulder to hand), and the inverse
//! kinematics then took that from the input's own arm. Played at the style's pace, the
//! input's arm swung its elbow where the style's does not: on the identity of the bows,
//! elbows swept 60–90° about that line within five frames. With the elbow in the posture the
//! style says where it points, and application turns the arm towards it. In the same way
//! the neck's rotation says how the head is turned but not where it is: a head carried
//! forward on a bent neck and one held upright both look ahead, and the styled head's place
//! over the shoulders came from how a rig's neck joints happened to share the turn
//! (the head's pitch, measured from positions, was three quarters of what the Bandai
//! identity's body statistics still missed). The head's place joins the posture. And the
//! hands are placed from the shoulders, but where the shoulders are over the chest (raised,
//! dropped, drawn back: what the clavicles do) was nowhere: on the CMU rig, whose clavicles
//! move, the Xia strut carries its shoulders 0.07 arm lengths higher and 0.05 further back
//! than the neutral walk, and the styled hands hung from the neutral walk's shoulders (all
//! of what the identity's hand height still missed). A rig without clavicles has its
//! shoulders fixed to the chest: its shoulder places are zero, and nothing moves them.
//!
//! # Body frames
//!
//! Built from joint positions, never from a skeleton's private joint axes, so that a style
//! means the same on any rig. All are right-handed with X to the body's left, Y up and Z
//! forward.
//! - **Pelvis frame**: X along the hip line (right hip → left hip), Y the world up made
//!   perpendicular to it. It turns and rolls with the pelvis but does not pitch, so leaning
//!   the trunk does not read as the feet moving.
//! - **Shoulder frame**: X along the shoulder line (right → left upper-arm joint), Y from the
//!   middle of the hips to the middle of the shoulders, made perpendicular. It leans with the
//!   trunk: arms hanging the same way from a leaning trunk read as the same hand position.
//! - **Heading frame** (the paper's M_base, from q_abs): a rotation about Y only, facing the
//!   horizontal direction of travel between keyframes, slerped in between. Where the body
//!   faces against its travel (walking backwards) the travel direction is flipped to agree
//!   with the facing, and where there is little travel, or it is sideways, the facing is used:
//!   otherwise "forward" would mean "backwards" for a backward walk. The travel takes over
//!   from the facing gradually, as there is more of it and as it lines up with the facing
//!   ([`HEADING_TRAVEL`]), so that a few centimetres more do not turn the frame at once. An
//!   action (a bow, a gesture: not a gait) has no direction of travel: its heading is its
//!   facing, whatever steps it takes.
//!
//! # Orientations as rotation vectors
//!
//! Each orientation is stored as the rotation vector (axis × angle, angle ≤ π) of a rotation
//! relative to a body frame, so P is 54 plain numbers that can be printed, plotted and
//! sampled. The stored value of a hand or foot orientation still depends on how the rig's
//! joint axes are set up; what never does is a *difference*: [`difference`] takes the
//! left quotient `log(q_a · q_b⁻¹)` in the body frame, in which a rig's fixed axis convention
//! cancels, and [`add`] applies a delta by left multiplication. Deltas are small rotations
//! near the identity, where rotation vectors add like ordinary vectors — which is what the
//! paper's equation 6, a weighted sum of deltas, needs.
//!
//! # The absolute pelvis
//!
//! Its position is the middle of both feet in frames where both are down, at the height of a
//! standing pelvis (leg length above the ankles' planted height), interpolated in between
//! (§5.4). A gait without double support (a run) anchors at the stance foot in mid-stance.
//! The posture keeps its velocity, not its position, so that P does not change when the
//! whole clip is moved or turned.

use glam::{DMat3, DQuat, DVec3};
use serde::Serialize;

use crate::body::contacts::{Contacts, arm_length, mean_leg_length, percentile};
use crate::body::rest::RestLayout;
use crate::body::roles::Roles;
use crate::motion::kinematics::ClipPoses;
use crate::motion::signal::{gaussian, smoothstep};
use crate::motion::skeleton::Skeleton;

/// Numbers per posture.
pub const POSTURE_LEN: usize = 54;

/// Numbers per posture before the head's place joined it (feature files of formats 4 and 5
/// hold this many).
pub const POSTURE_LEN_WITHOUT_HEAD: usize = POSTURE_LEN_WITHOUT_SHOULDERS - 3;

/// Numbers per posture before the shoulders' places joined it (feature files of formats 6
/// and 7 hold this many).
pub const POSTURE_LEN_WITHOUT_SHOULDERS: usize = POSTURE_LEN - 6;

/// Numbers of the paper's thirteen fields, which come first: what postures had before the
/// elbows joined them (feature files of format 3 and older hold this many). Counted from
/// [`Field::is_paper`], and checked at compile time to be the layout's first fields.
pub const PAPER_POSTURE_LEN: usize = {
    let mut n = 0;
    let mut k = 0;
    while k < Field::ALL.len() {
        if Field::ALL[k].is_paper() {
            assert!(n == 3 * k, "the paper's fields come first");
            n += 3;
        }
        k += 1;
    }
    n
};

/// Whether a field is a position-like vector (differences subtract) or a rotation vector
/// (differences are left quotients).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum FieldKind {
    Vector,
    Rotation,
}

/// The eighteen three-number fields of a [`Posture`], in layout order (see the module
/// documentation for their frames and units).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
pub enum Field {
    LeftHandPosition,
    LeftHandOrientation,
    RightHandPosition,
    RightHandOrientation,
    LeftFootPosition,
    LeftFootOrientation,
    RightFootPosition,
    RightFootOrientation,
    PelvisAbsoluteVelocity,
    PelvisRelativePosition,
    PelvisRelativeOrientation,
    BackRotation,
    NeckRotation,
    LeftElbowPosition,
    RightElbowPosition,
    HeadPosition,
    LeftShoulderPosition,
    RightShoulderPosition,
}

impl Field {
    /// Every field, in layout order.
    pub const ALL: [Field; 18] = [
        Field::LeftHandPosition,
        Field::LeftHandOrientation,
        Field::RightHandPosition,
        Field::RightHandOrientation,
        Field::LeftFootPosition,
        Field::LeftFootOrientation,
        Field::RightFootPosition,
        Field::RightFootOrientation,
        Field::PelvisAbsoluteVelocity,
        Field::PelvisRelativePosition,
        Field::PelvisRelativeOrientation,
        Field::BackRotation,
        Field::NeckRotation,
        Field::LeftElbowPosition,
        Field::RightElbowPosition,
        Field::HeadPosition,
        Field::LeftShoulderPosition,
        Field::RightShoulderPosition,
    ];

    /// The field's name in CSV headers and reports: `left_hand_position`, ….
    pub const fn name(self) -> &'static str {
        match self {
            Field::LeftHandPosition => "left_hand_position",
            Field::LeftHandOrientation => "left_hand_orientation",
            Field::RightHandPosition => "right_hand_position",
            Field::RightHandOrientation => "right_hand_orientation",
            Field::LeftFootPosition => "left_foot_position",
            Field::LeftFootOrientation => "left_foot_orientation",
            Field::RightFootPosition => "right_foot_position",
            Field::RightFootOrientation => "right_foot_orientation",
            Field::PelvisAbsoluteVelocity => "pelvis_absolute_velocity",
            Field::PelvisRelativePosition => "pelvis_relative_position",
            Field::PelvisRelativeOrientation => "pelvis_relative_orientation",
            Field::BackRotation => "back_rotation",
            Field::NeckRotation => "neck_rotation",
            Field::LeftElbowPosition => "left_elbow_position",
            Field::RightElbowPosition => "right_elbow_position",
            Field::HeadPosition => "head_position",
            Field::LeftShoulderPosition => "left_shoulder_position",
            Field::RightShoulderPosition => "right_shoulder_position",
        }
    }

    /// Index of the field's first number in the posture.
    pub const fn start(self) -> usize {
        3 * self as usize
    }

    /// The field's three numbers in the posture.
    pub fn range(self) -> std::ops::Range<usize> {
        self.start()..self.start() + 3
    }

    pub const fn kind(self) -> FieldKind {
        match self {
            Field::LeftHandOrientation
            | Field::RightHandOrientation
            | Field::LeftFootOrientation
            | Field::RightFootOrientation
            | Field::PelvisRelativeOrientation
            | Field::BackRotation
            | Field::NeckRotation => FieldKind::Rotation,
            _ => FieldKind::Vector,
        }
    }

    /// Whether the field is a joint's own rotation (a hand, a foot, the pelvis, the head) in
    /// a body frame: measured from the rig's rest pose, so that its value (unlike its
    /// differences) compares only between rigs of one rest layout
    /// ([`crate::body::rest::RestLayout`]). The back's rotation is made of body frames
    /// alone.
    pub const fn is_rest_relative(self) -> bool {
        matches!(
            self,
            Field::LeftHandOrientation
                | Field::RightHandOrientation
                | Field::LeftFootOrientation
                | Field::RightFootOrientation
                | Field::PelvisRelativeOrientation
                | Field::NeckRotation
        )
    }

    /// Whether the field is where a limb's joint is (a hand, an elbow or a foot): what the
    /// limbs' inverse kinematics must reach, and the ground and the contacts hold.
    pub const fn is_limb_position(self) -> bool {
        self.is_arm_position() || matches!(self, Field::LeftFootPosition | Field::RightFootPosition)
    }

    /// Whether the field is where an arm's joint is (a hand or an elbow).
    pub const fn is_arm_position(self) -> bool {
        matches!(
            self,
            Field::LeftHandPosition
                | Field::RightHandPosition
                | Field::LeftElbowPosition
                | Field::RightElbowPosition
        )
    }

    /// Whether the field is the trunk's and the head's carriage: how the back is bent and
    /// turned over the pelvis, and how the head is turned and where it sits over the
    /// shoulders. What a style shifts onto another kind of action
    /// ([`crate::style::apply::is_other_kind`]), where the limbs and the pelvis do the action.
    pub const fn is_trunk_carriage(self) -> bool {
        matches!(
            self,
            Field::BackRotation | Field::NeckRotation | Field::HeadPosition
        )
    }

    /// Whether the field is where a shoulder (an upper-arm joint) is over its clavicle.
    pub const fn is_shoulder(self) -> bool {
        matches!(
            self,
            Field::LeftShoulderPosition | Field::RightShoulderPosition
        )
    }

    /// Whether the field is travel rather than pose (the absolute pelvis velocity): style
    /// application and pose distances leave it out.
    pub const fn is_travel(self) -> bool {
        matches!(self, Field::PelvisAbsoluteVelocity)
    }

    /// Whether the field is one of the paper's thirteen, which the evaluation's posture
    /// signature compares (the elbows, the head's place and the shoulders' came later; left
    /// out, the signature reads as it always has).
    pub const fn is_paper(self) -> bool {
        !(matches!(
            self,
            Field::LeftElbowPosition | Field::RightElbowPosition | Field::HeadPosition
        ) || self.is_shoulder())
    }

    /// The elbow of `side` (0 left, 1 right).
    pub fn elbow(side: usize) -> Field {
        if side == 0 {
            Field::LeftElbowPosition
        } else {
            Field::RightElbowPosition
        }
    }

    /// The shoulder of `side` (0 left, 1 right): where its upper-arm joint is over its
    /// clavicle's base.
    pub fn shoulder(side: usize) -> Field {
        if side == 0 {
            Field::LeftShoulderPosition
        } else {
            Field::RightShoulderPosition
        }
    }

    /// The field a posture number `index` (0..54) belongs to.
    ///
    /// # Panics
    /// If `index` is 54 or more.
    pub fn of_index(index: usize) -> Field {
        Field::ALL[index / 3]
    }
}

/// The eighteen fields of a posture, in order.
pub const FIELDS: [Field; 18] = Field::ALL;

/// The four end effectors: hands in the shoulder frame, feet in the pelvis frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
pub enum Effector {
    LeftHand,
    RightHand,
    LeftFoot,
    RightFoot,
}

impl Effector {
    pub const ALL: [Effector; 4] = [
        Effector::LeftHand,
        Effector::RightHand,
        Effector::LeftFoot,
        Effector::RightFoot,
    ];

    /// The hand of `side` (0 left, 1 right).
    pub fn hand(side: usize) -> Effector {
        Effector::ALL[side.min(1)]
    }

    /// The foot of `side` (0 left, 1 right).
    pub fn foot(side: usize) -> Effector {
        Effector::ALL[2 + side.min(1)]
    }

    pub const fn position(self) -> Field {
        match self {
            Effector::LeftHand => Field::LeftHandPosition,
            Effector::RightHand => Field::RightHandPosition,
            Effector::LeftFoot => Field::LeftFootPosition,
            Effector::RightFoot => Field::RightFootPosition,
        }
    }

    pub const fn orientation(self) -> Field {
        match self {
            Effector::LeftHand => Field::LeftHandOrientation,
            Effector::RightHand => Field::RightHandOrientation,
            Effector::LeftFoot => Field::LeftFootOrientation,
            Effector::RightFoot => Field::RightFootOrientation,
        }
    }
}

/// What moves most in a non-cyclic action: one of the four end effectors or the trunk. Its
/// index (0 left hand … 3 right foot, 4 trunk) is what keytimes and descriptors store.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
pub enum Mover {
    LeftHand,
    RightHand,
    LeftFoot,
    RightFoot,
    Trunk,
}

impl Mover {
    pub const ALL: [Mover; 5] = [
        Mover::LeftHand,
        Mover::RightHand,
        Mover::LeftFoot,
        Mover::RightFoot,
        Mover::Trunk,
    ];

    /// The mover of a stored index, if it is one.
    pub fn from_index(index: usize) -> Option<Mover> {
        Mover::ALL.get(index).copied()
    }

    pub const fn index(self) -> usize {
        self as usize
    }

    pub const fn name(self) -> &'static str {
        match self {
            Mover::LeftHand => "left hand",
            Mover::RightHand => "right hand",
            Mover::LeftFoot => "left foot",
            Mover::RightFoot => "right foot",
            Mover::Trunk => "trunk",
        }
    }

    /// The posture field that follows it: an effector's position, or the back rotation
    /// (whose radians are on the scale of a limb length's movement: a deep bow turns about
    /// one).
    pub const fn field(self) -> Field {
        match self {
            Mover::LeftHand => Field::LeftHandPosition,
            Mover::RightHand => Field::RightHandPosition,
            Mover::LeftFoot => Field::LeftFootPosition,
            Mover::RightFoot => Field::RightFootPosition,
            Mover::Trunk => Field::BackRotation,
        }
    }
}

/// One posture: 54 numbers in [`Field`] order. Read and write it by field
/// ([`Posture::get`], [`Posture::set`]); the numbers themselves are open (`p[k]`, `iter`) for
/// what treats them all alike (interpolation, scaling, distances).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Posture([f64; POSTURE_LEN]);

impl Default for Posture {
    fn default() -> Self {
        Posture::ZERO
    }
}

impl std::ops::Deref for Posture {
    type Target = [f64; POSTURE_LEN];

    fn deref(&self) -> &Self::Target {
        &self.0
    }
}

impl std::ops::DerefMut for Posture {
    fn deref_mut(&mut self) -> &mut Self::Target {
        &mut self.0
    }
}

impl Posture {
    /// All zeros: no difference.
    pub const ZERO: Posture = Posture([0.0; POSTURE_LEN]);

    pub const fn from_array(values: [f64; POSTURE_LEN]) -> Posture {
        Posture(values)
    }

    /// The posture of 54 numbers, if `values` has that many.
    pub fn from_slice(values: &[f64]) -> Option<Posture> {
        values.try_into().ok().map(Posture)
    }

    pub fn as_array(&self) -> &[f64; POSTURE_LEN] {
        &self.0
    }

    pub fn to_vec(&self) -> Vec<f64> {
        self.0.to_vec()
    }

    /// The three numbers of `field`.
    pub fn get(&self, field: Field) -> DVec3 {
        let s = field.start();
        DVec3::new(self.0[s], self.0[s + 1], self.0[s + 2])
    }

    pub fn set(&mut self, field: Field, value: DVec3) {
        self.0[field.range()].copy_from_slice(&value.to_array());
    }

    /// The posture between `self` (t = 0) and `other` (t = 1): vector fields linearly,
    /// rotation fields along the shorter arc. Use this for postures, whose rotations can be
    /// anywhere up to π from the body frame (a rig's joint axes decide), where the rotation
    /// vectors of two nearby rotations can point opposite ways; [`Posture::lerp`] is for
    /// deltas, which are small.
    pub fn interpolate(&self, other: &Posture, t: f64) -> Posture {
        let mut out = Posture::ZERO;
        for f in FIELDS {
            let (a, b) = (self.get(f), other.get(f));
            out.set(
                f,
                match f.kind() {
                    FieldKind::Vector => a.lerp(b, t),
                    FieldKind::Rotation => to_rotation_vector(
                        from_rotation_vector(a).slerp(from_rotation_vector(b), t),
                    ),
                },
            );
        }
        out
    }

    /// Number by number `self · (1 − t) + other · t`: for deltas (small rotations add like
    /// vectors), not for postures (see [`Posture::interpolate`]).
    pub fn lerp(&self, other: &Posture, t: f64) -> Posture {
        Posture(std::array::from_fn(|k| {
            self.0[k] * (1.0 - t) + other.0[k] * t
        }))
    }
}

/// The 54 column names: `left_hand_position.x`, ….
pub fn column_names() -> Vec<String> {
    FIELDS
        .iter()
        .flat_map(|f| ["x", "y", "z"].map(|c| format!("{}.{c}", f.name())))
        .collect()
}

/// A rotation as its rotation vector, angle in `[0, π]`.
pub fn to_rotation_vector(q: DQuat) -> DVec3 {
    let q = if q.w < 0.0 { -q } else { q };
    q.normalize().to_scaled_axis()
}

/// The rotation of a rotation vector.
pub fn from_rotation_vector(v: DVec3) -> DQuat {
    DQuat::from_scaled_axis(v)
}

/// `a − b`: vectors subtract, rotations give `log(q_a · q_b⁻¹)`.
pub fn difference(a: &Posture, b: &Posture) -> Posture {
    rotated_difference(&Rotated::new(*a), &Rotated::new(*b))
}

/// A posture with the rotation of each of its rotation fields worked out, as [`difference`]
/// works them out on every call: for a posture that many differences are taken of (the
/// postures of a range against its first and its mean), so that each is turned into
/// rotations once.
#[derive(Clone, Copy, Debug)]
pub struct Rotated {
    pub posture: Posture,
    /// Per field, in layout order, its rotation (the identity for a vector field).
    rotations: [DQuat; FIELDS.len()],
}

impl Rotated {
    pub fn new(posture: Posture) -> Rotated {
        Rotated {
            posture,
            rotations: FIELDS.map(|f| match f.kind() {
                FieldKind::Vector => DQuat::IDENTITY,
                FieldKind::Rotation => from_rotation_vector(posture.get(f)),
            }),
        }
    }
}

/// [`difference`] of two postures whose rotations are worked out.
pub fn rotated_difference(a: &Rotated, b: &Rotated) -> Posture {
    let mut out = Posture::ZERO;
    for (k, f) in FIELDS.into_iter().enumerate() {
        let d = match f.kind() {
            FieldKind::Vector => a.posture.get(f) - b.posture.get(f),
            FieldKind::Rotation => to_rotation_vector(a.rotations[k] * b.rotations[k].inverse()),
        };
        out.set(f, d);
    }
    out
}

/// `p + delta`: vectors add, rotations are left-multiplied by `exp(delta)`.
pub fn add(p: &Posture, delta: &Posture) -> Posture {
    let mut out = Posture::ZERO;
    for f in FIELDS {
        let (x, d) = (p.get(f), delta.get(f));
        let v = match f.kind() {
            FieldKind::Vector => x + d,
            FieldKind::Rotation => {
                to_rotation_vector(from_rotation_vector(d) * from_rotation_vector(x))
            }
        };
        out.set(f, v);
    }
    out
}

/// The local frame of a motion direction (§5.3, eq. 9): Z along `displacement`, Y the up
/// direction made perpendicular to it, X = Y × Z. A displacement shorter than `1e-9` gives
/// the identity; a vertical one takes Y from the forward axis (tipping the frame forward
/// over the top, as a punch turning into an uppercut does).
pub fn motion_frame(displacement: DVec3) -> DMat3 {
    let len = displacement.length();
    // Also catches NaN, which no comparison accepts.
    if len.is_nan() || len <= 1e-9 {
        return DMat3::IDENTITY;
    }
    let z = displacement / len;
    let mut y = DVec3::Y - z * z.y;
    if y.length() < 1e-6 {
        // Straight up: Y points backwards; straight down: forwards.
        y = DVec3::Z * -z.y.signum();
        y -= z * z.dot(y);
    }
    let y = y.normalize();
    let x = y.cross(z);
    DMat3::from_cols(x, y, z)
}

/// Lengths and heights of the body that normalise the posture.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Body {
    /// Mean of both legs, hip to ankle, from the rest offsets.
    pub leg_length: f64,
    /// Mean of both arms, shoulder to wrist.
    pub arm_length: f64,
    /// Height of a planted ankle (a low percentile of ankle heights).
    pub ankle_floor: f64,
    /// Which way the rig's bones lie at rest: what its joint rotations are measured from.
    pub rest: RestLayout,
    /// Per hand, the line it points along in its own frame, for its wrist's bend
    /// ([`crate::body::measure::hand_line`]); `None` for a hand at its elbow.
    pub hand_lines: [Option<DVec3>; 2],
}

impl Body {
    /// Height of the middle of the hips when standing straight.
    pub fn standing_pelvis_height(&self) -> f64 {
        self.ankle_floor + self.leg_length
    }
}

/// Per-frame body frames (columns: X left, Y up, Z forward).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyFrames {
    pub pelvis: DMat3,
    pub shoulders: DMat3,
    /// Middle of the two hip joints.
    pub pelvis_centre: DVec3,
}

/// The posture of every frame of a clip, with what it was computed from.
#[derive(Clone, Debug)]
pub struct PostureTrack {
    pub postures: Vec<Posture>,
    pub frames: Vec<BodyFrames>,
    /// The absolute pelvis position in the world, per frame.
    pub pelvis_absolute: Vec<DVec3>,
    /// The heading (the paper's q_abs), per frame.
    pub headings: Vec<DQuat>,
    pub body: Body,
}

/// A frame from two axes: `x` kept, `y` made perpendicular to it. Falls back to world axes
/// when they are degenerate.
fn frame_from(x: DVec3, y: DVec3) -> DMat3 {
    let x = x.try_normalize().unwrap_or(DVec3::X);
    let mut y = y - x * x.dot(y);
    if y.length() < 1e-9 {
        y = DVec3::Y - x * x.y;
        if y.length() < 1e-9 {
            y = DVec3::Z - x * x.z;
        }
    }
    let y = y.normalize();
    DMat3::from_cols(x, y, x.cross(y))
}

/// The body frames of one pose.
pub fn body_frames(roles: &Roles, positions: &[DVec3]) -> BodyFrames {
    let centre = pelvis_centre(roles, positions);
    BodyFrames {
        pelvis: pelvis_frame(roles, positions),
        shoulders: shoulder_frame(roles, positions, centre),
        pelvis_centre: centre,
    }
}

/// The pelvis frame of [`body_frames`] alone, for a solve that reads no more of them: it is
/// made from the hips.
pub fn pelvis_frame(roles: &Roles, positions: &[DVec3]) -> DMat3 {
    frame_from(
        positions[roles.legs[0].thigh] - positions[roles.legs[1].thigh],
        DVec3::Y,
    )
}

/// The middle of the two hip joints ([`BodyFrames::pelvis_centre`]).
pub fn pelvis_centre(roles: &Roles, positions: &[DVec3]) -> DVec3 {
    0.5 * (positions[roles.legs[0].thigh] + positions[roles.legs[1].thigh])
}

/// The shoulder frame of [`body_frames`], given the hips' centre: what a solve that turns
/// the back alone changes.
pub fn shoulder_frame(roles: &Roles, positions: &[DVec3], pelvis_centre: DVec3) -> DMat3 {
    let sh_l = positions[roles.arms[0].upper_arm];
    let sh_r = positions[roles.arms[1].upper_arm];
    frame_from(sh_l - sh_r, 0.5 * (sh_l + sh_r) - pelvis_centre)
}

/// The body's lengths and planted ankle height over a clip.
pub fn measure_body(skeleton: &Skeleton, roles: &Roles, poses: &ClipPoses) -> Body {
    let leg = mean_leg_length(skeleton, roles);
    let arm = 0.5 * (arm_length(skeleton, roles, 0) + arm_length(skeleton, roles, 1));
    let mut ankles: Vec<f64> = (0..poses.frame_count())
        .flat_map(|f| {
            let gp = poses.global_positions(f);
            [gp[roles.legs[0].foot].y, gp[roles.legs[1].foot].y]
        })
        .collect();
    Body {
        leg_length: if leg > 0.0 { leg } else { 1.0 },
        arm_length: if arm > 0.0 { arm } else { 1.0 },
        ankle_floor: percentile(&mut ankles, 0.05),
        rest: RestLayout::of(skeleton, roles),
        hand_lines: roles
            .arms
            .each_ref()
            .map(|a| crate::body::measure::hand_line(skeleton, a.hand)),
    }
}

/// How far the wrist of `side` bends in posture `p` of a body `body` (radians): the angle
/// between the forearm (elbow to hand) and the hand's line turned by the hand's orientation.
/// `None` for a hand without a line or a forearm of no length.
pub fn wrist_bend(p: &Posture, body: &Body, side: usize) -> Option<f64> {
    let line = body.hand_lines[side.min(1)]?;
    let hand = Effector::hand(side);
    let forearm = (p.get(hand.position()) - p.get(Field::elbow(side))).try_normalize()?;
    let bend = angle_between(
        forearm,
        from_rotation_vector(p.get(hand.orientation())) * line,
    );
    bend.is_finite().then_some(bend)
}

/// The angle between `a` and `b` (radians), exact near zero and half a turn: from the sine
/// and the cosine, where the arc cosine of nearly parallel lines loses half the digits (a
/// wrist held straight read as bent by 1e-8).
pub fn angle_between(a: DVec3, b: DVec3) -> f64 {
    a.cross(b).length().atan2(a.dot(b))
}

/// The most each wrist bends ([`wrist_bend`]) over `postures` of a body `body`; 0 for a hand
/// whose bend cannot be read.
pub fn most_wrist_bends(postures: &[Posture], body: &Body) -> [f64; 2] {
    std::array::from_fn(|side| {
        postures
            .iter()
            .filter_map(|p| wrist_bend(p, body, side))
            .fold(0.0, f64::max)
    })
}

fn horizontal(v: DVec3) -> DVec3 {
    DVec3::new(v.x, 0.0, v.z)
}

/// The absolute path is smoothed over this many seconds (a Gaussian's deviation).
///
/// The path runs straight between the ankles' midpoints at double support, so its velocity
/// jumps at every step. The relative position is the pelvis's offset from it, kinks and all,
/// and a style that scales the pelvis's movement about its mean scales the kinks too: the
/// hips jolt at each step. A tenth of a second is short against a step (a run's is about a
/// third of a second) and long against a frame at any rate.
pub const ABSOLUTE_SMOOTHING_SECONDS: f64 = 0.1;

/// The absolute pelvis position per frame (§5.4): the ankles' midpoint at double support
/// (or a planted ankle mid-stance), in between and beyond as described above, smoothed over
/// [`ABSOLUTE_SMOOTHING_SECONDS`].
pub fn pelvis_absolute(
    roles: &Roles,
    poses: &ClipPoses,
    contacts: &Contacts,
    frames: &[BodyFrames],
    body: &Body,
    frame_time: f64,
) -> Vec<DVec3> {
    let n = poses.frame_count();
    let ankle =
        |f: usize, side: usize| horizontal(poses.global_positions(f)[roles.legs[side].foot]);
    let mut anchors: Vec<(usize, DVec3)> = (0..n)
        .filter(|&f| contacts.is_double_support(f))
        .map(|f| (f, 0.5 * (ankle(f, 0) + ankle(f, 1))))
        .collect();
    if anchors.is_empty() {
        for side in 0..2 {
            for run in contacts.runs(side) {
                let mid = (run.start + run.end - 1) / 2;
                anchors.push((mid, ankle(mid, side)));
            }
        }
        anchors.sort_by_key(|a| a.0);
    }
    let height = body.standing_pelvis_height();
    let pelvis = |f: usize| horizontal(frames[f].pelvis_centre);
    let path: Vec<DVec3> = (0..n)
        .map(|f| {
            let h = if anchors.is_empty() {
                pelvis(f)
            } else {
                let next = anchors.partition_point(|a| a.0 < f);
                match (next.checked_sub(1).map(|i| anchors[i]), anchors.get(next)) {
                    (_, Some(&(b, pb))) if b == f => pb,
                    (Some((a, pa)), Some(&(b, pb))) => pa.lerp(pb, (f - a) as f64 / (b - a) as f64),
                    // Before the first anchor or after the last: keep the offset from the pelvis.
                    (None, Some(&(b, pb))) => pelvis(f) + (pb - pelvis(b)),
                    (Some((a, pa)), None) => pelvis(f) + (pa - pelvis(a)),
                    (None, None) => pelvis(f),
                }
            };
            DVec3::new(h.x, height, h.z)
        })
        .collect();
    let sigma = if frame_time > 0.0 {
        ABSOLUTE_SMOOTHING_SECONDS / frame_time
    } else {
        0.0
    };
    let xs: Vec<f64> = path.iter().map(|p| p.x).collect();
    let zs: Vec<f64> = path.iter().map(|p| p.z).collect();
    gaussian(&xs, sigma, None)
        .into_iter()
        .zip(gaussian(&zs, sigma, None))
        .map(|(x, z)| DVec3::new(x, height, z))
        .collect()
}

/// Travel between keys, in leg lengths, below which the heading is the body's facing and
/// above which it is the direction of travel (where that lines up with the facing, see
/// [`HEADING_ALIGNMENT`]); in between the two are blended.
pub const HEADING_TRAVEL: (f64, f64) = (0.05, 0.2);

/// How far the direction of travel must line up with the facing (or its back), as the
/// absolute cosine between them, for the heading to follow it: not at all below the first
/// (more than about 66° off), fully above the second (within about 46°), blended between.
pub const HEADING_ALIGNMENT: (f64, f64) = (0.4, 0.7);

fn yaw_towards(direction: DVec3) -> DQuat {
    DQuat::from_rotation_y(direction.x.atan2(direction.z))
}

/// The heading (q_abs) per frame, from travel between `keys` (frame indices, ascending) for
/// a `gait`, from the facing alone otherwise (see the module documentation). Without at
/// least two keys inside the clip, keys are placed every half second.
pub fn headings(
    absolute: &[DVec3],
    frames: &[BodyFrames],
    keys: &[usize],
    frame_time: f64,
    body: &Body,
    gait: bool,
) -> Vec<DQuat> {
    let n = absolute.len();
    if n == 0 {
        return Vec::new();
    }
    let mut keys: Vec<usize> = keys.iter().copied().filter(|&k| k < n).collect();
    keys.dedup();
    if keys.len() < 2 {
        let step = ((0.5 / frame_time).round() as usize).max(1);
        keys = (0..n).step_by(step).collect();
        if keys.last() != Some(&(n - 1)) {
            keys.push(n - 1);
        }
    }
    let facing = |a: usize, b: usize| {
        let sum: DVec3 = (a..=b).map(|f| horizontal(frames[f].pelvis.z_axis)).sum();
        sum.try_normalize().unwrap_or(DVec3::Z)
    };
    // One direction per interval between keys.
    let directions: Vec<DVec3> = if keys.len() < 2 {
        vec![facing(0, n - 1)]
    } else {
        keys.windows(2)
            .map(|w| {
                let face = facing(w[0], w[1]);
                let travel = horizontal(absolute[w[1]] - absolute[w[0]]);
                match travel.try_normalize() {
                    Some(t) if gait => {
                        // Travel takes over from facing as there is more of it and as it
                        // goes the way the body faces (or backs), never all at once: a
                        // switch at one length of travel turned a gesture's heading by tens
                        // of degrees for a step a few centimetres longer.
                        let along = t.dot(face);
                        let w = smoothstep(
                            (travel.length() / body.leg_length - HEADING_TRAVEL.0)
                                / (HEADING_TRAVEL.1 - HEADING_TRAVEL.0),
                        ) * smoothstep(
                            (along.abs() - HEADING_ALIGNMENT.0)
                                / (HEADING_ALIGNMENT.1 - HEADING_ALIGNMENT.0),
                        );
                        (face * (1.0 - w) + t * along.signum() * w)
                            .try_normalize()
                            .unwrap_or(face)
                    }
                    _ => face,
                }
            })
            .collect()
    };
    // A key's heading is that of the interval it starts; the last key takes the last one's.
    let key_heading = |i: usize| yaw_towards(directions[i.min(directions.len() - 1)]);
    (0..n)
        .map(|f| {
            if keys.len() < 2 || f <= keys[0] {
                return key_heading(0);
            }
            if f >= *keys.last().expect("two keys") {
                return key_heading(keys.len() - 1);
            }
            let i = keys.partition_point(|&k| k <= f) - 1;
            let (a, b) = (keys[i], keys[i + 1]);
            let t = (f - a) as f64 / (b - a) as f64;
            key_heading(i).slerp(key_heading(i + 1), t)
        })
        .collect()
}

/// The posture of one pose, given its body frames, heading and absolute pelvis position and
/// velocity.
#[allow(clippy::too_many_arguments)]
pub fn posture_of(
    roles: &Roles,
    positions: &[DVec3],
    rotations: &[DQuat],
    frames: &BodyFrames,
    heading: DQuat,
    absolute: DVec3,
    absolute_velocity: DVec3,
    body: &Body,
) -> Posture {
    let mut p = Posture::ZERO;
    let shoulder_q = DQuat::from_mat3(&frames.shoulders);
    let pelvis_q = DQuat::from_mat3(&frames.pelvis);
    for side in 0..2 {
        let arm = &roles.arms[side];
        let hand = Effector::hand(side);
        let e = frames.shoulders.transpose() * (positions[arm.hand] - positions[arm.upper_arm])
            / body.arm_length;
        p.set(hand.position(), e);
        p.set(
            hand.orientation(),
            to_rotation_vector(shoulder_q.inverse() * rotations[arm.hand]),
        );
        p.set(
            Field::elbow(side),
            frames.shoulders.transpose() * (positions[arm.elbow] - positions[arm.upper_arm])
                / body.arm_length,
        );
        if let Some(clavicle) = arm.clavicle {
            p.set(
                Field::shoulder(side),
                frames.shoulders.transpose() * (positions[arm.upper_arm] - positions[clavicle])
                    / body.arm_length,
            );
        }
        let leg = &roles.legs[side];
        let foot = Effector::foot(side);
        let e = frames.pelvis.transpose() * (positions[leg.foot] - positions[leg.thigh])
            / body.leg_length;
        p.set(foot.position(), e);
        p.set(
            foot.orientation(),
            to_rotation_vector(pelvis_q.inverse() * rotations[leg.foot]),
        );
    }
    let to_heading = heading.inverse();
    p.set(
        Field::PelvisAbsoluteVelocity,
        to_heading * absolute_velocity / body.leg_length,
    );
    p.set(
        Field::PelvisRelativePosition,
        to_heading * (frames.pelvis_centre - absolute) / body.leg_length,
    );
    p.set(
        Field::PelvisRelativeOrientation,
        to_rotation_vector(to_heading * rotations[roles.pelvis]),
    );
    p.set(
        Field::BackRotation,
        to_rotation_vector(pelvis_q.inverse() * shoulder_q),
    );
    p.set(
        Field::NeckRotation,
        to_rotation_vector(shoulder_q.inverse() * rotations[roles.head]),
    );
    let shoulder_centre =
        0.5 * (positions[roles.arms[0].upper_arm] + positions[roles.arms[1].upper_arm]);
    p.set(
        Field::HeadPosition,
        frames.shoulders.transpose() * (positions[roles.head] - shoulder_centre) / body.arm_length,
    );
    p
}

/// Postures of every frame of a clip; `gait` says whether its heading follows its travel
/// ([`headings`]).
pub fn track(
    skeleton: &Skeleton,
    roles: &Roles,
    poses: &ClipPoses,
    contacts: &Contacts,
    keys: &[usize],
    frame_time: f64,
    gait: bool,
) -> PostureTrack {
    let n = poses.frame_count();
    let body = measure_body(skeleton, roles, poses);
    let frames: Vec<BodyFrames> = (0..n)
        .map(|f| body_frames(roles, poses.global_positions(f)))
        .collect();
    let absolute = pelvis_absolute(roles, poses, contacts, &frames, &body, frame_time);
    let headings = headings(&absolute, &frames, keys, frame_time, &body, gait);
    let postures = (0..n)
        .map(|f| {
            let (a, b) = (f.saturating_sub(1), (f + 1).min(n - 1));
            let velocity = if b > a {
                (absolute[b] - absolute[a]) / ((b - a) as f64 * frame_time)
            } else {
                DVec3::ZERO
            };
            posture_of(
                roles,
                poses.global_positions(f),
                poses.global_rotations(f),
                &frames[f],
                headings[f],
                absolute[f],
                velocity,
                &body,
            )
        })
        .collect();
    PostureTrack {
        postures,
        frames,
        pelvis_absolute: absolute,
        headings,
        body,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The heading's yaw in degrees, for a body facing +Z that travels `travel` (leg lengths)
    /// along `direction` (degrees from its facing) over two keys.
    fn heading_yaw(travel: f64, direction: f64, gait: bool) -> f64 {
        let body = Body {
            leg_length: 1.0,
            arm_length: 0.6,
            ankle_floor: 0.0,
            rest: RestLayout::default(),
            hand_lines: [None; 2],
        };
        let frames = vec![
            BodyFrames {
                pelvis: DMat3::IDENTITY,
                shoulders: DMat3::IDENTITY,
                pelvis_centre: DVec3::ZERO,
            };
            11
        ];
        let along = DQuat::from_rotation_y(direction.to_radians()) * DVec3::Z;
        let absolute: Vec<DVec3> = (0..11).map(|f| along * travel * f as f64 / 10.0).collect();
        let h = headings(&absolute, &frames, &[0, 10], 0.1, &body, gait)[5];
        let z = h * DVec3::Z;
        z.x.atan2(z.z).to_degrees()
    }

    #[test]
    fn an_actions_heading_is_its_facing_and_a_gaits_turns_to_its_travel_gradually() {
        // A gesture that steps a fifth of a leg off to one side still faces ahead.
        assert!(heading_yaw(0.2, 40.0, false).abs() < 1e-9);
        // A gait goes where it travels once it travels far enough, and faces ahead when it
        // hardly travels or travels sideways.
        assert!((heading_yaw(0.5, 40.0, true) - 40.0).abs() < 1e-9);
        assert!(heading_yaw(0.02, 40.0, true).abs() < 1e-9);
        assert!(heading_yaw(0.5, 90.0, true).abs() < 1e-9);
        // Backwards is the facing, not the travel.
        assert!(heading_yaw(0.5, 180.0, true).abs() < 1e-9);
        // Regression: at a tenth of a leg of travel the heading jumped from the facing to the
        // travel, turning the whole posture of a gesture by tens of degrees for a step a few
        // centimetres longer. Now it turns a little at a time.
        for k in 0..40 {
            let (a, b) = (k as f64 * 0.005, (k + 1) as f64 * 0.005);
            let step = (heading_yaw(b, 40.0, true) - heading_yaw(a, 40.0, true)).abs();
            assert!(
                step < 3.0,
                "{a} → {b} leg lengths: the heading turns {step}°"
            );
        }
        // Nor does it jump where the travel turns from ahead to sideways (it turned 60° at
        // once at 60° off the facing).
        for k in 0..30 {
            let (a, b) = (20.0 + k as f64 * 1.5, 20.0 + (k + 1) as f64 * 1.5);
            let step = (heading_yaw(0.5, b, true) - heading_yaw(0.5, a, true)).abs();
            assert!(step < 8.0, "{a}° → {b}°: the heading turns {step}°");
        }
    }

    #[test]
    fn difference_then_add_is_identity() {
        let mut a = Posture::ZERO;
        let mut b = Posture::ZERO;
        for i in 0..POSTURE_LEN {
            a[i] = (i as f64 * 0.37).sin();
            b[i] = (i as f64 * 0.11).cos() * 0.8;
        }
        let d = difference(&a, &b);
        let back = add(&b, &d);
        for f in FIELDS {
            let (x, y) = (a.get(f), back.get(f));
            // Rotation vectors with angles below π are unique, so they compare as vectors
            // (angle_between's acos cannot resolve differences this small).
            let err = (x - y).length();
            assert!(err < 1e-12, "{}: {x} vs {y}", f.name());
        }
    }

    /// Regression: a hand turned about 3 rad from its body frame, either side of π, has
    /// rotation vectors pointing opposite ways; halfway between two such frames is still
    /// about π away, not the body frame itself.
    #[test]
    fn postures_interpolate_rotations_near_half_a_turn_along_the_short_arc() {
        let mut a = Posture::ZERO;
        let mut b = Posture::ZERO;
        a.set(Field::RightHandOrientation, DVec3::new(0.0, 3.1, 0.0));
        b.set(Field::RightHandOrientation, DVec3::new(0.0, -3.1, 0.0));
        let mid = a.interpolate(&b, 0.5).get(Field::RightHandOrientation);
        assert!((mid.length() - std::f64::consts::PI).abs() < 1e-9, "{mid}");
        let naive = a.lerp(&b, 0.5).get(Field::RightHandOrientation);
        assert!(naive.length() < 1e-9, "lerp is what went wrong: {naive}");
    }

    #[test]
    fn motion_frame_of_forward_horizontal_and_vertical_displacements() {
        let m = motion_frame(DVec3::new(0.0, 0.0, 2.0));
        assert!((m.z_axis - DVec3::Z).length() < 1e-12);
        assert!((m.y_axis - DVec3::Y).length() < 1e-12);
        let up = motion_frame(DVec3::new(0.0, 3.0, 0.0));
        assert!((up.z_axis - DVec3::Y).length() < 1e-12);
        assert!((up.y_axis - DVec3::NEG_Z).length() < 1e-12, "{}", up.y_axis);
        assert!((up.determinant() - 1.0).abs() < 1e-12);
        assert_eq!(motion_frame(DVec3::ZERO), DMat3::IDENTITY);
        let nan = motion_frame(DVec3::new(f64::NAN, 0.0, 0.0));
        assert_eq!(nan, DMat3::IDENTITY);
    }
}

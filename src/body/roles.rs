//! Joint roles: which joints of a humanoid skeleton are its pelvis, back, neck, head, and the
//! parts of each arm and leg.
//!
//! Names come first: Bandai-Namco (`UpperArm_L`), CMU/Xia (`LeftUpLeg`, `LHipJoint`,
//! `Spine1`), Mixamo (`mixamorig:LeftArm`), Unreal (`thigh_l`, `spine_01`) and the usual left
//! and right spellings (`Left`, `L_`, `_L`, `.l`, `Lft`, CMU's `LThumb`). Chains are then
//! checked and completed from the hierarchy (an elbow is an ancestor of its hand, roll joints
//! of zero length are skipped), and where names say nothing the roles come from topology:
//! five chains out of the pelvis, the legs the two that reach lowest, each limb's two longest
//! consecutive bones its upper and lower segments (the most distal pair of long bones). A rig
//! file ([`crate::body::rig`]) overrides any role.

use std::collections::BTreeMap;
use std::fmt;

use glam::DVec3;
use serde::Serialize;

use crate::motion::kinematics::{ClipPoses, rest_positions};
use crate::motion::skeleton::Skeleton;

// Rig files have their own module; this keeps their old path (`roles::RigFile`, …) working.
pub use crate::body::rig::{RigFile, RigFileError, SideFile};

/// Left is index 0 and right index 1 in every per-side array.
pub const LEFT: usize = 0;
pub const RIGHT: usize = 1;
pub const SIDES: [&str; 2] = ["left", "right"];

/// Offsets shorter than this share of the skeleton's size count as zero-length (roll and
/// helper joints such as CMU's `LHipJoint`).
const ZERO_LENGTH: f64 = 1e-4;

/// The joints of one arm.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct Arm {
    /// The clavicle (`Shoulder_L`, `LeftShoulder`, `clavicle_l`), if the rig has one.
    pub clavicle: Option<usize>,
    /// The joint at the shoulder: the base of the arm.
    pub upper_arm: usize,
    /// The joint at the elbow.
    pub elbow: usize,
    /// The joint at the wrist: the arm's end effector.
    pub hand: usize,
}

/// The joints of one leg.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct Leg {
    /// The joint at the hip: the base of the leg.
    pub thigh: usize,
    /// The joint at the knee.
    pub knee: usize,
    /// The joint at the ankle: the leg's end effector.
    pub foot: usize,
    /// The joint at the ball of the foot, if the rig has one.
    pub toe: Option<usize>,
}

/// Every role the body model needs, as joint indices.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct Roles {
    pub pelvis: usize,
    /// Joints from just above the pelvis up to the chest (where the arms branch), in order.
    pub back: Vec<usize>,
    /// Joints between the chest and the head, in order; may be empty.
    pub neck: Vec<usize>,
    pub head: usize,
    /// `[left, right]`.
    pub arms: [Arm; 2],
    /// `[left, right]`.
    pub legs: [Leg; 2],
    /// How each role was found: `name`, `hierarchy`, `topology` or `rig file`.
    pub found_by: BTreeMap<String, String>,
}

/// A role that could not be found, with the joints that might have been meant.
#[derive(Debug, thiserror::Error, PartialEq)]
pub struct RoleError {
    pub role: String,
    pub reason: String,
    pub candidates: Vec<String>,
}

impl fmt::Display for RoleError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "no {} found: {}", self.role, self.reason)?;
        if self.candidates.is_empty() {
            write!(f, " (no candidate joints)")?;
        } else {
            write!(f, " (candidates: {})", self.candidates.join(", "))?;
        }
        write!(f, "; a rig file can name it")
    }
}

/// What a joint's name says it is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Part {
    Pelvis,
    Spine,
    Neck,
    Head,
    Clavicle,
    UpperArm,
    Elbow,
    Hand,
    Thigh,
    Knee,
    Foot,
    Toe,
    Other,
}

/// Splits a joint name into its side (0 left, 1 right) and the rest, lower-case, with
/// namespaces, separators and digits removed.
fn side_and_part(name: &str) -> (Option<usize>, String) {
    let base = name.rsplit([':', '|']).next().unwrap_or(name);
    let chars: Vec<char> = base.chars().collect();
    let lower = base.to_lowercase();
    let mut side = None;
    let mut rest = lower.clone();
    let strip = |s: &str, from: usize, len: usize| {
        let mut out = s.to_string();
        out.replace_range(from..from + len, "");
        out
    };
    for (k, (long, short, abbr)) in [("left", 'l', "lft"), ("right", 'r', "rgt")]
        .into_iter()
        .enumerate()
    {
        if side.is_some() {
            break;
        }
        if let Some(at) = lower.find(long) {
            side = Some(k);
            rest = strip(&lower, at, long.len());
        } else if let Some(at) = lower.find(abbr) {
            side = Some(k);
            rest = strip(&lower, at, abbr.len());
        } else {
            let n = lower.len();
            let b = lower.as_bytes();
            let is_sep = |c: u8| matches!(c, b'_' | b'.' | b'-' | b' ');
            let s = short as u8;
            if n >= 2 && b[n - 1] == s && is_sep(b[n - 2]) {
                side = Some(k);
                rest = lower[..n - 2].to_string();
            } else if n >= 2 && b[0] == s && is_sep(b[1]) {
                side = Some(k);
                rest = lower[2..].to_string();
            } else if chars.len() >= 2
                && chars[0] == short.to_ascii_uppercase()
                && chars[1].is_ascii_uppercase()
            {
                // CMU's LHipJoint, LThumb.
                side = Some(k);
                rest = lower[1..].to_string();
            } else if let Some(at) = lower.find(&format!("_{short}_")) {
                side = Some(k);
                rest = strip(&lower, at, 3);
            }
        }
    }
    let part: String = rest.chars().filter(|c| c.is_ascii_alphabetic()).collect();
    (side, part)
}

fn classify(part: &str, has_side: bool) -> Part {
    let has = |words: &[&str]| words.iter().any(|w| part.contains(w));
    if has(&[
        "thumb", "index", "middle", "ring", "pinky", "finger", "end", "top", "nub", "twist",
        "roll", "jaw", "eye",
    ]) {
        return Part::Other;
    }
    if has(&["toe", "ball"]) {
        return Part::Toe;
    }
    if has(&["foot", "ankle"]) {
        return Part::Foot;
    }
    if has(&["forearm", "lowerarm", "lowarm", "elbow"]) {
        return Part::Elbow;
    }
    if has(&["upperarm", "uparm", "humerus"]) || part == "arm" {
        return Part::UpperArm;
    }
    if has(&["hand", "wrist"]) {
        return Part::Hand;
    }
    if has(&["clavicle", "collar", "shoulder"]) {
        return Part::Clavicle;
    }
    if has(&["upleg", "upperleg", "thigh", "femur"]) {
        return Part::Thigh;
    }
    if has(&["calf", "shin", "knee", "lowerleg", "lowleg", "tibia"]) || part == "leg" {
        return Part::Knee;
    }
    if !has_side && (has(&["hips", "pelvis"]) || part == "hip") {
        return Part::Pelvis;
    }
    if has(&["spine", "chest", "back", "torso", "abdomen", "waist"]) {
        return Part::Spine;
    }
    if has(&["neck"]) {
        return Part::Neck;
    }
    if has(&["head"]) {
        return Part::Head;
    }
    Part::Other
}

/// Both arms and legs as first found, before a rig file has its say.
struct Limbs {
    arms: [Arm; 2],
    legs: [Leg; 2],
    /// The pelvis, when topology found the limbs (and with them the pelvis).
    topology_pelvis: Option<usize>,
}

/// Helpers over one skeleton for finding roles.
struct Finder<'a> {
    skeleton: &'a Skeleton,
    /// A reference pose: the first frame when there is one, else the rest pose.
    pose: Vec<DVec3>,
    /// Up to 16 frames spread over the clip (none without a clip).
    samples: Vec<Vec<DVec3>>,
    size: f64,
    parts: Vec<(Option<usize>, Part)>,
    found_by: BTreeMap<String, String>,
}

impl<'a> Finder<'a> {
    fn new(skeleton: &'a Skeleton, poses: Option<&ClipPoses>) -> Finder<'a> {
        let poses =
            poses.filter(|p| p.joint_count() == skeleton.joint_count() && p.frame_count() > 0);
        let pose = poses.map_or_else(
            || rest_positions(skeleton),
            |p| p.global_positions(0).to_vec(),
        );
        // Sampled frames: where the toes point over the clip says where forward is better
        // than any one frame (a dash may start with a foot kicked up behind).
        let samples = poses.map_or_else(Vec::new, |p| {
            let n = p.frame_count();
            let count = n.min(16);
            (0..count)
                .map(|k| {
                    let f = if count > 1 {
                        k * (n - 1) / (count - 1)
                    } else {
                        0
                    };
                    p.global_positions(f).to_vec()
                })
                .collect()
        });
        let (lo, hi) = pose.iter().fold(
            (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
            |(lo, hi), p| (lo.min(*p), hi.max(*p)),
        );
        let offsets_total: f64 = skeleton.offsets().iter().skip(1).map(|o| o.length()).sum();
        let size = (hi - lo).length().max(offsets_total * 0.1).max(1e-9);
        let parts = skeleton
            .names()
            .iter()
            .map(|n| {
                let (side, part) = side_and_part(n);
                (side, classify(&part, side.is_some()))
            })
            .collect();
        Finder {
            skeleton,
            pose,
            samples,
            size,
            parts,
            found_by: BTreeMap::new(),
        }
    }

    fn name(&self, j: usize) -> String {
        self.skeleton.names()[j].clone()
    }

    fn ancestors(&self, j: usize) -> impl Iterator<Item = usize> + '_ {
        std::iter::successors(self.skeleton.parents()[j], move |&a| {
            self.skeleton.parents()[a]
        })
    }

    fn is_ancestor(&self, a: usize, j: usize) -> bool {
        self.ancestors(j).any(|x| x == a)
    }

    fn is_zero_length(&self, j: usize) -> bool {
        self.skeleton.parents()[j].is_none()
            || self.skeleton.offsets()[j].length() < ZERO_LENGTH * self.size
    }

    /// The nearest ancestor of `j` that sits at a different place (skipping zero-length
    /// joints between them).
    fn proper_parent(&self, j: usize) -> Option<usize> {
        let mut at = j;
        loop {
            let zero = self.is_zero_length(at);
            let p = self.skeleton.parents()[at]?;
            if !zero {
                return Some(p);
            }
            at = p;
        }
    }

    fn named(&self, side: Option<usize>, part: Part) -> Vec<usize> {
        (0..self.skeleton.joint_count())
            .filter(|&j| self.parts[j] == (side, part))
            .collect()
    }

    /// The nearest ancestor of `j` named as `part` on `side`, else its proper parent.
    fn up_to(&mut self, j: usize, side: Option<usize>, part: Part, role: &str) -> Option<usize> {
        let named = self.ancestors(j).find(|&a| self.parts[a] == (side, part));
        if let Some(a) = named {
            self.found_by.insert(role.into(), "name".into());
            return Some(a);
        }
        self.found_by.insert(role.into(), "hierarchy".into());
        self.proper_parent(j)
    }

    fn lca(&self, a: usize, b: usize) -> Option<usize> {
        let up_a: Vec<usize> = std::iter::once(a).chain(self.ancestors(a)).collect();
        std::iter::once(b)
            .chain(self.ancestors(b))
            .find(|x| up_a.contains(x))
    }

    /// The path from `from` (exclusive) down to `to` (inclusive).
    fn path(&self, from: usize, to: usize) -> Vec<usize> {
        let mut path: Vec<usize> = std::iter::once(to)
            .chain(self.ancestors(to))
            .take_while(|&x| x != from)
            .collect();
        path.reverse();
        path
    }

    fn error(&self, role: &str, reason: &str, part: Option<Part>) -> RoleError {
        let candidates = match part {
            Some(p) => (0..self.skeleton.joint_count())
                .filter(|&j| self.parts[j].1 == p)
                .map(|j| self.name(j))
                .collect(),
            None => Vec::new(),
        };
        RoleError {
            role: role.into(),
            reason: reason.into(),
            candidates,
        }
    }

    fn arm_by_name(&mut self, side: usize) -> Option<Arm> {
        let s = Some(side);
        let hand = *self.named(s, Part::Hand).first()?;
        let label = SIDES[side];
        self.found_by.insert(format!("{label} hand"), "name".into());
        let elbow = self.up_to(hand, s, Part::Elbow, &format!("{label} elbow"))?;
        let upper_arm = self.up_to(elbow, s, Part::UpperArm, &format!("{label} upper arm"))?;
        let clavicle = self
            .ancestors(upper_arm)
            .find(|&a| self.parts[a] == (s, Part::Clavicle));
        if clavicle.is_some() {
            self.found_by
                .insert(format!("{label} clavicle"), "name".into());
        }
        Some(Arm {
            clavicle,
            upper_arm,
            elbow,
            hand,
        })
    }

    fn leg_by_name(&mut self, side: usize) -> Option<Leg> {
        let s = Some(side);
        let foot = *self.named(s, Part::Foot).first()?;
        let label = SIDES[side];
        self.found_by.insert(format!("{label} foot"), "name".into());
        let knee = self.up_to(foot, s, Part::Knee, &format!("{label} knee"))?;
        let thigh = self.up_to(knee, s, Part::Thigh, &format!("{label} thigh"))?;
        let named_toe = self
            .skeleton
            .children(foot)
            .find(|&c| self.parts[c].1 == Part::Toe);
        if named_toe.is_some() {
            self.found_by.insert(format!("{label} toe"), "name".into());
        }
        let toe = named_toe.or_else(|| self.skeleton.children(foot).next());
        Some(Leg {
            thigh,
            knee,
            foot,
            toe,
        })
    }

    /// The joints of the subtree under `j`, `j` included.
    fn subtree(&self, j: usize) -> Vec<usize> {
        let mut out = vec![j];
        for k in j + 1..self.skeleton.joint_count() {
            if self.is_ancestor(j, k) {
                out.push(k);
            } else if self.skeleton.parents()[k].is_none_or(|p| p < j) {
                break;
            }
        }
        out
    }

    /// The chain from `start` to the deepest joint of its subtree by distance.
    fn longest_chain(&self, start: usize) -> Vec<usize> {
        let sub = self.subtree(start);
        let far = sub
            .iter()
            .copied()
            .max_by(|&a, &b| {
                self.chain_length(start, a)
                    .total_cmp(&self.chain_length(start, b))
            })
            .unwrap_or(start);
        let mut chain = vec![start];
        chain.extend(self.path(start, far));
        chain
    }

    fn chain_length(&self, from: usize, to: usize) -> f64 {
        self.path(from, to)
            .iter()
            .map(|&j| self.skeleton.offsets()[j].length())
            .sum()
    }

    /// The two long bones of a limb chain: (start, middle, end, next) joints.
    fn two_longest(&self, chain: &[usize]) -> Option<(usize, usize, usize, usize)> {
        // Joints of the chain that sit at distinct places, with the bone length into each.
        let placed: Vec<usize> = chain
            .iter()
            .copied()
            .enumerate()
            .filter(|&(k, j)| k == 0 || !self.is_zero_length(j))
            .map(|(_, j)| j)
            .collect();
        if placed.len() < 3 {
            return None;
        }
        let len = |k: usize| (self.pose[placed[k]] - self.pose[placed[k - 1]]).length();
        // The limb's two long bones are the most distal pair of bones both at least half as
        // long as the longest: a clavicle or hip bone may come close in length, but comes
        // first, and hands, feet and fingers after them are short.
        let longest = (1..placed.len()).map(len).fold(0.0, f64::max);
        let long = |k: usize| len(k) >= 0.5 * longest;
        let best = (1..placed.len() - 1)
            .rev()
            .find(|&b| long(b) && long(b + 1))
            .or_else(|| {
                (1..placed.len() - 1)
                    .max_by(|&a, &b| (len(a) + len(a + 1)).total_cmp(&(len(b) + len(b + 1))))
            })?;
        let after = placed.get(best + 2).copied().unwrap_or(placed[best + 1]);
        Some((placed[best - 1], placed[best], placed[best + 1], after))
    }

    /// Roles from the hierarchy and the reference pose alone.
    fn by_topology(&mut self) -> Result<(usize, [Arm; 2], [Leg; 2]), RoleError> {
        let pelvis = self.topology_pelvis()?;
        let (legs_roots, spine_root) = self.leg_and_spine_roots(pelvis)?;
        let chest = self.topology_chest(spine_root)?;
        let arm_roots = self.arm_roots(chest)?;
        let mut legs = Vec::new();
        for root in legs_roots {
            legs.push(self.leg_from_chain(root)?);
        }
        let mut arms = Vec::new();
        for root in arm_roots {
            arms.push(self.arm_from_chain(root, chest)?);
        }
        let left = self.left_direction(&legs);
        let centre = self.pose[pelvis];
        let is_left = |j: usize| (self.pose[j] - centre).dot(left) > 0.0;
        if !is_left(legs[0].thigh) {
            legs.swap(0, 1);
        }
        if !is_left(arms[0].upper_arm) {
            arms.swap(0, 1);
        }
        for role in ["pelvis", "legs", "arms"] {
            self.found_by.insert(role.into(), "topology".into());
        }
        let [l, r] = <[Leg; 2]>::try_from(legs).expect("two legs");
        let [la, ra] = <[Arm; 2]>::try_from(arms).expect("two arms");
        Ok((pelvis, [la, ra], [l, r]))
    }

    /// Whether two limbs (chains of three or more joints) and something else branch off `j`:
    /// true of the pelvis (legs and spine) and the chest (arms and neck, which may be the head
    /// alone).
    fn is_branchy(&self, j: usize) -> bool {
        let children: Vec<usize> = self.skeleton.children(j).collect();
        children.len() >= 3
            && children
                .iter()
                .filter(|&&c| self.subtree(c).len() >= 3)
                .count()
                >= 2
    }

    /// The pelvis by topology: the first joint that branches into limbs.
    fn topology_pelvis(&self) -> Result<usize, RoleError> {
        (0..self.skeleton.joint_count())
            .find(|&j| self.is_branchy(j))
            .ok_or_else(|| {
                self.error(
                    "pelvis",
                    "no joint has three chains (two legs and a spine) below it",
                    Some(Part::Pelvis),
                )
            })
    }

    /// The first joints of the two legs (the two chains below `pelvis` that reach lowest) and
    /// of the spine (the largest of the others).
    fn leg_and_spine_roots(&self, pelvis: usize) -> Result<([usize; 2], usize), RoleError> {
        let mut subtrees: Vec<(usize, f64, usize)> = self
            .skeleton
            .children(pelvis)
            .map(|c| {
                let sub = self.subtree(c);
                let low = sub
                    .iter()
                    .map(|&j| self.pose[j].y)
                    .fold(f64::INFINITY, f64::min);
                (c, low, sub.len())
            })
            .filter(|s| s.2 >= 2)
            .collect();
        subtrees.sort_by(|a, b| a.1.total_cmp(&b.1));
        if subtrees.len() < 3 {
            return Err(self.error("legs", "fewer than three chains below the pelvis", None));
        }
        let spine_root = subtrees[2..]
            .iter()
            .max_by_key(|s| s.2)
            .map(|s| s.0)
            .expect("checked length");
        Ok(([subtrees[0].0, subtrees[1].0], spine_root))
    }

    /// The chest by topology: the first joint up the spine that branches into limbs.
    fn topology_chest(&self, spine_root: usize) -> Result<usize, RoleError> {
        self.subtree(spine_root)
            .into_iter()
            .find(|&j| self.is_branchy(j))
            .ok_or_else(|| {
                self.error(
                    "chest",
                    "no joint above the pelvis branches into two arms and a neck",
                    Some(Part::Spine),
                )
            })
    }

    /// The first joints of the two arm chains at `chest`.
    fn arm_roots(&self, chest: usize) -> Result<[usize; 2], RoleError> {
        let mut upper: Vec<(usize, f64)> = self
            .skeleton
            .children(chest)
            .map(|c| {
                let high = self
                    .subtree(c)
                    .iter()
                    .map(|&j| self.pose[j].y)
                    .fold(f64::NEG_INFINITY, f64::max);
                (c, high)
            })
            .collect();
        // The neck reaches highest; the arms are the two largest of the rest.
        upper.sort_by(|a, b| b.1.total_cmp(&a.1));
        let mut rest: Vec<usize> = upper[1..].iter().map(|u| u.0).collect();
        rest.sort_by_key(|&c| std::cmp::Reverse(self.subtree(c).len()));
        if rest.len() < 2 {
            return Err(self.error(
                "arms",
                "fewer than two chains at the chest",
                Some(Part::Hand),
            ));
        }
        Ok([rest[0], rest[1]])
    }

    /// The leg whose chain starts at `root`, from its two long bones.
    fn leg_from_chain(&self, root: usize) -> Result<Leg, RoleError> {
        let chain = self.longest_chain(root);
        let (thigh, knee, foot, after) = self
            .two_longest(&chain)
            .ok_or_else(|| self.error("leg", "a leg chain has fewer than three joints", None))?;
        Ok(Leg {
            thigh,
            knee,
            foot,
            toe: (after != foot).then_some(after),
        })
    }

    /// The arm whose chain starts at `root`, from its two long bones; its clavicle is the joint
    /// between the upper arm and `chest`, if any.
    fn arm_from_chain(&self, root: usize, chest: usize) -> Result<Arm, RoleError> {
        let chain = self.longest_chain(root);
        let (upper_arm, elbow, hand, _) = self
            .two_longest(&chain)
            .ok_or_else(|| self.error("arm", "an arm chain has fewer than three joints", None))?;
        let clavicle = self
            .proper_parent(upper_arm)
            .filter(|&c| c != chest && self.is_ancestor(chest, c));
        Ok(Arm {
            clavicle,
            upper_arm,
            elbow,
            hand,
        })
    }

    /// The body's left: where up × forward points, forward being where the toes of the lower
    /// foot point over the sampled frames (else +Z).
    fn left_direction(&self, legs: &[Leg]) -> DVec3 {
        let up = DVec3::Y;
        let mut forward = DVec3::ZERO;
        let frames: Vec<&Vec<DVec3>> = if self.samples.is_empty() {
            vec![&self.pose]
        } else {
            self.samples.iter().collect()
        };
        for pose in frames {
            // Only the lower foot: a swinging foot kicked up behind points its toes backwards.
            let lower = legs
                .iter()
                .min_by(|a, b| pose[a.foot].y.total_cmp(&pose[b.foot].y))
                .expect("two legs");
            if let Some(t) = lower.toe {
                forward += pose[t] - pose[lower.foot];
            }
        }
        forward.y = 0.0;
        if forward.length() < 1e-9 {
            forward = DVec3::Z;
        }
        up.cross(forward.normalize())
    }

    // The steps of `Roles::find_with`, in its order: limbs, the rig file's limb roles, their
    // chains checked, then pelvis, chest, head, back and neck, each from the rig file when it
    // names one.

    /// The rig file's joint `name` for `role`, if it names one.
    fn rig_joint(&self, role: &str, name: &Option<String>) -> Result<Option<usize>, RoleError> {
        match name {
            None => Ok(None),
            Some(n) => self.skeleton.find(n).map(Some).ok_or_else(|| RoleError {
                role: role.into(),
                reason: format!("the rig file names joint '{n}', which the skeleton does not have"),
                candidates: self.skeleton.names().to_vec(),
            }),
        }
    }

    /// Sets `slot` to the rig file's joint `name` for `role`, if it names one.
    fn set_from_rig(
        &mut self,
        role: &str,
        name: &Option<String>,
        slot: &mut usize,
    ) -> Result<(), RoleError> {
        if let Some(j) = self.rig_joint(role, name)? {
            *slot = j;
            self.found_by.insert(role.into(), "rig file".into());
        }
        Ok(())
    }

    /// Both arms and legs by name when names give all four, else all by topology (with the
    /// pelvis topology found).
    fn limbs(&mut self) -> Result<Limbs, RoleError> {
        let by_name = [self.arm_by_name(LEFT), self.arm_by_name(RIGHT)];
        let legs_by_name = [self.leg_by_name(LEFT), self.leg_by_name(RIGHT)];
        Ok(match (by_name, legs_by_name) {
            ([Some(la), Some(ra)], [Some(ll), Some(rl)]) => Limbs {
                arms: [la, ra],
                legs: [ll, rl],
                topology_pelvis: None,
            },
            _ => {
                let (pelvis, arms, legs) = self.by_topology()?;
                Limbs {
                    arms,
                    legs,
                    topology_pelvis: Some(pelvis),
                }
            }
        })
    }

    /// The limb roles `rig` names put in place of those found.
    fn limbs_from_rig(
        &mut self,
        rig: &RigFile,
        arms: &mut [Arm; 2],
        legs: &mut [Leg; 2],
    ) -> Result<(), RoleError> {
        for (s, side) in [&rig.left, &rig.right].into_iter().enumerate() {
            let label = SIDES[s];
            let role = |r: &str| format!("{label} {r}");
            self.set_from_rig(&role("upper arm"), &side.upper_arm, &mut arms[s].upper_arm)?;
            self.set_from_rig(&role("elbow"), &side.elbow, &mut arms[s].elbow)?;
            self.set_from_rig(&role("hand"), &side.hand, &mut arms[s].hand)?;
            self.set_from_rig(&role("thigh"), &side.thigh, &mut legs[s].thigh)?;
            self.set_from_rig(&role("knee"), &side.knee, &mut legs[s].knee)?;
            self.set_from_rig(&role("foot"), &side.foot, &mut legs[s].foot)?;
            if let Some(j) = self.rig_joint(&role("clavicle"), &side.clavicle)? {
                arms[s].clavicle = Some(j);
                self.found_by.insert(role("clavicle"), "rig file".into());
            }
            if let Some(j) = self.rig_joint(&role("toe"), &side.toe)? {
                legs[s].toe = Some(j);
            }
        }
        Ok(())
    }

    /// Checks that each arm and leg is a chain down the hierarchy, since a rig file may name
    /// joints that are not.
    fn check_limb_chains(&self, arms: &[Arm; 2], legs: &[Leg; 2]) -> Result<(), RoleError> {
        for s in 0..2 {
            let label = SIDES[s];
            let chain_ok = |a: usize, b: usize| self.is_ancestor(a, b);
            let arm = &arms[s];
            if !chain_ok(arm.elbow, arm.hand) || !chain_ok(arm.upper_arm, arm.elbow) {
                return Err(self.error(
                    &format!("{label} arm"),
                    &format!(
                        "'{}', '{}', '{}' are not a chain from shoulder to hand",
                        self.name(arm.upper_arm),
                        self.name(arm.elbow),
                        self.name(arm.hand)
                    ),
                    Some(Part::Hand),
                ));
            }
            let leg = &legs[s];
            if !chain_ok(leg.knee, leg.foot) || !chain_ok(leg.thigh, leg.knee) {
                return Err(self.error(
                    &format!("{label} leg"),
                    &format!(
                        "'{}', '{}', '{}' are not a chain from hip to ankle",
                        self.name(leg.thigh),
                        self.name(leg.knee),
                        self.name(leg.foot)
                    ),
                    Some(Part::Foot),
                ));
            }
        }
        Ok(())
    }

    /// The pelvis: from `rig`, else the one topology found, else where the legs meet.
    fn pelvis(
        &mut self,
        rig: &RigFile,
        legs: &[Leg; 2],
        topology_pelvis: Option<usize>,
    ) -> Result<usize, RoleError> {
        match self.rig_joint("pelvis", &rig.pelvis)? {
            Some(p) => {
                self.found_by.insert("pelvis".into(), "rig file".into());
                Ok(p)
            }
            None => {
                let lca = self.lca(legs[0].thigh, legs[1].thigh).ok_or_else(|| {
                    self.error(
                        "pelvis",
                        "the two legs are in separate trees",
                        Some(Part::Pelvis),
                    )
                })?;
                self.found_by
                    .entry("pelvis".into())
                    .or_insert_with(|| "hierarchy".into());
                Ok(topology_pelvis.unwrap_or(lca))
            }
        }
    }

    /// The chest, where the arms meet; it must be above `pelvis`.
    fn chest(&self, arms: &[Arm; 2], pelvis: usize) -> Result<usize, RoleError> {
        let chest = self
            .lca(arms[0].upper_arm, arms[1].upper_arm)
            .ok_or_else(|| {
                self.error(
                    "chest",
                    "the two arms are in separate trees",
                    Some(Part::Spine),
                )
            })?;
        if !self.is_ancestor(pelvis, chest) {
            return Err(self.error(
                "back",
                &format!(
                    "the arms branch at '{}', which is not above the pelvis '{}'",
                    self.name(chest),
                    self.name(pelvis)
                ),
                Some(Part::Spine),
            ));
        }
        Ok(chest)
    }

    /// Checks that each clavicle lies between the chest and its arm's upper arm, and that
    /// the two are not one joint: application turns a clavicle to move its shoulder, and a
    /// rig file may name a spine joint or the other side's, which would turn the chest or
    /// the whole body.
    fn check_clavicles(&self, arms: &[Arm; 2], chest: usize) -> Result<(), RoleError> {
        for (s, arm) in arms.iter().enumerate() {
            let Some(clavicle) = arm.clavicle else {
                continue;
            };
            let label = SIDES[s];
            let between = clavicle != chest
                && self.is_ancestor(chest, clavicle)
                && self.is_ancestor(clavicle, arm.upper_arm);
            let shared = arms[1 - s].clavicle == Some(clavicle);
            if !between || shared {
                return Err(self.error(
                    &format!("{label} clavicle"),
                    &format!(
                        "'{}' is not a joint of its own between the chest '{}' and the upper arm '{}'",
                        self.name(clavicle),
                        self.name(chest),
                        self.name(arm.upper_arm)
                    ),
                    Some(Part::Clavicle),
                ));
            }
        }
        Ok(())
    }

    /// The head: from `rig`, else a joint named like one above `chest` outside the arms, else
    /// the highest such joint; it must be above `chest`.
    fn head(&mut self, rig: &RigFile, arms: &[Arm; 2], chest: usize) -> Result<usize, RoleError> {
        let head = match self.rig_joint("head", &rig.head)? {
            Some(h) => h,
            None => {
                let in_arms = |j: usize| {
                    arms.iter().any(|a| {
                        j == a.upper_arm
                            || self.is_ancestor(a.upper_arm, j)
                            || a.clavicle.is_some_and(|c| j == c || self.is_ancestor(c, j))
                    })
                };
                let named = self
                    .named(None, Part::Head)
                    .into_iter()
                    .find(|&h| self.is_ancestor(chest, h) && !in_arms(h));
                let how = if named.is_some() { "name" } else { "topology" };
                let head = match named {
                    Some(h) => h,
                    None => {
                        let top = self
                            .subtree(chest)
                            .into_iter()
                            .filter(|&j| j != chest && !in_arms(j))
                            .max_by(|&a, &b| self.pose[a].y.total_cmp(&self.pose[b].y));
                        let top = top.ok_or_else(|| {
                            self.error(
                                "head",
                                "nothing above the chest but the arms",
                                Some(Part::Head),
                            )
                        })?;
                        // The head is the last joint with length on the way up to the top.
                        if self.is_zero_length(top) {
                            self.proper_parent(top).unwrap_or(top)
                        } else {
                            top
                        }
                    }
                };
                self.found_by.insert("head".into(), how.into());
                head
            }
        };
        if !self.is_ancestor(chest, head) {
            return Err(self.error(
                "head",
                &format!(
                    "'{}' is not above the chest '{}'",
                    self.name(head),
                    self.name(chest)
                ),
                Some(Part::Head),
            ));
        }
        Ok(head)
    }

    /// The back (pelvis to chest) and neck (chest to below the head) chains: from `rig`, else
    /// the hierarchy's paths.
    fn back_and_neck(
        &mut self,
        rig: &RigFile,
        pelvis: usize,
        chest: usize,
        head: usize,
    ) -> Result<(Vec<usize>, Vec<usize>), RoleError> {
        let named_chain = |role: &str, names: &[String]| {
            names
                .iter()
                .map(|n| {
                    self.rig_joint(role, &Some(n.clone()))
                        .map(|j| j.expect("named"))
                })
                .collect::<Result<Vec<_>, _>>()
        };
        let back = match &rig.back {
            Some(names) => named_chain("back", names)?,
            None => self.path(pelvis, chest),
        };
        let neck = match &rig.neck {
            Some(names) => named_chain("neck", names)?,
            None => {
                let mut p = self.path(chest, head);
                p.pop();
                p
            }
        };
        if back.is_empty() {
            return Err(self.error(
                "back",
                "no joints between the pelvis and the chest",
                Some(Part::Spine),
            ));
        }
        self.found_by
            .entry("back".into())
            .or_insert_with(|| "hierarchy".into());
        self.found_by
            .entry("neck".into())
            .or_insert_with(|| "hierarchy".into());
        Ok((back, neck))
    }
}

impl Roles {
    /// Finds the roles of `skeleton`. `poses` (a clip's global joint positions) help where
    /// names say nothing: which way is down and forward; without them the rest pose is used.
    ///
    /// # Errors
    /// [`RoleError`] naming the first role that cannot be found and the joints that might be
    /// meant.
    pub fn find(skeleton: &Skeleton, poses: Option<&ClipPoses>) -> Result<Roles, RoleError> {
        Roles::find_with(skeleton, poses, &RigFile::default())
    }

    /// As [`Roles::find`], with the roles `rig` names taking precedence.
    ///
    /// # Errors
    /// [`RoleError`] if a role cannot be found, or the rig file names a joint the skeleton
    /// does not have, or names joints that do not form a chain (an elbow that is not an
    /// ancestor of its hand, …).
    pub fn find_with(
        skeleton: &Skeleton,
        poses: Option<&ClipPoses>,
        rig: &RigFile,
    ) -> Result<Roles, RoleError> {
        let mut f = Finder::new(skeleton, poses);
        let Limbs {
            mut arms,
            mut legs,
            topology_pelvis,
        } = f.limbs()?;
        f.limbs_from_rig(rig, &mut arms, &mut legs)?;
        f.check_limb_chains(&arms, &legs)?;
        let pelvis = f.pelvis(rig, &legs, topology_pelvis)?;
        let chest = f.chest(&arms, pelvis)?;
        f.check_clavicles(&arms, chest)?;
        let head = f.head(rig, &arms, chest)?;
        let (back, neck) = f.back_and_neck(rig, pelvis, chest, head)?;
        Ok(Roles {
            pelvis,
            back,
            neck,
            head,
            arms,
            legs,
            found_by: f.found_by,
        })
    }

    /// The chest: the last joint of the back chain, where the arms branch.
    pub fn chest(&self) -> usize {
        *self.back.last().expect("the back chain is never empty")
    }

    /// Every role with its joint name, in a fixed order, for printing.
    pub fn named(&self, skeleton: &Skeleton) -> Vec<(String, String)> {
        let name = |j: usize| skeleton.names()[j].clone();
        let list = |js: &[usize]| js.iter().map(|&j| name(j)).collect::<Vec<_>>().join(", ");
        let mut out = vec![
            ("pelvis".to_string(), name(self.pelvis)),
            ("back".to_string(), list(&self.back)),
            ("neck".to_string(), list(&self.neck)),
            ("head".to_string(), name(self.head)),
        ];
        for (s, l) in SIDES.iter().enumerate() {
            let arm = &self.arms[s];
            let leg = &self.legs[s];
            out.push((
                format!("{l} clavicle"),
                arm.clavicle.map_or_else(|| "-".into(), name),
            ));
            out.push((format!("{l} upper arm"), name(arm.upper_arm)));
            out.push((format!("{l} elbow"), name(arm.elbow)));
            out.push((format!("{l} hand"), name(arm.hand)));
            out.push((format!("{l} thigh"), name(leg.thigh)));
            out.push((format!("{l} knee"), name(leg.knee)));
            out.push((format!("{l} foot"), name(leg.foot)));
            out.push((format!("{l} toe"), leg.toe.map_or_else(|| "-".into(), name)));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sides_and_parts_of_common_conventions() {
        let cases = [
            ("UpperArm_L", Some(LEFT), Part::UpperArm),
            ("LowerArm_R", Some(RIGHT), Part::Elbow),
            ("Shoulder_L", Some(LEFT), Part::Clavicle),
            ("Toes_R", Some(RIGHT), Part::Toe),
            ("LeftUpLeg", Some(LEFT), Part::Thigh),
            ("RightLeg", Some(RIGHT), Part::Knee),
            ("LHipJoint", Some(LEFT), Part::Other),
            ("LowerBack", None, Part::Spine),
            ("Spine1", None, Part::Spine),
            ("mixamorig:LeftArm", Some(LEFT), Part::UpperArm),
            ("mixamorig:RightForeArm", Some(RIGHT), Part::Elbow),
            ("mixamorig:Hips", None, Part::Pelvis),
            ("thigh_l", Some(LEFT), Part::Thigh),
            ("calf_r", Some(RIGHT), Part::Knee),
            ("ball_l", Some(LEFT), Part::Toe),
            ("clavicle_r", Some(RIGHT), Part::Clavicle),
            ("spine_01", None, Part::Spine),
            ("pelvis", None, Part::Pelvis),
            ("hand.l", Some(LEFT), Part::Hand),
            ("L_Foot", Some(LEFT), Part::Foot),
            ("LftHand", Some(LEFT), Part::Hand),
            ("LThumb", Some(LEFT), Part::Other),
            ("LeftHandIndex1", Some(LEFT), Part::Other),
            ("Head", None, Part::Head),
            ("joint_Root", None, Part::Other),
        ];
        for (name, side, part) in cases {
            let (s, p) = side_and_part(name);
            assert_eq!(s, side, "side of {name}");
            assert_eq!(classify(&p, s.is_some()), part, "part of {name} ({p})");
        }
    }
}

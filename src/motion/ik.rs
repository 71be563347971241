//! Inverse kinematics on one pose: an editable pose that keeps local and global transforms in
//! step, rotation spread over a chain, and an analytic two-bone solver for arms and legs.

use glam::{DQuat, DVec3};

use crate::motion::kinematics::forward_frame;
use crate::motion::skeleton::Skeleton;

/// Targets closer to a limb's root than this share of its length, or further than this
/// share short of full reach, are moved to the limit: a straight limb has no defined bend.
const REACH_MARGIN: f64 = 1e-3;

/// One pose being edited: local transforms and the global ones forward kinematics gives.
#[derive(Clone, Debug)]
pub struct PoseEdit<'a> {
    skeleton: &'a Skeleton,
    pub local_translations: Vec<DVec3>,
    pub local_rotations: Vec<DQuat>,
    pub global_positions: Vec<DVec3>,
    pub global_rotations: Vec<DQuat>,
    /// Joint `j`'s subtree is `j..subtree_end[j]` (the skeleton's
    /// [`Skeleton::subtree_ends`]), so an edit updates only the globals below it instead of
    /// running FK over the skeleton.
    subtree_end: &'a [usize],
}

/// The longest chain [`PoseEdit::rotate_chain`] turns in one pass (longer ones, rare, turn
/// joint by joint).
const MAX_ONE_PASS_CHAIN: usize = 8;

impl<'a> PoseEdit<'a> {
    /// Starts from a pose's local transforms.
    ///
    /// # Panics
    /// If the slices are shorter than the skeleton.
    pub fn new(
        skeleton: &'a Skeleton,
        local_translations: &[DVec3],
        local_rotations: &[DQuat],
    ) -> PoseEdit<'a> {
        let n = skeleton.joint_count();
        let mut edit = PoseEdit {
            skeleton,
            local_translations: local_translations[..n].to_vec(),
            local_rotations: local_rotations[..n].to_vec(),
            global_positions: vec![DVec3::ZERO; n],
            global_rotations: vec![DQuat::IDENTITY; n],
            subtree_end: skeleton.subtree_ends(),
        };
        edit.refresh();
        edit
    }

    /// Recomputes the global transforms from the local ones (after editing the public local
    /// arrays directly; the methods below keep the globals current themselves).
    pub fn refresh(&mut self) {
        forward_frame(
            self.skeleton,
            &self.local_translations,
            &self.local_rotations,
            &mut self.global_positions,
            &mut self.global_rotations,
        );
    }

    /// Recomputes the global transforms of `joints` only, in the order given (each after its
    /// parent), from the local ones: where an edit reads and moves one limb, the rest of the
    /// pose need not be brought up to date. The others keep the globals they had.
    pub fn refresh_joints(&mut self, joints: &[usize]) {
        let parents = self.skeleton.parents();
        for &j in joints {
            match parents[j] {
                None => {
                    self.global_positions[j] = self.local_translations[j];
                    self.global_rotations[j] = self.local_rotations[j];
                }
                Some(p) => {
                    self.global_positions[j] = self.global_positions[p]
                        + self.global_rotations[p] * self.local_translations[j];
                    self.global_rotations[j] = self.global_rotations[p] * self.local_rotations[j];
                }
            }
        }
    }

    /// The joints from the root down to each of `joints` and the subtree below each, in
    /// depth-first order: what [`PoseEdit::refresh_joints`] must bring up to date for an edit
    /// of those subtrees.
    pub fn lineage(&self, joints: &[usize]) -> Vec<usize> {
        let parents = self.skeleton.parents();
        let mut wanted = vec![false; self.global_positions.len()];
        for &j in joints {
            let mut at = Some(j);
            while let Some(k) = at {
                wanted[k] = true;
                at = parents[k];
            }
            wanted[j..self.subtree_end[j]]
                .iter_mut()
                .for_each(|w| *w = true);
        }
        (0..wanted.len()).filter(|&k| wanted[k]).collect()
    }

    fn parent_rotation(&self, joint: usize) -> DQuat {
        self.skeleton.parents()[joint].map_or(DQuat::IDENTITY, |p| self.global_rotations[p])
    }

    /// Gives `joint` the global rotation `rotation`; its subtree turns with it.
    pub fn set_global_rotation(&mut self, joint: usize, rotation: DQuat) {
        self.local_rotations[joint] =
            (self.parent_rotation(joint).inverse() * rotation).normalize();
        let turn = rotation * self.global_rotations[joint].inverse();
        let pivot = self.global_positions[joint];
        let subtree = joint..self.subtree_end[joint];
        for (r, p) in self.global_rotations[subtree.clone()]
            .iter_mut()
            .zip(&mut self.global_positions[subtree])
        {
            *r = turn * *r;
            *p = pivot + turn * (*p - pivot);
        }
        // The joint's own rotation exactly as forward kinematics would give it, so that
        // rounding does not build up over many edits.
        self.global_rotations[joint] = self.parent_rotation(joint) * self.local_rotations[joint];
    }

    /// Turns `joint` (and everything below it) by the world rotation `rotation` about the
    /// joint's own position.
    pub fn rotate(&mut self, joint: usize, rotation: DQuat) {
        let target = rotation * self.global_rotations[joint];
        self.set_global_rotation(joint, target);
    }

    /// Moves `carrier` (and everything below it) by `delta` in the world.
    pub fn translate(&mut self, carrier: usize, delta: DVec3) {
        let parent = self.parent_rotation(carrier);
        self.local_translations[carrier] += parent.inverse() * delta;
        for p in &mut self.global_positions[carrier..self.subtree_end[carrier]] {
            *p += delta;
        }
    }

    /// Spreads the world rotation `rotation` evenly over `chain` (root first), so that the
    /// last joint of the chain ends up turned by all of it.
    pub fn rotate_chain(&mut self, chain: &[usize], rotation: DQuat) {
        if chain.is_empty() {
            return;
        }
        if !self.turns_in_one_pass(chain) {
            let share = DQuat::IDENTITY.slerp(canonical(rotation), 1.0 / chain.len() as f64);
            for &j in chain {
                self.rotate(j, share);
            }
            return;
        }
        let mut step = Some(rotation);
        self.turn_chain_until(chain, &[], 1, |_| step.take());
    }

    /// Whether `chain` is nested (each joint below the one before, as a spine is) and short
    /// enough ([`MAX_ONE_PASS_CHAIN`]) to be turned in one pass over its first joint's
    /// subtree. Each joint of a nested chain lies under the chain joints above it, and
    /// turning them one by one would turn it again for each; in one pass every joint of the
    /// first one's subtree is moved once, by the composition of the turns of the chain
    /// joints above it.
    fn turns_in_one_pass(&self, chain: &[usize]) -> bool {
        !chain.is_empty()
            && chain.len() <= MAX_ONE_PASS_CHAIN
            && chain
                .windows(2)
                .all(|w| w[0] < w[1] && w[1] < self.subtree_end[w[0]])
    }

    /// Turns `chain` (root first, nested as a spine is) step after step, as
    /// [`PoseEdit::rotate_chain`] would, for as long as `next_step` asks: it is given the
    /// joints' global positions and returns the next rotation to spread over the chain, or
    /// `None` to stop. Returns the number of steps taken.
    ///
    /// Between steps only the chain's joints and `watched` (the joints `next_step` reads) are
    /// brought up to date in the positions it is given (the edit's own, the rest of the
    /// chain's subtree left behind); the rest is moved once, by all the steps together, at
    /// the end. An iterative solve that reads the
    /// shoulders alone so turns the arms and head once, not once per step. Joints outside
    /// the chain's subtree are current throughout. The result is that of the steps taken
    /// one by one with [`PoseEdit::rotate_chain`], to rounding.
    pub fn turn_chain_until(
        &mut self,
        chain: &[usize],
        watched: &[usize],
        max_steps: usize,
        mut next_step: impl FnMut(&[DVec3]) -> Option<DQuat>,
    ) -> usize {
        if !self.turns_in_one_pass(chain) {
            for step in 0..max_steps {
                let Some(rotation) = next_step(&self.global_positions) else {
                    return step;
                };
                self.rotate_chain(chain, rotation);
            }
            return max_steps;
        }
        // A watched joint in the chain's subtree moves with the deepest chain joint above it
        // (or itself), by that one's composed turn; one outside it does not move.
        let level_of = |k: usize| {
            (0..chain.len())
                .rev()
                .find(|&i| chain[i] <= k && k < self.subtree_end[chain[i]])
        };
        let moves_alone = |k: usize| !chain.contains(&k) && watched.contains(&k);
        // Per level, all steps so far composed: x ↦ turn·x + shift.
        let mut total = [(DQuat::IDENTITY, DVec3::ZERO); MAX_ONE_PASS_CHAIN];
        let mut steps = 0;
        while steps < max_steps {
            let Some(rotation) = next_step(&self.global_positions) else {
                break;
            };
            steps += 1;
            let share = DQuat::IDENTITY.slerp(canonical(rotation), 1.0 / chain.len() as f64);
            // This step's composition of the first i turns, x ↦ turn·x + shift: each turns
            // about its chain joint where the turns before it have put it.
            let mut composed = [(DQuat::IDENTITY, DVec3::ZERO); MAX_ONE_PASS_CHAIN];
            let (mut turn, mut shift) = (DQuat::IDENTITY, DVec3::ZERO);
            for (&j, c) in chain.iter().zip(composed.iter_mut()) {
                let pivot = turn * self.global_positions[j] + shift;
                turn = share * turn;
                shift = share * shift + pivot - share * pivot;
                *c = (turn, shift);
            }
            for (level, &j) in chain.iter().enumerate() {
                let (turn, shift) = composed[level];
                self.global_positions[j] = turn * self.global_positions[j] + shift;
                let (t, s) = total[level];
                total[level] = (turn * t, turn * s + shift);
            }
            for &k in watched {
                if let (true, Some(level)) = (moves_alone(k), level_of(k)) {
                    let (turn, shift) = composed[level];
                    self.global_positions[k] = turn * self.global_positions[k] + shift;
                }
            }
        }
        if steps == 0 {
            return 0;
        }
        // The rest of the subtree, and every rotation in it, once by all the steps. Joints
        // are in depth-first order, so walking the first joint's subtree enters each deeper
        // chain joint's subtree at that joint and leaves it at its end, for good.
        let mut level = 0;
        for k in chain[0]..self.subtree_end[chain[0]] {
            while level > 0 && k >= self.subtree_end[chain[level]] {
                level -= 1;
            }
            if level + 1 < chain.len() && k == chain[level + 1] {
                level += 1;
            }
            let (turn, shift) = total[level];
            self.global_rotations[k] = turn * self.global_rotations[k];
            if !chain.contains(&k) && !moves_alone(k) {
                self.global_positions[k] = turn * self.global_positions[k] + shift;
            }
        }
        // The chain joints' own rotations, exactly as forward kinematics would give them.
        for &j in chain {
            self.local_rotations[j] =
                (self.parent_rotation(j).inverse() * self.global_rotations[j]).normalize();
            self.global_rotations[j] = self.parent_rotation(j) * self.local_rotations[j];
        }
        steps
    }
}

/// The same rotation with a non-negative scalar part (the shorter way round).
pub fn canonical(q: DQuat) -> DQuat {
    if q.w < 0.0 { -q } else { q }
}

/// Solves a two-bone limb: places `mid` (elbow or knee) where the limb, with its bone
/// lengths, reaches `target` from `root`, then turns `mid` to put `end` on the target, each by
/// the smallest rotation. Targets outside the limb's reach are taken to the nearest
/// reachable point first. `bend_axis` is the axis of a natural bend: the direction of
/// `(root − mid) × (end − mid)` when the limb bends as it should.
///
/// Where the joint goes: on the circle of places that reach the target, towards the side it
/// stands off the limb's own line from root to end, carried over to the line from root to
/// target by the swing between the two, so the elbow or knee keeps its direction. Two
/// corrections keep that direction a continuous function of the pose where the limb's own
/// bend says little:
///
/// - a limb bent the wrong way (a knee or elbow past straight) is taken as bent the right
///   way by as much: the part of its offset against the natural bend direction is reflected;
/// - where the limb is to bend more than it does (a straight knee that the style bends),
///   its own offset is too small to say which way (it is then noise: a hanging arm is often
///   straight to within a degree, and a walking knee bends from straight in a plane that
///   turns), and the natural bend direction takes over, smoothly, in proportion to the
///   share of the bend it is to add: all of it for a straight limb, none where the limb
///   already bends as far as the target needs (its own target, at scale 0, included).
///
/// Both fade out where the natural bend direction is undefined (the limb along the bend
/// axis). With them the direction never passes through zero, so the joint cannot flip from
/// one frame to the next; an angle-and-axis solve (bend about the bones' cross product)
/// flipped exactly there.
///
/// Returns the distance left between `end` and `target` (0 when reached).
pub fn two_bone(
    edit: &mut PoseEdit,
    root: usize,
    mid: usize,
    end: usize,
    target: DVec3,
    bend_axis: DVec3,
) -> f64 {
    two_bone_toward(edit, root, mid, end, target, bend_axis, None)
}

/// [`two_bone`], with the joint turned about the line from root to target towards where
/// `toward` (a place for `mid`) stands off that line, as far as it stands clearly off it
/// (fully from [`TOWARD_CLEAR`] of the limb's length on): a style's elbow says which way the
/// elbow points, which the hand's place leaves open. Nearer the line than that, its
/// direction is noise and the rule of [`two_bone`] takes over, smoothly.
pub fn two_bone_toward(
    edit: &mut PoseEdit,
    root: usize,
    mid: usize,
    end: usize,
    target: DVec3,
    bend_axis: DVec3,
    toward: Option<DVec3>,
) -> f64 {
    let s = edit.global_positions[root];
    let e = edit.global_positions[mid];
    let h = edit.global_positions[end];
    let (l1, l2) = ((e - s).length(), (h - e).length());
    if !target.is_finite() || l1 < 1e-12 || l2 < 1e-12 {
        return (h - target).length();
    }
    let to_target = target - s;
    let shortest = (l1 - l2).abs() + REACH_MARGIN * (l1 + l2);
    let longest = (l1 + l2) * (1.0 - REACH_MARGIN);
    let d = to_target.length().clamp(shortest, longest);
    let Some(own_line) = (h - s).try_normalize() else {
        return (h - target).length();
    };
    let line = to_target.try_normalize().unwrap_or(own_line);
    // The joint's place along the line and its distance off it.
    let along = (l1 * l1 - l2 * l2 + d * d) / (2.0 * d);
    let off = (l1 * l1 - along * along).max(0.0).sqrt();
    let swing = rotation_arc(own_line, line);
    let offset = swing * ((e - s) - own_line * (e - s).dot(own_line));
    let offset = offset - line * offset.dot(line);
    // The natural bend direction, as long as it is defined: its length is the sine of the
    // angle between the bend axis and the line.
    let natural = bend_axis.try_normalize().unwrap_or(DVec3::X);
    let towards = natural.cross(line);
    let towards = towards - line * towards.dot(line);
    let defined = towards.length();
    let offset = match towards.try_normalize() {
        Some(unit) => {
            let weight = (defined / DEFINED_SINE).clamp(0.0, 1.0);
            let against = offset.dot(unit).min(0.0);
            let reflected = offset - unit * (2.0 * against * weight);
            // How far the limb's own swivel is to be trusted: as far as its own bend already
            // has the bend the target needs (at the input's own target, all of it).
            let trust = if off > 1e-9 * (l1 + l2) {
                let t = (reflected.length() / off).clamp(0.0, 1.0);
                t * t * (3.0 - 2.0 * t)
            } else {
                1.0
            };
            let natural_share = weight * (1.0 - trust);
            let own = reflected.try_normalize().unwrap_or(unit);
            own * (1.0 - natural_share) + unit * natural_share
        }
        None => offset,
    };
    let direction = offset
        .try_normalize()
        .or_else(|| towards.try_normalize())
        .unwrap_or_else(|| line.any_orthonormal_vector());
    let direction = match toward.filter(|t| t.is_finite()) {
        Some(place) => {
            let away = (place - s) - line * (place - s).dot(line);
            let weight = smooth_unit(away.length() / (TOWARD_CLEAR * (l1 + l2)));
            match away.try_normalize() {
                Some(unit) if weight > 0.0 => (direction * (1.0 - weight) + unit * weight)
                    .try_normalize()
                    .unwrap_or(direction),
                _ => direction,
            }
        }
        None => direction,
    };
    let joint = s + line * along + direction * off;
    if let (Some(from), Some(to)) = ((e - s).try_normalize(), (joint - s).try_normalize()) {
        edit.rotate(root, rotation_arc(from, to));
    }
    let e = edit.global_positions[mid];
    let reached = s + line * d;
    if let (Some(from), Some(to)) = (
        (edit.global_positions[end] - e).try_normalize(),
        (reached - e).try_normalize(),
    ) {
        edit.rotate(mid, rotation_arc(from, to));
    }
    (edit.global_positions[end] - target).length()
}

/// The shortest rotation from unit vector `from` to unit vector `to`, down to the smallest
/// turns. `DQuat::from_rotation_arc` returns the identity wherever `from · to` rounds above
/// `1 − 2ε`, that is for every turn up to about 2.6e-8 rad, and whether a turn of that size
/// is made then depends on the dot product's last bit: a leg straightened by a hair (a
/// style's reach a few 1e-10 past the input's) kept or lost its knee's last turn of
/// 2.4e-8 rad with the unit of the skeleton, and its foot stood 1.2e-8 leg lengths off its
/// target in one unit and on it in another. The half-way quaternion `(from × to, 1 + from ·
/// to)` is exact to rounding for small turns (the cross product carries the sine), so only
/// the opposite-direction case is left to glam.
pub fn rotation_arc(from: DVec3, to: DVec3) -> DQuat {
    let dot = from.dot(to);
    if dot < -1.0 + 2.0 * f64::EPSILON {
        return DQuat::from_rotation_arc(from, to);
    }
    let c = from.cross(to);
    DQuat::from_xyzw(c.x, c.y, c.z, 1.0 + dot).normalize()
}

/// How far off the line from root to target (a share of the limb's length) a joint's wanted
/// place must stand for [`two_bone_toward`] to follow it fully.
pub const TOWARD_CLEAR: f64 = 0.1;

/// `target`, brought in along its line from `root` where it stands further than `from`, so
/// that its distance approaches `reach` (reaching it only to rounding, far beyond): `from + b·(1 − e^(−x/b))` for
/// an excess `x` over `from`, with `b = reach − from`. Continuous with its slope at `from`
/// (where nothing changes), and nearer than `from` it is `target` itself; `from ≥ reach`
/// (no band) leaves every target as it is. A limb whose end is asked past its reach then
/// straightens gradually instead of locking straight at once, which kinks the end's path
/// and leaves the middle joint no bend to say where it points.
pub fn soft_reach(root: DVec3, target: DVec3, from: f64, reach: f64) -> DVec3 {
    let away = target - root;
    let d = away.length();
    let band = reach - from;
    if band.is_nan() || d.is_nan() || band <= 0.0 || d <= from {
        return target;
    }
    let soft = from + band * (1.0 - (-(d - from) / band).exp());
    root + away * (soft / d)
}

/// `3x² − 2x³` of `x` clamped to 0..1.
fn smooth_unit(x: f64) -> f64 {
    let x = x.clamp(0.0, 1.0);
    x * x * (3.0 - 2.0 * x)
}

/// Below this sine of the angle between the bend axis and the line from root to target, the
/// natural bend direction is itself poorly defined (an arm held out sideways lies along the
/// elbow's axis), and the corrections fade out.
const DEFINED_SINE: f64 = 0.3;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn soft_reach_leaves_near_targets_and_brings_far_ones_within_reach() {
        let root = DVec3::new(1.0, 2.0, 3.0);
        let along = |d: f64| root + DVec3::new(0.6, -0.8, 0.0) * d;
        // Nearer than `from`: untouched.
        assert_eq!(soft_reach(root, along(0.9), 0.95, 1.0), along(0.9));
        assert_eq!(soft_reach(root, along(0.95), 0.95, 1.0), along(0.95));
        // Past it: on the same line, nearer, short of the reach (to rounding, far off).
        for d in [0.96, 1.0, 1.2, 10.0, 1e6] {
            let got = soft_reach(root, along(d), 0.95, 1.0);
            let dist = (got - root).length();
            assert!(
                dist < d && dist <= 1.0 + 1e-12 && dist > 0.95,
                "{d}: {dist}"
            );
            if d <= 1.2 {
                assert!(dist < 1.0, "{d}: {dist}");
            }
            assert!((got - root).normalize().dot(along(1.0) - root) > 0.999);
        }
        // At the reach itself: from + band (1 − 1/e).
        let at = (soft_reach(root, along(1.0), 0.95, 1.0) - root).length();
        assert!((at - (0.95 + 0.05 * (1.0 - (-1.0f64).exp()))).abs() < 1e-12);
        // No band: nothing changes.
        assert_eq!(soft_reach(root, along(3.0), 1.0, 1.0), along(3.0));
        assert_eq!(soft_reach(root, along(3.0), 1.2, 1.0), along(3.0));
        assert_eq!(soft_reach(root, root, 0.0, 1.0), root);
    }

    #[test]
    fn soft_reach_is_continuous_and_monotone_with_its_slope_at_the_join() {
        let root = DVec3::ZERO;
        let dist = |d: f64| soft_reach(root, DVec3::new(d, 0.0, 0.0), 0.95, 1.0).x;
        let mut last = 0.0;
        for k in 0..4000 {
            let d = k as f64 * 0.0005;
            let v = dist(d);
            assert!(v >= last, "not monotone at {d}");
            assert!(v - last <= 0.0005 + 1e-12, "jumps at {d}");
            last = v;
        }
        let h = 1e-7;
        let slope_after = (dist(0.95 + h) - dist(0.95)) / h;
        assert!((slope_after - 1.0).abs() < 1e-4, "{slope_after}");
    }
    use crate::motion::skeleton::JointSpec;
    use glam::DVec4;

    /// A joint without channels, for the skeletons below.
    fn j(name: &str, parent: Option<usize>, offset: DVec3) -> JointSpec {
        JointSpec {
            name: name.into(),
            parent,
            offset,
            channels: Vec::new(),
            end_site: None,
        }
    }

    fn arm() -> Skeleton {
        Skeleton::new(vec![
            j("shoulder", None, DVec3::ZERO),
            j("elbow", Some(0), DVec3::new(0.0, -3.0, 0.0)),
            j("hand", Some(1), DVec3::new(0.0, -2.0, 0.0)),
        ])
        .unwrap()
    }

    /// The rotations of [`arm`] with its elbow bent.
    fn bent_elbow() -> [DQuat; 3] {
        [
            DQuat::IDENTITY,
            DQuat::from_rotation_x(-0.4),
            DQuat::IDENTITY,
        ]
    }

    #[test]
    fn reachable_targets_are_reached_and_bones_keep_their_lengths() {
        let s = arm();
        let bent = bent_elbow();
        for target in [
            DVec3::new(0.0, -2.0, 2.0),
            DVec3::new(1.0, 1.0, 1.0),
            DVec3::new(-3.5, -1.0, 0.5),
        ] {
            let mut e = PoseEdit::new(&s, s.offsets(), &bent);
            let miss = two_bone(&mut e, 0, 1, 2, target, DVec3::X);
            assert!(miss < 1e-9, "missed {target} by {miss}");
            let gp = &e.global_positions;
            assert!(((gp[1] - gp[0]).length() - 3.0).abs() < 1e-9);
            assert!(((gp[2] - gp[1]).length() - 2.0).abs() < 1e-9);
        }
    }

    // Regression: glam's `from_rotation_arc` makes no turn below about 2.6e-8 rad, so a
    // limb asked to move its end by a hair kept its joint's last turn or lost it with the
    // unit of the skeleton (a foot 1.2e-8 leg lengths off its target in one unit, on it in
    // another). Every turn is made now, down to rounding.
    #[test]
    fn a_limb_moved_by_a_hair_reaches_its_target() {
        let s = arm();
        let bent = bent_elbow();
        let target = DVec3::new(0.0, -2.0, 2.0);
        let mut e = PoseEdit::new(&s, s.offsets(), &bent);
        two_bone(&mut e, 0, 1, 2, target, DVec3::X);
        for hair in [1e-9, 3e-9, 1e-8] {
            let moved = target + DVec3::new(0.0, hair, hair);
            let mut again = e.clone();
            let miss = two_bone(&mut again, 0, 1, 2, moved, DVec3::X);
            assert!(miss < 1e-12, "moved by {hair}: missed by {miss:e}");
        }
    }

    #[test]
    fn the_arc_between_two_directions_turns_one_onto_the_other_however_small() {
        let from = DVec3::new(0.6, -0.8, 0.0);
        for angle in [0.0, 1e-12, 1e-9, 2.4e-8, 1e-4, 1.0, 3.0] {
            let to = DQuat::from_rotation_z(angle) * from;
            let turned = rotation_arc(from, to) * from;
            assert!(
                (turned - to).length() < 1e-15,
                "{angle}: {turned} against {to}"
            );
        }
        assert_eq!(rotation_arc(from, from), DQuat::IDENTITY);
        let back = rotation_arc(from, -from) * from;
        assert!((back + from).length() < 1e-12, "{back}");
    }

    #[test]
    fn unreachable_target_straightens_the_limb_towards_it() {
        let s = arm();
        let mut e = PoseEdit::new(&s, s.offsets(), &[DQuat::IDENTITY; 3]);
        let target = DVec3::new(0.0, 0.0, 10.0);
        let miss = two_bone(&mut e, 0, 1, 2, target, DVec3::X);
        assert!((miss - 5.0).abs() < 0.01, "{miss}");
        let dir = (e.global_positions[2] - e.global_positions[0]).normalize();
        assert!((dir - DVec3::Z).length() < 1e-9, "{dir}");
    }

    #[test]
    fn a_joint_turns_towards_a_wanted_place_clear_of_the_line_and_ignores_one_on_it() {
        let s = arm();
        let bent = [
            DQuat::from_rotation_x(-0.6),
            DQuat::from_rotation_x(1.2),
            DQuat::IDENTITY,
        ];
        let target = DVec3::new(0.0, -3.5, 1.0);
        let solve = |toward: Option<DVec3>| {
            let mut e = PoseEdit::new(&s, s.offsets(), &bent);
            let miss = two_bone_toward(&mut e, 0, 1, 2, target, DVec3::X, toward);
            assert!(miss < 1e-9, "missed by {miss}");
            let gp = &e.global_positions;
            assert!(((gp[1] - gp[0]).length() - 3.0).abs() < 1e-9);
            (gp[0], gp[1])
        };
        let line = target.normalize();
        let off = |p: DVec3| p - line * p.dot(line);
        // Wanted to the side (+X), a limb's length off the line: the joint points there.
        let (root, joint) = solve(Some(DVec3::new(5.0, -1.0, 0.0)));
        let made = off(joint - root).normalize();
        let wanted = off(DVec3::new(5.0, -1.0, 0.0)).normalize();
        assert!(made.angle_between(wanted) < 1e-9, "{made} against {wanted}");
        // Wanted on the line (no direction) or not at all: the plain solve.
        let plain = solve(None);
        assert!((solve(Some(target * 0.5)).1 - plain.1).length() < 1e-12);
        assert!((solve(Some(DVec3::NAN)).1 - plain.1).length() < 1e-12);
    }

    #[test]
    fn straight_limb_bends_about_the_given_axis() {
        let s = arm();
        let mut e = PoseEdit::new(&s, s.offsets(), &[DQuat::IDENTITY; 3]);
        two_bone(&mut e, 0, 1, 2, DVec3::new(0.0, -4.0, 0.0), DVec3::X);
        // Bending about +X from a straight limb hanging down moves the elbow backwards or the
        // hand forwards; either way the limb now bends in the YZ plane.
        assert!(e.global_positions[1].x.abs() < 1e-9 && e.global_positions[2].x.abs() < 1e-9);
        assert!((e.global_positions[2] - DVec3::new(0.0, -4.0, 0.0)).length() < 1e-9);
    }

    /// Regression: a hanging arm straight to within a degree bent about its bones' cross
    /// product, which is noise there; the elbow flipped between frames of a walk.
    #[test]
    fn a_nearly_straight_limb_bends_the_same_way_whatever_its_noise() {
        let s = arm();
        let target = DVec3::new(0.0, -4.5, 0.0);
        let mut elbows = Vec::new();
        for axis in [
            DVec3::X,
            -DVec3::X,
            DVec3::Z,
            -DVec3::Z,
            DVec3::new(1.0, 0.0, 1.0),
        ] {
            let noise = DQuat::from_axis_angle(axis.normalize(), 0.3_f64.to_radians());
            let start = [DQuat::IDENTITY, noise, DQuat::IDENTITY];
            let mut e = PoseEdit::new(&s, s.offsets(), &start);
            let miss = two_bone(&mut e, 0, 1, 2, target, DVec3::X);
            assert!(miss < 1e-6, "missed by {miss} from noise about {axis}");
            let gp = &e.global_positions;
            let sense = (gp[0] - gp[1]).cross(gp[2] - gp[1]).dot(DVec3::X);
            assert!(
                sense > 0.0,
                "bent against the bend axis from noise about {axis}"
            );
            elbows.push(gp[1]);
        }
        for e in &elbows {
            assert!((*e - elbows[0]).length() < 0.1, "{e} against {}", elbows[0]);
        }
    }

    /// The elbow of [`arm`] bent by `degrees` about `plane`, after solving for `target`
    /// about the bend axis X (which it must reach).
    fn solved_elbow(s: &Skeleton, plane: DVec3, degrees: f64, target: DVec3) -> DVec3 {
        let start = [
            DQuat::IDENTITY,
            DQuat::from_axis_angle(plane, degrees.to_radians()),
            DQuat::IDENTITY,
        ];
        let mut e = PoseEdit::new(s, s.offsets(), &start);
        let miss = two_bone(&mut e, 0, 1, 2, target, DVec3::X);
        assert!(
            miss < 1e-6,
            "missed by {miss} bent {degrees}° about {plane}"
        );
        e.global_positions[1]
    }

    /// Regression: a CMU walking knee 3–6° from straight whose bend is noise of a degree or
    /// two, in a plane off the natural one, bent by a style to 40°: the natural direction's
    /// share went with the noisy bend angle, and the knee jittered (0.07 rad a frame at
    /// 120 fps). Now the natural direction takes over by the share of the bend the target
    /// adds, which the noise hardly moves.
    #[test]
    fn a_noisy_nearly_straight_limb_bent_further_keeps_its_joint_in_place() {
        let s = arm();
        let target = DVec3::new(0.0, -4.2, 0.0);
        let plane = DQuat::from_rotation_y(60f64.to_radians()) * DVec3::X;
        let elbows: Vec<DVec3> = [3.0, 3.7, 4.5, 5.2, 6.0]
            .iter()
            .map(|degrees: &f64| solved_elbow(&s, plane, *degrees, target))
            .collect();
        for e in &elbows {
            assert!((*e - elbows[0]).length() < 0.1, "{e} against {}", elbows[0]);
        }
    }

    /// Regression: a CMU walking knee, 3–6° from straight, bends in a plane that turns
    /// through a right angle to the bend axis over a few frames; the joint jumped there
    /// (about 2 cm a frame at 120 fps) when a style asked for a deeper bend.
    #[test]
    fn the_joint_moves_smoothly_as_a_nearly_straight_limb_turns_its_plane() {
        let s = arm();
        let target = DVec3::new(0.0, -3.6, 0.0);
        let mut last: Option<DVec3> = None;
        for step in 0..=180 {
            let turn = (step as f64).to_radians();
            let plane = DQuat::from_rotation_y(turn) * DVec3::X;
            let joint = solved_elbow(&s, plane, 4.0, target);
            if let Some(before) = last {
                let jump = (joint - before).length();
                assert!(
                    jump < 0.1,
                    "the joint jumped {jump:.3} at {step}° ({before} → {joint})"
                );
            }
            last = Some(joint);
        }
    }

    #[test]
    fn edits_keep_the_globals_equal_to_forward_kinematics() {
        let s = arm();
        let mut e = PoseEdit::new(&s, s.offsets(), &[DQuat::IDENTITY; 3]);
        e.rotate(1, DQuat::from_rotation_x(0.7));
        e.translate(0, DVec3::new(1.0, 2.0, 3.0));
        e.set_global_rotation(0, DQuat::from_rotation_y(-1.2));
        two_bone(&mut e, 0, 1, 2, DVec3::new(2.0, -1.0, 4.0), DVec3::X);
        let (gp, gr) = (e.global_positions.clone(), e.global_rotations.clone());
        e.refresh();
        for j in 0..3 {
            assert!(
                (gp[j] - e.global_positions[j]).length() < 1e-12,
                "joint {j}"
            );
            assert!(
                gr[j].angle_between(e.global_rotations[j]) < 1e-7,
                "joint {j}"
            );
        }
    }

    /// Hips, a spine of three, two arms off the top of the spine and a head.
    fn upper_body() -> Skeleton {
        Skeleton::new(vec![
            j("hips", None, DVec3::ZERO),
            j("spine1", Some(0), DVec3::new(0.0, 1.0, 0.0)),
            j("spine2", Some(1), DVec3::new(0.0, 1.0, 0.1)),
            j("spine3", Some(2), DVec3::new(0.0, 1.0, -0.1)),
            j("shoulder_l", Some(3), DVec3::new(1.0, 0.5, 0.0)),
            j("elbow_l", Some(4), DVec3::new(1.0, -0.5, 0.0)),
            j("shoulder_r", Some(3), DVec3::new(-1.0, 0.5, 0.0)),
            j("elbow_r", Some(6), DVec3::new(-1.0, -0.5, 0.0)),
            j("head", Some(3), DVec3::new(0.0, 1.0, 0.0)),
        ])
        .unwrap()
    }

    /// A spine of `n` joints with two arms off its top.
    fn long_spine(n: usize) -> Skeleton {
        let mut joints = vec![j("hips", None, DVec3::ZERO)];
        for k in 0..n {
            joints.push(j(&format!("spine{k}"), Some(k), DVec3::new(0.0, 0.5, 0.05)));
        }
        joints.push(j("shoulder_l", Some(n), DVec3::new(1.0, 0.5, 0.0)));
        joints.push(j("shoulder_r", Some(n), DVec3::new(-1.0, 0.5, 0.0)));
        Skeleton::new(joints).unwrap()
    }

    #[test]
    fn turning_a_chain_until_done_is_turning_it_step_by_step() {
        let (upper, long) = (upper_body(), long_spine(10));
        // A spine turned in one pass; one too long for it and two joints side by side, each
        // turned joint by joint.
        let cases: [(&Skeleton, Vec<usize>, Vec<usize>); 3] = [
            (&upper, vec![1, 2, 3], vec![4, 6]),
            (&long, (1..=10).collect(), vec![11, 12]),
            (&upper, vec![4, 6], vec![5, 7]),
        ];
        for (s, chain, watched) in cases {
            turns_as_step_by_step(s, &chain, &watched);
        }
    }

    fn turns_as_step_by_step(s: &Skeleton, chain: &[usize], watched: &[usize]) {
        let start: Vec<DQuat> = (0..s.joint_count())
            .map(|k| DQuat::from_rotation_y(0.1 * k as f64) * DQuat::from_rotation_x(0.05))
            .collect();
        let steps = [
            DQuat::from_scaled_axis(DVec3::new(0.3, -0.2, 0.1)),
            DQuat::from_scaled_axis(DVec3::new(-0.1, 0.4, 0.2)),
            DQuat::from_scaled_axis(DVec3::new(0.05, 0.0, -0.3)),
        ];
        let look = |e: &PoseEdit| -> Vec<DVec3> {
            watched.iter().map(|&k| e.global_positions[k]).collect()
        };
        let mut one_by_one = PoseEdit::new(s, s.offsets(), &start);
        let mut seen_one_by_one = Vec::new();
        for &step in &steps {
            seen_one_by_one.push(look(&one_by_one));
            one_by_one.rotate_chain(chain, step);
        }
        seen_one_by_one.push(look(&one_by_one));
        let mut until = PoseEdit::new(s, s.offsets(), &start);
        let mut seen: Vec<Vec<DVec3>> = Vec::new();
        let taken = until.turn_chain_until(chain, watched, 8, |positions| {
            seen.push(watched.iter().map(|&k| positions[k]).collect());
            steps.get(seen.len() - 1).copied()
        });
        assert_eq!(taken, steps.len(), "{chain:?}");
        for (a, b) in seen.iter().zip(&seen_one_by_one) {
            for (p, q) in a.iter().zip(b) {
                assert!(
                    (*p - *q).length() < 1e-12,
                    "{chain:?}: watched {p} against {q}"
                );
            }
        }
        for k in 0..s.joint_count() {
            let (p, q) = (until.global_positions[k], one_by_one.global_positions[k]);
            assert!(
                (p - q).length() < 1e-12,
                "{chain:?}: joint {k}: {p} against {q}"
            );
            let (a, b) = (until.local_rotations[k], one_by_one.local_rotations[k]);
            // Compared as numbers: near the identity an angle from acos is too coarse.
            let apart = (DVec4::from(a) - DVec4::from(b)).length();
            assert!(apart < 1e-12, "{chain:?}: joint {k}: {a} against {b}");
        }
        // Joint by joint, rounding builds up over a long chain's turns (to some 1e-12 here).
        let kept = until.global_positions.clone();
        until.refresh();
        for (k, (a, b)) in kept.iter().zip(&until.global_positions).enumerate() {
            assert!(
                (*a - *b).length() < 1e-10,
                "{chain:?}: joint {k} against forward kinematics: {}",
                (*a - *b).length()
            );
        }
    }

    #[test]
    fn turning_a_chain_until_done_takes_no_step_when_none_is_asked() {
        let s = upper_body();
        let mut e = PoseEdit::new(&s, s.offsets(), &[DQuat::IDENTITY; 9]);
        let before = e.global_positions.clone();
        assert_eq!(e.turn_chain_until(&[1, 2, 3], &[4, 6], 8, |_| None), 0);
        assert_eq!(e.global_positions, before);
    }

    #[test]
    fn rotate_chain_turns_the_last_joint_by_the_whole_rotation() {
        let s = arm();
        let mut e = PoseEdit::new(&s, s.offsets(), &[DQuat::IDENTITY; 3]);
        let r = DQuat::from_rotation_z(0.9);
        e.rotate_chain(&[0, 1], r);
        assert!(e.global_rotations[1].angle_between(r) < 1e-12);
    }

    /// Hips (0) with a leg (1) and a spine (2), which carries an arm (3, hand 4) and a chest
    /// (5), which carries a neck (6) and another arm (7); offsets at odd angles.
    fn spine() -> Skeleton {
        Skeleton::new(vec![
            j("hips", None, DVec3::new(0.3, 1.0, -0.2)),
            j("leg", Some(0), DVec3::new(0.2, -1.0, 0.1)),
            j("spine", Some(0), DVec3::new(0.0, 0.5, 0.1)),
            j("arm", Some(2), DVec3::new(0.7, 0.1, 0.0)),
            j("hand", Some(3), DVec3::new(0.5, -0.3, 0.2)),
            j("chest", Some(2), DVec3::new(-0.1, 0.6, 0.0)),
            j("neck", Some(5), DVec3::new(0.0, 0.4, 0.1)),
            j("other_arm", Some(5), DVec3::new(-0.6, 0.0, 0.1)),
        ])
        .unwrap()
    }

    /// Turning a nested chain in one pass gives what turning its joints one by one gives,
    /// and keeps the globals equal to forward kinematics: chains that skip a joint (hips →
    /// chest), whose subtree is left for a branch that follows (spine → arm, then the
    /// chest), and a chain that is not nested (arm, chest), turned joint by joint.
    #[test]
    fn rotate_chain_in_one_pass_matches_turning_each_joint() {
        let s = spine();
        let locals: Vec<DQuat> = (0..s.joint_count())
            .map(|k| DQuat::from_euler(glam::EulerRot::XYZ, 0.1 * k as f64, -0.2, 0.05 * k as f64))
            .collect();
        let r = DQuat::from_axis_angle(DVec3::new(0.3, 1.0, -0.5).normalize(), 1.1);
        for chain in [
            vec![0, 2, 5],
            vec![2, 5],
            vec![0, 5],
            vec![2, 5, 6],
            vec![3, 5],
        ] {
            let mut one = PoseEdit::new(&s, s.offsets(), &locals);
            one.rotate_chain(&chain, r);
            let mut each = PoseEdit::new(&s, s.offsets(), &locals);
            let share = DQuat::IDENTITY.slerp(canonical(r), 1.0 / chain.len() as f64);
            for &j in &chain {
                each.rotate(j, share);
            }
            let (gp, gr) = (one.global_positions.clone(), one.global_rotations.clone());
            for k in 0..s.joint_count() {
                let what = format!("chain {chain:?}, joint {k}");
                assert!(
                    (gp[k] - each.global_positions[k]).length() < 1e-12,
                    "{what}"
                );
                assert!(
                    gr[k].angle_between(each.global_rotations[k]) < 1e-7,
                    "{what}"
                );
                assert!(
                    one.local_rotations[k].angle_between(each.local_rotations[k]) < 1e-7,
                    "{what}"
                );
            }
            one.refresh();
            for (k, (a, b)) in gp.iter().zip(&one.global_positions).enumerate() {
                assert!((*a - *b).length() < 1e-12, "{chain:?} {k}");
            }
        }
    }

    /// A body with two branches under the root: a leg (hip, knee, foot) and an arm.
    fn branches() -> Skeleton {
        Skeleton::new(vec![
            j("root", None, DVec3::new(0.0, 1.0, 0.0)),
            j("hip", Some(0), DVec3::new(0.2, 0.0, 0.0)),
            j("knee", Some(1), DVec3::new(0.0, -0.5, 0.0)),
            j("foot", Some(2), DVec3::new(0.0, -0.5, 0.1)),
            j("chest", Some(0), DVec3::new(0.0, 0.4, 0.0)),
            j("hand", Some(4), DVec3::new(0.5, 0.0, 0.0)),
        ])
        .unwrap()
    }

    #[test]
    fn a_limbs_lineage_refreshed_alone_has_the_globals_a_full_refresh_gives() {
        let s = branches();
        let mut e = PoseEdit::new(&s, s.offsets(), &[DQuat::IDENTITY; 6]);
        assert_eq!(e.lineage(&[2]), vec![0, 1, 2, 3]);
        assert_eq!(e.lineage(&[3, 5]), vec![0, 1, 2, 3, 4, 5]);
        let stale_hand = e.global_positions[5];
        // A new pose in the locals: the leg's lineage brought up to date, the arm not.
        e.local_translations[0] = DVec3::new(0.3, 0.9, -0.2);
        for (k, angle) in [(0, 0.3), (1, -0.5), (2, 0.8), (4, 0.4)] {
            e.local_rotations[k] = DQuat::from_rotation_x(angle) * DQuat::from_rotation_z(0.1);
        }
        let leg = e.lineage(&[1]);
        e.refresh_joints(&leg);
        let mut full = e.clone();
        full.refresh();
        for k in leg {
            assert!((e.global_positions[k] - full.global_positions[k]).length() < 1e-12);
            assert!((e.global_rotations[k] - full.global_rotations[k]).length() < 1e-12);
        }
        assert_eq!(e.global_positions[5], stale_hand);
    }
}

//! Body measurements: limb lengths in the rest offsets, which make thresholds and features
//! compare across bodies of any size and unit, and the percentile the body model's robust
//! statistics use.

use crate::body::roles::Roles;
use crate::motion::skeleton::Skeleton;

/// Length of the leg chain from hip to ankle in the rest offsets.
pub fn leg_length(skeleton: &Skeleton, roles: &Roles, side: usize) -> f64 {
    chain_length(skeleton, roles.legs[side].thigh, roles.legs[side].foot)
}

/// Length of the arm chain from shoulder to wrist in the rest offsets.
pub fn arm_length(skeleton: &Skeleton, roles: &Roles, side: usize) -> f64 {
    chain_length(skeleton, roles.arms[side].upper_arm, roles.arms[side].hand)
}

/// The line the hand joint `hand` points along, in its own frame, for a wrist's bend to be
/// read from (the body statistics' hand marker, the styled wrist's limit): towards the
/// hand's far end, its End Site or the mean of its children's offsets (the fingers'
/// bases), which turn with the hand's own frame whatever a rig's joint axes; for a hand
/// without one (most Bandai-Namco takes' hands end at the wrist, in an End Site of length
/// zero, a few neutral takes' 5 cm beyond it along the forearm), the line of the hand's own
/// offset from the elbow, the forearm's at rest. `None` for a hand at its elbow with no far
/// end.
pub fn hand_line(skeleton: &Skeleton, hand: usize) -> Option<glam::DVec3> {
    let far = skeleton.end_sites()[hand]
        .filter(|e| e.length() > 1e-9)
        .or_else(|| {
            let children: Vec<glam::DVec3> = skeleton
                .children(hand)
                .map(|c| skeleton.offsets()[c])
                .collect();
            let mean = children.iter().sum::<glam::DVec3>() / children.len().max(1) as f64;
            (mean.length() > 1e-9).then_some(mean)
        });
    far.or(Some(skeleton.offsets()[hand]))
        .and_then(|v| v.try_normalize())
}

/// Sum of the offsets from `top` (exclusive) down to `bottom` (inclusive).
fn chain_length(skeleton: &Skeleton, top: usize, bottom: usize) -> f64 {
    let mut total = 0.0;
    let mut at = bottom;
    while at != top {
        total += skeleton.offsets()[at].length();
        match skeleton.parents()[at] {
            Some(p) => at = p,
            None => break,
        }
    }
    total
}

/// Mean of both legs' [`leg_length`]: the length the body model normalises by.
pub fn mean_leg_length(skeleton: &Skeleton, roles: &Roles) -> f64 {
    0.5 * (leg_length(skeleton, roles, 0) + leg_length(skeleton, roles, 1))
}

/// The `q` quantile of `values` (sorting them), the nearest rank; 0 for none.
pub(crate) fn percentile(values: &mut [f64], q: f64) -> f64 {
    if values.is_empty() {
        return 0.0;
    }
    values.sort_by(f64::total_cmp);
    let k = ((values.len() - 1) as f64 * q).round() as usize;
    values[k]
}

//! Euler angles of BVH rotation channels ↔ quaternions.
//!
//! A joint's rotation channels are a list of distinct axes in file order; the rotation is the
//! product of the single-axis rotations in that order (see the crate conventions). Going back
//! from a quaternion has two solutions per angle triple, each defined up to whole turns; the
//! caller may pass the angles it would like to stay near (the previous frame, or the values the
//! file had), so that curves stay continuous and unedited values come back as they were read.

use std::f64::consts::{PI, TAU};
use std::fmt;
use std::str::FromStr;

use glam::{DQuat, DVec3};

/// Below this `|cos(middle angle)|` the first and last axes are treated as aligned
/// (gimbal lock): their split is taken from the hint instead of from noise.
const GIMBAL_EPSILON: f64 = 1e-9;

/// The unit vector of axis 0, 1 or 2.
fn unit(axis: usize) -> DVec3 {
    DVec3::AXES[axis]
}

/// The rotation by `angle` radians about axis `axis` (0 = X, 1 = Y, 2 = Z).
pub fn axis_rotation(axis: usize, angle: f64) -> DQuat {
    DQuat::from_axis_angle(unit(axis), angle)
}

/// The rotation of channels about `axes` (file order) by `angles` (radians).
///
/// # Panics
/// If an axis is above 2 or the slices differ in length.
pub fn quat_from_angles(axes: &[usize], angles: &[f64]) -> DQuat {
    assert_eq!(axes.len(), angles.len(), "one angle per axis");
    axes.iter()
        .zip(angles)
        .fold(DQuat::IDENTITY, |q, (&axis, &angle)| {
            q * axis_rotation(axis, angle)
        })
}

/// `x` moved by whole turns to lie within half a turn of `near`.
pub fn unwrap_near(x: f64, near: f64) -> f64 {
    x + TAU * ((near - x) / TAU).round()
}

/// The angle of `q` about `axis`, assuming `q` is (close to) a rotation about that axis alone.
fn single_axis_angle(q: DQuat, axis: usize) -> f64 {
    let v = [q.x, q.y, q.z][axis];
    2.0 * v.atan2(q.w)
}

/// Decomposes `q` as `R_i(a) R_j(b) R_k(c)` for distinct axes `[i, j, k]`, returning both
/// solutions, the first with `b` in `[-π/2, π/2]`. `near_a` settles the first angle at
/// gimbal lock.
fn decompose(q: DQuat, [i, j, k]: [usize; 3], near_a: f64) -> [[f64; 3]; 2] {
    let m = glam::DMat3::from_quat(q.normalize());
    let at = |r: usize, c: usize| m.col(c)[r];
    // +1 for the cyclic orders (XYZ, YZX, ZXY), -1 for the others.
    let e = if j == (i + 1) % 3 { 1.0 } else { -1.0 };
    let cos_b = at(i, i).hypot(at(i, j));
    // atan2 rather than asin: asin loses half the digits as the middle angle nears ±90°.
    let b = (e * at(i, k)).atan2(cos_b);
    let (a, c) = if cos_b > GIMBAL_EPSILON {
        (
            (-e * at(j, k)).atan2(at(k, k)),
            (-e * at(i, j)).atan2(at(i, i)),
        )
    } else {
        let a = near_a;
        let rest = axis_rotation(j, b).inverse() * axis_rotation(i, a).inverse() * q;
        (a, single_axis_angle(rest, k))
    };
    [[a, b, c], [a + PI, PI - b, c + PI]]
}

fn distance2(x: &[f64; 3], y: &[f64; 3]) -> f64 {
    x.iter().zip(y).map(|(a, b)| (a - b) * (a - b)).sum()
}

/// The angles (radians) of channels about `axes` (file order) that make up `q`.
///
/// With `near`, of the two solutions the one closest to `near` is returned, each angle moved
/// by whole turns to lie within half a turn of it: re-writing angles that were read gives them
/// back. Without, angles lie in `(-π, π]` and the middle one of three in `[-π/2, π/2]`.
/// A rotation that the axes cannot express (two axes, or one) loses its other components.
///
/// # Panics
/// If `axes` has more than three entries, repeats one, names one above 2, or `near` has a
/// length other than `axes.len()`.
pub fn angles_from_quat(q: DQuat, axes: &[usize], near: Option<&[f64]>) -> Vec<f64> {
    if let Some(near) = near {
        assert_eq!(near.len(), axes.len(), "one hint per axis");
    }
    let hint = |n: usize| near.map_or(0.0, |h| h[n]);
    match *axes {
        [] => Vec::new(),
        [i] => {
            let a = single_axis_angle(q, i);
            vec![unwrap_near(a, near.map_or(0.0, |h| h[0]))]
        }
        [i, j] => {
            let k = 3 - i - j;
            let [first, second] = decompose(q, [i, j, k], hint(0));
            // The missing third axis carries nothing in a rotation these axes can express;
            // keep the solution in which it is (nearly) zero.
            let pick = if unwrap_near(first[2], 0.0).abs() <= unwrap_near(second[2], 0.0).abs() {
                first
            } else {
                second
            };
            let mut out = vec![pick[0], pick[1]];
            if let Some(h) = near {
                out[0] = unwrap_near(out[0], h[0]);
                out[1] = unwrap_near(out[1], h[1]);
            } else {
                out[0] = unwrap_near(out[0], 0.0);
                out[1] = unwrap_near(out[1], 0.0);
            }
            out
        }
        [i, j, k] => {
            assert!(i != j && j != k && i != k, "rotation axes must be distinct");
            let solutions = decompose(q, [i, j, k], hint(0));
            let chosen = match near {
                None => solutions[0],
                Some(h) => {
                    let h = [h[0], h[1], h[2]];
                    let unwrapped = solutions.map(|s| {
                        [
                            unwrap_near(s[0], h[0]),
                            unwrap_near(s[1], h[1]),
                            unwrap_near(s[2], h[2]),
                        ]
                    });
                    if distance2(&unwrapped[0], &h) <= distance2(&unwrapped[1], &h) {
                        unwrapped[0]
                    } else {
                        unwrapped[1]
                    }
                }
            };
            chosen.to_vec()
        }
        _ => panic!("at most three rotation axes, got {}", axes.len()),
    }
}

/// The order of three rotation channels, as written in file order (`ZXY` = `Zrotation
/// Xrotation Yrotation`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct RotationOrder([usize; 3]);

impl RotationOrder {
    pub const XYZ: RotationOrder = RotationOrder([0, 1, 2]);
    pub const XZY: RotationOrder = RotationOrder([0, 2, 1]);
    pub const YXZ: RotationOrder = RotationOrder([1, 0, 2]);
    pub const YZX: RotationOrder = RotationOrder([1, 2, 0]);
    pub const ZXY: RotationOrder = RotationOrder([2, 0, 1]);
    pub const ZYX: RotationOrder = RotationOrder([2, 1, 0]);

    /// The axes in file order.
    pub fn axes(self) -> [usize; 3] {
        self.0
    }
}

impl fmt::Display for RotationOrder {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for &a in &self.0 {
            f.write_str(["X", "Y", "Z"][a])?;
        }
        Ok(())
    }
}

impl FromStr for RotationOrder {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let axes: Vec<usize> = s
            .chars()
            .map(|c| match c.to_ascii_uppercase() {
                'X' => Some(0),
                'Y' => Some(1),
                'Z' => Some(2),
                _ => None,
            })
            .collect::<Option<_>>()
            .ok_or_else(|| format!("'{s}': a rotation order is three of X, Y, Z, e.g. ZXY"))?;
        match axes[..] {
            [i, j, k] if i != j && j != k && i != k => Ok(RotationOrder([i, j, k])),
            _ => Err(format!(
                "'{s}': a rotation order names X, Y and Z once each, e.g. ZXY"
            )),
        }
    }
}

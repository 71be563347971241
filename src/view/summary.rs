//! Descriptive numbers about a motion: what `styledb info` prints.

use glam::DVec3;
use serde::Serialize;

use crate::motion::kinematics::{ClipPoses, end_site_positions, forward_clip};
use crate::motion::skeleton::{Clip, Skeleton};

/// At most this many frames are looked at to detect the up axis and height.
const SAMPLE_FRAMES: usize = 240;

#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct JointInfo {
    pub name: String,
    pub parent: Option<String>,
    /// Channel names in file order.
    pub channels: Vec<String>,
    pub offset: [f64; 3],
    /// Length of the rest offset from the parent; 0 for a root.
    pub bone_length: f64,
    pub end_site: Option<[f64; 3]>,
}

#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct BoundingBox {
    pub min: [f64; 3],
    pub max: [f64; 3],
}

/// Which way is up, as far as the motion tells.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct UpAxis {
    /// `+Y`, `-Z`, …
    pub axis: String,
    /// How it was found: `head above feet` (from joint names) or `pose extent` (the body's
    /// longest dimension, signed by where most joints are).
    pub method: String,
    /// False when the evidence was weak (for example a T-pose seen without joint names).
    pub confident: bool,
}

#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Summary {
    pub joints: Vec<JointInfo>,
    pub channels: usize,
    pub frames: usize,
    /// Seconds per frame, as written in the file.
    pub frame_time: f64,
    /// Frames per second that the frame time stands for (`0.0333333` s → 30).
    pub fps: f64,
    /// Seconds from the first frame to the last.
    pub duration: f64,
    /// Of every joint over every frame; `None` for a clip with no frames.
    pub bounding_box: Option<BoundingBox>,
    pub up_axis: Option<UpAxis>,
    /// Mean standing extent of the body along the up axis, in file units.
    pub height: Option<f64>,
    pub units_guess: String,
}

/// The joints that make up the body: all but a chain of single-child roots above it (the
/// Bandai `joint_Root`, which stays at the origin while the body walks away).
fn body_joints(skeleton: &Skeleton) -> Vec<usize> {
    let mut skip = vec![false; skeleton.joint_count()];
    for j in 0..skeleton.joint_count() {
        let chain_top = skeleton.parents()[j].is_none_or(|p| skip[p]);
        if chain_top && skeleton.children(j).count() == 1 {
            skip[j] = true;
        }
    }
    let body: Vec<usize> = (0..skeleton.joint_count()).filter(|&j| !skip[j]).collect();
    if body.is_empty() {
        (0..skeleton.joint_count()).collect()
    } else {
        body
    }
}

fn sampled_frames(frames: usize) -> Vec<usize> {
    if frames <= SAMPLE_FRAMES {
        (0..frames).collect()
    } else {
        (0..SAMPLE_FRAMES)
            .map(|k| k * (frames - 1) / (SAMPLE_FRAMES - 1))
            .collect()
    }
}

fn name_has(name: &str, words: &[&str]) -> bool {
    let lower = name.to_ascii_lowercase();
    words.iter().any(|w| lower.contains(w))
}

/// The points of one frame that outline the body: body joints and End Sites.
fn body_points(skeleton: &Skeleton, poses: &ClipPoses, frame: usize, body: &[usize]) -> Vec<DVec3> {
    let gp = poses.global_positions(frame);
    let gr = poses.global_rotations(frame);
    let mut points: Vec<DVec3> = body.iter().map(|&j| gp[j]).collect();
    points.extend(
        end_site_positions(skeleton, gp, gr)
            .into_iter()
            .filter(|(j, _)| body.contains(j))
            .map(|(_, p)| p),
    );
    points
}

fn detect_up(skeleton: &Skeleton, poses: &ClipPoses, frames: &[usize]) -> Option<UpAxis> {
    if frames.is_empty() {
        return None;
    }
    let names = skeleton.names();
    let head: Vec<usize> = (0..names.len())
        .filter(|&j| name_has(&names[j], &["head"]))
        .collect();
    let feet: Vec<usize> = (0..names.len())
        .filter(|&j| name_has(&names[j], &["foot", "toe", "ankle"]))
        .collect();
    let signed_axis = |v: DVec3| {
        let a = v.abs();
        let axis = if a.x >= a.y && a.x >= a.z {
            0
        } else if a.y >= a.z {
            1
        } else {
            2
        };
        let sign = if v[axis] >= 0.0 { "+" } else { "-" };
        let rest: f64 = (0..3)
            .filter(|&k| k != axis)
            .map(|k| a[k])
            .fold(0.0, f64::max);
        (format!("{sign}{}", ["X", "Y", "Z"][axis]), a[axis], rest)
    };
    if !head.is_empty() && !feet.is_empty() {
        let mut sum = DVec3::ZERO;
        for &f in frames {
            let gp = poses.global_positions(f);
            let h = head.iter().map(|&j| gp[j]).sum::<DVec3>() / head.len() as f64;
            let ft = feet.iter().map(|&j| gp[j]).sum::<DVec3>() / feet.len() as f64;
            sum += h - ft;
        }
        let (axis, main, rest) = signed_axis(sum);
        if main > 0.0 {
            return Some(UpAxis {
                axis,
                method: "head above feet".into(),
                confident: main > 2.0 * rest,
            });
        }
    }
    let body = body_joints(skeleton);
    let mut extent = DVec3::ZERO;
    let mut skew = DVec3::ZERO;
    for &f in frames {
        let points = body_points(skeleton, poses, f, &body);
        let (lo, hi) = bounds(points.iter().copied());
        let centroid = points.iter().sum::<DVec3>() / points.len() as f64;
        extent += hi - lo;
        skew += centroid - (lo + hi) * 0.5;
    }
    let a = extent;
    let axis = if a.x >= a.y && a.x >= a.z {
        0
    } else if a.y >= a.z {
        1
    } else {
        2
    };
    let second = (0..3)
        .filter(|&k| k != axis)
        .map(|k| a[k])
        .fold(0.0, f64::max);
    let sign = if skew[axis] >= 0.0 { "+" } else { "-" };
    Some(UpAxis {
        axis: format!("{sign}{}", ["X", "Y", "Z"][axis]),
        method: "pose extent".into(),
        confident: a[axis] > 1.3 * second,
    })
}

fn bounds(points: impl Iterator<Item = DVec3>) -> (DVec3, DVec3) {
    points.fold(
        (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
        |(lo, hi), p| (lo.min(p), hi.max(p)),
    )
}

/// A guess at the file's length unit from the body's height, which is all a BVH file says.
pub fn guess_units(height: f64) -> String {
    match height {
        h if (1.2..=2.4).contains(&h) => "metres (height ≈ human in m)".into(),
        h if (12.0..20.0).contains(&h) => "decimetres, or a scaled rig".into(),
        h if (20.0..=40.0).contains(&h) => {
            "CMU units (1/0.45 inch ≈ 5.6 cm; height ≈ human in those)".into()
        }
        h if (45.0..=95.0).contains(&h) => "inches (height ≈ human in inches)".into(),
        h if (110.0..=240.0).contains(&h) => "centimetres (height ≈ human in cm)".into(),
        h if (1100.0..=2400.0).contains(&h) => "millimetres (height ≈ human in mm)".into(),
        h => format!("unknown (body height {h:.3} units)"),
    }
}

/// Summarises a motion.
pub fn summarize(skeleton: &Skeleton, clip: &Clip) -> Summary {
    let names = skeleton.names();
    let joints = (0..skeleton.joint_count())
        .map(|j| JointInfo {
            name: names[j].clone(),
            parent: skeleton.parents()[j].map(|p| names[p].clone()),
            channels: skeleton
                .channels(j)
                .iter()
                .map(|c| c.as_str().to_string())
                .collect(),
            offset: skeleton.offsets()[j].to_array(),
            bone_length: skeleton.bone_length(j),
            end_site: skeleton.end_sites()[j].map(|e| e.to_array()),
        })
        .collect();
    let poses = forward_clip(skeleton, clip);
    let frames = clip.frame_count();
    let bounding_box = (frames > 0).then(|| {
        let (lo, hi) = bounds(poses.all_global_positions().iter().copied());
        BoundingBox {
            min: lo.to_array(),
            max: hi.to_array(),
        }
    });
    let sample = sampled_frames(frames);
    let up_axis = detect_up(skeleton, &poses, &sample);
    let height = up_axis.as_ref().map(|up| {
        let axis = match &up.axis[1..] {
            "X" => 0,
            "Y" => 1,
            _ => 2,
        };
        let body = body_joints(skeleton);
        let total: f64 = sample
            .iter()
            .map(|&f| {
                let (lo, hi) = bounds(body_points(skeleton, &poses, f, &body).into_iter());
                hi[axis] - lo[axis]
            })
            .sum();
        total / sample.len() as f64
    });
    Summary {
        joints,
        channels: skeleton.channel_count(),
        frames,
        frame_time: clip.frame_time(),
        fps: 1.0 / crate::motion::edit::nominal_frame_time(clip.frame_time()),
        duration: clip.duration(),
        bounding_box,
        up_axis,
        height,
        units_guess: height.map_or_else(|| "unknown (no frames)".into(), guess_units),
    }
}

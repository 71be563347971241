//! Cross-effector use of features (`style::remap`) and mirrored clips (`motion::mirror`):
//! properties of the geometry, and known answers on the generated punches and kicks.

mod common;

use common::{assert_close, fails, ok, output_analysis, sample, styledb};
use glam::{DMat3, DVec3};
use ndarray::Array2;
use proptest::prelude::*;
use styledb::apply::{ApplyOptions, Styled};
use styledb::body::analysis::AnalysedMotion;
use styledb::descriptors::Descriptors;
use styledb::evaluate::{distance, signature};
use styledb::features::{Analysis, MotionInfo, RESOLUTION, StyleFeatures};
use styledb::kinematics::forward_clip;
use styledb::motion::mirror::{Mirror, MirrorError, Plane};
use styledb::posture::{Field, Mover, POSTURE_LEN};
use styledb::style::remap::{RemapError, mirrored, remapped, remapped_mover};
use styledb::style::statistics::Statistics;
use styledb::synth::{self, KickKind, PunchKind, Side};
use styledb::{Clip, Skeleton};

fn prepare(path: &std::path::Path) -> AnalysedMotion {
    let m = styledb::read_motion(path).unwrap_or_else(|e| panic!("{e}"));
    AnalysedMotion::automatic(&path.display().to_string(), m.skeleton, &m.clip).unwrap()
}

fn analysed(name: &str, skeleton: &Skeleton, clip: &Clip) -> AnalysedMotion {
    AnalysedMotion::automatic(name, skeleton.clone(), clip).unwrap()
}

fn features(base: &str, reference: &str) -> StyleFeatures {
    prepare(&sample(base))
        .features_to(&prepare(&sample(reference)))
        .unwrap()
}

fn styled(f: &StyleFeatures, input: &AnalysedMotion) -> Styled {
    input.styled(f, ApplyOptions::default()).unwrap()
}

/// The posture distance (`evaluate::distance`, keytime-aligned) of a motion to a truth.
fn to_truth(a: &Analysis, truth: &AnalysedMotion) -> f64 {
    distance(
        &signature(a, &a.keys),
        &signature(&truth.analysis, truth.keys()),
    )
}

fn hip_mirror(skeleton: &Skeleton) -> Mirror {
    let (l, r) = (
        skeleton.find("LeftUpLeg").unwrap(),
        skeleton.find("RightUpLeg").unwrap(),
    );
    Mirror::of(skeleton, l, r).unwrap()
}

/// The worst distance between `b`'s joints and `a`'s mirrored counterparts (across `a`'s own
/// plane), over the frames both have.
fn worst_mirror_error(skeleton: &Skeleton, mirror: &Mirror, a: &Clip, b: &Clip) -> f64 {
    let plane = mirror.plane(&forward_clip(skeleton, a));
    worst_mirror_error_in(skeleton, plane, mirror, a, b, 0..=usize::MAX)
}

/// As [`worst_mirror_error`] across `plane`, over the frames `range` only.
fn worst_mirror_error_in(
    skeleton: &Skeleton,
    plane: Plane,
    mirror: &Mirror,
    a: &Clip,
    b: &Clip,
    range: std::ops::RangeInclusive<usize>,
) -> f64 {
    let (pa, pb) = (forward_clip(skeleton, a), forward_clip(skeleton, b));
    let mut worst: f64 = 0.0;
    let frames = a.frame_count().min(b.frame_count());
    for f in range.take_while(|&f| f < frames) {
        for (j, &k) in mirror.counterparts.iter().enumerate() {
            let want = plane.reflect(pa.global_positions(f)[k]);
            worst = worst.max((pb.global_positions(f)[j] - want).length());
        }
    }
    worst
}

// ----- mirrored clips ------------------------------------------------------------------------

#[test]
fn the_humanoid_pairs_left_with_right_across_the_hip_plane() {
    let s = synth::humanoid();
    let m = hip_mirror(&s);
    let plane = m.plane(&forward_clip(
        &s,
        &synth::punch(&s, PunchKind::Straight, 30.0),
    ));
    assert!(
        (plane.normal - DVec3::X).length() < 1e-12,
        "{}",
        plane.normal
    );
    let name = |j: usize| s.names()[j].clone();
    for (j, &k) in m.counterparts.iter().enumerate() {
        let expected = name(j)
            .replace("Left", "\u{0}")
            .replace("Right", "Left")
            .replace('\u{0}', "Right");
        assert_eq!(name(k), expected, "counterpart of {}", name(j));
    }
}

#[test]
fn the_mirrored_right_punch_is_the_generated_left_punch() {
    let s = synth::humanoid();
    let m = hip_mirror(&s);
    for kind in [PunchKind::Straight, PunchKind::Strong, PunchKind::Uppercut] {
        let right = synth::punch(&s, kind, 30.0);
        let left = synth::punch_with(&s, kind, Side::Left, 30.0);
        let worst = worst_mirror_error(&s, &m, &right, &left);
        println!("{kind:?}: generated left punch vs mirrored right, worst {worst:.2e} cm");
        assert!(worst < 1e-9, "{kind:?}: {worst}");
        // And the mirror's own clip is that punch too, rotations included.
        assert_eq!(right.frame_count(), left.frame_count());
        let mirrored = m.clip(&s, &right);
        for (a, b) in mirrored
            .all_local_rotations()
            .iter()
            .zip(left.all_local_rotations())
        {
            assert!(a.dot(*b).abs() > 1.0 - 1e-12, "{a} vs {b}");
        }
    }
}

#[test]
fn mirroring_a_clip_twice_gives_it_back_and_once_mirrors_every_joint() {
    let s = synth::humanoid();
    let m = hip_mirror(&s);
    let clips = [
        synth::gait(&s, &synth::GaitStyle::happy_walk(), 1.5, 30.0),
        synth::kick(&s, KickKind::Strong, Side::Right, 30.0),
    ];
    for clip in &clips {
        let once = m.clip(&s, clip);
        assert!(worst_mirror_error(&s, &m, clip, &once) < 1e-9);
        let twice = m.clip(&s, &once);
        for (a, b) in twice
            .all_local_translations()
            .iter()
            .zip(clip.all_local_translations())
        {
            assert!((*a - *b).length() < 1e-12);
        }
        for (a, b) in twice
            .all_local_rotations()
            .iter()
            .zip(clip.all_local_rotations())
        {
            assert!(a.dot(*b).abs() > 1.0 - 1e-12);
        }
    }
}

#[test]
fn a_skeleton_that_is_not_symmetric_does_not_mirror() {
    let s = synth::humanoid();
    let (l, r) = (s.find("LeftUpLeg").unwrap(), s.find("RightUpLeg").unwrap());
    assert!(matches!(
        Mirror::of(&s, l, l),
        Err(MirrorError::NoPlane { .. })
    ));
    assert_eq!(Mirror::of(&s, l, 99), Err(MirrorError::NoJoint(99)));
    // A left forearm a third longer than the right has no mirror image.
    let mut specs = s.to_joint_specs();
    let forearm = s.find("LeftForeArm").unwrap();
    specs[forearm + 1].offset *= 1.33;
    let lopsided = Skeleton::new(specs).unwrap();
    let e = Mirror::of(&lopsided, l, r).unwrap_err();
    assert!(e.to_string().contains("LeftHand"), "{e}");
    // A clip of another skeleton is not misread.
    let m = hip_mirror(&s);
    let tiny = Clip::new(0.1, 2, vec![DVec3::ZERO; 2], vec![glam::DQuat::IDENTITY; 2]).unwrap();
    assert_eq!(m.clip(&s, &tiny), tiny);
}

// ----- mirrored and remapped features: properties ------------------------------------------------

fn info(cyclic: bool, keytimes: Vec<usize>) -> MotionInfo {
    let segment_seconds = keytimes
        .windows(2)
        .map(|w| (w[1] - w[0]) as f64 / 30.0)
        .collect();
    MotionInfo {
        name: "x".into(),
        keytimes,
        frame_time: 1.0 / 30.0,
        frames: 100,
        cyclic,
        leg_length: 90.0,
        arm_length: 55.0,
        segment_seconds,
    }
}

/// Random features: an action of five keys, or a gait cycle of three whose last key delta is
/// its first (as extraction makes it).
fn any_features() -> impl Strategy<Value = StyleFeatures> {
    let numbers = || prop::collection::vec(-1.0..1.0f64, POSTURE_LEN);
    (
        any::<bool>(),
        prop::collection::vec(numbers(), 5),
        prop::collection::vec(-1.0..1.0f64, 4 * RESOLUTION * POSTURE_LEN),
        prop::collection::vec(0.5..2.0f64, 4),
        prop::collection::vec(numbers(), 4),
        (
            0..5usize,
            prop::collection::vec(0.0..1.0f64, 5),
            -1.0..1.0f64,
        ),
    )
        .prop_map(
            |(cyclic, keys, trajectories, ratios, stats, (effector, activity, sideways))| {
                let segments = if cyclic { 2 } else { 4 };
                let mut key_deltas: Vec<Vec<f64>> = keys[..segments + 1].to_vec();
                if cyclic {
                    key_deltas[2] = key_deltas[0].clone();
                }
                let trajectory_deltas = (0..segments)
                    .map(|i| {
                        let chunk = RESOLUTION * POSTURE_LEN;
                        Array2::from_shape_vec(
                            (RESOLUTION, POSTURE_LEN),
                            trajectories[i * chunk..(i + 1) * chunk].to_vec(),
                        )
                        .unwrap()
                    })
                    .collect();
                let warp: Vec<f64> = (0..RESOLUTION)
                    .map(|k| (k as f64 / (RESOLUTION - 1) as f64).powi(2))
                    .collect();
                let keytimes = if cyclic {
                    vec![3, 18, 36]
                } else {
                    vec![0, 15, 28, 40, 54]
                };
                let spread = |v: &Vec<f64>| v.iter().map(|x| x.abs()).collect();
                StyleFeatures {
                    resolution: RESOLUTION,
                    key_deltas,
                    time_warps: (0..segments)
                        .map(|i| warp.iter().map(|w| w.powf(1.0 + i as f64 * 0.3)).collect())
                        .collect(),
                    duration_ratios: ratios[..segments].to_vec(),
                    trajectory_deltas,
                    base: info(cyclic, keytimes.clone()),
                    reference: info(cyclic, keytimes),
                    statistics: Some((
                        Statistics {
                            mean: stats[0].clone(),
                            spread: spread(&stats[1]),
                        },
                        Statistics {
                            mean: stats[2].clone(),
                            spread: spread(&stats[3]),
                        },
                    )),
                    rest: None,
                    base_descriptors: Some(Descriptors {
                        cyclic,
                        primary_effector: Some(effector),
                        activity: std::array::from_fn(|m| activity[m]),
                        direction: [sideways, (1.0 - sideways * sideways).sqrt()],
                        speed: 1.0,
                        action: None,
                    }),
                    // Sides told apart, so that a mirror that forgot to swap them shows.
                    wrists: Some(styledb::features::WristBends {
                        base: [0.3, 0.5],
                        reference: [0.4, 0.9],
                    }),
                }
            },
        )
}

const EFFECTORS: [Mover; 4] = [
    Mover::LeftHand,
    Mover::RightHand,
    Mover::LeftFoot,
    Mover::RightFoot,
];

fn is_effector_orientation(field: Field) -> bool {
    matches!(
        field,
        Field::LeftHandOrientation
            | Field::RightHandOrientation
            | Field::LeftFootOrientation
            | Field::RightFootOrientation
    )
}

/// The posture numbers of `v` with what an exchange of arms and legs does not carry zeroed:
/// the hand and foot orientations, the elbows and the shoulders (the posture has no knees
/// and no hips over a pelvic girdle).
fn without_effector_orientations(v: &[f64]) -> Vec<f64> {
    let mut out = v.to_vec();
    for f in Field::ALL.into_iter().filter(|&f| {
        is_effector_orientation(f)
            || f.is_shoulder()
            || matches!(f, Field::LeftElbowPosition | Field::RightElbowPosition)
    }) {
        out[f.range()].fill(0.0);
    }
    out
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 64,
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    #[test]
    fn mirroring_features_twice_gives_them_back(f in any_features()) {
        let once = mirrored(&f);
        prop_assert_ne!(&once, &f);
        prop_assert_eq!(mirrored(&once), f);
    }

    #[test]
    fn remapping_there_and_back_is_the_identity_but_for_orientations(
        f in any_features(),
        from in 0..4usize,
        to in 0..4usize,
    ) {
        let (from, to) = (EFFECTORS[from], EFFECTORS[to]);
        let there = remapped(&f, from, to).unwrap();
        let back = remapped(&there, to, from).unwrap();
        let limbs_exchanged = remapped_mover(from, from, to).unwrap() == to
            && matches!(from, Mover::LeftHand | Mover::RightHand)
                != matches!(to, Mover::LeftHand | Mover::RightHand);
        if !limbs_exchanged {
            prop_assert_eq!(&back, &f);
        } else {
            for (a, b) in back.key_deltas.iter().zip(&f.key_deltas) {
                prop_assert_eq!(a, &without_effector_orientations(b));
            }
            for (a, b) in back.trajectory_deltas.iter().zip(&f.trajectory_deltas) {
                for (ra, rb) in a.rows().into_iter().zip(b.rows()) {
                    prop_assert_eq!(ra.to_vec(), without_effector_orientations(&rb.to_vec()));
                }
            }
            prop_assert_eq!(&back.time_warps, &f.time_warps);
            prop_assert_eq!(&back.base, &f.base);
            prop_assert_eq!(&back.base_descriptors, &f.base_descriptors);
        }
        // The base is described as it would have been, acted that way round: what moved
        // `from` moves `to`, and a mirror turns its travel the other way sideways.
        let (had, got) = (f.base_descriptors.as_ref().unwrap(), there.base_descriptors.as_ref().unwrap());
        prop_assert_eq!(got.activity[to.index()], had.activity[from.index()]);
        let mirror = (from == Mover::LeftHand || from == Mover::LeftFoot)
            != (to == Mover::LeftHand || to == Mover::LeftFoot);
        let sideways = if mirror { -had.direction[0] } else { had.direction[0] };
        prop_assert_eq!(got.direction, [sideways, had.direction[1]]);
        let primary = had.primary_effector.and_then(Mover::from_index).unwrap();
        prop_assert_eq!(
            got.primary_effector,
            Some(remapped_mover(primary, from, to).unwrap().index())
        );
        // The remapped set drives `to` with what `from` did.
        let (fp, tp) = (from.field(), to.field());
        let got = &there.key_deltas[1][tp.range()];
        let had = &f.key_deltas[1][fp.range()];
        let lateral = if remapped_mover(Mover::LeftHand, from, to).unwrap()
            == Mover::RightHand
            || remapped_mover(Mover::LeftHand, from, to).unwrap() == Mover::RightFoot
        {
            -1.0
        } else {
            1.0
        };
        // With a gait's mirror the keys also move round the cycle; the action's do not.
        if !f.base.cyclic || lateral > 0.0 {
            prop_assert_eq!(got[0], lateral * had[0]);
            prop_assert_eq!(&got[1..], &had[1..]);
        }
    }
}

#[test]
fn the_trunk_is_not_remapped() {
    let f = features("punch_straight.bvh", "punch_strong.bvh");
    let e = remapped(&f, Mover::Trunk, Mover::LeftFoot).unwrap_err();
    assert!(matches!(e, RemapError::Trunk { .. }), "{e}");
    assert_eq!(remapped(&f, Mover::RightHand, Mover::RightHand).unwrap(), f);
}

// ----- on generated motions ------------------------------------------------------------------

#[test]
fn a_mirrored_style_on_a_mirrored_input_is_the_mirrored_output() {
    let s = synth::humanoid();
    let m = hip_mirror(&s);
    let f = features("punch_straight.bvh", "punch_strong.bvh");
    let inputs = [
        ("uppercut", synth::punch(&s, PunchKind::Uppercut, 30.0)),
        ("kick", synth::kick(&s, KickKind::Front, Side::Right, 30.0)),
    ];
    for (name, clip) in inputs {
        let input = analysed(name, &s, &clip);
        let mirror_input = analysed(name, &s, &m.clip(&s, &clip));
        assert_eq!(input.keys(), mirror_input.keys(), "{name}");
        let out = styled(&f, &input);
        let mirror_out = styled(&mirrored(&f), &mirror_input);
        assert_eq!(out.clip.frame_count(), mirror_out.clip.frame_count());
        // Across the plane the input was mirrored in, not one the style may have moved.
        let plane = m.plane(&forward_clip(&s, &clip));
        let all = 0..=usize::MAX;
        let worst = worst_mirror_error_in(&s, plane, &m, &out.clip, &mirror_out.clip, all.clone());
        println!("{name}: mirrored output vs output of the mirrored, worst {worst:.2e} cm");
        assert!(worst < 1e-6, "{name}: {worst}");
        // Not trivially: the unmirrored style on the mirrored input is something else.
        let wrong = styled(&f, &mirror_input);
        assert!(worst_mirror_error_in(&s, plane, &m, &out.clip, &wrong.clip, all) > 1.0);
    }
}

#[test]
fn mirroring_a_symmetric_gait_style_hardly_changes_it_and_moves_its_keys_round_the_cycle() {
    // The generated gaits are symmetric: a mirrored walk is the walk half a cycle on, so
    // the mirrored features of a walk pair are the features themselves, nearly.
    let f = features("walk_neutral.bvh", "walk_happy.bvh");
    let g = mirrored(&f);
    let gap = |a: &[f64], b: &[f64]| {
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y).powi(2))
            .sum::<f64>()
            .sqrt()
    };
    let size: f64 = f
        .key_deltas
        .iter()
        .map(|k| gap(k, &[0.0; POSTURE_LEN]))
        .sum();
    let mirrored_gap: f64 = f
        .key_deltas
        .iter()
        .zip(&g.key_deltas)
        .map(|(a, b)| gap(a, b))
        .sum();
    // Without moving the keys round, the left strike's delta would be compared with the
    // mirrored left strike's, which is a right strike's.
    let unrotated: f64 = f
        .key_deltas
        .iter()
        .zip([&g.key_deltas[1], &g.key_deltas[0], &g.key_deltas[1]])
        .map(|(a, b)| gap(a, b))
        .sum();
    println!(
        "key deltas: size {size:.3}, mirrored gap {mirrored_gap:.3}, unrotated {unrotated:.3}"
    );
    assert!(mirrored_gap < 0.25 * size, "{mirrored_gap} vs {size}");
    assert!(
        unrotated > 2.0 * mirrored_gap,
        "{unrotated} vs {mirrored_gap}"
    );
    assert_close(
        g.duration_ratios[0],
        f.duration_ratios[1],
        1e-12,
        "ratios swap",
    );
}

#[test]
fn a_right_hand_style_mirrored_onto_the_left_punch_gives_the_strong_left_punch() {
    let f = features("punch_straight.bvh", "punch_strong.bvh");
    let (right, right_truth) = (
        prepare(&sample("punch_straight.bvh")),
        prepare(&sample("punch_strong.bvh")),
    );
    let (left, left_truth) = (
        prepare(&sample("punch_left_straight.bvh")),
        prepare(&sample("punch_left_strong.bvh")),
    );
    assert_eq!(left.primary_mover, Some(Mover::LeftHand));
    let same_side = to_truth(&output_analysis(&right, &styled(&f, &right)), &right_truth);
    let mirrored_out = to_truth(
        &output_analysis(&left, &styled(&mirrored(&f), &left)),
        &left_truth,
    );
    let unmirrored = to_truth(&output_analysis(&left, &styled(&f, &left)), &left_truth);
    let untouched = to_truth(&left.analysis, &left_truth);
    println!(
        "distance to the strong left punch: input {untouched:.4}, right style as it is \
         {unmirrored:.4}, mirrored {mirrored_out:.4} (right on right: {same_side:.4})"
    );
    assert_close(mirrored_out, same_side, 1e-6, "the mirror is exact");
    assert!(
        mirrored_out < 0.5 * untouched,
        "{mirrored_out} vs {untouched}"
    );
    assert!(
        mirrored_out < 0.5 * unmirrored,
        "{mirrored_out} vs {unmirrored}"
    );
}

/// The kicking foot's position at each keytime in the pelvis frame, in leg lengths.
fn foot_at_keys(a: &Analysis) -> Vec<DVec3> {
    a.keys
        .iter()
        .map(|&k| a.track.postures[k].get(Field::RightFootPosition))
        .collect()
}

#[test]
fn a_punch_style_remapped_onto_a_kick_changes_the_kick_the_way_it_changed_the_punch() {
    let f = features("punch_straight.bvh", "punch_strong.bvh");
    let kick = prepare(&sample("kick_front.bvh"));
    let strong_kick = prepare(&sample("kick_strong.bvh"));
    assert_eq!(kick.primary_mover, Some(Mover::RightFoot));
    let onto = remapped(&f, Mover::RightHand, Mover::RightFoot).unwrap();
    let out = output_analysis(&kick, &styled(&onto, &kick));
    let (before, after, truth) = (
        foot_at_keys(&kick.analysis),
        foot_at_keys(&out),
        foot_at_keys(&strong_kick.analysis),
    );
    // In the kick's own motion-direction frames the foot moves as the punch style moved the
    // hand in the punch's: the key deltas, limb-normalised, carried over.
    let frames = styledb::features::motion_frames(&kick.analysis.track, &kick.analysis.keys);
    for j in 1..4 {
        let m: DMat3 = frames[j.min(frames.len() - 1)][3];
        let moved = m.transpose() * (after[j] - before[j]);
        let wanted = DVec3::from_slice(&f.key_deltas[j][Field::RightHandPosition.range()]);
        println!("key {j}: foot moved {moved:.3} (motion frame), punch hand delta {wanted:.3}");
        // The same way, and by about as much: the IK and the ground take their share (the
        // retracting foot is lower, and nearer the ground, at the release).
        let cos = moved.dot(wanted) / (moved.length() * wanted.length()).max(1e-12);
        let ratio = moved.length() / wanted.length().max(1e-12);
        assert!(
            cos > 0.95 && (0.6..1.4).contains(&ratio),
            "key {j}: {moved} vs {wanted} (cos {cos:.3}, ratio {ratio:.2})"
        );
    }
    // And the same way the strong kick differs from the front kick: at the wind-up (onset)
    // the foot is lower and further back, at the peak higher.
    for (j, what) in [(1, "onset"), (2, "peak")] {
        let (styled, wanted) = (after[j] - before[j], truth[j] - before[j]);
        println!("{what}: remapped style moved the foot {styled:.3}, strong kick is {wanted:.3}");
        assert!(
            styled.dot(wanted) > 0.0,
            "{what}: {styled} against {wanted}"
        );
    }
    // Over the whole keyed range, the kicking foot comes nearer the strong kick's.
    let foot_gap = |a: &Analysis| {
        let (x, y) = (
            signature(a, &a.keys),
            signature(&strong_kick.analysis, strong_kick.keys()),
        );
        x.iter()
            .zip(&y)
            .map(|(p, q)| {
                (p.get(Field::RightFootPosition) - q.get(Field::RightFootPosition)).length_squared()
            })
            .sum::<f64>()
            / x.len() as f64
    };
    let (d_in, d_out) = (foot_gap(&kick.analysis), foot_gap(&out));
    println!("kicking foot to the strong kick's, mean square: input {d_in:.4}, styled {d_out:.4}");
    assert!(d_out < d_in, "{d_out} vs {d_in}");
}

#[test]
fn the_strongest_effector_of_a_punch_style_is_its_hand_and_of_a_kick_style_its_foot() {
    use styledb::style::remap::strongest_effector;
    let punch = features("punch_straight.bvh", "punch_strong.bvh");
    assert_eq!(strongest_effector(&punch), Some(Mover::RightHand));
    assert_eq!(strongest_effector(&mirrored(&punch)), Some(Mover::LeftHand));
    let kick = features("kick_front.bvh", "kick_strong.bvh");
    assert_eq!(strongest_effector(&kick), Some(Mover::RightFoot));
    // A style that moves no hand or foot names none.
    let mut still = punch.clone();
    still.key_deltas.iter_mut().for_each(|k| k.fill(0.0));
    still.trajectory_deltas.iter_mut().for_each(|q| q.fill(0.0));
    assert_eq!(strongest_effector(&still), None);
}

// ----- the command line ----------------------------------------------------------------------

#[test]
fn styledb_remap_writes_the_mirrored_and_the_remapped_features() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    ok(styledb(d)
        .arg("extract")
        .arg("--base")
        .arg(sample("punch_straight.bvh"))
        .arg("--reference")
        .arg(sample("punch_strong.bvh"))
        .args(["-o", "punch.sfeat", "-q"]));
    let punch = styledb::codec::read_file(d.join("punch.sfeat")).unwrap();
    let (out, _) = ok(styledb(d).args(["remap", "punch.sfeat", "--mirror", "-o", "left.sfeat"]));
    assert!(out.contains("right hand deltas (the most moved)"), "{out}");
    assert!(out.contains("onto the left hand"), "{out}");
    let left = styledb::codec::read_file(d.join("left.sfeat")).unwrap();
    assert_eq!(left, mirrored(&punch));
    let (json, _) = ok(styledb(d).args([
        "remap",
        "punch.sfeat",
        "--from",
        "right-hand",
        "--onto",
        "left-foot",
        "-o",
        "kick.sfeat",
        "--json",
    ]));
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(v["from"], "right hand");
    assert_eq!(v["from_guessed"], false);
    assert_eq!(v["to"], "left foot");
    let kick = styledb::codec::read_file(d.join("kick.sfeat")).unwrap();
    assert_eq!(
        kick,
        remapped(&punch, Mover::RightHand, Mover::LeftFoot).unwrap()
    );
    // The remapped set applies to the kick.
    ok(styledb(d)
        .args(["apply", "--feature", "kick.sfeat", "-q"])
        .arg(sample("kick_front.bvh"))
        .args(["-o", "kick.bvh"]));
    assert!(d.join("kick.bvh").is_file());
}

#[test]
fn styledb_remap_refuses_what_it_cannot_do_with_status_2() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let (_, err) = fails(styledb(d).args(["remap", "missing.sfeat", "--mirror", "-o", "x.sfeat"]));
    assert!(err.contains("missing.sfeat"), "{err}");
    std::fs::write(d.join("junk.sfeat"), b"not features").unwrap();
    let (_, err) = fails(styledb(d).args(["remap", "junk.sfeat", "--mirror", "-o", "x.sfeat"]));
    assert!(err.contains("junk.sfeat"), "{err}");
    let (_, err) = fails(styledb(d).args(["remap", "junk.sfeat", "-o", "x.sfeat"]));
    assert!(err.contains("--mirror"), "{err}");
    fails(styledb(d).args([
        "remap",
        "junk.sfeat",
        "--mirror",
        "--onto",
        "left-foot",
        "-o",
        "x.sfeat",
    ]));
    fails(styledb(d).args(["remap", "junk.sfeat", "--onto", "trunk", "-o", "x.sfeat"]));
    let (_, err) = fails(styledb(d).args(["remap", "junk.sfeat", "--mirror", "-o", "junk.sfeat"]));
    assert!(err.contains("that is an input"), "{err}");
    assert!(!d.join("x.sfeat").exists());
}

#[test]
fn a_mirrored_gait_style_on_a_mirrored_walk_is_the_mirrored_styled_walk() {
    // A mirrored walk's cycle starts at what was the right strike: the features' cycle moves
    // round with it, and every styled cycle is the mirror image of the styled walk's. (Before
    // the first strike and after the last, where the styling runs out of strikes to tile,
    // the two takes start from different feet and are not compared.)
    let s = synth::humanoid();
    let m = hip_mirror(&s);
    let f = features("walk_neutral.bvh", "walk_tired.bvh");
    let clip = synth::gait(&s, &synth::GaitStyle::sad_walk(), 3.0, 30.0);
    let input = analysed("sad", &s, &clip);
    let mirror_input = analysed("sad mirrored", &s, &m.clip(&s, &clip));
    assert_ne!(
        input.keys(),
        mirror_input.keys(),
        "the cycle starts at the other foot"
    );
    // The change alone mirrors exactly. The anchoring of the mean posture
    // (`ApplyOptions::anchor`) takes each input's mean over its own keyed cycles, which in
    // the mirrored take start half a cycle later: the same within a fraction of a millimetre.
    let unanchored = ApplyOptions {
        anchor: 0.0,
        ..ApplyOptions::default()
    };
    for (options, tolerance) in [(unanchored, 1e-6), (ApplyOptions::default(), 0.2)] {
        let out = input.styled(&f, options).unwrap();
        let mirror_out = mirror_input.styled(&mirrored(&f), options).unwrap();
        assert_eq!(out.keys, mirror_out.keys);
        // From just after the first tiled strike: at that frame itself the take before it ends.
        let cycles = out.keys[0] + 1..=*out.keys.last().unwrap();
        assert!(
            cycles.clone().count() > out.clip.frame_count() / 2,
            "{:?}",
            out.keys
        );
        let plane = m.plane(&forward_clip(&s, &clip));
        let worst =
            worst_mirror_error_in(&s, plane, &m, &out.clip, &mirror_out.clip, cycles.clone());
        let wrong = mirror_input.styled(&f, options).unwrap();
        let unmirrored =
            worst_mirror_error_in(&s, plane, &m, &out.clip, &wrong.clip, cycles.clone());
        println!(
            "walk, frames {cycles:?}, anchor {}: mirrored output vs output of the mirrored, \
             worst {worst:.2e} cm (the style as it is: {unmirrored:.2} cm)",
            options.anchor
        );
        assert!(worst < tolerance, "{worst}");
        assert!(unmirrored > 1.0, "{unmirrored}");
    }
}

#[test]
fn real_capture_rigs_mirror_across_the_plane_their_hips_give() {
    let Some(dir) =
        common::shared_data("real_capture_rigs_mirror_across_the_plane_their_hips_give")
    else {
        return;
    };
    for file in [
        "bandai-namco-1/dataset-1_punch_normal_001.bvh",
        "xia/angry_13_000.bvh",
    ] {
        let input = prepare(&dir.join(file));
        let s = &input.skeleton;
        let (l, r) = (input.roles.legs[0].thigh, input.roles.legs[1].thigh);
        let m = Mirror::of(s, l, r).unwrap_or_else(|e| panic!("{file}: {e}"));
        // Left and right limbs are each other's counterparts.
        for side in 0..2 {
            let (arm, other) = (&input.roles.arms[side], &input.roles.arms[1 - side]);
            assert_eq!(m.counterparts[arm.hand], other.hand, "{file}");
            let (leg, other) = (&input.roles.legs[side], &input.roles.legs[1 - side]);
            assert_eq!(m.counterparts[leg.foot], other.foot, "{file}");
        }
        let mirrored_clip = m.clip(s, &input.source_clip);
        let height = input.analysis.track.body.leg_length * 2.0;
        let worst = worst_mirror_error(s, &m, &input.source_clip, &mirrored_clip);
        println!(
            "{file}: mirrored clip vs mirrored positions, worst {:.2} % of twice the leg",
            100.0 * worst / height
        );
        // Captured rigs are symmetric to within the tolerance, not exactly: the mirror keeps
        // the rig's own bones, so positions are mirrored to about that much.
        assert!(worst < 0.05 * height, "{file}: {worst}");
        // The mirrored action is analysed as the other hand's (or foot's).
        let again = analysed(file, s, &mirrored_clip);
        assert_eq!(again.is_cyclic(), input.is_cyclic(), "{file}");
        let (before, after) = (
            styledb::descriptors::describe(&input.analysis, None).activity,
            styledb::descriptors::describe(&again.analysis, None).activity,
        );
        println!(
            "{file}: primary {:?} → {:?}; activity {before:.3?} → {after:.3?}",
            input.primary_mover, again.primary_mover
        );
        // Where one effector clearly moves most, the mirrored take's is its counterpart, and
        // the activities swap sides. (Where two nearly tie, as the hands of Xia's angry take,
        // the keytimes placed on the mirrored take can differ and tip it.)
        let mut sorted = before;
        sorted.sort_by(|a, b| b.total_cmp(a));
        if input.is_cyclic() || sorted[0] < 1.5 * sorted[1] {
            continue;
        }
        assert_eq!(
            again.primary_mover,
            input
                .primary_mover
                .map(styledb::style::remap::mirrored_mover),
            "{file}"
        );
        let swapped = styledb::style::remap::mirrored_activity(before);
        for (a, b) in after.iter().zip(swapped) {
            assert_close(*a, b, 1e-3 * sorted[0], file);
        }
    }
}

#[test]
fn a_mirror_swaps_the_wrists_bends_and_an_exchange_of_limbs_forgets_them() {
    use styledb::features::WristBends;
    use styledb::style::remap::{mirrored, remapped};
    let prepare = |name: &str| {
        let m = styledb::read_motion(sample(name)).unwrap();
        AnalysedMotion::automatic(name, m.skeleton, &m.clip).unwrap()
    };
    let mut f = prepare("walk_neutral.bvh")
        .features_to(&prepare("walk_sad.bvh"))
        .unwrap();
    f.wrists = Some(WristBends {
        base: [0.3, 0.5],
        reference: [0.4, 0.9],
    });
    assert_eq!(
        mirrored(&f).wrists,
        Some(WristBends {
            base: [0.5, 0.3],
            reference: [0.9, 0.4],
        })
    );
    let exchanged = remapped(&f, Mover::RightHand, Mover::RightFoot).unwrap();
    assert_eq!(exchanged.wrists, None);
}

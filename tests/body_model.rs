//! The body model: joint roles, contacts, keytimes and the abstract posture, on the sample
//! motions (known answers) and on every real clip in `../shared/data`.

mod common;

use common::{assert_close, sample, shared_bvh_files};
use glam::{DQuat, DVec3};
use styledb::contacts::{self, ContactParams};
use styledb::keytimes;
use styledb::kinematics::forward_clip;
use styledb::posture::{self, FIELDS, FieldKind, POSTURE_LEN};
use styledb::roles::{RigFile, Roles};
use styledb::skeleton::{Clip, JointSpec, Skeleton};
use styledb::synth;

fn roles_of(m: &styledb::Motion) -> Roles {
    let poses = forward_clip(&m.skeleton, &m.clip);
    Roles::find(&m.skeleton, Some(&poses)).unwrap()
}

fn names(roles: &Roles, skeleton: &Skeleton) -> Vec<(String, String)> {
    roles.named(skeleton)
}

/// The same skeleton with every joint renamed `j0`, `j1`, …: names then say nothing.
fn anonymous(skeleton: &Skeleton) -> Skeleton {
    let specs = skeleton
        .to_joint_specs()
        .into_iter()
        .enumerate()
        .map(|(i, s)| JointSpec {
            name: format!("j{i}"),
            ..s
        })
        .collect();
    Skeleton::new(specs).unwrap()
}

#[test]
fn every_shared_clip_maps_its_roles_by_name_with_left_on_the_left() {
    let files = shared_bvh_files("every_shared_clip_maps_its_roles_by_name_with_left_on_the_left");
    for path in &files {
        let m = styledb::read_motion(path).unwrap();
        let roles = roles_of(&m);
        let poses = forward_clip(&m.skeleton, &m.clip);
        let gp = poses.global_positions(0).to_vec();
        // In most frames the left hip and shoulder are on the body's left: up × forward, with
        // forward where the toes of the lower foot point in that frame.
        let n = poses.frame_count();
        let (mut hips_left, mut shoulders_left) = (0, 0);
        for f in 0..n {
            let p = poses.global_positions(f);
            // The lower foot's toes: a foot kicked up behind points its toes backwards.
            let leg = roles
                .legs
                .iter()
                .min_by(|a, b| p[a.foot].y.total_cmp(&p[b.foot].y))
                .unwrap();
            let forward = p[leg.toe.unwrap()] - p[leg.foot];
            let left = DVec3::Y.cross(DVec3::new(forward.x, 0.0, forward.z).normalize_or_zero());
            hips_left +=
                usize::from((p[roles.legs[0].thigh] - p[roles.legs[1].thigh]).dot(left) > 0.0);
            shoulders_left += usize::from(
                (p[roles.arms[0].upper_arm] - p[roles.arms[1].upper_arm]).dot(left) > 0.0,
            );
        }
        let name = path.display();
        assert!(
            hips_left * 10 > n * 8,
            "{name}: left hip on the left in {hips_left} of {n} frames"
        );
        assert!(
            shoulders_left * 10 > n * 8,
            "{name}: left shoulder on the left in {shoulders_left} of {n} frames"
        );
        assert!(!roles.back.is_empty(), "{name}: back chain");
        assert!(
            gp[roles.head].y > gp[roles.pelvis].y,
            "{name}: head above pelvis"
        );
    }
}

#[test]
fn roles_of_the_sample_humanoid_are_the_expected_joints() {
    let s = synth::humanoid();
    let roles = Roles::find(&s, None).unwrap();
    let n = |j: usize| s.names()[j].as_str();
    assert_eq!(n(roles.pelvis), "Hips");
    assert_eq!(
        roles.back.iter().map(|&j| n(j)).collect::<Vec<_>>(),
        ["Spine", "Spine1"]
    );
    assert_eq!(
        roles.neck.iter().map(|&j| n(j)).collect::<Vec<_>>(),
        ["Neck"]
    );
    assert_eq!(n(roles.head), "Head");
    assert_eq!(n(roles.arms[0].hand), "LeftHand");
    assert_eq!(n(roles.arms[1].elbow), "RightForeArm");
    assert_eq!(n(roles.arms[0].clavicle.unwrap()), "LeftShoulder");
    assert_eq!(n(roles.legs[1].knee), "RightLeg");
    assert_eq!(n(roles.legs[0].toe.unwrap()), "LeftToeBase");
}

#[test]
fn topology_finds_the_same_roles_when_names_say_nothing() {
    let mut skeletons = vec![(
        "sample humanoid".to_string(),
        synth::humanoid(),
        synth::gait(
            &synth::humanoid(),
            &synth::GaitStyle::neutral_walk(),
            1.0,
            30.0,
        ),
    )];
    for path in shared_bvh_files("topology_finds_the_same_roles_when_names_say_nothing")
        .iter()
        .filter(|p| {
            let s = p.to_string_lossy();
            s.contains("walk_normal_001") || s.contains("neutral_01_000")
        })
    {
        let m = styledb::read_motion(path).unwrap();
        skeletons.push((path.display().to_string(), m.skeleton, m.clip));
    }
    for (label, skeleton, clip) in skeletons {
        let poses = forward_clip(&skeleton, &clip);
        let by_name = Roles::find(&skeleton, Some(&poses)).unwrap();
        let anon = anonymous(&skeleton);
        let by_topology = Roles::find(&anon, Some(&poses)).unwrap();
        assert_eq!(by_topology.pelvis, by_name.pelvis, "{label}: pelvis");
        assert_eq!(by_topology.legs, by_name.legs, "{label}: legs");
        assert_eq!(
            [by_topology.arms[0].hand, by_topology.arms[1].hand],
            [by_name.arms[0].hand, by_name.arms[1].hand],
            "{label}: hands"
        );
        assert_eq!(
            [by_topology.arms[0].elbow, by_topology.arms[1].elbow],
            [by_name.arms[0].elbow, by_name.arms[1].elbow],
            "{label}: elbows"
        );
        assert_eq!(by_topology.head, by_name.head, "{label}: head");
        assert_eq!(by_topology.back, by_name.back, "{label}: back");
        assert_eq!(by_topology.found_by["pelvis"], "topology");
    }
}

#[test]
fn a_rig_file_overrides_roles_in_toml_and_json() {
    let s = synth::humanoid();
    let toml = "head = \"Neck\"\n[left]\nhand = \"LeftHandEnd\"\n";
    let rig = RigFile::from_text(toml, "rig.toml").unwrap();
    let roles = Roles::find_with(&s, None, &rig).unwrap();
    assert_eq!(s.names()[roles.head], "Neck");
    assert_eq!(s.names()[roles.arms[0].hand], "LeftHandEnd");
    assert_eq!(roles.found_by["left hand"], "rig file");
    let json = r#"{"right": {"foot": "RightToeBase"}}"#;
    let rig = RigFile::from_text(json, "rig.json").unwrap();
    let roles = Roles::find_with(&s, None, &rig).unwrap();
    assert_eq!(s.names()[roles.legs[1].foot], "RightToeBase");
    // The template names exactly the roles found, and reads back to them.
    let found = Roles::find(&s, None).unwrap();
    let template = RigFile::from_roles(&found, &s).to_toml();
    let again =
        Roles::find_with(&s, None, &RigFile::from_text(&template, "t.toml").unwrap()).unwrap();
    assert_eq!(names(&again, &s), names(&found, &s));
}

#[test]
fn rig_file_errors_name_the_problem() {
    let err = RigFile::from_text("[left]\nhandd = \"x\"\n", "bad.toml").unwrap_err();
    assert!(err.to_string().starts_with("bad.toml: "), "{err}");
    assert!(err.to_string().contains("handd"), "{err}");
    let s = synth::humanoid();
    let rig = RigFile::from_text("[left]\nhand = \"NoSuchJoint\"\n", "r.toml").unwrap();
    let err = Roles::find_with(&s, None, &rig).unwrap_err().to_string();
    assert!(err.contains("no left hand found"), "{err}");
    assert!(err.contains("'NoSuchJoint'"), "{err}");
    let rig = RigFile::from_text("[left]\nelbow = \"RightForeArm\"\n", "r.toml").unwrap();
    let err = Roles::find_with(&s, None, &rig).unwrap_err().to_string();
    assert!(err.contains("left arm"), "{err}");
    assert!(err.contains("not a chain"), "{err}");
    // A clavicle is turned to move its shoulder, so it must lie between the chest and its
    // arm, a joint of its own: not the other side's, not the chest, not the hips.
    for (toml, named) in [
        ("[left]\nclavicle = \"RightShoulder\"\n", "RightShoulder"),
        ("[left]\nclavicle = \"Spine1\"\n", "Spine1"),
        (
            "[left]\nclavicle = \"Hips\"\n[right]\nclavicle = \"Hips\"\n",
            "Hips",
        ),
        ("[right]\nclavicle = \"LeftShoulder\"\n", "LeftShoulder"),
    ] {
        let rig = RigFile::from_text(toml, "r.toml").unwrap();
        let err = Roles::find_with(&s, None, &rig).unwrap_err().to_string();
        assert!(err.contains("clavicle"), "{toml}: {err}");
        assert!(
            err.contains(&format!("'{named}' is not a joint of its own")),
            "{toml}: {err}"
        );
    }
    // The right one, named in a rig file, is taken and said so.
    let rig = RigFile::from_text("[left]\nclavicle = \"LeftShoulder\"\n", "r.toml").unwrap();
    let roles = Roles::find_with(&s, None, &rig).unwrap();
    assert_eq!(roles.found_by["left clavicle"], "rig file");
}

#[test]
fn a_skeleton_without_arms_gets_an_error_naming_the_role_and_candidates() {
    let specs: Vec<JointSpec> = synth::humanoid()
        .to_joint_specs()
        .into_iter()
        .filter(|s| {
            !s.name.contains("Arm") && !s.name.contains("Hand") && !s.name.contains("Shoulder")
        })
        .collect();
    // Re-index parents after removing the arms.
    let kept: Vec<String> = specs.iter().map(|s| s.name.clone()).collect();
    let original = synth::humanoid();
    let specs = specs
        .into_iter()
        .map(|s| JointSpec {
            parent: s.parent.map(|p| {
                let name = &original.names()[p];
                kept.iter().position(|k| k == name).unwrap()
            }),
            ..s
        })
        .collect();
    let s = Skeleton::new(specs).unwrap();
    let err = Roles::find(&s, None).unwrap_err();
    assert!(!err.role.is_empty());
    let text = err.to_string();
    assert!(text.starts_with("no "), "{text}");
    assert!(text.contains("rig file"), "{text}");
}

/// Applies `f` to the root's local transform in every frame, and scales every offset and
/// root translation by `scale`.
fn transformed(
    skeleton: &Skeleton,
    clip: &Clip,
    rotation: DQuat,
    shift: DVec3,
    scale: f64,
) -> (Skeleton, Clip) {
    let specs = skeleton
        .to_joint_specs()
        .into_iter()
        .map(|s| JointSpec {
            offset: s.offset * scale,
            end_site: s.end_site.map(|e| e * scale),
            ..s
        })
        .collect();
    let skeleton = Skeleton::new(specs).unwrap();
    let n = clip.joint_count();
    let mut t = Vec::new();
    let mut q = Vec::new();
    for f in 0..clip.frame_count() {
        for j in 0..n {
            let (mut lt, mut lr) = (
                clip.local_translations(f)[j] * scale,
                clip.local_rotations(f)[j],
            );
            if skeleton.parents()[j].is_none() {
                lt = rotation * lt + shift;
                lr = rotation * lr;
            }
            t.push(lt);
            q.push(lr);
        }
    }
    (skeleton, Clip::new(clip.frame_time(), n, t, q).unwrap())
}

fn postures(skeleton: &Skeleton, clip: &Clip, keys: &[usize]) -> Vec<posture::Posture> {
    let poses = forward_clip(skeleton, clip);
    let roles = Roles::find(skeleton, Some(&poses)).unwrap();
    let c = contacts::detect(
        skeleton,
        &roles,
        &poses,
        clip.frame_time(),
        &ContactParams::default(),
    );
    posture::track(skeleton, &roles, &poses, &c, keys, clip.frame_time(), true).postures
}

fn assert_postures_equal(a: &[posture::Posture], b: &[posture::Posture], tol: f64, what: &str) {
    assert_eq!(a.len(), b.len());
    for (f, (x, y)) in a.iter().zip(b).enumerate() {
        for field in &FIELDS {
            for k in field.range() {
                assert_close(
                    x[k],
                    y[k],
                    tol,
                    &format!("{what}: frame {f} {}[{}]", field.name(), k - field.start()),
                );
            }
        }
    }
}

#[test]
fn posture_is_invariant_to_moving_turning_and_scaling_the_whole_clip() {
    let mut cases = vec![(
        "walk_neutral".to_string(),
        styledb::read_motion(sample("walk_neutral.bvh")).unwrap(),
    )];
    for path in
        shared_bvh_files("posture_is_invariant_to_moving_turning_and_scaling_the_whole_clip")
            .iter()
            .filter(|p| {
                let s = p.to_string_lossy();
                s.contains("walk_tired_001")
                    || s.contains("sexy_01_000")
                    || s.contains("punch_normal_001")
            })
    {
        cases.push((
            path.display().to_string(),
            styledb::read_motion(path).unwrap(),
        ));
    }
    for (label, m) in cases {
        let roles = roles_of(&m);
        let keys = keytimes::detect(&m.skeleton, &roles, &m.clip).keys;
        let keys: Vec<usize> = keys
            .into_iter()
            .filter(|&k| k < m.clip.frame_count())
            .collect();
        let reference = postures(&m.skeleton, &m.clip, &keys);
        let turn = DQuat::from_rotation_y(1.1);
        let (s2, c2) = transformed(
            &m.skeleton,
            &m.clip,
            turn,
            DVec3::new(300.0, 0.0, -120.0),
            1.0,
        );
        assert_postures_equal(
            &reference,
            &postures(&s2, &c2, &keys),
            1e-9,
            &format!("{label} turned and moved"),
        );
        let (s3, c3) = transformed(&m.skeleton, &m.clip, DQuat::IDENTITY, DVec3::ZERO, 2.5);
        assert_postures_equal(
            &reference,
            &postures(&s3, &c3, &keys),
            1e-9,
            &format!("{label} scaled"),
        );
    }
}

#[test]
fn contacts_of_the_sample_walk_follow_its_stance_schedule() {
    // The generator plants each foot for 62% of its cycle, left from phase 0, right from 0.5.
    let s = synth::humanoid();
    let style = synth::GaitStyle::neutral_walk();
    let clip = synth::gait(&s, &style, 3.0, 30.0);
    let poses = forward_clip(&s, &clip);
    let roles = Roles::find(&s, None).unwrap();
    let c = contacts::detect(
        &s,
        &roles,
        &poses,
        clip.frame_time(),
        &ContactParams::default(),
    );
    for side in 0..2 {
        let mut agree = 0;
        for f in 0..clip.frame_count() {
            let phase =
                (f as f64 * clip.frame_time() / style.cycle_seconds + 0.5 * side as f64).fract();
            let planted = phase < style.duty;
            if planted == c.feet[side][f] {
                agree += 1;
            }
        }
        let share = agree as f64 / clip.frame_count() as f64;
        assert!(
            share > 0.9,
            "foot {side}: contacts agree with the schedule on {share:.2} of frames"
        );
    }
}

#[test]
fn contacts_survive_mocap_jitter_at_120_fps() {
    let s = synth::humanoid();
    // 2.25 cycles, so that no step falls on the last frame, where one frame decides.
    let clip = synth::gait(&s, &synth::GaitStyle::neutral_walk(), 2.25, 120.0);
    let roles = Roles::find(&s, None).unwrap();
    let detect = |clip: &Clip| {
        let poses = forward_clip(&s, clip);
        contacts::detect(
            &s,
            &roles,
            &poses,
            clip.frame_time(),
            &ContactParams::default(),
        )
    };
    let clean = detect(&clip);
    // ±0.4 cm of deterministic noise on the pelvis and ±0.3° on every joint, every frame.
    let n = clip.joint_count();
    let mut t = clip.all_local_translations().to_vec();
    let mut q = clip.all_local_rotations().to_vec();
    let mut seed = 12345u64;
    let mut noise = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((seed >> 33) as f64 / (1u64 << 31) as f64) * 2.0 - 1.0
    };
    for f in 0..clip.frame_count() {
        t[f * n] += DVec3::new(noise(), noise(), noise()) * 0.4;
        for j in 0..n {
            let r = DVec3::new(noise(), noise(), noise()) * 0.3_f64.to_radians();
            q[f * n + j] = DQuat::from_scaled_axis(r) * q[f * n + j];
        }
    }
    let noisy = detect(&Clip::new(clip.frame_time(), n, t, q).unwrap());
    for side in 0..2 {
        let agree = (0..clip.frame_count())
            .filter(|&f| clean.feet[side][f] == noisy.feet[side][f])
            .count();
        let share = agree as f64 / clip.frame_count() as f64;
        assert!(
            share > 0.95,
            "foot {side}: noisy contacts agree on {share:.3} of frames"
        );
        assert_eq!(
            clean.strikes(side).len(),
            noisy.strikes(side).len(),
            "foot {side}: jitter must not add or remove steps"
        );
    }
}

#[test]
fn keytimes_of_the_sample_motions_are_where_the_generator_put_the_events() {
    // Walk: left strikes every 33 frames (1.1 s at 30 fps), right strikes half a cycle later.
    let cases: [(&str, [f64; 3]); 3] = [
        ("walk_neutral.bvh", [33.0, 49.5, 66.0]),
        ("walk_tired.bvh", [43.5, 65.25, 87.0]),
        ("run_neutral.bvh", [21.0, 31.5, 42.0]),
    ];
    for (file, expected) in cases {
        let m = styledb::read_motion(sample(file)).unwrap();
        let d = keytimes::detect(&m.skeleton, &roles_of(&m), &m.clip);
        assert!(d.cyclic, "{file}: cyclic");
        assert_eq!(d.keys.len(), 3, "{file}: {:?}", d.keys);
        // A cycle may be found at any whole cycle; compare within it.
        let cycle = expected[2] - expected[0];
        let shift = ((d.keys[0] as f64 - expected[0]) / cycle).round() * cycle;
        for (k, e) in d.keys.iter().zip(expected) {
            assert!(
                (*k as f64 - (e + shift)).abs() <= 1.5,
                "{file}: keytimes {:?}, expected {expected:?} (+{shift})",
                d.keys
            );
        }
    }
    // Punches: guard from 0, strike from frame 15 to the peak (0.9 s), held, retracted.
    for (file, peak) in [
        ("punch_straight.bvh", 27),
        ("punch_strong.bvh", 30),
        ("punch_uppercut.bvh", 27),
    ] {
        let m = styledb::read_motion(sample(file)).unwrap();
        let d = keytimes::detect(&m.skeleton, &roles_of(&m), &m.clip);
        assert!(!d.cyclic, "{file}");
        assert_eq!(d.primary_effector, Some(1), "{file}: the right hand");
        assert_eq!(d.keys.len(), 5, "{file}: {:?}", d.keys);
        assert_eq!(d.keys[0], 0);
        assert!(
            (d.keys[1] as i64 - 15).abs() <= 1,
            "{file}: onset {:?}",
            d.keys
        );
        assert!(
            (d.keys[2] as i64 - peak).abs() <= 2,
            "{file}: peak {:?}",
            d.keys
        );
        assert!(
            d.keys[3] > d.keys[2] && d.keys[3] <= 44,
            "{file}: release {:?}",
            d.keys
        );
        assert!((50..=58).contains(&d.keys[4]), "{file}: rest {:?}", d.keys);
    }
}

#[test]
fn every_shared_walk_run_walk_back_and_dash_gets_one_full_cycle() {
    let files = shared_bvh_files("every_shared_walk_run_walk_back_and_dash_gets_one_full_cycle");
    let mut checked = 0;
    for path in files.iter().filter(|p| {
        let s = p.file_name().unwrap().to_string_lossy().into_owned();
        s.starts_with("dataset-1_walk")
            || s.starts_with("dataset-1_run")
            || s.starts_with("dataset-1_dash")
    }) {
        let m = styledb::read_motion(path).unwrap();
        let roles = roles_of(&m);
        let d = keytimes::detect(&m.skeleton, &roles, &m.clip);
        let name = path.display();
        assert!(d.cyclic, "{name}: not found cyclic ({})", d.method);
        assert_eq!(d.keys.len(), 3, "{name}: {:?}", d.keys);
        let n = m.clip.frame_count();
        let period = d.loop_period.unwrap_or(n);
        keytimes::validate(&d.keys, n, d.loop_period).unwrap();
        // The keytimes are the clip's own strikes (modulo the loop for one-cycle loops).
        let poses = forward_clip(&m.skeleton, &m.clip);
        let c = contacts::detect(
            &m.skeleton,
            &roles,
            &poses,
            m.clip.frame_time(),
            &ContactParams::default(),
        );
        let near_strike = |k: usize, side: usize| {
            let k = k % period;
            let strikes = c.strikes(side);
            strikes.iter().any(|&s| (s as i64 - k as i64).abs() <= 2)
                || (d.loop_period.is_some() && c.feet[side][k])
        };
        assert!(
            near_strike(d.keys[0], 0),
            "{name}: {:?} first key is no left strike",
            d.keys
        );
        assert!(
            near_strike(d.keys[1], 1),
            "{name}: {:?} second key is no right strike",
            d.keys
        );
        assert!(
            near_strike(d.keys[2], 0),
            "{name}: {:?} third key is no left strike",
            d.keys
        );
        let seconds = (d.keys[2] - d.keys[0]) as f64 * m.clip.frame_time();
        assert!(
            (0.4..2.0).contains(&seconds),
            "{name}: a {seconds:.2} s cycle"
        );
        checked += 1;
    }
    if checked > 0 {
        // 15 styles: walk in two takes, run, dash and walk-back in one.
        assert_eq!(checked, 15 * 5, "all Bandai walk/run/walk-back/dash clips");
    }
}

#[test]
fn sidecar_files_and_flags_take_precedence_in_that_order() {
    let dir = tempfile::tempdir().unwrap();
    let bvh = dir.path().join("walk.bvh");
    std::fs::copy(sample("walk_neutral.bvh"), &bvh).unwrap();
    let m = styledb::read_motion(&bvh).unwrap();
    let roles = roles_of(&m);
    let (keys, source, _) = keytimes::resolve(&bvh, None, &m.skeleton, &roles, &m.clip).unwrap();
    assert!(matches!(source, keytimes::KeySource::Automatic(_)));
    assert_eq!(keys.len(), 3);
    std::fs::write(
        dir.path().join("walk.keys.json"),
        r#"{"keytimes": [1, 20, 40]}"#,
    )
    .unwrap();
    let (keys, source, _) = keytimes::resolve(&bvh, None, &m.skeleton, &roles, &m.clip).unwrap();
    assert_eq!(keys, [1, 20, 40]);
    assert!(matches!(source, keytimes::KeySource::Sidecar(_)));
    keytimes::write_sidecar(&bvh, &[2, 30, 60], "test").unwrap();
    let (keys, _, _) = keytimes::resolve(&bvh, None, &m.skeleton, &roles, &m.clip).unwrap();
    assert_eq!(keys, [2, 30, 60], "walk.keys comes before walk.keys.json");
    let (keys, source, _) =
        keytimes::resolve(&bvh, Some(&[5, 10]), &m.skeleton, &roles, &m.clip).unwrap();
    assert_eq!((keys, source), (vec![5, 10], keytimes::KeySource::Flag));
    let err = keytimes::resolve(&bvh, Some(&[5, 5000]), &m.skeleton, &roles, &m.clip).unwrap_err();
    assert!(err.to_string().contains("5000"), "{err}");
    std::fs::write(dir.path().join("walk.keys"), "1 two 3\n").unwrap();
    let err = keytimes::resolve(&bvh, None, &m.skeleton, &roles, &m.clip).unwrap_err();
    assert!(
        err.to_string()
            .contains("walk.keys: expected a frame number, found 'two'"),
        "{err}"
    );
}

#[test]
fn posture_fields_cover_45_numbers_once() {
    let mut seen = [false; POSTURE_LEN];
    for f in &FIELDS {
        for k in f.range() {
            assert!(!seen[k], "{} overlaps", f.name());
            seen[k] = true;
        }
    }
    assert!(seen.iter().all(|&s| s));
    assert_eq!(posture::column_names().len(), POSTURE_LEN);
    assert_eq!(
        FIELDS
            .iter()
            .filter(|f| f.kind() == FieldKind::Rotation)
            .count(),
        7
    );
    // The paper's 39 numbers first (what older feature files hold), then the elbows; the
    // signature compares the paper's fields but the travel.
    assert_eq!(posture::PAPER_POSTURE_LEN, 39);
    assert_eq!(styledb::evaluate::DISTANCE_DIMENSIONS, 36);
}

#[test]
fn the_lean_only_sample_differs_from_the_neutral_walk_in_the_back_rotation() {
    let base = styledb::read_motion(sample("walk_neutral.bvh")).unwrap();
    let lean = styledb::read_motion(sample("walk_lean15.bvh")).unwrap();
    let pb = postures(&base.skeleton, &base.clip, &[]);
    let pl = postures(&lean.skeleton, &lean.clip, &[]);
    // The trunk leans 15° further forward, spread over the pelvis and two spine joints: the
    // line from the hips to the shoulders tips forward by less (it bends along the way), and
    // the back rotation's pitch grows by exactly as much as that line tips; nothing below the
    // waist changes.
    let mean_pitch = |p: &[posture::Posture]| {
        p.iter()
            .map(|x| x.get(posture::Field::BackRotation).x)
            .sum::<f64>()
            / p.len() as f64
    };
    let extra = (mean_pitch(&pl) - mean_pitch(&pb)).to_degrees();
    let trunk_tilt = |m: &styledb::Motion| {
        let roles = roles_of(m);
        let poses = forward_clip(&m.skeleton, &m.clip);
        let n = poses.frame_count();
        (0..n)
            .map(|f| {
                let gp = poses.global_positions(f);
                let hips = 0.5 * (gp[roles.legs[0].thigh] + gp[roles.legs[1].thigh]);
                let shoulders = 0.5 * (gp[roles.arms[0].upper_arm] + gp[roles.arms[1].upper_arm]);
                let up = shoulders - hips;
                up.z.atan2(up.y)
            })
            .sum::<f64>()
            / n as f64
    };
    let tilt = (trunk_tilt(&lean) - trunk_tilt(&base)).to_degrees();
    assert!(tilt > 8.0, "the trunk line tips by {tilt:.2}°");
    assert!(
        (extra - tilt).abs() < 0.5,
        "back pitch grew by {extra:.2}°, the trunk line by {tilt:.2}°"
    );
    for f in 0..pb.len() {
        for k in 12..24 {
            assert_close(
                pb[f][k],
                pl[f][k],
                1e-6,
                &format!("frame {f} foot field {k}"),
            );
        }
    }
}

/// Regression: a non-cyclic clip whose onset or rest coincided with another keytime got
/// fewer than five keytimes, and features of other actions no longer fitted it.
#[test]
fn every_non_cyclic_shared_clip_gets_five_increasing_keytimes() {
    for path in shared_bvh_files("every_non_cyclic_shared_clip_gets_five_increasing_keytimes") {
        let m = styledb::read_motion(&path).unwrap();
        if m.clip.frame_count() < 5 {
            continue;
        }
        let d = keytimes::detect(&m.skeleton, &roles_of(&m), &m.clip);
        if d.cyclic {
            continue;
        }
        assert_eq!(d.keys.len(), 5, "{}: {:?}", path.display(), d.keys);
        assert!(
            d.keys.windows(2).all(|w| w[0] < w[1]),
            "{}: {:?}",
            path.display(),
            d.keys
        );
        assert!(*d.keys.last().unwrap() < m.clip.frame_count());
    }
}

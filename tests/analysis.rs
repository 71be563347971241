//! The analysed motion: built once per input, forward kinematics run once, and the defining
//! identity of style features.

mod common;

use common::{sample, shared_data};
use styledb::apply::ApplyOptions;
use styledb::body::analysis::AnalysedMotion;
use styledb::evaluate::{distance, signature};
use styledb::kinematics::forward_clip_calls;

fn analysed(path: &std::path::Path) -> AnalysedMotion {
    let m = styledb::read_motion(path).unwrap();
    AnalysedMotion::automatic(&path.display().to_string(), m.skeleton, &m.clip).unwrap()
}

#[test]
fn analysing_and_styling_a_motion_runs_forward_kinematics_once() {
    let mut files = vec![sample("walk_neutral.bvh"), sample("punch_straight.bvh")];
    if let Some(dir) = shared_data("fk once") {
        // A one-cycle loop whose keytimes run past its end: the covering clip is tiled.
        files.push(dir.join("bandai-namco-1/dataset-1_run_normal_001.bvh"));
    }
    let features = analysed(&sample("walk_neutral.bvh"))
        .features_to(&analysed(&sample("walk_tired.bvh")))
        .unwrap();
    for path in files {
        let before = forward_clip_calls();
        let a = analysed(&path);
        assert_eq!(
            forward_clip_calls() - before,
            1,
            "{}: analysis ran forward kinematics more than once",
            path.display()
        );
        if a.is_cyclic() {
            let before = forward_clip_calls();
            a.styled(&features, ApplyOptions::default()).unwrap();
            assert_eq!(forward_clip_calls(), before, "{}", path.display());
        }
    }
}

#[test]
fn tiled_poses_equal_forward_kinematics_of_the_looped_clip() {
    let Some(dir) = shared_data("tiled poses") else {
        return;
    };
    let path = dir.join("bandai-namco-1/dataset-1_walk-back_normal_001.bvh");
    let a = analysed(&path);
    assert!(a.period.is_some(), "the neutral backward walk is a loop");
    assert!(a.analysis.clip.frame_count() > a.source_clip.frame_count());
    let fk = styledb::kinematics::forward_clip(&a.skeleton, &a.analysis.clip);
    let mut worst: f64 = 0.0;
    for f in 0..fk.frame_count() {
        for (p, q) in fk
            .global_positions(f)
            .iter()
            .zip(a.analysis.poses.global_positions(f))
        {
            worst = worst.max((*p - *q).length());
        }
    }
    assert!(worst < 1e-9, "tiled poses differ by {worst:e} cm");
}

/// Features from (base, reference) applied to the base at scale 1 must give back the
/// reference: the output's posture signature (postures at evenly spaced normalised times of
/// each segment) against the reference's, compared with how far the base itself is.
#[test]
fn features_applied_to_their_own_base_give_back_the_reference() {
    let base = analysed(&sample("walk_neutral.bvh"));
    for style in ["tired", "happy", "proud", "sad", "lean15"] {
        let reference = analysed(&sample(&format!("walk_{style}.bvh")));
        let features = base.features_to(&reference).unwrap();
        let styled = base.styled(&features, ApplyOptions::default()).unwrap();
        let count = base.keys().len();
        let keys = styled.keys[styled.own_keys..styled.own_keys + count].to_vec();
        let out = styledb::features::analyse(
            &base.skeleton,
            &base.roles,
            &styled.clip,
            &keys,
            styled.period,
            base.is_cyclic(),
        );
        let truth = signature(&reference.analysis, reference.keys());
        let d_in = distance(&signature(&base.analysis, base.keys()), &truth);
        let d_out = distance(&signature(&out, &keys), &truth);
        let improvement = 1.0 - d_out / d_in;
        println!("{style}: d(base) {d_in:.4}, d(output) {d_out:.4}, improvement {improvement:+.3}");
        assert!(
            improvement >= 0.8,
            "{style}: applying the features to their own base reproduces only {improvement:+.3} \
             of the way to the reference (d {d_out:.4} against {d_in:.4})"
        );
    }
}

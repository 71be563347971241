//! Forward kinematics against answers worked out by hand on tiny fixtures.

mod common;

use common::{assert_close, assert_vec_close, fixture};
use glam::DVec3;
use styledb::kinematics::{end_site_positions, forward_clip, rest_positions};

const TOL: f64 = 1e-9;

fn load(name: &str) -> styledb::Motion {
    styledb::read_motion(fixture(name)).expect("fixture reads")
}

#[test]
fn root_rotation_carries_the_child_and_end_site() {
    let m = load("two_joints.bvh");
    let poses = forward_clip(&m.skeleton, &m.clip);
    let at = |f: usize| poses.global_positions(f).to_vec();
    let ends = |f: usize| {
        end_site_positions(
            &m.skeleton,
            poses.global_positions(f),
            poses.global_rotations(f),
        )
    };
    // Frame 0: rest.
    assert_vec_close(at(0)[1], DVec3::new(0.0, 10.0, 0.0), TOL, "arm, frame 0");
    assert_vec_close(
        ends(0)[0].1,
        DVec3::new(5.0, 10.0, 0.0),
        TOL,
        "end, frame 0",
    );
    // Frame 1: root at (1,2,3) turned 90° about Z: +Y becomes -X.
    assert_vec_close(at(1)[0], DVec3::new(1.0, 2.0, 3.0), TOL, "root, frame 1");
    assert_vec_close(at(1)[1], DVec3::new(-9.0, 2.0, 3.0), TOL, "arm, frame 1");
    assert_vec_close(
        ends(1)[0].1,
        DVec3::new(-9.0, 7.0, 3.0),
        TOL,
        "end, frame 1",
    );
    // Frame 2: only the arm turns 90° about Z: its End Site's +X becomes +Y.
    assert_vec_close(at(2)[1], DVec3::new(0.0, 10.0, 0.0), TOL, "arm, frame 2");
    assert_vec_close(
        ends(2)[0].1,
        DVec3::new(0.0, 15.0, 0.0),
        TOL,
        "end, frame 2",
    );
}

#[test]
fn rotation_channels_compose_in_file_order() {
    let m = load("rotation_order.bvh");
    let poses = forward_clip(&m.skeleton, &m.clip);
    let gp = poses.global_positions(0);
    // Xrotation Yrotation = Rx(90)·Ry(90): Ry takes +X to -Z, then Rx takes -Z to +Y.
    assert_vec_close(gp[1], DVec3::new(0.0, 1.0, 0.0), TOL, "xy_tip");
    // Yrotation Xrotation = Ry(90)·Rx(90): Rx leaves +X, Ry takes it to -Z.
    assert_vec_close(gp[3], DVec3::new(0.0, 0.0, -1.0), TOL, "yx_tip");
}

#[test]
fn multiple_roots_are_independent_trees() {
    let m = load("rotation_order.bvh");
    assert_eq!(m.skeleton.parents(), &[None, Some(0), None, Some(2)]);
    assert_eq!(m.skeleton.channels(1).len(), 0, "CHANNELS 0 joint");
    assert_eq!(
        m.skeleton.channels(3).len(),
        0,
        "joint without CHANNELS line"
    );
}

#[test]
fn position_channels_replace_the_offset_and_root_motion_reaches_every_joint() {
    let m = load("position_channels.bvh");
    let poses = forward_clip(&m.skeleton, &m.clip);
    let gp0 = poses.global_positions(0);
    assert_vec_close(gp0[1], DVec3::new(0.0, 90.0, -3.0), TOL, "hips, frame 0");
    assert_vec_close(gp0[2], DVec3::new(15.0, 90.0, -3.0), TOL, "spine, frame 0");
    // Frame 1: joint_Root at (100,0,50) turned 90° about Y; Hips at (0,92,0) below it
    // (replacing the offset (0,90,-3)) turned 90° about Z; Spine at (0,20,0), replacing (15,0,0).
    let gp = poses.global_positions(1);
    assert_vec_close(gp[0], DVec3::new(100.0, 0.0, 50.0), TOL, "joint_Root");
    assert_vec_close(gp[1], DVec3::new(100.0, 92.0, 50.0), TOL, "hips");
    assert_vec_close(gp[2], DVec3::new(100.0, 92.0, 70.0), TOL, "spine");
    let ends = end_site_positions(&m.skeleton, gp, poses.global_rotations(1));
    assert_vec_close(ends[0].1, DVec3::new(100.0, 102.0, 70.0), TOL, "spine end");
}

#[test]
fn rest_pose_is_the_sum_of_offsets() {
    let m = load("position_channels.bvh");
    let rest = rest_positions(&m.skeleton);
    assert_vec_close(rest[2], DVec3::new(15.0, 90.0, -3.0), TOL, "spine at rest");
}

#[test]
fn zero_length_bone_keeps_its_parent_position() {
    let text = "HIERARCHY\nROOT a\n{\nOFFSET 1 2 3\nCHANNELS 3 Zrotation Xrotation Yrotation\n\
                JOINT b\n{\nOFFSET 0 0 0\nCHANNELS 3 Zrotation Xrotation Yrotation\n\
                End Site\n{\nOFFSET 0 4 0\n}\n}\n}\nMOTION\nFrames: 1\nFrame Time: 0.1\n\
                0 0 90 0 0 0\n";
    let bvh = styledb::bvh::from_str(text, "zero.bvh").unwrap();
    let m = styledb::Motion::from_bvh(bvh, "zero.bvh").unwrap();
    let poses = forward_clip(&m.skeleton, &m.clip);
    let gp = poses.global_positions(0);
    assert_vec_close(gp[1], gp[0], TOL, "zero-length bone");
    assert_close(m.skeleton.bone_length(1), 0.0, 0.0, "bone length");
    // Yrotation 90 on the root: the End Site's +Y stays +Y.
    let ends = end_site_positions(&m.skeleton, gp, poses.global_rotations(0));
    assert_vec_close(ends[0].1, DVec3::new(1.0, 6.0, 3.0), TOL, "end site");
}

//! The BVH reader on malformed and unusual-but-valid input.
//!
//! Every rejection asserts the whole `file:line:col: message` string, so a moved column or a
//! reworded message fails here. Every acceptance compares the parsed result with the plain
//! form of the same file.

use styledb::bvh::{self, Bvh, BvhError, Channel};

/// Line numbers below refer to this text (1-based).
const BASE: &str = "\
HIERARCHY
ROOT Hips
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT Spine
  {
    OFFSET 0 10 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    End Site
    {
      OFFSET 0 5 0
    }
  }
}
MOTION
Frames: 2
Frame Time: 0.033333
0 90 0 0 0 0 10 20 30
1 91 0 5 0 0 11 21 31
";

/// `BASE` with the single occurrence of `from` replaced by `to`.
#[track_caller]
fn base_with(from: &str, to: &str) -> String {
    assert_eq!(
        BASE.matches(from).count(),
        1,
        "{from:?} must occur once in BASE"
    );
    BASE.replacen(from, to, 1)
}

/// The error `text` is rejected with, as displayed; fails unless it is a located syntax error.
#[track_caller]
fn error_of(text: &str) -> String {
    match bvh::from_str(text, "t.bvh") {
        Ok(b) => panic!("expected an error, parsed {b:?}"),
        Err(e @ BvhError::Syntax { .. }) => e.to_string(),
        Err(e) => panic!("expected a syntax error, got {e:?}"),
    }
}

#[track_caller]
fn assert_rejects(text: &str, expected: &str) {
    assert_eq!(error_of(text), expected, "input:\n{text}");
}

#[track_caller]
fn parse(text: &str) -> Bvh {
    bvh::from_str(text, "t.bvh").unwrap_or_else(|e| panic!("{e}\ninput:\n{text}"))
}

fn base() -> Bvh {
    parse(BASE)
}

#[test]
fn base_parses_as_written() {
    let b = base();
    assert_eq!(b.joints.len(), 2);
    assert_eq!(b.joints[0].name, "Hips");
    assert_eq!(b.joints[0].parent, None);
    assert_eq!(b.joints[1].name, "Spine");
    assert_eq!(b.joints[1].parent, Some(0));
    assert_eq!(b.joints[1].offset, [0.0, 10.0, 0.0]);
    assert_eq!(b.joints[1].end_site, Some([0.0, 5.0, 0.0]));
    assert_eq!(
        b.joints[1].channels,
        [Channel::Zrotation, Channel::Xrotation, Channel::Yrotation]
    );
    assert_eq!(b.frame_count, 2);
    assert_eq!(b.frame_time, 0.033333);
    assert_eq!(
        b.frame(1),
        [1.0, 91.0, 0.0, 5.0, 0.0, 0.0, 11.0, 21.0, 31.0]
    );
}

// ---------------------------------------------------------------------------------------------
// Rejections
// ---------------------------------------------------------------------------------------------

#[test]
fn empty_file() {
    assert_rejects("", "t.bvh:1:1: expected HIERARCHY, found an empty file");
}

#[test]
fn whitespace_only_file() {
    assert_rejects(
        "  \n\t\r\n   \n",
        "t.bvh:1:1: expected HIERARCHY, found an empty file",
    );
}

#[test]
fn missing_hierarchy() {
    assert_rejects(
        &base_with("HIERARCHY\n", ""),
        "t.bvh:1:1: expected HIERARCHY, found 'ROOT'",
    );
}

#[test]
fn hierarchy_keyword_only() {
    // End-of-file errors point just past the text of the last line.
    assert_rejects(
        "HIERARCHY\n",
        "t.bvh:1:10: expected ROOT, found end of file",
    );
}

#[test]
fn truncated_motion_data() {
    // Just past the last frame's text: where more data was expected.
    let expected = "t.bvh:20:22: expected 3 frames ('Frames:' at line 17), found 2: the motion \
                    data is truncated";
    assert_rejects(&base_with("Frames: 2", "Frames: 3"), expected);
    // Without a final newline the position is the same.
    assert_rejects(base_with("Frames: 2", "Frames: 3").trim_end(), expected);
}

#[test]
fn frame_with_too_few_values() {
    // Line 20 is `1 91 0 5 0 0 11 21` (18 bytes): the column is just past its end.
    assert_rejects(
        &base_with("11 21 31", "11 21"),
        "t.bvh:20:19: expected 9 values in frame 2, found 8",
    );
}

#[test]
fn frame_with_too_many_values() {
    assert_rejects(
        &base_with("11 21 31", "11 21 31 41 51"),
        "t.bvh:20:23: expected 9 values in frame 2, found more, starting with '41'",
    );
}

#[test]
fn non_number_value() {
    assert_rejects(
        &base_with("11 21 31", "11 abc 31"),
        "t.bvh:20:17: expected a finite number (value 8 of frame 2), found 'abc'",
    );
    assert_rejects(
        &base_with("11 21 31", "11 21,5 31"),
        "t.bvh:20:17: expected a finite number (value 8 of frame 2), found '21,5'",
    );
    assert_rejects(
        &base_with("0 90 0", "0 0x5A 0"),
        "t.bvh:19:3: expected a finite number (value 2 of frame 1), found '0x5A'",
    );
}

#[test]
fn nan_value() {
    assert_rejects(
        &base_with("11 21 31", "11 nan 31"),
        "t.bvh:20:17: expected a finite number (value 8 of frame 2), found 'nan'",
    );
    assert_rejects(
        &base_with("11 21 31", "11 21 NaN"),
        "t.bvh:20:20: expected a finite number (value 9 of frame 2), found 'NaN'",
    );
    assert_rejects(
        &base_with("OFFSET 0 10 0", "OFFSET 0 nan 0"),
        "t.bvh:8:14: expected an OFFSET value of joint 'Spine' (a finite number), found 'nan'",
    );
}

#[test]
fn inf_value() {
    assert_rejects(
        &base_with("11 21 31", "11 inf 31"),
        "t.bvh:20:17: expected a finite number (value 8 of frame 2), found 'inf'",
    );
    assert_rejects(
        &base_with("11 21 31", "11 -infinity 31"),
        "t.bvh:20:17: expected a finite number (value 8 of frame 2), found '-infinity'",
    );
    // A number too large for f64 overflows to infinity and is rejected the same way.
    assert_rejects(
        &base_with("11 21 31", "11 1e309 31"),
        "t.bvh:20:17: expected a finite number (value 8 of frame 2), found '1e309'",
    );
    assert_rejects(
        &base_with("OFFSET 0 5 0", "OFFSET 0 5 -1e309"),
        "t.bvh:12:18: expected an OFFSET value of the End Site of 'Spine' (a finite number), \
         found '-1e309'",
    );
}

#[test]
fn unknown_channel_name() {
    assert_rejects(
        &base_with("3 Zrotation Xrotation", "3 Zrotation Wrotation"),
        "t.bvh:9:26: expected a channel name (Xposition, Yposition, Zposition, Xrotation, \
         Yrotation or Zrotation) in joint 'Spine', found 'Wrotation'",
    );
}

#[test]
fn channel_count_above_six() {
    assert_rejects(
        &base_with("CHANNELS 3", "CHANNELS 7"),
        "t.bvh:9:14: expected a channel count from 0 to 6 in joint 'Spine', found '7'",
    );
    assert_rejects(
        &base_with("CHANNELS 3", "CHANNELS -1"),
        "t.bvh:9:14: expected a channel count from 0 to 6 in joint 'Spine', found '-1'",
    );
}

#[test]
fn duplicate_channel() {
    assert_rejects(
        &base_with(
            "Zrotation Xrotation Yrotation\n    End",
            "Zrotation Xrotation ZROTATION\n    End",
        ),
        "t.bvh:9:36: expected each channel once in joint 'Spine', found Zrotation twice",
    );
}

#[test]
fn missing_closing_brace_at_eof() {
    // The text ends right after the `}` that closes Spine (line 14), so Hips is still open.
    let text = &BASE[..BASE.find("}\nMOTION").unwrap()];
    assert_rejects(
        text,
        "t.bvh:14:4: expected '}' closing joint 'Hips' (opened at line 2), found end of file",
    );
}

#[test]
fn missing_closing_brace_before_motion() {
    assert_rejects(
        &base_with("  }\n}\nMOTION", "  }\nMOTION"),
        "t.bvh:15:1: expected OFFSET, CHANNELS, JOINT, End Site or '}', found 'MOTION'",
    );
}

#[test]
fn extra_closing_brace() {
    assert_rejects(
        &base_with("}\nMOTION", "}\n}\nMOTION"),
        "t.bvh:16:1: expected ROOT or MOTION, found '}'",
    );
}

#[test]
fn missing_offset() {
    assert_rejects(
        &base_with("    OFFSET 0 10 0\n", ""),
        "t.bvh:13:3: expected OFFSET in joint 'Spine' before '}'",
    );
    assert_rejects(
        &base_with("  OFFSET 0 0 0\n", ""),
        "t.bvh:14:1: expected OFFSET in joint 'Hips' before '}'",
    );
}

#[test]
fn short_offset() {
    assert_rejects(
        &base_with("OFFSET 0 10 0", "OFFSET 0 10"),
        "t.bvh:9:5: expected an OFFSET value of joint 'Spine' (a finite number), found 'CHANNELS'",
    );
}

#[test]
fn negative_frame_time() {
    assert_rejects(
        &base_with("0.033333", "-0.033333"),
        "t.bvh:18:13: expected a positive frame time in seconds after 'Frame Time:', found \
         '-0.033333'",
    );
}

#[test]
fn zero_frame_time() {
    assert_rejects(
        &base_with("0.033333", "0"),
        "t.bvh:18:13: expected a positive frame time in seconds after 'Frame Time:', found '0'",
    );
    assert_rejects(
        &base_with("0.033333", "0.0e0"),
        "t.bvh:18:13: expected a positive frame time in seconds after 'Frame Time:', found '0.0e0'",
    );
}

#[test]
fn non_finite_frame_time() {
    assert_rejects(
        &base_with("0.033333", "nan"),
        "t.bvh:18:13: expected a positive frame time in seconds after 'Frame Time:', found 'nan'",
    );
}

#[test]
fn non_integer_frame_count() {
    assert_rejects(
        &base_with("Frames: 2", "Frames: 2.5"),
        "t.bvh:17:9: expected a whole number of frames after 'Frames:', found '2.5'",
    );
    assert_rejects(
        &base_with("Frames: 2", "Frames: 2e0"),
        "t.bvh:17:9: expected a whole number of frames after 'Frames:', found '2e0'",
    );
    assert_rejects(
        &base_with("Frames: 2", "Frames: -2"),
        "t.bvh:17:9: expected a whole number of frames after 'Frames:', found '-2'",
    );
}

#[test]
fn frame_count_too_large_for_usize() {
    // Regression: a count too large to hold was called "not a whole number".
    assert_rejects(
        &base_with("Frames: 2", "Frames: 99999999999999999999"),
        "t.bvh:17:9: expected at most 10000000 frames after 'Frames:', found \
         '99999999999999999999'",
    );
    // Regression (fuzzing): a file without channels declaring 10^11 frames made the reader
    // loop, and the clip allocate, for each of them.
    assert_rejects(
        "HIERARCHY\nROOT A\n{\n\tOFFSET 0 0 0\n}\nMOTION\nFrames: 100000000000\nFrame Time: 1\n",
        "t.bvh:7:9: expected at most 10000000 frames after 'Frames:', found '100000000000'",
    );
}

#[test]
fn missing_frame_labels() {
    // Regression: the message showed the label lowercased and glued ('frametime:').
    assert_rejects(
        &base_with("Frames: 2\n", ""),
        "t.bvh:17:1: expected 'Frames:', found 'Frame Time:'",
    );
    assert_rejects(
        &base_with("Frame Time: 0.033333\n", ""),
        "t.bvh:18:1: expected 'Frame Time:', found '0'",
    );
    assert_rejects(
        &base_with("Frames: 2\n", "Frames:\n"),
        "t.bvh:18:1: expected a whole number of frames after 'Frames:', found 'Frame'",
    );
}

#[test]
fn junk_after_frame_time() {
    // Regression: the column was the space before '30'.
    assert_rejects(
        &base_with("0.033333", "0.033333 30"),
        "t.bvh:18:22: expected the end of the 'Frame Time:' line, found '30'",
    );
}

#[test]
fn extra_data_after_last_frame() {
    assert_rejects(
        &format!("{BASE}2 92 0 0 0 0 12 22 32\n"),
        "t.bvh:21:1: expected end of file after 2 frames ('Frames:' at line 17), found '2'",
    );
    assert_rejects(
        &format!("{BASE}\n\n   trailing words\n"),
        "t.bvh:23:4: expected end of file after 2 frames ('Frames:' at line 17), found \
         'trailing'",
    );
}

#[test]
fn extra_data_after_zero_channel_frames() {
    let text = "HIERARCHY\nROOT A\n{\n OFFSET 0 0 0\n CHANNELS 0\n}\nMOTION\nFrames: 3\n\
                Frame Time: 0.1\n\n7\n";
    assert_rejects(
        text,
        "t.bvh:11:1: expected end of file after 3 frames ('Frames:' at line 8), found '7'",
    );
}

#[test]
fn root_nested_inside_joint() {
    assert_rejects(
        &base_with("JOINT Spine", "ROOT Spine"),
        "t.bvh:6:3: expected JOINT inside a joint block, found 'ROOT'",
    );
}

#[test]
fn joint_outside_root() {
    assert_rejects(
        &base_with("ROOT Hips", "JOINT Hips"),
        "t.bvh:2:1: expected ROOT, found 'JOINT'",
    );
}

#[test]
fn end_site_without_offset() {
    assert_rejects(
        &base_with("      OFFSET 0 5 0\n", ""),
        "t.bvh:12:5: expected OFFSET in End Site, found '}'",
    );
}

#[test]
fn end_site_with_four_values() {
    assert_rejects(
        &base_with("OFFSET 0 5 0", "OFFSET 0 5 0 7"),
        "t.bvh:12:20: expected '}' closing End Site, found '7'",
    );
}

#[test]
fn end_without_site() {
    assert_rejects(
        &base_with("End Site", "End"),
        "t.bvh:11:5: expected Site after End, found '{'",
    );
}

#[test]
fn second_offset_channels_or_end_site() {
    assert_rejects(
        &base_with("OFFSET 0 10 0\n", "OFFSET 0 10 0\n    OFFSET 1 1 1\n"),
        "t.bvh:9:5: expected one OFFSET in joint 'Spine', found a second",
    );
    assert_rejects(
        &base_with(
            "Xrotation Yrotation\n    End",
            "Xrotation Yrotation\nCHANNELS 0\n    End",
        ),
        "t.bvh:10:1: expected one CHANNELS line in joint 'Spine', found a second",
    );
    assert_rejects(
        &base_with(
            "    End Site\n",
            "    End Site { OFFSET 1 1 1 }\n    End Site\n",
        ),
        "t.bvh:11:5: expected one End Site in joint 'Spine', found a second",
    );
}

#[test]
fn unknown_keyword_in_joint() {
    assert_rejects(
        &base_with("    OFFSET 0 10 0\n", "    OFFSET 0 10 0\n    ROTATION 1\n"),
        "t.bvh:9:5: expected OFFSET, CHANNELS, JOINT, End Site or '}', found 'ROTATION'",
    );
}

#[test]
fn joint_without_name() {
    assert_rejects(
        &base_with("JOINT Spine", "JOINT"),
        "t.bvh:7:3: expected a joint name after JOINT, found '{'",
    );
    assert_rejects(
        &base_with("ROOT Hips\n{", "ROOT {"),
        "t.bvh:2:6: expected a joint name after ROOT, found '{'",
    );
}

#[test]
fn hierarchy_without_motion() {
    assert_rejects(
        &BASE[..BASE.find("MOTION").unwrap()],
        "t.bvh:15:2: expected ROOT or MOTION, found end of file",
    );
}

#[test]
fn long_tokens_are_cut_short_in_messages() {
    let long = "x".repeat(100);
    assert_rejects(
        &base_with("11 21 31", &format!("11 {long} 31")),
        &format!(
            "t.bvh:20:17: expected a finite number (value 8 of frame 2), found '{}…'",
            "x".repeat(40)
        ),
    );
}

#[test]
fn crlf_errors_are_placed_as_with_lf() {
    let crlf = |s: String| s.replace('\n', "\r\n");
    assert_rejects(
        &crlf(base_with("11 21 31", "11 21")),
        "t.bvh:20:19: expected 9 values in frame 2, found 8",
    );
    assert_rejects(
        &crlf(base_with("11 21 31", "11 abc 31")),
        "t.bvh:20:17: expected a finite number (value 8 of frame 2), found 'abc'",
    );
    assert_rejects(
        &crlf(base_with("CHANNELS 3", "CHANNELS 7")),
        "t.bvh:9:14: expected a channel count from 0 to 6 in joint 'Spine', found '7'",
    );
}

#[test]
fn file_name_comes_first() {
    let e = bvh::from_str("", "some/dir/walk 01.bvh").unwrap_err();
    assert_eq!(
        e.to_string(),
        "some/dir/walk 01.bvh:1:1: expected HIERARCHY, found an empty file"
    );
}

// ---------------------------------------------------------------------------------------------
// Acceptance
// ---------------------------------------------------------------------------------------------

#[test]
fn keywords_in_any_case() {
    let lower = BASE
        .replace("HIERARCHY", "hierarchy")
        .replace("ROOT", "root")
        .replace("JOINT", "joint")
        .replace("OFFSET", "offset")
        .replace("CHANNELS", "channels")
        .replace("End Site", "End site")
        .replace("MOTION", "motion")
        .replace("Frames:", "frames:")
        .replace("Frame Time:", "FRAME time:");
    assert_eq!(parse(&lower), base());
    let upper = BASE
        .replace("End Site", "END SITE")
        .replace("Xposition", "XPOSITION")
        .replace("Zrotation", "zrotation");
    assert_eq!(parse(&upper), base());
}

#[test]
fn tabs_as_separators() {
    assert_eq!(parse(&BASE.replace(' ', "\t")), base());
    assert_eq!(parse(&BASE.replace(' ', " \t ")), base());
}

#[test]
fn crlf_line_endings() {
    assert_eq!(parse(&BASE.replace('\n', "\r\n")), base());
}

#[test]
fn blank_lines_between_frames_and_after_the_last() {
    let text = base_with("10 20 30\n", "10 20 30\n\n   \n\t\n").replace("31\n", "31\n\n  \n");
    assert_eq!(parse(&text), base());
}

#[test]
fn indented_frames_and_trailing_spaces() {
    let text = base_with("0 90 0 0 0 0 10 20 30\n", "\t  0 90 0 0 0 0 10 20 30   \n");
    assert_eq!(parse(&text), base());
}

#[test]
fn scientific_notation() {
    let b = parse(
        &base_with("11 21 31", "1.5e-3 -2E+02 3e0").replace("OFFSET 0 10 0", "OFFSET 0 1E1 0"),
    );
    assert_eq!(b.frame(1)[6..], [1.5e-3, -200.0, 3.0]);
    assert_eq!(b.joints[1].offset, [0.0, 10.0, 0.0]);
    let b = parse(&base_with("0 90 0", "+0 .5 5."));
    assert_eq!(b.frame(0)[..3], [0.0, 0.5, 5.0]);
}

#[test]
fn frame_time_with_many_digits() {
    let b = parse(&base_with("0.033333", "0.03333333333333333333333333333"));
    assert_eq!(b.frame_time, 1.0 / 30.0);
    let b = parse(&base_with("0.033333", "8.333333333333333e-3"));
    assert_eq!(b.frame_time, 1.0 / 120.0);
}

#[test]
fn frame_labels_spaced_oddly() {
    for (from, to) in [
        ("Frames: 2", "Frames:2"),
        ("Frames: 2", "Frames :  2"),
        ("Frames: 2", "Frames:\t2"),
        ("Frames: 2", "Frames:\n2"),
        ("Frame Time: 0.033333", "Frame Time :0.033333"),
        ("Frame Time: 0.033333", "FrameTime: 0.033333"),
        ("Frame Time: 0.033333", "Frame Time:0.033333"),
        ("Frame Time: 0.033333", "Frame   Time  :   0.033333   "),
        ("Frame Time: 0.033333", "Frame\nTime:\n0.033333"),
    ] {
        let text = base_with(from, to);
        assert_eq!(parse(&text), base(), "{to:?}");
    }
    let b = parse(&base_with(
        "Frames: 2\nFrame Time: 0.033333",
        "Frames: 2 Frame Time: 0.05",
    ));
    assert_eq!((b.frame_count, b.frame_time), (2, 0.05));
}

#[test]
fn zero_channel_joints() {
    let strip = |s: String| s.replace(" 10 20 30", "").replace(" 11 21 31", "");
    for text in [
        strip(base_with(
            "CHANNELS 3 Zrotation Xrotation Yrotation",
            "CHANNELS 0",
        )),
        // No CHANNELS line at all means no channels.
        strip(base_with(
            "    CHANNELS 3 Zrotation Xrotation Yrotation\n",
            "",
        )),
    ] {
        let b = parse(&text);
        assert!(b.joints[1].channels.is_empty());
        assert_eq!(b.channel_count(), 6);
        assert_eq!(b.frame(1), [1.0, 91.0, 0.0, 5.0, 0.0, 0.0]);
    }
}

#[test]
fn all_joints_without_channels() {
    let text = "HIERARCHY\nROOT A\n{\n OFFSET 1 2 3\n CHANNELS 0\n}\nMOTION\nFrames: 3\n\
                Frame Time: 0.1\n";
    let b = parse(text);
    assert_eq!(
        (b.frame_count, b.channel_count(), b.values.len()),
        (3, 0, 0)
    );
    // Blank lines where the frames would be are fine too.
    assert_eq!(parse(&format!("{text}\n\n\n")), b);
}

#[test]
fn position_channels_on_a_non_root_joint() {
    let text = base_with(
        "CHANNELS 3 Zrotation",
        "CHANNELS 6 Xposition Yposition Zposition Zrotation",
    )
    .replace(" 10 20 30", " 0 10 0 10 20 30")
    .replace(" 11 21 31", " 0.5 10 0 11 21 31");
    let b = parse(&text);
    assert_eq!(b.joints[1].channels.len(), 6);
    assert_eq!(b.frame(1)[6..], [0.5, 10.0, 0.0, 11.0, 21.0, 31.0]);
}

#[test]
fn multiple_roots() {
    let text = base_with(
        "}\nMOTION",
        "}\nROOT Prop\n{\n  OFFSET 1 2 3\n  CHANNELS 1 Yrotation\n  End Site\n  {\n    OFFSET 0 1 0\n  }\n}\nMOTION",
    )
    .replace(" 10 20 30", " 10 20 30 7")
    .replace(" 11 21 31", " 11 21 31 8");
    let b = parse(&text);
    assert_eq!(b.joints.len(), 3);
    assert_eq!(b.joints[2].name, "Prop");
    assert_eq!(b.joints[2].parent, None);
    assert_eq!(b.joints[2].offset, [1.0, 2.0, 3.0]);
    assert_eq!(b.joints[2].end_site, Some([0.0, 1.0, 0.0]));
    assert_eq!(b.frame(1)[9], 8.0);
}

#[test]
fn joint_names_with_spaces() {
    let b = parse(&base_with("JOINT Spine", "JOINT Left Upper Arm"));
    assert_eq!(b.joints[1].name, "Left Upper Arm");
    // Runs of spaces or tabs inside a name become one space.
    let b = parse(&base_with("JOINT Spine", "JOINT Left  \tUpper Arm  "));
    assert_eq!(b.joints[1].name, "Left Upper Arm");
    // A `{` glued to the name ends it.
    let b = parse(&base_with("JOINT Spine\n  {", "JOINT Spine{"));
    assert_eq!(b, base());
    // Names are not restricted to ASCII.
    let b = parse(&base_with("JOINT Spine", "JOINT Épine_1"));
    assert_eq!(b.joints[1].name, "Épine_1");
}

#[test]
fn zero_frame_file() {
    let header = &BASE[..BASE.find("0 90").unwrap()];
    let text = header.replace("Frames: 2", "Frames: 0");
    let b = parse(&text);
    assert_eq!((b.frame_count, b.values.len()), (0, 0));
    assert_eq!(b.joints, base().joints);
    // Without the final newline, and with blank lines after the header.
    assert_eq!(parse(text.trim_end()), b);
    assert_eq!(parse(&format!("{text}\n  \n")), b);
}

#[test]
fn duplicate_joint_names_are_the_skeleton_s_business() {
    // The reader keeps what the file says; building the skeleton is what rejects it.
    let b = parse(&base_with("JOINT Spine", "JOINT Hips"));
    let e = styledb::Motion::from_bvh(b, "t.bvh").unwrap_err();
    assert_eq!(
        e.to_string(),
        "t.bvh: joint name 'Hips' is used by joints 0 and 1; names must be unique"
    );
}

#[test]
fn invalid_utf8_in_a_name_is_replaced() {
    let mut bytes = BASE.as_bytes().to_vec();
    let at = BASE.find("Spine").unwrap();
    bytes[at] = 0xff;
    let b = bvh::from_bytes(&bytes, "t.bvh").unwrap();
    assert_eq!(b.joints[1].name, "\u{fffd}pine");
}

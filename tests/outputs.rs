//! Outputs of the real binary: glTF files, batches into folders, `-o` checks, and a CLI that
//! explains itself.

mod common;

use common::{fails, ok, sample, styledb};
use glam::{DQuat, DVec3};

/// The JSON and binary chunks of a `.glb`.
fn glb_chunks(bytes: &[u8]) -> (gltf_json::Root, Vec<u8>) {
    assert_eq!(&bytes[0..4], b"glTF");
    let word = |at: usize| u32::from_le_bytes(bytes[at..at + 4].try_into().unwrap()) as usize;
    assert_eq!(word(4), 2, "glTF version");
    assert_eq!(word(8), bytes.len(), "total length");
    let json_len = word(12);
    assert_eq!(&bytes[16..20], b"JSON");
    let root = gltf_json::Root::from_slice(&bytes[20..20 + json_len]).expect("glTF JSON parses");
    let bin_at = 20 + json_len;
    let bin_len = word(bin_at);
    assert_eq!(&bytes[bin_at + 4..bin_at + 8], b"BIN\0");
    (root, bytes[bin_at + 8..bin_at + 8 + bin_len].to_vec())
}

fn floats(root: &gltf_json::Root, bin: &[u8], accessor: usize) -> Vec<f32> {
    let a = &root.accessors[accessor];
    let view = &root.buffer_views[a.buffer_view.unwrap().value()];
    let start = view.byte_offset.map_or(0, |o| o.0 as usize);
    let len = view.byte_length.0 as usize;
    bin[start..start + len]
        .chunks(4)
        .map(|c| f32::from_le_bytes(c.try_into().unwrap()))
        .collect()
}

/// World joint positions at `frame` from the glTF nodes and animation alone.
fn gltf_positions(root: &gltf_json::Root, bin: &[u8], joints: usize, frame: usize) -> Vec<DVec3> {
    let mut translation: Vec<DVec3> = root.nodes[..joints]
        .iter()
        .map(|n| {
            let t = n.translation.unwrap_or([0.0; 3]);
            DVec3::new(t[0].into(), t[1].into(), t[2].into())
        })
        .collect();
    let mut rotation = vec![DQuat::IDENTITY; joints];
    let animation = &root.animations[0];
    for channel in &animation.channels {
        let sampler = &animation.samplers[channel.sampler.value()];
        let values = floats(root, bin, sampler.output.value());
        let node = channel.target.node.value();
        match channel.target.path.as_ref().unwrap() {
            gltf_json::animation::Property::Translation => {
                let v = &values[3 * frame..3 * frame + 3];
                translation[node] = DVec3::new(v[0].into(), v[1].into(), v[2].into());
            }
            gltf_json::animation::Property::Rotation => {
                let v = &values[4 * frame..4 * frame + 4];
                rotation[node] =
                    DQuat::from_xyzw(v[0].into(), v[1].into(), v[2].into(), v[3].into());
            }
            other => panic!("unexpected channel {other:?}"),
        }
    }
    // Parents from the node hierarchy.
    let mut parent = vec![None; joints];
    for (i, n) in root.nodes[..joints].iter().enumerate() {
        for c in n.children.iter().flatten() {
            parent[c.value()] = Some(i);
        }
    }
    let mut position = vec![DVec3::ZERO; joints];
    let mut global = vec![DQuat::IDENTITY; joints];
    for j in 0..joints {
        match parent[j] {
            None => {
                position[j] = translation[j];
                global[j] = rotation[j];
            }
            Some(p) => {
                assert!(p < j, "parents come first");
                position[j] = position[p] + global[p] * translation[j];
                global[j] = global[p] * rotation[j];
            }
        }
    }
    position
}

#[test]
fn convert_to_glb_writes_a_skinned_animation_with_our_world_positions() {
    let dir = tempfile::tempdir().unwrap();
    let input = sample("walk_neutral.bvh");
    let (_, err) = ok(styledb(dir.path())
        .arg("convert")
        .arg(&input)
        .args(["-o", "walk.glb"]));
    assert!(err.contains("wrote walk.glb (glb)"), "{err}");
    let (root, bin) = glb_chunks(&std::fs::read(dir.path().join("walk.glb")).unwrap());
    let motion = styledb::read_motion(&input).unwrap();
    let n = motion.skeleton.joint_count();
    let names: Vec<&str> = root.nodes[..n]
        .iter()
        .map(|node| node.name.as_deref().unwrap())
        .collect();
    assert_eq!(names, motion.skeleton.names());
    assert_eq!(root.skins[0].joints.len(), n);
    assert!(
        root.nodes
            .iter()
            .any(|node| node.mesh.is_some() && node.skin.is_some())
    );
    let frames = motion.clip.frame_count();
    let times = floats(&root, &bin, root.animations[0].samplers[0].input.value());
    assert_eq!(times.len(), frames);
    assert!((times[1] as f64 - motion.clip.frame_time()).abs() < 1e-6);
    let poses = styledb::kinematics::forward_clip(&motion.skeleton, &motion.clip);
    for frame in [0, frames / 2, frames - 1] {
        let ours = poses.global_positions(frame);
        let theirs = gltf_positions(&root, &bin, n, frame);
        for (j, (a, b)) in ours.iter().zip(&theirs).enumerate() {
            assert!(
                (*a - *b).length() < 1e-3,
                "frame {frame} joint {}: {a} vs {b}",
                motion.skeleton.names()[j]
            );
        }
    }
}

#[test]
fn convert_to_gltf_embeds_the_buffer_and_refuses_to_write_over_its_input() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::copy(sample("run_neutral.bvh"), dir.path().join("run.bvh")).unwrap();
    ok(styledb(dir.path()).args(["convert", "run.bvh", "-o", "run.gltf"]));
    let text = std::fs::read_to_string(dir.path().join("run.gltf")).unwrap();
    let root = gltf_json::Root::from_str(&text).unwrap();
    let uri = root.buffers[0].uri.as_deref().unwrap();
    let payload = uri
        .strip_prefix("data:application/octet-stream;base64,")
        .unwrap();
    assert_eq!(
        payload.len(),
        (root.buffers[0].byte_length.0 as usize).div_ceil(3) * 4
    );
    let before = std::fs::read(dir.path().join("run.bvh")).unwrap();
    let (_, err) = fails(styledb(dir.path()).args(["convert", "run.bvh", "-o", "./run.bvh"]));
    assert!(err.contains("writing ./run.bvh: that is an input"), "{err}");
    assert_eq!(std::fs::read(dir.path().join("run.bvh")).unwrap(), before);
    ok(styledb(dir.path()).args(["convert", "run.bvh", "-o", "run.bvh", "--force"]));
    let (_, err) = fails(styledb(dir.path()).args(["convert", "run.bvh", "-o", "no/such/x.glb"]));
    assert!(
        err.contains("writing no/such/x.glb: the folder no/such does not exist"),
        "{err}"
    );
}

#[test]
fn apply_to_standard_output_writes_bvh_there() {
    let dir = tempfile::tempdir().unwrap();
    ok(styledb(dir.path())
        .args(["extract", "--base"])
        .arg(sample("walk_neutral.bvh"))
        .arg("--reference")
        .arg(sample("walk_tired.bvh"))
        .args(["-o", "tired.sfeat"]));
    let (out, err) = ok(styledb(dir.path())
        .args(["apply", "--feature", "tired.sfeat", "-o", "-"])
        .arg(sample("run_neutral.bvh")));
    let bvh = styledb::bvh::from_str(&out, "stdout").expect("stdout is a BVH file");
    assert!(bvh.frame_count > 10);
    assert!(err.contains("wrote standard output"), "{err}");
    // Without -q the keytimes used are noted on stderr; with it they are not.
    assert!(err.contains("keytimes"), "{err}");
    let (_, err) = ok(styledb(dir.path())
        .args(["apply", "-q", "--feature", "tired.sfeat", "-o", "x.bvh"])
        .arg(sample("run_neutral.bvh")));
    assert!(!err.contains("keytimes"), "{err}");
}

#[test]
fn apply_to_a_folder_styles_every_input_and_skips_a_bad_one() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::create_dir(d.join("in")).unwrap();
    for name in ["run_neutral", "walkback_neutral"] {
        std::fs::copy(
            sample(&format!("{name}.bvh")),
            d.join(format!("in/{name}.bvh")),
        )
        .unwrap();
    }
    std::fs::write(d.join("in/broken.bvh"), "HIERARCHY\nROOT a\n{\n").unwrap();
    ok(styledb(d)
        .args(["extract", "--base"])
        .arg(sample("walk_neutral.bvh"))
        .arg("--reference")
        .arg(sample("walk_tired.bvh"))
        .args(["-o", "tired.sfeat"]));
    let (_, err) =
        fails(styledb(d).args(["apply", "--feature", "tired.sfeat", "in", "-o", "out/"]));
    assert!(err.contains("skipped in/broken.bvh"), "{err}");
    assert!(err.contains("styled 2 of 3 files into out/"), "{err}");
    assert!(err.contains("1 of 3 files failed"), "{err}");
    for name in ["run_neutral_tired.bvh", "walkback_neutral_tired.bvh"] {
        let m = styledb::read_motion(d.join("out").join(name)).unwrap();
        assert!(m.clip.frame_count() > 10, "{name}");
    }
    assert!(!d.join("out/broken_tired.bvh").exists());
    // As glTF, from files and a folder.
    std::fs::remove_file(d.join("in/broken.bvh")).unwrap();
    let (_, err) = ok(styledb(d)
        .args([
            "apply",
            "--feature",
            "tired.sfeat",
            "in/",
            "-o",
            "glb/",
            "--format",
            "glb",
        ])
        .arg(sample("walk_sad.bvh")));
    assert!(err.contains("styled 3 of 3 files"), "{err}");
    let (root, _) = glb_chunks(&std::fs::read(d.join("glb/walk_sad_tired.glb")).unwrap());
    assert_eq!(root.animations.len(), 1);
    // Several inputs need a folder; a file output is refused before any work.
    let (_, err) = fails(styledb(d).args([
        "apply",
        "--feature",
        "tired.sfeat",
        "in/run_neutral.bvh",
        "in/walkback_neutral.bvh",
        "-o",
        "both.bvh",
    ]));
    assert!(err.contains("2 inputs need an output folder"), "{err}");
    assert!(!d.join("both.bvh").exists());
}

#[test]
fn query_styles_a_folder_and_suggests_a_near_style_name() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    ok(styledb(d)
        .args(["add", "--db", "lib.sqlite", "--style", "tired", "--base"])
        .arg(sample("walk_neutral.bvh"))
        .arg("--reference")
        .arg(sample("walk_tired.bvh")));
    std::fs::create_dir(d.join("in")).unwrap();
    for name in ["run_neutral", "walkback_neutral"] {
        std::fs::copy(
            sample(&format!("{name}.bvh")),
            d.join(format!("in/{name}.bvh")),
        )
        .unwrap();
    }
    let (_, err) = ok(styledb(d).args([
        "query",
        "--db",
        "lib.sqlite",
        "--style",
        "tired",
        "in",
        "-o",
        "out/",
        "--format",
        "gltf",
    ]));
    assert!(err.contains("styled 2 of 2 files into out/"), "{err}");
    assert!(d.join("out/run_neutral_tired.gltf").is_file());
    assert!(d.join("out/walkback_neutral_tired.gltf").is_file());
    let (_, err) = fails(styledb(d).args([
        "query",
        "--db",
        "lib.sqlite",
        "--style",
        "tird",
        "in/run_neutral.bvh",
        "-o",
        "x.bvh",
    ]));
    assert!(err.contains("did you mean 'tired'?"), "{err}");
    let (_, err) = fails(styledb(d).args([
        "query",
        "--db",
        "lib.sqlite",
        "--style",
        "tired",
        "--top",
        "3",
        "in/run_neutral.bvh",
        "-o",
        "x.bvh",
    ]));
    assert!(err.contains("--explain"), "{err}");
}

/// The subcommand names, from the top-level help.
fn subcommands() -> Vec<String> {
    let dir = tempfile::tempdir().unwrap();
    let (help, _) = ok(styledb(dir.path()).arg("--help"));
    let names: Vec<String> = help
        .lines()
        .skip_while(|l| !l.starts_with("Commands:"))
        .skip(1)
        .take_while(|l| l.starts_with("  "))
        .filter_map(|l| l.split_whitespace().next())
        .filter(|n| *n != "help")
        .map(str::to_string)
        .collect();
    assert!(names.len() > 20, "{help}");
    names
}

#[test]
fn every_subcommand_help_ends_with_an_example_and_explains_every_flag() {
    let dir = tempfile::tempdir().unwrap();
    for name in subcommands() {
        let (help, _) = ok(styledb(dir.path()).args([&name, "--help"]));
        let tail: Vec<&str> = help
            .trim_end()
            .lines()
            .rev()
            .take_while(|l| !l.is_empty())
            .collect();
        let example = tail.last().copied().unwrap_or_default();
        assert!(
            example.starts_with("Example"),
            "{name}: help does not end with an example:\n{help}"
        );
        assert!(
            tail.iter()
                .any(|l| l.trim_start().starts_with(&format!("styledb {name}"))),
            "{name}: the example does not run styledb {name}:\n{help}"
        );
        // Short help: one line per option, its text after the flag.
        let (short, _) = ok(styledb(dir.path()).args([&name, "-h"]));
        for line in short
            .lines()
            .skip_while(|l| !l.starts_with("Options:"))
            .skip(1)
        {
            if !line.starts_with("  ") {
                break;
            }
            let described = line
                .trim_start()
                .split_once("  ")
                .is_some_and(|(_, t)| !t.trim().is_empty());
            assert!(described, "{name}: an option without help: {line:?}");
        }
    }
}

#[test]
fn db_is_an_option_of_the_library_commands_only() {
    let dir = tempfile::tempdir().unwrap();
    let library = [
        "init", "add", "list", "show", "remove", "styles", "export", "import", "check", "query",
        "preview", "sheet",
    ];
    for name in subcommands() {
        let (help, _) = ok(styledb(dir.path()).args([&name, "--help"]));
        assert_eq!(
            help.contains("--db"),
            library.contains(&name.as_str()),
            "{name}:\n{help}"
        );
    }
    let (_, err) = fails(
        styledb(dir.path())
            .args(["--db", "x.sqlite", "info"])
            .arg(sample("walk_neutral.bvh")),
    );
    assert!(err.contains("--db is for the library commands"), "{err}");
    assert!(!dir.path().join("x.sqlite").exists());
    // Before or after the subcommand, for the library commands.
    ok(styledb(dir.path()).args(["--db", "a.sqlite", "init"]));
    ok(styledb(dir.path()).args(["init", "--db", "b.sqlite"]));
    assert!(dir.path().join("a.sqlite").exists() && dir.path().join("b.sqlite").exists());
}

#[test]
fn demo_takes_dash_o_like_every_other_command() {
    let dir = tempfile::tempdir().unwrap();
    ok(styledb(dir.path()).args(["demo", "-o", "results"]));
    assert!(dir.path().join("results/report.txt").is_file());
    assert!(dir.path().join("results/runs.png").is_file());
}

#[test]
fn preview_shows_hostile_file_joint_and_style_names_as_text_only() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let evil = "__DATA__<img src=x onerror=alert(1)>\"'<!--<script>";
    let bvh = std::fs::read_to_string(sample("run_neutral.bvh"))
        .unwrap()
        .replacen(
            "JOINT Spine1\n",
            "JOINT Spine1</script><img src=x onerror=alert(2)><!--<script>\n",
            1,
        );
    assert!(bvh.contains("onerror=alert(2)"));
    let input = d.join(format!("{evil}.bvh"));
    std::fs::write(&input, bvh).unwrap();
    ok(styledb(d)
        .args(["add", "-q", "--db", "lib.sqlite", "--style", evil, "--base"])
        .arg(sample("walk_neutral.bvh"))
        .arg("--reference")
        .arg(sample("walk_tired.bvh")));
    ok(styledb(d)
        .args(["preview", "-q", "--db", "lib.sqlite", "--style", evil])
        .arg(&input)
        .args(["-o", "p.html"]));
    let page = std::fs::read_to_string(d.join("p.html")).unwrap();
    // The only markup is the template's: two script elements, no image, no comment opener.
    assert_eq!(page.matches("<script").count(), 2, "{page:.2000}");
    assert_eq!(page.matches("</script").count(), 2);
    assert!(!page.contains("<img") && !page.contains("<!--"));
    // The title is the escaped text; the data still holds the names, escaped for a script.
    assert!(page.contains(
        "<title>styledb preview: __DATA__&lt;img src=x onerror=alert(1)&gt;&quot;&#39;&lt;!--&lt;script&gt;.bvh"
    ));
    assert!(page.contains("Spine1\\u003c/script\\u003e\\u003cimg src=x onerror=alert(2)\\u003e"));
    assert_eq!(page.matches("const DATA = {").count(), 1);
}

#[test]
fn a_root_without_geometry_above_a_positioned_child_is_not_drawn() {
    // As the Bandai files: joint_Root (at the origin) → Hips with its own position channels.
    let text = "HIERARCHY\nROOT joint_Root\n{\n OFFSET 0 0 0\n \
                CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n \
                JOINT Hips\n {\n  OFFSET 0 90 0\n  \
                CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n  \
                JOINT Spine\n  {\n   OFFSET 0 10 0\n   CHANNELS 3 Zrotation Xrotation Yrotation\n   \
                End Site\n   {\n    OFFSET 0 10 0\n   }\n  }\n }\n}\nMOTION\nFrames: 1\n\
                Frame Time: 0.0333333\n0 0 0 0 0 0 800 90 0 0 0 0 0 0 0\n";
    let motion =
        styledb::Motion::from_bvh(styledb::bvh::from_str(text, "t.bvh").unwrap(), "t.bvh").unwrap();
    assert_eq!(
        styledb::picture::body_joints(&motion.skeleton),
        [false, true, true]
    );
    assert_eq!(styledb::picture::bones(&motion.skeleton), [(1, 2)]);
    // The body's centre ignores the root left at the origin.
    let poses = styledb::kinematics::forward_clip(&motion.skeleton, &motion.clip);
    let body = styledb::picture::body_joints(&motion.skeleton);
    let centre = styledb::picture::body_centre(poses.global_positions(0), &body);
    assert!((centre.x - 800.0).abs() < 1e-9, "{centre}");
}

#[test]
fn sheet_draws_every_style_of_the_library_with_its_provenance() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let (_, err) = fails(styledb(d).args(["sheet", "--db", "none.sqlite", "-o", "s.html"]));
    assert!(err.contains("no style library there"), "{err}");
    assert!(!d.join("none.sqlite").exists());
    let evil = "</script><img src=x onerror=alert(3)>";
    for (style, reference) in [("tired", "walk_tired.bvh"), (evil, "walk_happy.bvh")] {
        ok(styledb(d)
            .args([
                "add",
                "-q",
                "--db",
                "lib.sqlite",
                "--style",
                style,
                "--base",
            ])
            .arg(sample("walk_neutral.bvh"))
            .arg("--reference")
            .arg(sample(reference)));
    }
    let (_, err) = ok(styledb(d).args(["sheet", "-q", "--db", "lib.sqlite", "-o", "s.html"]));
    assert!(err.contains("2 styles applied to the sample run"), "{err}");
    let page = std::fs::read_to_string(d.join("s.html")).unwrap();
    assert_eq!(page.matches("<script").count(), 2);
    assert!(!page.contains("<img"));
    let data = page
        .split("const DATA = ")
        .nth(1)
        .and_then(|rest| rest.split(";\n(function").next())
        .unwrap();
    let data: serde_json::Value = serde_json::from_str(data).unwrap();
    let styles: Vec<&str> = data["cards"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["style"].as_str().unwrap())
        .collect();
    assert_eq!(styles, ["input (unstyled)", evil, "tired"]);
    let facts = data["cards"][2]["facts"].to_string();
    assert!(
        facts.contains("walk_neutral.bvh") && facts.contains("walk_tired.bvh"),
        "{facts}"
    );
    assert!(data["cards"][2]["poses"].as_array().unwrap().len() > 10);
}

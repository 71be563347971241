"""Cross-check BVH files written by styledb against Blender's BVH importer.

Run inside Blender (one process handles every job):

    blender -b --factory-startup --python-exit-code 1 \
        --python .ci/blender_check.py -- JOBS.json REPORT.json

JOBS.json is a list of {"bvh": "/abs/file.bvh", "positions": "/abs/file.json"}.
positions.json (written by `styledb positions --json`) holds
    {"joints": [name, ...], "frame_indices": [0, 5, ...],
     "positions": [[[x, y, z], ...per joint], ...per listed frame]}
i.e. world joint origins (bone heads) in the BVH file's own coordinates and
units, frame index 0 being the first frame of the MOTION section.

For every job the scene is emptied, the BVH is imported with
bpy.ops.import_anim.bvh and we check that
  * the armature has exactly one bone per joint, with the same names
    (End Sites must only become bone tails, never bones);
  * the imported action spans frames 1..N (N = "Frames:" of the BVH) with
    one key per frame on every F-curve;
  * for each listed frame f, matrix_world @ pose_bone.head at scene frame f+1,
    mapped back to BVH coordinates, matches our position within
    max(1e-3 * body_size, 1e-4), body_size being the largest bounding-box
    diagonal of the joints over the listed frames.

Axis mapping: we import with axis_forward='Y', axis_up='Z', for which
axis_conversion() is the identity, so Blender world (x, y, z) == BVH (x, y, z)
(Y stays "up" as written in the file). This is asserted at startup and the
armature's world matrix is checked to be the identity after every import.

REPORT.json gets one record per job; a summary line per file and a total
line are printed. Exit status is 1 if any job fails.
"""

import builtins
import json
import math
import os
import sys
import time
import traceback

import addon_utils
import bpy
from bpy_extras.io_utils import axis_conversion
from mathutils import Matrix, Vector

AXIS_FORWARD = "Y"
AXIS_UP = "Z"
REL_TOL = 1e-3
ABS_TOL = 1e-4
BLENDER_MAX_NAME_BYTES = 63


def _setup_importer():
    """Enable io_anim_bvh and patch its 'rU' open() for Python >= 3.11."""
    if not hasattr(bpy.ops.import_anim, "bvh") or "io_anim_bvh" not in bpy.context.preferences.addons:
        addon_utils.enable("io_anim_bvh", default_set=True)
    import io_anim_bvh.import_bvh as import_bvh

    def patched_open(file, mode="r", *args, **kwargs):
        if isinstance(mode, str):
            mode = mode.replace("U", "")
        return builtins.open(file, mode, *args, **kwargs)

    import_bvh.open = patched_open
    # The importer prints progress/zero-length-bone chatter for every file;
    # silence it (module-level name shadows the builtin inside that module).
    import_bvh.print = lambda *args, **kwargs: None


def _axis_matrix():
    m = axis_conversion(from_forward=AXIS_FORWARD, from_up=AXIS_UP).to_4x4()
    ident = Matrix.Identity(4)
    if any(abs(m[r][c] - ident[r][c]) > 1e-12 for r in range(4) for c in range(4)):
        raise RuntimeError("axis_conversion(%s, %s) is not the identity: %r" % (AXIS_FORWARD, AXIS_UP, m))
    return m


def _reset_scene():
    """Remove everything the previous job (or the factory startup) created."""
    if bpy.context.object is not None and bpy.context.object.mode != "OBJECT":
        bpy.ops.object.mode_set(mode="OBJECT")
    for coll in (bpy.data.objects, bpy.data.armatures, bpy.data.actions,
                 bpy.data.meshes, bpy.data.cameras, bpy.data.lights, bpy.data.materials):
        for block in list(coll):
            coll.remove(block)
    scene = bpy.context.scene
    scene.frame_start = 1
    scene.frame_end = 1
    scene.frame_set(1)


def _bvh_frame_count(path):
    """The "Frames:" value of the MOTION section (None if absent)."""
    with open(path) as f:
        seen_motion = False
        for line in f:
            words = line.split()
            if not words:
                continue
            if words[0].upper() == "MOTION":
                seen_motion = True
            elif seen_motion and words[0].lower() == "frames:" and len(words) >= 2:
                return int(words[1])
    return None


def _load_positions(path):
    with open(path) as f:
        data = json.load(f)
    joints = data["joints"]
    frames = data["frame_indices"]
    positions = data["positions"]
    if len(frames) != len(positions):
        raise ValueError("positions.json: %d frame_indices but %d position frames" % (len(frames), len(positions)))
    for fi, frame in zip(frames, positions):
        if len(frame) != len(joints):
            raise ValueError("positions.json: frame %d has %d positions for %d joints" % (fi, len(frame), len(joints)))
        for p in frame:
            if len(p) != 3 or not all(isinstance(v, (int, float)) and math.isfinite(v) for v in p):
                raise ValueError("positions.json: frame %d has a bad position %r" % (fi, p))
    return joints, frames, positions


def _body_size(positions, armature):
    size = 0.0
    for frame in positions:
        lo = [min(p[k] for p in frame) for k in range(3)]
        hi = [max(p[k] for p in frame) for k in range(3)]
        size = max(size, math.sqrt(sum((h - l) ** 2 for h, l in zip(hi, lo))))
    if not positions and armature is not None and armature.data.bones:
        heads = [b.head_local for b in armature.data.bones]
        lo = [min(h[k] for h in heads) for k in range(3)]
        hi = [max(h[k] for h in heads) for k in range(3)]
        size = math.sqrt(sum((h - l) ** 2 for h, l in zip(hi, lo)))
    return size


def check_job(job, axis_inv):
    rec = {"bvh": job.get("bvh"), "positions": job.get("positions"), "ok": False,
           "bones": None, "joints": None, "frames": None, "action_range": None,
           "checked_frames": 0, "max_error": None, "tolerance": None,
           "body_size": None, "worst": None, "seconds": None, "message": ""}
    t0 = time.time()
    problems = []
    try:
        bvh_path = job["bvh"]
        joints, frame_indices, positions = _load_positions(job["positions"])
        rec["joints"] = len(joints)
        n_frames = _bvh_frame_count(bvh_path)
        rec["frames"] = n_frames
        if n_frames is None:
            raise ValueError("no 'Frames:' line in MOTION section of %s" % bvh_path)

        _reset_scene()
        result = bpy.ops.import_anim.bvh(
            filepath=bvh_path, target="ARMATURE", global_scale=1.0, frame_start=1,
            use_fps_scale=False, update_scene_fps=False, update_scene_duration=True,
            use_cyclic=False, rotate_mode="NATIVE",
            axis_forward=AXIS_FORWARD, axis_up=AXIS_UP)
        if "FINISHED" not in result:
            raise RuntimeError("import_anim.bvh returned %r" % (result,))

        arms = [o for o in bpy.data.objects if o.type == "ARMATURE"]
        if len(arms) != 1 or len(bpy.data.objects) != 1:
            raise RuntimeError("expected exactly one armature object after import, got objects %r"
                               % [o.name for o in bpy.data.objects])
        arm = arms[0]
        mw = arm.matrix_world
        if any(abs(mw[r][c] - (1.0 if r == c else 0.0)) > 1e-9 for r in range(4) for c in range(4)):
            problems.append("armature world matrix is not the identity: %r" % (mw,))

        # --- bones vs joints -------------------------------------------
        bone_names = [b.name for b in arm.data.bones]
        rec["bones"] = len(bone_names)
        if len(bone_names) != len(joints):
            problems.append("%d bones but %d joints" % (len(bone_names), len(joints)))
        bone_set, joint_set = set(bone_names), set(joints)
        missing = [j for j in joints if j not in bone_set]
        extra = [b for b in bone_names if b not in joint_set]
        if missing or extra:
            long_names = [j for j in missing if len(j.encode("utf-8")) > BLENDER_MAX_NAME_BYTES]
            msg = "bone names differ: missing %r, extra %r" % (missing[:5], extra[:5])
            if long_names:
                msg += " (Blender truncates bone names to %d bytes)" % BLENDER_MAX_NAME_BYTES
            problems.append(msg)
        if len(joint_set) != len(joints):
            problems.append("duplicate joint names in positions.json")

        # --- action frame range ----------------------------------------
        ad = arm.animation_data
        action = ad.action if ad else None
        expected_keys = n_frames  # (a 0-frame BVH already crashed the importer)
        if action is None or not action.fcurves:
            problems.append("imported armature has no action / F-curves")
        else:
            lo = min(kp.co[0] for fc in action.fcurves for kp in fc.keyframe_points[:1])
            hi = max(kp.co[0] for fc in action.fcurves for kp in fc.keyframe_points[-1:])
            rec["action_range"] = [lo, hi]
            if abs(lo - 1.0) > 1e-6 or abs(hi - expected_keys) > 1e-6:
                problems.append("action spans frames %g..%g, expected 1..%d" % (lo, hi, expected_keys))
            bad = [fc.data_path for fc in action.fcurves if len(fc.keyframe_points) != expected_keys]
            if bad:
                problems.append("%d F-curves do not have %d keys (e.g. %s)" % (len(bad), expected_keys, bad[0]))

        # --- positions --------------------------------------------------
        out_of_range = [f for f in frame_indices if not (0 <= f < max(n_frames, 1))]
        if out_of_range:
            problems.append("frame_indices out of range 0..%d: %r" % (n_frames - 1, out_of_range[:5]))
        body = _body_size(positions, arm)
        tol = max(REL_TOL * body, ABS_TOL)
        rec["body_size"] = body
        rec["tolerance"] = tol
        max_err = 0.0
        worst = None
        if not problems:
            scene = bpy.context.scene
            for fi, frame in zip(frame_indices, positions):
                scene.frame_set(int(fi) + 1)
                depsgraph = bpy.context.evaluated_depsgraph_get()
                ev = arm.evaluated_get(depsgraph)
                emw = ev.matrix_world
                pbones = ev.pose.bones
                for name, ours in zip(joints, frame):
                    p = axis_inv @ (emw @ pbones[name].head)
                    err = math.sqrt((p[0] - ours[0]) ** 2 + (p[1] - ours[1]) ** 2 + (p[2] - ours[2]) ** 2)
                    if err > max_err:
                        max_err = err
                        worst = {"frame": fi, "joint": name, "ours": list(ours), "blender": list(p)}
                rec["checked_frames"] += 1
            rec["max_error"] = max_err
            rec["worst"] = worst
            if max_err > tol:
                problems.append("position error %.3g > tolerance %.3g (frame %d, joint %s: ours %s, blender %s)"
                                % (max_err, tol, worst["frame"], worst["joint"],
                                   _fmt(worst["ours"]), _fmt(worst["blender"])))
    except Exception as exc:  # one bad job must not stop the others
        problems.append("%s: %s" % (type(exc).__name__, exc))
        traceback.print_exc()
    rec["ok"] = not problems
    rec["message"] = "; ".join(problems)
    rec["seconds"] = round(time.time() - t0, 3)
    return rec


def _fmt(v):
    return "(%s)" % ", ".join("%.6g" % x for x in v)


def main():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    if len(argv) != 2:
        print("usage: blender -b --factory-startup --python-exit-code 1 --python blender_check.py -- JOBS.json REPORT.json")
        sys.exit(2)
    jobs_path, report_path = argv
    with open(jobs_path) as f:
        jobs = json.load(f)

    t_start = time.time()
    _setup_importer()
    axis_inv = _axis_matrix().inverted()

    records = []
    for job in jobs:
        rec = check_job(job, axis_inv)
        records.append(rec)
        name = os.path.basename(str(rec["bvh"]))
        if rec["ok"]:
            print("blender check: OK   %s bones=%s frames=%s checked=%d max_err=%.2e tol=%.2e (%.2fs)"
                  % (name, rec["bones"], rec["frames"], rec["checked_frames"],
                     rec["max_error"], rec["tolerance"], rec["seconds"]), flush=True)
        else:
            print("blender check: FAIL %s: %s" % (name, rec["message"]), flush=True)

    n_ok = sum(1 for r in records if r["ok"])
    errs = [r["max_error"] for r in records if r["max_error"] is not None]
    max_err = max(errs) if errs else 0.0
    summary = {"files": len(records), "ok": n_ok, "failed": len(records) - n_ok,
               "max_error": max_err, "seconds": round(time.time() - t_start, 2),
               "axis_mapping": "blender (x, y, z) == bvh (x, y, z) [axis_forward=%s, axis_up=%s]"
                               % (AXIS_FORWARD, AXIS_UP),
               "blender_version": bpy.app.version_string, "jobs": records}
    with open(report_path, "w") as f:
        json.dump(summary, f, indent=1)
    print("blender check: %d files, %d ok, max error %.1e (%.1fs)"
          % (len(records), n_ok, max_err, summary["seconds"]), flush=True)
    if n_ok != len(records) or not records:
        if not records:
            print("blender check: no jobs given")
        sys.exit(1)


main()

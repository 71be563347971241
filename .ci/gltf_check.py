"""Cross-check glTF files written by styledb against Blender's glTF importer.

Run inside Blender (one process handles every job):

    blender -b --factory-startup --python-exit-code 1 \
        --python .ci/gltf_check.py -- JOBS.json REPORT.json

JOBS.json is a list of {"gltf": "/abs/file.glb", "positions": "/abs/file.json",
"frames": N, "frame_time": T}; positions.json is `styledb positions --json` of the same
motion (world joint positions in the file's coordinates and units, frame 0 first).

For every job the scene is emptied, the scene frame rate set to 1/T, the file imported with
bpy.ops.import_scene.gltf, and we check that
  * there is one armature with exactly one bone per joint, with the same names;
  * every F-curve of its action has N keys, from scene frame 0 to (N-1)*T*fps;
  * for each listed frame f, matrix_world @ pose_bone.head at the time of key f, mapped
    back from Blender's Z-up to glTF's Y-up, matches our position within
    max(1e-3 * body_size, 1e-4), body_size being the largest bounding-box diagonal of the
    joints over the listed frames.

Blender 3.4's importer uses numpy's removed `np.bool` alias: it is restored before import.
"""

import json
import math
import os
import sys
import time
import traceback

import bpy
import numpy

if "bool" not in vars(numpy):
    numpy.bool = bool

REL_TOL = 1e-3
ABS_TOL = 1e-4


def _reset_scene():
    if bpy.context.object is not None and bpy.context.object.mode != "OBJECT":
        bpy.ops.object.mode_set(mode="OBJECT")
    for coll in (bpy.data.objects, bpy.data.armatures, bpy.data.actions, bpy.data.meshes,
                 bpy.data.materials, bpy.data.cameras, bpy.data.lights, bpy.data.collections):
        for block in list(coll):
            coll.remove(block)


def _body_size(positions):
    size = 0.0
    for frame in positions:
        lo = [min(p[k] for p in frame) for k in range(3)]
        hi = [max(p[k] for p in frame) for k in range(3)]
        size = max(size, math.sqrt(sum((h - l) ** 2 for h, l in zip(hi, lo))))
    return size


def check_job(job):
    rec = {"gltf": job["gltf"], "ok": False, "bones": None, "joints": None,
           "frames": job["frames"], "checked_frames": 0, "max_error": None,
           "tolerance": None, "seconds": None, "message": ""}
    t0 = time.time()
    problems = []
    try:
        with open(job["positions"]) as f:
            data = json.load(f)
        joints, frame_indices, positions = data["joints"], data["frame_indices"], data["positions"]
        rec["joints"] = len(joints)
        n_frames = int(job["frames"])
        rate = 1.0 / float(job["frame_time"])
        _reset_scene()
        scene = bpy.context.scene
        # The importer puts the key of time t at scene frame t * fps (an integer fps).
        scene.render.fps = max(1, round(rate))
        scene.render.fps_base = 1.0
        last = (n_frames - 1) * float(job["frame_time"]) * scene.render.fps
        result = bpy.ops.import_scene.gltf(filepath=job["gltf"])
        if "FINISHED" not in result:
            raise RuntimeError("import_scene.gltf returned %r" % (result,))
        arms = [o for o in bpy.data.objects if o.type == "ARMATURE"]
        if len(arms) != 1:
            raise RuntimeError("expected one armature, got objects %r" % [o.name for o in bpy.data.objects])
        arm = arms[0]
        bone_names = [b.name for b in arm.data.bones]
        rec["bones"] = len(bone_names)
        if sorted(bone_names) != sorted(joints):
            missing = [j for j in joints if j not in bone_names]
            extra = [b for b in bone_names if b not in joints]
            problems.append("%d bones for %d joints; missing %r, extra %r"
                            % (len(bone_names), len(joints), missing[:5], extra[:5]))
        action = arm.animation_data.action if arm.animation_data else None
        key_frames = None
        if action is None or not action.fcurves:
            if n_frames > 1:
                problems.append("no action imported")
        else:
            counts = {len(fc.keyframe_points) for fc in action.fcurves}
            if counts != {n_frames}:
                problems.append("F-curves have %s keys, expected %d" % (sorted(counts), n_frames))
            key_frames = [kp.co[0] for kp in action.fcurves[0].keyframe_points]
            if key_frames and (abs(key_frames[0]) > 1e-3 or abs(key_frames[-1] - last) > 1e-2):
                problems.append("keys span scene frames %g..%g, expected 0..%g"
                                % (key_frames[0], key_frames[-1], last))
        body = _body_size(positions)
        tol = max(REL_TOL * body, ABS_TOL)
        rec["tolerance"] = tol
        if not problems:
            max_err, worst = 0.0, None
            for fi, frame in zip(frame_indices, positions):
                at = key_frames[fi] if key_frames else 0.0
                whole = math.floor(at + 1e-6)
                scene.frame_set(whole, subframe=max(0.0, at - whole))
                depsgraph = bpy.context.evaluated_depsgraph_get()
                ev = arm.evaluated_get(depsgraph)
                for name, ours in zip(joints, frame):
                    b = ev.matrix_world @ ev.pose.bones[name].head
                    p = (b[0], b[2], -b[1])  # Blender Z-up back to glTF Y-up
                    err = math.dist(p, ours)
                    if err > max_err:
                        max_err, worst = err, (fi, name, ours, p)
                rec["checked_frames"] += 1
            rec["max_error"] = max_err
            if max_err > tol:
                fi, name, ours, p = worst
                problems.append("position error %.3g > tolerance %.3g (frame %d, joint %s: ours %r, blender %r)"
                                % (max_err, tol, fi, name, ours, p))
    except Exception as exc:  # one bad job must not stop the others
        problems.append("%s: %s" % (type(exc).__name__, exc))
        traceback.print_exc()
    rec["ok"] = not problems
    rec["message"] = "; ".join(problems)
    rec["seconds"] = round(time.time() - t0, 3)
    return rec


def main():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    if len(argv) != 2:
        print("usage: blender -b --factory-startup --python-exit-code 1 --python gltf_check.py -- JOBS.json REPORT.json")
        sys.exit(2)
    with open(argv[0]) as f:
        jobs = json.load(f)
    t_start = time.time()
    records = []
    for job in jobs:
        rec = check_job(job)
        records.append(rec)
        name = os.path.basename(rec["gltf"])
        if rec["ok"]:
            print("gltf check: OK   %s bones=%s frames=%s checked=%d max_err=%.2e tol=%.2e (%.2fs)"
                  % (name, rec["bones"], rec["frames"], rec["checked_frames"],
                     rec["max_error"] or 0.0, rec["tolerance"], rec["seconds"]), flush=True)
        else:
            print("gltf check: FAIL %s: %s" % (name, rec["message"]), flush=True)
    n_ok = sum(1 for r in records if r["ok"])
    errs = [r["max_error"] for r in records if r["max_error"] is not None]
    with open(argv[1], "w") as f:
        json.dump({"files": len(records), "ok": n_ok, "jobs": records}, f, indent=1)
    print("gltf check: %d files, %d ok, max error %.1e (%.1fs)"
          % (len(records), n_ok, max(errs) if errs else 0.0, time.time() - t_start), flush=True)
    if n_ok != len(records) or not records:
        sys.exit(1)


main()

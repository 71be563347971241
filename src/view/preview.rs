//! A self-contained HTML preview: the input and the styled output side by side in 3D (a 2D
//! canvas with a projected orbit camera), play/pause, a frame scrubber, and the paper's
//! interactive scale (§7.3) as a slider from −1 to 2. No network access, no external
//! scripts: the poses for every slider step are computed here and embedded.
//!
//! Positions are embedded as integers in tenths of a file unit (millimetres for the Bandai
//! centimetres): 13 scale steps of a 100-frame, 23-joint clip come to about half a megabyte.
//!
//! Opening the file with `#selftest` after its name makes it check itself once loaded: it
//! draws a frame at scale 1 and at scale 2 and puts `SELFTEST PASS …` (or `FAIL`/`ERROR`) in
//! the page title, which is how the browser test reads it.

use std::fmt::Write as _;

use glam::DVec3;

use super::escape::{self, Slot};
use super::picture;
use crate::motion::skeleton::Skeleton;

/// The slider's scale steps: −1 to 2 by quarters.
pub fn scale_steps() -> Vec<f64> {
    (0..=12).map(|k| -1.0 + 0.25 * k as f64).collect()
}

/// One clip of global joint positions, `frames × joints`.
pub struct Track {
    pub frames: Vec<Vec<DVec3>>,
}

impl Track {
    /// The track resampled to `count` frames over its own duration (nearest frame), so that
    /// clips of different lengths share one scrubber.
    pub fn resampled(&self, count: usize) -> Track {
        let n = self.frames.len();
        Track {
            frames: (0..count)
                .map(|k| {
                    let f = if count > 1 && n > 1 {
                        ((k as f64 / (count - 1) as f64) * (n - 1) as f64).round() as usize
                    } else {
                        0
                    };
                    self.frames[f.min(n.saturating_sub(1))].clone()
                })
                .collect(),
        }
    }
}

fn push_track(out: &mut String, t: &Track) {
    out.push('[');
    for (i, frame) in t.frames.iter().enumerate() {
        if i > 0 {
            out.push(',');
        }
        out.push('[');
        for (j, p) in frame.iter().enumerate() {
            if j > 0 {
                out.push(',');
            }
            let q = |v: f64| {
                if v.is_finite() {
                    (v * 10.0).round() as i64
                } else {
                    0
                }
            };
            let _ = write!(out, "{},{},{}", q(p.x), q(p.y), q(p.z));
        }
        out.push(']');
    }
    out.push(']');
}

/// What the page says about itself, besides the poses. Every text here may be anything a
/// file, joint or style is named: it reaches the page only through [`super::escape`].
pub struct PageInfo<'a> {
    /// The input's name (a file name).
    pub input: &'a str,
    /// The style's name (a library style or a feature file).
    pub style: &'a str,
    /// More about where the style came from (feature set, distance…); may be empty.
    pub detail: &'a str,
    /// The `styledb` command that writes the styled motion, without `--scale`; the page
    /// adds the chosen scale.
    pub command: &'a str,
}

/// The preview page. `styled[k]` is the output at `scale_steps()[k]`, all resampled to the
/// input's frame count.
pub fn html(
    info: &PageInfo<'_>,
    skeleton: &Skeleton,
    frame_time: f64,
    input: &Track,
    styled: &[Track],
) -> String {
    let frames = input.frames.len();
    let parents: Vec<i64> = skeleton
        .parents()
        .iter()
        .map(|p| p.map_or(-1, |p| p as i64))
        .collect();
    let meta = serde_json::json!({
        "input": info.input,
        "style": info.style,
        "detail": info.detail,
        "command": info.command,
        "joints": skeleton.names(),
        "parents": parents,
        "bones": picture::bones(skeleton),
        "body": picture::body_joints(skeleton),
        "frameTime": frame_time,
        "frames": frames,
        "scales": scale_steps(),
    });
    // The poses are integers, commas and brackets only; the names go through script_json.
    let mut data = String::new();
    data.push_str("{\"meta\":");
    data.push_str(&escape::script_json(&meta));
    data.push_str(",\"input\":");
    push_track(&mut data, input);
    data.push_str(",\"styled\":[");
    for (k, t) in styled.iter().enumerate() {
        if k > 0 {
            data.push(',');
        }
        push_track(&mut data, &t.resampled(frames));
    }
    data.push_str("]}");
    let title = format!("{} styled {}", info.input, info.style);
    escape::fill(
        TEMPLATE,
        &[
            ("__TITLE__", Slot::Text(&title)),
            ("__DATA__", Slot::Escaped(&data)),
        ],
    )
}

const TEMPLATE: &str = r##"<!doctype html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>styledb preview: __TITLE__</title>
<style>
  body { font: 14px sans-serif; margin: 12px; background: #f6f6f2; color: #222; }
  canvas { background: #fff; border: 1px solid #ccc; cursor: grab; display: block; }
  .bar { margin: 8px 0; display: flex; gap: 14px; align-items: center; flex-wrap: wrap; }
  input[type=range] { width: 260px; }
  code { background: #eceae2; padding: 3px 6px; display: inline-block; white-space: pre-wrap; word-break: break-all; }
  h3 { margin: 4px 0 8px; }
  .detail { color: #666; }
</style>
</head>
<body>
<h3 id="heading"></h3>
<div class="detail" id="detail"></div>
<canvas id="view" width="960" height="540"></canvas>
<div class="bar">
  <button id="play">pause</button>
  <label>time <input id="frame" type="range" min="0" value="0"></label>
  <span id="frameLabel"></span>
  <label>style scale <input id="scale" type="range" min="0" step="1"></label>
  <span id="scaleLabel"></span>
</div>
<p>Left: the input. Right: the styled output at the chosen scale. Drag to orbit, wheel to zoom; the grid is the floor, one square a quarter of the body's height.</p>
<p>Write this scale: <code id="command"></code></p>
<details><summary>joints</summary><p id="joints"></p></details>
<script>
window.addEventListener("error", function (e) { document.title = "SELFTEST ERROR " + e.message; });
</script>
<script>
const DATA = __DATA__;
(function () {
  "use strict";
  const meta = DATA.meta;
  const canvas = document.getElementById("view");
  const ctx = canvas.getContext("2d");
  const frameInput = document.getElementById("frame");
  const scaleInput = document.getElementById("scale");
  const play = document.getElementById("play");
  const n = meta.frames;
  frameInput.max = String(Math.max(0, n - 1));
  scaleInput.max = String(meta.scales.length - 1);
  scaleInput.value = String(meta.scales.indexOf(1));
  document.getElementById("detail").textContent = meta.detail;
  document.getElementById("joints").textContent = meta.joints.join(", ");
  let yaw = -Math.PI / 2, pitch = 0.3, zoom = 1, playing = true, frame = 0;
  // Each figure follows its own pelvis (the mean of its joints) across the floor.
  // Body joints only: a root left at the origin (no bone of its own) is not drawn.
  function centre(pose) {
    let mx = 0, mz = 0, m = 0;
    for (let j = 0; j < pose.length; j += 3) if (meta.body[j / 3]) { mx += pose[j]; mz += pose[j + 2]; m++; }
    return m > 0 ? [mx / m, mz / m] : [0, 0];
  }
  // The extent of every pose of every track, centred: the figures fill their halves.
  let lo = Infinity, hi = -Infinity, reach = 1;
  [DATA.input].concat(DATA.styled).forEach(function (track) {
    track.forEach(function (pose) {
      const c = centre(pose);
      for (let j = 0; j < pose.length; j += 3) {
        if (!meta.body[j / 3]) continue;
        lo = Math.min(lo, pose[j + 1]); hi = Math.max(hi, pose[j + 1]);
        reach = Math.max(reach, Math.hypot(pose[j] - c[0], pose[j + 2] - c[1]));
      }
    });
  });
  if (!isFinite(lo)) { lo = 0; hi = 1; }
  const height = Math.max(1, hi - lo), mid = (lo + hi) / 2;
  const step = height / 4;
  function scaleNow() {
    return zoom * Math.min(0.86 * canvas.height / (height + 2 * reach * Math.abs(Math.sin(pitch))),
                           0.46 * canvas.width / (2 * reach));
  }
  function project(x, y, z, shift) {
    const py = y - mid;
    const c = Math.cos(yaw), s = Math.sin(yaw);
    const rx = c * x - s * z, rz = s * x + c * z;
    const cp = Math.cos(pitch), sp = Math.sin(pitch);
    const ry = cp * py - sp * rz, depth = sp * py + cp * rz;
    const k = scaleNow() / (1 + depth / (8 * height));
    return [canvas.width / 2 + shift + rx * k, canvas.height / 2 - ry * k];
  }
  function drawGrid(shift, c) {
    ctx.strokeStyle = "#dcdcd0"; ctx.lineWidth = 1; ctx.beginPath();
    const cells = Math.ceil(1.6 * reach / step) + 1;
    const ox = -(((c[0] % step) + step) % step), oz = -(((c[1] % step) + step) % step);
    for (let k = -cells; k <= cells; k++) {
      const a = project(ox + k * step, lo, -cells * step, shift), b = project(ox + k * step, lo, cells * step, shift);
      ctx.moveTo(a[0], a[1]); ctx.lineTo(b[0], b[1]);
      const e = project(-cells * step, lo, oz + k * step, shift), f = project(cells * step, lo, oz + k * step, shift);
      ctx.moveTo(e[0], e[1]); ctx.lineTo(f[0], f[1]);
    }
    ctx.stroke();
  }
  let hover = null;
  function drawFigure(pose, shift, ink) {
    const c = centre(pose);
    ctx.save();
    ctx.beginPath(); ctx.rect(canvas.width / 4 + shift, 0, canvas.width / 2, canvas.height); ctx.clip();
    drawGrid(shift, c);
    const pts = [];
    for (let j = 0; j < pose.length; j += 3) pts.push(project(pose[j] - c[0], pose[j + 1], pose[j + 2] - c[1], shift));
    ctx.strokeStyle = ink; ctx.lineWidth = 3; ctx.lineCap = "round"; ctx.beginPath();
    meta.bones.forEach(function (b) { ctx.moveTo(pts[b[0]][0], pts[b[0]][1]); ctx.lineTo(pts[b[1]][0], pts[b[1]][1]); });
    ctx.stroke();
    ctx.fillStyle = "#1e5ab4";
    pts.forEach(function (q, j) { if (meta.body[j]) { ctx.beginPath(); ctx.arc(q[0], q[1], 3.5, 0, 2 * Math.PI); ctx.fill(); } });
    ctx.restore();
    return pts;
  }
  function scaleText(k) { return meta.scales[k].toFixed(2); }
  function draw() {
    ctx.fillStyle = "#ffffff"; ctx.fillRect(0, 0, canvas.width, canvas.height);
    const k = Number(scaleInput.value);
    const left = drawFigure(DATA.input[frame], -canvas.width / 4, "#333333");
    const right = drawFigure(DATA.styled[k][frame], canvas.width / 4, "#b4321e");
    ctx.strokeStyle = "#cccccc"; ctx.beginPath(); ctx.moveTo(canvas.width / 2, 0); ctx.lineTo(canvas.width / 2, canvas.height); ctx.stroke();
    ctx.fillStyle = "#222"; ctx.font = "16px sans-serif"; ctx.textAlign = "center";
    ctx.fillText("input", canvas.width / 4, 24);
    ctx.fillText(meta.style + " × " + scaleText(k), 3 * canvas.width / 4, 24);
    const seconds = frame * meta.frameTime, total = Math.max(0, n - 1) * meta.frameTime;
    ctx.fillText(seconds.toFixed(2) + " s", canvas.width / 2, canvas.height - 12);
    if (hover) {
      let best = -1, dist = 12;
      left.concat(right).forEach(function (q, i) { const d = Math.hypot(q[0] - hover[0], q[1] - hover[1]); if (d < dist) { dist = d; best = i; } });
      if (best >= 0) {
        const q = best < left.length ? left[best] : right[best - left.length];
        ctx.textAlign = "left"; ctx.fillStyle = "#1e5ab4";
        ctx.fillText(meta.joints[best % left.length], q[0] + 8, q[1] - 8);
      }
    }
    ctx.textAlign = "start";
    document.getElementById("frameLabel").textContent = seconds.toFixed(2) + " s of " + total.toFixed(2) + " s (frame " + frame + ")";
    document.getElementById("scaleLabel").textContent = scaleText(k);
    const heading = meta.input + " styled " + meta.style + " × " + scaleText(k);
    document.getElementById("heading").textContent = heading;
    if (location.hash !== "#selftest") document.title = "styledb preview: " + heading;
    document.getElementById("command").textContent = meta.command + " --scale " + meta.scales[k];
    frameInput.value = String(frame);
  }
  let last = performance.now();
  function tick(now) {
    if (playing && n > 0 && now - last >= meta.frameTime * 1000) { frame = (frame + 1) % n; last = now; draw(); }
    requestAnimationFrame(tick);
  }
  play.addEventListener("click", function () { playing = !playing; play.textContent = playing ? "pause" : "play"; });
  frameInput.addEventListener("input", function () { frame = Number(frameInput.value); draw(); });
  scaleInput.addEventListener("input", draw);
  let drag = null;
  canvas.addEventListener("mousedown", function (e) { drag = [e.clientX, e.clientY, yaw, pitch]; });
  window.addEventListener("mouseup", function () { drag = null; });
  window.addEventListener("mousemove", function (e) {
    const r = canvas.getBoundingClientRect();
    hover = [e.clientX - r.left, e.clientY - r.top];
    if (drag) {
      yaw = drag[2] + (e.clientX - drag[0]) * 0.01;
      pitch = Math.max(-1.4, Math.min(1.4, drag[3] + (e.clientY - drag[1]) * 0.01));
    }
    if (drag || !playing) draw();
  });
  canvas.addEventListener("wheel", function (e) { e.preventDefault(); zoom *= e.deltaY < 0 ? 1.1 : 1 / 1.1; draw(); }, { passive: false });
  draw();
  requestAnimationFrame(tick);
  if (location.hash === "#selftest") {
    playing = false;
    frame = Math.floor(n / 2);
    const background = 255 * 3;
    function snapshot() {
      draw();
      return ctx.getImageData(0, 0, canvas.width, canvas.height).data;
    }
    scaleInput.value = String(meta.scales.indexOf(1));
    const a = snapshot();
    scaleInput.value = String(meta.scales.indexOf(2));
    scaleInput.dispatchEvent(new Event("input"));
    const b = snapshot();
    let inked = 0, changed = 0;
    for (let i = 0; i < a.length; i += 4) {
      if (a[i] + a[i + 1] + a[i + 2] < background - 30) inked++;
      if (a[i] !== b[i] || a[i + 1] !== b[i + 1] || a[i + 2] !== b[i + 2]) changed++;
    }
    // The names are shown as text, exactly as given, and nothing in them became markup.
    const heading = document.getElementById("heading").textContent;
    const literal = heading === meta.input + " styled " + meta.style + " × " + scaleText(Number(scaleInput.value)) &&
      document.getElementById("joints").textContent === meta.joints.join(", ");
    const inert = document.images.length === 0 && document.scripts.length === 2 &&
      document.querySelectorAll("body *").length === 19;
    const pass = inked > 500 && changed > 50 && literal && inert;
    document.title = (pass ? "SELFTEST PASS" : "SELFTEST FAIL") + " inked=" + inked + " changed=" + changed +
      " literal=" + literal + " inert=" + inert + " elements=" + document.querySelectorAll("body *").length;
  }
})();
</script>
</body>
</html>
"##;

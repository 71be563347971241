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

fn json_string(s: &str) -> String {
    serde_json::to_string(s).expect("strings serialise")
}

/// The preview page. `styled[k]` is the output at `scale_steps()[k]`, all resampled to the
/// input's frame count.
pub fn html(
    title: &str,
    skeleton: &Skeleton,
    frame_time: f64,
    input: &Track,
    styled: &[Track],
) -> String {
    let frames = input.frames.len();
    let mut data = String::new();
    let parents: Vec<i64> = skeleton
        .parents()
        .iter()
        .map(|p| p.map_or(-1, |p| p as i64))
        .collect();
    let _ = write!(
        data,
        "{{\"title\":{},\"frameTime\":{},\"frames\":{},\"parents\":{:?},\"scales\":{:?},\"input\":",
        json_string(title),
        frame_time,
        frames,
        parents,
        scale_steps()
    );
    push_track(&mut data, input);
    data.push_str(",\"styled\":[");
    for (k, t) in styled.iter().enumerate() {
        if k > 0 {
            data.push(',');
        }
        push_track(&mut data, &t.resampled(frames));
    }
    data.push_str("]}");
    // `</` cannot appear inside the data (numbers and a JSON-escaped title), but make sure.
    let data = data.replace("</", "<\\/");
    TEMPLATE
        .replace("__TITLE__", &html_escape(title))
        .replace("__DATA__", &data)
}

fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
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
</style>
</head>
<body>
<h3 id="heading">__TITLE__</h3>
<canvas id="view" width="960" height="540"></canvas>
<div class="bar">
  <button id="play">pause</button>
  <label>frame <input id="frame" type="range" min="0" value="0"></label>
  <span id="frameLabel"></span>
  <label>style scale <input id="scale" type="range" min="0" step="1"></label>
  <span id="scaleLabel"></span>
</div>
<p>Left: the input. Right: the styled output at the chosen scale. Drag to orbit, wheel to zoom.</p>
<script>
window.addEventListener("error", function (e) { document.title = "SELFTEST ERROR " + e.message; });
</script>
<script>
const DATA = __DATA__;
(function () {
  "use strict";
  const canvas = document.getElementById("view");
  const ctx = canvas.getContext("2d");
  const frameInput = document.getElementById("frame");
  const scaleInput = document.getElementById("scale");
  const play = document.getElementById("play");
  const n = DATA.frames;
  frameInput.max = String(Math.max(0, n - 1));
  scaleInput.max = String(DATA.scales.length - 1);
  scaleInput.value = String(DATA.scales.indexOf(1));
  let yaw = -Math.PI / 2, pitch = 0.15, zoom = 1, playing = true, frame = 0;
  // The scene's centre and size from the input's first frame.
  const first = DATA.input[0] || [];
  let cx = 0, cy = 0, cz = 0, lo = Infinity, hi = -Infinity;
  for (let j = 0; j < first.length; j += 3) { cx += first[j]; cy += first[j + 1]; cz += first[j + 2]; lo = Math.min(lo, first[j + 1]); hi = Math.max(hi, first[j + 1]); }
  const count = Math.max(1, first.length / 3);
  cx /= count; cy /= count; cz /= count;
  const size = Math.max(1, hi - lo);
  function project(x, y, z, shift) {
    const px = x - cx, py = y - cy, pz = z - cz;
    const c = Math.cos(yaw), s = Math.sin(yaw);
    const rx = c * px - s * pz, rz = s * px + c * pz;
    const cp = Math.cos(pitch), sp = Math.sin(pitch);
    const ry = cp * py - sp * rz, depth = sp * py + cp * rz;
    const scale = zoom * canvas.height * 0.55 / size;
    const persp = 1 / (1 + depth / (6 * size));
    return [canvas.width / 2 + shift + rx * scale * persp, canvas.height * 0.55 - ry * scale * persp];
  }
  function drawFigure(pose, shift, ink) {
    const pts = [];
    for (let j = 0; j < pose.length; j += 3) pts.push(project(pose[j], pose[j + 1], pose[j + 2], shift));
    ctx.strokeStyle = ink; ctx.lineWidth = 3; ctx.beginPath();
    DATA.parents.forEach(function (p, j) { if (p >= 0) { ctx.moveTo(pts[p][0], pts[p][1]); ctx.lineTo(pts[j][0], pts[j][1]); } });
    ctx.stroke();
    ctx.fillStyle = "#1e5ab4";
    pts.forEach(function (q) { ctx.beginPath(); ctx.arc(q[0], q[1], 3.5, 0, 2 * Math.PI); ctx.fill(); });
  }
  // Each figure follows its own pelvis across the floor so that both stay in view.
  function centred(pose) {
    if (!pose || pose.length === 0) return pose;
    let mx = 0, mz = 0;
    for (let j = 0; j < pose.length; j += 3) { mx += pose[j]; mz += pose[j + 2]; }
    mx = mx / (pose.length / 3) - cx; mz = mz / (pose.length / 3) - cz;
    return pose.map(function (v, i) { return i % 3 === 0 ? v - mx : i % 3 === 2 ? v - mz : v; });
  }
  function draw() {
    ctx.fillStyle = "#ffffff"; ctx.fillRect(0, 0, canvas.width, canvas.height);
    ctx.strokeStyle = "#bbbbaa"; ctx.lineWidth = 1;
    const floor = [project(cx - size, lo, cz, 0), project(cx + size, lo, cz, 0)];
    ctx.beginPath(); ctx.moveTo(0, floor[0][1]); ctx.lineTo(canvas.width, floor[1][1]); ctx.stroke();
    const k = Number(scaleInput.value);
    drawFigure(centred(DATA.input[frame]), -canvas.width / 4, "#333333");
    drawFigure(centred(DATA.styled[k][frame]), canvas.width / 4, "#b4321e");
    ctx.fillStyle = "#222"; ctx.font = "16px sans-serif";
    ctx.fillText("input", canvas.width / 4 - 20, 24);
    ctx.fillText("styled, scale " + DATA.scales[k].toFixed(2), 3 * canvas.width / 4 - 60, 24);
    document.getElementById("frameLabel").textContent = frame + " / " + (n - 1);
    document.getElementById("scaleLabel").textContent = DATA.scales[k].toFixed(2);
    frameInput.value = String(frame);
  }
  let last = performance.now();
  function tick(now) {
    if (playing && n > 0 && now - last >= DATA.frameTime * 1000) { frame = (frame + 1) % n; last = now; draw(); }
    requestAnimationFrame(tick);
  }
  play.addEventListener("click", function () { playing = !playing; play.textContent = playing ? "pause" : "play"; });
  frameInput.addEventListener("input", function () { frame = Number(frameInput.value); draw(); });
  scaleInput.addEventListener("input", draw);
  let drag = null;
  canvas.addEventListener("mousedown", function (e) { drag = [e.clientX, e.clientY, yaw, pitch]; });
  window.addEventListener("mouseup", function () { drag = null; });
  window.addEventListener("mousemove", function (e) {
    if (!drag) return;
    yaw = drag[2] + (e.clientX - drag[0]) * 0.01;
    pitch = Math.max(-1.4, Math.min(1.4, drag[3] + (e.clientY - drag[1]) * 0.01));
    draw();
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
    scaleInput.value = String(DATA.scales.indexOf(1));
    const a = snapshot();
    scaleInput.value = String(DATA.scales.indexOf(2));
    scaleInput.dispatchEvent(new Event("input"));
    const b = snapshot();
    let inked = 0, changed = 0;
    for (let i = 0; i < a.length; i += 4) {
      if (a[i] + a[i + 1] + a[i + 2] < background - 30) inked++;
      if (a[i] !== b[i] || a[i + 1] !== b[i + 1] || a[i + 2] !== b[i + 2]) changed++;
    }
    document.title = (inked > 500 && changed > 50 ? "SELFTEST PASS" : "SELFTEST FAIL") + " inked=" + inked + " changed=" + changed;
  }
})();
</script>
</body>
</html>
"##;

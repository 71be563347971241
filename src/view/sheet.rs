//! A library sheet for curators: one self-contained HTML page with a small moving figure for
//! every style of a library applied to one input, each with its descriptors and provenance.
//! Like the preview, it loads nothing from outside; every name reaches it through
//! [`super::escape`], and `#selftest` after its name makes it check that every figure drew
//! (`SELFTEST PASS …` in the title).

use super::escape::{self, Slot};
use super::picture;
use super::preview::Track;
use crate::motion::skeleton::Skeleton;

/// One style's card: its name, label/value lines, and the styled poses.
pub struct Card {
    pub style: String,
    /// Descriptors and provenance, shown as a two-column table.
    pub facts: Vec<(String, String)>,
    pub track: Track,
    pub frame_time: f64,
}

/// Positions as integers in tenths of a file unit, frame by frame.
fn track_json(track: &Track) -> serde_json::Value {
    let q = |v: f64| {
        if v.is_finite() {
            (v * 10.0).round() as i64
        } else {
            0
        }
    };
    serde_json::Value::Array(
        track
            .frames
            .iter()
            .map(|f| {
                serde_json::Value::Array(
                    f.iter()
                        .flat_map(|p| [q(p.x), q(p.y), q(p.z)])
                        .map(serde_json::Value::from)
                        .collect(),
                )
            })
            .collect(),
    )
}

/// The sheet page: `input` (its name and unstyled poses) first, then one card per style.
pub fn html(
    title: &str,
    input_name: &str,
    skeleton: &Skeleton,
    input: &Card,
    cards: &[Card],
) -> String {
    let card = |c: &Card| {
        serde_json::json!({
            "style": c.style,
            "facts": c.facts,
            "frameTime": c.frame_time,
            "poses": track_json(&c.track),
        })
    };
    // Seen from the side of the input's travel (from the front when it does not travel).
    let body = picture::body_joints(skeleton);
    let travel = match (input.track.frames.first(), input.track.frames.last()) {
        (Some(a), Some(b)) => picture::body_centre(b, &body) - picture::body_centre(a, &body),
        _ => glam::DVec3::ZERO,
    };
    let across = glam::DVec3::new(travel.x, 0.0, travel.z)
        .try_normalize()
        .unwrap_or(glam::DVec3::X);
    let data = serde_json::json!({
        "title": title,
        "across": [across.x, across.z],
        "input": input_name,
        "bones": picture::bones(skeleton),
        "body": body,
        "cards": std::iter::once(input).chain(cards).map(card).collect::<Vec<_>>(),
    });
    escape::fill(
        TEMPLATE,
        &[
            ("__TITLE__", Slot::Text(title)),
            ("__DATA__", Slot::Json(&data)),
        ],
    )
}

const TEMPLATE: &str = r##"<!doctype html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>__TITLE__</title>
<style>
  body { font: 13px sans-serif; margin: 12px; background: #f6f6f2; color: #222; }
  #cards { display: flex; flex-wrap: wrap; gap: 12px; }
  .card { background: #fff; border: 1px solid #ccc; padding: 8px; width: 240px; }
  .card h4 { margin: 0 0 4px; font-size: 15px; word-break: break-all; }
  .card table { border-collapse: collapse; width: 100%; }
  .card td { padding: 1px 4px; vertical-align: top; word-break: break-all; }
  .card td:first-child { color: #666; white-space: nowrap; }
  .input { background: #eef2f8; }
</style>
</head>
<body>
<h2 id="heading"></h2>
<p id="about"></p>
<div id="cards"></div>
<script>
window.addEventListener("error", function (e) { document.title = "SELFTEST ERROR " + e.message; });
</script>
<script>
const DATA = __DATA__;
(function () {
  "use strict";
  document.getElementById("heading").textContent = DATA.title;
  document.getElementById("about").textContent = "Every style of the library applied to " + DATA.input +
    " (first card: the input unchanged). Each figure plays its styled clip, seen from the side.";
  const root = document.getElementById("cards");
  const figures = [];
  DATA.cards.forEach(function (card, i) {
    const box = document.createElement("div");
    box.className = i === 0 ? "card input" : "card";
    const h = document.createElement("h4");
    h.textContent = card.style;
    const canvas = document.createElement("canvas");
    canvas.width = 240; canvas.height = 240;
    const table = document.createElement("table");
    card.facts.forEach(function (f) {
      const row = table.insertRow();
      row.insertCell().textContent = f[0];
      row.insertCell().textContent = f[1];
    });
    box.appendChild(h); box.appendChild(canvas); box.appendChild(table);
    root.appendChild(box);
    // Extents over the clip, body joints only; the camera follows the body's centre.
    let lo = Infinity, hi = -Infinity, reach = 1;
    const ax = DATA.across[0], az = DATA.across[1];
    card.poses = card.poses.map(function (pose) {
      const flat = [];
      for (let j = 0; j < pose.length; j += 3) flat.push(pose[j] * ax + pose[j + 2] * az, pose[j + 1], 0);
      return flat;
    });
    const centres = card.poses.map(function (pose) {
      let x = 0, m = 0;
      for (let j = 0; j < pose.length; j += 3) if (DATA.body[j / 3]) { x += pose[j]; m++; }
      x = m ? x / m : 0;
      for (let j = 0; j < pose.length; j += 3) if (DATA.body[j / 3]) {
        lo = Math.min(lo, pose[j + 1]); hi = Math.max(hi, pose[j + 1]);
        reach = Math.max(reach, Math.abs(pose[j] - x));
      }
      return x;
    });
    if (!isFinite(lo)) { lo = 0; hi = 1; }
    figures.push({ canvas: canvas, card: card, lo: lo, hi: hi, reach: reach, centres: centres });
  });
  function draw(fig, t) {
    const ctx = fig.canvas.getContext("2d"), w = fig.canvas.width, hgt = fig.canvas.height;
    const poses = fig.card.poses;
    ctx.fillStyle = "#fff"; ctx.fillRect(0, 0, w, hgt);
    if (poses.length === 0) return;
    const f = Math.floor(t / (fig.card.frameTime * 1000)) % poses.length;
    const pose = poses[f], cx = fig.centres[f];
    const k = Math.min(0.85 * hgt / Math.max(1, fig.hi - fig.lo), 0.45 * w / fig.reach);
    const sx = function (x) { return w / 2 + (x - cx) * k; };
    const sy = function (y) { return hgt - 0.07 * hgt - (y - fig.lo) * k; };
    ctx.strokeStyle = "#bbbbaa"; ctx.lineWidth = 1; ctx.beginPath();
    ctx.moveTo(0, sy(fig.lo)); ctx.lineTo(w, sy(fig.lo)); ctx.stroke();
    ctx.strokeStyle = "#333"; ctx.lineWidth = 2.5; ctx.lineCap = "round"; ctx.beginPath();
    DATA.bones.forEach(function (b) {
      ctx.moveTo(sx(pose[3 * b[0]]), sy(pose[3 * b[0] + 1]));
      ctx.lineTo(sx(pose[3 * b[1]]), sy(pose[3 * b[1] + 1]));
    });
    ctx.stroke();
    ctx.fillStyle = "#666"; ctx.font = "11px sans-serif";
    ctx.fillText((f * fig.card.frameTime).toFixed(2) + " s", 4, 12);
  }
  const start = performance.now();
  function tick(now) { figures.forEach(function (fig) { draw(fig, Math.max(0, now - start)); }); requestAnimationFrame(tick); }
  figures.forEach(function (fig) { draw(fig, 0); });
  requestAnimationFrame(tick);
  if (location.hash === "#selftest") {
    let drawn = 0;
    figures.forEach(function (fig) {
      draw(fig, 0);
      const px = fig.canvas.getContext("2d").getImageData(0, 0, fig.canvas.width, fig.canvas.height).data;
      let inked = 0;
      for (let i = 0; i < px.length; i += 4) if (px[i] + px[i + 1] + px[i + 2] < 3 * 255 - 200) inked++;
      if (inked > 100) drawn++;
    });
    const names = Array.prototype.map.call(document.querySelectorAll(".card h4"), function (h) { return h.textContent; });
    const literal = names.join("\n") === DATA.cards.map(function (c) { return c.style; }).join("\n");
    const inert = document.images.length === 0 && document.scripts.length === 2;
    const pass = drawn === figures.length && figures.length > 1 && literal && inert;
    document.title = (pass ? "SELFTEST PASS" : "SELFTEST FAIL") + " cards=" + figures.length + " drawn=" + drawn +
      " literal=" + literal + " inert=" + inert;
  }
})();
</script>
</body>
</html>
"##;

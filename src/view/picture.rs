//! Pictures in pure Rust (tiny-skia): filmstrips of stick figures and bar charts, with a
//! small built-in bitmap font for labels. Everything returns PNG bytes; writing them is the
//! caller's business.

use glam::DVec3;
use tiny_skia::{Color, FillRule, Paint, PathBuilder, Pixmap, Rect, Stroke, Transform};

use crate::body::contacts::Contacts;
use crate::motion::kinematics::ClipPoses;
use crate::motion::skeleton::Skeleton;

/// 5×7 glyphs, rows top to bottom, the low five bits of each byte left to right.
const GLYPHS: &[(char, [u8; 7])] = &[
    ('0', [0x0E, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0E]),
    ('1', [0x04, 0x0C, 0x04, 0x04, 0x04, 0x04, 0x0E]),
    ('2', [0x0E, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1F]),
    ('3', [0x1F, 0x02, 0x04, 0x02, 0x01, 0x11, 0x0E]),
    ('4', [0x02, 0x06, 0x0A, 0x12, 0x1F, 0x02, 0x02]),
    ('5', [0x1F, 0x10, 0x1E, 0x01, 0x01, 0x11, 0x0E]),
    ('6', [0x06, 0x08, 0x10, 0x1E, 0x11, 0x11, 0x0E]),
    ('7', [0x1F, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08]),
    ('8', [0x0E, 0x11, 0x11, 0x0E, 0x11, 0x11, 0x0E]),
    ('9', [0x0E, 0x11, 0x11, 0x0F, 0x01, 0x02, 0x0C]),
    ('A', [0x0E, 0x11, 0x11, 0x11, 0x1F, 0x11, 0x11]),
    ('B', [0x1E, 0x11, 0x11, 0x1E, 0x11, 0x11, 0x1E]),
    ('C', [0x0E, 0x11, 0x10, 0x10, 0x10, 0x11, 0x0E]),
    ('D', [0x1C, 0x12, 0x11, 0x11, 0x11, 0x12, 0x1C]),
    ('E', [0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x1F]),
    ('F', [0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x10]),
    ('G', [0x0E, 0x11, 0x10, 0x17, 0x11, 0x11, 0x0F]),
    ('H', [0x11, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11]),
    ('I', [0x0E, 0x04, 0x04, 0x04, 0x04, 0x04, 0x0E]),
    ('J', [0x07, 0x02, 0x02, 0x02, 0x02, 0x12, 0x0C]),
    ('K', [0x11, 0x12, 0x14, 0x18, 0x14, 0x12, 0x11]),
    ('L', [0x10, 0x10, 0x10, 0x10, 0x10, 0x10, 0x1F]),
    ('M', [0x11, 0x1B, 0x15, 0x15, 0x11, 0x11, 0x11]),
    ('N', [0x11, 0x11, 0x19, 0x15, 0x13, 0x11, 0x11]),
    ('O', [0x0E, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E]),
    ('P', [0x1E, 0x11, 0x11, 0x1E, 0x10, 0x10, 0x10]),
    ('Q', [0x0E, 0x11, 0x11, 0x11, 0x15, 0x12, 0x0D]),
    ('R', [0x1E, 0x11, 0x11, 0x1E, 0x14, 0x12, 0x11]),
    ('S', [0x0F, 0x10, 0x10, 0x0E, 0x01, 0x01, 0x1E]),
    ('T', [0x1F, 0x04, 0x04, 0x04, 0x04, 0x04, 0x04]),
    ('U', [0x11, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E]),
    ('V', [0x11, 0x11, 0x11, 0x11, 0x11, 0x0A, 0x04]),
    ('W', [0x11, 0x11, 0x11, 0x15, 0x15, 0x15, 0x0A]),
    ('X', [0x11, 0x11, 0x0A, 0x04, 0x0A, 0x11, 0x11]),
    ('Y', [0x11, 0x11, 0x11, 0x0A, 0x04, 0x04, 0x04]),
    ('Z', [0x1F, 0x01, 0x02, 0x04, 0x08, 0x10, 0x1F]),
    ('.', [0x00, 0x00, 0x00, 0x00, 0x00, 0x0C, 0x0C]),
    (',', [0x00, 0x00, 0x00, 0x00, 0x0C, 0x04, 0x08]),
    ('-', [0x00, 0x00, 0x00, 0x1F, 0x00, 0x00, 0x00]),
    ('+', [0x00, 0x04, 0x04, 0x1F, 0x04, 0x04, 0x00]),
    ('_', [0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x1F]),
    (':', [0x00, 0x0C, 0x0C, 0x00, 0x0C, 0x0C, 0x00]),
    ('/', [0x00, 0x01, 0x02, 0x04, 0x08, 0x10, 0x00]),
    ('(', [0x02, 0x04, 0x08, 0x08, 0x08, 0x04, 0x02]),
    (')', [0x08, 0x04, 0x02, 0x02, 0x02, 0x04, 0x08]),
    ('%', [0x18, 0x19, 0x02, 0x04, 0x08, 0x13, 0x03]),
    ('=', [0x00, 0x00, 0x1F, 0x00, 0x1F, 0x00, 0x00]),
    ('<', [0x02, 0x04, 0x08, 0x10, 0x08, 0x04, 0x02]),
    ('>', [0x08, 0x04, 0x02, 0x01, 0x02, 0x04, 0x08]),
    ('\'', [0x04, 0x04, 0x08, 0x00, 0x00, 0x00, 0x00]),
    ('"', [0x0A, 0x0A, 0x00, 0x00, 0x00, 0x00, 0x00]),
    ('!', [0x04, 0x04, 0x04, 0x04, 0x04, 0x00, 0x04]),
    ('?', [0x0E, 0x11, 0x01, 0x02, 0x04, 0x00, 0x04]),
    ('&', [0x0C, 0x12, 0x14, 0x08, 0x15, 0x12, 0x0D]),
    ('#', [0x0A, 0x0A, 0x1F, 0x0A, 0x1F, 0x0A, 0x0A]),
    ('[', [0x0E, 0x08, 0x08, 0x08, 0x08, 0x08, 0x0E]),
    (']', [0x0E, 0x02, 0x02, 0x02, 0x02, 0x02, 0x0E]),
    ('*', [0x00, 0x04, 0x15, 0x0E, 0x15, 0x04, 0x00]),
    (';', [0x00, 0x0C, 0x0C, 0x00, 0x0C, 0x04, 0x08]),
    ('@', [0x0E, 0x11, 0x17, 0x15, 0x17, 0x10, 0x0E]),
    ('~', [0x00, 0x00, 0x08, 0x15, 0x02, 0x00, 0x00]),
    ('°', [0x0C, 0x12, 0x12, 0x0C, 0x00, 0x00, 0x00]),
    ('×', [0x00, 0x11, 0x0A, 0x04, 0x0A, 0x11, 0x00]),
    ('−', [0x00, 0x00, 0x00, 0x1F, 0x00, 0x00, 0x00]),
    ('·', [0x00, 0x00, 0x00, 0x0C, 0x0C, 0x00, 0x00]),
    ('|', [0x04, 0x04, 0x04, 0x04, 0x04, 0x04, 0x04]),
];

/// Drawn for a character the font does not have: a hollow box, so that nothing silently
/// disappears from a label.
const UNKNOWN: [u8; 7] = [0x1F, 0x11, 0x11, 0x11, 0x11, 0x11, 0x1F];

fn color(r: u8, g: u8, b: u8) -> Paint<'static> {
    let mut p = Paint::default();
    p.set_color(Color::from_rgba8(r, g, b, 255));
    p.anti_alias = true;
    p
}

/// Draws `text` (upper-cased; characters the font lacks as boxes, spaces as gaps) with its
/// top left at `(x, y)`,
/// each font pixel `size` pixels wide. Returns the width drawn.
pub fn draw_text(pixmap: &mut Pixmap, text: &str, x: f32, y: f32, size: f32, paint: &Paint) -> f32 {
    let mut cx = x;
    for ch in text.chars().map(|c| c.to_ascii_uppercase()) {
        let glyph = GLYPHS
            .iter()
            .find(|g| g.0 == ch)
            .map(|g| &g.1)
            .or((!ch.is_whitespace()).then_some(&UNKNOWN));
        if let Some(rows) = glyph {
            for (r, bits) in rows.iter().enumerate() {
                for c in 0..5 {
                    if bits & (0x10 >> c) != 0
                        && let Some(rect) =
                            Rect::from_xywh(cx + c as f32 * size, y + r as f32 * size, size, size)
                    {
                        pixmap.fill_rect(rect, paint, Transform::identity(), None);
                    }
                }
            }
        }
        cx += 6.0 * size;
    }
    cx - x
}

/// The width [`draw_text`] would draw.
pub fn text_width(text: &str, size: f32) -> f32 {
    text.chars().count() as f32 * 6.0 * size
}

/// Which way the filmstrip camera looks.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum View {
    /// From the side of the direction of travel (the figure moves left to right).
    Side,
    /// From in front.
    Front,
    /// From above.
    Top,
    /// Side-on to the first clip's travel; front-on when it does not travel.
    Auto,
}

impl std::str::FromStr for View {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "side" => Ok(View::Side),
            "front" => Ok(View::Front),
            "top" => Ok(View::Top),
            "auto" => Ok(View::Auto),
            other => Err(format!("'{other}': views are side, front, top and auto")),
        }
    }
}

/// One row of a filmstrip: a clip's poses, which frames to draw, and foot contacts.
pub struct StripRow<'a> {
    pub label: String,
    pub skeleton: &'a Skeleton,
    pub poses: &'a ClipPoses,
    pub frames: Vec<usize>,
    /// Feet joints and their contact flags, to mark planted feet.
    pub feet: Vec<(usize, &'a [bool])>,
    /// Seconds per frame: each cell is labelled with its frame number and time.
    pub frame_time: f64,
}

impl<'a> StripRow<'a> {
    /// `count` frames evenly spread over the clip (or every `every`th frame).
    pub fn pick_frames(frames: usize, count: Option<usize>, every: Option<usize>) -> Vec<usize> {
        if frames == 0 {
            return Vec::new();
        }
        if let Some(k) = every {
            return (0..frames).step_by(k.max(1)).collect();
        }
        let n = count.unwrap_or(8).clamp(1, frames);
        if n == 1 {
            return vec![0];
        }
        (0..n).map(|i| i * (frames - 1) / (n - 1)).collect()
    }

    /// Contact flags of `contacts` for the feet `feet` (left, right).
    pub fn feet_of(feet: [usize; 2], contacts: &'a Contacts) -> Vec<(usize, &'a [bool])> {
        vec![
            (feet[0], &contacts.feet[0][..]),
            (feet[1], &contacts.feet[1][..]),
        ]
    }
}

/// The joints that are part of the body as drawn: all but a root that carries no geometry
/// (no End Site, and every child placed by its own position channels, as the Bandai
/// `joint_Root` under `Hips`): its links to those children are not bones but a pole from
/// wherever the root was left, often the origin.
pub fn body_joints(skeleton: &Skeleton) -> Vec<bool> {
    let n = skeleton.joint_count();
    (0..n)
        .map(|j| {
            let placed = |c: usize| skeleton.channels(c).iter().any(|ch| !ch.is_rotation());
            let mut children = skeleton.children(j).peekable();
            let detached = skeleton.parents()[j].is_none()
                && skeleton.end_sites()[j].is_none()
                && children.peek().is_some()
                && children.all(placed);
            !detached
        })
        .collect()
}

/// The bones to draw, `(parent, child)`: every link between two body joints.
pub fn bones(skeleton: &Skeleton) -> Vec<(usize, usize)> {
    let body = body_joints(skeleton);
    skeleton
        .parents()
        .iter()
        .enumerate()
        .filter_map(|(j, p)| p.filter(|&p| body[p] && body[j]).map(|p| (p, j)))
        .collect()
}

/// The mean of the body joints' positions (all joints if none is marked).
pub fn body_centre(positions: &[DVec3], body: &[bool]) -> DVec3 {
    let (sum, count) = positions
        .iter()
        .zip(body)
        .filter(|(_, b)| **b)
        .fold((DVec3::ZERO, 0usize), |(s, c), (p, _)| (s + *p, c + 1));
    if count == 0 {
        positions.iter().sum::<DVec3>() / positions.len().max(1) as f64
    } else {
        sum / count as f64
    }
}

/// The horizontal unit direction the first root-most joint travels over a clip.
fn travel_direction(poses: &ClipPoses, body: &[bool]) -> Option<DVec3> {
    let n = poses.frame_count();
    if n < 2 {
        return None;
    }
    let centre = |f: usize| body_centre(poses.global_positions(f), body);
    let d = centre(n - 1) - centre(0);
    DVec3::new(d.x, 0.0, d.z)
        .try_normalize()
        .filter(|_| d.length() > 1e-6)
}

/// Renders a filmstrip: one row per clip, the same camera and scale for all, each frame in
/// its own cell centred on the body, bones as lines, joints as dots, a ground line, planted
/// feet in red. Returns PNG bytes.
///
/// # Panics
/// Never for valid poses; an empty row list gives a small blank picture.
pub fn filmstrip(rows: &[StripRow], view: View, cell: u32) -> Vec<u8> {
    let columns = rows
        .iter()
        .map(|r| r.frames.len())
        .max()
        .unwrap_or(1)
        .max(1) as u32;
    let label_height = 22u32;
    let time_height = 14u32;
    let row_height = cell + label_height + time_height;
    let width = columns * cell + 20;
    let height = rows.len().max(1) as u32 * row_height + 10;
    let mut pixmap = Pixmap::new(width, height).expect("positive size");
    pixmap.fill(Color::from_rgba8(250, 250, 248, 255));
    // Axes: horizontal screen axis and depth from the view.
    let bodies: Vec<Vec<bool>> = rows.iter().map(|r| body_joints(r.skeleton)).collect();
    let first_travel = rows
        .first()
        .and_then(|r| travel_direction(r.poses, &bodies[0]));
    let forward = first_travel.unwrap_or(DVec3::Z);
    let (across, view) = match view {
        View::Auto if first_travel.is_none() => (forward.cross(DVec3::Y), View::Front),
        View::Front => (forward.cross(DVec3::Y), View::Front),
        v => (forward, v),
    };
    let project = |p: DVec3| -> (f64, f64) {
        match view {
            View::Top => (p.dot(across), p.dot(DVec3::Y.cross(across))),
            _ => (p.dot(across), p.y),
        }
    };
    // One scale for every row: the tallest extent of any drawn pose (body joints only, so a
    // root left at the origin of a long take does not shrink the figures).
    let mut extent: f64 = 1e-9;
    for (r, body) in rows.iter().zip(&bodies) {
        for &f in &r.frames {
            let pts: Vec<(f64, f64)> = r
                .poses
                .global_positions(f)
                .iter()
                .zip(body)
                .filter(|(_, b)| **b)
                .map(|(&p, _)| project(p))
                .collect();
            let (lo, hi) = pts
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                    (lo.min(p.1), hi.max(p.1))
                });
            let (lx, hx) = pts
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                    (lo.min(p.0), hi.max(p.0))
                });
            extent = extent.max(hi - lo).max(hx - lx);
        }
    }
    let scale = 0.8 * cell as f64 / extent;
    let ink = color(40, 40, 48);
    let joint_paint = color(30, 90, 180);
    let planted = color(210, 40, 40);
    let ground = color(150, 150, 140);
    let stroke = Stroke {
        width: (cell as f32 / 90.0).max(1.5),
        ..Stroke::default()
    };
    let caption = color(110, 110, 104);
    for (ri, (r, body)) in rows.iter().zip(&bodies).enumerate() {
        let top = 5.0 + ri as f32 * row_height as f32;
        draw_text(&mut pixmap, &r.label, 10.0, top + 4.0, 2.0, &ink);
        // The floor of this row: the lowest body point over its drawn frames.
        let floor = r
            .frames
            .iter()
            .flat_map(|&f| {
                r.poses
                    .global_positions(f)
                    .iter()
                    .zip(body)
                    .filter(|(_, b)| **b)
                    .map(|(&p, _)| project(p).1)
            })
            .fold(f64::INFINITY, f64::min);
        let links = bones(r.skeleton);
        for (ci, &f) in r.frames.iter().enumerate() {
            let gp = r.poses.global_positions(f);
            // The camera follows the body: each cell centred on its own body joints.
            let centre = project(body_centre(gp, body)).0;
            let ox = 10.0 + ci as f64 * cell as f64 + cell as f64 / 2.0;
            let base = (top + label_height as f32) as f64 + 0.9 * cell as f64;
            let to_screen = |p: DVec3| {
                let (x, y) = project(p);
                (
                    (ox + (x - centre) * scale) as f32,
                    (base - (y - floor) * scale) as f32,
                )
            };
            let mut pb = PathBuilder::new();
            pb.move_to((ox - 0.45 * cell as f64) as f32, base as f32);
            pb.line_to((ox + 0.45 * cell as f64) as f32, base as f32);
            if let Some(path) = pb.finish() {
                pixmap.stroke_path(&path, &ground, &stroke, Transform::identity(), None);
            }
            let time = format!("{f}  {:.2} S", f as f64 * r.frame_time);
            let size = 1.0f32.max((cell as f32 / 160.0).round());
            draw_text(
                &mut pixmap,
                &time,
                ox as f32 - text_width(&time, size) / 2.0,
                base as f32 + 0.1 * cell as f32 - 7.0 * size + (time_height as f32) / 2.0,
                size,
                &caption,
            );
            let mut path_builder = PathBuilder::new();
            for &(p, j) in &links {
                let (a, b) = (to_screen(gp[p]), to_screen(gp[j]));
                path_builder.move_to(a.0, a.1);
                path_builder.line_to(b.0, b.1);
            }
            if let Some(path) = path_builder.finish() {
                pixmap.stroke_path(&path, &ink, &stroke, Transform::identity(), None);
            }
            let radius = stroke.width * 1.3;
            for (&p, _) in gp.iter().zip(body).filter(|(_, b)| **b) {
                let (x, y) = to_screen(p);
                if let Some(c) = PathBuilder::from_circle(x, y, radius) {
                    pixmap.fill_path(
                        &c,
                        &joint_paint,
                        FillRule::Winding,
                        Transform::identity(),
                        None,
                    );
                }
            }
            for (joint, flags) in &r.feet {
                if flags.get(f).copied().unwrap_or(false) {
                    let (x, y) = to_screen(gp[*joint]);
                    if let Some(c) = PathBuilder::from_circle(x, y, radius * 2.2) {
                        pixmap.fill_path(
                            &c,
                            &planted,
                            FillRule::Winding,
                            Transform::identity(),
                            None,
                        );
                    }
                }
            }
        }
    }
    pixmap.encode_png().expect("a pixmap encodes")
}

/// One group of bars: a label and values (one per series).
pub struct BarGroup {
    pub label: String,
    pub values: Vec<f64>,
}

/// Round tick values covering `lo..=hi`: steps of 1, 2 or 5 times a power of ten, about
/// `count` of them, with the decimals the step needs (0, 5, 10° rather than +12.66).
pub fn nice_ticks(lo: f64, hi: f64, count: usize) -> (Vec<f64>, usize) {
    if !(lo.is_finite() && hi.is_finite()) || hi <= lo {
        return (vec![lo], 2);
    }
    let raw = (hi - lo) / count.max(1) as f64;
    let power = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * power)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * power);
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    let ticks = (first..=last).map(|k| k as f64 * step).collect();
    let decimals = (-step.log10().floor()).max(0.0) as usize;
    (ticks, decimals)
}

/// A tick value as text: `decimals` places, and no "-0".
fn tick_text(v: f64, decimals: usize) -> String {
    let text = format!("{v:.decimals$}");
    if text
        .trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        text.trim_start_matches('-').to_string()
    } else {
        text
    }
}

/// A grouped bar chart with a zero line, value axis ticks and a legend. Returns PNG bytes.
pub fn bar_chart(title: &str, series: &[&str], groups: &[BarGroup]) -> Vec<u8> {
    let palette = [
        (60, 120, 200),
        (220, 140, 40),
        (120, 120, 120),
        (80, 170, 90),
    ];
    let left = 70.0f32;
    let n_series = series.len().max(1) as f32;
    // A few groups spread over the chart's least width (the legend's), with wider bars,
    // instead of crowding its left edge.
    let group_width =
        (12.0 * n_series + 10.0).max((500.0 - left - 20.0) / groups.len().max(1) as f32);
    let bar = ((group_width - 10.0) / n_series).min(40.0);
    let plot_height = 320.0f32;
    let label_space = 8.0 + 12.0 * groups.iter().map(|g| g.label.len()).max().unwrap_or(1) as f32;
    let width = (left + 20.0 + group_width * groups.len().max(1) as f32).max(500.0) as u32;
    let height = (60.0 + plot_height + label_space + 40.0) as u32;
    let mut pixmap = Pixmap::new(width, height).expect("positive size");
    pixmap.fill(Color::from_rgba8(255, 255, 255, 255));
    let ink = color(30, 30, 30);
    draw_text(&mut pixmap, title, left, 10.0, 2.0, &ink);
    for (k, s) in series.iter().enumerate() {
        let (r, g, b) = palette[k % palette.len()];
        let x = left + k as f32 * 160.0;
        if let Some(rect) = Rect::from_xywh(x, 32.0, 12.0, 12.0) {
            pixmap.fill_rect(rect, &color(r, g, b), Transform::identity(), None);
        }
        draw_text(&mut pixmap, s, x + 18.0, 34.0, 1.5, &ink);
    }
    let values = groups
        .iter()
        .flat_map(|g| g.values.iter().copied())
        .filter(|v| v.is_finite());
    let (lo, hi) = values.fold((0.0f64, 0.0f64), |(lo, hi), v| (lo.min(v), hi.max(v)));
    let span = (hi - lo).max(1e-9);
    let top = 60.0f32;
    let y_of = |v: f64| top + ((hi - v) / span) as f32 * plot_height;
    let thin = Stroke {
        width: 1.0,
        ..Stroke::default()
    };
    let (ticks, decimals) = nice_ticks(lo, hi, 5);
    for v in ticks {
        let y = y_of(v);
        let mut pb = PathBuilder::new();
        pb.move_to(left, y);
        pb.line_to(width as f32 - 10.0, y);
        if let Some(p) = pb.finish() {
            pixmap.stroke_path(
                &p,
                &color(225, 225, 225),
                &thin,
                Transform::identity(),
                None,
            );
        }
        draw_text(
            &mut pixmap,
            &tick_text(v, decimals),
            5.0,
            y - 5.0,
            1.5,
            &ink,
        );
    }
    let zero = y_of(0.0);
    let mut pb = PathBuilder::new();
    pb.move_to(left, zero);
    pb.line_to(width as f32 - 10.0, zero);
    if let Some(p) = pb.finish() {
        pixmap.stroke_path(&p, &ink, &thin, Transform::identity(), None);
    }
    for (gi, g) in groups.iter().enumerate() {
        let x0 = left + 5.0 + gi as f32 * group_width;
        for (k, v) in g.values.iter().enumerate() {
            if !v.is_finite() {
                continue;
            }
            let (r, gg, b) = palette[k % palette.len()];
            let (y1, y2) = (y_of(*v).min(zero), y_of(*v).max(zero));
            if let Some(rect) =
                Rect::from_xywh(x0 + k as f32 * bar, y1, bar - 1.0, (y2 - y1).max(1.0))
            {
                pixmap.fill_rect(rect, &color(r, gg, b), Transform::identity(), None);
            }
        }
        // Labels run downwards, one character under the other.
        for (c, ch) in g.label.chars().enumerate() {
            draw_text(
                &mut pixmap,
                &ch.to_string(),
                x0 + 2.0,
                top + plot_height + 8.0 + c as f32 * 12.0,
                1.5,
                &ink,
            );
        }
    }
    pixmap.encode_png().expect("a pixmap encodes")
}

/// One curve of a [`line_chart`]: a label and points `(x, y)`, x in `[0, 1]`.
pub struct Curve {
    pub label: String,
    pub points: Vec<(f64, f64)>,
}

/// A named vertical line of a [`line_chart`]: a keytime at normalised time `at`.
pub struct Marker {
    pub at: f64,
    pub name: String,
}

/// Curves over normalised time on shared axes, with dashed vertical markers (keytimes,
/// named above the plot), round ticks on both axes and a legend. Returns PNG bytes.
pub fn line_chart(title: &str, y_label: &str, curves: &[Curve], markers: &[Marker]) -> Vec<u8> {
    let palette = [
        (60, 120, 200),
        (220, 140, 40),
        (80, 170, 90),
        (200, 60, 60),
        (140, 90, 190),
    ];
    let (width, height) = (900u32, 460u32);
    let (left, top, right, bottom) = (80.0f32, 70.0f32, 20.0f32, 50.0f32);
    let plot_w = width as f32 - left - right;
    let plot_h = height as f32 - top - bottom;
    let mut pixmap = Pixmap::new(width, height).expect("positive size");
    pixmap.fill(Color::from_rgba8(255, 255, 255, 255));
    let ink = color(30, 30, 30);
    draw_text(&mut pixmap, title, left, 10.0, 2.0, &ink);
    for (k, c) in curves.iter().enumerate() {
        let (r, g, b) = palette[k % palette.len()];
        let x = left + (k % 3) as f32 * 270.0;
        let y = 34.0 + (k / 3) as f32 * 14.0;
        if let Some(rect) = Rect::from_xywh(x, y, 12.0, 10.0) {
            pixmap.fill_rect(rect, &color(r, g, b), Transform::identity(), None);
        }
        draw_text(&mut pixmap, &c.label, x + 18.0, y, 1.5, &ink);
    }
    let ys = curves
        .iter()
        .flat_map(|c| c.points.iter().map(|p| p.1))
        .filter(|v| v.is_finite());
    let (mut lo, mut hi) = ys.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    });
    if !lo.is_finite() {
        (lo, hi) = (0.0, 1.0);
    }
    if hi - lo < 1e-9 {
        lo -= 0.5;
        hi += 0.5;
    }
    let pad = 0.05 * (hi - lo);
    let (lo, hi) = (lo - pad, hi + pad);
    let sx = |x: f64| left + x.clamp(0.0, 1.0) as f32 * plot_w;
    let sy = |y: f64| top + ((hi - y) / (hi - lo)) as f32 * plot_h;
    let thin = Stroke {
        width: 1.0,
        ..Stroke::default()
    };
    let grid = color(228, 228, 228);
    let (ticks, decimals) = nice_ticks(lo, hi, 5);
    for v in ticks {
        let mut pb = PathBuilder::new();
        pb.move_to(left, sy(v));
        pb.line_to(left + plot_w, sy(v));
        if let Some(p) = pb.finish() {
            pixmap.stroke_path(&p, &grid, &thin, Transform::identity(), None);
        }
        draw_text(
            &mut pixmap,
            &tick_text(v, decimals),
            5.0,
            sy(v) - 5.0,
            1.5,
            &ink,
        );
    }
    // The time axis: quarters of the keyed range.
    for q in 0..=4 {
        let x = q as f64 / 4.0;
        let label = tick_text(x, 2);
        draw_text(
            &mut pixmap,
            &label,
            sx(x) - 0.5 * text_width(&label, 1.5),
            top + plot_h + 4.0,
            1.5,
            &ink,
        );
    }
    let marker = color(150, 150, 150);
    let dashed = Stroke {
        width: 1.5,
        dash: tiny_skia::StrokeDash::new(vec![6.0, 4.0], 0.0),
        ..Stroke::default()
    };
    for m in markers {
        let mut pb = PathBuilder::new();
        pb.move_to(sx(m.at), top);
        pb.line_to(sx(m.at), top + plot_h);
        if let Some(p) = pb.finish() {
            pixmap.stroke_path(&p, &marker, &dashed, Transform::identity(), None);
        }
        let w = text_width(&m.name, 1.0);
        draw_text(
            &mut pixmap,
            &m.name,
            (sx(m.at) - 0.5 * w).clamp(0.0, width as f32 - w),
            top - 10.0,
            1.0,
            &ink,
        );
    }
    let frame =
        PathBuilder::from_rect(Rect::from_xywh(left, top, plot_w, plot_h).expect("positive"));
    pixmap.stroke_path(&frame, &ink, &thin, Transform::identity(), None);
    draw_text(
        &mut pixmap,
        "normalised time, first keytime to last (keytimes dashed, named above)",
        left,
        top + plot_h + 18.0,
        1.5,
        &ink,
    );
    draw_text(
        &mut pixmap,
        y_label,
        left + plot_w - text_width(y_label, 1.5),
        top + plot_h + 34.0,
        1.5,
        &ink,
    );
    let line = Stroke {
        width: 2.0,
        ..Stroke::default()
    };
    for (k, c) in curves.iter().enumerate() {
        let (r, g, b) = palette[k % palette.len()];
        let mut pb = PathBuilder::new();
        let mut started = false;
        for &(x, y) in &c.points {
            if !y.is_finite() {
                started = false;
                continue;
            }
            if started {
                pb.line_to(sx(x), sy(y));
            } else {
                pb.move_to(sx(x), sy(y));
                started = true;
            }
        }
        if let Some(p) = pb.finish() {
            pixmap.stroke_path(&p, &color(r, g, b), &line, Transform::identity(), None);
        }
    }
    pixmap.encode_png().expect("a pixmap encodes")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_round_and_cover_the_range() {
        let (t, d) = nice_ticks(-3.2, 12.66, 5);
        assert_eq!(t, vec![0.0, 5.0, 10.0]);
        assert_eq!(d, 0);
        let (t, d) = nice_ticks(0.012, 0.087, 5);
        assert_eq!(d, 2);
        assert!(
            t.iter()
                .all(|v| ((v * 100.0).round() - v * 100.0).abs() < 1e-9),
            "{t:?}"
        );
        assert_eq!(tick_text(-0.0, 1), "0.0");
        assert_eq!(nice_ticks(1.0, 1.0, 5).0, vec![1.0]);
    }
}

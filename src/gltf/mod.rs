//! glTF 2.0 output: a clip as a skinned, animated skeleton that any glTF viewer shows.
//!
//! [`document`] is a pure function from a skeleton and clip to a [`Document`] (the glTF JSON
//! and its one binary buffer); [`to_glb`] and [`to_gltf`] encode it as bytes, and
//! [`write_file`] picks the encoding from the file name (`.glb` binary, `.gltf` JSON with the
//! buffer embedded as a data URI).
//!
//! What is written:
//! - one node per joint, in the skeleton's order and hierarchy, named as in the BVH, its
//!   rest translation the joint's offset and its rest rotation the identity;
//! - a skin over those nodes whose bind pose is that rest pose, and one skinned mesh node
//!   with a small eight-faced "bone" from every joint to each child (and End Site), bound
//!   rigidly to the joint, so that the figure shows without a bone display;
//! - one animation, with a key at every frame time `i · frame_time`: a translation channel
//!   for every joint with position channels, a rotation channel for every joint with
//!   rotation channels, values as in the clip.
//!
//! Coordinates are the file's own: +Y up, as glTF wants, and the file's units (glTF
//! assumes metres: a Bandai file in centimetres shows 100 times too large unless the viewer
//! rescales). Values are `f32`, as glTF stores them.

use std::path::Path;

use glam::{DQuat, DVec3};
use gltf_json as json;
use json::validation::{Checked::Valid, USize64};

use crate::motion::kinematics::rest_positions;
use crate::motion::skeleton::{Clip, Skeleton};

/// A failure to build or write a glTF file.
#[derive(Debug, thiserror::Error)]
pub enum GltfError {
    #[error("{path}: cannot write glTF: {source}")]
    Io {
        path: String,
        source: std::io::Error,
    },
    #[error("glTF JSON: {0}")]
    Json(#[from] serde_json::Error),
    #[error("{0}: a glTF file is named .glb (binary) or .gltf (JSON)")]
    Extension(String),
    #[error("the clip has {found} joints but the skeleton {expected}")]
    Mismatch { expected: usize, found: usize },
    #[error("{0} joints: a glTF skin holds at most 65535")]
    TooManyJoints(usize),
    #[error("the glTF buffer would be {0} bytes, over the 4 GiB a .glb can hold")]
    TooLarge(usize),
    #[error("the clip has no frames")]
    Empty,
}

/// The two glTF encodings.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// `.glb`: one binary file, JSON and buffer in chunks.
    Glb,
    /// `.gltf`: JSON text with the buffer embedded as a base64 data URI.
    Gltf,
}

impl Format {
    /// The format a file name asks for: `Some` for `.glb` and `.gltf` (any case).
    pub fn of_path(path: &Path) -> Option<Format> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "glb" => Some(Format::Glb),
            "gltf" => Some(Format::Gltf),
            _ => None,
        }
    }
}

/// The glTF JSON and the bytes of its single buffer.
#[derive(Clone, Debug)]
pub struct Document {
    pub root: json::Root,
    pub buffer: Vec<u8>,
}

/// Builds the buffer and its views and accessors.
struct Builder {
    root: json::Root,
    buffer: Vec<u8>,
}

enum Data<'a> {
    Floats(&'a [f32]),
    U16(&'a [u16]),
}

impl Builder {
    fn accessor(
        &mut self,
        data: Data<'_>,
        type_: json::accessor::Type,
        target: Option<json::buffer::Target>,
        bounds: bool,
        name: &str,
    ) -> json::Index<json::Accessor> {
        while self.buffer.len() % 4 != 0 {
            self.buffer.push(0);
        }
        let offset = self.buffer.len();
        let width = match type_ {
            json::accessor::Type::Scalar => 1,
            json::accessor::Type::Vec2 => 2,
            json::accessor::Type::Vec3 => 3,
            json::accessor::Type::Vec4 => 4,
            json::accessor::Type::Mat2 => 4,
            json::accessor::Type::Mat3 => 9,
            json::accessor::Type::Mat4 => 16,
        };
        let (component, len, min, max) = match data {
            Data::Floats(values) => {
                for v in values {
                    self.buffer.extend_from_slice(&v.to_le_bytes());
                }
                let (min, max) = if bounds {
                    let mut lo = vec![f32::INFINITY; width];
                    let mut hi = vec![f32::NEG_INFINITY; width];
                    for chunk in values.chunks(width) {
                        for (k, v) in chunk.iter().enumerate() {
                            lo[k] = lo[k].min(*v);
                            hi[k] = hi[k].max(*v);
                        }
                    }
                    (Some(serde_json::json!(lo)), Some(serde_json::json!(hi)))
                } else {
                    (None, None)
                };
                (json::accessor::ComponentType::F32, values.len(), min, max)
            }
            Data::U16(values) => {
                for v in values {
                    self.buffer.extend_from_slice(&v.to_le_bytes());
                }
                (json::accessor::ComponentType::U16, values.len(), None, None)
            }
        };
        let view = self.root.push(json::buffer::View {
            buffer: json::Index::new(0),
            byte_length: USize64::from(self.buffer.len() - offset),
            byte_offset: Some(USize64::from(offset)),
            byte_stride: None,
            name: None,
            target: target.map(Valid),
            extensions: None,
            extras: Default::default(),
        });
        self.root.push(json::Accessor {
            buffer_view: Some(view),
            byte_offset: None,
            count: USize64::from(len / width),
            component_type: Valid(json::accessor::GenericComponentType(component)),
            extensions: None,
            extras: Default::default(),
            type_: Valid(type_),
            min,
            max,
            name: Some(name.to_string()),
            normalized: false,
            sparse: None,
        })
    }
}

/// A small eight-faced bone from `head` to `tail` (flat-shaded triangles), appended to
/// `positions` and `normals`; nothing for a bone shorter than `min_length`.
fn push_bone(
    head: DVec3,
    tail: DVec3,
    min_length: f64,
    positions: &mut Vec<f32>,
    normals: &mut Vec<f32>,
) -> usize {
    let axis = tail - head;
    let length = axis.length();
    if length < min_length || !length.is_finite() {
        return 0;
    }
    let dir = axis / length;
    let helper = if dir.y.abs() < 0.9 {
        DVec3::Y
    } else {
        DVec3::X
    };
    let u = dir.cross(helper).normalize();
    let v = dir.cross(u);
    let radius = 0.1 * length;
    let waist = head + axis * 0.2;
    let ring = [
        waist + u * radius,
        waist + v * radius,
        waist - u * radius,
        waist - v * radius,
    ];
    let mut triangles = 0;
    for k in 0..4 {
        let (a, b) = (ring[k], ring[(k + 1) % 4]);
        for tri in [[head, b, a], [tail, a, b]] {
            let n = (tri[1] - tri[0]).cross(tri[2] - tri[0]).normalize_or_zero();
            for p in tri {
                positions.extend_from_slice(&[p.x as f32, p.y as f32, p.z as f32]);
                normals.extend_from_slice(&[n.x as f32, n.y as f32, n.z as f32]);
            }
            triangles += 1;
        }
    }
    triangles * 3
}

fn vec3(v: DVec3) -> [f32; 3] {
    [v.x as f32, v.y as f32, v.z as f32]
}

fn quat(q: DQuat) -> [f32; 4] {
    let q = q.normalize();
    [q.x as f32, q.y as f32, q.z as f32, q.w as f32]
}

/// The glTF document of `clip` on `skeleton`; `name` names the scene and the animation.
///
/// # Errors
/// [`GltfError::Mismatch`] if the clip is for another joint count, [`GltfError::Empty`] for a
/// clip without frames, [`GltfError::TooManyJoints`] past 65535 joints.
pub fn document(skeleton: &Skeleton, clip: &Clip, name: &str) -> Result<Document, GltfError> {
    let n = skeleton.joint_count();
    if clip.joint_count() != n {
        return Err(GltfError::Mismatch {
            expected: n,
            found: clip.joint_count(),
        });
    }
    if clip.frame_count() == 0 {
        return Err(GltfError::Empty);
    }
    if n > usize::from(u16::MAX) {
        return Err(GltfError::TooManyJoints(n));
    }
    let mut b = Builder {
        root: json::Root {
            asset: json::Asset {
                generator: Some(format!("styledb {}", env!("CARGO_PKG_VERSION"))),
                version: "2.0".into(),
                copyright: None,
                extensions: None,
                extras: Default::default(),
                min_version: None,
            },
            ..Default::default()
        },
        buffer: Vec::new(),
    };
    let parents = skeleton.parents();
    // Joint nodes: index j is joint j.
    for j in 0..n {
        let children: Vec<json::Index<json::Node>> = skeleton
            .children(j)
            .map(|c| json::Index::new(c as u32))
            .collect();
        b.root.push(json::Node {
            name: Some(skeleton.names()[j].clone()),
            translation: Some(vec3(skeleton.offsets()[j])),
            children: (!children.is_empty()).then_some(children),
            ..Default::default()
        });
    }
    // The bind pose: rest offsets, identity rotations, so each joint's bind transform is a
    // translation to its rest position.
    let rest = rest_positions(skeleton);
    let body = {
        let (lo, hi) = rest.iter().fold(
            (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
            |(lo, hi), p| (lo.min(*p), hi.max(*p)),
        );
        (hi - lo).length()
    };
    let min_length = (1e-4 * body).max(1e-9);
    let (mut positions, mut normals, mut joints) = (Vec::new(), Vec::new(), Vec::new());
    for j in 0..n {
        let mut bound = 0;
        if let Some(p) = parents[j] {
            bound += push_bone(rest[p], rest[j], min_length, &mut positions, &mut normals);
            joints.extend(std::iter::repeat_n(p as u16, bound));
        }
        if let Some(end) = skeleton.end_sites()[j] {
            let made = push_bone(
                rest[j],
                rest[j] + end,
                min_length,
                &mut positions,
                &mut normals,
            );
            joints.extend(std::iter::repeat_n(j as u16, made));
        }
    }
    let mut scene_nodes: Vec<json::Index<json::Node>> = (0..n)
        .filter(|&j| parents[j].is_none())
        .map(|j| json::Index::new(j as u32))
        .collect();
    let inverse_binds: Vec<f32> = rest
        .iter()
        .flat_map(|p| {
            let mut m = [0.0f32; 16];
            m[0] = 1.0;
            m[5] = 1.0;
            m[10] = 1.0;
            m[15] = 1.0;
            m[12] = -p.x as f32;
            m[13] = -p.y as f32;
            m[14] = -p.z as f32;
            m
        })
        .collect();
    let ibm = b.accessor(
        Data::Floats(&inverse_binds),
        json::accessor::Type::Mat4,
        None,
        false,
        "inverse bind matrices",
    );
    let skin = b.root.push(json::Skin {
        extensions: None,
        extras: Default::default(),
        inverse_bind_matrices: Some(ibm),
        joints: (0..n).map(|j| json::Index::new(j as u32)).collect(),
        name: Some("skeleton".into()),
        skeleton: scene_nodes.first().copied(),
    });
    if !positions.is_empty() {
        let vertex_count = positions.len() / 3;
        let joint_indices: Vec<u16> = joints.iter().flat_map(|&j| [j, 0, 0, 0]).collect();
        let weights: Vec<f32> = (0..vertex_count)
            .flat_map(|_| [1.0f32, 0.0, 0.0, 0.0])
            .collect();
        let attr = |t| Some(json::buffer::Target::ArrayBuffer).filter(|_| t);
        let pos = b.accessor(
            Data::Floats(&positions),
            json::accessor::Type::Vec3,
            attr(true),
            true,
            "bone positions",
        );
        let nor = b.accessor(
            Data::Floats(&normals),
            json::accessor::Type::Vec3,
            attr(true),
            false,
            "bone normals",
        );
        let jnt = b.accessor(
            Data::U16(&joint_indices),
            json::accessor::Type::Vec4,
            attr(true),
            false,
            "bone joints",
        );
        let wgt = b.accessor(
            Data::Floats(&weights),
            json::accessor::Type::Vec4,
            attr(true),
            false,
            "bone weights",
        );
        let material = b.root.push(json::Material {
            name: Some("bone".into()),
            pbr_metallic_roughness: json::material::PbrMetallicRoughness {
                base_color_factor: json::material::PbrBaseColorFactor([0.75, 0.72, 0.66, 1.0]),
                metallic_factor: json::material::StrengthFactor(0.0),
                roughness_factor: json::material::StrengthFactor(0.8),
                ..Default::default()
            },
            ..Default::default()
        });
        let mut attributes = std::collections::BTreeMap::new();
        attributes.insert(Valid(json::mesh::Semantic::Positions), pos);
        attributes.insert(Valid(json::mesh::Semantic::Normals), nor);
        attributes.insert(Valid(json::mesh::Semantic::Joints(0)), jnt);
        attributes.insert(Valid(json::mesh::Semantic::Weights(0)), wgt);
        let mesh = b.root.push(json::Mesh {
            extensions: None,
            extras: Default::default(),
            name: Some("bones".into()),
            primitives: vec![json::mesh::Primitive {
                attributes,
                extensions: None,
                extras: Default::default(),
                indices: None,
                material: Some(material),
                mode: Valid(json::mesh::Mode::Triangles),
                targets: None,
            }],
            weights: None,
        });
        let node = b.root.push(json::Node {
            name: Some("bones".into()),
            mesh: Some(mesh),
            skin: Some(skin),
            ..Default::default()
        });
        scene_nodes.push(node);
    }
    // The animation: one key per frame.
    let frames = clip.frame_count();
    let times: Vec<f32> = (0..frames)
        .map(|i| (i as f64 * clip.frame_time()) as f32)
        .collect();
    let input = b.accessor(
        Data::Floats(&times),
        json::accessor::Type::Scalar,
        None,
        true,
        "frame times",
    );
    let mut channels = Vec::new();
    let mut samplers = Vec::new();
    for j in 0..n {
        let axes = skeleton.channels(j);
        let has_position = axes.iter().any(|c| !c.is_rotation());
        let has_rotation = axes.iter().any(|c| c.is_rotation());
        if has_position {
            let values: Vec<f32> = (0..frames)
                .flat_map(|f| vec3(clip.local_translations(f)[j]))
                .collect();
            let output = b.accessor(
                Data::Floats(&values),
                json::accessor::Type::Vec3,
                None,
                false,
                &format!("{} translation", skeleton.names()[j]),
            );
            samplers.push(sampler(input, output));
            channels.push(channel(
                samplers.len() - 1,
                j,
                json::animation::Property::Translation,
            ));
        }
        if has_rotation {
            // Consecutive keys in one hemisphere, so that interpolation takes the short way.
            let mut previous = DQuat::IDENTITY;
            let values: Vec<f32> = (0..frames)
                .flat_map(|f| {
                    let mut q = clip.local_rotations(f)[j];
                    if f > 0 && q.dot(previous) < 0.0 {
                        q = -q;
                    }
                    previous = q;
                    quat(q)
                })
                .collect();
            let output = b.accessor(
                Data::Floats(&values),
                json::accessor::Type::Vec4,
                None,
                false,
                &format!("{} rotation", skeleton.names()[j]),
            );
            samplers.push(sampler(input, output));
            channels.push(channel(
                samplers.len() - 1,
                j,
                json::animation::Property::Rotation,
            ));
        }
    }
    if !channels.is_empty() {
        b.root.push(json::Animation {
            extensions: None,
            extras: Default::default(),
            channels,
            name: Some(name.to_string()),
            samplers,
        });
    }
    let scene = b.root.push(json::Scene {
        extensions: None,
        extras: Default::default(),
        name: Some(name.to_string()),
        nodes: scene_nodes,
    });
    b.root.scene = Some(scene);
    while b.buffer.len() % 4 != 0 {
        b.buffer.push(0);
    }
    b.root.push(json::Buffer {
        byte_length: USize64::from(b.buffer.len()),
        name: None,
        uri: None,
        extensions: None,
        extras: Default::default(),
    });
    Ok(Document {
        root: b.root,
        buffer: b.buffer,
    })
}

fn sampler(
    input: json::Index<json::Accessor>,
    output: json::Index<json::Accessor>,
) -> json::animation::Sampler {
    json::animation::Sampler {
        extensions: None,
        extras: Default::default(),
        input,
        interpolation: Valid(json::animation::Interpolation::Linear),
        output,
    }
}

fn channel(
    sampler: usize,
    joint: usize,
    path: json::animation::Property,
) -> json::animation::Channel {
    json::animation::Channel {
        sampler: json::Index::new(sampler as u32),
        target: json::animation::Target {
            extensions: None,
            extras: Default::default(),
            node: json::Index::new(joint as u32),
            path: Valid(path),
        },
        extensions: None,
        extras: Default::default(),
    }
}

/// The binary `.glb` encoding: a 12-byte header, the JSON chunk (space-padded) and the
/// buffer chunk (zero-padded).
///
/// # Errors
/// [`GltfError::TooLarge`] past the 4 GiB a `.glb` length field holds.
pub fn to_glb(doc: &Document) -> Result<Vec<u8>, GltfError> {
    let mut text = doc.root.to_vec()?;
    while text.len() % 4 != 0 {
        text.push(b' ');
    }
    let mut bin = doc.buffer.clone();
    while bin.len() % 4 != 0 {
        bin.push(0);
    }
    let total = 12 + 8 + text.len() + 8 + bin.len();
    let len32 = |v: usize| u32::try_from(v).map_err(|_| GltfError::TooLarge(total));
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&len32(total)?.to_le_bytes());
    out.extend_from_slice(&len32(text.len())?.to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&text);
    out.extend_from_slice(&len32(bin.len())?.to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(&bin);
    Ok(out)
}

/// The `.gltf` encoding: JSON with the buffer as a base64 data URI.
///
/// # Errors
/// [`GltfError::Json`] if the JSON cannot be written.
pub fn to_gltf(doc: &Document) -> Result<String, GltfError> {
    let mut root = doc.root.clone();
    if let Some(buffer) = root.buffers.first_mut() {
        buffer.uri = Some(format!(
            "data:application/octet-stream;base64,{}",
            base64(&doc.buffer)
        ));
    }
    Ok(root.to_string_pretty()?)
}

fn base64(bytes: &[u8]) -> String {
    const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            chunk.get(1).copied().unwrap_or(0),
            chunk.get(2).copied().unwrap_or(0),
        ];
        let word = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for k in 0..4 {
            if k <= chunk.len() {
                out.push(ALPHABET[((word >> (18 - 6 * k)) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

/// The bytes of `clip` as a glTF file of `format`.
///
/// # Errors
/// As [`document`], [`to_glb`] and [`to_gltf`].
pub fn encode(
    skeleton: &Skeleton,
    clip: &Clip,
    name: &str,
    format: Format,
) -> Result<Vec<u8>, GltfError> {
    let doc = document(skeleton, clip, name)?;
    match format {
        Format::Glb => to_glb(&doc),
        Format::Gltf => to_gltf(&doc).map(String::into_bytes),
    }
}

/// Writes `clip` to `path` as `.glb` or `.gltf`, as its name says.
///
/// # Errors
/// [`GltfError::Extension`] for another name, else as [`encode`], and [`GltfError::Io`].
pub fn write_file(skeleton: &Skeleton, clip: &Clip, path: &Path) -> Result<(), GltfError> {
    let format =
        Format::of_path(path).ok_or_else(|| GltfError::Extension(path.display().to_string()))?;
    let name = path
        .file_stem()
        .map_or_else(|| "motion".into(), |s| s.to_string_lossy().into_owned());
    let bytes = encode(skeleton, clip, &name, format)?;
    std::fs::write(path, bytes).map_err(|source| GltfError::Io {
        path: path.display().to_string(),
        source,
    })
}

#[cfg(test)]
mod tests {
    use super::base64;

    #[test]
    fn base64_matches_the_rfc_examples() {
        for (plain, coded) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ] {
            assert_eq!(base64(plain.as_bytes()), coded);
        }
    }
}

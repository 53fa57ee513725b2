//! Binary glTF 2.0 (`.glb`) of one individual's animation, for Blender, three.js and any glTF
//! viewer (SPEC §3–5 motion, played at the animation's fps).
//!
//! The rig's rigid motions become node rotations and everything else morph targets:
//!
//! ```text
//! head      translation = pivot, rotation = head rotation per frame (SPEC §5)
//! ├─ face   translation = −pivot, every non-eye vertex; morph targets = DFFD + lids
//! ├─ eye_l  translation = centre − pivot, rotation = gaze per frame
//! │  └─ eye_l mesh   translation = −centre
//! └─ eye_r  (the same)
//! ```
//!
//! so a viewer computes `pivot + R_head (c + R_gaze (p − c) − pivot)` for an eyeball vertex and
//! `pivot + R_head (p + Δ − pivot)` for the rest, exactly what [`super::Poser`] does. Each
//! distinct posed face (held poses share one) is one morph target; the weights animation puts
//! weight 1 on frame k's target at time k / fps, linear in between, so the file plays the same
//! frames as the renders. Colours are the rig's linear vertex colours (`COLOR_0`); the wrinkle
//! shading of [`crate::mesh::Mesh::creases`] has no glTF counterpart and is left out.
//!
//! A textured rig (one with [`Mesh::uvs`]) adds `TEXCOORD_0` to every part (image convention,
//! which is glTF's own), and each group's albedo image ([`crate::mesh::Group::albedo`]) is
//! embedded once in the binary chunk as PNG, sampled with repeat wrapping and trilinear
//! filtering as the renderer does, through a material whose `baseColorTexture` a viewer
//! multiplies with `COLOR_0` (the renderer's product). The face merges several groups, so it
//! has one primitive per material (untextured groups keep the plain skin material), all
//! sharing its vertex attributes and morph targets, each with its own indices.

use super::animation::Animation;
use super::obj::ExportError;
use super::rotation::{gaze_rotation, head_rotation};
use super::targets::PoseTargets;
use crate::mesh::{AlbedoMap, Mesh};
use glam::{Quat, Vec3};
use gltf_json as json;
use json::validation::Checked::Valid;
use json::validation::USize64;
use std::collections::BTreeMap;
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// File name of an individual's glTF export: `{id}.glb`.
pub fn glb_file_name(id: &str) -> String {
    format!("{id}.glb")
}

/// How the generator every glTF facevo writes names begins (then the version).
const GENERATOR: &str = "facevo ";

/// The generator a glTF facevo writes names (`facevo VERSION`).
fn generator() -> String {
    format!("{GENERATOR}{}", env!("CARGO_PKG_VERSION"))
}

/// Whether the file at `path` is a glTF binary facevo wrote (its asset's generator is
/// facevo, of any version): what a later export may replace.
pub fn is_exported_glb(path: &Path) -> bool {
    use std::io::Read;
    let Ok(mut file) = std::fs::File::open(path) else {
        return false;
    };
    let mut header = [0u8; 20];
    if file.read_exact(&mut header).is_err() || &header[..4] != b"glTF" || &header[16..] != b"JSON"
    {
        return false;
    }
    let length = u32::from_le_bytes([header[12], header[13], header[14], header[15]]);
    let mut json = Vec::new();
    if file
        .take(u64::from(length).min(64 << 20))
        .read_to_end(&mut json)
        .is_err()
    {
        return false;
    }
    let needle = format!("\"generator\":\"{GENERATOR}");
    json.windows(needle.len()).any(|w| w == needle.as_bytes())
}

/// Writes [`glb_bytes`] to `dir/{id}.glb` atomically; returns the path. `dir` must exist.
pub fn export_glb(
    anim: &Animation<'_>,
    id: &str,
    fps: f32,
    dir: &Path,
) -> Result<PathBuf, ExportError> {
    let bytes = glb_bytes(anim, id, fps)?;
    let path = dir.join(glb_file_name(id));
    crate::fsutil::write_atomic(&path, &bytes).map_err(|source| ExportError::Io {
        path: path.clone(),
        source,
    })?;
    Ok(path)
}

/// One part of the mesh as its own glTF mesh: which rig vertices, and its triangles renumbered.
struct Part {
    name: String,
    vertices: Vec<u32>,
    indices: Vec<u32>,
    /// The rig triangle of each of `indices`' triangles.
    triangles: Vec<u32>,
}

/// Splits the rest mesh into the face (every vertex outside the eyeballs) and the two eyeballs.
fn split(
    mesh: &Mesh,
    eyes: &[(String, Range<usize>, Range<usize>); 2],
) -> Result<[Part; 3], ExportError> {
    let count = mesh.positions.len();
    // Part of each vertex: 0 face, 1 left eye, 2 right eye.
    let mut part = vec![0u8; count];
    for (e, (_, vertices, _)) in eyes.iter().enumerate() {
        part[vertices.clone()].fill(e as u8 + 1);
    }
    let mut tri_part = vec![0u8; mesh.triangle_count()];
    for (e, (_, _, triangles)) in eyes.iter().enumerate() {
        let end = triangles.end.min(tri_part.len());
        tri_part[triangles.start.min(end)..end].fill(e as u8 + 1);
    }
    let mut parts: [Part; 3] = std::array::from_fn(|p| Part {
        name: if p == 0 {
            "face".into()
        } else {
            eyes[p - 1].0.clone()
        },
        vertices: Vec::new(),
        indices: Vec::new(),
        triangles: Vec::new(),
    });
    let mut new_index = vec![0u32; count];
    for (v, &p) in part.iter().enumerate() {
        let vs = &mut parts[p as usize].vertices;
        new_index[v] = vs.len() as u32;
        vs.push(v as u32);
    }
    for (t, &p) in tri_part.iter().enumerate() {
        for &v in &mesh.indices[3 * t..3 * t + 3] {
            if part[v as usize] != p {
                return Err(ExportError::MixedTriangle {
                    triangle: t,
                    vertex: v,
                    part: parts[p as usize].name.clone(),
                });
            }
            parts[p as usize].indices.push(new_index[v as usize]);
        }
        parts[p as usize].triangles.push(t as u32);
    }
    Ok(parts)
}

/// The albedo images of a textured mesh, each once (groups may share one), and per triangle
/// the index of its image, or `None` (vertex colours alone). A triangle belongs to the first
/// group whose range holds it, as in the renderer. A mesh without [`Mesh::uvs`] has none.
fn triangle_images(mesh: &Mesh) -> (Vec<Arc<AlbedoMap>>, Vec<Option<usize>>) {
    let (images, slots) = mesh.albedo_slots();
    let mut image_of = vec![None; mesh.triangle_count()];
    for (set, slot) in mesh.triangle_sets().iter().zip(slots) {
        for &t in set {
            image_of[t as usize] = slot;
        }
    }
    (images, image_of)
}

/// `map`'s pixels as a PNG file (deterministic: the same pixels give the same bytes).
fn png(map: &AlbedoMap) -> Result<Vec<u8>, ExportError> {
    use image::ImageEncoder;
    let bad = |reason: String| ExportError::Image {
        image: map.source().to_string(),
        reason,
    };
    let expected = 4 * map.width() as u64 * map.height() as u64;
    if map.width() == 0 || map.height() == 0 || map.rgba().len() as u64 != expected {
        return Err(bad(format!(
            "{} bytes of RGBA for {}x{} pixels, expected {expected}",
            map.rgba().len(),
            map.width(),
            map.height()
        )));
    }
    let mut out = Vec::new();
    image::codecs::png::PngEncoder::new(&mut out)
        .write_image(
            map.rgba(),
            map.width(),
            map.height(),
            image::ExtendedColorType::Rgba8,
        )
        .map_err(|e| bad(e.to_string()))?;
    Ok(out)
}

/// The file embedded for `map` and its media type: the source JPEG as it is where it may be
/// ([`AlbedoMap::jpeg`]), else the pixels as PNG.
fn embedded(map: &AlbedoMap) -> Result<(Vec<u8>, &'static str), ExportError> {
    match map.jpeg() {
        Some(file) => Ok((file.to_vec(), "image/jpeg")),
        None => Ok((png(map)?, "image/png")),
    }
}

/// The image's file name without the folders of the machine that exported it, with the
/// extension of what the embedded file holds.
fn image_name(map: &AlbedoMap) -> String {
    let extension = if map.jpeg().is_some() { ".jpg" } else { ".png" };
    Path::new(map.source())
        .file_stem()
        .map_or_else(|| "albedo".into(), |n| n.to_string_lossy().into_owned())
        + extension
}

/// The binary chunk and the JSON that points into it.
struct Builder {
    root: json::Root,
    bin: Vec<u8>,
}

impl Builder {
    /// A buffer view over `bytes`, 4-byte aligned (every component here is 4 bytes).
    fn view(
        &mut self,
        bytes: &[u8],
        target: Option<json::buffer::Target>,
    ) -> json::Index<json::buffer::View> {
        let offset = self.bin.len();
        self.bin.extend_from_slice(bytes);
        self.bin.resize(self.bin.len().next_multiple_of(4), 0);
        self.root.push(json::buffer::View {
            buffer: json::Index::new(0),
            byte_length: USize64::from(bytes.len()),
            byte_offset: Some(USize64::from(offset)),
            byte_stride: None,
            target: target.map(Valid),
            name: None,
            extensions: None,
            extras: Default::default(),
        })
    }

    fn accessor(
        &mut self,
        name: String,
        bytes: &[u8],
        count: usize,
        (component, type_): (json::accessor::ComponentType, json::accessor::Type),
        target: Option<json::buffer::Target>,
        bounds: Option<(Vec<f32>, Vec<f32>)>,
    ) -> json::Index<json::Accessor> {
        let view = self.view(bytes, target);
        let (min, max) = match bounds {
            Some((lo, hi)) => (Some(serde_json::json!(lo)), Some(serde_json::json!(hi))),
            None => (None, None),
        };
        self.root.push(json::Accessor {
            buffer_view: Some(view),
            byte_offset: None,
            count: USize64::from(count),
            component_type: Valid(json::accessor::GenericComponentType(component)),
            extensions: None,
            extras: Default::default(),
            type_: Valid(type_),
            min,
            max,
            name: Some(name),
            normalized: false,
            sparse: None,
        })
    }

    /// A VEC3 float accessor; `bounded` adds min/max (POSITION and its morph targets need them).
    fn vec3(&mut self, name: String, data: &[Vec3], bounded: bool) -> json::Index<json::Accessor> {
        let bounds = bounded.then(|| {
            let (lo, hi) = data.iter().fold(
                (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
                |(lo, hi), &p| (lo.min(p), hi.max(p)),
            );
            (lo.to_array().to_vec(), hi.to_array().to_vec())
        });
        let bytes = bytemuck::cast_slice(data);
        self.vertex_floats(name, bytes, data.len(), json::accessor::Type::Vec3, bounds)
    }

    /// A VEC2 float vertex accessor (texture coordinates).
    fn vec2(&mut self, name: String, data: &[[f32; 2]]) -> json::Index<json::Accessor> {
        let bytes = bytemuck::cast_slice(data);
        self.vertex_floats(name, bytes, data.len(), json::accessor::Type::Vec2, None)
    }

    /// A float vertex attribute of `count` elements of `type_`.
    fn vertex_floats(
        &mut self,
        name: String,
        bytes: &[u8],
        count: usize,
        type_: json::accessor::Type,
        bounds: Option<(Vec<f32>, Vec<f32>)>,
    ) -> json::Index<json::Accessor> {
        let component = json::accessor::ComponentType::F32;
        let target = Some(json::buffer::Target::ArrayBuffer);
        self.accessor(name, bytes, count, (component, type_), target, bounds)
    }

    /// A float accessor of animation data (`type_` SCALAR or VEC4); times get min/max.
    fn floats(
        &mut self,
        name: String,
        data: &[f32],
        type_: json::accessor::Type,
        bounded: bool,
    ) -> json::Index<json::Accessor> {
        let per = if type_ == json::accessor::Type::Vec4 {
            4
        } else {
            1
        };
        let bounds = bounded.then(|| {
            let lo = data.iter().copied().fold(f32::INFINITY, f32::min);
            let hi = data.iter().copied().fold(f32::NEG_INFINITY, f32::max);
            (vec![lo], vec![hi])
        });
        self.accessor(
            name,
            bytemuck::cast_slice(data),
            data.len() / per,
            (json::accessor::ComponentType::F32, type_),
            None,
            bounds,
        )
    }

    fn node(&mut self, node: json::Node) -> json::Index<json::Node> {
        self.root.push(node)
    }
}

/// Quaternions as glTF's `[x, y, z, w]`, each on the same hemisphere as the one before, so
/// every viewer's slerp turns the short way.
fn rotations(qs: &[Quat]) -> Vec<f32> {
    let mut prev = Quat::IDENTITY;
    let mut out = Vec::with_capacity(4 * qs.len());
    for &q in qs {
        let q = if prev.dot(q) < 0.0 { -q } else { q };
        out.extend(q.to_array());
        prev = q;
    }
    out
}

/// The animation of `anim` as a binary glTF 2.0 file (see the module docs), at `fps` frames
/// per second.
pub fn glb_bytes(anim: &Animation<'_>, id: &str, fps: f32) -> Result<Vec<u8>, ExportError> {
    if !(fps > 0.0 && fps.is_finite()) {
        return Err(ExportError::Fps { fps });
    }
    let poser = anim.poser();
    let rig = poser.rig();
    let rest = poser.rest_mesh();
    let mut eyes = Vec::with_capacity(2);
    for eye in &rig.eyes {
        let g = rest
            .group(&eye.group)
            .ok_or_else(|| ExportError::MissingGroup {
                group: eye.group.clone(),
            })?;
        eyes.push((
            g.name.clone(),
            g.vertices.start as usize..g.vertices.end as usize,
            g.triangles.start as usize..g.triangles.end as usize,
        ));
    }
    let eyes: [_; 2] = eyes.try_into().map_err(|_| ExportError::MissingGroup {
        group: "eye_l/eye_r".into(),
    })?;
    let parts = split(rest, &eyes)?;
    let pick = |part: &Part, data: &[Vec3]| -> Vec<Vec3> {
        part.vertices.iter().map(|&v| data[v as usize]).collect()
    };
    let face = &parts[0];
    let (rest_p, rest_n) = (pick(face, &rest.positions), pick(face, &rest.normals));

    // Every frame: the face without the head's rotation, the head and both gazes.
    let frames = anim.frame_count() as usize;
    let mut mesh = rest.clone();
    let mut targets: Vec<(Vec<Vec3>, Vec<Vec3>)> = Vec::new();
    let mut target_of = Vec::with_capacity(frames); // None: the rest face
    let (mut head, mut gaze) = (Vec::new(), [Vec::new(), Vec::new()]);
    for f in 0..frames {
        let t = anim.targets(f as u32);
        head.push(head_rotation(&rig.head, t.head));
        for ((g, eye), target) in gaze.iter_mut().zip(&rig.eyes).zip(&t.eyes) {
            g.push(gaze_rotation(eye, target));
        }
        poser.pose_into(
            &PoseTargets {
                head: [0.0; 3],
                ..t
            },
            &mut mesh,
        );
        let p = pick(face, &mesh.positions);
        let n = pick(face, &mesh.normals);
        let which = if p == rest_p && n == rest_n {
            None
        } else if let Some(k) = targets.iter().position(|(tp, tn)| *tp == p && *tn == n) {
            Some(k)
        } else {
            targets.push((p, n));
            Some(targets.len() - 1)
        };
        target_of.push(which);
    }

    let mut b = Builder {
        root: json::Root {
            asset: json::Asset {
                generator: Some(generator()),
                ..Default::default()
            },
            ..Default::default()
        },
        bin: Vec::new(),
    };
    let material =
        |name: &str, roughness: f32, texture: Option<json::Index<json::Texture>>| json::Material {
            name: Some(name.into()),
            double_sided: true,
            pbr_metallic_roughness: json::material::PbrMetallicRoughness {
                metallic_factor: json::material::StrengthFactor(0.0),
                roughness_factor: json::material::StrengthFactor(roughness),
                base_color_texture: texture.map(|index| json::texture::Info {
                    index,
                    tex_coord: 0,
                    extensions: None,
                    extras: Default::default(),
                }),
                ..Default::default()
            },
            ..Default::default()
        };

    // Albedo images: each embedded once (a JPEG source as it is, else PNG), one texture each,
    // one sampler for all (repeat, trilinear: the renderer's).
    let (images, image_of) = triangle_images(rest);
    let textured = rest.has_uvs();
    let mut textures = Vec::with_capacity(images.len());
    if !images.is_empty() {
        use json::texture::{MagFilter, MinFilter, WrappingMode};
        let sampler = b.root.push(json::texture::Sampler {
            mag_filter: Some(Valid(MagFilter::Linear)),
            min_filter: Some(Valid(MinFilter::LinearMipmapLinear)),
            name: Some("albedo".into()),
            wrap_s: Valid(WrappingMode::Repeat),
            wrap_t: Valid(WrappingMode::Repeat),
            extensions: None,
            extras: Default::default(),
        });
        for map in &images {
            let (file, media_type) = embedded(map)?;
            let view = b.view(&file, None);
            let image = b.root.push(json::Image {
                buffer_view: Some(view),
                mime_type: Some(json::image::MimeType(media_type.into())),
                name: Some(image_name(map)),
                uri: None,
                extensions: None,
                extras: Default::default(),
            });
            textures.push(b.root.push(json::Texture {
                name: Some(image_name(map)),
                sampler: Some(sampler),
                source: image,
                extensions: None,
                extras: Default::default(),
            }));
        }
    }
    // Materials, made on first use, keyed by (part is an eyeball, image): skin is matte, the
    // eyeballs wet (per-vertex gloss has no glTF counterpart). The untextured ones are "skin"
    // and "eye"; an image's carry its file name.
    let mut materials: BTreeMap<(bool, Option<usize>), json::Index<json::Material>> =
        BTreeMap::new();

    let mut meshes = Vec::new();
    for (k, part) in parts.iter().enumerate() {
        let positions = pick(part, &rest.positions);
        let normals = pick(part, &rest.normals);
        let colors: Vec<Vec3> = part
            .vertices
            .iter()
            .map(|&v| {
                rest.colors
                    .get(v as usize)
                    .map_or(Vec3::ONE, |&c| Vec3::from(c))
            })
            .collect();
        let mut attributes = BTreeMap::new();
        attributes.insert(
            Valid(json::mesh::Semantic::Positions),
            b.vec3(format!("{} POSITION", part.name), &positions, true),
        );
        attributes.insert(
            Valid(json::mesh::Semantic::Normals),
            b.vec3(format!("{} NORMAL", part.name), &normals, false),
        );
        attributes.insert(
            Valid(json::mesh::Semantic::Colors(0)),
            b.vec3(format!("{} COLOR_0", part.name), &colors, false),
        );
        if textured {
            let uvs: Vec<[f32; 2]> = part
                .vertices
                .iter()
                .map(|&v| rest.uvs[v as usize])
                .collect();
            attributes.insert(
                Valid(json::mesh::Semantic::TexCoords(0)),
                b.vec2(format!("{} TEXCOORD_0", part.name), &uvs),
            );
        }
        // The part's triangles by image, in order of first use (one list when all share one).
        let mut by_image: Vec<(Option<usize>, Vec<u32>)> = Vec::new();
        for (tri, &t) in part.indices.chunks_exact(3).zip(&part.triangles) {
            let image = image_of[t as usize];
            match by_image.iter_mut().find(|(i, _)| *i == image) {
                Some((_, list)) => list.extend_from_slice(tri),
                None => by_image.push((image, tri.to_vec())),
            }
        }
        if by_image.is_empty() {
            by_image.push((None, Vec::new()));
        }
        let eye = k != 0;
        let mut primitives = Vec::with_capacity(by_image.len());
        for (image, list) in &by_image {
            let (kind, roughness) = if eye { ("eye", 0.15) } else { ("skin", 0.6) };
            let material_name = match *image {
                None => kind.to_string(),
                Some(i) => format!("{kind} {}", image_name(&images[i])),
            };
            let material = *materials.entry((eye, *image)).or_insert_with(|| {
                let texture = image.map(|i| textures[i]);
                b.root.push(material(&material_name, roughness, texture))
            });
            let name = if by_image.len() == 1 {
                format!("{} indices", part.name)
            } else {
                format!("{} indices {material_name}", part.name)
            };
            let indices = b.accessor(
                name,
                bytemuck::cast_slice(list),
                list.len(),
                (
                    json::accessor::ComponentType::U32,
                    json::accessor::Type::Scalar,
                ),
                Some(json::buffer::Target::ElementArrayBuffer),
                None,
            );
            primitives.push((indices, material));
        }
        let morph = if k == 0 && !targets.is_empty() {
            let mut list = Vec::with_capacity(targets.len());
            for (t, (p, n)) in targets.iter().enumerate() {
                let dp: Vec<Vec3> = p.iter().zip(&rest_p).map(|(a, r)| *a - *r).collect();
                let dn: Vec<Vec3> = n.iter().zip(&rest_n).map(|(a, r)| *a - *r).collect();
                list.push(json::mesh::MorphTarget {
                    positions: Some(b.vec3(format!("face target {t} POSITION"), &dp, true)),
                    normals: Some(b.vec3(format!("face target {t} NORMAL"), &dn, false)),
                    tangents: None,
                });
            }
            Some(list)
        } else {
            None
        };
        let weights = morph.as_ref().map(|m| vec![0.0; m.len()]);
        // Every primitive shares the part's attributes and morph targets.
        let primitives = primitives
            .into_iter()
            .map(|(indices, material)| json::mesh::Primitive {
                attributes: attributes.clone(),
                indices: Some(indices),
                material: Some(material),
                mode: Valid(json::mesh::Mode::Triangles),
                targets: morph.clone(),
                extensions: None,
                extras: Default::default(),
            })
            .collect();
        meshes.push(b.root.push(json::Mesh {
            name: Some(format!("{id} {}", part.name)),
            primitives,
            weights,
            extensions: None,
            extras: Default::default(),
        }));
    }

    let pivot = rig.head.pivot;
    let face_node = b.node(json::Node {
        name: Some("face".into()),
        mesh: Some(meshes[0]),
        translation: Some((-pivot).to_array()),
        ..Default::default()
    });
    let mut children = vec![face_node];
    let mut eye_nodes = Vec::new();
    for e in 0..2 {
        let c = rig.eyes[e].center;
        let mesh_node = b.node(json::Node {
            name: Some(format!("{} mesh", parts[e + 1].name)),
            mesh: Some(meshes[e + 1]),
            translation: Some((-c).to_array()),
            ..Default::default()
        });
        let eye = b.node(json::Node {
            name: Some(parts[e + 1].name.clone()),
            translation: Some((c - pivot).to_array()),
            children: Some(vec![mesh_node]),
            ..Default::default()
        });
        children.push(eye);
        eye_nodes.push(eye);
    }
    let head_node = b.node(json::Node {
        name: Some(id.to_string()),
        translation: Some(pivot.to_array()),
        children: Some(children),
        ..Default::default()
    });
    b.root.push(json::Scene {
        name: Some(id.to_string()),
        nodes: vec![head_node],
        extensions: None,
        extras: Default::default(),
    });
    b.root.scene = Some(json::Index::new(0));

    // The animation: times k / fps, one sampler per channel, linear interpolation.
    let times: Vec<f32> = (0..frames)
        .map(|k| (k as f64 / fps as f64) as f32)
        .collect();
    let input = b.floats("times".into(), &times, json::accessor::Type::Scalar, true);
    let mut channels = Vec::new();
    let mut samplers = Vec::new();
    let mut channel = |b: &mut Builder, name: String, node, path, data: &[f32], type_| {
        let output = b.floats(name, data, type_, false);
        let sampler = json::Index::new(samplers.len() as u32);
        samplers.push(json::animation::Sampler {
            input,
            interpolation: Valid(json::animation::Interpolation::Linear),
            output,
            extensions: None,
            extras: Default::default(),
        });
        channels.push(json::animation::Channel {
            sampler,
            target: json::animation::Target {
                node,
                path: Valid(path),
                extensions: None,
                extras: Default::default(),
            },
            extensions: None,
            extras: Default::default(),
        });
    };
    use json::accessor::Type;
    use json::animation::Property;
    channel(
        &mut b,
        "head rotation".into(),
        head_node,
        Property::Rotation,
        &rotations(&head),
        Type::Vec4,
    );
    for e in 0..2 {
        channel(
            &mut b,
            format!("{} rotation", parts[e + 1].name),
            eye_nodes[e],
            Property::Rotation,
            &rotations(&gaze[e]),
            Type::Vec4,
        );
    }
    if !targets.is_empty() {
        let mut weights = vec![0.0f32; frames * targets.len()];
        for (f, t) in target_of.iter().enumerate() {
            if let Some(t) = t {
                weights[f * targets.len() + t] = 1.0;
            }
        }
        channel(
            &mut b,
            "face weights".into(),
            face_node,
            Property::MorphTargetWeights,
            &weights,
            Type::Scalar,
        );
    }
    b.root.push(json::Animation {
        name: Some(format!("{id} expression")),
        channels,
        samplers,
        extensions: None,
        extras: Default::default(),
    });
    b.root.push(json::Buffer {
        byte_length: USize64::from(b.bin.len()),
        uri: None,
        name: None,
        extensions: None,
        extras: Default::default(),
    });
    let mut text = json::serialize::to_vec(&b.root).expect("glTF JSON serialises");
    text.resize(text.len().next_multiple_of(4), b' ');
    Ok(glb_container(&text, &b.bin))
}

/// The GLB container (glTF 2.0 §4.4): header, JSON chunk, BIN chunk, each 4-byte aligned.
fn glb_container(json_chunk: &[u8], bin: &[u8]) -> Vec<u8> {
    let total = 12 + 8 + json_chunk.len() + 8 + bin.len();
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(json_chunk.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(json_chunk);
    out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(bin);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quaternions_stay_on_one_hemisphere() {
        let q = Quat::from_rotation_y(0.3);
        let out = rotations(&[q, -q, q]);
        assert_eq!(out[0..4], out[4..8]);
        assert_eq!(out[4..8], out[8..12]);
    }

    #[test]
    fn the_container_is_aligned_and_sized() {
        let g = glb_container(b"{}  ", &[1, 2, 3, 4]);
        assert_eq!(&g[0..4], b"glTF");
        assert_eq!(
            u32::from_le_bytes(g[8..12].try_into().unwrap()) as usize,
            g.len()
        );
        assert_eq!(g.len(), 12 + 8 + 4 + 8 + 4);
    }
}

//! Exports of a textured rig, built as a user would: the default head's OBJ with one `vt` per
//! `v` (a planar mapping of x, y) and faces `f a/a b/b c/c`, a small PNG beside it, and the rig
//! file's `mesh.textures` naming it. The glTF file carries `TEXCOORD_0`, the image (the same
//! pixels), a `baseColorTexture` material on the textured groups' own primitive of the face,
//! and, on every face primitive, the same attributes and morph targets as the untextured
//! head's file; OBJ frames carry `vt` lines that read back to the rig's texture coordinates.

mod common;

use facevo::genome::Chromosome;
use facevo::pose::{export_frames, glb_bytes, Animation, Poser};
use facevo::rig::Rig;
use facevo::timeline::{AnimationSettings, Easing};
use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};

/// The skin image: 8 × 6 (not square, so a swapped width and height shows), two colours in a
/// pattern that no transposition or flip keeps.
fn skin_png() -> image::RgbaImage {
    image::RgbaImage::from_fn(8, 6, |x, y| {
        if (x + 2 * y) % 3 == 0 || (x == 7 && y == 0) {
            image::Rgba([200, 60, 40, 255])
        } else {
            image::Rgba([90, 180, 230, 255])
        }
    })
}

/// A 4 × 4 image for the eyeballs.
fn eye_png() -> image::RgbaImage {
    image::RgbaImage::from_fn(4, 4, |x, y| {
        image::Rgba([(60 * x) as u8, (60 * y) as u8, 20, 255])
    })
}

/// The default head's OBJ with texture coordinates: `vt` lines (u, v) = (x, y) mapped onto
/// [0, 1] over the head's bounds, one per `v` and before every face, and faces `f a/a b/b c/c`.
/// Returns the text and each vertex's (u, v) in OBJ convention.
fn textured_obj() -> (String, Vec<[f32; 2]>) {
    let obj =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/head.obj"))
            .unwrap();
    let xy: Vec<[f32; 2]> = obj
        .lines()
        .filter_map(|l| l.strip_prefix("v "))
        .map(|l| {
            let c: Vec<f32> = l.split_whitespace().map(|x| x.parse().unwrap()).collect();
            [c[0], c[1]]
        })
        .collect();
    let lo = xy
        .iter()
        .fold([f32::MAX; 2], |a, p| [a[0].min(p[0]), a[1].min(p[1])]);
    let hi = xy
        .iter()
        .fold([f32::MIN; 2], |a, p| [a[0].max(p[0]), a[1].max(p[1])]);
    let uv: Vec<[f32; 2]> = xy
        .iter()
        .map(|p| [0, 1].map(|k| (p[k] - lo[k]) / (hi[k] - lo[k])))
        .collect();
    let mut out = String::new();
    let mut vt_written = false;
    for line in obj.lines() {
        if !vt_written && !line.starts_with('#') {
            for [u, v] in &uv {
                out.push_str(&format!("vt {u} {v}\n"));
            }
            vt_written = true;
        }
        match line.strip_prefix("f ") {
            Some(face) => {
                let corners: Vec<String> = face
                    .split_whitespace()
                    .map(|a| {
                        assert!(a.parse::<u32>().is_ok(), "plain face index {a:?}");
                        format!("{a}/{a}")
                    })
                    .collect();
                out.push_str(&format!("f {}\n", corners.join(" ")));
            }
            None => out.push_str(line),
        }
        if !line.starts_with("f ") {
            out.push('\n');
        }
    }
    (out, uv)
}

/// A folder holding the textured head: `head.obj`, `head.rig.json` with `mesh.textures` set to
/// `textures` (group → file), `skin.png` and `eye.png`. Returns the rig file's path and each
/// vertex's OBJ texture coordinates.
fn textured_rig_files(name: &str, textures: &[(&str, &str)]) -> (PathBuf, Vec<[f32; 2]>) {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("export_textured")
        .join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let (obj, uv) = textured_obj();
    std::fs::write(dir.join("head.obj"), obj).unwrap();
    skin_png().save(dir.join("skin.png")).unwrap();
    eye_png().save(dir.join("eye.png")).unwrap();
    let rig_json =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/head.rig.json"))
            .unwrap();
    let mut rig: serde_json::Value = serde_json::from_str(&rig_json).unwrap();
    let map: serde_json::Map<String, serde_json::Value> = textures
        .iter()
        .map(|(g, f)| (g.to_string(), serde_json::Value::from(*f)))
        .collect();
    rig["mesh"]["textures"] = serde_json::Value::Object(map);
    let path = dir.join("head.rig.json");
    std::fs::write(&path, serde_json::to_string(&rig).unwrap()).unwrap();
    (path, uv)
}

/// The skin-textured head, checked to be what the test meant to build.
fn skin_textured_rig(name: &str) -> Rig {
    let (path, uv) = textured_rig_files(name, &[("skin", "skin.png")]);
    let rig = Rig::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let default = Rig::default_head();
    assert_eq!(
        rig.mesh.positions, default.mesh.positions,
        "same vertex order"
    );
    assert_eq!(rig.mesh.uvs.len(), rig.mesh.positions.len());
    for (v, (got, obj)) in rig.mesh.uvs.iter().zip(&uv).enumerate() {
        assert_eq!(got[0], obj[0], "vertex {v} u");
        assert_eq!(got[1], 1.0 - obj[1], "vertex {v} v (flipped on reading)");
    }
    let skin = rig.mesh.group("skin").unwrap();
    assert!(skin.albedo.is_some());
    assert!(rig
        .mesh
        .groups
        .iter()
        .all(|g| g.name == "skin" || g.albedo.is_none()));
    rig
}

/// A chromosome whose animation moves the face (so the file has morph targets).
fn expressive(poser: &Poser) -> Chromosome {
    common::chromosome_where(poser, 100, "moves the face", |anim| {
        let mut rest = poser.rest_mesh().clone();
        let mut posed = rest.clone();
        anim.pose_into(0, &mut rest);
        anim.pose_into(anim.frame_count() / 2, &mut posed);
        rest.positions != posed.positions
    })
}

fn animation<'a>(poser: &'a Poser, c: &Chromosome) -> Animation<'a> {
    poser.animate(
        &c.decode(),
        &AnimationSettings::timing(3, Easing::Smoothstep),
    )
}

/// A parsed GLB and its binary chunk.
struct Glb {
    doc: gltf::Document,
    blob: Vec<u8>,
}

impl Glb {
    fn parse(bytes: &[u8]) -> Glb {
        let g = gltf::Gltf::from_slice(bytes).expect("the gltf crate parses and validates it");
        Glb {
            blob: g.blob.clone().expect("a BIN chunk"),
            doc: g.document,
        }
    }

    fn view_bytes(&self, v: &gltf::buffer::View) -> &[u8] {
        assert_eq!(v.buffer().index(), 0);
        &self.blob[v.offset()..v.offset() + v.length()]
    }

    /// An accessor's bytes (all of ours are tightly packed).
    fn bytes(&self, a: &gltf::Accessor) -> &[u8] {
        let v = a.view().expect("no sparse accessors");
        let size = a.data_type().size() * a.dimensions().multiplicity();
        &self.view_bytes(&v)[a.offset()..a.offset() + a.count() * size]
    }

    fn u32s(&self, a: &gltf::Accessor) -> Vec<u32> {
        (self.bytes(a).chunks_exact(4))
            .map(|b| u32::from_le_bytes(b.try_into().unwrap()))
            .collect()
    }

    fn f32s(&self, a: &gltf::Accessor) -> Vec<f32> {
        (self.bytes(a).chunks_exact(4))
            .map(|b| f32::from_le_bytes(b.try_into().unwrap()))
            .collect()
    }

    /// The mesh named `{id} {part}`.
    fn mesh(&self, id: &str, part: &str) -> gltf::Mesh<'_> {
        let name = format!("{id} {part}");
        (self.doc.meshes())
            .find(|m| m.name() == Some(name.as_str()))
            .unwrap_or_else(|| panic!("no mesh {name:?}"))
    }

    /// Accessor name → bytes, for every named accessor.
    fn named_accessors(&self) -> BTreeMap<String, Vec<u8>> {
        (self.doc.accessors())
            .map(|a| (a.name().unwrap().to_string(), self.bytes(&a).to_vec()))
            .collect()
    }
}

/// The rig vertices of the face part, in the file's order: every vertex outside the eyeballs.
fn face_vertices(rig: &Rig) -> Vec<usize> {
    let eyes: Vec<std::ops::Range<usize>> = (rig.eyes.iter())
        .map(|e| {
            let g = rig.mesh.group(&e.group).unwrap();
            g.vertices.start as usize..g.vertices.end as usize
        })
        .collect();
    (0..rig.mesh.positions.len())
        .filter(|v| !eyes.iter().any(|r| r.contains(v)))
        .collect()
}

/// Rig triangles (as rig vertex triples) of each group, for finding a primitive's groups.
fn group_triangles(rig: &Rig) -> HashMap<[u32; 3], String> {
    let mut of = HashMap::new();
    for g in &rig.mesh.groups {
        for t in g.triangles.start as usize..g.triangles.end as usize {
            let tri: [u32; 3] = rig.mesh.indices[3 * t..3 * t + 3].try_into().unwrap();
            of.insert(tri, g.name.clone());
        }
    }
    of
}

#[test]
fn glb_of_a_textured_rig_carries_texture_coordinates_the_image_and_split_materials() {
    let rig = skin_textured_rig("glb");
    let poser = Poser::new(&rig).unwrap();
    let c = expressive(&poser);
    let anim = animation(&poser, &c);
    let bytes = glb_bytes(&anim, "tex-1", 24.0).unwrap();
    assert_eq!(
        bytes,
        glb_bytes(&anim, "tex-1", 24.0).unwrap(),
        "deterministic"
    );
    let glb = Glb::parse(&bytes);
    let doc = &glb.doc;

    // One image, the source PNG's pixels, embedded as PNG in the binary chunk.
    let images: Vec<_> = doc.images().collect();
    assert_eq!(images.len(), 1);
    let gltf::image::Source::View { view, mime_type } = images[0].source() else {
        panic!("the image is not in the binary chunk");
    };
    assert_eq!(mime_type, "image/png");
    let png = glb.view_bytes(&view);
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    let decoded = image::load_from_memory_with_format(png, image::ImageFormat::Png)
        .unwrap()
        .to_rgba8();
    let source =
        image::open(Path::new(env!("CARGO_TARGET_TMPDIR")).join("export_textured/glb/skin.png"))
            .unwrap()
            .to_rgba8();
    assert_eq!(decoded.dimensions(), (8, 6));
    assert_eq!(decoded, source, "the embedded image's pixels");
    assert_eq!(
        images[0].name(),
        Some("skin.png"),
        "no folders of the exporting machine"
    );

    // One texture on it, sampled as the renderer does.
    let textures: Vec<_> = doc.textures().collect();
    assert_eq!(textures.len(), 1);
    assert_eq!(textures[0].source().index(), 0);
    let s = textures[0].sampler();
    use gltf::texture::{MagFilter, MinFilter, WrappingMode};
    assert_eq!(s.wrap_s(), WrappingMode::Repeat);
    assert_eq!(s.wrap_t(), WrappingMode::Repeat);
    assert_eq!(s.mag_filter(), Some(MagFilter::Linear));
    assert_eq!(s.min_filter(), Some(MinFilter::LinearMipmapLinear));

    // The face: one primitive for the skin's image, one for the untextured groups (mouth
    // cavity, teeth, tongue), sharing attributes and morph targets.
    let face = glb.mesh("tex-1", "face");
    let prims: Vec<_> = face.primitives().collect();
    assert_eq!(prims.len(), 2, "textured skin and untextured rest");
    let attrs = |p: &gltf::Primitive| -> Vec<(gltf::Semantic, usize)> {
        p.attributes().map(|(s, a)| (s, a.index())).collect()
    };
    let targets = |p: &gltf::Primitive| -> Vec<(usize, usize)> {
        p.morph_targets()
            .map(|t| (t.positions().unwrap().index(), t.normals().unwrap().index()))
            .collect()
    };
    let n_targets = face.weights().expect("morph weights").len();
    assert!(n_targets > 0);
    for p in &prims {
        assert_eq!(attrs(p), attrs(&prims[0]), "shared attribute accessors");
        assert_eq!(targets(p), targets(&prims[0]), "shared morph targets");
        assert_eq!(
            p.morph_targets().count(),
            n_targets,
            "morph targets on every primitive"
        );
    }
    assert_ne!(
        prims[0].indices().unwrap().index(),
        prims[1].indices().unwrap().index()
    );

    // TEXCOORD_0: the rig's texture coordinates (image convention, no flip) of the face.
    let fv = face_vertices(&rig);
    let uv = glb.f32s(
        &prims[0]
            .get(&gltf::Semantic::TexCoords(0))
            .expect("TEXCOORD_0"),
    );
    let want: Vec<f32> = fv.iter().flat_map(|&v| rig.mesh.uvs[v]).collect();
    assert_eq!(uv, want, "face TEXCOORD_0");
    let pos = prims[0].get(&gltf::Semantic::Positions).unwrap();
    assert_eq!(pos.count(), fv.len());

    // Each primitive's triangles are exactly its groups': the textured one the skin's, with
    // a baseColorTexture material; the other the rest of the face with the plain skin one.
    let group_of = group_triangles(&rig);
    let mut seen: HashMap<String, usize> = HashMap::new();
    for p in &prims {
        let m = p.material();
        let pbr = m.pbr_metallic_roughness();
        assert_eq!(pbr.metallic_factor(), 0.0);
        assert_eq!(pbr.roughness_factor(), 0.6, "skin roughness kept");
        assert!(m.double_sided());
        let indices = glb.u32s(&p.indices().unwrap());
        let groups: std::collections::BTreeSet<&str> = indices
            .chunks_exact(3)
            .map(|t| {
                let tri = [0, 1, 2].map(|k| fv[t[k] as usize] as u32);
                group_of[&tri].as_str()
            })
            .collect();
        for g in &groups {
            *seen.entry(g.to_string()).or_default() += 1;
        }
        match pbr.base_color_texture() {
            Some(info) => {
                assert_eq!(info.tex_coord(), 0);
                assert_eq!(info.texture().index(), 0);
                assert_eq!(groups.into_iter().collect::<Vec<_>>(), ["skin"]);
                let skin = rig.mesh.group("skin").unwrap();
                assert_eq!(
                    indices.len(),
                    3 * (skin.triangles.end - skin.triangles.start) as usize
                );
            }
            None => {
                assert_eq!(m.name(), Some("skin"), "the existing skin material");
                assert!(!groups.contains("skin"), "{groups:?}");
                assert!(groups.contains("mouth_cavity"), "{groups:?}");
            }
        }
    }
    assert!(
        seen.values().all(|&n| n == 1),
        "each group in one primitive"
    );
    assert_eq!(
        seen.len(),
        rig.mesh.groups.len() - 2,
        "every group but the eyes"
    );

    // The eyeballs: untextured, with their own texture coordinates.
    for e in &rig.eyes {
        let mesh = glb.mesh("tex-1", &e.group);
        let prims: Vec<_> = mesh.primitives().collect();
        assert_eq!(prims.len(), 1);
        let m = prims[0].material();
        assert_eq!(m.name(), Some("eye"));
        assert!(m.pbr_metallic_roughness().base_color_texture().is_none());
        let g = rig.mesh.group(&e.group).unwrap();
        let uv = glb.f32s(&prims[0].get(&gltf::Semantic::TexCoords(0)).unwrap());
        let want: Vec<f32> = (g.vertices.start..g.vertices.end)
            .flat_map(|v| rig.mesh.uvs[v as usize])
            .collect();
        assert_eq!(uv, want, "{} TEXCOORD_0", e.group);
    }

    // Against the untextured head's file of the same animation: every accessor (attributes,
    // morph targets, animation) is there with the same bytes, but the face's indices, which
    // are the same triangles split by material.
    let plain_rig = Rig::default_head();
    let plain_poser = Poser::new(&plain_rig).unwrap();
    let plain = Glb::parse(&glb_bytes(&animation(&plain_poser, &c), "tex-1", 24.0).unwrap());
    let (ours, theirs) = (glb.named_accessors(), plain.named_accessors());
    for (name, data) in &theirs {
        if name == "face indices" {
            continue;
        }
        assert!(ours.get(name) == Some(data), "accessor {name:?} differs");
    }
    let mut split: Vec<[u32; 3]> = prims
        .iter()
        .flat_map(|p| glb.u32s(&p.indices().unwrap()))
        .collect::<Vec<_>>()
        .chunks_exact(3)
        .map(|t| [t[0], t[1], t[2]])
        .collect();
    let plain_face = plain.mesh("tex-1", "face");
    let plain_prims: Vec<_> = plain_face.primitives().collect();
    assert_eq!(plain_prims.len(), 1);
    let mut whole: Vec<[u32; 3]> = plain
        .u32s(&plain_prims[0].indices().unwrap())
        .chunks_exact(3)
        .map(|t| [t[0], t[1], t[2]])
        .collect();
    split.sort_unstable();
    whole.sort_unstable();
    assert_eq!(split, whole, "the face's triangles, split by material");
    assert_eq!(
        face.weights().unwrap(),
        plain_face.weights().unwrap(),
        "morph weights"
    );
}

#[test]
fn images_shared_by_groups_are_embedded_once_and_textured_eyes_keep_their_gloss() {
    let (path, _) = textured_rig_files(
        "shared",
        &[
            ("skin", "skin.png"),
            ("tongue", "skin.png"),
            ("eye_l", "eye.png"),
            ("eye_r", "eye.png"),
        ],
    );
    let rig = Rig::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let poser = Poser::new(&rig).unwrap();
    let anim = animation(&poser, &expressive(&poser));
    let glb = Glb::parse(&glb_bytes(&anim, "tex-2", 24.0).unwrap());
    let doc = &glb.doc;
    assert_eq!(doc.images().count(), 2, "skin.png and eye.png, each once");
    assert_eq!(doc.textures().count(), 2);
    let pixels = |name: &str| -> image::RgbaImage {
        let image = doc.images().find(|i| i.name() == Some(name)).unwrap();
        let gltf::image::Source::View { view, .. } = image.source() else {
            panic!("{name} is not in the binary chunk");
        };
        image::load_from_memory(glb.view_bytes(&view))
            .unwrap()
            .to_rgba8()
    };
    assert_eq!(pixels("skin.png"), skin_png());
    assert_eq!(pixels("eye.png"), eye_png());

    // The face: skin and tongue in one textured primitive, the other groups in the plain one.
    let face = glb.mesh("tex-2", "face");
    let prims: Vec<_> = face.primitives().collect();
    assert_eq!(prims.len(), 2);
    let triangles = |g: &str| {
        let g = rig.mesh.group(g).unwrap();
        (g.triangles.end - g.triangles.start) as usize
    };
    let textured: Vec<_> = (prims.iter())
        .filter(|p| {
            p.material()
                .pbr_metallic_roughness()
                .base_color_texture()
                .is_some()
        })
        .collect();
    assert_eq!(textured.len(), 1);
    assert_eq!(
        textured[0].indices().unwrap().count(),
        3 * (triangles("skin") + triangles("tongue"))
    );
    let skin_texture = (textured[0].material().pbr_metallic_roughness())
        .base_color_texture()
        .unwrap()
        .texture();
    assert_eq!(skin_texture.source().name(), Some("skin.png"));

    // Each eyeball: one primitive whose material has the eye image and the eyes' roughness.
    let mut eye_materials = Vec::new();
    for e in &rig.eyes {
        let mesh = glb.mesh("tex-2", &e.group);
        let prims: Vec<_> = mesh.primitives().collect();
        assert_eq!(prims.len(), 1);
        let m = prims[0].material();
        let pbr = m.pbr_metallic_roughness();
        assert_eq!(pbr.roughness_factor(), 0.15, "wet eyes");
        let info = pbr.base_color_texture().expect("the eye image");
        assert_eq!(info.texture().source().name(), Some("eye.png"));
        assert!(prims[0].get(&gltf::Semantic::TexCoords(0)).is_some());
        eye_materials.push(m.index());
    }
    assert_eq!(
        eye_materials[0], eye_materials[1],
        "one material for one image"
    );
}

#[test]
fn obj_frames_of_a_textured_rig_carry_vt_that_read_back() {
    let rig = skin_textured_rig("obj");
    let poser = Poser::new(&rig).unwrap();
    let anim = animation(&poser, &expressive(&poser));
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("export_textured/obj/frames");
    std::fs::create_dir_all(&dir).unwrap();
    let frame = anim.frame_count() / 2;
    let paths = export_frames(&anim, "tex-3", Some(frame), &dir).unwrap();
    let text = std::fs::read_to_string(&paths[0]).unwrap();
    let n = rig.mesh.positions.len();

    // One vt per vertex, in OBJ's convention (v flipped back), parsed to the same f32s.
    let vts: Vec<[f32; 2]> = text
        .lines()
        .filter_map(|l| l.strip_prefix("vt "))
        .map(|l| {
            let c: Vec<f32> = l.split(' ').map(|x| x.parse().unwrap()).collect();
            assert_eq!(c.len(), 2, "{l}");
            [c[0], c[1]]
        })
        .collect();
    assert_eq!(vts.len(), n);
    for (v, (vt, uv)) in vts.iter().zip(&rig.mesh.uvs).enumerate() {
        assert_eq!(*vt, [uv[0], 1.0 - uv[1]], "vertex {v}");
    }
    // Faces name the vertex's own vt and vn.
    let faces: Vec<&str> = text.lines().filter(|l| l.starts_with("f ")).collect();
    assert_eq!(faces.len(), rig.mesh.triangle_count());
    for f in &faces {
        for corner in f[2..].split(' ') {
            let ids: Vec<&str> = corner.split('/').collect();
            assert!(
                ids.len() == 3 && ids[0] == ids[1] && ids[1] == ids[2],
                "{f}"
            );
        }
    }

    // The rig's OBJ reader gets the same texture coordinates, positions and groups back.
    let back = facevo::rig::obj::parse_obj(text.as_bytes()).unwrap();
    let mut posed = poser.rest_mesh().clone();
    anim.pose_into(frame, &mut posed);
    assert_eq!(back.positions, posed.positions);
    assert_eq!(back.indices, posed.indices);
    assert_eq!(back.uvs.len(), n);
    let worst = (back.uvs.iter().zip(&rig.mesh.uvs))
        .flat_map(|(a, b)| [(a[0] - b[0]).abs(), (a[1] - b[1]).abs()])
        .fold(0.0f32, f32::max);
    assert!(worst < 1e-6, "texture coordinates read back {worst} off");
    let names = |m: &facevo::mesh::Mesh| -> Vec<String> {
        m.groups.iter().map(|g| g.name.clone()).collect()
    };
    assert_eq!(names(&back), names(&rig.mesh));
}

#[test]
fn rig_template_split_keeps_texture_coordinates() {
    // The textured head as one object but for nothing: `rig template` finds the eyeballs and
    // rewrites the OBJ with them as objects of their own; the split text keeps every vt.
    let (obj, _) = textured_obj();
    let merged: String = obj
        .lines()
        .filter(|l| !l.starts_with("o "))
        .map(|l| format!("{l}\n"))
        .collect();
    let mesh = facevo::rig::obj::parse_obj(merged.as_bytes()).unwrap();
    assert_eq!(mesh.groups.len(), 1);
    assert_eq!(mesh.uvs.len(), mesh.positions.len());
    let eyes = facevo::rig::eyes::find_eyeballs(&mesh).expect("the head's eyeballs");
    let text = facevo::rig::eyes::split_obj(&mesh, &eyes, "test");
    let vs = text.lines().filter(|l| l.starts_with("v ")).count();
    let vts = text.lines().filter(|l| l.starts_with("vt ")).count();
    assert_eq!((vs, vts), (mesh.positions.len(), mesh.positions.len()));
    let split = facevo::rig::obj::parse_obj(text.as_bytes()).unwrap();
    assert_eq!(split.positions.len(), mesh.positions.len());
    assert_eq!(
        split.uvs.len(),
        split.positions.len(),
        "texture coordinates kept"
    );
    // Every vertex keeps its own texture coordinates (the head's positions are distinct
    // within each part, so a position names its vertex but where parts touch).
    let mut by_position: HashMap<[u32; 3], Vec<[f32; 2]>> = HashMap::new();
    for (p, uv) in mesh.positions.iter().zip(&mesh.uvs) {
        by_position
            .entry(p.to_array().map(f32::to_bits))
            .or_default()
            .push(*uv);
    }
    for (v, (p, uv)) in split.positions.iter().zip(&split.uvs).enumerate() {
        let candidates = &by_position[&p.to_array().map(f32::to_bits)];
        assert!(
            candidates
                .iter()
                .any(|c| (c[0] - uv[0]).abs() < 1e-6 && (c[1] - uv[1]).abs() < 1e-6),
            "vertex {v} at {p}: {uv:?}, expected one of {candidates:?}"
        );
    }
    assert!(split.group("eye_l").is_some() && split.group("eye_r").is_some());
}

#[test]
fn a_jpeg_source_is_embedded_as_it_is_and_a_png_as_png() {
    let (path, _) = textured_rig_files(
        "jpeg",
        &[
            ("skin", "skin.jpg"),
            ("eye_l", "eye.png"),
            ("eye_r", "eye.png"),
        ],
    );
    let mut jpeg = std::io::Cursor::new(Vec::new());
    image::DynamicImage::ImageRgba8(skin_png())
        .to_rgb8()
        .write_to(&mut jpeg, image::ImageFormat::Jpeg)
        .unwrap();
    let jpeg = jpeg.into_inner();
    std::fs::write(path.with_file_name("skin.jpg"), &jpeg).unwrap();
    let rig = Rig::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let poser = Poser::new(&rig).unwrap();
    let anim = animation(&poser, &expressive(&poser));
    let glb = Glb::parse(&glb_bytes(&anim, "tex-jpeg", 24.0).unwrap());
    let embedded: BTreeMap<String, (String, Vec<u8>)> = (glb.doc.images())
        .map(|image| {
            let gltf::image::Source::View { view, mime_type } = image.source() else {
                panic!("{:?} is not in the binary chunk", image.name());
            };
            let file = glb.view_bytes(&view).to_vec();
            (image.name().unwrap().into(), (mime_type.into(), file))
        })
        .collect();
    let names: Vec<&String> = embedded.keys().collect();
    assert_eq!(names, ["eye.png", "skin.jpg"]);
    let (skin_type, skin_file) = &embedded["skin.jpg"];
    assert_eq!((skin_type.as_str(), skin_file), ("image/jpeg", &jpeg));
    let (eye_type, eye_file) = &embedded["eye.png"];
    assert_eq!(eye_type, "image/png");
    assert_eq!(
        image::load_from_memory(eye_file).unwrap().to_rgba8(),
        eye_png()
    );
    // The skin's texture is the JPEG's image.
    let skin = (glb.doc.textures())
        .find(|t| t.source().name() == Some("skin.jpg"))
        .expect("a texture of skin.jpg");
    assert!(glb.doc.materials().any(|m| {
        (m.pbr_metallic_roughness().base_color_texture())
            .is_some_and(|info| info.texture().index() == skin.index())
    }));
}

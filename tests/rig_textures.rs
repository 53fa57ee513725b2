//! Textured rigs: a rig file's `mesh.textures` names a PNG per group; the renderer multiplies
//! it with the vertex colours at the OBJ's `vt` coordinates. Built the way a user would: the
//! default head's OBJ with a `vt` per vertex (so the rig's per-vertex arrays still fit) and an
//! image beside it.

mod common;

use facevo::frame::Frame;
use facevo::mesh::{AlbedoMap, Mesh};
use facevo::render::{Camera, RenderSettings};
use facevo::rig::{Rig, DEFAULT_OBJ, DEFAULT_RIG_JSON};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The default head's OBJ text with one `vt` per `v`: x and y of the head's box mapped onto
/// [0, 1] (the image's left edge at the face's right side, seen from the front: −x), and
/// every face corner using its vertex's `vt`. With `split` every face gets its own three `vt`
/// instead, so tobj splits every vertex into one copy per face around it.
fn textured_obj(split: bool) -> String {
    let text = std::str::from_utf8(DEFAULT_OBJ).unwrap();
    let xy: Vec<(f32, f32)> = text
        .lines()
        .filter(|l| l.starts_with("v "))
        .map(|l| {
            let f: Vec<f32> = l
                .split_whitespace()
                .skip(1)
                .map(|x| x.parse().unwrap())
                .collect();
            (f[0], f[1])
        })
        .collect();
    let lo = xy
        .iter()
        .fold((f32::MAX, f32::MAX), |a, p| (a.0.min(p.0), a.1.min(p.1)));
    let hi = xy
        .iter()
        .fold((f32::MIN, f32::MIN), |a, p| (a.0.max(p.0), a.1.max(p.1)));
    let uv = |(x, y): (f32, f32)| ((x - lo.0) / (hi.0 - lo.0), (y - lo.1) / (hi.1 - lo.1));
    let mut vts = String::new();
    let mut body = String::new();
    let mut next_vt = 0usize;
    for line in text.lines() {
        if let Some(rest) = line.strip_prefix("f ") {
            let corners: Vec<usize> = rest
                .split_whitespace()
                .map(|v| v.parse().unwrap())
                .collect();
            body.push('f');
            for v in corners {
                let t = if split {
                    let (u, w) = uv(xy[v - 1]);
                    vts.push_str(&format!("vt {u} {w}\n"));
                    next_vt += 1;
                    next_vt
                } else {
                    v
                };
                body.push_str(&format!(" {v}/{t}"));
            }
            body.push('\n');
        } else {
            body.push_str(line);
            body.push('\n');
        }
    }
    if !split {
        for &p in &xy {
            let (u, w) = uv(p);
            vts.push_str(&format!("vt {u} {w}\n"));
        }
    }
    // Every `vt` before the first face that uses it.
    vts + &body
}

/// An sRGB PNG of `width × height` whose pixel (x, y) is `color(x, y)`.
fn png(width: u32, height: u32, color: impl Fn(u32, u32) -> [u8; 3]) -> Vec<u8> {
    encoded(width, height, color, image::ImageFormat::Png)
}

/// The same in another format.
fn encoded(
    width: u32,
    height: u32,
    color: impl Fn(u32, u32) -> [u8; 3],
    format: image::ImageFormat,
) -> Vec<u8> {
    let image = image::RgbImage::from_fn(width, height, |x, y| image::Rgb(color(x, y)));
    let mut bytes = Vec::new();
    image
        .write_to(&mut std::io::Cursor::new(&mut bytes), format)
        .unwrap();
    bytes
}

/// A folder with `head.obj` (textured as [`textured_obj`]), `skin.png` and `head.rig.json`
/// naming it for group `skin`, with `edit` applied to the rig JSON; returns the rig path.
fn textured_rig(name: &str, image: &[u8], edit: impl FnOnce(&mut serde_json::Value)) -> PathBuf {
    let dir = common::cli::fresh_dir("rig-textures", name);
    std::fs::write(dir.join("head.obj"), textured_obj(false)).unwrap();
    std::fs::write(dir.join("skin.png"), image).unwrap();
    let mut rig: serde_json::Value = serde_json::from_str(DEFAULT_RIG_JSON).unwrap();
    rig["mesh"]["textures"] = serde_json::json!({"skin": "skin.png"});
    edit(&mut rig);
    let path = dir.join("head.rig.json");
    std::fs::write(&path, rig.to_string()).unwrap();
    path
}

fn load(path: &Path) -> Rig {
    Rig::load(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn render(mesh: &Mesh, camera: &Camera) -> Option<Frame> {
    let mut r = common::renderer(RenderSettings::default())?;
    Some(r.render_mesh(mesh, camera).unwrap())
}

/// Mean linear (r, g, b) over the pixels of `frame` in the box `x0..x1 × y0..y1`.
fn mean_rgb(frame: &Frame, (x0, x1): (u32, u32), (y0, y1): (u32, u32)) -> [f32; 3] {
    let mut sum = [0.0f32; 3];
    for y in y0..y1 {
        for x in x0..x1 {
            let p = 4 * (y * frame.width + x) as usize;
            for (s, &c) in sum.iter_mut().zip(&frame.rgba[p..p + 3]) {
                *s += facevo::frame::srgb8_to_linear(c);
            }
        }
    }
    let n = ((x1 - x0) * (y1 - y0)) as f32;
    sum.map(|s| s / n)
}

/// Share of pixels whose channels differ by more than 2 levels.
fn differing_share(a: &Frame, b: &Frame) -> f32 {
    let differ = (a.rgba.chunks(4).zip(b.rgba.chunks(4)))
        .filter(|(p, q)| p.iter().zip(*q).any(|(x, y)| x.abs_diff(*y) > 2))
        .count();
    differ as f32 / (a.width * a.height) as f32
}

#[test]
fn a_textured_rig_loads_with_its_image_on_its_group() {
    let image = png(4, 2, |x, _| if x < 2 { [255, 0, 0] } else { [0, 0, 255] });
    let rig = load(&textured_rig("loads", &image, |_| {}));
    let mesh = &rig.mesh;
    assert_eq!(mesh.uvs.len(), mesh.positions.len());
    let skin = mesh.group("skin").unwrap();
    let map = skin.albedo.as_ref().expect("skin has its image");
    assert_eq!((map.width(), map.height()), (4, 2));
    assert_eq!(&map.rgba()[..4], &[255, 0, 0, 255]);
    assert_eq!(&map.rgba()[12..16], &[0, 0, 255, 255]);
    assert!(map.source().ends_with("skin.png"), "{}", map.source());
    assert!(mesh.group("eye_l").unwrap().albedo.is_none());
    // One `vt` per `v`: nothing split, so the rig's numbering holds and there are no seams.
    assert!(mesh.seams.is_empty());
    assert_eq!(mesh.positions, Rig::default_head().mesh.positions);
    // `vt` (0, 0) is the image's bottom-left: image convention v = 1 − vt.
    let (lowest, _) = (mesh.positions.iter().enumerate())
        .min_by(|a, b| a.1.y.total_cmp(&b.1.y))
        .unwrap();
    assert!(mesh.uvs[lowest][1] > 0.999, "{:?}", mesh.uvs[lowest]);
}

#[test]
fn every_wrong_texture_entry_is_named_with_its_file_and_what_was_expected() {
    let image = png(2, 2, |_, _| [200, 100, 50]);
    let rig = textured_rig("errors", &image, |rig| {
        rig["mesh"]["textures"] = serde_json::json!({
            "skin": "missing.png",
            "cheek": "skin.png",
            "teeth_upper": "head.obj",
        });
    });
    let e = Rig::load(&rig).unwrap_err().to_string();
    common::assert_names(
        &e,
        &[
            "3 problems",
            "mesh.textures.skin = \"missing.png\": expected a readable image file",
            "mesh.textures.cheek = \"cheek\": expected a group (`o`/`g`) of",
            "head.obj: mesh.textures.teeth_upper = \"head.obj\": expected a PNG or JPEG image",
        ],
    );
    // The default OBJ has no `vt` at all.
    let mut json: serde_json::Value = serde_json::from_str(DEFAULT_RIG_JSON).unwrap();
    json["mesh"]["textures"] = serde_json::json!({"skin": "skin.png"});
    let e = Rig::from_sources(&json.to_string(), DEFAULT_OBJ, "r.rig.json", "h.obj")
        .unwrap_err()
        .to_string();
    assert!(e.contains("without texture coordinates"), "{e}");
}

#[test]
fn a_jpeg_image_loads_too() {
    let jpeg = encoded(
        16,
        8,
        |x, _| [(x * 16) as u8, 128, 40],
        image::ImageFormat::Jpeg,
    );
    let rig = load(&textured_rig("jpeg", &jpeg, |_| {}));
    let map = rig.mesh.group("skin").unwrap().albedo.clone().unwrap();
    assert_eq!((map.width(), map.height()), (16, 8));
    // Lossy, but close: the green channel was 128 everywhere.
    assert!(map
        .rgba()
        .chunks(4)
        .all(|p| p[1].abs_diff(128) < 8 && p[3] == 255));
}

#[test]
fn an_oversized_image_is_refused_before_it_is_decoded() {
    let wide = png(facevo::rig::textures::MAX_SIDE + 1, 1, |_, _| [9, 9, 9]);
    let e = Rig::load(&textured_rig("oversized", &wide, |_| {}))
        .unwrap_err()
        .to_string();
    assert!(e.contains("1 to 8192 pixels a side, not 8193x1"), "{e}");
}

#[test]
fn the_image_shows_where_its_coordinates_put_it() {
    // Left half of the image red, right half blue: the face's right (image left, −x) turns red.
    let image = png(
        64,
        64,
        |x, _| if x < 32 { [255, 40, 40] } else { [40, 40, 255] },
    );
    let rig = load(&textured_rig("placement", &image, |_| {}));
    let camera = Camera::from_hint(&rig.camera);
    let Some(textured) = render(&rig.mesh, &camera) else {
        return;
    };
    let plain = render(&Rig::default_head().mesh, &camera).unwrap();
    // Cheek boxes left and right of the nose, seen from the front (the viewer's left is −x).
    let (left, right) = ((85, 115), (141, 171));
    let rows = (140, 170);
    let redness = |f: &Frame, cols| {
        let [r, _, b] = mean_rgb(f, cols, rows);
        r / b
    };
    let (tl, tr) = (redness(&textured, left), redness(&textured, right));
    let (pl, pr) = (redness(&plain, left), redness(&plain, right));
    assert!(tl > 1.5 * pl, "textured left {tl} against plain {pl}");
    assert!(tr < 0.5 * pr, "textured right {tr} against plain {pr}");
}

#[test]
fn a_white_image_renders_as_no_image() {
    let white = png(1, 1, |_, _| [255, 255, 255]);
    let rig = load(&textured_rig("white", &white, |_| {}));
    let camera = Camera::from_hint(&rig.camera);
    let Some(textured) = render(&rig.mesh, &camera) else {
        return;
    };
    let plain = render(&Rig::default_head().mesh, &camera).unwrap();
    let share = differing_share(&textured, &plain);
    // Only depth ties may differ (the textured skin is its own draw, in another order).
    assert!(share < 0.001, "{share} of the pixels differ");
    assert_ne!(textured.rgba, vec![0; textured.rgba.len()]);
}

#[test]
fn split_vertices_do_not_show_as_seams() {
    let whole = facevo::rig::obj::parse_obj(DEFAULT_OBJ).unwrap();
    let split = facevo::rig::obj::parse_obj(textured_obj(true).as_bytes()).unwrap();
    assert!(split.positions.len() > 2 * whole.positions.len());
    assert!(!split.seams.is_empty());
    let camera = Camera::from_hint(&Rig::default_head().camera);
    let Some(a) = render(&whole, &camera) else {
        return;
    };
    let b = render(&split, &camera).unwrap();
    let share = differing_share(&a, &b);
    // Without welding, each triangle would be shaded flat: most of the head would differ.
    assert!(share < 0.002, "{share} of the pixels differ");
    let mut unwelded = split.clone();
    unwelded.seams.clear();
    unwelded.recompute_normals();
    let c = render(&unwelded, &camera).unwrap();
    assert!(
        differing_share(&a, &c) > 0.05,
        "the test's own check: seams would show"
    );
}

#[test]
fn a_simpler_level_of_detail_keeps_the_image_and_the_coordinates() {
    let image = png(8, 8, |x, y| [(x * 30) as u8, (y * 30) as u8, 90]);
    let rig = load(&textured_rig("lod", &image, |_| {}));
    let lod = rig.level_of_detail(6000);
    let (full, small) = (&rig.mesh, &lod.mesh);
    assert!(small.triangle_count() < full.triangle_count() / 2);
    assert_eq!(small.uvs.len(), small.positions.len());
    assert!(small.group("skin").unwrap().albedo.is_some());
    // Each kept vertex keeps its own coordinates.
    for (p, uv) in small.positions.iter().zip(&small.uvs).step_by(97) {
        let v = full.positions.iter().position(|q| q == p).unwrap();
        assert_eq!(*uv, full.uvs[v]);
    }
}

#[test]
fn the_rig_hash_follows_the_image_pixels() {
    let a = load(&textured_rig(
        "hash-a",
        &png(2, 2, |_, _| [10, 20, 30]),
        |_| {},
    ));
    let b = load(&textured_rig(
        "hash-b",
        &png(2, 2, |_, _| [10, 20, 31]),
        |_| {},
    ));
    assert_ne!(facevo::batch::rig_hash(&a), facevo::batch::rig_hash(&b));
    // The same pixels in another folder (another path): the same hash.
    let c = load(&textured_rig(
        "hash-c",
        &png(2, 2, |_, _| [10, 20, 30]),
        |_| {},
    ));
    assert_eq!(facevo::batch::rig_hash(&a), facevo::batch::rig_hash(&c));
    let same = AlbedoMap::new("x", 1, 1, vec![1, 2, 3, 4]);
    let mut mesh = a.mesh.clone();
    mesh.groups[0].albedo = Some(Arc::new(same.clone()));
    let mut other = a.mesh.clone();
    other.groups[0].albedo = Some(Arc::new(same));
    assert_eq!(format!("{mesh:?}"), format!("{other:?}"));
}

#[test]
fn rig_template_takes_the_images_the_obj_materials_name() {
    let dir = common::cli::fresh_dir("rig-textures", "template");
    // `skin` uses a material with an image, `eye_l` one whose image is missing, the rest none.
    let mut obj = String::from("mtllib head.mtl\n");
    for line in textured_obj(false).lines() {
        obj.push_str(line);
        obj.push('\n');
        match line {
            "o skin" => obj.push_str("usemtl face\n"),
            "o eye_l" => obj.push_str("usemtl lost\n"),
            l if l.starts_with("o ") => obj.push_str("usemtl plain\n"),
            _ => {}
        }
    }
    std::fs::write(dir.join("head.obj"), obj).unwrap();
    std::fs::write(
        dir.join("head.mtl"),
        "newmtl face\nKd 1 1 1\nmap_Kd skin.png\nnewmtl lost\nmap_Kd gone.png\nnewmtl plain\nKd 1 1 1\n",
    )
    .unwrap();
    std::fs::write(dir.join("skin.png"), png(4, 4, |_, _| [200, 150, 120])).unwrap();
    let out = common::cli::facevo(&["rig", "template", common::cli::arg(&dir.join("head.obj"))]);
    let notes = common::cli::stderr(&out);
    assert!(out.status.success(), "{notes}");
    common::assert_names(
        &notes,
        &[
            "group skin is textured with skin.png",
            "group eye_l's material names the image",
            "gone.png, which is not used: expected a readable image file",
        ],
    );
    let rig_path = dir.join("head.rig.json");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&rig_path).unwrap()).unwrap();
    assert_eq!(
        json["mesh"]["textures"],
        serde_json::json!({"skin": "skin.png"})
    );
    let check = common::cli::facevo(&["rig", "check", common::cli::arg(&rig_path)]);
    let summary = String::from_utf8_lossy(&check.stdout);
    assert!(check.status.success(), "{}", common::cli::stderr(&check));
    assert!(summary.contains("skin.png (4x4)"), "{summary}");
    let rig = load(&rig_path);
    assert!(rig.mesh.group("skin").unwrap().albedo.is_some());
    assert!(rig.mesh.group("eye_l").unwrap().albedo.is_none());
}

#[test]
fn a_textured_head_in_one_object_keeps_its_image_on_the_eyeballs_template_cuts_out() {
    let dir = common::cli::fresh_dir("rig-textures", "one-object");
    // One object, no vertex colours: the eyeballs are found as separate round parts.
    std::fs::write(dir.join("head.obj"), one_object_obj(|_| "face")).unwrap();
    std::fs::write(dir.join("head.mtl"), "newmtl face\nmap_Kd skin.png\n").unwrap();
    std::fs::write(dir.join("skin.png"), png(2, 2, |_, _| [90, 160, 220])).unwrap();
    let out = common::cli::facevo(&["rig", "template", common::cli::arg(&dir.join("head.obj"))]);
    assert!(out.status.success(), "{}", common::cli::stderr(&out));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("head.rig.json")).unwrap()).unwrap();
    assert_eq!(json["mesh"]["obj"], "head.eyes.obj");
    assert_eq!(
        json["mesh"]["textures"],
        serde_json::json!({"Head": "skin.png", "eye_l": "skin.png", "eye_r": "skin.png"})
    );
    // The split OBJ still has no vertex colours, so the image shows untinted.
    let split = std::fs::read_to_string(dir.join("head.eyes.obj")).unwrap();
    let v = split.lines().find(|l| l.starts_with("v ")).unwrap();
    assert_eq!(v.split_whitespace().count(), 4, "{v}");
    let rig = load(&dir.join("head.rig.json"));
    for name in ["Head", "eye_l", "eye_r"] {
        let g = rig.mesh.group(name).unwrap();
        assert!(g.albedo.is_some(), "{name}");
        assert_eq!(
            rig.mesh.colors[g.vertices.start as usize], [1.0; 3],
            "{name}"
        );
    }
    // One image for the three groups.
    let maps: Vec<_> = ["Head", "eye_l", "eye_r"]
        .map(|n| rig.mesh.group(n).unwrap().albedo.clone().unwrap())
        .to_vec();
    assert!(Arc::ptr_eq(&maps[0], &maps[1]) && Arc::ptr_eq(&maps[1], &maps[2]));
}

#[test]
fn a_posed_head_split_along_seams_shades_as_one_surface() {
    // Every face with its own `vt`: every vertex split; a template rig for it, posed.
    let text = textured_obj(true);
    let mesh = facevo::rig::obj::parse_obj(text.as_bytes()).unwrap();
    let made = facevo::head::template::template_for(
        &mesh,
        "split.obj",
        "split.eyes.obj",
        "split.obj",
        None,
    )
    .unwrap();
    let json = facevo::rig::file::to_json(&made.file);
    let rig = Rig::from_sources(&json, text.as_bytes(), "split.rig.json", "split.obj").unwrap();
    let poser = facevo::pose::Poser::new(&rig).unwrap();
    let mut targets = facevo::pose::PoseTargets::neutral();
    targets.key_points[6] = [0.8, 0.8, 0.0];
    targets.key_points[9] = [0.0, -0.7, 0.0];
    targets.head = [0.3, -0.4, 0.1];
    let posed = poser.pose(&targets);
    let moved = (posed.positions.iter().zip(&rig.mesh.positions))
        .filter(|(a, b)| (**a - **b).length() > 0.5)
        .count();
    assert!(moved > 1000, "the pose moves the face ({moved} vertices)");
    // The normals are the unsplit surface's: those of the posed positions over the welded
    // triangles, the same on every copy.
    let mut expected = posed.clone();
    expected.recompute_normals();
    let worst = (posed.normals.iter().zip(&expected.normals))
        .map(|(a, b)| (*a - *b).length())
        .fold(0.0f32, f32::max);
    assert!(worst < 1e-3, "largest normal difference {worst}");
    for set in &posed.seams {
        assert!(set
            .iter()
            .all(|&v| posed.normals[v as usize] == posed.normals[set[0] as usize]));
    }
}

#[test]
fn a_truncated_jpeg_is_refused_not_filled_with_grey() {
    let jpeg = encoded(
        64,
        64,
        |x, y| [(x * 4) as u8, (y * 4) as u8, 90],
        image::ImageFormat::Jpeg,
    );
    assert!(load(&textured_rig("jpeg-whole", &jpeg, |_| {}))
        .mesh
        .group("skin")
        .unwrap()
        .albedo
        .is_some());
    let cut = &jpeg[..jpeg.len() / 2];
    let e = Rig::load(&textured_rig("jpeg-cut", cut, |_| {}))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("a complete JPEG image") && e.contains("truncated"),
        "{e}"
    );
}

#[test]
fn an_image_goes_on_every_group_of_its_name_and_coordinates_without_one_are_dropped() {
    // tobj starts a new group at each `usemtl` in an object: here the tongue is a second
    // group named `skin`.
    let image = png(2, 2, |_, _| [200, 100, 50]);
    let rig = textured_rig("same-name", &image, |rig| {
        let groups = rig["mesh"]["groups"].as_array_mut().unwrap();
        groups.retain(|g| g != "tongue");
        rig["gloss"]["groups"]
            .as_object_mut()
            .unwrap()
            .remove("tongue");
    });
    let obj = std::fs::read_to_string(rig.with_file_name("head.obj")).unwrap();
    std::fs::write(
        rig.with_file_name("head.obj"),
        obj.replace("o tongue", "o skin"),
    )
    .unwrap();
    let loaded = load(&rig);
    let skins: Vec<_> = (loaded.mesh.groups.iter())
        .filter(|g| g.name == "skin")
        .collect();
    assert_eq!(skins.len(), 2);
    assert!(
        skins.iter().all(|g| g.albedo.is_some()),
        "both groups named skin"
    );
    // The same OBJ, `vt` and all, with no image named: no coordinates are kept, so it
    // simplifies and exports as an untextured head.
    let plain = textured_rig("vt-only", &image, |rig| {
        rig["mesh"]["textures"] = serde_json::json!({});
    });
    let loaded = load(&plain);
    assert!(loaded.mesh.uvs.is_empty() && !loaded.mesh.is_textured());
}

/// [`textured_obj`] as one object `Head` without vertex colours (`mtllib head.mtl`), each of
/// the default head's parts starting with `usemtl material(part)`.
fn one_object_obj(material: impl Fn(&str) -> &'static str) -> String {
    let mut obj = String::from("mtllib head.mtl\no Head\n");
    for line in textured_obj(false).lines() {
        if let Some(part) = line.strip_prefix("o ") {
            obj.push_str(&format!("usemtl {}\n", material(part)));
            continue;
        }
        if line.starts_with("v ") {
            let xyz: Vec<&str> = line.split_whitespace().take(4).collect();
            obj.push_str(&xyz.join(" "));
        } else {
            obj.push_str(line);
        }
        obj.push('\n');
    }
    obj
}

/// The default head as one object `Head` with the materials `face` (the skin and the mouth)
/// and `iris` (the eyeballs), in an MTL file with a one-value `Kd` line (valid MTL, on which
/// tobj's own MTL reader panics).
fn one_object_head(dir: &Path) -> PathBuf {
    let material = |part: &str| {
        if part.starts_with("eye_") {
            "iris"
        } else {
            "face"
        }
    };
    std::fs::write(dir.join("head.obj"), one_object_obj(material)).unwrap();
    std::fs::write(
        dir.join("head.mtl"),
        "newmtl face\nKd 0.8\nmap_Kd -s 1 1 1 skin.png\nnewmtl iris\nKd 0.5\nmap_Kd eye.png\n",
    )
    .unwrap();
    std::fs::write(dir.join("skin.png"), png(2, 2, |_, _| [220, 170, 140])).unwrap();
    std::fs::write(dir.join("eye.png"), png(2, 2, |_, _| [60, 90, 160])).unwrap();
    dir.join("head.obj")
}

#[test]
fn eyeballs_cut_out_of_a_head_with_two_materials_keep_their_own_image() {
    let dir = common::cli::fresh_dir("rig-textures", "two-materials");
    let obj = one_object_head(&dir);
    let out = common::cli::facevo(&["rig", "template", common::cli::arg(&obj)]);
    assert!(out.status.success(), "{}", common::cli::stderr(&out));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("head.rig.json")).unwrap()).unwrap();
    assert_eq!(
        json["mesh"]["textures"],
        serde_json::json!({"Head": "skin.png", "eye_l": "eye.png", "eye_r": "eye.png"})
    );
    let check =
        common::cli::facevo(&["rig", "check", common::cli::arg(&dir.join("head.rig.json"))]);
    assert!(check.status.success(), "{}", common::cli::stderr(&check));
}

#[test]
fn rig_template_notes_a_material_library_it_cannot_read() {
    let dir = common::cli::fresh_dir("rig-textures", "no-library");
    let obj = one_object_head(&dir);
    std::fs::remove_file(dir.join("head.mtl")).unwrap();
    let out = common::cli::facevo(&["rig", "template", common::cli::arg(&obj)]);
    assert!(out.status.success(), "{}", common::cli::stderr(&out));
    let notes = common::cli::stderr(&out);
    assert!(
        notes.contains("the material library") && notes.contains("head.mtl cannot be read"),
        "{notes}"
    );
    assert!(
        notes.contains("material face (usemtl, line ")
            && notes.contains("is in no material library: its faces get no image"),
        "{notes}"
    );
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("head.rig.json")).unwrap()).unwrap();
    assert!(json["mesh"]["textures"].is_null(), "no images: {json}");
}

#[test]
fn a_renderer_frees_images_no_mesh_holds_and_shares_equal_pixels() {
    let red = png(8, 8, |_, _| [230, 40, 40]);
    let rig = load(&textured_rig("release", &red, |_| {}));
    let camera = Camera::from_hint(&rig.camera);
    let Some(mut r) = common::renderer(RenderSettings::default()) else {
        return;
    };
    // The same mesh with the skin's image swapped for `rgb` (a new image each call).
    let with_image = |rgb: [u8; 3]| {
        let mut mesh = rig.mesh.clone();
        let rgba = [rgb[0], rgb[1], rgb[2], 255].repeat(64);
        let skin = mesh.groups.iter_mut().find(|g| g.name == "skin").unwrap();
        skin.albedo = Some(Arc::new(AlbedoMap::new("made.png", 8, 8, rgba)));
        mesh
    };
    let first = r.render_mesh(&rig.mesh, &camera).unwrap();
    assert_eq!(r.albedo_images_held(), 1);
    let green = with_image([40, 230, 40]);
    let green_frame = r.render_mesh(&green, &camera).unwrap();
    assert_ne!(green_frame.rgba, first.rgba);
    assert_eq!(
        r.albedo_images_held(),
        2,
        "the red rig still holds its image"
    );
    // The red pixels again, in another image: shared with the rig's upload, not a third.
    let red_again = with_image([230, 40, 40]);
    assert_eq!(r.render_mesh(&red_again, &camera).unwrap().rgba, first.rgba);
    assert_eq!(r.albedo_images_held(), 2);
    drop(green);
    let blue = with_image([40, 40, 230]);
    r.render_mesh(&blue, &camera).unwrap();
    assert_eq!(
        r.albedo_images_held(),
        2,
        "green is freed once no mesh holds it"
    );
    drop((blue, red_again));
    // Uploaded again after being freed, it draws the same picture.
    let green = with_image([40, 230, 40]);
    assert_eq!(
        r.render_mesh(&green, &camera).unwrap().rgba,
        green_frame.rgba
    );
    assert_eq!(r.albedo_images_held(), 2, "the rig's red and green");
}

/// A unit square facing the camera with texture coordinates on the middle of the image
/// (0.245 … 0.755: island edges that do not fall on the mip levels' 2×2 blocks), `image` on it.
fn textured_square(image: Arc<AlbedoMap>) -> Mesh {
    use facevo::mesh::Group;
    use glam::Vec3;
    let (a, b) = (0.245, 0.755);
    Mesh {
        positions: vec![
            Vec3::new(-0.5, -0.5, 0.0),
            Vec3::new(0.5, -0.5, 0.0),
            Vec3::new(0.5, 0.5, 0.0),
            Vec3::new(-0.5, 0.5, 0.0),
        ],
        normals: vec![Vec3::Z; 4],
        colors: vec![[1.0; 3]; 4],
        gloss: vec![0.0; 4],
        uvs: vec![[a, b], [b, b], [b, a], [a, a]],
        indices: vec![0, 1, 2, 0, 2, 3],
        groups: vec![Group {
            name: "square".into(),
            vertices: 0..4,
            triangles: 0..2,
            albedo: Some(image),
        }],
        ..Mesh::default()
    }
}

#[test]
fn what_lies_outside_the_texture_coordinates_never_shows() {
    // A 1024² image drawn about 20 pixels wide: the renderer samples its coarse mip levels,
    // where a plain 2×2 mean would mix the black around the island into the square's edges.
    let side = 1024u32;
    let image = |gutter: [u8; 3]| {
        let inside = |i: u32| (250..774).contains(&i);
        let rgba = (0..side * side)
            .flat_map(|i| {
                let c = if inside(i % side) && inside(i / side) {
                    [190, 140, 90]
                } else {
                    gutter
                };
                [c[0], c[1], c[2], 255]
            })
            .collect();
        Arc::new(AlbedoMap::new("island.png", side, side, rgba))
    };
    let camera = Camera::framing(
        glam::Vec3::new(-6.0, -6.0, 0.0),
        glam::Vec3::new(6.0, 6.0, 0.0),
        30.0,
    );
    let Some(black) = render(&textured_square(image([0, 0, 0])), &camera) else {
        return;
    };
    let same = render(&textured_square(image([190, 140, 90])), &camera).unwrap();
    let drawn = (same.rgba.chunks(4))
        .filter(|p| p[..3] != same.rgba[..3])
        .count();
    assert!(drawn > 100, "the square covers {drawn} pixels");
    let worst = (black.rgba.iter().zip(&same.rgba))
        .map(|(a, b)| a.abs_diff(*b))
        .max()
        .unwrap();
    assert!(
        worst <= 2,
        "a black gutter changed a pixel by {worst} levels"
    );
}

/// `rig check -o` and `sheet -o` never write over the files the rig reads (its JSON, its
/// OBJ, its images), also through a symlink; the files stay as they were.
#[test]
fn outputs_over_the_rigs_own_files_are_refused() {
    use common::cli::{arg as s, facevo, fails};
    let image = png(4, 4, |_, _| [200, 120, 90]);
    let rig = textured_rig("own-files", &image, |_| {});
    let dir = rig.parent().unwrap();
    let files = ["head.rig.json", "head.obj", "skin.png"].map(|n| dir.join(n));
    let before: Vec<Vec<u8>> = files.iter().map(|f| std::fs::read(f).unwrap()).collect();
    let alias = dir.join("alias.png");
    #[cfg(unix)]
    std::os::unix::fs::symlink(&files[2], &alias).unwrap();
    let pop = dir.join("pop.tsv");
    std::fs::write(&pop, facevo(&["random", "-n", "1", "--seed", "1"]).stdout).unwrap();
    let mut targets: Vec<&Path> = files.iter().map(PathBuf::as_path).collect();
    if cfg!(unix) {
        targets.push(&alias);
    }
    for out in targets {
        for args in [
            vec!["rig", "check", s(&rig), "-o", s(out)],
            vec![
                "sheet",
                s(&pop),
                "--rig",
                s(&rig),
                "-o",
                s(out),
                "--size",
                "32",
            ],
        ] {
            let e = fails(&facevo(&args));
            // `rig check` draws only a .png or .svg: other names are refused by their name.
            let drawing = out.extension().is_some_and(|x| x == "png");
            let expected = if args[0] == "rig" && !drawing {
                "must be a file named .svg"
            } else {
                "which this command reads"
            };
            assert!(e.contains(expected), "{args:?}: {e}");
        }
    }
    let after: Vec<Vec<u8>> = files.iter().map(|f| std::fs::read(f).unwrap()).collect();
    assert_eq!(before, after);
    let e = fails(&facevo(&["rig", "check", s(&rig), "-o", s(&files[2])]));
    assert!(e.contains("is the rig's texture"), "{e}");
    let e = fails(&facevo(&[
        "sheet",
        s(&pop),
        "--rig",
        s(&rig),
        "-o",
        s(&files[1]),
    ]));
    assert!(e.contains("is the rig's mesh"), "{e}");
}

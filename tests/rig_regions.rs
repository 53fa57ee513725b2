//! The default head's DFFD regions (docs/head.md "Regions"): the lips part cleanly along the
//! lip line, the jaw follows the lower lip, the cheeks and lower lids follow the mouth corners,
//! no edge of the skin tears, and a malformed partition is reported by field.

mod common;

use common::assert_names;
use facevo::genome::Chromosome;
use facevo::pose::{PoseTargets, Poser};
use facevo::rig::{Rig, DEFAULT_OBJ, DEFAULT_RIG_JSON};
use glam::{Vec2, Vec3};
use serde_json::Value;

fn head() -> &'static (Rig, Poser) {
    common::default_head()
}

fn displacements(t: &PoseTargets) -> Vec<Vec3> {
    let (rig, poser) = head();
    let posed = poser.pose(t);
    (posed.positions.iter().zip(&rig.mesh.positions))
        .map(|(p, r)| *p - *r)
        .collect()
}

/// Front skin vertices whose rest (x, y) lies in the box `lo..hi` (z > `front_z`).
fn skin_in(lo: Vec2, hi: Vec2, front_z: f32) -> Vec<usize> {
    let (rig, _) = head();
    let skin = rig.mesh.group("skin").unwrap().vertices.clone();
    skin.map(|v| v as usize)
        .filter(|&v| {
            let p = rig.mesh.positions[v];
            p.x >= lo.x && p.x <= hi.x && p.y >= lo.y && p.y <= hi.y && p.z > front_z
        })
        .collect()
}

fn largest(d: &[Vec3], vertices: &[usize]) -> f32 {
    vertices.iter().map(|&v| d[v].length()).fold(0.0, f32::max)
}

fn smallest_drop(d: &[Vec3], vertices: &[usize]) -> f32 {
    vertices.iter().map(|&v| -d[v].y).fold(f32::MAX, f32::min)
}

fn slit_y() -> f32 {
    facevo::head::model::mouth_slit_y(0.0)
}

#[test]
fn the_default_head_has_its_four_regions() {
    let (rig, _) = head();
    let names: Vec<&str> = rig.regions.iter().map(|r| r.name.as_str()).collect();
    assert_eq!(names, ["upper", "lower_lip", "jaw", "cheeks"]);
    // The lips are in different regions: the upper lip's key point (9) never drives the lower
    // lip, the lower lip's (10) never the upper face.
    assert!(!rig.regions[1].key_points.contains(&8));
    assert!(!rig.regions[0].key_points.contains(&9));
}

#[test]
fn dropping_the_lower_lip_leaves_the_upper_lip_and_moves_the_jaw() {
    let mut t = PoseTargets::neutral();
    t.key_points[9] = [0.0, -1.0, 0.0]; // 18 mm down
    let d = displacements(&t);
    let s = slit_y();
    let upper_lip = skin_in(Vec2::new(-18.0, s + 1.6), Vec2::new(18.0, s + 7.0), 84.0);
    let lower_lip = skin_in(Vec2::new(-8.0, s - 7.0), Vec2::new(8.0, s - 1.6), 84.0);
    let chin = skin_in(Vec2::new(-8.0, -100.0), Vec2::new(8.0, -92.0), 70.0);
    assert!(upper_lip.len() > 20 && lower_lip.len() > 10 && chin.len() > 5);
    assert!(
        largest(&d, &upper_lip) < 0.3,
        "upper lip dragged: {}",
        largest(&d, &upper_lip)
    );
    assert!(
        smallest_drop(&d, &lower_lip) > 9.0,
        "lower lip: {}",
        smallest_drop(&d, &lower_lip)
    );
    // The chin follows like a jaw, not pinned to the face ring.
    assert!(
        smallest_drop(&d, &chin) > 9.0,
        "chin: {}",
        smallest_drop(&d, &chin)
    );
}

#[test]
fn raising_the_upper_lip_leaves_the_lower_lip() {
    let mut t = PoseTargets::neutral();
    t.key_points[8] = [0.0, 1.0, 0.0];
    let d = displacements(&t);
    let s = slit_y();
    let lower_lip = skin_in(Vec2::new(-18.0, s - 7.0), Vec2::new(18.0, s - 1.6), 84.0);
    let upper_lip = skin_in(Vec2::new(-5.0, s + 1.6), Vec2::new(5.0, s + 4.0), 84.0);
    assert!(
        largest(&d, &lower_lip) < 0.3,
        "lower lip dragged: {}",
        largest(&d, &lower_lip)
    );
    assert!(
        smallest_drop(&d, &upper_lip) < -3.0,
        "upper lip did not rise"
    );
}

#[test]
fn a_smile_lifts_the_cheeks_and_lower_lids_but_not_the_chin() {
    let mut t = PoseTargets::neutral();
    t.key_points[6] = [0.5, 1.0, 0.0];
    t.key_points[7] = [-0.5, 1.0, 0.0];
    let d = displacements(&t);
    let rise = |v: &[usize]| v.iter().map(|&v| d[v].y).sum::<f32>() / v.len() as f32;
    let cheek = skin_in(Vec2::new(30.0, -32.0), Vec2::new(42.0, -22.0), 60.0);
    let lower_lid = skin_in(Vec2::new(26.0, -9.0), Vec2::new(37.0, -6.0), 74.0);
    let chin = skin_in(Vec2::new(-8.0, -104.0), Vec2::new(8.0, -94.0), 70.0);
    assert!(rise(&cheek) > 3.0, "cheek rises {}", rise(&cheek));
    assert!(
        rise(&lower_lid) > 1.5,
        "lower lid rises {}",
        rise(&lower_lid)
    );
    assert!(
        largest(&d, &chin) < 0.5,
        "chin moved {}",
        largest(&d, &chin)
    );
}

/// The head before regions tore at the mouth: the two ends of a 2.4 mm edge moved 12 mm apart
/// (5× its length). With the regions blending smoothly everywhere but across the lip slit, no
/// edge's ends part by more than 3× its rest length (at least 1 mm) over 40 random
/// individuals' expressions (the DFFD alone: lids, eyes and head still).
#[test]
fn no_skin_edge_tears_for_random_expressions() {
    let (rig, poser) = head();
    let skin = rig.mesh.group("skin").unwrap().triangles.clone();
    let mut edges: Vec<(u32, u32)> = Vec::new();
    for t in skin {
        let i = &rig.mesh.indices[t as usize * 3..t as usize * 3 + 3];
        for k in 0..3 {
            let (a, b) = (i[k], i[(k + 1) % 3]);
            if a < b {
                edges.push((a, b));
            }
        }
    }
    let mut worst = (0.0f32, 0, 0);
    for seed in 0..40 {
        let c = Chromosome::random(&mut facevo::rng::seeded(seed));
        for e in &c.decode().expressions {
            let mut t = PoseTargets::of_expression(e);
            t.head = [0.0; 3];
            t.eyes = Default::default();
            let posed = poser.pose(&t);
            for &(a, b) in &edges {
                let (a, b) = (a as usize, b as usize);
                let rest = (rig.mesh.positions[a] - rig.mesh.positions[b]).length();
                let apart = ((posed.positions[a] - rig.mesh.positions[a])
                    - (posed.positions[b] - rig.mesh.positions[b]))
                    .length()
                    / rest.max(1.0);
                if apart > worst.0 {
                    worst = (apart, a, b);
                }
            }
        }
    }
    assert!(
        worst.0 < 3.0,
        "edge {}-{} at {} / {}: ends moved {}× its length apart",
        worst.1,
        worst.2,
        rig.mesh.positions[worst.1],
        rig.mesh.positions[worst.2],
        worst.0
    );
}

fn default_rig_value() -> Value {
    serde_json::from_str(DEFAULT_RIG_JSON).unwrap()
}

fn error(rig: &Value) -> String {
    match Rig::from_sources(&rig.to_string(), DEFAULT_OBJ, "head.rig.json", "head.obj") {
        Ok(_) => panic!("the broken rig loaded"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn region_problems_are_named_by_field() {
    let mut rig = default_rig_value();
    rig["regions"][1]["key_points"][0] = Value::from("mouth_corner_x");
    rig["regions"][2]["controls"][0] = Value::from(9999);
    rig["regions"][3]["name"] = Value::from("upper");
    let e = error(&rig);
    assert_names(
        &e,
        &[
            "regions[1].key_points[0]",
            "\"mouth_corner_x\"",
            "regions[2].controls[0]",
            "9999",
            "regions[3].name",
        ],
    );
}

#[test]
fn region_weights_must_sum_to_one_where_the_mask_moves() {
    let mut rig = default_rig_value();
    let mask = rig["mask"].as_array().unwrap().clone();
    let v = mask
        .iter()
        .position(|m| m.as_f64().unwrap() == 1.0)
        .unwrap();
    let w = rig["regions"][0]["weights"][v].as_f64().unwrap();
    rig["regions"][0]["weights"][v] = Value::from(if w > 0.5 { w - 0.5 } else { w + 0.5 });
    assert_names(
        &error(&rig),
        &[&format!("regions[*].weights[{v}]"), "summing to 1"],
    );
}

#[test]
fn every_key_point_must_be_in_some_region() {
    let mut rig = default_rig_value();
    // Drop the lower lip's key point from both regions that hold it.
    for r in [1, 2] {
        let keys = rig["regions"][r]["key_points"].as_array_mut().unwrap();
        keys.retain(|k| k != "lip_lower_mid");
    }
    rig["regions"][2]["key_points"] = Value::from(vec!["mouth_corner_l"]);
    assert_names(&error(&rig), &["\"lip_lower_mid\" in no region"]);
}

#[test]
fn a_rig_without_regions_still_loads_and_poses() {
    let mut rig = default_rig_value();
    rig.as_object_mut().unwrap().remove("regions");
    let rig = Rig::from_sources(&rig.to_string(), DEFAULT_OBJ, "head.rig.json", "head.obj")
        .expect("regions are optional");
    assert!(rig.regions.is_empty());
    let poser = Poser::new(&rig).unwrap();
    assert_eq!(poser.dffd().regions().len(), 1);
}

#[test]
fn the_demo_has_the_six_basic_emotions_and_four_more() {
    let designs = facevo::iga::archetypes::demo_designs();
    let names: Vec<&str> = designs.iter().map(|d| d.name.as_str()).collect();
    assert_eq!(names.len(), 10);
    for basic in ["happy", "sad", "surprised", "angry", "afraid", "disgusted"] {
        assert!(names.contains(&basic), "{basic} missing from {names:?}");
    }
    assert!(designs.iter().all(|d| !d.description.trim().is_empty()));
}

/// Folds (docs/head.md "Wrinkles") appear only where the rig draws a wrinkle line and the pose
/// compresses the skin: the furrows between the brows for brows drawn down and together (AU4),
/// not for brows raised apart, and nowhere at rest.
#[test]
fn folds_show_only_where_the_skin_is_compressed() {
    let (rig, poser) = head();
    let rest = poser.pose(&PoseTargets::neutral());
    assert!(rest.creases.iter().all(|&c| c == 0.0));
    let furrow: Vec<usize> = skin_in(Vec2::new(-7.0, 8.0), Vec2::new(7.0, 22.0), 80.0)
        .into_iter()
        .filter(|&v| rig.wrinkles[v] > 0.5)
        .collect();
    assert!(
        !furrow.is_empty(),
        "the default head draws furrows between the brows"
    );
    let deepest = |t: &PoseTargets| {
        let posed = poser.pose(t);
        furrow.iter().map(|&v| posed.creases[v]).fold(0.0, f32::max)
    };
    let mut frown = PoseTargets::neutral();
    frown.key_points[0] = [-1.0, -1.0, 0.0];
    frown.key_points[3] = [1.0, -1.0, 0.0];
    assert!(deepest(&frown) > 0.3, "furrow depth {}", deepest(&frown));
    let mut raised = PoseTargets::neutral();
    raised.key_points[0] = [1.0, 1.0, 0.0];
    raised.key_points[3] = [-1.0, 1.0, 0.0];
    assert_eq!(deepest(&raised), 0.0);
}

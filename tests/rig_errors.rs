//! Every kind of rig error is reported with the field (and file) it is about.
//! A tiny hand-made rig keeps these fast; each test breaks one thing.

mod common;

use common::assert_names;
use facevo::rig::{Rig, RigError};
use serde_json::{json, Value};

/// A closed tetrahedron per group: `skin`, `eye_l`, `eye_r`.
fn tiny_obj() -> String {
    let mut s = String::new();
    let tet = |s: &mut String, name: &str, x: f32, base: u32| {
        s.push_str(&format!("o {name}\n"));
        for (dx, dy, dz) in [
            (0.0, 0.0, 0.0),
            (10.0, 0.0, 0.0),
            (0.0, 10.0, 0.0),
            (0.0, 0.0, 10.0),
        ] {
            s.push_str(&format!("v {} {} {}\n", x + dx, dy, dz));
        }
        for [a, b, c] in [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]] {
            s.push_str(&format!("f {} {} {}\n", a + base, b + base, c + base));
        }
    };
    tet(&mut s, "skin", 0.0, 1);
    tet(&mut s, "eye_l", 20.0, 5);
    tet(&mut s, "eye_r", -20.0, 9);
    s
}

const N: usize = 12;

fn tiny_rig() -> Value {
    let names = facevo::rig::file::KEY_POINT_NAMES;
    let key_points: Vec<Value> = names
        .iter()
        .enumerate()
        .map(|(k, n)| json!({"name": n, "position": [k as f64, 5.0 - k as f64 * 0.5, 1.0], "limits": [1.0, 1.0, 0.0]}))
        .collect();
    let eye = |group: &str, x: f64| {
        json!({
            "group": group, "center": [x, 2.0, 2.0], "radius": 3.0,
            "gaze_deg": {"up": 20.0, "down": 25.0, "horizontal": 30.0},
            "lid_angles_deg": [-10.0, 0.0, 45.0], "lid_weights": vec![0.0; N]
        })
    };
    json!({
        "format": "facevo-rig/1",
        "mesh": {"obj": "tiny.obj", "groups": ["skin", "eye_l", "eye_r"]},
        "key_points": key_points,
        "controls": [{"vertex": 1}, {"position": [3.0, 3.0, 1.0]}],
        "anchors": [{"position": [-40.0, -40.0, 0.0]}, {"position": [40.0, -40.0, 0.0]},
                    {"position": [40.0, 40.0, 0.0]}, {"position": [-40.0, 40.0, 0.0]}],
        "mask": [1.0, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        "eyes": [eye("eye_l", 20.0), eye("eye_r", -20.0)],
        "head": {"pivot": [0.0, -10.0, 0.0], "limits_deg": [20.0, 25.0, 15.0]},
        "camera": {"target": [0.0, 0.0, 0.0], "distance": 100.0, "fov_y_deg": 30.0},
        "gloss": {"default": 0.2, "groups": {"eye_l": 0.9}}
    })
}

fn load(rig: &Value, obj: &str) -> Result<Rig, RigError> {
    Rig::from_sources(
        &rig.to_string(),
        obj.as_bytes(),
        "tiny.rig.json",
        "tiny.obj",
    )
}

/// Loads, expects failure, and returns the message.
fn error(rig: &Value, obj: &str) -> String {
    match load(rig, obj) {
        Ok(_) => panic!("the broken rig loaded"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn the_tiny_rig_is_valid() {
    let rig = load(&tiny_rig(), &tiny_obj()).unwrap();
    assert_eq!(rig.mesh.positions.len(), N);
    assert_eq!(rig.controls.len(), 2);
    assert_eq!(rig.mesh.gloss[4], 0.9);
}

#[test]
fn missing_field_is_named() {
    let mut rig = tiny_rig();
    rig.as_object_mut().unwrap().remove("mask");
    assert_names(
        &error(&rig, &tiny_obj()),
        &["tiny.rig.json", "missing field `mask`"],
    );
}

#[test]
fn a_value_of_the_wrong_type_is_named_by_its_path() {
    // A rig file is one long line: the field's path says where, not only the column.
    let mut rig = tiny_rig();
    rig["mask"][7] = json!({"a": 1});
    assert_names(
        &error(&rig, &tiny_obj()),
        &[
            "tiny.rig.json:1:",
            "mask[7]: invalid type: map, expected f64",
        ],
    );
    let mut rig = tiny_rig();
    rig["key_points"][3]["limits"] = json!("big");
    let e = error(&rig, &tiny_obj());
    assert_names(&e, &["key_points[3].limits: invalid type: string \"big\""]);
    assert!(!e.contains(" at line "), "the position once: {e}");
}

#[test]
fn json_that_is_not_an_object_is_not_a_rig() {
    for text in ["[1, 2]", "\n  42", "xyz"] {
        let e = Rig::from_sources(text, tiny_obj().as_bytes(), "tiny.rig.json", "tiny.obj")
            .expect_err("loaded")
            .to_string();
        assert_names(
            &e,
            &[
                "tiny.rig.json:",
                "expected a JSON object, a facevo rig file",
            ],
        );
    }
}

#[test]
fn unknown_field_is_named() {
    let mut rig = tiny_rig();
    rig["eyes"][1]["colour"] = json!("blue");
    assert_names(
        &error(&rig, &tiny_obj()),
        &["tiny.rig.json", "unknown field `colour`"],
    );
}

#[test]
fn vertex_index_out_of_range_is_named() {
    let mut rig = tiny_rig();
    rig["controls"][0]["vertex"] = json!(99);
    assert_names(
        &error(&rig, &tiny_obj()),
        &["controls[0].vertex", "99", "below 12"],
    );
}

#[test]
fn nan_position_in_the_obj_is_named() {
    let obj = tiny_obj().replacen("v 0 0 0", "v nan 0 0", 1);
    assert_names(
        &error(&tiny_rig(), &obj),
        &["tiny.obj", "v 1 (line 2)", "NaN"],
    );
}

#[test]
fn non_finite_number_in_the_rig_is_rejected() {
    let text = tiny_rig()
        .to_string()
        .replace("\"radius\":3.0", "\"radius\":1e999");
    let e = Rig::from_sources(&text, tiny_obj().as_bytes(), "tiny.rig.json", "tiny.obj")
        .expect_err("infinite radius loaded")
        .to_string();
    assert_names(&e, &["tiny.rig.json"]);
}

#[test]
fn mask_value_out_of_range_is_named() {
    let mut rig = tiny_rig();
    rig["mask"][5] = json!(1.5);
    assert_names(&error(&rig, &tiny_obj()), &["mask[5]", "1.5", "[0, 1]"]);
}

#[test]
fn mask_of_wrong_length_is_named() {
    let mut rig = tiny_rig();
    rig["mask"].as_array_mut().unwrap().pop();
    assert_names(
        &error(&rig, &tiny_obj()),
        &["mask", "11 values", "one per mesh vertex (12)"],
    );
}

#[test]
fn lid_weight_out_of_range_is_named() {
    let mut rig = tiny_rig();
    rig["eyes"][0]["lid_weights"][3] = json!(-0.5);
    assert_names(
        &error(&rig, &tiny_obj()),
        &["eyes[0].lid_weights[3]", "-0.5"],
    );
}

#[test]
fn masked_vertex_outside_the_control_hull_is_named() {
    let mut rig = tiny_rig();
    rig["anchors"] = json!([{"position": [-1.0, -8.0, 0.0]}, {"position": [9.0, -8.0, 0.0]},
                            {"position": [9.0, 6.0, 0.0]}]);
    rig["mask"][2] = json!(1.0);
    // Vertex 2 sits at (0, 10), above every control and anchor.
    assert_names(&error(&rig, &tiny_obj()), &["mask[2]", "convex hull"]);
}

#[test]
fn empty_mesh_is_named() {
    let obj = "o skin\nv 0 0 0\nv 1 0 0\nv 0 1 0\n";
    assert_names(&error(&tiny_rig(), obj), &["tiny.obj", "triangles = 0"]);
}

#[test]
fn non_manifold_mesh_is_named() {
    // Three triangles share the edge 0–1 (the rig's other complaints are listed too).
    let obj = "o skin\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nf 1 2 3\nf 2 1 4\nf 1 2 5\n";
    assert_names(
        &error(&tiny_rig(), obj),
        &[
            "tiny.obj",
            "edge v 1 (line 2) – v 2 (line 3)",
            "shared by 3 triangles",
            "faces on lines 7, 8, 9",
        ],
    );
}

#[test]
fn missing_group_is_named() {
    let mut rig = tiny_rig();
    rig["mesh"]["groups"]
        .as_array_mut()
        .unwrap()
        .push(json!("mouth_cavity"));
    rig["eyes"][1]["group"] = json!("eye_right");
    assert_names(
        &error(&rig, &tiny_obj()),
        &[
            "mesh.groups[3]",
            "\"mouth_cavity\"",
            "eyes[1].group",
            "\"eye_right\"",
        ],
    );
}

#[test]
fn misordered_key_point_is_named() {
    let mut rig = tiny_rig();
    rig["key_points"][2]["name"] = json!("brow_l_peak");
    assert_names(
        &error(&rig, &tiny_obj()),
        &["key_points[2].name", "\"brow_l_tail\""],
    );
}

#[test]
fn wrong_number_of_key_points_is_named() {
    let mut rig = tiny_rig();
    rig["key_points"].as_array_mut().unwrap().pop();
    assert_names(
        &error(&rig, &tiny_obj()),
        &["key_points", "9 entries", "exactly 10"],
    );
}

#[test]
fn control_coinciding_with_a_key_point_is_named() {
    let mut rig = tiny_rig();
    rig["controls"][1]["position"] = json!([2.0, 4.0, 7.0]); // key point 3's (x, y)
    assert_names(&error(&rig, &tiny_obj()), &["controls[1]", "key_points[2]"]);
}

#[test]
fn point_with_both_vertex_and_position_is_named() {
    let mut rig = tiny_rig();
    rig["key_points"][0]["vertex"] = json!(0);
    assert_names(&error(&rig, &tiny_obj()), &["key_points[0]", "exactly one"]);
}

#[test]
fn bad_camera_and_gloss_are_named() {
    let mut rig = tiny_rig();
    rig["camera"]["distance"] = json!(-1.0);
    rig["gloss"]["groups"]["teeth"] = json!(0.5);
    assert_names(
        &error(&rig, &tiny_obj()),
        &["camera.distance", "gloss.groups.teeth"],
    );
}

#[test]
fn missing_obj_file_names_its_path() {
    let dir = std::env::temp_dir().join(format!("facevo-rig-errors-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("tiny.rig.json");
    std::fs::write(&path, tiny_rig().to_string()).unwrap();
    let e = Rig::load(&path)
        .expect_err("loaded without its OBJ")
        .to_string();
    assert_names(
        &e,
        &[
            "tiny.rig.json",
            "mesh.obj \"tiny.obj\"",
            "tiny.obj",
            "cannot read",
        ],
    );
    std::fs::write(dir.join("tiny.obj"), tiny_obj()).unwrap();
    assert!(Rig::load(&path).is_ok());
    std::fs::remove_dir_all(&dir).unwrap();
}

//! `facevo rig check` / `facevo rig template` end to end.

mod common;
use common::cli::facevo;

use std::path::PathBuf;

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("facevo-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn check_default_prints_a_summary_and_draws_an_svg() {
    let dir = temp_dir("rig-check");
    let svg = dir.join("check.svg");
    let out = facevo(&["rig", "check", "default", "-o", svg.to_str().unwrap()]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for needle in ["group skin", "lip_lower_mid", "controls P²", "anchors"] {
        assert!(stdout.contains(needle), "{needle:?} not in {stdout}");
    }
    let drawing = std::fs::read_to_string(&svg).unwrap();
    assert!(drawing.starts_with("<svg") && drawing.contains(">10</text>"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn check_png_renders_the_rest_pose_with_the_rig_over_it() {
    let dir = temp_dir("rig-check-png");
    let png = dir.join("check.png");
    let out = facevo(&["rig", "check", "default", "-o", png.to_str().unwrap()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let image = image::open(&png).unwrap().to_rgba8();
    assert_eq!(image.dimensions(), (768, 768));
    // Key point discs are drawn in pure overlay yellow somewhere on the face.
    let yellow = image.pixels().filter(|p| p.0 == [255, 212, 0, 255]).count();
    assert!(yellow > 50, "{yellow} key-point pixels");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn template_of_the_default_mesh_is_a_valid_rig_and_bad_rigs_fail_by_field() {
    let dir = temp_dir("rig-template");
    let obj = dir.join("head.obj");
    std::fs::write(&obj, facevo::rig::DEFAULT_OBJ).unwrap();
    let out = facevo(&["rig", "template", obj.to_str().unwrap()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let rig = dir.join("head.rig.json");
    let out = facevo(&["rig", "check", rig.to_str().unwrap()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // Break it: an unknown field is reported with its name and a failing exit code.
    let text = std::fs::read_to_string(&rig).unwrap();
    std::fs::write(
        &rig,
        text.replacen("\"format\"", "\"fromat\": 1, \"format\"", 1),
    )
    .unwrap();
    let out = facevo(&["rig", "check", rig.to_str().unwrap()]);
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("unknown field `fromat`"), "{stderr}");
    std::fs::remove_dir_all(&dir).unwrap();
}

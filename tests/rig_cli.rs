//! `facevo rig check` / `facevo rig template` end to end.

mod common;
use common::cli::{arg as s, corpus_file, facevo, fails, fresh_dir, ok, stderr};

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

/// The drawing's format comes from its name: any other name (`-` included) is a usage error,
/// and a drawing that cannot be written is named, both before the rig is loaded or its
/// summary printed (they printed the whole summary, then failed with exit code 1).
#[test]
fn check_refuses_a_drawing_it_cannot_make_before_any_work() {
    let dir = fresh_dir("rig", "check-drawing");
    let case = dir.join("Check.SVG");
    ok(facevo(&["rig", "check", "default", "-o", s(&case)]));
    assert!(std::fs::read_to_string(&case).unwrap().starts_with("<svg"));
    for name in ["check.jpg", "check", "-"] {
        let target = if name == "-" {
            "-".into()
        } else {
            dir.join(name)
        };
        let out = facevo(&["rig", "check", "default", "-o", s(&target)]);
        let e = fails(&out);
        assert_eq!(out.status.code(), Some(2), "{name}: {e}");
        assert!(
            e.starts_with("facevo: -o ") && e.contains("must be a file named .svg"),
            "{name}: {e}"
        );
        assert!(out.stdout.is_empty(), "{name}: printed the summary first");
    }
    let missing = dir.join("no-such-folder").join("check.png");
    let out = facevo(&["rig", "check", "default", "-o", s(&missing)]);
    let e = fails(&out);
    assert!(e.contains("does not exist"), "{e}");
    assert!(out.stdout.is_empty(), "printed the summary first");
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

/// The one-object corpus head split by `rig template` into objects `eye_l` / `eye_r` (its
/// eyeballs: centres (±31, 20, 76), radius 12): `DIR/named.obj`.
fn named_eyes_head(dir: &std::path::Path) -> PathBuf {
    let obj = dir.join("head.obj");
    std::fs::copy(corpus_file("inputs", "one-group-head.obj"), &obj).unwrap();
    ok(facevo(&["rig", "template", s(&obj)]));
    let named = dir.join("named.obj");
    std::fs::rename(dir.join("head.eyes.obj"), &named).unwrap();
    named
}

#[test]
fn template_puts_named_eyes_at_the_spheres_fitted_to_their_groups() {
    let dir = fresh_dir("rig-cli", "named-eyes");
    let named = named_eyes_head(&dir);
    let rig = dir.join("named.rig.json");
    ok(facevo(&["rig", "template", s(&named), "-o", s(&rig)]));
    let loaded = facevo::rig::Rig::load(&rig).unwrap();
    for (eye, x) in loaded.eyes.iter().zip([31.0, -31.0]) {
        let d = eye.center - glam::Vec3::new(x, 20.0, 76.0);
        assert!(d.length() < 0.5, "{}: {:?}", eye.group, eye.center);
        assert!(
            (eye.radius - 12.0).abs() < 0.5,
            "{}: {}",
            eye.group,
            eye.radius
        );
    }
    let out = ok(facevo(&["rig", "check", s(&rig)]));
    assert!(!stderr(&out).contains("warning"), "{}", stderr(&out));

    // Far from its group, or of another size: an error naming the field and the fitted sphere.
    let mut json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&rig).unwrap()).unwrap();
    json["eyes"][0]["center"] = serde_json::json!([500.0, 500.0, 500.0]);
    json["eyes"][0]["radius"] = 0.5.into();
    let bad = dir.join("bad.rig.json");
    std::fs::write(&bad, json.to_string()).unwrap();
    let e = fails(&facevo(&["rig", "check", s(&bad)]));
    for needle in [
        "eyes[0].center = (500, 500, 500)",
        "eyes[0].radius = 0.5",
        "centre (31, 20, 76) and radius 12",
    ] {
        assert!(e.contains(needle), "{needle}: {e}");
    }
    // A smaller misfit passes with a warning.
    json["eyes"][0]["center"] = serde_json::json!([31.0, 28.0, 76.0]);
    json["eyes"][0]["radius"] = 12.into();
    std::fs::write(&bad, json.to_string()).unwrap();
    let out = ok(facevo(&["rig", "check", s(&bad)]));
    assert!(
        stderr(&out).contains("warning: eyes[0] (group eye_l)"),
        "{}",
        stderr(&out)
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_left_eye_group_on_the_right_is_warned_about() {
    let dir = fresh_dir("rig-cli", "swapped-eyes");
    let named = named_eyes_head(&dir);
    let text = std::fs::read_to_string(&named).unwrap();
    let swapped = text
        .replace("o eye_l", "o EYE_R")
        .replace("o eye_r", "o eye_l")
        .replace("o EYE_R", "o eye_r");
    std::fs::write(&named, swapped).unwrap();
    let rig = dir.join("named.rig.json");
    let out = ok(facevo(&["rig", "template", s(&named), "-o", s(&rig)]));
    let warning = "the left eye (group eye_l), is centred at x = -31";
    assert!(stderr(&out).contains(warning), "{}", stderr(&out));
    let out = ok(facevo(&["rig", "check", s(&rig)]));
    assert!(stderr(&out).contains(warning), "{}", stderr(&out));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `obj` turned 180° about y (x and z negated: the winding stays), so the face looks down −z.
fn turned_about_y(obj: &str) -> String {
    obj.lines()
        .map(|l| match l.strip_prefix("v ") {
            Some(rest) => {
                let mut w: Vec<String> = rest.split_whitespace().map(String::from).collect();
                for k in [0, 2] {
                    w[k] = (-w[k].parse::<f32>().unwrap()).to_string();
                }
                format!("v {}\n", w.join(" "))
            }
            None => format!("{l}\n"),
        })
        .collect()
}

#[test]
fn template_refuses_a_head_facing_minus_z() {
    let dir = fresh_dir("rig-cli", "negz");
    let named = named_eyes_head(&dir);
    let one = std::fs::read_to_string(corpus_file("inputs", "one-group-head.obj")).unwrap();
    let found = dir.join("found.obj");
    std::fs::write(&found, turned_about_y(&one)).unwrap();
    let turned = dir.join("turned.obj");
    std::fs::write(
        &turned,
        turned_about_y(&std::fs::read_to_string(&named).unwrap()),
    )
    .unwrap();
    for (obj, what) in [
        (&found, "the eyeballs found"),
        (&turned, "the groups eye_l / eye_r"),
    ] {
        let rig = dir.join("out.rig.json");
        let e = fails(&facevo(&["rig", "template", s(obj), "-o", s(&rig)]));
        for needle in [
            what,
            "behind the head's middle",
            "facing +z",
            "180° about the y",
        ] {
            assert!(e.contains(needle), "{needle}: {e}");
        }
        assert!(!rig.exists() && !dir.join("found.eyes.obj").exists());
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn template_to_stdout_writes_only_the_rig_there_and_the_eyes_beside_the_mesh() {
    let dir = fresh_dir("rig-cli", "stdout");
    std::fs::create_dir_all(dir.join("m")).unwrap();
    std::fs::copy(
        corpus_file("inputs", "one-group-head.obj"),
        dir.join("m/head.obj"),
    )
    .unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_facevo"))
        .args(["rig", "template", "m/head.obj", "-o", "-"])
        .current_dir(&dir)
        .output()
        .unwrap();
    let out = ok(out);
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).expect("stdout is the rig");
    assert_eq!(json["mesh"]["obj"], "head.eyes.obj");
    assert!(dir.join("m/head.eyes.obj").exists());
    assert!(
        !dir.join("head.eyes.obj").exists(),
        "not into the current folder"
    );
    let notes = stderr(&out);
    assert!(notes.contains("note: no groups eye_l / eye_r"), "{notes}");
    // The command it suggests works once the rig is saved where it says.
    assert!(
        notes.contains("`> m/head.rig.json`")
            && notes.contains("`facevo rig check m/head.rig.json -o check.svg`"),
        "{notes}"
    );
    std::fs::write(dir.join("m/head.rig.json"), &out.stdout).unwrap();
    ok(facevo(&["rig", "check", s(&dir.join("m/head.rig.json"))]));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_template_that_cannot_be_written_leaves_nothing_behind() {
    let dir = fresh_dir("rig-cli", "no-folder");
    std::fs::copy(
        corpus_file("inputs", "one-group-head.obj"),
        dir.join("a.obj"),
    )
    .unwrap();
    let run = |out: &str| {
        std::process::Command::new(env!("CARGO_BIN_EXE_facevo"))
            .args(["rig", "template", "a.obj", "-o", out])
            .current_dir(&dir)
            .output()
            .unwrap()
    };
    for (out, needle) in [
        ("sub/", "sub/: no such folder"),
        ("sub/a.rig.json", "the folder sub does not exist"),
    ] {
        let e = fails(&run(out));
        assert!(e.contains(needle), "{out}: {e}");
        assert!(!e.contains("Not a directory"), "{out}: {e}");
        assert!(
            !dir.join("a.eyes.obj").exists(),
            "{out}: the split eyes were written"
        );
    }
    // Once the folder exists, the rig and its eyes go into it.
    std::fs::create_dir(dir.join("sub")).unwrap();
    ok(run("sub/"));
    assert!(dir.join("sub/a.rig.json").exists() && dir.join("sub/a.eyes.obj").exists());
    ok(facevo(&["rig", "check", s(&dir.join("sub/a.rig.json"))]));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A head modelled in metres, or smaller still, gets a rig as precise as a millimetre head's:
/// the template's numbers keep the head's significant digits (rounded to thousandths they
/// collapsed key points onto each other), and `rig check` prints them so they can be read.
#[test]
fn template_and_check_work_at_any_scale() {
    let dir = fresh_dir("rig-cli", "scale");
    let named = named_eyes_head(&dir);
    let text = std::fs::read_to_string(&named).unwrap();
    let scaled: String = text
        .lines()
        .map(|l| match l.strip_prefix("v ") {
            Some(rest) => {
                let v: Vec<String> = rest
                    .split_whitespace()
                    .enumerate()
                    .map(|(i, x)| match i < 3 {
                        true => format!("{}", x.parse::<f64>().unwrap() / 5000.0),
                        false => x.to_string(),
                    })
                    .collect();
                format!("v {}\n", v.join(" "))
            }
            None => format!("{l}\n"),
        })
        .collect();
    let tiny = dir.join("tiny.obj");
    std::fs::write(&tiny, scaled).unwrap();
    ok(facevo(&["rig", "template", s(&tiny)]));
    let rig = dir.join("tiny.rig.json");
    let loaded = facevo::rig::Rig::load(&rig).unwrap();
    let d = loaded.eyes[0].center - glam::Vec3::new(31.0, 20.0, 76.0) / 5000.0;
    assert!(d.length() < 0.5 / 5000.0, "{:?}", loaded.eyes[0].center);
    let summary = String::from_utf8(ok(facevo(&["rig", "check", s(&rig)])).stdout).unwrap();
    let eye = summary
        .lines()
        .find(|l| l.starts_with("eye eye_l"))
        .unwrap();
    assert!(
        eye.contains("centre (0.00620, 0.00400, 0.01520) radius 0.00240"),
        "{eye}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `obj` with every face given `v` lines of its own (a triangle soup, as an STL conversion
/// gives): the same shape, no shared vertices.
fn unwelded(obj: &str) -> String {
    let vs: Vec<&str> = obj.lines().filter(|l| l.starts_with("v ")).collect();
    let (mut corners, mut rest) = (String::new(), String::new());
    let mut n = 0;
    for l in obj.lines().filter(|l| !l.starts_with("v ")) {
        let Some(face) = l.strip_prefix("f ") else {
            rest += &format!("{l}\n");
            continue;
        };
        let mut f = String::from("f");
        for corner in face.split_whitespace() {
            let v: usize = corner.split('/').next().unwrap().parse().unwrap();
            corners += &format!("{}\n", vs[v - 1]);
            n += 1;
            f += &format!(" {n}");
        }
        rest += &format!("{f}\n");
    }
    corners + &rest
}

#[test]
fn an_unwelded_head_is_warned_about() {
    let dir = fresh_dir("rig-cli", "soup");
    let soup = dir.join("soup.obj");
    let text = std::fs::read_to_string(corpus_file("inputs", "one-group-head.obj")).unwrap();
    std::fs::write(&soup, unwelded(&text)).unwrap();
    let out = ok(facevo(&["rig", "template", s(&soup)]));
    let warning = "warning: 5928 of 5928 triangle sides lie on another triangle's side without \
                   sharing its vertices: the mesh is unwelded";
    assert!(stderr(&out).contains(warning), "{}", stderr(&out));
    let out = ok(facevo(&["rig", "check", s(&dir.join("soup.rig.json"))]));
    assert!(stderr(&out).contains(warning), "{}", stderr(&out));
    // The same head welded: no such warning.
    let welded = dir.join("welded.obj");
    std::fs::write(&welded, text).unwrap();
    let out = ok(facevo(&["rig", "template", s(&welded)]));
    assert!(!stderr(&out).contains("unwelded"), "{}", stderr(&out));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_rig_split_from_an_obj_edited_since_is_refused() {
    let dir = fresh_dir("rig-cli", "split-from");
    let obj = dir.join("head.obj");
    std::fs::copy(corpus_file("inputs", "one-group-head.obj"), &obj).unwrap();
    ok(facevo(&["rig", "template", s(&obj)]));
    let rig = dir.join("head.rig.json");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&rig).unwrap()).unwrap();
    assert_eq!(json["mesh"]["obj"], "head.eyes.obj");
    assert_eq!(json["mesh"]["split_from"]["obj"], "head.obj");
    ok(facevo(&["rig", "check", s(&rig)]));
    // The source is one of the rig's inputs: not to be written over (a drawing is named .png
    // or .svg, so an OBJ is refused by its name before the rig is even loaded).
    let before = std::fs::read(&obj).unwrap();
    let e = fails(&facevo(&["rig", "check", s(&rig), "-o", s(&obj)]));
    assert!(e.contains("must be a file named .svg"), "{e}");
    assert_eq!(std::fs::read(&obj).unwrap(), before);

    let text = std::fs::read_to_string(&obj).unwrap();
    let edited = text.replacen("v 0.0000 100.0000 0.0000", "v 0.0000 101.0000 0.0000", 1);
    assert_ne!(edited, text);
    std::fs::write(&obj, edited).unwrap();
    let e = fails(&facevo(&["rig", "check", s(&rig)]));
    let again = format!("facevo rig template {} -o {} --force", s(&obj), s(&rig));
    for needle in [
        "mesh.split_from.sha256",
        "changed since (SHA-256 now ",
        "do not reach head.eyes.obj",
        &again,
    ] {
        assert!(e.contains(needle), "{needle}: {e}");
    }
    let args: Vec<&str> = again.split(' ').skip(1).collect();
    ok(facevo(&args));
    ok(facevo(&["rig", "check", s(&rig)]));
    // A rig moved away from its source (or the source deleted) is not checked.
    std::fs::remove_file(&obj).unwrap();
    ok(facevo(&["rig", "check", s(&rig)]));
    std::fs::remove_dir_all(&dir).unwrap();
}

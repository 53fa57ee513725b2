//! `facevo export` on the default head: OBJ files per frame that `tobj` reads back (with the
//! rig's colours), and one glTF binary per individual.

mod common;
use common::cli::facevo;

#[test]
fn export_writes_one_obj_per_frame_with_the_rig_groups() {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("export_cli");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let pop = dir.join("pop.tsv");
    let out = facevo(&[
        "random",
        "-n",
        "2",
        "--seed",
        "4",
        "-o",
        pop.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let frames = dir.join("frames");
    let run = |extra: &[&str]| {
        let mut args = vec![
            "export",
            pop.to_str().unwrap(),
            "--id",
            "ind-002",
            "-o",
            frames.to_str().unwrap(),
            "--frame-cap",
            "2",
        ];
        args.extend_from_slice(extra);
        facevo(&args)
    };

    let out = run(&["--frame", "1"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let file = frames.join("ind-002_0001.obj");
    let (models, _) = tobj::load_obj(&file, &tobj::LoadOptions::default()).unwrap();
    let rig = facevo::rig::Rig::default_head();
    let names: Vec<&str> = models.iter().map(|m| m.name.as_str()).collect();
    let groups: Vec<&str> = rig.mesh.groups.iter().map(|g| g.name.as_str()).collect();
    assert_eq!(names, groups);
    let text = std::fs::read_to_string(&file).unwrap();
    let vertices = text.lines().filter(|l| l.starts_with("v ")).count();
    assert_eq!(vertices, rig.mesh.positions.len());
    // Colours: tobj reads `v x y z r g b` as sRGB, which is what the rig's colours encode to.
    let colours: Vec<f32> = models
        .iter()
        .flat_map(|m| m.mesh.vertex_color.clone())
        .collect();
    assert_eq!(colours.len(), 3 * vertices);
    // Written to six decimals.
    let first = rig.mesh.colors[0].map(facevo::frame::linear_to_srgb);
    for (read, want) in colours[0..3].iter().zip(first) {
        assert!(
            (read - want).abs() <= 5e-7,
            "{:?} / {first:?}",
            &colours[0..3]
        );
    }

    // A frame past the end is a usage error (exit 2), found before anything is written.
    let before = std::fs::read_dir(&frames).unwrap().count();
    let out = run(&["--frame", "999"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains(
            "--frame 999: ind-002: frame 999 does not exist: the animation has frames 0 to"
        ) && err.contains("(at --frame-cap 2)"),
        "{err}"
    );
    assert_eq!(std::fs::read_dir(&frames).unwrap().count(), before);

    let out = facevo(&["export", pop.to_str().unwrap(), "--id", "nobody", "-o", "x"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("\"nobody\""));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn export_glb_writes_one_file_per_individual() {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("export_glb_cli");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let pop = dir.join("pop.tsv");
    let p = pop.to_str().unwrap();
    assert!(facevo(&["random", "-n", "3", "--seed", "2", "-o", p])
        .status
        .success());
    let out = dir.join("glb");
    let o = out.to_str().unwrap();
    // `export POP --format glb -o DIR --frame-cap 2` and `more`.
    let export_glb = |dir: &str, more: &[&str]| {
        let args = [
            "export",
            p,
            "--format",
            "glb",
            "-o",
            dir,
            "--frame-cap",
            "2",
        ];
        facevo(&[&args[..], more].concat())
    };
    let r = export_glb(o, &["--fps", "30"]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    assert!(String::from_utf8_lossy(&r.stderr).contains("3 glTF file(s) for 3 individual(s)"));
    for id in ["ind-001", "ind-002", "ind-003"] {
        let bytes = std::fs::read(out.join(format!("{id}.glb"))).unwrap();
        let g = gltf::Gltf::from_slice(&bytes).unwrap();
        let a = g.document.animations().next().unwrap();
        let times = a.channels().next().unwrap().sampler().input();
        let last = times.max().unwrap()[0].as_f64().unwrap();
        // frame k at k / 30 s: the last time is (frames - 1) / 30.
        let frames = times.count() as f64;
        assert!((last - (frames - 1.0) / 30.0).abs() < 1e-6, "{id}: {last}");
    }
    // -q: the files, and nothing on stderr.
    let quiet = dir.join("quiet");
    let q = quiet.to_str().unwrap();
    let r = export_glb(q, &["-q"]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    assert!(
        r.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&r.stderr)
    );
    assert!(quiet.join("ind-003.glb").is_file());
    // --frame is an OBJ option; an unknown id is named.
    let r = facevo(&["export", p, "--format", "glb", "-o", o, "--frame", "1"]);
    assert!(!r.status.success());
    assert!(String::from_utf8_lossy(&r.stderr).contains("--frame applies to --format obj"));
    let r = facevo(&["export", p, "--format", "glb", "-o", o, "--id", "nobody"]);
    assert!(!r.status.success());
    assert!(String::from_utf8_lossy(&r.stderr).contains("\"nobody\""));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn export_replaces_its_own_files_but_not_others_without_force() {
    let dir = common::cli::fresh_dir("export", "foreign");
    let pop = dir.join("pop.tsv");
    let p = pop.to_str().unwrap();
    common::cli::ok(facevo(&["random", "-n", "2", "--seed", "2", "-o", p]));
    let out = dir.join("out");
    let o = out.to_str().unwrap();
    let export = |more: &[&str]| {
        facevo(&[&["export", p, "-o", o, "--frame-cap", "1", "-q"][..], more].concat())
    };
    for (format, mine) in [("obj", "ind-002_0001.obj"), ("glb", "ind-002.glb")] {
        // Twice: the second run replaces the first's files.
        common::cli::ok(export(&["--format", format]));
        common::cli::ok(export(&["--format", format]));
        let theirs = out.join(mine);
        let exported = std::fs::read(&theirs).unwrap();
        std::fs::write(&theirs, "a file of mine\n").unwrap();
        let others = common::cli::files(&out);
        let r = export(&["--format", format]);
        let e = common::cli::fails(&r);
        assert!(
            e.contains(mine) && e.contains("not a file facevo exported") && e.contains("--force"),
            "{e}"
        );
        assert_eq!(
            common::cli::files(&out),
            others,
            "{format}: nothing was written"
        );
        common::cli::ok(export(&["--format", format, "--force"]));
        assert_eq!(std::fs::read(&theirs).unwrap(), exported);
    }
}

//! `facevo export` on the default head: files per frame that `tobj` reads back.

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

    let out = run(&["--frame", "999"]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("frame 999 does not exist"), "{err}");

    let out = facevo(&["export", pop.to_str().unwrap(), "--id", "nobody", "-o", "x"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("\"nobody\""));
    std::fs::remove_dir_all(&dir).unwrap();
}

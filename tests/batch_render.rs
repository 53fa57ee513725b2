//! `facevo render` over population files, end to end on lavapipe: manifest, atomic
//! outputs under an injected failure, resume, shards, and input rejected before any output.

mod common;
use common::cli::{facevo, files, gpu_available};

use std::path::{Path, PathBuf};
use std::process::Output;

fn tmpdir(name: &str) -> PathBuf {
    common::cli::fresh_dir("batch", name)
}

const SMALL: [&str; 6] = ["--size", "48", "--frame-cap", "3", "--msaa", "1"];

fn render(pop: &Path, out: &Path, extra: &[&str]) -> Output {
    let mut args = vec![
        "render",
        pop.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "-q",
    ];
    args.extend(SMALL);
    args.extend(extra);
    facevo(&args)
}

fn population(dir: &Path, n: &str) -> PathBuf {
    let pop = dir.join("pop.tsv");
    let out = facevo(&[
        "random",
        "-n",
        n,
        "--seed",
        "11",
        "-o",
        pop.to_str().unwrap(),
    ]);
    assert!(out.status.success());
    pop
}

#[test]
fn render_ten_with_two_jobs_then_fail_resume_and_shard() {
    let dir = tmpdir("main");
    let pop = population(&dir, "10");
    let out = dir.join("out");

    // An injected failure: that individual fails, the batch goes on, nothing partial remains.
    // Three GPU workers here, one for the shards below: outputs must not depend on which
    // worker rendered them.
    let r = render(
        &pop,
        &out,
        &[
            "--jobs",
            "2",
            "--gpu-workers",
            "3",
            "--inject-failure",
            "ind-004",
        ],
    );
    if !gpu_available(&r) {
        return;
    }
    assert!(
        !r.status.success(),
        "a failed individual gives a non-zero exit"
    );
    assert!(String::from_utf8_lossy(&r.stderr).contains("ind-004"));
    let after_failure = files(&out);
    assert!(!after_failure.contains_key("ind-004.gif"));
    assert!(
        after_failure.keys().all(|k| !k.contains(".tmp")),
        "no temporary files left: {:?}",
        after_failure.keys()
    );
    assert_eq!(
        after_failure.keys().filter(|k| k.ends_with(".gif")).count(),
        9
    );

    // Resume: only the missing one is rendered.
    let r = render(&pop, &out, &["--jobs", "2", "--json"]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let s: serde_json::Value = serde_json::from_slice(&r.stdout).unwrap();
    assert_eq!(
        (s["rendered"].as_u64(), s["skipped"].as_u64()),
        (Some(1), Some(9))
    );

    // The manifest: every individual, its source line, outputs with real sizes.
    let m: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("manifest.json")).unwrap()).unwrap();
    let inds = m["individuals"].as_array().unwrap();
    assert_eq!(inds.len(), 10);
    assert_eq!(m["settings"]["width"], 48);
    for e in inds {
        let o = &e["outputs"][0];
        let path = out.join(o["path"].as_str().unwrap());
        assert_eq!(
            std::fs::metadata(&path).unwrap().len(),
            o["bytes"].as_u64().unwrap()
        );
        assert_eq!(o["frames"], e["frames"]);
        assert!(e["line"].as_u64().unwrap() >= 3);
        assert_eq!(e["hash"].as_str().unwrap().len(), 64);
    }

    // A deleted output is the only one re-rendered, byte for byte the same.
    let before = std::fs::read(out.join("ind-007.gif")).unwrap();
    std::fs::remove_file(out.join("ind-007.gif")).unwrap();
    let r = render(&pop, &out, &["--json"]);
    let s: serde_json::Value = serde_json::from_slice(&r.stdout).unwrap();
    assert_eq!(
        (s["rendered"].as_u64(), s["skipped"].as_u64()),
        (Some(1), Some(9))
    );
    assert_eq!(std::fs::read(out.join("ind-007.gif")).unwrap(), before);

    // Shards 1/2 + 2/2 into another folder equal the unsharded output, manifest included.
    let sharded = dir.join("sharded");
    for shard in ["1/2", "2/2"] {
        let r = render(&pop, &sharded, &["--shard", shard, "--gpu-workers", "1"]);
        assert!(r.status.success());
    }
    let r = facevo(&["manifest", "merge", sharded.to_str().unwrap()]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let mut a = files(&out);
    let mut b = files(&sharded);
    b.retain(|k, _| !k.starts_with("manifest.shard-"));
    assert_eq!(a.keys().collect::<Vec<_>>(), b.keys().collect::<Vec<_>>());
    a.retain(|k, v| b[k] != *v);
    assert!(a.is_empty(), "differ: {:?}", a.keys());
}

#[test]
fn bad_input_is_rejected_before_any_output() {
    let dir = tmpdir("bad");
    let pop = population(&dir, "3");
    let mut text = std::fs::read_to_string(&pop).unwrap();
    let line = text.lines().last().unwrap().to_string();
    text.push_str(&line.replacen("ind-003", "../x", 1));
    text.push('\n');
    text.push_str("ind-009\t0.5\t0.5\n");
    let bad = dir.join("bad.tsv");
    std::fs::write(&bad, text).unwrap();
    let out = dir.join("out");
    let r = render(&bad, &out, &[]);
    assert!(!r.status.success());
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(err.contains("bad id \"../x\""), "{err}");
    assert!(err.contains("line 7: expected 134 gene values"), "{err}");
    assert!(!out.exists(), "nothing written");
    assert!(!dir.join("x").exists());
}

#[test]
fn several_files_render_into_folders_and_png_exr_sequences() {
    let dir = tmpdir("multi");
    let runs = dir.join("runs");
    std::fs::create_dir_all(&runs).unwrap();
    for (name, seed) in [("gen-001", "1"), ("gen-002", "2")] {
        let p = runs.join(format!("{name}.tsv"));
        assert!(facevo(&[
            "random",
            "-n",
            "2",
            "--seed",
            seed,
            "-o",
            p.to_str().unwrap()
        ])
        .status
        .success());
    }
    let out = dir.join("out");
    let r = render(&runs, &out, &["--format", "gif,png,exr"]);
    if !gpu_available(&r) {
        return;
    }
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let f = files(&out);
    assert!(f.contains_key("gen-001/ind-001.gif") && f.contains_key("gen-002/ind-002.gif"));
    assert!(f.contains_key("gen-002/ind-001/frame_0000.png"));
    assert!(f.contains_key("gen-002/ind-001/frame_0000.exr"));
    let png = image::load_from_memory(&f["gen-001/ind-002/frame_0000.png"]).unwrap();
    assert_eq!((png.width(), png.height()), (48, 48));
}

#[test]
fn one_chromosome_from_genes_is_validated_like_a_population_line() {
    let dir = tmpdir("genes");
    let out = dir.join("out");
    let o = out.to_str().unwrap();
    let mut genes = vec!["0"; 134];
    genes[4] = "2";
    let bad = facevo(&["render", "--genes", &genes.join(","), "-o", o]);
    assert!(!bad.status.success());
    let err = String::from_utf8_lossy(&bad.stderr);
    assert!(
        err.contains("gene 5 (expr1.brow_l.x3) = 2: expected [-1, 1]"),
        "{err}"
    );
    assert!(!out.exists());
    genes[4] = "0.5";
    let joined = genes.join(",");
    let mut args = vec!["render", "--genes", &joined, "--id", "mine", "-o", o, "-q"];
    args.extend(SMALL);
    let r = facevo(&args);
    if !gpu_available(&r) {
        return;
    }
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    assert!(out.join("mine.gif").exists());
}

/// `--lod` is a render setting: recorded in the manifest, so a rerun at another level renders
/// again instead of mixing meshes; a bad value names what is expected.
#[test]
fn the_level_of_detail_is_recorded_and_never_mixed_on_resume() {
    let dir = tmpdir("lod");
    let pop = population(&dir, "2");
    let out = dir.join("out");
    let bad = render(&pop, &out, &["--lod", "12"]);
    assert_eq!(bad.status.code(), Some(2));
    let err = String::from_utf8_lossy(&bad.stderr);
    assert!(
        err.contains("--lod") && err.contains("at least 500"),
        "{err}"
    );
    assert!(!out.exists(), "nothing written for a bad option");

    let r = render(&pop, &out, &["--lod", "full", "--json"]);
    if !gpu_available(&r) {
        return;
    }
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let manifest = || -> serde_json::Value {
        serde_json::from_slice(&std::fs::read(out.join("manifest.json")).unwrap()).unwrap()
    };
    assert_eq!(manifest()["settings"]["lod"], "full");
    let full = std::fs::read(out.join("ind-002.gif")).unwrap();

    let rerun = |lod: &str| -> serde_json::Value {
        let r = render(&pop, &out, &["--lod", lod, "--json"]);
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
        serde_json::from_slice(&r.stdout).unwrap()
    };
    let counts = |s: &serde_json::Value| (s["rendered"].as_u64(), s["skipped"].as_u64());
    assert_eq!(
        counts(&rerun("full")),
        (Some(0), Some(2)),
        "the same LOD resumes"
    );
    // Another level is other settings: everything is rendered again, nothing reused.
    assert_eq!(counts(&rerun("3000")), (Some(2), Some(0)));
    assert_eq!(manifest()["settings"]["lod"], "3000");
    let coarse = std::fs::read(out.join("ind-002.gif")).unwrap();
    assert_ne!(coarse, full, "a coarser head");
    // `preview`: the pixel rule with a third of auto's triangles, recorded by name.
    assert_eq!(counts(&rerun("preview")), (Some(2), Some(0)));
    assert_eq!(manifest()["settings"]["lod"], "preview");
    let preview = std::fs::read(out.join("ind-002.gif")).unwrap();
    assert!(preview != full && preview != coarse, "its own mesh");
}

#[test]
fn the_largest_size_renders_in_batches_that_fit_the_adapters_buffers() {
    // 4096² (the largest `--size`): eight frames of it are twice lavapipe's 256 MiB buffer
    // limit, so a batch takes fewer; it used to panic in wgpu's validation.
    let dir = tmpdir("largest");
    let pop = population(&dir, "1");
    let out = dir.join("out");
    let args = [
        "render",
        pop.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "-q",
    ];
    let big = [
        "--size",
        "4096",
        "--frame-cap",
        "1",
        "--msaa",
        "1",
        "--json",
    ];
    let o = facevo(&[&args[..], &big].concat());
    if !gpu_available(&o) {
        return;
    }
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["rendered"], 1, "{v}");
    assert_eq!(v["failed"], serde_json::json!([]), "{v}");
    let gif = std::fs::read(out.join("ind-001.gif")).unwrap();
    assert_eq!(&gif[6..10], &[0, 16, 0, 16], "a 4096 × 4096 GIF screen");
    let m: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("manifest.json")).unwrap()).unwrap();
    assert!(m["individuals"][0]["frames"].as_u64().unwrap() > 1, "{m}");
}

/// Linear R, G, B, A of every pixel of an EXR frame.
fn exr_rgba(path: &Path) -> Vec<[f32; 4]> {
    use exr::prelude::*;
    let image = read()
        .no_deep_data()
        .largest_resolution_level()
        .all_channels()
        .first_valid_layer()
        .all_attributes()
        .from_file(path)
        .unwrap();
    let channels = &image.layer_data.channel_data.list;
    let find = |name: &str| {
        let c = channels.iter().find(|c| c.name == *name).unwrap();
        (0..c.sample_data.len())
            .map(|i| c.sample_data.value_by_flat_index(i).to_f32())
            .collect::<Vec<_>>()
    };
    let [r, g, b, a] = ["R", "G", "B", "A"].map(find);
    (0..a.len()).map(|i| [r[i], g[i], b[i], a[i]]).collect()
}

#[test]
fn frames_over_a_transparent_background_hold_no_trace_of_its_colour() {
    // Anti-aliased outline pixels (MSAA 4) over two transparent backgrounds that differ only
    // in their invisible colour: the PNG and EXR frames must agree (a compositor sees no black
    // or white fringe), the EXR holding the head's colour × coverage.
    let dir = tmpdir("exr-transparent");
    let pop = population(&dir, "1");
    let frame = |background: &str| {
        let out = dir.join(background.trim_start_matches('#'));
        let r = facevo(&[
            "render",
            pop.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "-q",
            "--size",
            "48",
            "--frame-cap",
            "1",
            "--format",
            "png,exr,gif",
            "--background",
            background,
        ]);
        (r, out.join("ind-001/frame_0001.exr"))
    };
    let png = |exr: &std::path::Path| {
        image::open(exr.with_extension("png"))
            .unwrap()
            .to_rgba8()
            .into_raw()
    };
    let (r, black) = frame("#00000000");
    if !gpu_available(&r) {
        return;
    }
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let (r, white) = frame("#ffffff00");
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    // GIF has no alpha: it shows the background's colour where the frames are transparent.
    for (exr, colour) in [(&black, [0u8, 0, 0]), (&white, [255, 255, 255])] {
        let gif = exr.parent().unwrap().with_extension("gif");
        let decoded = facevo::encode::decode_gif(&std::fs::read(&gif).unwrap()).unwrap();
        let corner = decoded.frames[0].pixel(0, 0);
        assert_eq!(corner[..3], colour, "{}", gif.display());
    }
    let (black_png, white_png) = (png(&black), png(&white));
    let (black, white) = (&exr_rgba(&black), &exr_rgba(&white));
    let edges: Vec<usize> = (0..black.len())
        .filter(|&i| black[i][3] > 0.05 && black[i][3] < 0.95)
        .collect();
    assert!(edges.len() > 20, "{} outline pixels", edges.len());
    let worst = edges
        .iter()
        .flat_map(|&i| (0..3).map(move |k| (black[i][k] - white[i][k]).abs()))
        .fold(0.0f32, f32::max);
    // 8-bit frames: the two renders agree to their quantisation (it was up to 0.25).
    assert!(
        worst < 0.012,
        "outline colour differs by {worst} between backgrounds"
    );
    // The PNG's straight colours: the same to 8-bit rounding (in linear light: dividing by
    // alpha magnifies a bright pixel's rounding, which shows most in dark colours), where
    // they differed by up to the whole range, black against white.
    let linear = facevo::frame::srgb8_to_linear;
    for &i in edges.iter().filter(|&&i| black[i][3] >= 0.5) {
        for k in 0..3 {
            let (b, w) = (black_png[4 * i + k], white_png[4 * i + k]);
            let d = (linear(b) - linear(w)).abs();
            assert!(
                d < 0.02,
                "pixel {i} channel {k}: {b} against {w} (linear {d})"
            );
        }
    }
    for &i in &edges {
        let [r, g, b, a] = black[i];
        assert!(
            [r, g, b].iter().all(|&c| (0.0..=a).contains(&c)),
            "pixel {i}: {:?} not premultiplied",
            black[i]
        );
    }
}

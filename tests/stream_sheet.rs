//! `facevo stream` and `facevo sheet`: frames for other programs, contact sheets.

mod common;
use common::cli::{facevo, gpu_available};

use std::path::{Path, PathBuf};

fn population(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("facevo-stream-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let pop = dir.join("pop.tsv");
    assert!(facevo(&[
        "random",
        "-n",
        "3",
        "--seed",
        "5",
        "-o",
        pop.to_str().unwrap()
    ])
    .status
    .success());
    pop
}

#[test]
fn stream_rgba_and_y4m_have_the_documented_sizes() {
    let pop = population("s");
    let p = pop.to_str().unwrap();
    let common = ["--id", "ind-002", "--size", "40x32", "--frame-cap", "2"];
    let mut args = vec!["stream", p, "--format", "rgba"];
    args.extend(common);
    let raw = facevo(&args);
    if !gpu_available(&raw) {
        return;
    }
    assert!(raw.status.success());
    let err = String::from_utf8_lossy(&raw.stderr);
    let header = err
        .lines()
        .find(|l| l.starts_with("facevo-stream:"))
        .unwrap();
    let n: usize = header.split(' ').nth(3).unwrap().parse().unwrap();
    assert_eq!(raw.stdout.len(), n * 40 * 32 * 4);
    let mut args = vec!["stream", p, "--format", "y4m"];
    args.extend(common);
    let y4m = facevo(&args);
    let head = b"YUV4MPEG2 W40 H32 F20:1 Ip A1:1 C444 XCOLORRANGE=LIMITED\n";
    assert!(y4m.stdout.starts_with(head));
    assert_eq!(y4m.stdout.len(), head.len() + n * (6 + 3 * 40 * 32));
    let missing = facevo(&["stream", p, "--id", "nope"]);
    let e = String::from_utf8_lossy(&missing.stderr);
    assert_eq!(missing.status.code(), Some(2), "a bad --id value: {e}");
    assert!(
        e.contains("--id \"nope\"") && e.contains("no such individual"),
        "{e}"
    );
}

#[test]
fn sheet_is_one_gif_with_a_cell_per_individual() {
    let pop = population("sheet");
    let out = pop.with_file_name("sheet.gif");
    let r = facevo(&[
        "sheet",
        pop.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--columns",
        "2",
        "--size",
        "32",
        "--frame-cap",
        "2",
    ]);
    if !gpu_available(&r) {
        return;
    }
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    // Progress on stderr, one line per individual (stderr is no terminal here).
    let progress = String::from_utf8_lossy(&r.stderr);
    assert!(
        progress.contains("[1/3]") && progress.contains("[3/3]"),
        "{progress}"
    );
    let mut decoder = gif::DecodeOptions::new();
    decoder.set_color_output(gif::ColorOutput::RGBA);
    let mut d = decoder
        .read_info(std::fs::File::open(&out).unwrap())
        .unwrap();
    // 3 cells in 2 columns: 2 rows of (32 + label strip).
    assert_eq!(d.width(), 64);
    assert_eq!(d.height() as u32, 2 * (32 + facevo::batch::LABEL_HEIGHT));
    let mut frames = 0;
    while d.read_next_frame().unwrap().is_some() {
        frames += 1;
    }
    assert!(frames >= 1);
    // -q: no progress and no summary.
    let quiet = facevo(&[
        "sheet",
        pop.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--size",
        "32",
        "--frame-cap",
        "2",
        "-q",
    ]);
    assert!(quiet.status.success());
    assert!(
        quiet.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&quiet.stderr)
    );
}

#[test]
fn a_stream_that_cannot_be_written_says_where_it_was_going() {
    let pop = population("full");
    let p = pop.to_str().unwrap();
    let stream = [
        "stream",
        p,
        "--id",
        "ind-001",
        "--size",
        "16",
        "--frame-cap",
        "1",
    ];
    // Frames (`stream`, which needs a renderer) and text (`inspect`, with and without --json).
    for (args, expected) in [
        (
            [&stream[..], &["--format", "rgba"]].concat(),
            "to standard output",
        ),
        (
            [&stream[..], &["--format", "y4m"]].concat(),
            "to standard output",
        ),
        (vec!["inspect", p], "cannot write standard output"),
        (vec!["inspect", p, "--json"], "cannot write standard output"),
    ] {
        let full = std::fs::OpenOptions::new()
            .write(true)
            .open("/dev/full")
            .expect("/dev/full");
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_facevo"))
            .args(&args)
            .stdout(full)
            .output()
            .expect("run facevo");
        if !gpu_available(&out) {
            return;
        }
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {err}");
        assert!(
            err.contains(expected) && err.contains("No space left on device"),
            "{args:?}: {err}"
        );
    }
}

/// A sheet's `-o` that cannot be written (no such folder, a folder in its place) is named
/// before anything renders: it rendered every individual first and failed at the end.
#[test]
fn a_sheet_that_cannot_be_written_is_refused_before_rendering() {
    let pop = population("sheet-target");
    let dir = pop.parent().unwrap();
    let missing = dir.join("no-such-folder").join("sheet.gif");
    let slash = format!("{}/", dir.join("new-folder").display());
    let png = dir.join("sheet.png");
    for (target, expected, code) in [
        (missing.as_path(), "the folder", 1),
        (dir, "is a directory, expected a file", 1),
        (Path::new(&slash), "a name ending in / is a folder", 1),
        (png.as_path(), "a contact sheet is a GIF; name it .gif", 2),
    ] {
        let out = facevo(&[
            "sheet",
            pop.to_str().unwrap(),
            "-o",
            target.to_str().unwrap(),
            "--size",
            "16",
        ]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(code), "{err}");
        assert!(err.contains(expected), "{err}");
        assert!(!err.contains("[1/3]"), "rendered before failing: {err}");
    }
    assert!(!dir.join("no-such-folder").exists());
    assert!(!dir.join("new-folder").exists() && !png.exists());
    // A sheet beyond a GIF's 65535 pixels a side: refused from its layout, before rendering.
    let tall = dir.join("tall.gif");
    let sixteen = dir.join("pop16.tsv");
    assert!(
        facevo(&["random", "-n", "16", "-o", sixteen.to_str().unwrap()])
            .status
            .success()
    );
    let out = facevo(&[
        "sheet",
        sixteen.to_str().unwrap(),
        "-o",
        tall.to_str().unwrap(),
        "--size",
        "16x4096",
        "--columns",
        "1",
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("16x65728 sheet") && err.contains("--columns") && err.contains("--size"),
        "{err}"
    );
    assert!(!err.contains("[1/16]"), "rendered before failing: {err}");
    assert!(!tall.exists());
}

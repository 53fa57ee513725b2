//! Hostile and malformed inputs (the corpus in tests/corpus/inputs/, plus generated extremes):
//! each gets a clear error naming the file, line, field and value, or is read correctly — never
//! a panic, a silent misreading or a partial write. No GPU needed.

mod common;
use common::cli::{facevo, fresh_dir};

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

fn corpus(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/corpus/inputs")
        .join(name)
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn stdout(out: &Output) -> String {
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn ok(out: Output) -> Output {
    assert!(out.status.success(), "{}", stderr(&out));
    out
}

/// The command failed with a message (exit 1 or 2) and did not panic.
fn fails(out: &Output) -> String {
    let e = stderr(out);
    assert!(!out.status.success(), "expected a failure: {e}");
    assert!(
        !e.contains("panicked") && !e.contains("RUST_BACKTRACE"),
        "a panic: {e}"
    );
    e
}

/// Runs facevo, killing it after `limit` (a quadratic parser took minutes).
fn facevo_within(args: &[&str], limit: Duration) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_facevo"))
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > limit {
            child.kill().unwrap();
            panic!("facevo {args:?} took longer than {limit:?}");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.wait_with_output().unwrap()
}

// ---- population files -------------------------------------------------------------------

#[test]
fn a_byte_order_mark_does_not_change_what_a_file_means() {
    let out = ok(facevo(&["inspect", s(&corpus("bom.tsv")), "--json"]));
    let text = stdout(&out);
    assert!(text.contains("\"id\":\"a\""), "{text}");
    assert!(!text.contains("feff"), "{text}");
    let out = ok(facevo(&["inspect", s(&corpus("bom.jsonl")), "--json"]));
    assert!(stdout(&out).contains("\"id\":\"a\""));
}

#[test]
fn a_json_key_given_twice_is_an_error_naming_the_key_and_line() {
    for (file, key) in [
        ("duplicate-id.jsonl", "\"id\""),
        ("duplicate-genes.jsonl", "\"genes\""),
    ] {
        let e = fails(&facevo(&["inspect", s(&corpus(file))]));
        assert!(
            e.contains("line 1") && e.contains(&format!("duplicate key {key}")),
            "{file}: {e}"
        );
    }
}

#[test]
fn a_huge_line_is_refused_quickly_with_its_length() {
    let dir = fresh_dir("hostile", "long-line");
    let pop = dir.join("long.tsv");
    // 4 MB on one line: 2 million fields.
    std::fs::write(&pop, "0\t".repeat(2_000_000)).unwrap();
    let out = facevo_within(&["inspect", s(&pop)], Duration::from_secs(30));
    let e = fails(&out);
    assert!(
        e.contains("long.tsv:line 1") && e.contains("expected at most 65536 bytes"),
        "{e}"
    );
    // Just below the cap (32 000 fields) the field count is reported, also quickly.
    std::fs::write(&pop, "0,".repeat(32_000)).unwrap();
    let out = facevo_within(&["inspect", s(&pop)], Duration::from_secs(10));
    assert!(fails(&out).contains("found 32000 fields"));
}

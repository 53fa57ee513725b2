//! Running the `facevo` binary from integration tests.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Runs `facevo ARGS…` and captures its output.
pub fn facevo(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_facevo"))
        .args(args)
        .output()
        .expect("run facevo")
}

/// A new, empty directory for one test: `$TMPDIR/facevo-PREFIX-NAME-PID`.
pub fn fresh_dir(prefix: &str, name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("facevo-{prefix}-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Whether a rendering command found a Vulkan adapter. Without one the test fails under
/// `CI=true` (naming the package to install) and otherwise skips loudly.
pub fn gpu_available(out: &Output) -> bool {
    let err = String::from_utf8_lossy(&out.stderr);
    if err.contains("no Vulkan adapter") {
        assert!(
            !std::env::var("CI").is_ok_and(|v| v == "true"),
            "CI=true and no Vulkan adapter: install mesa-vulkan-drivers: {err}"
        );
        eprintln!("!!!!!!!! SKIPPED GPU TEST: no Vulkan adapter (install mesa-vulkan-drivers)");
        return false;
    }
    true
}

/// A file of the hostile-input corpus: `tests/corpus/AREA/NAME`.
pub fn corpus_file(area: &str, name: &str) -> PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/corpus")
        .join(area)
        .join(name)
}

/// A path as a command-line argument.
pub fn arg(p: &std::path::Path) -> &str {
    p.to_str().expect("test paths are UTF-8")
}

pub fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// `out`, after asserting the command succeeded (its stderr as the message otherwise).
pub fn ok(out: Output) -> Output {
    assert!(out.status.success(), "{}", stderr(&out));
    out
}

/// The smallest session or study worth creating in a test: 3 individuals, 32² frames, one
/// frame per process.
pub const TINY_SESSION: [&str; 6] = ["-N", "3", "--size", "32", "--frame-cap", "1"];

/// All files under `dir` (relative path → bytes), manifests and temporaries included.
pub fn files(dir: &Path) -> std::collections::BTreeMap<String, Vec<u8>> {
    let mut out = std::collections::BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                let rel = p.strip_prefix(dir).unwrap().display().to_string();
                out.insert(rel, std::fs::read(&p).unwrap());
            }
        }
    }
    out
}

/// The command failed with a message (exit 1 or 2) and did not panic.
pub fn fails(out: &Output) -> String {
    let e = stderr(out);
    assert!(!out.status.success(), "expected a failure: {e}");
    assert!(
        !e.contains("panicked") && !e.contains("RUST_BACKTRACE"),
        "a panic: {e}"
    );
    e
}

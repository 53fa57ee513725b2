//! Hostile write targets and interrupted runs: what facevo writes, where, and what it never
//! overwrites or deletes. The static inputs are files in `tests/corpus/writes/` (see its
//! README); device nodes, FIFOs and symlinks are made at test time in a fresh directory.

#![cfg(unix)]

mod common;
use common::cli::{
    arg as s, corpus_file, facevo, fails, files, fresh_dir, gpu_available, ok, stderr, TINY_SESSION,
};

use std::os::unix::fs::FileTypeExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

const SMALL: [&str; 6] = ["--size", "48", "--frame-cap", "3", "--msaa", "1"];

fn corpus(name: &str) -> PathBuf {
    corpus_file("writes", name)
}

fn render(inputs: &[&Path], out: &Path, extra: &[&str]) -> Output {
    let mut args = vec!["render"];
    args.extend(inputs.iter().map(|p| s(p)));
    args.extend(["-o", s(out), "-q"]);
    args.extend(SMALL);
    args.extend(extra);
    facevo(&args)
}

fn mknod(path: &Path, major: u32, minor: u32) {
    let st = Command::new("mknod")
        .args([s(path), "c", &major.to_string(), &minor.to_string()])
        .status()
        .unwrap();
    assert!(st.success(), "mknod {}", path.display());
}

fn is_char_device(path: &Path) -> bool {
    std::fs::symlink_metadata(path).is_ok_and(|m| m.file_type().is_char_device())
}

/// A population of `n` random individuals whose ids start with `prefix` (`a-001` …).
fn population(dir: &Path, name: &str, n: usize, seed: &str, prefix: &str) -> PathBuf {
    let out = ok(facevo(&["random", "-n", &n.to_string(), "--seed", seed]));
    let text = String::from_utf8(out.stdout)
        .unwrap()
        .replace("\nind-", &format!("\n{prefix}-"));
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

fn manifest(dir: &Path) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(dir.join("manifest.json")).unwrap()).unwrap()
}

fn names(m: &serde_json::Value) -> Vec<String> {
    m["individuals"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["name"].as_str().unwrap().to_string())
        .collect()
}

fn summary(o: &Output) -> (u64, u64) {
    let v: serde_json::Value = serde_json::from_slice(&o.stdout)
        .unwrap_or_else(|e| panic!("{e}: {}", String::from_utf8_lossy(&o.stdout)));
    (
        v["rendered"].as_u64().unwrap(),
        v["skipped"].as_u64().unwrap(),
    )
}

// ---- item 1: -o writes to devices, FIFOs and through symlinks; replaces regular files only ----

#[test]
fn output_to_a_character_device_writes_through_it() {
    let dir = fresh_dir("writes", "chardev");
    let null = dir.join("null");
    mknod(&null, 1, 3);
    ok(facevo(&["random", "-n", "2", "-o", s(&null)]));
    assert!(is_char_device(&null), "the device node was replaced");
    ok(facevo(&["users", "--count", "2", "-o", s(&null)]));
    assert!(is_char_device(&null), "users replaced the device node");

    // /dev/full: the write fails, and the error names the path.
    let full = dir.join("full");
    mknod(&full, 1, 7);
    let o = facevo(&["random", "-n", "50", "-o", s(&full)]);
    assert!(!o.status.success(), "writing to a full device must fail");
    let e = stderr(&o);
    assert!(e.contains(s(&full)), "{e}");
    assert!(e.contains("No space left"), "{e}");
    assert!(is_char_device(&full), "the device node was replaced");
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 2, "no leftovers");
}

#[test]
fn output_to_a_fifo_writes_through_it() {
    let dir = fresh_dir("writes", "fifo");
    let fifo = dir.join("pipe");
    assert!(Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap()
        .success());
    let reader = Command::new("cat")
        .arg(&fifo)
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    let o = facevo(&["random", "-n", "2", "--seed", "5", "-o", s(&fifo)]);
    let replaced = !std::fs::symlink_metadata(&fifo)
        .unwrap()
        .file_type()
        .is_fifo();
    if replaced {
        // The reader waits on the old FIFO forever: end it before failing.
        let mut reader = reader;
        let _ = reader.kill();
        let _ = reader.wait();
        panic!("the FIFO was replaced by a regular file");
    }
    ok(o);
    let got = reader.wait_with_output().unwrap().stdout;
    let expected = ok(facevo(&["random", "-n", "2", "--seed", "5"])).stdout;
    assert_eq!(got, expected);
}

#[test]
fn output_through_a_symlink_follows_it() {
    let dir = fresh_dir("writes", "symlink");
    // A link to standard output: the data arrives on stdout and the link stays.
    let link = dir.join("to-stdout");
    std::os::unix::fs::symlink("/dev/stdout", &link).unwrap();
    let o = ok(facevo(&[
        "random",
        "-n",
        "2",
        "--seed",
        "5",
        "-o",
        s(&link),
    ]));
    let expected = ok(facevo(&["random", "-n", "2", "--seed", "5"])).stdout;
    assert!(std::fs::symlink_metadata(&link)
        .unwrap()
        .file_type()
        .is_symlink());
    assert_eq!(o.stdout, expected, "the data went to the link's target");

    // A link to a regular file: the file gets the data (atomically), the link stays a link.
    let real = dir.join("real.tsv");
    std::fs::write(&real, "old").unwrap();
    let link = dir.join("link.tsv");
    std::os::unix::fs::symlink(&real, &link).unwrap();
    ok(facevo(&[
        "random",
        "-n",
        "2",
        "--seed",
        "5",
        "-o",
        s(&link),
    ]));
    assert!(std::fs::symlink_metadata(&link)
        .unwrap()
        .file_type()
        .is_symlink());
    assert_eq!(std::fs::read(&real).unwrap(), expected);

    // A dangling link is refused, naming it.
    let dangling = dir.join("dangling.tsv");
    std::os::unix::fs::symlink(dir.join("missing/nowhere.tsv"), &dangling).unwrap();
    let o = facevo(&["random", "-n", "2", "-o", s(&dangling)]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains(s(&dangling)), "{}", stderr(&o));

    // A directory is refused, naming it.
    let o = facevo(&["random", "-n", "2", "-o", s(&dir)]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("is a directory"), "{}", stderr(&o));
}

#[test]
fn render_refuses_outputs_that_are_symlinks_or_devices_before_rendering() {
    let dir = fresh_dir("writes", "render-links");
    let pop = population(&dir, "pop.tsv", 2, "3", "ind");
    let out = dir.join("out");
    std::fs::create_dir_all(&out).unwrap();
    let precious = dir.join("precious.txt");
    std::fs::write(&precious, "mine").unwrap();
    std::os::unix::fs::symlink(&precious, out.join("ind-001.gif")).unwrap();
    let o = render(&[&pop], &out, &[]);
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(
        e.contains("ind-001.gif") && e.contains("symbolic link"),
        "{e}"
    );
    assert_eq!(std::fs::read_to_string(&precious).unwrap(), "mine");
    assert!(!out.join("ind-002.gif").exists(), "nothing rendered");
    // With several inputs, a symlink where an input's output folder goes is not followed.
    let runs = dir.join("runs");
    std::fs::create_dir_all(&runs).unwrap();
    population(&runs, "p1.tsv", 1, "3", "ind");
    population(&runs, "p2.tsv", 1, "4", "ind");
    let elsewhere = dir.join("elsewhere");
    std::fs::create_dir_all(&elsewhere).unwrap();
    let out2 = dir.join("out2");
    std::fs::create_dir_all(&out2).unwrap();
    std::os::unix::fs::symlink(&elsewhere, out2.join("p1")).unwrap();
    let o = render(&[&runs], &out2, &[]);
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains("out2/p1 is a symbolic link"),
        "{}",
        stderr(&o)
    );
    assert_eq!(std::fs::read_dir(&elsewhere).unwrap().count(), 0);

    std::fs::remove_file(out.join("ind-001.gif")).unwrap();
    mknod(&out.join("manifest.json"), 1, 3);
    let o = render(&[&pop], &out, &[]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("manifest.json"), "{}", stderr(&o));
    assert!(is_char_device(&out.join("manifest.json")));
}

// ---- item 2: rig template never replaces a rig without --force, never writes over its input ----

#[test]
fn rig_template_refuses_to_overwrite_without_force_and_never_over_its_input() {
    let dir = fresh_dir("writes", "template");
    let obj = dir.join("head.obj");
    std::fs::write(&obj, facevo::rig::DEFAULT_OBJ).unwrap();
    let rig = dir.join("head.rig.json");
    let hand = std::fs::read(corpus("hand-tuned.rig.json")).unwrap();
    std::fs::write(&rig, &hand).unwrap();

    let o = facevo(&["rig", "template", s(&obj)]);
    assert!(!o.status.success(), "replaced an existing rig");
    let e = stderr(&o);
    assert!(e.contains(s(&rig)) && e.contains("--force"), "{e}");
    assert_eq!(std::fs::read(&rig).unwrap(), hand);

    for force in [false, true] {
        let mut args = vec!["rig", "template", s(&obj), "-o", s(&obj)];
        if force {
            args.push("--force");
        }
        let o = facevo(&args);
        assert!(!o.status.success(), "wrote over the input mesh");
        assert!(stderr(&o).contains("input"), "{}", stderr(&o));
        assert_eq!(std::fs::read(&obj).unwrap(), facevo::rig::DEFAULT_OBJ);
    }
    // The same file under another name (a symlink to the input) is the input too.
    let alias = dir.join("alias.rig.json");
    std::os::unix::fs::symlink(&obj, &alias).unwrap();
    let o = facevo(&["rig", "template", s(&obj), "-o", s(&alias), "--force"]);
    assert!(!o.status.success(), "wrote over the input through a link");
    assert_eq!(std::fs::read(&obj).unwrap(), facevo::rig::DEFAULT_OBJ);

    // Nor does sheet write its GIF over the population it reads.
    let pop = population(&dir, "pop.tsv", 2, "1", "ind");
    let before = std::fs::read(&pop).unwrap();
    let o = facevo(&["sheet", s(&pop), "-o", s(&pop), "--size", "32"]);
    assert!(!o.status.success(), "sheet wrote over its input");
    assert!(stderr(&o).contains("input"), "{}", stderr(&o));
    assert_eq!(std::fs::read(&pop).unwrap(), before);

    ok(facevo(&["rig", "template", s(&obj), "--force"]));
    assert_ne!(std::fs::read(&rig).unwrap(), hand);
    ok(facevo(&["rig", "check", s(&rig)]));
}

#[test]
fn rig_template_never_writes_the_rig_over_the_eyeballs_it_splits_out() {
    // Eyeballs under other names: the template splits them into STEM.eyes.obj beside the rig.
    let dir = fresh_dir("writes", "template-eyes");
    let obj = dir.join("h.obj");
    let renamed = String::from_utf8_lossy(facevo::rig::DEFAULT_OBJ)
        .replace("\no eye_l", "\no ball1")
        .replace("\no eye_r", "\no ball2");
    std::fs::write(&obj, &renamed).unwrap();
    let eyes = dir.join("h.eyes.obj");
    let e = fails(&facevo(&["rig", "template", s(&obj), "-o", s(&eyes)]));
    assert!(e.contains("eyeballs") && e.contains("-o"), "{e}");
    assert!(!eyes.exists(), "nothing is written");
    let rig = dir.join("h.rig.json");
    ok(facevo(&["rig", "template", s(&obj), "-o", s(&rig)]));
    assert!(std::fs::read_to_string(&eyes).unwrap().contains("o eye_l"));
    ok(facevo(&["rig", "check", s(&rig)]));
}

// ---- item 12: output-name collisions are found in the plan, before anything renders ----

#[test]
fn output_name_collisions_are_refused_before_rendering() {
    let dir = fresh_dir("writes", "collisions");
    let cases: [(Vec<PathBuf>, &str, &str); 3] = [
        (vec![corpus("id-manifest.json.tsv")], "png", "manifest.json"),
        (vec![corpus("stems")], "gif", "manifest.json"),
        (vec![corpus("a-and-a.gif.tsv")], "gif,png", "a.gif"),
    ];
    for (i, (inputs, format, needle)) in cases.iter().enumerate() {
        let out = dir.join(format!("out-{i}"));
        let refs: Vec<&Path> = inputs.iter().map(PathBuf::as_path).collect();
        let o = render(&refs, &out, &["--format", format]);
        assert!(!o.status.success(), "case {i} rendered");
        let e = stderr(&o);
        assert!(e.contains(needle), "case {i}: {e}");
        assert!(
            e.contains("collide") || e.contains("reserved"),
            "case {i}: {e}"
        );
        assert!(!out.exists(), "case {i}: something was written");
    }
    // Without the colliding format the same inputs are fine (no GPU needed to know that the
    // plan passed: the run gets past planning).
    let out = dir.join("fine");
    let o = render(&[&corpus("a-and-a.gif.tsv")], &out, &["--format", "gif"]);
    if gpu_available(&o) {
        ok(o);
        assert!(out.join("a.gif").exists() && out.join("a.gif.gif").exists());
    }
}

// ---- item 15: manifest merge needs every shard of one count and one settings ----

fn merge_copy(case: &str, extra: &[&str]) -> (PathBuf, Output) {
    let dir = fresh_dir("writes", &format!("merge-{case}"));
    for e in std::fs::read_dir(corpus("merge").join(case)).unwrap() {
        let p = e.unwrap().path();
        std::fs::copy(&p, dir.join(p.file_name().unwrap())).unwrap();
    }
    let mut args = vec!["manifest", "merge", s(&dir)];
    args.extend(extra);
    let o = facevo(&args);
    (dir, o)
}

#[test]
fn manifest_merge_refuses_partial_and_mixed_shard_sets() {
    let (dir, o) = merge_copy("partial", &[]);
    assert!(!o.status.success(), "merged 1 of 2 shards");
    let e = stderr(&o);
    assert!(e.contains("2/2") && e.contains("missing"), "{e}");
    assert!(e.contains("--allow-partial"), "{e}");
    assert!(!dir.join("manifest.json").exists());

    let (dir, o) = merge_copy("partial", &["--allow-partial"]);
    ok(o.clone());
    assert!(stderr(&o).contains("2/2"), "lists what is missing");
    let m = manifest(&dir);
    assert_eq!(names(&m), ["ind-001", "ind-003"]);

    for extra in [&[][..], &["--allow-partial"][..]] {
        let (dir, o) = merge_copy("mixed", extra);
        assert!(!o.status.success(), "merged shards of 2 with shards of 3");
        let e = stderr(&o);
        assert!(
            e.contains("manifest.shard-1-of-2.json") && e.contains("manifest.shard-2-of-3.json"),
            "{e}"
        );
        assert!(!dir.join("manifest.json").exists());
    }

    let (dir, o) = merge_copy("mixed-settings", &["--allow-partial"]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("settings"), "{}", stderr(&o));
    assert!(!dir.join("manifest.json").exists());

    // A complete set (written by an older facevo, manifest version 1) merges.
    let (dir, o) = merge_copy("complete", &[]);
    ok(o);
    let m = manifest(&dir);
    assert_eq!(names(&m), ["ind-001", "ind-002", "ind-003"]);
    assert_eq!(m["facevo_manifest"], facevo::batch::MANIFEST_VERSION);
}

// ---- item 16: an unwritable output directory is found before rendering, by name ----

#[test]
fn unwritable_output_directory_is_refused_before_rendering() {
    let dir = fresh_dir("writes", "readonly");
    let pop = population(&dir, "pop.tsv", 3, "2", "ind");
    // A path below a regular file can never be created, not even by root; /proc does not
    // take new files from anyone.
    let file = dir.join("a-file");
    std::fs::write(&file, "x").unwrap();
    for out in [file.join("out"), PathBuf::from("/proc")] {
        let o = render(&[&pop], &out, &[]);
        assert!(!o.status.success(), "{}", out.display());
        let e = stderr(&o);
        assert!(e.contains(s(&out)), "{e}");
        assert!(e.contains("not writable"), "{e}");
        assert!(!e.contains("ind-001"), "it rendered first: {e}");
    }
}

// ---- items 3, 4, 5, 6: resume after kill -9, content hashes, foreign files, two runs ----

#[test]
fn kill_dash_nine_then_resume_renders_only_what_is_missing() {
    let dir = fresh_dir("writes", "kill");
    let pop = population(&dir, "pop.tsv", 16, "4", "ind");
    let out = dir.join("out");
    let mut args = vec!["render", s(&pop), "-o", s(&out), "-q"];
    args.extend(SMALL);
    args.extend(["--gpu-workers", "1", "--jobs", "1"]);
    let mut child = Command::new(env!("CARGO_BIN_EXE_facevo"))
        .args(&args)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let gifs = |d: &Path| -> usize {
        std::fs::read_dir(d).map_or(0, |r| {
            r.filter_map(|e| e.ok())
                .filter(|e| {
                    let n = e.file_name().to_string_lossy().into_owned();
                    n.ends_with(".gif") && !n.starts_with('.')
                })
                .count()
        })
    };
    let started = std::time::Instant::now();
    let mut seen = 0;
    while started.elapsed().as_secs() < 120 {
        if let Some(status) = child.try_wait().unwrap() {
            let mut e = String::new();
            use std::io::Read;
            child.stderr.take().unwrap().read_to_string(&mut e).unwrap();
            if !gpu_available(&Output {
                status,
                stdout: vec![],
                stderr: e.clone().into_bytes(),
            }) {
                return;
            }
            panic!("the render finished before it could be killed: {e}");
        }
        seen = gifs(&out);
        if seen >= 4 {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    assert!(seen >= 4, "only {seen} outputs after two minutes");
    // What the killed run recorded durably: the journal's complete lines after its header. A
    // GIF renamed into place a moment before the kill may not have been recorded yet (at most
    // the one or two in flight).
    let journaled = std::fs::read_to_string(out.join("manifest.journal"))
        .map_or(0, |t| t.matches('\n').count().saturating_sub(1));
    let must_skip = journaled.max(seen - 2) as u64;
    // Leftovers of dead runs (a PID that cannot exist): a GIF temporary and a frame folder's.
    std::fs::write(out.join(".ind-009.gif.999999999.0.tmp"), "partial").unwrap();
    std::fs::create_dir_all(out.join(".ind-010.999999999.1.tmp")).unwrap();
    std::fs::write(out.join(".ind-010.999999999.1.tmp/frame_0000.png"), "x").unwrap();

    let o = ok(render(&[&pop], &out, &["--json"]));
    let (rendered, skipped) = summary(&o);
    assert_eq!(rendered + skipped, 16);
    assert!(
        skipped >= must_skip,
        "{skipped} skipped; {seen} were on disk, {journaled} journaled"
    );
    let left: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(".tmp") || n.contains("journal"))
        .collect();
    assert!(left.is_empty(), "leftovers: {left:?}");

    // The result equals an uninterrupted run, manifest included.
    let clean = dir.join("clean");
    ok(render(&[&pop], &clean, &[]));
    assert_eq!(
        std::fs::read(out.join("manifest.json")).unwrap(),
        std::fs::read(clean.join("manifest.json")).unwrap()
    );
    for i in 1..=16 {
        let n = format!("ind-{i:03}.gif");
        assert_eq!(
            std::fs::read(out.join(&n)).unwrap(),
            std::fs::read(clean.join(&n)).unwrap(),
            "{n}"
        );
    }
}

#[test]
fn outputs_are_checked_by_content_and_foreign_files_are_kept() {
    let dir = fresh_dir("writes", "content");
    let pop = population(&dir, "pop.tsv", 3, "6", "ind");
    let out = dir.join("out");
    let o = render(&[&pop], &out, &["--format", "gif,png"]);
    if !gpu_available(&o) {
        return;
    }
    ok(o);
    let gif = out.join("ind-003.gif");
    let good = std::fs::read(&gif).unwrap();
    let m = manifest(&out);
    let rec = &m["individuals"][2]["outputs"][0];
    assert_eq!(rec["sha256"].as_str().map(str::len), Some(64), "{rec}");

    // Random bytes of the same size are not "up to date".
    let mut noise = good.clone();
    for (i, b) in noise.iter_mut().enumerate() {
        *b = (i as u8).wrapping_mul(131).wrapping_add(7);
    }
    std::fs::write(&gif, &noise).unwrap();
    // A frame of a sequence changed in place, same size.
    let frame = out.join("ind-002/frame_0000.png");
    let mut f = std::fs::read(&frame).unwrap();
    let last = f.len() - 1;
    f[last] ^= 0xff;
    std::fs::write(&frame, &f).unwrap();
    // A user's notes in an output folder.
    let notes = std::fs::read(corpus("notes.txt")).unwrap();
    std::fs::write(out.join("ind-001/notes.txt"), &notes).unwrap();

    let o = ok(render(&[&pop], &out, &["--format", "gif,png", "--json"]));
    assert_eq!(summary(&o), (2, 1), "the damaged outputs are re-rendered");
    assert_eq!(std::fs::read(&gif).unwrap(), good);
    assert_eq!(std::fs::read(out.join("ind-001/notes.txt")).unwrap(), notes);

    // Re-rendering a sequence (--force) and switching formats keep the user's file and the
    // other format's frames.
    ok(render(&[&pop], &out, &["--format", "gif,png", "--force"]));
    assert_eq!(std::fs::read(out.join("ind-001/notes.txt")).unwrap(), notes);
    let pngs = facevo::fsutil::files_with_extension(&out.join("ind-001"), "png")
        .unwrap()
        .len();
    ok(render(&[&pop], &out, &["--format", "exr", "--force"]));
    assert_eq!(std::fs::read(out.join("ind-001/notes.txt")).unwrap(), notes);
    assert!(out.join("ind-001/frame_0000.exr").exists());
    let still = facevo::fsutil::files_with_extension(&out.join("ind-001"), "png")
        .unwrap()
        .len();
    assert_eq!(still, pngs, "the earlier format's frames were deleted");

    // Other settings with fewer frames replace the manifest; the longer animation's last
    // frames (recorded there) go; the user's file and the unrecorded PNG frames stay.
    let exrs = |id: &str| facevo::fsutil::files_with_extension(&out.join(id), "exr").unwrap();
    let before = exrs("ind-001").len();
    let fewer = [
        "--format",
        "exr",
        "--size",
        "48",
        "--msaa",
        "1",
        "--frame-cap",
        "1",
    ];
    ok(facevo(
        &[&["render", s(&pop), "-o", s(&out), "-q"][..], &fewer].concat(),
    ));
    let m = manifest(&out);
    for e in m["individuals"].as_array().unwrap() {
        let id = e["name"].as_str().unwrap();
        assert_eq!(exrs(id).len() as u64, e["frames"].as_u64().unwrap(), "{id}");
    }
    assert!(exrs("ind-001").len() < before, "{before} frames before");
    let pngs_now = facevo::fsutil::files_with_extension(&out.join("ind-001"), "png").unwrap();
    assert_eq!(pngs_now.len(), pngs);
    assert_eq!(std::fs::read(out.join("ind-001/notes.txt")).unwrap(), notes);
}

#[test]
fn files_facevo_did_not_write_are_replaced_only_with_force() {
    let dir = fresh_dir("writes", "not-ours");
    let pop = population(&dir, "pop.tsv", 3, "11", "ind");
    let out = dir.join("out");
    std::fs::create_dir_all(out.join("ind-002")).unwrap();
    let mine = b"a file of mine\n";
    let (gif, frame) = (out.join("ind-001.gif"), out.join("ind-002/frame_0001.png"));
    std::fs::write(&gif, mine).unwrap();
    std::fs::write(&frame, mine).unwrap();
    let o = render(&[&pop], &out, &["--format", "gif,png"]);
    if !gpu_available(&o) {
        return;
    }
    // Those two individuals fail, naming the file; the third renders; nothing of the user's
    // is replaced.
    let e = fails(&o);
    for path in [&gif, &frame] {
        assert!(e.contains(s(path)), "{e}");
    }
    assert!(
        e.contains("is not facevo's output") && e.contains("--force"),
        "{e}"
    );
    assert_eq!(std::fs::read(&gif).unwrap(), mine);
    assert_eq!(std::fs::read(&frame).unwrap(), mine);
    assert!(
        !out.join("ind-002/frame_0000.png").exists(),
        "no frame renamed in"
    );
    assert!(out.join("ind-003.gif").exists());
    assert_eq!(names(&manifest(&out)), ["ind-003"]);
    ok(render(&[&pop], &out, &["--format", "gif,png", "--force"]));
    assert_ne!(std::fs::read(&gif).unwrap(), mine);
    assert_ne!(std::fs::read(&frame).unwrap(), mine);

    // facevo's own outputs that no manifest records (a run killed between writing and
    // recording them) hold the same bytes: replaced without force.
    let before = files(&out);
    std::fs::remove_file(out.join("manifest.json")).unwrap();
    ok(render(&[&pop], &out, &["--format", "gif,png"]));
    assert_eq!(files(&out), before);

    // A population file at an output path is refused before anything renders.
    let io = dir.join("io");
    std::fs::create_dir_all(&io).unwrap();
    let input = io.join("ind-001.gif");
    std::fs::copy(&pop, &input).unwrap();
    let e = fails(&render(&[&input], &io, &[]));
    assert!(
        e.contains("which this run reads") && e.contains("nothing was rendered"),
        "{e}"
    );
    assert_eq!(std::fs::read(&input).unwrap(), std::fs::read(&pop).unwrap());

    // Another population file with the same ids: refused, naming both, until forced.
    let other = population(&dir, "other.tsv", 3, "12", "ind");
    let before = files(&out);
    let e = fails(&render(&[&other], &out, &["--format", "gif,png"]));
    assert!(
        e.contains("pop.tsv") && e.contains("other.tsv") && e.contains("--force"),
        "{e}"
    );
    assert_eq!(files(&out), before);
    ok(render(&[&other], &out, &["--format", "gif,png", "--force"]));
    assert_ne!(files(&out), before);
    // The same file name in a moved folder is the same population: no refusal.
    let moved = dir.join("moved");
    std::fs::create_dir_all(&moved).unwrap();
    std::fs::rename(&other, moved.join("other.tsv")).unwrap();
    let o = ok(render(
        &[&moved.join("other.tsv")],
        &out,
        &["--format", "gif,png", "--json"],
    ));
    assert_eq!(summary(&o), (0, 3), "up to date");
}

#[test]
fn two_renders_into_one_directory_share_one_manifest() {
    let dir = fresh_dir("writes", "two-runs");
    let a = population(&dir, "a.tsv", 3, "7", "a");
    let b = population(&dir, "b.tsv", 3, "8", "b");
    let c = population(&dir, "c.tsv", 3, "9", "c");
    let d = population(&dir, "d.tsv", 3, "10", "d");
    let out = dir.join("out");

    // One after the other.
    let o = render(&[&a], &out, &[]);
    if !gpu_available(&o) {
        return;
    }
    ok(o);
    ok(render(&[&b], &out, &[]));
    assert_eq!(
        names(&manifest(&out)),
        ["a-001", "a-002", "a-003", "b-001", "b-002", "b-003"]
    );

    // At once.
    let spawn = |pop: &Path| {
        let mut args = vec!["render", s(pop), "-o", s(&out), "-q"];
        args.extend(SMALL);
        args.extend(["--gpu-workers", "1"]);
        Command::new(env!("CARGO_BIN_EXE_facevo"))
            .args(&args)
            .stderr(Stdio::piped())
            .spawn()
            .unwrap()
    };
    let (pc, pd) = (spawn(&c), spawn(&d));
    ok(pc.wait_with_output().unwrap());
    ok(pd.wait_with_output().unwrap());
    let m = manifest(&out);
    assert_eq!(names(&m).len(), 12, "{:?}", names(&m));
    for n in names(&m) {
        assert!(out.join(format!("{n}.gif")).exists(), "{n}");
    }

    // Other settings into the same directory, orphaning the other runs' outputs: refused,
    // naming the conflict and changing nothing.
    let before = std::fs::read(out.join("manifest.json")).unwrap();
    let o = render(&[&a], &out, &["--fps", "10"]);
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(e.contains("manifest.json") && e.contains("fps"), "{e}");
    assert!(e.contains("--force"), "{e}");
    assert_eq!(std::fs::read(out.join("manifest.json")).unwrap(), before);
    assert!(
        !out.join("manifest.journal").exists(),
        "a refused run leaves no journal"
    );

    // Other settings for exactly the individuals a manifest lists replace it (nothing is
    // orphaned): the same population at another frame rate.
    let solo = dir.join("solo");
    ok(render(&[&a], &solo, &[]));
    ok(render(&[&a], &solo, &["--fps", "10"]));
    let m = manifest(&solo);
    assert_eq!(m["settings"]["fps"], 10);
    assert_eq!(names(&m), ["a-001", "a-002", "a-003"]);
}

#[test]
fn session_next_removes_stale_population_temporaries() {
    let dir = std::env::temp_dir().join(format!("facevo-writes-session-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let o = facevo(&[
        "session",
        "new",
        s(&dir),
        "--seed",
        "3",
        "-N",
        "4",
        "--size",
        "32",
        "--frame-cap",
        "2",
    ]);
    if !gpu_available(&o) {
        return;
    }
    ok(o);
    let gen2 = dir.join("generations/gen-002");
    std::fs::create_dir_all(&gen2).unwrap();
    let stale = gen2.join(".population.tsv.999999999.0.tmp");
    std::fs::write(&stale, "half a population").unwrap();
    ok(facevo(&[
        "session",
        "rate",
        s(&dir),
        "--user",
        "ann",
        "--collect",
        "g001-02",
    ]));
    ok(facevo(&["session", "next", s(&dir), "-q"]));
    assert!(gen2.join("population.tsv").exists());
    assert!(!stale.exists(), "the stale temporary is still there");
}

// ---- -o never names a file of the session or study the command reads ----

#[test]
fn users_from_a_session_and_study_export_never_write_into_their_directory() {
    let root = fresh_dir("writes", "own-dirs");
    let session = root.join("s");
    let args = [
        &["session", "new", s(&session), "--seed", "7", "-q"][..],
        &TINY_SESSION,
    ]
    .concat();
    let o = facevo(&args);
    if !gpu_available(&o) {
        return;
    }
    // -q: nothing on stderr, the closing line included.
    assert!(ok(o).stderr.is_empty());
    let study = root.join("st");
    let arms = ["--arms", "uniform,exclusion", "-q"];
    let o = ok(facevo(
        &[&["study", "new", s(&study)][..], &arms, &TINY_SESSION].concat(),
    ));
    assert!(o.stderr.is_empty(), "{}", stderr(&o));
    ok(facevo(&["study", "invite", s(&study), "ann"]));
    let (session_before, study_before) = (files(&session), files(&study));
    for out in [session.join("session.json"), session.join("users.tsv")] {
        let e = fails(&facevo(&["users", "--from", s(&session), "-o", s(&out)]));
        assert!(e.contains("inside the session directory"), "{e}");
    }
    for out in [
        study.join("secrets.json"),
        study.join("study.json"),
        study.join("x.csv"),
    ] {
        let e = fails(&facevo(&["study", "export", s(&study), "-o", s(&out)]));
        assert!(e.contains("inside the study directory"), "{e}");
    }
    assert_eq!(files(&session), session_before);
    assert_eq!(files(&study), study_before);
    // Outside them both work.
    ok(facevo(&[
        "study",
        "export",
        s(&study),
        "-o",
        s(&root.join("ratings.csv")),
    ]));
    ok(facevo(&["study", "status", s(&study)]));
}

/// Runs facevo with standard output a pipe whose reader is already gone: every write fails
/// with a broken pipe, as when `| head` stops reading.
fn with_closed_stdout(args: &[&str]) -> Output {
    let (reader, writer) = std::io::pipe().unwrap();
    drop(reader);
    Command::new(env!("CARGO_BIN_EXE_facevo"))
        .args(args)
        .stdout(writer)
        .stderr(Stdio::piped())
        .output()
        .unwrap()
}

#[test]
fn a_reader_that_stops_early_ends_every_command_quietly() {
    // A closed pipe is a normal end (exit 0, nothing on stderr), never a panic: for the
    // commands that print with `println!`-style text as for those that stream a file.
    let dir = fresh_dir("writes", "closed-stdout");
    let pop = population(&dir, "pop.tsv", 2, "1", "ind");
    let quiet = |args: &[&str]| {
        let o = with_closed_stdout(args);
        let e = stderr(&o);
        assert!(
            o.status.success() && e.is_empty(),
            "{args:?}: {:?} {e}",
            o.status
        );
    };
    quiet(&["random", "-n", "5", "--seed", "1"]);
    quiet(&["inspect", s(&pop)]);
    quiet(&["inspect", s(&pop), "--json"]);
    quiet(&["rig", "check", "default"]);
    quiet(&["users", "-n", "2", "--seed", "1"]);
    let session = dir.join("session");
    let o = with_closed_stdout(
        &[
            &["session", "new", s(&session), "--seed", "7", "--json"][..],
            &TINY_SESSION,
        ]
        .concat(),
    );
    if !gpu_available(&o) {
        return;
    }
    assert!(
        o.status.success() && !stderr(&o).contains("panicked"),
        "{}",
        stderr(&o)
    );
    assert!(session.join("generations/gen-001/population.tsv").exists());
    quiet(&["session", "status", s(&session)]);
    quiet(&[
        "session",
        "rate",
        s(&session),
        "--user",
        "ann",
        "--save",
        "g001-01",
        "--json",
    ]);
}

#[test]
fn time_spent_waiting_for_another_run_is_not_in_the_summary() {
    // Another run holds the directory's lock for 4 s; this one waits, then renders one tiny
    // animation (well under a second) and reports only its own time.
    let dir = fresh_dir("writes", "lock-wait");
    let pop = population(&dir, "pop.tsv", 1, "1", "ind");
    let out = dir.join("out");
    std::fs::create_dir_all(&out).unwrap();
    let lock = facevo::fsutil::lock_file(&out.join(".facevo.lock"), true, || {}).unwrap();
    let release = std::thread::spawn(move || {
        std::thread::sleep(std::time::Duration::from_secs(4));
        drop(lock);
    });
    let began = std::time::Instant::now();
    let o = render(&[&pop], &out, &["--json"]);
    let waited = began.elapsed().as_secs_f64();
    release.join().unwrap();
    if !gpu_available(&o) {
        return;
    }
    let o = ok(o);
    assert!(
        waited > 3.5,
        "{waited} s: the run did not wait for the lock"
    );
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    // The run could not start before the lock was free: the wait is the difference.
    let seconds = v["seconds"].as_f64().unwrap();
    assert!(
        waited - seconds > 3.5,
        "{seconds} of {waited} s: the wait was counted"
    );
}

/// `asset build-head` replaces only its own output: a head.obj or rig that differs from the
/// generator's (an artist's edit) stays, and nothing is written, unless `--force`.
#[test]
fn build_head_keeps_an_edited_head_unless_forced() {
    let dir = fresh_dir("writes", "build-head");
    std::fs::write(dir.join("head.rig.json"), "my tuned rig\n").unwrap();
    let e = fails(&facevo(&["asset", "build-head", "-o", s(&dir)]));
    assert!(
        e.contains("head.rig.json exists and differs") && e.contains("--force"),
        "{e}"
    );
    let names: Vec<String> = files(&dir).into_keys().collect();
    assert_eq!(names, ["head.rig.json"], "head.obj not written either");
    ok(facevo(&["asset", "build-head", "-o", s(&dir), "--force"]));
    let obj = std::fs::read(dir.join("head.obj")).unwrap();
    assert_eq!(obj, facevo::head::build().obj.as_bytes());
    // Its own output again is no edit.
    ok(facevo(&["asset", "build-head", "-o", s(&dir)]));
}

#[test]
fn a_manifest_that_is_not_facevos_is_never_replaced_and_nothing_is_added_beside_it() {
    let dir = std::env::temp_dir().join(format!("facevo-writes-foreign-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let out = dir.join("out");
    std::fs::create_dir_all(&out).unwrap();
    let pop = dir.join("pop.tsv");
    std::fs::write(
        &pop,
        ok(facevo(&["random", "-n", "1", "--seed", "4"])).stdout,
    )
    .unwrap();
    let real = dir.join("real");
    let mut args = vec!["render", s(&pop), "-o", s(&real), "-q"];
    args.extend(SMALL);
    let o = facevo(&args);
    if !gpu_available(&o) {
        return;
    }
    ok(o);
    let newer = std::fs::read_to_string(real.join("manifest.json"))
        .unwrap()
        .replacen("\"facevo_manifest\": 2", "\"facevo_manifest\": 99", 1);
    assert!(newer.contains("\"facevo_manifest\": 99"), "{newer}");
    for (text, what) in [
        (&b"{\"name\": \"my web app\"}"[..], "not a facevo manifest"),
        (&b"{bad"[..], "not a facevo manifest"),
        (newer.as_bytes(), "manifest version 99"),
    ] {
        std::fs::write(out.join("manifest.json"), text).unwrap();
        for force in [false, true] {
            let mut args = vec!["render", s(&pop), "-o", s(&out), "-q"];
            args.extend(SMALL);
            if force {
                args.push("--force");
            }
            let e = fails(&facevo(&args));
            assert!(e.contains("manifest.json") && e.contains(what), "{e}");
            assert!(e.contains("move that file away"), "{e}");
            let left: Vec<_> = files(&out).into_keys().collect();
            assert_eq!(left, ["manifest.json"], "force {force}");
            assert_eq!(std::fs::read(out.join("manifest.json")).unwrap(), text);
        }
    }
    // A shard's manifest beside the run's is read for what it records: the same refusal.
    std::fs::remove_file(out.join("manifest.json")).unwrap();
    let shard = out.join("manifest.shard-1-of-2.json");
    std::fs::write(&shard, b"{bad").unwrap();
    let mut args = vec!["render", s(&pop), "-o", s(&out), "-q"];
    args.extend(SMALL);
    let e = fails(&facevo(&args));
    assert!(e.contains("manifest.shard-1-of-2.json"), "{e}");
    assert!(e.contains("move that file away"), "{e}");
    assert_eq!(std::fs::read(&shard).unwrap(), b"{bad");
    assert!(!out.join("manifest.json").exists() && !out.join("manifest.journal").exists());
    // So is a journal that is not facevo's: nothing (not even the lock) is added beside it.
    std::fs::remove_file(&shard).unwrap();
    let _ = std::fs::remove_file(out.join(".facevo.lock"));
    std::fs::write(out.join("manifest.journal"), b"notes\n").unwrap();
    let e = fails(&facevo(&args));
    assert!(
        e.contains("manifest.journal:line 1") && e.contains("move that file away"),
        "{e}"
    );
    let left: Vec<_> = files(&out).into_keys().collect();
    assert_eq!(left, ["manifest.journal"]);
    let _ = std::fs::remove_dir_all(&dir);
}

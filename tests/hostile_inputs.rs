//! Hostile and malformed inputs (the corpus in tests/corpus/inputs/, plus generated extremes):
//! each gets a clear error naming the file, line, field and value, or is read correctly — never
//! a panic, a silent misreading or a partial write. No GPU needed.

mod common;
use common::cli::{arg as s, corpus_file, facevo, fails, fresh_dir, gpu_available, ok, stderr};
use facevo::timeline::AnimationSettings;

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

fn corpus(name: &str) -> PathBuf {
    corpus_file("inputs", name)
}

/// `DIR/pop.tsv` of one random individual, in a fresh directory of this file's area.
fn one_individual(name: &str) -> (PathBuf, PathBuf) {
    let dir = fresh_dir("hostile", name);
    let pop = random_population(&dir);
    (dir, pop)
}

fn random_population(dir: &Path) -> PathBuf {
    let pop = dir.join("pop.tsv");
    ok(facevo(&["random", "-n", "1", "-o", s(&pop)]));
    pop
}

fn stdout(out: &Output) -> String {
    String::from_utf8_lossy(&out.stdout).into_owned()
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

/// Endless inputs end in an error saying where reading stopped: `/dev/zero` (one line
/// without end) and a stream of bad lines on standard input (as from `yes`).
#[test]
fn endless_inputs_end_in_an_error_that_says_where_reading_stopped() {
    #[cfg(unix)]
    {
        let out = facevo_within(&["inspect", "/dev/zero"], Duration::from_secs(30));
        let e = fails(&out);
        assert!(
            e.contains("/dev/zero:line 1: line is longer than 262144 bytes")
                && e.contains("stopped"),
            "{e}"
        );
    }
    let mut child = Command::new(env!("CARGO_BIN_EXE_facevo"))
        .args(["inspect", "-"])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdin = child.stdin.take().unwrap();
    // More than the reader takes; it stops reading, so the rest may meet a closed pipe.
    let writer = std::thread::spawn(move || {
        use std::io::Write;
        let _ = stdin.write_all(&b"y\n".repeat(200_000));
    });
    let out = child.wait_with_output().unwrap();
    writer.join().unwrap();
    let e = fails(&out);
    assert!(
        e.contains("<stdin>:line 1000: stopped reading here after 1000 problems"),
        "{e}"
    );
}

/// A NaN (or a 0–255 value) as an OBJ vertex colour is named with its line, not drawn or
/// exported.
#[test]
fn vertex_colours_outside_0_to_1_are_named_with_their_line() {
    let dir = fresh_dir("hostile", "nan-colour");
    let obj = String::from_utf8(facevo::rig::DEFAULT_OBJ.to_vec()).unwrap();
    let n = obj.lines().position(|l| l.starts_with("v ")).unwrap();
    for bad in ["nan 0 0", "255 128 0"] {
        let lines: Vec<String> = (obj.lines().enumerate())
            .map(|(i, l)| {
                if i == n {
                    let xyz: Vec<&str> = l.split_whitespace().take(4).collect();
                    format!("{} {bad}", xyz.join(" "))
                } else {
                    l.to_string()
                }
            })
            .collect();
        std::fs::write(dir.join("head.obj"), lines.join("\n") + "\n").unwrap();
        std::fs::write(dir.join("head.rig.json"), facevo::rig::DEFAULT_RIG_JSON).unwrap();
        let e = fails(&facevo(&["rig", "check", s(&dir.join("head.rig.json"))]));
        assert!(
            e.contains(&format!(
                "line {}: vertex colour {bad}: expected three numbers in [0, 1]",
                n + 1
            )),
            "{e}"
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

#[test]
fn genes_and_id_on_the_command_line_are_counted_and_checked_on_their_own() {
    let dir = fresh_dir("hostile", "genes");
    let o = s(&dir);
    let e = fails(&facevo(&["render", "--genes", "1,2,3", "-o", o]));
    assert!(e.contains("found 3") && !e.contains("found 4"), "{e}");
    let zeros = vec!["0"; 134].join(",");
    let e = fails(&facevo(&[
        "render", "--genes", &zeros, "--id", "x 1", "-o", o,
    ]));
    assert!(e.contains("--id") && e.contains("bad id \"x 1\""), "{e}");
    assert!(!e.contains("fields"), "{e}");
    let e = fails(&facevo(&["render", "--genes", &zeros, "--id", "", "-o", o]));
    assert!(e.contains("bad id \"\""), "{e}");
}

#[test]
fn counts_are_bounded_with_a_clear_error() {
    for args in [
        ["random", "-n", "99999999999"],
        ["users", "--count", "99999999999"],
        ["random", "-n", "0"],
        ["users", "--count", "0"],
    ] {
        let out = facevo(&args);
        let e = fails(&out);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {e}");
        assert!(
            e.contains("expected a whole number from 1 to 100000"),
            "{e}"
        );
        assert!(!e.contains("memory allocation"), "{e}");
    }
    for (args, range) in [
        (vec!["evolve", "-N", "99999999999"], "from 3 to 1000"),
        (vec!["evolve", "-G", "99999999999"], "from 1 to 10000"),
        (
            vec!["experiment", "operators", "--reps", "99999999999"],
            "from 1 to 10000",
        ),
    ] {
        let out = facevo_within(&args, Duration::from_secs(30));
        let e = fails(&out);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {e}");
        assert!(e.contains(range) && !e.contains("memory allocation"), "{e}");
    }
}

#[test]
fn bad_option_values_are_usage_errors_with_the_facevo_prefix() {
    // Whether the parser or a later check finds it: `facevo: …` on stderr, exit code 2,
    // nothing written.
    let (dir, pop) = one_individual("usage");
    let out_dir = dir.join("out");
    let zeros = vec!["0"; 134].join(",");
    for (args, expected) in [
        (vec!["random", "-n", "0"], "'--count <COUNT>'"),
        // --id names the one chromosome of --genes; the demo's ids are its own.
        (
            vec!["render", "--demo", "--id", "mine", "-o", s(&out_dir)],
            "'--demo' cannot be used with '--id <ID>'",
        ),
        // A seed for the built-in users means nothing with a users file.
        (
            vec![
                "evolve",
                "--users",
                s(&pop),
                "--users-seed",
                "3",
                "-o",
                s(&out_dir),
            ],
            "'--users <USERS>' cannot be used with '--users-seed <USERS_SEED>'",
        ),
        // No population: the error names both ways to give one.
        (vec!["sheet", "-o", "x.gif"], "<FILE|--demo>"),
        // Whole numbers name their range, whatever is wrong with them.
        (
            vec!["render", "--demo", "-o", s(&out_dir), "--frame-cap", "1.5"],
            "\"1.5\": expected a whole number from 1 to 1000",
        ),
        (
            vec!["render", "--demo", "-o", s(&out_dir), "--jobs", ""],
            "\"\": expected a whole number from 1 to 256",
        ),
        (
            vec!["sheet", "--demo", "-o", "x.gif", "--columns", "abc"],
            "\"abc\": expected a whole number from 1 to 100",
        ),
        (
            vec!["serve", s(&dir), "--bind", "localhost:8080"],
            "expected an IP address and port, such as 127.0.0.1:8080",
        ),
        (
            vec!["evolve", "--pm", "1.5", "-o", s(&out_dir)],
            "'--pm <PM>'",
        ),
        (vec!["evolve", "--k=-1", "-o", s(&out_dir)], "k = -1"),
        // A negative number is the option's value, named with its range (not a flag `-0`).
        (
            vec!["evolve", "--pm", "-0.1", "-o", s(&out_dir)],
            "\"-0.1\": expected a probability, a number from 0 to 1",
        ),
        (vec!["evolve", "--k", "-1", "-o", s(&out_dir)], "k = -1"),
        (
            vec!["evolve", "--seed", "-1", "-o", s(&out_dir)],
            "\"-1\": expected a whole number from 0 to 18446744073709551615",
        ),
        (
            vec!["random", "--seed=x1", "-o", s(&out_dir)],
            "\"x1\": expected a whole number from 0",
        ),
        (
            vec!["study", "new", s(&out_dir), "--arms", "foo"],
            "\"foo\"",
        ),
        (
            vec!["study", "new", s(&out_dir), "--arms", "shared,shared"],
            "shared",
        ),
        // Settings only some arms use: refused before any arm is written.
        (
            vec!["study", "new", s(&out_dir), "--k", "-1"],
            "arm exclusion: exclusion-zone k = -1",
        ),
        (
            vec!["session", "new", s(&out_dir), "--seed", "1", "--k", "-1"],
            "k = -1",
        ),
        (vec!["render", "-o", s(&out_dir)], "nothing to render"),
        // `users --from` makes one user per saved animation: a count or seed would be ignored.
        (
            vec!["users", "--from", s(&dir), "--count", "3"],
            "cannot be used with '--count",
        ),
        (
            vec!["users", "--from", s(&dir), "--seed", "3"],
            "cannot be used with '--seed",
        ),
        // `--genes` and `--id` are option values too, checked after parsing.
        (
            vec!["render", "--genes", "1,2,3", "-o", s(&out_dir)],
            "--genes: expected 134 gene values",
        ),
        (
            vec![
                "render",
                "--genes",
                &zeros,
                "--id",
                "../x",
                "-o",
                s(&out_dir),
            ],
            "--id: bad id \"../x\"",
        ),
        (
            vec!["render", "--demo", "-o", s(&out_dir), "--fps", "29.97"],
            "expected a whole number of frames per second from 1 to 240",
        ),
        (
            vec![
                "export",
                s(&pop),
                "-o",
                s(&out_dir),
                "--format",
                "glb",
                "--frame",
                "1",
            ],
            "--frame applies",
        ),
        // `-` is standard output; a command that writes a folder names none with it.
        (
            vec!["render", "--demo", "-o", "-"],
            "`-` is standard output",
        ),
        (vec!["export", s(&pop), "-o", "-"], "`-` is standard output"),
        (vec!["evolve", "-o", "-"], "`-` is standard output"),
        (vec!["experiment", "-o", "-"], "`-` is standard output"),
        (
            vec!["asset", "build-head", "-o", "-"],
            "`-` is standard output",
        ),
        (vec!["session", "new", "-"], "`-` is standard output"),
        (vec!["study", "new", "-"], "`-` is standard output"),
    ] {
        let out = facevo(&args);
        let e = fails(&out);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {e}");
        assert!(
            e.starts_with("facevo: ") && e.contains(expected),
            "{args:?}: {e}"
        );
        assert!(!out_dir.exists(), "{args:?} wrote {}", out_dir.display());
        assert!(
            !std::path::Path::new("-").exists(),
            "{args:?} made a folder `-`"
        );
    }
    // Help and version are not errors.
    for args in [&["render", "--help"][..], &["--version"]] {
        let out = facevo(args);
        assert!(out.status.success() && !out.stdout.is_empty(), "{args:?}");
    }
}

#[test]
fn an_output_folder_that_is_a_file_is_named_as_one() {
    let (dir, pop) = one_individual("out-file");
    let file = dir.join("afile");
    std::fs::write(&file, "mine").unwrap();
    for args in [
        vec!["export", s(&pop), "-o", s(&file)],
        vec!["render", s(&pop), "-o", s(&file)],
        vec!["evolve", "-G", "1", "-o", s(&file)],
    ] {
        let e = fails(&facevo(&args));
        assert!(
            e.contains("is a regular file, expected a directory"),
            "{args:?}: {e}"
        );
        assert_eq!(std::fs::read(&file).unwrap(), b"mine");
    }
    // A link to nothing is named as one (facevo does not create a link's target).
    let dangling = dir.join("dangling");
    std::os::unix::fs::symlink(dir.join("nowhere"), &dangling).unwrap();
    for args in [
        vec!["render", s(&pop), "-o", s(&dangling)],
        vec!["evolve", "-G", "1", "-o", s(&dangling)],
    ] {
        let e = fails(&facevo(&args));
        assert!(
            e.contains("a symbolic link to") && e.contains("nowhere"),
            "{args:?}: {e}"
        );
        assert!(!dir.join("nowhere").exists());
    }
    // `evolve --render` finds a file where its render folder goes before any generation.
    let run = dir.join("run");
    std::fs::create_dir(&run).unwrap();
    std::fs::write(run.join("render"), "mine").unwrap();
    let e = fails(&facevo(&["evolve", "-G", "1", "--render", "-o", s(&run)]));
    assert!(
        e.contains("cannot render into") && e.contains("regular file"),
        "{e}"
    );
    assert!(
        !run.join("gen-001.tsv").exists(),
        "a generation was written"
    );
}

#[test]
fn a_study_base_url_must_be_an_http_address() {
    for (url, expected) in [
        ("not a url", "starting with http:// or https://"),
        ("ftp://lab", "starting with http:// or https://"),
        ("http://", "expected http(s)://HOST"),
        ("http://lab/a b", "without spaces"),
    ] {
        let out = facevo(&["study", "invite", "no-study", "ann", "--base-url", url]);
        let e = fails(&out);
        assert_eq!(out.status.code(), Some(2), "{url}: {e}");
        assert!(e.contains(expected), "{url}: {e}");
    }
}

// ---- command-line messages --------------------------------------------------------------

#[test]
fn an_os_error_is_printed_once() {
    let e = fails(&facevo(&["inspect", "/nonexistent/pop.tsv"]));
    assert_eq!(e.matches("os error 2").count(), 1, "{e}");
}

#[test]
fn export_names_the_frame_as_given() {
    let (dir, pop) = one_individual("export");
    let e = fails(&facevo(&[
        "export",
        s(&pop),
        "--id",
        "ind-001",
        "-o",
        s(&dir.join("x")),
        "--frame",
        "99999",
    ]));
    assert!(e.contains("--frame 99999") && !e.contains("Some("), "{e}");
}

#[test]
fn bad_render_flags_are_usage_errors() {
    let dir = fresh_dir("hostile", "flags");
    let out = facevo(&["render", "--demo", "-o", s(&dir), "--msaa", "3"]);
    let e = fails(&out);
    assert_eq!(out.status.code(), Some(2), "{e}");
    assert!(!e.contains("rig"), "{e}");
    // GIFs stop at 50 frames per second …
    let out = facevo(&["render", "--demo", "-o", s(&dir), "--fps", "60"]);
    let e = fails(&out);
    assert_eq!(out.status.code(), Some(2), "{e}");
    assert!(e.contains("GIFs play at most 50"), "{e}");
    // … streams do not: this one gets past --fps to the missing id, a bad value of --id.
    let pop = random_population(&dir);
    let out = facevo(&["stream", s(&pop), "--id", "nobody", "--fps", "60"]);
    let e = fails(&out);
    assert_eq!(out.status.code(), Some(2), "{e}");
    assert!(
        e.contains("--id \"nobody\"") && e.contains("no such individual"),
        "{e}"
    );
}

#[test]
fn stream_refuses_to_write_binary_to_a_terminal() {
    // `script` gives the command a pseudo-terminal as standard output.
    if Command::new("script").arg("--version").output().is_err() {
        eprintln!("SKIPPED: no `script` to make a terminal");
        return;
    }
    let (_, pop) = one_individual("tty");
    let cmd = format!(
        "{} stream {} --id ind-001 --size 16 --frame-cap 1",
        env!("CARGO_BIN_EXE_facevo"),
        s(&pop)
    );
    let out = Command::new("script")
        .args(["-qec", &cmd, "/dev/null"])
        .output()
        .unwrap();
    let text = stdout(&out);
    assert!(text.contains("standard output is a terminal"), "{text}");
    assert!(!text.contains("YUV4MPEG2"), "{text}");
}

// ---- meshes and rigs --------------------------------------------------------------------

#[test]
fn rig_template_refuses_non_finite_vertices_naming_them() {
    let dir = fresh_dir("hostile", "nan-obj");
    let rig = dir.join("nan.rig.json");
    let e = fails(&facevo(&[
        "rig",
        "template",
        s(&corpus("nan.obj")),
        "-o",
        s(&rig),
    ]));
    for v in [
        "v 2 (line 3) = [NaN, 0, 0]",
        "v 3 (line 4) = [0, inf, 0]",
        "v 4 (line 5)",
    ] {
        assert!(e.contains(v), "{v}: {e}");
    }
    assert!(!rig.exists(), "nothing is written");
    let e = fails(&facevo(&[
        "rig",
        "template",
        s(&corpus("no-faces.obj")),
        "-o",
        s(&rig),
    ]));
    assert!(e.contains("faces") && !e.contains("no vertices"), "{e}");
}

#[test]
fn rig_check_refuses_absurd_numbers_naming_the_field() {
    let dir = fresh_dir("hostile", "absurd-rig");
    std::fs::write(dir.join("head.obj"), facevo::rig::DEFAULT_OBJ).unwrap();
    let mut rig: serde_json::Value = serde_json::from_str(facevo::rig::DEFAULT_RIG_JSON).unwrap();
    rig["mesh"]["obj"] = "head.obj".into();
    rig["camera"]["distance"] = 1e308.into();
    rig["head"]["pivot"][1] = 1e308.into();
    rig["key_points"][0]["limits"][0] = 1e308.into();
    let path = dir.join("absurd.rig.json");
    std::fs::write(&path, serde_json::to_string(&rig).unwrap()).unwrap();
    let e = fails(&facevo(&["rig", "check", s(&path)]));
    for field in [
        "camera.distance = 1e308",
        "head.pivot[1] = 1e308",
        "key_points[0].limits[0] = 1e308",
    ] {
        assert!(e.contains(field), "{field}: {e}");
    }
}

#[test]
fn rig_template_of_a_one_object_head_finds_the_eyeballs_and_passes_rig_check() {
    let dir = fresh_dir("hostile", "one-group");
    let obj = dir.join("head.obj");
    std::fs::copy(corpus("one-group-head.obj"), &obj).unwrap();
    let rig = dir.join("head.rig.json");
    let out = ok(facevo(&["rig", "template", s(&obj), "-o", s(&rig)]));
    assert!(stderr(&out).contains("eye_l"), "{}", stderr(&out));
    let out = ok(facevo(&["rig", "check", s(&rig)]));
    let summary = stdout(&out);
    assert!(
        summary.contains("group eye_l") && summary.contains("group eye_r"),
        "{summary}"
    );
    // The eyes are where the corpus put them: left (+x) at x = 31, right at x = -31.
    let loaded = facevo::rig::Rig::load(&rig).unwrap();
    assert!(
        (loaded.eyes[0].center.x - 31.0).abs() < 1.0,
        "{:?}",
        loaded.eyes[0].center
    );
    assert!(
        (loaded.eyes[1].center.x + 31.0).abs() < 1.0,
        "{:?}",
        loaded.eyes[1].center
    );
    facevo::pose::Poser::new(&loaded).unwrap();
    // The default head with all its parts in one object: the eyes are found where its rig has them.
    let text = String::from_utf8_lossy(facevo::rig::DEFAULT_OBJ);
    let mut first = true;
    let merged: String = text
        .lines()
        .filter_map(|l| match l.starts_with("o ") {
            true if std::mem::take(&mut first) => Some("o Head\n".to_string()),
            true => None,
            false => Some(format!("{l}\n")),
        })
        .collect();
    std::fs::write(dir.join("default.obj"), merged).unwrap();
    let rig = dir.join("default.rig.json");
    ok(facevo(&[
        "rig",
        "template",
        s(&dir.join("default.obj")),
        "-o",
        s(&rig),
    ]));
    ok(facevo(&["rig", "check", s(&rig)]));
    let loaded = facevo::rig::Rig::load(&rig).unwrap();
    let default = facevo::rig::Rig::default_head();
    for e in 0..2 {
        let d = loaded.eyes[e].center - default.eyes[e].center;
        assert!(d.length() < 0.5, "eye {e}: {:?}", loaded.eyes[e].center);
        assert!((loaded.eyes[e].radius - default.eyes[e].radius).abs() < 0.5);
    }
}

#[test]
fn rig_template_of_a_head_without_eyeballs_writes_a_rig_without_eyes_that_poses() {
    let dir = fresh_dir("hostile", "eyeless");
    let obj = dir.join("head.obj");
    std::fs::copy(corpus("eyeless-head.obj"), &obj).unwrap();
    let rig = dir.join("head.rig.json");
    let out = ok(facevo(&["rig", "template", s(&obj), "-o", s(&rig)]));
    assert!(stderr(&out).contains("no eyeballs"), "{}", stderr(&out));
    let out = ok(facevo(&["rig", "check", s(&rig)]));
    assert!(stdout(&out).contains("eyes: none"), "{}", stdout(&out));
    let loaded = facevo::rig::Rig::load(&rig).unwrap();
    let poser = facevo::pose::Poser::new(&loaded).unwrap();
    let mut rng = facevo::rng::seeded(1);
    let c = facevo::genome::Chromosome::random(&mut rng);
    let anim = poser.animate(
        &c.decode(),
        &AnimationSettings::timing(3, Default::default()),
    );
    assert!(anim.frame_count() > 1);
}

// ---- sessions ---------------------------------------------------------------------------

use facevo::session::{OperatorSettings, Session, SessionRender, SessionSettings};

/// A session of 6 individuals at 32² with its first generation rendered (ratings need the
/// animations people saw), or `None` without a Vulkan adapter (a failure under `CI=true`).
fn session(name: &str) -> Option<(Session, PathBuf)> {
    let dir = std::env::temp_dir().join(format!(
        "facevo-hostile-session-{name}-{}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    let session = Session::create(&dir, tiny_settings()).unwrap();
    render_current(&dir).then_some((session, dir))
}

/// 6 individuals at 32², 2 frames per process.
fn tiny_settings() -> SessionSettings {
    SessionSettings::new(
        5,
        6,
        OperatorSettings::paper("exclusion"),
        SessionRender::new(32, 32, 2),
    )
}

/// Renders the session's current generation (`session next` finishes an unrendered one
/// without evolving); false without a Vulkan adapter.
fn render_current(dir: &Path) -> bool {
    let out = facevo(&["session", "next", s(dir), "-q"]);
    if !gpu_available(&out) {
        return false;
    }
    ok(out);
    true
}

/// `facevo session rate DIR ARGS…`.
fn rate(dir: &Path, args: &[&str]) -> Output {
    facevo(&[&["session", "rate", s(dir)][..], args].concat())
}

fn ratings_dir(dir: &Path) -> PathBuf {
    let d = dir.join("generations/gen-001/ratings");
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn an_unrendered_generation_is_named_and_cannot_be_rated() {
    // What an interrupted `session new` leaves: the session and its generation 1, unrendered.
    let dir = fresh_dir("hostile", "unrendered").join("s");
    Session::create(&dir, tiny_settings()).unwrap();
    let e = fails(&rate(&dir, &["--user", "ann", "--collect", "g001-01"]));
    assert!(
        e.contains("generation 1 is not rendered") && e.contains("session next"),
        "{e}"
    );
    assert!(!dir.join("generations/gen-001/ratings/ann.json").exists());
    let text = stdout(&ok(facevo(&["session", "status", s(&dir)])));
    assert!(text.contains("not rendered"), "{text}");
    let json = stdout(&ok(facevo(&["session", "status", s(&dir), "--json"])));
    assert!(json.contains("\"rendered\":false"), "{json}");
    let e = fails(&facevo(&[
        "session",
        "new",
        s(&dir),
        "-N",
        "6",
        "--seed",
        "5",
    ]));
    assert!(
        e.contains("already holds a session") && e.contains("session next"),
        "{e}"
    );
}

#[test]
fn a_corrupt_rating_of_another_user_blocks_nobody_and_is_named() {
    let Some((_, dir)) = session("corrupt") else {
        return;
    };
    let ratings = ratings_dir(&dir);
    std::fs::copy(corpus("rating-corrupt.json"), ratings.join("eve.json")).unwrap();
    let out = ok(rate(
        &dir,
        &["--user", "ann", "--collect", "g001-01", "--save", "g001-02"],
    ));
    drop(out);
    assert!(ratings.join("ann.json").exists());
    let library = std::fs::read_to_string(dir.join("users/ann.tsv")).unwrap();
    assert!(library.contains("g001-02"), "{library}");
    let out = ok(facevo(&["session", "status", s(&dir)]));
    let text = stdout(&out);
    assert!(text.contains("ann (2 collected, 1 saved)"), "{text}");
    assert!(text.contains("eve.json"), "{text}");
    // `next` refuses, naming the file.
    let e = Session::open(&dir)
        .unwrap()
        .next(false)
        .unwrap_err()
        .to_string();
    assert!(e.contains("eve.json"), "{e}");
}

#[test]
fn a_rate_that_fails_writes_nothing() {
    let Some((session, dir)) = session("atomic") else {
        return;
    };
    ok(rate(&dir, &["--user", "ann", "--collect", "g001-01"]));
    assert_eq!(session.next(false).unwrap(), 2);
    assert!(render_current(&dir));
    // ann's own generation-1 file goes bad: her library cannot be rebuilt, so rating
    // generation 2 fails, names the file, and writes no generation-2 rating.
    let own = dir.join("generations/gen-001/ratings/ann.json");
    std::fs::copy(corpus("rating-corrupt.json"), &own).unwrap();
    let e = fails(&rate(&dir, &["--user", "ann", "--collect", "g002-01"]));
    assert!(e.contains("gen-001/ratings/ann.json"), "{e}");
    assert!(!dir.join("generations/gen-002/ratings/ann.json").exists());
}

#[test]
fn rating_files_of_other_uis_are_validated_before_evolving() {
    let Some((session, dir)) = session("ui-files") else {
        return;
    };
    let ratings = ratings_dir(&dir);
    ok(rate(&dir, &["--user", "ann", "--collect", "g001-01"]));
    std::fs::copy(corpus("rating-unknown-id.json"), ratings.join("ui1.json")).unwrap();
    std::fs::copy(
        corpus("rating-wrong-generation.json"),
        ratings.join("ui2.json"),
    )
    .unwrap();
    std::fs::copy(corpus("rating-other-user.json"), ratings.join("ui3.json")).unwrap();
    std::fs::copy(corpus("rating-empty.json"), ratings.join("ui4.json")).unwrap();
    let e = session.next(false).unwrap_err().to_string();
    for needle in [
        "ui1.json: \"collect\": \"g001-99\" is not an id of generation 1",
        "ui2.json: \"generation\" = 7: expected 1",
        "ui3.json: \"user\" = \"ann\": expected \"ui3\"",
        "ui4.json: no collects or saves",
    ] {
        assert!(e.contains(needle), "{needle}: {e}");
    }
    assert_eq!(session.generation(), 1, "nothing evolved");
    // status lists ann once, and the bad files separately.
    let out = ok(facevo(&["session", "status", s(&dir)]));
    let text = stdout(&out);
    assert_eq!(text.matches("ann (").count(), 1, "{text}");
    assert!(text.contains("ui3.json"), "{text}");
}

#[test]
fn an_empty_rating_needs_none_and_none_is_recorded() {
    let Some((session, dir)) = session("none") else {
        return;
    };
    let e = fails(&rate(&dir, &["--user", "x"]));
    assert!(e.contains("--none"), "{e}");
    assert!(!dir.join("generations/gen-001/ratings/x.json").exists());
    assert!(session.next(false).is_err(), "still unrated");
    ok(rate(&dir, &["--user", "x", "--none"]));
    let json = std::fs::read_to_string(dir.join("generations/gen-001/ratings/x.json")).unwrap();
    assert!(json.contains("\"none\": true"), "{json}");
    let e = fails(&rate(
        &dir,
        &["--user", "x", "--none", "--collect", "g001-01"],
    ));
    assert!(e.contains("--none"), "{e}");
    assert_eq!(session.next(false).unwrap(), 2);
}

#[test]
fn import_reads_quoted_fields_and_a_bom_and_names_bad_lines() {
    let Some((_, dir)) = session("import") else {
        return;
    };
    let ratings = dir.join("generations/gen-001/ratings");
    let out = ok(rate(
        &dir,
        &["--import", s(&corpus("ratings-quoted-bom.csv"))],
    ));
    drop(out);
    let ann = std::fs::read_to_string(ratings.join("ann.json")).unwrap();
    assert!(ann.contains("g001-01"), "{ann}");
    let bob = std::fs::read_to_string(ratings.join("bob.json")).unwrap();
    assert!(bob.contains("\"save\": [\n    \"g001-02\""), "{bob}");
    let cat = std::fs::read_to_string(ratings.join("cat.json")).unwrap();
    assert!(cat.contains("\"none\": true"), "{cat}");
    for file in ["ratings-empty.csv", "ratings-header-only.csv"] {
        let e = fails(&rate(&dir, &["--import", s(&corpus(file))]));
        assert!(e.contains("no ratings"), "{file}: {e}");
    }
    let e = fails(&rate(
        &dir,
        &["--import", s(&corpus("ratings-unknown-ids.csv"))],
    ));
    assert!(e.contains("line 3: id \"g001-99\""), "{e}");
    assert!(
        e.contains("line 4: id \"g002-01\" belongs to generation 2"),
        "{e}"
    );
}

#[test]
fn importing_many_users_takes_linear_time() {
    let Some((_, dir)) = session("import-many") else {
        return;
    };
    let csv = dir.join("many.csv");
    let text: String = (0..1500)
        .map(|u| format!("user{u},g001-0{},collect\n", u % 6 + 1))
        .collect();
    std::fs::write(&csv, text).unwrap();
    let start = Instant::now();
    ok(facevo_within(
        &["session", "rate", s(&dir), "--import", s(&csv)],
        Duration::from_secs(60),
    ));
    let took = start.elapsed();
    assert!(took < Duration::from_secs(20), "1500 users took {took:?}");
}

#[test]
fn manifest_merge_names_what_is_wrong_with_its_folder() {
    let (dir, pop) = one_individual("merge-folder");
    for (folder, expected) in [
        (dir.join("missing"), "No such file or directory"),
        (pop.clone(), "not a directory"),
    ] {
        let e = fails(&facevo(&["manifest", "merge", s(&folder)]));
        assert!(e.contains(expected), "{e}");
        assert!(e.contains("the folder the shards rendered into"), "{e}");
    }
}

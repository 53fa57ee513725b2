//! The foundation's CLI contract: `random` and `inspect`, and population errors.

use std::process::{Command, Output};

fn facevo(args: &[&str], stdin: Option<&str>) -> Output {
    use std::io::Write;
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_facevo"));
    cmd.args(args)
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped());
    let mut child = cmd.spawn().expect("run facevo");
    let mut input = child.stdin.take().unwrap();
    input.write_all(stdin.unwrap_or("").as_bytes()).unwrap();
    drop(input);
    child.wait_with_output().unwrap()
}

fn tmpdir(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("facevo-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn random_is_byte_identical_per_seed_and_in_range() {
    let a = facevo(&["random", "-n", "10", "--seed", "7"], None);
    let b = facevo(&["random", "-n", "10", "--seed", "7"], None);
    let c = facevo(&["random", "-n", "10", "--seed", "8"], None);
    assert!(a.status.success());
    assert_eq!(a.stdout, b.stdout);
    assert_ne!(a.stdout, c.stdout);
    let inds = facevo::population::parse(std::str::from_utf8(&a.stdout).unwrap(), "out").unwrap();
    assert_eq!(inds.len(), 10);
    for ind in &inds {
        for (info, &v) in facevo::genome::layout().iter().zip(ind.chromosome.genes()) {
            assert!(info.accepts(v), "{} = {v}", info.name);
        }
    }
}

#[test]
fn random_writes_a_file_with_output() {
    let dir = tmpdir("random-o");
    let path = dir.join("pop.tsv");
    let out = facevo(
        &[
            "random",
            "-n",
            "2",
            "--seed",
            "1",
            "-o",
            path.to_str().unwrap(),
        ],
        None,
    );
    assert!(out.status.success() && out.stdout.is_empty());
    assert_eq!(facevo::population::read_file(&path).unwrap().len(), 2);
}

/// `random -o x.jsonl` and `users -o x.jsonl` write JSON Lines (`users` wrote the text format
/// into a file named `.jsonl`): the same individuals as the text file.
#[test]
fn random_and_users_write_json_lines_for_a_jsonl_name() {
    for (command, count, seed) in [("random", 3, "4"), ("users", 4, "2")] {
        let dir = tmpdir(&format!("{command}-jsonl"));
        let (jsonl, tsv) = (dir.join("pop.jsonl"), dir.join("pop.tsv"));
        for path in [&jsonl, &tsv] {
            let n = count.to_string();
            let args = [
                command,
                "-n",
                &n,
                "--seed",
                seed,
                "-o",
                path.to_str().unwrap(),
            ];
            assert!(facevo(&args, None).status.success(), "{command}");
        }
        let text = std::fs::read_to_string(&jsonl).unwrap();
        assert_eq!(text.lines().count(), count, "{command}: {text}");
        for line in text.lines() {
            let v: serde_json::Value = serde_json::from_str(line).expect("each line is JSON");
            assert_eq!(v["genes"].as_array().unwrap().len(), 134);
        }
        let read = |p: &std::path::Path| facevo::population::read_file(p).unwrap();
        let (a, b) = (read(&jsonl), read(&tsv));
        assert_eq!(a.len(), count);
        for (x, y) in a.iter().zip(&b) {
            assert_eq!((&x.id, x.chromosome.genes()), (&y.id, y.chromosome.genes()));
        }
    }
}

/// A chromosome line with the given (gene number, value) settings, everything else 0.
fn line(id: &str, set: &[(usize, f64)]) -> String {
    let mut g = vec![0.0; 134];
    for &(n, v) in set {
        g[n - 1] = v;
    }
    let vals: Vec<String> = g.iter().map(|v| v.to_string()).collect();
    format!("{id}\t{}\n", vals.join("\t"))
}

#[test]
fn inspect_json_frame_counts_match_hand_computed_cases() {
    // a: brow L, process 1: hold 0.2 → 2, move 0.35 → 4 (3.5 rounds up), return 1 with
    //    hold 0.1 → 1 and move 0.3 → 3: L = 10. Process 2 mouth move 0.5 → 5.
    //    Frames = 1 + 10 + 5 = 16.
    // b: all zero → 1 frame.
    // c: head 0.44 → 4 without return (return genes unused), frame cap 10; process 2 none.
    let text = line(
        "a",
        &[
            (38, 0.2),
            (39, 0.35),
            (40, 0.1),
            (41, 0.3),
            (42, 1.0),
            (59 + 67, 0.5),
        ],
    ) + &line("b", &[])
        + &line("c", &[(64, 0.44), (65, 0.9), (66, 0.9)]);
    let out = facevo(&["inspect", "-", "--json"], Some(&text));
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let recs: Vec<serde_json::Value> = std::str::from_utf8(&out.stdout)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let frames: Vec<u64> = recs.iter().map(|r| r["frames"].as_u64().unwrap()).collect();
    assert_eq!(frames, [16, 1, 5]);
    assert_eq!(recs[0]["phase1_frames"], 10);
    let brow = &recs[0]["parts"]["brow_l"]["process1"];
    assert_eq!(
        (brow["hold"].as_u64(), brow["move"].as_u64()),
        (Some(2), Some(4))
    );
    assert_eq!(
        (brow["hold_target"].as_u64(), brow["return"].as_u64()),
        (Some(1), Some(3))
    );
    assert_eq!(brow["returns"], true);
    assert_eq!(recs[2]["parts"]["head"]["process1"]["returns"], false);
    // Frame cap 20: 4 + 7 + 2 + 6 = 19 (no half to round up now), mouth 10.
    let out = facevo(
        &["inspect", "-", "--json", "--frame-cap", "20"],
        Some(&text),
    );
    let first: serde_json::Value = serde_json::from_str(
        std::str::from_utf8(&out.stdout)
            .unwrap()
            .lines()
            .next()
            .unwrap(),
    )
    .unwrap();
    assert_eq!(first["frames"], 1 + 19 + 10);
}

#[test]
fn a_bad_population_reports_every_problem_with_line_and_gene() {
    let dir = tmpdir("bad-pop");
    let path = dir.join("bad.tsv");
    let short: String =
        line("short", &[]).splitn(2, '\t').collect::<Vec<_>>()[0..1].join("") + "\t0\t0\n";
    let mut text = String::from("# a population with five problems\n");
    text += &line("ok", &[]);
    text += &short; // line 3: wrong gene count
    text += &line("nan", &[]).replace("\t0\t0\t0\n", "\t0\t0\tNaN\n"); // line 4: gene 134 NaN
    text += &line("range", &[(5, 1.5)]); // line 5
    text += &line("flag", &[(13, 0.5)]); // line 6
    text += &line("ok", &[]); // line 7: duplicate
    std::fs::write(&path, text).unwrap();
    let out = facevo(&["inspect", path.to_str().unwrap()], None);
    assert!(!out.status.success());
    assert!(out.stdout.is_empty());
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(err.contains("5 problems"), "{err}");
    for needle in [
        "bad.tsv:line 3: expected 134 gene values",
        "bad.tsv:line 4, column",
        "gene 134 (timing2.head.return) = NaN",
        "bad.tsv:line 5, column",
        "gene 5 (expr1.brow_l.x3) = 1.5: expected [-1, 1]",
        "gene 13 (expr1.brows.symmetric) = 0.5: expected 0 or 1",
        "bad.tsv:line 7: duplicate id \"ok\" (first used on line 2)",
    ] {
        assert!(err.contains(needle), "missing {needle:?} in:\n{err}");
    }
}

#[test]
fn every_command_has_help_with_an_example() {
    for cmd in ["random", "inspect"] {
        let out = facevo(&[cmd, "--help"], None);
        let text = String::from_utf8(out.stdout).unwrap();
        assert!(
            out.status.success() && text.contains("Examples:"),
            "{cmd}: {text}"
        );
    }
}

#[test]
fn an_unknown_adapter_is_named_with_the_flag_that_chooses_one() {
    let out = tmpdir("no-adapter");
    let run = facevo(
        &[
            "render",
            "--demo",
            "--adapter",
            "no-such-adapter-xyz",
            "-o",
            out.to_str().unwrap(),
        ],
        None,
    );
    assert_eq!(run.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(
        stderr.contains("no Vulkan adapter matches \"no-such-adapter-xyz\"")
            && stderr.contains("(choose with --adapter cpu|gpu|auto|NAME)"),
        "{stderr}"
    );
    assert!(
        std::fs::read_dir(&out).unwrap().next().is_none(),
        "nothing is written without a renderer"
    );
    // A folder the run made is taken back, so no empty folder is left for the next try.
    let new = out.join("new");
    let run = facevo(
        &["render", "--demo", "--adapter", "no-such-adapter-xyz", "-o"]
            .into_iter()
            .chain([new.to_str().unwrap()])
            .collect::<Vec<_>>(),
        None,
    );
    assert_eq!(run.status.code(), Some(1));
    assert!(!new.exists(), "an empty folder was left behind");
    let _ = std::fs::remove_dir_all(&out);
}

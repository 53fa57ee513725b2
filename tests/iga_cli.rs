//! The IGA commands: `users`, `evolve`, `experiment`.

mod common;
use common::cli::facevo;

use std::path::PathBuf;
use std::process::Output;

fn tmpdir(name: &str) -> PathBuf {
    common::cli::fresh_dir("iga", name)
}

fn ok(out: &Output) {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn users_are_a_reproducible_population_file() {
    let a = facevo(&["users", "--count", "100", "--seed", "3"]);
    let b = facevo(&["users", "--count", "100", "--seed", "3"]);
    let c = facevo(&["users", "--count", "100", "--seed", "4"]);
    ok(&a);
    assert_eq!(a.stdout, b.stdout);
    assert_ne!(a.stdout, c.stdout);
    let text = String::from_utf8(a.stdout).unwrap();
    assert!(text.starts_with("# facevo users --count 100 --seed 3"));
    let users = facevo::population::parse(&text, "users").unwrap();
    assert_eq!(users.len(), 100);
    assert_eq!(users[2].id, "user-003-surprised");
}

#[test]
fn a_bad_archetype_file_is_named_with_its_key() {
    let dir = tmpdir("arch");
    let path = dir.join("bad.json");
    std::fs::write(
        &path,
        r#"{"defaults": {"*": 0}, "noise": {"expression_sd": 0.1, "timing_sd": 0.1, "flag_flip": 0,
            "intensity_min": 1, "intensity_max": 1},
            "archetypes": [{"name": "x", "description": "d", "genes": {"expr1.mouth.smile": 1}}]}"#,
    )
    .unwrap();
    let out = facevo(&["users", "--archetypes", path.to_str().unwrap()]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("bad.json") && err.contains("expr1.mouth.smile"),
        "{err}"
    );
}

#[test]
fn evolve_writes_every_generation_and_the_metrics() {
    let dir = tmpdir("evolve");
    let users = dir.join("users.tsv");
    ok(&facevo(&[
        "users",
        "--count",
        "30",
        "--seed",
        "1",
        "-o",
        users.to_str().unwrap(),
    ]));
    let run = |out: &str| {
        facevo(&[
            "evolve",
            "--users",
            users.to_str().unwrap(),
            "--operator",
            "exclusion",
            "--s",
            "2",
            "--k",
            "0.4",
            "--f",
            "cos",
            "-N",
            "6",
            "-G",
            "7",
            "--pc",
            "1",
            "--pm",
            "0.2",
            "--seed",
            "5",
            "-o",
            out,
        ])
    };
    let a = dir.join("a");
    ok(&run(a.to_str().unwrap()));
    for g in 1..=7 {
        let pop = facevo::population::read_file(&a.join(format!("gen-{g:03}.tsv"))).unwrap();
        assert_eq!(pop.len(), 6);
        assert_eq!(pop[0].id, format!("g{g:03}-01"));
    }
    assert!(!a.join("gen-008.tsv").exists());
    let metrics = std::fs::read_to_string(a.join("metrics.csv")).unwrap();
    let lines: Vec<&str> = metrics.lines().collect();
    assert_eq!(
        lines[0],
        "generation,mean_f,max_f,sim_i,div,total_saves,total_collects"
    );
    assert_eq!(lines.len(), 8);
    assert!(lines[7].starts_with("7,"));
    // Same seed, same files.
    let b = dir.join("b");
    ok(&run(b.to_str().unwrap()));
    assert_eq!(
        std::fs::read(a.join("gen-007.tsv")).unwrap(),
        std::fs::read(b.join("gen-007.tsv")).unwrap()
    );
    assert_eq!(
        metrics,
        std::fs::read_to_string(b.join("metrics.csv")).unwrap()
    );
}

#[test]
fn evolve_refuses_bad_parameters_by_name() {
    let dir = tmpdir("evolve-bad");
    let out = facevo(&["evolve", "--k", "0", "-o", dir.to_str().unwrap()]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("k = 0"));
    let out = facevo(&["evolve", "--pm", "2", "-o", dir.to_str().unwrap()]);
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(
        e.contains("'--pm <PM>'") && e.contains("a number from 0 to 1"),
        "{e}"
    );
    let out = facevo(&[
        "evolve",
        "--users",
        "/nonexistent/users.tsv",
        "-o",
        dir.to_str().unwrap(),
    ]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("/nonexistent/users.tsv"));
}

#[test]
fn experiment_operators_writes_csv_svg_and_prints_table_4() {
    let dir = tmpdir("experiment");
    let out = facevo(&[
        "experiment",
        "operators",
        "--reps",
        "3",
        "--seed",
        "1",
        "-G",
        "10",
        "--threads",
        "2",
        "-o",
        dir.to_str().unwrap(),
    ]);
    ok(&out);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("Table 4") && stdout.contains("(188.50)"),
        "{stdout}"
    );
    for f in [
        "operators.csv",
        "operators.svg",
        "runs_above.csv",
        "table4.csv",
        "operators-runs-above-0.50.svg",
        "operators-runs-above-0.60.svg",
    ] {
        assert!(dir.join(f).exists(), "{f}");
    }
    let csv = std::fs::read_to_string(dir.join("operators.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 3 * 10);
    let runs_above = std::fs::read_to_string(dir.join("runs_above.csv")).unwrap();
    assert!(runs_above
        .lines()
        .nth(1)
        .unwrap()
        .starts_with("operators,1,uniform,"));
    let t4 = std::fs::read_to_string(dir.join("table4.csv")).unwrap();
    assert_eq!(t4.lines().count(), 3);
}

/// A shorter run into the folder of a longer one is refused before it writes anything: the
/// longer run's later generations would stay beside the new ones.
#[test]
fn evolve_refuses_a_folder_with_later_generations_of_another_run() {
    let dir = tmpdir("evolve-stale");
    let out = dir.join("run");
    let evolve = |g: &str, seed: &str| {
        facevo(&[
            "evolve",
            "-N",
            "4",
            "-G",
            g,
            "--seed",
            seed,
            "-q",
            "-o",
            out.to_str().unwrap(),
        ])
    };
    ok(&evolve("3", "1"));
    let before = std::fs::read(out.join("gen-001.tsv")).unwrap();
    let o = evolve("2", "2");
    assert!(!o.status.success());
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("holds gen-003.tsv from an earlier run"), "{e}");
    assert_eq!(std::fs::read(out.join("gen-001.tsv")).unwrap(), before);
    // As many generations or more replace every file.
    ok(&evolve("3", "2"));
    assert_ne!(std::fs::read(out.join("gen-001.tsv")).unwrap(), before);
    // A file it cannot write (a folder in its place) is found before the first generation.
    let replaced = std::fs::read(out.join("gen-001.tsv")).unwrap();
    std::fs::remove_file(out.join("metrics.csv")).unwrap();
    std::fs::create_dir(out.join("metrics.csv")).unwrap();
    let o = evolve("3", "3");
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && e.contains("metrics.csv is a directory"),
        "{e}"
    );
    assert_eq!(std::fs::read(out.join("gen-001.tsv")).unwrap(), replaced);
}

/// `--users` names a file of the output folder: the run refuses before it writes over it.
#[test]
fn evolve_never_writes_over_its_users_file() {
    let dir = tmpdir("evolve-users");
    let users = dir.join("gen-003.tsv");
    ok(&facevo(&[
        "users",
        "-n",
        "5",
        "--seed",
        "2",
        "-o",
        users.to_str().unwrap(),
    ]));
    let before = std::fs::read(&users).unwrap();
    let o = facevo(&[
        "evolve",
        "--users",
        users.to_str().unwrap(),
        "-N",
        "4",
        "-G",
        "4",
        "-q",
        "-o",
        dir.to_str().unwrap(),
    ]);
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && e.contains("users file"), "{e}");
    assert_eq!(std::fs::read(&users).unwrap(), before);
    assert!(!dir.join("gen-001.tsv").exists(), "nothing written");
}

#[test]
fn evolve_replaces_only_its_own_files_and_refuses_render_options_without_render() {
    let dir = tmpdir("evolve-foreign");
    let evolve = |more: &[&str]| {
        let args = [
            "evolve",
            "-N",
            "3",
            "-G",
            "2",
            "-q",
            "-o",
            dir.to_str().unwrap(),
        ];
        facevo(&[&args[..], more].concat())
    };
    let run = || evolve(&[]);
    ok(&run());
    ok(&run());
    for name in ["metrics.csv", "gen-002.tsv"] {
        let path = dir.join(name);
        let before = std::fs::read(dir.join("gen-001.tsv")).unwrap();
        let saved = std::fs::read(&path).unwrap();
        std::fs::write(&path, "a file of mine\n").unwrap();
        let o = run();
        let e = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{e}");
        assert!(
            e.contains(name) && e.contains("was not written by facevo evolve"),
            "{e}"
        );
        assert_eq!(std::fs::read(&path).unwrap(), b"a file of mine\n");
        assert_eq!(std::fs::read(dir.join("gen-001.tsv")).unwrap(), before);
        std::fs::write(&path, saved).unwrap();
    }
    // Render options act only with --render: alone they are a usage error, not ignored.
    for option in [["--size", "16"], ["--msaa", "1"], ["--frame-cap", "2"]] {
        let o = evolve(&option);
        let e = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{option:?}: {e}");
        assert!(e.contains("--render"), "{e}");
    }
}

/// An experiment into a folder of results made with other settings is refused; with the same
/// settings the folder's other experiments' rows stay in `runs_above.csv`.
#[test]
fn experiments_of_other_settings_never_mix_in_one_folder() {
    let dir = tmpdir("experiment-mix");
    let d = dir.to_str().unwrap();
    let run = |name: &str, seed: &str| {
        facevo(&[
            "experiment",
            name,
            "--reps",
            "2",
            "--seed",
            seed,
            "-G",
            "4",
            "-q",
            "-o",
            d,
        ])
    };
    ok(&run("all", "1"));
    let all = std::fs::read(dir.join("runs_above.csv")).unwrap();
    ok(&run("k-sweep", "1"));
    assert_eq!(std::fs::read(dir.join("runs_above.csv")).unwrap(), all);
    let o = run("operators", "9");
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && e.contains("seed 1 (now 9)"), "{e}");
    assert_eq!(std::fs::read(dir.join("runs_above.csv")).unwrap(), all);
    let record: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("experiment.json")).unwrap()).unwrap();
    assert_eq!(record["seed"], 1);
    assert_eq!(record["experiments"].as_array().unwrap().len(), 4);
    // Results without a record (an older facevo's) are not mixed with either.
    std::fs::remove_file(dir.join("experiment.json")).unwrap();
    let o = run("operators", "1");
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && e.contains("not recorded"), "{e}");
}

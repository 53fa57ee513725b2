//! Sessions end to end on lavapipe: new → two users rate → next, libraries, concurrent rates,
//! an interrupted `next`, and bad input that changes nothing.

mod common;
use common::cli::{facevo, gpu_available, TINY_SESSION};

use facevo::population::read_file;
use facevo::session::Session;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn ok(out: Output) -> Output {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

fn new_session(name: &str) -> Option<PathBuf> {
    let dir = std::env::temp_dir().join(format!("facevo-sess-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let d = dir.to_str().unwrap();
    let out = facevo(&[
        "session",
        "new",
        d,
        "--seed",
        "3",
        "-N",
        "6",
        "--size",
        "40",
        "--frame-cap",
        "2",
    ]);
    if !gpu_available(&out) {
        return None;
    }
    ok(out);
    Some(dir)
}

/// `facevo session rate DIR --user USER [choices…]`, which must succeed.
fn rate(dir: &Path, user: &str, choices: &[&str]) -> Output {
    let mut args = vec!["session", "rate", s(dir), "--user", user];
    args.extend(choices);
    ok(facevo(&args))
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn two_users_rate_and_the_next_generation_carries_the_fittest() {
    let Some(dir) = new_session("flow") else {
        return;
    };
    let render1 = dir.join("generations/gen-001/render");
    for f in ["manifest.json", "sheet.gif", "g001-01.gif", "g001-06.gif"] {
        assert!(render1.join(f).exists(), "{f}");
    }
    // F: g001-04 = 1 + 2 + 2·2 = 7, g001-02 = 2, g001-06 = 1.
    rate(
        &dir,
        "ann",
        &["--collect", "g001-02,g001-06", "--save", "g001-04"],
    );
    rate(&dir, "bob", &["--collect", "g001-02", "--save", "g001-04"]);
    let quiet = ok(facevo(&["session", "next", s(&dir), "-q"]));
    assert!(
        quiet.stderr.is_empty(),
        "-q: {}",
        String::from_utf8_lossy(&quiet.stderr)
    );
    let session = Session::open(&dir).unwrap();
    assert_eq!(session.generation(), 2);
    let gen1 = read_file(&session.population_path(1)).unwrap();
    let gen2 = read_file(&session.population_path(2)).unwrap();
    assert_eq!(gen2.len(), 6);
    assert_eq!(
        gen2[4].chromosome, gen1[3].chromosome,
        "fittest (g001-04) carried"
    );
    assert_eq!(
        gen2[5].chromosome, gen1[1].chromosome,
        "second (g001-02) carried"
    );
    let lineage = session.lineage(2).unwrap();
    assert!(lineage[..4].iter().all(|l| l.origin == "child"));
    assert!(dir.join("generations/gen-002/render/g002-06.gif").exists());
    let lib = read_file(&dir.join("users/ann.tsv")).unwrap();
    assert_eq!(
        lib.iter().map(|i| i.id.as_str()).collect::<Vec<_>>(),
        ["g001-04"]
    );
    let status = ok(facevo(&["session", "status", s(&dir), "--json"]));
    let v: serde_json::Value = serde_json::from_slice(&status.stdout).unwrap();
    assert_eq!(v["generation"], 2);
    assert_eq!(v["generations"][0]["ratings"].as_array().unwrap().len(), 2);
    let users = ok(facevo(&["users", "--from", s(&dir)]));
    let text = String::from_utf8(users.stdout).unwrap();
    assert_eq!(facevo::population::parse(&text, "users").unwrap().len(), 2);
    // Nobody rated generation 2: `next` refuses rather than evolving blindly.
    let again = facevo(&["session", "next", s(&dir), "-q"]);
    assert!(!again.status.success());
    assert!(String::from_utf8_lossy(&again.stderr).contains("no ratings yet"));
    assert_eq!(Session::open(&dir).unwrap().generation(), 2);
}

#[test]
fn concurrent_rates_both_survive_and_csv_imports() {
    let Some(dir) = new_session("concurrent") else {
        return;
    };
    let exe = env!("CARGO_BIN_EXE_facevo");
    let children: Vec<_> = ["ann", "bob", "cy", "dee"]
        .iter()
        .enumerate()
        .map(|(i, u)| {
            Command::new(exe)
                .args([
                    "session",
                    "rate",
                    s(&dir),
                    "--user",
                    u,
                    "--collect",
                    &format!("g001-0{}", i + 1),
                ])
                .spawn()
                .unwrap()
        })
        .collect();
    for mut c in children {
        assert!(c.wait().unwrap().success());
    }
    let session = Session::open(&dir).unwrap();
    assert_eq!(session.ratings(1).unwrap().len(), 4);
    let csv = dir.join("ui.csv");
    std::fs::write(
        &csv,
        "user,id,action\neve,g001-05,save\nann,g001-06,collect\n",
    )
    .unwrap();
    ok(facevo(&["session", "rate", s(&dir), "--import", s(&csv)]));
    let r = session.ratings(1).unwrap();
    assert_eq!(r.len(), 5);
    let ann = r.iter().find(|r| r.user == "ann").unwrap();
    assert_eq!(
        ann.collect,
        ["g001-06"],
        "rating again replaces the user's choices"
    );
}

#[test]
fn an_interrupted_next_is_finished_not_repeated() {
    let Some(dir) = new_session("crash") else {
        return;
    };
    rate(&dir, "ann", &["--collect", "g001-01"]);
    // Simulate a crash after the new population was written, before it was rendered.
    let session = Session::open(&dir).unwrap();
    assert_eq!(session.next(false).unwrap(), 2);
    let pop2 = std::fs::read(session.population_path(2)).unwrap();
    assert!(!session.is_rendered(2).unwrap());
    let out = ok(facevo(&["session", "next", s(&dir), "-q"]));
    assert!(String::from_utf8_lossy(&out.stderr).contains("was not fully rendered"));
    assert_eq!(session.generation(), 2, "recovery does not evolve again");
    assert_eq!(std::fs::read(session.population_path(2)).unwrap(), pop2);
    assert!(session.is_rendered(2).unwrap());
}

#[test]
fn bad_ratings_change_nothing() {
    let Some(dir) = new_session("bad") else {
        return;
    };
    let before = std::fs::read_dir(dir.join("generations/gen-001"))
        .unwrap()
        .count();
    for args in [
        vec!["--user", "../x", "--collect", "g001-01"],
        vec!["--user", "ann", "--collect", "g001-01,nope"],
        vec!["--user", "ann", "--save", "g002-01"],
    ] {
        let mut full = vec!["session", "rate", s(&dir)];
        full.extend(&args);
        let out = facevo(&full);
        let e = String::from_utf8_lossy(&out.stderr);
        assert_eq!(
            out.status.code(),
            Some(2),
            "a bad option value: {args:?}: {e}"
        );
        assert!(!e.is_empty());
    }
    assert_eq!(
        std::fs::read_dir(dir.join("generations/gen-001"))
            .unwrap()
            .count(),
        before
    );
    assert!(!dir.join("users/ann.tsv").exists());
    let out = facevo(&["session", "new", s(&dir), "--seed", "1"]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("already holds a session"));
}

/// A committed generation edited by hand is refused, naming the file and the individual: an
/// id of another generation would file ratings under it, and changed genes would be bred
/// although people rated the animation rendered before the edit.
#[test]
fn a_hand_edited_generation_is_refused() {
    let Some(dir) = new_session("edited") else {
        return;
    };
    let pop = dir.join("generations/gen-001/population.tsv");
    let original = std::fs::read_to_string(&pop).unwrap();
    std::fs::write(&pop, original.replace("\ng001-02\t", "\ng002-02\t")).unwrap();
    for args in [
        vec!["session", "status", s(&dir)],
        vec![
            "session",
            "rate",
            s(&dir),
            "--user",
            "ann",
            "--collect",
            "g002-02",
        ],
    ] {
        let out = facevo(&args);
        let e = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{args:?}");
        assert!(
            e.contains("population.tsv") && e.contains("\"g002-02\": expected \"g001-02\""),
            "{args:?}: {e}"
        );
    }
    assert!(!dir.join("users/ann.tsv").exists());
    // One gene of g001-04 nudged: the generation is not bred (nor re-rendered) from it, and
    // the status says so too.
    let mut lines: Vec<String> = original.lines().map(String::from).collect();
    let row = lines
        .iter()
        .position(|l| l.starts_with("g001-04\t"))
        .unwrap();
    let mut fields: Vec<String> = lines[row].split('\t').map(String::from).collect();
    let gene: f64 = fields[1].parse().unwrap();
    fields[1] = format!(
        "{}",
        if gene > 0.0 {
            gene - 0.001
        } else {
            gene + 0.001
        }
    );
    lines[row] = fields.join("\t");
    std::fs::write(&pop, lines.join("\n") + "\n").unwrap();
    assert!(!facevo(&["session", "status", s(&dir)]).status.success());
    let out = facevo(&["session", "next", s(&dir), "--allow-unrated", "-q"]);
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(
        e.contains("g001-04's genes differ from those the session wrote"),
        "{e}"
    );
    assert!(!dir.join("generations/gen-002").exists());
    std::fs::write(&pop, &original).unwrap();
    ok(facevo(&[
        "session",
        "next",
        s(&dir),
        "--allow-unrated",
        "-q",
    ]));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn rate_and_next_answer_in_json() {
    let Some(dir) = new_session("json") else {
        return;
    };
    let json = |out: Output| -> serde_json::Value {
        serde_json::from_slice(&ok(out).stdout).expect("one JSON object on stdout")
    };
    let rated = json(facevo(&[
        "session",
        "rate",
        s(&dir),
        "--user",
        "ann",
        "--save",
        "g001-02",
        "--json",
    ]));
    let r = &rated["ratings"][0];
    assert_eq!(r["user"], "ann");
    assert_eq!(r["generation"], 1);
    assert_eq!(r["save"], serde_json::json!(["g001-02"]));
    assert_eq!(
        r["collect"],
        serde_json::json!(["g001-02"]),
        "a save is a collect"
    );
    let next = json(facevo(&["session", "next", s(&dir), "--json", "-q"]));
    assert_eq!(next["generation"], 2);
    assert_eq!(next["bred"], true);
    let render_dir = PathBuf::from(next["render_dir"].as_str().unwrap());
    assert!(render_dir.join("sheet.gif").exists());
    // The library's message carries no flag; the CLI names it.
    let unrated = facevo(&["session", "next", s(&dir)]);
    assert!(!unrated.status.success());
    let e = String::from_utf8_lossy(&unrated.stderr);
    assert!(
        e.contains("no ratings yet") && e.contains("--allow-unrated"),
        "{e}"
    );
}

/// A `session new` or `study new` whose first generation cannot be rendered (here: no such adapter) leaves
/// nothing behind, in a new folder and in an empty one, so the same command can be run again.
#[test]
fn a_session_whose_first_render_fails_is_not_left_half_made() {
    let root = common::cli::fresh_dir("session", "undo");
    std::fs::create_dir_all(root.join("empty")).unwrap();
    for (dir, existed) in [(root.join("new"), false), (root.join("empty"), true)] {
        let dir_arg = s(&dir);
        let bad = ["--adapter", "no-such-adapter"];
        let args = [
            &["session", "new", dir_arg, "--seed", "1"][..],
            &TINY_SESSION,
            &bad,
        ]
        .concat();
        let out = facevo(&args);
        assert!(!out.status.success());
        let e = String::from_utf8_lossy(&out.stderr);
        assert!(e.contains("the session was not created"), "{e}");
        if existed {
            assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0, "{e}");
        } else {
            assert!(!dir.exists(), "{e}");
        }
    }
    // The same for a study.
    let study = root.join("study");
    let bad = ["--adapter", "no-such-adapter"];
    let args = [
        &["study", "new", s(&study), "--arms", "uniform"][..],
        &TINY_SESSION,
        &bad,
    ]
    .concat();
    let out = facevo(&args);
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(e.contains("the study was not created"), "{e}");
    assert!(!study.exists());
    let _ = std::fs::remove_dir_all(&root);
}

//! Session state machine tests (no rendering: the CLI test renders on lavapipe).

use super::*;

fn settings(seed: u64) -> SessionSettings {
    SessionSettings::new(
        seed,
        6,
        OperatorSettings::paper("exclusion"),
        SessionRender::new(64, 64, 4),
    )
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("facevo-session-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn ids(v: &[&str]) -> Vec<String> {
    v.iter().map(|s| s.to_string()).collect()
}

#[test]
fn new_rate_next_carries_the_two_fittest_and_fills_libraries() {
    let dir = tmp("flow");
    let s = Session::create(&dir, settings(5)).unwrap();
    assert_eq!(s.generation(), 1);
    let pop1 = s.population(1).unwrap();
    assert_eq!(pop1.len(), 6);
    assert_eq!(pop1[0].id, "g001-01");
    // Fitness: 03 → 2 + 2·2 = 6 (both save), 05 → 1 + 0 = 1 … 01 → 2 (two collects).
    s.rate("ann", &ids(&["g001-01", "g001-05"]), &ids(&["g001-03"]))
        .unwrap();
    s.rate("bob", &ids(&["g001-01"]), &ids(&["g001-03"]))
        .unwrap();
    assert_eq!(s.next(false).unwrap(), 2);
    let pop2 = s.population(2).unwrap();
    assert_eq!(pop2.len(), 6);
    assert_eq!(pop2[4].chromosome, pop1[2].chromosome);
    assert_eq!(pop2[5].chromosome, pop1[0].chromosome);
    let lineage = s.lineage(2).unwrap();
    assert_eq!(lineage[4].from.as_deref(), Some("g001-03"));
    assert_eq!(lineage[0].origin, "child");
    // Children differ from every parent (crossover + mutation).
    for child in &pop2[..4] {
        assert!(pop1.iter().all(|p| p.chromosome != child.chromosome));
    }
    let lib = population::read_file(&s.library_path("ann")).unwrap();
    assert_eq!(lib.len(), 1);
    assert_eq!(lib[0].id, "g001-03");
    assert_eq!(s.library_users().unwrap().len(), 2);
    let status = s.status().unwrap();
    assert_eq!(status.len(), 2);
    let counts: Vec<(&str, usize, usize)> = (status[0].ratings.iter())
        .map(|r| (r.user.as_str(), r.collect.len(), r.save.len()))
        .collect();
    assert_eq!(counts, vec![("ann", 3, 1), ("bob", 2, 1)]);
    // F = c + 2v summed over users (eq 10), its mean and maximum over the population.
    let f = fitness(&s.population_ids(1).unwrap(), &s.ratings(1).unwrap());
    assert_eq!(
        status[0].f_max,
        Some(f.iter().cloned().fold(f64::MIN, f64::max))
    );
    assert_eq!(
        status[0].f_mean,
        Some(f.iter().sum::<f64>() / f.len() as f64)
    );
    assert_eq!(
        (status[1].f_mean, status[1].f_max),
        (None, None),
        "not rated"
    );
}

#[test]
fn bad_input_changes_nothing() {
    let dir = tmp("bad");
    let s = Session::create(&dir, settings(1)).unwrap();
    let before = std::fs::read_dir(s.generation_dir(1)).unwrap().count();
    assert!(matches!(
        s.rate("../evil", &ids(&["g001-01"]), &[]),
        Err(SessionError::BadUser(_))
    ));
    let e = s
        .rate("ann", &ids(&["g001-01", "g001-99"]), &[])
        .unwrap_err();
    assert!(
        e.to_string().contains("\"g001-99\" is not in generation 1"),
        "{e}"
    );
    let e = s.rate("ann", &ids(&["g002-01"]), &[]).unwrap_err();
    assert!(
        e.to_string()
            .contains("belongs to generation 2; the current generation is 1"),
        "{e}"
    );
    assert_eq!(
        std::fs::read_dir(s.generation_dir(1)).unwrap().count(),
        before
    );
    assert!(s.ratings(1).unwrap().is_empty());
    assert!(matches!(s.next(false), Err(SessionError::Unrated(1))));
    assert_eq!(s.generation(), 1);
    assert!(matches!(
        Session::create(&dir, settings(1)),
        Err(SessionError::IsSession(_))
    ));
    // Any other folder with files in it is only "not empty".
    assert!(matches!(
        Session::create(&s.generation_dir(1), settings(1)),
        Err(SessionError::Exists(_))
    ));
    let csv = dir.join("r.csv");
    std::fs::write(&csv, "ann,g001-01,collect\nbob,g001-77,save\n").unwrap();
    assert!(s.import_ratings(&csv).is_err());
    assert!(
        s.ratings(1).unwrap().is_empty(),
        "a bad CSV imports nothing"
    );
}

#[test]
fn rating_again_replaces_and_next_twice_evolves_once_per_generation() {
    let dir = tmp("twice");
    let s = Session::create(&dir, settings(9)).unwrap();
    s.rate("ann", &ids(&["g001-01"]), &ids(&["g001-02"]))
        .unwrap();
    s.rate("ann", &ids(&["g001-04"]), &[]).unwrap();
    let r = s.ratings(1).unwrap();
    assert_eq!(r.len(), 1);
    assert_eq!(r[0].collect, ids(&["g001-04"]));
    let lib = std::fs::read_to_string(s.library_path("ann")).unwrap();
    assert!(
        !lib.contains("g001-02"),
        "a replaced save leaves the library"
    );
    assert_eq!(s.next(false).unwrap(), 2);
    // Generation 2 has no ratings: a second `next` refuses instead of evolving again.
    assert!(matches!(s.next(false), Err(SessionError::Unrated(2))));
    assert_eq!(s.generation(), 2);
}

#[test]
fn the_same_seed_and_ratings_give_the_same_next_generation() {
    let (a, b) = (tmp("det-a"), tmp("det-b"));
    let pops: Vec<_> = [a, b]
        .iter()
        .map(|d| {
            let s = Session::create(d, settings(3)).unwrap();
            s.rate("ann", &ids(&["g001-02"]), &ids(&["g001-06"]))
                .unwrap();
            s.next(false).unwrap();
            std::fs::read(s.population_path(2)).unwrap()
        })
        .collect();
    assert_eq!(pops[0], pops[1]);
}

#[test]
fn concurrent_raters_both_survive() {
    let dir = tmp("concurrent");
    let s = Session::create(&dir, settings(2)).unwrap();
    let handles: Vec<_> = (0..8)
        .map(|k| {
            let s = s.clone();
            std::thread::spawn(move || {
                let id = format!("g001-0{}", k % 6 + 1);
                s.rate(&format!("user{k}"), &[id], &[]).unwrap();
            })
        })
        .collect();
    for h in handles {
        h.join().unwrap();
    }
    assert_eq!(s.ratings(1).unwrap().len(), 8);
}

#[test]
fn an_interrupted_next_recovers() {
    // A crash after the population file but before rendering leaves a valid generation 2;
    // one before the population file leaves generation 1 as it was.
    let dir = tmp("crash");
    let s = Session::create(&dir, settings(4)).unwrap();
    s.rate("ann", &ids(&["g001-01"]), &[]).unwrap();
    std::fs::create_dir_all(s.generation_dir(2)).unwrap();
    std::fs::write(s.generation_dir(2).join("lineage.json"), "[]").unwrap();
    assert_eq!(Session::open(&dir).unwrap().generation(), 1);
    assert_eq!(s.next(false).unwrap(), 2);
    let reopened = Session::open(&dir).unwrap();
    assert_eq!(reopened.generation(), 2);
    assert_eq!(reopened.population(2).unwrap().len(), 6);
}

#[test]
fn an_import_reports_every_problem_of_every_line_at_once() {
    let dir = tmp("import-all");
    let s = Session::create(&dir, settings(3)).unwrap();
    let csv = dir.join("r.csv");
    std::fs::write(
        &csv,
        "gus,g001-01,save\ngus,,none\nhal,g002-01,collect\n../x,g001-01,save\n\
         ivy,g001-01,like\nivy,g001-01\n",
    )
    .unwrap();
    let e = s.import_ratings(&csv).unwrap_err().to_string();
    let lines: Vec<&str> = e.lines().collect();
    let at = |n: usize| format!("r.csv:line {n}: ");
    assert_eq!(lines.len(), 5, "{e}");
    for (k, (n, what)) in [
        (2, "liked none, but chose on line 1"),
        (3, "belongs to generation 2"),
        (4, "user name"),
        (5, "action \"like\""),
        (6, "expected 3 fields"),
    ]
    .into_iter()
    .enumerate()
    {
        assert!(
            lines[k].contains(&at(n)) && lines[k].contains(what),
            "{n}: {e}"
        );
    }
    assert!(s.ratings(1).unwrap().is_empty(), "nothing is written");
    // A bad action is that line's only problem: not a "none" that contradicts choices.
    std::fs::write(&csv, "ivy,g001-01,like\nivy,g001-02,collect\n").unwrap();
    let e = s.import_ratings(&csv).unwrap_err().to_string();
    assert_eq!(e.lines().count(), 1, "{e}");
    assert!(e.contains("r.csv:line 1: action \"like\""), "{e}");
}

#[test]
fn unusable_rating_files_are_counted_as_files_with_every_problem_listed() {
    let dir = tmp("bad-files");
    let s = Session::create(&dir, settings(3)).unwrap();
    let ratings = s.generation_dir(1).join("ratings");
    std::fs::create_dir_all(&ratings).unwrap();
    // Two problems in one file (another user, another generation), one in the other.
    let other = r#"{"user": "bob", "generation": 2, "collect": ["g001-01"], "save": []}"#;
    std::fs::write(ratings.join("ann.json"), other).unwrap();
    std::fs::write(ratings.join("cat.json"), "not json").unwrap();
    let e = s.next(false).unwrap_err().to_string();
    assert!(e.starts_with("2 unusable rating files"), "{e}");
    assert_eq!(e.lines().count(), 4, "a line per problem: {e}");
    assert!(e.contains("ann.json: ") && e.contains("cat.json: "), "{e}");
}

#[test]
fn a_generation_of_another_size_than_the_settings_is_refused() {
    // session.json edited to another population_size (or a population file cut short) would
    // otherwise breed a generation of the file's size.
    let dir = tmp("size");
    let s = Session::create(&dir, settings(2)).unwrap();
    s.rate("ann", &ids(&["g001-01"]), &[]).unwrap();
    let path = dir.join("session.json");
    let text = std::fs::read_to_string(&path).unwrap();
    let edited = text.replace("\"population_size\": 6", "\"population_size\": 8");
    assert_ne!(text, edited);
    std::fs::write(&path, edited).unwrap();
    let s = Session::open(&dir).unwrap();
    let e = s.next(false).unwrap_err().to_string();
    assert!(
        e.contains("gen-001") && e.contains("population.tsv") && e.contains("6 individuals"),
        "{e}"
    );
    assert!(e.contains("population_size is 8"), "{e}");
    assert_eq!(s.generation(), 1, "nothing bred");
    assert!(s.status().is_err());
}

#[test]
fn settings_ranges_are_the_command_lines() {
    assert_eq!(settings(1).validate(), Ok(()));
    let with = |f: &dyn Fn(&mut SessionSettings)| {
        let mut s = settings(1);
        f(&mut s);
        s.validate()
    };
    // A session writes GIFs: at most 50 frames per second, as `--fps` allows for GIFs.
    let e = with(&|s| s.render.fps = 60).unwrap_err();
    assert!(e.contains("render.fps = 60") && e.contains("1..=50"), "{e}");
    assert!(with(&|s| s.render.fps = 50).is_ok());
    let e = with(&|s| s.render.frame_cap = 1001).unwrap_err();
    assert!(
        e.contains("frame_cap = 1001") && e.contains("1..=1000"),
        "{e}"
    );
    assert!(with(&|s| s.population_size = 1000).is_ok());
    assert!(with(&|s| s.population_size = 1001).is_err());
    let e = with(&|s| s.operator.kind = "swap".into()).unwrap_err();
    assert!(e.starts_with("operator.kind") && e.contains("swap"), "{e}");
    let e = with(&|s| s.operator.f = "tan".into()).unwrap_err();
    assert!(e.starts_with("operator.f") && e.contains("tan"), "{e}");
    // f matters only for exclusion zones.
    assert!(with(&|s| {
        s.operator.kind = "uniform".into();
        s.operator.f = "tan".into();
    })
    .is_ok());
}

/// Two ratings of one user at once (two UIs on one session): the library is always the one of
/// the rating that stays (it could follow the other one).
#[test]
fn one_user_rated_twice_at_once_keeps_library_and_rating_together() {
    let dir = tmp("one-user-at-once");
    let s = Session::create(&dir, settings(5)).unwrap();
    let pop = s.population(1).unwrap();
    let (a, b) = (pop[0].id.clone(), pop[1].id.clone());
    let choices = [vec![a.clone()], vec![b.clone()]];
    for round in 0..40 {
        let barrier = std::sync::Barrier::new(2);
        std::thread::scope(|t| {
            for save in &choices {
                let (s, barrier) = (&s, &barrier);
                t.spawn(move || {
                    barrier.wait();
                    s.rate("ann", &[], save).unwrap();
                });
            }
        });
        let rating = &s.ratings(1).unwrap()[0];
        let library = population::read_file(&s.library_path("ann")).unwrap();
        let ids: Vec<&str> = library.iter().map(|i| i.id.as_str()).collect();
        assert_eq!(ids, [rating.save[0].as_str()], "round {round}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

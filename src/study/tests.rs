//! Study state tests (no rendering: `tests/study_server.rs` renders on lavapipe).

use super::*;
use crate::session::{OperatorSettings, SessionRender};

fn template(seed: u64) -> SessionSettings {
    SessionSettings::new(
        seed,
        4,
        OperatorSettings::paper("uniform"),
        SessionRender::new(32, 32, 2),
    )
}

fn arms() -> Vec<String> {
    ["uniform", "exclusion", "shared"]
        .map(String::from)
        .to_vec()
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("facevo-study-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn names(v: &[&str]) -> Vec<String> {
    v.iter().map(|s| s.to_string()).collect()
}

#[test]
fn tokens_are_128_bit_hex_and_differ() {
    let a = new_token().unwrap();
    let b = new_token().unwrap();
    assert_eq!(a.len(), 32);
    assert!(a.chars().all(|c| c.is_ascii_hexdigit()));
    assert_ne!(a, b);
}

#[test]
fn rfc3339_matches_known_instants() {
    assert_eq!(rfc3339(0), "1970-01-01T00:00:00.000Z");
    assert_eq!(rfc3339(951_782_400_123), "2000-02-29T00:00:00.123Z");
    assert_eq!(rfc3339(1_797_336_000_000), "2026-12-15T12:00:00.000Z");
}

#[test]
fn arms_share_generation_1_and_each_participant_sees_a_stable_shuffle() {
    let dir = tmp("cards");
    let study = Study::create(&dir, &arms(), &template(5)).unwrap();
    // Generation 1 is one population shown once: every card is held by all three arms.
    let cards = study.cards(1).unwrap();
    assert_eq!(cards.len(), 4);
    assert!(cards.iter().all(|c| c.members.len() == 3));
    let ann = study.card_view("ann", 1).unwrap();
    assert_eq!(ann, study.card_view("ann", 1).unwrap());
    let orders: BTreeSet<Vec<String>> = ["ann", "bob", "cat", "dan", "eve"]
        .iter()
        .map(|p| {
            let v = study.card_view(p, 1).unwrap();
            v.cards.iter().map(|c| c.members[0].1.clone()).collect()
        })
        .collect();
    assert!(orders.len() > 1, "every participant got the same order");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn submits_are_validated_stored_replaced_and_exported() {
    let dir = tmp("submit");
    let study = Study::create(&dir, &arms(), &template(6)).unwrap();
    let invited = study.invite(&names(&["ann", "bob"])).unwrap();
    assert_eq!(invited.len(), 2);
    assert!(matches!(
        study.invite(&names(&["ann"])),
        Err(StudyError::AlreadyInvited(_))
    ));
    assert!(matches!(
        study.invite(&names(&["cat", "cat"])),
        Err(StudyError::NamedTwice(_))
    ));
    assert!(matches!(
        study.invite(&names(&["../x"])),
        Err(StudyError::BadName(_))
    ));
    let view = study.card_view("ann", 1).unwrap();
    let collect = view.resolve(&[1, 2]).unwrap();
    let save = view.resolve(&[2]).unwrap();
    assert!(view.resolve(&[5]).is_err() && view.resolve(&[0]).is_err());
    let s = study.submit("ann", 1, &collect, &save).unwrap();
    assert_eq!(view.numbers_of(&s), (vec![1, 2], vec![2]));
    // Every arm holds the same rating (the cards are shared in generation 1).
    for arm in study.arms() {
        let r = arm.ratings(1).unwrap();
        assert_eq!((r[0].collect.len(), r[0].save.len()), (2, 1));
    }
    // Bob submits nothing: liked none, in every arm.
    study.submit("bob", 1, &[], &[]).unwrap();
    assert!(study.arms()[0].ratings(1).unwrap()[1].none);
    assert!(study.all_submitted(1).unwrap());
    // Ann re-submits: only her choices change.
    study
        .submit("ann", 1, &view.resolve(&[3]).unwrap(), &[])
        .unwrap();
    let rows = study.export().unwrap();
    let ann: Vec<_> = rows.iter().filter(|r| r.participant == "ann").collect();
    assert_eq!(ann.len(), 3, "{rows:?}");
    assert!(ann.iter().all(|r| r.action == "collect"));
    assert_eq!(rows.iter().filter(|r| r.action == "none").count(), 3);
    let csv = export_csv(&rows);
    assert!(csv.starts_with("participant,arm,generation,id,action,time\n"));
    assert_eq!(csv.lines().count(), rows.len() + 1);
    // Wrong generation, unknown participant, unknown id, unknown arm.
    assert!(matches!(
        study.submit("ann", 2, &[], &[]),
        Err(StudyError::WrongGeneration {
            given: 2,
            current: 1
        })
    ));
    assert!(matches!(
        study.submit("zed", 1, &[], &[]),
        Err(StudyError::UnknownParticipant(_))
    ));
    let bad = [("uniform".to_string(), "g002-01".to_string())];
    assert!(matches!(
        study.submit("ann", 1, &bad, &[]),
        Err(StudyError::BadCards(_))
    ));
    let bad = [("nope".to_string(), "g001-01".to_string())];
    assert!(matches!(
        study.submit("ann", 1, &bad, &[]),
        Err(StudyError::BadCards(_))
    ));
    let m = study.metrics().unwrap();
    assert_eq!(m.len(), 3);
    assert_eq!(m[0].ratings, 2);
    assert_eq!(m[0].f_max, Some(1.0));
    assert!(chart_svg(&m, &arms(), Metric::FMean).contains("<polyline"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_submit_missing_from_an_arm_is_reapplied_on_open_and_a_started_advance_blocks_submits() {
    let dir = tmp("recover");
    let study = Study::create(&dir, &arms(), &template(7)).unwrap();
    study.invite(&names(&["ann"])).unwrap();
    let view = study.card_view("ann", 1).unwrap();
    study
        .submit("ann", 1, &view.resolve(&[1]).unwrap(), &[])
        .unwrap();
    // A crash after the submit file, before the arms' ratings: remove one arm's rating.
    std::fs::remove_file(dir.join("arms/shared/generations/gen-001/ratings/ann.json")).unwrap();
    let study = Study::open(&dir).unwrap();
    assert_eq!(study.arm("shared").unwrap().ratings(1).unwrap().len(), 1);
    // An advance that bred one arm and stopped: the study is still at generation 1 and
    // refuses submits until the advance finishes.
    study.arms()[0].next(false).unwrap();
    assert_eq!(study.generation().unwrap(), 1);
    assert!(study.advancing().unwrap());
    assert!(matches!(
        study.submit("ann", 1, &[], &[]),
        Err(StudyError::Advancing(2))
    ));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_arms_and_existing_directories_are_refused() {
    let dir = tmp("arms");
    assert!(matches!(
        Study::create(&dir, &names(&["uniform", "uniform"]), &template(1)),
        Err(StudyError::BadArms(_))
    ));
    assert!(matches!(
        Study::create(&dir, &names(&["gaussian"]), &template(1)),
        Err(StudyError::BadArms(_))
    ));
    assert!(matches!(
        Study::create(&dir, &[], &template(1)),
        Err(StudyError::BadArms(_))
    ));
    Study::create(&dir, &arms(), &template(1)).unwrap();
    assert!(matches!(
        Study::create(&dir, &arms(), &template(1)),
        Err(StudyError::Exists(_))
    ));
    assert!(matches!(
        Study::open(&dir.join("arms")),
        Err(StudyError::NotAStudy(_))
    ));
    let _ = std::fs::remove_dir_all(&dir);
}

/// An edited `secrets.json` is checked where it is read: a name that is not an id (it becomes
/// a file name under `submissions/`), a repeated name and a shared token are refused, naming
/// the entry; nothing is written.
#[test]
fn edited_secrets_with_a_path_as_name_or_shared_tokens_are_refused() {
    let dir = tmp("secrets");
    let study = Study::create(&dir, &arms(), &template(2)).unwrap();
    study.invite(&names(&["ann", "bob"])).unwrap();
    let path = dir.join("secrets.json");
    let good = std::fs::read_to_string(&path).unwrap();
    let secrets = study.secrets().unwrap();
    let edit = |f: &dyn Fn(&mut Secrets)| {
        let mut s = secrets.clone();
        f(&mut s);
        std::fs::write(&path, serde_json::to_string(&s).unwrap()).unwrap();
        let err = study.secrets().unwrap_err().to_string();
        assert!(err.contains("secrets.json"), "{err}");
        err
    };
    let err = edit(&|s| s.participants[1].name = "../../study".into());
    assert!(
        err.contains("participants[1].name") && err.contains("bad id"),
        "{err}"
    );
    let err = edit(&|s| s.participants[1].name = "ann".into());
    assert!(
        err.contains("participants[1].name \"ann\" is listed twice"),
        "{err}"
    );
    let err = edit(&|s| s.participants[1].token = s.participants[0].token.clone());
    assert!(err.contains("participants[1].token"), "{err}");
    let err = edit(&|s| s.participants[0].token = s.admin_token.clone());
    assert!(err.contains("participants[0].token"), "{err}");
    let err = edit(&|s| s.participants[0].token.clear());
    assert!(err.contains("is empty"), "{err}");
    // A committed generation no arm has reached is refused too.
    let state_path = dir.join("state.json");
    let state = std::fs::read_to_string(&state_path).unwrap();
    std::fs::write(
        &state_path,
        state.replace("\"generation\": 1", "\"generation\": 99"),
    )
    .unwrap();
    let err = Study::open(&dir).unwrap_err().to_string();
    assert!(err.contains("generation = 99: expected at most 1"), "{err}");
    std::fs::write(&state_path, state).unwrap();
    // Invites go through the same read: nothing is added to a bad file.
    let bad = std::fs::read_to_string(&path).unwrap();
    assert!(study.invite(&names(&["cat"])).is_err());
    assert_eq!(std::fs::read_to_string(&path).unwrap(), bad);
    std::fs::write(&path, good).unwrap();
    assert_eq!(study.secrets().unwrap(), secrets);
    let _ = std::fs::remove_dir_all(&dir);
}

/// Two windows of one participant's link submitting at the same instant: whichever submit
/// lands last, the stored submit (what the page shows and the export holds) and every arm's
/// rating (what F̄, F_max and breeding use) are the same choices.
#[test]
fn one_participant_submitting_from_two_windows_at_once_stays_consistent() {
    let dir = tmp("windows");
    let study = Study::create(&dir, &arms(), &template(8)).unwrap();
    study.invite(&names(&["ann"])).unwrap();
    let view = study.card_view("ann", 1).unwrap();
    let choices = [
        (view.resolve(&[1]).unwrap(), view.resolve(&[1]).unwrap()),
        (view.resolve(&[2, 3]).unwrap(), Vec::new()),
    ];
    for round in 0..40 {
        let barrier = std::sync::Barrier::new(2);
        std::thread::scope(|s| {
            for (collect, save) in &choices {
                let (study, barrier) = (&study, &barrier);
                s.spawn(move || {
                    barrier.wait();
                    study.submit("ann", 1, collect, save).unwrap();
                });
            }
        });
        let stored = study.submission(1, "ann").unwrap().unwrap();
        for (choice, session) in stored.arms.iter().zip(study.arms()) {
            let r = session.ratings(1).unwrap();
            assert_eq!(
                (&r[0].collect, &r[0].save),
                (&choice.collect, &choice.save),
                "round {round}, arm {}: the arm's rating is not the stored submit",
                choice.arm
            );
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// Settings only one arm uses (the exclusion zones' k) are checked for every arm before any
/// is written: the exclusion arm's bad k left a half-made study (arms/uniform) behind.
#[test]
fn settings_bad_for_one_arm_are_refused_before_any_arm_is_written() {
    let dir = tmp("bad-k");
    let mut t = template(3);
    t.operator.k = -1.0;
    let err = Study::create(&dir, &arms(), &t).unwrap_err();
    assert!(matches!(err, StudyError::BadSettings(_)), "{err}");
    assert!(
        err.to_string()
            .starts_with("arm exclusion: exclusion-zone k = -1"),
        "{err}"
    );
    assert!(!dir.exists(), "a refused study wrote {}", dir.display());
    // A problem of every arm is the template's: no arm named.
    let mut t = template(3);
    t.population_size = 2;
    let err = Study::create(&dir, &arms(), &t).unwrap_err();
    assert!(err.to_string().starts_with("population_size = 2"), "{err}");
    assert!(!dir.exists());
    let _ = std::fs::remove_dir_all(&dir);
}

use super::*;
use crate::genome::gene_by_name;
use crate::rng::seeded;

fn value(c: &Chromosome, name: &str) -> f64 {
    c.get(gene_by_name(name).unwrap().number)
}

fn file_with(archetype_genes: &str) -> String {
    format!(
        r#"{{"defaults": {{"*": 0}},
            "noise": {{"expression_sd": 0.1, "timing_sd": 0.1, "flag_flip": 0.0,
                       "intensity_min": 1, "intensity_max": 1}},
            "archetypes": [{{"name": "t", "description": "test", "genes": {archetype_genes}}}]}}"#
    )
}

#[test]
fn glob_by_hand() {
    assert!(glob_matches("expr*.mouth.y7", "expr1.mouth.y7"));
    assert!(glob_matches("expr*.mouth.y7", "expr2.mouth.y7"));
    assert!(!glob_matches("expr*.mouth.y7", "expr1.mouth.x7"));
    assert!(glob_matches("*", "timing1.head.return"));
    assert!(glob_matches("timing*.*.p1_move", "timing2.eye_l.p1_move"));
    assert!(!glob_matches("timing*.*.p1_move", "timing2.eye_l.p1_hold"));
    assert!(glob_matches("expr1.mouth.y7", "expr1.mouth.y7"));
    assert!(!glob_matches("expr1.mouth.y", "expr1.mouth.y7"));
}

#[test]
fn the_shipped_file_has_the_required_archetypes() {
    let set = ArchetypeSet::builtin();
    let names: Vec<&str> = set.archetypes.iter().map(|a| a.name.as_str()).collect();
    for want in [
        "happy",
        "sad",
        "surprised",
        "angry",
        "disgusted",
        "afraid",
        "smirk",
        "silly",
    ] {
        assert!(names.contains(&want), "missing {want}");
    }
    assert!(set.archetypes.iter().all(|a| a.description.len() > 40));
    // All distinct.
    for (i, a) in set.archetypes.iter().enumerate() {
        for b in &set.archetypes[i + 1..] {
            assert_ne!(a.chromosome, b.chromosome, "{} = {}", a.name, b.name);
        }
    }
}

#[test]
fn defaults_overrides_and_mirroring_in_the_shipped_file() {
    let set = ArchetypeSet::builtin();
    let happy = &set
        .archetypes
        .iter()
        .find(|a| a.name == "happy")
        .unwrap()
        .chromosome;
    // Narrower keys override broader ones.
    assert_eq!(value(happy, "expr1.mouth.y7"), 0.8);
    assert_eq!(value(happy, "expr2.mouth.y7"), 1.0);
    // Defaults.
    assert_eq!(value(happy, "timing1.brow_l.p1_hold"), 0.1);
    assert_eq!(value(happy, "timing1.mouth.p1_move"), 0.3);
    assert_eq!(value(happy, "expr1.mouth.symmetric"), 1.0);
    assert_eq!(value(happy, "expr1.head.pitch_on"), 0.0);
    assert_eq!(value(happy, "timing1.head.return"), 0.0);
    assert_eq!(value(happy, "timing2.head.return"), 1.0);
    // Mirrored right sides: mouth corner Δx negated, Δy kept; brows likewise; eyes copied.
    assert_eq!(value(happy, "expr1.mouth.x8"), -0.5);
    assert_eq!(value(happy, "expr1.mouth.y8"), 0.8);
    assert_eq!(value(happy, "expr1.brow_r.y5"), 0.25);
    assert_eq!(value(happy, "expr2.eye_r.closure"), 0.55);
    // An asymmetric archetype keeps its own right side.
    let smirk = &set
        .archetypes
        .iter()
        .find(|a| a.name == "smirk")
        .unwrap()
        .chromosome;
    assert_eq!(value(smirk, "expr1.mouth.symmetric"), 0.0);
    assert_eq!(value(smirk, "expr1.mouth.y8"), -0.1);
    assert_eq!(value(smirk, "expr1.eye_r.closure"), 0.0);
}

#[test]
fn unknown_names_and_bad_values_are_reported_with_their_key() {
    let e = ArchetypeSet::parse(&file_with(r#"{"expr1.mouth.y11": 0.2}"#), "a.json").unwrap_err();
    let msg = e.to_string();
    assert!(
        msg.contains("a.json") && msg.contains("expr1.mouth.y11"),
        "{msg}"
    );
    let e = ArchetypeSet::parse(&file_with(r#"{"expr*.mouth.y10": 0.8}"#), "a.json").unwrap_err();
    let msg = e.to_string();
    assert!(
        msg.contains("gene 28") && msg.contains("[-1, 0.5]"),
        "{msg}"
    );
    let e = ArchetypeSet::parse(&file_with(r#"{"expr1.head.yaw_on": 0.5}"#), "a.json").unwrap_err();
    assert!(e.to_string().contains("0 or 1"), "{e}");
    let e = ArchetypeSet::parse("{\"defaults\": {}}", "a.json").unwrap_err();
    assert!(matches!(e, ArchetypeError::Json { .. }), "{e}");
}

#[test]
fn users_are_reproducible_balanced_and_valid() {
    let set = ArchetypeSet::builtin();
    let a = set.draw_users(100, &mut seeded(1));
    let b = set.draw_users(100, &mut seeded(1));
    let c = set.draw_users(100, &mut seeded(2));
    assert_eq!(a, b);
    assert_ne!(a, c);
    assert_eq!(a[0].id, "user-001-happy");
    assert_eq!(a[1].id, "user-002-sad");
    let per = set.archetypes.len();
    for arch in &set.archetypes {
        let n = a
            .iter()
            .filter(|u| u.id.ends_with(&format!("-{}", arch.name)))
            .count();
        assert_eq!(n, 100 / per, "{}", arch.name);
    }
    for u in &a {
        assert!(Chromosome::check(u.chromosome.genes()).is_empty());
    }
}

#[test]
fn noise_without_spread_leaves_the_archetype() {
    let text = r#"{"defaults": {"*": 0},
        "noise": {"expression_sd": 0, "timing_sd": 0, "flag_flip": 0, "intensity_min": 1, "intensity_max": 1},
        "archetypes": [{"name": "t", "description": "test", "genes": {"expr1.mouth.y7": 0.5}}]}"#;
    let set = ArchetypeSet::parse(text, "t.json").unwrap();
    let users = set.draw_users(3, &mut seeded(3));
    assert!(users
        .iter()
        .all(|u| u.chromosome == set.archetypes[0].chromosome));
}

#[test]
fn inert_genes_follow_the_flags() {
    let mut c = Chromosome::neutral();
    let set = |c: &mut Chromosome, name: &str, v: f64| {
        c.set(gene_by_name(name).unwrap().number, v).unwrap()
    };
    set(&mut c, "expr1.mouth.symmetric", 1.0);
    set(&mut c, "expr1.head.yaw_on", 1.0);
    set(&mut c, "timing2.eye_l.return", 1.0);
    let inert = inert_genes(c.genes());
    let is = |name: &str| inert[gene_by_name(name).unwrap().number - 1];
    // Symmetric mouth: the right corner copies the left.
    assert!(is("expr1.mouth.x8") && is("expr1.mouth.y8") && !is("expr1.mouth.x7"));
    // Brows not symmetric here: both sides count.
    assert!(!is("expr1.brow_r.x4"));
    // Head axes: yaw is on, pitch and roll are not.
    assert!(!is("expr1.head.yaw") && is("expr1.head.pitch") && is("expr1.head.roll"));
    // Return genes: only eye_l of process 2 returns.
    assert!(
        !is("timing2.eye_l.p2_hold") && is("timing1.eye_l.p2_hold") && is("timing2.mouth.p2_move")
    );
    // Flags and P1 timing are never inert.
    assert!(!is("expr1.mouth.symmetric") && !is("timing1.mouth.p1_move"));
    // Mouth corner R (2) + head 1 pitch, roll (2) + head 2 all (3) + P2 genes of the 11
    // non-returning (process, part) pairs (22).
    assert_eq!(inert.iter().filter(|&&i| i).count(), 2 + 2 + 3 + 22);
}

use super::*;
use crate::iga::archetypes::ArchetypeSet;
use crate::rng::seeded;

fn users() -> SimulatedUsers {
    SimulatedUsers::from_individuals(&ArchetypeSet::builtin().draw_users(20, &mut seeded(4)))
        .unwrap()
}

fn short() -> EvolutionConfig {
    EvolutionConfig {
        generations: 12,
        ..EvolutionConfig::paper(MutationOperator::Uniform)
    }
}

#[test]
fn the_four_experiments_have_the_papers_settings() {
    let base = EvolutionConfig::paper(MutationOperator::Uniform);
    let labels = |n: &str| -> Vec<String> {
        experiment(n, &base)
            .unwrap()
            .settings
            .into_iter()
            .map(|s| s.label)
            .collect()
    };
    assert_eq!(labels("s-sweep"), ["s=0.5", "s=1", "s=2", "s=3", "s=4"]);
    assert_eq!(
        labels("k-sweep"),
        ["k=0.1", "k=0.2", "k=0.3", "k=0.4", "k=0.5", "k=0.6"]
    );
    assert_eq!(labels("f-sweep"), ["f=cos", "f=sin", "f=linear"]);
    assert_eq!(labels("operators"), ["uniform", "exclusion", "shared"]);
    let ops = experiment("operators", &base).unwrap();
    assert_eq!(
        ops.settings[1].config.breeding.operator,
        MutationOperator::ExclusionZones(ExclusionZones::PAPER)
    );
    assert!(experiment("t-sweep", &base).is_none());
    for n in EXPERIMENT_NAMES {
        assert!(experiment(n, &base).is_some());
    }
}

#[test]
fn mean_sd_by_hand() {
    let m = mean_sd([1.0, 2.0, 3.0, 6.0].into_iter());
    assert_eq!(m.mean, 3.0);
    // Squared deviations 4 + 1 + 0 + 9 = 14, over n − 1 = 3.
    assert!((m.sd.unwrap() - (14.0f64 / 3.0).sqrt()).abs() < 1e-12);
    assert_eq!(
        mean_sd([5.0].into_iter()),
        MeanSd {
            mean: 5.0,
            sd: None
        }
    );
}

#[test]
fn summaries_match_the_runs() {
    let exp = experiment("operators", &short()).unwrap();
    let runs = run_experiment(&exp, &users(), 3, 9, &|| {}).unwrap();
    assert_eq!(runs.runs.len(), 3);
    assert!(runs
        .runs
        .iter()
        .all(|r| r.len() == 3 && r.iter().all(|g| g.len() == 12)));
    let summary = runs.summary();
    let g5: Vec<f64> = runs.runs[0].iter().map(|r| r[4].sim_i).collect();
    assert!((summary[0][4].sim_i.mean - g5.iter().sum::<f64>() / 3.0).abs() < 1e-12);
    assert_eq!(
        summary[0][4].runs_above_050,
        g5.iter().filter(|&&v| v > 0.5).count()
    );
    let csv = runs.summary_csv();
    assert_eq!(csv.lines().count(), 1 + 3 * 12);
    assert!(csv.lines().nth(1).unwrap().starts_with("uniform,1,"));
    assert_eq!(runs.runs_above_rows().lines().count(), 3 * 12);
    // G = 12 reaches only Table 4's generations 5 and 10.
    let t4 = runs.table4_csv();
    assert_eq!(
        t4.lines().collect::<Vec<_>>()[0],
        "generation,uniform,exclusion,shared"
    );
    assert_eq!(t4.lines().count(), 3);
    assert!(runs.table4_text().contains("(158.02)"));
}

#[test]
fn one_repetition_leaves_the_sd_fields_empty() {
    let exp = experiment("f-sweep", &short()).unwrap();
    let runs = run_experiment(&exp, &users(), 1, 9, &|| {}).unwrap();
    let csv = runs.summary_csv();
    let row: Vec<&str> = csv.lines().nth(1).unwrap().split(',').collect();
    assert_eq!(row.len(), 14, "{csv}");
    for (i, field) in row.iter().enumerate().skip(2) {
        // Means at even columns, their sd (undefined for one run) after each.
        assert_eq!(field.is_empty(), i % 2 == 1, "column {i}: {field:?}");
    }
}

#[test]
fn same_seed_same_result_and_rep_r_shares_its_start() {
    let exp = experiment("f-sweep", &short()).unwrap();
    let u = users();
    let a = run_experiment(&exp, &u, 2, 3, &|| {}).unwrap();
    let b = run_experiment(&exp, &u, 2, 3, &|| {}).unwrap();
    assert_eq!(a, b);
    // Generation 1 is the same random population for every setting of one repetition.
    assert_eq!(a.runs[0][1][0], a.runs[2][1][0]);
    assert_ne!(a.runs[0][0][0], a.runs[0][1][0]);
}

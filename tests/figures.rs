//! The figures' drawing, called as a library (`edhdp::figures`); `reproduce` and `plot` are in
//! `program::figures`.

#[test]
fn small_multiples_give_each_beta_a_panel() {
    use edhdp::figures::{Band, CurveFigure, Curves};
    let band = |v: f64| Band {
        name: "eta".into(),
        median: vec![v; 10],
        q25: vec![v / 2.0; 10],
        q75: vec![v * 2.0; 10],
    };
    let fig = CurveFigure {
        figure: "fig4".into(),
        plant: "test".into(),
        setting: String::new(),
        seed: 0,
        curves: [0.0, 0.1, 1.0]
            .iter()
            .map(|&beta| Curves {
                beta,
                runs: 3,
                diverged: 0,
                bands: vec![band(1.0 + beta)],
            })
            .collect(),
    };
    let svg = edhdp::figures::svg::small_multiples(&fig, "t", "η", None, true).unwrap();
    for caption in ["β = 0", "β = 0.1 (dashed: β = 0)", "β = 1 (dashed: β = 0)"] {
        assert!(svg.contains(caption), "{caption}");
    }
}

/// The committed frontiers' verdicts (`results/paper/*/frontier.md`, and `frontier-cycles.md`
/// where it is committed) are what the code says of the committed frontier figures
/// (`frontier.json`, `frontier-cycles.json`): a change of the verdict's rules shows up
/// here, and `EDHDP_BLESS=1 cargo test --release --test tests committed_frontier` rewrites the
/// markdown from the figures, which `reproduce` would otherwise remake from scratch.
#[test]
fn committed_frontier_verdicts_are_the_codes() {
    use edhdp::figures::FrontierFigure;
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("results/paper");
    let mut checked = 0;
    for entry in std::fs::read_dir(&root).unwrap() {
        let dir = entry.unwrap().path();
        // At update budgets, and (on the physics plants) at cycle budgets.
        for name in ["frontier", "frontier-cycles"] {
            let json = dir.join(format!("{name}.json"));
            if !json.exists() {
                continue;
            }
            let fig: FrontierFigure =
                serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
            let want = fig.verdict_markdown();
            let md = dir.join(format!("{name}.md"));
            if std::env::var_os("EDHDP_BLESS").is_some() {
                std::fs::write(&md, &want).unwrap();
            }
            assert_eq!(
                std::fs::read_to_string(&md).unwrap(),
                want,
                "{}: rerun with EDHDP_BLESS=1, or `reproduce --parts frontier`",
                md.display()
            );
            checked += 1;
        }
    }
    assert!(checked >= 4, "{checked} frontiers");
}

/// A run of 100 steps with the given outcome, updates, training cycles and re-draws.
fn run(
    success: bool,
    updates: u64,
    cycles: Option<u64>,
    redraws: u64,
) -> edhdp::experiment::metrics::RunMetrics {
    let trials = 10;
    let redraw_trial = if redraws > 0 { 6 } else { 0 };
    edhdp::experiment::metrics::RunMetrics {
        steps: 100,
        trials,
        trials_since_redraw: trials - redraw_trial,
        last_trial_steps: 100,
        success,
        events: updates + 1,
        updates,
        event_ratio: (updates + 1) as f64 / 100.0,
        cost: 1.0,
        final_state_norm: 0.1,
        max_state_norm: 1.0,
        eta: 0.0,
        lr_violations: 0,
        diverged: false,
        divergence: None,
        redraws,
        redraw_trial: redraw_trial as u64,
        critic_cycles: cycles.map(|c| c / 2),
        actor_cycles: cycles.map(|c| c - c / 2),
        cycles_per_step: cycles.map(|c| c as f64 / 100.0),
    }
}

#[test]
fn the_frontier_matches_budgets_of_updates_or_of_cycles() {
    // periodic and paper spend the same updates per step (0.5) but paper three times the
    // cycles (30 per step against 10); value spends three times the updates for periodic's
    // cycles. At update budgets periodic meets paper, at cycle budgets it meets value.
    use edhdp::figures::{frontier_of, svg, Budget};
    let cell = |spec: &str, updates: u64, cycles: Option<u64>| {
        let runs: Vec<_> = (0..4).map(|i| run(i < 3, updates, cycles, 0)).collect();
        (spec.parse().unwrap(), runs)
    };
    let cells = [
        cell("periodic:2", 50, Some(1000)),
        cell("paper:0.1", 50, Some(3000)),
        cell("value:0.5", 150, Some(1000)),
    ];
    let refs: Vec<_> = cells
        .iter()
        .map(|(t, rs)| (*t, rs.iter().collect::<Vec<_>>()))
        .collect();
    let updates = frontier_of("cartpole", "test", &refs);
    assert_eq!(updates.budget, Budget::Updates);
    let point = |fig: &edhdp::figures::FrontierFigure, rule: &str| {
        fig.curves.iter().find(|c| c.rule == rule).unwrap().points[0].clone()
    };
    assert_eq!(point(&updates, "paper").cycles_per_step, Some(30.0));
    let md = updates.verdict_markdown();
    let row = md.lines().nth(2).unwrap();
    assert!(
        row.starts_with("| 0.500 |") && row.contains("paper:0.1 3/4"),
        "{md}"
    );
    assert!(!row.contains("value:0.5"), "{md}");

    let cycles = updates.at_budget(Budget::Cycles);
    assert_eq!(cycles.figure, "frontier-cycles");
    let md = cycles.verdict_markdown();
    let row = md.lines().nth(2).unwrap();
    assert!(
        row.starts_with("| 10.000 |") && row.contains("value:0.5 3/4"),
        "{md}"
    );
    assert!(!row.contains("paper:0.1"), "{md}");
    assert!(md.contains("training cycles per step"), "{md}");
    let drawn = svg::frontier(&cycles, "t").unwrap();
    assert!(drawn.starts_with("<svg") && drawn.contains("training cycles per step"));

    // Runs without their cycles (a schema-2 file): the cell has no cycle budget, not 0.
    let old = [cell("periodic:2", 50, None), cell("paper:0.1", 50, None)];
    let refs: Vec<_> = old
        .iter()
        .map(|(t, rs)| (*t, rs.iter().collect::<Vec<_>>()))
        .collect();
    let old = frontier_of("cartpole", "test", &refs).at_budget(Budget::Cycles);
    assert_eq!(point(&old, "periodic").cycles_per_step, None);
    assert!(!old.has_budget());
    let refused = svg::frontier(&old, "t").unwrap_err();
    assert!(refused.to_string().contains("schema 2"), "{refused}");
}

#[test]
fn table_ii_gives_the_share_of_successes_without_a_redraw() {
    use edhdp::algorithm::networks::Weights;
    use edhdp::experiment::runner::RunOutcome;
    let weights = Weights {
        critic_input: vec![],
        critic_output: vec![],
        actor_input: vec![],
        actor_output: vec![],
    };
    let outcome = |m| RunOutcome {
        seed: 0,
        initial_weights: Some(weights.clone()),
        final_weights: Some(weights.clone()),
        final_state: vec![],
        metrics: m,
    };
    // β = 0: three successes, two of them without a re-draw, and a failure; β = 0.1: two
    // successes, no re-draw.
    let runs = vec![
        vec![
            outcome(run(true, 99, Some(99), 0)),
            outcome(run(true, 99, Some(99), 2)),
            outcome(run(true, 99, Some(99), 0)),
            outcome(run(false, 99, Some(99), 1)),
        ],
        vec![
            outcome(run(true, 40, Some(40), 0)),
            outcome(run(true, 40, Some(40), 0)),
        ],
    ];
    let row = edhdp::figures::table_row("none", &[], &[0.0, 0.1], &runs);
    let c = &row.cells[0];
    assert_eq!((c.successes, c.successes_without_redraw), (3, 2));
    assert_eq!(c.without_redraw_share, 2.0 / 3.0);
    let (lo, hi) = edhdp::stats::wilson_interval(2, 3);
    assert_eq!(c.without_redraw_ci95, [lo, hi]);
    // Trials from the run's start (10 each), since the last re-draw (4 or 10) beside them.
    assert_eq!(c.mean_trials, 10.0);
    assert_eq!(c.mean_trials_since_redraw, Some(8.0));
    assert_eq!(row.cells[1].without_redraw_share, 1.0);
    let table = edhdp::figures::Table {
        table: "table2".into(),
        plant: "cartpole".into(),
        setting: String::new(),
        betas: vec![0.0, 0.1],
        rows: vec![row],
    };
    let md = table.markdown();
    assert!(
        md.contains(
            "3/4 ok, 10 trials (8 since the last re-draw), 67 % of successes without a \
             re-draw, 100 % updates/step"
        ),
        "{md}"
    );
    // Where no run re-drew, the trials are all since the start and no share is shown.
    assert!(md.contains("2/2 ok, 10 trials, 40 % updates/step"), "{md}");
}

/// The rliable-style aggregates of a results file (`edhdp::figures::aggregates`): the
/// configurations on every plant, their profiles and their table, the same bits every time.
#[test]
fn aggregates_across_plants_take_the_configurations_on_every_plant() {
    use edhdp::figures::aggregates::{across, aggregate_table, profile_figure, ProfileScore};
    let file = edhdp::results::read(std::path::Path::new(crate::SWEEP_V2)).unwrap();
    // A second plant: the same cells under another name, but without periodic:2.
    let mut cells = file.cells.clone();
    let mut twin = file.cells[0].clone();
    twin.config.plant = "pendulum".into();
    cells.push(twin.clone());
    let a = across(&cells).unwrap();
    assert_eq!(a.plants, ["cartpole", "pendulum"]);
    let names: Vec<&str> = a.configurations.iter().map(|c| c.0.as_str()).collect();
    assert_eq!(names, ["paper:0"], "periodic:2 is not on every plant");
    // One plant: both configurations, compared on it.
    let one = across(&file.cells).unwrap();
    assert_eq!(one.configurations.len(), 2);
    let table = aggregate_table(&one);
    assert_eq!(table, aggregate_table(&one), "seeded: the same bits");
    for t in &table.scores {
        assert_eq!(t.iqm.len(), 2);
        assert_eq!(t.improvement.len(), 1);
        let p = &t.improvement[0];
        assert!((0.0..=1.0).contains(&p.probability));
        assert!(
            p.ci95[0] <= p.probability && p.probability <= p.ci95[1],
            "{p:?}"
        );
    }
    assert!(table.text().contains("P(paper:0 > periodic:2)"));
    // A schema-2 file has no cycles: no cycles profile, never zeros.
    assert!(profile_figure(&one, ProfileScore::Cycles).is_none());
    let fig = profile_figure(&one, ProfileScore::Trials).unwrap();
    for (c, (_, of_plants)) in fig.curves.iter().zip(&one.configurations) {
        assert!(
            c.fraction.windows(2).all(|w| w[0] <= w[1]),
            "a profile only rises"
        );
        let runs: Vec<_> = of_plants.iter().flat_map(|c| &c.runs).collect();
        let share = runs.iter().filter(|r| r.metrics.success).count() as f64 / runs.len() as f64;
        assert_eq!(*c.fraction.last().unwrap(), share);
    }
    let svg = edhdp::figures::profile::profile(&fig, "t").unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("trials to success"));
    // One configuration twice on a plant is refused, not counted as two tasks.
    cells.push(twin);
    let err = across(&cells).unwrap_err().to_string();
    assert!(err.contains("two cells of paper:0 on pendulum"), "{err}");
}

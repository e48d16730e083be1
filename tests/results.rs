//! The results reader on files written by earlier versions, and what it checks of the current
//! schema.

#[test]
fn a_schema_1_file_reads_as_the_paper_rule() {
    // A results file written before trigger rules (schema 1, `beta` in each config) reads as
    // schema 2 with trigger paper:β, then as schema 3, so compare, merge and plot accept
    // committed old files.
    let path = std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/sweep-v1.json"
    ));
    let file = edhdp::results::read(path).unwrap();
    assert_eq!(file.schema_version, edhdp::results::SCHEMA_VERSION);
    let triggers: Vec<String> = file
        .cells
        .iter()
        .map(|c| c.config.agent.trigger.to_string())
        .collect();
    assert_eq!(triggers, ["paper:0.001", "paper:0"]);
    assert!(file.cells[0].config.agent.trigger.beta() == Some(0.001));
}

#[test]
fn a_schema_2_file_reads_with_what_its_runs_imply() {
    // tests/data/sweep-v2.json: `sweep --plant cartpole --triggers "paper:0 periodic:2"
    // --seeds 4 --steps 300` as schema 2 wrote it. Its runs' trials since the last re-draw
    // and the aggregates' successes without a re-draw follow from what it recorded; the
    // training cycles it did not record stay absent, never zeros.
    let path = std::path::Path::new(crate::SWEEP_V2);
    let text = std::fs::read_to_string(path).unwrap();
    assert!(text.contains("\"schema_version\": 2") && !text.contains("cycles_per_step"));
    let file = edhdp::results::read(path).unwrap();
    assert_eq!(file.schema_version, 3);
    let mut redrew = 0;
    for cell in &file.cells {
        for r in &cell.runs {
            let m = &r.metrics;
            assert_eq!(
                m.trials_since_redraw as u64,
                m.trials as u64 - m.redraw_trial
            );
            assert_eq!(
                (m.critic_cycles, m.actor_cycles, m.cycles_per_step),
                (None, None, None)
            );
            redrew += usize::from(m.redraws > 0);
        }
        let a = &cell.aggregate;
        for name in ["critic_cycles", "actor_cycles", "cycles_per_step"] {
            assert!(!a.metrics.contains_key(name), "{name}");
        }
        let without = cell
            .runs
            .iter()
            .filter(|r| r.metrics.success && r.metrics.redraws == 0)
            .count();
        assert_eq!(a.successes_without_redraw, without);
        assert_eq!(a.without_redraw_share, without as f64 / a.successes as f64);
    }
    assert!(redrew > 0, "the file's runs re-drew");
    // paper:0 has one success of four with its first weights, periodic:2 none.
    let shares: Vec<usize> = file
        .cells
        .iter()
        .map(|c| c.aggregate.successes_without_redraw)
        .collect();
    assert_eq!(shares, [1, 0]);
}

#[test]
fn a_schema_3_file_must_hold_its_trials_since_the_last_redraw() {
    // Schema 3 writes trials_since_redraw; a file of schema 3 without it, or with one that is
    // not trials - redraw_trial, is refused.
    let path = std::path::Path::new(crate::SWEEP_V2);
    let file = edhdp::results::read(path).unwrap();
    let good = serde_json::to_string(&file).unwrap();
    assert!(edhdp::results::parse(path, good.as_bytes()).is_ok());
    let mut v: serde_json::Value = serde_json::from_str(&good).unwrap();
    let m = &mut v["cells"][0]["runs"][0]["metrics"];
    m.as_object_mut().unwrap().remove("trials_since_redraw");
    let missing = edhdp::results::parse(path, v.to_string().as_bytes()).unwrap_err();
    assert!(
        missing.to_string().contains("trials_since_redraw"),
        "{missing}"
    );
    let mut v: serde_json::Value = serde_json::from_str(&good).unwrap();
    v["cells"][0]["runs"][0]["metrics"]["trials_since_redraw"] = 9999.into();
    let wrong = edhdp::results::parse(path, v.to_string().as_bytes()).unwrap_err();
    assert!(wrong.to_string().contains("minus redraw_trial"), "{wrong}");
}

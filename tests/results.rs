//! The results reader on files written by earlier versions, and what it checks of the current
//! schema.

#[test]
fn a_schema_1_file_reads_as_the_paper_rule() {
    // A results file written before trigger rules (schema 1, `beta` in each config) reads as
    // schema 2 with trigger paper:β, then as schemas 3 and 4, so compare, merge and plot accept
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
    assert_eq!(file.schema_version, edhdp::results::SCHEMA_VERSION);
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

/// The median of `v` (sorted here), the mean of the two middle values for an even count.
fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

#[test]
fn a_schema_3_file_reads_with_its_steps_to_success_and_without_timing() {
    // results/sweep.json, committed by schema 3: it recorded neither the runs' timing nor the
    // steps to success. Read, each aggregate's steps to success comes from its runs, as
    // schema 4 computes it (the whole aggregate is what schema 4 makes of those runs); the
    // runs' timing and the cells' CPU seconds stay absent.
    use edhdp::experiment::metrics::{Aggregate, STEPS_TO_SUCCESS};
    let path = std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/results/sweep.json"));
    let text = std::fs::read_to_string(path).unwrap();
    assert!(text.contains("\"schema_version\": 3"));
    assert!(!text.contains(STEPS_TO_SUCCESS) && !text.contains("cpu_seconds"));
    let file = edhdp::results::read(path).unwrap();
    assert_eq!(file.schema_version, edhdp::results::SCHEMA_VERSION);
    let mut summarised = 0;
    for cell in &file.cells {
        assert!(cell.runs.iter().all(|r| r.timing.is_none()));
        assert_eq!(cell.timing.cpu_seconds, None);
        assert_eq!(cell.cpu_seconds_per_success(), None);
        let metrics: Vec<_> = cell.runs.iter().map(|r| &r.metrics).collect();
        assert_eq!(Aggregate::of(&metrics), cell.aggregate);
        let steps: Vec<f64> = metrics
            .iter()
            .filter(|m| m.success)
            .map(|m| m.steps as f64)
            .collect();
        match cell.aggregate.metrics.get(STEPS_TO_SUCCESS) {
            None => assert!(steps.is_empty()),
            Some(s) => {
                assert_eq!(s.n, cell.aggregate.successes);
                assert_eq!(s.median, median(steps));
                summarised += 1;
            }
        }
    }
    assert!(summarised > 0, "some cell of the file succeeded");
}

#[test]
fn a_run_s_timing_is_never_a_measurement() {
    // Timing is the machine's: two records of one run that differ only in it are the same run,
    // and two cells of the same runs the same cell, whatever the CPU seconds say.
    use edhdp::experiment::record::RunTiming;
    let file = edhdp::results::read(std::path::Path::new(crate::SWEEP_V2)).unwrap();
    let cell = &file.cells[0];
    let mut timed = cell.clone();
    for (i, r) in timed.runs.iter_mut().enumerate() {
        r.timing = Some(RunTiming {
            wall_seconds: 1e3 * (i + 1) as f64,
            cpu_seconds: (i % 2 == 0).then_some(7.0),
        });
    }
    timed.timing.cpu_seconds = Some(123.0);
    assert!(cell.same_runs(&timed) && timed.same_runs(cell));
    assert!(cell.runs[0].same_measurements(&timed.runs[0]));
    assert!(cell.aggregate.same_measurements(&timed.aggregate));
}

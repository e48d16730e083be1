//! Learners from the command line: `edhdp learners`, `--learner` on bench and sweep, the
//! refusals, and the LQR yardstick beside a dHDP run.

use super::{bench, cell, edhdp, edhdp_ok, fails, json, s, tmp};

#[test]
fn learners_lists_every_registered_learner() {
    let o = edhdp(&["learners"]);
    assert!(o.status.success());
    let out = String::from_utf8_lossy(&o.stdout);
    for l in edhdp::algorithm::learner::LEARNERS {
        assert!(out.contains(l.name) && out.contains(l.doc), "{out}");
    }
    assert!(out.contains("dhdp (default)"));
}

#[test]
fn bench_with_lqr_prints_its_cost_and_dhdp_prints_its_distance_from_it() {
    let lqr = tmp("lqr.json");
    let o = bench(&lqr, &["--learner", "lqr", "--seeds", "1"]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("learner lqr"), "{text}");
    let c = cell(&lqr);
    assert_eq!(c["config"]["learner"], "lqr");
    assert_eq!(c["runs"][0]["metrics"]["updates"], 0);
    assert!(c["runs"][0].get("initial_weights").is_none());
    assert!(
        c.get("yardstick").is_none(),
        "lqr is no yardstick of itself"
    );
    let j_lqr = c["runs"][0]["metrics"]["cost"].as_f64().unwrap();

    let dhdp = tmp("dhdp-yardstick.json");
    let o = bench(&dhdp, &["--beta", "0.5", "--seeds", "2"]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("J / J_LQR = "), "{text}");
    let c = cell(&dhdp);
    assert_eq!(c["config"]["learner"], "dhdp");
    for r in c["runs"].as_array().unwrap() {
        assert_eq!(
            r["lqr_cost"].as_f64(),
            Some(j_lqr),
            "the same x(0), no noise"
        );
    }
    let y = &c["yardstick"];
    let ratio = y["ratio"].as_f64().unwrap();
    let mean = c["aggregate"]["metrics"]["cost"]["mean"].as_f64().unwrap();
    assert!(
        (ratio - mean / j_lqr).abs() < 1e-12 * ratio && ratio > 1.0,
        "{y}"
    );
    // Two runs: the median of their own ratios is their mean.
    let each: Vec<f64> = c["runs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["metrics"]["cost"].as_f64().unwrap() / j_lqr)
        .collect();
    let median = y["median_ratio"].as_f64().unwrap();
    assert!(
        (median - 0.5 * (each[0] + each[1])).abs() < 1e-12 * median,
        "{y}"
    );
}

#[test]
fn a_learner_that_cannot_answer_its_rule_is_refused_with_both_named() {
    fails(
        &[
            "bench",
            "--learner",
            "lqr",
            "--trigger",
            "paper:0.5",
            "--seeds",
            "1",
        ],
        "--trigger: rule paper:0.5 needs the actor's output weights",
    );
    fails(
        &["bench", "--learner", "nope", "--seeds", "1"],
        "--learner: unknown learner 'nope' (learners: dhdp, lqr",
    );
    fails(
        &["bench", "--learner", "python:x.Y", "--seeds", "1"],
        "runs from Python only",
    );
    fails(
        &["bench", "--learner", "sb3:SAC", "--seeds", "1"],
        "runs from Python only",
    );
}

#[test]
fn a_sweep_with_lqr_keeps_the_cells_of_the_grid_it_answers() {
    // The linear plant's grid is eq. 25's β: lqr answers only β = 0 of it.
    let out = tmp("lqr-sweep.json");
    edhdp_ok(
        "sweep --plant linear --learner lqr --seeds 1 --steps 50",
        &["--out", s(&out)],
    );
    let cells = json(&out)["cells"].as_array().unwrap().clone();
    assert_eq!(cells.len(), 1);
    assert_eq!(cells[0]["config"]["trigger"], "paper:0");
    assert_eq!(cells[0]["config"]["learner"], "lqr");
}

//! Trigger rules from the command line: `bench --trigger`, `sweep --triggers`, one cell per
//! rule and parameter.

use super::{bench, cell, edhdp, edhdp_ok, json, tmp};

#[test]
fn trigger_rules_run_from_bench_and_sweep() {
    // bench --trigger RULE:P, and sweep --triggers "RULE:P1,P2 RULE:P3": one cell per (plant,
    // rule, parameter), recorded as `trigger` in each config; compare matches them by rule.
    let out = tmp("periodic.json");
    let o = bench(
        &out,
        &["--trigger", "periodic:4", "--seeds", "2", "--steps", "40"],
    );
    assert!(String::from_utf8_lossy(&o.stdout).contains("trigger periodic:4"));
    let v = cell(&out);
    assert_eq!(v["config"]["trigger"], "periodic:4");
    assert_eq!(v["runs"][0]["metrics"]["events"], 10);

    let sweep = tmp("rules.json");
    edhdp_ok(
        "sweep --plant linear --seeds 2 --steps 30",
        &[
            "--triggers",
            "paper:0,0.01 periodic:2 relative:0.1",
            "--out",
            sweep.to_str().unwrap(),
        ],
    );
    let cells: Vec<String> = json(&sweep)["cells"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["config"]["trigger"].as_str().unwrap().to_string())
        .collect();
    assert_eq!(
        cells,
        ["paper:0", "paper:0.01", "periodic:2", "relative:0.1"]
    );
    let same = edhdp(&["compare", sweep.to_str().unwrap(), sweep.to_str().unwrap()]);
    assert_eq!(same.status.code(), Some(0));

    for (args, needle) in [
        (vec!["bench", "--trigger", "periodic:0"], "periodic"),
        (
            vec!["bench", "--trigger", "sometimes:1"],
            "unknown trigger rule",
        ),
        (
            vec!["bench", "--trigger", "paper:1", "--beta", "1"],
            "--beta",
        ),
        (vec!["sweep", "--triggers", "periodic"], "--triggers"),
        (vec!["sweep", "--triggers", "paper:0,-0"], "given twice"),
    ] {
        let o = edhdp(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}

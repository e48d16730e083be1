//! `export`: the github-action-benchmark and Bencher formats, one spelling of each metric.

use super::{edhdp, edhdp_in, sweep, tmp};

use std::path::Path;

#[test]
fn export_writes_github_and_bencher_formats() {
    let a = tmp("export.json");
    sweep(&a, &[]);
    let o = edhdp(&["export", a.to_str().unwrap(), "--export", "github"]);
    assert!(o.status.success());
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let entries = v.as_array().unwrap();
    assert!(entries
        .iter()
        .all(|e| e["name"].is_string() && e["unit"].is_string() && e["value"].is_number()));
    assert!(entries
        .iter()
        .any(|e| e["name"] == "pendulum/paper:0.01 events"));
    let o = edhdp(&["export", a.to_str().unwrap(), "--export", "bencher"]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(v["linear/paper:0"]["cost"]["value"].is_number());
    assert!(v["linear/paper:0"]["cost"]["lower_value"].is_number());
}

#[test]
fn export_has_one_spelling_of_each_metric_and_a_simpler_option() {
    let run = |args: &[&str]| {
        let o = edhdp_in(Path::new("."), args);
        serde_json::from_slice::<serde_json::Value>(&o.stdout).unwrap()
    };
    let new = run(&["export", "results/sweep.json", "--format", "bencher"]);
    let old = run(&["export", "results/sweep.json", "--export", "bencher"]);
    assert_eq!(new, old);
    assert!(new["cartpole/paper:0"]["failure_rate"]["value"].is_number());
    let github = run(&["export", "results/sweep.json", "--format", "github"]);
    assert!(github
        .as_array()
        .unwrap()
        .iter()
        .any(|e| e["name"] == "cartpole/paper:0 failure_rate"));
    // Every name is spelled the same way in both formats.
    for e in github.as_array().unwrap() {
        let name = e["name"].as_str().unwrap();
        let (bench, measure) = name.split_once(' ').unwrap();
        assert!(new[bench][measure].is_object(), "{name}");
    }
}

//! `compare`: a file against itself, a changed configuration and moved summaries (exit 3),
//! unusable files named (exit 2).

use super::{edhdp, edhdp_line, edhdp_ok, json, s, sweep, tmp};

use std::path::Path;

#[test]
fn compare_with_itself_says_nothing_changed() {
    let a = tmp("self.json");
    sweep(&a, &[]);
    let o = edhdp(&["compare", a.to_str().unwrap(), a.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0));
    assert!(String::from_utf8_lossy(&o.stdout).contains("no change in 6 common cell(s)"));
}

#[test]
fn compare_reports_a_changed_config_with_the_regression_code() {
    let (a, b) = (tmp("base.json"), tmp("head.json"));
    sweep(&a, &[]);
    sweep(&b, &["--l-a", "0.12"]);
    for format in ["terminal", "markdown"] {
        let o = edhdp(&[
            "compare",
            a.to_str().unwrap(),
            b.to_str().unwrap(),
            "--format",
            format,
        ]);
        assert_eq!(o.status.code(), Some(3));
        let text = String::from_utf8_lossy(&o.stdout);
        assert!(text.contains("config.l_a"), "{text}");
        assert!(text.contains(": changed"), "{text}");
        assert!(!text.contains("regression"), "{text}");
    }
}

#[test]
fn compare_notices_summaries_that_moved_over_the_same_runs() {
    // The same runs with one bootstrap bound moved (as a change to the statistics would move
    // it): every figure compare prints is equal, but the file is not, so it must say so.
    let (a, b) = (tmp("sum-base.json"), tmp("sum-head.json"));
    sweep(&a, &[]);
    let mut v = json(&a);
    let ci = &mut v["cells"][0]["aggregate"]["metrics"]["cost"]["ci95"][1];
    *ci = serde_json::json!(ci.as_f64().unwrap() * (1.0 + 1e-12));
    std::fs::write(&b, serde_json::to_string_pretty(&v).unwrap()).unwrap();
    let o = edhdp(&["compare", a.to_str().unwrap(), b.to_str().unwrap()]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(3), "{text}");
    assert!(
        text.contains("summaries differ over the same runs (cost: ci95)"),
        "{text}"
    );
}

#[test]
fn compare_refuses_unusable_files_naming_them() {
    let good = tmp("good.json");
    sweep(&good, &[]);
    let g = good.to_str().unwrap();
    let check = |path: &Path, needle: &str| {
        let o = edhdp(&["compare", g, path.to_str().unwrap()]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(
            err.contains(path.file_name().unwrap().to_str().unwrap()),
            "{err}"
        );
        assert!(err.contains(needle), "{err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    };
    let text = std::fs::read_to_string(&good).unwrap();
    let truncated = tmp("truncated.json");
    std::fs::write(&truncated, &text[..text.len() / 2]).unwrap();
    check(&truncated, "not JSON");
    let other = tmp("other-version.json");
    std::fs::write(
        &other,
        text.replacen("\"schema_version\": 4", "\"schema_version\": 99", 1),
    )
    .unwrap();
    check(&other, "schema_version 99");
    let disjoint = tmp("disjoint.json");
    edhdp_ok(
        "sweep --plant cartpole --betas 0 --seeds 1 --steps 50 --max-trials 2",
        &["--out", disjoint.to_str().unwrap()],
    );
    check(&disjoint, "no cell");
    let missing = tmp("missing-field.json");
    std::fs::write(&missing, text.replacen("\"cells\"", "\"cellz\"", 1)).unwrap();
    check(&missing, "cells");
}

/// Two samples of seeds of one configuration: no evidence of change in any cell, and
/// `--fail-on regression` exits 0 where the default (any change) exits 3. The same runs made
/// worse (every success turned into a failure, the costs doubled): `regressed`, exit 3.
#[test]
fn compare_tells_another_sample_from_a_regression() {
    use edhdp::results::{read, write_json, Cell};
    let (a, b, worse) = (
        tmp("verdict-a.json"),
        tmp("verdict-b.json"),
        tmp("verdict-worse.json"),
    );
    let (sa, sb) = (a.to_str().unwrap(), b.to_str().unwrap());
    let grid = "sweep --plant linear --betas 0.01,0.1 --seeds 20 --steps 300";
    assert!(edhdp_line(grid, &["--out", sa]).status.success());
    let other = format!("{grid} --seed 100");
    assert!(edhdp_line(&other, &["--out", sb]).status.success());
    // Timings are not what this test is about: two sweeps on a loaded machine can differ by more
    // than the default 50 %, which --fail-on regression counts as a slowdown.
    let o = edhdp_line(
        "compare --fail-on regression --time-threshold inf",
        &[sa, sb],
    );
    let text = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(0), "{text}");
    assert!(
        text.contains("verdicts: 0 improved, 0 regressed, 8 no evidence of change"),
        "{text}"
    );
    assert!(
        text.find("Verdicts (") < text.find("Changed ("),
        "verdicts lead: {text}"
    );
    assert_eq!(edhdp(&["compare", sa, sb]).status.code(), Some(3));

    let mut file = read(&b).unwrap();
    for cell in &mut file.cells {
        let mut runs = cell.runs.clone();
        for r in &mut runs {
            r.metrics.success = false;
            r.metrics.cost *= 2.0;
        }
        *cell = Cell::new(
            cell.plant.clone(),
            cell.config.clone(),
            runs,
            cell.timing.clone(),
        );
    }
    write_json(&worse, &file).unwrap();
    for format in ["terminal", "markdown"] {
        let o = edhdp_line(
            "compare --fail-on regression --time-threshold inf",
            &[sa, worse.to_str().unwrap(), "--format", format],
        );
        let text = String::from_utf8_lossy(&o.stdout);
        assert_eq!(o.status.code(), Some(3), "{text}");
        assert!(
            text.contains("| success |") || format == "terminal",
            "{text}"
        );
        assert!(text.contains("regressed"), "{text}");
    }
    // Paired: the same seeds, the same runs made worse.
    let o = edhdp_line(
        "compare --fail-on regression",
        &[sb, worse.to_str().unwrap()],
    );
    let text = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(3), "{text}");
    assert!(text.contains("paired, McNemar exact"), "{text}");
}

#[test]
fn a_schema_2_file_compares_with_its_rerun_on_the_fields_both_hold() {
    // tests/data/sweep-v2.json was written by schema 2, without the runs' training cycles:
    // the same sweep rerun is no change (CI's baseline check compares committed schema-2
    // files with fresh ones), either way round; a changed count of cycles between two files
    // that hold them is one.
    let v2 = Path::new(crate::SWEEP_V2);
    let head = tmp("rerun-of-v2.json");
    edhdp_ok(
        "sweep --plant cartpole --seeds 4 --steps 300 --force",
        &[
            "--triggers",
            "paper:0 periodic:2",
            "--out",
            head.to_str().unwrap(),
        ],
    );
    assert!(json(&head)["cells"][0]["runs"][0]["metrics"]["critic_cycles"].as_u64() > Some(0));
    for (a, b) in [(v2, head.as_path()), (head.as_path(), v2)] {
        let o = edhdp_line(
            "compare --time-threshold inf",
            &[a.to_str().unwrap(), b.to_str().unwrap()],
        );
        let text = String::from_utf8_lossy(&o.stdout);
        assert_eq!(o.status.code(), Some(0), "{text}");
        assert!(text.contains("no change in 2 common cell(s)"), "{text}");
    }
    let mut moved = json(&head);
    let m = &mut moved["cells"][1]["runs"][2]["metrics"];
    m["actor_cycles"] = (m["actor_cycles"].as_u64().unwrap() + 1).into();
    let other = tmp("rerun-of-v2-moved.json");
    std::fs::write(&other, moved.to_string()).unwrap();
    let o = edhdp_line(
        "compare --time-threshold inf",
        &[head.to_str().unwrap(), other.to_str().unwrap()],
    );
    let text = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(3), "{text}");
    assert!(text.contains("runs differ"), "{text}");
}

#[test]
fn a_schema_3_file_compares_with_its_rerun_and_is_reported_and_plotted() {
    // tests/data/sweep-v3.json was written by schema 3, without the runs' timing and the
    // steps to success: the same sweep rerun (schema 4) is no change, either way round, since
    // the reader computes the steps to success from the old file's runs and never compares
    // timing. `report` and `plot` take the old file.
    let v3 = Path::new(crate::SWEEP_V3);
    let text = std::fs::read_to_string(v3).unwrap();
    assert!(text.contains("\"schema_version\": 3"));
    assert!(!text.contains("steps_to_success") && !text.contains("wall_seconds"));
    let head = tmp("rerun-of-v3.json");
    edhdp_ok(
        "sweep --plant cartpole --seeds 4 --steps 300 --force",
        &["--triggers", "paper:0 periodic:2", "--out", s(&head)],
    );
    let h = json(&head);
    assert!(h["cells"][0]["runs"][0]["timing"]["wall_seconds"].as_f64() > Some(0.0));
    assert!(h["cells"][0]["aggregate"]["metrics"]["steps_to_success"]["n"].as_u64() > Some(0));
    for (a, b) in [(v3, head.as_path()), (head.as_path(), v3)] {
        let o = edhdp_line("compare --time-threshold inf", &[s(a), s(b)]);
        let text = String::from_utf8_lossy(&o.stdout);
        assert_eq!(o.status.code(), Some(0), "{text}");
        assert!(text.contains("no change in 2 common cell(s)"), "{text}");
    }
    let page = tmp("sweep-v3.html");
    edhdp_ok("report", &[s(v3), "--out", s(&page)]);
    let html = std::fs::read_to_string(&page).unwrap();
    assert!(html.contains("steps to success (median)"), "no column");
    let dir = tmp("plots-v3");
    edhdp_ok("plot", &[s(v3), "--out-dir", s(&dir)]);
    assert!(dir.join("sweep-v3-cartpole-frontier.svg").exists());
}

#[test]
fn timing_is_never_a_change() {
    // The runs' wall and CPU seconds and the cells' CPU seconds are the machine's: however
    // far they move (or if they go missing), compare says no change; only a cell's time per
    // step counts, and only beyond --time-threshold.
    let a = tmp("timed-base.json");
    sweep(&a, &[]);
    let mut v = json(&a);
    for c in v["cells"].as_array_mut().unwrap() {
        assert!(
            c["timing"]["cpu_seconds"].as_f64().is_some(),
            "{}",
            c["timing"]
        );
        c["timing"]["cpu_seconds"] = serde_json::json!(1e6);
        for (i, r) in c["runs"].as_array_mut().unwrap().iter_mut().enumerate() {
            if i == 0 {
                r.as_object_mut().unwrap().remove("timing");
            } else {
                r["timing"]["wall_seconds"] = serde_json::json!(1e5);
                r["timing"]["cpu_seconds"] = serde_json::json!(1e5);
            }
        }
    }
    let b = tmp("timed-head.json");
    std::fs::write(&b, serde_json::to_string_pretty(&v).unwrap()).unwrap();
    for (x, y) in [(&a, &b), (&b, &a)] {
        let o = edhdp(&["compare", s(x), s(y)]);
        let text = String::from_utf8_lossy(&o.stdout);
        assert_eq!(o.status.code(), Some(0), "{text}");
        assert!(text.contains("no change in 6 common cell(s)"), "{text}");
    }
}

#[test]
fn a_step_budget_is_recorded_and_a_changed_one_is_a_change_of_configuration() {
    // Every run of `--step-budget 400` ends by the 400th step, at it unless a trial lasted
    // its 300 steps first; the file records the budget, and `compare` against the same bench
    // without one (which records none) names it.
    let (free, capped) = (tmp("budget-free.json"), tmp("budget-capped.json"));
    let line = "bench --plant cartpole --seeds 4 --steps 300";
    edhdp_ok(line, &["--out", s(&free)]);
    edhdp_ok(line, &["--step-budget", "400", "--out", s(&capped)]);
    let (a, b) = (json(&free), json(&capped));
    assert!(a["cells"][0]["config"].get("step_budget").is_none());
    assert_eq!(b["cells"][0]["config"]["step_budget"], 400);
    let mut cut = 0;
    for run in b["cells"][0]["runs"].as_array().unwrap() {
        let m = &run["metrics"];
        let steps = m["steps"].as_u64().unwrap();
        assert!(steps <= 400, "{m}");
        if m["success"] == false {
            assert_eq!((steps, &m["diverged"]), (400, &false.into()), "{m}");
            cut += 1;
        }
    }
    assert!(cut > 0, "no run was cut by the budget");
    let o = edhdp(&["compare", s(&free), s(&capped)]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(3), "{text}");
    assert!(text.contains("config.step_budget"), "{text}");
}

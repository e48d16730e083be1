//! `compare`: a file against itself, a changed configuration and moved summaries (exit 3),
//! unusable files named (exit 2).

use super::{edhdp, json, sweep, tmp};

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
        text.replacen("\"schema_version\": 2", "\"schema_version\": 99", 1),
    )
    .unwrap();
    check(&other, "schema_version 99");
    let disjoint = tmp("disjoint.json");
    let o = edhdp(&[
        "sweep",
        "--plant",
        "cartpole",
        "--betas",
        "0",
        "--seeds",
        "1",
        "--steps",
        "50",
        "--max-trials",
        "2",
        "--out",
        disjoint.to_str().unwrap(),
    ]);
    assert!(o.status.success());
    check(&disjoint, "no cell");
    let missing = tmp("missing-field.json");
    std::fs::write(&missing, text.replacen("\"cells\"", "\"cellz\"", 1)).unwrap();
    check(&missing, "cells");
}

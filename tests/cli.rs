//! The command-line program end to end: results files, determinism, `--init`, `--trace`,
//! and one-line errors with exit status 2 for bad input.

mod common;
use common::{edhdp, json, tmp};

use std::path::Path;
use std::process::Output;

/// The first (a bench's only) cell of a results file.
fn cell(path: &Path) -> serde_json::Value {
    json(path)["cells"][0].clone()
}

/// A results file without its machine-dependent parts (`meta`, and every cell's `timing`).
fn deterministic(path: &Path) -> serde_json::Value {
    let mut v = json(path);
    v.as_object_mut().unwrap().remove("meta");
    for c in v["cells"].as_array_mut().unwrap() {
        c.as_object_mut().unwrap().remove("timing");
    }
    v
}

fn bench(out: &Path, extra: &[&str]) -> Output {
    let mut args = vec!["bench", "--plant", "linear", "--out", out.to_str().unwrap()];
    args.extend_from_slice(extra);
    let o = edhdp(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    o
}

#[test]
fn bench_writes_the_documented_fields() {
    let out = tmp("fields.json");
    let o = bench(&out, &["--beta", "0.01", "--seeds", "3", "--steps", "200"]);
    assert!(String::from_utf8_lossy(&o.stdout).contains("events"));
    let file = json(&out);
    assert_eq!(file["schema_version"], 2);
    assert_eq!(file["kind"], "bench");
    for key in [
        "generator",
        "version",
        "git_commit",
        "git_dirty",
        "rustc",
        "cpu",
        "cores",
        "created_utc",
    ] {
        assert!(file["meta"].get(key).is_some(), "meta.{key} missing");
    }
    let v = cell(&out);
    assert_eq!(v["config"]["trigger"], "paper:0.01");
    assert_eq!(v["config"]["protocol"], "paper");
    for key in [
        "plant",
        "protocol",
        "trigger",
        "steps",
        "seeds",
        "seed",
        "q",
        "r",
        "l_c",
        "l_a",
        "critic_hidden",
        "actor_hidden",
        "alpha",
        "noise",
        "x0",
    ] {
        assert!(v["config"].get(key).is_some(), "config.{key} missing");
    }
    let runs = v["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 3);
    for (i, run) in runs.iter().enumerate() {
        assert_eq!(run["seed"], i as u64);
        for key in [
            "critic_input",
            "critic_output",
            "actor_input",
            "actor_output",
        ] {
            assert!(run["initial_weights"].get(key).is_some());
        }
        assert_eq!(run["final_state"].as_array().unwrap().len(), 2);
        for key in [
            "events",
            "updates",
            "cost",
            "final_state_norm",
            "max_state_norm",
            "eta",
            "diverged",
            "lr_violations",
        ] {
            assert!(run["metrics"].get(key).is_some(), "metrics.{key} missing");
        }
    }
    for key in ["mean", "median", "std", "min", "max"] {
        assert!(v["aggregate"]["metrics"]["events"].get(key).is_some());
    }
}

#[test]
fn same_command_same_file_bit_for_bit() {
    let (a, b) = (tmp("det-a.json"), tmp("det-b.json"));
    let args = [
        "--beta",
        "0.001",
        "--seeds",
        "4",
        "--steps",
        "300",
        "--noise",
        "process:gauss:0.1,1@100..200",
    ];
    bench(&a, &args);
    bench(&b, &args);
    // Every field but the machine's (meta, timing) is the same, bit for bit.
    assert_eq!(deterministic(&a), deterministic(&b));
    assert_ne!(json(&a)["cells"][0]["timing"]["seconds"], 0.0);
}

#[test]
fn init_file_reproduces_the_weights_given() {
    let (a, w, b) = (tmp("init-a.json"), tmp("init-w.json"), tmp("init-b.json"));
    bench(
        &a,
        &[
            "--beta", "0.01", "--seed", "5", "--seeds", "1", "--steps", "300",
        ],
    );
    let first = cell(&a)["runs"][0].clone();
    std::fs::write(
        &w,
        serde_json::to_string(&first["initial_weights"]).unwrap(),
    )
    .unwrap();
    bench(
        &b,
        &[
            "--beta",
            "0.01",
            "--seed",
            "11",
            "--seeds",
            "2",
            "--steps",
            "300",
            "--init",
            w.to_str().unwrap(),
        ],
    );
    let v = cell(&b);
    for run in v["runs"].as_array().unwrap() {
        assert_eq!(run["initial_weights"], first["initial_weights"]);
        assert_eq!(run["metrics"], first["metrics"]);
    }
    assert_eq!(v["config"]["init_file"], w.to_str().unwrap());
}

#[test]
fn trace_has_a_row_per_step() {
    let (out, trace) = (tmp("trace.json"), tmp("trace.csv"));
    bench(
        &out,
        &[
            "--beta",
            "0.001",
            "--seeds",
            "1",
            "--steps",
            "50",
            "--trace",
            trace.to_str().unwrap(),
        ],
    );
    let text = std::fs::read_to_string(&trace).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(
        lines[0],
        "k,x1,x2,u,event,V,threshold,critic_norm,actor_norm"
    );
    assert_eq!(lines.len(), 51);
    assert!(lines[1].starts_with("0,-1,1,"));
    let events = lines[1..]
        .iter()
        .filter(|l| l.split(',').nth(4) == Some("1"))
        .count() as u64;
    assert_eq!(cell(&out)["runs"][0]["metrics"]["events"], events);
}

#[test]
fn diverged_runs_are_data_and_never_nan() {
    // Learning rates far beyond eq. 26 make every run diverge; the bench still succeeds and
    // the file says where each run diverged.
    let out = tmp("diverged.json");
    bench(
        &out,
        &[
            "--seeds", "3", "--steps", "3000", "--l-c", "40", "--l-a", "40",
        ],
    );
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(!text.contains("NaN") && !text.contains("null") && !text.contains("inf"));
    let v = cell(&out);
    for run in v["runs"].as_array().unwrap() {
        assert_eq!(run["metrics"]["diverged"], true);
        assert!(run["metrics"]["divergence"]["step"].is_u64());
    }
    assert_eq!(v["aggregate"]["diverged"], 3);
}

fn fails(args: &[&str], needle: &str) {
    let o = edhdp(args);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
    // One line; clap's parsing errors keep their usage line and tip (at most a few lines).
    let lines = err.trim_end().lines().count();
    let clap = err.contains("\nUsage: ") || err.contains("For more information");
    assert!(
        lines == 1 || (clap && lines <= 6),
        "{args:?}: not one line: {err}"
    );
    assert!(
        err.contains(needle),
        "{args:?}: {err:?} does not mention {needle:?}"
    );
    assert!(!err.contains("panicked"));
}

#[test]
fn bad_arguments_get_one_line_and_exit_2() {
    let out = tmp("never.json");
    let o = out.to_str().unwrap();
    fails(&["bench", "--beta", "-1", "--out", o], "beta");
    fails(&["bench", "--beta", "nan", "--out", o], "beta");
    fails(&["bench", "--beta", "inf", "--out", o], "beta");
    fails(&["bench", "--beta", "abc", "--out", o], "--beta");
    fails(&["bench", "--steps", "0", "--out", o], "steps");
    fails(&["bench", "--seeds", "0", "--out", o], "seeds");
    fails(&["bench", "--plant", "unicycle", "--out", o], "unicycle");
    fails(&["bench", "--x0", "1,2,3", "--out", o], "x0");
    fails(&["bench", "--q", "1,x", "--out", o], "--q");
    fails(&["bench", "--r", "-1", "--out", o], "r must be");
    fails(
        &["bench", "--noise", "process:gauss:0", "--out", o],
        "--noise",
    );
    fails(
        &["bench", "--noise", "actuator.3:gauss:0,1", "--out", o],
        "component 3",
    );
    fails(&["bench", "--l-c", "-0.1", "--out", o], "l_c");
    fails(&["bench", "--frobnicate"], "frobnicate");
    fails(
        &[
            "bench",
            "--plant",
            "pendulum",
            "--protocol",
            "si-wang",
            "--out",
            o,
        ],
        "cart-pole plants only",
    );
    fails(
        &[
            "bench",
            "--plant",
            "cartpole",
            "--protocol",
            "si-wang",
            "--beta",
            "0.1",
            "--out",
            o,
        ],
        "λ_max(R)",
    );
    fails(
        &[
            "bench",
            "--plant",
            "cartpole",
            "--plant-param",
            "colour=1",
            "--out",
            o,
        ],
        "colour",
    );
    fails(
        &[
            "bench",
            "--plant",
            "cartpole",
            "--plant-param",
            "saturate",
            "--out",
            o,
        ],
        "--plant-param",
    );
    fails(
        &["bench", "--plant", "cartpole", "--redraw", "6", "--out", o],
        "--redraw",
    );
    fails(
        &[
            "bench",
            "--plant",
            "cartpole",
            "--trial-spread",
            "1,2",
            "--out",
            o,
        ],
        "trial_spread",
    );
    assert!(!out.exists());
}

#[test]
fn bad_init_files_are_named() {
    let out = tmp("never2.json");
    let o = out.to_str().unwrap();
    let garbage = tmp("garbage.json");
    std::fs::write(&garbage, "{ not json").unwrap();
    fails(
        &["bench", "--init", garbage.to_str().unwrap(), "--out", o],
        "garbage.json",
    );
    // A critic row of 5 inputs: neither [x; u] nor [x; u; 1] of the 2-state linear plant.
    let wrong = tmp("wrong-shape.json");
    std::fs::write(
        &wrong,
        r#"{"critic_input": [[0.1, 0.2, 0.3, 0.4, 0.5]], "critic_output": [0.1],
            "actor_input": [[0.1, 0.2, 0.3]], "actor_output": [[0.1]]}"#,
    )
    .unwrap();
    fails(
        &["bench", "--init", wrong.to_str().unwrap(), "--out", o],
        "critic_input row 0 has 5 entries, expected 3",
    );
    let missing = tmp("missing.json");
    fails(
        &["bench", "--init", missing.to_str().unwrap(), "--out", o],
        "missing.json",
    );
    assert!(!out.exists());
}

#[test]
fn simulate_prints_the_states() {
    let inputs = tmp("inputs.csv");
    std::fs::write(&inputs, "1.0\n# a comment\n\n-2\n0.5\n").unwrap();
    let o = edhdp(&[
        "simulate",
        "--plant",
        "pendulum",
        "--x0",
        "0.1,0",
        "--inputs",
        inputs.to_str().unwrap(),
    ]);
    assert!(o.status.success());
    let text = String::from_utf8(o.stdout).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    // k, the state, the applied (saturated) control, whether the state is a failure; the
    // last row, after the last input, has no control.
    assert_eq!(lines[0], "k,theta,theta_dot,u,failed");
    assert!(lines[1].starts_with("0,0.1,0,0.9"), "{}", lines[1]);
    assert!(lines[1].ends_with(",0"));
    assert!(
        lines[4].starts_with("3,") && lines[4].ends_with(",,0"),
        "{}",
        lines[4]
    );
    assert_eq!(lines.len(), 5);
    // --stop-at-failure ends at the first failed state (|θ| > 90°).
    let push = tmp("push.csv");
    std::fs::write(&push, "3\n".repeat(500)).unwrap();
    let o = edhdp(&[
        "simulate",
        "--plant",
        "pendulum",
        "--x0",
        "0.1,0",
        "--inputs",
        push.to_str().unwrap(),
        "--stop-at-failure",
    ]);
    let text = String::from_utf8(o.stdout).unwrap();
    let last = text.lines().last().unwrap();
    assert!(last.ends_with(",,1"), "{last}");
    assert!(text.lines().count() < 500);
    assert_eq!(text.lines().filter(|l| l.ends_with(",1")).count(), 1);
    let bad = tmp("bad-inputs.csv");
    std::fs::write(&bad, "1.0\nabc\n").unwrap();
    fails(
        &[
            "simulate",
            "--plant",
            "pendulum",
            "--inputs",
            bad.to_str().unwrap(),
        ],
        "line 2",
    );
    fails(
        &[
            "simulate",
            "--plant",
            "pendulum",
            "--x0",
            "1,2,3",
            "--inputs",
            inputs.to_str().unwrap(),
        ],
        "--x0",
    );
}

#[test]
fn every_bad_input_gets_one_line_and_its_exit_code() {
    // The bad inputs of docs/reliability.md, one by one: usage errors and unusable files exit
    // 2, an output that cannot be written exits 1, and nothing panics.
    let o = tmp("bad-out.json");
    let out = o.to_str().unwrap();
    let absurd = "100000000000";
    for (args, needle) in [
        (vec!["bench", "--beta", "-0.5"], "beta"),
        (vec!["bench", "--noise", "process:gauss:0,-1"], "std"),
        (vec!["bench", "--noise", "process:gauss:0,inf"], "std"),
        (vec!["bench", "--l-a", "nan"], "l_a"),
        (vec!["bench", "--l-c", "inf"], "l_c"),
        (vec!["bench", "--steps", absurd], "steps"),
        (vec!["bench", "--seeds", absurd], "seeds"),
        (vec!["bench", "--seeds", "-3"], "--seeds"),
        (vec!["bench", "--max-trials", "0"], "max_trials"),
        (vec!["bench", "--threads", "100000"], "--threads"),
        (vec!["bench", "--divergence-limit", "0"], "divergence_limit"),
        (vec!["bench", "--input-scale", "1,2"], "input_scale"),
        (vec!["sweep", "--plant", "linear,unicycle"], "unicycle"),
        (
            vec!["sweep", "--betas", "0,-1", "--plant", "linear"],
            "beta",
        ),
        (vec!["sweep", "--shard", "0/4"], "shard"),
        (vec!["sweep", "--shard", "5/4"], "shard"),
        (vec!["sweep", "--shard", "a/b"], "shard"),
        (
            vec!["compare", "--time-threshold", "-5", "x.json", "y.json"],
            "time-threshold",
        ),
    ] {
        let mut a = args.clone();
        a.extend(["--out", out]);
        if args[0] == "compare" {
            a.truncate(args.len());
        }
        fails(&a, needle);
    }
    assert!(!o.exists());
    // reproduce's parts: one no listed plant has, a misspelt one, one given twice.
    for (parts, needle) in [
        (
            "si-wang",
            "--parts: si-wang makes nothing for the plants linear",
        ),
        (
            "figs",
            "--parts: 'figs' is not one of all, figures, frontier, si-wang",
        ),
        ("frontier,frontier", "--parts: frontier is given twice"),
    ] {
        fails(
            &["reproduce", "--plants", "linear", "--parts", parts],
            needle,
        );
    }

    // Files that are not results files, for every command that reads one.
    let good = tmp("bad-good.json");
    bench(&good, &["--seeds", "1", "--steps", "20"]);
    let text = std::fs::read_to_string(&good).unwrap();
    let cases = [
        (
            "bad-truncated.json",
            text[..text.len() / 3].to_string(),
            "not JSON",
        ),
        ("bad-notjson.json", "hello".to_string(), "not JSON"),
        (
            "bad-version.json",
            text.replacen("\"schema_version\": 2", "\"schema_version\": 7", 1),
            "schema_version 7",
        ),
        (
            "bad-missing.json",
            text.replacen("\"complete\"", "\"incomplete\"", 1),
            "complete",
        ),
    ];
    for (name, content, needle) in cases {
        let p = tmp(name);
        std::fs::write(&p, content).unwrap();
        let f = p.to_str().unwrap();
        let g = good.to_str().unwrap();
        let merged = tmp("bad-merged.json");
        fails(&["compare", g, f], needle);
        fails(&["merge", g, f, "--out", merged.to_str().unwrap()], needle);
        fails(&["export", f, "--export", "github"], needle);
        fails(&["plot", f], needle);
        fails(
            &["sweep", "--plant", "linear", "--resume", "--out", f],
            needle,
        );
        assert!(!merged.exists());
    }

    // An existing results file is kept unless --force.
    fails(
        &["bench", "--seeds", "1", "--out", good.to_str().unwrap()],
        "--force",
    );
    assert_eq!(std::fs::read_to_string(&good).unwrap(), text);
    let again = edhdp(&[
        "bench",
        "--seeds",
        "1",
        "--steps",
        "20",
        "--force",
        "--out",
        good.to_str().unwrap(),
    ]);
    assert!(again.status.success());

    // An output that cannot be written: a folder where a file should be.
    let blocker = tmp("bad-blocker");
    std::fs::write(&blocker, "a file").unwrap();
    let inside = blocker.join("out.json");
    let o = edhdp(&[
        "bench",
        "--seeds",
        "1",
        "--steps",
        "20",
        "--out",
        inside.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("out.json") && err.trim_end().lines().count() == 1,
        "{err}"
    );
    assert!(!err.contains("panicked"));
}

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
    let o = edhdp(&[
        "sweep",
        "--plant",
        "linear",
        "--triggers",
        "paper:0,0.01 periodic:2 relative:0.1",
        "--seeds",
        "2",
        "--steps",
        "30",
        "--out",
        sweep.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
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

#[test]
fn bench_says_when_beta_is_past_the_plants_useful_range() {
    // The design card's `bench --plant cartpole --beta 0.5`: eq. 25's threshold is so large
    // that only trial starts are events; bench says so in one line and names the useful grid.
    let out = tmp("past-range.json");
    let o = edhdp(&[
        "bench",
        "--plant",
        "cartpole",
        "--beta",
        "0.5",
        "--seeds",
        "1",
        "--max-trials",
        "20",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8_lossy(&o.stdout);
    let notes: Vec<&str> = text.lines().filter(|l| l.starts_with("note: ")).collect();
    assert_eq!(notes.len(), 1, "{text}");
    assert!(notes[0].contains("past the useful range") && notes[0].contains("0.01, 0.03"));
    // It names the rule that saves updates on this plant.
    assert!(notes[0].contains("value:0.5"), "{}", notes[0]);
    // Within the useful range there is no note.
    let o = edhdp(&[
        "bench",
        "--plant",
        "linear",
        "--beta",
        "0.01",
        "--seeds",
        "1",
        "--out",
        tmp("in-range.json").to_str().unwrap(),
    ]);
    assert!(!String::from_utf8_lossy(&o.stdout).contains("note: "));
}

/// The library's run API (what the program and the Python bindings call) writes the file
/// it returns, and that file's runs are the program's, bit for bit; its errors name the
/// parameter as the library spells it.
#[test]
fn the_library_bench_is_the_programs() {
    use edhdp::algorithm::trigger::TriggerSpec;
    use edhdp::error::ErrorKind;
    use edhdp::experiment::settings::Settings;
    use edhdp::results::files::Output;
    use edhdp::study::{bench, Bench, Quiet};

    let out = tmp("library-bench.json");
    let settings = Settings {
        seeds: Some(2),
        steps: Some(50),
        ..Settings::default()
    };
    let plant = edhdp::plants::by_name("linear").unwrap();
    let (config, init) = settings
        .config(plant.as_ref(), TriggerSpec::paper(0.01))
        .unwrap();
    let file = bench(
        Bench {
            config,
            init,
            threads: 1,
            out: Output::prepare(&out, false).unwrap(),
            trace: None,
        },
        &Quiet,
    )
    .unwrap();
    assert_eq!(file.cells.len(), 1);
    assert_eq!(serde_json::to_value(&file).unwrap(), json(&out));
    let program = tmp("program-bench.json");
    let o = edhdp(&[
        "bench",
        "--plant",
        "linear",
        "--beta",
        "0.01",
        "--seeds",
        "2",
        "--steps",
        "50",
        "--out",
        program.to_str().unwrap(),
    ]);
    assert!(o.status.success());
    assert_eq!(cell(&out)["runs"], cell(&program)["runs"]);

    let bad = Settings {
        l_c: Some(-1.0),
        ..Settings::default()
    };
    let e = bad
        .config(plant.as_ref(), TriggerSpec::paper(0.0))
        .unwrap_err();
    assert_eq!(e.kind(), ErrorKind::Invalid);
    assert!(e.to_string().starts_with("l_c"), "{e}");
    let e = Output::prepare(&out, false).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::Exists);
}

//! What a results file holds: the documented fields, diverged runs as data (never a NaN),
//! consistent counts; the reader refuses files that are inconsistent; `cli::results` returns
//! the file it writes.

use super::{bench, cell, edhdp, edhdp_ok, json, s, status, tmp, untimed};

use std::path::Path;

#[test]
fn bench_writes_the_documented_fields() {
    let out = tmp("fields.json");
    let o = bench(&out, &["--beta", "0.01", "--seeds", "3", "--steps", "200"]);
    assert!(String::from_utf8_lossy(&o.stdout).contains("events"));
    let file = json(&out);
    assert_eq!(file["schema_version"], 4);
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

// Counts are consistent: a run stopped at its first update counts that step, so events
// never exceed steps and the event ratio is events / steps, at most 1.
#[test]
fn counts_stay_consistent_when_a_run_diverges_at_once() {
    let out = tmp("counts.json");
    edhdp_ok(
        "bench --seeds 3 --steps 100 --l-c 40 --l-a 40 --divergence-limit 2",
        &["--out", s(&out)],
    );
    let v = json(&out);
    for r in v["cells"][0]["runs"].as_array().unwrap() {
        let m = &r["metrics"];
        let (steps, events) = (m["steps"].as_u64().unwrap(), m["events"].as_u64().unwrap());
        assert_eq!(m["divergence"]["step"], 1, "{m}");
        assert_eq!(
            (steps, events, m["updates"].as_u64().unwrap()),
            (2, 2, 1),
            "{m}"
        );
        assert_eq!(
            m["event_ratio"].as_f64().unwrap(),
            events as f64 / steps as f64
        );
        assert_eq!(m["last_trial_steps"], 2);
    }
    // The identities of docs/results-format.md, over the committed baseline.
    let base = json(Path::new("results/sweep.json"));
    for c in base["cells"].as_array().unwrap() {
        for r in c["runs"].as_array().unwrap() {
            let m = &r["metrics"];
            let n = |k: &str| m[k].as_u64().unwrap();
            assert!(n("events") <= n("steps"), "{m}");
            assert_eq!(
                m["event_ratio"].as_f64().unwrap(),
                n("events") as f64 / n("steps") as f64
            );
            if m["diverged"] == false {
                let expected = n("events") - u64::from(m["success"] == true);
                assert_eq!(n("updates"), expected, "{m}");
            }
        }
    }
}

// The results reader checks what the schema cannot: the kind, the shard, one cell per
// (plant, β), runs within the cell's seeds.
#[test]
fn results_files_of_unknown_kind_or_inconsistent_are_refused() {
    let good = tmp("reader-good.json");
    edhdp_ok(
        "sweep --plant linear --betas 0,0.1 --seeds 2 --steps 20 --out",
        &[s(&good)],
    );
    let v = json(&good);
    type Edit = fn(&mut serde_json::Value);
    let cases: [(&str, Edit, &str); 5] = [
        ("weird", |v| v["kind"] = "weird".into(), "kind \"weird\""),
        (
            "shard",
            |v| v["shard"] = serde_json::json!({"index": 0, "count": 0}),
            "shard 0/0",
        ),
        (
            "twice",
            |v| {
                let c = v["cells"][0].clone();
                v["cells"][1] = c;
            },
            "two cells for linear paper:0",
        ),
        (
            "seeds",
            |v| v["cells"][0]["config"]["seeds"] = 1.into(),
            "2 runs for 1 seeds",
        ),
        (
            "order",
            |v| v["cells"][0]["runs"][1]["seed"] = 0.into(),
            "seed order",
        ),
    ];
    for (name, edit, needle) in cases {
        let mut bad = v.clone();
        edit(&mut bad);
        let p = tmp(&format!("reader-{name}.json"));
        std::fs::write(&p, bad.to_string()).unwrap();
        for args in [
            vec!["compare", s(&good), s(&p)],
            vec!["export", s(&p), "--format", "github"],
            vec!["plot", s(&p), "--out-dir", s(&tmp("reader-plots"))],
        ] {
            let err = status(&edhdp(&args), 2, needle);
            assert!(
                err.contains(p.file_name().unwrap().to_str().unwrap()),
                "{err}"
            );
        }
    }
}

/// The library's run API (what the program and the Python bindings call) writes the file
/// it returns (or, without an output, only returns it), and that file's runs are the
/// program's, bit for bit; its errors name the parameter as the library spells it.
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
            out: Some(Output::prepare(&out, false).unwrap()),
            trace: None,
        },
        &Quiet,
    )
    .unwrap();
    assert_eq!(file.cells.len(), 1);
    assert_eq!(serde_json::to_value(&file).unwrap(), json(&out));
    let program = tmp("program-bench.json");
    edhdp_ok(
        "bench --plant linear --beta 0.01 --seeds 2 --steps 50 --out",
        &[program.to_str().unwrap()],
    );
    assert_eq!(
        untimed(&cell(&out)["runs"]),
        untimed(&cell(&program)["runs"])
    );

    // Without an output the same file is only returned: nothing is written.
    let (config, init) = settings
        .config(plant.as_ref(), TriggerSpec::paper(0.01))
        .unwrap();
    let unwritten = bench(
        Bench {
            config,
            init,
            threads: 1,
            out: None,
            trace: None,
        },
        &Quiet,
    )
    .unwrap();
    assert_eq!(
        untimed(&serde_json::to_value(&unwritten.cells[0].runs).unwrap()),
        untimed(&cell(&out)["runs"])
    );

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

/// Runs the program with `args` and stdin closed; kills it after `secs` seconds (a reader
/// that never stops would otherwise run until memory runs out).
fn bounded(args: &[&str], secs: u64) -> std::process::Output {
    use std::process::{Command, Stdio};
    let mut child = Command::new(env!("CARGO_BIN_EXE_edhdp"))
        .args(args)
        .env_remove("RUST_BACKTRACE")
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = std::time::Instant::now();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed().as_secs() >= secs {
            child.kill().unwrap();
            let _ = child.wait();
            panic!("{args:?}: still running after {secs} s");
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    child.wait_with_output().unwrap()
}

// Every input file is read in bounded memory: a device or a folder is refused, a file stops
// at its first byte that cannot be JSON, and simulate's lines have a bounded length.
#[test]
fn input_files_are_read_in_bounded_memory() {
    let good = tmp("bounded-good.json");
    bench(&good, &["--seeds", "1", "--steps", "20"]);
    let out = tmp("bounded-out.json");
    let zeros = tmp("bounded-zeros.json");
    // A start of JSON, then 64 MiB of zero bytes: refused at the first of them.
    let mut bytes = b"{\"schema_version\": 2, ".to_vec();
    bytes.resize(64 << 20, 0);
    std::fs::write(&zeros, &bytes).unwrap();
    for device in ["/dev/urandom", "/dev/zero"] {
        for args in [
            vec!["compare", device, s(&good)],
            vec!["compare", s(&good), device],
            vec!["export", device, "--format", "bencher"],
            vec!["merge", device, "--out", s(&out)],
            vec!["bench", "--init", device, "--out", s(&out)],
        ] {
            let o = bounded(&args, 20);
            let err = status(&o, 2, device);
            assert!(err.contains("not a file"), "{args:?}: {err}");
            assert_eq!(err.trim_end().lines().count(), 1, "{err}");
        }
    }
    for args in [
        vec!["compare", s(&zeros), s(&good)],
        vec!["bench", "--init", s(&zeros), "--out", s(&out)],
    ] {
        let o = bounded(&args, 20);
        status(&o, 2, "control byte 0x00 at byte 22");
    }
    let o = bounded(
        &["simulate", "--plant", "linear", "--inputs", "/dev/zero"],
        20,
    );
    status(&o, 2, "line 1: longer than");
    assert!(!out.exists());
}

// A results file larger than the memory the program may take (`ulimit -v`): a clean error
// naming the file (exit 2), not an abort of a failed allocation (exit 134).
#[test]
fn a_results_file_larger_than_the_memory_limit_is_a_clean_error() {
    let good = tmp("memory-good.json");
    bench(&good, &["--seeds", "1", "--steps", "20"]);
    // Valid JSON text throughout (a string of 50 MB), so that the read goes on until memory
    // runs out.
    let big = tmp("memory-big.json");
    let mut bytes = b"{\"schema_version\": 3, \"pad\": \"".to_vec();
    bytes.resize(50 << 20, b'a');
    bytes.extend_from_slice(b"\"}");
    std::fs::write(&big, &bytes).unwrap();
    let o = std::process::Command::new("sh")
        .arg("-c")
        .arg(format!(
            "ulimit -v 30000 && exec '{}' compare '{}' '{}'",
            env!("CARGO_BIN_EXE_edhdp"),
            s(&big),
            s(&good)
        ))
        .env_remove("RUST_BACKTRACE")
        .output()
        .unwrap();
    let err = status(&o, 2, "cannot read: out of memory");
    assert!(err.contains("memory-big.json"), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    let _ = std::fs::remove_file(&big);
}

#[test]
fn a_bench_records_its_steps_to_success_and_each_run_s_time() {
    // The aggregate's steps to success is the median (and the rest of the summary) of the
    // steps of the runs that succeeded; each run records its wall and CPU seconds, and the
    // cell's CPU seconds add them up. The terminal summary prints both measures.
    let out = tmp("steps-to-success.json");
    let o = edhdp_ok(
        "bench --plant cartpole --seeds 4 --steps 300 --out",
        &[s(&out)],
    );
    let v = cell(&out);
    let runs = v["runs"].as_array().unwrap();
    let mut steps: Vec<f64> = runs
        .iter()
        .filter(|r| r["metrics"]["success"] == true)
        .map(|r| r["metrics"]["steps"].as_f64().unwrap())
        .collect();
    assert!(steps.len() >= 2, "{} successes", steps.len());
    steps.sort_by(f64::total_cmp);
    let n = steps.len();
    let median = if n % 2 == 1 {
        steps[n / 2]
    } else {
        0.5 * (steps[n / 2 - 1] + steps[n / 2])
    };
    let summary = &v["aggregate"]["metrics"]["steps_to_success"];
    assert_eq!(summary["n"], n);
    assert_eq!(summary["median"].as_f64(), Some(median));
    assert_eq!(summary["min"].as_f64(), Some(steps[0]));
    assert_eq!(summary["max"].as_f64(), Some(steps[n - 1]));
    let mut cpu = 0.0;
    for r in runs {
        let wall = r["timing"]["wall_seconds"].as_f64().unwrap();
        let c = r["timing"]["cpu_seconds"].as_f64().unwrap();
        assert!(wall > 0.0 && c >= 0.0, "{}", r["timing"]);
        // The thread's CPU time cannot much exceed the run's wall time.
        assert!(c <= wall + 0.05, "{}", r["timing"]);
        cpu += c;
    }
    assert_eq!(v["timing"]["cpu_seconds"].as_f64(), Some(cpu));
    let text = String::from_utf8_lossy(&o.stdout);
    let shown = format!("steps to success: median {median}");
    assert!(text.contains(&shown), "{text}");
    assert!(text.contains("CPU seconds per success: "), "{text}");
}

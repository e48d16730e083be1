//! The hardening of issue #14, one test per failure found by attacking the program: device
//! and concurrent outputs, resume mismatches, write errors, names, arguments, counts, traces.

mod common;
use common::{edhdp, edhdp_with, json, tmp};

use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// A fresh folder of this test process.
fn folder(name: &str) -> PathBuf {
    let d = tmp(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Asserts an exit status, and that stderr names `needle` without a panic; returns stderr.
fn status(o: &std::process::Output, code: i32, needle: &str) -> String {
    let err = String::from_utf8_lossy(&o.stderr).to_string();
    assert_eq!(o.status.code(), Some(code), "{err}");
    assert!(err.contains(needle), "{err:?} does not mention {needle:?}");
    assert!(!err.contains("panicked"), "{err}");
    err
}

/// Every file of `dir` whose name ends with `suffix`.
fn files_ending(dir: &Path, suffix: &str) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().to_string())
        .filter(|n| n.ends_with(suffix))
        .collect()
}

const QUICK: &[&str] = &["--seeds", "1", "--steps", "20"];

/// Arguments that would run for hours: an output must be checked before them.
const FOREVER: &[&str] = &["--seeds", "100000", "--steps", "100000000"];

// 1. An output that is a device is written in place, never replaced by a regular file; a
// symbolic link stays a link.
#[test]
fn device_outputs_are_written_in_place() {
    use std::os::unix::fs::FileTypeExt;
    let null = Path::new("/dev/null");
    assert!(null.metadata().unwrap().file_type().is_char_device());
    for force in [false, true] {
        let mut args = vec!["bench", "--out", "/dev/null"];
        args.extend_from_slice(QUICK);
        if force {
            args.push("--force");
        }
        let o = edhdp(&args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let t = null.metadata().unwrap().file_type();
        assert!(t.is_char_device(), "/dev/null was replaced");
    }
    let o = edhdp(&[
        "export",
        "results/sweep.json",
        "--format",
        "github",
        "--out",
        "/dev/null",
    ]);
    assert!(o.status.success());
    assert!(null.metadata().unwrap().file_type().is_char_device());
    // A sweep to a device writes one file there, not a checkpoint per cell.
    let o = edhdp(&[
        "sweep",
        "--plant",
        "linear",
        "--betas",
        "0,0.1",
        "--seeds",
        "1",
        "--steps",
        "10",
        "--out",
        "/dev/stdout",
    ]);
    assert!(o.status.success());
    let text = String::from_utf8_lossy(&o.stdout);
    assert_eq!(text.matches("\"schema_version\"").count(), 1, "{text}");

    let dir = folder("links");
    let (real, link) = (dir.join("real.json"), dir.join("link.json"));
    let mut args = vec!["bench", "--out", s(&real)];
    args.extend_from_slice(QUICK);
    assert!(edhdp(&args).status.success());
    std::os::unix::fs::symlink(&real, &link).unwrap();
    let mut args = vec!["bench", "--force", "--seed", "7", "--out", s(&link)];
    args.extend_from_slice(QUICK);
    assert!(edhdp(&args).status.success());
    assert!(link.symlink_metadata().unwrap().file_type().is_symlink());
    assert_eq!(json(&real)["cells"][0]["config"]["seed"], 7);
    // A folder is not an output.
    let o = edhdp(&["bench", "--force", "--out", s(&dir)]);
    status(&o, 2, "is a folder");
    // Two outputs of one run may not be one file, however it is spelled.
    let dotted = dir.join(".").join("real.json");
    let o = edhdp(&["bench", "--force", "--out", s(&real), "--trace", s(&dotted)]);
    status(&o, 2, "--trace: the same file as --out");
}

// 2. Two writers of one output: the second fails at once, exit 2, naming the lock; the lock
// file goes away at the end, and a killed writer's lock does not block the next run.
#[test]
fn a_second_writer_fails_at_once_naming_the_lock() {
    let dir = folder("lock");
    let out = dir.join("sweep.json");
    let mut first = Command::new(env!("CARGO_BIN_EXE_edhdp"))
        .args([
            "sweep",
            "--plant",
            "pendulum",
            "--threads",
            "1",
            "--out",
            s(&out),
        ])
        .args(FOREVER)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while files_ending(&dir, ".lock").is_empty() {
        assert!(start.elapsed() < Duration::from_secs(60), "no lock file");
        std::thread::sleep(Duration::from_millis(10));
    }
    let t = Instant::now();
    let mut args = vec!["sweep", "--plant", "pendulum", "--force", "--out", s(&out)];
    args.extend_from_slice(QUICK);
    let o = edhdp(&args);
    let err = status(&o, 2, ".lock");
    assert!(err.contains("another edhdp run"), "{err}");
    assert!(
        t.elapsed() < Duration::from_secs(10),
        "did not fail at once"
    );
    let o = edhdp(&["merge", "results/sweep.json", "--out", s(&out), "--force"]);
    status(&o, 2, ".lock");
    first.kill().unwrap();
    first.wait().unwrap();
    // kill -9 leaves the lock file, which the next writer takes over.
    assert_eq!(files_ending(&dir, ".lock").len(), 1);
    let o = edhdp(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(files_ending(&dir, ".lock").is_empty());
}

// 3. `--resume` with other arguments refuses, saying what differs, unless --force.
#[test]
fn resume_refuses_a_file_made_with_other_arguments() {
    let out = tmp("resume-mismatch.json");
    let base = ["--plant", "linear", "--betas", "0,0.1", "--steps", "30"];
    let run = |extra: &[&str]| {
        let mut a = vec!["sweep", "--out", s(&out)];
        a.extend_from_slice(&base);
        a.extend_from_slice(extra);
        edhdp(&a)
    };
    assert!(run(&["--seeds", "2", "--force"]).status.success());
    let before = std::fs::read_to_string(&out).unwrap();
    status(
        &run(&["--seeds", "3", "--resume"]),
        2,
        "config.seeds is 2 in the file, 3 here",
    );
    status(
        &run(&["--seeds", "2", "--resume", "--shard", "1/2"]),
        2,
        "--shard",
    );
    status(
        &run(&["--seeds", "2", "--resume", "--l-c", "0.2"]),
        2,
        "config.l_c",
    );
    let bench = tmp("resume-bench.json");
    let mut a = vec!["bench", "--out", s(&bench)];
    a.extend_from_slice(QUICK);
    assert!(edhdp(&a).status.success());
    let o = edhdp(&["sweep", "--plant", "linear", "--resume", "--out", s(&bench)]);
    status(&o, 2, "bench file");
    assert_eq!(std::fs::read_to_string(&out).unwrap(), before);
    // The same arguments resume; --force discards what differs.
    assert!(run(&["--seeds", "2", "--resume"]).status.success());
    assert!(run(&["--seeds", "3", "--resume", "--force"])
        .status
        .success());
    assert_eq!(json(&out)["cells"][0]["runs"].as_array().unwrap().len(), 3);
}

// 4. A write error on stdout is exit 1 with a message (a closed pipe is not an error).
#[test]
fn write_errors_on_stdout_exit_1() {
    if !Path::new("/dev/full").exists() {
        return;
    }
    let inputs = tmp("full-inputs.csv");
    std::fs::write(&inputs, "1\n2\n").unwrap();
    let out = tmp("full-bench.json");
    for args in [
        vec!["plants"],
        vec!["--help"],
        vec!["simulate", "--plant", "pendulum", "--inputs", s(&inputs)],
        vec!["export", "results/sweep.json", "--format", "github"],
        vec!["compare", "results/sweep.json", "results/sweep.json"],
        vec![
            "bench",
            "--force",
            "--seeds",
            "1",
            "--steps",
            "20",
            "--out",
            s(&out),
        ],
    ] {
        let full = std::fs::OpenOptions::new()
            .write(true)
            .open("/dev/full")
            .unwrap();
        let o = edhdp_with(&args, Stdio::null(), Stdio::from(full));
        let err = status(&o, 1, "standard output");
        assert!(err.contains("No space"), "{args:?}: {err}");
    }
}

// 5. A legal file name of 255 bytes is a legal output (temporary and lock names stay short).
#[test]
fn the_longest_file_names_are_usable_outputs() {
    let dir = folder("long");
    let out = dir.join(format!("{}.json", "n".repeat(250)));
    let mut args = vec!["bench", "--out", s(&out)];
    args.extend_from_slice(QUICK);
    let o = edhdp(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(json(&out)["kind"], "bench");
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1);
}

fn weights(path: &Path, critic_hidden: usize, bias: bool) {
    let cols = if bias { 4 } else { 3 };
    let w = serde_json::json!({
        "critic_input": vec![vec![0.1; cols]; critic_hidden],
        "critic_output": vec![0.1; critic_hidden],
        "actor_input": vec![vec![0.1, -0.2]; 6],
        "actor_output": vec![vec![0.1]; 6],
    });
    std::fs::write(path, w.to_string()).unwrap();
}

// 6. --critic-bias that contradicts the --init weights is an error, not silently overridden.
#[test]
fn critic_bias_contradicting_the_init_weights_is_an_error() {
    let (w, out) = (tmp("nobias.json"), tmp("nobias-out.json"));
    weights(&w, 6, false);
    let o = edhdp(&[
        "bench",
        "--init",
        s(&w),
        "--critic-bias",
        "true",
        "--out",
        s(&out),
    ]);
    status(&o, 2, "nobias.json");
    assert!(String::from_utf8_lossy(&o.stderr).contains("--critic-bias"));
    let mut args = vec![
        "bench",
        "--init",
        s(&w),
        "--critic-bias",
        "false",
        "--out",
        s(&out),
    ];
    args.extend_from_slice(QUICK);
    assert!(edhdp(&args).status.success());
}

// 7. The largest seed is a seed.
#[test]
fn the_largest_seed_is_usable() {
    let out = tmp("max-seed.json");
    let max = u64::MAX.to_string();
    let o = edhdp(&[
        "bench",
        "--seed",
        &max,
        "--seeds",
        "1",
        "--steps",
        "20",
        "--out",
        s(&out),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(json(&out)["cells"][0]["runs"][0]["seed"], u64::MAX);
    let o = edhdp(&["bench", "--seed", &max, "--seeds", "2", "--out", s(&out)]);
    status(&o, 2, "--seed");
}

// 8. The results reader checks what the schema cannot: the kind, the shard, one cell per
// (plant, β), runs within the cell's seeds.
#[test]
fn results_files_of_unknown_kind_or_inconsistent_are_refused() {
    let good = tmp("reader-good.json");
    let o = edhdp(&[
        "sweep",
        "--plant",
        "linear",
        "--betas",
        "0,0.1",
        "--seeds",
        "2",
        "--steps",
        "20",
        "--out",
        s(&good),
    ]);
    assert!(o.status.success());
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

// 9. clap's errors keep the whole message: the missing argument, the possible values, the
// usage line and the tip, without blank lines.
#[test]
fn argument_errors_keep_clap_s_whole_message() {
    for (args, needles) in [
        (
            vec!["compare", "a.json"],
            vec!["<HEAD>", "Usage: edhdp compare"],
        ),
        (
            vec!["bench", "--plant", "Cartpole"],
            vec![
                "possible values",
                "cartpole-rk4",
                "tip: a similar value exists: 'cartpole'",
            ],
        ),
        (
            vec!["bench", "--bogus"],
            vec!["'--bogus'", "Usage: edhdp bench"],
        ),
        (vec!["bench", "--beat", "1"], vec!["tip", "--beta"]),
    ] {
        let o = edhdp(&args);
        let err = status(&o, 2, needles[0]);
        for n in &needles {
            assert!(err.contains(n), "{args:?}: {err:?} lacks {n:?}");
        }
        assert!(err.starts_with("error: "), "{err}");
        assert!(err.lines().count() <= 6 && !err.contains("\n\n"), "{err}");
    }
}

// 10. An overflow-safe norm (same bits as √Σx² where that works: src/math.rs), and a start
// the run could only diverge from is refused up front, naming the flag.
#[test]
fn huge_initial_states_are_refused_up_front_or_are_data() {
    let out = tmp("x0-huge.json");
    let o = edhdp(&["bench", "--x0", "1e160,0", "--out", s(&out)]);
    status(&o, 2, "--x0");
    let o = edhdp(&[
        "bench",
        "--x0",
        "1e160,0",
        "--divergence-limit",
        "1e300",
        "--out",
        s(&out),
    ]);
    status(&o, 2, "--x0");
    assert!(!out.exists());
    // Allowed, and it diverges: the file is written and holds only finite numbers.
    let o = edhdp(&[
        "bench",
        "--x0",
        "1e150,0",
        "--divergence-limit",
        "1e300",
        "--seeds",
        "2",
        "--out",
        s(&out),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v = json(&out);
    for r in v["cells"][0]["runs"].as_array().unwrap() {
        assert_eq!(r["metrics"]["diverged"], true);
        assert!(r["metrics"]["max_state_norm"].as_f64().unwrap() >= 1e150);
    }
}

// 11. Every limit is checked before the run.
#[test]
fn an_infinite_divergence_limit_is_refused_up_front() {
    let out = tmp("inf-limit.json");
    for bad in ["inf", "nan", "0", "-1"] {
        let o = edhdp(&["bench", "--divergence-limit", bad, "--out", s(&out)]);
        status(&o, 2, "--divergence-limit");
    }
    let o = edhdp(&[
        "sweep",
        "--plant",
        "linear",
        "--divergence-limit",
        "inf",
        "--out",
        s(&out),
    ]);
    status(&o, 2, "--divergence-limit");
    assert!(!out.exists());
}

// 12. An --init file whose networks are too large is named.
#[test]
fn an_init_file_with_too_many_units_is_named() {
    let (w, out) = (tmp("huge-units.json"), tmp("huge-units-out.json"));
    weights(&w, 20_000, false);
    let o = edhdp(&["bench", "--init", s(&w), "--out", s(&out)]);
    let err = status(&o, 2, "huge-units.json");
    assert!(err.contains("critic_hidden"), "{err}");
}

// 13. An output that cannot be written is found before the work, however long the work.
#[test]
fn unwritable_outputs_are_found_before_the_work() {
    let dir = folder("unwritable");
    let file = dir.join("a-file");
    std::fs::write(&file, "x").unwrap();
    let under = file.join("out.json");
    let start = Instant::now();
    for args in [
        vec!["bench", "--out", s(&under)],
        vec!["sweep", "--plant", "linear", "--out", s(&under)],
        vec![
            "bench",
            "--out",
            s(&dir.join("ok.json")),
            "--trace",
            s(&under),
        ],
        vec!["reproduce", "--out-dir", s(&under)],
        vec!["plot", "results/sweep.json", "--out-dir", s(&under)],
    ] {
        let mut a = args.clone();
        if args[0] != "reproduce" && args[0] != "plot" {
            a.extend_from_slice(FOREVER);
        }
        let err = status(&edhdp(&a), 1, "a-file is a file, not a folder");
        assert_eq!(err.lines().count(), 1, "{err}");
    }
    assert!(start.elapsed() < Duration::from_secs(30));
    assert!(!dir.join("ok.json").exists());
    // A folder without write permission (not for root, who may write anywhere).
    let locked = dir.join("read-only");
    std::fs::create_dir(&locked).unwrap();
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(&locked, std::fs::Permissions::from_mode(0o555)).unwrap();
    if std::fs::write(locked.join("probe"), "x").is_err() {
        let mut a = vec!["bench", "--out"];
        let out = locked.join("out.json");
        a.push(s(&out));
        a.extend_from_slice(FOREVER);
        status(&edhdp(&a), 1, "out.json");
    }
    std::fs::set_permissions(&locked, std::fs::Permissions::from_mode(0o755)).unwrap();
}

// 14. The temporary files of a killed writer are removed by the next writer of the same
// output (`--resume` among them); other files stay.
#[test]
fn stale_temporary_files_are_removed() {
    let dir = folder("stale");
    let out = dir.join("sweep.json");
    let args = [
        "--plant", "linear", "--betas", "0", "--seeds", "2", "--steps", "20",
    ];
    let mut a = vec!["sweep", "--out", s(&out)];
    a.extend_from_slice(&args);
    assert!(edhdp(&a).status.success());
    let stale = edhdp::results::files::temp_path(&out, 999_999, 3).unwrap();
    std::fs::write(&stale, "{ half a file").unwrap();
    // As earlier versions named them.
    let legacy = dir.join(".sweep.json.4242.tmp");
    std::fs::write(&legacy, "{ half").unwrap();
    let other = dir.join(".other.json.0123.1-0.tmp");
    std::fs::write(&other, "not ours").unwrap();
    a.push("--resume");
    assert!(edhdp(&a).status.success());
    assert!(!stale.exists(), "the stale temporary is still there");
    assert!(
        !legacy.exists(),
        "the stale temporary of an earlier version is still there"
    );
    assert!(other.exists());
}

// 15. `simulate` streams: rows come out while the input is still being read, and a bad late
// line is still a clear error.
#[test]
fn simulate_streams_its_input_line_by_line() {
    let mut child = Command::new(env!("CARGO_BIN_EXE_edhdp"))
        .args(["simulate", "--plant", "pendulum", "--inputs", "-"])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let mut stdin = child.stdin.take().unwrap();
    let mut stdout = child.stdout.take().unwrap();
    // Enough rows to fill the output buffer, with stdin left open.
    stdin.write_all("0.1\n".repeat(5000).as_bytes()).unwrap();
    stdin.flush().unwrap();
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let mut buf = [0u8; 4096];
        let n = stdout.read(&mut buf).unwrap_or(0);
        let _ = tx.send(String::from_utf8_lossy(&buf[..n]).to_string());
    });
    let first = rx
        .recv_timeout(Duration::from_secs(30))
        .expect("no output before the input ended");
    assert!(
        first.starts_with("k,theta,theta_dot,u,failed\n0,"),
        "{first}"
    );
    drop(stdin);
    child.wait().unwrap();

    let bad = tmp("late-bad.csv");
    let mut text = "0.5\n".repeat(20_000);
    text.push_str("oops\n");
    std::fs::write(&bad, text).unwrap();
    let o = edhdp(&["simulate", "--plant", "pendulum", "--inputs", s(&bad)]);
    let err = status(&o, 2, "line 20001");
    assert!(err.contains("late-bad.csv"), "{err}");
}

// 16. A cell is run once: duplicate plants or β values are refused.
#[test]
fn duplicate_cells_are_refused() {
    let out = tmp("dup.json");
    for (flag, value) in [
        ("--betas", "0,-0"),
        ("--betas", "0.1,0.10"),
        ("--plant", "linear,linear"),
    ] {
        let o = edhdp(&["sweep", flag, value, "--out", s(&out)]);
        status(&o, 2, flag);
    }
    let o = edhdp(&[
        "reproduce",
        "--plants",
        "linear,linear",
        "--out-dir",
        s(&out),
    ]);
    status(&o, 2, "--plants");
    assert!(!out.exists());
}

// 17. Counts are consistent: a run stopped at its first update counts that step, so events
// never exceed steps and the event ratio is events / steps, at most 1.
#[test]
fn counts_stay_consistent_when_a_run_diverges_at_once() {
    let out = tmp("counts.json");
    let o = edhdp(&[
        "bench",
        "--seeds",
        "3",
        "--steps",
        "100",
        "--l-c",
        "40",
        "--l-a",
        "40",
        "--divergence-limit",
        "2",
        "--out",
        s(&out),
    ]);
    assert!(o.status.success());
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
    // The identities of docs/results.md, over the committed baseline.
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

// 18. A trace writes a non-finite number one way: `NaN`, `inf` or `-inf`.
#[test]
fn traces_spell_non_finite_numbers_one_way() {
    let (out, trace) = (tmp("nf.json"), tmp("nf.csv"));
    // Zero actor weights: ‖ω_a‖ L_a = 0, so the threshold of eq. 25 is infinite.
    let w = tmp("zero-actor.json");
    let zero = serde_json::json!({
        "critic_input": vec![vec![0.1, 0.2, 0.3]; 6],
        "critic_output": vec![0.1; 6],
        "actor_input": vec![vec![0.1, -0.2]; 6],
        "actor_output": vec![vec![0.0]; 6],
    });
    std::fs::write(&w, zero.to_string()).unwrap();
    let o = edhdp(&[
        "bench",
        "--beta",
        "0.1",
        "--seeds",
        "1",
        "--steps",
        "5",
        "--init",
        s(&w),
        "--out",
        s(&out),
        "--trace",
        s(&trace),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&trace).unwrap();
    assert!(text.lines().nth(2).unwrap().contains(",inf,"), "{text}");
    let mut seen = 0;
    for line in text.lines().skip(1) {
        for field in line.split(',') {
            let v: f64 = field.parse().unwrap_or_else(|_| panic!("{field:?}"));
            if !v.is_finite() {
                assert!(["NaN", "inf", "-inf"].contains(&field), "{field}");
                seen += 1;
            }
        }
    }
    assert!(seen > 0);
}

#[test]
fn help_into_a_closed_pipe_is_not_an_error() {
    // `edhdp bench --help | head -3`: the reader closes the pipe early; the program must not
    // report that as a write error (a full device still is one: write_errors_on_stdout_exit_1).
    use std::process::{Command, Stdio};
    let mut child = Command::new(env!("CARGO_BIN_EXE_edhdp"))
        .args(["bench", "--help"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(0));
    assert!(
        o.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}

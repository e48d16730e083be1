//! Bad arguments and unusable input files: one line that names the flag or the file, exit 2
//! (1 for an output that cannot be written), before any work, nothing written and no panic;
//! clap's own parsing errors keep their whole message.

use super::{bench, edhdp, edhdp_line, edhdp_ok, fails, json, s, status, tmp, QUICK};

use std::path::Path;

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
        (vec!["bench", "--step-budget", "0"], "--step-budget"),
        (
            vec!["sweep", "--plant", "linear", "--step-budget", "0"],
            "--step-budget",
        ),
        (
            vec!["bench", "--step-budget", "1000000000000000"],
            "step_budget",
        ),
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
            text.replacen("\"schema_version\": 4", "\"schema_version\": 7", 1),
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
    edhdp_ok(
        "bench --seeds 1 --steps 20 --force",
        &["--out", good.to_str().unwrap()],
    );

    // An output that cannot be written: a folder where a file should be.
    let blocker = tmp("bad-blocker");
    std::fs::write(&blocker, "a file").unwrap();
    let inside = blocker.join("out.json");
    let o = edhdp_line(
        "bench --seeds 1 --steps 20",
        &["--out", inside.to_str().unwrap()],
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("out.json") && err.trim_end().lines().count() == 1,
        "{err}"
    );
    assert!(!err.contains("panicked"));
}

// clap's errors keep the whole message: the missing argument, the possible values, the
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

// --critic-bias that contradicts the --init weights is an error, not silently overridden.
#[test]
fn critic_bias_contradicting_the_init_weights_is_an_error() {
    let (w, out) = (tmp("nobias.json"), tmp("nobias-out.json"));
    weights(&w, 6, false);
    let o = edhdp_line(
        "bench --critic-bias true",
        &["--init", s(&w), "--out", s(&out)],
    );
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

// An --init file whose networks are too large is named.
#[test]
fn an_init_file_with_too_many_units_is_named() {
    let (w, out) = (tmp("huge-units.json"), tmp("huge-units-out.json"));
    weights(&w, 20_000, false);
    let o = edhdp(&["bench", "--init", s(&w), "--out", s(&out)]);
    let err = status(&o, 2, "huge-units.json");
    assert!(err.contains("critic_hidden"), "{err}");
}

// The largest seed is a seed.
#[test]
fn the_largest_seed_is_usable() {
    let out = tmp("max-seed.json");
    let max = u64::MAX.to_string();
    edhdp_ok(
        "bench --seeds 1 --steps 20 --seed",
        &[&max, "--out", s(&out)],
    );
    assert_eq!(json(&out)["cells"][0]["runs"][0]["seed"], u64::MAX);
    let o = edhdp(&["bench", "--seed", &max, "--seeds", "2", "--out", s(&out)]);
    status(&o, 2, "--seed");
}

// An overflow-safe norm (same bits as √Σx² where that works: src/math.rs), and a start
// the run could only diverge from is refused up front, naming the flag.
#[test]
fn huge_initial_states_are_refused_up_front_or_are_data() {
    let out = tmp("x0-huge.json");
    let o = edhdp(&["bench", "--x0", "1e160,0", "--out", s(&out)]);
    status(&o, 2, "--x0");
    let o = edhdp_line(
        "bench --x0 1e160,0 --divergence-limit 1e300",
        &["--out", s(&out)],
    );
    status(&o, 2, "--x0");
    assert!(!out.exists());
    // Allowed, and it diverges: the file is written and holds only finite numbers.
    edhdp_ok(
        "bench --x0 1e150,0 --divergence-limit 1e300 --seeds 2",
        &["--out", s(&out)],
    );
    let v = json(&out);
    for r in v["cells"][0]["runs"].as_array().unwrap() {
        assert_eq!(r["metrics"]["diverged"], true);
        assert!(r["metrics"]["max_state_norm"].as_f64().unwrap() >= 1e150);
    }
}

// Every limit is checked before the run.
#[test]
fn an_infinite_divergence_limit_is_refused_up_front() {
    let out = tmp("inf-limit.json");
    for bad in ["inf", "nan", "0", "-1"] {
        let o = edhdp(&["bench", "--divergence-limit", bad, "--out", s(&out)]);
        status(&o, 2, "--divergence-limit");
    }
    let o = edhdp_line(
        "sweep --plant linear --divergence-limit inf",
        &["--out", s(&out)],
    );
    status(&o, 2, "--divergence-limit");
    assert!(!out.exists());
}

// A cell is run once: duplicate plants or β values are refused.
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
    let o = edhdp_line("reproduce --plants linear,linear", &["--out-dir", s(&out)]);
    status(&o, 2, "--plants");
    assert!(!out.exists());
}

// Legal but extreme input never panics (exit 101): it is refused naming the flag, or it runs.
#[test]
fn extreme_but_legal_input_never_panics() {
    use std::ffi::OsStr;
    use std::os::unix::ffi::OsStrExt;
    use std::process::{Command, Stdio};
    let out = tmp("extreme.json");
    // A range whose width 2R overflows, and the bound itself.
    for bad in ["1e308", "1.7976931348623157e308", "1e301"] {
        let o = edhdp(&["bench", "--init-range", bad, "--out", s(&out)]);
        status(&o, 2, "--init-range");
    }
    let o = edhdp_line(
        "bench --init-range 1e300 --steps 20 --seeds 1",
        &["--out", s(&out)],
    );
    status(&o, 0, "");
    // A re-draw window past every trial a run may have.
    let o = edhdp_line(
        "bench --plant cartpole --seeds 1 --steps 20 --redraw 18446744073709551615,1 --force",
        &["--out", s(&out)],
    );
    status(&o, 2, "--redraw");
    // Arguments that are not UTF-8 (a file name ending in byte 0xff).
    let mut name = tmp("non-utf8-").into_os_string();
    name.push(OsStr::from_bytes(b"\xff.json"));
    for args in [
        vec!["bench", "--seeds", "1", "--steps", "20", "--out"],
        vec![
            "sweep", "--plant", "linear", "--betas", "0", "--seeds", "1", "--steps", "20", "--out",
        ],
        vec!["merge", s(&out), "--out"],
    ] {
        let o = Command::new(env!("CARGO_BIN_EXE_edhdp"))
            .args(&args)
            .arg(&name)
            .arg("--force")
            .env_remove("RUST_BACKTRACE")
            .output()
            .unwrap();
        status(&o, 0, "");
        assert!(std::path::Path::new(&name).is_file(), "{args:?}");
    }
    // An error that cannot be told (stderr is full) still exits with its code.
    let full = std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_edhdp"))
        .args(["bench", "--l-c", "nan", "--out", s(&out)])
        .env_remove("RUST_BACKTRACE")
        .stderr(Stdio::from(full))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
}

/// Negative values in exponent form and `-inf` reach the flag's own range check (they used to
/// get clap's "unexpected argument '-1' found", naming neither the flag nor the value), and a
/// file name with a newline is one line in a message.
#[test]
fn negative_values_and_odd_names_get_the_flags_own_message() {
    for (args, needle) in [
        (
            vec!["bench", "--beta", "-1e-3"],
            "--beta: trigger paper:-0.001",
        ),
        (vec!["bench", "--l-c", "-inf"], "--l-c: l_c must be"),
        (
            vec!["bench", "--redraw", "-1,5"],
            "--redraw: '-1,5' is not F,W",
        ),
        (vec!["bench", "--seeds", "-1"], "'--seeds <SEEDS>'"),
        (vec!["sweep", "--shard", "-1/2"], "'--shard <SHARD>'"),
        (
            vec![
                "compare",
                "results/sweep.json",
                "results/sweep.json",
                "--time-threshold",
                "-inf",
            ],
            "--time-threshold: must be a number of percent >= 0, got -inf",
        ),
    ] {
        fails(&args, needle);
    }
    let odd = tmp("odd\nname.json");
    std::fs::write(&odd, "{}").unwrap();
    fails(&["bench", "--out", s(&odd)], "odd\\nname.json exists");
    fails(
        &["compare", s(&odd), "results/sweep.json"],
        "odd\\nname.json: ",
    );
}
